//! What one Pick-Up episode reports: the failure cause, the perception, the physical outcome,
//! the info and the trace.

use crate::servo::ServoReport;
use serde::{Deserialize, Serialize};

use crate::math::{Iso, PoseRecord};
use crate::record::{Record, ToRecord};
use crate::robot::ArmOutcome;

/// Why a Pick-Up failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureCause {
    /// The bottle is in the gripper.
    None,
    /// The gripper never caught the bottle, which is still standing where it was.
    Missed,
    /// The bottle fell over.
    Tipped,
    /// The bottle was pushed across the table.
    PushedAway,
    /// The bottle was lifted but slipped through the fingers.
    Slipped,
    /// The physics diverged.
    Diverged,
    /// The arm (`robot.model = "ur5"`) could not follow the path: out of reach, or a joint at
    /// its position or speed limit (`info["arm_limiting_joint"]` names it).
    Unreachable,
}

impl FailureCause {
    /// Every cause, in the order above (the sweep's `n_*` columns).
    pub const ALL: [Self; 7] = [
        Self::None,
        Self::Missed,
        Self::Tipped,
        Self::PushedAway,
        Self::Slipped,
        Self::Diverged,
        Self::Unreachable,
    ];

    /// The snake_case name used in JSON, Python and the sweep's columns.
    pub const fn as_str(&self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Missed => "missed",
            Self::Tipped => "tipped",
            Self::PushedAway => "pushed_away",
            Self::Slipped => "slipped",
            Self::Diverged => "diverged",
            Self::Unreachable => "unreachable",
        }
    }
}

/// What the robot perceived, and the truth, for one episode.
#[derive(Debug, Clone, PartialEq)]
pub struct PickUpPerception {
    /// Seed the episode's draws came from.
    pub seed: u64,
    /// The true bottle frame in the world.
    pub true_bottle: PoseRecord,
    /// The perceived bottle frame in the world.
    pub perceived_bottle: PoseRecord,
    /// The true TCP in the commanded TCP's frame (the gripper's own error).
    pub gripper_error: PoseRecord,
    /// The gripper's (commanded) start pose in the world.
    pub gripper_start: PoseRecord,
    /// What the visual servo did (`noise.model = "servo"` only).
    pub servo: Option<ServoReport>,
}

/// The physical result of one executed action.
#[derive(Debug, Clone, PartialEq)]
pub struct PickUpOutcome {
    /// The bottle is in the gripper at the end.
    pub success: bool,
    /// Quality of the grasp in [0, 1] (0 for a failure; see the module docs).
    pub grasp_score: f64,
    /// Why it failed (`None` for a success).
    pub failure: FailureCause,
    /// The physics diverged; the episode was cut short.
    pub diverged: bool,
    /// Height of the bottle's lowest point above the table at the end.
    pub bottle_lift_m: f64,
    /// Largest height of the bottle's lowest point above the table during the episode.
    pub max_lift_m: f64,
    /// Angle between the bottle's axis and the vertical at the end.
    pub bottle_tilt_rad: f64,
    /// Horizontal distance the bottle moved.
    pub bottle_displacement_m: f64,
    /// Physics steps simulated (fewer than the path's when the episode was decided early).
    pub steps: u32,
    /// What the arm did (`None` without one).
    pub arm: Option<ArmOutcome>,
}

/// Everything [`PickUp::step`](crate::Env::step) reports besides observation and reward.
#[derive(Debug, Clone, PartialEq)]
pub struct PickUpInfo {
    /// The executed action `[h_pu_m, x_pu_m, phi_pu_rad]`.
    pub action: [f64; 3],
    /// Perceived and true poses.
    pub perception: PickUpPerception,
    /// The physical outcome.
    pub outcome: PickUpOutcome,
}

/// A recorded sample of an episode, for plots and physics tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PickUpTraceSample {
    /// Time at the end of the step.
    pub t_s: f64,
    /// Bottle frame in the world.
    pub bottle: Iso,
    /// True TCP in the world.
    pub gripper: Iso,
}

/// The reset info: the episode's seed and its true and perceived poses.
impl ToRecord for PickUpPerception {
    fn write_record(&self, r: &mut Record) {
        r.uint("seed", self.seed)
            .pose("true_bottle", &self.true_bottle)
            .pose("perceived_bottle", &self.perceived_bottle)
            .pose("gripper_error", &self.gripper_error)
            .pose("gripper_start", &self.gripper_start);
        if let Some(servo) = &self.servo {
            r.part(servo);
        }
    }
}

/// The step info: the physical action, the outcome, then the reset info's poses.
impl ToRecord for PickUpInfo {
    fn write_record(&self, r: &mut Record) {
        let o = &self.outcome;
        r.vector("params", &self.action)
            .success(o.success)
            .float("grasp_score", o.grasp_score)
            .text("failure_cause", o.failure.as_str())
            .bool("diverged", o.diverged)
            .float("bottle_lift_m", o.bottle_lift_m)
            .float("max_lift_m", o.max_lift_m)
            .float("bottle_tilt_rad", o.bottle_tilt_rad)
            .float("bottle_displacement_m", o.bottle_displacement_m)
            .int("physics_steps", i64::from(o.steps))
            .part(&o.arm)
            .part(&self.perception);
    }
}

crate::record::serialize_as_record!(PickUpPerception, PickUpInfo);
