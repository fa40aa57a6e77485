//! The Peg-in-Hole configuration: noise, motion, success thresholds and reward, with their
//! accepted ranges.

use serde::{Deserialize, Serialize};

use crate::error::{Result, check_positive, check_range, config_error};
use crate::math::{Iso, Vec3};
use crate::noise::{FrameNoise, NoiseModel};
use crate::scene_config::GraspModel;
use crate::scene_config::SceneConfig;
use crate::servo::ServoConfig;
use crate::start_pose::StartPoseSpread;
use crate::trajectory::check_motion_timing;

/// Bounds of Xpih in metres (paper §3.3).
pub const X_PIH_RANGE_M: [f64; 2] = [-0.03, 0.03];
/// Bounds of Φpih in radians (±45°, paper §3.3).
pub const PHI_PIH_RANGE_RAD: [f64; 2] = [-std::f64::consts::FRAC_PI_4, std::f64::consts::FRAC_PI_4];

/// Everything that defines a Peg-in-Hole environment. Partial TOML is accepted; unknown fields are
/// errors.
///
/// `Default` is the `v0` scene (the base every preset is built over); Python's classes, the
/// `-v1` ids and the CLI default to the `paper` preset: `PegInHoleConfig::preset(Preset::Paper)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PegInHoleConfig {
    /// The scene.
    pub scene: SceneConfig,
    /// Perception noise.
    pub noise: PegInHoleNoise,
    /// Timing and geometry of the four phases.
    pub motion: PegInHoleMotion,
    /// What counts as an insertion.
    pub success: PegInHoleSuccess,
    /// Reward shaping.
    pub reward: PegInHoleReward,
    /// How far the gripper's start pose varies between episodes, around the pose where an
    /// upright bottle would hang `approach_height_m` above the nominal hole.
    pub start_pose: StartPoseSpread,
    /// The arm that carries the TCP (`[robot]`): `model = "none"` (default) moves the TCP
    /// freely along the path, `"ur5"` executes it with the paper's UR5 (see [`crate::robot`]).
    pub robot: crate::robot::RobotConfig,
}

crate::param_env::task_config_checks!(PegInHoleConfig);

impl PegInHoleConfig {
    /// Checks the task's own fields, the scene already checked.
    fn validate_own(&self) -> Result<()> {
        self.noise.hole.validate("noise.hole")?;
        self.noise.bottle.validate("noise.bottle")?;
        self.noise.servo.validate("noise.servo")?;
        if let HoleErrorFrame::LeverM(lever) = self.noise.hole_error_frame {
            check_range("noise.hole_error_frame.lever_m", lever, 0.0, MAX_HOLE_ERROR_LEVER_M)?;
        }
        let m = &self.motion;
        check_range("motion.approach_height_m", m.approach_height_m, 0.0, 0.3)?;
        let divider = self.scene.deposit_crate.divider_height_m;
        if !(m.insertion_stroke_m.is_finite() && (0.0..=divider).contains(&m.insertion_stroke_m)) {
            return Err(config_error(
                "motion.insertion_stroke_m",
                m.insertion_stroke_m,
                format!("must be in [0, scene.deposit_crate.divider_height_m = {divider}]"),
            ));
        }
        if let Some(offset) = m.hole_plane_offset_m {
            check_range("motion.hole_plane_offset_m", offset, -0.03, 0.03)?;
        }
        if let Some(yaw) = m.fork_yaw_deg {
            check_range("motion.fork_yaw_deg", yaw, -180.0, 180.0)?;
        }
        if let Some(depth) = m.insertion_end_depth_m
            && !(depth.is_finite() && depth > 0.0 && depth <= divider)
        {
            return Err(config_error(
                "motion.insertion_end_depth_m",
                depth,
                format!("must be in (0, scene.deposit_crate.divider_height_m = {divider}]"),
            ));
        }
        check_motion_timing(m.speed_m_per_s, m.angular_speed_deg_per_s, m.min_phase_s, m.settle_s)?;
        if let Some(stop) = m.protective_stop_n {
            check_positive("motion.protective_stop_n", stop, 1e4)?;
        }
        if let Some(tilt) = m.release_tilt_deg {
            check_positive("motion.release_tilt_deg", tilt, 60.0)?;
            if self.scene.grasp.model != GraspModel::Fork {
                return Err(config_error(
                    "motion.release_tilt_deg",
                    tilt,
                    "needs scene.grasp.model = \"fork\" (a joint grasp has no fingers to open)",
                ));
            }
        }
        let s = &self.success;
        check_range("success.min_depth_m", s.min_depth_m, 0.0, 0.5)?;
        if !(s.max_depth_m.is_finite() && s.max_depth_m > s.min_depth_m && s.max_depth_m <= 0.5) {
            return Err(config_error(
                "success.max_depth_m",
                s.max_depth_m,
                format!("must be in (success.min_depth_m = {}, 0.5]", s.min_depth_m),
            ));
        }
        if let Some(depth) = m.insertion_end_depth_m
            && depth >= s.max_depth_m
        {
            return Err(config_error(
                "motion.insertion_end_depth_m",
                depth,
                format!(
                    "must be below success.max_depth_m = {} (deeper always fails)",
                    s.max_depth_m
                ),
            ));
        }
        check_positive("success.max_lateral_m", s.max_lateral_m, 0.1)?;
        check_positive("success.max_tilt_deg", s.max_tilt_deg, 90.0)?;
        check_positive("reward.force_cap_n", self.reward.force_cap_n, 1e5)?;
        check_range("reward.force_penalty", self.reward.force_penalty, 0.0, 100.0)?;
        Ok(())
    }
}

