//! The registry of bottlegym's environments: the one list of what there is, each environment's
//! name (the Rust type's, the bindings' and the Python class's), the parameter task it runs (the
//! name sweeps, reports and `task=` arguments use), and the gymnasium ids it is registered under
//! with the preset each id pins. The bindings, the agents' task kinds
//! (`bottlegym_agents::task_kind::TaskKind`) and the Python package's registration read it;
//! nothing else lists environments.
//!
//! ```
//! use bottlegym_env::registry::{ENVS, gym_ids};
//! assert_eq!(ENVS[0].name, "PegInHole");
//! assert_eq!(ENVS[0].task, Some("peg_in_hole"));
//! let ids: Vec<String> = gym_ids().map(|id| id.id).collect();
//! assert!(ids.contains(&"bottlegym/PegInHole-v1".to_owned()));
//! ```

use crate::preset::Preset;

/// One environment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EnvEntry {
    /// The environment's name: the Rust type (`bottlegym_env::PegInHole`), the bindings' native
    /// environment and the Python class (`PegInHoleEnv`, `PegInHoleVectorEnv`).
    pub name: &'static str,
    /// The parameter task it runs, for one-step environments (`peg_in_hole`): the name of its
    /// sweeps, reports and the agents' `task=`; `None` for the deposit and the closed-loop ones.
    pub task: Option<&'static str>,
    /// Stepped by TCP deltas over many steps (`bottlegym.control`) rather than one action an
    /// episode (`bottlegym.envs`).
    pub closed_loop: bool,
    /// Its versions, newest first, each with the preset the id pins (`None`: any, `paper` by
    /// default).
    pub versions: &'static [(u32, Option<Preset>)],
}

impl EnvEntry {
    /// A closed-loop environment: no parameter task, one version over any preset.
    const fn closed_loop(name: &'static str) -> Self {
        Self {
            name,
            task: None,
            closed_loop: true,
            versions: &[(0, None)],
        }
    }
}

/// Peg-in-Hole, one action an episode ([`crate::PegInHole`]).
pub const PEG_IN_HOLE: EnvEntry = EnvEntry {
    name: "PegInHole",
    task: Some("peg_in_hole"),
    closed_loop: false,
    versions: &[(1, None), (0, Some(Preset::V0))],
};

/// Pick-Up, one action an episode ([`crate::PickUp`]).
pub const PICK_UP: EnvEntry = EnvEntry {
    name: "PickUp",
    task: Some("pick_up"),
    closed_loop: false,
    versions: &[(1, None), (0, Some(Preset::V0))],
};

/// The bottle deposit: Pick-Up, carry and Peg-in-Hole as one two-step episode
/// ([`crate::BottleDeposit`]).
pub const BOTTLE_DEPOSIT: EnvEntry = EnvEntry {
    name: "BottleDeposit",
    task: None,
    closed_loop: false,
    versions: &[(0, None)],
};

/// Peg-in-Hole by TCP deltas ([`crate::PegInHoleControl`]).
pub const PEG_IN_HOLE_CONTROL: EnvEntry = EnvEntry::closed_loop("PegInHoleControl");

/// Pick-Up by TCP deltas ([`crate::PickUpControl`]).
pub const PICK_UP_CONTROL: EnvEntry = EnvEntry::closed_loop("PickUpControl");

/// The bottle deposit by TCP deltas: Pick-Up, carry and Peg-in-Hole as one closed-loop episode
/// ([`crate::BottleDepositControl`]).
pub const BOTTLE_DEPOSIT_CONTROL: EnvEntry = EnvEntry::closed_loop("BottleDepositControl");

/// Every environment: the one-step ones, the deposit (one parameterised action a step, two
/// steps), then the closed-loop ones.
pub const ENVS: [EnvEntry; 6] = [
    PEG_IN_HOLE,
    PICK_UP,
    BOTTLE_DEPOSIT,
    PEG_IN_HOLE_CONTROL,
    PICK_UP_CONTROL,
    BOTTLE_DEPOSIT_CONTROL,
];

/// A gymnasium id of an environment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GymId {
    /// `bottlegym/<name>-v<version>`.
    pub id: String,
    /// The environment.
    pub env: &'static EnvEntry,
    /// The preset the id pins (its default and the only one it accepts), if any.
    pub preset: Option<Preset>,
}

/// Every gymnasium id: the one-step environments' first, newest version first, each version in
/// [`ENVS`]' order (`PegInHole-v1`, `PickUp-v1`, `PegInHole-v0`, ...), then the closed-loop ones.
pub fn gym_ids() -> impl Iterator<Item = GymId> {
    let mut ids: Vec<(bool, std::cmp::Reverse<u32>, usize, GymId)> = ENVS
        .iter()
        .enumerate()
        .flat_map(|(i, env)| {
            env.versions.iter().map(move |&(version, preset)| {
                let id = GymId {
                    id: format!("bottlegym/{}-v{version}", env.name),
                    env,
                    preset,
                };
                (env.closed_loop, std::cmp::Reverse(version), i, id)
            })
        })
        .collect();
    ids.sort_by_key(|a| (a.0, a.1, a.2));
    ids.into_iter().map(|(.., id)| id)
}

/// The environment named `name`.
pub fn env(name: &str) -> Option<&'static EnvEntry> {
    ENVS.iter().find(|e| e.name == name)
}

/// The one-step environment that runs the parameter task `task`.
pub fn env_of_task(task: &str) -> Option<&'static EnvEntry> {
    ENVS.iter().find(|e| e.task == Some(task))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_tasks_and_ids_are_unique() {
        let ids: Vec<String> = gym_ids().map(|g| g.id).collect();
        let mut sorted = ids.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), ids.len(), "{ids:?}");
        for (i, a) in ENVS.iter().enumerate() {
            assert_eq!(env(a.name), Some(a));
            if let Some(task) = a.task {
                assert_eq!(env_of_task(task), Some(a));
            }
            assert!(ENVS[i + 1..].iter().all(|b| b.name != a.name));
            // Closed-loop environments run no parameter task.
            assert!(!(a.closed_loop && a.task.is_some()), "{}", a.name);
        }
        assert_eq!(env("Nothing"), None);
    }
}
