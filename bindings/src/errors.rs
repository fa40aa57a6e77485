//! The Python exceptions of bottlegym and the one place where Rust errors become them.
//!
//! Every exception derives from `BottlegymError` and, where Python has a matching built-in, from
//! that too, so that `except ValueError` catches a bad action or configuration and
//! `except bottlegym.BottlegymError` catches everything of ours:
//!
//! | exception | bases | raised for |
//! |---|---|---|
//! | `BottlegymError` | `Exception` | base of all of them |
//! | `InvalidAction` | `BottlegymError`, `ValueError` | wrong shape, NaN, infinite or out-of-range action |
//! | `InvalidActionType` | `BottlegymError`, `TypeError` | action that is not a floating-point array |
//! | `ConfigError` | `BottlegymError`, `ValueError` | invalid override, unknown field or option, bad TOML |
//! | `ResetNeeded` | `BottlegymError`, `RuntimeError` | `step()` before `reset()` or after the episode ended |
//! | `InternalError` | `BottlegymError`, `RuntimeError` | a Rust panic, caught before it reaches Python |
//!
//! `create_exception!` gives a class a single base; the classes here are made with `type(name,
//! bases, namespace)` once per interpreter instead, so that they can have two.

use std::panic::{AssertUnwindSafe, catch_unwind};

