"""The evaluator of policies (issue #32): ``bottlegym.evaluation.evaluate_policy``, behind
``bottlegym.sb3.evaluate``. Episode ``e`` is a fresh ``reset(seed=seed + e)``, every episode
started is counted whatever its length (counting the first ``n`` to end favours short ones), and
the result does not depend on how many sub-environments run them; checked here against the same
episodes run one by one in single environments (an independent path)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from bottlegym import agents
from bottlegym.evaluation import evaluate_policy
from bottlegym.sb3 import FixedAction, evaluate

CONTROL = "bottlegym/PegInHoleControl-v0"


def one_by_one(env_id: str, action: np.ndarray, n: int, seed: int) -> tuple[list[float], list[bool], list[int]]:
    """The returns, verdicts and lengths of episodes ``seed + 0 .. n``, each in a new env."""
    returns, successes, lengths = [], [], []
    for e in range(n):
        env = gym.make(env_id, reward_mode="dense")
        env.reset(seed=seed + e)
        total, steps, done = 0.0, 0, False
        while not done:
            _, reward, terminated, truncated, info = env.step(action)
            total += reward
            steps += 1
            done = terminated or truncated
        returns.append(total)
        successes.append(bool(info["success"]))
        lengths.append(steps)
    return returns, successes, lengths


def test_every_started_episode_is_counted_whatever_its_length_and_the_env_count() -> None:
    # Straight down at full speed: the protective stop ends episodes after 4 to 10 steps,
    # depending on each episode's perception error, so their dense returns differ.
    action = np.zeros(6, np.float32)
    action[2] = -1.0
    n, seed = 7, 11
    returns, successes, lengths = one_by_one(CONTROL, action, n, seed)
    assert len(set(lengths)) > 1, lengths  # the lengths do vary
    for n_envs in (1, 3, 7, 50):
        result = evaluate(FixedAction(action), CONTROL, n, seed, n_envs=n_envs, reward_mode="dense")
        assert result["episodes"] == n
        assert result["mean_return"] == pytest.approx(np.mean(returns), rel=1e-12)
        assert result["success_rate"] == np.mean(successes)
    episodes = evaluate_policy(lambda obs: np.tile(action, (len(obs), 1)), CONTROL, n, seed, num_envs=3, reward_mode="dense").episodes
    assert [e.length for e in episodes] == lengths
    assert [e.seed for e in episodes] == [seed + e for e in range(n)]
    assert all("failure_cause" in e.info for e in episodes)


def test_fixed_sets_meet_the_same_episodes_as_the_parameter_evaluator() -> None:
    # One rule for policies (here) and parameter sets (bottlegym.agents.evaluate, in Rust).
    env = gym.make("bottlegym/PickUp-v1")
    physical = np.array([0.0025, -0.0275, np.radians(-7.5)])
    low, high = env.unwrapped.action_low, env.unwrapped.action_high
    action = (2 * (physical - low) / (high - low) - 1).astype(np.float64)
    policy = evaluate_policy(lambda obs: np.tile(action, (len(obs), 1)), "bottlegym/PickUp-v1", 12, 40, num_envs=5)
    # The physical action the environment steps, to the last bit (the round trip through the
    # normalized box moves it by 1e-17, which the contact physics would show).
    params = agents.evaluate("pick_up", env.unwrapped.to_physical(action), episodes=12, seed=40)
    assert policy.success_rate == params.success_rate[0]
    scores = [e.info["grasp_score"] for e in policy.episodes]
    assert np.mean(scores) == pytest.approx(params.mean_grasp_score[0], rel=1e-12)


def test_random_actions_do_not_depend_on_the_env_count_and_bad_counts_are_refused() -> None:
    one = evaluate_policy(None, "bottlegym/PegInHole-v1", 6, 3, num_envs=1)
    six = evaluate_policy(None, "bottlegym/PegInHole-v1", 6, 3, num_envs=6)
    assert [e.episode_return for e in one.episodes] == [e.episode_return for e in six.episodes]
    with pytest.raises(ValueError, match="episodes must be a positive int"):
        evaluate(None, CONTROL, 0)
    with pytest.raises(ValueError, match="num_envs must be a positive int"):
        evaluate_policy(None, CONTROL, 2, num_envs=0)


def test_episodes_is_the_keyword_and_n_episodes_still_works_with_a_warning() -> None:
    by_name = evaluate(None, "bottlegym/PegInHole-v1", episodes=4, seed=2, n_envs=2)
    with pytest.warns(DeprecationWarning, match="episodes="):
        old = evaluate(None, "bottlegym/PegInHole-v1", n_episodes=4, seed=2, n_envs=2)
    assert old == by_name and by_name["episodes"] == 4


def test_a_given_vector_env_may_have_more_sub_environments_than_episodes() -> None:
    from gymnasium.vector import AutoresetMode

    envs = gym.make_vec(
        "bottlegym/PegInHole-v1", num_envs=4, vectorization_mode="vector_entry_point", autoreset_mode=AutoresetMode.DISABLED
    )
    few = evaluate_policy(None, envs, episodes=2, seed=40)
    alone = evaluate_policy(None, "bottlegym/PegInHole-v1", episodes=2, seed=40, num_envs=1)
    assert [e.seed for e in few.episodes] == [40, 41]
    assert [(e.success, e.episode_return) for e in few.episodes] == [(e.success, e.episode_return) for e in alone.episodes]
    envs.close()
