//! The wrist's force/torque sensor: the wrench the held bottle exerts on the hand, from the
//! bottle's Newton–Euler balance over a control step.
//!
//! Everything that acts on the bottle is gravity, the hand (prongs, pads, squeeze or grasp
//! joint) and the rest of the world (crate, table). rapier reports the last exactly (the solver's
//! contact impulses), and the bottle's change of momentum is exact too, so the hand's share is
//! what remains: `F_hand = Δp/T − m·g − F_world`, `τ_hand = ΔL/T − τ_world` about the centre of
//! mass. This holds whatever holds the bottle (contacts, joint motors, both), which summing the
//! hand's own contacts would not: the squeeze is a joint, whose motor impulses rapier keeps for
//! the last substep only. A physical sensor reads the reaction, `−F_hand`, at the TCP.

use rapier3d::prelude::*;

use crate::math::{Iso, Vec3, from_matrix, from_vector};
use crate::sim_world::SimWorld;

/// The force (N) and torque (N·m, about `about`) that everything but `hand` exerts on `body`
/// by contact in the last step.
pub(crate) fn world_contact_wrench(
    world: &SimWorld,
    body: RigidBodyHandle,
    hand: RigidBodyHandle,
    about: &Vec3,
) -> (Vec3, Vec3) {
    let dt = world.params().dt;
    let (mut force, mut torque) = (Vec3::zeros(), Vec3::zeros());
    let Some(rb) = world.bodies().get(body) else {
        return (force, torque);
    };
    for &c in rb.colliders() {
        for sc in world.solver_contacts_on(c) {
            let parent = world.colliders().get(sc.other).and_then(|o| o.parent());
            if parent == Some(hand) || parent == Some(body) {
                continue;
            }
            let f = -sc.normal * (sc.impulse / dt) + sc.friction_n;
            force += f;
            torque += (sc.point - about).cross(&f);
        }
    }
    (force, torque)
}

/// The linear and angular momentum of a body in the world.
fn momentum(world: &SimWorld, body: RigidBodyHandle) -> (Vec3, Vec3, Vec3) {
    let rb = &world.bodies()[body];
    let mass = rb.mass();
    let rot = crate::math::from_pose(rb.position()).rotation.to_rotation_matrix();
    let inertia_local = from_matrix(rb.mass_properties().local_mprops.reconstruct_inertia_matrix());
    let inertia = rot.matrix() * inertia_local * rot.matrix().transpose();
    let com = from_vector(rb.center_of_mass());
    (from_vector(rb.linvel()) * mass, inertia * from_vector(rb.angvel()), com)
}

/// The sensor over one control step: [`WristSensor::begin`], [`WristSensor::after_step`] after
/// each physics step, [`WristSensor::read`] at the end.
#[derive(Debug, Clone, Default)]
pub(crate) struct WristSensor {
    start: (Vec3, Vec3),
    force: Vec3,
    torque: Vec3,
    steps: u32,
}

impl WristSensor {
    /// Starts a control step of `body`.
    pub(crate) fn begin(world: &SimWorld, body: RigidBodyHandle) -> Self {
        let (p, l, _) = momentum(world, body);
        Self {
            start: (p, l),
            ..Self::default()
        }
    }

    /// Adds the last physics step's contacts of the world on `body`.
    pub(crate) fn after_step(&mut self, world: &SimWorld, body: RigidBodyHandle, hand: RigidBodyHandle) {
        let com = from_vector(world.bodies()[body].center_of_mass());
        let (f, t) = world_contact_wrench(world, body, hand, &com);
        self.force += f;
        self.torque += t;
        self.steps += 1;
    }

