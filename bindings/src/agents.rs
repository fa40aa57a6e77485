//! The agents crate from Python: sweeps with the KDE grid search, and evaluation of parameter
//! sets on common random numbers.
//!
//! The work (sweeps, evaluations, KDEs) is `bottlegym-agents`'; this module converts the
//! arguments, runs it with the GIL released and a panic guard, and returns plain dicts of numpy
//! arrays that `bottlegym.agents` wraps in typed results.

use std::path::PathBuf;

use bottlegym_agents::grid::{self, GridSpec};
use bottlegym_agents::kde::KdeError;
use bottlegym_agents::kde_agent::{KdeDomain, Peak};
use bottlegym_agents::lattice::Lattice;
use bottlegym_agents::online_kde::{OnlineKde, OnlineKdeOptions};
use bottlegym_agents::task::{AnyKde, AnyTask};
use bottlegym_agents::{
    run_sets::CancelToken,
    set_summary::{EpisodeRecord, SetSummary, SummaryColumns},
    sweep::SweepSpec,
    sweep_error::SweepError,
};
use numpy::{PyArray1, PyArray2, PyArrayDescrMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyMapping, PyString};

use crate::conv::{cast_or, float_array, matrix, shape_text, type_name, vector};
use crate::errors::{bottlegym_error, catch_panic, config_error, internal_error, invalid_action, map_env_err, raise};

/// The environment behind each task name.
fn env_name(task: &str) -> Option<&'static str> {
    bottlegym_agents::task_kind::TaskKind::from_name(task).map(|k| k.env_name())
}

/// Builds task `name` from configuration layers (as the environments' `config`) over `preset`.
fn build_task(
    py: Python<'_>,
    name: &str,
    layers: Option<&Bound<'_, PyAny>>,
    preset: Option<&str>,
) -> PyResult<AnyTask> {
    let env = env_name(name).ok_or_else(|| {
        raise(
            config_error(py),
            format!(
                "unknown task {name:?}: the tasks are {}",
                AnyTask::NAMES.map(|n| format!("{n:?}")).join(", ")
            ),
        )
    })?;
    // The environment's configuration, built as the environments build theirs.
    let (_, toml) = crate::env::env_config(py, env, layers, preset)?;
    let preset = crate::config::preset(py, preset)?;
    AnyTask::from_toml(name, &toml, preset).map_err(|e| map_env_err(py, e))
}

/// The lattice of `grid` (a scale name or a mapping parameter name → `(min, max, step)`) and the
/// repetitions that go with it (`bottlegym_agents::grid::lattice_of`).
fn lattice_of(py: Python<'_>, task: &AnyTask, grid: &Bound<'_, PyAny>) -> PyResult<(Lattice, u32)> {
    let spec = if let Ok(text) = grid.cast::<PyString>() {
        GridSpec::Named(crate::config::utf8(text, "grid")?.into_owned())
    } else {
        let mapping = cast_or::<PyMapping>(
            grid,
            config_error(py),
            format_args!("grid must be a grid name or a dict {{name: (min, max, step)}}"),
        )?;
        let mut ranges = Vec::new();
        for item in mapping.items()?.iter() {
            let (key, value): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item.extract()?;
            let name: String = key.extract().map_err(|_| {
                raise(
                    config_error(py),
                    format!("grid keys must be parameter names, got {}", type_name(&key)),
                )
            })?;
            let range: (f64, f64, f64) = value.extract().map_err(|_| {
                raise(
                    config_error(py),
                    format!(
                        "grid[{name:?}] must be a (min, max, step) tuple of numbers, got {}",
                        value
                            .repr()
                            .map(|r| r.to_string())
                            .unwrap_or_else(|_| type_name(&value))
                    ),
                )
            })?;
            ranges.push((name, range));
        }
        GridSpec::Ranges(ranges)
    };
    grid::lattice_of(task, &spec).map_err(|e| raise(config_error(py), e.to_string()))
}

