//! The Pick-Up environment (paper §3.2, Figs. 3-4, 7a): lift a standing bottle by its neck.
//!
//! ## Description
//!
//! A deposit bottle stands on the table. The gripper is a rigid neck fork (see
//! [`ForkConfig`](crate::scene_config::ForkConfig) for why): a palm with two prongs whose slot is
//! wider than the neck and narrower than the crown bead. One step executes the whole action,
//! planned from the **perceived** bottle pose and executed by a gripper whose true TCP is off by
//! its own perception error:
//!
//! 1. *Initial position*: the TCP 0.05 m horizontally from the neck axis, Hpu above the neck
//!    plane (a horizontal plane `neck_plane_height_m` above the bottle's bottom). The transfer there
//!    is collision-free and not simulated.
//! 2. *First linear motion*: by Xpu along the TCP's x axis (Xpu ≤ 0 moves towards the bottle),
//!    which puts the neck between the prongs.
//! 3. *Circular motion*: up by 0.2 m while pitching to Φpu about the horizontal axis through the
//!    perceived neck axis at the TCP's height (perpendicular to the approach): the palm moves on a
//!    circle around the neck.
//! 4. *Second linear motion*: up by another 0.1 m keeping Φpu. A tilted-back fork lets the bottle
//!    slide towards the palm under its weight; then a 0.2 s hold and the evaluation.
//!
//! ## Frames and signs
//!
//! | frame | origin | axes |
//! |---|---|---|
//! | bottle | centre of the bottom | z up its axis |
//! | gripper TCP (Fig. 7a) | back of the fork's slot, midway between the prongs, at mid-thickness | x horizontal from the bottle towards the gripper (the prongs point along −x), z up, y = z × x |
//!
//! ```text
//!   top view                                  side view
//!          y                                     z
//!          ^      prong                          ^    Φpu > 0: tips down (towards the bottle)
//!   _______|________                             |    Φpu < 0: tips up (the bottle slides back)
//!  |palm|__|________|  <- slot   ( neck )       _|___
//!  |    |  o-------------> -x  (towards bottle) |_o__|==== prongs   <- Hpu above the neck plane
//!  |____|__ ________                             |
//!         |________|                        ---------- neck plane
//!    TCP o = back of the slot; Xpu moves it along x (≤ 0: towards the bottle)
//! ```
//!
//! ## Action space
//!
//! | index | name | unit | min | max |
//! |---|---|---|---|---|
//! | 0 | `h_pu_m` (Hpu) | m | -0.02 | 0.02 |
//! | 1 | `x_pu_m` (Xpu) | m | -0.06 | 0 |
//! | 2 | `phi_pu_rad` (Φpu) | rad | -π/4 | π/4 |
//!
//! The bounds are the paper's (§3.3) and can be widened in [`PickUpConfig::action_bounds`].
//!
//! ## Observation space
//!
//! The perceived bottle pose in the gripper's TCP frame at the start of the episode: `[x, y, z]` in
//! m then a rotation vector in rad. The start pose varies per episode (`start_pose`).
//!
//! ## Reward
//!
//! `1` when the bottle is in the gripper at the end, else `0`; with `reward.use_grasp_score`, the
//! grasp score G instead.
//!
//! ## Outcome
//!
//! - success: at the end the bottle's lowest point is at least `min_lift_m` above the table
//!   (nothing but the fork can hold it there);
//! - grasp score G ∈ [0, 1]: 0 for a failure; otherwise
//!   `G = max(0, 1 − d / prong_length) · max(0, 1 − θ / 45°)`, where d is the horizontal distance, in
//!   the TCP frame, between the bottle's axis at the TCP's height and the ideal axis (a neck
//!   resting against the palm, at x = −gap/2, y = 0), and θ the angle between the bottle's axis and
//!   the TCP's z axis;
//! - failure cause, the first that applies: `diverged`; `slipped` (the bottle was lifted at some
//!   point but is not held at the end); `tipped` (it ends tilted more than `tipped_tilt_deg`);
//!   `pushed_away` (it ends standing, moved more than `pushed_distance_m`); `missed`.
//!
//! ## Version history
//!
//! * v1: presets (`paper` default, see [`crate::preset`]).
//! * v0: the original scene, reachable as preset `"v0"`.

