//! The control environments' configuration: the one-step task's whole configuration (scene,
//! noise, presets) plus a `[control]` table for the loop, with their accepted ranges.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use toml::Table;

use crate::error::{EnvError, Result, check_positive, check_range, config_error};
use crate::preset::merge_tables;
use crate::start_pose::StartPoseSpread;

/// What the observation holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema)]
pub enum ObsMode {
    /// The perceived target(s) relative to the TCP, the previous action and the elapsed time.
    #[default]
    #[serde(rename = "state")]
    State,
    /// `state` plus the wrist's force/torque reading.
    #[serde(rename = "state+ft")]
    StateFt,
}

impl ObsMode {
    /// The names Python and TOML use.
    pub const NAMES: [&'static str; 2] = ["state", "state+ft"];
}

/// How a control step is rewarded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RewardMode {
    /// 1 on the step that succeeds, 0 otherwise.
    #[default]
    Sparse,
    /// The shaping of [`DenseReward`] plus its success bonus.
    Dense,
}

/// The per-step jitter of the perceived poses, on top of the episode's perception error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Jitter {
    /// Standard deviation of each position component, in m. EST: 0.2 mm, a tracker's frame-to-
    /// frame noise, an order of magnitude below the paper's perception error.
    pub position_sigma_m: f64,
    /// Standard deviation of each rotation-vector component, in degrees. EST: 0.1°.
    pub rotation_sigma_deg: f64,
}

impl Default for Jitter {
    fn default() -> Self {
        Self {
            position_sigma_m: 2e-4,
            rotation_sigma_deg: 0.1,
        }
    }
}

/// The wrist force/torque sensor's noise (Gaussian, per component and reading).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct FtNoise {
    /// Standard deviation of each force component, in N. SRC: 1 N, FORGE's wrist-force noise.
    pub force_sigma_n: f64,
    /// Standard deviation of each torque component, in N·m. EST: 0.05 N·m.
    pub torque_sigma_nm: f64,
}

impl Default for FtNoise {
    fn default() -> Self {
        Self {
            force_sigma_n: 1.0,
            torque_sigma_nm: 0.05,
        }
    }
}

/// The dense reward of one control step: a bounded cost, a success bonus, and a failure that
/// costs as much as the worst state would have until the time limit:
///
/// `r = −(w_d·tanh(d/d₀) + w_a·tanh(θ/θ₀) + w_f·tanh(max(0, F − F₀)/F₀))`
/// `    + success_bonus·[success] − (w_d + w_a + w_f)·(steps left)·[decided failure]`
///
/// with d (m) and θ (rad) the task's distance and misalignment from its goal (see the task's
/// docs) and F the step's largest contact force. Why it is built so: with an unbounded cost per
/// step and a failure that merely ends the episode, ending it early (dropping the bottle,
/// leaving the workspace) is the cheapest thing a learner can do, and SAC learns exactly that
/// (measured: 137 of 200 held-out episodes `dropped` after 40,000 steps). A failure priced at the
/// worst cost for the rest of the episode removes the shortcut, and the success bonus makes
/// finishing early worth more than hovering near the goal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct DenseReward {
    /// Weight of the distance term, w_d.
    pub distance_weight: f64,
    /// The distance d₀ at which that term reaches tanh(1) = 0.76 of its weight, in m. EST: 1 cm,
    /// four clearances: the term still tells millimetres apart near the goal.
    pub distance_scale_m: f64,
    /// Weight of the misalignment term, w_a.
    pub alignment_weight: f64,
    /// The misalignment θ₀ at which that term reaches 0.76 of its weight, in degrees. EST: 10°.
    pub alignment_scale_deg: f64,
    /// Weight of the force term, w_f.
    pub force_weight: f64,
    /// The force F₀ below which contact costs nothing, and the scale of the cost above it, in N.
    /// EST: 20 N, a firm push well below the protective stop.
    pub force_threshold_n: f64,
    /// Added on the step that succeeds. EST: 50, a quarter of what the worst 200-step episode
    /// costs (w_d + w_a + w_f = 2 per step).
    pub success_bonus: f64,
}

impl Default for DenseReward {
    fn default() -> Self {
        Self {
            distance_weight: 1.0,
            distance_scale_m: 0.01,
            alignment_weight: 0.5,
            alignment_scale_deg: 10.0,
            force_weight: 0.5,
            force_threshold_n: 20.0,
            success_bonus: 50.0,
        }
    }
}

impl DenseReward {
    /// The worst cost of one step, `w_d + w_a + w_f`.
    pub fn max_cost(&self) -> f64 {
        self.distance_weight + self.alignment_weight + self.force_weight
    }

