//! A live episode: a world being stepped, with its pipeline, the kinematic body that follows a
//! path, the bodies watched for divergence and the clock; and a read-only [`WorldView`] of it
//! for renderers and loggers.
//!
//! The one-step environments drive a whole planned path through [`Episode::drive`]; a
//! closed-loop environment calls [`Episode::step`] once per physics step with the pose its
//! controller commands, and looks at the world between steps.
//!
//! ```
//! use bottlegym_env::episode::{BodyRole, Episode};
//! use bottlegym_env::math::Iso;
//! use bottlegym_env::scene::{SceneAssets, add_fork, add_table};
//! use bottlegym_env::scene_config::SceneConfig;
//! use bottlegym_env::sim_world::SimWorld;
//! use rapier3d::prelude::PhysicsPipeline;
//!
//! let assets = SceneAssets::build(SceneConfig::default()).unwrap();
//! let mut world = SimWorld::new(&assets.config.physics);
//! let table = add_table(&mut world, &assets);
//! let (fork, _) = add_fork(&mut world, &assets, &Iso::translation(0.0, 0.0, 0.3));
//! let mut episode = Episode::new(world, PhysicsPipeline::new(), fork, &[], 10.0)
//!     .with_roles(&[(table, BodyRole::Table), (fork, BodyRole::Gripper)]);
//! episode.step(&Iso::translation(0.0, 0.0, 0.299));
//! let fork_z = episode.view().bodies().find(|b| b.role == BodyRole::Gripper).unwrap().pose.translation.z;
//! assert!((fork_z - 0.299).abs() < 1e-12);
//! assert_eq!(episode.steps(), 1);
//! ```

use rapier3d::prelude::*;

use crate::math::{Iso, Vec3, from_pose, from_vector, to_pose};
use crate::robot::{ArmDrive, ArmOutcome, Touched};
use crate::sim_world::SimWorld;

/// What a body is in the scene, for whoever looks at it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BodyRole {
    /// The fixed table.
    Table,
    /// The deposit crate.
    Crate,
    /// The bottle.
    Bottle,
    /// The body that follows the path: the gripper, or a compliant arm's flange.
    Gripper,
    /// A compliant arm's hand, on its spring behind the flange.
    Hand,
    /// A link of the robot arm (`robot.model = "ur5"`).
    Arm,
}

impl BodyRole {
    /// Its name in logs and files: `table`, `crate`, `bottle`, `gripper`, `hand`, `arm`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Table => "table",
            Self::Crate => "crate",
            Self::Bottle => "bottle",
            Self::Gripper => "gripper",
            Self::Hand => "hand",
            Self::Arm => "arm",
        }
    }
}

/// A world being stepped. Owns the world and the pipeline (hand the pipeline back with
/// [`Episode::into_parts`] to reuse its buffers).
pub struct Episode {
    world: SimWorld,
    pipeline: PhysicsPipeline,
    driven: RigidBodyHandle,
    watch: Vec<RigidBodyHandle>,
    max_speed: f64,
    roles: Vec<(RigidBodyHandle, BodyRole)>,
    arm: Option<ArmDrive>,
    recorder: Option<Recorder>,
    steps: u32,
    diverged: bool,
}

impl Episode {
    /// An episode of `world`, whose kinematic body `driven` follows the commanded poses; it has
    /// diverged when one of `watch` is no longer finite or faster than `max_speed` (see
    /// [`SimWorld::body_diverged`]).
    pub fn new(
        world: SimWorld,
        pipeline: PhysicsPipeline,
        driven: RigidBodyHandle,
        watch: &[RigidBodyHandle],
        max_speed: f64,
    ) -> Self {
        Self {
            world,
            pipeline,
            driven,
            watch: watch.to_vec(),
            max_speed,
            roles: Vec::new(),
            arm: None,
            recorder: None,
            steps: 0,
            diverged: false,
        }
    }

    /// Keeps a [`Snapshot`] of the view now and after every `every`-th physics step from now on
    /// (`None` or 0: none); [`Episode::take_recording`] hands them over.
    pub fn with_recording(mut self, every: Option<u32>) -> Self {
        self.recorder = every.filter(|&e| e > 0).map(|every| Recorder {
            every,
            frames: Vec::new(),
        });
        if self.recorder.is_some() {
            let mut first = self.snapshot(None);
            // No step has run since the bodies were placed: the narrow phase still holds the
            // template's contacts, at the places the bodies left.
            first.contacts.clear();
            if let Some(r) = self.recorder.as_mut() {
                r.frames.push(first);
            }
        }
        self
    }

