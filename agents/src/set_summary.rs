//! The statistics of one parameter set over its episodes, and its CSV row.

use serde::{Deserialize, Serialize};

use crate::sweep_task::{CAUSES, EpisodeRecord};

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
    /// Mean grasp score G over all episodes (failures count 0), Pick-Up.
    pub mean_grasp_score: f64,
    /// Mean of the per-episode peak contact forces (§3.4), Peg-in-Hole.
    pub mean_max_force_n: f64,
    /// Mean crate displacement, Peg-in-Hole.
    pub mean_crate_displacement_m: f64,
    /// Episodes per failure cause, in [`CAUSES`] order.
    pub causes: [u32; 6],
}

impl SetSummary {
    pub(crate) fn from_records(index: usize, params: Vec<f64>, records: &[EpisodeRecord]) -> Self {
        let n = records.len() as f64;
        let mean = |f: &dyn Fn(&EpisodeRecord) -> f64| records.iter().map(f).sum::<f64>() / n;
        let mut causes = [0u32; 6];
        for r in records {
            let k = CAUSES.iter().position(|c| *c == r.failure).unwrap_or(0);
            causes[k] += 1;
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

    pub(crate) fn csv_line(&self) -> String {
        let mut fields: Vec<String> = vec![self.index.to_string()];
        fields.extend(self.params.iter().map(|v| v.to_string()));
        fields.push(self.episodes.to_string());
        for v in [
            self.success_rate,
            self.mean_grasp_score,
            self.mean_max_force_n,
            self.mean_crate_displacement_m,
        ] {
            fields.push(v.to_string());
        }
        fields.extend(self.causes.iter().map(|c| c.to_string()));
        fields.join(",")
    }

    pub(crate) fn parse(line: &str, n_params: usize) -> Option<Self> {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 1 + n_params + 5 + CAUSES.len() {
            return None;
        }
        let num = |s: &str| s.parse::<f64>().ok();
        let params = f[1..1 + n_params].iter().map(|s| num(s)).collect::<Option<Vec<_>>>()?;
        let k = 1 + n_params;
        let mut causes = [0u32; 6];
        for (i, c) in causes.iter_mut().enumerate() {
            *c = f[k + 5 + i].parse().ok()?;
        }
        Some(Self {
            index: f[0].parse().ok()?,
            params,
            episodes: f[k].parse().ok()?,
            success_rate: num(f[k + 1])?,
            mean_grasp_score: num(f[k + 2])?,
            mean_max_force_n: num(f[k + 3])?,
            mean_crate_displacement_m: num(f[k + 4])?,
            causes,
        })
    }
}
