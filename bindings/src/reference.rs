//! The configuration reference of the documentation site (`docs/hooks.py` renders it).

use pyo3::prelude::*;

use crate::errors::map_env_err;

/// Every field of the Peg-in-Hole, Pick-Up, `[control]` and `render_options` configurations, as
/// one TOML document (`bottlegym_env::config_reference`): path, type, unit, provenance tags, doc
/// comment, what `validate()` accepts and the value in every preset.
#[pyfunction]
pub fn config_reference(py: Python<'_>) -> PyResult<String> {
    bottlegym_env::config_reference::config_reference()
        .and_then(|reference| reference.to_toml_string())
        .map_err(|e| map_env_err(py, e))
}
