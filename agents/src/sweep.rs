//! The sweep engine: every parameter set of a lattice, simulated a number of times under noise,
//! in parallel, streamed to disk, resumable.
//!
//! - **Seeds.** Episode `r` of parameter set `i` is seeded with `derive_seed(base_seed, i * R + r)`
//!   (R repetitions per set), so no result depends on the thread count or on which thread ran
//!   what.
//! - **Streaming.** Each finished set is appended to the CSV file as one line and flushed, so a
//!   killed sweep loses at most the sets in flight.
//! - **Resuming.** Started again with the same arguments, a sweep reads the lines already there
//!   (dropping a half-written last line), runs only the missing sets and finally rewrites the file
//!   in set order: the result is byte-identical to an uninterrupted run. A metadata file beside the
//!   CSV (`<name>.meta.json`) records the arguments; resuming with other arguments is an error.
//!
//! The CSV has a header and one row per parameter set, in a form pandas and numpy read directly
//! (`pandas.read_csv`, `numpy.genfromtxt(..., names=True, delimiter=",")`).

use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use bottlegym_env::rng::derive_seed;
use bottlegym_env::{Env, FailureCause, PegInHole, PegInHoleConfig, PickUp, PickUpConfig};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::lattice::Lattice;

/// What can go wrong in a sweep.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The environment rejected its configuration or an action.
    #[error(transparent)]
    Env(#[from] bottlegym_env::EnvError),
    /// Reading or writing the results failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The results file exists but holds something else.
    #[error("{path}: {reason}; delete it or choose another output directory")]
    Mismatch {
        /// The file.
        path: PathBuf,
        /// What does not match.
        reason: String,
    },
    /// A sweep argument is out of range.
    #[error("invalid sweep argument: {field} = {value}: {expected}")]
    InvalidArgument {
        /// The argument.
        field: &'static str,
        /// The value given.
        value: String,
        /// What is accepted.
        expected: &'static str,
    },
    /// The sweep was cancelled through [`SweepSpec::cancel`] (e.g. Ctrl-C in Python).
    #[error(
        "the sweep was cancelled after {done} of {total} parameter sets{}",
        if *saved { "; the finished sets are saved and a rerun with the same arguments resumes" } else { "" }
    )]
    Cancelled {
        /// Sets finished, counting those of earlier runs.
        done: usize,
        /// Sets in the lattice.
        total: usize,
        /// The finished sets were streamed to a results file.
        saved: bool,
    },
    /// The thread pool could not be built.
    #[error("could not start {threads} worker threads: {reason}")]
    Threads {
        /// Threads asked for.
        threads: usize,
        /// Why not.
        reason: String,
    },
}

/// `Result` with [`SweepError`].
pub type Result<T> = std::result::Result<T, SweepError>;

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |source| SweepError::Io {
        path: path.to_owned(),
        source,
    }
}

/// The failure causes counted per set, in CSV column order.
pub const CAUSES: [FailureCause; 6] = [
    FailureCause::None,
    FailureCause::Missed,
    FailureCause::Tipped,
    FailureCause::PushedAway,
    FailureCause::Slipped,
    FailureCause::Diverged,
];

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
    /// Why it failed (`None` on success; Peg-in-Hole failures count as `Missed` unless diverged).
    pub failure: FailureCause,
}

/// One environment kind as seen by the sweep engine.
pub trait SweepTask: Sync {
    /// The environment, one per worker thread.
    type Env: Send;
    /// `pick_up` or `peg_in_hole`.
    fn name(&self) -> &'static str;
    /// The CSV column names of the parameters, in lattice-axis order, with units.
    fn parameter_columns(&self) -> &'static [&'static str];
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

