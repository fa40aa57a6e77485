//! `NativeVectorEnv`: N Rust environments stepped on Rust threads with the GIL released.
//!
//! One call runs one operation per sub-environment (reset, step, step-then-reset-if-done, or
//! nothing) in parallel with rayon and returns whole numpy arrays. Which operation each
//! sub-environment gets (the autoreset policy) is decided by the Python class
//! (`bottlegym.vector`), which passes masks; this module only dispatches, threads and converts.
//! Sub-environment `i` of a reset with base seed `s` is reseeded with
//! `bottlegym_env::rng::derive_seed(s, i)`, so it equals a single environment reset with that seed.

use bottlegym_env::rng::derive_seed;
use numpy::{PyArray1, PyArray2, PyArrayDescrMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt, PyList, PyTuple};
use rayon::prelude::*;

use crate::conv::{float_array, matrix, shape_text, to_physical, type_name, vector};
use crate::env::build_env;
use crate::envs::{DynEnv, StepOut};
use crate::errors::{Failure, config_error, guarded, raise, reset_needed};
use bottlegym_env::record::Record;

use crate::info::{batch_to_dict, object_rows};

/// What one sub-environment does in a call.
enum Op {
    /// Nothing (its previous observation is returned again).
    Idle,
    /// Reset, with this seed or continuing the current one.
    Reset(Option<u64>),
    /// Step with this physical action.
    Step(Vec<f64>),
    /// Step with this physical action, then reset (continuing the seed) if the episode ended.
    StepThenReset(Vec<f64>),
}

/// What one sub-environment did.
enum Done {
    Idle,
    Reset(Vec<f64>, Record),
    Stepped(StepOut),
    SteppedThenReset(StepOut, Vec<f64>, Record),
}

fn run_op(env: &mut Box<dyn DynEnv>, op: Op) -> Result<Done, Failure> {
    guarded(|| match op {
        Op::Idle => Ok(Done::Idle),
        Op::Reset(seed) => {
            let (obs, info) = env.reset(seed)?;
            Ok(Done::Reset(obs, info))
        }
        Op::Step(action) => Ok(Done::Stepped(env.step(&action)?)),
        Op::StepThenReset(action) => {
            let out = env.step(&action)?;
            if out.terminated || out.truncated {
                let (obs, info) = env.reset(None)?;
                Ok(Done::SteppedThenReset(out, obs, info))
            } else {
                Ok(Done::Stepped(out))
            }
        }
    })
}

type StepBatch<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyDict>,
);

/// N native environments of one kind. `bottlegym.vector` wraps it in gymnasium's `VectorEnv`
/// API; use that.
#[pyclass(module = "bottlegym._bottlegym")]
pub struct NativeVectorEnv {
    name: String,
    envs: Vec<Box<dyn DynEnv>>,
    pool: Option<rayon::ThreadPool>,
    /// The last observation of every sub-environment, row-major.
    observations: Vec<f32>,
    /// Sub-environments without a running episode.
    needs_reset: Vec<bool>,
}

