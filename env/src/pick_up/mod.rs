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
//! The fork follows the path exactly, or, with `robot.model = "ur5"`, where the UR5 gets it
//! through differential IK ([`crate::robot::ArmDrive`]): a path it cannot follow fails as
//! `unreachable`, and `outcome.arm` carries its joint speeds, IK residual and link contacts.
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
//!   `G = max(0, 1 − d / d₀) · max(0, 1 − θ / θ₀)`, where d is the horizontal distance, in
//!   the TCP frame, between the bottle's axis at the TCP's height and the ideal axis (a neck
//!   resting against the palm, at x = −gap/2, y = 0), θ the angle between the bottle's axis and
//!   the TCP's z axis, and the scales d₀ = `prong_length_m` and θ₀ = 45° unless
//!   `reward.grasp_score_length_m` / `reward.grasp_score_angle_deg` say otherwise (the paper
//!   does not define G beyond "the more alignment, the higher the score", §3.2);
//! - failure cause, the first that applies: `diverged`; `slipped` (the bottle was lifted at some
//!   point but is not held at the end); `tipped` (it ends tilted more than `tipped_tilt_deg`);
//!   `pushed_away` (it ends standing, moved more than `pushed_distance_m`); `missed`.
//!
//! ## Control environment
//!
//! [`PickUpControl`] steps this scene by TCP deltas
//! ([`crate::control`] has the loop, the spaces and the reward):
//!
//! * start: the primitive's initial position with Hpu = 0, the TCP `approach_distance_m` from
//!   the **perceived** neck axis at the neck plane, spread by `control.start_pose`; the command
//!   is the believed TCP, the true one is off by `noise.gripper`'s error;
//! * target in the observation: the perceived bottle in the TCP frame (`bottle_*`);
//! * success: the bottle's lowest point `outcome.min_lift_m` above the table, held for
//!   `control.success_hold_s`;
//! * the protective stop watches the fork's contact force on the bottle;
//! * `tipped`: the bottle lies on the table (tilted beyond `tipped_tilt_deg`, not lifted);
//!   `hit_table`: a fork collider below the table top (a kinematic fork and the fixed table do
//!   not collide, so the environment ends the episode instead);
//! * dense reward: d is the TCP's distance from the grasp (the neck against the palm at the
//!   neck plane) plus the lift still missing, θ the angle between the TCP's and the bottle's
//!   axes.
//!
//! ## Version history
//!
//! * v1: presets (`paper` default, see [`crate::preset`]).
//! * v0: the original scene, reachable as preset `"v0"`.

mod config;
mod control;
mod outcome;
mod plan;
mod settling;
mod world;

pub use config::*;
pub use control::PickUpControl;
pub use outcome::*;

use std::sync::Arc;

use rapier3d::prelude::*;

use crate::episode::{BodyRole, Episode, Observed, Snapshot};
use crate::error::Result;
use crate::math::{Iso, PoseRecord, Vec3, from_pose, tilt_between};
use crate::noise::NoiseModel;
use crate::rng::episode_rng;
use crate::robot::ArmOutcome;
use crate::scene::SceneAssets;
use crate::servo::{self, MarkerModel};
use crate::sim_world::SimWorld;
use crate::spaces::BoxSpace;
use crate::task_world::TaskWorld;
use settling::Settling;

use crate::param_env::{ParamEnv, ParamTask, TaskParts, idle_snapshot, observe_from_start, task_accessors};
use crate::render::ViewTarget;
use plan::{approach_frame, plan};
use world::{Handles, build_template, clearance};
/// The frames of a drawn episode that the execution plans from and runs in.
pub struct PickUpDraw {
    perceived_bottle: Iso,
    gripper_error: Iso,
}

/// The Pick-Up parameter environment: one step executes one whole pick-up.
pub struct PickUpTask {
    config: PickUpConfig,
    world: TaskWorld,
    handles: Handles,
    settling: Settling,
    bottle_rest: Iso,
    parts: TaskParts,
}

