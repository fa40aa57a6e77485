//! The keywords a user gives beside a configuration: the CLI's `--noise`, `--hole-error` and
//! `--robot`, Python's `noise_model=`, `hole_error=` and `robot=`. Both front ends turn them into
//! one configuration layer here, so that one rule decides what they mean and one message says
//! what is wrong, in the spelling the user typed.
//!
//! The layer is a partial configuration (a TOML table) that goes over the preset and the user's
//! own configuration: every other range is checked where every other field is, by the task's
//! validation.
//!
//! ```
//! use bottlegym_env::options::{Keywords, Spelling};
//! use bottlegym_env::{NoiseModel, PegInHoleConfig, Preset};
//!
//! let keywords = Keywords::new()
//!     .noise_model(Some(NoiseModel::Fixed))
//!     .fixed_error("hole", Some([0.002, 0.0, 0.0, 0.0, 3.0, 0.0]));
//! let layer = keywords.layer(Spelling::Python).unwrap();
//! let cfg = PegInHoleConfig::from_toml_str_over(&toml::to_string(&layer).unwrap(), Preset::Paper).unwrap();
//! assert_eq!(cfg.noise.hole.fixed_error[4], 3.0);
//!
//! // A fixed error means nothing to the random models: refused, named as the user typed it.
//! let err = Keywords::new().fixed_error("hole", Some([0.0; 6])).layer(Spelling::Cli).unwrap_err();
//! assert!(err.to_string().contains("--hole-error"));
//! ```

use toml::{Table, Value};

use crate::error::{EnvError, Result};
use crate::noise::{NoiseModel, check_fixed_error};
use crate::robot::RobotModel;

/// How a front end spells its keywords, for messages that name what the user typed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Spelling {
    /// The command line: `--noise fixed`, `--hole-error`.
    Cli,
    /// Python's keyword arguments: `noise_model='fixed'`, `hole_error`.
    Python,
}

impl Spelling {
    /// The keyword of `frame`'s fixed error.
    fn fixed_error(self, frame: &str) -> String {
        match self {
            Self::Cli => format!("--{frame}-error"),
            Self::Python => format!("{frame}_error"),
        }
    }

    /// Component `i` (0-based) of `frame`'s fixed error.
    fn component(self, frame: &str, i: usize) -> String {
        match self {
            Self::Cli => format!("--{frame}-error component {}", i + 1),
            Self::Python => format!("{frame}_error[{i}]"),
        }
    }

    /// The noise model as the user would set it.
    fn noise_model(self, model: Option<NoiseModel>) -> String {
        let value = model.map(config_value);
        match (self, value.as_ref().and_then(Value::as_str)) {
            (Self::Cli, Some(name)) => format!("--noise {name}"),
            (Self::Cli, None) => "no --noise".to_owned(),
            (Self::Python, Some(name)) => format!("noise_model='{name}'"),
            (Self::Python, None) => "noise_model=None".to_owned(),
        }
    }
}

/// `value` as the configuration files write it: serde's spelling of the field's type, so that
/// the names (`"fixed"`, `"ur5"`) have one home, the type's own `Serialize`.
fn config_value<T: serde::Serialize>(value: T) -> Value {
    Value::try_from(value).expect("a unit enum variant serialises as its name")
}

/// The keywords of one environment or one command, built up and then turned into a
/// configuration layer with [`layer`](Self::layer). `None` leaves a setting to the configuration.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Keywords {
    noise_model: Option<NoiseModel>,
    fixed_errors: Vec<(String, [f64; 6])>,
    robot: Option<RobotModel>,
}

impl Keywords {
    /// No keywords: an empty layer.
    pub fn new() -> Self {
        Self::default()
    }

    /// The noise model (`noise.model`).
    #[must_use]
    pub fn noise_model(mut self, model: Option<NoiseModel>) -> Self {
        self.noise_model = model;
        self
    }

    /// The fixed error of the perceived frame `frame` (`noise.<frame>.fixed_error`: `[x, y, z]`
    /// in m, then a rotation vector in degrees); `None` gives none. Only
    /// [`NoiseModel::Fixed`] uses it, so [`layer`](Self::layer) refuses it under any other model.
    #[must_use]
    pub fn fixed_error(mut self, frame: &str, error: Option<[f64; 6]>) -> Self {
        if let Some(error) = error {
            self.fixed_errors.push((frame.to_owned(), error));
        }
        self
    }

    /// The arm that carries the TCP (`robot.model`).
    #[must_use]
    pub fn robot(mut self, model: Option<RobotModel>) -> Self {
        self.robot = model;
        self
    }

