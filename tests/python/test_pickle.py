"""Environments pickle (issue #20): a copy goes on drawing the same episodes as the original, so
Ray and stable-baselines3's ``SubprocVecEnv`` can ship them."""

from __future__ import annotations

import pickle
from typing import Any

import cloudpickle
import gymnasium as gym
import numpy as np
import pytest

import bottlegym
from bottlegym._bottlegym import NativeEnv, NativeVectorEnv


def same(a: Any, b: Any) -> None:
    """Observations, rewards and infos equal bit for bit."""
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            same(a[k], b[k])
    elif isinstance(a, (tuple, list)):
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            same(x, y)
    elif isinstance(a, np.ndarray) and a.dtype == object:
        assert a.shape == b.shape
        for x, y in zip(a.ravel(), b.ravel(), strict=True):
            same(x, y)
    elif isinstance(a, np.ndarray):
        np.testing.assert_array_equal(a, b)
    else:
        assert a == b or (a != a and b != b), (a, b)  # NaN equals NaN here


@pytest.mark.parametrize("env_id", ["bottlegym/PegInHole-v1", "bottlegym/PickUp-v1"])
def test_a_pickled_one_step_env_draws_the_same_episodes(env_id: str) -> None:
    env = gym.make(env_id)
    env.reset(seed=11)
    copy = pickle.loads(pickle.dumps(env))
    action = np.full(env.action_space.shape, 0.1, dtype=np.float32)
    # The running episode runs again in the copy, then both streams go on together.
    same(env.step(action), copy.step(action))
    for _ in range(3):
        same(env.reset(), copy.reset())
        same(env.step(action), copy.step(action))


def test_the_stream_is_really_carried() -> None:
    """A copy built from the configuration alone (no state) would start the stream over."""
    env = bottlegym.PegInHoleEnv()
    env.reset(seed=5)
    for _ in range(4):
        env.reset()
    copy = pickle.loads(pickle.dumps(env))
    fresh = bottlegym.PegInHoleEnv()
    fresh.reset(seed=5)
    expected, _ = env.reset()
    got, _ = copy.reset()
    np.testing.assert_array_equal(got, expected)
    assert not np.array_equal(fresh.reset()[0], expected)


def test_an_env_pickled_before_its_first_reset() -> None:
    env = bottlegym.PickUpEnv(noise_model="isotropic")
    copy = cloudpickle.loads(cloudpickle.dumps(env))
    same(env.reset(seed=2), copy.reset(seed=2))
    assert copy._native.config_toml == env._native.config_toml


def test_the_native_classes_pickle_with_their_module() -> None:
    native = NativeEnv("PegInHole", [{"noise": {"model": "none"}}], "robot")
    cls, args, state = native.__reduce__()
    assert cls is NativeEnv and cls.__module__ == "bottlegym._bottlegym"
    assert args[0] == "PegInHole" and args[2] == "robot" and state == (0, 0, False)
    native.reset(7)
    assert native.__reduce__()[2][:2] == (7, 1)
    copy = pickle.loads(pickle.dumps(native))
    assert copy.config_toml == native.config_toml


def test_a_pickled_control_env_needs_a_reset_and_goes_on_with_the_stream() -> None:
    env = gym.make("bottlegym/PegInHoleControl-v0")
    env.reset(seed=4)
    for _ in range(5):
        env.step(np.zeros(6, dtype=np.float32))
    copy = pickle.loads(pickle.dumps(env))
    with pytest.raises(bottlegym.ResetNeeded):
        copy.step(np.zeros(6, dtype=np.float32))
    same(env.reset(), copy.reset())
    for _ in range(3):
        same(env.step(np.zeros(6, dtype=np.float32)), copy.step(np.zeros(6, dtype=np.float32)))


@pytest.mark.parametrize("mode", [gym.vector.AutoresetMode.SAME_STEP, gym.vector.AutoresetMode.NEXT_STEP])
def test_a_pickled_vector_env_goes_on_as_the_original(mode: gym.vector.AutoresetMode) -> None:
    env = bottlegym.PegInHoleVectorEnv(3, autoreset_mode=mode, num_threads=1)
    env.reset(seed=9)
    actions = np.full((3, 2), -0.2, dtype=np.float32)
    env.step(actions)
    copy = pickle.loads(pickle.dumps(env))
    assert isinstance(copy._native, NativeVectorEnv)
    for _ in range(3):
        same(env.step(actions), copy.step(actions))


def test_sb3_subproc_vec_env_ships_built_envs() -> None:
    """``SubprocVecEnv`` pickles its env functions (with cloudpickle) into each worker process;
    functions that return an already built environment ship the environment itself."""
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    built = [gym.make("bottlegym/PegInHole-v1") for _ in range(2)]
    fns = [lambda e=e: e for e in built]
    sub = SubprocVecEnv(fns, start_method="spawn")
    local = DummyVecEnv([lambda e=e: pickle.loads(pickle.dumps(e)) for e in built])
    try:
        sub.seed(3)
        local.seed(3)
        same(sub.reset(), local.reset())
        actions = np.array([[0.1, 0.2], [-0.3, 0.0]], dtype=np.float32)
        obs_s, rew_s, done_s, _ = sub.step(actions)
        obs_l, rew_l, done_l, _ = local.step(actions)
        same((obs_s, rew_s, done_s), (obs_l, rew_l, done_l))
    finally:
        sub.close()