impl PickUpTask {
    /// Builds the task: validates `config`, builds the hulls and a template world with the bottle
    /// settled on the table.
    pub fn new(config: PickUpConfig) -> Result<Self> {
        config.validate()?;
        let assets = SceneAssets::build(config.scene.clone())?;
        let (template, handles) = build_template(&assets);
        let bottle_rest = from_pose(template.bodies[handles.bottle].position());
        let rest_com_z = template.bodies[handles.bottle].center_of_mass().z;
        let settling = Settling::new(&assets, &config.outcome, &bottle_rest, rest_com_z);
        let b = &config.action_bounds;
        let robot = config.robot.build()?;
        let action_space = BoxSpace {
            names: vec!["h_pu_m", "x_pu_m", "phi_pu_rad"],
            low: vec![b.h_pu_m[0], b.x_pu_m[0], b.phi_pu_deg[0].to_radians()],
            high: vec![b.h_pu_m[1], b.x_pu_m[1], b.phi_pu_deg[1].to_radians()],
        };
        let observation_space = BoxSpace::relative_pose(crate::math::pose_names!("bottle"));
        let parts = TaskParts::new(action_space, observation_space, assets.config.physics.dt_s);
        Ok(Self {
            world: TaskWorld::new(assets, template, robot),
            config,
            handles,
            settling,
            bottle_rest,
            parts,
        })
    }

    /// The scene's geometry.
    pub fn assets(&self) -> &SceneAssets {
        &self.world.assets
    }

    /// The template world every episode starts from (a copy of it): the bottle standing settled on the table and the fork parked 1 m up. For renderers,
    /// loggers and what-if studies that want to step a world of their own.
    pub fn template(&self) -> &SimWorld {
        &self.world.template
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
        self.parts.action_space().check(action)?;
        Ok(self.run(action, perceived_bottle, gripper_error, trace).0)
    }

    /// Executes the (checked) `action` of a drawn episode as [`ParamTask::execute`] and also
    /// returns where the bottle ends in the fork: its pose in the true TCP frame, and the fork's
    /// tilt (the turn taking the world's vertical, in the TCP frame, onto the TCP's z axis). The
    /// deposit carries both on.
    pub fn execute_holding(&mut self, action: &[f64], ep: &PickUpDraw) -> (PickUpOutcome, Iso, crate::math::Rot) {
        let (outcome, (held, tilt)) = self.run(action, &ep.perceived_bottle, &ep.gripper_error, None);
        (outcome, held, tilt)
    }

    /// Where the bottle is in `world`'s fork: its pose in the fork's TCP frame, and the fork's
    /// tilt (the turn taking the world's vertical, in the TCP frame, onto the TCP's z axis), as
    /// [`Self::execute_holding`] reports them at a Pick-Up's end.
    pub fn held_in_fork(&self, world: &SimWorld) -> (Iso, crate::math::Rot) {
        let h = self.handles;
        let end = |b: RigidBodyHandle| from_pose(world.bodies[b].position());
        let (gripper, bottle) = (end(h.gripper), end(h.bottle));
        // The turn that brings the world's vertical, seen from the TCP, onto the TCP's z: the
        // fork's pitch (and roll) without its heading, which the carry does not keep.
        let up = gripper.rotation.inverse() * Vec3::z();
        let tilt = crate::math::Rot::rotation_between(&up, &Vec3::z()).unwrap_or_else(crate::math::Rot::identity);
        (gripper.inverse() * bottle, tilt)
    }

