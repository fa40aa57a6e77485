//! The environments the bindings know, behind one object-safe interface.
//!
//! Adding an environment takes three things: a `BindableEnv` impl (its name and how it is built
//! from TOML; here, a line of `one_step.rs` or `control.rs`), `ToRecord` impls for its reset and step
//! infos (in `bottlegym-env`, beside the info types), and a line in [`ENVS`]. Everything else (single and vector environments,
//! conversion, threading, errors) is shared.

mod control;
mod one_step;

use bottlegym_env::{BoxSpace, Env, EnvError, Preset, Resumable, Step, StreamState};

use bottlegym_env::record::{Record, ToRecord};
use bottlegym_env::registry;
use bottlegym_env::render::Scene;

/// What the bindings need of an environment beyond the [`Env`] trait.
pub trait BindableEnv:
    Env<ResetInfo: ToRecord, StepInfo: ToRecord> + Resumable + Scene + Send + Sync + Sized + 'static
{
    /// Builds the environment from a (partial) TOML configuration, validated by the environment.
    fn from_toml(text: &str) -> Result<Self, EnvError>;
    /// The whole configuration in force, as TOML.
    fn config_toml(&self) -> Result<String, EnvError>;
    /// The complete configuration of `preset`, as TOML.
    fn preset_config_toml(preset: Preset) -> Result<String, EnvError>;
    /// A configuration layer (a keyword's, a `config=` dict) as the environment reads it: as
    /// it is, or for the deposit with its shared tables routed to the actions
    /// (`bottlegym_env::deposit::route_shared`). Applied to each layer before they merge.
    fn route_layer(layer: toml::Table) -> Result<toml::Table, EnvError> {
        Ok(layer)
    }
    /// The physical actions of the paper's primitive with one-step action `params` over the
    /// current episode (control environments only).
    fn primitive_actions(&self, params: &[f64]) -> Result<Vec<[f64; 6]>, EnvError> {
        let _ = params;
        Err(not_a_control_env())
    }
    /// The names of `info["privileged"]` (control environments only; empty otherwise).
    fn privileged_names(&self) -> Vec<&'static str> {
        Vec::new()
    }
}

