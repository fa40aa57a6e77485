"""The native vector environments: layout, autoreset modes, seeding, threads, and alignment with
N single environments stepped one by one (envpool-style)."""

from __future__ import annotations

import threading
import time

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import bottlegym
from helpers import ACT_DIM, OBS_DIM, random_actions

N = 4


def _singles(env_id: str) -> list[bottlegym.BottlegymEnv]:
    """N single environments."""
    return [gym.make(env_id).unwrapped for _ in range(N)]


def _assert_info_row(vector_info: dict, i: int, single_info: dict) -> None:
    """Sub-environment i's entries of a vector info equal a single environment's info."""
    for key, value in single_info.items():
        assert vector_info[f"_{key}"][i], key
        np.testing.assert_array_equal(vector_info[key][i], value, err_msg=key)


@pytest.mark.one_step
def test_make_vec_layout(env_id: str) -> None:
    envs = gym.make_vec(env_id, num_envs=N)
    dim = ACT_DIM[env_id]
    assert envs.num_envs == N
    assert envs.single_action_space == gym.spaces.Box(-1, 1, (dim,), np.float32)
    assert envs.action_space.shape == (N, dim) and envs.observation_space.shape == (N, OBS_DIM[env_id])
    obs, info = envs.reset(seed=0)
    assert obs.shape == (N, OBS_DIM[env_id]) and obs.dtype == np.float32 and obs in envs.observation_space
    assert info["seed"].dtype == np.uint64 and info["_seed"].all()
    obs, rewards, terminated, truncated, info = envs.step(envs.action_space.sample())
    assert obs.dtype == np.float32 and rewards.dtype == np.float64
    assert terminated.dtype == np.bool_ and truncated.dtype == np.bool_
    assert rewards.shape == terminated.shape == truncated.shape == (N,)
    assert info["success"].dtype == np.bool_ and info["params"].shape == (N, dim)
    assert info["_success"].all()


def test_vector_env_equals_n_single_envs_next_step(env_id: str) -> None:
    base = 123
    envs = gym.make_vec(env_id, num_envs=N)
    singles = _singles(env_id)
    obs, info = envs.reset(seed=base)
    for i, env in enumerate(singles):
        o, inf = env.reset(seed=base + i)
        np.testing.assert_array_equal(obs[i], o)
        _assert_info_row(info, i, inf)
    pending_reset = np.zeros(N, np.bool_)
    for actions in random_actions(6 * N, ACT_DIM[env_id], seed=7).reshape(6, N, -1):
        obs, rewards, terminated, truncated, info = envs.step(actions)
        for i, env in enumerate(singles):
            if pending_reset[i]:
                o, inf = env.reset()
                r, te, tr = 0.0, False, False
                assert "_success" not in info or not info["_success"][i]
            else:
                o, r, te, tr, inf = env.step(actions[i])
            np.testing.assert_array_equal(obs[i], o)
            assert (rewards[i], terminated[i], truncated[i]) == (r, te, tr)
            _assert_info_row(info, i, inf)
        pending_reset = terminated | truncated


@pytest.mark.one_step
def test_vector_env_equals_n_single_envs_same_step(env_id: str) -> None:
    base = 5
    envs = gym.make_vec(env_id, num_envs=N, autoreset_mode=AutoresetMode.SAME_STEP)
    assert envs.metadata["autoreset_mode"] is AutoresetMode.SAME_STEP
    singles = _singles(env_id)
    envs.reset(seed=base)
    for i, env in enumerate(singles):
        env.reset(seed=base + i)
    for actions in random_actions(3 * N, ACT_DIM[env_id], seed=3).reshape(3, N, -1):
        obs, rewards, terminated, truncated, info = envs.step(actions)
        done = terminated | truncated
        assert done.all()  # every step ends an episode
        np.testing.assert_array_equal(info["_final_obs"], done)
        for i, env in enumerate(singles):
            o, r, te, tr, inf = env.step(actions[i])
            np.testing.assert_array_equal(info["final_obs"][i], o)
            assert (rewards[i], terminated[i], truncated[i]) == (r, te, tr)
            _assert_info_row(info["final_info"], i, inf)
            o, inf = env.reset()
            np.testing.assert_array_equal(obs[i], o)
            _assert_info_row(info, i, inf)
            if "_success" in info:  # the new episode has no outcome yet
                assert not info["_success"][i]


def test_list_of_seeds_seeds_each_sub_environment(env_id: str) -> None:
    envs = gym.make_vec(env_id, num_envs=N)
    seeds = [3, 1, 4, 1]
    obs, info = envs.reset(seed=seeds)
    for i, s in enumerate(seeds):
        o, inf = gym.make(env_id).unwrapped.reset(seed=s)
        np.testing.assert_array_equal(obs[i], o)
        assert info["seed"][i] == inf["seed"]


@pytest.mark.one_step
def test_thread_count_does_not_change_results(env_id: str) -> None:
    cls = type(gym.make_vec(env_id, num_envs=1))
    actions = random_actions(N, ACT_DIM[env_id], seed=0)
    results = []
    for threads in (1, 2, 3):
        envs = cls(N, num_threads=threads, autoreset_mode="SameStep")
        assert envs.num_threads == threads
        envs.reset(seed=9)
        results.append(envs.step(actions))
    for other in results[1:]:
        for a, b in zip(results[0][:4], other[:4], strict=True):
            np.testing.assert_array_equal(a, b)
        final_a, final_b = results[0][4]["final_info"], other[4]["final_info"]
        assert final_a.keys() == final_b.keys()
        for key in final_a:
            np.testing.assert_array_equal(final_a[key], final_b[key], err_msg=key)


