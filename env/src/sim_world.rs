//! The rapier world as one cloneable bundle, its solver settings and the force read-out.

use rapier3d::prelude::*;

use crate::math::Vec3;
use crate::scene_config::PhysicsConfig;

/// Every rapier set of one world, cloneable so that a reset is a copy of a template
/// (5-9 µs) rather than a rebuild (0.4-0.5 ms, mostly convex hulls). The sets are reached through
/// accessors; the pipeline's other state (islands, broad phase, CCD) stays inside.
#[derive(Clone)]
pub struct SimWorld {
    /// Solver settings.
    pub(crate) params: IntegrationParameters,
    /// Gravity.
    pub(crate) gravity: Vector,
    /// Sleeping and awake islands.
    pub(crate) islands: IslandManager,
    /// Broad phase.
    pub(crate) broad_phase: BroadPhaseBvh,
    /// Narrow phase, holding the contact pairs.
    pub(crate) narrow_phase: NarrowPhase,
    /// Bodies.
    pub(crate) bodies: RigidBodySet,
    /// Colliders.
    pub(crate) colliders: ColliderSet,
    /// Impulse joints.
    pub(crate) impulse_joints: ImpulseJointSet,
    /// Multibody joints (unused, required by the pipeline).
    pub(crate) multibody_joints: MultibodyJointSet,
    /// Soft bodies (unused, required by the pipeline).
    pub(crate) soft_bodies: SoftBodySet,
    /// Continuous collision detection.
    pub(crate) ccd_solver: CCDSolver,
}

impl SimWorld {
    /// The bodies.
    pub fn bodies(&self) -> &RigidBodySet {
        &self.bodies
    }
    /// The bodies, to move or push one between steps.
    pub fn bodies_mut(&mut self) -> &mut RigidBodySet {
        &mut self.bodies
    }
    /// The colliders.
    pub fn colliders(&self) -> &ColliderSet {
        &self.colliders
    }
    /// The colliders, to build a scene (insert them with [`SimWorld::insert_collider`]).
    pub fn colliders_mut(&mut self) -> &mut ColliderSet {
        &mut self.colliders
    }
    /// Inserts `collider` attached to `body`.
    pub fn insert_collider(&mut self, collider: impl Into<Collider>, body: RigidBodyHandle) -> ColliderHandle {
        self.colliders.insert_with_parent(collider, body, &mut self.bodies)
    }
    /// The impulse joints.
    pub fn impulse_joints(&self) -> &ImpulseJointSet {
        &self.impulse_joints
    }
    /// The impulse joints, to add one or to switch one off (a release).
    pub fn impulse_joints_mut(&mut self) -> &mut ImpulseJointSet {
        &mut self.impulse_joints
    }
    /// The contact pairs of the last step.
    pub fn narrow_phase(&self) -> &NarrowPhase {
        &self.narrow_phase
    }
    /// The solver settings.
    pub fn params(&self) -> &IntegrationParameters {
        &self.params
    }

    /// An empty world with the solver settings of `cfg`.
    pub fn new(cfg: &PhysicsConfig) -> Self {
        Self {
            params: integration_parameters(cfg),
            gravity: Vector::new(0.0, 0.0, -(cfg.gravity_m_per_s2)),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd_solver: CCDSolver::new(),
        }
    }

    /// Advances the world by one step of `params.dt`. The pipeline is workspace only: keep one per
    /// thread and reuse it.
    pub fn step(&mut self, pipeline: &mut PhysicsPipeline) {
        pipeline.step(
            self.gravity,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd_solver,
            &(),
            &(),
        );
    }

    /// Sum of the normal contact force magnitudes (N) between collider `on` and every collider
    /// attached to `body` during the last step.
    ///
    /// Only the solver's contacts of each manifold are counted: the other manifold points keep
    /// stale impulses from earlier steps, which `ContactPair::total_impulse` would add up (up to
    /// 12 N of phantom force measured, physics reference §3.2).
    pub fn normal_force_between(&self, on: ColliderHandle, body: RigidBodyHandle) -> f64 {
        let mut impulse = 0.0f64;
        for pair in self.narrow_phase.contact_pairs_with(on) {
            let other = if pair.collider1 == on {
                pair.collider2
            } else {
                pair.collider1
            };
            if self.colliders.get(other).and_then(|c| c.parent()) != Some(body) {
                continue;
            }
            for m in pair.solver_manifolds() {
                for sc in &m.data.solver_contacts {
                    let idx = sc.contact_indices()[0] as usize;
                    if let Some(pt) = m.points.get(idx) {
                        impulse += pt.data.impulse;
                    }
                }
            }
        }
        impulse / self.params.dt
    }

