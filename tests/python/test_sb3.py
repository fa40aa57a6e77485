"""stable-baselines3: the VecEnv adapter, and a short PPO run that learns Peg-in-Hole."""

from __future__ import annotations

import time

import numpy as np
import pytest
import torch
from gymnasium.vector import AutoresetMode
from scipy.stats import fisher_exact
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecMonitor

import bottlegym
from bottlegym.sb3 import Sb3VecEnv, evaluate, make_sb3_vec_env


@pytest.mark.one_step
def test_adapter_follows_sb3_conventions(env_id: str) -> None:
    venv = make_sb3_vec_env(env_id, n_envs=3, seed=4)
    assert venv.seed(4) == [4, 5, 6]  # as SB3's own vector envs seed theirs
    obs = venv.reset()
    assert obs.shape == (3, 6) and obs.dtype == np.float32
    venv.step_async(np.stack([venv.action_space.sample() for _ in range(3)]))
    obs2, rewards, dones, infos = venv.step_wait()
    assert dones.all() and rewards.shape == (3,) and len(infos) == 3
    for info in infos:
        assert info["terminal_observation"].shape == (6,)
        assert info["TimeLimit.truncated"] is False
        assert isinstance(info["is_success"], bool) and info["is_success"] == info["success"]
    assert not np.array_equal(obs, obs2), "the next episodes' observations"
    assert venv.get_attr("render_mode") == [None, None, None]
    assert venv.env_is_wrapped(object, indices=[0]) == [False]  # type: ignore[arg-type]


def test_adapter_seeding_is_reproducible() -> None:
    def first_obs(seed: int) -> np.ndarray:
        venv = make_sb3_vec_env("bottlegym/PegInHole-v0", n_envs=2)
        venv.seed(seed)
        return venv.reset()

    np.testing.assert_array_equal(first_obs(1), first_obs(1))
    assert not np.array_equal(first_obs(1), first_obs(2))


def test_adapter_needs_same_step_autoreset() -> None:
    with pytest.raises(bottlegym.ConfigError, match="SAME_STEP"):
        Sb3VecEnv(bottlegym.PegInHoleVectorEnv(2, autoreset_mode=AutoresetMode.NEXT_STEP))


@pytest.mark.one_step
def test_sb3_trains_on_the_adapter_with_a_monitor(env_id: str) -> None:
    venv = make_sb3_vec_env(env_id, n_envs=2, seed=0, wrapper=VecMonitor)
    model = PPO("MlpPolicy", venv, n_steps=8, batch_size=16, n_epochs=1, seed=0, device="cpu")
    model.learn(32)
    assert len(model.ep_info_buffer) >= 16
    assert model.ep_success_buffer, "is_success reaches SB3's success buffer"


def test_adapter_reports_every_sub_env_when_only_some_episodes_end() -> None:
    """A control episode ends in one sub-environment while the other runs on: the ended one's
    info is its last step's (from ``final_info``), the running one's its step's."""
    venv = make_sb3_vec_env("bottlegym/PegInHoleControl-v0", n_envs=2, seed=0)
    venv.reset()
    # Sub-env 0 runs off sideways at full speed (dropped or out of reach), sub-env 1 holds still.
    flee = np.array([[1, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0]], np.float32)
    for _ in range(40):
        venv.step_async(flee)
        _, _, dones, infos = venv.step_wait()
        if dones.any():
            break
    assert dones.tolist() == [True, False], dones
    assert infos[0]["failure_cause"] in ("dropped", "out_of_reach") and infos[0]["is_success"] is False
    assert "terminal_observation" in infos[0]
    assert infos[1]["failure_cause"] == "none" and not infos[1]["success"]
    assert "terminal_observation" not in infos[1]


def successes(policy: PPO | None, episodes: int, seed: int, deterministic: bool = True) -> tuple[int, int]:
    """(successes, episodes) of `policy` (None: uniform random actions) over fresh episodes."""
    result = evaluate(policy, "bottlegym/PegInHole-v0", episodes, seed, deterministic=deterministic)
    assert result["episodes"] == episodes
    return round(result["success_rate"] * episodes), episodes


def test_ppo_learns_peg_in_hole() -> None:
    """A short PPO run beats a random policy on fresh episodes, significantly (Fisher's exact
    test, p < 0.001 over 300 episodes each), and its stochastic policy improved too (the
    deterministic one of an untrained network already sits near the centre of the ranges, where
    insertion mostly succeeds, so the stochastic comparison is the one that shows learning)."""
    torch.set_num_threads(1)  # the Rust threads use the cores
    start = time.perf_counter()
    venv = make_sb3_vec_env("bottlegym/PegInHole-v0", n_envs=8, seed=0)
    model = PPO(
        "MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=10, learning_rate=1e-3, seed=0, device="cpu"
    )
    eval_seed, episodes = 10**6, 300  # seeds the training never used
    untrained = successes(model, episodes, eval_seed, deterministic=False)
    model.learn(4096)
    trained = successes(model, episodes, eval_seed)
    trained_stochastic = successes(model, episodes, eval_seed, deterministic=False)
    random = successes(None, episodes, eval_seed)
    elapsed = time.perf_counter() - start

    def table(a: tuple[int, int], b: tuple[int, int]) -> list[list[int]]:
        return [[a[0], a[1] - a[0]], [b[0], b[1] - b[0]]]

    _, p_vs_random = fisher_exact(table(trained, random), alternative="greater")
    _, p_learned = fisher_exact(table(trained_stochastic, untrained), alternative="greater")
    summary = (
        f"trained {trained[0]}/{episodes}, random {random[0]}/{episodes} (p = {p_vs_random:.2g}); "
        f"stochastic policy {untrained[0]} -> {trained_stochastic[0]} (p = {p_learned:.2g}); {elapsed:.0f} s"
    )
    print(summary)
    assert p_vs_random < 1e-3, summary
    assert p_learned < 1e-3, summary
    assert elapsed < 120, summary
