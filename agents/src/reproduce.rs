//! The paper's experiment end to end: both sweeps, both KDEs, the parameter sets tried on the real
//! robot, figures, `report.json` and `report.md`.
//!
//! The lattices, repetitions and robot-set episodes of each [`Scale`] are
//! [`paper::grids`](crate::paper::grids). The KDE bandwidths are the steps of the lattice swept,
//! as in the paper.

mod figures;
mod markdown;

use std::path::{Path, PathBuf};
use std::time::Instant;

use bottlegym_env::rng::derive_seed;
use bottlegym_env::{PegInHoleConfig, PickUpConfig, Preset};
use serde::Serialize;

use crate::clips::{Clip, clip, clip_render_config};
use crate::kde_agent::{KdeDomain, PegInHoleKde, PickUpKde, peg_in_hole_kde, pick_up_kde};
use crate::lattice::Lattice;
use crate::paper::{
    PAPER_PIH_OPTIMUM, PAPER_PIH_ROBOT_SETS, PAPER_PIH_SECOND_PEAK, PAPER_PU_OPTIMUM, PAPER_PU_ROBOT_SET,
    PegInHoleParams, PickUpParams, ScaleGrids, ScaleLattices, grids, lattices,
};
use crate::pool::worker_count;
use crate::report::{PegInHolePeak, PegInHoleReport, PickUpReport, RobotSet};
use crate::run_sets::{ParamSet, RunControl, SeedStream, run_sets};
use crate::scale::Scale;
use crate::set_summary::SetSummary;
use crate::sweep::{SweepSpec, run_sweep};
use crate::sweep_task::{PegInHoleTask, PickUpTask, SweepTask};
use crate::targets::targets;
use crate::task_kind::TaskKind;
use figures::draw_figures;
use markdown::markdown;

/// Arguments of [`reproduce`].
#[derive(Debug, Clone)]
pub struct ReproduceOptions {
    /// Scale of the run.
    pub scale: Scale,
    /// Output directory (sweep CSVs, figures, reports).
    pub out: PathBuf,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Base seed.
    pub seed: u64,
    /// Progress bars on stderr.
    pub progress: bool,
    /// The preset the configurations were built over, recorded in the reports.
    pub preset: Preset,
    /// Pick-Up configuration.
    pub pick_up: PickUpConfig,
    /// Peg-in-Hole configuration.
    pub peg_in_hole: PegInHoleConfig,
    /// The box of the Peg-in-Hole's diffusion KDE (default: kde2d's own).
    pub kde_domain: KdeDomain,
}

pub use crate::run_report::{DepositRun, Report, Timing};

