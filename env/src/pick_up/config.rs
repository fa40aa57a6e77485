//! The Pick-Up configuration: noise, motion, outcome thresholds, reward and action bounds, with
//! their accepted ranges.

use serde::{Deserialize, Serialize};

use crate::error::{Result, check_positive, check_range, config_error};
use crate::noise::{FrameNoise, NoiseModel};
use crate::scene_config::SceneConfig;
use crate::servo::ServoConfig;
use crate::start_pose::StartPoseSpread;
use crate::trajectory::check_motion_timing;

/// Everything that defines a Pick-Up environment. Partial TOML is accepted; unknown fields are
/// errors.
///
/// `Default` is the `v0` scene (the base every preset is built over); Python's classes, the
/// `-v1` ids and the CLI default to the `paper` preset: `PickUpConfig::preset(Preset::Paper)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PickUpConfig {
    /// The scene (the crate is not part of it).
    pub scene: SceneConfig,
    /// Perception noise.
    pub noise: PickUpNoise,
    /// Geometry and timing of the four phases.
    pub motion: PickUpMotion,
    /// Thresholds of the outcome.
    pub outcome: PickUpOutcomeThresholds,
    /// Reward shaping.
    pub reward: PickUpReward,
    /// The bounds of the action space.
    pub action_bounds: PickUpBounds,
    /// How far the gripper's start pose varies between episodes, around the pose 0.1 m from the
    /// nominal neck on the approach side.
    pub start_pose: StartPoseSpread,
    /// End an episode's simulation once its failure is settled (default `true`): the rest of the
    /// path keeps the fork clear of everything the bottle could reach, and the bottle has too
    /// little energy left to change the verdict (see [`PickUpTask::simulate`](super::PickUpTask::simulate)). Most failures are
    /// settled early in the circular motion, which saves a sweep much of its cost; the outcome is
    /// the one the whole path gives (`outcome_check` compares both on thousands of episodes).
    /// `false` always simulates the whole path.
    pub early_stop: bool,
    /// The arm that carries the TCP (`[robot]`): `model = "none"` (default) moves the TCP
    /// freely along the path, `"ur5"` executes it with the paper's UR5 (see [`crate::robot`]).
    pub robot: crate::robot::RobotConfig,
}

impl Default for PickUpConfig {
    fn default() -> Self {
        Self {
            scene: SceneConfig::default(),
            noise: PickUpNoise::default(),
            motion: PickUpMotion::default(),
            outcome: PickUpOutcomeThresholds::default(),
            reward: PickUpReward::default(),
            action_bounds: PickUpBounds::default(),
            start_pose: StartPoseSpread::default(),
            early_stop: true,
            robot: crate::robot::RobotConfig::default(),
        }
    }
}

crate::param_env::task_config_checks!(PickUpConfig);

impl PickUpConfig {
    /// Checks the task's own fields, the scene already checked.
    fn validate_own(&self) -> Result<()> {
        if self.scene.compliance.model != crate::scene_config::ArmModel::Rigid {
            // Refused rather than ignored: the Pick-Up's fork is rigid on the arm.
            return Err(config_error(
                "scene.compliance.model",
                "spring",
                "must be \"rigid\": Pick-Up's fork is rigid on the arm (the compliant arm is Peg-in-Hole's)",
            ));
        }
        self.noise.gripper.validate("noise.gripper")?;
        self.noise.bottle.validate("noise.bottle")?;
        self.noise.servo.validate("noise.servo")?;
        let m = &self.motion;
        let b = &self.scene.bottle;
        if !(m.neck_plane_height_m.is_finite()
            && m.neck_plane_height_m > b.shoulder_top_m
            && m.neck_plane_height_m < b.height_m)
        {
            return Err(config_error(
                "motion.neck_plane_height_m",
                m.neck_plane_height_m,
                format!("must lie on the neck, in ({}, {})", b.shoulder_top_m, b.height_m),
            ));
        }
        check_positive("motion.approach_distance_m", m.approach_distance_m, 0.5)?;
        check_range("motion.circular_lift_m", m.circular_lift_m, 0.0, 1.0)?;
        check_range("motion.final_lift_m", m.final_lift_m, 0.0, 1.0)?;
        check_motion_timing(m.speed_m_per_s, m.angular_speed_deg_per_s, m.min_phase_s, m.settle_s)?;
        let o = &self.outcome;
        check_positive("outcome.min_lift_m", o.min_lift_m, 1.0)?;
        check_positive("outcome.lifted_threshold_m", o.lifted_threshold_m, o.min_lift_m)?;
        check_positive("outcome.tipped_tilt_deg", o.tipped_tilt_deg, 90.0)?;
        check_positive("outcome.pushed_distance_m", o.pushed_distance_m, 1.0)?;
        self.reward.validate()?;
        self.action_bounds.validate()?;
        Ok(())
    }
}

/// Perception noise of the Pick-Up action (paper §3.3): positions only, rotations are not
/// perturbed because the action uses a predefined rotation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PickUpNoise {
    /// The noise model.
    pub model: NoiseModel,
    /// Error of the gripper's TCP (the true TCP is the commanded one moved by it). SRC: 2 mm.
    pub gripper: FrameNoise,
    /// Error of the perceived bottle frame. SRC: 2 mm.
    pub bottle: FrameNoise,
    /// The visual servo of `model = "servo"` (on the bottle's and the gripper's ALVAR markers).
    pub servo: ServoConfig,
}

impl Default for PickUpNoise {
    fn default() -> Self {
        let two_mm = FrameNoise {
            position_sigma_m: 0.002,
            rotation_sigma_deg: 0.0,
            fixed_error: [0.0; 6],
        };
        Self {
            model: NoiseModel::Paper,
            gripper: two_mm,
            bottle: two_mm,
            servo: ServoConfig::default(),
        }
    }
}

