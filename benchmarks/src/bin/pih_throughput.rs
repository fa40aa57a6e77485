//! Peg-in-Hole episodes per second on one core over the paper's grid, with the cost breakdown.
//!
//! `cargo run --release -p bottlegym-benchmarks --bin pih_throughput [-- REPETITIONS] [--preset
//! v0|paper|robot]` (default `v0`, the scene the figures of `benchmarks/README.md` were first
//! measured on; every figure says which preset it is).

use std::time::Instant;

use bottlegym_env::rng::derive_seed;
use bottlegym_env::{Env, PegInHole, PegInHoleConfig};

fn main() -> std::process::ExitCode {
    bottlegym_benchmarks::exit_code(run)
}

fn run() -> Result<(), String> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let preset = bottlegym_benchmarks::take_preset(&mut args)?;
    let reps: u64 = match args.first() {
        Some(a) => a.parse().map_err(|_| format!("REPETITIONS: not a whole number: {a}"))?,
        None => 1,
    };
    let built = Instant::now();
    let mut env = PegInHole::new(PegInHoleConfig::preset(preset)).map_err(|e| e.to_string())?;
    println!("preset: {}", preset.name());
    println!("environment built in {:.2} ms", 1e3 * built.elapsed().as_secs_f64());
    // The paper's grid: Xpih every 5 mm in [-30, 30] mm, Φpih every 2° in [-45, 45]° (46 values).
    let xs: Vec<f64> = (0..13).map(|i| -0.03 + 0.005 * i as f64).collect();
    let phis: Vec<f64> = (0..46)
        .map(|j| (-45.0 + 2.0 * j as f64).min(45.0).to_radians())
        .collect();
    let start = Instant::now();
    let (mut episodes, mut steps, mut successes) = (0u64, 0u64, 0u64);
    for &x in &xs {
        for &phi in &phis {
            for _ in 0..reps {
                env.reset(Some(derive_seed(0, episodes))).unwrap();
                let s = env.step(&[x, phi]).unwrap();
                steps += u64::from(s.info.outcome.steps);
                successes += u64::from(s.info.outcome.success);
                episodes += 1;
            }
        }
    }
    let secs = start.elapsed().as_secs_f64();
    println!(
        "episodes: {episodes} ({} sets x {reps}), successes {successes}",
        xs.len() * phis.len()
    );
    println!("wall time: {secs:.2} s on one thread");
    println!("episodes/s: {:.1}", episodes as f64 / secs);
    println!("physics steps/episode: {:.0}", steps as f64 / episodes as f64);
    println!("time/step (all costs included): {:.1} µs", 1e6 * secs / steps as f64);
    Ok(())
}