/// Perception noise of the Peg-in-Hole action (paper §3.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PegInHoleNoise {
    /// The noise model.
    pub model: NoiseModel,
    /// Error of the perceived crate-hole frame. SRC: 3.5 mm and 3°.
    pub hole: FrameNoise,
    /// Error of the perceived bottle-in-gripper frame. SRC: 1 mm and 0.5°.
    pub bottle: FrameNoise,
    /// Which frame the hole's error perturbs: the hole frame itself (v0), or the crate's frame,
    /// which carries the hole (see [`HoleErrorFrame`]).
    pub hole_error_frame: HoleErrorFrame,
    /// The visual servo of `model = "servo"` (on the crate's and the end effector's ArUco
    /// markers).
    pub servo: ServoConfig,
}

/// The frame whose perceived pose the hole's [`FrameNoise`] perturbs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum HoleErrorFrame {
    /// The hole frame: a rotation error turns the hole about its own centre and moves it nowhere
    /// (v0).
    #[default]
    Hole,
    /// The crate's frame (the centre of its underside): the marker the robot tracks is on the
    /// crate, and the hole is found from it, so a rotation error also moves the hole by the lever
    /// from the crate's origin to the hole (0.13 m for the default crate and cell: 0.8° moves
    /// the hole by 1.8 mm).
    Crate,
    /// A pivot this many metres from the hole on the line from the hole to the crate's origin
    /// (TOML `hole_error_frame = { lever_m = 0.18 }`): a marker at another place than the crate's
    /// origin. A rotation error θ moves the hole by 2·lever·sin(θ/2); `lever_m = 0` is [`Hole`],
    /// the crate's lever (0.13 m by default) is [`Crate`]. Accepted: [0,
    /// [`MAX_HOLE_ERROR_LEVER_M`]] m.
    ///
    /// [`Hole`]: HoleErrorFrame::Hole
    /// [`Crate`]: HoleErrorFrame::Crate
    LeverM(f64),
}

/// The longest lever [`HoleErrorFrame::LeverM`] accepts: §3.3's 2.5 mm / 0.8° pair needs
/// 0.18 m, and a marker anywhere on a crate of the default size lies within 0.3 m of its hole.
pub const MAX_HOLE_ERROR_LEVER_M: f64 = 0.3;

