//! `NativeVectorEnv`: `bottlegym_env::vector_env::VectorEnv` from Python.
//!
//! The vector environment (threads, autoreset modes, seeding, final observations) is
//! `bottlegym-env`'s; this module converts its arguments and results (numpy arrays, gymnasium's
//! vector-info layout) and runs each call with the GIL released and a panic guard.

use bottlegym_env::record::Record;
use bottlegym_env::vector_env::{AutoresetMode, Seeds, SubInfo, VectorEnv, VectorEnvError};
use numpy::{PyArray1, PyArray2, PyArrayDescrMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt, PyList, PyTuple};

use crate::conv::{cast_or, float_array, matrix, shape_text, type_name, vector};
use crate::env::{PickledStream, Reduced, env_config, pickled, unpickled};
use crate::envs::DynEnv;
use crate::errors::{Failure, catch_panic, config_error, guarded, internal_error, map_env_err, map_vector_err, raise};
use crate::info::{batch_to_dict, object_rows};
use crate::spaces::spaces;

type StepBatch<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyDict>,
);

/// The construction arguments pickle keeps: `(name, num_envs, config layers, num_threads,
/// preset, autoreset_mode, clip_actions)`.
type PickledArgs = (
    String,
    usize,
    Vec<String>,
    Option<usize>,
    Option<String>,
    &'static str,
    bool,
);

/// Every sub-environment's stream, and whether the next step autoresets it.
type PickledStreams = (Vec<PickledStream>, Vec<bool>);

/// N native environments of one kind. `bottlegym.vector` wraps it in gymnasium's `VectorEnv`
/// API; use that.
#[pyclass(module = "bottlegym._bottlegym")]
pub struct NativeVectorEnv {
    name: String,
    /// What it was built from (the merged configuration, the preset, the pool's threads): what a
    /// pickled copy is built from.
    config: String,
    preset: Option<String>,
    num_threads: Option<usize>,
    /// Out-of-box actions are clipped (as `NativeEnv`'s `clip`).
    clip: bool,
    inner: VectorEnv<Box<dyn DynEnv>>,
    /// `crate::spaces::spaces`, made once: an environment's spaces are fixed when it is built.
    spaces: Py<PyTuple>,
    renderer: Option<bottlegym_env::render::Renderer>,
}

#[pymethods]
impl NativeVectorEnv {
    /// Builds `num_envs` copies of environment `name` from configuration layers (as for
    /// `NativeEnv`, over `preset`), autoresetting by `autoreset_mode` (gymnasium's
    /// `AutoresetMode` value: `NextStep`, `SameStep` or `Disabled`). `num_threads` runs them on a
    /// pool of its own with that many threads instead of rayon's global pool (one per core, also
    /// for `0`, as `threads=0` everywhere in bottlegym). `clip_actions` as for `NativeEnv`.
    #[new]
    #[pyo3(signature = (name, num_envs, config = None, num_threads = None, preset = None, autoreset_mode = "NextStep", clip_actions = true))]
    fn new(
        py: Python<'_>,
        name: &str,
        num_envs: usize,
        config: Option<&Bound<'_, PyAny>>,
        num_threads: Option<usize>,
        preset: Option<&str>,
        autoreset_mode: &str,
        clip_actions: bool,
    ) -> PyResult<Self> {
        let mode: AutoresetMode = autoreset_mode.parse().map_err(|e| map_vector_err(py, e))?;
        let num_threads = num_threads.filter(|&n| n > 0);
        let pool = match num_threads {
            None => None,
            Some(n) => {
                Some(bottlegym_agents::pool::thread_pool(n).map_err(|e| raise(internal_error(py), e.to_string()))?)
            }
        };
        let (kind, toml) = env_config(py, name, config, preset)?;
        let build = kind.build;
        let inner = detached(py, || VectorEnv::build(num_envs, mode, pool, || build(&toml)))?;
        Ok(Self {
            name: kind.name.to_owned(),
            config: toml,
            preset: preset.map(str::to_owned),
            num_threads,
            clip: clip_actions,
            spaces: spaces(py, inner.action_space(), inner.observation_space())?,
            inner,
            renderer: None,
        })
    }

