//! `--executor` and the Ray options of `reproduce`, and the plan of the sweeps Python shares out
//! on Ray before the reproduction resumes them.

use clap::{Args, ValueEnum};

use super::Host;
use crate::reproduce::ReproduceSweep;

/// Where a reproduction's sweeps run.
#[derive(Args, Debug, Clone)]
pub(super) struct ExecutorArgs {
    /// Where the sweeps run: `local` (this process's threads) or `ray` (Ray tasks on a cluster, in
    /// chunks of parameter sets). `ray` runs through Python: `pip install "bottlegym[ray]"`, then
    /// `python -m bottlegym reproduce --executor ray`. Both give the same files, bit for bit.
    #[arg(long, value_enum, default_value_t = Executor::Local)]
    executor: Executor,
    /// With `--executor ray`: the cluster to join (`auto`: the one `ray start` began on this
    /// machine, or `RAY_ADDRESS`; `host:port`; `ray://host:10001`). Without it, a local Ray is
    /// started on this machine.
    #[arg(long)]
    address: Option<String>,
    /// With `--executor ray`: parameter sets per Ray task, at least 1 (default: guided chunks,
    /// each 1 / (2 · the tasks the cluster runs at once) of the sets left, 1 to 64 sets).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    chunk_size: Option<u64>,
    /// With `--executor ray`: CPUs each task reserves and Rust threads it runs, in (0, 1024]
    /// (default 1).
    #[arg(long, value_parser = num_cpus_parser)]
    num_cpus: Option<f64>,
    /// With `--executor ray`: times Ray retries a task that raised or whose worker died, in
    /// [0, 100] (default 3).
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=100))]
    max_retries: Option<u32>,
}

/// The executors, as typed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Executor {
    /// This process's threads.
    Local,
    /// Ray tasks (through Python).
    Ray,
}

fn num_cpus_parser(text: &str) -> Result<f64, String> {
    let value: f64 = text.parse().map_err(|_| format!("'{text}' is not a number"))?;
    if value > 0.0 && value <= 1024.0 {
        Ok(value)
    } else {
        Err(format!("{value} is outside the accepted range (0, 1024]"))
    }
}

impl ExecutorArgs {
    /// Whether the sweeps go to Ray.
    pub(super) fn is_ray(&self) -> bool {
        self.executor == Executor::Ray
    }

    /// Refuses Ray options without `--executor ray`, and `--executor ray` in the binary.
    pub(super) fn check(&self, host: Host) -> Result<(), String> {
        if !self.is_ray() {
            let given = [
                ("--address", self.address.is_some()),
                ("--chunk-size", self.chunk_size.is_some()),
                ("--num-cpus", self.num_cpus.is_some()),
                ("--max-retries", self.max_retries.is_some()),
            ];
            if let Some((flag, _)) = given.iter().find(|(_, set)| *set) {
                return Err(format!("{flag} needs --executor ray: only Ray sweeps use it"));
            }
        } else if host == Host::Binary {
            return Err(
                "--executor ray runs through Python, where Ray is: pip install \"bottlegym[ray]\", then \
                 python -m bottlegym reproduce --executor ray (with the same other arguments)"
                    .to_owned(),
            );
        }
        Ok(())
    }

    /// The Ray options of a plan over `sweeps`.
    pub(super) fn plan(&self, sweeps: Vec<PlannedSweep>, progress: bool) -> RayPlan {
        RayPlan {
            address: self.address.clone(),
            chunk_size: self.chunk_size,
            num_cpus: self.num_cpus,
            max_retries: self.max_retries,
            progress,
            sweeps,
        }
    }
}

/// The sweeps of a reproduction to run on Ray, and how. Options left `None` take the defaults
/// of Python's `bottlegym.distributed.RayOptions`, their one home.
#[derive(Debug, Clone, PartialEq)]
pub struct RayPlan {
    /// `--address`.
    pub address: Option<String>,
    /// `--chunk-size`.
    pub chunk_size: Option<u64>,
    /// `--num-cpus`.
    pub num_cpus: Option<f64>,
    /// `--max-retries`.
    pub max_retries: Option<u32>,
    /// Whether to show progress (no `--quiet`).
    pub progress: bool,
    /// The reproduction's sweeps, Pick-Up first.
    pub sweeps: Vec<PlannedSweep>,
}

/// One sweep of a [`RayPlan`]: the reproduction's sweep and the configuration it runs, as the
/// Python sweeps take it (a preset and TOML layered over it).
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedSweep {
    /// Task, grid, results file and seeding.
    pub sweep: ReproduceSweep,
    /// The preset's name.
    pub preset: &'static str,
    /// The text of the task's `--*-config` file (empty without one), layered over the preset.
    pub config_toml: String,
}