impl Default for PegInHoleNoise {
    fn default() -> Self {
        Self {
            model: NoiseModel::Paper,
            hole: FrameNoise {
                position_sigma_m: 0.0035,
                rotation_sigma_deg: 3.0,
                fixed_error: [0.0; 6],
            },
            bottle: FrameNoise {
                position_sigma_m: 0.001,
                rotation_sigma_deg: 0.5,
                fixed_error: [0.0; 6],
            },
            hole_error_frame: HoleErrorFrame::Hole,
            servo: ServoConfig::default(),
        }
    }
}

crate::noise::noise_table_none!(PegInHoleNoise);

/// Geometry and timing of the four phases.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PegInHoleMotion {
    /// Height of the bottom centre above the hole plane in the initial position. SRC: 0.05 m.
    pub approach_height_m: f64,
    /// Length of the second linear motion (phase 4), straight down from where the rotation ended.
    /// EST: the paper gives no length; a fixed stroke means a bottle that starts its descent too
    /// high does not get into the hole before the robot lets go, which bounds Xpih from above as in
    /// the paper's success map.
    pub insertion_stroke_m: f64,
    /// The other reading of the second linear motion's end: when set, the motion ends with the
    /// bottom centre this far below the (perceived) hole plane whatever Xpih was, instead of a
    /// fixed `insertion_stroke_m` below where the rotation ended; a bottle already deeper than
    /// this goes no further. EST: the paper says only "the bottle is moved linearly down the
    /// hole" (§3.2). Off when absent (v0, `paper`, `robot`). Accepted: (0,
    /// `scene.deposit_crate.divider_height_m`].
    pub insertion_end_depth_m: Option<f64>,
    /// Height of the plane Xpih and the initial 0.05 m are measured from (the hole frame's
    /// origin) above the dividers' top, along the perceived hole's z. EST: the paper draws the
    /// hole frame at the hole (Fig. 5, 7b) without a dimension; a model's frame may sit on a
    /// chamfer, a bead or a rim instead of the divider's edge. It shifts the plan, not the cell:
    /// `insertion_end_depth_m` and the success rule stay below the dividers' top. Absent: 0 (v0,
    /// `paper`, `robot`). Accepted: [-0.03, 0.03] m.
    pub hole_plane_offset_m: Option<f64>,
    /// The gripper's turn about the bottle's axis in the hole frame, which sets the side the
    /// fork's open side faces: absent or 0 faces the hole's −x (v0, `paper`, `robot`), 180 its
    /// +x, 90 its +y (right-hand about the bottle's axis). EST: §3.2 names no direction for the
    /// fingers and Fig. 6 draws the bottle, not them. The bottle is a solid of revolution, so
    /// only the gripper and its fingers turn; the tilt Φpih stays about the hole's y. Accepted:
    /// [-180, 180] °.
    pub fork_yaw_deg: Option<f64>,
    /// Average linear speed of the motions. EST: a careful robot arm.
    /// Accepted: [`MIN_SPEED_M_PER_S`](crate::trajectory::MIN_SPEED_M_PER_S), 5 m/s.
    pub speed_m_per_s: f64,
    /// Average angular speed of the rotation. EST.
    /// Accepted: [`MIN_ANGULAR_SPEED_DEG_PER_S`](crate::trajectory::MIN_ANGULAR_SPEED_DEG_PER_S), 1000 °/s.
    pub angular_speed_deg_per_s: f64,
    /// Shortest phase duration.
    pub min_phase_s: f64,
    /// Hold after phase 4 before the evaluation, so the bottle and crate come to rest (only with
    /// `success.moment = "after_settle"`).
    pub settle_s: f64,
    /// A protective stop: the arm halts, and the action fails, as soon as the bottle-crate contact
    /// force exceeds this (one reading of the paper's "the maximum allowed force is limited to
    /// 150N", §3.4; the other is a cap on the recorded force, `reward.force_cap_n`). Off when
    /// absent (v0).
    pub protective_stop_n: Option<f64>,
    /// The release (only with the `fork` grasp): after the second linear motion the fingers open,
    /// the gripper turns its prongs' tips down by this angle about the TCP and draws back along
    /// its x until the neck has left the slot, and the bottle drops into the cell ("a simple tilt
    /// of the gripper would cause the bottle to slide from in-between the fingers into the hole",
    /// §3.2); then the hold of `settle_s` and the evaluation, with the cell's floor as the depth's
    /// upper bound. Neither the drop's contact force nor the protective stop counts after the
    /// fingers open. Off when absent (the robot keeps the bottle in the fingers).
    pub release_tilt_deg: Option<f64>,
}

