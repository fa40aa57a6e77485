"""Constants and helpers shared by the tests of the ``bottlegym`` Python package."""

from __future__ import annotations

import numpy as np

#: The number of observation components of every environment (a pose: 3 m + 3 rad).
OBS_DIM = 6

#: Action dimension per registered id.
ACT_DIM = {"bottlegym/PegInHole-v0": 2, "bottlegym/PickUp-v0": 3}


def random_actions(n: int, dim: int, seed: int) -> np.ndarray:
    """``n`` normalized actions of ``dim`` components, float32, reproducible."""
    return np.random.default_rng(seed).uniform(-1, 1, size=(n, dim)).astype(np.float32)