    /// The snapshots recorded so far ([`Episode::with_recording`]), oldest first; the recording
    /// goes on empty.
    pub fn take_recording(&mut self) -> Vec<Snapshot> {
        self.recorder
            .as_mut()
            .map(|r| std::mem::take(&mut r.frames))
            .unwrap_or_default()
    }

    /// An owned copy of the view now; `commanded` is the pose the driven body was last sent to.
    pub fn snapshot(&self, commanded: Option<Iso>) -> Snapshot {
        Snapshot::of(&self.view(), self.time_s(), commanded)
    }

    /// Names the bodies a [`WorldView`] reports; bodies without a role are left out of it.
    pub fn with_roles(mut self, roles: &[(RigidBodyHandle, BodyRole)]) -> Self {
        self.roles = roles.to_vec();
        self
    }

    /// Carries the driven body on `arm`, if any (already in the world, [`ArmDrive::start`]):
    /// from now on a commanded pose is the arm's target, and the body goes where the arm's TCP
    /// gets. The links join the view as [`BodyRole::Arm`].
    pub fn with_arm(mut self, arm: Option<ArmDrive>) -> Self {
        if let Some(arm) = &arm {
            self.roles.extend(arm.links().iter().map(|&h| (h, BodyRole::Arm)));
        }
        self.arm = arm;
        self
    }

    /// The arm, when the driven body is on one.
    pub fn arm(&self) -> Option<&ArmDrive> {
        self.arm.as_ref()
    }

    /// What the arm (if any) did so far, for the episode's report.
    pub fn arm_outcome(&self) -> Option<ArmOutcome> {
        self.arm.as_ref().map(|a| {
            ArmOutcome::of(a.report(), |b| match self.role_of(b)? {
                BodyRole::Table => Some(Touched::Table),
                BodyRole::Crate => Some(Touched::Crate),
                BodyRole::Bottle => Some(Touched::Bottle),
                BodyRole::Gripper | BodyRole::Hand | BodyRole::Arm => None,
            })
        })
    }

    /// Whether the arm (if any) has stopped following the commanded poses.
    pub fn arm_stopped(&self) -> bool {
        self.arm.as_ref().is_some_and(ArmDrive::stopped_following)
    }

    /// The role of `body`, if it has one.
    pub fn role_of(&self, body: RigidBodyHandle) -> Option<BodyRole> {
        self.roles.iter().find(|(h, _)| *h == body).map(|&(_, r)| r)
    }

    /// Steps the world once, the driven body moving to `next` by the step's end (so rapier sees
    /// its velocity), and returns whether the episode has diverged (then or before).
    pub fn step(&mut self, next: &Iso) -> bool {
        self.advance(next);
        self.diverged = self.diverged || self.watched_diverged();
        self.diverged
    }

    fn advance(&mut self, next: &Iso) {
        let dt = self.world.params.dt;
        let t = f64::from(self.steps + 1) * dt;
        let reached = match self.arm.as_mut() {
            Some(arm) => arm.track(&mut self.world, next, dt, t),
            None => *next,
        };
        self.world.bodies[self.driven].set_next_kinematic_position(to_pose(&reached));
        self.world.step(&mut self.pipeline);
        self.steps += 1;
        if let Some(arm) = self.arm.as_mut() {
            arm.after_step(&self.world, t);
        }
        if self
            .recorder
            .as_ref()
            .is_some_and(|r| self.steps.is_multiple_of(r.every))
        {
            let shot = self.snapshot(Some(*next));
            if let Some(r) = self.recorder.as_mut() {
                r.frames.push(shot);
            }
        }
    }

    fn watched_diverged(&self) -> bool {
        self.watch.iter().any(|&b| self.world.body_diverged(b, self.max_speed))
    }

