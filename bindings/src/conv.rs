//! numpy arrays in and out, and the linear map between normalized and physical actions.
//!
//! Actions cross the boundary normalized: each component in `[-1, 1]`, mapped linearly onto the
//! component's range in the environment's action space (`-1` → low, `1` → high), so that a policy
//! sees the same box whatever the units. Every check names the component and its unit.

use bottlegym_env::BoxSpace;
use numpy::ndarray::{Array1, Array2};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;

use crate::errors::{invalid_action, invalid_action_type, raise};

/// The values of a floating-point array of exactly `shape`, in C order, as `f64`.
///
/// `what` names the argument in messages (`action`, `actions`), `names` the components of the last
/// axis. Raises `InvalidActionType` for anything but a float16/32/64 array and `InvalidAction` for
/// a wrong shape.
pub fn float_array(obj: &Bound<'_, PyAny>, shape: &[usize], what: &str, names: &[&str]) -> PyResult<Vec<f64>> {
    let py = obj.py();
    let array = obj.cast::<PyUntypedArray>().map_err(|_| {
        raise(
            invalid_action_type(py),
            format!(
                "{what} must be a numpy array or a sequence of numbers, got {}",
                type_name(obj)
            ),
        )
    })?;
    let dtype = array.dtype();
    if dtype.kind() != b'f' {
        return Err(raise(
            invalid_action_type(py),
            format!(
                "{what} must have a floating-point dtype (float32 or float64), got {}",
                dtype.str()?
            ),
        ));
    }
    if array.shape() != shape {
        return Err(raise(
            invalid_action(py),
            format!(
                "{what} must have shape {} [{}], got shape {}",
                shape_text(shape),
                names.join(", "),
                shape_text(array.shape())
            ),
        ));
    }
    if let Ok(a) = array.cast::<PyArrayDyn<f64>>() {
        return Ok(a.readonly().as_array().iter().copied().collect());
    }
    if let Ok(a) = array.cast::<PyArrayDyn<f32>>() {
        return Ok(a.readonly().as_array().iter().map(|&v| f64::from(v)).collect());
    }
    // float16, longdouble or a non-native byte order: let numpy convert.
    let converted = array.call_method1("astype", ("float64",))?;
    let a = converted.cast::<PyArrayDyn<f64>>()?;
    Ok(a.readonly().as_array().iter().copied().collect())
}

/// Maps a normalized action (each component in `[-1, 1]`) onto `space`, checking every value.
///
/// `label(i)` names component `i` in messages, e.g. `action[1]` or `actions[3, 1]`.
pub fn to_physical(
    py: Python<'_>,
    space: &BoxSpace,
    normalized: &[f64],
    label: impl Fn(usize) -> String,
) -> PyResult<Vec<f64>> {
    debug_assert_eq!(normalized.len(), space.dim());
    normalized
        .iter()
        .enumerate()
        .map(|(i, &a)| {
            let (lo, hi) = (space.low[i], space.high[i]);
            if !(a.is_finite() && (-1.0..=1.0).contains(&a)) {
                let problem = if a.is_nan() {
                    "is NaN".to_owned()
                } else {
                    format!("= {} is outside [-1, 1]", bottlegym_env::short_number(a))
                };
                return Err(raise(
                    invalid_action(py),
                    format!(
                        "{} ({}) {problem}: actions are normalized, -1 and 1 map to {lo} and {hi}",
                        label(i),
                        space.names[i]
                    ),
                ));
            }
            // Midpoint plus half-width keeps symmetric ranges exact at ±1; the clamp only
            // absorbs rounding.
            let physical = 0.5 * (lo + hi) + a * 0.5 * (hi - lo);
            Ok(physical.clamp(lo, hi))
        })
        .collect()
}

/// The inverse of [`to_physical`]: a physical action (SI units) as a normalized one.
pub fn to_normalized(py: Python<'_>, space: &BoxSpace, physical: &[f64]) -> PyResult<Vec<f64>> {
    space.check(physical).map_err(|e| crate::errors::map_env_err(py, e))?;
    Ok(physical
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            let (lo, hi) = (space.low[i], space.high[i]);
            ((2.0 * x - (lo + hi)) / (hi - lo)).clamp(-1.0, 1.0)
        })
        .collect())
}

/// An observation as a `float32` vector (the observation space's dtype).
pub fn observation_f32<'py>(py: Python<'py>, observation: &[f64]) -> Bound<'py, PyArray1<f32>> {
    observation
        .iter()
        .map(|&v| v as f32)
        .collect::<Vec<f32>>()
        .into_pyarray(py)
}

/// `rows` vectors of length `cols` (row-major in `values`) as a 2-D array, moved into numpy.
pub fn matrix<'py, T: numpy::Element>(
    py: Python<'py>,
    values: Vec<T>,
    rows: usize,
    cols: usize,
) -> Bound<'py, PyArray2<T>> {
    Array2::from_shape_vec((rows, cols), values)
        .expect("rows * cols values")
        .into_pyarray(py)
}

/// A vector moved into numpy.
pub fn vector<T: numpy::Element>(py: Python<'_>, values: Vec<T>) -> Bound<'_, PyArray1<T>> {
    Array1::from_vec(values).into_pyarray(py)
}

/// `(2,)`, `(4, 2)`: a shape as numpy prints it.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// The Python type name of `obj`, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "<unknown type>".to_owned())
}
