//! The Rust side of the Python-overhead benchmark: what a bottlegym vector env step costs
//! without Python. `bottlegym_env::vector_env::VectorEnv`, the vector env the Python class runs,
//! with N sub-environments on rayon's pool (one thread per core) in `SameStep` mode: each call one
//! step of every sub-environment followed by its reset, exactly the work
//! `gymnasium.make_vec(..., vectorization_mode="vector_entry_point", autoreset_mode=SAME_STEP)`
//! does per `step` without the numpy and info conversions (sub-environment `i` seeded `seed + i`,
//! later episodes continuing its seed).
//!
//! `cargo run --release -p bottlegym-benchmarks --bin vector_throughput -- ENV N CALLS [SEED]`
//! with ENV `PegInHole`, `PickUp`, `PegInHoleControl` or `PickUpControl`; prints `env steps/s: X`. `benchmarks/python_overhead.py`
//! runs it beside the Python vector env.

use std::process::ExitCode;
use std::time::Instant;

use bottlegym_env::control::ControlConfig;
use bottlegym_env::vector_env::{AutoresetMode, Seeds, VectorEnv};
use bottlegym_env::{
    Env, EnvError, PegInHole, PegInHoleConfig, PegInHoleControl, PickUp, PickUpConfig, PickUpControl, Preset,
};

fn run<E>(make: impl Fn() -> Result<E, EnvError> + Sync, n: usize, calls: usize, seed: u64) -> (f64, u64)
where
    E: Env + Send,
    E::ResetInfo: Send,
    E::StepInfo: Send,
{
    let mut envs = VectorEnv::build(n, AutoresetMode::SameStep, None, make).expect("build");
    envs.reset(&Seeds::Base(seed), None).expect("reset");
    // Normalized 0 is the centre of the action box (Python sends the same).
    let actions = vec![0.0; n * envs.action_space().dim()];
    let start = Instant::now();
    let mut successes = 0u64;
    for _ in 0..calls {
        let step = envs.step_normalized(&actions).expect("step");
        successes += step.rewards.iter().filter(|&&r| r > 0.0).count() as u64;
    }
    (start.elapsed().as_secs_f64(), successes)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let parse = |i: usize| args.get(i).and_then(|a| a.parse::<usize>().ok());
    let (Some(env), Some(n), Some(calls)) = (args.get(1), parse(2), parse(3)) else {
        eprintln!(
            "usage: vector_throughput ENV N CALLS [SEED]   (ENV: PegInHole, PickUp, PegInHoleControl, PickUpControl)"
        );
        return ExitCode::from(2);
    };
    let seed = parse(4).unwrap_or(0) as u64;
    let (secs, successes) = match env.as_str() {
        "PegInHole" => run(|| PegInHole::new(Default::default()), n, calls, seed),
        "PickUp" => run(|| PickUp::new(Default::default()), n, calls, seed),
        // The control environments' Python ids build over the `paper` preset.
        "PegInHoleControl" => run(
            || PegInHoleControl::new(ControlConfig::with_task(PegInHoleConfig::preset(Preset::Paper))),
            n,
            calls,
            seed,
        ),
        "PickUpControl" => run(
            || PickUpControl::new(ControlConfig::with_task(PickUpConfig::preset(Preset::Paper))),
            n,
            calls,
            seed,
        ),
        other => {
            eprintln!("error: unknown ENV {other:?}: use PegInHole, PickUp, PegInHoleControl or PickUpControl");
            return ExitCode::from(2);
        }
    };
    let steps = (n * calls) as f64;
    println!("threads: {}", rayon::current_num_threads());
    println!("env steps: {steps} ({n} envs x {calls} calls), rewarded {successes}");
    println!("wall time: {secs:.3} s");
    println!("env steps/s: {:.1}", steps / secs);
    ExitCode::SUCCESS
}