    /// Pickling: the class, its construction arguments and where every sub-environment's random
    /// stream stands (with the sub-environments the next step autoresets), so that a copy goes
    /// on as this one would: one-step sub-environments with their running episodes, control
    /// ones needing a reset (see `bottlegym_env::Resumable`). Rendering is not part of it.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> Reduced<'py, PickledArgs, PickledStreams> {
        let this = slf.borrow();
        let (streams, autoreset) = this.inner.stream_states();
        Ok((
            slf.get_type(),
            (
                this.name.clone(),
                this.inner.num_envs(),
                vec![this.config.clone()],
                this.num_threads,
                this.preset.clone(),
                this.inner.mode().as_str(),
                this.clip,
            ),
            (streams.into_iter().map(pickled).collect(), autoreset),
        ))
    }

    /// Unpickling: moves every sub-environment's stream to where the pickled one's stood.
    fn __setstate__(&mut self, py: Python<'_>, state: PickledStreams) -> PyResult<()> {
        let (streams, autoreset) = state;
        let streams: Vec<_> = streams.into_iter().map(unpickled).collect();
        let inner = &mut self.inner;
        py.detach(|| guarded(|| inner.restore_streams(&streams, &autoreset)))
            .map_err(|f| f.into_pyerr(py, ""))?;
        Ok(())
    }

    /// Turns rendering on for every sub-environment (as `NativeEnv.enable_render`); returns
    /// the frame rate shown.
    #[pyo3(signature = (options = None))]
    fn enable_render(&mut self, py: Python<'_>, options: Option<&Bound<'_, PyAny>>) -> PyResult<f64> {
        let renderer = crate::render::renderer(py, options)?;
        let mut fps = renderer.config().fps;
        for env in self.inner.envs_mut() {
            fps = crate::render::start(py, env.scene_mut(), &renderer)?;
        }
        self.renderer = Some(renderer);
        Ok(fps)
    }

    /// Each sub-environment's last frame (as `NativeEnv.render(kind)`), in order.
    #[pyo3(signature = (kind = "rgb"))]
    fn render<'py>(&mut self, py: Python<'py>, kind: &str) -> PyResult<Vec<Bound<'py, PyAny>>> {
        crate::render::check_kind(py, kind)?;
        let renderer = self.renderer.as_mut().ok_or_else(|| crate::render::off(py))?;
        let scenes: Vec<&(dyn bottlegym_env::render::Scene + Sync)> =
            self.inner.envs().iter().map(|e| e.scene()).collect();
        let frames = crate::render::frames(py, renderer, &scenes, true)?;
        frames
            .into_iter()
            .flatten()
            .map(|f| crate::render::array(py, f, kind))
            .collect()
    }

    /// The environments' name, e.g. `PegInHole`.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The number of sub-environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.num_envs()
    }

    /// The autoreset mode, as gymnasium's `AutoresetMode` value.
    #[getter]
    fn autoreset_mode(&self) -> &'static str {
        self.inner.mode().as_str()
    }

    /// The number of threads the sub-environments are stepped on.
    #[getter]
    fn num_threads(&self) -> usize {
        self.inner.num_threads()
    }

    /// The whole configuration in force (the same for every sub-environment), as TOML.
    #[getter]
    fn config_toml(&self, py: Python<'_>) -> PyResult<String> {
        self.inner.envs()[0].config_toml().map_err(|e| map_env_err(py, e))
    }

    /// One sub-environment's physical action and observation boxes, as `(action, observation)`.
    #[getter]
    fn spaces(&self, py: Python<'_>) -> Py<PyTuple> {
        self.spaces.clone_ref(py)
    }

    /// Resets the sub-environments where `mask` (a bool array of shape `(num_envs,)`) is set, all
    /// of them without a mask. `seed`: `None` continues each one's seed; an int `s` reseeds
    /// sub-environment `i` with `s + i`; a list gives each its own seed (or `None`). Returns all
    /// observations (`float32`, `(num_envs, obs_dim)`; the others unchanged) and the reset infos
    /// in gymnasium's vector layout.
    #[pyo3(signature = (seed = None, mask = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<&Bound<'py, PyAny>>,
        mask: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyArray2<f32>>, Bound<'py, PyDict>)> {
        let seeds = seeds(py, seed)?;
        let mask = self.mask(py, mask, "reset_mask")?;
        let inner = &mut self.inner;
        let out = detached(py, || inner.reset(&seeds, mask.as_deref()))?;
        let infos: Vec<Option<&Record>> = out.infos.iter().map(Option::as_ref).collect();
        Ok((self.observations(py, &out.observations), batch_to_dict(py, &infos)?))
    }

    /// Steps every sub-environment with its row of `actions` (normalized, float32 or float64,
    /// shape `(num_envs, act_dim)`), autoresetting by the mode. With `SameStep`, an ended episode's
    /// last observation and info are in `info["final_obs"]` and `info["final_info"]`. Returns
    /// `(observations, rewards, terminated, truncated, info)`.
    fn step<'py>(&mut self, py: Python<'py>, actions: &Bound<'py, PyAny>) -> PyResult<StepBatch<'py>> {
        let n = self.inner.num_envs();
        let space = self.inner.action_space();
        let dim = space.dim();
        let mut normalized = float_array(actions, &[n, dim], "actions", &space.names)?;
        let mut clipped = vec![false; n];
        if self.clip {
            for (row, was) in normalized.chunks_mut(dim).zip(clipped.iter_mut()) {
                let (inside, any) = space.clip_normalized(row);
                row.copy_from_slice(&inside);
                *was = any;
            }
        }
        let inner = &mut self.inner;
        let mut out = detached(py, || inner.step_normalized(&normalized))?;
        // Only a stepped sub-environment executed its action (an autoreset one ignores it); its
        // step info is the row's info, or the final info when the step ended and reset it.
        for ((info, last), &was) in out.infos.iter_mut().zip(out.finals.iter_mut()).zip(&clipped) {
            match (info, last) {
                (_, Some(last)) => {
                    last.info.bool("action_clipped", was);
                }
                (SubInfo::Step(record), None) => {
                    record.bool("action_clipped", was);
                }
                (SubInfo::Reset(_), None) => {}
            }
        }
        let infos: Vec<Option<&Record>> = out.infos.iter().map(|i| Some(i.info())).collect();
        let info = batch_to_dict(py, &infos)?;
        let final_mask: Vec<bool> = out.finals.iter().map(Option::is_some).collect();
        if final_mask.contains(&true) {
            let dim = self.inner.observation_space().dim();
            let mut final_observations = vec![0.0f32; n * dim];
            for (row, last) in final_observations.chunks_mut(dim).zip(&out.finals) {
                if let Some(last) = last {
                    row.iter_mut().zip(&last.observation).for_each(|(d, &s)| *d = s as f32);
                }
            }
            let final_infos: Vec<Option<&Record>> = out.finals.iter().map(|f| f.as_ref().map(|f| &f.info)).collect();
            info.set_item("final_obs", object_rows(py, &final_observations, dim, &final_mask))?;
            info.set_item("_final_obs", vector(py, final_mask.clone()))?;
            info.set_item("final_info", batch_to_dict(py, &final_infos)?)?;
            info.set_item("_final_info", vector(py, final_mask))?;
        }
        Ok((
            self.observations(py, &out.observations),
            vector(py, out.rewards),
            vector(py, out.terminated),
            vector(py, out.truncated),
            info,
        ))
    }

    fn __repr__(&self) -> String {
        format!("NativeVectorEnv({:?}, num_envs={})", self.name, self.inner.num_envs())
    }
}

