//! The sweep engine: every parameter set of a lattice, simulated a number of times under noise,
//! in parallel, streamed to disk, resumable.
//!
//! - **Seeds.** Episode `r` of parameter set `i` is seeded with `derive_seed(base_seed, i * R + r)`
//!   (R repetitions per set: [`run_sets`]' rule with `first = i * R`), so no result depends on
//!   the thread count or on which thread ran what.
//! - **Streaming.** Each finished set is appended to the CSV file as one line and flushed, so a
//!   killed sweep loses at most the sets in flight.
//! - **Resuming.** Started again with the same arguments, a sweep reads the lines already there
//!   (dropping a half-written last line), runs only the missing sets and finally rewrites the file
//!   in set order: the result is byte-identical to an uninterrupted run. A metadata file beside the
//!   CSV (`<name>.meta.json`) records the arguments; resuming with other arguments is an error.
//!
//! - **Sharing out.** A sweep too big for one machine is split into chunks of set indices: the
//!   driver calls [`pending_sets`] (which creates or checks the results file as [`run_sweep`]
//!   would and returns the sets it lacks), ships chunks to workers that call [`run_chunk`] (the
//!   same seeds, so the same rows), appends the rows they return, and finally calls
//!   [`run_sweep`], which finds every set done and rewrites the file in set order: byte-identical
//!   to a local run (`bottlegym.agents.sweep(..., executor="ray")`).
//!
//! The CSV has a header and one row per parameter set, in a form pandas and numpy read directly
//! (`pandas.read_csv`, `numpy.genfromtxt(..., names=True, delimiter=",")`).

use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::sync::Mutex;

use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};

use crate::lattice::Lattice;
use crate::run_sets::{CancelToken, ParamSet, RunControl, SeedStream, run_sets};
use crate::set_summary::SetSummary;
use crate::set_summary::SummaryColumns;
use crate::sweep_error::{Result, SweepError};
use crate::sweep_task::SweepTask;

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |source| SweepError::Io {
        path: path.to_owned(),
        source,
    }
}

/// The CSV header for a task: `set`, its parameters, `episodes`, `success_rate`, its means and
/// one `n_<cause>` per failure cause of the task.
pub fn csv_header(task: &dyn SweepTaskColumns) -> String {
    let cols = task.summary_columns();
    let mut names = vec!["set".to_owned()];
    names.extend(task.columns().iter().map(|c| c.to_string()));
    names.extend(["episodes", "success_rate"].map(str::to_owned));
    names.extend(cols.metrics.iter().map(|m| m.name().to_owned()));
    names.extend(cols.causes.iter().map(|c| format!("n_{c}")));
    names.join(",")
}

/// The column names of a task (object-safe part of [`SweepTask`]).
pub trait SweepTaskColumns {
    /// Parameter column names.
    fn columns(&self) -> &'static [&'static str];
    /// The means and failure causes of its rows.
    fn summary_columns(&self) -> SummaryColumns;
}

impl<T: SweepTask> SweepTaskColumns for T {
    fn columns(&self) -> &'static [&'static str] {
        self.parameter_columns()
    }
    fn summary_columns(&self) -> SummaryColumns {
        SweepTask::summary_columns(self)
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

/// The argument checks every sweep makes before it runs anything, and the results file's header
/// and metadata.
fn prepare<T: SweepTask>(task: &T, lattice: &Lattice, spec: &SweepSpec) -> Result<(String, Metadata)> {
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
    Ok((header, meta))
}

/// The sets `indices` of the lattice with their seeds: episode `r` of set `i` is seeded
/// `derive_seed(base_seed, i * repetitions + r)` wherever it runs.
fn param_sets<'a>(indices: &[usize], points: &'a [Vec<f64>], spec: &SweepSpec) -> Vec<ParamSet<'a>> {
    indices
        .iter()
        .zip(points)
        .map(|(&i, point)| ParamSet {
            index: i,
            params: point,
            seeds: SeedStream::sweep(spec.base_seed, i, spec.repetitions),
        })
        .collect()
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
    let (header, meta) = prepare(task, lattice, spec)?;
    // Check the environment builds before the results file is touched, for a clear error.
    task.make_env()?;
    let cols = SweepTask::summary_columns(task);
    let mut done: Vec<SetSummary> = match csv {
        Some(path) => open_results(path, &header, &meta, task.parameter_columns().len(), cols)?,
        None => Vec::new(),
    };
    let todo = missing(lattice, &done);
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
    let points: Vec<Vec<f64>> = todo.iter().map(|&i| lattice.point(i)).collect();
    let sets = param_sets(&todo, &points, spec);
    let stream = |summary: &SetSummary| -> Result<()> {
        if let (Some(w), Some(path)) = (&writer, csv) {
            let mut f = w.lock().unwrap_or_else(|p| p.into_inner());
            writeln!(f, "{}", summary.csv_line(&cols))
                .and_then(|_| f.flush())
                .map_err(io_err(path))?;
        }
        bar.inc(1);
        Ok(())
    };
    let control = RunControl {
        threads: spec.threads,
        cancel: spec.cancel.as_ref(),
        on_set: &stream,
    };
    let fresh = run_sets(task, &sets, spec.repetitions, control)?;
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
        rewrite_in_order(path, &header, &done, &cols)?;
    }
    Ok(done)
}