    /// Drives the body along `pose_at(t)` for `steps` steps of `dt` (each step given the pose at
    /// its end), calling `observe(world, k, t)` after step `k` (0-based) of this call, which ends
    /// at `t = (k + 1)·dt`. Stops early when a watched body diverges, when `observe` reports a
    /// non-finite reading ([`Observed::Diverged`]) or finds the outcome settled
    /// ([`Observed::Decided`]), and when the arm (if any) stops following the path
    /// ([`Episode::arm_stopped`]; before the first step if it could not reach the start).
    pub fn drive(
        &mut self,
        steps: u32,
        pose_at: impl Fn(f64) -> Iso,
        mut observe: impl FnMut(&SimWorld, u32, f64) -> Observed,
    ) -> Drive {
        let dt = self.world.params.dt;
        if self.arm_stopped() {
            return Drive {
                steps: 0,
                diverged: false,
            };
        }
        for k in 0..steps {
            let t = (k + 1) as f64 * dt;
            self.advance(&pose_at(t));
            let seen = observe(&self.world, k, t);
            if seen == Observed::Diverged || self.watched_diverged() {
                self.diverged = true;
                return Drive {
                    steps: k + 1,
                    diverged: true,
                };
            }
            if seen == Observed::Decided || self.arm_stopped() {
                return Drive {
                    steps: k + 1,
                    diverged: false,
                };
            }
        }
        Drive { steps, diverged: false }
    }

    /// Physics steps taken so far.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// Simulated time so far, in s.
    pub fn time_s(&self) -> f64 {
        f64::from(self.steps) * self.world.params.dt
    }

    /// Whether a watched body has diverged (or an observer said so).
    pub fn diverged(&self) -> bool {
        self.diverged
    }

    /// The world, read-only.
    pub fn world(&self) -> &SimWorld {
        &self.world
    }

    /// The world, to change it between steps (open the fingers, push a body).
    pub fn world_mut(&mut self) -> &mut SimWorld {
        &mut self.world
    }

    /// A read-only view of the bodies with a role and of the contacts between them.
    pub fn view(&self) -> WorldView<'_> {
        WorldView {
            world: &self.world,
            roles: &self.roles,
        }
    }

    /// The world and the pipeline back.
    pub fn into_parts(self) -> (SimWorld, PhysicsPipeline) {
        (self.world, self.pipeline)
    }
}

/// A body as a [`WorldView`] shows it.
#[derive(Debug, Clone)]
pub struct BodyView<'a> {
    /// What it is.
    pub role: BodyRole,
    /// Its frame in the world.
    pub pose: Iso,
    /// Its colliders: each one's shape and pose in the world.
    pub shapes: Vec<(&'a SharedShape, Iso)>,
}

/// A contact point between two bodies with roles, as of the last step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactView {
    /// The two bodies, in rapier's order.
    pub between: (BodyRole, BodyRole),
    /// The contact point in the world (on the first body's surface).
    pub point: Vec3,
    /// The contact normal in the world, from the first body towards the second.
    pub normal: Vec3,
    /// The normal force of the last step, in N.
    pub force_n: f64,
}

/// What renderers and loggers may see of a live world: poses, shapes and contacts, no handles.
pub struct WorldView<'a> {
    world: &'a SimWorld,
    roles: &'a [(RigidBodyHandle, BodyRole)],
}

impl<'a> WorldView<'a> {
    /// The view of `world`'s bodies named in `roles` (a world that no episode steps, such as a
    /// template before its episode starts).
    pub fn of(world: &'a SimWorld, roles: &'a [(RigidBodyHandle, BodyRole)]) -> Self {
        Self { world, roles }
    }

    /// The bodies with a role, in the order the roles were given.
    pub fn bodies(&self) -> impl Iterator<Item = BodyView<'a>> + '_ {
        let world = self.world;
        self.roles.iter().filter_map(move |&(h, role)| {
            let rb = world.bodies.get(h)?;
            let pose = from_pose(rb.position());
            // From the body's pose, not the collider's: rapier moves colliders with their body
            // only when it steps, and a body just placed (an episode's start) has not stepped.
            let shapes = rb
                .colliders()
                .iter()
                .filter_map(|&c| world.colliders.get(c))
                .map(|c| {
                    let at = c
                        .position_wrt_parent()
                        .map_or_else(|| from_pose(c.position()), |p| pose * from_pose(p));
                    (c.shared_shape(), at)
                })
                .collect();
            Some(BodyView { role, pose, shapes })
        })
    }

