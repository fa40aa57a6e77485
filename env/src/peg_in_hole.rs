//! The Peg-in-Hole environment (paper §3.2, Figs. 5-7b): insert the held bottle into a crate cell.
//!
//! ## Description
//!
//! The gripper holds the bottle by its neck above the crate, where visual servoing left it. One
//! step executes the whole parameterised action, planned from the **perceived** hole and bottle
//! poses and executed in the **true** world:
//!
//! 1. *Initial position*: the bottle's bottom centre 0.05 m above the hole plane on the hole axis,
//!    the bottle tilted by Φpih. (The transfer there is collision-free and not simulated.)
//! 2. *First linear motion*: straight down the hole axis until the bottom centre is Xpih above
//!    the hole plane (below it when Xpih < 0).
//! 3. *Circular motion*: rotation back to upright **about the bottom centre** (the pivot), about
//!    the hole's y axis.
//! 4. *Second linear motion*: straight down by a fixed stroke, `insertion_stroke_m`, so that the
//!    bottom centre ends `insertion_stroke_m − Xpih` below the hole plane.
//! 5. Depending on the preset: the evaluation right there, the bottle still in the fingers
//!    (`paper`, §3.2 "After the second linear motion, the PiH action is evaluated"); the release
//!    (`robot`: the fingers open, the gripper tilts its prongs' tips down by
//!    `motion.release_tilt_deg` and draws back until the neck has left the slot, the bottle drops
//!    into the cell, then a hold and the evaluation); or a short hold and the evaluation (`v0`).
//!
//! All motions are minimum-jerk; the crate is a free 2 kg body on the table, so contact can push it.
//! The path is the gripper's, executed exactly (`paper`, `v0`), or the arm's flange's, with the
//! hand following on the arm's compliance (`robot`: [`ComplianceConfig`](crate::scene_config::ComplianceConfig)).
//! With `motion.protective_stop_n` (the `paper` preset: 150 N, §3.4) the arm stops as soon as the
//! bottle-crate contact force exceeds it, and the action fails (`outcome.stopped`).
//!
//! ## The grasp
//!
//! `scene.grasp.model` picks how the bottle is held:
//!
//! * `fork` (presets `paper` and `robot`): the gripper of the Pick-Up
//!   ([`ForkConfig`](crate::scene_config::ForkConfig)), the bottle hanging in its slot by the crown
//!   bead as the Pick-Up leaves it, the fingers squeezing the neck
//!   ([`SqueezeConfig`](crate::scene_config::SqueezeConfig)). The fork alone cannot carry the
//!   paper's tilts (pitched tips-up by 45° the bottle keeps 22°, pitched tips-down by 30° it
//!   slides out through the open side: `tests/fork_grasp.rs`); the squeeze's friction holds them.
//! * `joint` (`v0`): a compliant, force-limited six-axis spring at `scene.grasp.height_m`
//!   ([`GraspConfig`](crate::scene_config::GraspConfig)).
//!
//! The fork's slot opens towards the hole frame's −x, its palm is on the +x side of the neck. So
//! **Φpih > 0 tips the prongs up** (the bottle leans with its top towards the palm, which backs
//! it), and **Φpih < 0 tips them down** (the top leans towards the open side, where only the
//! squeeze holds it):
//!
//! ```text
//!   side view, looking along -y (hole frame: x right, z up)
//!
//!        Φpih < 0                 Φpih = 0                 Φpih > 0
//!    open side  palm          open side  palm          open side  palm
//!      \  ____|                 ____|                      ____|/
//!       \/====|  tips down     ==|==|  level            |====/\  tips up
//!        \    |                  |  |                   |   /
//!         \ bottle               |  bottle                 / bottle
//!          \                     |                        /
//!           o  bottom centre      o                       o
//! ```
//!
//! ## Frames and signs
//!
//! | frame | origin | axes |
//! |---|---|---|
//! | hole (H, Fig. 7b) | centre of the target cell's opening, on the dividers' top plane | z up out of the hole, x along the crate's 6 columns, y along its 5 rows |
//! | bottle (B) | centre of the bottle's bottom | z along the bottle's axis towards the crown |
//! | gripper TCP (G) | `fork`: the back of the fork's slot at the prongs' mid-thickness, x towards the palm; `joint`: on the bottle's axis at `scene.grasp.height_m` | parallel to B when grasped as planned |
//!
//! ```text
//!          side view, looking along -y          Xpih: signed height of B's origin above the
//!                 z (hole)                            hole plane, along H's z axis
//!                 ^    / bottle axis          Φpih: rotation of B about H's y axis, right-hand
//!                 |   /  (Φpih > 0 tilts the         rule: Φpih > 0 tilts the top towards +x
//!                 |Φ /    top towards +x)
//!                 | /
//!   ______    Xpih|o  <- bottom centre (pivot of phase 3)
//!  divider|_______|_______|divider   <- hole plane (z = 0)
//!         |       |       |
//!         |   hole axis   |   -> x
//! ```
//!
//! The hole's perception error perturbs the hole frame (`v0`) or the crate's frame, from whose
//! marker the hole is found (`paper`, `robot`: `noise.hole_error_frame`, see [`HoleErrorFrame`]).
//!
//! ## Action space
//!
//! | index | name | unit | min | max |
//! |---|---|---|---|---|
//! | 0 | `x_pih_m` (Xpih) | m | -0.03 | 0.03 |
//! | 1 | `phi_pih_rad` (Φpih) | rad | -π/4 | π/4 |
//!
//! ## Observation space
//!
//! The perceived hole pose in the gripper's TCP frame at the start of the episode (what the robot
//! believes, never the truth): `[x, y, z]` in m then a rotation vector `[rx, ry, rz]` in rad.
//! The gripper's start pose varies per episode (`start_pose`), so the observation does not give
//! the perception error away.
//!
//! ## Reward
//!
//! `1` for a successful insertion, `0` otherwise, minus `force_penalty * F / F_cap` where `F` is
//! the largest bottle-crate contact force of the episode capped at `F_cap = 150 N` (paper §3.4).
//! `force_penalty` is 0 by default.
//!
//! ## Episode end
//!
//! Every step is terminal (`terminated`), except when the physics diverged: then `truncated`,
//! reward 0 and `info.outcome.diverged`.
//!
//! ## Success
//!
//! In the crate's *final* hole frame (the crate may have been pushed): the bottom centre lies
//! between `min_depth_m` and `max_depth_m` below the hole plane (after a release: down to the
//! cell's floor), within `max_lateral_m` of the hole axis, and the bottle's axis is within
//! `max_tilt_deg` of the hole's; and the protective stop did not halt the arm. A bottle stuck on
//! an edge is not deep enough; one that went past the bottom bound or out of the cell fails too.
//!
//! ## Version history
//!
//! * v1: presets (`paper` default, see [`crate::preset`]): the bottle held in the Pick-Up's fork
//!   with the fingers' squeeze, a 150 N protective stop, the evaluation at the end of the second
//!   linear motion, the hole's error on the crate's frame (`paper`); the release by tilting
//!   (`robot`); `outcome.stopped`.
//! * v0: the original scene, reachable as preset `"v0"`.