/// Task `name` (layers over `preset`, as `build_task`), the lattice of `grid` and the repetitions
/// per set: `repetitions`, or the grid's own count.
fn sweep_of(
    py: Python<'_>,
    name: &str,
    grid: &Bound<'_, PyAny>,
    repetitions: Option<u32>,
    layers: Option<&Bound<'_, PyAny>>,
    preset: Option<&str>,
) -> PyResult<(AnyTask, Lattice, u32)> {
    let task = build_task(py, name, layers, preset)?;
    let (lattice, default_repetitions) = lattice_of(py, &task, grid)?;
    Ok((task, lattice, repetitions.unwrap_or(default_repetitions)))
}

/// The Python exception of a sweep error.
fn map_sweep_err(py: Python<'_>, err: SweepError) -> PyErr {
    let message = err.to_string();
    match err {
        SweepError::Env(e) => map_env_err(py, e),
        SweepError::Io { .. } => PyOSError::new_err(message),
        SweepError::Mismatch { .. } | SweepError::InvalidArgument { .. } => raise(config_error(py), message),
        _ => raise(bottlegym_error(py), message),
    }
}

/// The `InternalError` of a Rust panic with `message`.
fn panic_error(py: Python<'_>, message: &str) -> PyErr {
    raise(
        internal_error(py),
        format!("internal error (a Rust panic): {message}; please report this"),
    )
}

/// Runs `f` with the GIL released; a panic becomes `InternalError`.
pub(crate) fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| catch_panic(f))
        .map_err(|message| panic_error(py, &message))
}

/// Runs `f` on a worker thread with the GIL released while this thread watches for signals, so
/// that Ctrl-C stops a long sweep: on a signal the sweep is cancelled (the sets in flight finish
/// and are saved), and the signal's exception (`KeyboardInterrupt`) is raised once it returned.
fn interruptible<T: Send>(py: Python<'_>, cancel: &CancelToken, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    let (sender, receiver) = std::sync::mpsc::channel();
    std::thread::scope(|scope| {
        scope.spawn(move || {
            // The receiver outlives this thread (the scope joins it), so the send cannot fail.
            let _ = sender.send(catch_panic(f));
        });
        let mut interrupted = None;
        let mut receiver = receiver;
        loop {
            let poll = std::time::Duration::from_millis(50);
            // The receiver is Send but not Sync: it travels into the GIL-free closure and back.
            let (back, received) = py.detach(move || {
                let received = receiver.recv_timeout(poll);
                (receiver, received)
            });
            receiver = back;
            match received {
                Ok(result) => {
                    return match interrupted {
                        Some(signal) => Err(signal),
                        None => result.map_err(|message| panic_error(py, &message)),
                    };
                }
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                    if interrupted.is_none()
                        && let Err(signal) = py.check_signals()
                    {
                        cancel.cancel();
                        interrupted = Some(signal);
                    }
                }
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(raise(
                        internal_error(py),
                        "the sweep's worker thread ended without a result",
                    ));
                }
            }
        }
    })
}

/// The per-set statistics as arrays, into `out`.
fn write_summaries(
    py: Python<'_>,
    out: &Bound<'_, PyDict>,
    summaries: &[SetSummary],
    params: Vec<f64>,
    dim: usize,
    cols: SummaryColumns,
) -> PyResult<()> {
    let n = summaries.len();
    let column = |f: fn(&SetSummary) -> f64| vector(py, summaries.iter().map(f).collect());
    out.set_item("params", matrix(py, params, n, dim))?;
    out.set_item(
        "episodes_per_set",
        vector(py, summaries.iter().map(|s| s.episodes).collect()),
    )?;
    out.set_item("success_rate", column(|s| s.success_rate))?;
    out.set_item("mean_grasp_score", column(|s| s.mean_grasp_score))?;
    out.set_item("mean_max_force_n", column(|s| s.mean_max_force_n))?;
    out.set_item("mean_crate_displacement_m", column(|s| s.mean_crate_displacement_m))?;
    out.set_item(
        "failure_counts",
        matrix(
            py,
            summaries.iter().flat_map(|s| s.causes.clone()).collect(),
            n,
            cols.causes.len(),
        ),
    )?;
    out.set_item("failure_causes", cols.causes.to_vec())?;
    Ok(())
}

