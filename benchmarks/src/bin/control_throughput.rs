//! Control steps per second of the closed-loop environments (issue #16), without rendering and
//! without Python: a single environment on the calling thread, and the native vector env
//! (`bottlegym_env::vector_env::VectorEnv`, next-step autoreset, the Python default) at
//! N = 1, 2, 8, 32 on a rayon pool of `--threads` threads (1: the per-core figure).
//!
//! Every step is a uniform random action in the normalized box (seeded), as an exploring RL
//! agent sends; episodes end by success, failure or the 10 s limit and are reset, inside the
//! timed loop. Random actions never lift the bottle, so `BottleDepositControl` is also timed with
//! the paper's primitive (the reference parameters of the sample-efficiency benchmark), whose
//! episodes run both stages and the carry between them.
//!
//! `cargo run --release -p bottlegym-benchmarks --bin control_throughput -- [--steps N]
//! [--threads T] [--preset P]`; prints a table per task.

use std::time::Instant;

use bottlegym_benchmarks::flag_or;
use bottlegym_env::control::{ControlConfig, PaperPrimitive};
use bottlegym_env::rng::episode_rng;
use bottlegym_env::vector_env::{AutoresetMode, Seeds, VectorEnv};
use bottlegym_env::{
    BottleDepositControl, DepositConfig, Env, PegInHoleConfig, PegInHoleControl, PickUpConfig, PickUpControl, Preset,
};
use rand::Rng;

fn random_actions(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = episode_rng(seed);
    (0..n).map(|_| rng.random_range(-1.0..=1.0)).collect()
}

/// Steps/s of one environment stepped `steps` times, resetting at each episode's end.
fn single<E: Env>(mut env: E, steps: usize) -> (f64, usize) {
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
fn vector<E: Env + Send>(make: impl Fn() -> E + Sync, n: usize, steps: usize, threads: usize) -> f64
where
    E::ResetInfo: Send,
    E::StepInfo: Send,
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

fn report<E: Env + Send>(name: &str, make: impl Fn() -> E + Sync, steps: usize, threads: usize)
where
    E::ResetInfo: Send,
    E::StepInfo: Send,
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
    let deposit = || BottleDepositControl::new(ControlConfig::with_task(DepositConfig::preset(preset))).expect("env");
    report("BottleDepositControl", deposit, steps, threads);
    let (rate, episodes, deposited) = primitive(deposit(), steps);
    println!(
        "| single, the paper's primitive | 1 | {rate:.0} | {rate:.0} |   ({episodes} episodes, {deposited} deposited)"
    );
}

/// Steps/s of the deposit stepped `steps` times by the paper's primitive (planned at each stage's
/// start), the carry included; the episodes run and how many deposited.
fn primitive(mut env: BottleDepositControl, steps: usize) -> (f64, usize, usize) {
    const PARAMS: [f64; 5] = [0.0033, -0.0397, 0.0035, -0.0115, 0.5445];
    let mut policy = PaperPrimitive::new(&PARAMS);
    env.reset(Some(0)).expect("reset");
    policy.plan(&env).expect("plan");
    let (mut episodes, mut deposited) = (0, 0);
    let start = Instant::now();
    for _ in 0..steps {
        let s = env.step(&policy.act()).expect("step");
        if s.terminated || s.truncated {
            episodes += 1;
            deposited += usize::from(s.info.deposit_success());
            env.reset(None).expect("reset");
            policy.plan(&env).expect("plan");
        } else if s.info.carry.is_some() {
            policy.plan(&env).expect("plan");
        }
    }
    (steps as f64 / start.elapsed().as_secs_f64(), episodes, deposited)
}
