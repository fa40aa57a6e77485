"""Registration of the bottlegym environments with gymnasium (done by ``import bottlegym``).

``-v1`` ids build over the ``"paper"`` preset by default (``preset=`` picks another); ``-v0`` ids
are the original scene, pinned: ``preset="v0"`` is their keyword, and another preset raises
``ConfigError`` (an id names one behaviour). The closed-loop environments
(``PegInHoleControl-v0``, ``PickUpControl-v0``, ``BottleDepositControl-v0``) have one version,
over the ``"paper"`` preset.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from bottlegym import _bottlegym

__all__ = ["ENV_IDS", "register_envs"]


def _entry_points(name: str, closed_loop: bool) -> tuple[str, str]:
    """The single and native vector classes of environment ``name``, by the package's naming:
    ``bottlegym.envs:PegInHoleEnv`` and ``bottlegym.vector:PegInHoleVectorEnv``, or both in
    ``bottlegym.control`` for the closed-loop environments."""
    single, vector = ("control", "control") if closed_loop else ("envs", "vector")
    return f"bottlegym.{single}:{name}Env", f"bottlegym.{vector}:{name}VectorEnv"


#: Each id of the Rust registry (``bottlegym_env::registry``, the one list of environments and
#: ids) with its entry points and default keywords: an id that pins a preset passes it, and
#: refuses another (``id_preset``).
_REGISTRY: dict[str, tuple[str, str, dict[str, Any]]] = {
    env_id: (*_entry_points(name, closed_loop), {} if preset is None else {"preset": preset, "id_preset": preset})
    for env_id, name, closed_loop, preset in _bottlegym.gym_ids()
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
