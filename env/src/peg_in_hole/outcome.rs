//! What one Peg-in-Hole episode reports: the perception, the physical outcome, the info and the
//! trace.

use crate::servo::ServoReport;
use serde::Serialize;

use crate::math::{Iso, PoseRecord};
use crate::record::{Record, ToRecord};
use crate::robot::ArmOutcome;

/// Why a Peg-in-Hole action failed: the first success condition (module docs) it missed, in
/// this order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PegInHoleFailure {
    /// The bottle is in the hole.
    None,
    /// The physics diverged.
    Diverged,
    /// The protective stop halted the arm (`motion.protective_stop_n`).
    Stopped,
    /// The bottle is not deep enough: stuck on an edge of the hole or beside it (§3.2, §4.3).
    Stuck,
    /// The bottle went deeper than `success.max_depth_m`: it slipped through the grasp.
    TooDeep,
    /// The bottom centre is further than `success.max_lateral_m` from the hole axis.
    OffAxis,
    /// The bottle's axis leans more than `success.max_tilt_deg` from the hole's.
    Tilted,
    /// The arm (`robot.model = "ur5"`) could not follow the path: out of reach, or a joint at
    /// its position or speed limit (`info["arm_limiting_joint"]` names it).
    Unreachable,
}

impl PegInHoleFailure {
    /// Every cause, in the order above (the sweep's `n_*` columns).
    pub const ALL: [Self; 8] = [
        Self::None,
        Self::Diverged,
        Self::Stopped,
        Self::Stuck,
        Self::TooDeep,
        Self::OffAxis,
        Self::Tilted,
        Self::Unreachable,
    ];

    /// The snake_case name used in JSON, Python and the sweep's columns.
    pub const fn as_str(&self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Diverged => "diverged",
            Self::Stopped => "stopped",
            Self::Stuck => "stuck",
            Self::TooDeep => "too_deep",
            Self::OffAxis => "off_axis",
            Self::Tilted => "tilted",
            Self::Unreachable => "unreachable",
        }
    }
}

/// What the robot perceived, and the truth, for one episode.
#[derive(Debug, Clone, PartialEq)]
pub struct PegInHolePerception {
    /// Seed the episode's draws came from.
    pub seed: u64,
    /// The true hole frame in the world.
    pub true_hole: PoseRecord,
    /// The perceived hole frame in the world.
    pub perceived_hole: PoseRecord,
    /// The true bottle frame in the gripper's TCP frame.
    pub true_bottle_in_gripper: PoseRecord,
    /// The perceived bottle frame in the gripper's TCP frame.
    pub perceived_bottle_in_gripper: PoseRecord,
    /// The gripper's start pose in the world.
    pub gripper_start: PoseRecord,
    /// What the visual servo did (`noise.model = "servo"` only).
    pub servo: Option<ServoReport>,
}

/// The physical result of one executed action.
#[derive(Debug, Clone, PartialEq)]
pub struct PegInHoleOutcome {
    /// The bottle ended in the hole (see the module docs).
    pub success: bool,
    /// Why it did not: the first success condition missed.
    pub failure: PegInHoleFailure,
    /// Largest bottle-crate normal contact force over the episode, capped at `force_cap_n`.
    pub max_force_n: f64,
    /// The same without the cap.
    pub max_force_uncapped_n: f64,
    /// How far the crate moved.
    pub crate_displacement_m: f64,
    /// How far the crate turned.
    pub crate_rotation_rad: f64,
    /// The physics diverged (non-finite state or runaway speed); the episode was cut short.
    pub diverged: bool,
    /// The protective stop (`motion.protective_stop_n`) halted the arm: the action failed.
    pub stopped: bool,
    /// Depth of the bottle's bottom centre below the final hole plane (negative: above it).
    pub bottle_depth_m: f64,
    /// Distance of the bottom centre from the final hole axis.
    pub bottle_lateral_m: f64,
    /// Angle between the bottle's axis and the final hole axis.
    pub bottle_tilt_rad: f64,
    /// Physics steps simulated.
    pub steps: u32,
    /// What the arm did (`None` without one).
    pub arm: Option<ArmOutcome>,
}

/// Everything [`PegInHole::step`](crate::Env::step) reports besides observation and reward.
#[derive(Debug, Clone, PartialEq)]
pub struct PegInHoleInfo {
    /// The executed action `[x_pih_m, phi_pih_rad]`.
    pub action: [f64; 2],
    /// Perceived and true poses.
    pub perception: PegInHolePerception,
    /// The physical outcome.
    pub outcome: PegInHoleOutcome,
}

/// A recorded sample of an episode, for plots and physics tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceSample {
    /// Time at the end of the step.
    pub t_s: f64,
    /// Bottle frame in the world.
    pub bottle: Iso,
    /// Crate frame in the world.
    pub crate_pose: Iso,
    /// Bottle-crate normal force during the step.
    pub force_n: f64,
}

/// The reset info: the episode's seed and its true and perceived poses.
impl ToRecord for PegInHolePerception {
    fn write_record(&self, r: &mut Record) {
        r.uint("seed", self.seed)
            .pose("true_hole", &self.true_hole)
            .pose("perceived_hole", &self.perceived_hole)
            .pose("true_bottle_in_gripper", &self.true_bottle_in_gripper)
            .pose("perceived_bottle_in_gripper", &self.perceived_bottle_in_gripper)
            .pose("gripper_start", &self.gripper_start);
        if let Some(servo) = &self.servo {
            r.part(servo);
        }
    }
}

/// The step info: the physical action, the outcome, then the reset info's poses.
impl ToRecord for PegInHoleInfo {
    fn write_record(&self, r: &mut Record) {
        let o = &self.outcome;
        r.vector("params", &self.action)
            .success(o.success)
            .text("failure_cause", o.failure.as_str())
            .float("max_force_n", o.max_force_n)
            .float("max_force_uncapped_n", o.max_force_uncapped_n)
            .float("crate_displacement_m", o.crate_displacement_m)
            .float("crate_rotation_rad", o.crate_rotation_rad)
            .bool("diverged", o.diverged)
            .bool("stopped", o.stopped)
            .float("bottle_depth_m", o.bottle_depth_m)
            .float("bottle_lateral_m", o.bottle_lateral_m)
            .float("bottle_tilt_rad", o.bottle_tilt_rad)
            .int("physics_steps", i64::from(o.steps))
            .part(&o.arm)
            .part(&self.perception);
    }
}

crate::record::serialize_as_record!(PegInHolePerception, PegInHoleInfo);
