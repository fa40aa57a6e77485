//! Step and reset infos as flat records, and their conversion to Python dicts.
//!
//! Each environment's infos are [`Record`]s (`bottlegym_env::record`, the one schema the command
//! line's JSON shares): named scalars, vectors and strings. A single environment turns it into a dict of Python scalars
//! and 1-D `float64` arrays; a vector environment stacks the records of its sub-environments into
//! gymnasium's vector-info layout, `info[key]` an array over the sub-environments and
//! `info["_" + key]` the mask of those that have the key, without a Python loop.

use numpy::IntoPyArray;
use numpy::PyArray1;
use numpy::ndarray::{Array2, ArrayView1};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyString};

use bottlegym_env::record::{Record, Value};

use crate::conv::vector;
use crate::errors::{internal_error, raise};

/// One record as a dict of Python scalars, strings and 1-D `float64` arrays.
pub fn to_dict<'py>(py: Python<'py>, info: &Record) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (key, value) in info.fields() {
        match value {
            Value::Bool(v) => dict.set_item(key, *v)?,
            Value::Int(v) => dict.set_item(key, *v)?,
            // A numpy uint64, not a Python int: gymnasium's vector envs batch an int info into
            // an int64 array, which a seed of 2**63 or more would overflow.
            Value::UInt(v) => dict.set_item(key, uint64(py)?.call1((*v,))?)?,
            Value::Float(v) => dict.set_item(key, *v)?,
            Value::Vector(v) => dict.set_item(key, vector(py, v.clone()))?,
            Value::Text(v) => dict.set_item(key, *v)?,
        }
    }
    Ok(dict)
}

/// `numpy.uint64`.
fn uint64(py: Python<'_>) -> PyResult<&Bound<'_, PyAny>> {
    static UINT64: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    UINT64
        .get_or_try_init(py, || Ok::<_, PyErr>(py.import("numpy")?.getattr("uint64")?.unbind()))
        .map(|t| t.bind(py))
}

/// The records of `n` sub-environments (`None`: nothing to report) in gymnasium's vector-info
/// layout. Missing entries are 0, `False`, a zero row or `None` (for strings), as in gymnasium's
/// `VectorEnv._add_info`.
pub fn batch_to_dict<'py>(py: Python<'py>, infos: &[Option<&Record>]) -> PyResult<Bound<'py, PyDict>> {
    let n = infos.len();
    let dict = PyDict::new(py);
    // Keys in the order they first appear.
    let mut keys: Vec<(&'static str, &Value)> = Vec::new();
    for info in infos.iter().flatten() {
        for (key, value) in info.fields() {
            if !keys.iter().any(|(k, _)| k == key) {
                keys.push((key, value));
            }
        }
    }
    for (key, first) in keys {
        let column: Vec<Option<&Value>> = infos.iter().map(|info| info.and_then(|info| info.get(key))).collect();
        let mismatch = |i: usize| {
            raise(
                internal_error(py),
                format!("info key {key} has values of different kinds across sub-environments (at {i})"),
            )
        };
        match first {
            Value::Bool(_) => {
                let values = scalars(&column, false, |v| match v {
                    Value::Bool(b) => Some(*b),
                    _ => None,
                });
                dict.set_item(key, vector(py, values.map_err(mismatch)?))?;
            }
            Value::Int(_) => {
                let values = scalars(&column, 0i64, |v| match v {
                    Value::Int(x) => Some(*x),
                    _ => None,
                });
                dict.set_item(key, vector(py, values.map_err(mismatch)?))?;
            }
            Value::UInt(_) => {
                let values = scalars(&column, 0u64, |v| match v {
                    Value::UInt(x) => Some(*x),
                    _ => None,
                });
                dict.set_item(key, vector(py, values.map_err(mismatch)?))?;
            }
            Value::Float(_) => {
                let values = scalars(&column, 0.0f64, |v| match v {
                    Value::Float(x) => Some(*x),
                    _ => None,
                });
                dict.set_item(key, vector(py, values.map_err(mismatch)?))?;
            }
            Value::Vector(first_row) => {
                let len = first_row.len();
                let mut values = Array2::<f64>::zeros((n, len));
                for (i, value) in column.iter().enumerate() {
                    match value {
                        Some(Value::Vector(row)) if row.len() == len => {
                            values.row_mut(i).assign(&ArrayView1::from(row));
                        }
                        Some(_) => return Err(mismatch(i)),
                        None => {}
                    }
                }
                dict.set_item(key, values.into_pyarray(py))?;
            }
            Value::Text(_) => {
                let mut values: Vec<Py<PyAny>> = Vec::with_capacity(n);
                for (i, value) in column.iter().enumerate() {
                    values.push(match value {
                        Some(Value::Text(s)) => PyString::new(py, s).into_any().unbind(),
                        Some(_) => return Err(mismatch(i)),
                        None => py.None(),
                    });
                }
                dict.set_item(key, PyArray1::from_vec(py, values))?;
            }
        }
        let mask: Vec<bool> = column.iter().map(Option::is_some).collect();
        dict.set_item(format!("_{key}"), vector(py, mask))?;
    }
    Ok(dict)
}

/// The scalars of one column, `zero` where a record lacks the key; `Err(i)` if record `i` has a
/// value of another kind.
fn scalars<T: Copy>(column: &[Option<&Value>], zero: T, get: impl Fn(&Value) -> Option<T>) -> Result<Vec<T>, usize> {
    column
        .iter()
        .enumerate()
        .map(|(i, value)| match value {
            None => Ok(zero),
            Some(v) => get(v).ok_or(i),
        })
        .collect()
}

/// The rows of `observations` (`n` × `dim`, row-major) where `mask` is set, as a 1-D object array
/// of `float32` vectors with `None` elsewhere: gymnasium's `info["final_obs"]`.
pub fn object_rows<'py>(
    py: Python<'py>,
    observations: &[f32],
    dim: usize,
    mask: &[bool],
) -> Bound<'py, PyArray1<Py<PyAny>>> {
    let values: Vec<Py<PyAny>> = mask
        .iter()
        .enumerate()
        .map(|(i, &m)| {
            if m {
                vector(py, observations[i * dim..(i + 1) * dim].to_vec())
                    .into_any()
                    .unbind()
            } else {
                py.None()
            }
        })
        .collect();
    PyArray1::from_vec(py, values)
}
