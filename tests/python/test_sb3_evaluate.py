"""``bottlegym.sb3.evaluate`` counts every episode it starts (issue #32): sub-environment ``i``
runs the first ``(n + i) // n_envs`` episodes of the seed ``seed + i``, whatever their lengths.
Counting the first ``n`` episodes to end instead favours short ones; checked here against the
same episodes run one by one in single environments (an independent path)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from bottlegym.sb3 import FixedAction, episode_targets, evaluate

CONTROL = "bottlegym/PegInHoleControl-v0"


def one_by_one(env_id: str, action: np.ndarray, n: int, n_envs: int, seed: int) -> tuple[list[float], list[bool]]:
    """The returns and verdicts of the episodes ``evaluate`` must count, run in single envs."""
    returns, successes = [], []
    for i, k in enumerate(episode_targets(n, n_envs)):
        env = gym.make(env_id, reward_mode="dense")
        for episode in range(k):
            env.reset(seed=seed + i if episode == 0 else None)
            total, done = 0.0, False
            while not done:
                _, reward, terminated, truncated, info = env.step(action)
                total += reward
                done = terminated or truncated
            returns.append(total)
            successes.append(bool(info["success"]))
    return returns, successes


def test_every_started_episode_is_counted_whatever_its_length() -> None:
    # Straight down at full speed: the protective stop ends episodes after 4 to 10 steps,
    # depending on each episode's perception error, so their dense returns differ.
    action = np.zeros(6, np.float32)
    action[2] = -1.0
    n, n_envs, seed = 7, 3, 11
    returns, successes = one_by_one(CONTROL, action, n, n_envs, seed)
    assert len(set(np.round(returns, 9))) > 2, returns  # the lengths do vary
    result = evaluate(FixedAction(action), CONTROL, n, seed, n_envs=n_envs, reward_mode="dense")
    assert result["episodes"] == n
    assert result["mean_return"] == pytest.approx(np.mean(returns), rel=1e-12)
    assert result["success_rate"] == np.mean(successes)


def test_targets_split_the_episodes_as_sb3_does() -> None:
    assert episode_targets(7, 3) == [2, 2, 3]
    assert sum(episode_targets(100, 50)) == 100
    with pytest.raises(ValueError, match="episodes must be a positive int"):
        evaluate(None, CONTROL, 0)


def test_episodes_is_the_keyword_and_n_episodes_still_works_with_a_warning() -> None:
    by_name = evaluate(None, "bottlegym/PegInHole-v1", episodes=4, seed=2, n_envs=2)
    with pytest.warns(DeprecationWarning, match="episodes="):
        old = evaluate(None, "bottlegym/PegInHole-v1", n_episodes=4, seed=2, n_envs=2)
    assert old == by_name and by_name["episodes"] == 4