    /// The solver's contact points of the last step between bodies with roles (the points that
    /// carry force: see [`SimWorld::normal_force_between`] for why the others are left out).
    pub fn contacts(&self) -> Vec<ContactView> {
        let role_of = |c: ColliderHandle| {
            let parent = self.world.colliders.get(c)?.parent()?;
            self.roles.iter().find(|(h, _)| *h == parent).map(|&(_, r)| r)
        };
        let dt = self.world.params.dt;
        let mut out = Vec::new();
        for pair in self.world.narrow_phase.contact_pairs() {
            let (Some(a), Some(b)) = (role_of(pair.collider1), role_of(pair.collider2)) else {
                continue;
            };
            let Some(c1) = self.world.colliders.get(pair.collider1) else {
                continue;
            };
            for m in pair.solver_manifolds() {
                for sc in &m.data.solver_contacts {
                    let idx = sc.contact_indices()[0] as usize;
                    let Some(pt) = m.points.get(idx) else {
                        continue;
                    };
                    let point = from_pose(c1.position()) * nalgebra::Point3::from(from_vector(pt.local_p1));
                    out.push(ContactView {
                        between: (a, b),
                        point: point.coords,
                        normal: from_vector(m.data.normal),
                        force_n: pt.data.impulse / dt,
                    });
                }
            }
        }
        out
    }
}

/// A body of a [`Snapshot`].
#[derive(Debug, Clone)]
pub struct SnapshotBody {
    /// What it is.
    pub role: BodyRole,
    /// Its frame in the world.
    pub pose: Iso,
    /// Its colliders: each one's shape (shared with the world, not copied) and pose in the world.
    pub shapes: Vec<(SharedShape, Iso)>,
}

/// What a [`WorldView`] showed at one moment, owned: for renderers and loggers that look later
/// (a one-step environment's frames are shown after its step has run).
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// Simulated time of the episode, in s.
    pub t_s: f64,
    /// The bodies with a role, in the order the roles were given.
    pub bodies: Vec<SnapshotBody>,
    /// The contacts between them that carried force in the last step.
    pub contacts: Vec<ContactView>,
    /// The pose the driven body was commanded to in the last step (its planned path), if any.
    pub commanded: Option<Iso>,
}

impl Snapshot {
    /// An owned copy of `view` at episode time `t_s`.
    pub fn of(view: &WorldView<'_>, t_s: f64, commanded: Option<Iso>) -> Self {
        Self {
            t_s,
            bodies: view
                .bodies()
                .map(|b| SnapshotBody {
                    role: b.role,
                    pose: b.pose,
                    shapes: b.shapes.into_iter().map(|(s, at)| (s.clone(), at)).collect(),
                })
                .collect(),
            contacts: view.contacts(),
            commanded,
        }
    }

    /// The net contact force (N, world) that bodies of role `on` received from bodies of role
    /// `from` in the last step, and the mean of its contact points weighted by force; `None`
    /// without such a contact.
    pub fn force_on(&self, on: BodyRole, from: BodyRole) -> Option<(Vec3, Vec3)> {
        let mut force = Vec3::zeros();
        let mut point = Vec3::zeros();
        let mut weight = 0.0;
        for c in &self.contacts {
            // The normal points from the first body to the second.
            let sign = match c.between {
                (a, b) if a == from && b == on => 1.0,
                (a, b) if a == on && b == from => -1.0,
                _ => continue,
            };
            force += sign * c.force_n * c.normal;
            point += c.force_n * c.point;
            weight += c.force_n;
        }
        (weight > 0.0).then(|| (force, point / weight))
    }
}

/// What a task records of its executed episodes: the stride asked for and the last episode's
/// snapshots.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    every: Option<u32>,
    frames: Vec<Snapshot>,
}

impl Recording {
    /// Physics steps per snapshot (`None`: no recording), for [`Episode::with_recording`].
    pub fn every(&self) -> Option<u32> {
        self.every
    }

    /// Records every `every` physics steps from the next episode on; forgets what was kept.
    pub fn set_every(&mut self, every: Option<u32>) {
        self.every = every;
        self.frames.clear();
    }

    /// The last episode's snapshots.
    pub fn frames(&self) -> &[Snapshot] {
        &self.frames
    }

    /// Keeps `episode`'s snapshots as the last episode's.
    pub fn keep(&mut self, episode: &mut Episode) {
        self.frames = episode.take_recording();
    }
}

