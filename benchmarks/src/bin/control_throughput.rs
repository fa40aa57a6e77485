//! Control steps per second of the closed-loop environments (issue #16), without rendering and
//! without Python: a single environment on the calling thread, and the native vector env
//! (`bottlegym_env::vector_env::VectorEnv`, next-step autoreset, the Python default) at
//! N = 1, 2, 8, 32 on a rayon pool of `--threads` threads (1: the per-core figure).
//!
//! Every step is a uniform random action in the normalized box (seeded), as an exploring RL
//! agent sends; episodes end by success, failure or the 10 s limit and are reset, inside the
//! timed loop.
//!
//! `cargo run --release -p bottlegym-benchmarks --bin control_throughput -- [--steps N]
//! [--threads T] [--preset P]`; prints a table per task.

use std::time::Instant;

use bottlegym_benchmarks::flag_or;
use bottlegym_env::control::{ControlConfig, ControlEnv, ControlTask};
use bottlegym_env::rng::episode_rng;
use bottlegym_env::vector_env::{AutoresetMode, Seeds, VectorEnv};
use bottlegym_env::{Env, PegInHoleConfig, PegInHoleControl, PickUpConfig, PickUpControl, Preset};
use rand::Rng;

fn random_actions(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = episode_rng(seed);
    (0..n).map(|_| rng.random_range(-1.0..=1.0)).collect()
}

/// Steps/s of one environment stepped `steps` times, resetting at each episode's end.
fn single<T: ControlTask>(mut env: ControlEnv<T>, steps: usize) -> (f64, usize) {
    let actions = random_actions(steps * 6, 1);
    let space = env.action_space().clone();
    env.reset(Some(0)).expect("reset");
    let mut episodes = 0;
    let start = Instant::now();
    for a in actions.chunks(6) {
        let s = env.step(&space.to_physical(a).expect("in the box")).expect("step");
        if s.terminated || s.truncated {
            episodes += 1;
            env.reset(None).expect("reset");
        }
    }
    (steps as f64 / start.elapsed().as_secs_f64(), episodes)
}

/// Env steps/s of a vector env of `n` sub-environments, `steps` env steps in all.
fn vector<T: ControlTask + Send>(make: impl Fn() -> ControlEnv<T> + Sync, n: usize, steps: usize, threads: usize) -> f64
where
    T::Perception: Send,
    ControlEnv<T>: Send,
{
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    let mut envs = VectorEnv::build(n, AutoresetMode::NextStep, Some(pool), || Ok(make())).expect("build");
    envs.reset(&Seeds::Base(0), None).expect("reset");
    let calls = steps.div_ceil(n);
    let actions = random_actions(calls * n * 6, 2);
    let start = Instant::now();
    for a in actions.chunks(n * 6) {
        envs.step_normalized(a).expect("step");
    }
    (calls * n) as f64 / start.elapsed().as_secs_f64()
}

fn report<T: ControlTask + Send>(name: &str, make: impl Fn() -> ControlEnv<T> + Sync, steps: usize, threads: usize)
where
    T::Perception: Send,
    ControlEnv<T>: Send,
{
    let (rate, episodes) = single(make(), steps);
    println!("\n{name}: {steps} steps per measurement, {threads} thread(s) for the vector env");
    println!("| env | N | env steps/s | per thread |");
    println!("|---|---|---|---|");
    println!("| single | 1 | {rate:.0} | {rate:.0} |   ({episodes} episodes ended)");
    for n in [1, 2, 8, 32] {
        let r = vector(&make, n, steps, threads);
        println!("| vector | {n} | {r:.0} | {:.0} |", r / threads as f64);
    }
}

fn main() {
    let steps: usize = flag_or("--steps", 4000);
    let threads: usize = flag_or("--threads", 1);
    let preset: Preset = flag_or("--preset", Preset::Paper);
    println!("control_throughput: preset {preset}, physics 240 Hz, control 20 Hz (12 physics steps per env step)");
    report(
        "PegInHoleControl",
        || PegInHoleControl::new(ControlConfig::with_task(PegInHoleConfig::preset(preset))).expect("env"),
        steps,
        threads,
    );
    report(
        "PickUpControl",
        || PickUpControl::new(ControlConfig::with_task(PickUpConfig::preset(preset))).expect("env"),
        steps,
        threads,
    );
}
