//! What one Peg-in-Hole episode reports: the perception, the physical outcome, the info and the
//! trace.

use serde::Serialize;

use crate::math::{Iso, PoseRecord};

/// What the robot perceived, and the truth, for one episode.
#[derive(Debug, Clone, PartialEq, Serialize)]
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
}

/// The physical result of one executed action.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PegInHoleOutcome {
    /// The bottle ended in the hole (see the module docs).
    pub success: bool,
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
}

/// Everything [`PegInHole::step`](crate::Env::step) reports besides observation and reward.
#[derive(Debug, Clone, PartialEq, Serialize)]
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
