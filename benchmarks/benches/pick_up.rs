//! Criterion bench: one Pick-Up episode at the paper's optimum under the paper's noise.

mod common;

use bottlegym_env::{PickUp, PickUpConfig};
use criterion::{Criterion, criterion_main};

fn benches(c: &mut Criterion) {
    let mut group = common::task_group(c, "pick_up");
    let env = PickUp::new(PickUpConfig::default()).unwrap();
    common::bench_episode(&mut group, env, &[0.0025, -0.0275, (-7.5f64).to_radians()]);
    group.finish();
}

bottlegym_benchmarks::bench_group!(pick_up, benches);
criterion_main!(pick_up);
