//! Saving and restoring where an environment's random stream stands, so that a copy of it (a
//! pickled environment shipped to another process, a checkpoint) draws the same episodes next.

use crate::error::Result;

/// Where an environment's episode seeds stand: the base seed of the last `reset(Some(seed))`
/// (0 before any), the index of the next episode drawn from it, and whether an episode is
/// running (reset, not yet ended).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StreamState {
    /// The base seed.
    pub base: u64,
    /// The index of the next episode `reset(None)` draws.
    pub next_index: u64,
    /// An episode is running.
    pub episode_running: bool,
}

/// An environment whose random stream can be saved and restored.
///
/// A restored one-step environment with an episode running holds the same episode again (the
/// episode is redrawn from its seed, so its observation and outcome are the original's); a
/// restored control environment comes back between episodes, its next `reset(None)` drawing the
/// episode after the one that was running (its physics state is not saved).
pub trait Resumable {
    /// Where the stream stands.
    fn stream_state(&self) -> StreamState;
    /// Moves the stream to `state` (see the trait's note on running episodes); returns the
    /// observation of the episode running again, if one is.
    fn restore_stream(&mut self, state: StreamState) -> Result<Option<Vec<f64>>>;
}
