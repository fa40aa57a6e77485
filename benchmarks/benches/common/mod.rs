//! What the task benches share: their group's settings and the episode bench.

use bottlegym_env::Env;
use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, Throughput};

/// The group `name` of a task's benches: 30 samples, one episode (or step) an iteration.
pub fn task_group<'a>(c: &'a mut Criterion, name: &str) -> BenchmarkGroup<'a, WallTime> {
    let mut group = c.benchmark_group(name);
    group.sample_size(30);
    group.throughput(Throughput::Elements(1));
    group
}

/// Benches one episode of `env` at `action` (the paper's optimum) under the configured noise,
/// each iteration on the next seed.
pub fn bench_episode<E: Env>(group: &mut BenchmarkGroup<'_, WallTime>, mut env: E, action: &[f64]) {
    let mut seed = 0u64;
    group.bench_function("episode (paper optimum, paper noise)", |b| {
        b.iter(|| {
            seed += 1;
            env.reset(Some(seed)).unwrap();
            env.step(action).unwrap()
        })
    });
}