use std::sync::Arc;

use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use crate::env_api::{Env, Step};
use crate::episode::Episode;
use crate::episode::Observed;
use crate::error::{EnvError, Result, check_positive, check_range, config_error};
use crate::math::{Iso, PoseRecord, Rot, Vec3, from_pose, tilt_between};
use crate::noise::{FrameNoise, NoiseModel};
use crate::rng::{EpisodeSeeds, episode_rng};
use crate::scene::{SceneAssets, add_bottle, add_fork, add_table};
use crate::scene_config::SceneConfig;
use crate::settling::Settling;
use crate::sim_world::SimWorld;
use crate::spaces::BoxSpace;
use crate::start_pose::StartPoseSpread;
use crate::trajectory::check_motion_timing;
use crate::trajectory::{Path, Pivot};

/// Everything that defines a Pick-Up environment. Partial TOML is accepted; unknown fields are
/// errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    /// little energy left to change the verdict (see [`PickUp::simulate`]). Most failures are
    /// settled early in the circular motion, which saves a sweep much of its cost; the outcome is
    /// the one the whole path gives (`outcome_check` compares both on thousands of episodes).
    /// `false` always simulates the whole path.
    pub early_stop: bool,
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
        }
    }
}

impl PickUpConfig {
    /// Parses a (partial) TOML document and validates it.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let cfg: Self = toml::from_str(text).map_err(|e| EnvError::ConfigParse(e.to_string()))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        self.scene.validate()?;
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
        self.action_bounds.validate()?;
        self.start_pose.validate("start_pose")
    }
}

/// Perception noise of the Pick-Up action (paper §3.3): positions only, rotations are not
/// perturbed because the action uses a predefined rotation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PickUpNoise {
    /// The noise model.
    pub model: NoiseModel,
    /// Error of the gripper's TCP (the true TCP is the commanded one moved by it). SRC: 2 mm.
    pub gripper: FrameNoise,
    /// Error of the perceived bottle frame. SRC: 2 mm.
    pub bottle: FrameNoise,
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
        }
    }
}

impl PickUpNoise {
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct PickUpReward {
    /// Reward the grasp score G instead of success.
    pub use_grasp_score: bool,
}

/// Bounds of the action space (defaults: the paper's ranges, §3.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
}

impl FailureCause {
    /// The snake_case name used in JSON and Python.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Missed => "missed",
            Self::Tipped => "tipped",
            Self::PushedAway => "pushed_away",
            Self::Slipped => "slipped",
            Self::Diverged => "diverged",
        }
    }
}

/// What the robot perceived, and the truth, for one episode.
#[derive(Debug, Clone, PartialEq, Serialize)]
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
}

/// The physical result of one executed action.
#[derive(Debug, Clone, PartialEq, Serialize)]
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
}

/// Everything [`PickUp::step`] reports besides observation and reward.
#[derive(Debug, Clone, PartialEq, Serialize)]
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

#[derive(Clone, Copy)]
struct Handles {
    bottle: RigidBodyHandle,
    gripper: RigidBodyHandle,
}

struct DrawnEpisode {
    perception: PickUpPerception,
    perceived_bottle: Iso,
    gripper_error: Iso,
    observation: Vec<f64>,
}

/// The Pick-Up parameter environment: one step executes one whole pick-up.
pub struct PickUp {
    config: PickUpConfig,
    assets: Arc<SceneAssets>,
    template: SimWorld,
    handles: Handles,
    settling: Settling,
    bottle_rest: Iso,
    pipeline: PhysicsPipeline,
    action_space: BoxSpace,
    observation_space: BoxSpace,
    seeds: EpisodeSeeds,
    episode: Option<DrawnEpisode>,
}

