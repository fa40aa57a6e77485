//! Criterion benches: one Peg-in-Hole episode, one physics step in contact, one world reset.

mod common;

use bottlegym_env::math::Iso;
use bottlegym_env::scene::{SceneAssets, add_bottle, add_crate, add_grasp, add_gripper, add_table};
use bottlegym_env::scene_config::SceneConfig;
use bottlegym_env::sim_world::SimWorld;
use bottlegym_env::{PegInHole, PegInHoleConfig};
use criterion::{BatchSize, Criterion, criterion_main};
use rapier3d::prelude::PhysicsPipeline;

/// A world with the bottle held 20 mm deep in its cell, pressed against a divider, after it has
/// come to rest: the costliest kind of step an episode has.
fn world_in_contact() -> (SimWorld, PhysicsPipeline) {
    let assets = SceneAssets::build(SceneConfig::default()).unwrap();
    let mut world = SimWorld::new(&assets.config.physics);
    add_table(&mut world, &assets);
    add_crate(&mut world, &assets, &assets.nominal_crate_pose());
    let h = assets.config.grasp.height_m;
    let bottle_pose = assets.nominal_hole_pose() * Iso::translation(0.003, 0.0, -0.02);
    let gripper_pose = bottle_pose * Iso::translation(0.0, 0.0, h);
    let gripper = add_gripper(&mut world, &gripper_pose);
    let (bottle, _) = add_bottle(&mut world, &assets, &bottle_pose);
    add_grasp(
        &mut world,
        gripper,
        bottle,
        &assets.config.grasp,
        &Iso::translation(0.0, 0.0, h),
    );
    let mut pipeline = PhysicsPipeline::new();
    for _ in 0..60 {
        world.step(&mut pipeline);
    }
    (world, pipeline)
}

fn benches(c: &mut Criterion) {
    let mut group = common::task_group(c, "peg_in_hole");
    let env = PegInHole::new(PegInHoleConfig::default()).unwrap();
    common::bench_episode(&mut group, env, &[0.0035, 5f64.to_radians()]);

    let (world, mut pipeline) = world_in_contact();
    group.bench_function("physics step, bottle against a divider", |b| {
        b.iter_batched_ref(|| world.clone(), |w| w.step(&mut pipeline), BatchSize::SmallInput)
    });
    group.bench_function("reset by cloning the world", |b| b.iter(|| world.clone()));
    group.finish();
}

bottlegym_benchmarks::bench_group!(peg_in_hole, benches);
criterion_main!(peg_in_hole);
