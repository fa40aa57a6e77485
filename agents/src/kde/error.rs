//! The errors of the KDE estimators.

use crate::input_error::InputError;

/// Everything that can go wrong when building or evaluating a kernel density estimate.
///
/// Each message names the offending field and what would have been accepted, so it can be shown
/// to a user as it is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KdeError {
    /// A bandwidth (kernel standard deviation) is zero, negative, NaN or infinite.
    #[error("invalid bandwidth: bandwidth[{index}] = {value}: must be a finite number > 0")]
    InvalidBandwidth {
        /// The dimension whose bandwidth is wrong.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// A weight is negative, NaN or infinite.
    #[error("invalid weight: weights[{index}] = {value}: must be a finite number >= 0")]
    InvalidWeight {
        /// The position of the weight.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// Every weight is zero, so the weights cannot be normalised.
    #[error("all {count} weights are zero: at least one must be > 0")]
    ZeroTotalWeight {
        /// How many weights were given.
        count: usize,
    },
    /// An input is empty, of the wrong length, not finite or out of its range (the estimate's
    /// lattice included).
    #[error(transparent)]
    Input(#[from] InputError),
    /// Botev's bandwidth equation `t = (t - τ(t))/τ(t)` has no root that the solver can find in
    /// `[0, 0.1]` (Matlab's `fzero` throws here; `kde_diffusion` raises `ValueError`).
    #[error(
        "bandwidth optimisation did not converge: no root of t - (t - tau(t))/tau(t) in \
         t_star ∈ [0, 0.1] ({reason}); the data may be too few, collinear or degenerate"
    )]
    NoRoot {
        /// Why the root finder gave up.
        reason: String,
    },
}

/// `Result` with [`KdeError`].
pub type Result<T> = std::result::Result<T, KdeError>;

/// Checks one bandwidth per dimension, each finite and `> 0`.
pub(crate) fn check_bandwidth(bandwidth: &[f64], dim: usize) -> Result<()> {
    InputError::check_length("bandwidth", bandwidth.len(), dim)?;
    match bandwidth.iter().position(|h| !(h.is_finite() && *h > 0.0)) {
        Some(index) => Err(KdeError::InvalidBandwidth {
            index,
            value: bandwidth[index],
        }),
        None => Ok(()),
    }
}

/// Checks `count` weights, each finite and `>= 0` with a positive sum, and returns the sum.
pub(crate) fn check_weights(weights: &[f64], count: usize) -> Result<f64> {
    InputError::check_length("weights", weights.len(), count)?;
    if let Some(index) = weights.iter().position(|w| !(w.is_finite() && *w >= 0.0)) {
        return Err(KdeError::InvalidWeight {
            index,
            value: weights[index],
        });
    }
    let total: f64 = weights.iter().sum();
    // A sum of finite non-negative numbers can still overflow.
    if !total.is_finite() {
        return Err(InputError::invalid(
            "weights",
            format!("sum = {total}"),
            "the weights must have a finite sum",
        )
        .into());
    }
    if total > 0.0 {
        Ok(total)
    } else {
        Err(KdeError::ZeroTotalWeight { count })
    }
}
