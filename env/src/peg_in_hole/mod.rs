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
//!    bottom centre ends `insertion_stroke_m − Xpih` below the hole plane; or, with
//!    `insertion_end_depth_m` set, straight down to that depth below the hole plane.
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
//! With `robot.model = "ur5"` the UR5 executes the path through differential IK
//! ([`crate::robot::ArmDrive`]); a path it cannot follow fails as `unreachable`, and
//! `outcome.arm` carries its joint speeds, IK residual and link contacts.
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
//! marker the hole is found (`paper`, `robot`: `noise.hole_error_frame`, see [`HoleErrorFrame`]),
//! or a pivot at any lever between and beyond. The fork's open side faces the hole's −x;
//! `motion.fork_yaw_deg` turns the gripper about the bottle's axis to face it elsewhere.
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
//! ## Control environment
//!
//! [`PegInHoleControl`] steps this scene by TCP deltas
//! ([`crate::control`] has the loop, the spaces and the reward):
//!
//! * start: where the primitive's initial position would be with Φpih = 0: the bottle upright in
//!   the fingers, its bottom centre `approach_height_m` above the **perceived** hole, spread by
//!   `control.start_pose`;
//! * targets in the observation: the perceived hole (`hole_*`) and the perceived bottle in the
//!   TCP frame (`bottle_*`);
//! * success: this module's conditions in the crate's current hole frame (depth, lateral,
//!   tilt), held for `control.success_hold_s`, the bottle still in the fingers (no release);
//! * the protective stop watches the crate's contact force with the bottle and the hand;
//! * `dropped`: the bottle moved 3 cm or turned 30° in the hand from where it hung at the start;
//! * dense reward: d is the bottom centre's distance from the hole axis at `min_depth_m`
//!   (zero once deeper and on the axis), θ the bottle's tilt from the hole's axis.
//!
//! ## Version history
//!
//! * v1: presets (`paper` default, see [`crate::preset`]): the bottle held in the Pick-Up's fork
//!   with the fingers' squeeze, a 150 N protective stop, the evaluation at the end of the second
//!   linear motion, the hole's error on the crate's frame (`paper`); the release by tilting
//!   (`robot`); `outcome.stopped`.
//! * v0: the original scene, reachable as preset `"v0"`.

mod config;
mod control;
mod outcome;
mod plan;
mod world;

pub use config::*;
pub use control::PegInHoleControl;
pub use outcome::*;

use rapier3d::prelude::*;

use crate::episode::{BodyRole, Episode, Observed, Snapshot};
use crate::error::Result;
use crate::math::{Iso, PoseRecord, from_pose, tilt_between};
use crate::noise::NoiseModel;
use crate::rng::episode_rng;
use crate::robot::ArmOutcome;
use crate::scene::SceneAssets;
use crate::servo::{self, MarkerModel};
use crate::sim_world::SimWorld;
use crate::spaces::BoxSpace;
use crate::task_world::TaskWorld;

use crate::param_env::{ParamEnv, ParamTask, TaskParts, idle_snapshot, observe_from_start, task_accessors};
use crate::render::ViewTarget;
use plan::{Plan, plan};
use world::{Handles, build_template};
/// The frames of a drawn episode that the execution plans from and runs in.
pub struct PegInHoleDraw {
    true_hole: Iso,
    perceived_hole: Iso,
    true_bottle: Iso,
    perceived_bottle: Iso,
    /// The world the episode starts from when it is not the template: the one a carry left
    /// (the deposit's second stage).
    world: Option<Box<SimWorld>>,
}

/// A bottle carried to the insertion ([`PegInHoleTask::carry`]): the world it waits in, the
/// fingers closed on it, and its rest pose in the gripper's TCP frame.
pub struct Carried {
    world: SimWorld,
    bottle_in_gripper: Iso,
}

impl Carried {
    /// Where the bottle rests in the gripper's TCP frame after the carry (the truth the
    /// insertion runs with).
    pub fn bottle_in_gripper(&self) -> &Iso {
        &self.bottle_in_gripper
    }
}

/// The Peg-in-Hole parameter environment: one step executes one whole insertion.
pub struct PegInHoleTask {
    config: PegInHoleConfig,
    world: TaskWorld,
    handles: Handles,
    crate_rest: Iso,
    bottle_in_tcp: Iso,
    parts: TaskParts,
}

