//! Pick-Up: its name, its constructor and its infos as flat records.

use bottlegym_env::pick_up::PickUpPerception;
use bottlegym_env::{EnvError, PickUp, PickUpConfig, PickUpInfo, Preset};

use super::{BindableEnv, to_toml};
use crate::info::{Info, ToInfo};

impl BindableEnv for PickUp {
    fn from_toml(text: &str) -> Result<Self, EnvError> {
        PickUp::new(PickUpConfig::from_toml_str(text)?)
    }

    fn config_toml(&self) -> Result<String, EnvError> {
        to_toml(self.config())
    }

    fn preset_config_toml(preset: Preset) -> Result<String, EnvError> {
        to_toml(&PickUpConfig::preset(preset))
    }
}

/// The reset info: the episode's seed and its true and perceived poses.
impl ToInfo for PickUpPerception {
    fn write_info(&self, info: &mut Info) {
        info.uint("seed", self.seed)
            .pose("true_bottle", &self.true_bottle)
            .pose("perceived_bottle", &self.perceived_bottle)
            .pose("gripper_error", &self.gripper_error)
            .pose("gripper_start", &self.gripper_start);
    }
}

/// The step info: the physical action, the outcome, then the reset info's poses.
impl ToInfo for PickUpInfo {
    fn write_info(&self, info: &mut Info) {
        let o = &self.outcome;
        info.vector("params", &self.action)
            .bool("success", o.success)
            .float("grasp_score", o.grasp_score)
            .text("failure_cause", o.failure.as_str())
            .bool("diverged", o.diverged)
            .float("bottle_lift_m", o.bottle_lift_m)
            .float("max_lift_m", o.max_lift_m)
            .float("bottle_tilt_rad", o.bottle_tilt_rad)
            .float("bottle_displacement_m", o.bottle_displacement_m)
            .int("physics_steps", i64::from(o.steps));
        self.perception.write_info(info);
    }
}
