//! N environments of one kind stepped together on rayon's threads, with gymnasium 1.x's vector
//! semantics: batched observations, rewards, terminations and truncations, one info per
//! sub-environment, and the three autoreset modes of `gymnasium.vector.AutoresetMode`.
//!
//! The semantics follow gymnasium's `SyncVectorEnv`, sub-environment by sub-environment:
//!
//! - [`AutoresetMode::NextStep`]: a sub-environment whose episode ended is reset by the next
//!   [`VectorEnv::step`], which ignores its action (not even checked) and reports reward 0, not
//!   terminated, not truncated and the reset's info.
//! - [`AutoresetMode::SameStep`]: it is reset within the step that ended it; the step reports
//!   the new episode's observation and reset info, the ended episode's last observation and step
//!   info are in [`VectorStep::finals`], reward and flags are the step's.
//! - [`AutoresetMode::Disabled`]: it stays ended until [`VectorEnv::reset`] resets it (with a
//!   mask, alone); stepping it is [`VectorEnvError::ResetNeeded`].
//!
//! `reset` with [`Seeds::Base`]`(s)` seeds sub-environment `i` with `s + i`, as gymnasium's own
//! vector environments do, so that a vector environment and N single environments seeded
//! `s, s + 1, ...` run the same episodes.
//!
//! ```
//! use bottlegym_env::vector_env::{AutoresetMode, Seeds, VectorEnv};
//! use bottlegym_env::{PegInHole, PegInHoleConfig};
//! let mut envs = VectorEnv::build(2, AutoresetMode::SameStep, None, || {
//!     PegInHole::new(PegInHoleConfig::default())
//! })?;
//! envs.reset(&Seeds::Base(7), None)?;
//! let step = envs.step_normalized(&[0.0; 4])?; // two sub-environments, two components each
//! assert!(step.finals.iter().all(Option::is_some)); // every Peg-in-Hole episode is one step
//! # Ok::<(), bottlegym_env::vector_env::VectorEnvError>(())
//! ```

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::str::FromStr;

use rayon::ThreadPool;
use rayon::prelude::*;

use crate::env_api::{Env, Step};
use crate::error::EnvError;
use crate::spaces::BoxSpace;
use crate::stream::{Resumable, StreamState};

/// When a sub-environment whose episode ended starts the next one (gymnasium's
/// `AutoresetMode`; see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AutoresetMode {
    /// At the next step, which ignores its action.
    #[default]
    NextStep,
    /// Within the step that ended it.
    SameStep,
    /// Never by itself: reset it with a mask.
    Disabled,
}

impl AutoresetMode {
    /// Every mode, in gymnasium's order.
    pub const ALL: [Self; 3] = [Self::NextStep, Self::SameStep, Self::Disabled];

    /// gymnasium's name of the mode (`AutoresetMode.NEXT_STEP.value`).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::NextStep => "NextStep",
            Self::SameStep => "SameStep",
            Self::Disabled => "Disabled",
        }
    }
}

impl FromStr for AutoresetMode {
    type Err = VectorEnvError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|m| m.as_str() == s)
            .ok_or_else(|| VectorEnvError::UnknownAutoresetMode(s.to_owned()))
    }
}

/// The seeds of a [`VectorEnv::reset`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Seeds {
    /// Every sub-environment moves on to the next episode of its current seed.
    Continue,
    /// Sub-environment `i` is reseeded with `base + i` (see [`base_seeds`]).
    Base(u64),
    /// One seed (or `None`: continue) per sub-environment.
    Each(Vec<Option<u64>>),
}

/// The seeds of `num_envs` sub-environments reset with base seed `base`: `base + i`, as
/// gymnasium's vector environments seed theirs.
///
/// # Errors
/// [`VectorEnvError::SeedOverflow`] when `base + num_envs - 1` does not fit a `u64`.
pub fn base_seeds(base: u64, num_envs: usize) -> Result<Vec<u64>, VectorEnvError> {
    (0..num_envs as u64)
        .map(|i| {
            base.checked_add(i)
                .ok_or(VectorEnvError::SeedOverflow { seed: base, num_envs })
        })
        .collect()
}

