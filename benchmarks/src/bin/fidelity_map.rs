//! One row of the fidelity study (benchmarks/results/fidelity/): the full Peg-in-Hole map
//! (13 x 46 sets x 5 repetitions, the paper's lattice) of a configuration, its KDE optimum, peaks
//! and valley, and the success at the robot's five parameter sets.
//!
//! ```text
//! fidelity_map [--preset v0|paper|robot] [--config FILE.toml] [--seed S] [--reps R]
//!              [--robot-episodes N] [--csv FILE] [--kde-domain data|lattice]
//!              [--scale full|quick|smoke] [--tolerance] [--mirror-fork]
//! ```
//!
//! The TOML overrides the preset's `PegInHoleConfig` (default `v0`, so that a study row names
//! every switch it turns on). `--scale` picks the lattice (default `full`, the paper's; the
//! smaller ones are for tests of the identification pipeline). `--tolerance` adds §3.3's
//! tolerance cases at the paper's optimum [3.5 mm, 5°]: the hole perceived off by 1.5 mm and
//! 3.5 mm along its x and y, and by 0.4° and 1.5° about them, each alone and without other noise.
//! `--mirror-fork` reads the map as the world whose fork's open side faces +x instead of −x: the
//! cell and the noise's law are symmetric under x → −x, which maps (Xpih, Φpih) to (Xpih, −Φpih)
//! (Xpih is a height), so the features, the robot's sets and §3.3's cases are taken at the
//! paper's sets with Φpih negated, and the optimum and peaks are reported with it negated (DER;
//! the crate's other cells, off-centre around the target cell, break the symmetry slightly).
//! Prints one JSON object.

use bottlegym_agents::evaluate::evaluate;
use bottlegym_agents::kde_agent::{KdeDomain, peg_in_hole_kde};
use bottlegym_agents::paper::{
    PAPER_PIH_OPTIMUM, PAPER_PIH_ROBOT_SETS, PAPER_PIH_SECOND_PEAK, PegInHoleParams, lattices,
};
use bottlegym_agents::reproduce::{peg_in_hole_features_at, peg_in_hole_report};
use bottlegym_agents::sweep::run_sweep;
use bottlegym_agents::sweep_task::PegInHoleTask;
use bottlegym_benchmarks::{
    map_spec, no_more_args, take_config_arg, take_flag, take_number, take_preset, take_scale, take_switch,
};
use bottlegym_env::rng::derive_seed;
use bottlegym_env::{Env, NoiseModel, PegInHole, PegInHoleConfig};

