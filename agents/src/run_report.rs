//! `report.json`: what a reproduction run found, as its reports show it.

use bottlegym_env::Preset;
use serde::Serialize;

use crate::report::{PegInHoleReport, PickUpReport, RobotSet};
use crate::scale::Scale;
use crate::targets::Target;

/// `report.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Scale of the run.
    pub scale: Scale,
    /// Base seed.
    pub seed: u64,
    /// The preset the configurations were built over (`v0`, `paper` or `robot`).
    pub preset: Preset,
    /// Worker threads used.
    pub threads: usize,
    /// Episodes simulated in all.
    pub episodes: u64,
    /// Wall time of the whole run.
    pub wall_time_s: f64,
    /// Pick-Up.
    pub pick_up: PickUpReport,
    /// Peg-in-Hole.
    pub peg_in_hole: PegInHoleReport,
    /// The parameter sets tried on the robot (§4.2, §4.4).
    pub real_robot_sets: Vec<RobotSet>,
    /// The whole deposit (`bottlegym/BottleDeposit-v0`) at both KDE optima; `None` when the
    /// preset's Peg-in-Hole has no fork to carry the bottle in (`v0`).
    pub deposit: Option<DepositRun>,
    /// The preset's fidelity targets and whether this run meets them.
    pub targets: Vec<Target>,
    /// Figures written, relative to the output directory.
    pub figures: Vec<String>,
    /// Wall time of each phase of the run.
    pub timings: Vec<Timing>,
}

/// The whole deposit at both KDE optima: the Pick-Up's, then the Peg-in-Hole's with the bottle
/// where the Pick-Up and the carry left it (§3, Fig. 1).
#[derive(Debug, Clone, Serialize)]
pub struct DepositRun {
    /// `[h_pu_m, x_pu_m, phi_pu_rad, x_pih_m, phi_pih_rad]`.
    pub params: [f64; 5],
    /// Deposits run.
    pub episodes: u32,
    /// Deposits whose insertion succeeded.
    pub successes: u32,
    /// Deposits whose Pick-Up failed.
    pub pick_up_failures: u32,
    /// Deposits whose bottle left the fork during the carry.
    pub carry_drops: u32,
}

impl DepositRun {
    /// The run in a sentence, for both reports: the parameters, the successes and where the
    /// others ended.
    pub fn summary(&self) -> String {
        let [h, x, phi, x_pih, phi_pih] = self.params;
        format!(
            "bottlegym/BottleDeposit-v0: the Pick-Up at [{:.4} m, {:.4} m, {:.1}°], the carry, the Peg-in-Hole at [{:.4} m, {:.1}°] with the bottle where the carry left it. {} of {} deposits succeeded ({:.0} %); {} ended at a failed Pick-Up, {} dropped the bottle in the carry.",
            h,
            x,
            phi.to_degrees(),
            x_pih,
            phi_pih.to_degrees(),
            self.successes,
            self.episodes,
            100.0 * f64::from(self.successes) / f64::from(self.episodes.max(1)),
            self.pick_up_failures,
            self.carry_drops
        )
    }
}

/// The wall time of one phase of a run.
#[derive(Debug, Clone, Serialize)]
pub struct Timing {
    /// What ran.
    pub phase: &'static str,
    /// Its wall time, s.
    pub seconds: f64,
}