/// The snapshots an [`Episode`] keeps ([`Episode::with_recording`]).
struct Recorder {
    every: u32,
    frames: Vec<Snapshot>,
}

/// What the observer of a [`Episode::drive`] makes of the step just taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Observed {
    /// Go on driving.
    Continue,
    /// A reading is not finite: the physics diverged.
    Diverged,
    /// Nothing the rest of the path does can change the outcome any more: stop here.
    Decided,
}

/// How a [`Episode::drive`] ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Drive {
    /// Steps simulated.
    pub steps: u32,
    /// The run stopped because the physics diverged.
    pub diverged: bool,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{SceneAssets, add_bottle, add_gripper, add_table};
    use crate::scene_config::SceneConfig;

    /// A bottle standing on the table, a parked gripper driven by the episode.
    fn standing_bottle() -> (Episode, f64, RigidBodyHandle) {
        let assets = SceneAssets::build(SceneConfig::default()).unwrap();
        let mut world = SimWorld::new(&assets.config.physics);
        let table = add_table(&mut world, &assets);
        let (bottle, _) = add_bottle(&mut world, &assets, &Iso::identity());
        let gripper = add_gripper(&mut world, &Iso::translation(0.0, 0.0, 1.0));
        let mass = assets.bottle.mass_properties.mass();
        let episode = Episode::new(world, PhysicsPipeline::new(), gripper, &[bottle], 10.0).with_roles(&[
            (table, BodyRole::Table),
            (bottle, BodyRole::Bottle),
            (gripper, BodyRole::Gripper),
        ]);
        (episode, mass, bottle)
    }

    #[test]
    fn the_views_contact_forces_carry_the_standing_bottles_weight() {
        let (mut ep, mass, _) = standing_bottle();
        let parked = Iso::translation(0.0, 0.0, 1.0);
        for _ in 0..120 {
            assert!(!ep.step(&parked));
        }
        let contacts = ep.view().contacts();
        assert!(!contacts.is_empty());
        // Each normal points from the first body to the second: the table's push on the bottle
        // is up whichever order rapier keeps the pair in.
        let up: f64 = contacts
            .iter()
            .map(|c| {
                let sign = if c.between.0 == BodyRole::Table { 1.0 } else { -1.0 };
                assert!(matches!(
                    c.between,
                    (BodyRole::Table, BodyRole::Bottle) | (BodyRole::Bottle, BodyRole::Table)
                ));
                sign * c.force_n * c.normal.z
            })
            .sum();
        let weight = mass * 9.81;
        assert!(
            (up - weight).abs() < 0.02 * weight,
            "contacts carry {up:.3} N of a {weight:.3} N bottle"
        );
        // The contact points lie on the table top.
        assert!(contacts.iter().all(|c| c.point.z.abs() < 1e-3), "{contacts:?}");
    }

    #[test]
    fn the_view_shows_each_role_with_its_pose_and_shapes_and_the_clock_counts_steps() {
        let (mut ep, _, _) = standing_bottle();
        let to = Iso::translation(0.01, 0.0, 1.0);
        ep.step(&to);
        let bodies: Vec<_> = ep.view().bodies().collect();
        assert_eq!(
            bodies.iter().map(|b| b.role).collect::<Vec<_>>(),
            [BodyRole::Table, BodyRole::Bottle, BodyRole::Gripper]
        );
        assert_eq!(bodies[2].pose.translation.vector, to.translation.vector);
        assert_eq!(bodies[1].shapes.len(), 4, "the bottle's four convex pieces");
        assert!(bodies[2].shapes.is_empty());
        assert_eq!(ep.steps(), 1);
        assert_eq!(ep.time_s(), ep.world().params.dt);
    }

    #[test]
    fn a_watched_body_thrown_past_the_divergence_speed_ends_the_episode() {
        let (mut ep, _, bottle) = standing_bottle();
        let parked = Iso::translation(0.0, 0.0, 1.0);
        assert!(!ep.step(&parked));
        ep.world_mut().bodies[bottle].set_linvel(Vector::new(50.0, 0.0, 0.0), true);
        assert!(ep.step(&parked));
        assert!(ep.diverged());
        // Diverged stays diverged, even once the body is calm again.
        ep.world_mut().bodies[bottle].set_linvel(Vector::ZERO, true);
        assert!(ep.step(&parked));
    }
}