    /// The configuration layer of these keywords, to go over the user's configuration.
    ///
    /// # Errors
    /// Naming the keyword in `spelling`: [`EnvError::Keyword`] for a fixed error without
    /// [`NoiseModel::Fixed`], [`EnvError::InvalidConfig`] for a component outside its range.
    pub fn layer(&self, spelling: Spelling) -> Result<Table> {
        let mut noise = Table::new();
        if let Some(model) = self.noise_model {
            noise.insert("model".into(), config_value(model));
        }
        for (frame, error) in &self.fixed_errors {
            if self.noise_model != Some(NoiseModel::Fixed) {
                return Err(EnvError::Keyword {
                    keyword: spelling.fixed_error(frame),
                    problem: format!(
                        "needs {} (got {}): only the fixed noise model uses a given error",
                        spelling.noise_model(Some(NoiseModel::Fixed)),
                        spelling.noise_model(self.noise_model)
                    ),
                });
            }
            check_fixed_error(error, |i| spelling.component(frame, i))?;
            let mut table = Table::new();
            table.insert(
                "fixed_error".into(),
                Value::Array(error.iter().map(|&x| Value::from(x)).collect()),
            );
            noise.insert(frame.clone(), table.into());
        }
        let mut layer = Table::new();
        if !noise.is_empty() {
            layer.insert("noise".into(), noise.into());
        }
        if let Some(model) = self.robot {
            let mut robot = Table::new();
            robot.insert("model".into(), config_value(model));
            layer.insert("robot".into(), robot.into());
        }
        Ok(layer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{PegInHoleConfig, PickUpConfig, Preset};

    fn over_paper_pih(layer: &Table) -> PegInHoleConfig {
        PegInHoleConfig::from_toml_str_over(&toml::to_string(layer).unwrap(), Preset::Paper).unwrap()
    }

    #[test]
    fn an_empty_layer_keeps_the_configuration() {
        let layer = Keywords::new().layer(Spelling::Cli).unwrap();
        assert!(layer.is_empty());
        assert_eq!(over_paper_pih(&layer), PegInHoleConfig::preset(Preset::Paper));
    }

    #[test]
    fn every_keyword_lands_in_its_field() {
        let keywords = Keywords::new()
            .noise_model(Some(NoiseModel::Fixed))
            .fixed_error("hole", Some([0.01, -0.02, 0.0, 1.0, -2.0, 45.0]))
            .fixed_error("bottle", None)
            .robot(Some(RobotModel::Ur5));
        let cfg = over_paper_pih(&keywords.layer(Spelling::Python).unwrap());
        let paper = PegInHoleConfig::preset(Preset::Paper);
        assert_eq!(cfg.noise.model, NoiseModel::Fixed);
        assert_eq!(cfg.noise.hole.fixed_error, [0.01, -0.02, 0.0, 1.0, -2.0, 45.0]);
        assert_eq!(cfg.noise.hole.position_sigma_m, paper.noise.hole.position_sigma_m);
        assert_eq!(cfg.noise.bottle, paper.noise.bottle);
        assert_eq!(cfg.robot.model, RobotModel::Ur5);

        let pick_up = Keywords::new()
            .noise_model(Some(NoiseModel::None))
            .robot(Some(RobotModel::None))
            .layer(Spelling::Cli)
            .unwrap();
        let cfg = PickUpConfig::from_toml_str_over(&toml::to_string(&pick_up).unwrap(), Preset::Robot).unwrap();
        assert_eq!(cfg.noise.model, NoiseModel::None);
        assert_eq!(cfg.robot.model, RobotModel::None);
    }

    #[test]
    fn a_fixed_error_needs_the_fixed_model_in_either_spelling() {
        for model in [None, Some(NoiseModel::Paper), Some(NoiseModel::None)] {
            let keywords = Keywords::new().noise_model(model).fixed_error("bottle", Some([0.0; 6]));
            let cli = keywords.layer(Spelling::Cli).unwrap_err().to_string();
            assert!(
                cli.contains("--bottle-error") && cli.contains("needs --noise fixed"),
                "{cli}"
            );
            let py = keywords.layer(Spelling::Python).unwrap_err().to_string();
            assert!(
                py.contains("bottle_error") && py.contains("needs noise_model='fixed'"),
                "{py}"
            );
        }
    }

    #[test]
    fn out_of_range_components_are_named_as_typed() {
        let bad = |i: usize, value: f64| {
            let mut error = [0.0; 6];
            error[i] = value;
            let keywords = Keywords::new()
                .noise_model(Some(NoiseModel::Fixed))
                .fixed_error("gripper", Some(error));
            (
                keywords.layer(Spelling::Cli).unwrap_err().to_string(),
                keywords.layer(Spelling::Python).unwrap_err().to_string(),
            )
        };
        let (cli, py) = bad(3, 45.5);
        assert!(
            cli.contains("--gripper-error component 4") && cli.contains("[-45, 45]"),
            "{cli}"
        );
        assert!(py.contains("gripper_error[3]"), "{py}");
        let (cli, _) = bad(0, f64::NAN);
        assert!(
            cli.contains("--gripper-error component 1") && cli.contains("[-0.1, 0.1]"),
            "{cli}"
        );
        // The limits themselves are accepted, as the configuration's validation accepts them.
        let edge = Keywords::new()
            .noise_model(Some(NoiseModel::Fixed))
            .fixed_error("hole", Some([0.1, -0.1, 0.0, 45.0, -45.0, 0.0]));
        over_paper_pih(&edge.layer(Spelling::Cli).unwrap());
    }
}