use std::sync::Arc;

use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use crate::bottle::{bead_chamfer_m, neck_radius_at};
use crate::env_api::{Env, Step};
use crate::episode::Episode;
use crate::episode::Observed;
use crate::error::{EnvError, Result, check_positive, check_range, config_error};
use crate::math::{Iso, PoseRecord, Vec3, from_pose, tilt_between};
use crate::noise::{FrameNoise, NoiseModel};
use crate::rng::{EpisodeSeeds, episode_rng};
use crate::scene::{
    SceneAssets, add_bottle, add_compliant_gripper, add_crate, add_fork, add_grasp, add_gripper, add_squeeze, add_table,
};
use crate::scene_config::SceneConfig;
use crate::scene_config::{ArmModel, GraspModel};
use crate::sim_world::SimWorld;
use crate::spaces::BoxSpace;
use crate::start_pose::StartPoseSpread;
use crate::trajectory::check_motion_timing;
use crate::trajectory::{Path, Pivot};

/// Bounds of Xpih in metres (paper §3.3).
pub const X_PIH_RANGE_M: [f64; 2] = [-0.03, 0.03];
/// Bounds of Φpih in radians (±45°, paper §3.3).
pub const PHI_PIH_RANGE_RAD: [f64; 2] = [-std::f64::consts::FRAC_PI_4, std::f64::consts::FRAC_PI_4];

/// Everything that defines a Peg-in-Hole environment. Partial TOML is accepted; unknown fields are
/// errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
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
}

