//! `NativeEnv`: one Rust environment, driven from Python with the GIL released.

use bottlegym_env::StreamState;
use bottlegym_env::render::{Renderer, SceneLog};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::config::merge_routed_layers;
use crate::conv::{float_array, observation_f32, vector};
use crate::envs::{DynEnv, EnvKind, kind};
use crate::errors::{Failure, config_error, guarded, map_env_err, raise};
use crate::info::to_dict;
use crate::render;
use crate::spaces::spaces;

/// Builds environment `name` from configuration layers over preset `preset`, with the GIL
/// released.
pub fn build_env(
    py: Python<'_>,
    name: &str,
    layers: Option<&Bound<'_, PyAny>>,
    preset: Option<&str>,
) -> PyResult<(EnvKind, String, Box<dyn DynEnv>)> {
    let (kind, toml) = env_config(py, name, layers, preset)?;
    let env = py
        .detach(|| guarded(|| (kind.build)(&toml)))
        .map_err(|f| f.into_pyerr(py, ""))?;
    Ok((kind, toml, env))
}

/// A stream state as pickle carries it: `(base, next_index, episode_running)`.
pub type PickledStream = (u64, u64, bool);

/// What `__reduce__` returns for pickle: the class, its construction arguments and the state
/// `__setstate__` takes.
pub type Reduced<'py, Args, State> = PyResult<(Bound<'py, pyo3::types::PyType>, Args, State)>;

/// [`StreamState`] to pickle's tuple and back.
pub fn pickled(state: StreamState) -> PickledStream {
    (state.base, state.next_index, state.episode_running)
}

/// The stream state of a pickled tuple.
pub fn unpickled((base, next_index, episode_running): PickledStream) -> StreamState {
    StreamState {
        base,
        next_index,
        episode_running,
    }
}

/// Environment `name`'s kind and its configuration from layers over preset `preset`, as TOML
/// (not yet validated: building the environment does that).
pub fn env_config(
    py: Python<'_>,
    name: &str,
    layers: Option<&Bound<'_, PyAny>>,
    preset: Option<&str>,
) -> PyResult<(EnvKind, String)> {
    let kind = kind(name).ok_or_else(|| unknown_env(py, name))?;
    let base =
        (kind.preset_toml)(crate::config::preset(py, preset)?).map_err(|e| Failure::Env(e).into_pyerr(py, ""))?;
    Ok((kind, merge_routed_layers(py, &base, layers, kind.route_layer)?))
}

/// The error for an environment name the bindings do not know.
pub fn unknown_env(py: Python<'_>, name: &str) -> PyErr {
    let known: Vec<&str> = crate::envs::ENVS.iter().map(|k| k.name).collect();
    raise(
        config_error(py),
        format!(
            "unknown environment {name:?}: the native environments are {}",
            known.join(", ")
        ),
    )
}

/// `(observation, reward, terminated, truncated, info)`.
type StepTuple<'py> = (Bound<'py, PyArray1<f32>>, f64, bool, bool, Bound<'py, PyDict>);

/// One native environment. The Python classes in `bottlegym.envs` wrap it in the gymnasium API;
/// use those.
///
/// Actions are normalized: each component in [-1, 1], mapped linearly onto the physical range of
/// the component (the action's `BoxBounds` in `spaces`, SI units).
#[pyclass(module = "bottlegym._bottlegym")]
pub struct NativeEnv {
    name: String,
    /// The merged configuration it was built from, and the preset: what a pickled copy is
    /// built from.
    config: String,
    preset: Option<String>,
    /// Out-of-box actions are clipped to the box (and `info["action_clipped"]` says so) rather
    /// than refused: `strict_actions=False`, the Python classes' default.
    clip: bool,
    inner: Box<dyn DynEnv>,
    /// `crate::spaces::spaces`, made once: an environment's spaces are fixed when it is built.
    spaces: Py<PyTuple>,
    renderer: Option<Renderer>,
}

#[pymethods]
impl NativeEnv {
    /// Builds environment `name` (see `env_names()`) from configuration layers: dicts or TOML
    /// strings, later ones overriding earlier ones, merged over the complete configuration of
    /// `preset` (`"v0"`, `"paper"` or `"robot"`; `None`: `"paper"`), validated by the environment.
    /// `clip_actions` clips a normalized action outside [-1, 1] to the box (`info["action_clipped"]`
    /// says it was); without it such an action raises `InvalidAction`. NaN, infinite components
    /// and wrong shapes raise either way.
    #[new]
    #[pyo3(signature = (name, config = None, preset = None, clip_actions = true))]
    fn new(
        py: Python<'_>,
        name: &str,
        config: Option<&Bound<'_, PyAny>>,
        preset: Option<&str>,
        clip_actions: bool,
    ) -> PyResult<Self> {
        let (kind, config, inner) = build_env(py, name, config, preset)?;
        Ok(Self {
            name: kind.name.to_owned(),
            config,
            preset: preset.map(str::to_owned),
            clip: clip_actions,
            spaces: spaces(py, inner.action_space(), inner.observation_space())?,
            inner,
            renderer: None,
        })
    }

