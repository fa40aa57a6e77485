//! Pick-Up episodes per second on one core over a coarse version of the paper's grid.
//!
//! `cargo run --release -p bottlegym-benchmarks --bin pick_up_throughput [-- STRIDE] [--config
//! TOML] [--preset v0|paper|robot]` runs every STRIDE-th value of each axis of the paper's 17 x 25
//! x 37 grid (default 3: 6 x 9 x 13 = 702 sets), with the preset's configuration (default `v0`)
//! or the TOML file's override of it.

use std::time::Instant;

use bottlegym_env::rng::derive_seed;
use bottlegym_env::{Env, PickUp, PickUpConfig};

fn main() -> std::process::ExitCode {
    bottlegym_benchmarks::exit_code(run)
}

fn run() -> Result<(), String> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let preset = bottlegym_benchmarks::take_preset(&mut args)?;
    let config = match bottlegym_benchmarks::take_config_arg(&mut args)? {
        Some(text) => PickUpConfig::from_toml_str_over(&text, preset).map_err(|e| format!("--config: {e}"))?,
        None => PickUpConfig::preset(preset),
    };
    println!("preset: {}", preset.name());
    let stride: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(3);
    let built = Instant::now();
    let mut env = PickUp::new(config).map_err(|e| e.to_string())?;
    println!("environment built in {:.2} ms", 1e3 * built.elapsed().as_secs_f64());
    let hs: Vec<f64> = (0..17).step_by(stride).map(|i| -0.02 + 0.0025 * i as f64).collect();
    let xs: Vec<f64> = (0..25).step_by(stride).map(|i| -0.06 + 0.0025 * i as f64).collect();
    let phis: Vec<f64> = (0..37)
        .step_by(stride)
        .map(|i| (-45.0 + 2.5 * i as f64).to_radians())
        .collect();
    let start = Instant::now();
    let (mut episodes, mut steps) = (0u64, 0u64);
    let mut causes = std::collections::BTreeMap::<&str, u64>::new();
    for &h in &hs {
        for &x in &xs {
            for &phi in &phis {
                env.reset(Some(derive_seed(0, episodes))).unwrap();
                let s = env.step(&[h, x, phi]).unwrap();
                steps += u64::from(s.info.outcome.steps);
                *causes.entry(s.info.outcome.failure.as_str()).or_default() += 1;
                episodes += 1;
            }
        }
    }
    let secs = start.elapsed().as_secs_f64();
    println!(
        "episodes: {episodes} ({} x {} x {} sets)",
        hs.len(),
        xs.len(),
        phis.len()
    );
    println!("outcomes: {causes:?}");
    println!("wall time: {secs:.2} s on one thread");
    println!("episodes/s: {:.1}", episodes as f64 / secs);
    println!("physics steps/episode: {:.0}", steps as f64 / episodes as f64);
    println!("time/step (all costs included): {:.1} µs", 1e6 * secs / steps as f64);
    println!(
        "paper grid (157,250 episodes) on 2 threads at this rate: {:.1} min",
        157_250.0 / (2.0 * episodes as f64 / secs) / 60.0
    );
    Ok(())
}
