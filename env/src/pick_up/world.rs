//! The Pick-Up template world (table, the bottle standing settled, the fork parked) and the
//! handles of its bodies; the bottle's clearance above the table.

use rapier3d::prelude::*;

use crate::math::{Iso, Vec3};
use crate::scene::{SceneAssets, add_bottle, add_fork, add_table};
use crate::sim_world::SimWorld;

#[derive(Clone, Copy)]
pub(super) struct Handles {
    pub(super) table: RigidBodyHandle,
    pub(super) bottle: RigidBodyHandle,
    pub(super) gripper: RigidBodyHandle,
}

/// Height of the bottle's lowest point above the table (whose top is `rest_z` below the bottom of
/// the standing bottle), taking the bottle as its cylindrical body: a bottle lying on its side has
/// its bottom centre one radius up but is not lifted.
pub(super) fn clearance(b: &crate::scene_config::BottleConfig, rest_z: f64, bottle: &Iso) -> f64 {
    let axis = bottle.rotation * Vec3::z();
    let base = bottle.translation.z;
    let top = base + b.body_height_m * axis.z;
    let spread = b.body_radius_m * (1.0 - axis.z * axis.z).max(0.0).sqrt();
    base.min(top) - spread - rest_z
}

/// The template world: table, bottle standing settled at the origin, fork parked 1 m up.
pub(super) fn build_template(assets: &SceneAssets) -> (SimWorld, Handles) {
    let cfg = &assets.config;
    let mut world = SimWorld::new(&cfg.physics);
    let table = add_table(&mut world, assets);
    let (bottle, _) = add_bottle(&mut world, assets, &Iso::identity());
    let (gripper, _) = add_fork(&mut world, assets, &Iso::translation(0.0, 0.0, 1.0));
    world.settle(0.25);
    (world, Handles { table, bottle, gripper })
}
