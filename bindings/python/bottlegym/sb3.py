"""A stable-baselines3 ``VecEnv`` over the native vector environments (needs stable-baselines3).

stable-baselines3 resets a finished sub-environment within the step that ended it and expects
one info dict per sub-environment, with the last observation under ``"terminal_observation"``.
``Sb3VecEnv`` runs a ``BottlegymVectorEnv`` in ``SAME_STEP`` autoreset mode and builds those
dicts; the stepping itself stays one native call over all sub-environments.

>>> from stable_baselines3 import PPO
>>> from bottlegym.sb3 import make_sb3_vec_env
>>> venv = make_sb3_vec_env("bottlegym/PegInHole-v0", n_envs=4, seed=0)
>>> model = PPO("MlpPolicy", venv, n_steps=16, batch_size=32, seed=0).learn(64)
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from gymnasium.vector import AutoresetMode
from numpy.typing import NDArray
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import (
    VecEnvIndices,
    VecEnvObs,
    VecEnvStepReturn,
)

from bottlegym._bottlegym import ConfigError, vector_seeds
from bottlegym.evaluation import Predictor, evaluate_policy
from bottlegym.vector import BottlegymVectorEnv

__all__ = ["FixedAction", "Sb3VecEnv", "evaluate", "make_sb3_vec_env", "start_at"]

#: Step-info keys copied into each sub-environment's SB3 info dict (besides ``is_success``).
INFO_KEYS = ("success", "max_force_n", "crate_displacement_m", "grasp_score", "failure_cause")


class Sb3VecEnv(VecEnv):
    """stable-baselines3's ``VecEnv`` interface over a native bottlegym vector environment.

    Each step's info dicts carry ``terminal_observation`` and ``TimeLimit.truncated`` for the
    sub-environments whose episode ended (SB3's convention), ``is_success`` (for SB3's success
    rate logging) and the step-info keys of ``INFO_KEYS`` that the environment reports.

    Args:
        env: the vector environment; its ``autoreset_mode`` must be ``SAME_STEP``, as in SB3.

    Raises:
        ConfigError: ``env`` is not a bottlegym vector environment in ``SAME_STEP`` mode.
    """

    def __init__(self, env: BottlegymVectorEnv) -> None:
        if not isinstance(env, BottlegymVectorEnv):
            raise ConfigError(
                f"Sb3VecEnv needs a bottlegym vector environment, got {type(env).__name__}"
            )
        if env.autoreset_mode is not AutoresetMode.SAME_STEP:
            raise ConfigError(
                "Sb3VecEnv needs autoreset_mode=AutoresetMode.SAME_STEP (SB3 resets within "
                f"the step), got {env.autoreset_mode}"
            )
        self.env = env
        self._actions: NDArray[Any] | None = None
        self._seed: int | None = None
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        """Seeds the next ``reset``: sub-environment ``i`` gets ``seed + i`` (as in SB3's own).

        Returns:
            The sub-environments' seeds.
        """
        if seed is None:
            seed = int(np.random.randint(0, np.iinfo(np.uint32).max, dtype=np.uint32))
        self._seed = seed
        return vector_seeds(seed, self.num_envs)

    def reset(self) -> VecEnvObs:
        """Resets every sub-environment, with the seed and options set before, if any."""
        options = self._options[0] if self._options and self._options[0] else None
        observations, _ = self.env.reset(seed=self._seed, options=options)
        self._seed = None
        self._reset_seeds()
        self._reset_options()
        return observations

    def step_async(self, actions: np.ndarray) -> None:
        """Stores the actions of the next ``step_wait``."""
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        """Steps every sub-environment with the stored actions (one native call)."""
        if self._actions is None:
            raise ConfigError("step_wait() without step_async()")
        observations, rewards, terminated, truncated, info = self.env.step(
            np.asarray(self._actions, dtype=np.float32)
        )
        self._actions = None
        dones = np.logical_or(terminated, truncated)
        # A sub-environment whose episode ended reports its last step in ``final_info`` (its
        # ``info`` is already the next episode's reset info); the others report in ``info``.
        final_info: dict[str, Any] | None = info.get("final_info")
        final_obs = info.get("final_obs")
        infos: list[dict[str, Any]] = []
        for i in range(self.num_envs):
            entry: dict[str, Any] = {}
            step_info = final_info if dones[i] and final_info is not None else info
            if dones[i]:
                entry["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
                if final_obs is not None:
                    entry["terminal_observation"] = final_obs[i]
            for key in INFO_KEYS:
                mask = step_info.get(f"_{key}")
                if key in step_info and mask is not None and mask[i]:
                    entry[key] = step_info[key][i]
            if "success" in entry:
                entry["is_success"] = bool(entry["success"])
            infos.append(entry)
        return observations, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        """Closes the vector environment."""
        self.env.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """The vector environment's attribute ``attr_name``, once per selected sub-environment."""
        value = getattr(self.env, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Sets an attribute of the vector environment (shared by every sub-environment)."""
        setattr(self.env, attr_name, value)

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        """Calls a method of the vector environment once, repeated per selected index."""
        result = getattr(self.env, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(
        self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None
    ) -> list[bool]:
        """``False`` for every sub-environment: native sub-environments have no wrappers."""
        return [False for _ in self._get_indices(indices)]

    def _get_indices(self, indices: VecEnvIndices) -> Iterable[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices


def make_sb3_vec_env(
    env_id: str,
    n_envs: int = 1,
    seed: int | None = None,
    *,
    wrapper: Callable[[VecEnv], VecEnv] | None = None,
    **kwargs: Any,
) -> VecEnv:
    """A stable-baselines3 ``VecEnv`` of ``n_envs`` native sub-environments of ``env_id``.

    Args:
        env_id: a bottlegym id, e.g. ``"bottlegym/PegInHole-v0"``.
        n_envs: the number of sub-environments.
        seed: the base seed of the first ``reset`` (sub-environment ``i`` gets
            ``seed + i``); ``None`` for a random one.
        wrapper: applied to the ``Sb3VecEnv``, e.g. ``stable_baselines3.common.vec_env.VecMonitor``.
        **kwargs: the environment's keywords (``config``, ``noise_model``, ``noise``,
            ``num_threads``).

    Returns:
        The SB3 vector environment.
    """
    env = gym.make_vec(
        env_id,
        num_envs=n_envs,
        vectorization_mode="vector_entry_point",
        autoreset_mode=AutoresetMode.SAME_STEP,
        **kwargs,
    )
    venv: VecEnv = Sb3VecEnv(env.unwrapped)  # type: ignore[arg-type]
    if seed is not None:
        venv.seed(seed)
    return wrapper(venv) if wrapper is not None else venv


class FixedAction:
    """A ``Predictor`` that answers every observation with one action: a fixed parameter set,
    such as the KDE agent's optimum, evaluated on the same episodes as a trained policy.

    Args:
        action: the normalized action (``env.to_normalized(physical)``).
    """

    def __init__(self, action: Any) -> None:
        self.action = np.asarray(action, dtype=np.float32)

    def predict(
        self, observation: np.ndarray, deterministic: bool = True
    ) -> tuple[np.ndarray, None]:
        """``action`` once per row of ``observation``."""
        return np.tile(self.action, (len(observation), 1)), None


def evaluate(
    policy: Predictor | None,
    env_id: str,
    episodes: int = 100,
    seed: int = 0,
    *,
    deterministic: bool = True,
    n_envs: int = 50,
    **kwargs: Any,
) -> dict[str, float]:
    """Success rate and mean return of ``policy`` over ``episodes`` held-out episodes:
    ``bottlegym.evaluation.evaluate_policy`` (episode ``e`` a fresh ``reset(seed=seed + e)``,
    every episode counted whatever its length, the result independent of ``n_envs``).

    Args:
        policy: a model with SB3's ``predict``, or ``None`` for uniformly random actions (the
            baseline).
        env_id: a bottlegym id.
        episodes: the number of episodes (``episodes=``, as ``bottlegym.agents.evaluate``;
            the earlier ``n_episodes=`` still works, with a ``DeprecationWarning``).
        seed: the base seed of the evaluation episodes (use one the training never saw).
        deterministic: passed to ``predict``.
        n_envs: sub-environments stepped together (SB3's name for it, as in
            ``make_sb3_vec_env``).
        **kwargs: the environment's keywords (``config``, ``noise_model``, ``noise``).

    Returns:
        ``{"success_rate", "mean_return", "episodes"}``.
    """
    if "n_episodes" in kwargs:
        warnings.warn("evaluate(n_episodes=) is now episodes=", DeprecationWarning, stacklevel=2)
        episodes = kwargs.pop("n_episodes")
    result = evaluate_policy(
        policy, env_id, episodes, seed, num_envs=n_envs, deterministic=deterministic, **kwargs
    )
    return {
        "success_rate": result.success_rate,
        "mean_return": result.mean_return,
        "episodes": float(len(result.episodes)),
    }


def start_at(model: PPO | SAC, action: Any) -> None:
    """Re-initialises the output layer of a fresh PPO or SAC model so that its deterministic
    action is ``action`` for every observation (to within about 1e-2 per component).

    PPO's deterministic action is the Gaussian mean ``policy.action_net(latent)`` (clipped to the
    box; ``tanh`` of it with ``squash_output``), SAC's is ``tanh(actor.mu(latent))`` rescaled to
    the box. The output layer's bias becomes the action (its ``atanh`` when squashed, clipped to
    ±0.999) and its weight is multiplied by 0.01, so the mean barely depends on the observation
    while the gradients into the hidden layers stay alive. Nothing else changes: PPO's
    ``log_std``, SAC's ``log_std`` layer and critics (SAC has no target actor). With gSDE and
    ``clip_mean``, SAC's actions stay within ±``tanh(clip_mean)``.

    Args:
        model: a freshly constructed ``PPO`` or ``SAC`` model with a ``Box`` action space.
        action: the normalized action, a point of ``[-1, 1]`` of the action space's shape
            (``env.to_normalized(physical)``).

    Raises:
        TypeError: ``model`` is not a PPO or SAC model, or its action space is not a bounded
            ``Box``.
        ValueError: ``action`` has the wrong shape, or a value outside ``[-1, 1]`` or NaN.
    """
    # An untrained policy's deterministic action sits at the centre of the box (its output layer
    # starts near zero). Where the centre already succeeds, a learning benchmark that starts
    # there shows nothing; starting at a chosen (bad) action makes improvement measurable.
    if not isinstance(model, (PPO, SAC)):
        raise TypeError(f"start_at needs a PPO or SAC model, got {type(model).__name__}")
    space = model.action_space
    if not isinstance(space, spaces.Box) or not space.is_bounded():
        raise TypeError(f"start_at needs a bounded Box action space, got {space}")
    target = np.asarray(action, dtype=np.float64)
    if target.shape != space.shape or not np.all(np.abs(target) <= 1.0):  # NaN fails too
        raise ValueError(
            f"action must be a normalized action of shape {space.shape} with values in "
            f"[-1, 1], got {np.asarray(action).tolist()!r} (shape {target.shape})"
        )
    policy = model.policy
    if isinstance(model, SAC):
        layer = model.actor.mu
        if isinstance(layer, torch.nn.Sequential):  # gSDE with clip_mean: Linear, Hardtanh
            layer = layer[0]
    else:
        layer = policy.action_net
    if policy.squash_output:  # tanh, then rescaled from [-1, 1] to the box
        bias = np.arctanh(np.clip(target, -0.999, 0.999))
    else:  # the mean itself, clipped to the box
        bias = policy.unscale_action(target)
    with torch.no_grad():
        layer.weight.mul_(0.01)
        layer.bias.copy_(torch.as_tensor(bias.reshape(-1), dtype=layer.bias.dtype))
