//! Perception noise: how far what the robot believes is from the truth.
//!
//! The paper's model (§3.3) perturbs a frame along **one** of its own axes, chosen at random, by
//! a value drawn from N(0, σ), and rotates it about one randomly chosen axis of its own by an
//! angle drawn from N(0, σ_rot). [`NoiseModel::Isotropic`] perturbs all three axes at once with
//! independent N(0, σ) draws (and a rotation vector with N(0, σ_rot) components); `None` keeps
//! perception exact; `Fixed` applies the same given error ([`FrameNoise::fixed_error`]) in every
//! episode, for studying one perception error on its own.

use rand::Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::error::{EnvError, Result, check_range};
use crate::math::{Iso, Vec3};

/// Which noise model perturbs the perceived frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum NoiseModel {
    /// One random axis for the offset, one random axis for the rotation (paper §3.3).
    #[default]
    Paper,
    /// Independent Gaussian offsets and rotations about all three axes.
    Isotropic,
    /// Perception is exact.
    None,
    /// The same error in every episode: [`FrameNoise::fixed_error`] of each frame. Draws nothing.
    Fixed,
    /// The frames as the visual servo's last marker readings leave them ([`crate::servo`], §3.1):
    /// the error arises from the marker detection at the head camera's geometry, the loop's
    /// iterations and residual go to the info. The frames' `position_sigma_m` and
    /// `rotation_sigma_deg` are not used.
    Servo,
}

impl std::str::FromStr for NoiseModel {
    type Err = EnvError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "paper" => Ok(Self::Paper),
            "isotropic" => Ok(Self::Isotropic),
            "none" => Ok(Self::None),
            "fixed" => Ok(Self::Fixed),
            "servo" => Ok(Self::Servo),
            other => Err(EnvError::InvalidConfig {
                field: "noise.model".into(),
                value: other.into(),
                expected: "must be one of paper, isotropic, none, fixed, servo".into(),
            }),
        }
    }
}

/// Largest accepted component of a fixed positional error, in metres.
pub const MAX_FIXED_POSITION_M: f64 = 0.1;
/// Largest accepted component of a fixed rotational error, in degrees.
pub const MAX_FIXED_ROTATION_DEG: f64 = 45.0;

/// Checks a fixed error `[x, y, z, rx, ry, rz]`: each offset within ±[`MAX_FIXED_POSITION_M`],
/// each rotation component within ±[`MAX_FIXED_ROTATION_DEG`]; `name(i)` names component `i` in
/// the message (the configuration's field, or the keyword the user typed).
pub(crate) fn check_fixed_error(error: &[f64; 6], name: impl Fn(usize) -> String) -> Result<()> {
    for (i, &value) in error.iter().enumerate() {
        let max = if i < 3 {
            MAX_FIXED_POSITION_M
        } else {
            MAX_FIXED_ROTATION_DEG
        };
        check_range(&name(i), value, -max, max)?;
    }
    Ok(())
}

/// The error on one perceived frame: its spread for the random models, its value for
/// [`NoiseModel::Fixed`]. A partial table keeps the other fields at 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct FrameNoise {
    /// Standard deviation of the positional error, in metres.
    pub position_sigma_m: f64,
    /// Standard deviation of the rotational error, in degrees.
    pub rotation_sigma_deg: f64,
    /// The error of [`NoiseModel::Fixed`], `[x_m, y_m, z_m, rx_deg, ry_deg, rz_deg]`: an offset in
    /// metres along the frame's own axes, then a rotation vector in degrees in the same axes (with
    /// one non-zero component, the rotation by that many degrees about that axis). The error
    /// transform is `E = Iso::new(offset, rotation.to_radians())`, and the perceived frame is
    /// `true_frame * E`, as for the random models. Each offset component within
    /// ±[`MAX_FIXED_POSITION_M`], each rotation component within ±[`MAX_FIXED_ROTATION_DEG`];
    /// ignored by the other models.
    pub fixed_error: [f64; 6],
}

impl FrameNoise {
    /// Checks both deviations and the fixed error.
    pub fn validate(&self, path: &str) -> Result<()> {
        check_range(&format!("{path}.position_sigma_m"), self.position_sigma_m, 0.0, 0.1)?;
        check_range(
            &format!("{path}.rotation_sigma_deg"),
            self.rotation_sigma_deg,
            0.0,
            45.0,
        )?;
        check_fixed_error(&self.fixed_error, |i| format!("{path}.fixed_error[{i}]"))
    }

    /// The error transform of [`NoiseModel::Fixed`]: [`fixed_error`](Self::fixed_error) as an
    /// isometry (offset in metres, rotation vector converted to radians).
    pub fn fixed(&self) -> Iso {
        let [x, y, z, rx, ry, rz] = self.fixed_error;
        Iso::new(Vec3::new(x, y, z), Vec3::new(rx, ry, rz).map(f64::to_radians))
    }

