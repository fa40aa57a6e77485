"""bottlegym: a service robot's bottle actions as gymnasium environments, simulated in Rust.

A Care-O-Bot picks a deposit bottle up by its neck and inserts it into a crate cell, after
Thulesen & Krüger, *Simulation based behavior for a welfare robot*. Each environment executes one
whole parameterised action per step on rapier3d physics with the paper's perception noise.
``import bottlegym`` registers:

* ``bottlegym/PegInHole-v1`` (``PegInHoleEnv``, ``PegInHoleVectorEnv``),
* ``bottlegym/PickUp-v1`` (``PickUpEnv``, ``PickUpVectorEnv``),
* ``bottlegym/BottleDeposit-v0`` (``BottleDepositEnv``, ``BottleDepositVectorEnv``): Pick-Up,
  the carry and Peg-in-Hole as one two-step episode,
* ``bottlegym/PegInHoleControl-v0``, ``bottlegym/PickUpControl-v0`` and
  ``bottlegym/BottleDepositControl-v0`` (``bottlegym.control``), the closed-loop versions: TCP
  deltas at 20 Hz with optional wrist force/torque,

over the ``"paper"`` preset by default (``preset=`` picks ``"robot"`` or ``"v0"``), and
``bottlegym/PegInHole-v0`` and ``bottlegym/PickUp-v0``, the original scene (``preset="v0"``),

each with an ``entry_point`` for ``gymnasium.make`` and a native ``vector_entry_point`` for
``gymnasium.make_vec``. ``bottlegym.sb3`` adapts the vector environments to stable-baselines3;
``bottlegym.agents`` runs the paper's KDE grid search, sweeps and held-out evaluations of
parameter sets, ``bottlegym.evaluation`` those of policies (the same episodes);
``bottlegym.policies.PaperPrimitive`` runs the one-step action in a control environment.
"""

from bottlegym._bottlegym import (
    BottlegymError,
    ConfigError,
    InternalError,
    InvalidAction,
    InvalidActionType,
    ResetNeeded,
    __version__,
    derive_seed,
)
from bottlegym import agents
from bottlegym.control import (
    BottleDepositControlEnv,
    BottleDepositControlVectorEnv,
    ControlEnv,
    PegInHoleControlEnv,
    PegInHoleControlVectorEnv,
    PickUpControlEnv,
    PickUpControlVectorEnv,
)
from bottlegym.envs import BottleDepositEnv, BottlegymEnv, PegInHoleEnv, PickUpEnv
from bottlegym.registration import ENV_IDS, register_envs
from bottlegym.vector import BottleDepositVectorEnv, BottlegymVectorEnv, PegInHoleVectorEnv, PickUpVectorEnv
from bottlegym import policies

__all__ = [
    "ENV_IDS",
    "BottleDepositControlEnv",
    "BottleDepositControlVectorEnv",
    "BottleDepositEnv",
    "BottleDepositVectorEnv",
    "BottlegymEnv",
    "BottlegymError",
    "BottlegymVectorEnv",
    "ConfigError",
    "ControlEnv",
    "InternalError",
    "InvalidAction",
    "InvalidActionType",
    "PegInHoleControlEnv",
    "PegInHoleControlVectorEnv",
    "PegInHoleEnv",
    "PegInHoleVectorEnv",
    "PickUpControlEnv",
    "PickUpControlVectorEnv",
    "PickUpEnv",
    "PickUpVectorEnv",
    "ResetNeeded",
    "__version__",
    "agents",
    "derive_seed",
    "policies",
    "register_envs",
]

register_envs()