impl PickUp {
    /// Builds the environment: validates `config`, builds the hulls and a template world with the
    /// bottle settled on the table.
    pub fn new(config: PickUpConfig) -> Result<Self> {
        config.validate()?;
        let assets = SceneAssets::build(config.scene.clone())?;
        let (template, handles) = build_template(&assets);
        let bottle_rest = from_pose(template.bodies[handles.bottle].position());
        let rest_com_z = template.bodies[handles.bottle].center_of_mass().z;
        let settling = Settling::new(&assets, &config.outcome, &bottle_rest, rest_com_z);
        let b = &config.action_bounds;
        let pi = std::f64::consts::PI;
        Ok(Self {
            action_space: BoxSpace {
                names: vec!["h_pu_m", "x_pu_m", "phi_pu_rad"],
                low: vec![b.h_pu_m[0], b.x_pu_m[0], b.phi_pu_deg[0].to_radians()],
                high: vec![b.h_pu_m[1], b.x_pu_m[1], b.phi_pu_deg[1].to_radians()],
            },
            observation_space: BoxSpace {
                names: vec![
                    "bottle_x_m",
                    "bottle_y_m",
                    "bottle_z_m",
                    "bottle_rx_rad",
                    "bottle_ry_rad",
                    "bottle_rz_rad",
                ],
                low: vec![-1.0, -1.0, -1.0, -pi, -pi, -pi],
                high: vec![1.0, 1.0, 1.0, pi, pi, pi],
            },
            config,
            assets,
            template,
            handles,
            settling,
            bottle_rest,
            pipeline: PhysicsPipeline::new(),
            seeds: EpisodeSeeds::default(),
            episode: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PickUpConfig {
        &self.config
    }

    /// The scene's geometry.
    pub fn assets(&self) -> &SceneAssets {
        &self.assets
    }

    /// The true bottle frame in the world (standing at rest on the table).
    pub fn true_bottle(&self) -> Iso {
        self.bottle_rest
    }

    /// Runs the action `[h_pu_m, x_pu_m, phi_pu_rad]` with a given perceived bottle pose (world)
    /// and gripper error (the true TCP in the commanded TCP's frame), outside the reset/step
    /// cycle. Pass `trace` to record every step; an episode with a trace always runs its whole
    /// path.
    ///
    /// With `early_stop` the simulation ends once the failure is settled (the rules are in
    /// `settling.rs`): the fork stays clear of everything the bottle can reach for the rest of the
    /// path, and the bottle's energy is too low to change the verdict. The verdict and the grasp
    /// score are those of the whole path; the reported lift, tilt and displacement are the ones
    /// at the stop, and `steps` counts the steps simulated.
    pub fn simulate(
        &mut self,
        action: &[f64],
        perceived_bottle: &Iso,
        gripper_error: &Iso,
        trace: Option<&mut Vec<PickUpTraceSample>>,
    ) -> Result<PickUpOutcome> {
        self.action_space.check(action)?;
        Ok(self.execute(action, perceived_bottle, gripper_error, trace))
    }

    /// The approach frame: origin on the perceived neck axis at the neck plane, axes those of the
    /// TCP in the initial position (x from the bottle towards the gripper, along world −x).
    fn approach_frame(&self, perceived_bottle: &Iso) -> Iso {
        let neck = perceived_bottle * nalgebra::Point3::new(0.0, 0.0, self.config.motion.neck_plane_height_m);
        Iso::from_parts(neck.into(), Rot::from_axis_angle(&Vec3::z_axis(), std::f64::consts::PI))
    }

    /// The planned TCP path for `action`.
    fn plan(&self, action: &[f64], perceived_bottle: &Iso) -> Path {
        let (h, x, phi) = (action[0], action[1], action[2]);
        let m = &self.config.motion;
        let (v, w, t_min) = (m.speed_m_per_s, m.angular_speed_deg_per_s.to_radians(), m.min_phase_s);
        let a = self.approach_frame(perceived_bottle);
        let start = a * Iso::translation(m.approach_distance_m, 0.0, h);
        let in_slot = a * Iso::translation(m.approach_distance_m + x, 0.0, h);
        let pivot_point = (a * nalgebra::Point3::new(0.0, 0.0, h)).coords;
        let y_axis = a.rotation * Vec3::y();
        let circular = Pivot {
            point: pivot_point,
            // Φpu > 0 lowers the prongs' tips: a rotation by -Φpu about the TCP's y axis.
            axis: y_axis,
            angle_rad: -phi,
            lift: Vec3::new(0.0, 0.0, m.circular_lift_m),
        };
        let builder = Path::starting_at(start)
            .move_at(in_slot, v, w, t_min)
            .pivot_at(circular, v, w, t_min);
        let top = builder.current();
        let end = Iso::from_parts(
            (top.translation.vector + Vec3::new(0.0, 0.0, m.final_lift_m)).into(),
            top.rotation,
        );
        builder.move_at(end, v, w, t_min).hold(m.settle_s).build()
    }

    fn execute(
        &mut self,
        action: &[f64],
        perceived_bottle: &Iso,
        gripper_error: &Iso,
        mut trace: Option<&mut Vec<PickUpTraceSample>>,
    ) -> PickUpOutcome {
        let h = self.handles;
        let dt = self.assets.config.physics.dt_s;
        let max_speed = self.assets.config.physics.divergence_speed_m_per_s;
        let path = self.plan(action, perceived_bottle);
        let gripper_at = |t: f64| path.pose_at(t) * gripper_error;

        let mut world = self.template.clone();
        world.place_kinematic(h.gripper, &gripper_at(0.0));
        let steps = (path.duration_s() / dt).ceil() as u32;
        let mut max_lift = 0.0f64;
        let assets = Arc::clone(&self.assets);
        let rest_z = self.bottle_rest.translation.z;
        let clearance = |b: &Iso| clearance(&assets.config.bottle, rest_z, b);
        let early_stop = self.config.early_stop && trace.is_none();
        let mut settling = self.settling.episode(if early_stop { steps } else { 0 });
        let mut episode = Episode::new(
            world,
            std::mem::take(&mut self.pipeline),
            h.gripper,
            &[h.bottle],
            max_speed,
        );
        let run = episode.drive(steps, gripper_at, |w, k, t| {
            let rb = &w.bodies[h.bottle];
            let bottle = from_pose(rb.position());
            max_lift = max_lift.max(clearance(&bottle));
            if let Some(tr) = trace.as_deref_mut() {
                tr.push(PickUpTraceSample {
                    t_s: t,
                    bottle,
                    gripper: from_pose(w.bodies[h.gripper].position()),
                });
            }
            if early_stop && settling.settled(rb, &bottle, max_lift, k, &gripper_at, dt) {
                Observed::Decided
            } else {
                Observed::Continue
            }
        });
        let outcome = self.evaluate(episode.world(), max_lift, run.diverged, run.steps);
        self.pipeline = episode.into_parts().1;
        outcome
    }

    fn evaluate(&self, world: &SimWorld, max_lift: f64, diverged: bool, steps: u32) -> PickUpOutcome {
        let h = self.handles;
        let o = &self.config.outcome;
        let bottle = from_pose(world.bodies[h.bottle].position());
        let gripper = from_pose(world.bodies[h.gripper].position());
        let finite = bottle.translation.vector.iter().all(|c| c.is_finite());
        let lift = clearance(&self.assets.config.bottle, self.bottle_rest.translation.z, &bottle);
        let tilt = tilt_between(&Iso::identity(), &bottle);
        let displacement = (bottle.translation.vector.xy() - self.bottle_rest.translation.vector.xy()).norm();
        let diverged = diverged || !finite;
        let success = !diverged && lift >= o.min_lift_m;
        let failure = if diverged {
            FailureCause::Diverged
        } else if success {
            FailureCause::None
        } else if max_lift > o.lifted_threshold_m {
            FailureCause::Slipped
        } else if tilt > o.tipped_tilt_deg.to_radians() {
            FailureCause::Tipped
        } else if displacement > o.pushed_distance_m {
            FailureCause::PushedAway
        } else {
            FailureCause::Missed
        };
        let grasp_score = if success {
            self.grasp_score(&gripper, &bottle)
        } else {
            0.0
        };
        let nan_if = |x: f64| if diverged { f64::NAN } else { x };
        PickUpOutcome {
            success,
            grasp_score,
            failure,
            diverged,
            bottle_lift_m: nan_if(lift),
            max_lift_m: nan_if(max_lift),
            bottle_tilt_rad: nan_if(tilt),
            bottle_displacement_m: nan_if(displacement),
            steps,
        }
    }

    /// `G = max(0, 1 − d / prong_length) · max(0, 1 − θ / 45°)` (module docs).
    fn grasp_score(&self, gripper: &Iso, bottle: &Iso) -> f64 {
        let fork = &self.assets.config.fork;
        let rel = gripper.inverse() * bottle;
        let origin = rel.translation.vector;
        let axis = rel.rotation * Vec3::z();
        if axis.z < 1e-3 {
            return 0.0;
        }
        let at_tcp_height = origin - axis * (origin.z / axis.z);
        let d = ((at_tcp_height.x + fork.gap_m / 2.0).powi(2) + at_tcp_height.y.powi(2)).sqrt();
        let theta = axis.z.clamp(-1.0, 1.0).acos();
        let pos = (1.0 - d / fork.prong_length_m).max(0.0);
        let rot = (1.0 - theta / std::f64::consts::FRAC_PI_4).max(0.0);
        pos * rot
    }

    fn draw_episode(&self, seed: u64) -> DrawnEpisode {
        let mut rng = episode_rng(seed);
        let n = &self.config.noise;
        let true_bottle = self.true_bottle();
        let perceived_bottle = true_bottle * n.bottle.sample(n.model, &mut rng);
        let gripper_error = n.gripper.sample(n.model, &mut rng);
        let nominal_start = self.approach_frame(&true_bottle) * Iso::translation(0.1, 0.0, 0.0);
        let gripper_start = self.config.start_pose.sample(&nominal_start, &mut rng);
        let observation = PoseRecord::from(&(gripper_start.inverse() * perceived_bottle))
            .to_array()
            .to_vec();
        DrawnEpisode {
            perception: PickUpPerception {
                seed,
                true_bottle: PoseRecord::from(&true_bottle),
                perceived_bottle: PoseRecord::from(&perceived_bottle),
                gripper_error: PoseRecord::from(&gripper_error),
                gripper_start: PoseRecord::from(&gripper_start),
            },
            perceived_bottle,
            gripper_error,
            observation,
        }
    }
}

impl Env for PickUp {
    type ResetInfo = PickUpPerception;
    type StepInfo = PickUpInfo;

    fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f64>, PickUpPerception)> {
        let episode_seed = self.seeds.next(seed);
        let ep = self.draw_episode(episode_seed);
        let out = (ep.observation.clone(), ep.perception.clone());
        self.episode = Some(ep);
        Ok(out)
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<PickUpInfo>> {
        self.action_space.check(action)?;
        let ep = self.episode.take().ok_or(EnvError::ResetNeeded)?;
        let outcome = self.execute(action, &ep.perceived_bottle, &ep.gripper_error, None);
        let reward = if outcome.diverged {
            0.0
        } else if self.config.reward.use_grasp_score {
            outcome.grasp_score
        } else {
            f64::from(u8::from(outcome.success))
        };
        Ok(Step {
            observation: ep.observation,
            reward,
            terminated: !outcome.diverged,
            truncated: outcome.diverged,
            info: PickUpInfo {
                action: [action[0], action[1], action[2]],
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

/// Height of the bottle's lowest point above the table (whose top is `rest_z` below the bottom of
/// the standing bottle), taking the bottle as its cylindrical body: a bottle lying on its side has
/// its bottom centre one radius up but is not lifted.
fn clearance(b: &crate::scene_config::BottleConfig, rest_z: f64, bottle: &Iso) -> f64 {
    let axis = bottle.rotation * Vec3::z();
    let base = bottle.translation.z;
    let top = base + b.body_height_m * axis.z;
    let spread = b.body_radius_m * (1.0 - axis.z * axis.z).max(0.0).sqrt();
    base.min(top) - spread - rest_z
}

/// The template world: table, bottle standing settled at the origin, fork parked 1 m up.
fn build_template(assets: &SceneAssets) -> (SimWorld, Handles) {
    let cfg = &assets.config;
    let mut world = SimWorld::new(&cfg.physics);
    add_table(&mut world, assets);
    let (bottle, _) = add_bottle(&mut world, assets, &Iso::identity());
    let (gripper, _) = add_fork(&mut world, assets, &Iso::translation(0.0, 0.0, 1.0));
    world.settle(0.25);
    (world, Handles { bottle, gripper })
}