crate::noise::noise_table_none!(PickUpNoise);

/// Geometry and timing of the four phases.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PickUpMotion {
    /// Height of the neck plane above the bottle's bottom, which Hpu is measured from. EST: 7 mm
    /// below the crown bead, where the neck has narrowed to 24.8 mm, so that Hpu = 0 puts the
    /// prongs on the narrow neck and a lift catches the bead.
    pub neck_plane_height_m: f64,
    /// Horizontal distance of the TCP from the neck axis in the initial position. SRC: 0.05 m.
    pub approach_distance_m: f64,
    /// Lift of the circular motion. SRC: 0.2 m.
    pub circular_lift_m: f64,
    /// Lift of the second linear motion. SRC: 0.1 m.
    pub final_lift_m: f64,
    /// Average linear speed. EST.
    /// Accepted: [`MIN_SPEED_M_PER_S`](crate::trajectory::MIN_SPEED_M_PER_S), 5 m/s.
    pub speed_m_per_s: f64,
    /// Average angular speed. EST.
    /// Accepted: [`MIN_ANGULAR_SPEED_DEG_PER_S`](crate::trajectory::MIN_ANGULAR_SPEED_DEG_PER_S), 1000 °/s.
    pub angular_speed_deg_per_s: f64,
    /// Shortest phase duration.
    pub min_phase_s: f64,
    /// Hold after phase 4 before the evaluation, so a slipping bottle has time to fall.
    pub settle_s: f64,
}

impl Default for PickUpMotion {
    fn default() -> Self {
        Self {
            neck_plane_height_m: 0.199,
            approach_distance_m: 0.05,
            circular_lift_m: 0.2,
            final_lift_m: 0.1,
            speed_m_per_s: 0.2,
            angular_speed_deg_per_s: 60.0,
            min_phase_s: 0.05,
            settle_s: 0.2,
        }
    }
}

/// Thresholds that classify the outcome.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PickUpOutcomeThresholds {
    /// Least height of the bottle's lowest point above the table at the end for a success (the
    /// planned lift is 0.3 m).
    pub min_lift_m: f64,
    /// Height of the lowest point above which the bottle counts as having been lifted (for
    /// `slipped`).
    pub lifted_threshold_m: f64,
    /// Tilt above which a bottle on the table counts as tipped over.
    pub tipped_tilt_deg: f64,
    /// Horizontal displacement above which a standing bottle counts as pushed away.
    pub pushed_distance_m: f64,
}

impl Default for PickUpOutcomeThresholds {
    fn default() -> Self {
        Self {
            min_lift_m: 0.15,
            lifted_threshold_m: 0.02,
            tipped_tilt_deg: 30.0,
            pushed_distance_m: 0.005,
        }
    }
}

/// Reward shaping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PickUpReward {
    /// Reward the grasp score G instead of success.
    pub use_grasp_score: bool,
    /// The distance scale d₀ of G's position term `max(0, 1 − d / d₀)`. EST: the paper says only
    /// "the more alignment ... between the two frames, the higher the score" (§3.2), and names
    /// neither a distance nor a weight. Absent: the fork's `scene.fork.prong_length_m` (v0,
    /// `paper`, `robot`). Accepted: (0, 0.2] m.
    pub grasp_score_length_m: Option<f64>,
    /// The angle scale θ₀ of G's rotation term `max(0, 1 − θ / θ₀)`, in degrees. EST, as
    /// `grasp_score_length_m`. Absent: 45°. Accepted: (0, 90].
    pub grasp_score_angle_deg: Option<f64>,
}

impl PickUpReward {
    /// G's distance scale d₀ for a fork with prongs `prong_length_m` long.
    pub fn grasp_length_m(&self, prong_length_m: f64) -> f64 {
        self.grasp_score_length_m.unwrap_or(prong_length_m)
    }

    /// G's angle scale θ₀, in radians.
    pub fn grasp_angle_rad(&self) -> f64 {
        self.grasp_score_angle_deg.unwrap_or(45.0).to_radians()
    }

    fn validate(&self) -> Result<()> {
        if let Some(d) = self.grasp_score_length_m {
            check_positive("reward.grasp_score_length_m", d, 0.2)?;
        }
        if let Some(a) = self.grasp_score_angle_deg {
            check_positive("reward.grasp_score_angle_deg", a, 90.0)?;
        }
        Ok(())
    }
}

/// Bounds of the action space (defaults: the paper's ranges, §3.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PickUpBounds {
    /// Bounds of Hpu.
    pub h_pu_m: [f64; 2],
    /// Bounds of Xpu.
    pub x_pu_m: [f64; 2],
    /// Bounds of Φpu, in degrees.
    pub phi_pu_deg: [f64; 2],
}

impl Default for PickUpBounds {
    fn default() -> Self {
        Self {
            h_pu_m: [-0.02, 0.02],
            x_pu_m: [-0.06, 0.0],
            phi_pu_deg: [-45.0, 45.0],
        }
    }
}

impl PickUpBounds {
    fn validate(&self) -> Result<()> {
        for (name, [lo, hi], limit) in [
            ("action_bounds.h_pu_m", self.h_pu_m, 0.1),
            ("action_bounds.x_pu_m", self.x_pu_m, 0.1),
            ("action_bounds.phi_pu_deg", self.phi_pu_deg, 90.0),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo < hi && lo >= -limit && hi <= limit) {
                return Err(config_error(
                    name,
                    format!("[{lo}, {hi}]"),
                    format!("must be [lo, hi] with -{limit} <= lo < hi <= {limit}"),
                ));
            }
        }
        Ok(())
    }
}