fn peak_dict<'py>(py: Python<'py>, peak: &Peak) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("x_pih_m", peak.x_pih_m)?;
    d.set_item("phi_pih_rad", peak.phi_pih_rad)?;
    d.set_item("relative_height", peak.relative_height)?;
    Ok(d)
}

/// The KDE's surfaces and optimum, into `out`: the density meshes move into numpy arrays
/// without a copy (the KDE's own buffers become the arrays' storage).
fn write_kde(py: Python<'_>, out: &Bound<'_, PyDict>, kde: AnyKde) -> PyResult<()> {
    out.set_item("optimum", kde.optimum())?;
    match kde {
        AnyKde::PickUp(k) => {
            out.set_item("density", vector(py, k.density))?;
            out.set_item("weights", vector(py, k.weights))?;
            out.set_item("optimum_index", k.optimum_index)?;
            out.set_item("peaks", PyList::empty(py))?;
            out.set_item("warnings", PyList::empty(py))?;
        }
        AnyKde::PegInHole(k) => {
            let n = k.success.n;
            out.set_item("success_bandwidth", k.success.bandwidth.to_vec())?;
            out.set_item("force_bandwidth", k.force.bandwidth.to_vec())?;
            out.set_item("success_density", matrix(py, k.success.density, n, n))?;
            out.set_item("force_density", matrix(py, k.force.density, n, n))?;
            out.set_item("density", matrix(py, k.product, n, n))?;
            out.set_item("x_mesh", vector(py, k.success.x_mesh))?;
            out.set_item("y_mesh", vector(py, k.success.y_mesh))?;
            let peaks = PyList::empty(py);
            for p in &k.peaks {
                peaks.append(peak_dict(py, p)?)?;
            }
            out.set_item("peaks", peaks)?;
            out.set_item("warnings", k.warnings)?;
        }
    }
    Ok(())
}

/// Sweeps `task` over `grid` (`"paper"`, `"quick"`, `"smoke"` or `{name: (min, max, step)}`, SI
/// units) with `repetitions` noisy episodes per set (the paper's count when `None`) seeded from
/// `seed`, and, with `kde`, runs the paper's KDE over the result. With `results_path`, results
/// stream to that CSV and a rerun resumes it. Returns a dict of numpy arrays (see
/// `bottlegym.agents`).
#[pyfunction]
#[pyo3(signature = (task, grid, repetitions = None, seed = 0, config = None, threads = 0, results_path = None, progress = false, kde = true, preset = None, kde_domain = "data"))]
#[allow(clippy::too_many_arguments)]
pub fn grid_search<'py>(
    py: Python<'py>,
    task: &str,
    grid: &Bound<'py, PyAny>,
    repetitions: Option<u32>,
    seed: u64,
    config: Option<&Bound<'py, PyAny>>,
    threads: usize,
    results_path: Option<PathBuf>,
    progress: bool,
    kde: bool,
    preset: Option<&str>,
    kde_domain: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let domain: KdeDomain = kde_domain
        .parse()
        .map_err(|e: KdeError| raise(config_error(py), e.to_string()))?;
    let (task, lattice, repetitions) = sweep_of(py, task, grid, repetitions, config, preset)?;
    let cancel = CancelToken::default();
    let spec = SweepSpec {
        progress,
        ..sweep_spec(repetitions, seed, threads, Some(cancel.clone()))
    };
    let started = std::time::Instant::now();
    let (summaries, estimate) = interruptible(py, &cancel, || -> Result<_, Outcome> {
        let summaries = task
            .sweep(&lattice, &spec, results_path.as_deref())
            .map_err(Outcome::Sweep)?;
        let estimate = if kde {
            Some(task.kde(&lattice, &summaries, domain).map_err(Outcome::Kde)?)
        } else {
            None
        };
        Ok((summaries, estimate))
    })?
    .map_err(|e| e.into_pyerr(py, results_path.is_some()))?;
    let out = PyDict::new(py);
    out.set_item("task", task.name())?;
    out.set_item("parameter_names", task.parameter_names().to_vec())?;
    out.set_item("grid_shape", lattice.shape().to_vec())?;
    out.set_item("repetitions", spec.repetitions)?;
    let params: Vec<f64> = (0..lattice.len()).flat_map(|i| lattice.point(i)).collect();
    write_summaries(py, &out, &summaries, params, lattice.dim(), task.summary_columns())?;
    if let Some(estimate) = estimate {
        write_kde(py, &out, estimate)?;
    }
    out.set_item("wall_time_s", started.elapsed().as_secs_f64())?;
    Ok(out)
}