    /// The solver's contacts of the last step on collider `on`, as `(other collider, point,
    /// normal, normal impulse)` in the world: the normal points away from `on` and the impulse
    /// (N·s over the whole step) pushes `on` along `−normal`; plus, once per manifold, the
    /// friction on `on` as a force (N) at the centre of the manifold's points.
    ///
    /// Only solver contacts (see [`SimWorld::normal_force_between`]). rapier's "simplified"
    /// friction model keeps one friction row per manifold, and stores its impulse of the last
    /// substep only: the force is that impulse over the substep, exact for steady contact.
    pub(crate) fn solver_contacts_on(&self, on: ColliderHandle) -> Vec<SolverContactOn> {
        let mut out = Vec::new();
        let substep = self.params.dt / self.params.num_solver_iterations as f64;
        for pair in self.narrow_phase.contact_pairs_with(on) {
            let flip = pair.collider1 != on;
            let other = if flip { pair.collider1 } else { pair.collider2 };
            let Some(c1) = self.colliders.get(pair.collider1) else {
                continue;
            };
            let pose1 = crate::math::from_pose(c1.position());
            let sign = if flip { -1.0 } else { 1.0 };
            for m in pair.solver_manifolds() {
                let normal = crate::math::from_vector(m.data.normal) * sign;
                let (mut friction, mut centre, mut count) = (None, Vec3::zeros(), 0.0);
                for sc in &m.data.solver_contacts {
                    let idx = sc.contact_indices()[0] as usize;
                    let Some(pt) = m.points.get(idx) else {
                        continue;
                    };
                    let point = (pose1 * nalgebra::Point3::from(crate::math::from_vector(pt.local_p1))).coords;
                    // The friction impulse is stored as applied to the pair's first body, the
                    // same on every point of the manifold; it acts at the points' centre.
                    friction.get_or_insert(crate::math::from_vector(pt.data.warmstart_tangent_world));
                    centre += point;
                    count += 1.0;
                    out.push(SolverContactOn {
                        other,
                        point,
                        normal,
                        impulse: pt.data.impulse,
                        friction_n: Vec3::zeros(),
                    });
                }
                if let Some(tangent) = friction {
                    out.push(SolverContactOn {
                        other,
                        point: centre / count,
                        normal,
                        impulse: 0.0,
                        friction_n: tangent * (sign / substep),
                    });
                }
            }
        }
        out
    }

    /// Whether a body's state is no longer trustworthy: non-finite, or faster than `max_speed`.
    pub fn body_diverged(&self, body: RigidBodyHandle, max_speed: f64) -> bool {
        let Some(rb) = self.bodies.get(body) else {
            return true;
        };
        let p = rb.position();
        let finite = p.translation.is_finite() && p.rotation.is_finite();
        let v = rb.linvel().length();
        let w = rb.angvel().length();
        // Angular speed is judged at 0.1 m lever arm (a bottle's half length).
        !finite || !v.is_finite() || !w.is_finite() || v > max_speed || w * 0.1 > max_speed
    }

    /// Steps the world for `seconds` (rounded up to whole steps) with a fresh pipeline, so that a
    /// template world starts its episodes from bodies at rest.
    pub fn settle(&mut self, seconds: f64) {
        let mut pipeline = PhysicsPipeline::new();
        for _ in 0..(seconds / self.params.dt).ceil() as usize {
            self.step(&mut pipeline);
        }
    }

    /// Places a kinematic body at `pose` before the first step, with no velocity implied.
    pub fn place_kinematic(&mut self, body: RigidBodyHandle, pose: &crate::math::Iso) {
        let rb = &mut self.bodies[body];
        rb.set_position(crate::math::to_pose(pose), true);
        rb.set_next_kinematic_position(crate::math::to_pose(pose));
    }

    /// Places a dynamic body at `pose`, at rest.
    pub fn place_at_rest(&mut self, body: RigidBodyHandle, pose: &crate::math::Iso) {
        let rb = &mut self.bodies[body];
        rb.set_position(crate::math::to_pose(pose), true);
        rb.set_linvel(Vector::ZERO, true);
        rb.set_angvel(Vector::ZERO, true);
    }

    /// The world-frame linear velocity of a body.
    pub fn linvel(&self, body: RigidBodyHandle) -> Vec3 {
        crate::math::from_vector(self.bodies[body].linvel())
    }
}

/// One solver contact on a collider, from [`SimWorld::solver_contacts_on`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct SolverContactOn {
    /// The collider on the other side.
    pub other: ColliderHandle,
    /// The contact point in the world.
    pub point: Vec3,
    /// The contact normal in the world, pointing away from the collider asked about.
    pub normal: Vec3,
    /// The normal impulse of the step (N·s); the force on the collider is `−impulse/dt · normal`.
    pub impulse: f64,
    /// The friction force on the collider (N), on one entry per manifold (0 on the others).
    pub friction_n: Vec3,
}

/// Rapier's parameters for `cfg`: stiff contacts, small recycle window, simplified friction, no
/// CCD unless asked for.
pub fn integration_parameters(cfg: &PhysicsConfig) -> IntegrationParameters {
    IntegrationParameters {
        dt: cfg.dt_s,
        num_solver_iterations: cfg.substeps as usize,
        contact_softness: SpringCoefficients::new(cfg.contact_frequency_hz, cfg.contact_damping_ratio),
        static_contact_softness: SpringCoefficients::new(cfg.static_contact_frequency_hz, cfg.contact_damping_ratio),
        normalized_prediction_distance: cfg.prediction_distance_m,
        // A recycled manifold keeps its normal while the bodies drift; where the bottle's rim
        // crosses a divider's edge that frozen normal jams the insertion with hundreds of newtons.
        // Recycle only within a drift far below the clearance.
        contact_recycling: cfg.contact_recycle_distance_m > 0.0,
        normalized_contact_recycle_distance: cfg.contact_recycle_distance_m,
        friction_model: FrictionModel::Simplified,
        max_ccd_substeps: usize::from(cfg.ccd),
        ..IntegrationParameters::default()
    }
}
