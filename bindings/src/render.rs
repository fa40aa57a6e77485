//! Rendering for Python: the settings from a dict or TOML, frames as numpy arrays.

use bottlegym_env::render::{Frame, RenderConfig, Renderer, Scene};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;

use crate::errors::{config_error, guarded, map_env_err, raise};

/// The renderer of `options` (a dict or TOML string of `RenderConfig`'s fields, `None`: the
/// defaults; validated, errors name the field).
pub fn renderer(py: Python<'_>, options: Option<&Bound<'_, PyAny>>) -> PyResult<Renderer> {
    let layers = options.map(|o| pyo3::types::PyList::new(py, [o])).transpose()?;
    let toml = crate::config::merge_layers(py, "", layers.as_ref().map(|l| l.as_any()))?;
    let config = RenderConfig::from_toml_str(&toml).map_err(|e| map_env_err(py, e))?;
    Renderer::new(config).map_err(|e| map_env_err(py, e))
}

/// Sets `scene`'s frame rate to the renderer's and returns the rate it shows.
pub fn start(py: Python<'_>, scene: &mut dyn Scene, renderer: &Renderer) -> PyResult<f64> {
    let fps = renderer.config().fps;
    Ok(scene
        .set_frame_rate(Some(fps))
        .map_err(|e| map_env_err(py, e))?
        .unwrap_or(fps))
}

/// Checks a frame kind: `"rgb"`, `"depth"` or `"roles"`.
pub fn check_kind(py: Python<'_>, kind: &str) -> PyResult<()> {
    if matches!(kind, "rgb" | "depth" | "roles") {
        Ok(())
    } else {
        Err(raise(
            config_error(py),
            format!("render kind {kind:?}: must be \"rgb\", \"depth\" or \"roles\""),
        ))
    }
}

/// The error for rendering an environment built without a render mode.
pub fn off(py: Python<'_>) -> PyErr {
    raise(
        config_error(py),
        "rendering is off: build the environment with a render_mode".to_owned(),
    )
}

/// The frames each of `scenes` shows (only its last with `last`), rendered with the GIL
/// released, one list per scene.
pub fn frames(
    py: Python<'_>,
    renderer: &mut Renderer,
    scenes: &[&(dyn Scene + Sync)],
    last: bool,
) -> PyResult<Vec<Vec<Frame>>> {
    py.detach(|| {
        guarded(|| {
            Ok(scenes
                .iter()
                .map(|scene| {
                    let mut shots = scene.frames();
                    if last {
                        shots.drain(..shots.len().saturating_sub(1));
                    }
                    let target = scene.view_target();
                    shots.iter().map(|s| renderer.render(s, &target)).collect()
                })
                .collect())
        })
    })
    .map_err(|f| f.into_pyerr(py, ""))
}

/// One rendered image as a numpy array of `kind` (checked by [`check_kind`]).
pub fn array<'py>(py: Python<'py>, frame: Frame, kind: &str) -> PyResult<Bound<'py, PyAny>> {
    let (h, w) = (frame.height() as usize, frame.width() as usize);
    let (rgb, depth, roles) = frame.into_parts();
    Ok(match kind {
        "rgb" => PyArray1::from_vec(py, rgb).reshape([h, w, 3])?.into_any(),
        "depth" => PyArray1::from_vec(py, depth).reshape([h, w])?.into_any(),
        _ => PyArray1::from_vec(py, roles).reshape([h, w])?.into_any(),
    })
}