/// The sets of a sweep's results file `results_path` still to run (lattice indices, in order),
/// after creating the file or checking it was made with these arguments, as `grid_search` would;
/// with the lattice's number of sets and the repetitions per set. A sweep shared out in chunks
/// (`bottlegym.distributed`) starts here.
#[pyfunction]
#[pyo3(signature = (task, grid, results_path, repetitions = None, seed = 0, config = None, preset = None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_pending<'py>(
    py: Python<'py>,
    task: &str,
    grid: &Bound<'py, PyAny>,
    results_path: PathBuf,
    repetitions: Option<u32>,
    seed: u64,
    config: Option<&Bound<'py, PyAny>>,
    preset: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let (task, lattice, repetitions) = sweep_of(py, task, grid, repetitions, config, preset)?;
    let spec = sweep_spec(repetitions, seed, 0, None);
    let pending = task
        .pending_sets(&lattice, &spec, &results_path)
        .map_err(|e| map_sweep_err(py, e))?;
    let out = PyDict::new(py);
    out.set_item("pending", pending)?;
    out.set_item("n_sets", lattice.len())?;
    out.set_item("repetitions", spec.repetitions)?;
    Ok(out)
}

/// Runs the sets `sets` (lattice indices) of the sweep `grid_search` would run with these
/// arguments and returns their results-file rows, in the order of `sets`: the same seeds and the
/// same text as a local sweep's rows. What a worker of a shared-out sweep does.
#[pyfunction]
#[pyo3(signature = (task, grid, sets, repetitions = None, seed = 0, config = None, threads = 1, preset = None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_chunk<'py>(
    py: Python<'py>,
    task: &str,
    grid: &Bound<'py, PyAny>,
    sets: Vec<usize>,
    repetitions: Option<u32>,
    seed: u64,
    config: Option<&Bound<'py, PyAny>>,
    threads: usize,
    preset: Option<&str>,
) -> PyResult<Vec<String>> {
    let (task, lattice, repetitions) = sweep_of(py, task, grid, repetitions, config, preset)?;
    let cancel = CancelToken::default();
    let spec = sweep_spec(repetitions, seed, threads, Some(cancel.clone()));
    interruptible(py, &cancel, || task.run_chunk(&lattice, &spec, &sets))?.map_err(|e| map_sweep_err(py, e))
}

/// A sweep without a progress bar that runs to its end (or until `cancel`).
fn sweep_spec(repetitions: u32, base_seed: u64, threads: usize, cancel: Option<CancelToken>) -> SweepSpec {
    SweepSpec {
        repetitions,
        base_seed,
        threads,
        progress: false,
        stop_after: None,
        cancel,
    }
}

/// Why a grid search failed.
enum Outcome {
    Sweep(SweepError),
    Kde(KdeError),
}