/// The error for a control environment's method called on a one-step environment.
fn not_a_control_env() -> EnvError {
    EnvError::InvalidConfig {
        field: "env".into(),
        value: "a one-step environment".into(),
        expected: format!(
            "the paper's primitive runs in a control environment ({})",
            registry::ENVS
                .iter()
                .filter(|e| e.closed_loop)
                .map(|e| e.name)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// An environment of any kind, as the Python classes drive it.
pub trait DynEnv: Resumable + Send + Sync {
    /// [`Env::reset`] with the info flattened.
    fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f64>, Record), EnvError>;
    /// [`Env::step`] with a physical action and the info flattened.
    fn step(&mut self, action: &[f64]) -> Result<Step<Record>, EnvError>;
    /// The physical action space.
    fn action_space(&self) -> &BoxSpace;
    /// The observation space.
    fn observation_space(&self) -> &BoxSpace;
    /// The configuration in force, as TOML.
    fn config_toml(&self) -> Result<String, EnvError>;
    /// [`BindableEnv::primitive_actions`].
    fn primitive_actions(&self, params: &[f64]) -> Result<Vec<[f64; 6]>, EnvError>;
    /// [`BindableEnv::privileged_names`].
    fn privileged_names(&self) -> Vec<&'static str>;
    /// The environment as something to look at.
    fn scene(&self) -> &(dyn Scene + Sync);
    /// The environment as something to look at, to set its frame rate.
    fn scene_mut(&mut self) -> &mut dyn Scene;
}

impl<E: BindableEnv> DynEnv for E {
    fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f64>, Record), EnvError> {
        let (observation, info) = Env::reset(self, seed)?;
        Ok((observation, info.to_record()))
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<Record>, EnvError> {
        let step = Env::step(self, action)?;
        Ok(Step {
            observation: step.observation,
            reward: step.reward,
            terminated: step.terminated,
            truncated: step.truncated,
            info: step.info.to_record(),
        })
    }

    fn action_space(&self) -> &BoxSpace {
        Env::action_space(self)
    }

    fn observation_space(&self) -> &BoxSpace {
        Env::observation_space(self)
    }

    fn config_toml(&self) -> Result<String, EnvError> {
        BindableEnv::config_toml(self)
    }

    fn primitive_actions(&self, params: &[f64]) -> Result<Vec<[f64; 6]>, EnvError> {
        BindableEnv::primitive_actions(self, params)
    }

    fn privileged_names(&self) -> Vec<&'static str> {
        BindableEnv::privileged_names(self)
    }

    fn scene(&self) -> &(dyn Scene + Sync) {
        self
    }

    fn scene_mut(&mut self) -> &mut dyn Scene {
        self
    }
}

/// The vector environment saves and restores its sub-environments' streams through this.
impl Resumable for Box<dyn DynEnv> {
    fn stream_state(&self) -> StreamState {
        (**self).stream_state()
    }

    fn restore_stream(&mut self, state: StreamState) -> Result<Option<Vec<f64>>, EnvError> {
        (**self).restore_stream(state)
    }
}

/// An environment of any kind is an [`Env`] with flat infos, so that
/// `bottlegym_env::vector_env::VectorEnv` steps it.
impl Env for Box<dyn DynEnv> {
    type ResetInfo = Record;
    type StepInfo = Record;

    fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f64>, Record), EnvError> {
        (**self).reset(seed)
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<Record>, EnvError> {
        (**self).step(action)
    }

    fn action_space(&self) -> &BoxSpace {
        (**self).action_space()
    }

    fn observation_space(&self) -> &BoxSpace {
        (**self).observation_space()
    }
}

/// How the bindings build one kind of environment.
#[derive(Clone, Copy)]
pub struct EnvKind {
    /// The name the Python classes use, e.g. `PegInHole`.
    pub name: &'static str,
    /// Builds the environment from a complete or partial TOML configuration.
    pub build: fn(&str) -> Result<Box<dyn DynEnv>, EnvError>,
    /// The complete configuration of a preset as TOML: the base that overrides are merged into,
    /// so that a partial table (`{"noise": {"hole": {"position_sigma_m": 0.002}}}`) keeps the
    /// preset's values of its other fields.
    pub preset_toml: fn(Preset) -> Result<String, EnvError>,
    /// [`BindableEnv::route_layer`].
    pub route_layer: fn(toml::Table) -> Result<toml::Table, EnvError>,
}

impl EnvKind {
    const fn of<E: BindableEnv>(entry: &'static registry::EnvEntry) -> Self {
        Self {
            name: entry.name,
            build: build::<E>,
            preset_toml: E::preset_config_toml,
            route_layer: E::route_layer,
        }
    }
}

/// Builds environment `E` behind the object-safe interface.
fn build<E: BindableEnv>(toml: &str) -> Result<Box<dyn DynEnv>, EnvError> {
    Ok(Box::new(E::from_toml(toml)?))
}

/// Every environment the bindings can build: each entry of the registry with its Rust type.
pub const ENVS: &[EnvKind] = &[
    EnvKind::of::<bottlegym_env::PegInHole>(&registry::PEG_IN_HOLE),
    EnvKind::of::<bottlegym_env::PickUp>(&registry::PICK_UP),
    EnvKind::of::<bottlegym_env::BottleDeposit>(&registry::BOTTLE_DEPOSIT),
    EnvKind::of::<bottlegym_env::PegInHoleControl>(&registry::PEG_IN_HOLE_CONTROL),
    EnvKind::of::<bottlegym_env::PickUpControl>(&registry::PICK_UP_CONTROL),
    EnvKind::of::<bottlegym_env::BottleDepositControl>(&registry::BOTTLE_DEPOSIT_CONTROL),
];

/// Environment kind `name`, if there is one.
pub fn kind(name: &str) -> Option<EnvKind> {
    ENVS.iter().find(|k| k.name == name).copied()
}

/// Serialises a configuration as TOML, for [`BindableEnv::config_toml`].
fn to_toml<T: serde::Serialize>(config: &T) -> Result<String, EnvError> {
    toml::to_string(config).map_err(|e| EnvError::ConfigParse(e.to_string()))
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_bindings_build_every_environment_of_the_registry_in_its_order() {
        let bound: Vec<&str> = super::ENVS.iter().map(|k| k.name).collect();
        let listed: Vec<&str> = super::registry::ENVS.iter().map(|e| e.name).collect();
        assert_eq!(bound, listed);
    }
}