/// What one sub-environment reported in a [`VectorEnv::step`].
#[derive(Debug, Clone, PartialEq)]
pub enum SubInfo<R, S> {
    /// It was reset (an autoreset): the new episode's reset info.
    Reset(R),
    /// It was stepped: the step's info.
    Step(S),
}

impl<T> SubInfo<T, T> {
    /// The info, whichever call produced it (for environments whose reset and step infos have
    /// one type).
    pub fn info(&self) -> &T {
        match self {
            Self::Reset(info) | Self::Step(info) => info,
        }
    }
}

/// The end of an episode that [`AutoresetMode::SameStep`] reset within the step: gymnasium's
/// `info["final_obs"]` and `info["final_info"]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Final<S> {
    /// The episode's last observation.
    pub observation: Vec<f64>,
    /// The last step's info.
    pub info: S,
}

/// What [`VectorEnv::reset`] returns.
#[derive(Debug, Clone, PartialEq)]
pub struct VectorReset<R> {
    /// Every sub-environment's observation, row-major (`num_envs` × observation dimension);
    /// those not reset keep their last one.
    pub observations: Vec<f64>,
    /// The reset info of each sub-environment that was reset.
    pub infos: Vec<Option<R>>,
}

/// What [`VectorEnv::step`] returns, one entry per sub-environment.
#[derive(Debug, Clone, PartialEq)]
pub struct VectorStep<R, S> {
    /// The observations, row-major (`num_envs` × observation dimension).
    pub observations: Vec<f64>,
    /// The rewards (0 for an autoreset of [`AutoresetMode::NextStep`]).
    pub rewards: Vec<f64>,
    /// Whether each episode ended in a terminal state.
    pub terminated: Vec<bool>,
    /// Whether each episode was cut short.
    pub truncated: Vec<bool>,
    /// Each sub-environment's info.
    pub infos: Vec<SubInfo<R, S>>,
    /// The ended episodes that [`AutoresetMode::SameStep`] reset in this step.
    pub finals: Vec<Option<Final<S>>>,
}

/// Everything that can go wrong with a [`VectorEnv`]. Each message names the sub-environment,
/// field or argument and what would have been accepted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum VectorEnvError {
    /// The first sub-environment could not be built (a configuration error, the same for all).
    #[error(transparent)]
    Build(EnvError),
    /// A vector environment of no sub-environments.
    #[error("num_envs must be at least 1, got 0")]
    NoEnvs,
    /// The sub-environments' action or observation spaces differ.
    #[error("sub-environment {index} has other spaces than sub-environment 0: all must be of one kind")]
    SpacesDiffer {
        /// The first sub-environment that differs.
        index: usize,
    },
    /// An autoreset mode gymnasium does not have.
    #[error("autoreset_mode {0:?} is not a mode: use NextStep, SameStep or Disabled")]
    UnknownAutoresetMode(String),
    /// The actions have the wrong number of values.
    #[error("actions must have {num_envs} x {dim} values [{fields}], got {got}")]
    ActionsShape {
        /// Sub-environments.
        num_envs: usize,
        /// Components of one action.
        dim: usize,
        /// The components' names.
        fields: String,
        /// Values given.
        got: usize,
    },
    /// A reset mask with the wrong number of entries.
    #[error("reset_mask must have one entry per sub-environment ({expected}), got {got}")]
    MaskLength {
        /// Sub-environments.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A list of seeds with the wrong number of entries.
    #[error("a list of seeds must have one per sub-environment ({expected}), got {got}")]
    SeedCount {
        /// Sub-environments.
        expected: usize,
        /// Seeds given.
        got: usize,
    },
    /// A base seed too large for `base + i` to fit a `u64` for every sub-environment.
    #[error(
        "seed = {seed}: sub-environment i is seeded seed + i, which must stay below 2**64 for \
         i < {num_envs}; use a seed in [0, {}]",
        u64::MAX - (*num_envs as u64 - 1)
    )]
    SeedOverflow {
        /// The base seed given.
        seed: u64,
        /// Sub-environments.
        num_envs: usize,
    },
    /// Sub-environments without a running episode were to be stepped.
    #[error(
        "sub-environments {indices:?} have no running episode: call reset() first, or step with \
         an autoreset mode that resets them"
    )]
    ResetNeeded {
        /// Which ones.
        indices: Vec<usize>,
    },
    /// A sub-environment's action, reset or step failed.
    #[error("sub-environment {index}: {source}")]
    SubEnv {
        /// Which one (the first by index, if several failed).
        index: usize,
        /// Its error.
        source: EnvError,
    },
    /// A sub-environment panicked (a bug); it must be reset before it is stepped again.
    #[error("sub-environment {index}: internal error (a Rust panic): {message}")]
    Panicked {
        /// Which one (the first by index, if several failed).
        index: usize,
        /// The panic's message.
        message: String,
    },
}

