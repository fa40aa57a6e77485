//! The registry of task names: the one place that says which tasks there are, what each is
//! called (CSV files, reports, the Python `task=` argument) and which environment runs it.

/// A task.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskKind {
    /// Pick-Up (paper §3.2), lattice axes `[h_pu_m, x_pu_m, phi_pu_rad]`.
    PickUp,
    /// Peg-in-Hole (paper §3.2), lattice axes `[x_pih_m, phi_pih_rad]`.
    PegInHole,
}

impl TaskKind {
    /// Every task.
    pub const ALL: [Self; 2] = [Self::PickUp, Self::PegInHole];

    /// `pick_up` or `peg_in_hole`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::PickUp => "pick_up",
            Self::PegInHole => "peg_in_hole",
        }
    }

    /// The environment that runs it, as `bottlegym-env` and the Python package name it.
    pub const fn env_name(self) -> &'static str {
        match self {
            Self::PickUp => "PickUp",
            Self::PegInHole => "PegInHole",
        }
    }

    /// The task called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}
