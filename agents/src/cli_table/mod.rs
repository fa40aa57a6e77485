//! What the `bottlegym` command prints: episode reports and the demo table.

pub mod episode_report;

use bottlegym_env::peg_in_hole::PegInHoleOutcome;
use bottlegym_env::rng::derive_seed;
use bottlegym_env::{Env, PegInHole, PegInHoleConfig, Result};

use crate::paper::PAPER_PIH_ROBOT_SETS;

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
/// success rate, mean peak force and mean crate displacement per set.
pub fn demo_table(cfg: PegInHoleConfig, repetitions: u64, seed: u64) -> Result<String> {
    let mut env = PegInHole::new(cfg)?;
    let mut out = String::new();
    out.push_str(&format!(
        "Peg-in-Hole, {} episodes per set, noise {:?}, base seed {seed}\n\n",
        repetitions,
        env.config().noise.model
    ));
    out.push_str("| Xpih [m] | Φpih [°] | success | mean max force [N] | mean crate displacement [mm] |\n");
    out.push_str("|---:|---:|---:|---:|---:|\n");
    for (set, (x, phi_deg)) in demo_sets().into_iter().enumerate() {
        let mut outcomes: Vec<PegInHoleOutcome> = Vec::new();
        for rep in 0..repetitions {
            env.reset(Some(derive_seed(seed, set as u64 * repetitions + rep)))?;
            outcomes.push(env.step(&[x, phi_deg.to_radians()])?.info.outcome);
        }
        let n = outcomes.len().max(1) as f64;
        let success = outcomes.iter().filter(|o| o.success).count() as f64 / n;
        let force = outcomes.iter().map(|o| o.max_force_n).sum::<f64>() / n;
        let disp = outcomes.iter().map(|o| o.crate_displacement_m).sum::<f64>() / n;
        out.push_str(&format!(
            "| {x:.4} | {phi_deg:.0} | {:.0} % | {force:.1} | {:.2} |\n",
            100.0 * success,
            1000.0 * disp
        ));
    }
    Ok(out)
}
