//! The Rust side of the Python-overhead benchmark: what a bottlegym vector env step costs
//! without Python. N environments stepped together on rayon's pool (one thread per core), each
//! call one step of every sub-environment followed by its reset, exactly the work
//! `gymnasium.make_vec(..., vectorization_mode="vector_entry_point", autoreset_mode=SAME_STEP)`
//! does per `step` (sub-environment `i` seeded `derive_seed(seed, i)`, later episodes continuing
//! its seed).
//!
//! `cargo run --release -p bottlegym-benchmarks --bin vector_throughput -- ENV N CALLS [SEED]`
//! with ENV `PegInHole` or `PickUp`; prints `env steps/s: X`. `benchmarks/python_overhead.py`
//! runs it beside the Python vector env.

use std::process::ExitCode;
use std::time::Instant;

use bottlegym_env::rng::derive_seed;
use bottlegym_env::{Env, PegInHole, PickUp};
use rayon::prelude::*;

/// The action every sub-environment takes, normalized: the centre of the action box (Python
/// sends the same).
fn centre<E: Env>(env: &E) -> Vec<f64> {
    let s = env.action_space();
    s.low.iter().zip(&s.high).map(|(l, h)| 0.5 * (l + h)).collect()
}

fn run<E: Env + Send>(make: impl Fn() -> E + Sync, n: usize, calls: usize, seed: u64) -> (f64, u64) {
    let mut envs: Vec<E> = (0..n).into_par_iter().map(|_| make()).collect();
    let action = centre(&envs[0]);
    envs.par_iter_mut().enumerate().for_each(|(i, e)| {
        e.reset(Some(derive_seed(seed, i as u64))).expect("reset");
    });
    let start = Instant::now();
    let mut successes = 0u64;
    for _ in 0..calls {
        successes += envs
            .par_iter_mut()
            .map(|e| {
                let s = e.step(&action).expect("step");
                e.reset(None).expect("reset");
                u64::from(s.reward > 0.0)
            })
            .sum::<u64>();
    }
    (start.elapsed().as_secs_f64(), successes)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let parse = |i: usize| args.get(i).and_then(|a| a.parse::<usize>().ok());
    let (Some(env), Some(n), Some(calls)) = (args.get(1), parse(2), parse(3)) else {
        eprintln!("usage: vector_throughput ENV N CALLS [SEED]   (ENV: PegInHole or PickUp)");
        return ExitCode::from(2);
    };
    let seed = parse(4).unwrap_or(0) as u64;
    let (secs, successes) = match env.as_str() {
        "PegInHole" => run(|| PegInHole::new(Default::default()).expect("default"), n, calls, seed),
        "PickUp" => run(|| PickUp::new(Default::default()).expect("default"), n, calls, seed),
        other => {
            eprintln!("error: unknown ENV {other:?}: use PegInHole or PickUp");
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
