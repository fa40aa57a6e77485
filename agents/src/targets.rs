//! The fidelity targets a reproduction is judged by (the fidelity issue's list), each checked
//! against one run's report and stated as met or not: a target that is not met is a finding,
//! reported as such, never tuned away. What was tried to meet them is in
//! `benchmarks/results/fidelity/README.md`.
//!
//! Targets that need more than one run (the optima's spread over seeds, the wall time of both
//! presets' full runs) are measured by the fidelity study and not listed here.

use bottlegym_env::Preset;
use serde::Serialize;

use crate::paper::{PAPER_PIH_ROBOT_SETS, PAPER_PU_ROBOT_SET, PegInHoleParams};
use crate::report::{PegInHoleReport, PickUpReport, RobotSet};
use crate::task_kind::TaskKind;

/// Below this fraction of the lower peak, the product between the Peg-in-Hole peaks counts as
/// the paper's valley (§4.3: "the bottle gets stuck on the edge of the hole").
pub const VALLEY_BELOW: f64 = 0.6;

/// One target and whether this run meets it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Target {
    /// What is asked, e.g. `Peg-in-Hole optimum within one lattice step of [3.5 mm, 5°]`.
    pub target: String,
    /// What this run found.
    pub found: String,
    /// Whether the finding meets the target.
    pub met: bool,
}

/// The targets of `preset`'s reference: the paper's simulated results for `paper` (and `v0`,
/// which has no reference of its own), the real robot's for `robot`.
pub fn targets(
    preset: Preset,
    pick_up: &PickUpReport,
    peg_in_hole: &PegInHoleReport,
    sets: &[RobotSet],
) -> Vec<Target> {
    match preset {
        Preset::Robot => robot_targets(sets),
        Preset::V0 | Preset::Paper => simulation_targets(pick_up, peg_in_hole),
    }
}

fn simulation_targets(pu: &PickUpReport, pih: &PegInHoleReport) -> Vec<Target> {
    let (o, p) = (&pu.optimum, &pu.paper_optimum);
    let (q, r) = (&pih.optimum, &pih.paper_optimum);
    let s = &pih.paper_second_peak;
    vec![
        Target {
            target: format!(
                "Pick-Up optimum within one lattice step of [{:.1} mm, {:.1} mm, {:.1}°] in every coordinate",
                1e3 * p.x_pu_m,
                1e3 * p.h_pu_m,
                p.phi_pu_deg
            ),
            found: format!(
                "[{:.1} mm, {:.1} mm, {:.1}°]",
                1e3 * o.x_pu_m,
                1e3 * o.h_pu_m,
                o.phi_pu_deg
            ),
            met: pu.within_one_step.iter().all(|&b| b),
        },
        Target {
            target: format!(
                "Peg-in-Hole optimum within one lattice step of [{:.1} mm, {:.0}°]",
                1e3 * r.x_pih_m,
                r.phi_pih_deg
            ),
            found: format!("[{:.1} mm, {:.1}°]", 1e3 * q.x_pih_m, q.phi_pih_deg),
            met: pih.within_one_step.iter().all(|&b| b),
        },
        Target {
            target: format!(
                "a second Peg-in-Hole peak within 5 mm and 5° of [{:.0} mm, {:.0}°]",
                1e3 * s.x_pih_m,
                s.phi_pih_deg
            ),
            found: pih.second_peak.as_ref().map_or("no other peak".to_owned(), |k| {
                format!(
                    "[{:.1} mm, {:.1}°], {:.0} % of the optimum",
                    1e3 * k.x_pih_m,
                    k.phi_pih_deg,
                    100.0 * k.relative_height
                )
            }),
            met: pih.second_peak_near_paper,
        },
        Target {
            target: format!(
                "between the two peaks the product falls below {:.0} % of the lower one",
                100.0 * VALLEY_BELOW
            ),
            found: pih
                .valley
                .map_or("no second peak".to_owned(), |v| format!("{:.0} %", 100.0 * v)),
            met: pih.second_peak_near_paper && pih.valley.is_some_and(|v| v < VALLEY_BELOW),
        },
    ]
}