    fn run(
        &mut self,
        action: &[f64],
        perceived_bottle: &Iso,
        gripper_error: &Iso,
        mut trace: Option<&mut Vec<PickUpTraceSample>>,
    ) -> (PickUpOutcome, (Iso, crate::math::Rot)) {
        let h = self.handles;
        let dt = self.world.assets.config.physics.dt_s;
        let path = plan(&self.config.motion, action, perceived_bottle);
        let gripper_at = |t: f64| path.pose_at(t) * gripper_error;

        let mut world = self.world.template.clone();
        world.place_kinematic(h.gripper, &gripper_at(0.0));
        let mut episode = self.start_episode(world).with_recording(self.parts.recording().every());
        let steps = (path.duration_s() / dt).ceil() as u32;
        let mut max_lift = 0.0f64;
        let assets = Arc::clone(&self.world.assets);
        let rest_z = self.bottle_rest.translation.z;
        let clearance = |b: &Iso| clearance(&assets.config.bottle, rest_z, b);
        // The settling rules know the fork's path, not the arm's links: with an arm the whole path
        // runs; so it does when recorded, for a picture of all of it (the verdict is the same).
        let early_stop = self.config.early_stop
            && trace.is_none()
            && self.world.robot.is_none()
            && self.parts.recording().every().is_none();
        let mut settling = self.settling.episode(if early_stop { steps } else { 0 });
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
        let arm = episode.arm_outcome();
        let outcome = self.evaluate(episode.world(), max_lift, run.diverged, run.steps, arm);
        let held = self.held_in_fork(episode.world());
        self.parts.recording_mut().keep(&mut episode);
        self.world.end(episode);
        (outcome, held)
    }

    /// An episode of `world` (a copy of the template with the fork placed), with the arm (if
    /// any) holding the fork where it is.
    fn start_episode(&mut self, world: SimWorld) -> Episode {
        let h = self.handles;
        let g0 = from_pose(world.bodies[h.gripper].position());
        let roles = [
            (h.table, BodyRole::Table),
            (h.bottle, BodyRole::Bottle),
            (h.gripper, BodyRole::Gripper),
        ];
        self.world
            .episode(world, &g0, h.gripper, &[h.gripper], &[h.bottle], &roles)
    }

    fn evaluate(
        &self,
        world: &SimWorld,
        max_lift: f64,
        diverged: bool,
        steps: u32,
        arm: Option<ArmOutcome>,
    ) -> PickUpOutcome {
        let h = self.handles;
        let o = &self.config.outcome;
        let bottle = from_pose(world.bodies[h.bottle].position());
        let gripper = from_pose(world.bodies[h.gripper].position());
        let finite = bottle.translation.vector.iter().all(|c| c.is_finite());
        let lift = clearance(
            &self.world.assets.config.bottle,
            self.bottle_rest.translation.z,
            &bottle,
        );
        let tilt = tilt_between(&Iso::identity(), &bottle);
        let displacement = (bottle.translation.vector.xy() - self.bottle_rest.translation.vector.xy()).norm();
        let diverged = diverged || !finite;
        let unreachable = arm.is_some_and(|a| a.unreachable.is_some());
        let success = !diverged && !unreachable && lift >= o.min_lift_m;
        let failure = if diverged {
            FailureCause::Diverged
        } else if unreachable {
            FailureCause::Unreachable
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
            arm,
        }
    }

    /// `G = max(0, 1 − d / d₀) · max(0, 1 − θ / θ₀)` (module docs).
    fn grasp_score(&self, gripper: &Iso, bottle: &Iso) -> f64 {
        let fork = &self.world.assets.config.fork;
        let reward = &self.config.reward;
        let rel = gripper.inverse() * bottle;
        let origin = rel.translation.vector;
        let axis = rel.rotation * Vec3::z();
        if axis.z < 1e-3 {
            return 0.0;
        }
        let at_tcp_height = origin - axis * (origin.z / axis.z);
        let d = ((at_tcp_height.x + fork.gap_m / 2.0).powi(2) + at_tcp_height.y.powi(2)).sqrt();
        let theta = axis.z.clamp(-1.0, 1.0).acos();
        let pos = (1.0 - d / reward.grasp_length_m(fork.prong_length_m)).max(0.0);
        let rot = (1.0 - theta / reward.grasp_angle_rad()).max(0.0);
        pos * rot
    }
}