impl PegInHoleTask {
    /// Builds the task: validates `config`, builds the hulls and a template world with the crate
    /// settled on the table.
    pub fn new(config: PegInHoleConfig) -> Result<Self> {
        config.validate()?;
        let assets = SceneAssets::build(config.scene.clone())?;
        let (template, handles, bottle_in_tcp) = build_template(&assets);
        let crate_rest = from_pose(template.bodies[handles.crate_body].position());
        let robot = config.robot.build()?;
        let action_space = BoxSpace {
            names: vec!["x_pih_m", "phi_pih_rad"],
            low: vec![X_PIH_RANGE_M[0], PHI_PIH_RANGE_RAD[0]],
            high: vec![X_PIH_RANGE_M[1], PHI_PIH_RANGE_RAD[1]],
        };
        let observation_space = BoxSpace::relative_pose(crate::math::pose_names!("hole"));
        let parts = TaskParts::new(action_space, observation_space, assets.config.physics.dt_s);
        Ok(Self {
            world: TaskWorld::new(assets, template, robot),
            config,
            handles,
            crate_rest,
            bottle_in_tcp,
            parts,
        })
    }

    /// The scene's geometry.
    pub fn assets(&self) -> &SceneAssets {
        &self.world.assets
    }

    /// The template world every episode starts from (a copy of it): the crate settled on the table and the gripper parked 1 m up with the bottle in its grasp. For renderers,
    /// loggers and what-if studies that want to step a world of their own.
    pub fn template(&self) -> &SimWorld {
        &self.world.template
    }

    /// The true hole frame in the world (the crate at rest on the table).
    pub fn true_hole(&self) -> Iso {
        self.crate_rest * self.world.assets.crate_geometry.hole_in_crate
    }