#[pymethods]
impl NativeVectorEnv {
    /// Builds `num_envs` copies of environment `name` from configuration layers (as for
    /// `NativeEnv`, over `preset`). `num_threads` runs them on a pool of its own with that many
    /// threads instead of rayon's global pool (one thread per core).
    #[new]
    #[pyo3(signature = (name, num_envs, config = None, num_threads = None, preset = None))]
    fn new(
        py: Python<'_>,
        name: &str,
        num_envs: usize,
        config: Option<&Bound<'_, PyAny>>,
        num_threads: Option<usize>,
        preset: Option<&str>,
    ) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(raise(config_error(py), "num_envs must be at least 1, got 0"));
        }
        let pool = match num_threads {
            None => None,
            Some(0) => {
                return Err(raise(
                    config_error(py),
                    "num_threads must be at least 1 (or None for one thread per core), got 0",
                ));
            }
            Some(n) => Some(rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(|e| {
                raise(
                    crate::errors::internal_error(py),
                    format!("could not start {n} threads: {e}"),
                )
            })?),
        };
        let (kind, first) = build_env(py, name, config, preset)?;
        let toml = first.config_toml().map_err(|e| Failure::Env(e).into_pyerr(py, ""))?;
        let build = kind.build;
        // The others from the first one's complete configuration, in parallel.
        let rest: Result<Vec<Box<dyn DynEnv>>, Failure> = py.detach(|| {
            let work = || {
                (1..num_envs)
                    .into_par_iter()
                    .map(|_| guarded(|| build(&toml)))
                    .collect()
            };
            match &pool {
                Some(p) => p.install(work),
                None => work(),
            }
        });
        let mut envs = vec![first];
        envs.extend(rest.map_err(|f| f.into_pyerr(py, ""))?);
        let dim = envs[0].observation_space().dim();
        Ok(Self {
            name: kind.name.to_owned(),
            envs,
            pool,
            observations: vec![0.0; num_envs * dim],
            needs_reset: vec![true; num_envs],
        })
    }

    /// The environments' name, e.g. `PegInHole`.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The number of sub-environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// The number of threads the sub-environments are stepped on.
    #[getter]
    fn num_threads(&self) -> usize {
        self.pool
            .as_ref()
            .map_or_else(rayon::current_num_threads, rayon::ThreadPool::current_num_threads)
    }

    /// The whole configuration in force (the same for every sub-environment), as TOML.
    #[getter]
    fn config_toml(&self, py: Python<'_>) -> PyResult<String> {
        self.envs[0]
            .config_toml()
            .map_err(|e| Failure::Env(e).into_pyerr(py, ""))
    }

    /// The names of the action's components, with their units.
    #[getter]
    fn action_names(&self) -> Vec<&'static str> {
        self.envs[0].action_space().names.clone()
    }

    /// The physical lower bounds of one sub-environment's action (SI units).
    #[getter]
    fn action_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.envs[0].action_space().low.clone())
    }

    /// The physical upper bounds of one sub-environment's action (SI units).
    #[getter]
    fn action_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.envs[0].action_space().high.clone())
    }

    /// The names of the observation's components, with their units.
    #[getter]
    fn observation_names(&self) -> Vec<&'static str> {
        self.envs[0].observation_space().names.clone()
    }

    /// One sub-environment's observation lower bounds.
    #[getter]
    fn observation_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.envs[0].observation_space().low.clone())
    }

    /// One sub-environment's observation upper bounds.
    #[getter]
    fn observation_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.envs[0].observation_space().high.clone())
    }

    /// Resets the sub-environments where `mask` (a bool array of shape `(num_envs,)`) is set, all
    /// of them without a mask. `seed`: `None` continues each one's seed; an int `s` reseeds
    /// sub-environment `i` with `derive_seed(s, i)`; a list gives each its own seed (or `None`).
    /// Returns all observations (`float32`, `(num_envs, obs_dim)`; the others unchanged) and the
    /// reset infos in gymnasium's vector layout.
    #[pyo3(signature = (seed = None, mask = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<&Bound<'py, PyAny>>,
        mask: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyArray2<f32>>, Bound<'py, PyDict>)> {
        let n = self.envs.len();
        let seeds = self.seeds(py, seed)?;
        let mask = self.mask(py, mask, "reset_mask")?.unwrap_or_else(|| vec![true; n]);
        let ops = (0..n)
            .map(|i| if mask[i] { Op::Reset(seeds[i]) } else { Op::Idle })
            .collect();
        let done = self.run(py, ops)?;
        let mut infos: Vec<Option<&Record>> = vec![None; n];
        for (i, d) in done.iter().enumerate() {
            if let Done::Reset(obs, info) = d {
                self.set_observation(i, obs);
                self.needs_reset[i] = false;
                infos[i] = Some(info);
            }
        }
        let dim = self.obs_dim();
        Ok((
            matrix(py, self.observations.clone(), n, dim),
            batch_to_dict(py, &infos)?,
        ))
    }

    /// Steps every sub-environment with its row of `actions` (normalized, float32 or float64,
    /// shape `(num_envs, act_dim)`), except where `reset_mask` is set: those are reset instead
    /// (continuing their seed) with reward 0 and their row of `actions` ignored. With
    /// `reset_done`, a sub-environment whose episode ends is reset in the same call: its
    /// observation and info are the new episode's, the last step's are in `info["final_obs"]` and
    /// `info["final_info"]`. Returns `(observations, rewards, terminated, truncated, info)`.
    #[pyo3(signature = (actions, reset_mask = None, reset_done = false))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        reset_mask: Option<&Bound<'py, PyAny>>,
        reset_done: bool,
    ) -> PyResult<StepBatch<'py>> {
        let n = self.envs.len();
        let space = self.envs[0].action_space().clone();
        let dim = space.dim();
        let normalized = float_array(actions, &[n, dim], "actions", &space.names)?;
        let reset_mask = self
            .mask(py, reset_mask, "reset_mask")?
            .unwrap_or_else(|| vec![false; n]);
        let mut ops = Vec::with_capacity(n);
        let mut stale = Vec::new();
        for i in 0..n {
            if reset_mask[i] {
                ops.push(Op::Reset(None));
                continue;
            }
            if self.needs_reset[i] {
                stale.push(i);
            }
            let row = &normalized[i * dim..(i + 1) * dim];
            let physical = to_physical(py, &space, row, |j| format!("actions[{i}, {j}]"))?;
            ops.push(if reset_done {
                Op::StepThenReset(physical)
            } else {
                Op::Step(physical)
            });
        }
        if !stale.is_empty() {
            return Err(raise(
                reset_needed(py),
                format!(
                    "sub-environments {stale:?} have no running episode: call reset() first, or \
                     step with an autoreset mode that resets them"
                ),
            ));
        }
        let done = self.run(py, ops)?;

        let mut rewards = vec![0.0f64; n];
        let mut terminated = vec![false; n];
        let mut truncated = vec![false; n];
        let mut final_mask = vec![false; n];
        let mut final_observations = vec![0.0f32; n * self.obs_dim()];
        let mut infos: Vec<Option<&Record>> = vec![None; n];
        let mut final_infos: Vec<Option<&Record>> = vec![None; n];
        for (i, d) in done.iter().enumerate() {
            match d {
                Done::Idle => {}
                Done::Reset(obs, info) => {
                    self.set_observation(i, obs);
                    self.needs_reset[i] = false;
                    infos[i] = Some(info);
                }
                Done::Stepped(out) => {
                    self.set_observation(i, &out.observation);
                    rewards[i] = out.reward;
                    terminated[i] = out.terminated;
                    truncated[i] = out.truncated;
                    self.needs_reset[i] = out.terminated || out.truncated;
                    infos[i] = Some(&out.info);
                }
                Done::SteppedThenReset(out, obs, info) => {
                    let d = self.obs_dim();
                    for (dst, &src) in final_observations[i * d..(i + 1) * d].iter_mut().zip(&out.observation) {
                        *dst = src as f32;
                    }
                    final_mask[i] = true;
                    final_infos[i] = Some(&out.info);
                    self.set_observation(i, obs);
                    rewards[i] = out.reward;
                    terminated[i] = out.terminated;
                    truncated[i] = out.truncated;
                    self.needs_reset[i] = false;
                    infos[i] = Some(info);
                }
            }
        }
        let info = batch_to_dict(py, &infos)?;
        if final_mask.iter().any(|&m| m) {
            info.set_item(
                "final_obs",
                object_rows(py, &final_observations, self.obs_dim(), &final_mask),
            )?;
            info.set_item("_final_obs", vector(py, final_mask.clone()))?;
            info.set_item("final_info", batch_to_dict(py, &final_infos)?)?;
            info.set_item("_final_info", vector(py, final_mask))?;
        }
        Ok((
            matrix(py, self.observations.clone(), n, self.obs_dim()),
            vector(py, rewards),
            vector(py, terminated),
            vector(py, truncated),
            info,
        ))
    }

    fn __repr__(&self) -> String {
        format!("NativeVectorEnv({:?}, num_envs={})", self.name, self.envs.len())
    }
}

