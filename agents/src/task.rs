//! Either environment as a sweep task, chosen by name at run time.
//!
//! The command line and the Python bindings name a task (`pick_up`, `peg_in_hole`) and hand over
//! its configuration as TOML; [`AnyTask`] builds the task and runs sweeps, evaluations and the
//! KDE grid search on it without the caller matching on the task kind.

use std::path::Path;

use bottlegym_env::{EnvError, PegInHoleConfig, PickUpConfig, Preset};
use serde::Serialize;

use crate::evaluate::evaluate;
use crate::kde::KdeError;
use crate::kde_agent::{KdeDomain, PegInHoleKde, PickUpKde, peg_in_hole_kde, pick_up_kde};
use crate::lattice::Lattice;
use crate::paper::{grids, lattices};
use crate::run_sets::run_episodes;
use crate::scale::Scale;
use crate::set_summary::EpisodeRecord;
use crate::set_summary::SetSummary;
use crate::sweep::{SweepSpec, pending_sets, run_chunk, run_sweep};
use crate::sweep_error::Result as RunResult;
use crate::sweep_task::{PegInHoleTask, PickUpTask, SweepTask};
use crate::task_kind::TaskKind;

/// A task, chosen at run time.
pub enum AnyTask {
    /// Pick-Up, lattice axes `[h_pu_m, x_pu_m, phi_pu_rad]`.
    PickUp(PickUpTask),
    /// Peg-in-Hole, lattice axes `[x_pih_m, phi_pih_rad]`.
    PegInHole(PegInHoleTask),
}

/// The KDE of either task.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum AnyKde {
    /// Pick-Up's product-Gaussian KDE on the lattice.
    PickUp(PickUpKde),
    /// Peg-in-Hole's two diffusion KDEs and their product.
    PegInHole(Box<PegInHoleKde>),
}

impl AnyKde {
    /// The optimum, SI units, in lattice-axis order.
    pub fn optimum(&self) -> Vec<f64> {
        match self {
            Self::PickUp(k) => k.optimum.to_vec(),
            Self::PegInHole(k) => vec![k.optimum.x_pih_m, k.optimum.phi_pih_rad],
        }
    }
}