impl Outcome {
    fn into_pyerr(self, py: Python<'_>, saved: bool) -> PyErr {
        match self {
            Self::Sweep(e) => map_sweep_err(py, e),
            Self::Kde(e) => raise(
                bottlegym_error(py),
                format!(
                    "the sweep finished but its KDE failed: {e}{}",
                    if saved {
                        " (the sweep's results are in results_path; a rerun reads them back)"
                    } else {
                        " (run with kde=False to get the sweep's results)"
                    }
                ),
            ),
        }
    }
}

/// Runs each row of `params` (`(n_sets, n_params)` float64, SI units, the task's parameter
/// order) on the same `episodes` seeds drawn from `seed` (common random numbers) and returns the
/// per-set statistics as a dict of numpy arrays (see `bottlegym.agents.evaluate`).
#[pyfunction]
#[pyo3(signature = (task, params, episodes, seed = 0, config = None, threads = 0, preset = None))]
pub fn evaluate<'py>(
    py: Python<'py>,
    task: &str,
    params: &Bound<'py, PyAny>,
    episodes: u32,
    seed: u64,
    config: Option<&Bound<'py, PyAny>>,
    threads: usize,
    preset: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let task = build_task(py, task, config, preset)?;
    let names = task.parameter_names();
    let sets = parameter_sets(params, names)?;
    let summaries =
        detached(py, || task.evaluate(&sets, episodes, seed, threads))?.map_err(|e| map_sweep_err(py, e))?;
    let out = PyDict::new(py);
    out.set_item("task", task.name())?;
    out.set_item("parameter_names", names.to_vec())?;
    out.set_item("episodes", episodes)?;
    let flat = sets.concat();
    write_summaries(py, &out, &summaries, flat, names.len(), task.summary_columns())?;
    Ok(out)
}

/// The rows of a `(n, dim)` float64 array, checked finite.
fn parameter_sets(obj: &Bound<'_, PyAny>, names: &[&str]) -> PyResult<Vec<Vec<f64>>> {
    let py = obj.py();
    let dim = names.len();
    let array = cast_or::<PyUntypedArray>(obj, config_error(py), format_args!("params must be a numpy array"))?;
    let shape = array.shape();
    if shape.len() != 2 || shape[1] != dim || array.dtype().kind() != b'f' {
        return Err(raise(
            invalid_action(py),
            format!(
                "params must be a float array of shape (n_sets, {dim}) [{}], got {} {}",
                names.join(", "),
                array.dtype().str()?,
                shape_text(shape)
            ),
        ));
    }
    let values = float_array(obj, shape, "params", names)?;
    if let Some(k) = values.iter().position(|v| !v.is_finite()) {
        return Err(raise(
            invalid_action(py),
            format!(
                "params[{}, {}] ({}) = {} must be finite",
                k / dim,
                k % dim,
                names[k % dim],
                values[k]
            ),
        ));
    }
    Ok(values.chunks(dim).map(<[f64]>::to_vec).collect())
}

/// The sizes of the chunks a sweep of `sets` pending sets goes out in on a cluster running
/// `slots` tasks at once (`bottlegym_agents::chunks::chunk_sizes`, where the plan is made).
#[pyfunction]
#[pyo3(signature = (sets, slots, chunk_size = None))]
pub fn chunk_sizes(py: Python<'_>, sets: i64, slots: f64, chunk_size: Option<i64>) -> PyResult<Vec<usize>> {
    let count = |field: &str, n: i64, least: i64| {
        usize::try_from(n)
            .ok()
            .filter(|_| n >= least)
            .ok_or_else(|| raise(config_error(py), format!("{field} = {n}: must be >= {least}")))
    };
    let sets = count("sets", sets, 0)?;
    let chunk_size = chunk_size.map(|c| count("chunk_size", c, 1)).transpose()?;
    bottlegym_agents::chunks::chunk_sizes(sets, slots, chunk_size).map_err(|e| raise(config_error(py), e.to_string()))
}

