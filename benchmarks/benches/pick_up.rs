//! Criterion bench: one Pick-Up episode at the paper's optimum under the paper's noise.

use bottlegym_env::{Env, PickUp, PickUpConfig};
use criterion::{Criterion, Throughput, criterion_main};

fn benches(c: &mut Criterion) {
    let mut group = c.benchmark_group("pick_up");
    group.sample_size(30);
    group.throughput(Throughput::Elements(1));
    let mut env = PickUp::new(PickUpConfig::default()).unwrap();
    let mut seed = 0u64;
    group.bench_function("episode (paper optimum, paper noise)", |b| {
        b.iter(|| {
            seed += 1;
            env.reset(Some(seed)).unwrap();
            env.step(&[0.0025, -0.0275, (-7.5f64).to_radians()]).unwrap()
        })
    });
    group.finish();
}

bottlegym_benchmarks::bench_group!(pick_up, benches);
criterion_main!(pick_up);
