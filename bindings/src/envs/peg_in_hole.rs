//! Peg-in-Hole: its name, its constructor and its infos as flat records.

use bottlegym_env::peg_in_hole::PegInHolePerception;
use bottlegym_env::{EnvError, PegInHole, PegInHoleConfig, PegInHoleInfo, Preset};

use super::{BindableEnv, to_toml};
use crate::info::{Info, ToInfo};

impl BindableEnv for PegInHole {
    fn from_toml(text: &str) -> Result<Self, EnvError> {
        PegInHole::new(PegInHoleConfig::from_toml_str(text)?)
    }

    fn config_toml(&self) -> Result<String, EnvError> {
        to_toml(self.config())
    }

    fn preset_config_toml(preset: Preset) -> Result<String, EnvError> {
        to_toml(&PegInHoleConfig::preset(preset))
    }
}

/// The reset info: the episode's seed and its true and perceived poses.
impl ToInfo for PegInHolePerception {
    fn write_info(&self, info: &mut Info) {
        info.uint("seed", self.seed)
            .pose("true_hole", &self.true_hole)
            .pose("perceived_hole", &self.perceived_hole)
            .pose("true_bottle_in_gripper", &self.true_bottle_in_gripper)
            .pose("perceived_bottle_in_gripper", &self.perceived_bottle_in_gripper)
            .pose("gripper_start", &self.gripper_start);
    }
}

/// The step info: the physical action, the outcome, then the reset info's poses.
impl ToInfo for PegInHoleInfo {
    fn write_info(&self, info: &mut Info) {
        let o = &self.outcome;
        info.vector("params", &self.action)
            .bool("success", o.success)
            .float("max_force_n", o.max_force_n)
            .float("max_force_uncapped_n", o.max_force_uncapped_n)
            .float("crate_displacement_m", o.crate_displacement_m)
            .float("crate_rotation_rad", o.crate_rotation_rad)
            .bool("diverged", o.diverged)
            .bool("stopped", o.stopped)
            .float("bottle_depth_m", o.bottle_depth_m)
            .float("bottle_lateral_m", o.bottle_lateral_m)
            .float("bottle_tilt_rad", o.bottle_tilt_rad)
            .int("physics_steps", i64::from(o.steps));
        self.perception.write_info(info);
    }
}
