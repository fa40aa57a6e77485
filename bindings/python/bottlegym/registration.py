"""Registration of the bottlegym environments with gymnasium (done by ``import bottlegym``).

``-v1`` ids build over the ``"paper"`` preset by default (``preset=`` picks another); ``-v0`` ids
are the original scene: ``preset="v0"`` is their default keyword.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

__all__ = ["ENV_IDS", "register_envs"]

#: The single and native vector entry points of each environment.
_ENTRY_POINTS: dict[str, tuple[str, str]] = {
    "PegInHole": ("bottlegym.envs:PegInHoleEnv", "bottlegym.vector:PegInHoleVectorEnv"),
    "PickUp": ("bottlegym.envs:PickUpEnv", "bottlegym.vector:PickUpVectorEnv"),
}

#: The default keyword arguments of each version.
_VERSIONS: dict[str, dict[str, Any]] = {"v1": {}, "v0": {"preset": "v0"}}

#: The ids of the bottlegym environments, for ``gymnasium.make`` and ``gymnasium.make_vec``.
ENV_IDS: tuple[str, ...] = tuple(
    f"bottlegym/{name}-{version}" for version in _VERSIONS for name in _ENTRY_POINTS
)


def register_envs() -> None:
    """Registers every environment of ``ENV_IDS`` with gymnasium (again: a no-op)."""
    for version, kwargs in _VERSIONS.items():
        for name, (entry_point, vector_entry_point) in _ENTRY_POINTS.items():
            env_id = f"bottlegym/{name}-{version}"
            if env_id in gym.registry:
                continue
            gym.register(
                id=env_id,
                entry_point=entry_point,
                vector_entry_point=vector_entry_point,
                kwargs=dict(kwargs),
            )
