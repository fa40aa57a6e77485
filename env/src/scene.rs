//! Building the scene's bodies into a [`SimWorld`]: table, crate, bottle, gripper and grasp.
//!
//! World frame: z up, the table top is the plane z = 0, the crate stands centred on the origin
//! with its x axis along the world's.

use std::sync::Arc;

use rapier3d::prelude::*;

use crate::bottle::BottleShapes;
use crate::deposit_crate::CrateGeometry;
use crate::error::Result;
use crate::math::{Iso, to_pose};
use crate::scene_config::{ComplianceConfig, ForkConfig, GraspConfig, SceneConfig, SqueezeConfig};
use crate::sim_world::SimWorld;

/// The configuration with its geometry built (hulls computed once). Shared between the
/// environments of a vector env through an `Arc`.
pub struct SceneAssets {
    /// The validated configuration.
    pub config: SceneConfig,
    /// The bottle's convex pieces and mass properties.
    pub bottle: BottleShapes,
    /// The crate's cuboids and hole frame.
    pub crate_geometry: CrateGeometry,
}

impl SceneAssets {
    /// Validates `config` and builds its geometry.
    pub fn build(config: SceneConfig) -> Result<Arc<Self>> {
        config.validate()?;
        let bottle = BottleShapes::build(&config.bottle)?;
        let crate_geometry = CrateGeometry::build(&config.deposit_crate, &config.bottle);
        Ok(Arc::new(Self {
            config,
            bottle,
            crate_geometry,
        }))
    }

    /// The pose of the crate frame in the world when the crate stands at its nominal place.
    pub fn nominal_crate_pose(&self) -> Iso {
        Iso::identity()
    }

    /// The target hole frame in the world when the crate stands at its nominal place.
    pub fn nominal_hole_pose(&self) -> Iso {
        self.nominal_crate_pose() * self.crate_geometry.hole_in_crate
    }
}

/// Adds the fixed table and returns its body.
pub fn add_table(world: &mut SimWorld, assets: &SceneAssets) -> RigidBodyHandle {
    let t = &assets.config.table;
    let m = &assets.config.materials;
    let body =
        world
            .bodies
            .insert(RigidBodyBuilder::fixed().translation(Vector::new(0.0, 0.0, -(t.thickness_m) / 2.0)));
    let collider = ColliderBuilder::cuboid(t.size_m[0] / 2.0, t.size_m[1] / 2.0, t.thickness_m / 2.0)
        .friction(m.table_friction)
        .restitution(m.restitution);
    world.colliders.insert_with_parent(collider, body, &mut world.bodies);
    body
}

/// Adds the dynamic crate at `pose` and returns its body and colliders. Its mass is spread over
/// its walls and dividers with uniform density, so its inertia follows its shape. It never sleeps
/// (see the template world of the environments).
pub fn add_crate(world: &mut SimWorld, assets: &SceneAssets, pose: &Iso) -> (RigidBodyHandle, Vec<ColliderHandle>) {
    let g = &assets.crate_geometry;
    let cfg = &assets.config;
    let density = cfg.deposit_crate.mass_kg / g.volume_m3();
    let body = world
        .bodies
        .insert(RigidBodyBuilder::dynamic().pose(to_pose(pose)).can_sleep(false));
    let colliders = g
        .parts
        .iter()
        .map(|part| {
            let c = ColliderBuilder::new(part.shape.clone())
                .position(to_pose(&part.pose))
                .density(density)
                .friction(cfg.materials.plastic_friction)
                .restitution(cfg.materials.restitution);
            world.colliders.insert_with_parent(c, body, &mut world.bodies)
        })
        .collect();
    (body, colliders)
}

/// Adds the dynamic bottle with its frame at `pose` and returns its body and colliders. It never
/// sleeps (a woken body falls freely for one step in rapier 0.36: a standing bottle would jump).
pub fn add_bottle(world: &mut SimWorld, assets: &SceneAssets, pose: &Iso) -> (RigidBodyHandle, Vec<ColliderHandle>) {
    let cfg = &assets.config;
    let body = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(to_pose(pose))
            .additional_mass_properties(assets.bottle.mass_properties)
            .can_sleep(false),
    );
    let colliders = assets
        .bottle
        .collision_pieces
        .iter()
        .map(|shape| {
            let c = ColliderBuilder::new(shape.clone())
                .density(0.0)
                .friction(cfg.materials.glass_friction)
                .restitution(cfg.materials.restitution);
            world.colliders.insert_with_parent(c, body, &mut world.bodies)
        })
        .collect();
    (body, colliders)
}

/// Adds a kinematic (position-driven) gripper body at `pose`, with no collider.
pub fn add_gripper(world: &mut SimWorld, pose: &Iso) -> RigidBodyHandle {
    world
        .bodies
        .insert(RigidBodyBuilder::kinematic_position_based().pose(to_pose(pose)))
}

