"""Registration of the bottlegym environments with gymnasium (done by ``import bottlegym``).

``-v1`` ids build over the ``"paper"`` preset by default (``preset=`` picks another); ``-v0`` ids
are the original scene, pinned: ``preset="v0"`` is their keyword, and another preset raises
``ConfigError`` (an id names one behaviour). The closed-loop environments
(``PegInHoleControl-v0``, ``PickUpControl-v0``) have one version, over the ``"paper"`` preset.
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

#: The default keyword arguments of each version of the one-step environments.
_VERSIONS: dict[str, dict[str, Any]] = {"v1": {}, "v0": {"preset": "v0", "id_preset": "v0"}}

#: The closed-loop environments (``bottlegym.control``): one version, over the ``"paper"`` preset.
_CONTROL_ENTRY_POINTS: dict[str, tuple[str, str]] = {
    "PegInHoleControl": (
        "bottlegym.control:PegInHoleControlEnv",
        "bottlegym.control:PegInHoleControlVectorEnv",
    ),
    "PickUpControl": (
        "bottlegym.control:PickUpControlEnv",
        "bottlegym.control:PickUpControlVectorEnv",
    ),
}

#: Each id with its entry points and default keywords.
_REGISTRY: dict[str, tuple[str, str, dict[str, Any]]] = {
    **{
        f"bottlegym/{name}-{version}": (*points, kwargs)
        for version, kwargs in _VERSIONS.items()
        for name, points in _ENTRY_POINTS.items()
    },
    **{
        f"bottlegym/{name}-v0": (*points, {})
        for name, points in _CONTROL_ENTRY_POINTS.items()
    },
}

#: The ids of the bottlegym environments, for ``gymnasium.make`` and ``gymnasium.make_vec``.
ENV_IDS: tuple[str, ...] = tuple(_REGISTRY)


def register_envs() -> None:
    """Registers every environment of ``ENV_IDS`` with gymnasium (again: a no-op)."""
    for env_id, (entry_point, vector_entry_point, kwargs) in _REGISTRY.items():
        if env_id in gym.registry:
            continue
        # The control environments truncate at their own time limit (``time_limit_s``), so
        # gymnasium's TimeLimit is not added.
        gym.register(
            id=env_id,
            entry_point=entry_point,
            vector_entry_point=vector_entry_point,
            kwargs=dict(kwargs),
        )