    /// The cost of a step at distance `d_m`, misalignment `theta_rad` and peak force `force_n`.
    pub fn cost(&self, d_m: f64, theta_rad: f64, force_n: f64) -> f64 {
        let over = (force_n - self.force_threshold_n).max(0.0) / self.force_threshold_n;
        self.distance_weight * (d_m / self.distance_scale_m).tanh()
            + self.alignment_weight * (theta_rad / self.alignment_scale_deg.to_radians()).tanh()
            + self.force_weight * over.tanh()
    }
}

/// The control loop: rate, action scale, time limit, observation, reward and stop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ControlSettings {
    /// Policy steps per second of simulated time; the physics rate must be a whole multiple
    /// of it. EST: 20 Hz, ManiSkill's and robosuite's rate.
    pub control_hz: f64,
    /// Simulated seconds before `truncated`. SRC: 10 s, the (Factory's) episode length.
    pub time_limit_s: f64,
    /// The TCP's largest translation per control step along each of its axes (action ±1), in m.
    /// EST: 2 cm, so that the paper's Pick-Up primitive (0.2 m/s on average, 0.375 m/s at the
    /// peak of a minimum-jerk segment) fits in one step at 20 Hz.
    pub max_step_m: f64,
    /// The TCP's largest rotation per control step about each of its axes (action ±1), in
    /// degrees. EST: 6°, so that the primitives' rotations (60 °/s on average, 113 °/s at the
    /// peak) fit at 20 Hz.
    pub max_step_deg: f64,
    /// What the observation holds.
    pub obs_mode: ObsMode,
    /// How steps are rewarded.
    pub reward_mode: RewardMode,
    /// The dense reward's terms (with `reward_mode = "dense"`).
    pub dense: DenseReward,
    /// The per-step jitter of the perceived poses.
    pub jitter: Jitter,
    /// The wrist sensor's noise.
    pub ft_noise: FtNoise,
    /// The arm halts, and the episode ends as a failure (`stopped`), when a contact force of the
    /// task exceeds this. SRC: 150 N (paper §3.4, the presets' protective stop).
    pub protective_stop_n: f64,
    /// How long the success conditions must hold before the episode succeeds, in s. EST: 0.2 s,
    /// the one-step Pick-Up's hold before its evaluation (a bottle that is slipping falls out
    /// within it).
    pub success_hold_s: f64,
    /// The spread of the start pose around the primitive's start. EST: 5 mm and 2°: the
    /// Pick-Up's prongs start 5.6 mm from the neck, so a wider spread would start them in it.
    pub start_pose: StartPoseSpread,
}

impl Default for ControlSettings {
    fn default() -> Self {
        Self {
            control_hz: 20.0,
            time_limit_s: 10.0,
            max_step_m: 0.02,
            max_step_deg: 6.0,
            obs_mode: ObsMode::State,
            reward_mode: RewardMode::Sparse,
            dense: DenseReward::default(),
            jitter: Jitter::default(),
            ft_noise: FtNoise::default(),
            protective_stop_n: 150.0,
            success_hold_s: 0.2,
            start_pose: StartPoseSpread {
                position_range_m: 0.005,
                yaw_range_deg: 2.0,
            },
        }
    }
}

impl ControlSettings {
    /// Checks every field; `dt_s` is the physics step.
    pub fn validate(&self, dt_s: f64) -> Result<()> {
        check_positive("control.control_hz", self.control_hz, 1.0 / dt_s)?;
        let ratio = 1.0 / (self.control_hz * dt_s);
        if (ratio - ratio.round()).abs() > 1e-9 * ratio {
            return Err(config_error(
                "control.control_hz",
                self.control_hz,
                format!(
                    "must divide the physics rate 1/scene.physics.dt_s = {} Hz into whole steps",
                    1.0 / dt_s
                ),
            ));
        }
        check_positive("control.time_limit_s", self.time_limit_s, 600.0)?;
        check_positive("control.max_step_m", self.max_step_m, 0.1)?;
        check_positive("control.max_step_deg", self.max_step_deg, 45.0)?;
        let d = &self.dense;
        for (field, value) in [
            ("control.dense.distance_weight", d.distance_weight),
            ("control.dense.alignment_weight", d.alignment_weight),
            ("control.dense.force_weight", d.force_weight),
            ("control.dense.success_bonus", d.success_bonus),
        ] {
            check_range(field, value, 0.0, 1e4)?;
        }
        check_positive("control.dense.force_threshold_n", d.force_threshold_n, 1e4)?;
        check_positive("control.dense.distance_scale_m", d.distance_scale_m, 1.0)?;
        check_positive("control.dense.alignment_scale_deg", d.alignment_scale_deg, 180.0)?;
        check_range(
            "control.jitter.position_sigma_m",
            self.jitter.position_sigma_m,
            0.0,
            0.05,
        )?;
        check_range(
            "control.jitter.rotation_sigma_deg",
            self.jitter.rotation_sigma_deg,
            0.0,
            20.0,
        )?;
        check_range(
            "control.ft_noise.force_sigma_n",
            self.ft_noise.force_sigma_n,
            0.0,
            100.0,
        )?;
        check_range(
            "control.ft_noise.torque_sigma_nm",
            self.ft_noise.torque_sigma_nm,
            0.0,
            10.0,
        )?;
        check_positive("control.protective_stop_n", self.protective_stop_n, 1e4)?;
        check_range("control.success_hold_s", self.success_hold_s, 0.0, self.time_limit_s)?;
        self.start_pose.validate("control.start_pose")
    }

