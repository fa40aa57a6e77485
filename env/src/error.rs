//! The errors of `bottlegym-env`.

/// Everything that can go wrong when configuring or driving an environment.
///
/// Each message names the offending field and what would have been accepted, so it can be shown
/// to a user as it is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EnvError {
    /// An action component is NaN, infinite or outside its range.
    #[error("invalid action: {field} = {} is outside the accepted range {range}", short_number(*value))]
    InvalidAction {
        /// The action component, e.g. `x_pih_m`.
        field: String,
        /// The value given.
        value: f64,
        /// The accepted range, e.g. `[-0.03, 0.03]`.
        range: String,
    },
    /// A normalized action component (see [`crate::BoxSpace::to_physical`]) is NaN, infinite or
    /// outside `[-1, 1]`.
    #[error(
        "action[{component}] ({field}) {}: actions are normalized, -1 and 1 map to {low} and {high}",
        normalized_problem(*value)
    )]
    NormalizedAction {
        /// The component's index in the action.
        component: usize,
        /// The component's name, e.g. `x_pih_m`.
        field: String,
        /// The value given.
        value: f64,
        /// The physical value `-1` maps to.
        low: f64,
        /// The physical value `1` maps to.
        high: f64,
    },
    /// The action has the wrong number of components.
    #[error("invalid action: expected {expected} values [{fields}], got {got}")]
    ActionShape {
        /// How many components the action space has.
        expected: usize,
        /// How many were given.
        got: usize,
        /// The names of the components, in order.
        fields: String,
    },
    /// A staged episode (the deposit) was asked for one stage while it waits for another.
    #[error("stage {got} called while the episode waits for {expected}: the deposit runs pick_up, then peg_in_hole")]
    StageOrder {
        /// The stage asked for.
        got: &'static str,
        /// What the episode waits for: the other stage, or `a reset`.
        expected: &'static str,
    },
    /// `step` was called before `reset`, or after the episode ended.
    #[error("step() called before reset() or after the episode ended: call reset() first")]
    ResetNeeded,
    /// A configuration value is out of its accepted range.
    #[error("invalid configuration: {field} = {value}: {expected}")]
    InvalidConfig {
        /// The dotted path of the field, e.g. `scene.crate.clearance_m`.
        field: String,
        /// The value given, as text.
        value: String,
        /// What is accepted, e.g. `must be in (0, 0.02]`.
        expected: String,
    },
    /// A keyword given beside the configuration (a command-line flag, a Python keyword argument)
    /// does not fit the others ([`crate::options::Keywords`]).
    #[error("{keyword} {problem}")]
    Keyword {
        /// The keyword as the user typed it, e.g. `--hole-error` or `hole_error`.
        keyword: String,
        /// What is wrong and what would be accepted.
        problem: String,
    },
    /// A configuration file or string could not be parsed (unknown or mistyped field).
    #[error("could not parse configuration: {0}")]
    ConfigParse(String),
    /// The scene geometry could not be built (degenerate convex hull).
    #[error("could not build the scene geometry: {0}")]
    Geometry(String),
}

/// `Result` with [`EnvError`].
pub type Result<T> = std::result::Result<T, EnvError>;

/// `value` for a message: as Rust prints it, but in scientific notation when that would run to
/// many digits (`1e300`, not 301 of them; `1e-12`, not `0.000000000001`).
pub fn short_number(value: f64) -> String {
    let magnitude = value.abs();
    if value.is_finite() && value != 0.0 && !(1e-4..1e6).contains(&magnitude) {
        format!("{value:e}")
    } else {
        value.to_string()
    }
}

/// What is wrong with a normalized action component, for [`EnvError::NormalizedAction`].
fn normalized_problem(value: f64) -> String {
    if value.is_nan() {
        "is NaN".to_owned()
    } else {
        format!("= {} is outside [-1, 1]", short_number(value))
    }
}

/// Checks that `value` is finite and lies in `[lo, hi]`.
pub(crate) fn check_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
    check_finite_in(field, value, value >= lo && value <= hi, || format!("[{lo}, {hi}]"))
}

/// Checks that `value` is finite and lies in `(0, hi]`.
pub(crate) fn check_positive(field: &str, value: f64, hi: f64) -> Result<()> {
    check_finite_in(field, value, value > 0.0 && value <= hi, || format!("(0, {hi}]"))
}

/// The error of [`check_range`] and [`check_positive`] unless `value` is finite and `inside`
/// holds; `interval` spells the accepted range for the message.
fn check_finite_in(field: &str, value: f64, inside: bool, interval: impl FnOnce() -> String) -> Result<()> {
    if value.is_finite() && inside {
        Ok(())
    } else {
        Err(config_error(
            field,
            short_number(value),
            format!("must be a finite number in {}", interval()),
        ))
    }
}

/// A configuration error for a relation between fields.
pub(crate) fn config_error(field: &str, value: impl ToString, expected: impl Into<String>) -> EnvError {
    EnvError::InvalidConfig {
        field: field.to_owned(),
        value: value.to_string(),
        expected: expected.into(),
    }
}

/// A configuration parsed from (partial) TOML `text`, then checked by `validate`: a
/// configuration is never handed out unchecked.
pub(crate) fn from_toml_validated<T: serde::de::DeserializeOwned>(
    text: &str,
    validate: impl FnOnce(&T) -> Result<()>,
) -> Result<T> {
    let config: T = toml::from_str(text).map_err(|e| EnvError::ConfigParse(e.to_string()))?;
    validate(&config)?;
    Ok(config)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_checks_name_the_field_and_the_accepted_range() {
        assert_eq!(
            check_range("motion.fork_yaw_deg", 200.0, -180.0, 180.0),
            Err(EnvError::InvalidConfig {
                field: "motion.fork_yaw_deg".into(),
                value: "200".into(),
                expected: "must be a finite number in [-180, 180]".into(),
            })
        );
        assert_eq!(
            check_positive("success.max_tilt_deg", 0.0, 90.0),
            Err(EnvError::InvalidConfig {
                field: "success.max_tilt_deg".into(),
                value: "0".into(),
                expected: "must be a finite number in (0, 90]".into(),
            })
        );
        assert!(check_positive("reward.force_cap_n", f64::NAN, 1e5).is_err());
        assert_eq!(check_range("x", -180.0, -180.0, 180.0), Ok(()));
        assert_eq!(check_positive("x", 90.0, 90.0), Ok(()));
    }

    #[test]
    fn short_numbers_stay_short() {
        assert_eq!(short_number(1e300), "1e300");
        assert_eq!(short_number(-2.5e-9), "-2.5e-9");
        assert_eq!(short_number(0.0035), "0.0035");
        assert_eq!(short_number(12345.5), "12345.5");
        assert_eq!(short_number(f64::NAN), "NaN");
        assert_eq!(short_number(f64::NEG_INFINITY), "-inf");
    }
}
