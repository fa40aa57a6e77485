//! The Peg-in-Hole template world (table, settled crate, the bottle in the gripper) and the
//! handles of its bodies.

use rapier3d::prelude::*;

use crate::bottle::{bead_chamfer_m, neck_radius_at};
use crate::episode::{Episode, Observed};
use crate::math::{Iso, Rot, Vec3, from_pose};
use crate::scene::{
    SceneAssets, add_bottle, add_compliant_gripper, add_crate, add_fork, add_grasp, add_gripper, add_squeeze,
    add_table, squeeze_joint,
};
use crate::scene_config::{ArmModel, GraspModel};
use crate::sim_world::SimWorld;
use crate::trajectory::min_jerk;

#[derive(Clone, Copy)]
pub(super) struct Handles {
    pub(super) table: RigidBodyHandle,
    pub(super) crate_body: RigidBodyHandle,
    pub(super) bottle: RigidBodyHandle,
    pub(super) bottle_colliders: [ColliderHandle; 4],
    /// The kinematic body that follows the path: the gripper, or the flange of a compliant arm.
    pub(super) gripper: RigidBodyHandle,
    /// The body that holds the bottle: `gripper` itself, or the hand on a compliant arm's spring.
    pub(super) hand: RigidBodyHandle,
    /// The hand's rest pose in the gripper's frame (the identity for a rigid gripper; a compliant
    /// arm sags by the bottle's weight over its stiffness).
    pub(super) hand_in_gripper: Iso,
    /// The fingers' squeeze of the `fork` grasp, when it has one.
    pub(super) squeeze: Option<ImpulseJointHandle>,
}

/// The template world: table, crate settled, gripper parked 1 m up with the bottle in its grasp;
/// returns it with the bottle's rest pose in the gripper's TCP frame.
pub(super) fn build_template(assets: &SceneAssets) -> (SimWorld, Handles, Iso) {
    let cfg = &assets.config;
    let mut world = SimWorld::new(&cfg.physics);
    let table = add_table(&mut world, assets);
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
            table,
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

/// How long the carry takes to bring a fork pitched by the Pick-Up back to level, s. EST: a slow
/// transfer (the paper gives none); it is slow enough that the bottle slides in the slot under
/// its weight rather than being flung (a minimum-jerk turn of 45° in 1 s peaks at 1.4 rad/s).
pub(super) const CARRY_LEVEL_S: f64 = 1.0;

/// How far the bottle's origin may end below where it hangs in the template's fork and still
/// count as held after the carry, m: a bottle hanging by its bead sits within millimetres of it.
const CARRY_DROP_M: f64 = 0.02;

/// The deposit's carry: the bottle is in the parked fork's TCP frame at `held`, where the Pick-Up
/// left it, the fork tilted by `tilt` (in the world, the fork's orientation at the start). The fork turns back
/// to level with the fingers open, the bottle finds its rest in the slot, then the fingers close on
/// it there. Returns the world (everything at rest, the crate untouched) and the bottle's rest in
/// the TCP frame, or `None` when the bottle left the fork or the physics diverged.
pub(super) fn carry(
    template: &SimWorld,
    h: &Handles,
    assets: &SceneAssets,
    held: &Iso,
    tilt: &Rot,
) -> Option<(SimWorld, Iso)> {
    let cfg = &assets.config;
    let mut world = template.clone();
    if let Some(joint) = h.squeeze.and_then(|s| world.impulse_joints.get_mut(s, true)) {
        joint.data.set_enabled(false);
    }
    let park = from_pose(world.bodies[h.gripper].position());
    let pitched = |t: f64| {
        let s = min_jerk((t / CARRY_LEVEL_S).min(1.0));
        let turn = Rot::identity().slerp(tilt, 1.0 - s);
        Iso::from_parts(park.translation, turn * park.rotation)
    };
    world.place_kinematic(h.gripper, &pitched(0.0));
    if h.hand != h.gripper {
        world.place_at_rest(h.hand, &(pitched(0.0) * h.hand_in_gripper));
    }
    world.place_at_rest(h.bottle, &(pitched(0.0) * held));
    let dt = cfg.physics.dt_s;
    let steps = ((CARRY_LEVEL_S + FORK_HANG_SETTLE_S) / dt).ceil() as u32;
    let watched = [h.bottle, h.hand];
    let watch = if h.hand == h.gripper {
        &watched[..1]
    } else {
        &watched[..]
    };
    let mut episode = Episode::new(
        world,
        PhysicsPipeline::new(),
        h.gripper,
        watch,
        cfg.physics.divergence_speed_m_per_s,
    );
    if episode.drive(steps, pitched, |_, _, _| Observed::Continue).diverged {
        return None;
    }
    let mut world = episode.into_parts().0;
    let rest = park.inverse() * from_pose(world.bodies[h.bottle].position());
    // The bottle is a body of revolution: its turn about its own axis is a convention. The one
    // without a twist keeps the insertion's plan (the fork's open side towards the hole's -x)
    // as it is for a fresh grasp.
    let axis = rest.rotation * Vec3::z();
    let rest = Iso::from_parts(
        rest.translation,
        Rot::rotation_between(&Vec3::z(), &axis).unwrap_or_else(Rot::identity),
    );
    let nominal_z = (park.inverse() * from_pose(template.bodies[h.bottle].position()))
        .translation
        .z;
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(rest.translation.z >= nominal_z - CARRY_DROP_M) {
        return None;
    }
    if let Some(joint) = h.squeeze.and_then(|s| world.impulse_joints.get_mut(s, true)) {
        let neck_r = neck_radius_at(&cfg.bottle, -rest.translation.z);
        joint.data = squeeze_joint(&cfg.grasp.squeeze, cfg.materials.pad_friction, &rest, neck_r);
    }
    Some((world, rest))
}