impl SweepTask for PickUpTask {
    type Env = PickUp;
    fn name(&self) -> &'static str {
        "pick_up"
    }
    fn parameter_columns(&self) -> &'static [&'static str] {
        &["h_pu_m", "x_pu_m", "phi_pu_deg"]
    }
    fn to_column_value(&self, axis: usize, value: f64) -> f64 {
        if axis == 2 { value.to_degrees() } else { value }
    }
    fn make_env(&self) -> bottlegym_env::Result<PickUp> {
        PickUp::new(self.config.clone())
    }
    fn run_episode(&self, env: &mut PickUp, params: &[f64], seed: u64) -> bottlegym_env::Result<EpisodeRecord> {
        env.reset(Some(seed))?;
        let o = env.step(params)?.info.outcome;
        Ok(EpisodeRecord {
            success: o.success,
            grasp_score: o.grasp_score,
            max_force_n: 0.0,
            crate_displacement_m: 0.0,
            failure: o.failure,
        })
    }
    fn config_text(&self) -> String {
        toml::to_string(&self.config).unwrap_or_default()
    }
}

/// The Peg-in-Hole task: lattice axes `[x_pih_m, phi_pih_rad]`.
pub struct PegInHoleTask {
    /// The environment configuration.
    pub config: PegInHoleConfig,
}

impl SweepTask for PegInHoleTask {
    type Env = PegInHole;
    fn name(&self) -> &'static str {
        "peg_in_hole"
    }
    fn parameter_columns(&self) -> &'static [&'static str] {
        &["x_pih_m", "phi_pih_deg"]
    }
    fn to_column_value(&self, axis: usize, value: f64) -> f64 {
        if axis == 1 { value.to_degrees() } else { value }
    }
    fn make_env(&self) -> bottlegym_env::Result<PegInHole> {
        PegInHole::new(self.config.clone())
    }
    fn run_episode(&self, env: &mut PegInHole, params: &[f64], seed: u64) -> bottlegym_env::Result<EpisodeRecord> {
        env.reset(Some(seed))?;
        let o = env.step(params)?.info.outcome;
        let failure = match (o.success, o.diverged) {
            (_, true) => FailureCause::Diverged,
            (true, false) => FailureCause::None,
            (false, false) => FailureCause::Missed,
        };
        Ok(EpisodeRecord {
            success: o.success,
            grasp_score: 0.0,
            max_force_n: if o.max_force_n.is_finite() { o.max_force_n } else { 0.0 },
            crate_displacement_m: if o.crate_displacement_m.is_finite() {
                o.crate_displacement_m
            } else {
                0.0
            },
            failure,
        })
    }
    fn config_text(&self) -> String {
        toml::to_string(&self.config).unwrap_or_default()
    }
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

    fn csv_line(&self) -> String {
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

    fn parse(line: &str, n_params: usize) -> Option<Self> {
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

/// The CSV header for a task.
pub fn csv_header(task: &dyn SweepTaskColumns) -> String {
    let mut cols = vec!["set".to_owned()];
    cols.extend(task.columns().iter().map(|c| c.to_string()));
    cols.extend(
        [
            "episodes",
            "success_rate",
            "mean_grasp_score",
            "mean_max_force_n",
            "mean_crate_displacement_m",
        ]
        .iter()
        .map(|c| c.to_string()),
    );
    cols.extend(CAUSES.iter().map(|c| format!("n_{}", c.as_str())));
    cols.join(",")
}

/// The column names of a task (object-safe part of [`SweepTask`]).
pub trait SweepTaskColumns {
    /// Parameter column names.
    fn columns(&self) -> &'static [&'static str];
}

impl<T: SweepTask> SweepTaskColumns for T {
    fn columns(&self) -> &'static [&'static str] {
        self.parameter_columns()
    }
}

/// How to run a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    /// Repetitions (noise draws) per parameter set.
    pub repetitions: u32,
    /// Base seed of every episode seed.
    pub base_seed: u64,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Stop after this many newly finished sets (for tests of resuming; `None` runs all).
    pub stop_after: Option<usize>,
    /// Set from another thread to stop the sweep: the sets in flight finish (and are saved),
    /// no new one starts, and [`run_sweep`] returns [`SweepError::Cancelled`].
    #[serde(skip)]
    pub cancel: Option<CancelToken>,
}

/// A flag that cancels a running sweep (cloned handles share it).
#[derive(Debug, Clone, Default)]
pub struct CancelToken(Arc<AtomicBool>);

