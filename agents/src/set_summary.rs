//! The statistics of one parameter set over its episodes, and its CSV row: what a sweep keeps of
//! an episode, the columns of each task's rows and the row itself.

use serde::{Deserialize, Serialize};

use bottlegym_env::FailureCause;
use bottlegym_env::peg_in_hole::PegInHoleFailure;

/// A mean over a set's episodes that a task's sweep rows carry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// `mean_grasp_score` (Pick-Up; failures count 0).
    GraspScore,
    /// `mean_max_force_n` (Peg-in-Hole).
    MaxForce,
    /// `mean_crate_displacement_m` (Peg-in-Hole).
    CrateDisplacement,
}

impl Metric {
    /// The CSV column.
    pub fn name(self) -> &'static str {
        match self {
            Self::GraspScore => "mean_grasp_score",
            Self::MaxForce => "mean_max_force_n",
            Self::CrateDisplacement => "mean_crate_displacement_m",
        }
    }

    /// Its value in a summary.
    pub fn of(self, s: &SetSummary) -> f64 {
        match self {
            Self::GraspScore => s.mean_grasp_score,
            Self::MaxForce => s.mean_max_force_n,
            Self::CrateDisplacement => s.mean_crate_displacement_m,
        }
    }

    /// Sets its value in a summary.
    pub fn set(self, s: &mut SetSummary, v: f64) {
        match self {
            Self::GraspScore => s.mean_grasp_score = v,
            Self::MaxForce => s.mean_max_force_n = v,
            Self::CrateDisplacement => s.mean_crate_displacement_m = v,
        }
    }
}

/// What a task's sweep rows carry besides its parameters: its means and its failure causes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SummaryColumns {
    /// The means, in column order.
    pub metrics: &'static [Metric],
    /// The failure causes' names (`none` first: the successes), in column order.
    pub causes: &'static [&'static str],
}

/// The names of a task's failure causes, from the environment's own enum (one home for them).
macro_rules! cause_names {
    ($all:expr, $n:expr) => {{
        let mut names = [""; $n];
        let mut i = 0;
        while i < $n {
            names[i] = $all[i].as_str();
            i += 1;
        }
        names
    }};
}

const PICK_UP_CAUSE_NAMES: [&str; FailureCause::ALL.len()] = cause_names!(FailureCause::ALL, FailureCause::ALL.len());
const PEG_IN_HOLE_CAUSE_NAMES: [&str; PegInHoleFailure::ALL.len()] =
    cause_names!(PegInHoleFailure::ALL, PegInHoleFailure::ALL.len());

/// Pick-Up's rows.
pub const PICK_UP_COLUMNS: SummaryColumns = SummaryColumns {
    metrics: &[Metric::GraspScore],
    causes: &PICK_UP_CAUSE_NAMES,
};

/// Peg-in-Hole's rows.
pub const PEG_IN_HOLE_COLUMNS: SummaryColumns = SummaryColumns {
    metrics: &[Metric::MaxForce, Metric::CrateDisplacement],
    causes: &PEG_IN_HOLE_CAUSE_NAMES,
};

/// The result of one episode, as far as a sweep keeps it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeRecord {
    /// The action succeeded.
    pub success: bool,
    /// Pick-Up grasp score (0 for Peg-in-Hole).
    pub grasp_score: f64,
    /// Peg-in-Hole peak contact force, capped (0 for Pick-Up).
    pub max_force_n: f64,
    /// Peg-in-Hole crate displacement (0 for Pick-Up).
    pub crate_displacement_m: f64,
    /// Why it failed: the index of its cause in the task's [`SummaryColumns::causes`] (0: none).
    pub cause: usize,
}

/// The statistics of one parameter set over its repetitions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SetSummary {
    /// Index of the set in the lattice (row-major, last axis fastest).
    pub index: usize,
    /// The parameters in CSV units (degrees for angles).
    pub params: Vec<f64>,
    /// Episodes run.
    pub episodes: u32,
    /// Success rate S.
    pub success_rate: f64,
    /// Mean grasp score G over all episodes (failures count 0), Pick-Up (0 for Peg-in-Hole).
    pub mean_grasp_score: f64,
    /// Mean of the per-episode peak contact forces (§3.4), Peg-in-Hole (0 for Pick-Up).
    pub mean_max_force_n: f64,
    /// Mean crate displacement, Peg-in-Hole (0 for Pick-Up).
    pub mean_crate_displacement_m: f64,
    /// Episodes per failure cause, in the order of the task's
    /// [`SummaryColumns::causes`](SummaryColumns).
    pub causes: Vec<u32>,
}

impl SetSummary {
    pub(crate) fn from_records(index: usize, params: Vec<f64>, records: &[EpisodeRecord], n_causes: usize) -> Self {
        let n = records.len() as f64;
        let mean = |f: &dyn Fn(&EpisodeRecord) -> f64| records.iter().map(f).sum::<f64>() / n;
        let mut causes = vec![0u32; n_causes];
        for r in records {
            causes[r.cause.min(n_causes - 1)] += 1;
        }
        Self {
            index,
            params,
            episodes: records.len() as u32,
            success_rate: mean(&|r| f64::from(u8::from(r.success))),
            mean_grasp_score: mean(&|r| r.grasp_score),
            mean_max_force_n: mean(&|r| r.max_force_n),
            mean_crate_displacement_m: mean(&|r| r.crate_displacement_m),
            causes,
        }
    }

    /// The row: set, parameters, episodes, success rate, the task's means, its cause counts.
    pub(crate) fn csv_line(&self, cols: &SummaryColumns) -> String {
        let mut fields: Vec<String> = vec![self.index.to_string()];
        fields.extend(self.params.iter().map(|v| v.to_string()));
        fields.push(self.episodes.to_string());
        fields.push(self.success_rate.to_string());
        fields.extend(cols.metrics.iter().map(|m| m.of(self).to_string()));
        fields.extend(self.causes.iter().map(|c| c.to_string()));
        fields.join(",")
    }

    /// A row written by [`SetSummary::csv_line`] with the same columns.
    pub(crate) fn parse(line: &str, n_params: usize, cols: &SummaryColumns) -> Option<Self> {
        let f: Vec<&str> = line.split(',').collect();
        let (n_metrics, n_causes) = (cols.metrics.len(), cols.causes.len());
        if f.len() != 1 + n_params + 2 + n_metrics + n_causes {
            return None;
        }
        let num = |s: &str| s.parse::<f64>().ok();
        let params = f[1..1 + n_params].iter().map(|s| num(s)).collect::<Option<Vec<_>>>()?;
        let k = 1 + n_params;
        let causes = f[k + 2 + n_metrics..]
            .iter()
            .map(|s| s.parse().ok())
            .collect::<Option<Vec<u32>>>()?;
        let mut s = Self {
            index: f[0].parse().ok()?,
            params,
            episodes: f[k].parse().ok()?,
            success_rate: num(f[k + 1])?,
            mean_grasp_score: 0.0,
            mean_max_force_n: 0.0,
            mean_crate_displacement_m: 0.0,
            causes,
        };
        for (m, v) in cols.metrics.iter().zip(&f[k + 2..k + 2 + n_metrics]) {
            m.set(&mut s, num(v)?);
        }
        Some(s)
    }
}