impl NativeVectorEnv {
    fn obs_dim(&self) -> usize {
        self.envs[0].observation_space().dim()
    }

    fn set_observation(&mut self, i: usize, obs: &[f64]) {
        let d = self.obs_dim();
        for (dst, &src) in self.observations[i * d..(i + 1) * d].iter_mut().zip(obs) {
            *dst = src as f32;
        }
    }

    /// Runs one operation per sub-environment on the thread pool, with the GIL released. The
    /// first failure (by index) is raised, naming the sub-environment.
    fn run(&mut self, py: Python<'_>, ops: Vec<Op>) -> PyResult<Vec<Done>> {
        let envs = &mut self.envs;
        let pool = &self.pool;
        let results: Vec<Result<Done, Failure>> = py.detach(|| {
            let work = || envs.par_iter_mut().zip(ops).map(|(env, op)| run_op(env, op)).collect();
            match pool {
                Some(p) => p.install(work),
                None => work(),
            }
        });
        let mut done = Vec::with_capacity(results.len());
        let mut first_error = None;
        for (i, r) in results.into_iter().enumerate() {
            match r {
                Ok(d) => done.push(d),
                Err(f) => {
                    // Whatever happened, this sub-environment needs a new episode.
                    self.needs_reset[i] = true;
                    done.push(Done::Idle);
                    first_error.get_or_insert((i, f));
                }
            }
        }
        match first_error {
            Some((i, f)) => Err(f.into_pyerr(py, &format!("sub-environment {i}: "))),
            None => Ok(done),
        }
    }