fn robot_targets(sets: &[RobotSet]) -> Vec<Target> {
    let rate = |task: &str, k: usize| {
        sets.iter()
            .filter(|s| s.task == task)
            .nth(k)
            .map(|s| s.simulated_success)
    };
    let pct = |v: Option<f64>| v.map_or("not run".to_owned(), |v| format!("{:.0} %", 100.0 * v));
    let (pu, opt, second, a, b) = (
        rate(TaskKind::PickUp.name(), 0),
        rate(TaskKind::PegInHole.name(), 0),
        rate(TaskKind::PegInHole.name(), 1),
        rate(TaskKind::PegInHole.name(), 2),
        rate(TaskKind::PegInHole.name(), 3),
    );
    let at_least = |v: Option<f64>, min: f64| v.is_some_and(|v| v >= min);
    let real = |r: Option<f64>| r.map_or("—".to_owned(), |r| format!("{:.0} %", 100.0 * r));
    let at = |p: &PegInHoleParams| format!("[{} mm, {}°]", 1e3 * p.x_pih_m, p.phi_pih_deg);
    let [(o, _, o_real), (s, _, s_real), (ga, _, _), (gb, _, _)] = &PAPER_PIH_ROBOT_SETS;
    vec![
        Target {
            target: format!(
                "Pick-Up at the paper's optimum succeeds 80-100 % (the robot: {}, §4.2)",
                real(PAPER_PU_ROBOT_SET.2)
            ),
            found: pct(pu),
            met: at_least(pu, 0.8),
        },
        Target {
            target: format!(
                "Peg-in-Hole at {} succeeds ≥ 95 % (the robot: {}, §4.4)",
                at(o),
                real(*o_real)
            ),
            found: pct(opt),
            met: at_least(opt, 0.95),
        },
        Target {
            target: format!(
                "Peg-in-Hole at {} clearly lower than at {} (the robot: {})",
                at(s),
                at(o),
                real(*s_real)
            ),
            found: format!("{} vs {}", pct(second), pct(opt)),
            // "Clearly": by more than the two rates' sampling error at 200 episodes (~3.5 points
            // each near 90 %), so by at least 10 points.
            met: matches!((second, opt), (Some(s), Some(o)) if o - s >= 0.1),
        },
        Target {
            target: format!("Peg-in-Hole at {} and {} good (≥ 80 %, §4.4)", at(ga), at(gb)),
            found: format!("{} and {}", pct(a), pct(b)),
            met: at_least(a, 0.8) && at_least(b, 0.8),
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::{PAPER_PIH_OPTIMUM, PAPER_PIH_SECOND_PEAK, PAPER_PU_OPTIMUM};
    use crate::report::PegInHolePeak;

    fn sets(rates: [f64; 5]) -> Vec<RobotSet> {
        rates
            .iter()
            .enumerate()
            .map(|(k, &r)| RobotSet {
                task: if k == 0 { TaskKind::PickUp } else { TaskKind::PegInHole }.name(),
                paper: "",
                paper_real_success: None,
                params: serde_json::Value::Null,
                episodes: 200,
                simulated_success: r,
                mean_force_n_or_grasp_score: 0.0,
            })
            .collect()
    }

    fn met(t: &[Target]) -> Vec<bool> {
        t.iter().map(|t| t.met).collect()
    }

    #[test]
    fn the_robot_targets_quote_the_papers_sets() {
        let t: Vec<String> = robot_targets(&[]).into_iter().map(|t| t.target).collect();
        assert_eq!(
            t,
            [
                "Pick-Up at the paper's optimum succeeds 80-100 % (the robot: 90 %, §4.2)",
                "Peg-in-Hole at [3.5 mm, 5°] succeeds ≥ 95 % (the robot: 100 %, §4.4)",
                "Peg-in-Hole at [-10 mm, -30°] clearly lower than at [3.5 mm, 5°] (the robot: 70 %)",
                "Peg-in-Hole at [-2.5 mm, -15°] and [5 mm, 25°] good (≥ 80 %, §4.4)",
            ]
        );
    }

    #[test]
    fn the_robots_ordering_is_met_only_as_the_robot_had_it() {
        // The robot's own figures (§4.2, §4.4) with "good" read as 85 %.
        assert_eq!(met(&robot_targets(&sets([0.9, 1.0, 0.7, 0.85, 0.85]))), [true; 4]);
        // This scene's full `robot` run: the second peak above the optimum.
        assert_eq!(
            met(&robot_targets(&sets([1.0, 0.62, 0.82, 0.64, 0.58]))),
            [true, false, false, false]
        );
        // A second peak lower, but within sampling error, is not "clearly lower".
        assert!(!robot_targets(&sets([0.9, 0.97, 0.92, 0.9, 0.9]))[2].met);
        // A missing set fails its target rather than passing it.
        assert_eq!(
            met(&robot_targets(&sets([0.9, 1.0, 0.7, 0.85, 0.85])[..3])),
            [true, true, true, false]
        );
    }

    fn reports(
        second: Option<(PegInHoleParams, f64)>,
        valley: Option<f64>,
        near: bool,
    ) -> (PickUpReport, PegInHoleReport) {
        let paper = PAPER_PU_OPTIMUM;
        let pu = PickUpReport {
            lattice: vec![],
            repetitions: 1,
            optimum: paper,
            paper_optimum: paper,
            within_one_step: [true, true, false],
            sweep_success_at_optimum: 1.0,
            sweep_grasp_score_at_optimum: 1.0,
            episodes: 1,
            causes: [0; bottlegym_env::FailureCause::ALL.len()],
            features: crate::report::PickUpFeatures { at_paper_optimum: 1.0 },
        };
        let second = second.map(|(p, h)| PegInHolePeak {
            x_pih_m: p.x_pih_m,
            phi_pih_deg: p.phi_pih_deg,
            relative_height: h,
        });
        let pih = PegInHoleReport {
            lattice: vec![],
            repetitions: 1,
            optimum: PAPER_PIH_OPTIMUM,
            peaks: second.into_iter().collect(),
            second_peak: second,
            second_peak_near_paper: near,
            valley,
            paper_optimum: PAPER_PIH_OPTIMUM,
            paper_second_peak: PAPER_PIH_SECOND_PEAK,
            within_one_step: [true, true],
            bandwidths: [[0.0; 2]; 2],
            warnings: vec![],
            kde_domain: Default::default(),
            features: crate::report::PegInHoleFeatures {
                at_paper_optimum: 1.0,
                at_paper_second_peak: 0.8,
                second_peak_prominence: 1.0,
                valley_between_paper_sets: valley.unwrap_or(1.0),
            },
            episodes: 1,
        };
        (pu, pih)
    }

    #[test]
    fn the_valley_counts_only_below_the_bar_and_between_the_papers_peaks() {
        let peak = Some((PAPER_PIH_SECOND_PEAK, 0.8));
        let (pu, pih) = reports(peak, Some(0.5), true);
        assert_eq!(met(&simulation_targets(&pu, &pih)), [false, true, true, true]);
        let (pu, pih) = reports(peak, Some(0.96), true);
        assert_eq!(met(&simulation_targets(&pu, &pih))[2..], [true, false]);
        // A deep valley towards some other peak is not the paper's valley.
        let other = Some((
            PegInHoleParams {
                x_pih_m: 0.02,
                phi_pih_deg: 30.0,
            },
            0.8,
        ));
        let (pu, pih) = reports(other, Some(0.3), false);
        assert_eq!(met(&simulation_targets(&pu, &pih))[2..], [false, false]);
        let (pu, pih) = reports(None, None, false);
        let t = simulation_targets(&pu, &pih);
        assert_eq!(met(&t)[2..], [false, false]);
        assert_eq!(t[2].found, "no other peak");
    }

    #[test]
    fn each_preset_is_judged_by_its_own_reference() {
        let (pu, pih) = reports(None, None, false);
        let robot = sets([0.9, 1.0, 0.7, 0.85, 0.85]);
        assert!(targets(Preset::Robot, &pu, &pih, &robot)[0].target.contains("robot"));
        for p in [Preset::Paper, Preset::V0] {
            assert!(targets(p, &pu, &pih, &robot)[0].target.contains("lattice step"));
        }
    }
}
