//! The environment interface, shaped like gymnasium's `Env`.

use crate::error::Result;
use crate::spaces::BoxSpace;

/// What one [`Env::step`] returns.
#[derive(Debug, Clone, PartialEq)]
pub struct Step<I> {
    /// The observation after the step.
    pub observation: Vec<f64>,
    /// The reward of the step.
    pub reward: f64,
    /// The episode ended in a terminal state (for the parameter environments: after every
    /// completed action).
    pub terminated: bool,
    /// The episode was cut short (for the parameter environments: the physics diverged).
    pub truncated: bool,
    /// Everything else worth knowing about the step.
    pub info: I,
}

/// A resettable task: call [`Env::reset`] before the first [`Env::step`] and again once a step
/// reports `terminated || truncated`.
pub trait Env {
    /// What [`Env::reset`] reports besides the observation.
    type ResetInfo;
    /// What [`Env::step`] reports besides observation and reward.
    type StepInfo;

    /// Starts an episode. `Some(seed)` reseeds the environment: the episode, and the ones after it
    /// reset with `None`, then depend on that seed only. `None` moves on to the next episode of
    /// the current seed.
    fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f64>, Self::ResetInfo)>;

    /// Applies an action. Errors on an action outside [`Env::action_space`] (nothing is
    /// simulated then, and the episode can still be stepped) and on a step without a running
    /// episode.
    fn step(&mut self, action: &[f64]) -> Result<Step<Self::StepInfo>>;

    /// The space of valid actions, in SI units.
    fn action_space(&self) -> &BoxSpace;

    /// The space observations lie in.
    fn observation_space(&self) -> &BoxSpace;
}
