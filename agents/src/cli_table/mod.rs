//! What the `bottlegym` command prints: episode reports and the demo table.

pub mod episode_report;

use bottlegym_env::PegInHoleConfig;

use crate::paper::PAPER_PIH_ROBOT_SETS;
use crate::run_sets::{ParamSet, RunControl, SeedStream, run_sets};
use crate::sweep_error::SweepError;
use crate::sweep_task::PegInHoleTask;

/// The demo's corners of the Peg-in-Hole box, `(Xpih m, Φpih °)`, after the paper's robot sets.
const DEMO_CORNERS: [(f64, f64); 4] = [(0.0, 0.0), (0.03, 45.0), (-0.03, -45.0), (-0.03, 45.0)];

/// The parameter sets of the demo, `(Xpih m, Φpih °)`: the sets the paper tried on the robot
/// (its optimum, its second peak, the two it found good, §4.4), then a few corners.
pub fn demo_sets() -> Vec<(f64, f64)> {
    PAPER_PIH_ROBOT_SETS
        .iter()
        .map(|(p, _, _)| (p.x_pih_m, p.phi_pih_deg))
        .chain(DEMO_CORNERS)
        .collect()
}

/// Runs every demo set `repetitions` times under the configured noise and renders a table with
/// success rate, mean peak force and mean crate displacement per set; set `i`'s episodes are on
/// the seed stream a sweep would give it (`derive_seed(seed, i · repetitions + r)`).
///
/// # Errors
/// The environment's error, or [`SweepError::InvalidArgument`] for `repetitions = 0`.
pub fn demo_table(cfg: PegInHoleConfig, repetitions: u32, seed: u64) -> Result<String, SweepError> {
    let noise = cfg.noise.model;
    let task = PegInHoleTask { config: cfg };
    let sets = demo_sets();
    let points: Vec<[f64; 2]> = sets.iter().map(|&(x, phi_deg)| [x, phi_deg.to_radians()]).collect();
    let runs = ParamSet::numbered(&points, |i| SeedStream::sweep(seed, i, repetitions));
    let summaries = run_sets(&task, &runs, repetitions, RunControl::threads(0))?;
    let mut out = String::new();
    out.push_str(&format!(
        "Peg-in-Hole, {repetitions} episodes per set, noise {noise:?}, base seed {seed}\n\n"
    ));
    out.push_str("| Xpih [m] | Φpih [°] | success | mean max force [N] | mean crate displacement [mm] |\n");
    out.push_str("|---:|---:|---:|---:|---:|\n");
    for (&(x, phi_deg), s) in sets.iter().zip(summaries.into_iter().flatten()) {
        out.push_str(&format!(
            "| {x:.4} | {phi_deg:.0} | {:.0} % | {:.1} | {:.2} |\n",
            100.0 * s.success_rate,
            s.mean_max_force_n,
            1000.0 * s.mean_crate_displacement_m
        ));
    }
    Ok(out)
}
