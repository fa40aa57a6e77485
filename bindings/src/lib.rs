//! Python bindings of bottlegym: the native module `bottlegym._bottlegym`.
//!
//! The logic lives in `bottlegym-env` and `bottlegym-agents`; this crate only converts (numpy
//! arrays, configuration dicts, info records), releases the GIL around the work and maps errors to
//! Python exceptions. The gymnasium classes
//! are Python, in `python/bottlegym/`.
//!
//! | module | what it holds |
//! |---|---|
//! | [`agents`] | sweeps, the KDE grid search and evaluations (`bottlegym-agents`) |
//! | [`cli`] | the `bottlegym` command line for `python -m bottlegym` |
//! | [`errors`] | the exception classes and the Rust → Python error mapping |
//! | [`conv`] | numpy in and out |
//! | [`config`] | configuration layers (dicts, TOML strings) merged into one TOML document |
//! | [`info`] | info records and their dict / vector-info conversion |
//! | [`envs`] | the environments behind one object-safe interface, one file per environment |
//! | [`spaces`] | `BoxBounds`, the physical spaces of both native environment classes |
//! | [`env`](mod@env) | `NativeEnv` |
//! | [`vector`] | `NativeVectorEnv` (`bottlegym_env::vector_env::VectorEnv`) |

pub mod agents;
pub mod cli;
pub mod config;
pub mod conv;
pub mod env;
pub mod envs;
pub mod errors;
pub mod info;
pub mod marker;
pub mod policies;
pub mod reference;
pub mod render;
pub mod spaces;
pub mod vector;

use pyo3::prelude::*;

/// The seed of run `index` of base seed `base` (splitmix64 of both): episode `index` of an
/// environment seeded `base`, and the episodes of sweeps.
#[pyfunction]
fn derive_seed(base: u64, index: u64) -> u64 {
    bottlegym_env::rng::derive_seed(base, index)
}

/// The reset seeds of the `episodes` episodes of an evaluation with base seed `base`
/// (`bottlegym_agents::evaluate::evaluation_seed`): the one rule of every evaluator.
#[pyfunction]
fn evaluation_seeds(base: u64, episodes: u64) -> Vec<u64> {
    (0..episodes)
        .map(|e| bottlegym_agents::evaluate::evaluation_seed(base, e))
        .collect()
}

/// The seeds of the sub-environments of a vector environment of `num_envs` reset with base seed
/// `base`: `base + i`, as gymnasium's vector environments seed theirs.
#[pyfunction]
fn vector_seeds(py: Python<'_>, base: u64, num_envs: usize) -> PyResult<Vec<u64>> {
    bottlegym_env::vector_env::base_seeds(base, num_envs).map_err(|e| errors::map_vector_err(py, e))
}

/// The names of the native environments, e.g. `PegInHole`.
#[pyfunction]
fn env_names() -> Vec<&'static str> {
    envs::ENVS.iter().map(|k| k.name).collect()
}

/// The gymnasium ids of the registry (`bottlegym_env::registry`), newest version first: each
/// as `(id, environment name, closed loop, pinned preset or None)`.
#[pyfunction]
fn gym_ids() -> Vec<(String, &'static str, bool, Option<&'static str>)> {
    bottlegym_env::registry::gym_ids()
        .map(|g| (g.id, g.env.name, g.env.closed_loop, g.preset.map(|p| p.name())))
        .collect()
}

/// For the tests: panics with `message` inside the boundary that guards every call into an
/// environment (on a rayon thread with the GIL released when `threaded`), which must turn the
/// panic into `InternalError` and leave the interpreter running.
#[pyfunction]
#[pyo3(signature = (message, threaded = false))]
fn _check_panic_guard(py: Python<'_>, message: String, threaded: bool) -> PyResult<()> {
    use rayon::prelude::*;
    let panic = |m: &str| -> Result<(), bottlegym_env::EnvError> { panic!("{m}") };
    let result = if threaded {
        py.detach(|| {
            (0..2)
                .into_par_iter()
                .map(|_| errors::guarded(|| panic(&message)))
                .collect::<Vec<_>>()
                .into_iter()
                .next()
                .expect("two results")
        })
    } else {
        errors::guarded(|| panic(&message))
    };
    result.map_err(|f| f.into_pyerr(py, ""))
}

/// The native module behind the `bottlegym` Python package.
#[pymodule]
mod _bottlegym {
    #[allow(non_upper_case_globals)]
    #[pymodule_export]
    const __version__: &str = env!("CARGO_PKG_VERSION");

    #[pymodule_export]
    use super::{_check_panic_guard, derive_seed, env_names, evaluation_seeds, gym_ids, vector_seeds};

    /// The most sets a chunk of a sweep on a cluster holds (`bottlegym_agents::chunks`).
    #[pymodule_export]
    const MAX_CHUNK: usize = bottlegym_agents::chunks::MAX_CHUNK;

    #[pymodule_export]
    use crate::agents::{
        NativeOnlineKde, chunk_sizes, evaluate, grid_search, paper_facts, run_episodes, sweep_chunk, sweep_pending,
        task_names, task_parameter_names,
    };

    #[pymodule_export]
    use crate::cli::{cli_main, cli_ray_plan};

    #[pymodule_export]
    use crate::config::keyword_layer;

    #[pymodule_export]
    use crate::reference::config_reference;

    #[pymodule_export]
    use crate::marker::{head_camera, marker_readings, render_marker, solve_marker_pose};

    #[pymodule_export]
    use crate::env::NativeEnv;

    #[pymodule_export]
    use crate::spaces::BoxBounds;

    #[pymodule_export]
    use crate::vector::NativeVectorEnv;

    #[pymodule_export]
    use crate::policies::NativeSpiralSearch;

    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        if let Some(msg) = bottlegym_env::cpu::missing_features() {
            return Err(pyo3::exceptions::PyImportError::new_err(msg));
        }
        crate::errors::register(m)
    }
}
