"""Seeding: same seed same results (bitwise), different seeds different noise."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from helpers import ACT_DIM, random_actions


def _rollout(env_id: str, seed: int | None, episodes: int = 3) -> list[tuple]:
    env = gym.make(env_id).unwrapped
    actions = random_actions(episodes, ACT_DIM[env_id], seed=99)
    results = []
    for k, a in enumerate(actions):
        obs, reset_info = env.reset(seed=seed if k == 0 else None)
        obs_after, reward, terminated, truncated, info = env.step(a)
        results.append((obs, reset_info, obs_after, reward, terminated, truncated, info))
    return results


def _assert_equal(a: list[tuple], b: list[tuple]) -> None:
    for ep_a, ep_b in zip(a, b, strict=True):
        for x, y in zip(ep_a, ep_b, strict=True):
            if isinstance(x, dict):
                assert x.keys() == y.keys()
                for key in x:
                    np.testing.assert_array_equal(x[key], y[key], err_msg=key)
            else:
                np.testing.assert_array_equal(x, y)


def test_same_seed_same_episodes_bitwise(env_id: str) -> None:
    _assert_equal(_rollout(env_id, 42), _rollout(env_id, 42))


def test_different_seeds_draw_different_noise(env_id: str) -> None:
    a = _rollout(env_id, 1, episodes=1)[0]
    b = _rollout(env_id, 2, episodes=1)[0]
    assert a[1]["seed"] != b[1]["seed"]
    assert not np.array_equal(a[0], b[0]), "observations"
    perceived = [k for k in a[1] if k.startswith("perceived_")]
    assert any(not np.array_equal(a[1][k], b[1][k]) for k in perceived), "perceived poses"


def test_unseeded_runs_differ(env_id: str) -> None:
    a = gym.make(env_id).unwrapped.reset()[1]["seed"]
    b = gym.make(env_id).unwrapped.reset()[1]["seed"]
    assert a != b


def test_episodes_after_a_seeded_reset_are_reproducible(env_id: str) -> None:
    env = gym.make(env_id).unwrapped
    env.reset(seed=5)
    seeds_1 = [env.reset()[1]["seed"] for _ in range(3)]
    env.reset(seed=5)
    seeds_2 = [env.reset()[1]["seed"] for _ in range(3)]
    assert seeds_1 == seeds_2 and len(set(seeds_1)) == 3


def test_reseeding_the_same_env_repeats_the_episode(env_id: str) -> None:
    env = gym.make(env_id).unwrapped
    a = env.action_space.sample()
    env.reset(seed=3)
    first = env.step(a)
    env.reset(seed=3)
    second = env.step(a)
    np.testing.assert_array_equal(first[0], second[0])
    assert first[1] == second[1]
    for key in first[4]:
        np.testing.assert_array_equal(first[4][key], second[4][key], err_msg=key)