fn run() -> Result<(), String> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let config = take_config_arg(&mut args)?;
    let seed: u64 = take_number(&mut args, "--seed", 0)?;
    let reps: u32 = take_number(&mut args, "--reps", 5)?;
    let robot_episodes: u32 = take_number(&mut args, "--robot-episodes", 200)?;
    let csv = take_flag(&mut args, "--csv", "a file")?;
    let tolerance = take_switch(&mut args, "--tolerance");
    let mirror = take_switch(&mut args, "--mirror-fork");
    // Φpih of the paper's sets in the world read: negated for the mirrored fork.
    let phi_sign = if mirror { -1.0 } else { 1.0 };
    let mirrored = |p: PegInHoleParams| PegInHoleParams {
        x_pih_m: p.x_pih_m,
        phi_pih_deg: phi_sign * p.phi_pih_deg,
    };
    let domain: KdeDomain = take_flag(&mut args, "--kde-domain", "data or lattice")?
        .map_or(Ok(KdeDomain::default()), |d| d.parse())
        .map_err(|e: bottlegym_agents::kde::KdeError| e.to_string())?;
    let scale = take_scale(&mut args)?;
    let preset = take_preset(&mut args)?;
    no_more_args(&args)?;
    let config_text = config.unwrap_or_default();
    let config = PegInHoleConfig::from_toml_str_over(&config_text, preset).map_err(|e| e.to_string())?;
    let task = PegInHoleTask { config };
    let lattice = lattices(scale).peg_in_hole;
    let start = std::time::Instant::now();
    let spec = map_spec(reps, derive_seed(seed, 2));
    if let Some(path) = &csv {
        let _ = std::fs::remove_file(path);
        let _ = std::fs::remove_file(format!("{path}.meta.json"));
    }
    let sweep =
        run_sweep(&task, &lattice, &spec, csv.as_deref().map(std::path::Path::new)).map_err(|e| e.to_string())?;
    let kde = peg_in_hole_kde(&lattice, &sweep, task.config.reward.force_cap_n, domain).map_err(|e| e.to_string())?;
    let mut report = peg_in_hole_report(&lattice, reps, &kde);
    if mirror {
        report.features = peg_in_hole_features_at(&kde, mirrored(PAPER_PIH_OPTIMUM), mirrored(PAPER_PIH_SECOND_PEAK));
        report.optimum = mirrored(report.optimum);
        for p in report.peaks.iter_mut().chain(report.second_peak.as_mut()) {
            p.phi_pih_deg = -p.phi_pih_deg;
        }
        report.warnings.push(
            "--mirror-fork: within_one_step, second_peak_near_paper and valley are the unmirrored map's".to_owned(),
        );
    }
    // The robot's sets on common random numbers, as `evaluate` runs them everywhere else.
    let sets: Vec<Vec<f64>> = PAPER_PIH_ROBOT_SETS
        .iter()
        .map(|(set, _, _)| mirrored(*set).point().to_vec())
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
                    "mean_crate_displacement_m": s.mean_crate_displacement_m,
                })
            })
            .collect()
    };
    let tolerance = if tolerance {
        tolerance_cases(&task.config, mirrored(PAPER_PIH_OPTIMUM))?
    } else {
        Vec::new()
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
        "scale": scale,
        "peg_in_hole": report,
        "mirror_fork": mirror,
        "mean_success_over_map": overall,
        "success_at_centre": centre,
        "robot_sets": robot,
        "robot_episodes": robot_episodes,
        "tolerance": tolerance,
        "wall_time_s": start.elapsed().as_secs_f64(),
    });
    println!("{}", serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?);
    Ok(())
}

/// §3.3's cases at [3.5 mm, 5°]: "a positional error larger than 0.0025m on one of the XY-axes or
/// a rotational error larger than 0.8° on one of the PY-Euler angles will lead to failure or to
/// the appearance of forces": each error alone, through the `fixed` noise model.
fn tolerance_cases(config: &PegInHoleConfig, at: PegInHoleParams) -> Result<Vec<serde_json::Value>, String> {
    let mut out = Vec::new();
    let cases = [
        ("offset_m", 0.0015, false),
        ("offset_m", 0.0035, true),
        ("rotation_deg", 0.4, false),
        ("rotation_deg", 1.5, true),
    ];
    for (kind, size, large) in cases {
        for axis in [0usize, 1] {
            for sign in [1.0, -1.0] {
                let mut cfg = config.clone();
                cfg.noise.model = NoiseModel::Fixed;
                let mut error = [0.0; 6];
                error[if kind == "offset_m" { axis } else { 3 + axis }] = sign * size;
                cfg.noise.hole.fixed_error = error;
                cfg.noise.bottle.fixed_error = [0.0; 6];
                let mut env = PegInHole::new(cfg).map_err(|e| e.to_string())?;
                env.reset(Some(0)).map_err(|e| e.to_string())?;
                let o = env.step(&at.point()).map_err(|e| e.to_string())?.info.outcome;
                let axis_name = ["x", "y"][axis];
                out.push(serde_json::json!({
                    "kind": kind, "axis": axis_name, "value": sign * size, "large": large,
                    "success": o.success, "max_force_uncapped_n": o.max_force_uncapped_n,
                }));
            }
        }
    }
    Ok(out)
}

fn main() -> std::process::ExitCode {
    bottlegym_benchmarks::exit_code(run)
}
