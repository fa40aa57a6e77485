//! What can be wrong with an input of the lattices and the KDE estimators, shared by both: the
//! error of [`lattice::Result`](crate::lattice::Result), which
//! [`KdeError::Input`](crate::kde::KdeError::Input) wraps.

/// An input that is empty, of the wrong length, not finite or out of its range; each message
/// names the field and what it accepts, so it can be shown to a user as it is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// There are no data points, or a lattice has no axes.
    #[error("empty data: {field} must hold at least one point")]
    EmptyData {
        /// The input that is empty, e.g. `data` or `lattice origin`.
        field: &'static str,
    },
    /// An input's length does not match the length implied by another input.
    #[error("length mismatch: {field} has {got} values, expected {expected}")]
    LengthMismatch {
        /// The input whose length is wrong, e.g. `weights` or `lattice step`.
        field: &'static str,
        /// The length it should have.
        expected: usize,
        /// The length it has.
        got: usize,
    },
    /// A coordinate of a data or evaluation point, or of a lattice's origin, is NaN or infinite.
    #[error("non-finite coordinate: {field}[{index}] = {value}: must be finite")]
    NonFiniteCoordinate {
        /// The input holding the coordinate, e.g. `data`, `point` or `lattice origin`.
        field: &'static str,
        /// The position of the coordinate in the flattened (row-major) input.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// A scalar argument or setting is outside its accepted range.
    #[error("invalid argument: {field} = {value}: {expected}")]
    InvalidArgument {
        /// The argument, e.g. `n`, `max_xy[0]` or `lattice range`.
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
}

impl InputError {
    /// [`InputError::InvalidArgument`]: `field` is `value`, and `expected` says what is accepted.
    pub fn invalid(field: &'static str, value: impl std::fmt::Display, expected: impl Into<String>) -> Self {
        Self::InvalidArgument {
            field,
            value: value.to_string(),
            expected: expected.into(),
        }
    }

    /// `Ok` when every one of `values` is finite, else [`InputError::NonFiniteCoordinate`] for
    /// the first that is not (its position in `values`).
    pub fn check_finite(field: &'static str, values: &[f64]) -> Result<(), Self> {
        match values.iter().position(|v| !v.is_finite()) {
            Some(index) => Err(Self::NonFiniteCoordinate {
                field,
                index,
                value: values[index],
            }),
            None => Ok(()),
        }
    }

    /// `Ok` when `field` has the `expected` length, else [`InputError::LengthMismatch`].
    pub fn check_length(field: &'static str, got: usize, expected: usize) -> Result<(), Self> {
        if got == expected {
            Ok(())
        } else {
            Err(Self::LengthMismatch { field, expected, got })
        }
    }
}
