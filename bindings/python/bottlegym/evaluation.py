"""The evaluator of policies: held-out episodes, one seeding rule, every episode counted.

``evaluate_policy`` runs ``episodes`` episodes of a bottlegym id. Episode ``e`` is a fresh
``reset(seed=seed + e)``: the rule of the Rust agents crate (``evaluation_seed``), which
``bottlegym.agents.evaluate`` follows for fixed parameter sets, so a trained policy and the KDE
optimum meet the same episodes (common random numbers). Every episode started is counted,
whatever its length: counting the first ``episodes`` to end would favour short episodes. Which
sub-environment runs which episode does not change any episode, so the result does not depend on
``num_envs`` (for a policy that answers each observation on its own: a batched network may round
differently for another batch size).

>>> from bottlegym.evaluation import evaluate_policy
>>> result = evaluate_policy(None, "bottlegym/PegInHole-v1", episodes=4, seed=1_000_000)
>>> len(result.episodes), 0.0 <= result.success_rate <= 1.0
(4, True)

``bottlegym.sb3.evaluate`` is this evaluator with SB3's ``predict``; the RLlib example calls it
with a function of the observations.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, Union

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from bottlegym._bottlegym import evaluation_seeds

__all__ = ["Episode", "Evaluation", "evaluate_policy"]


class Predictor(Protocol):
    """Anything with stable-baselines3's ``predict``: a trained model or its policy."""

    def predict(self, observation: np.ndarray, deterministic: bool = ...) -> tuple[np.ndarray, Any]:
        """The actions for a batch of observations."""
        ...


#: A policy: SB3's ``predict``, a function of a batch of observations returning a batch of
#: normalized actions, or ``None`` for uniformly random actions (the baseline).
Policy = Union[Predictor, Callable[[np.ndarray], Any], None]


@dataclass(frozen=True)
class Episode:
    """One evaluated episode.

    Attributes:
        index: its number in the evaluation, from 0.
        seed: the seed it was reset with (``seed + index``).
        success: the task's verdict at the episode's end.
        episode_return: the sum of its rewards.
        length: its steps.
        info: the scalar entries of its last step's info (``failure_cause``, ``max_force_n``, ...).
    """

    index: int
    seed: int
    success: bool
    episode_return: float
    length: int
    info: dict[str, Any] = field(repr=False)


@dataclass(frozen=True)
class Evaluation:
    """The episodes of one evaluation, in their order."""

    episodes: list[Episode]

    @property
    def successes(self) -> int:
        """How many episodes succeeded."""
        return sum(e.success for e in self.episodes)

    @property
    def success_rate(self) -> float:
        """The share of episodes that succeeded."""
        return self.successes / len(self.episodes)

    @property
    def mean_return(self) -> float:
        """The mean of the episodes' returns."""
        return float(np.mean([e.episode_return for e in self.episodes]))


