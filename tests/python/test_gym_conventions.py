"""What users of gymnasium, stable-baselines3 and RLlib expect of an environment (issue #32):
actions outside the box clipped as ``ClipAction`` would (vector envs too), ``info["is_success"]``
from every environment, ids that pin their scene, and ``num_threads=0`` meaning every core as
``threads=0`` does elsewhere in the package."""

from __future__ import annotations

import pickle

import bottlegym
import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from helpers import ACT_DIM, CONTROL_IDS


def test_every_environment_reports_is_success_with_the_verdict(env_id: str) -> None:
    env = gym.make(env_id)
    env.reset(seed=0)
    action = np.zeros(ACT_DIM[env_id], np.float32)
    for _ in range(2000):
        _, _, terminated, truncated, info = env.step(action)
        # SB3's Monitor reads is_success at the episode's end; it must be the verdict itself.
        assert info["is_success"] == info["success"]
        if terminated or truncated:
            break
    else:
        raise AssertionError("the episode did not end")


@pytest.mark.one_step
def test_a_vector_env_clips_each_row_and_flags_it(env_id: str) -> None:
    envs = gym.make_vec(env_id, num_envs=3, autoreset_mode=AutoresetMode.SAME_STEP)
    envs.reset(seed=0)
    dim = ACT_DIM[env_id]
    actions = np.zeros((3, dim))
    actions[1, 0] = 4.0
    actions[2, dim - 1] = -2.5
    # A one-step episode ends with its step: in SAME_STEP the step's info is the final info.
    info = envs.step(actions)[-1]["final_info"]
    assert info["action_clipped"].tolist() == [False, True, True]
    assert info["_action_clipped"].all()
    low, high = envs.unwrapped.action_low, envs.unwrapped.action_high
    assert info["params"][1][0] == high[0] and info["params"][2][dim - 1] == low[dim - 1]
    # The same rows, clipped by hand, run the same episodes: clipping is all that happened.
    envs.reset(seed=0)
    by_hand = envs.step(np.clip(actions, -1, 1))[-1]["final_info"]
    assert not by_hand["action_clipped"].any()
    assert np.array_equal(np.stack(by_hand["params"]), np.stack(info["params"]))
    assert by_hand["success"].tolist() == info["success"].tolist()
    # NEXT_STEP: the step's own info; the next call autoresets and ignores the action.
    envs = gym.make_vec(env_id, num_envs=3)
    envs.reset(seed=0)
    *_, info = envs.step(actions)
    assert info["action_clipped"].tolist() == [False, True, True]
    *_, info = envs.step(actions)
    assert "action_clipped" not in info


@pytest.mark.one_step
def test_a_strict_vector_env_refuses_the_row_and_names_it(env_id: str) -> None:
    envs = gym.make_vec(env_id, num_envs=2, strict_actions=True)
    envs.reset(seed=0)
    actions = np.zeros((2, ACT_DIM[env_id]))
    actions[1, 0] = 1.5
    with pytest.raises(bottlegym.InvalidAction, match=r"sub-environment 1: action\[0\] \(\w+\) = 1.5 is outside"):
        envs.step(actions)


def test_strict_actions_survives_pickling() -> None:
    env = gym.make("bottlegym/PegInHole-v1", strict_actions=True).unwrapped
    copy = pickle.loads(pickle.dumps(env))
    copy.reset(seed=0)
    with pytest.raises(bottlegym.InvalidAction, match="is outside"):
        copy.step(np.array([2.0, 0.0]))


def test_a_control_env_clips_its_tcp_deltas() -> None:
    env = gym.make(CONTROL_IDS[0])
    env.reset(seed=0)
    *_, info = env.step(np.full(6, 3.0, np.float32))
    assert info["action_clipped"] is True


@pytest.mark.parametrize("name", ["PegInHole", "PickUp"])
def test_v0_ids_pin_their_scene(name: str) -> None:
    env = gym.make(f"bottlegym/{name}-v0")
    assert env.unwrapped.preset == "v0"
    for preset in ("paper", "robot"):
        with pytest.raises(bottlegym.ConfigError, match=rf"preset='{preset}': this id is the 'v0' scene"):
            gym.make(f"bottlegym/{name}-v0", preset=preset)
        with pytest.raises(bottlegym.ConfigError, match="this id is the 'v0' scene"):
            gym.make_vec(f"bottlegym/{name}-v0", num_envs=2, preset=preset)
        # The -v1 ids take every preset.
        assert gym.make(f"bottlegym/{name}-v1", preset=preset).unwrapped.preset == preset


def test_num_threads_zero_means_one_per_core_as_threads_zero_does() -> None:
    zero = gym.make_vec("bottlegym/PegInHole-v1", num_envs=2, num_threads=0)
    default = gym.make_vec("bottlegym/PegInHole-v1", num_envs=2)
    assert zero.unwrapped.num_threads == default.unwrapped.num_threads >= 1
    with pytest.raises(bottlegym.ConfigError, match=r"num_threads must be None or an int >= 0"):
        gym.make_vec("bottlegym/PegInHole-v1", num_envs=2, num_threads=-1)


def test_the_ids_and_the_native_environments_come_from_one_registry() -> None:
    # bottlegym_env::registry lists the environments and their ids; the Python registration
    # and the native module both read it, so the two lists agree by construction. Checked here
    # against what gymnasium actually has and what the native module builds.
    ids = bottlegym._bottlegym.gym_ids()
    assert tuple(i for i, *_ in ids) == bottlegym.ENV_IDS
    assert [name for name in dict.fromkeys(name for _, name, *_ in ids)] == bottlegym._bottlegym.env_names()
    for env_id, name, closed_loop, preset in ids:
        spec = gym.spec(env_id)
        module = "control" if closed_loop else "envs"
        assert spec.entry_point == f"bottlegym.{module}:{name}Env"
        assert spec.kwargs.get("preset") == preset
        assert type(gym.make(env_id).unwrapped).__name__ == f"{name}Env"
