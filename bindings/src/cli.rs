//! The `bottlegym` command line (`bottlegym_agents::cli`) for `python -m bottlegym`.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use bottlegym_agents::cli::{self, Host};

use crate::agents::detached;
use crate::errors::{config_error, raise};

/// Runs the `bottlegym` command line `argv` (the program name first), with the GIL released,
/// and returns its exit code; it prints as the binary does. `reproduce --executor ray` resumes
/// the sweeps that `bottlegym.cli` has run on Ray.
#[pyfunction]
pub fn cli_main(py: Python<'_>, argv: Vec<String>) -> PyResult<i32> {
    detached(py, || cli::main_from(argv, Host::Python))
}

/// The sweeps that the command line `argv` asks to run on Ray before the reproduction, as a dict
/// (`address`, `chunk_size`, `num_cpus`, `max_retries`, `progress`, and `sweeps`: `task`, `grid`,
/// `results_path`, `repetitions`, `seed`, `preset`, `config`), or `None` when it does not ask
/// for Ray (or does not parse: `cli_main` then reports it).
///
/// Raises `ConfigError` for a configuration file that cannot be read or is invalid.
#[pyfunction]
pub fn cli_ray_plan<'py>(py: Python<'py>, argv: Vec<String>) -> PyResult<Option<Bound<'py, PyDict>>> {
    let Some(plan) = cli::ray_plan(argv).map_err(|message| raise(config_error(py), message))? else {
        return Ok(None);
    };
    let out = PyDict::new(py);
    out.set_item("address", plan.address)?;
    out.set_item("chunk_size", plan.chunk_size)?;
    out.set_item("num_cpus", plan.num_cpus)?;
    out.set_item("max_retries", plan.max_retries)?;
    out.set_item("progress", plan.progress)?;
    let sweeps = PyList::empty(py);
    for planned in &plan.sweeps {
        let s = &planned.sweep;
        let sweep = PyDict::new(py);
        sweep.set_item("task", s.task.name())?;
        sweep.set_item("grid", s.grid)?;
        sweep.set_item("results_path", &s.results_path)?;
        sweep.set_item("repetitions", s.repetitions)?;
        sweep.set_item("seed", s.base_seed)?;
        sweep.set_item("preset", planned.preset)?;
        sweep.set_item("config", &planned.config_toml)?;
        sweeps.append(sweep)?;
    }
    out.set_item("sweeps", sweeps)?;
    Ok(Some(out))
}
