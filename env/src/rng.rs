//! Seeds: every random draw of an episode comes from one generator seeded from the base seed and
//! the episode's index, never from time or thread order.

use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// The generator used for everything random in an episode (portable and reproducible).
pub type EpisodeRng = Pcg64Mcg;

/// The seed of sub-run `index` of a run seeded with `base` (splitmix64 of both), so that runs
/// `0, 1, 2, ...` of one base get unrelated streams and no two (base, index) pairs collide in
/// practice.
pub fn derive_seed(base: u64, index: u64) -> u64 {
    splitmix64(splitmix64(base) ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// The generator for one episode.
pub fn episode_rng(seed: u64) -> EpisodeRng {
    Pcg64Mcg::seed_from_u64(splitmix64(seed))
}

/// The episode seeds of an environment with gymnasium's reset semantics: `next(Some(s))` reseeds
/// (episode 0 of base `s`), `next(None)` moves on to the next episode of the current base. The base
/// is 0 until the first seed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EpisodeSeeds {
    base: u64,
    next_index: u64,
}

impl EpisodeSeeds {
    /// The seed of the episode a `reset(seed)` starts.
    pub fn next(&mut self, seed: Option<u64>) -> u64 {
        if let Some(s) = seed {
            *self = Self { base: s, next_index: 0 };
        }
        let episode_seed = derive_seed(self.base, self.next_index);
        self.next_index += 1;
        episode_seed
    }

    /// Where the stream stands, with whether an episode is running.
    pub fn state(&self, episode_running: bool) -> crate::stream::StreamState {
        crate::stream::StreamState {
            base: self.base,
            next_index: self.next_index,
            episode_running,
        }
    }

    /// The stream where a saved `state` stood, and whether an episode was running: then the
    /// stream stands one episode back, so that `reset(None)` draws that episode again.
    pub fn resume(state: crate::stream::StreamState) -> (Self, bool) {
        let redraw = state.episode_running && state.next_index > 0;
        let back = u64::from(redraw);
        (Self::at((state.base, state.next_index - back)), redraw)
    }

    /// The stream at `(base, next_index)`.
    pub fn at((base, next_index): (u64, u64)) -> Self {
        Self { base, next_index }
    }
}

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn derived_seeds_are_distinct_and_depend_on_both_inputs() {
        let mut seen = HashSet::new();
        for base in 0..50u64 {
            for i in 0..200u64 {
                assert!(seen.insert(derive_seed(base, i)), "collision at base {base} index {i}");
            }
        }
        assert_ne!(derive_seed(0, 1), derive_seed(1, 0));
        assert_eq!(derive_seed(u64::MAX, u64::MAX), derive_seed(u64::MAX, u64::MAX));
    }
}