    /// Pickling: the class, its construction arguments (the configuration it was built from, as
    /// one TOML layer, and the preset) and where its random stream stands, so that a copy draws
    /// the same episodes next (a one-step environment's running episode runs again; a control
    /// environment comes back needing a reset, see `bottlegym_env::Resumable`). Rendering is
    /// not part of it (the Python classes turn it back on).
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> Reduced<'py, (String, Vec<String>, Option<String>, bool), PickledStream> {
        let this = slf.borrow();
        Ok((
            slf.get_type(),
            (
                this.name.clone(),
                vec![this.config.clone()],
                this.preset.clone(),
                this.clip,
            ),
            pickled(this.inner.stream_state()),
        ))
    }

    /// Unpickling: moves the random stream to where the pickled environment's stood.
    fn __setstate__(&mut self, py: Python<'_>, state: PickledStream) -> PyResult<()> {
        let inner = &mut self.inner;
        py.detach(|| guarded(|| inner.restore_stream(unpickled(state))))
            .map_err(|f| f.into_pyerr(py, ""))?;
        Ok(())
    }

    /// Turns rendering on with the settings of `options` (a dict or TOML string of
    /// `bottlegym_env::render::RenderConfig`'s fields, `None`: the defaults; validated, errors
    /// name the field) and returns the frame rate shown: a one-step environment's recorded
    /// frames per simulated second, a control environment's control rate.
    #[pyo3(signature = (options = None))]
    fn enable_render(&mut self, py: Python<'_>, options: Option<&Bound<'_, PyAny>>) -> PyResult<f64> {
        let renderer = render::renderer(py, options)?;
        let fps = render::start(py, self.inner.scene_mut(), &renderer)?;
        self.renderer = Some(renderer);
        Ok(fps)
    }

    /// The frames to show now, rendered: `kind` is `"rgb"` (`uint8`, `(height, width, 3)`),
    /// `"depth"` (`float32` metres along the optical axis, `(height, width)`, the far plane
    /// where nothing is) or `"roles"` (`uint8`, `(height, width)`: 0 none, 1 table, 2 crate, 3
    /// bottle, 4 gripper, 5 hand, 6 arm); `last` keeps only the last frame. A one-step
    /// environment shows its executed episode (after a reset, the scene waiting for the
    /// action), a control environment its current state.
    #[pyo3(signature = (kind = "rgb", last = true))]
    fn render<'py>(&mut self, py: Python<'py>, kind: &str, last: bool) -> PyResult<Vec<Bound<'py, PyAny>>> {
        render::check_kind(py, kind)?;
        let renderer = self.renderer.as_mut().ok_or_else(|| render::off(py))?;
        let frames = render::frames(py, renderer, &[self.inner.scene()], last)?;
        frames
            .into_iter()
            .flatten()
            .map(|f| render::array(py, f, kind))
            .collect()
    }

    /// The environment's name, e.g. `PegInHole`.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The whole configuration in force, as TOML.
    #[getter]
    fn config_toml(&self, py: Python<'_>) -> PyResult<String> {
        self.inner.config_toml().map_err(|e| Failure::Env(e).into_pyerr(py, ""))
    }

    /// The physical action and observation boxes behind the normalized spaces, as
    /// `(action, observation)`.
    #[getter]
    fn spaces(&self, py: Python<'_>) -> Py<PyTuple> {
        self.spaces.clone_ref(py)
    }

    /// Starts an episode: `seed` reseeds the environment, `None` moves on to the next episode of
    /// the current seed. Returns the observation (`float32`) and the reset info.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let inner = &mut self.inner;
        let (observation, info) = py
            .detach(|| guarded(|| inner.reset(seed)))
            .map_err(|f| f.into_pyerr(py, ""))?;
        Ok((observation_f32(py, &observation), to_dict(py, &info)?))
    }

    /// Executes a normalized action (a float32 or float64 array of the action's shape). Returns
    /// `(observation, reward, terminated, truncated, info)`.
    fn step<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<StepTuple<'py>> {
        let (physical, clipped) = self.physical(py, action, self.clip)?;
        let inner = &mut self.inner;
        let mut out = py
            .detach(|| guarded(|| inner.step(&physical)))
            .map_err(|f| f.into_pyerr(py, ""))?;
        out.info.bool("action_clipped", clipped);
        Ok((
            observation_f32(py, &out.observation),
            out.reward,
            out.terminated,
            out.truncated,
            to_dict(py, &out.info)?,
        ))
    }

    /// The physical action (SI units, `float64`) that a normalized action maps to.
    fn to_physical<'py>(&self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vector(py, self.physical(py, action, false)?.0))
    }

    /// The normalized action (`float64`, each component in [-1, 1]) of a physical one.
    fn to_normalized<'py>(&self, py: Python<'py>, physical: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let space = self.inner.action_space();
        let values = float_array(physical, &[space.dim()], "physical action", &space.names)?;
        Ok(vector(
            py,
            space.to_normalized(&values).map_err(|e| map_env_err(py, e))?,
        ))
    }

    /// The names of `info["privileged"]`'s components (control environments; empty for the
    /// one-step ones).
    #[getter]
    fn privileged_names(&self) -> Vec<&'static str> {
        self.inner.privileged_names()
    }

    /// The normalized actions (`float64`, shape `(steps, 6)`) with which the paper's primitive,
    /// with the physical one-step action `params` (SI units), executes the current episode from
    /// its start (control environments only, right after a reset).
    fn primitive_actions<'py>(
        &self,
        py: Python<'py>,
        params: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let params = float_array(params, &[params.len()?], "params", &[])?;
        let actions = self.inner.primitive_actions(&params).map_err(|e| map_env_err(py, e))?;
        let space = self.inner.action_space();
        let mut rows = Vec::with_capacity(actions.len());
        for a in &actions {
            rows.push(space.to_normalized(a).map_err(|e| map_env_err(py, e))?);
        }
        numpy::PyArray2::from_vec2(py, &rows).map_err(|e| raise(crate::errors::internal_error(py), e.to_string()))
    }

    /// Records a one-step episode's snapshots at `fps` frames per simulated second (`None`:
    /// stop); returns the rate recorded. Rendering sets it itself (`enable_render`).
    #[pyo3(signature = (fps))]
    fn set_frame_rate(&mut self, py: Python<'_>, fps: Option<f64>) -> PyResult<Option<f64>> {
        self.inner
            .scene_mut()
            .set_frame_rate(fps)
            .map_err(|e| map_env_err(py, e))
    }

    /// What the environment shows now as plain data for 3D loggers
    /// (`bottlegym_env::render::SceneLog`): `{"meshes": {key: (vertices (n, 3) float32,
    /// triangles (m, 3) uint32)}, "frames": [{"t_s", "shapes": [(role, index, key, pose7)],
    /// "contacts": [(role, role, point, normal, force_n)], "commanded": pose7 or None}]}`, poses
    /// as `[x, y, z, qx, qy, qz, qw]`.
    fn scene_log<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let inner = &self.inner;
        let log = py
            .detach(|| guarded(|| Ok(SceneLog::of(&inner.scene().frames()))))
            .map_err(|f| f.into_pyerr(py, ""))?;
        let meshes = PyDict::new(py);
        for (key, m) in &log.meshes {
            let v: Vec<f32> = m.vertices.iter().flatten().copied().collect();
            let t: Vec<u32> = m.triangles.iter().flatten().copied().collect();
            let v = PyArray1::from_vec(py, v).reshape([m.vertices.len(), 3])?;
            let t = PyArray1::from_vec(py, t).reshape([m.triangles.len(), 3])?;
            meshes.set_item(key, (v, t))?;
        }
        let frames = pyo3::types::PyList::empty(py);
        for f in &log.frames {
            let d = PyDict::new(py);
            d.set_item("t_s", f.t_s)?;
            let shapes: Vec<_> = f
                .shapes
                .iter()
                .map(|s| (s.role, s.index, s.mesh, s.pose.to_vec()))
                .collect();
            d.set_item("shapes", shapes)?;
            let contacts: Vec<_> = f
                .contacts
                .iter()
                .map(|c| (c.between.0, c.between.1, c.point.to_vec(), c.normal.to_vec(), c.force_n))
                .collect();
            d.set_item("contacts", contacts)?;
            d.set_item("commanded", f.commanded.map(|p| p.to_vec()))?;
            frames.append(d)?;
        }
        let out = PyDict::new(py);
        out.set_item("meshes", meshes)?;
        out.set_item("frames", frames)?;
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!("NativeEnv({:?})", self.name)
    }
}

impl NativeEnv {
    /// The physical action that the normalized `action` maps to, clipped to the box first when
    /// `clip` is on, and whether it was.
    fn physical(&self, py: Python<'_>, action: &Bound<'_, PyAny>, clip: bool) -> PyResult<(Vec<f64>, bool)> {
        let space = self.inner.action_space();
        let normalized = float_array(action, &[space.dim()], "action", &space.names)?;
        let (normalized, clipped) = if clip {
            space.clip_normalized(&normalized)
        } else {
            (normalized, false)
        };
        let physical = space.to_physical(&normalized).map_err(|e| map_env_err(py, e))?;
        Ok((physical, clipped))
    }
}
