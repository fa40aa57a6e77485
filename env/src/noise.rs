//! Perception noise: how far what the robot believes is from the truth.
//!
//! The paper's model (§3.3) perturbs a frame along **one** of its own axes, chosen at random, by
//! a value drawn from N(0, σ), and rotates it about one randomly chosen axis of its own by an
//! angle drawn from N(0, σ_rot). [`NoiseModel::Isotropic`] perturbs all three axes at once with
//! independent N(0, σ) draws (and a rotation vector with N(0, σ_rot) components); `None` keeps
//! perception exact.

use rand::Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::error::{EnvError, Result};
use crate::math::{Iso, Vec3};

/// Which noise model perturbs the perceived frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum NoiseModel {
    /// One random axis for the offset, one random axis for the rotation (paper §3.3).
    #[default]
    Paper,
    /// Independent Gaussian offsets and rotations about all three axes.
    Isotropic,
    /// Perception is exact.
    None,
}

impl std::str::FromStr for NoiseModel {
    type Err = EnvError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "paper" => Ok(Self::Paper),
            "isotropic" => Ok(Self::Isotropic),
            "none" => Ok(Self::None),
            other => Err(EnvError::InvalidConfig {
                field: "noise.model".into(),
                value: other.into(),
                expected: "must be one of paper, isotropic, none".into(),
            }),
        }
    }
}

/// The spread of the error on one perceived frame. A partial table keeps the other deviation at 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct FrameNoise {
    /// Standard deviation of the positional error, in metres.
    pub position_sigma_m: f64,
    /// Standard deviation of the rotational error, in degrees.
    pub rotation_sigma_deg: f64,
}

impl FrameNoise {
    /// Checks both deviations.
    pub fn validate(&self, path: &str) -> Result<()> {
        crate::error::check_range(&format!("{path}.position_sigma_m"), self.position_sigma_m, 0.0, 0.1)?;
        crate::error::check_range(
            &format!("{path}.rotation_sigma_deg"),
            self.rotation_sigma_deg,
            0.0,
            45.0,
        )
    }

    /// Draws the error transform `E`; the perceived frame is `true_frame * E`, so the offset is
    /// along the frame's own axes.
    pub fn sample<R: Rng + ?Sized>(&self, model: NoiseModel, rng: &mut R) -> Iso {
        let sigma_r = self.rotation_sigma_deg.to_radians();
        // Always draw the same number of values in the same order, whatever the sigmas, so that
        // changing one deviation does not reshuffle the others' draws.
        let std = Normal::new(0.0, 1.0).expect("unit normal");
        match model {
            NoiseModel::None => Iso::identity(),
            NoiseModel::Paper => {
                let t_axis = rng.random_range(0..3usize);
                let t = std.sample(rng) * self.position_sigma_m;
                let r_axis = rng.random_range(0..3usize);
                let r = std.sample(rng) * sigma_r;
                let mut tv = Vec3::zeros();
                tv[t_axis] = t;
                let mut rv = Vec3::zeros();
                rv[r_axis] = r;
                Iso::new(tv, rv)
            }
            NoiseModel::Isotropic => {
                let tv = Vec3::from_fn(|_, _| std.sample(rng) * self.position_sigma_m);
                let rv = Vec3::from_fn(|_, _| std.sample(rng) * sigma_r);
                Iso::new(tv, rv)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_pcg::Pcg64Mcg;

    #[test]
    fn paper_model_moves_along_exactly_one_axis_with_the_given_spread() {
        let noise = FrameNoise {
            position_sigma_m: 0.0035,
            rotation_sigma_deg: 3.0,
        };
        let mut rng = Pcg64Mcg::seed_from_u64(7);
        let n = 20_000;
        let (mut sum_sq, mut axis_counts) = (0.0, [0usize; 3]);
        for _ in 0..n {
            let e = noise.sample(NoiseModel::Paper, &mut rng);
            let t = e.translation.vector;
            let nonzero: Vec<usize> = (0..3).filter(|&i| t[i] != 0.0).collect();
            assert_eq!(nonzero.len(), 1, "offset {t:?}");
            axis_counts[nonzero[0]] += 1;
            sum_sq += t.norm_squared();
            let r = e.rotation.scaled_axis();
            assert!((0..3).filter(|&i| r[i] != 0.0).count() == 1, "rotation {r:?}");
        }
        let sigma = (sum_sq / n as f64).sqrt();
        assert!((sigma - 0.0035).abs() < 0.0035 * 0.03, "sigma {sigma}");
        for c in axis_counts {
            assert!(
                (c as f64 / n as f64 - 1.0 / 3.0).abs() < 0.02,
                "axis counts {axis_counts:?}"
            );
        }
    }

    #[test]
    fn isotropic_model_spreads_every_axis_and_none_is_exact() {
        let noise = FrameNoise {
            position_sigma_m: 0.002,
            rotation_sigma_deg: 1.0,
        };
        let mut rng = Pcg64Mcg::seed_from_u64(1);
        let n = 20_000;
        let mut sum_sq = Vec3::zeros();
        for _ in 0..n {
            let t = noise.sample(NoiseModel::Isotropic, &mut rng).translation.vector;
            sum_sq += t.component_mul(&t);
        }
        for i in 0..3 {
            let s = (sum_sq[i] / n as f64).sqrt();
            assert!((s - 0.002).abs() < 0.002 * 0.03, "axis {i}: sigma {s}");
        }
        assert_eq!(noise.sample(NoiseModel::None, &mut rng), Iso::identity());
    }
}
