"""stable-baselines3: the VecEnv adapter, ``start_at``, and a short PPO run that learns Peg-in-Hole."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch
from gymnasium.vector import AutoresetMode
from scipy.stats import fisher_exact
from stable_baselines3 import A2C, PPO, SAC
from stable_baselines3.common.vec_env import VecMonitor

import bottlegym
from bottlegym.sb3 import FixedAction, Sb3VecEnv, evaluate, make_sb3_vec_env, start_at

# The benchmarks' statistics (benchmarks/sample_efficiency/stats.py): the project's one Wilson
# interval.
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks" / "sample_efficiency"))
import stats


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


PEG_IN_HOLE = "bottlegym/PegInHole-v1"  # preset "paper"


def test_start_at_sets_the_first_deterministic_action() -> None:
    venv = make_sb3_vec_env(PEG_IN_HOLE, n_envs=2, seed=0)
    space = venv.observation_space
    space.seed(0)
    observations = np.concatenate([venv.reset(), np.stack([space.sample() for _ in range(30)])])
    target = np.array([0.7, -0.3])
    for model in (
        PPO("MlpPolicy", venv, n_steps=8, batch_size=16, seed=0, device="cpu"),
        SAC("MlpPolicy", venv, buffer_size=100, seed=0, device="cpu"),
    ):
        before, _ = model.predict(observations, deterministic=True)
        assert np.abs(before - target).max() > 0.5, "an untrained policy sits near the centre"
        start_at(model, target)
        actions, _ = model.predict(observations, deterministic=True)
        np.testing.assert_allclose(actions, np.tile(target, (len(observations), 1)), atol=2e-2)
    sac = SAC("MlpPolicy", venv, buffer_size=100, seed=0, device="cpu")
    start_at(sac, [1.0, -1.0])  # the box's corner: atanh clipped to +-0.999
    np.testing.assert_allclose(sac.predict(observations, deterministic=True)[0], [[1, -1]] * 32, atol=2e-2)


def test_start_at_rejects_unsupported_models_and_bad_actions() -> None:
    venv = make_sb3_vec_env(PEG_IN_HOLE, n_envs=2, seed=0)
    with pytest.raises(TypeError, match="PPO or SAC"):
        start_at(A2C("MlpPolicy", venv, device="cpu"), [0.0, 0.0])
    with pytest.raises(TypeError, match="Box"):
        start_at(PPO("MlpPolicy", "CartPole-v1", n_steps=8, batch_size=8, device="cpu"), [0.0])
    model = PPO("MlpPolicy", venv, n_steps=8, batch_size=16, seed=0, device="cpu")
    for bad in ([0.0, 0.0, 0.0], [[0.0, 0.0]], [1.5, 0.0], [0.0, -1.01], [np.nan, 0.0]):
        with pytest.raises(ValueError, match=r"action.*\(2,\).*\[-1, 1\]"):
            start_at(model, bad)


def successes(policy: PPO | None, episodes: int, seed: int, deterministic: bool = True) -> tuple[int, int]:
    """(successes, episodes) of `policy` (None: uniform random actions) over fresh episodes."""
    result = evaluate(policy, PEG_IN_HOLE, episodes, seed, deterministic=deterministic)
    assert result["episodes"] == episodes
    return round(result["success_rate"] * episodes), episodes


def test_ppo_learns_peg_in_hole() -> None:
    """PPO learns where to insert, and beats what needs no learning. An untrained network's
    deterministic action is the box's centre (Xpih = 0, Φpih = 0), which the paper preset's
    insertion passes about 57 % of the time; uniform random actions about 32 %. After 2048
    one-step episodes of PPO (learning rate 1e-2: a two-parameter bandit needs large steps) the
    deterministic policy succeeds on 400 held-out episodes (seeds the training never used, the
    same for all three) above both the centre's and random actions' Wilson 95 % upper bounds,
    and Fisher's exact test against each gives p < 0.001. A policy that stayed at the centre, or
    acted at random, fails both. It shows that the policy moved towards the parameters where
    insertion succeeds more often, not that it found the best ones."""
    torch.set_num_threads(1)  # the Rust threads use the cores
    start = time.perf_counter()
    venv = make_sb3_vec_env(PEG_IN_HOLE, n_envs=8, seed=0)
    # One-step episodes: gamma and GAE do not matter; small rollouts give many updates.
    model = PPO(
        "MlpPolicy", venv, n_steps=16, batch_size=64, n_epochs=10, learning_rate=1e-2, seed=0, device="cpu"
    )
    model.learn(2048)
    eval_seed, episodes = 10**6, 400
    trained = successes(model, episodes, eval_seed)
    baselines = {
        "box centre": successes(FixedAction(np.zeros(2)), episodes, eval_seed),
        "random actions": successes(None, episodes, eval_seed),
    }
    elapsed = time.perf_counter() - start
    lines = [f"trained PPO {trained[0]}/{episodes} after 2048 steps; {elapsed:.0f} s"]
    for name, (k, n) in baselines.items():
        _, bound = stats.wilson_interval(k, n)
        _, p = fisher_exact([[trained[0], n - trained[0]], [k, n - k]], alternative="greater")
        lines.append(f"{name} {k}/{n} (Wilson upper {bound:.3f}; Fisher p = {p:.2g})")
        assert trained[0] / episodes > bound, "; ".join(lines)
        assert p < 1e-3, "; ".join(lines)
    print("; ".join(lines))