/// Runs `f` with the GIL released; a panic becomes `InternalError`, an error its exception.
fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> Result<T, VectorEnvError> + Send) -> PyResult<T> {
    py.detach(|| catch_panic(f))
        .map_err(|message| Failure::Panic(message).into_pyerr(py, ""))?
        .map_err(|e| map_vector_err(py, e))
}

/// `None`, a base seed or a list of one seed (or `None`) per sub-environment.
fn seeds(py: Python<'_>, seed: Option<&Bound<'_, PyAny>>) -> PyResult<Seeds> {
    let seed_error = |what: String| raise(config_error(py), what);
    match seed {
        None => Ok(Seeds::Continue),
        Some(s) if s.is_none() => Ok(Seeds::Continue),
        Some(s) if s.is_instance_of::<PyInt>() && !s.is_instance_of::<PyBool>() => s
            .extract()
            .map(Seeds::Base)
            .map_err(|_| seed_error(format!("seed must be an integer in [0, 2**64), got {s}"))),
        Some(s) if s.is_instance_of::<PyList>() || s.is_instance_of::<PyTuple>() => {
            let items: Vec<Bound<'_, PyAny>> = s.try_iter()?.collect::<PyResult<_>>()?;
            let repr = |item: &Bound<'_, PyAny>| item.repr().map(|r| r.to_string()).unwrap_or_default();
            items
                .iter()
                .enumerate()
                .map(|(i, item)| {
                    if item.is_none() {
                        Ok(None)
                    } else if item.is_instance_of::<PyBool>() {
                        Err(seed_error(format!(
                            "seed[{i}] must be None or an integer, got bool {}",
                            repr(item)
                        )))
                    } else {
                        item.extract::<u64>().map(Some).map_err(|_| {
                            seed_error(format!(
                                "seed[{i}] must be None or an integer in [0, 2**64), got {}",
                                repr(item)
                            ))
                        })
                    }
                })
                .collect::<PyResult<_>>()
                .map(Seeds::Each)
        }
        Some(s) => Err(seed_error(format!(
            "seed must be None, an int or a list of one per sub-environment, got {}",
            type_name(s)
        ))),
    }
}