    /// One seed per sub-environment from `None`, a base seed or a list.
    fn seeds(&self, py: Python<'_>, seed: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Option<u64>>> {
        let n = self.envs.len();
        let seed_error = |what: String| raise(config_error(py), what);
        match seed {
            None => Ok(vec![None; n]),
            Some(s) if s.is_none() => Ok(vec![None; n]),
            Some(s) if s.is_instance_of::<PyInt>() && !s.is_instance_of::<PyBool>() => {
                let base: u64 = s
                    .extract()
                    .map_err(|_| seed_error(format!("seed must be an integer in [0, 2**64), got {s}")))?;
                Ok((0..n as u64).map(|i| Some(derive_seed(base, i))).collect())
            }
            Some(s) if s.is_instance_of::<PyList>() || s.is_instance_of::<PyTuple>() => {
                let items: Vec<Bound<'_, PyAny>> = s.try_iter()?.collect::<PyResult<_>>()?;
                if items.len() != n {
                    return Err(seed_error(format!(
                        "a list of seeds must have one per sub-environment ({n}), got {}",
                        items.len()
                    )));
                }
                items
                    .iter()
                    .enumerate()
                    .map(|(i, item)| {
                        if item.is_none() {
                            Ok(None)
                        } else if item.is_instance_of::<PyBool>() {
                            Err(seed_error(format!(
                                "seed[{i}] must be None or an integer, got bool {}",
                                item.repr().map(|r| r.to_string()).unwrap_or_default()
                            )))
                        } else {
                            item.extract::<u64>().map(Some).map_err(|_| {
                                seed_error(format!(
                                    "seed[{i}] must be None or an integer in [0, 2**64), got {}",
                                    item.repr().map(|r| r.to_string()).unwrap_or_default()
                                ))
                            })
                        }
                    })
                    .collect()
            }
            Some(s) => Err(seed_error(format!(
                "seed must be None, an int or a list of one per sub-environment, got {}",
                type_name(s)
            ))),
        }
    }

    /// A bool mask of shape `(num_envs,)`, as gymnasium's `reset_mask`.
    fn mask(&self, py: Python<'_>, mask: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Option<Vec<bool>>> {
        let Some(mask) = mask.filter(|m| !m.is_none()) else {
            return Ok(None);
        };
        let n = self.envs.len();
        let array = mask.cast::<PyUntypedArray>().map_err(|_| {
            PyErr::new::<pyo3::exceptions::PyTypeError, _>(format!(
                "{what} must be a numpy bool array, got {}",
                type_name(mask)
            ))
        })?;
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
