//! numpy arrays in and out.
//!
//! Actions cross the boundary normalized (each component in `[-1, 1]`); the map onto the physical
//! range and its checks are `bottlegym_env::BoxSpace::to_physical` and `to_normalized`.

use numpy::ndarray::{Array1, Array2};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::PyTypeCheck;
use pyo3::prelude::*;
use pyo3::types::PyType;

use crate::errors::{invalid_action, invalid_action_type, raise};

/// The values of a floating-point array of exactly `shape`, in C order, as `f64`.
///
/// `what` names the argument in messages (`action`, `actions`), `names` the components of the last
/// axis. Raises `InvalidActionType` for anything but a float16/32/64 array and `InvalidAction` for
/// a wrong shape.
pub fn float_array(obj: &Bound<'_, PyAny>, shape: &[usize], what: &str, names: &[&str]) -> PyResult<Vec<f64>> {
    let py = obj.py();
    let array = cast_or::<PyUntypedArray>(
        obj,
        invalid_action_type(py),
        format_args!("{what} must be a numpy array or a sequence of numbers"),
    )?;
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

/// `obj` as a `T`, or else `class` raised with "`expected`, got <the type of `obj`>".
///
/// `expected` is formatting arguments so that the message costs nothing when `obj` is a `T`
/// (every action crosses here).
pub fn cast_or<'a, 'py, T: PyTypeCheck>(
    obj: &'a Bound<'py, PyAny>,
    class: &Bound<'py, PyType>,
    expected: std::fmt::Arguments<'_>,
) -> PyResult<&'a Bound<'py, T>> {
    obj.cast::<T>()
        .map_err(|_| raise(class, format!("{expected}, got {}", type_name(obj))))
}

/// The Python type name of `obj`, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "<unknown type>".to_owned())
}