use bottlegym_env::EnvError;
use bottlegym_env::vector_env::{VectorEnvError, panic_message};
use pyo3::exceptions::{PyException, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

/// Defines an accessor for one exception class, created on first use.
macro_rules! exception {
    ($(#[$doc:meta])* $fn_name:ident, $name:literal, $pydoc:literal, [$($base:expr),+]) => {
        $(#[$doc])*
        pub fn $fn_name(py: Python<'_>) -> &Bound<'_, PyType> {
            static TYPE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
            TYPE.get_or_init(py, || {
                let bases = [$($base(py).clone()),+];
                new_exception_type(py, $name, $pydoc, &bases)
                    .expect(concat!("creating the exception class ", $name))
            })
            .bind(py)
        }
    };
}

fn exception_base(py: Python<'_>) -> &Bound<'_, PyType> {
    static TYPE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
    TYPE.get_or_init(py, || py.get_type::<PyException>().unbind()).bind(py)
}

fn value_error(py: Python<'_>) -> &Bound<'_, PyType> {
    static TYPE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
    TYPE.get_or_init(py, || py.get_type::<PyValueError>().unbind()).bind(py)
}

fn type_error(py: Python<'_>) -> &Bound<'_, PyType> {
    static TYPE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
    TYPE.get_or_init(py, || py.get_type::<PyTypeError>().unbind()).bind(py)
}

fn runtime_error(py: Python<'_>) -> &Bound<'_, PyType> {
    static TYPE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
    TYPE.get_or_init(py, || py.get_type::<PyRuntimeError>().unbind())
        .bind(py)
}

exception!(
    /// `BottlegymError`: the base class of every bottlegym exception.
    bottlegym_error,
    "BottlegymError",
    "Base class of every exception raised by bottlegym.",
    [exception_base]
);
exception!(
    /// `InvalidAction`: the action has the wrong shape or a value outside the action space.
    invalid_action,
    "InvalidAction",
    "The action has the wrong shape, or a value that is NaN, infinite or outside [-1, 1].",
    [bottlegym_error, value_error]
);
exception!(
    /// `InvalidActionType`: the action is not a floating-point array.
    invalid_action_type,
    "InvalidActionType",
    "The action is not an array of floating-point numbers (e.g. an integer or object array).",
    [bottlegym_error, type_error]
);
exception!(
    /// `ConfigError`: a configuration override, keyword or reset option is invalid.
    config_error,
    "ConfigError",
    "A configuration override, noise setting or reset option is invalid: an unknown field or \
     option, a value of the wrong type or outside its range, or malformed TOML.",
    [bottlegym_error, value_error]
);
exception!(
    /// `ResetNeeded`: `step()` without a running episode.
    reset_needed,
    "ResetNeeded",
    "step() was called before reset(), or after the episode ended.",
    [bottlegym_error, runtime_error]
);
exception!(
    /// `InternalError`: a Rust panic, caught at the boundary.
    internal_error,
    "InternalError",
    "A bug inside bottlegym (a Rust panic, caught before it could reach the interpreter). The \
     environment that raised it must be reset before it is used again; please report it.",
    [bottlegym_error, runtime_error]
);

/// Creates `class name(*bases)` with the given docstring, as if written in module `bottlegym`.
fn new_exception_type(py: Python<'_>, name: &str, doc: &str, bases: &[Bound<'_, PyType>]) -> PyResult<Py<PyType>> {
    let namespace = PyDict::new(py);
    namespace.set_item("__doc__", doc)?;
    namespace.set_item("__module__", "bottlegym")?;
    let bases = PyTuple::new(py, bases)?;
    let class = py.get_type::<PyType>().call1((name, bases, namespace))?;
    Ok(class.cast_into::<PyType>()?.unbind())
}

/// Adds every exception class to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    for class in [
        bottlegym_error(py),
        invalid_action(py),
        invalid_action_type(py),
        config_error(py),
        reset_needed(py),
        internal_error(py),
    ] {
        m.add(class.name()?, class)?;
    }
    Ok(())
}

/// Raises exception class `class` with `message`.
pub fn raise(class: &Bound<'_, PyType>, message: impl Into<String>) -> PyErr {
    PyErr::from_type(class.clone(), message.into())
}

/// Maps an environment error to its Python exception (a free function: the orphan rule forbids
/// `impl From<EnvError> for PyErr` in this crate). The message is the Rust one, which names the
/// field and the accepted range.
pub fn map_env_err(py: Python<'_>, err: EnvError) -> PyErr {
    let message = err.to_string();
    let class = match err {
        EnvError::InvalidAction { .. } | EnvError::NormalizedAction { .. } | EnvError::ActionShape { .. } => {
            invalid_action(py)
        }
        EnvError::ResetNeeded => reset_needed(py),
        EnvError::InvalidConfig { .. }
        | EnvError::Keyword { .. }
        | EnvError::ConfigParse(_)
        | EnvError::Geometry(_) => config_error(py),
        _ => bottlegym_error(py),
    };
    raise(class, message)
}

/// Maps a vector environment's error to its Python exception: a sub-environment's error as
/// [`map_env_err`] maps it, naming the sub-environment; a panic as `InternalError`.
pub fn map_vector_err(py: Python<'_>, err: VectorEnvError) -> PyErr {
    match err {
        VectorEnvError::Build(e) => map_env_err(py, e),
        VectorEnvError::SubEnv { index, source } => {
            Failure::Env(source).into_pyerr(py, &format!("sub-environment {index}: "))
        }
        VectorEnvError::Panicked { index, message } => {
            Failure::Panic(message).into_pyerr(py, &format!("sub-environment {index}: "))
        }
        VectorEnvError::ResetNeeded { .. } => raise(reset_needed(py), err.to_string()),
        VectorEnvError::ActionsShape { .. } => raise(invalid_action(py), err.to_string()),
        _ => raise(config_error(py), err.to_string()),
    }
}

/// Why a call into an environment failed, without touching Python (it is built on Rust threads
/// with the GIL released and turned into a `PyErr` afterwards by [`Failure::into_pyerr`]).
#[derive(Debug)]
pub enum Failure {
    /// The environment returned an error.
    Env(EnvError),
    /// The environment panicked; the panic's message.
    Panic(String),
}

impl Failure {
    /// The Python exception, with `context` (e.g. `sub-environment 3: `) before the message.
    pub fn into_pyerr(self, py: Python<'_>, context: &str) -> PyErr {
        match self {
            Self::Env(err) => {
                let mapped = map_env_err(py, err);
                if context.is_empty() {
                    mapped
                } else {
                    let class = mapped.get_type(py);
                    raise(&class, format!("{context}{}", mapped.value(py)))
                }
            }
            Self::Panic(message) => raise(
                internal_error(py),
                format!(
                    "{context}internal error (a Rust panic): {message}; reset the environment \
                     before using it again, and please report this"
                ),
            ),
        }
    }
}

impl From<EnvError> for Failure {
    fn from(err: EnvError) -> Self {
        Self::Env(err)
    }
}

/// Runs `f`, turning a panic into [`Failure::Panic`] so that it never unwinds into Python.
pub fn guarded<T>(f: impl FnOnce() -> Result<T, EnvError>) -> Result<T, Failure> {
    catch_panic(f).map_err(Failure::Panic)?.map_err(Failure::Env)
}

/// Runs `f`, returning a panic's message instead of unwinding.
pub fn catch_panic<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|payload| panic_message(payload.as_ref()))
}
