//! Feeding weighted lattice data (`V = [Xpih; Φpih; D]`) to Botev's [`kde2d`](super::kde2d),
//! which takes no weights.
//!
//! The paper says only that "the smoothing factor of each specific [Xpih, Φpih] parameter set is
//! determined according to the value of D", so how D enters is a reproduction choice, made
//! explicit by [`Kde2dWeighting`]:
//!
//! * [`WeightedHistogram`](Kde2dWeighting::WeightedHistogram) with
//!   [`EffectiveN::Kish`] (**the default, as the KDE reference recommends**): the histogram
//!   accumulates `w_i / Σw` and Botev's `N` becomes Kish's effective sample size
//!   `(Σw)² / Σw²`. A weighted KDE has the bias of the unweighted one and a variance of
//!   `R(K)/n_eff`, so this is the consistent generalisation of the plug-in rule; it also cannot
//!   let `N` grow without bound on a fixed lattice.
//! * [`Replicate`](Kde2dWeighting::Replicate): row `i` is repeated `round(w_i · trials)` times
//!   and plain `kde2d` is run — the literal reading with success counts (`trials = 5` for the
//!   paper's Peg-in-Hole repetitions). It is exactly a weighted histogram with `N = Σ counts`.
//!
//! **Lattice collapse.** On lattice data Botev's fixed-point equation also has a "lattice" root
//! with a kernel far narrower than the lattice step; once `N` is large enough only that root is
//! left and the density becomes spikes at the lattice points. How large depends on how many
//! lattice points carry the mass: about 2000 replicates on an 11 × 11 lattice with a broad bump,
//! but only about 230 (one per success, 5 trials) on the 13 × 46 Peg-in-Hole lattice when the
//! success region spans some 5 × 25 points. Pass the lattice steps in
//! [`WeightedKde2dOptions::lattice_step`] and check [`WeightedKde2d::collapsed`]. A field that
//! is equal on every lattice point has no smooth root at all, and [`kde2d`](super::kde2d)
//! returns [`KdeError::NoRoot`].

use serde::{Deserialize, Serialize};

use super::botev2d::{Kde2d, check_limits, from_histogram, grid_size, histogram};
use super::error::{KdeError, Result, check_weights};
use crate::input_error::InputError;

/// How the weights enter Botev's estimator (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Kde2dWeighting {
    /// Repeat row `i` `round(w_i · trials)` times and run plain `kde2d` (`N = Σ counts`).
    Replicate {
        /// The weight scale, e.g. the repetitions per parameter set when `w` is a success rate.
        trials: u32,
    },
    /// Accumulate `w_i / Σw` into the histogram and use `effective_n` as Botev's `N`.
    WeightedHistogram {
        /// Which sample size replaces `N`.
        effective_n: EffectiveN,
    },
}

impl Default for Kde2dWeighting {
    fn default() -> Self {
        Self::WeightedHistogram {
            effective_n: EffectiveN::Kish,
        }
    }
}

/// The sample size that replaces Botev's `N` for a weighted histogram.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EffectiveN {
    /// The number of rows, zero-weight rows and rows outside the box included (as `kde2d.m`).
    Count,
    /// Kish's effective sample size `(Σw)² / Σw²` over all rows.
    #[default]
    Kish,
    /// The number of distinct `(x, y)` rows whatever their weight (as `kde.m` and KDEpy's
    /// weighted ISJ count unique values).
    Unique,
}

/// Options of [`kde2d_weighted`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WeightedKde2dOptions {
    /// How the weights enter the estimator.
    pub weighting: Kde2dWeighting,
    /// The steps `[dx, dy]` of the parameter lattice the data sit on, in data units; when set,
    /// the result says whether the bandwidth collapsed below half a step.
    pub lattice_step: Option<[f64; 2]>,
}

/// The result of [`kde2d_weighted`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WeightedKde2d {
    /// The estimate; `kde.sample_size` is the `N` that was used.
    pub kde: Kde2d,
    /// How the weights entered.
    pub weighting: Kde2dWeighting,
    /// `[bx/dx, by/dy]` when the lattice steps were given.
    pub bandwidth_in_steps: Option<[f64; 2]>,
    /// `true` when a bandwidth is below half its lattice step: the estimate is then spikes at
    /// the lattice points rather than a smooth surface, and its argmax is just the best point.
    pub collapsed: bool,
}

/// The bandwidth below which, in lattice steps, [`WeightedKde2d::collapsed`] is set.
pub const COLLAPSE_RATIO: f64 = 0.5;

