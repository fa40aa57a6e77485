//! `BoxBounds`: the physical side of the normalized spaces, the same for `NativeEnv` and
//! `NativeVectorEnv`.

use bottlegym_env::BoxSpace;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::conv::vector;

/// One of an environment's box spaces in physical terms (SI units): the components' names, with
/// their units (e.g. `x_pih_m`), and their bounds. For the action, normalized -1 maps onto `low`
/// and 1 onto `high`.
#[pyclass(module = "bottlegym._bottlegym", frozen)]
pub struct BoxBounds(BoxSpace);

#[pymethods]
impl BoxBounds {
    /// The names of the components, with their units.
    #[getter]
    fn names(&self) -> Vec<&'static str> {
        self.0.names.clone()
    }

    // The bounds are copied into a new array on every read, so that writing into one cannot move
    // the environment's bounds.

    /// The lower bounds.
    #[getter]
    fn low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.0.low.clone())
    }

    /// The upper bounds.
    #[getter]
    fn high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.0.high.clone())
    }

    fn __repr__(&self) -> String {
        format!("BoxBounds({:?})", self.0.names)
    }
}

/// The `spaces` of `NativeEnv` and `NativeVectorEnv`: `(action, observation)` as `BoxBounds`.
pub fn spaces(py: Python<'_>, action: &BoxSpace, observation: &BoxSpace) -> PyResult<Py<PyTuple>> {
    let action = Py::new(py, BoxBounds(action.clone()))?;
    let observation = Py::new(py, BoxBounds(observation.clone()))?;
    Ok(PyTuple::new(py, [action, observation])?.unbind())
}