def evaluate_policy(
    policy: Policy,
    env_id: str | VectorEnv,
    episodes: int = 100,
    seed: int = 0,
    *,
    num_envs: int = 50,
    deterministic: bool = True,
    **kwargs: Any,
) -> Evaluation:
    """Runs ``episodes`` episodes of ``env_id``, episode ``e`` reset with ``seed + e``.

    Args:
        policy: an object with SB3's ``predict`` (called with ``deterministic``), a function of
            a batch of observations returning a batch of normalized actions, or ``None`` for
            uniformly random actions, episode ``e``'s drawn from a generator seeded
            ``(seed, e)``.
        env_id: a bottlegym id, or a bottlegym vector environment made with
            ``autoreset_mode=AutoresetMode.DISABLED`` to run on (kept open, for evaluations
            that repeat; its sub-environments are then ``num_envs`` and ``kwargs`` must be empty).
        episodes: the number of episodes, at least 1.
        seed: the base seed (use one the training never saw).
        num_envs: sub-environments stepped together (at most ``episodes`` are made).
        deterministic: passed to ``predict``.
        **kwargs: the environment's keywords (``preset``, ``config``, ``noise_model``, ...).

    Returns:
        The episodes, in the order of their index.

    Raises:
        ValueError: ``episodes`` or ``num_envs`` is not a positive int, or a given vector
            environment autoresets or comes with keywords.
    """
    for name, value in (("episodes", episodes), ("num_envs", num_envs)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise ValueError(f"{name} must be a positive int, got {value!r}")
    episodes = int(episodes)
    given = isinstance(env_id, VectorEnv)
    if given:
        if env_id.metadata.get("autoreset_mode") is not AutoresetMode.DISABLED or kwargs:
            raise ValueError(
                "a vector environment to evaluate on needs autoreset_mode=AutoresetMode.DISABLED "
                f"and no keywords (got {env_id.metadata.get('autoreset_mode')}, {sorted(kwargs)})"
            )
        env = env_id
    else:
        env = gym.make_vec(
            env_id,
            num_envs=min(int(num_envs), episodes),
            vectorization_mode="vector_entry_point",
            autoreset_mode=AutoresetMode.DISABLED,
            **kwargs,
        )
    try:
        seeds = evaluation_seeds(seed, episodes)
        return Evaluation(_run(env, _actions(policy, env, seed, deterministic), seeds, episodes))
    finally:
        if not given:  # a given environment stays open for the next evaluation
            env.close()


def _actions(
    policy: Policy, env: Any, seed: int, deterministic: bool
) -> Callable[[np.ndarray, Sequence[int]], np.ndarray]:
    """``policy`` as a function of the observations and the episodes each row belongs to."""
    if policy is None:
        rngs: dict[int, np.random.Generator] = {}
        shape = env.single_action_space.shape

        def random(observations: np.ndarray, running: Sequence[int]) -> np.ndarray:
            rows = [rngs.setdefault(e, np.random.default_rng((seed, e))) for e in running]
            return np.stack([rng.uniform(-1, 1, size=shape) for rng in rows]).astype(np.float32)

        return random
    if hasattr(policy, "predict"):
        return lambda observations, _: policy.predict(observations, deterministic=deterministic)[0]
    return lambda observations, _: policy(observations)


def _run(
    env: Any,
    act: Callable[[np.ndarray, Sequence[int]], np.ndarray],
    seeds: Sequence[int],
    episodes: int,
) -> list[Episode]:
    n = env.num_envs
    running = list(range(n))  # the episode each sub-environment runs
    next_episode = n
    returns, lengths = np.zeros(n), np.zeros(n, dtype=np.int64)
    done: dict[int, Episode] = {}
    # More sub-environments than episodes: the spare ones run episodes that are dropped.
    observations, _ = env.reset(seed=[seeds[e % episodes] for e in running])
    while len(done) < episodes:
        actions = np.asarray(act(observations, running))
        if actions.dtype.kind != "f":
            actions = actions.astype(np.float64)
        observations, rewards, terminated, truncated, info = env.step(actions)
        returns += rewards
        lengths += 1
        ended = np.logical_or(terminated, truncated)
        for i in np.flatnonzero(ended):
            e = running[i]
            if e < episodes:
                done[e] = Episode(
                    index=e,
                    seed=seeds[e],
                    success=bool(info["success"][i]),
                    episode_return=float(returns[i]),
                    length=int(lengths[i]),
                    info=_scalars(info, i),
                )
            running[i] = next_episode
            next_episode += 1
        if ended.any() and len(done) < episodes:
            # Once every episode has started, a sub-environment that ends runs a spare episode
            # (the vector environment steps all of them), which is dropped: its seed is any.
            reset = [seeds[e % episodes] if ended[i] else None for i, e in enumerate(running)]
            observations, _ = env.reset(seed=reset, options={"reset_mask": ended})
            returns[ended], lengths[ended] = 0.0, 0
    return [done[e] for e in range(episodes)]


def _scalars(info: dict[str, Any], i: int) -> dict[str, Any]:
    """Sub-environment ``i``'s scalar entries of a vector info."""
    out: dict[str, Any] = {}
    for key, values in info.items():
        mask = info.get("_" + key)
        if key.startswith("_") or (mask is not None and not mask[i]):
            continue
        value = values[i] if isinstance(values, np.ndarray) and values.ndim == 1 else None
        if value is not None:
            out[key] = value.item() if isinstance(value, np.generic) else value
    return out
