//! The parameter tasks, typed: which tasks there are (the one-step environments of
//! `bottlegym_env::registry`, the one home of their names: in CSV files, reports, the Python
//! `task=` argument) and which environment runs each.

use bottlegym_env::registry;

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

    /// Its environment's entry in the registry (`bottlegym_env::registry`), the one home of the
    /// names below.
    pub const fn entry(self) -> &'static registry::EnvEntry {
        match self {
            Self::PickUp => &registry::PICK_UP,
            Self::PegInHole => &registry::PEG_IN_HOLE,
        }
    }

    /// `pick_up` or `peg_in_hole`.
    pub const fn name(self) -> &'static str {
        match self.entry().task {
            Some(task) => task,
            None => panic!("a task kind's environment runs a parameter task"),
        }
    }

    /// The environment that runs it, as `bottlegym-env` and the Python package name it.
    pub const fn env_name(self) -> &'static str {
        self.entry().name
    }

    /// The task called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_one_step_environment_of_the_registry_is_a_task_kind() {
        let tasks: Vec<&str> = registry::ENVS.iter().filter_map(|e| e.task).collect();
        let mut kinds: Vec<&str> = TaskKind::ALL.iter().map(|k| k.name()).collect();
        kinds.sort_unstable();
        let mut sorted = tasks.clone();
        sorted.sort_unstable();
        assert_eq!(kinds, sorted);
        for k in TaskKind::ALL {
            assert_eq!(TaskKind::from_name(k.name()), Some(k));
            assert_eq!(registry::env_of_task(k.name()).map(|e| e.name), Some(k.env_name()));
        }
    }
}