impl CancelToken {
    /// Asks the sweep to stop.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether [`cancel`](Self::cancel) was called.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Two tokens are equal when they are handles of the same flag.
impl PartialEq for CancelToken {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

#[derive(Debug, Serialize, Deserialize, PartialEq)]
struct Metadata {
    task: String,
    columns: Vec<String>,
    lattice_origin: Vec<f64>,
    lattice_step: Vec<f64>,
    lattice_shape: Vec<usize>,
    repetitions: u32,
    base_seed: u64,
    config: String,
    bottlegym_version: String,
}

/// Runs (or resumes) the sweep of `task` over `lattice`, writing to `csv` when given, and returns
/// the summaries of every set in lattice order. With `stop_after`, returns early with the sets
/// done so far (in order, some missing).
pub fn run_sweep<T: SweepTask>(
    task: &T,
    lattice: &Lattice,
    spec: &SweepSpec,
    csv: Option<&Path>,
) -> Result<Vec<SetSummary>> {
    if spec.repetitions == 0 {
        return Err(SweepError::InvalidArgument {
            field: "repetitions",
            value: "0".into(),
            expected: "must be at least 1",
        });
    }
    if lattice.dim() != task.parameter_columns().len() {
        return Err(SweepError::InvalidArgument {
            field: "lattice",
            value: format!("{} axes", lattice.dim()),
            expected: "must have one axis per parameter of the task",
        });
    }
    // Check the environment builds before starting threads, for a clear error.
    task.make_env()?;
    let header = csv_header(task);
    let meta = Metadata {
        task: task.name().to_owned(),
        columns: header.split(',').map(str::to_owned).collect(),
        lattice_origin: lattice.origin().to_vec(),
        lattice_step: lattice.step().to_vec(),
        lattice_shape: lattice.shape().to_vec(),
        repetitions: spec.repetitions,
        base_seed: spec.base_seed,
        config: task.config_text(),
        bottlegym_version: env!("CARGO_PKG_VERSION").to_owned(),
    };
    let mut done: Vec<SetSummary> = match csv {
        Some(path) => open_results(path, &header, &meta, task.parameter_columns().len())?,
        None => Vec::new(),
    };
    let mut is_done = vec![false; lattice.len()];
    for s in &done {
        if s.index < is_done.len() {
            is_done[s.index] = true;
        }
    }
    let todo: Vec<usize> = (0..lattice.len()).filter(|&i| !is_done[i]).collect();
    let todo = match spec.stop_after {
        Some(k) => todo[..k.min(todo.len())].to_vec(),
        None => todo,
    };

    let bar = if spec.progress {
        ProgressBar::new(lattice.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{elapsed_precise}] {wide_bar} {pos}/{len} sets ({per_sec}, ETA {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_prefix(task.name());
    bar.set_position((lattice.len() - todo.len()) as u64);

    let writer = match csv {
        Some(path) => Some(Mutex::new(
            OpenOptions::new().append(true).open(path).map_err(io_err(path))?,
        )),
        None => None,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(spec.threads)
        .build()
        .map_err(|e| SweepError::Threads {
            threads: spec.threads,
            reason: e.to_string(),
        })?;
    let reps = spec.repetitions as u64;
    let fresh: Vec<Option<SetSummary>> = pool.install(|| {
        todo.par_iter()
            .map_init(
                || task.make_env(),
                |env, &i| -> Result<Option<SetSummary>> {
                    if spec.cancel.as_ref().is_some_and(CancelToken::is_cancelled) {
                        return Ok(None);
                    }
                    let env = env.as_mut().map_err(|e| SweepError::Env(e.clone()))?;
                    let point = lattice.point(i);
                    let records = (0..reps)
                        .map(|r| task.run_episode(env, &point, derive_seed(spec.base_seed, i as u64 * reps + r)))
                        .collect::<bottlegym_env::Result<Vec<_>>>()?;
                    let params = point
                        .iter()
                        .enumerate()
                        .map(|(a, &v)| task.to_column_value(a, v))
                        .collect();
                    let summary = SetSummary::from_records(i, params, &records);
                    if let (Some(w), Some(path)) = (&writer, csv) {
                        let mut f = w.lock().unwrap_or_else(|p| p.into_inner());
                        writeln!(f, "{}", summary.csv_line())
                            .and_then(|_| f.flush())
                            .map_err(io_err(path))?;
                    }
                    bar.inc(1);
                    Ok(Some(summary))
                },
            )
            .collect::<Result<Vec<_>>>()
    })?;
    bar.finish_and_clear();
    let skipped = fresh.iter().any(Option::is_none);
    done.extend(fresh.into_iter().flatten());
    if skipped {
        return Err(SweepError::Cancelled {
            done: done.len(),
            total: lattice.len(),
            saved: csv.is_some(),
        });
    }
    done.sort_by_key(|s| s.index);
    done.dedup_by_key(|s| s.index);
    if let Some(path) = csv
        && done.len() == lattice.len()
    {
        rewrite_in_order(path, &header, &done)?;
    }
    Ok(done)
}

/// Opens (creating if needed) the results file and its metadata, and reads the sets already done.
fn open_results(path: &Path, header: &str, meta: &Metadata, n_params: usize) -> Result<Vec<SetSummary>> {
    let meta_path = path.with_extension("meta.json");
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    }
    if !path.exists() {
        let meta_json = serde_json::to_string_pretty(meta).unwrap_or_default();
        std::fs::write(&meta_path, meta_json + "\n").map_err(io_err(&meta_path))?;
        std::fs::write(path, format!("{header}\n")).map_err(io_err(path))?;
        return Ok(Vec::new());
    }
    let old: Metadata = std::fs::read_to_string(&meta_path)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .ok_or_else(|| SweepError::Mismatch {
            path: meta_path.clone(),
            reason: "missing or unreadable metadata".into(),
        })?;
    if &old != meta {
        return Err(SweepError::Mismatch {
            path: path.to_owned(),
            reason: "it was made with other arguments (task, grid, repetitions, seed or configuration)".into(),
        });
    }
    // Drop a half-written last line left by a killed run.
    let mut text = std::fs::read_to_string(path).map_err(io_err(path))?;
    if !text.ends_with('\n') {
        let keep = text.rfind('\n').map_or(0, |i| i + 1);
        let file = OpenOptions::new().write(true).open(path).map_err(io_err(path))?;
        file.set_len(keep as u64).map_err(io_err(path))?;
        text.truncate(keep);
    }
    let mut lines = BufReader::new(text.as_bytes()).lines();
    match lines.next() {
        Some(Ok(h)) if h == header => {}
        _ => {
            return Err(SweepError::Mismatch {
                path: path.to_owned(),
                reason: "its header is not this task's".into(),
            });
        }
    }
    let mut done = Vec::new();
    for (k, line) in lines.enumerate() {
        let line = line.map_err(io_err(path))?;
        let s = SetSummary::parse(&line, n_params).ok_or_else(|| SweepError::Mismatch {
            path: path.to_owned(),
            reason: format!("line {} is not a result row", k + 2),
        })?;
        done.push(s);
    }
    Ok(done)
}

/// Rewrites the results in set order through a temporary file, so the final file does not depend
/// on the order the sets finished in.
fn rewrite_in_order(path: &Path, header: &str, rows: &[SetSummary]) -> Result<()> {
    let tmp = path.with_extension("csv.tmp");
    {
        let mut f = File::create(&tmp).map_err(io_err(&tmp))?;
        writeln!(f, "{header}").map_err(io_err(&tmp))?;
        for r in rows {
            writeln!(f, "{}", r.csv_line()).map_err(io_err(&tmp))?;
        }
        f.sync_all().map_err(io_err(&tmp))?;
    }
    std::fs::rename(&tmp, path).map_err(io_err(path))
}

/// Reads a finished results file (as written by [`run_sweep`]).
pub fn read_results(path: &Path, n_params: usize) -> Result<Vec<SetSummary>> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    text.lines()
        .skip(1)
        .enumerate()
        .map(|(k, l)| {
            SetSummary::parse(l, n_params).ok_or_else(|| SweepError::Mismatch {
                path: path.to_owned(),
                reason: format!("line {} is not a result row", k + 2),
            })
        })
        .collect()
}
