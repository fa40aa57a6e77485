//! The errors of the KDE estimators.

/// Everything that can go wrong when building or evaluating a kernel density estimate.
///
/// Each message names the offending field and what would have been accepted, so it can be shown
/// to a user as it is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KdeError {
    /// There are no data points (or a lattice has no points).
    #[error("empty data: {field} must hold at least one point")]
    EmptyData {
        /// The input that is empty, e.g. `data`.
        field: &'static str,
    },
    /// An input's length does not match the length implied by another input.
    #[error("length mismatch: {field} has {got} values, expected {expected}")]
    LengthMismatch {
        /// The input whose length is wrong, e.g. `weights`.
        field: &'static str,
        /// The length it should have.
        expected: usize,
        /// The length it has.
        got: usize,
    },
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
    /// A coordinate of a data or evaluation point is NaN or infinite.
    #[error("non-finite coordinate: {field}[{index}] = {value}: must be finite")]
    NonFiniteCoordinate {
        /// The input holding the coordinate, e.g. `data` or `point`.
        field: &'static str,
        /// The position of the coordinate in the flattened (row-major) input.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// A scalar argument or setting is outside its accepted range.
    #[error("invalid argument: {field} = {value}: {expected}")]
    InvalidArgument {
        /// The argument, e.g. `n` or `max_xy[0]`.
        field: &'static str,
        /// The value given, as text.
        value: String,
        /// What is accepted, e.g. `must be in [2, 2048]`.
        expected: String,
    },
    /// An entry of a batch argument is outside its accepted range.
    #[error("invalid argument: {field}[{index}] = {value}: {expected}")]
    InvalidEntry {
        /// The argument, e.g. `outcomes`.
        field: &'static str,
        /// The entry's position.
        index: usize,
        /// The value given, as text.
        value: String,
        /// What is accepted, e.g. `must be a number in [0, 1]`.
        expected: String,
    },
    /// The lattice the estimate is on is not valid.
    #[error(transparent)]
    Lattice(#[from] crate::lattice::LatticeError),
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
    if bandwidth.len() != dim {
        return Err(KdeError::LengthMismatch {
            field: "bandwidth",
            expected: dim,
            got: bandwidth.len(),
        });
    }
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
    if weights.len() != count {
        return Err(KdeError::LengthMismatch {
            field: "weights",
            expected: count,
            got: weights.len(),
        });
    }
    if let Some(index) = weights.iter().position(|w| !(w.is_finite() && *w >= 0.0)) {
        return Err(KdeError::InvalidWeight {
            index,
            value: weights[index],
        });
    }
    let total: f64 = weights.iter().sum();
    // A sum of finite non-negative numbers can still overflow.
    if !total.is_finite() {
        return Err(KdeError::InvalidArgument {
            field: "weights",
            value: format!("sum = {total}"),
            expected: "the weights must have a finite sum".to_owned(),
        });
    }
    if total > 0.0 {
        Ok(total)
    } else {
        Err(KdeError::ZeroTotalWeight { count })
    }
}

/// Checks that every value is finite.
pub(crate) fn check_finite(field: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(KdeError::NonFiniteCoordinate {
            field,
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}