/// The cuboids of the neck fork of `ForkConfig` (two prongs, then the palm): each one's pose in
/// the fork's TCP frame and its half extents.
pub fn fork_parts(f: &ForkConfig) -> [(Iso, [f64; 3]); 3] {
    let prong_y = f.gap_m / 2.0 + f.prong_width_m / 2.0;
    let prong = [f.prong_length_m / 2.0, f.prong_width_m / 2.0, f.prong_thickness_m / 2.0];
    [
        (Iso::translation(-f.prong_length_m / 2.0, prong_y, 0.0), prong),
        (Iso::translation(-f.prong_length_m / 2.0, -prong_y, 0.0), prong),
        (
            Iso::translation(f.palm_depth_m / 2.0, 0.0, 0.0),
            [
                f.palm_depth_m / 2.0,
                f.gap_m / 2.0 + f.prong_width_m,
                f.palm_height_m / 2.0,
            ],
        ),
    ]
}

/// Adds the kinematic neck fork of `ForkConfig` (palm and two prongs, [`fork_parts`]) at `pose`
/// (its TCP frame) and returns its body and colliders.
pub fn add_fork(world: &mut SimWorld, assets: &SceneAssets, pose: &Iso) -> (RigidBodyHandle, Vec<ColliderHandle>) {
    let body = add_gripper(world, pose);
    let colliders = add_fork_colliders(world, assets, body, None);
    (body, colliders)
}

/// Attaches the fork's cuboids to `body`, with `density` (`None`: the collider default, which a
/// kinematic body ignores; a dynamic hand gets its mass elsewhere and passes 0).
fn add_fork_colliders(
    world: &mut SimWorld,
    assets: &SceneAssets,
    body: RigidBodyHandle,
    density: Option<f64>,
) -> Vec<ColliderHandle> {
    fork_parts(&assets.config.fork)
        .iter()
        .map(|(at, [hx, hy, hz])| {
            let mut c = ColliderBuilder::cuboid(*hx, *hy, *hz).position(to_pose(at));
            if let Some(d) = density {
                c = c.density(d);
            }
            let c = c
                .friction(assets.config.fork.friction)
                .restitution(assets.config.materials.restitution);
            world.colliders.insert_with_parent(c, body, &mut world.bodies)
        })
        .collect()
}

/// The bodies of a gripper on a compliant arm ([`add_compliant_gripper`]).
#[derive(Debug, Clone, Copy)]
pub struct CompliantGripper {
    /// The kinematic flange that follows the planned path.
    pub flange: RigidBodyHandle,
    /// The dynamic hand on the spring, which carries the fork's colliders (if any) and the grasp.
    pub hand: RigidBodyHandle,
}

/// Adds a kinematic flange at `pose` and a dynamic hand in the same pose joined to it by the
/// spring-dampers of `cfg`; with `fork`, the hand carries the neck fork's colliders.
pub fn add_compliant_gripper(
    world: &mut SimWorld,
    assets: &SceneAssets,
    pose: &Iso,
    cfg: &ComplianceConfig,
    fork: bool,
) -> CompliantGripper {
    let flange = add_gripper(world, pose);
    // The hand's inertia: a solid 0.1 m cube of its mass about the TCP.
    let inertia = cfg.hand_mass_kg * 0.1 * 0.1 / 6.0;
    let hand = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(to_pose(pose))
            .gravity_scale(0.0)
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                cfg.hand_mass_kg,
                Vector::splat(inertia),
            ))
            .can_sleep(false),
    );
    if fork {
        add_fork_colliders(world, assets, hand, Some(0.0));
    }
    let critical = |k: f64, m: f64| 2.0 * cfg.damping_ratio * (k * m).sqrt();
    let (kl, ka) = (cfg.linear_stiffness_n_per_m, cfg.angular_stiffness_nm_per_rad);
    let (cl, ca) = (critical(kl, cfg.hand_mass_kg), critical(ka, inertia));
    let mut b = GenericJointBuilder::new(JointAxesMask::empty()).contacts_enabled(false);
    for (axis, k, c) in [
        (JointAxis::LinX, kl, cl),
        (JointAxis::LinY, kl, cl),
        (JointAxis::LinZ, kl, cl),
        (JointAxis::AngX, ka, ca),
        (JointAxis::AngY, ka, ca),
        (JointAxis::AngZ, ka, ca),
    ] {
        b = capped_spring(b, axis, k, c, f64::MAX);
    }
    world.impulse_joints.insert(flange, hand, b.build(), true);
    CompliantGripper { flange, hand }
}