/// Errors of a reproduction run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReproduceError {
    /// A sweep failed.
    #[error(transparent)]
    Sweep(#[from] crate::sweep_error::SweepError),
    /// A KDE failed.
    #[error("KDE: {0}")]
    Kde(#[from] crate::kde::KdeError),
    /// A figure could not be drawn.
    #[error("figure: {0}")]
    Figure(#[from] crate::figures::FigureError),
    /// An environment failed.
    #[error(transparent)]
    Env(#[from] bottlegym_env::EnvError),
    /// A clip could not be rendered or encoded.
    #[error("clip: {0}")]
    Video(#[from] crate::video::VideoError),
    /// Writing a report failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// One of the reproduction's two sweeps: its task, grid, results file and seeding. A sweep
/// shared out over a cluster (`python -m bottlegym reproduce --executor ray`) fills exactly these
/// files first; [`reproduce`] then finds every set done and goes on.
#[derive(Debug, Clone, PartialEq)]
pub struct ReproduceSweep {
    /// The task swept.
    pub task: TaskKind,
    /// The scale's grid name (`bottlegym_agents::grid`).
    pub grid: &'static str,
    /// The results CSV, in the output directory.
    pub results_path: PathBuf,
    /// Episodes per parameter set.
    pub repetitions: u32,
    /// The sweep's base seed, derived from the run's.
    pub base_seed: u64,
}

/// The two sweeps of the reproduction `opts` runs, Pick-Up first.
pub fn sweeps(opts: &ReproduceOptions) -> [ReproduceSweep; 2] {
    let ScaleGrids {
        pick_up_repetitions,
        peg_in_hole_repetitions,
        ..
    } = grids(opts.scale);
    let plan = |task: TaskKind, repetitions, stream| ReproduceSweep {
        task,
        grid: opts.scale.grid_name(),
        results_path: opts.out.join(format!("{}_sweep.csv", task.name())),
        repetitions,
        base_seed: derive_seed(opts.seed, stream),
    };
    [
        plan(TaskKind::PickUp, pick_up_repetitions, 1),
        plan(TaskKind::PegInHole, peg_in_hole_repetitions, 2),
    ]
}

/// Runs the whole reproduction and writes its outputs into `opts.out`.
pub fn reproduce(opts: &ReproduceOptions) -> Result<Report, ReproduceError> {
    let start = Instant::now();
    let out = &opts.out;
    std::fs::create_dir_all(out).map_err(|source| ReproduceError::Io {
        path: out.clone(),
        source,
    })?;
    let ScaleGrids { robot_episodes, .. } = grids(opts.scale);
    let ScaleLattices {
        pick_up: pu_lattice,
        peg_in_hole: pih_lattice,
    } = lattices(opts.scale);
    let threads = worker_count(opts.threads);
    let [pu_plan, pih_plan] = sweeps(opts);
    let spec = |plan: &ReproduceSweep| SweepSpec {
        repetitions: plan.repetitions,
        base_seed: plan.base_seed,
        threads,
        progress: opts.progress,
        stop_after: None,
        cancel: None,
    };

    let mut timings = Vec::new();
    let mut phase = Instant::now();
    let mut lap = |name: &'static str| {
        timings.push(Timing {
            phase: name,
            seconds: phase.elapsed().as_secs_f64(),
        });
        phase = Instant::now();
    };
    let pu_task = PickUpTask {
        config: opts.pick_up.clone(),
    };
    let pu_sweep = run_sweep(&pu_task, &pu_lattice, &spec(&pu_plan), Some(&pu_plan.results_path))?;
    lap("Pick-Up sweep");
    let pih_task = PegInHoleTask {
        config: opts.peg_in_hole.clone(),
    };
    let pih_sweep = run_sweep(&pih_task, &pih_lattice, &spec(&pih_plan), Some(&pih_plan.results_path))?;
    lap("Peg-in-Hole sweep");

    let pu_kde = pick_up_kde(&pu_lattice, &pu_sweep)?;
    let pih_kde = peg_in_hole_kde(
        &pih_lattice,
        &pih_sweep,
        opts.peg_in_hole.reward.force_cap_n,
        opts.kde_domain,
    )?;
    lap("KDEs");

    let robot_seed = derive_seed(opts.seed, 3);
    let real_robot_sets = robot_sets(&pu_task, &pih_task, robot_episodes, robot_seed, threads)?;
    lap("robot sets");
    let deposit = deposit_run(opts, &pu_kde, &pih_kde, robot_episodes, derive_seed(opts.seed, 4))?;
    lap("deposit");
    let figures = draw_figures(out, &pu_lattice, &pu_sweep, &pu_kde, &pih_lattice, &pih_sweep, &pih_kde)?;
    lap("figures");
    let clips = robot_clips(&pu_task, &pih_task, robot_seed)?;
    lap("clips");

    let pu_report = pick_up_report(&pu_lattice, pu_plan.repetitions, &pu_sweep, &pu_kde);
    let pih_report = peg_in_hole_report(&pih_lattice, pih_plan.repetitions, &pih_kde);
    let episodes = pu_report.episodes
        + pih_report.episodes
        + real_robot_sets.iter().map(|s| u64::from(s.episodes)).sum::<u64>()
        + deposit.as_ref().map_or(0, |d| u64::from(d.episodes));
    let targets = targets(opts.preset, &pu_report, &pih_report, &real_robot_sets);
    let report = Report {
        scale: opts.scale,
        seed: opts.seed,
        preset: opts.preset,
        threads,
        episodes,
        wall_time_s: start.elapsed().as_secs_f64(),
        pick_up: pu_report,
        peg_in_hole: pih_report,
        real_robot_sets,
        deposit,
        targets,
        figures,
        timings,
    };
    let json = serde_json::to_string_pretty(&report).expect("the report serialises");
    write(&out.join("report.json"), &(json + "\n"))?;
    write(&out.join("report.md"), &markdown(&report))?;
    let arguments = [
        ("scale", format!("{:?}", opts.scale).to_lowercase()),
        ("out", opts.out.display().to_string()),
        ("threads", format!("{} (asked: {})", threads, opts.threads)),
        ("seed", opts.seed.to_string()),
        ("preset", opts.preset.to_string()),
        (
            "Pick-Up configuration",
            overridden(opts.pick_up == PickUpConfig::preset(opts.preset)),
        ),
        (
            "Peg-in-Hole configuration",
            overridden(opts.peg_in_hole == PegInHoleConfig::preset(opts.preset)),
        ),
    ];
    let html = crate::report_html::page(&report, out, &clips, &arguments).map_err(|source| ReproduceError::Io {
        path: out.clone(),
        source,
    })?;
    write(&out.join("report.html"), &html)?;
    Ok(report)
}

fn overridden(same: bool) -> String {
    if same {
        "the preset's"
    } else {
        "the preset's with overrides"
    }
    .to_owned()
}

/// The first counted episode of each robot set ([`robot_sets`]' seeds), rendered, in the order
/// of the report's sets.
fn robot_clips(pu: &PickUpTask, pih: &PegInHoleTask, seed: u64) -> Result<Vec<Clip>, ReproduceError> {
    let first = |k: usize| robot_stream(seed, k).seed(0);
    let config = clip_render_config();
    let mut clips = vec![clip(pu, &PAPER_PU_ROBOT_SET.0.point(), first(0), config.clone())?];
    for (k, (set, _, _)) in PAPER_PIH_ROBOT_SETS.iter().enumerate() {
        clips.push(clip(pih, &set.point(), first(k + 1), config.clone())?);
    }
    Ok(clips)
}

/// The seeds of robot set `k` (0: Pick-Up's, then Peg-in-Hole's in the paper's order).
fn robot_stream(seed: u64, k: usize) -> SeedStream {
    SeedStream::Derived {
        base: derive_seed(seed, k as u64),
        first: 0,
    }
}

fn write(path: &Path, text: &str) -> Result<(), ReproduceError> {
    std::fs::write(path, text).map_err(|source| ReproduceError::Io {
        path: path.to_owned(),
        source,
    })
}

/// Episodes per Pick-Up failure cause over `sweep`, every cause of `FailureCause::ALL` counted
/// (`unreachable` too, which only an arm gives).
fn cause_totals(sweep: &[SetSummary]) -> [u64; bottlegym_env::FailureCause::ALL.len()] {
    let mut causes = [0u64; bottlegym_env::FailureCause::ALL.len()];
    for s in sweep {
        for (c, &n) in causes.iter_mut().zip(&s.causes) {
            *c += u64::from(n);
        }
    }
    causes
}

/// The Pick-Up part of the report from its sweep over `lattice` with `reps` repetitions and its KDE.
pub fn pick_up_report(lattice: &Lattice, reps: u32, sweep: &[SetSummary], kde: &PickUpKde) -> PickUpReport {
    let [h, x, phi] = kde.optimum;
    let paper = PAPER_PU_OPTIMUM;
    let step = lattice.step();
    let at = &sweep[kde.optimum_index];
    let causes = cause_totals(sweep);
    PickUpReport {
        lattice: lattice.ranges(),
        repetitions: reps,
        optimum: PickUpParams {
            x_pu_m: x,
            h_pu_m: h,
            phi_pu_deg: phi.to_degrees(),
        },
        paper_optimum: paper,
        within_one_step: [
            (x - paper.x_pu_m).abs() <= step[1] + 1e-9,
            (h - paper.h_pu_m).abs() <= step[0] + 1e-9,
            (phi.to_degrees() - paper.phi_pu_deg).abs() <= step[2].to_degrees() + 1e-9,
        ],
        sweep_success_at_optimum: at.success_rate,
        sweep_grasp_score_at_optimum: at.mean_grasp_score,
        episodes: sweep.iter().map(|s| u64::from(s.episodes)).sum(),
        causes,
        features: pick_up_features(lattice, kde),
    }
}

/// The density's reading at the paper's optimum; NaN only when `lattice` is not the KDE's.
pub fn pick_up_features(lattice: &Lattice, kde: &PickUpKde) -> crate::report::PickUpFeatures {
    let p = PAPER_PU_OPTIMUM;
    crate::report::PickUpFeatures {
        at_paper_optimum: kde
            .relative_density_at(lattice, [p.h_pu_m, p.x_pu_m, p.phi_pu_deg.to_radians()])
            .unwrap_or(f64::NAN),
    }
}

/// The Peg-in-Hole part of the report from its KDE over `lattice` with `reps` repetitions.
pub fn peg_in_hole_report(lattice: &Lattice, reps: u32, kde: &PegInHoleKde) -> PegInHoleReport {
    let p = |x: f64, phi: f64| PegInHoleParams {
        x_pih_m: x,
        phi_pih_deg: phi.to_degrees(),
    };
    let peak = |k: &crate::kde_agent::Peak| PegInHolePeak {
        x_pih_m: k.x_pih_m,
        phi_pih_deg: k.phi_pih_rad.to_degrees(),
        relative_height: k.relative_height,
    };
    let paper = PAPER_PIH_OPTIMUM;
    let step = lattice.step();
    let o = kde.optimum;
    let second = PAPER_PIH_SECOND_PEAK;
    let steps_from_second = |k: &crate::kde_agent::Peak| {
        ((k.x_pih_m - second.x_pih_m) / step[0])
            .hypot((k.phi_pih_rad.to_degrees() - second.phi_pih_deg) / step[1].to_degrees())
    };
    let nearest = kde
        .peaks
        .iter()
        .min_by(|a, b| steps_from_second(a).total_cmp(&steps_from_second(b)));
    PegInHoleReport {
        lattice: lattice.ranges(),
        repetitions: reps,
        optimum: p(o.x_pih_m, o.phi_pih_rad),
        peaks: kde.peaks.iter().take(5).map(peak).collect(),
        second_peak: nearest.map(peak),
        second_peak_near_paper: nearest.is_some_and(|k| {
            (k.x_pih_m - second.x_pih_m).abs() <= 0.005 + 1e-9
                && (k.phi_pih_rad.to_degrees() - second.phi_pih_deg).abs() <= 5.0 + 1e-9
        }),
        valley: nearest.map(|k| kde.valley_between(&kde.optimum, k)),
        paper_optimum: paper,
        paper_second_peak: second,
        within_one_step: [
            (o.x_pih_m - paper.x_pih_m).abs() <= step[0] + 1e-9,
            (o.phi_pih_rad.to_degrees() - paper.phi_pih_deg).abs() <= step[1].to_degrees() + 1e-9,
        ],
        bandwidths: [kde.success.bandwidth, kde.force.bandwidth],
        warnings: kde.warnings.clone(),
        kde_domain: kde.domain,
        features: peg_in_hole_features(kde),
        episodes: lattice.len() as u64 * u64::from(reps),
    }
}

/// The surface's readings at the paper's two sets. Both lie inside the paper's lattice; on a
/// custom lattice that leaves them out they read the estimator's margin beyond it (kde2d's box
/// reaches a quarter of the range further), and they are NaN only outside that box.
pub fn peg_in_hole_features(kde: &PegInHoleKde) -> crate::report::PegInHoleFeatures {
    peg_in_hole_features_at(kde, PAPER_PIH_OPTIMUM, PAPER_PIH_SECOND_PEAK)
}

/// The same readings at any two sets `optimum` and `second` (e.g. the paper's mirrored in Φpih,
/// which is where they lie for a fork whose open side faces the other way).
pub fn peg_in_hole_features_at(
    kde: &PegInHoleKde,
    optimum: PegInHoleParams,
    second: PegInHoleParams,
) -> crate::report::PegInHoleFeatures {
    let at = |p: PegInHoleParams| (p.x_pih_m, p.phi_pih_deg.to_radians());
    let (ox, ophi) = at(optimum);
    let (sx, sphi) = at(second);
    let relative = |x, phi| kde.relative_product_at(x, phi).unwrap_or(f64::NAN);
    let as_peak = |x_pih_m, phi_pih_rad| crate::kde_agent::Peak {
        x_pih_m,
        phi_pih_rad,
        relative_height: relative(x_pih_m, phi_pih_rad),
    };
    crate::report::PegInHoleFeatures {
        at_paper_optimum: relative(ox, ophi),
        at_paper_second_peak: relative(sx, sphi),
        second_peak_prominence: kde
            .local_prominence(sx, sphi, [0.005, 10f64.to_radians()])
            .unwrap_or(f64::NAN),
        valley_between_paper_sets: kde.valley_between(&as_peak(ox, ophi), &as_peak(sx, sphi)),
    }
}

/// Runs `episodes` episodes at each parameter set the paper tried on the robot, robot set `k`
/// (Pick-Up's first) on the seed stream `derive_seed(seed, k)`.
fn robot_sets(
    pu: &PickUpTask,
    pih: &PegInHoleTask,
    episodes: u32,
    seed: u64,
    threads: usize,
) -> Result<Vec<RobotSet>, ReproduceError> {
    let stream = |k: usize| robot_stream(seed, k);
    let (pu_set, pu_paper, pu_real) = PAPER_PU_ROBOT_SET;
    let pu_point = pu_set.point();
    let pu_run = [ParamSet {
        index: 0,
        params: &pu_point,
        seeds: stream(0),
    }];
    let pih_points = PAPER_PIH_ROBOT_SETS.map(|(set, _, _)| set.point());
    let pih_runs: Vec<ParamSet<'_>> = pih_points
        .iter()
        .enumerate()
        .map(|(k, point)| ParamSet {
            index: k + 1,
            params: point,
            seeds: stream(k + 1),
        })
        .collect();
    let control = RunControl::threads(threads);
    let pu_summary = run_sets(pu, &pu_run, episodes, control)?.into_iter().flatten();
    let pih_summaries = run_sets(pih, &pih_runs, episodes, control)?.into_iter().flatten();
    let robot_set = |task, paper, real, params, s: SetSummary, metric| RobotSet {
        task,
        paper,
        paper_real_success: real,
        params,
        episodes,
        simulated_success: s.success_rate,
        mean_force_n_or_grasp_score: metric,
    };
    let mut sets: Vec<RobotSet> = pu_summary
        .map(|s| {
            let g = s.mean_grasp_score;
            robot_set(pu.name(), pu_paper, pu_real, json(&pu_set), s, g)
        })
        .collect();
    sets.extend(pih_summaries.zip(PAPER_PIH_ROBOT_SETS).map(|(s, (set, paper, real))| {
        let f = s.mean_max_force_n;
        robot_set(pih.name(), paper, real, json(&set), s, f)
    }));
    Ok(sets)
}

/// The whole deposit at both KDE optima, `episodes` of them, episode `e` reset with
/// `evaluation_seed(seed, e)`; `None` when the preset's Peg-in-Hole has no fork.
fn deposit_run(
    opts: &ReproduceOptions,
    pu: &PickUpKde,
    pih: &PegInHoleKde,
    episodes: u32,
    seed: u64,
) -> Result<Option<DepositRun>, ReproduceError> {
    use bottlegym_env::deposit::{BottleDeposit, DepositConfig, DepositInfo};
    use bottlegym_env::{Env, scene_config::GraspModel};
    if opts.peg_in_hole.scene.grasp.model != GraspModel::Fork {
        return Ok(None);
    }
    let mut env = BottleDeposit::new(DepositConfig {
        pick_up: opts.pick_up.clone(),
        peg_in_hole: opts.peg_in_hole.clone(),
        ..DepositConfig::default()
    })?;
    let [h, x, phi] = pu.optimum;
    let params = [h, x, phi, pih.optimum.x_pih_m, pih.optimum.phi_pih_rad];
    let mut run = DepositRun {
        params,
        episodes,
        successes: 0,
        pick_up_failures: 0,
        carry_drops: 0,
    };
    for e in 0..episodes {
        env.reset(Some(crate::run_sets::evaluation_seed(seed, u64::from(e))))?;
        let mut step = env.step(&params)?;
        if let DepositInfo::PickUp {
            info, carry_dropped, ..
        } = &step.info
        {
            run.pick_up_failures += u32::from(!info.outcome.success);
            run.carry_drops += u32::from(*carry_dropped);
        }
        if !(step.terminated || step.truncated) {
            step = env.step(&params)?;
        }
        run.successes += u32::from(step.info.deposit_success());
    }
    Ok(Some(run))
}

fn json(params: &impl Serialize) -> serde_json::Value {
    serde_json::to_value(params).expect("parameters serialise")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(causes: Vec<u32>) -> SetSummary {
        SetSummary {
            index: 0,
            params: vec![0.0; 3],
            episodes: causes.iter().sum(),
            success_rate: 0.0,
            mean_grasp_score: 0.0,
            mean_max_force_n: 0.0,
            mean_crate_displacement_m: 0.0,
            causes,
        }
    }

    #[test]
    fn every_pick_up_cause_is_totalled_unreachable_included() {
        let n = bottlegym_env::FailureCause::ALL.len();
        let mut a = vec![0u32; n];
        let mut b = vec![0u32; n];
        a[0] = 3;
        a[n - 1] = 2;
        b[1] = 4;
        b[n - 1] = 5;
        let totals = cause_totals(&[set(a), set(b)]);
        assert_eq!(bottlegym_env::FailureCause::ALL[n - 1].as_str(), "unreachable");
        assert_eq!(totals[n - 1], 7);
        assert_eq!(totals.iter().sum::<u64>(), 14);
    }
}
