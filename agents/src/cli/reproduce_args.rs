//! `bottlegym reproduce`: its arguments, the reproduction they run and the summary printed.

use std::path::PathBuf;

use bottlegym_env::{PegInHoleConfig, PickUpConfig, Preset};
use clap::{Args, ValueEnum};

use super::executor::{ExecutorArgs, PlannedSweep, RayPlan};
use super::{Host, config_text, kde_domain_parser, preset_parser, read_config};
use crate::kde_agent::KdeDomain;
use crate::reproduce::{ReproduceOptions, reproduce, sweeps};
use crate::scale::Scale;

/// The arguments of `reproduce`.
#[derive(Args)]
pub(super) struct ReproduceArgs {
    /// `quick` (coarser Pick-Up lattice, 3 repetitions: about a minute), `full` (the paper's
    /// lattices and repetitions) or `smoke` (a check that everything runs).
    #[arg(long, value_enum, default_value_t = ScaleArg::Quick)]
    scale: ScaleArg,
    /// Output directory for the sweep CSVs, figures, report.md and report.json. A sweep killed
    /// part-way resumes when started again with the same arguments.
    #[arg(long, default_value = "out/reproduce")]
    out: PathBuf,
    /// Worker threads (0: one per core). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Base seed of every episode.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The base configuration that `--pick-up-config` and `--peg-in-hole-config` override: `paper` (the paper's simulation),
    /// `robot` (the real robot's trials) or `v0` (the original scene).
    #[arg(long, default_value_t = Preset::Paper, value_parser = preset_parser())]
    preset: Preset,
    /// TOML file overriding parts of the Pick-Up configuration.
    #[arg(long)]
    pick_up_config: Option<PathBuf>,
    /// TOML file overriding parts of the Peg-in-Hole configuration.
    #[arg(long)]
    peg_in_hole_config: Option<PathBuf>,
    /// The box of the Peg-in-Hole's diffusion KDE: `data` (kde2d's default, the data's range
    /// widened by a quarter on each side) or `lattice` (the lattice plus half a step, as before
    /// issue #30; its reflecting walls pull the optimum onto the box's edge).
    #[arg(long, default_value_t = KdeDomain::Data, value_parser = kde_domain_parser())]
    kde_domain: KdeDomain,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    executor: ExecutorArgs,
}

impl ReproduceArgs {
    /// The options of the reproduction these arguments ask for; reads and checks the
    /// configuration files.
    pub(super) fn options(&self) -> Result<ReproduceOptions, String> {
        Ok(ReproduceOptions {
            scale: self.scale.into(),
            out: self.out.clone(),
            threads: self.threads,
            seed: self.seed,
            progress: !self.quiet,
            preset: self.preset,
            pick_up: read_config(
                self.pick_up_config.as_ref(),
                self.preset,
                PickUpConfig::from_toml_str_over,
            )?,
            peg_in_hole: read_config(
                self.peg_in_hole_config.as_ref(),
                self.preset,
                PegInHoleConfig::from_toml_str_over,
            )?,
            kde_domain: self.kde_domain,
        })
    }

    /// The sweeps to run on Ray first, with `--executor ray`; `None` without.
    pub(super) fn ray_plan(&self) -> Result<Option<RayPlan>, String> {
        if !self.executor.is_ray() {
            return Ok(None);
        }
        let opts = self.options()?;
        let [pick_up, peg_in_hole] = sweeps(&opts);
        let planned = vec![
            PlannedSweep {
                sweep: pick_up,
                preset: self.preset.name(),
                config_toml: config_text(self.pick_up_config.as_ref())?,
            },
            PlannedSweep {
                sweep: peg_in_hole,
                preset: self.preset.name(),
                config_toml: config_text(self.peg_in_hole_config.as_ref())?,
            },
        ];
        Ok(Some(self.executor.plan(planned, !self.quiet)))
    }

    /// Runs the reproduction and prints its summary.
    pub(super) fn run(&self, host: Host) -> Result<(), String> {
        self.executor.check(host)?;
        let opts = self.options()?;
        let out = &opts.out;
        let r = reproduce(&opts).map_err(|e| e.to_string())?;
        let pu = &r.pick_up.optimum;
        let pih = &r.peg_in_hole.optimum;
        println!(
            "{} episodes in {:.1} s on {} threads",
            r.episodes, r.wall_time_s, r.threads
        );
        let (pu_paper, pih_paper) = (&r.pick_up.paper_optimum, &r.peg_in_hole.paper_optimum);
        println!(
            "Pick-Up optimum [Xpu, Hpu, Φpu] = [{:.4} m, {:.4} m, {:.1}°] (paper [{:.4} m, {:.4} m, {:.1}°])",
            pu.x_pu_m, pu.h_pu_m, pu.phi_pu_deg, pu_paper.x_pu_m, pu_paper.h_pu_m, pu_paper.phi_pu_deg
        );
        println!(
            "Peg-in-Hole optimum [Xpih, Φpih] = [{:.4} m, {:.1}°] (paper [{:.4} m, {}°])",
            pih.x_pih_m, pih.phi_pih_deg, pih_paper.x_pih_m, pih_paper.phi_pih_deg
        );
        for set in &r.real_robot_sets {
            println!(
                "  {} {}: simulated success {:.0} %",
                set.task,
                set.params,
                100.0 * set.simulated_success
            );
        }
        let met = r.targets.iter().filter(|t| t.met).count();
        println!(
            "{} preset's fidelity targets met: {met} of {}",
            r.preset,
            r.targets.len()
        );
        for t in r.targets.iter().filter(|t| !t.met) {
            println!("  not met: {} (this run: {})", t.target, t.found);
        }
        println!("report: {}", out.join("report.md").display());
        Ok(())
    }
}

/// Scale of a reproduction, as typed on the command line.
#[derive(Clone, Copy, ValueEnum)]
pub(super) enum ScaleArg {
    /// Coarser Pick-Up lattice, 3 repetitions per set.
    Quick,
    /// The paper's lattices and repetitions.
    Full,
    /// A very coarse lattice with one repetition: checks that the pipeline runs.
    Smoke,
}

impl From<ScaleArg> for Scale {
    fn from(s: ScaleArg) -> Self {
        match s {
            ScaleArg::Quick => Self::Quick,
            ScaleArg::Full => Self::Full,
            ScaleArg::Smoke => Self::Smoke,
        }
    }
}