def test_seeded_vector_envs_repeat_unseeded_ones_differ(env_id: str) -> None:
    a = gym.make_vec(env_id, num_envs=2).reset(seed=1)[1]["seed"]
    b = gym.make_vec(env_id, num_envs=2).reset(seed=1)[1]["seed"]
    np.testing.assert_array_equal(a, b)
    c = gym.make_vec(env_id, num_envs=2).reset()[1]["seed"]
    d = gym.make_vec(env_id, num_envs=2).reset()[1]["seed"]
    assert not np.array_equal(c, d)
    assert len(set(a.tolist())) == 2, "sub-environments get different seeds"


@pytest.mark.one_step
def test_reset_mask_resets_only_the_masked(env_id: str) -> None:
    envs = gym.make_vec(env_id, num_envs=3, autoreset_mode=AutoresetMode.DISABLED)
    envs.reset(seed=0)
    step_obs, *_ = envs.step(envs.action_space.sample())
    mask = np.array([True, False, True])
    obs, info = envs.reset(options={"reset_mask": mask})
    np.testing.assert_array_equal(info["_seed"], mask)
    np.testing.assert_array_equal(obs[1], step_obs[1], err_msg="not reset: its last observation")
    single = gym.make(env_id).unwrapped
    single.reset(seed=0 + 2)
    single.step(np.zeros(ACT_DIM[env_id], np.float32))
    o, _ = single.reset()
    np.testing.assert_array_equal(obs[2], o)
    with pytest.raises(bottlegym.ResetNeeded, match=r"\[1\]"):
        envs.step(envs.action_space.sample())


def test_options_reconfigure_every_sub_environment(env_id: str) -> None:
    envs = gym.make_vec(env_id, num_envs=2)
    envs.reset(seed=0, options={"noise_model": "none"})
    assert 'model = "none"' in envs.config_toml
    envs.reset(options={})
    assert 'model = "paper"' in envs.config_toml


@pytest.mark.one_step
def test_steps_release_the_gil(env_id: str) -> None:
    """A Python thread keeps running while the Rust threads step (py.detach)."""
    envs = gym.make_vec(env_id, num_envs=4, num_threads=1, autoreset_mode="SameStep")
    envs.reset(seed=0)
    ticks = 0
    stop = threading.Event()

    def count() -> None:
        nonlocal ticks
        while not stop.is_set():
            ticks += 1
            time.sleep(0.0005)

    counter = threading.Thread(target=count)
    counter.start()
    try:
        before = ticks
        start = time.perf_counter()
        for _ in range(3):
            envs.step(envs.action_space.sample())
        elapsed = time.perf_counter() - start
        during = ticks - before
    finally:
        stop.set()
        counter.join()
    # Holding the GIL for the whole native call would allow only a handful of ticks.
    assert elapsed > 0.02 and during > 10, (elapsed, during)


@pytest.mark.one_step
@pytest.mark.parametrize("mode", ["sync", "async"])
def test_gymnasium_vectorizers_work_too(env_id: str, mode: str) -> None:
    """gymnasium's own vector envs over the single environments batch the same infos."""
    envs = gym.make_vec(env_id, num_envs=2, vectorization_mode=mode)
    try:
        _, info = envs.reset(seed=[1, 2])
        assert info["seed"].dtype == np.uint64  # seeds use the whole u64 range
        assert info["seed"].tolist() == [bottlegym.derive_seed(1, 0), bottlegym.derive_seed(2, 0)]
        _, _, terminated, truncated, info = envs.step(envs.action_space.sample())
        assert (terminated | truncated).all() and info["_success"].all()
    finally:
        envs.close()


def _assert_vector_infos_equal(native: dict, sync: dict, path: str = "info") -> None:
    """Two vector infos have the same keys, masks and values (recursing into ``final_info``)."""
    assert native.keys() == sync.keys(), (path, sorted(native.keys() ^ sync.keys()))
    for key, value in sync.items():
        where = f"{path}[{key!r}]"
        if isinstance(value, dict):
            _assert_vector_infos_equal(native[key], value, where)
        elif value.dtype == object:  # final_obs: one array per sub-environment, or None
            assert native[key].dtype == object, where
            for i, (a, b) in enumerate(zip(native[key], value, strict=True)):
                if b is None:
                    assert a is None, (where, i)
                else:
                    np.testing.assert_array_equal(a, b, err_msg=f"{where}[{i}]")
        else:
            np.testing.assert_array_equal(native[key], value, err_msg=where)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_native_and_sync_vector_envs_give_the_same_episodes(env_id: str, mode: AutoresetMode) -> None:
    """``reset(seed=s)`` seeds sub-environment i with s + i, as gymnasium's own vector envs do, so
    that the native vector env and ``vectorization_mode="sync"`` over the single environments give
    the same episodes, autoresets included."""
    native = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point", autoreset_mode=mode)
    sync = gym.make_vec(env_id, num_envs=N, vectorization_mode="sync", vector_kwargs={"autoreset_mode": mode})
    try:
        obs_n, info_n = native.reset(seed=42)
        obs_s, info_s = sync.reset(seed=42)
        np.testing.assert_array_equal(obs_n, obs_s)
        _assert_vector_infos_equal(info_n, info_s)
        for step, actions in enumerate(random_actions(5 * N, ACT_DIM[env_id], seed=11).reshape(5, N, -1)):
            out_n, out_s = native.step(actions), sync.step(actions)
            for name, a, b in zip(("obs", "rewards", "terminated", "truncated"), out_n[:4], out_s[:4], strict=True):
                np.testing.assert_array_equal(a, b, err_msg=f"step {step}: {name}")
            _assert_vector_infos_equal(out_n[4], out_s[4], f"step {step}: info")
    finally:
        native.close()
        sync.close()
