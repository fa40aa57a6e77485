"""Constants and helpers shared by the tests of the ``bottlegym`` Python package."""

from __future__ import annotations

import numpy as np

#: The number of observation components of every environment (a pose: 3 m + 3 rad).
OBS_DIM = 6

#: Action dimension per registered id.
ACT_DIM = {f"bottlegym/{name}-{v}": n for name, n in (("PegInHole", 2), ("PickUp", 3)) for v in ("v0", "v1")}


def random_actions(n: int, dim: int, seed: int) -> np.ndarray:
    """``n`` normalized actions of ``dim`` components, float32, reproducible."""
    return np.random.default_rng(seed).uniform(-1, 1, size=(n, dim)).astype(np.float32)