impl NativeVectorEnv {
    /// Row-major observations as a `float32` `(num_envs, obs_dim)` array (the observation
    /// space's dtype).
    fn observations<'py>(&self, py: Python<'py>, values: &[f64]) -> Bound<'py, PyArray2<f32>> {
        let dim = self.inner.observation_space().dim();
        let values = values.iter().map(|&v| v as f32).collect();
        matrix(py, values, self.inner.num_envs(), dim)
    }

    /// A bool mask of shape `(num_envs,)`, as gymnasium's `reset_mask`.
    fn mask(&self, py: Python<'_>, mask: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Option<Vec<bool>>> {
        let Some(mask) = mask.filter(|m| !m.is_none()) else {
            return Ok(None);
        };
        let n = self.inner.num_envs();
        let array = cast_or::<PyUntypedArray>(
            mask,
            &py.get_type::<pyo3::exceptions::PyTypeError>(),
            format_args!("{what} must be a numpy bool array"),
        )?;
        if array.dtype().kind() != b'b' {
            return Err(PyErr::new::<pyo3::exceptions::PyTypeError, _>(format!(
                "{what} must have dtype bool, got {}",
                array.dtype().str()?
            )));
        }
        if array.shape() != [n] {
            return Err(raise(
                config_error(py),
                format!("{what} must have shape ({n},), got shape {}", shape_text(array.shape())),
            ));
        }
        let values: Vec<bool> = array.call_method0("tolist")?.extract()?;
        Ok(Some(values))
    }
}