    /// Physics steps per control step.
    pub fn physics_steps_per_control(&self, dt_s: f64) -> u32 {
        (1.0 / (self.control_hz * dt_s)).round() as u32
    }
}

/// A control environment's configuration: the one-step task's (`C`, its tables at the top
/// level, as in the one-step environment's TOML) and the `[control]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlConfig<C> {
    /// The scene, noise, motion and success thresholds of the task.
    pub task: C,
    /// The control loop.
    pub control: ControlSettings,
}

impl<C: Default> Default for ControlConfig<C> {
    fn default() -> Self {
        Self {
            task: C::default(),
            control: ControlSettings::default(),
        }
    }
}

impl<C: Serialize + DeserializeOwned> ControlConfig<C> {
    /// Parses a (partial) TOML document: `[control]` for the loop, every other table the task's
    /// (unknown fields are errors in both).
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let mut table: Table = toml::from_str(text).map_err(parse_error)?;
        let control = match table.remove("control") {
            Some(v) => v.try_into().map_err(|e| parse_error(format!("control: {e}")))?,
            None => ControlSettings::default(),
        };
        let task = table.try_into().map_err(parse_error)?;
        Ok(Self { task, control })
    }

    /// The whole configuration as one TOML document.
    pub fn to_toml_string(&self) -> Result<String> {
        let mut table = Table::try_from(&self.task).map_err(parse_error)?;
        table.insert(
            "control".into(),
            toml::Value::Table(Table::try_from(self.control).map_err(parse_error)?),
        );
        toml::to_string(&table).map_err(parse_error)
    }

    /// `text` merged over `base` (tables key by key), parsed.
    pub fn from_toml_str_over(text: &str, base: &Self) -> Result<Self> {
        let mut merged: Table = base.to_toml_string()?.parse().map_err(parse_error)?;
        let over: Table = toml::from_str(text).map_err(parse_error)?;
        merge_tables(&mut merged, over);
        Self::from_toml_str(&toml::to_string(&merged).map_err(parse_error)?)
    }
}

impl<C> ControlConfig<C> {
    /// `task` with the default control loop.
    pub fn with_task(task: C) -> Self {
        Self {
            task,
            control: ControlSettings::default(),
        }
    }
}

fn parse_error(e: impl std::fmt::Display) -> EnvError {
    EnvError::ConfigParse(e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PegInHoleConfig;

    #[test]
    fn the_control_table_splits_from_the_tasks_and_round_trips() {
        let cfg = ControlConfig::<PegInHoleConfig>::from_toml_str(
            "[control]\ncontrol_hz = 40.0\nobs_mode = 'state+ft'\n[noise]\nmodel = 'none'\n",
        )
        .unwrap();
        assert_eq!(cfg.control.control_hz, 40.0);
        assert_eq!(cfg.control.obs_mode, ObsMode::StateFt);
        assert_eq!(cfg.task.noise.model, crate::NoiseModel::None);
        let back = ControlConfig::<PegInHoleConfig>::from_toml_str(&cfg.to_toml_string().unwrap()).unwrap();
        assert_eq!(back, cfg);
    }

    #[test]
    fn unknown_fields_of_either_part_are_errors_naming_them() {
        let e = ControlConfig::<PegInHoleConfig>::from_toml_str("[control]\nrate = 3\n").unwrap_err();
        assert!(e.to_string().contains("rate"), "{e}");
        let e = ControlConfig::<PegInHoleConfig>::from_toml_str("[noize]\n").unwrap_err();
        assert!(e.to_string().contains("noize"), "{e}");
    }

    #[test]
    fn a_control_rate_that_does_not_divide_the_physics_rate_is_refused() {
        let s = ControlSettings {
            control_hz: 7.0,
            ..ControlSettings::default()
        };
        let e = s.validate(1.0 / 240.0).unwrap_err().to_string();
        assert!(e.contains("control.control_hz") && e.contains("240"), "{e}");
        assert_eq!(ControlSettings::default().physics_steps_per_control(1.0 / 240.0), 12);
    }
}
