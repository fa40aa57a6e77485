//! Either environment as the run engines see it: one episode at a parameter set, reduced to the
//! record a sweep keeps.

use bottlegym_env::peg_in_hole::PegInHoleFailure;
use bottlegym_env::{Env, FailureCause, PegInHole, PegInHoleConfig, PickUp, PickUpConfig};

use crate::set_summary::{EpisodeRecord, PEG_IN_HOLE_COLUMNS, PICK_UP_COLUMNS, SummaryColumns};
use crate::task_kind::TaskKind;

/// One environment kind as seen by the sweep engine.
pub trait SweepTask: Sync {
    /// The environment, one per worker thread.
    type Env: Send;
    /// `pick_up` or `peg_in_hole`.
    fn name(&self) -> &'static str;
    /// The CSV column names of the parameters, in lattice-axis order, with units.
    fn parameter_columns(&self) -> &'static [&'static str];
    /// The means and failure causes of its rows.
    fn summary_columns(&self) -> SummaryColumns;
    /// Converts a lattice point into the value written in the CSV (degrees for angles).
    fn to_column_value(&self, axis: usize, value: f64) -> f64;
    /// A new environment.
    fn make_env(&self) -> bottlegym_env::Result<Self::Env>;
    /// Runs one episode of `params` (a lattice point, SI units) with `seed`.
    fn run_episode(&self, env: &mut Self::Env, params: &[f64], seed: u64) -> bottlegym_env::Result<EpisodeRecord>;
    /// The configuration as text, recorded in the metadata so that a resume with another
    /// configuration is refused.
    fn config_text(&self) -> String;
}

/// The Pick-Up task: lattice axes `[h_pu_m, x_pu_m, phi_pu_rad]`.
pub struct PickUpTask {
    /// The environment configuration.
    pub config: PickUpConfig,
}

/// The Peg-in-Hole task: lattice axes `[x_pih_m, phi_pih_rad]`.
pub struct PegInHoleTask {
    /// The environment configuration.
    pub config: PegInHoleConfig,
}

/// Implements [`SweepTask`] for a task struct whose `config` makes its environment: the two
/// tasks differ only in their kind, columns, angle axis and how an outcome becomes a record.
macro_rules! sweep_task {
    (
        $task:ty, $env:ident, $kind:expr,
        columns: $columns:expr, summary: $summary:expr, angle_axis: $angle:expr,
        record: |$o:ident| $record:expr $(,)?
    ) => {
        impl SweepTask for $task {
            type Env = $env;
            fn name(&self) -> &'static str {
                $kind.name()
            }
            fn parameter_columns(&self) -> &'static [&'static str] {
                $columns
            }
            fn summary_columns(&self) -> SummaryColumns {
                $summary
            }
            fn to_column_value(&self, axis: usize, value: f64) -> f64 {
                if axis == $angle { value.to_degrees() } else { value }
            }
            fn make_env(&self) -> bottlegym_env::Result<$env> {
                $env::new(self.config.clone())
            }
            fn run_episode(&self, env: &mut $env, params: &[f64], seed: u64) -> bottlegym_env::Result<EpisodeRecord> {
                env.reset(Some(seed))?;
                let $o = env.step(params)?.info.outcome;
                Ok($record)
            }
            fn config_text(&self) -> String {
                toml::to_string(&self.config).unwrap_or_default()
            }
        }
    };
}

sweep_task!(
    PickUpTask, PickUp, TaskKind::PickUp,
    columns: &["h_pu_m", "x_pu_m", "phi_pu_deg"], summary: PICK_UP_COLUMNS, angle_axis: 2,
    record: |o| EpisodeRecord {
        success: o.success,
        grasp_score: o.grasp_score,
        max_force_n: 0.0,
        crate_displacement_m: 0.0,
        cause: FailureCause::ALL.iter().position(|&c| c == o.failure).unwrap_or(0),
    },
);

sweep_task!(
    PegInHoleTask, PegInHole, TaskKind::PegInHole,
    columns: &["x_pih_m", "phi_pih_deg"], summary: PEG_IN_HOLE_COLUMNS, angle_axis: 1,
    record: |o| EpisodeRecord {
        success: o.success,
        grasp_score: 0.0,
        max_force_n: if o.max_force_n.is_finite() { o.max_force_n } else { 0.0 },
        crate_displacement_m: if o.crate_displacement_m.is_finite() {
            o.crate_displacement_m
        } else {
            0.0
        },
        cause: PegInHoleFailure::ALL.iter().position(|&c| c == o.failure).unwrap_or(0),
    },
);