/// The task names, e.g. `peg_in_hole`.
#[pyfunction]
pub fn task_names() -> Vec<&'static str> {
    AnyTask::NAMES.to_vec()
}

/// The paper's facts about `task` (`bottlegym_agents::paper`, their one home), SI units in
/// lattice-axis order: `optimum`, `lattice` (`(min, max, step)` per axis, the full scale's),
/// `repetitions`, `episodes` (the paper's own simulation count) and, for Peg-in-Hole,
/// `second_peak`.
#[pyfunction]
pub fn paper_facts<'py>(py: Python<'py>, task: &str) -> PyResult<Bound<'py, PyDict>> {
    use bottlegym_agents::paper::{
        PAPER_PIH_EPISODES, PAPER_PIH_OPTIMUM, PAPER_PIH_SECOND_PEAK, PAPER_PU_EPISODES, PAPER_PU_OPTIMUM, grids,
    };
    use bottlegym_agents::scale::Scale;
    let g = grids(Scale::Full);
    let out = PyDict::new(py);
    match build_task(py, task, None, None)? {
        AnyTask::PickUp(_) => {
            out.set_item("optimum", PAPER_PU_OPTIMUM.point().to_vec())?;
            out.set_item("lattice", g.pick_up.to_vec())?;
            out.set_item("repetitions", g.pick_up_repetitions)?;
            out.set_item("episodes", PAPER_PU_EPISODES)?;
        }
        AnyTask::PegInHole(_) => {
            out.set_item("optimum", PAPER_PIH_OPTIMUM.point().to_vec())?;
            out.set_item("second_peak", PAPER_PIH_SECOND_PEAK.point().to_vec())?;
            out.set_item("lattice", g.peg_in_hole.to_vec())?;
            out.set_item("repetitions", g.peg_in_hole_repetitions)?;
            out.set_item("episodes", PAPER_PIH_EPISODES)?;
        }
    }
    Ok(out)
}

/// The parameter names of `task`, SI units, in the order sweeps and evaluations use.
#[pyfunction]
pub fn task_parameter_names(py: Python<'_>, task: &str) -> PyResult<Vec<&'static str>> {
    Ok(build_task(py, task, None, None)?.parameter_names().to_vec())
}

/// Runs one episode per row of `params` (`(n, n_params)` float64, SI units), row `k` seeded
/// `seeds[k]`; returns per-episode arrays (see `bottlegym.agents.run_episodes`).
#[pyfunction]
#[pyo3(signature = (task, params, seeds, config = None, threads = 0, preset = None))]
pub fn run_episodes<'py>(
    py: Python<'py>,
    task: &str,
    params: &Bound<'py, PyAny>,
    seeds: Vec<u64>,
    config: Option<&Bound<'py, PyAny>>,
    threads: usize,
    preset: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let task = build_task(py, task, config, preset)?;
    let sets = parameter_sets(params, task.parameter_names())?;
    let records = detached(py, || task.run_episodes(&sets, &seeds, threads))?.map_err(|e| map_sweep_err(py, e))?;
    let out = PyDict::new(py);
    let column = |f: fn(&EpisodeRecord) -> f64| vector(py, records.iter().map(f).collect());
    out.set_item("success", vector(py, records.iter().map(|r| r.success).collect()))?;
    out.set_item("grasp_score", column(|r| r.grasp_score))?;
    out.set_item("max_force_n", column(|r| r.max_force_n))?;
    out.set_item("crate_displacement_m", column(|r| r.crate_displacement_m))?;
    out.set_item(
        "failure_cause",
        records
            .iter()
            .map(|r| task.summary_columns().causes[r.cause])
            .collect::<Vec<_>>(),
    )?;
    Ok(out)
}