    /// The mean wrench `body` exerted on the hand over the steps since [`WristSensor::begin`]:
    /// `[fx, fy, fz, tx, ty, tz]` in the frame `tcp`, the torque about its origin. Zero before
    /// any step.
    pub(crate) fn read(&self, world: &SimWorld, body: RigidBodyHandle, tcp: &Iso) -> [f64; 6] {
        if self.steps == 0 {
            return [0.0; 6];
        }
        let n = f64::from(self.steps);
        let period = n * world.params().dt;
        let (p, l, com) = momentum(world, body);
        let gravity = from_vector(world.gravity);
        let mass = world.bodies()[body].mass();
        let hand_force = (p - self.start.0) / period - gravity * mass - self.force / n;
        let hand_torque_com = (l - self.start.1) / period - self.torque / n;
        // The bottle's reaction on the hand, about the TCP.
        let origin = tcp.translation.vector;
        let force = -hand_force;
        let torque = -(hand_torque_com + (com - origin).cross(&hand_force));
        let inv = tcp.rotation.inverse();
        let (f, t) = (inv * force, inv * torque);
        [f.x, f.y, f.z, t.x, t.y, t.z]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::to_pose;
    use crate::scene::{SceneAssets, add_bottle, add_table};
    use crate::scene_config::SceneConfig;

    /// A box at rest on a fixed 20° ramp: the ramp's normal force and its friction together
    /// carry the box's weight, straight up.
    #[test]
    fn a_resting_box_on_a_ramp_is_carried_by_normal_force_and_friction() {
        let assets = SceneAssets::build(SceneConfig::default()).unwrap();
        let mut world = SimWorld::new(&assets.config.physics);
        let slope = 20f64.to_radians();
        let ramp_pose = Iso::new(Vec3::zeros(), Vec3::new(slope, 0.0, 0.0));
        let ramp = world
            .bodies_mut()
            .insert(RigidBodyBuilder::fixed().pose(to_pose(&ramp_pose)));
        world.insert_collider(ColliderBuilder::cuboid(0.5, 0.5, 0.05).friction(1.0), ramp);
        let on_ramp = ramp_pose * Iso::translation(0.0, 0.0, 0.05 + 0.02);
        let block = world
            .bodies_mut()
            .insert(RigidBodyBuilder::dynamic().pose(to_pose(&on_ramp)).can_sleep(false));
        world.insert_collider(
            ColliderBuilder::cuboid(0.03, 0.03, 0.02).density(1000.0).friction(1.0),
            block,
        );
        world.settle(1.0);
        let mass = world.bodies()[block].mass();
        let com = from_vector(world.bodies()[block].center_of_mass());
        let (f, t) = world_contact_wrench(&world, block, ramp, &com);
        // `ramp` as the excluded hand would leave nothing: exclude another body instead.
        assert_eq!(f, Vec3::zeros());
        let nobody = RigidBodyHandle::invalid();
        let (f, t2) = world_contact_wrench(&world, block, nobody, &com);
        let weight = mass * 9.81;
        assert!(
            (f - Vec3::new(0.0, 0.0, weight)).norm() < 0.02 * weight,
            "ramp carries {f:?} of a {weight:.3} N block"
        );
        // Friction carries the weight's component along the slope, m·g·sin 20°.
        let n = ramp_pose.rotation * Vec3::z();
        let along = (f - n * f.dot(&n)).norm();
        assert!(
            (along - weight * slope.sin()).abs() < 0.03 * weight,
            "{along} N along the slope"
        );
        assert!(t.norm() == 0.0 && t2.norm() < 0.02 * weight * 0.03, "{t2:?}");
    }

    /// A bottle held still by nothing but the table reads no hand at all; the sensor's reading of
    /// a bottle in free fall is zero too (nothing holds it).
    #[test]
    fn nothing_holds_a_standing_bottle_or_a_falling_one() {
        let assets = SceneAssets::build(SceneConfig::default()).unwrap();
        let mut world = SimWorld::new(&assets.config.physics);
        let table = add_table(&mut world, &assets);
        let (bottle, _) = add_bottle(&mut world, &assets, &Iso::identity());
        let (falling, _) = add_bottle(&mut world, &assets, &Iso::translation(0.5, 0.0, 3.0));
        world.settle(0.5);
        let mut pipeline = PhysicsPipeline::new();
        let mut standing = WristSensor::begin(&world, bottle);
        let mut free = WristSensor::begin(&world, falling);
        for _ in 0..12 {
            world.step(&mut pipeline);
            standing.after_step(&world, bottle, table);
            free.after_step(&world, falling, table);
        }
        // `table` is the "hand" here: the table's push is what the sensor would read.
        let weight = assets.bottle.mass_properties.mass() * 9.81;
        let read = standing.read(&world, bottle, &Iso::identity());
        assert!((read[2] + weight).abs() < 0.02 * weight, "{read:?}");
        let read = free.read(&world, falling, &Iso::identity());
        assert!(read.iter().all(|v| v.abs() < 1e-6 * weight.max(1.0)), "{read:?}");
    }
}
