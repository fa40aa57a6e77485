//! `NativeSpiralSearch`: the force-guided Peg-in-Hole search (`bottlegym_env::control::SpiralSearch`).

use numpy::PyArray1;
use pyo3::prelude::*;

use crate::conv::{float_array, vector};
use crate::errors::map_env_err;
use bottlegym_env::control::{SpiralSearch, SpiralSettings};

/// The spiral search for one control environment (wrapped by `bottlegym.policies.SpiralSearch`).
#[pyclass(module = "bottlegym._bottlegym")]
pub struct NativeSpiralSearch {
    inner: SpiralSearch,
    dim: usize,
}

#[pymethods]
impl NativeSpiralSearch {
    /// The search for an environment with these observation names and the action's physical
    /// upper bounds (`action_high`), with its default settings.
    #[new]
    fn new(py: Python<'_>, observation_names: Vec<String>, action_high: &Bound<'_, PyAny>) -> PyResult<Self> {
        let names: Vec<&str> = observation_names.iter().map(String::as_str).collect();
        let high = float_array(action_high, &[6], "action_high", &[])?;
        let inner = SpiralSearch::new(&names, &high, SpiralSettings::default()).map_err(|e| map_env_err(py, e))?;
        Ok(Self {
            inner,
            dim: names.len(),
        })
    }

    /// The next normalized action (`float64`, shape `(6,)`) for an observation.
    fn act<'py>(&mut self, py: Python<'py>, observation: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let obs = float_array(observation, &[self.dim], "observation", &[])?;
        Ok(vector(py, self.inner.act(&obs).to_vec()))
    }
}