/// The online KDE learner with action elimination (Sørensen et al. 2016) over a task's grid;
/// `bottlegym.agents.OnlineKde` wraps it.
#[pyclass(module = "bottlegym._bottlegym")]
pub struct NativeOnlineKde {
    inner: OnlineKde,
    names: Vec<&'static str>,
}

#[pymethods]
impl NativeOnlineKde {
    /// A learner over `grid` (as for `grid_search`) of `task`.
    #[new]
    #[pyo3(signature = (task, grid, bandwidth_steps = 1.0, confidence_z = 1.96, initial_samples = 1, seed = 0))]
    fn new(
        py: Python<'_>,
        task: &str,
        grid: &Bound<'_, PyAny>,
        bandwidth_steps: f64,
        confidence_z: f64,
        initial_samples: u32,
        seed: u64,
    ) -> PyResult<Self> {
        let task = build_task(py, task, None, None)?;
        let (lattice, _) = lattice_of(py, &task, grid)?;
        let options = OnlineKdeOptions {
            bandwidth_steps,
            confidence_z,
            initial_samples,
            seed,
        };
        let inner = OnlineKde::new(lattice, options).map_err(|e| raise(config_error(py), e.to_string()))?;
        Ok(Self {
            inner,
            names: task.parameter_names().to_vec(),
        })
    }

    /// The next `n` grid indices to run.
    fn ask<'py>(&mut self, py: Python<'py>, n: usize) -> Bound<'py, PyArray1<u64>> {
        vector(py, self.inner.ask(n).into_iter().map(|i| i as u64).collect())
    }

    /// Reports the outcomes (each in [0, 1]) of episodes run at grid `indices`. All are checked
    /// before any is applied, so a bad value leaves the learner unchanged.
    fn tell(&mut self, py: Python<'_>, indices: Vec<usize>, outcomes: Vec<f64>) -> PyResult<()> {
        self.inner
            .tell_batch(&indices, &outcomes)
            .map_err(|e| raise(config_error(py), e.to_string()))
    }

    /// The parameters (SI units) of grid point `index`.
    fn params<'py>(&self, py: Python<'py>, indices: Vec<u64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let lattice = self.inner.lattice();
        let mut values = Vec::with_capacity(indices.len() * lattice.dim());
        for (k, &i) in indices.iter().enumerate() {
            if i as usize >= lattice.len() {
                return Err(raise(
                    config_error(py),
                    format!("indices[{k}] = {i} is outside the grid of {} points", lattice.len()),
                ));
            }
            values.extend(lattice.point(i as usize));
        }
        Ok(matrix(py, values, indices.len(), lattice.dim()))
    }

    /// The recommended grid index.
    fn recommend(&self) -> usize {
        self.inner.recommend()
    }

    /// The parameter names, SI units.
    #[getter]
    fn parameter_names(&self) -> Vec<&'static str> {
        self.names.clone()
    }

    /// Points per parameter.
    #[getter]
    fn grid_shape(&self) -> Vec<usize> {
        self.inner.lattice().shape().to_vec()
    }

    /// The kernel-smoothed mean outcome per grid point (NaN where no data is in reach).
    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.inner.mean())
    }

    /// The lower confidence bound per grid point.
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.inner.lower())
    }

    /// The upper confidence bound per grid point.
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.inner.upper())
    }

    /// Which grid points are still alive (not eliminated).
    #[getter]
    fn alive<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        vector(py, self.inner.alive().to_vec())
    }

    /// How many grid points are alive.
    #[getter]
    fn n_alive(&self) -> usize {
        self.inner.n_alive()
    }

    /// Outcomes told so far.
    #[getter]
    fn episodes(&self) -> u64 {
        self.inner.episodes()
    }

    /// Outcomes told per grid point.
    #[getter]
    fn counts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        vector(py, self.inner.counts().to_vec())
    }

    fn __repr__(&self) -> String {
        format!("{:?}", self.inner)
    }
}