impl AnyTask {
    /// The task names [`from_toml`](Self::from_toml) accepts.
    pub const NAMES: [&'static str; 2] = [TaskKind::ALL[0].name(), TaskKind::ALL[1].name()];

    /// Builds task `name` from its (partial) configuration TOML merged over the complete
    /// configuration of `preset`, validated by the environment.
    ///
    /// # Errors
    /// [`EnvError::InvalidConfig`] for an unknown name (listing the known ones), the
    /// configuration's own errors otherwise.
    pub fn from_toml(name: &str, toml: &str, preset: Preset) -> Result<Self, EnvError> {
        match TaskKind::from_name(name) {
            Some(TaskKind::PickUp) => Ok(Self::PickUp(PickUpTask {
                config: PickUpConfig::from_toml_str_over(toml, preset)?,
            })),
            Some(TaskKind::PegInHole) => Ok(Self::PegInHole(PegInHoleTask {
                config: PegInHoleConfig::from_toml_str_over(toml, preset)?,
            })),
            None => Err(EnvError::InvalidConfig {
                field: "task".into(),
                value: format!("{name:?}"),
                expected: format!("one of {}", Self::NAMES.join(", ")),
            }),
        }
    }

    /// `pick_up` or `peg_in_hole`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::PickUp(t) => t.name(),
            Self::PegInHole(t) => t.name(),
        }
    }

    /// The means and failure causes of the task's sweep rows.
    pub fn summary_columns(&self) -> crate::set_summary::SummaryColumns {
        match self {
            Self::PickUp(t) => t.summary_columns(),
            Self::PegInHole(t) => t.summary_columns(),
        }
    }

    /// The parameter names in lattice-axis order, SI units (`phi_pu_rad`, not the CSV's degrees).
    pub fn parameter_names(&self) -> &'static [&'static str] {
        match self {
            Self::PickUp(_) => &["h_pu_m", "x_pu_m", "phi_pu_rad"],
            Self::PegInHole(_) => &["x_pih_m", "phi_pih_rad"],
        }
    }

    /// The lattice and repetitions per set the reproduction uses at `scale` (`Full` is the
    /// paper's).
    pub fn lattice(&self, scale: Scale) -> (Lattice, u32) {
        let (l, g) = (lattices(scale), grids(scale));
        match self {
            Self::PickUp(_) => (l.pick_up, g.pick_up_repetitions),
            Self::PegInHole(_) => (l.peg_in_hole, g.peg_in_hole_repetitions),
        }
    }

    /// [`run_sweep`] on this task.
    pub fn sweep(&self, lattice: &Lattice, spec: &SweepSpec, csv: Option<&Path>) -> RunResult<Vec<SetSummary>> {
        match self {
            Self::PickUp(t) => run_sweep(t, lattice, spec, csv),
            Self::PegInHole(t) => run_sweep(t, lattice, spec, csv),
        }
    }

    /// [`pending_sets`] on this task.
    pub fn pending_sets(&self, lattice: &Lattice, spec: &SweepSpec, csv: &Path) -> RunResult<Vec<usize>> {
        match self {
            Self::PickUp(t) => pending_sets(t, lattice, spec, csv),
            Self::PegInHole(t) => pending_sets(t, lattice, spec, csv),
        }
    }

    /// [`run_chunk`] on this task.
    pub fn run_chunk(&self, lattice: &Lattice, spec: &SweepSpec, indices: &[usize]) -> RunResult<Vec<String>> {
        match self {
            Self::PickUp(t) => run_chunk(t, lattice, spec, indices),
            Self::PegInHole(t) => run_chunk(t, lattice, spec, indices),
        }
    }

    /// [`evaluate`] on this task.
    pub fn evaluate(
        &self,
        params: &[Vec<f64>],
        episodes: u32,
        base_seed: u64,
        threads: usize,
    ) -> RunResult<Vec<SetSummary>> {
        match self {
            Self::PickUp(t) => evaluate(t, params, episodes, base_seed, threads),
            Self::PegInHole(t) => evaluate(t, params, episodes, base_seed, threads),
        }
    }

    /// [`run_episodes`] on this task.
    pub fn run_episodes<P: AsRef<[f64]> + Sync>(
        &self,
        params: &[P],
        seeds: &[u64],
        threads: usize,
    ) -> RunResult<Vec<EpisodeRecord>> {
        match self {
            Self::PickUp(t) => run_episodes(t, params, seeds, threads),
            Self::PegInHole(t) => run_episodes(t, params, seeds, threads),
        }
    }

    /// The paper's KDE of this task over a finished sweep (`summaries` in lattice order); `domain`
    /// is the box of Peg-in-Hole's diffusion KDE (Pick-Up's fixed-bandwidth KDE has none).
    pub fn kde(&self, lattice: &Lattice, summaries: &[SetSummary], domain: KdeDomain) -> Result<AnyKde, KdeError> {
        match self {
            Self::PickUp(_) => pick_up_kde(lattice, summaries).map(AnyKde::PickUp),
            Self::PegInHole(t) => peg_in_hole_kde(lattice, summaries, t.config.reward.force_cap_n, domain)
                .map(|k| AnyKde::PegInHole(Box::new(k))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_an_unknown_name_lists_the_known_ones() {
        for name in AnyTask::NAMES {
            assert_eq!(AnyTask::from_toml(name, "", Preset::V0).unwrap().name(), name);
        }
        let err = AnyTask::from_toml("pickup", "", Preset::Paper)
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("task") && err.contains("pick_up, peg_in_hole"), "{err}");
    }

    #[test]
    fn parameter_names_are_the_action_space_names() {
        use bottlegym_env::{Env, PegInHole, PickUp};
        let pu = PickUp::new(Default::default()).unwrap();
        let pih = PegInHole::new(Default::default()).unwrap();
        assert_eq!(
            AnyTask::from_toml("pick_up", "", Preset::Paper)
                .unwrap()
                .parameter_names(),
            pu.action_space().names.as_slice()
        );
        assert_eq!(
            AnyTask::from_toml("peg_in_hole", "", Preset::Paper)
                .unwrap()
                .parameter_names(),
            pih.action_space().names.as_slice()
        );
    }
}
