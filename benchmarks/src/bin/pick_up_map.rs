//! One Pick-Up row of the identification (benchmarks/identification/): the Pick-Up map of a
//! configuration on one of the paper's lattices, its KDE optimum and features, and the success
//! and failure causes at the paper's robot set.
//!
//! ```text
//! pick_up_map [--preset v0|paper|robot] [--config FILE.toml] [--seed S] [--reps R]
//!             [--robot-episodes N] [--scale full|quick|smoke]
//! ```
//!
//! The TOML overrides the preset's `PickUpConfig` (default `v0`). `--reps` defaults to the
//! scale's own repetitions (full: the paper's 10). Prints one JSON object.

use bottlegym_agents::evaluate::evaluate;
use bottlegym_agents::kde_agent::pick_up_kde;
use bottlegym_agents::paper::{PAPER_PU_ROBOT_SET, grids, lattices};
use bottlegym_agents::reproduce::pick_up_report;
use bottlegym_agents::set_summary::PICK_UP_COLUMNS;
use bottlegym_agents::sweep::run_sweep;
use bottlegym_agents::sweep_task::PickUpTask;
use bottlegym_benchmarks::{map_spec, no_more_args, take_config_arg, take_number, take_preset, take_scale};
use bottlegym_env::PickUpConfig;
use bottlegym_env::rng::derive_seed;

fn run() -> Result<(), String> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let config = take_config_arg(&mut args)?;
    let scale = take_scale(&mut args)?;
    let seed: u64 = take_number(&mut args, "--seed", 0)?;
    let reps: u32 = take_number(&mut args, "--reps", grids(scale).pick_up_repetitions)?;
    let robot_episodes: u32 = take_number(&mut args, "--robot-episodes", 200)?;
    let preset = take_preset(&mut args)?;
    no_more_args(&args)?;
    let config_text = config.unwrap_or_default();
    let config = PickUpConfig::from_toml_str_over(&config_text, preset).map_err(|e| e.to_string())?;
    let task = PickUpTask { config };
    let lattice = lattices(scale).pick_up;
    let start = std::time::Instant::now();
    // Stream 1, the reproduction's Pick-Up sweep: the same seed gives the same map.
    let spec = map_spec(reps, derive_seed(seed, 1));
    let sweep = run_sweep(&task, &lattice, &spec, None).map_err(|e| e.to_string())?;
    let kde = pick_up_kde(&lattice, &sweep).map_err(|e| e.to_string())?;
    let report = pick_up_report(&lattice, reps, &sweep, &kde);
    let robot = if robot_episodes == 0 {
        serde_json::Value::Null
    } else {
        let set = PAPER_PU_ROBOT_SET.0;
        let s = &evaluate(&task, &[set.point().to_vec()], robot_episodes, derive_seed(seed, 3), 0)
            .map_err(|e| e.to_string())?[0];
        let causes: serde_json::Map<String, serde_json::Value> = PICK_UP_COLUMNS
            .causes
            .iter()
            .zip(&s.causes)
            .map(|(name, &n)| ((*name).to_owned(), n.into()))
            .collect();
        serde_json::json!({
            "h_pu_m": set.h_pu_m, "x_pu_m": set.x_pu_m, "phi_pu_deg": set.phi_pu_deg,
            "success": s.success_rate, "mean_grasp_score": s.mean_grasp_score, "causes": causes,
        })
    };
    let n = sweep.len() as f64;
    let out = serde_json::json!({
        "preset": preset,
        "config": config_text,
        "seed": seed,
        "scale": scale,
        "pick_up": report,
        "mean_success_over_map": sweep.iter().map(|s| s.success_rate).sum::<f64>() / n,
        "mean_grasp_score_over_map": sweep.iter().map(|s| s.mean_grasp_score).sum::<f64>() / n,
        "robot_set": robot,
        "robot_episodes": robot_episodes,
        "wall_time_s": start.elapsed().as_secs_f64(),
    });
    println!("{}", serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?);
    Ok(())
}

fn main() -> std::process::ExitCode {
    bottlegym_benchmarks::exit_code(run)
}