    /// Draws the error transform `E`; the perceived frame is `true_frame * E`, so the offset is
    /// along the frame's own axes.
    pub fn sample<R: Rng + ?Sized>(&self, model: NoiseModel, rng: &mut R) -> Iso {
        let sigma_r = self.rotation_sigma_deg.to_radians();
        // Always draw the same number of values in the same order, whatever the sigmas, so that
        // changing one deviation does not reshuffle the others' draws.
        let std = Normal::new(0.0, 1.0).expect("unit normal");
        match model {
            // The servo's frames come from its loop (`crate::servo`), which the tasks run.
            NoiseModel::None | NoiseModel::Servo => Iso::identity(),
            NoiseModel::Fixed => self.fixed(),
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

/// A task's noise table's `none()`: its `Default` with the model `None`, no perception error
/// at all (a macro, as each task's table is a type of its own with a `model` field).
macro_rules! noise_table_none {
    ($table:ty) => {
        impl $table {
            /// No perception error at all.
            pub fn none() -> Self {
                Self {
                    model: crate::noise::NoiseModel::None,
                    ..Self::default()
                }
            }
        }
    };
}
pub(crate) use noise_table_none;

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_pcg::Pcg64Mcg;

    /// Draws per statistical test: the spreads come out within 3 %.
    const N_DRAWS: usize = 20_000;

    /// [`N_DRAWS`] errors of `model` with these spreads, from a stream seeded `seed`.
    fn draws(model: NoiseModel, position_sigma_m: f64, rotation_sigma_deg: f64, seed: u64) -> Vec<Iso> {
        let noise = FrameNoise {
            position_sigma_m,
            rotation_sigma_deg,
            ..FrameNoise::default()
        };
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        (0..N_DRAWS).map(|_| noise.sample(model, &mut rng)).collect()
    }

    #[test]
    fn paper_model_moves_along_exactly_one_axis_with_the_given_spread() {
        let n = N_DRAWS;
        let (mut sum_sq, mut axis_counts) = (0.0, [0usize; 3]);
        for e in draws(NoiseModel::Paper, 0.0035, 3.0, 7) {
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
        let n = N_DRAWS;
        let mut sum_sq = Vec3::zeros();
        for e in draws(NoiseModel::Isotropic, 0.002, 1.0, 1) {
            let t = e.translation.vector;
            sum_sq += t.component_mul(&t);
        }
        for i in 0..3 {
            let s = (sum_sq[i] / n as f64).sqrt();
            assert!((s - 0.002).abs() < 0.002 * 0.03, "axis {i}: sigma {s}");
        }
        assert!(
            draws(NoiseModel::None, 0.002, 1.0, 1)
                .iter()
                .all(|e| *e == Iso::identity())
        );
    }

    #[test]
    fn fixed_model_returns_the_given_error_and_draws_nothing() {
        use rand::RngCore;
        let noise = FrameNoise {
            position_sigma_m: 0.0035,
            rotation_sigma_deg: 3.0,
            fixed_error: [0.01, -0.002, 0.003, 0.0, 5.0, 0.0],
        };
        let mut rng = Pcg64Mcg::seed_from_u64(3);
        let e = noise.sample(NoiseModel::Fixed, &mut rng);
        assert_eq!(e.translation.vector, Vec3::new(0.01, -0.002, 0.003));
        let r = e.rotation.scaled_axis();
        assert!((r - Vec3::new(0.0, 5f64.to_radians(), 0.0)).norm() < 1e-15, "{r:?}");
        assert_eq!(
            noise.sample(NoiseModel::Fixed, &mut rng),
            e,
            "the same error every time"
        );
        // The stream is where it started: Fixed, like None, draws nothing.
        let mut fresh = Pcg64Mcg::seed_from_u64(3);
        assert_eq!(rng.next_u64(), fresh.next_u64());
    }

    #[test]
    fn a_fixed_error_moves_and_turns_the_frame_in_its_own_axes() {
        // A true frame turned 90° about world z: its own x axis is world y.
        let true_frame = Iso::new(
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2),
        );
        let noise = FrameNoise {
            fixed_error: [0.01, 0.0, 0.0, 10.0, 0.0, 0.0],
            ..FrameNoise::default()
        };
        let perceived = true_frame * noise.sample(NoiseModel::Fixed, &mut Pcg64Mcg::seed_from_u64(0));
        let offset = perceived.translation.vector - true_frame.translation.vector;
        assert!((offset - Vec3::new(0.0, 0.01, 0.0)).norm() < 1e-12, "offset {offset:?}");
        // The relative rotation is 10° about the frame's own x axis.
        let relative = (true_frame.rotation.inverse() * perceived.rotation).scaled_axis();
        assert!(
            (relative - Vec3::new(10f64.to_radians(), 0.0, 0.0)).norm() < 1e-12,
            "{relative:?}"
        );
    }

    #[test]
    fn fixed_errors_out_of_range_name_the_component() {
        let noise = FrameNoise {
            fixed_error: [0.1, -0.1, 0.0, 45.0, -45.0, 0.0],
            ..FrameNoise::default()
        };
        noise.validate("noise.hole").unwrap();
        for (i, bad) in [(0, 0.11), (2, f64::NAN), (3, 46.0), (5, f64::INFINITY)] {
            let mut noise = FrameNoise::default();
            noise.fixed_error[i] = bad;
            let err = noise.validate("noise.hole").unwrap_err().to_string();
            let range = if i < 3 { "[-0.1, 0.1]" } else { "[-45, 45]" };
            assert!(
                err.contains(&format!("noise.hole.fixed_error[{i}]")) && err.contains(range),
                "{err}"
            );
        }
        assert_eq!("fixed".parse::<NoiseModel>().unwrap(), NoiseModel::Fixed);
        let err = "exact".parse::<NoiseModel>().unwrap_err().to_string();
        assert!(err.contains("paper, isotropic, none, fixed"), "{err}");
    }
}