/// Botev's 2-D diffusion KDE of weighted points, e.g. a success-rate field on a parameter
/// lattice (see the module docs for the weighting choices and the collapse guard).
///
/// Errors as [`kde2d`](super::kde2d), and when `weights` does not hold one finite non-negative
/// value per point, all weights (or all replicate counts) are zero, no weighted point lies in
/// the box, `trials` is 0, or a lattice step is not finite and positive.
///
/// # Example
///
/// ```
/// use bottlegym_agents::kde::{kde2d_weighted, WeightedKde2dOptions};
/// use bottlegym_agents::lattice::Lattice;
/// let lattice = Lattice::from_ranges(&[(-2.0, 2.0, 0.4), (-10.0, 10.0, 2.0)]).unwrap();
/// let points: Vec<[f64; 2]> = (0..lattice.len())
///     .map(|i| { let p = lattice.point(i); [p[0], p[1]] })
///     .collect();
/// let success: Vec<f64> = points
///     .iter()
///     .map(|p| (1.0 - ((p[0] - 0.4) / 1.5).powi(2) - ((p[1] + 2.0) / 7.0).powi(2)).max(0.0))
///     .collect();
/// let options = WeightedKde2dOptions { lattice_step: Some([0.4, 2.0]), ..Default::default() };
/// let est = kde2d_weighted(&points, &success, 256, [-2.4, -12.0], [2.4, 12.0], &options)
///     .unwrap();
/// assert!(!est.collapsed);
/// let (ix, iy) = est.kde.argmax();
/// assert!((est.kde.x_mesh[ix] - 0.4).abs() < 0.4 && (est.kde.y_mesh[iy] + 2.0).abs() < 2.0);
/// ```
pub fn kde2d_weighted(
    data: &[[f64; 2]],
    weights: &[f64],
    n: usize,
    min_xy: [f64; 2],
    max_xy: [f64; 2],
    options: &WeightedKde2dOptions,
) -> Result<WeightedKde2d> {
    if data.is_empty() {
        return Err(InputError::EmptyData { field: "data" }.into());
    }
    let n = grid_size(n)?;
    check_limits(min_xy, max_xy)?;
    let total = check_weights(weights, data.len())?;
    if let Some(step) = options.lattice_step
        && let Some(j) = step.iter().position(|s| !(s.is_finite() && *s > 0.0))
    {
        return Err(InputError::invalid(
            "lattice_step",
            format!("lattice_step[{j}] = {}", step[j]),
            "must be a finite number > 0",
        )
        .into());
    }

    let (mass, sample_size): (Vec<f64>, f64) = match options.weighting {
        Kde2dWeighting::Replicate { trials } => {
            if trials == 0 {
                return Err(InputError::invalid("trials", "0", "must be at least 1").into());
            }
            let counts: Vec<f64> = weights.iter().map(|w| (w * f64::from(trials)).round()).collect();
            let total: f64 = counts.iter().sum();
            if total <= 0.0 {
                return Err(KdeError::ZeroTotalWeight { count: weights.len() });
            }
            (counts.iter().map(|c| c / total).collect(), total)
        }
        Kde2dWeighting::WeightedHistogram { effective_n } => {
            let n_eff = match effective_n {
                EffectiveN::Count => data.len() as f64,
                EffectiveN::Kish => {
                    // Scaled by the largest weight first so that Σw² cannot overflow.
                    let top = weights.iter().fold(0.0f64, |m, w| m.max(*w));
                    let s1: f64 = weights.iter().map(|w| w / top).sum();
                    let s2: f64 = weights.iter().map(|w| (w / top).powi(2)).sum();
                    s1 * s1 / s2
                }
                EffectiveN::Unique => unique_rows(data) as f64,
            };
            (weights.iter().map(|w| w / total).collect(), n_eff)
        }
    };

    let points = data.iter().copied().zip(mass.iter().copied());
    let hist = histogram(points, n, min_xy, max_xy, "weighted data inside [min_xy, max_xy]")?;
    let kde = from_histogram(hist, n, min_xy, max_xy, sample_size)?;
    let bandwidth_in_steps = options
        .lattice_step
        .map(|s| [kde.bandwidth[0] / s[0], kde.bandwidth[1] / s[1]]);
    let collapsed = bandwidth_in_steps.is_some_and(|r| r.iter().any(|v| *v < COLLAPSE_RATIO));
    Ok(WeightedKde2d {
        kde,
        weighting: options.weighting,
        bandwidth_in_steps,
        collapsed,
    })
}

/// The number of distinct rows, comparing coordinates bit for bit (`-0.0` equal to `0.0`).
fn unique_rows(data: &[[f64; 2]]) -> usize {
    let key = |v: f64| if v == 0.0 { 0u64 } else { v.to_bits() };
    let mut keys: Vec<(u64, u64)> = data.iter().map(|p| (key(p[0]), key(p[1]))).collect();
    keys.sort_unstable();
    keys.dedup();
    keys.len()
}