/// The message of a caught panic's payload (what `panic!` was given, if it was text).
pub fn panic_message(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic payload".to_owned())
}

/// What one sub-environment does in a call.
enum Op {
    /// Nothing.
    Idle,
    /// Reset, with this seed or continuing its seed.
    Reset(Option<u64>),
    /// Step with this (physical) action; with `reset_after`, reset (continuing the seed) if the
    /// episode ended.
    Step { action: Vec<f64>, reset_after: bool },
}

/// What one sub-environment did.
enum Done<R, S> {
    Idle,
    Reset(Vec<f64>, R),
    Stepped(Step<S>),
    SteppedThenReset(Step<S>, Vec<f64>, R),
}

/// Why one sub-environment's operation failed.
enum Failure {
    Env(EnvError),
    Panic(String),
}

/// N environments of type `E`, stepped together (see the [module docs](self)).
pub struct VectorEnv<E: Env> {
    envs: Vec<E>,
    mode: AutoresetMode,
    pool: Option<ThreadPool>,
    /// The last observation of every sub-environment, row-major.
    observations: Vec<f64>,
    /// Sub-environments with a running episode (or one ended in `NextStep` mode, which the next
    /// step resets).
    running: Vec<bool>,
    /// `NextStep` mode: sub-environments whose episode ended in the last step.
    autoreset: Vec<bool>,
}