/// The lattice indices without a row in `done`, in order.
fn missing(lattice: &Lattice, done: &[SetSummary]) -> Vec<usize> {
    let mut is_done = vec![false; lattice.len()];
    for s in done {
        if s.index < is_done.len() {
            is_done[s.index] = true;
        }
    }
    (0..lattice.len()).filter(|&i| !is_done[i]).collect()
}

/// The sets a sweep's results file `csv` still lacks, in lattice order, after creating the file
/// (and its metadata) or checking that it was made with these arguments, exactly as
/// [`run_sweep`] does before it runs anything. The first step of a sweep shared out in chunks.
pub fn pending_sets<T: SweepTask>(task: &T, lattice: &Lattice, spec: &SweepSpec, csv: &Path) -> Result<Vec<usize>> {
    let (header, meta) = prepare(task, lattice, spec)?;
    task.make_env()?;
    let cols = SweepTask::summary_columns(task);
    let done = open_results(csv, &header, &meta, task.parameter_columns().len(), cols)?;
    Ok(missing(lattice, &done))
}

/// Runs the sets `indices` of the sweep (a chunk of it, anywhere) and returns their results-file
/// rows in the order of `indices`: the rows [`run_sweep`] would write for them, the same seeds
/// and the same text, whatever the thread count.
pub fn run_chunk<T: SweepTask>(
    task: &T,
    lattice: &Lattice,
    spec: &SweepSpec,
    indices: &[usize],
) -> Result<Vec<String>> {
    // No environment check here: `run_sets` builds one before anything runs and runs on it, and
    // a chunk touches no file (an environment takes 4-12 ms to build, paid by every chunk).
    prepare(task, lattice, spec)?;
    if let Some(&bad) = indices.iter().find(|&&i| i >= lattice.len()) {
        return Err(SweepError::InvalidArgument {
            field: "sets",
            value: bad.to_string(),
            expected: "set indices must be below the lattice's number of sets",
        });
    }
    let cols = SweepTask::summary_columns(task);
    let points: Vec<Vec<f64>> = indices.iter().map(|&i| lattice.point(i)).collect();
    let sets = param_sets(indices, &points, spec);
    let control = RunControl {
        threads: spec.threads,
        cancel: spec.cancel.as_ref(),
        on_set: &|_| Ok(()),
    };
    let fresh = run_sets(task, &sets, spec.repetitions, control)?;
    if fresh.iter().any(Option::is_none) {
        return Err(SweepError::Cancelled {
            done: fresh.iter().flatten().count(),
            total: indices.len(),
            saved: false,
        });
    }
    Ok(fresh.into_iter().flatten().map(|s| s.csv_line(&cols)).collect())
}

/// Opens (creating if needed) the results file and its metadata, and reads the sets already done.
fn open_results(
    path: &Path,
    header: &str,
    meta: &Metadata,
    n_params: usize,
    cols: SummaryColumns,
) -> Result<Vec<SetSummary>> {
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
        let s = SetSummary::parse(&line, n_params, &cols).ok_or_else(|| SweepError::Mismatch {
            path: path.to_owned(),
            reason: format!("line {} is not a result row", k + 2),
        })?;
        done.push(s);
    }
    Ok(done)
}

/// Rewrites the results in set order through a temporary file, so the final file does not depend
/// on the order the sets finished in.
fn rewrite_in_order(path: &Path, header: &str, rows: &[SetSummary], cols: &SummaryColumns) -> Result<()> {
    let tmp = path.with_extension("csv.tmp");
    {
        let mut f = File::create(&tmp).map_err(io_err(&tmp))?;
        writeln!(f, "{header}").map_err(io_err(&tmp))?;
        for r in rows {
            writeln!(f, "{}", r.csv_line(cols)).map_err(io_err(&tmp))?;
        }
        f.sync_all().map_err(io_err(&tmp))?;
    }
    std::fs::rename(&tmp, path).map_err(io_err(path))
}

/// Reads a finished results file (as written by [`run_sweep`]).
pub fn read_results(path: &Path, n_params: usize, cols: SummaryColumns) -> Result<Vec<SetSummary>> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    text.lines()
        .skip(1)
        .enumerate()
        .map(|(k, l)| {
            SetSummary::parse(l, n_params, &cols).ok_or_else(|| SweepError::Mismatch {
                path: path.to_owned(),
                reason: format!("line {} is not a result row", k + 2),
            })
        })
        .collect()
}