/// Joins `bottle` to `gripper` with the compliant grasp of `cfg` (see [`GraspConfig`]): the joint
/// frame is the tool centre point on the gripper and `tcp_in_bottle` on the bottle.
pub fn add_grasp(
    world: &mut SimWorld,
    gripper: RigidBodyHandle,
    bottle: RigidBodyHandle,
    cfg: &GraspConfig,
    tcp_in_bottle: &Iso,
) -> ImpulseJointHandle {
    let mut b = GenericJointBuilder::new(JointAxesMask::empty())
        .local_frame1(Pose::IDENTITY)
        .local_frame2(to_pose(tcp_in_bottle))
        .contacts_enabled(false);
    for (axis, k, c, max) in [
        (
            JointAxis::LinX,
            cfg.linear_stiffness_n_per_m,
            cfg.linear_damping_ns_per_m,
            cfg.max_force_n,
        ),
        (
            JointAxis::LinY,
            cfg.linear_stiffness_n_per_m,
            cfg.linear_damping_ns_per_m,
            cfg.max_force_n,
        ),
        (
            JointAxis::LinZ,
            cfg.linear_stiffness_n_per_m,
            cfg.linear_damping_ns_per_m,
            cfg.max_force_n,
        ),
        (
            JointAxis::AngX,
            cfg.angular_stiffness_nm_per_rad,
            cfg.angular_damping_nms_per_rad,
            cfg.max_torque_nm,
        ),
        (
            JointAxis::AngY,
            cfg.angular_stiffness_nm_per_rad,
            cfg.angular_damping_nms_per_rad,
            cfg.max_torque_nm,
        ),
        (
            JointAxis::AngZ,
            cfg.angular_stiffness_nm_per_rad,
            cfg.angular_damping_nms_per_rad,
            cfg.max_torque_nm,
        ),
    ] {
        b = capped_spring(b, axis, k, c, max);
    }
    world.impulse_joints.insert(gripper, bottle, b.build(), true)
}

/// A force-based spring-damper motor on `axis` towards the joint's rest pose, its force (or
/// torque) capped at `max`: what both grasps are made of.
fn capped_spring(b: GenericJointBuilder, axis: JointAxis, k: f64, c: f64, max: f64) -> GenericJointBuilder {
    b.motor_model(axis, MotorModel::ForceBased)
        .set_motor(axis, 0.0, 0.0, k, c)
        .motor_max_force(axis, max)
}

/// Joins `bottle` to the fork `gripper` with the fingers' squeeze of `cfg` (see
/// [`SqueezeConfig`]): stiff springs towards the pose the fingers closed on, each capped at the
/// friction the squeeze gives, with the pads' normal direction (the fork's y) and the roll about
/// the slot (its x) held by the pads themselves. `bottle_in_tcp` is the bottle's rest pose in the fork's
/// TCP frame and `neck_radius_m` the neck's radius between the pads.
pub fn add_squeeze(
    world: &mut SimWorld,
    gripper: RigidBodyHandle,
    bottle: RigidBodyHandle,
    cfg: &SqueezeConfig,
    friction: f64,
    bottle_in_tcp: &Iso,
    neck_radius_m: f64,
) -> ImpulseJointHandle {
    let joint = squeeze_joint(cfg, friction, bottle_in_tcp, neck_radius_m);
    world.impulse_joints.insert(gripper, bottle, joint, true)
}

/// The joint of [`add_squeeze`]: the fingers closed on a bottle at `bottle_in_tcp`. Replacing
/// a squeeze's joint data with another closes the fingers again elsewhere (the deposit's carry,
/// where the bottle hangs where the Pick-Up left it), keeping its handle.
pub fn squeeze_joint(cfg: &SqueezeConfig, friction: f64, bottle_in_tcp: &Iso, neck_radius_m: f64) -> GenericJoint {
    // The pads' contact line is the neck axis at the TCP's height: the joint's frame.
    let contact_in_bottle = Iso::translation(0.0, 0.0, -bottle_in_tcp.translation.z);
    let contact_in_tcp = bottle_in_tcp * contact_in_bottle;
    let mu_n = friction * cfg.force_n;
    // Stiff position motors capped at the friction the squeeze gives: below the cap the bottle
    // stays where the fingers closed on it (0.25 N m sags it by 0.03°), at the cap it slides
    // with the friction force. Pure velocity motors (a Coulomb friction that holds no position)
    // let the tilt drift by 3° in 0.3 s whatever the squeeze, measured: nothing corrects the
    // solver's position error between the prongs' contacts and the joint.
    let (lin_k, lin_c, ang_k, ang_c) = (5e4, 250.0, 500.0, 3.0);
    let mut b = GenericJointBuilder::new(JointAxesMask::LIN_Y | JointAxesMask::ANG_X)
        .local_frame1(to_pose(&contact_in_tcp))
        .local_frame2(to_pose(&contact_in_bottle))
        .contacts_enabled(true);
    for (axis, k, c, max) in [
        (JointAxis::LinX, lin_k, lin_c, 2.0 * mu_n),
        (JointAxis::LinZ, lin_k, lin_c, 2.0 * mu_n),
        (JointAxis::AngY, ang_k, ang_c, mu_n * cfg.pad_height_m / 2.0),
        (JointAxis::AngZ, ang_k, ang_c, 2.0 * mu_n * neck_radius_m),
    ] {
        b = capped_spring(b, axis, k, c, max);
    }
    b.build()
}