impl PegInHoleConfig {
    /// Parses a (partial) TOML document and validates it.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let cfg: Self = toml::from_str(text).map_err(|e| EnvError::ConfigParse(e.to_string()))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        self.scene.validate()?;
        self.noise.hole.validate("noise.hole")?;
        self.noise.bottle.validate("noise.bottle")?;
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
        check_positive("success.max_lateral_m", s.max_lateral_m, 0.1)?;
        check_positive("success.max_tilt_deg", s.max_tilt_deg, 90.0)?;
        check_positive("reward.force_cap_n", self.reward.force_cap_n, 1e5)?;
        check_range("reward.force_penalty", self.reward.force_penalty, 0.0, 100.0)?;
        self.start_pose.validate("start_pose")
    }
}

/// Perception noise of the Peg-in-Hole action (paper §3.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
}

/// The frame whose perceived pose the hole's [`FrameNoise`] perturbs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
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
}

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
        }
    }
}

impl PegInHoleNoise {
    /// No perception error at all.
    pub fn none() -> Self {
        Self {
            model: NoiseModel::None,
            ..Self::default()
        }
    }
}

/// Geometry and timing of the four phases.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PegInHoleMotion {
    /// Height of the bottom centre above the hole plane in the initial position. SRC: 0.05 m.
    pub approach_height_m: f64,
    /// Length of the second linear motion (phase 4), straight down from where the rotation ended.
    /// EST: the paper gives no length; a fixed stroke means a bottle that starts its descent too
    /// high does not get into the hole before the robot lets go, which bounds Xpih from above as in
    /// the paper's success map.
    pub insertion_stroke_m: f64,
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

