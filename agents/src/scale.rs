//! How much of the paper's experiment a reproduction runs; the lattices and repetitions of each
//! scale are in [`paper`](crate::paper).

use serde::Serialize;

/// How much of the paper's experiment to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// Coarser Pick-Up lattice, 3 repetitions: a few minutes on 2 cores.
    Quick,
    /// The paper's lattices and repetitions.
    Full,
    /// A few hundred episodes on a very coarse lattice: checks that the pipeline runs, for tests.
    Smoke,
}

impl Scale {
    /// Every scale.
    pub const ALL: [Self; 3] = [Self::Quick, Self::Full, Self::Smoke];

    /// Its name as a sweep grid (`grid="quick"` in Python): `quick`, `paper` or `smoke`.
    pub const fn grid_name(self) -> &'static str {
        match self {
            Self::Quick => "quick",
            Self::Full => "paper",
            Self::Smoke => "smoke",
        }
    }
}
