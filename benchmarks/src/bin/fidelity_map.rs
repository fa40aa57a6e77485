//! One row of the fidelity study (benchmarks/results/fidelity/): the full Peg-in-Hole map
//! (13 x 46 sets x 5 repetitions, the paper's lattice) of a configuration, its KDE optimum, peaks
//! and valley, and the success at the robot's five parameter sets.
//!
//! ```text
//! fidelity_map [--preset v0|paper|robot] [--config FILE.toml] [--seed S] [--reps R]
//!              [--robot-episodes N] [--csv FILE]
//! ```
//!
//! The TOML overrides the preset's `PegInHoleConfig` (default `v0`, so that a study row names
//! every switch it turns on). Prints one JSON object.

use bottlegym_agents::evaluate::evaluate;
use bottlegym_agents::kde_agent::peg_in_hole_kde;
use bottlegym_agents::paper::{PAPER_PIH_ROBOT_SETS, lattices};
use bottlegym_agents::reproduce::peg_in_hole_report;
use bottlegym_agents::scale::Scale;
use bottlegym_agents::sweep::{SweepSpec, run_sweep};
use bottlegym_agents::sweep_task::PegInHoleTask;
use bottlegym_benchmarks::{take_config_arg, take_flag};
use bottlegym_env::PegInHoleConfig;
use bottlegym_env::preset::Preset;
use bottlegym_env::rng::derive_seed;

fn number<T: std::str::FromStr>(args: &mut Vec<String>, flag: &str, default: T) -> Result<T, String> {
    take_flag(args, flag, "a number")?.map_or(Ok(default), |v| {
        v.parse().map_err(|_| format!("{flag}: not a number: {v}"))
    })
}

fn run() -> Result<(), String> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let config = take_config_arg(&mut args)?;
    let seed: u64 = number(&mut args, "--seed", 0)?;
    let reps: u32 = number(&mut args, "--reps", 5)?;
    let robot_episodes: u32 = number(&mut args, "--robot-episodes", 200)?;
    let csv = take_flag(&mut args, "--csv", "a file")?;
    let preset: Preset = take_flag(&mut args, "--preset", "v0, paper or robot")?
        .map_or(Ok(Preset::V0), |p| p.parse())
        .map_err(|e: bottlegym_env::EnvError| e.to_string())?;
    if let Some(extra) = args.first() {
        return Err(format!("unknown argument {extra}"));
    }
    let config_text = config.unwrap_or_default();
    let config = PegInHoleConfig::from_toml_str_over(&config_text, preset).map_err(|e| e.to_string())?;
    let task = PegInHoleTask { config };
    let lattice = lattices(Scale::Full).peg_in_hole;
    let start = std::time::Instant::now();
    let spec = SweepSpec {
        repetitions: reps,
        base_seed: derive_seed(seed, 2),
        threads: 0,
        progress: false,
        stop_after: None,
        cancel: None,
    };
    if let Some(path) = &csv {
        let _ = std::fs::remove_file(path);
        let _ = std::fs::remove_file(format!("{path}.meta.json"));
    }
    let sweep =
        run_sweep(&task, &lattice, &spec, csv.as_deref().map(std::path::Path::new)).map_err(|e| e.to_string())?;
    let kde = peg_in_hole_kde(&lattice, &sweep, task.config.reward.force_cap_n).map_err(|e| e.to_string())?;
    let report = peg_in_hole_report(&lattice, reps, &kde);
    // The robot's sets on common random numbers, as `evaluate` runs them everywhere else.
    let sets: Vec<Vec<f64>> = PAPER_PIH_ROBOT_SETS
        .iter()
        .map(|(set, _, _)| set.point().to_vec())
        .collect();
    let robot: Vec<serde_json::Value> = if robot_episodes == 0 {
        Vec::new()
    } else {
        evaluate(&task, &sets, robot_episodes, derive_seed(seed, 3), 0)
            .map_err(|e| e.to_string())?
            .iter()
            .zip(&PAPER_PIH_ROBOT_SETS)
            .map(|(s, (set, _, _))| {
                serde_json::json!({
                    "x_pih_m": set.x_pih_m, "phi_pih_deg": set.phi_pih_deg,
                    "success": s.success_rate, "mean_max_force_n": s.mean_max_force_n,
                })
            })
            .collect()
    };
    let overall = sweep.iter().map(|s| s.success_rate).sum::<f64>() / sweep.len() as f64;
    // The box centre [0 m, 0°] lies between two lattice angles (±1°): their mean.
    let near: Vec<f64> = sweep
        .iter()
        .filter(|s| s.params[0].abs() < 1e-6 && s.params[1].abs() <= 1.0 + 1e-6)
        .map(|s| s.success_rate)
        .collect();
    let centre = near.iter().sum::<f64>() / near.len().max(1) as f64;
    let out = serde_json::json!({
        "preset": preset,
        "config": config_text,
        "seed": seed,
        "peg_in_hole": report,
        "mean_success_over_map": overall,
        "success_at_centre": centre,
        "robot_sets": robot,
        "robot_episodes": robot_episodes,
        "wall_time_s": start.elapsed().as_secs_f64(),
    });
    println!("{}", serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?);
    Ok(())
}

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("Error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
