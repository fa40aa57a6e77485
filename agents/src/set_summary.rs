//! The statistics of one parameter set over its episodes, and its CSV row.

use serde::{Deserialize, Serialize};

use crate::sweep_task::{EpisodeRecord, SummaryColumns};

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
    /// [`SummaryColumns::causes`](crate::sweep_task::SummaryColumns).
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
