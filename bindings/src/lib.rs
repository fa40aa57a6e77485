//! Python bindings of bottlegym: the native module `bottlegym._bottlegym`.
//!
//! The logic lives in `bottlegym-env` and `bottlegym-agents`; this crate only converts.

use pyo3::prelude::*;

/// The native module behind the `bottlegym` Python package.
#[pymodule]
mod _bottlegym {
    #[allow(non_upper_case_globals)]
    #[pymodule_export]
    const __version__: &str = env!("CARGO_PKG_VERSION");
}
