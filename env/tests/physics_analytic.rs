//! The physics against analytic cases: resting contact, friction on an incline, free fall.
//!
//! These use the scene's own builders and solver settings, so they check the configuration the
//! environments run on, not a toy one.

use bottlegym_env::math::{Iso, Vec3, from_pose, to_pose};
use bottlegym_env::scene::{SceneAssets, add_bottle, add_table};
use bottlegym_env::scene_config::SceneConfig;
use bottlegym_env::sim_world::SimWorld;
use rapier3d::prelude::*;

fn assets() -> std::sync::Arc<SceneAssets> {
    SceneAssets::build(SceneConfig::default()).unwrap()
}

#[test]
fn a_bottle_standing_on_the_table_stays_put_and_weighs_m_g() {
    let assets = assets();
    let cfg = &assets.config;
    let mut world = SimWorld::new(&cfg.physics);
    let table = add_table(&mut world, &assets);
    let start = Iso::translation(0.1, -0.05, 0.0);
    let (bottle, colliders) = add_bottle(&mut world, &assets, &start);
    let mut pipeline = PhysicsPipeline::new();
    let steps = (1.0 / cfg.physics.dt_s) as usize;
    let mut max_drift: f64 = 0.0;
    let mut forces = Vec::new();
    for k in 0..steps {
        world.step(&mut pipeline);
        let p = from_pose(world.bodies()[bottle].position());
        max_drift = max_drift.max((p.translation.vector - start.translation.vector).norm());
        if k >= steps / 2 {
            forces.push(
                colliders
                    .iter()
                    .map(|&c| world.normal_force_between(c, table))
                    .sum::<f64>(),
            );
        }
    }
    let weight = cfg.bottle.mass_kg * cfg.physics.gravity_m_per_s2;
    let mean = forces.iter().sum::<f64>() / forces.len() as f64;
    assert!(max_drift < 1e-4, "the bottle drifted {max_drift} m");
    assert!(
        (mean - weight).abs() < 0.01 * weight,
        "contact force {mean} N, weight {weight} N"
    );
    for f in &forces {
        assert!(
            (f - weight).abs() < 0.01 * weight,
            "contact force {f} N at some step, weight {weight} N"
        );
    }
}

/// Puts a 10 cm cube with friction `mu` on a fixed plate tilted by `angle` and returns how far it
/// moved down the slope in one second.
fn slide_distance(angle: f64, mu: f64) -> f64 {
    let assets = assets();
    let mut world = SimWorld::new(&assets.config.physics);
    let tilt = Iso::new(Vec3::zeros(), Vec3::new(0.0, angle, 0.0));
    let plate = world
        .bodies_mut()
        .insert(RigidBodyBuilder::fixed().pose(to_pose(&tilt)));
    world.insert_collider(ColliderBuilder::cuboid(1.0, 0.5, 0.02).friction(mu), plate);
    let start = tilt * Iso::translation(0.0, 0.0, 0.02 + 0.05);
    let cube = world
        .bodies_mut()
        .insert(RigidBodyBuilder::dynamic().pose(to_pose(&start)));
    world.insert_collider(
        ColliderBuilder::cuboid(0.05, 0.05, 0.05).density(1000.0).friction(mu),
        cube,
    );
    let mut pipeline = PhysicsPipeline::new();
    for _ in 0..240 {
        world.step(&mut pipeline);
    }
    let end = from_pose(world.bodies()[cube].position());
    (end.translation.vector - start.translation.vector).norm()
}

#[test]
fn a_body_on_an_incline_slides_above_the_friction_angle_and_holds_below() {
    for mu in [0.3, 0.45] {
        let critical = f64::atan(mu);
        let below = slide_distance(critical - 3f64.to_radians(), mu);
        let above = slide_distance(critical + 3f64.to_radians(), mu);
        assert!(below < 1e-3, "mu {mu}: slid {below} m below the friction angle");
        // Sliding with a = g (sin θ - μ cos θ) covers a t²/2 in t = 1 s.
        let theta = critical + 3f64.to_radians();
        let expected = 9.81 * (theta.sin() - mu * theta.cos()) / 2.0;
        assert!(
            above > 0.5 * expected,
            "mu {mu}: slid only {above} m above the friction angle (expected {expected})"
        );
    }
}

#[test]
fn free_fall_matches_half_g_t_squared() {
    let assets = assets();
    let cfg = &assets.config.physics;
    let mut world = SimWorld::new(cfg);
    let start = Iso::translation(0.0, 0.0, 2.0);
    let (bottle, _) = add_bottle(&mut world, &assets, &start);
    let mut pipeline = PhysicsPipeline::new();
    let t = 0.5;
    let steps = (t / cfg.dt_s).round() as usize;
    for _ in 0..steps {
        world.step(&mut pipeline);
    }
    let drop = 2.0 - from_pose(world.bodies()[bottle].position()).translation.z;
    let expected = cfg.gravity_m_per_s2 * t * t / 2.0;
    assert!(
        (drop - expected).abs() < 0.01 * expected,
        "fell {drop} m in {t} s, expected {expected}"
    );
}
