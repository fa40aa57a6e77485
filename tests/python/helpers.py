"""Constants and helpers shared by the tests of the ``bottlegym`` Python package."""

from __future__ import annotations

import numpy as np

#: The closed-loop ids: episodes of many steps (the others end with every step).
CONTROL_IDS = (
    "bottlegym/PegInHoleControl-v0",
    "bottlegym/PickUpControl-v0",
    "bottlegym/BottleDepositControl-v0",
)

_ONE_STEP = {f"bottlegym/{name}-{v}": n for name, n in (("PegInHole", 2), ("PickUp", 3)) for v in ("v0", "v1")}

#: The one-step ids.
ONE_STEP_IDS = tuple(_ONE_STEP)

#: The deposit: two steps, one parameterised action each (Pick-Up, then Peg-in-Hole).
DEPOSIT_ID = "bottlegym/BottleDeposit-v0"

#: The ids configured as the deposit (a ``pick_up`` and a ``peg_in_hole`` table, shared tables
#: routed to both): the one-step deposit and the closed-loop one.
DEPOSIT_IDS = (DEPOSIT_ID, CONTROL_IDS[2])

#: Action dimension per registered id.
ACT_DIM = {**_ONE_STEP, DEPOSIT_ID: 5, **dict.fromkeys(CONTROL_IDS, 6)}

#: Observation dimension per registered id (default ``obs_mode``): a pose (3 m + 3 rad) for the
#: one-step envs; for the control envs the targets' poses, the previous action and the elapsed
#: fraction (Peg-in-Hole has two targets, the hole and the bottle in the TCP); for the deposit
#: its stage, the target's pose and the held bottle's (and the loop's 7 in closed loop).
OBS_DIM = {
    **dict.fromkeys(_ONE_STEP, 6),
    DEPOSIT_ID: 13,
    CONTROL_IDS[0]: 19,
    CONTROL_IDS[1]: 13,
    CONTROL_IDS[2]: 20,
}


def random_actions(n: int, dim: int, seed: int) -> np.ndarray:
    """``n`` normalized actions of ``dim`` components, float32, reproducible."""
    return np.random.default_rng(seed).uniform(-1, 1, size=(n, dim)).astype(np.float32)