impl Default for PegInHoleMotion {
    fn default() -> Self {
        Self {
            approach_height_m: 0.05,
            insertion_stroke_m: 0.025,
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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

/// Everything [`PegInHole::step`] reports besides observation and reward.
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

#[derive(Clone, Copy)]
struct Handles {
    crate_body: RigidBodyHandle,
    bottle: RigidBodyHandle,
    bottle_colliders: [ColliderHandle; 4],
    /// The kinematic body that follows the path: the gripper, or the flange of a compliant arm.
    gripper: RigidBodyHandle,
    /// The body that holds the bottle: `gripper` itself, or the hand on a compliant arm's spring.
    hand: RigidBodyHandle,
    /// The hand's rest pose in the gripper's frame (the identity for a rigid gripper; a compliant
    /// arm sags by the bottle's weight over its stiffness).
    hand_in_gripper: Iso,
    /// The fingers' squeeze of the `fork` grasp, when it has one.
    squeeze: Option<ImpulseJointHandle>,
}

struct DrawnEpisode {
    perception: PegInHolePerception,
    true_hole: Iso,
    perceived_hole: Iso,
    true_bottle: Iso,
    perceived_bottle: Iso,
    observation: Vec<f64>,
}

/// The Peg-in-Hole parameter environment: one step executes one whole insertion.
pub struct PegInHole {
    config: PegInHoleConfig,
    assets: Arc<SceneAssets>,
    template: SimWorld,
    handles: Handles,
    crate_rest: Iso,
    bottle_in_tcp: Iso,
    pipeline: PhysicsPipeline,
    action_space: BoxSpace,
    observation_space: BoxSpace,
    seeds: EpisodeSeeds,
    episode: Option<DrawnEpisode>,
}

impl PegInHole {
    /// Builds the environment: validates `config`, builds the hulls and a template world with the
    /// crate settled on the table.
    pub fn new(config: PegInHoleConfig) -> Result<Self> {
        config.validate()?;
        let assets = SceneAssets::build(config.scene.clone())?;
        let (template, handles, bottle_in_tcp) = build_template(&assets);
        let crate_rest = from_pose(template.bodies[handles.crate_body].position());
        Ok(Self {
            config,
            assets,
            template,
            handles,
            crate_rest,
            bottle_in_tcp,
            pipeline: PhysicsPipeline::new(),
            action_space: BoxSpace {
                names: vec!["x_pih_m", "phi_pih_rad"],
                low: vec![X_PIH_RANGE_M[0], PHI_PIH_RANGE_RAD[0]],
                high: vec![X_PIH_RANGE_M[1], PHI_PIH_RANGE_RAD[1]],
            },
            observation_space: BoxSpace {
                names: vec![
                    "hole_x_m",
                    "hole_y_m",
                    "hole_z_m",
                    "hole_rx_rad",
                    "hole_ry_rad",
                    "hole_rz_rad",
                ],
                low: vec![
                    -1.0,
                    -1.0,
                    -1.0,
                    -std::f64::consts::PI,
                    -std::f64::consts::PI,
                    -std::f64::consts::PI,
                ],
                high: vec![
                    1.0,
                    1.0,
                    1.0,
                    std::f64::consts::PI,
                    std::f64::consts::PI,
                    std::f64::consts::PI,
                ],
            },
            seeds: EpisodeSeeds::default(),
            episode: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PegInHoleConfig {
        &self.config
    }

    /// The scene's geometry.
    pub fn assets(&self) -> &SceneAssets {
        &self.assets
    }

    /// The true hole frame in the world (the crate at rest on the table).
    pub fn true_hole(&self) -> Iso {
        self.crate_rest * self.assets.crate_geometry.hole_in_crate
    }

    /// The hole frame the robot perceives when its perception of the hole is off by `error`, in
    /// the frame `noise.hole_error_frame` names (the hole's own, or the crate's).
    pub fn perceived_hole(&self, error: &Iso) -> Iso {
        let true_hole = self.true_hole();
        match self.config.noise.hole_error_frame {
            HoleErrorFrame::Hole => true_hole * error,
            HoleErrorFrame::Crate => {
                let hole_in_crate = self.assets.crate_geometry.hole_in_crate;
                true_hole * hole_in_crate.inverse() * error * hole_in_crate
            }
        }
    }

    /// The bottle frame in the gripper's TCP frame when grasped as designed (for the `fork`
    /// grasp: where the hanging bottle came to rest in the template world).
    pub fn nominal_bottle_in_gripper(&self) -> Iso {
        self.bottle_in_tcp
    }

    /// Runs the action `[x_pih_m, phi_pih_rad]` with the given perceived frames, outside the
    /// reset/step cycle: a what-if tool for known perception errors. `perceived_hole` is in the
    /// world, `perceived_bottle_in_gripper` in the TCP frame; the truth is [`PegInHole::true_hole`]
    /// and [`PegInHole::nominal_bottle_in_gripper`]. Pass `trace` to record every step.
    pub fn simulate(
        &mut self,
        action: &[f64],
        perceived_hole: &Iso,
        perceived_bottle_in_gripper: &Iso,
        trace: Option<&mut Vec<TraceSample>>,
    ) -> Result<PegInHoleOutcome> {
        self.action_space.check(action)?;
        let true_bottle = self.nominal_bottle_in_gripper();
        Ok(self.execute(
            action[0],
            action[1],
            perceived_hole,
            perceived_bottle_in_gripper,
            &true_bottle,
            trace,
        ))
    }

    fn execute(
        &mut self,
        x: f64,
        phi: f64,
        perceived_hole: &Iso,
        perceived_bottle: &Iso,
        true_bottle: &Iso,
        mut trace: Option<&mut Vec<TraceSample>>,
    ) -> PegInHoleOutcome {
        let m = &self.config.motion;
        let h = self.handles;
        let dt = self.assets.config.physics.dt_s;
        let max_speed = self.assets.config.physics.divergence_speed_m_per_s;
        let bottle_at = |z: f64, tilt: f64| Iso::new(Vec3::new(0.0, 0.0, z), Vec3::new(0.0, tilt, 0.0));
        let (v, w, t_min) = (m.speed_m_per_s, m.angular_speed_deg_per_s.to_radians(), m.min_phase_s);
        let bottle_to_tcp = perceived_bottle.inverse();
        // The bottle's planned path in the perceived hole frame.
        let insertion = Path::starting_at(bottle_at(m.approach_height_m, phi))
            .move_at(bottle_at(x, phi), v, w, t_min)
            .move_at(bottle_at(x, 0.0), v, w, t_min)
            .move_at(bottle_at(x - m.insertion_stroke_m, 0.0), v, w, t_min);
        let release_at = insertion.clone().build().duration_s();
        let path = match (m.release_tilt_deg, self.config.success.moment) {
            (Some(tilt), _) => {
                // The fingers open and the gripper turns its prongs' tips down about the TCP, so
                // that the bead slides off them (§3.2: "a simple tilt of the gripper").
                let tcp = insertion.current() * bottle_to_tcp;
                let tilted = insertion.pivot_at(
                    Pivot {
                        point: tcp.translation.vector,
                        axis: tcp.rotation * Vec3::y(),
                        angle_rad: -tilt.to_radians(),
                        lift: Vec3::zeros(),
                    },
                    v,
                    w,
                    t_min,
                );
                // Then it draws back along its own x until the neck has left the slot through
                // its open side: the bottle's body in the cell keeps it from sliding out itself.
                let fork = &self.assets.config.fork;
                let back = Iso::translation(fork.prong_length_m + fork.gap_m, 0.0, 0.0);
                let tcp_end = tilted.current() * bottle_to_tcp;
                let retreat = tcp_end * back * perceived_bottle;
                tilted.move_at(retreat, v, w, t_min).hold(m.settle_s)
            }
            (None, EvaluationMoment::AfterSettle) => insertion.hold(m.settle_s),
            (None, EvaluationMoment::EndOfInsertion) => insertion,
        }
        .build();
        let stop_n = m.protective_stop_n.unwrap_or(f64::INFINITY);
        let mut stopped = false;
        let gripper_at = |t: f64| perceived_hole * path.pose_at(t) * bottle_to_tcp;

        let watched = [h.bottle, h.crate_body, h.hand];
        // A rigid gripper is kinematic: nothing to watch.
        let watch = if h.hand == h.gripper {
            &watched[..2]
        } else {
            &watched[..]
        };
        let mut world = self.template.clone();
        let g0 = gripper_at(0.0);
        world.place_kinematic(h.gripper, &g0);
        if h.hand != h.gripper {
            world.place_at_rest(h.hand, &(g0 * h.hand_in_gripper));
        }
        world.place_at_rest(h.bottle, &(g0 * true_bottle));
        let mut episode = Episode::new(world, std::mem::take(&mut self.pipeline), h.gripper, watch, max_speed);

        let steps = (path.duration_s() / dt).ceil() as u32;
        // With a release, the fingers open at the step where the insertion ends.
        let first = match m.release_tilt_deg {
            Some(_) => ((release_at / dt).ceil() as u32).min(steps),
            None => steps,
        };
        let mut max_force = 0.0f64;
        let mut done = 0;
        let mut diverged = false;
        for (from, to) in [(0, first), (first, steps)] {
            if to <= from || diverged || stopped {
                continue;
            }
            if from > 0
                && let Some(squeeze) = h.squeeze
                && let Some(joint) = episode.world_mut().impulse_joints.get_mut(squeeze, true)
            {
                joint.data.set_enabled(false);
            }
            let t0 = f64::from(from) * dt;
            let run = episode.drive(
                to - from,
                |t| gripper_at(t0 + t),
                |w, _, t| {
                    let force: f64 = h
                        .bottle_colliders
                        .iter()
                        .map(|&c| w.normal_force_between(c, h.crate_body))
                        .sum();
                    // The bottle's drop into the cell after the release is not the action's
                    // contact force (the paper's crate marker shows it as a separate spike, §4.4).
                    let released = from > 0;
                    if !released {
                        max_force = max_force.max(force);
                    }
                    if let Some(tr) = trace.as_deref_mut() {
                        tr.push(TraceSample {
                            t_s: t0 + t,
                            bottle: from_pose(w.bodies[h.bottle].position()),
                            crate_pose: from_pose(w.bodies[h.crate_body].position()),
                            force_n: force,
                        });
                    }
                    if !force.is_finite() {
                        Observed::Diverged
                    } else if !released && force > stop_n {
                        stopped = true;
                        Observed::Decided
                    } else {
                        Observed::Continue
                    }
                },
            );
            done += run.steps;
            diverged = run.diverged;
        }
        let outcome = self.evaluate(episode.world(), max_force, diverged, stopped, done);
        self.pipeline = episode.into_parts().1;
        outcome
    }

    fn evaluate(
        &self,
        world: &SimWorld,
        max_force: f64,
        diverged: bool,
        stopped: bool,
        steps: u32,
    ) -> PegInHoleOutcome {
        let h = self.handles;
        let cap = self.config.reward.force_cap_n;
        let crate_end = from_pose(world.bodies[h.crate_body].position());
        let bottle_end = from_pose(world.bodies[h.bottle].position());
        let finite = |x: f64| if x.is_finite() { x } else { f64::NAN };
        if diverged || !bottle_end.translation.vector.iter().all(|c| c.is_finite()) {
            return PegInHoleOutcome {
                success: false,
                max_force_n: max_force.min(cap),
                max_force_uncapped_n: max_force,
                crate_displacement_m: finite(
                    (crate_end.translation.vector - self.crate_rest.translation.vector).norm(),
                ),
                crate_rotation_rad: finite(crate_end.rotation.angle_to(&self.crate_rest.rotation)),
                diverged: true,
                stopped,
                bottle_depth_m: f64::NAN,
                bottle_lateral_m: f64::NAN,
                bottle_tilt_rad: f64::NAN,
                steps,
            };
        }
        let hole_end = crate_end * self.assets.crate_geometry.hole_in_crate;
        let rel = hole_end.inverse() * bottle_end;
        let p = rel.translation.vector;
        let depth = -p.z;
        let lateral = p.xy().norm();
        let tilt = tilt_between(&hole_end, &bottle_end);
        let s = &self.config.success;
        // A released bottle drops to the cell's floor.
        let max_depth = match self.config.motion.release_tilt_deg {
            Some(_) => self.assets.config.deposit_crate.divider_height_m + 0.005,
            None => s.max_depth_m,
        };
        let success = !stopped
            && depth >= s.min_depth_m
            && depth <= max_depth
            && lateral <= s.max_lateral_m
            && tilt <= s.max_tilt_deg.to_radians();
        PegInHoleOutcome {
            success,
            max_force_n: max_force.min(cap),
            max_force_uncapped_n: max_force,
            crate_displacement_m: (crate_end.translation.vector - self.crate_rest.translation.vector).norm(),
            crate_rotation_rad: crate_end.rotation.angle_to(&self.crate_rest.rotation),
            diverged: false,
            stopped,
            bottle_depth_m: depth,
            bottle_lateral_m: lateral,
            bottle_tilt_rad: tilt,
            steps,
        }
    }

    fn draw_episode(&self, seed: u64) -> DrawnEpisode {
        let mut rng = episode_rng(seed);
        let n = &self.config.noise;
        let true_hole = self.true_hole();
        let perceived_hole = self.perceived_hole(&n.hole.sample(n.model, &mut rng));
        let true_bottle = self.nominal_bottle_in_gripper();
        let perceived_bottle = true_bottle * n.bottle.sample(n.model, &mut rng);
        let above = self.config.motion.approach_height_m - self.bottle_in_tcp.translation.z;
        let nominal_start = true_hole * Iso::translation(0.0, 0.0, above);
        let gripper_start = self.config.start_pose.sample(&nominal_start, &mut rng);
        let observation = PoseRecord::from(&(gripper_start.inverse() * perceived_hole))
            .to_array()
            .to_vec();
        DrawnEpisode {
            perception: PegInHolePerception {
                seed,
                true_hole: PoseRecord::from(&true_hole),
                perceived_hole: PoseRecord::from(&perceived_hole),
                true_bottle_in_gripper: PoseRecord::from(&true_bottle),
                perceived_bottle_in_gripper: PoseRecord::from(&perceived_bottle),
                gripper_start: PoseRecord::from(&gripper_start),
            },
            true_hole,
            perceived_hole,
            true_bottle,
            perceived_bottle,
            observation,
        }
    }
}

impl Env for PegInHole {
    type ResetInfo = PegInHolePerception;
    type StepInfo = PegInHoleInfo;

    fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f64>, PegInHolePerception)> {
        let episode_seed = self.seeds.next(seed);
        let ep = self.draw_episode(episode_seed);
        let out = (ep.observation.clone(), ep.perception.clone());
        self.episode = Some(ep);
        Ok(out)
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<PegInHoleInfo>> {
        self.action_space.check(action)?;
        let ep = self.episode.take().ok_or(EnvError::ResetNeeded)?;
        debug_assert_eq!(ep.true_hole, self.true_hole());
        let outcome = self.execute(
            action[0],
            action[1],
            &ep.perceived_hole,
            &ep.perceived_bottle,
            &ep.true_bottle,
            None,
        );
        let r = &self.config.reward;
        let reward = if outcome.diverged {
            0.0
        } else {
            f64::from(u8::from(outcome.success)) - r.force_penalty * outcome.max_force_n / r.force_cap_n
        };
        Ok(Step {
            observation: ep.observation,
            reward,
            terminated: !outcome.diverged,
            truncated: outcome.diverged,
            info: PegInHoleInfo {
                action: [action[0], action[1]],
                perception: ep.perception,
                outcome,
            },
        })
    }

    fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }

    fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }
}

/// The template world: table, crate settled, gripper parked 1 m up with the bottle in its grasp;
/// returns it with the bottle's rest pose in the gripper's TCP frame.
fn build_template(assets: &SceneAssets) -> (SimWorld, Handles, Iso) {
    let cfg = &assets.config;
    let mut world = SimWorld::new(&cfg.physics);
    add_table(&mut world, assets);
    let (crate_body, _) = add_crate(&mut world, assets, &assets.nominal_crate_pose());
    let park = Iso::translation(0.0, 0.0, 1.0);
    let fork = cfg.grasp.model == GraspModel::Fork;
    let (gripper, hand) = match (cfg.compliance.model, fork) {
        (ArmModel::Spring, _) => {
            let g = add_compliant_gripper(&mut world, assets, &park, &cfg.compliance, fork);
            (g.flange, g.hand)
        }
        (ArmModel::Rigid, true) => {
            let g = add_fork(&mut world, assets, &park).0;
            (g, g)
        }
        (ArmModel::Rigid, false) => {
            let g = add_gripper(&mut world, &park);
            (g, g)
        }
    };
    let bottle_in_tcp = if fork {
        fork_hang_guess(cfg)
    } else {
        Iso::translation(0.0, 0.0, -cfg.grasp.height_m)
    };
    let (bottle, colliders) = add_bottle(&mut world, assets, &(park * bottle_in_tcp));
    let bottle_colliders: [ColliderHandle; 4] = colliders.try_into().expect("the bottle has four convex pieces");
    let mut squeeze = None;
    let bottle_in_tcp = match cfg.grasp.model {
        GraspModel::Joint => {
            add_grasp(&mut world, hand, bottle, &cfg.grasp, &bottle_in_tcp.inverse());
            bottle_in_tcp
        }
        GraspModel::Fork => {
            // Let the bottle find its rest on the prongs (the bead's chamfer centres it in the
            // slot) before the fingers close on it where it hangs.
            world.settle(FORK_HANG_SETTLE_S);
            let rest = park.inverse() * from_pose(world.bodies[bottle].position());
            if cfg.grasp.squeeze.force_n > 0.0 {
                let neck_r = neck_radius_at(&cfg.bottle, -rest.translation.z);
                squeeze = Some(add_squeeze(
                    &mut world,
                    hand,
                    bottle,
                    &cfg.grasp.squeeze,
                    cfg.materials.pad_friction,
                    &rest,
                    neck_r,
                ));
            }
            rest
        }
    };
    // Let the crate find its rest on the table first, so that every episode starts from a crate at
    // rest. The crate never sleeps: a body woken from sleep in rapier 0.36 falls freely for one
    // step (0.1 mm) before its resting contacts return, which would show up as a crate
    // displacement; staying awake costs 4 % per step.
    world.settle(0.25);
    let hand_in_gripper = park.inverse() * from_pose(world.bodies[hand].position());
    (
        world,
        Handles {
            crate_body,
            bottle,
            bottle_colliders,
            gripper,
            hand,
            hand_in_gripper,
            squeeze,
        },
        bottle_in_tcp,
    )
}

/// How long the bottle hangs in the parked fork before the template is taken: its swing dies
/// out within it (checked by `the_hanging_bottle_is_carried_by_the_fork` in the tests).
const FORK_HANG_SETTLE_S: f64 = 0.5;

/// Where the bottle starts hanging in the fork, 0.2 mm above its rest: the neck's axis half a
/// slot width from the palm, the crown bead's chamfer on the prongs' top faces.
fn fork_hang_guess(cfg: &crate::scene_config::SceneConfig) -> Iso {
    let (b, f) = (&cfg.bottle, &cfg.fork);
    // The chamfer widens 1:1 from finish_radius - chamfer at finish_bottom.
    let bead_at_gap = b.finish_bottom_m + (f.gap_m / 2.0 - (b.finish_radius_m - bead_chamfer_m(b))).max(0.0);
    let z = f.prong_thickness_m / 2.0 - bead_at_gap + 2e-4;
    Iso::translation(-f.gap_m / 2.0, 0.0, z)
}