impl PegInHoleMotion {
    /// The hole frame's plane above the dividers' top (`hole_plane_offset_m`, 0 when absent).
    pub fn hole_plane_m(&self) -> f64 {
        self.hole_plane_offset_m.unwrap_or(0.0)
    }

    /// The bottom centre's height above the dividers' top in the initial position: the approach
    /// is measured from the hole frame's plane.
    pub fn start_height_m(&self) -> f64 {
        self.approach_height_m + self.hole_plane_m()
    }

    /// The gripper's turn about the bottle's axis (`fork_yaw_deg`), when it is turned.
    pub fn fork_turn(&self) -> Option<Iso> {
        self.fork_yaw_deg
            .map(|yaw| Iso::rotation(Vec3::new(0.0, 0.0, yaw.to_radians())))
    }
}

impl Default for PegInHoleMotion {
    fn default() -> Self {
        Self {
            approach_height_m: 0.05,
            insertion_stroke_m: 0.025,
            insertion_end_depth_m: None,
            hole_plane_offset_m: None,
            fork_yaw_deg: None,
            speed_m_per_s: 0.1,
            angular_speed_deg_per_s: 60.0,
            min_phase_s: 0.05,
            settle_s: 0.1,
            protective_stop_n: None,
            release_tilt_deg: None,
        }
    }
}

/// The success thresholds, bounded on both sides.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PegInHoleSuccess {
    /// Least depth of the bottom centre below the hole plane: deep enough that releasing the
    /// bottle drops it in. EST: 15 mm, three times the heel radius: the cylindrical body, not only
    /// its rounded heel, is inside the cell.
    pub min_depth_m: f64,
    /// Greatest depth: 65 mm, 10 mm beyond the deepest planned end (the 25 mm stroke from
    /// Xpih = −30 mm: 55 mm); a bottle deeper than that slipped through the grasp.
    pub max_depth_m: f64,
    /// Largest distance of the bottom centre from the hole axis (twice the 2.5 mm clearance: a
    /// bottle beyond it is not in this cell).
    pub max_lateral_m: f64,
    /// Largest angle between the bottle's and the hole's axes. The default, 8°, is just above what
    /// the cell's walls let a bottle at the default depth lean (≈ 7°): a bottle really in the cell
    /// passes however it leans against a wall, one caught on an edge fails on depth.
    pub max_tilt_deg: f64,
    /// When the bottle is judged.
    pub moment: EvaluationMoment,
}

/// When a Peg-in-Hole action is judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EvaluationMoment {
    /// After a hold of `motion.settle_s` at the end of the path, so bottle and crate come to rest
    /// (v0).
    #[default]
    AfterSettle,
    /// At the end of the second linear motion, the bottle still in the fingers: "After the second
    /// linear motion, the PiH action is evaluated" (§3.2).
    EndOfInsertion,
}

impl Default for PegInHoleSuccess {
    fn default() -> Self {
        Self {
            min_depth_m: 0.015,
            max_depth_m: 0.065,
            max_lateral_m: 0.005,
            max_tilt_deg: 8.0,
            moment: EvaluationMoment::AfterSettle,
        }
    }
}

/// Reward shaping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PegInHoleReward {
    /// The cap on the recorded contact force. SRC: 150 N (paper §3.4).
    pub force_cap_n: f64,
    /// Weight of the force penalty: reward = success - force_penalty * min(F, cap) / cap.
    pub force_penalty: f64,
}

impl Default for PegInHoleReward {
    fn default() -> Self {
        Self {
            force_cap_n: 150.0,
            force_penalty: 0.0,
        }
    }
}