    /// The hole frame the robot perceives when its perception of the hole is off by `error`, in
    /// the frame `noise.hole_error_frame` names (the hole's own, the crate's, or a pivot at a
    /// lever between and beyond).
    pub fn perceived_hole(&self, error: &Iso) -> Iso {
        let true_hole = self.true_hole();
        match self.config.noise.hole_error_frame {
            HoleErrorFrame::Hole => true_hole * error,
            HoleErrorFrame::Crate => {
                let hole_in_crate = self.world.assets.crate_geometry.hole_in_crate;
                true_hole * hole_in_crate.inverse() * error * hole_in_crate
            }
            HoleErrorFrame::LeverM(lever) => {
                let towards_crate = self
                    .world
                    .assets
                    .crate_geometry
                    .hole_in_crate
                    .inverse()
                    .translation
                    .vector;
                let p = towards_crate.normalize() * lever;
                let pivot = Iso::translation(p.x, p.y, p.z);
                true_hole * pivot * error * pivot.inverse()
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
    /// world, `perceived_bottle_in_gripper` in the TCP frame; the truth is [`PegInHoleTask::true_hole`]
    /// and [`PegInHoleTask::nominal_bottle_in_gripper`]. Pass `trace` to record every step.
    pub fn simulate(
        &mut self,
        action: &[f64],
        perceived_hole: &Iso,
        perceived_bottle_in_gripper: &Iso,
        trace: Option<&mut Vec<TraceSample>>,
    ) -> Result<PegInHoleOutcome> {
        self.parts.action_space().check(action)?;
        let frames = PegInHoleDraw {
            true_hole: self.true_hole(),
            perceived_hole: *perceived_hole,
            true_bottle: self.nominal_bottle_in_gripper(),
            perceived_bottle: *perceived_bottle_in_gripper,
            world: None,
        };
        Ok(self.run(action, &frames, trace))
    }

    /// Carries a bottle held at `held` in the gripper's TCP frame, the gripper's z axis turned by
    /// `tilt` from the vertical (where a Pick-Up left them), to the insertion: the fork turns back
    /// to level with the fingers open, the bottle settles in the slot, the fingers close on it
    /// there. `None` when the bottle leaves the fork on the way (or the physics diverged). Only
    /// the `fork` grasp carries a bottle: with the `joint` grasp this is `None`.
    pub fn carry(&self, held: &Iso, tilt: &crate::math::Rot) -> Option<Carried> {
        if self.world.assets.config.grasp.model != crate::scene_config::GraspModel::Fork {
            return None;
        }
        let (world, bottle_in_gripper) =
            world::carry(&self.world.template, &self.handles, &self.world.assets, held, tilt)?;
        Some(Carried {
            world,
            bottle_in_gripper,
        })
    }

    /// Draws episode `seed`'s perception for a carried bottle: as [`ParamTask::draw`], with the
    /// true bottle where the carry left it (the perceived one off it by `noise.bottle`, as seen on
    /// the bottle's marker) and the episode starting from the carry's world.
    pub fn draw_carried(&self, seed: u64, carried: Carried) -> (Vec<f64>, PegInHolePerception, PegInHoleDraw) {
        self.draw_with(seed, carried.bottle_in_gripper, Some(Box::new(carried.world)))
    }

    /// The draw of episode `seed` with the bottle truly at `true_bottle` in the gripper.
    fn draw_with(
        &self,
        seed: u64,
        true_bottle: Iso,
        world: Option<Box<SimWorld>>,
    ) -> (Vec<f64>, PegInHolePerception, PegInHoleDraw) {
        let mut rng = episode_rng(seed);
        let n = &self.config.noise;
        let true_hole = self.true_hole();
        let above = self.config.motion.start_height_m() - self.bottle_in_tcp.translation.z;
        let mut nominal_start = true_hole * Iso::translation(0.0, 0.0, above);
        if let Some(turn) = self.config.motion.fork_turn() {
            nominal_start *= turn;
        }
        let (hole_error, bottle_error, servo) = if n.model == NoiseModel::Servo {
            let run = servo::servo_to(
                &n.servo,
                &MarkerModel::CRATE_ARUCO,
                &true_hole,
                &nominal_start,
                &mut rng,
            );
            // The robot believes the end effector, and the bottle it holds, where the tool's
            // marker reads: the perceived bottle is off by that reading's error, in its axes.
            let bottle_rotation = nominal_start.rotation * true_bottle.rotation;
            let bottle_error = servo::in_axes(&run.tool_error, &true_hole.rotation, &bottle_rotation);
            (run.object_error, bottle_error, Some(run.report))
        } else {
            let hole_error = n.hole.sample(n.model, &mut rng);
            (hole_error, n.bottle.sample(n.model, &mut rng), None)
        };
        let perceived_hole = self.perceived_hole(&hole_error);
        let perceived_bottle = true_bottle * bottle_error;
        let (gripper_start, observation) =
            observe_from_start(&self.config.start_pose, &nominal_start, &perceived_hole, &mut rng);
        let perception = PegInHolePerception {
            seed,
            true_hole: PoseRecord::from(&true_hole),
            perceived_hole: PoseRecord::from(&perceived_hole),
            true_bottle_in_gripper: PoseRecord::from(&true_bottle),
            perceived_bottle_in_gripper: PoseRecord::from(&perceived_bottle),
            gripper_start: PoseRecord::from(&gripper_start),
            servo,
        };
        let draw = PegInHoleDraw {
            true_hole,
            perceived_hole,
            true_bottle,
            perceived_bottle,
            world,
        };
        (observation, perception, draw)
    }

    /// Runs `[x, phi]` planned from the perceived frames of `frames` in its true world.
    fn run(
        &mut self,
        action: &[f64],
        frames: &PegInHoleDraw,
        mut trace: Option<&mut Vec<TraceSample>>,
    ) -> PegInHoleOutcome {
        let (x, phi) = (action[0], action[1]);
        let (perceived_hole, perceived_bottle, true_bottle) =
            (&frames.perceived_hole, &frames.perceived_bottle, &frames.true_bottle);
        let m = self.config.motion;
        let h = self.handles;
        let dt = self.world.assets.config.physics.dt_s;
        let bottle_to_tcp = perceived_bottle.inverse();
        let Plan { path, release_at } = plan(
            &m,
            self.config.success.moment,
            &self.world.assets.config.fork,
            x,
            phi,
            perceived_bottle,
        );
        let stop_n = m.protective_stop_n.unwrap_or(f64::INFINITY);
        let mut stopped = false;
        let gripper_at = |t: f64| perceived_hole * path.pose_at(t) * bottle_to_tcp;

        let mut episode = self
            .start_episode(frames.world.as_deref(), &gripper_at(0.0), true_bottle)
            .with_recording(self.parts.recording().every());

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
            if to <= from || diverged || stopped || episode.arm_stopped() {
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
        let arm = episode.arm_outcome();
        let outcome = self.evaluate(episode.world(), max_force, diverged, stopped, done, arm);
        self.parts.recording_mut().keep(&mut episode);
        self.world.end(episode);
        outcome
    }

    /// A fresh episode of `base` (`None`: the template) with the (true) gripper at `g0` and the
    /// bottle at `g0 * true_bottle`, everything at rest.
    fn start_episode(&mut self, base: Option<&SimWorld>, g0: &Iso, true_bottle: &Iso) -> Episode {
        let h = self.handles;
        let watched = [h.bottle, h.crate_body, h.hand];
        // A rigid gripper is kinematic: nothing to watch.
        let watch = if h.hand == h.gripper {
            &watched[..2]
        } else {
            &watched[..]
        };
        let mut world = base.unwrap_or(&self.world.template).clone();
        world.place_kinematic(h.gripper, g0);
        if h.hand != h.gripper {
            world.place_at_rest(h.hand, &(g0 * h.hand_in_gripper));
        }
        world.place_at_rest(h.bottle, &(g0 * true_bottle));
        let mut roles = vec![
            (h.table, BodyRole::Table),
            (h.crate_body, BodyRole::Crate),
            (h.bottle, BodyRole::Bottle),
            (h.gripper, BodyRole::Gripper),
        ];
        if h.hand != h.gripper {
            roles.push((h.hand, BodyRole::Hand));
        }
        self.world
            .episode(world, g0, h.gripper, &[h.gripper, h.hand], watch, &roles)
    }

    fn evaluate(
        &self,
        world: &SimWorld,
        max_force: f64,
        diverged: bool,
        stopped: bool,
        steps: u32,
        arm: Option<ArmOutcome>,
    ) -> PegInHoleOutcome {
        let h = self.handles;
        let cap = self.config.reward.force_cap_n;
        let crate_end = from_pose(world.bodies[h.crate_body].position());
        let bottle_end = from_pose(world.bodies[h.bottle].position());
        let finite = |x: f64| if x.is_finite() { x } else { f64::NAN };
        if diverged || !bottle_end.translation.vector.iter().all(|c| c.is_finite()) {
            return PegInHoleOutcome {
                success: false,
                failure: PegInHoleFailure::Diverged,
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
                arm,
            };
        }
        let hole_end = crate_end * self.world.assets.crate_geometry.hole_in_crate;
        let rel = hole_end.inverse() * bottle_end;
        let p = rel.translation.vector;
        let depth = -p.z;
        let lateral = p.xy().norm();
        let tilt = tilt_between(&hole_end, &bottle_end);
        let s = &self.config.success;
        // A released bottle drops to the cell's floor.
        let max_depth = match self.config.motion.release_tilt_deg {
            Some(_) => self.world.assets.config.deposit_crate.divider_height_m + 0.005,
            None => s.max_depth_m,
        };
        // Each condition is written as "not passed" (`!(x <= bound)`), so that a NaN reading, which
        // no comparison passes, is a failure rather than a success.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let failure = if arm.is_some_and(|a| a.unreachable.is_some()) {
            PegInHoleFailure::Unreachable
        } else if stopped {
            PegInHoleFailure::Stopped
        } else if !(depth >= s.min_depth_m) {
            PegInHoleFailure::Stuck
        } else if !(depth <= max_depth) {
            PegInHoleFailure::TooDeep
        } else if !(lateral <= s.max_lateral_m) {
            PegInHoleFailure::OffAxis
        } else if !(tilt <= s.max_tilt_deg.to_radians()) {
            PegInHoleFailure::Tilted
        } else {
            PegInHoleFailure::None
        };
        PegInHoleOutcome {
            success: failure == PegInHoleFailure::None,
            failure,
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
            arm,
        }
    }
}

/// The Peg-in-Hole parameter environment: one step executes one whole insertion.
pub type PegInHole = ParamEnv<PegInHoleTask>;

impl ParamTask for PegInHoleTask {
    type Config = PegInHoleConfig;
    type Perception = PegInHolePerception;
    type Draw = PegInHoleDraw;
    type Outcome = PegInHoleOutcome;
    type Info = PegInHoleInfo;

    task_accessors!();

    fn draw(&self, seed: u64) -> (Vec<f64>, PegInHolePerception, PegInHoleDraw) {
        self.draw_with(seed, self.nominal_bottle_in_gripper(), None)
    }

    fn execute(&mut self, action: &[f64], ep: &PegInHoleDraw) -> PegInHoleOutcome {
        debug_assert_eq!(ep.true_hole, self.true_hole());
        self.run(action, ep, None)
    }

    fn diverged(outcome: &PegInHoleOutcome) -> bool {
        outcome.diverged
    }

    fn reward(&self, outcome: &PegInHoleOutcome) -> f64 {
        let r = &self.config.reward;
        f64::from(u8::from(outcome.success)) - r.force_penalty * outcome.max_force_n / r.force_cap_n
    }

    fn info(action: &[f64], perception: PegInHolePerception, outcome: PegInHoleOutcome) -> PegInHoleInfo {
        PegInHoleInfo {
            action: [action[0], action[1]],
            perception,
            outcome,
        }
    }

    fn idle_snapshot(&self) -> Snapshot {
        // The bottle and the gripper wait for the action's start pose: the empty crate.
        let h = self.handles;
        let roles = [(h.table, BodyRole::Table), (h.crate_body, BodyRole::Crate)];
        idle_snapshot(&self.world.template, &roles)
    }

    fn view_target(&self) -> ViewTarget {
        // Above the hole, where the held bottle's body is as it enters: hole and bottle in view.
        let above = self.true_hole() * nalgebra::Point3::new(0.0, 0.0, 0.1);
        ViewTarget {
            focus: above.coords,
            force: (BodyRole::Bottle, BodyRole::Crate),
        }
    }
}