/// The Pick-Up parameter environment: one step executes one whole pick-up.
pub type PickUp = ParamEnv<PickUpTask>;

impl ParamTask for PickUpTask {
    type Config = PickUpConfig;
    type Perception = PickUpPerception;
    type Draw = PickUpDraw;
    type Outcome = PickUpOutcome;
    type Info = PickUpInfo;

    task_accessors!();

    fn draw(&self, seed: u64) -> (Vec<f64>, PickUpPerception, PickUpDraw) {
        let mut rng = episode_rng(seed);
        let n = &self.config.noise;
        let true_bottle = self.true_bottle();
        let nominal_start = approach_frame(&self.config.motion, &true_bottle) * Iso::translation(0.1, 0.0, 0.0);
        let (bottle_error, gripper_error, servo) = if n.model == NoiseModel::Servo {
            let run = servo::servo_to(
                &n.servo,
                &MarkerModel::ALVAR_4CM,
                &true_bottle,
                &nominal_start,
                &mut rng,
            );
            // Positions only, as the other models: the action's rotation is predefined (§3.3).
            // The robot believes its gripper where the tool's marker reads, so the true TCP is
            // that far the other way, in the TCP's axes.
            let believed = servo::in_axes(&run.tool_error, &true_bottle.rotation, &nominal_start.rotation);
            (
                Iso::from(run.object_error.translation),
                Iso::from(believed.translation.inverse()),
                Some(run.report),
            )
        } else {
            let bottle_error = n.bottle.sample(n.model, &mut rng);
            (bottle_error, n.gripper.sample(n.model, &mut rng), None)
        };
        let perceived_bottle = true_bottle * bottle_error;
        let (gripper_start, observation) =
            observe_from_start(&self.config.start_pose, &nominal_start, &perceived_bottle, &mut rng);
        let perception = PickUpPerception {
            seed,
            true_bottle: PoseRecord::from(&true_bottle),
            perceived_bottle: PoseRecord::from(&perceived_bottle),
            gripper_error: PoseRecord::from(&gripper_error),
            gripper_start: PoseRecord::from(&gripper_start),
            servo,
        };
        let draw = PickUpDraw {
            perceived_bottle,
            gripper_error,
        };
        (observation, perception, draw)
    }

    fn execute(&mut self, action: &[f64], ep: &PickUpDraw) -> PickUpOutcome {
        self.run(action, &ep.perceived_bottle, &ep.gripper_error, None).0
    }

    fn diverged(outcome: &PickUpOutcome) -> bool {
        outcome.diverged
    }

    fn reward(&self, outcome: &PickUpOutcome) -> f64 {
        if self.config.reward.use_grasp_score {
            outcome.grasp_score
        } else {
            f64::from(u8::from(outcome.success))
        }
    }

    fn info(action: &[f64], perception: PickUpPerception, outcome: PickUpOutcome) -> PickUpInfo {
        PickUpInfo {
            action: [action[0], action[1], action[2]],
            perception,
            outcome,
        }
    }

    fn idle_snapshot(&self) -> Snapshot {
        // The fork waits for the action's start pose: the bottle standing on the table.
        let h = self.handles;
        let roles = [(h.table, BodyRole::Table), (h.bottle, BodyRole::Bottle)];
        idle_snapshot(&self.world.template, &roles)
    }

    fn view_target(&self) -> ViewTarget {
        // The standing bottle's top: the grasp below it, the lifted bottle above it.
        let top = self.bottle_rest * nalgebra::Point3::new(0.0, 0.0, self.world.assets.config.bottle.height_m);
        ViewTarget {
            focus: top.coords,
            force: (BodyRole::Bottle, BodyRole::Gripper),
        }
    }
}
