"""The closed-loop environments from Python: keywords, the scripted primitive, determinism.

The generic tests (checkers, bad actions, seeds, configuration errors, native vs sync vector
envs) run over these ids too; here is what only the control environments have.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import bottlegym
from bottlegym.policies import PaperPrimitive
from helpers import CONTROL_IDS, random_actions

#: The paper's Peg-in-Hole optimum (§4.3), SI units.
PIH_PAPER = [0.0035, math.radians(5.0)]


def run_episode(env: gym.Env, policy, seed: int) -> dict:
    obs, _ = env.reset(seed=seed)
    while True:
        obs, _, terminated, truncated, info = env.step(policy(obs))
        if terminated or truncated:
            return info


def test_the_primitive_succeeds_where_the_one_step_action_does() -> None:
    """The same seeds in the one-step and the control environment: the same perception, the
    same world, so the same outcomes up to the control loop's sampling of the path."""
    one = gym.make("bottlegym/PegInHole-v1")
    ctl = gym.make("bottlegym/PegInHoleControl-v0")
    primitive = PaperPrimitive(ctl, PIH_PAPER)
    normalized = one.unwrapped.to_normalized(PIH_PAPER)
    a, b = [], []
    for seed in range(40):
        one.reset(seed=seed)
        a.append(bool(one.step(normalized)[4]["success"]))
        b.append(bool(run_episode(ctl, primitive, seed)["success"]))
    # Both outcomes occur: the test can tell the two apart.
    assert 5 < sum(a) < 35, sum(a)
    agree = sum(x == y for x, y in zip(a, b))
    assert agree >= 36, f"one-step {sum(a)}/40, control {sum(b)}/40, {agree} seeds agree"


def test_an_untrained_policy_does_not_insert() -> None:
    """Zero actions hold the bottle above the hole: the episode runs to its time limit and
    fails, so success above is the primitive's doing."""
    env = gym.make("bottlegym/PegInHoleControl-v0", time_limit_s=1.0)
    info = run_episode(env, lambda obs: np.zeros(6, np.float32), 0)
    assert not info["success"] and info["failure_cause"] == "stuck"
    assert info["control_steps"] == 20


def test_the_wrist_reading_is_there_with_state_ft_and_carries_the_bottle() -> None:
    env = gym.make("bottlegym/PegInHoleControl-v0", obs_mode="state+ft")
    plain = gym.make("bottlegym/PegInHoleControl-v0")
    assert env.observation_space.shape[0] == plain.observation_space.shape[0] + 6
    names = env.unwrapped.observation_names
    assert names[-6:] == ["ft_fx_n", "ft_fy_n", "ft_fz_n", "ft_tx_nm", "ft_ty_nm", "ft_tz_nm"]
    env.reset(seed=3)
    fz = []
    for _ in range(30):
        obs, _, _, _, info = env.step(np.zeros(6, np.float32))
        fz.append(obs[names.index("ft_fz_n")])
    # A 0.3 kg bottle held still pulls the upright TCP down by its weight; the reading's noise
    # is 1 N per sample, so the mean of 30 is within 0.6 N of it.
    weight = 0.30 * 9.81
    assert abs(np.mean(fz) + weight) < 0.6, np.mean(fz)
    privileged = info["privileged"]
    assert len(privileged) == len(env.unwrapped.privileged_names)
    wrist_fz = privileged[env.unwrapped.privileged_names.index("wrist_fz_n")]
    assert abs(wrist_fz + weight) < 0.05 * weight, wrist_fz


def test_the_keywords_reach_the_control_table_and_bad_ones_name_the_field() -> None:
    env = bottlegym.PegInHoleControlEnv(control_hz=40, time_limit_s=2.0, reward_mode="dense")
    assert "control_hz = 40" in env.config_toml and "reward_mode = \"dense\"" in env.config_toml
    with pytest.raises(bottlegym.ConfigError, match="control.control_hz"):
        bottlegym.PegInHoleControlEnv(control_hz=7)
    with pytest.raises(bottlegym.ConfigError, match="obs_mode"):
        bottlegym.PickUpControlEnv(obs_mode="pixels")
    with pytest.raises(bottlegym.ConfigError, match="control.time_limit_s"):
        bottlegym.PickUpControlEnv(time_limit_s=-1.0)


def test_the_dense_reward_is_shaped_and_the_sparse_one_is_not() -> None:
    dense = gym.make("bottlegym/PegInHoleControl-v0", reward_mode="dense")
    sparse = gym.make("bottlegym/PegInHoleControl-v0")
    rewards = {}
    for name, env in (("dense", dense), ("sparse", sparse)):
        env.reset(seed=0)
        rewards[name] = [env.step(np.array([0, 0, -0.2, 0, 0, 0], np.float32))[1] for _ in range(5)]
    assert rewards["sparse"] == [0.0] * 5
    # Descending towards the hole: the distance shrinks, so the (negative) reward rises.
    assert all(r < 0 for r in rewards["dense"])
    assert rewards["dense"][-1] > rewards["dense"][0], rewards["dense"]


def test_the_primitive_refuses_a_one_step_env_and_params_out_of_range() -> None:
    with pytest.raises(TypeError, match="control environment"):
        PaperPrimitive(gym.make("bottlegym/PegInHole-v1"), PIH_PAPER)
    env = gym.make("bottlegym/PegInHoleControl-v0")
    env.reset(seed=0)
    with pytest.raises(bottlegym.InvalidAction, match="phi_pih_rad"):
        env.unwrapped.primitive_actions([0.0, 2.0])
    env.step(np.zeros(6, np.float32))
    with pytest.raises(bottlegym.ResetNeeded):
        env.unwrapped.primitive_actions(PIH_PAPER)


@pytest.mark.parametrize("env_id", CONTROL_IDS)
def test_thread_and_env_counts_do_not_change_trajectories(env_id: str) -> None:
    """The same seeds give the same observations bit for bit with 1 or 2 threads, and each
    sub-environment of a vector env is the single env with its seed."""
    actions = random_actions(4 * 25, 6, seed=7).reshape(25, 4, 6)

    def vector_run(threads: int) -> np.ndarray:
        envs = gym.make_vec(env_id, num_envs=4, vectorization_mode="vector_entry_point", num_threads=threads)
        obs, _ = envs.reset(seed=11)
        out = [obs]
        for a in actions:
            out.append(envs.step(a)[0])
        return np.stack(out)

    one, two = vector_run(1), vector_run(2)
    assert one.tobytes() == two.tobytes()
    single = gym.make(env_id)
    obs, _ = single.reset(seed=13)  # sub-environment 2 of seed 11
    got = [obs]
    for a in actions[:, 2]:
        obs, _, terminated, truncated, _ = single.step(a)
        got.append(obs)
        if terminated or truncated:
            break
    assert np.stack(got).tobytes() == one[: len(got), 2].tobytes()
