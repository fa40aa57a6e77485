"""Scripted policies for the control environments (``bottlegym.control``).

``PaperPrimitive`` is the paper's one-step action run step by step: with the KDE optimum it
succeeds as often as the one-step environment on the same seeds (the two kinds of environment
are one world). ``SpiralSearch`` uses the wrist's force reading to find the hole by touch. Both
are the Rust crate's (``bottlegym_env::control``); these classes only call them.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from bottlegym._bottlegym import NativeSpiralSearch
from bottlegym.control import ControlEnv

__all__ = ["PaperPrimitive", "SpiralSearch"]


def _control_env(env: gym.Env[Any, Any]) -> ControlEnv:
    inner = env.unwrapped
    if not isinstance(inner, ControlEnv):
        raise TypeError(
            f"the scripted policies need a control environment (bottlegym/PegInHoleControl-v0, "
            f"bottlegym/PickUpControl-v0, bottlegym/BottleDepositControl-v0), got "
            f"{type(inner).__name__}"
        )
    return inner


class _ScriptedPolicy:
    """What the scripted policies share: they are called with an observation, and answer
    stable-baselines3's ``predict`` too, for evaluation code written for SB3 policies."""

    def __call__(self, observation: NDArray[Any]) -> NDArray[np.float32]:
        raise NotImplementedError

    def predict(
        self,
        observation: NDArray[Any],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        """Stable-baselines3's ``predict``: the next action, and ``state`` unchanged."""
        return self(observation), state


class PaperPrimitive(_ScriptedPolicy):
    """The paper's primitive with one-step action ``params`` as a policy of ``env``.

    At the first step of each episode it plans the one-step action's path from what the robot
    perceived (the episode's perception error, without the per-step jitter) and its own TCP, and
    then commands it step by step; once the path is done it holds still. Open loop, as the
    paper's robot: it never looks at the observation again.

    Args:
        env: a control environment (or a wrapper of one).
        params: the physical one-step action, SI units: ``[x_pih_m, phi_pih_rad]`` for
            Peg-in-Hole, ``[h_pu_m, x_pu_m, phi_pu_rad]`` for Pick-Up (e.g. the KDE optimum),
            all five for the deposit (Pick-Up's, then Peg-in-Hole's; each stage is planned at
            its start, when its ``elapsed_fraction`` is 0).

    Raises:
        TypeError: ``env`` is not a control environment.

    >>> import gymnasium as gym, math
    >>> import bottlegym
    >>> from bottlegym.policies import PaperPrimitive
    >>> env = gym.make("bottlegym/PegInHoleControl-v0")
    >>> policy = PaperPrimitive(env, [0.0035, math.radians(5)])
    >>> obs, info = env.reset(seed=0)
    >>> done = False
    >>> while not done:
    ...     obs, reward, terminated, truncated, info = env.step(policy(obs))
    ...     done = terminated or truncated
    >>> info["failure_cause"] in ("none", "stuck", "stopped", "off_axis", "tilted")
    True
    """

    def __init__(self, env: gym.Env[Any, Any], params: Sequence[float]) -> None:
        self._env = _control_env(env)
        self.params = np.asarray(params, dtype=np.float64)
        self._elapsed = self._env.observation_names.index("elapsed_fraction")
        self._actions: NDArray[np.float64] = np.zeros((0, 6))
        self._next = 0

    def reset(self) -> None:
        """Plans the environment's current episode (done by itself at each episode's first step)."""
        self._actions = self._env.primitive_actions(self.params)
        self._next = 0

    def __call__(self, observation: NDArray[Any]) -> NDArray[np.float32]:
        """The next normalized action (``float32``, shape ``(6,)``)."""
        if float(observation[self._elapsed]) == 0.0:
            self.reset()
        if self._next < len(self._actions):
            action = self._actions[self._next]
        else:
            action = np.zeros(6)
        self._next += 1
        return action.astype(np.float32)



class SpiralSearch(_ScriptedPolicy):
    """A force-guided Peg-in-Hole search: descend along the perceived hole axis at 1 mm per
    step; when the wrist feels the rim (its upward force 6 N above the start's reading) rather
    than the bottle entering, lift 2 mm, move on along an Archimedean spiral (2 mm pitch) in the
    perceived hole plane and probe down again; hold once the bottom is 20 mm deep.

    Args:
        env: ``bottlegym/PegInHoleControl-v0`` with ``obs_mode="state+ft"`` (or a wrapper).

    Raises:
        TypeError: ``env`` is not a control environment.
        ConfigError: its observation has no force reading, or it is not Peg-in-Hole.
    """

    def __init__(self, env: gym.Env[Any, Any]) -> None:
        inner = _control_env(env)
        self._native = NativeSpiralSearch(inner.observation_names, inner.action_high)

    def __call__(self, observation: NDArray[Any]) -> NDArray[np.float32]:
        """The next normalized action (``float32``, shape ``(6,)``)."""
        obs = np.asarray(observation, dtype=np.float64)
        return self._native.act(obs).astype(np.float32)