impl<E> VectorEnv<E>
where
    E: Env + Send,
    E::ResetInfo: Send,
    E::StepInfo: Send,
{
    /// A vector environment over `envs`, stepped on `pool` (rayon's global pool, one thread per
    /// core, when `None`). No sub-environment has a running episode until [`VectorEnv::reset`].
    ///
    /// # Errors
    /// [`VectorEnvError::NoEnvs`] without environments, [`VectorEnvError::SpacesDiffer`] for
    /// environments of different spaces.
    pub fn new(envs: Vec<E>, mode: AutoresetMode, pool: Option<ThreadPool>) -> Result<Self, VectorEnvError> {
        let first = envs.first().ok_or(VectorEnvError::NoEnvs)?;
        if let Some(index) = envs.iter().position(|e| {
            e.action_space() != first.action_space() || e.observation_space() != first.observation_space()
        }) {
            return Err(VectorEnvError::SpacesDiffer { index });
        }
        let n = envs.len();
        let dim = first.observation_space().dim();
        Ok(Self {
            envs,
            mode,
            pool,
            observations: vec![0.0; n * dim],
            running: vec![false; n],
            autoreset: vec![false; n],
        })
    }

    /// `num_envs` environments made by `make`: the first on this thread (its error is the
    /// configuration's, [`VectorEnvError::Build`]), the others in parallel on the pool.
    ///
    /// # Errors
    /// As [`VectorEnv::new`], and a failure or panic of `make`.
    pub fn build(
        num_envs: usize,
        mode: AutoresetMode,
        pool: Option<ThreadPool>,
        make: impl Fn() -> Result<E, EnvError> + Sync,
    ) -> Result<Self, VectorEnvError> {
        if num_envs == 0 {
            return Err(VectorEnvError::NoEnvs);
        }
        let first = match guarded(&make) {
            Ok(env) => env,
            Err(Failure::Env(e)) => return Err(VectorEnvError::Build(e)),
            Err(Failure::Panic(message)) => return Err(VectorEnvError::Panicked { index: 0, message }),
        };
        let work = || {
            (1..num_envs)
                .into_par_iter()
                .map(|_| guarded(&make))
                .collect::<Vec<_>>()
        };
        let rest = match &pool {
            Some(p) => p.install(work),
            None => work(),
        };
        let mut envs = vec![first];
        for (index, env) in (1..).zip(rest) {
            envs.push(env.map_err(|f| f.at(index))?);
        }
        Self::new(envs, mode, pool)
    }

    /// The number of sub-environments.
    pub fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// The autoreset mode.
    pub fn mode(&self) -> AutoresetMode {
        self.mode
    }

    /// The number of threads the sub-environments are stepped on.
    pub fn num_threads(&self) -> usize {
        self.pool
            .as_ref()
            .map_or_else(rayon::current_num_threads, ThreadPool::current_num_threads)
    }

    /// The sub-environments.
    pub fn envs(&self) -> &[E] {
        &self.envs
    }

    /// Where every sub-environment's random stream stands, and which sub-environments the next
    /// step resets (`NextStep` mode): what a copy needs to go on as this one would
    /// ([`VectorEnv::restore_streams`]).
    pub fn stream_states(&self) -> (Vec<StreamState>, Vec<bool>)
    where
        E: Resumable,
    {
        (
            self.envs.iter().map(Resumable::stream_state).collect(),
            self.autoreset.clone(),
        )
    }

    /// Moves every sub-environment's stream to `streams` ([`Resumable::restore_stream`]: a
    /// one-step sub-environment's running episode runs again, a control one's needs a reset)
    /// and marks `autoreset` for the next step.
    ///
    /// # Errors
    /// [`EnvError::InvalidConfig`] when the lists do not have one entry per sub-environment.
    pub fn restore_streams(&mut self, streams: &[StreamState], autoreset: &[bool]) -> Result<(), EnvError>
    where
        E: Resumable,
    {
        let n = self.envs.len();
        if streams.len() != n || autoreset.len() != n {
            return Err(EnvError::InvalidConfig {
                field: "state".into(),
                value: format!("{} streams, {} autoreset flags", streams.len(), autoreset.len()),
                expected: format!("one of each per sub-environment ({n})"),
            });
        }
        let dim = self.observations.len() / n;
        for (i, (env, state)) in self.envs.iter_mut().zip(streams).enumerate() {
            let observation = env.restore_stream(*state)?;
            self.running[i] = observation.is_some() || autoreset[i];
            if let Some(o) = observation {
                self.observations[i * dim..(i + 1) * dim].copy_from_slice(&o);
            }
        }
        self.autoreset = autoreset.to_vec();
        Ok(())
    }

    /// The sub-environments, to change what does not touch their episodes (their frame rate).
    pub fn envs_mut(&mut self) -> &mut [E] {
        &mut self.envs
    }

    /// One sub-environment's action space (the same for all).
    pub fn action_space(&self) -> &BoxSpace {
        self.envs[0].action_space()
    }

    /// One sub-environment's observation space (the same for all).
    pub fn observation_space(&self) -> &BoxSpace {
        self.envs[0].observation_space()
    }

    /// Resets the sub-environments where `mask` is set (all of them without a mask), seeded by
    /// `seeds`. Returns every observation (those not reset unchanged) and the reset infos.
    ///
    /// # Errors
    /// [`VectorEnvError::MaskLength`], [`VectorEnvError::SeedCount`],
    /// [`VectorEnvError::SeedOverflow`] before anything runs; the first failing
    /// sub-environment's error or panic (the others are reset all the same).
    pub fn reset(&mut self, seeds: &Seeds, mask: Option<&[bool]>) -> Result<VectorReset<E::ResetInfo>, VectorEnvError> {
        let n = self.num_envs();
        if let Some(m) = mask
            && m.len() != n
        {
            return Err(VectorEnvError::MaskLength {
                expected: n,
                got: m.len(),
            });
        }
        let seeds = self.seeds(seeds)?;
        let ops = (0..n)
            .map(|i| {
                if mask.is_none_or(|m| m[i]) {
                    Op::Reset(seeds[i])
                } else {
                    Op::Idle
                }
            })
            .collect();
        let mut infos: Vec<Option<E::ResetInfo>> = (0..n).map(|_| None).collect();
        let outcome = self.run(ops, |this, i, done| {
            if let Done::Reset(obs, info) = done {
                this.set_observation(i, &obs);
                this.running[i] = true;
                this.autoreset[i] = false;
                infos[i] = Some(info);
            }
        });
        outcome.map(|()| VectorReset {
            observations: self.observations.clone(),
            infos,
        })
    }

    /// Steps every sub-environment with its row of `actions` (physical, SI units, row-major
    /// `num_envs` × action dimension), autoresetting as the mode says.
    ///
    /// # Errors
    /// Before anything runs: [`VectorEnvError::ActionsShape`], [`VectorEnvError::ResetNeeded`]
    /// and an action outside the action space ([`VectorEnvError::SubEnv`] naming the first
    /// sub-environment). Then the first failing sub-environment's error or panic (the others'
    /// steps count; the failed one needs a reset).
    pub fn step(&mut self, actions: &[f64]) -> Result<VectorStep<E::ResetInfo, E::StepInfo>, VectorEnvError> {
        self.step_with(actions, |space, row| {
            space.check(row)?;
            Ok(row.to_vec())
        })
    }

    /// [`VectorEnv::step`] with normalized actions, each component in `[-1, 1]`, mapped by
    /// [`BoxSpace::to_physical`].
    ///
    /// # Errors
    /// As [`VectorEnv::step`]; an out-of-range component is [`EnvError::NormalizedAction`].
    pub fn step_normalized(
        &mut self,
        actions: &[f64],
    ) -> Result<VectorStep<E::ResetInfo, E::StepInfo>, VectorEnvError> {
        self.step_with(actions, BoxSpace::to_physical)
    }

    fn step_with(
        &mut self,
        actions: &[f64],
        physical: impl Fn(&BoxSpace, &[f64]) -> Result<Vec<f64>, EnvError>,
    ) -> Result<VectorStep<E::ResetInfo, E::StepInfo>, VectorEnvError> {
        let n = self.num_envs();
        let space = self.action_space().clone();
        let dim = space.dim();
        if actions.len() != n * dim {
            return Err(VectorEnvError::ActionsShape {
                num_envs: n,
                dim,
                fields: space.names.join(", "),
                got: actions.len(),
            });
        }
        let stale: Vec<usize> = (0..n).filter(|&i| !self.running[i]).collect();
        if !stale.is_empty() {
            return Err(VectorEnvError::ResetNeeded { indices: stale });
        }
        let reset_after = self.mode == AutoresetMode::SameStep;
        let mut ops = Vec::with_capacity(n);
        for (i, row) in actions.chunks(dim).enumerate() {
            if self.autoreset[i] {
                // gymnasium ignores the action of a sub-environment it autoresets.
                ops.push(Op::Reset(None));
            } else {
                let action = physical(&space, row).map_err(|source| VectorEnvError::SubEnv { index: i, source })?;
                ops.push(Op::Step { action, reset_after });
            }
        }

        let mut rewards = vec![0.0; n];
        let mut terminated = vec![false; n];
        let mut truncated = vec![false; n];
        let mut infos: Vec<Option<SubInfo<E::ResetInfo, E::StepInfo>>> = (0..n).map(|_| None).collect();
        let mut finals: Vec<Option<Final<E::StepInfo>>> = (0..n).map(|_| None).collect();
        let mode = self.mode;
        let outcome = self.run(ops, |this, i, done| match done {
            Done::Idle => {}
            Done::Reset(obs, info) => {
                this.set_observation(i, &obs);
                this.running[i] = true;
                this.autoreset[i] = false;
                infos[i] = Some(SubInfo::Reset(info));
            }
            Done::Stepped(step) => {
                let ended = step.terminated || step.truncated;
                this.set_observation(i, &step.observation);
                (rewards[i], terminated[i], truncated[i]) = (step.reward, step.terminated, step.truncated);
                this.running[i] = !ended || mode == AutoresetMode::NextStep;
                this.autoreset[i] = ended && mode == AutoresetMode::NextStep;
                infos[i] = Some(SubInfo::Step(step.info));
            }
            Done::SteppedThenReset(step, obs, info) => {
                this.set_observation(i, &obs);
                (rewards[i], terminated[i], truncated[i]) = (step.reward, step.terminated, step.truncated);
                this.running[i] = true;
                infos[i] = Some(SubInfo::Reset(info));
                finals[i] = Some(Final {
                    observation: step.observation,
                    info: step.info,
                });
            }
        });
        outcome?;
        Ok(VectorStep {
            observations: self.observations.clone(),
            rewards,
            terminated,
            truncated,
            infos: infos
                .into_iter()
                .map(|info| info.expect("every sub-environment was reset or stepped"))
                .collect(),
            finals,
        })
    }

    /// One seed per sub-environment.
    fn seeds(&self, seeds: &Seeds) -> Result<Vec<Option<u64>>, VectorEnvError> {
        let n = self.num_envs();
        match seeds {
            Seeds::Continue => Ok(vec![None; n]),
            Seeds::Base(base) => Ok(base_seeds(*base, n)?.into_iter().map(Some).collect()),
            Seeds::Each(each) if each.len() == n => Ok(each.clone()),
            Seeds::Each(each) => Err(VectorEnvError::SeedCount {
                expected: n,
                got: each.len(),
            }),
        }
    }

    fn set_observation(&mut self, i: usize, obs: &[f64]) {
        let d = self.observation_space().dim();
        self.observations[i * d..(i + 1) * d].copy_from_slice(obs);
    }

    /// Runs one operation per sub-environment on the pool, then hands each success to `apply`
    /// in index order. A failed sub-environment needs a reset; the first failure is returned
    /// after every success has been applied, so that the state stays consistent.
    fn run(
        &mut self,
        ops: Vec<Op>,
        mut apply: impl FnMut(&mut Self, usize, Done<E::ResetInfo, E::StepInfo>),
    ) -> Result<(), VectorEnvError> {
        let envs = &mut self.envs;
        let work = || {
            envs.par_iter_mut()
                .zip(ops)
                .map(|(env, op)| guarded(|| run_op(env, op)))
                .collect::<Vec<_>>()
        };
        let results = match &self.pool {
            Some(p) => p.install(work),
            None => work(),
        };
        let mut first_error = None;
        for (i, result) in results.into_iter().enumerate() {
            match result {
                Ok(done) => apply(self, i, done),
                Err(failure) => {
                    self.running[i] = false;
                    self.autoreset[i] = false;
                    first_error.get_or_insert(failure.at(i));
                }
            }
        }
        first_error.map_or(Ok(()), Err)
    }
}

