"""Registration of the bottlegym environments with gymnasium (done by ``import bottlegym``)."""

from __future__ import annotations

import gymnasium as gym

__all__ = ["ENV_IDS", "register_envs"]

#: Every registered id, with its single and its native vector entry point.
_ENTRY_POINTS: dict[str, tuple[str, str]] = {
    "bottlegym/PegInHole-v0": (
        "bottlegym.envs:PegInHoleEnv",
        "bottlegym.vector:PegInHoleVectorEnv",
    ),
    "bottlegym/PickUp-v0": (
        "bottlegym.envs:PickUpEnv",
        "bottlegym.vector:PickUpVectorEnv",
    ),
}

#: The ids of the bottlegym environments, for ``gymnasium.make`` and ``gymnasium.make_vec``.
ENV_IDS: tuple[str, ...] = tuple(_ENTRY_POINTS)


def register_envs() -> None:
    """Registers every environment of ``ENV_IDS`` with gymnasium (again: a no-op)."""
    for env_id, (entry_point, vector_entry_point) in _ENTRY_POINTS.items():
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point=entry_point,
            vector_entry_point=vector_entry_point,
        )