fn run_op<E: Env>(env: &mut E, op: Op) -> Result<Done<E::ResetInfo, E::StepInfo>, EnvError> {
    match op {
        Op::Idle => Ok(Done::Idle),
        Op::Reset(seed) => {
            let (obs, info) = env.reset(seed)?;
            Ok(Done::Reset(obs, info))
        }
        Op::Step { action, reset_after } => {
            let step = env.step(&action)?;
            if reset_after && (step.terminated || step.truncated) {
                let (obs, info) = env.reset(None)?;
                Ok(Done::SteppedThenReset(step, obs, info))
            } else {
                Ok(Done::Stepped(step))
            }
        }
    }
}

/// Runs `f`, catching a panic, so that one sub-environment's bug fails that sub-environment
/// only (and never unwinds through rayon into the caller, which may be Python).
fn guarded<T>(f: impl FnOnce() -> Result<T, EnvError>) -> Result<T, Failure> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result.map_err(Failure::Env),
        Err(payload) => Err(Failure::Panic(panic_message(payload.as_ref()))),
    }
}

impl Failure {
    fn at(self, index: usize) -> VectorEnvError {
        match self {
            Self::Env(source) => VectorEnvError::SubEnv { index, source },
            Self::Panic(message) => VectorEnvError::Panicked { index, message },
        }
    }
}

#[cfg(test)]
mod tests;
