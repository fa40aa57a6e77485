"""The held-out evaluation of ``train_sac.py``: the environment (and its ``Residual`` wrapper for
residual RL), the held-out episodes (seeds ``1_000_000 + i``), the batch policies played on them
and the per-evaluation summary. ``baselines.py`` judges its references on the same episodes.
"""

from __future__ import annotations

import json
import math
import sys
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from bottlegym._bottlegym import evaluation_seeds
from bottlegym.policies import PaperPrimitive

# The benchmarks' statistics (Wilson intervals, McNemar) live beside the sample-efficiency
# harness; benchmarks/ itself is not put on sys.path, its ray/ folder would shadow a missing ray.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "sample_efficiency"))
import stats

ENV_ID = "bottlegym/PegInHoleControl-v0"
ENV_KWARGS: dict[str, Any] = {"obs_mode": "state+ft", "reward_mode": "dense"}  # preset "paper"
HELD_OUT_BASE = 1_000_000
REPO = Path(__file__).resolve().parents[2]
REPORT = REPO / "benchmarks/results/reproduce_full_paper/report.json"
PAPER_OPTIMUM = (0.0035, math.radians(5.0))
CAUSES = ("none", "stopped", "dropped", "stuck", "too_deep", "off_axis", "tilted", "out_of_reach", "diverged")

BatchPolicy = Callable[[np.ndarray, list[int]], np.ndarray]


#: Settings of the training envs only (``--max-step-m``/``--max-step-deg``): the policy's reach
#: per step, not the world. The references and the held-out evaluation of the primitive keep
#: the environment's defaults; SAC is evaluated with the settings it was trained with.
TRAIN_CONTROL: dict[str, Any] = {}
#: ``--residual SCALE``: SAC's action is a correction added to the primitive's (see ``Residual``).
RESIDUAL: dict[str, Any] = {}


class Residual(gym.Wrapper[Any, Any, Any, Any]):
    """Residual RL on the paper's primitive (Johannink et al. 2019, Silver et al. 2018): the
    action sent to the environment is ``clip(primitive + scale * action, -1, 1)``, where
    ``primitive`` is ``PaperPrimitive(params)``'s normalized action of this step (zero once its
    path is done). The observation gains that primitive action (6 values), so the policy knows
    the phase of the path. A zero policy is the primitive itself."""

    def __init__(self, env: gym.Env[Any, Any], params: Sequence[float], scale: float) -> None:
        super().__init__(env)
        self._primitive = PaperPrimitive(env, params)
        self._scale = float(scale)
        self._base = np.zeros(6, np.float32)
        space = env.observation_space
        self.observation_space = gym.spaces.Box(
            np.concatenate([space.low, -np.ones(6)]).astype(np.float32),
            np.concatenate([space.high, np.ones(6)]).astype(np.float32),
            dtype=np.float32,
        )

    def _observe(self, obs: np.ndarray) -> np.ndarray:
        # The primitive re-plans itself when the elapsed fraction is 0 (the reset's observation).
        self._base = self._primitive(obs)
        return np.concatenate([obs, self._base]).astype(np.float32)

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        return self._observe(obs), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        sent = np.clip(self._base + self._scale * np.asarray(action, np.float32), -1.0, 1.0).astype(np.float32)
        obs, reward, terminated, truncated, info = self.env.step(sent)
        return self._observe(obs), reward, terminated, truncated, info


def env_kwargs(train: bool = False) -> dict[str, Any]:
    """``gym.make`` keyword arguments; shared by the single envs and the native vector env so both
    train on the same ``TRAIN_CONTROL`` settings."""
    kwargs = dict(ENV_KWARGS)
    if train and TRAIN_CONTROL:
        config = dict(kwargs.get("config", {}))
        config["control"] = {**config.get("control", {}), **TRAIN_CONTROL}
        kwargs["config"] = config
    return kwargs


def make_env(train: bool = False) -> gym.Env[Any, Any]:
    env = gym.make(ENV_ID, **env_kwargs(train))
    if train and RESIDUAL:
        env = Residual(env, RESIDUAL["params"], RESIDUAL["scale"])
    return env


class HeldOut:
    """The held-out episodes: seeds ``HELD_OUT_BASE + i``, each ``reset(seed=s)`` of a single
    environment. ``chunk`` environments run side by side so that a network's ``predict`` is
    batched; each episode is still one single environment reset with its own seed."""

    def __init__(self, episodes: int, chunk: int = 50, train: bool = False) -> None:
        # The evaluators' one rule (bottlegym.evaluation): episode i resets with HELD_OUT_BASE + i.
        # The loop is its own, as the primitives' policies keep a state per episode.
        self.seeds = evaluation_seeds(HELD_OUT_BASE, episodes)
        self.envs = [make_env(train) for _ in range(min(chunk, episodes))]
        self.episode_seeds: list[int] = []

    def run(self, policy_for: Callable[[list[gym.Env[Any, Any]]], BatchPolicy]) -> list[dict[str, Any]]:
        """Per-episode outcomes; ``policy_for(envs)`` gives the batch policy of a chunk."""
        out: list[dict[str, Any]] = []
        record_seeds = not self.episode_seeds
        for start in range(0, len(self.seeds), len(self.envs)):
            seeds = self.seeds[start : start + len(self.envs)]
            envs = self.envs[: len(seeds)]
            policy = policy_for(envs)
            obs = np.zeros((len(envs),) + envs[0].observation_space.shape, np.float32)
            for j, (env, s) in enumerate(zip(envs, seeds)):
                obs[j], info = env.reset(seed=s)
                if record_seeds:
                    self.episode_seeds.append(int(info["seed"]))
            live = list(range(len(envs)))
            ret = np.zeros(len(envs))
            steps = np.zeros(len(envs), int)
            peak = np.zeros(len(envs))
            result: list[dict[str, Any] | None] = [None] * len(envs)
            while live:
                actions = policy(obs[live], live)
                still = []
                for a, j in zip(actions, live):
                    o, r, term, trunc, info = envs[j].step(a)
                    obs[j] = o
                    ret[j] += r
                    steps[j] += 1
                    peak[j] = max(peak[j], float(info["max_force_n"]))
                    if term or trunc:
                        result[j] = {
                            "seed": seeds[j],
                            "success": bool(info["success"]),
                            "failure_cause": str(info["failure_cause"]),
                            "terminated": bool(term),
                            "length": int(steps[j]),
                            "return": float(ret[j]),
                            "peak_force_n": float(peak[j]),
                        }
                    else:
                        still.append(j)
                live = still
            out.extend(r for r in result if r is not None)
        return out


def primitive_policy(params: Sequence[float]) -> Callable[[list[gym.Env[Any, Any]]], BatchPolicy]:
    def policy_for(envs: list[gym.Env[Any, Any]]) -> BatchPolicy:
        prims = [PaperPrimitive(e, params) for e in envs]

        def act(obs: np.ndarray, idx: list[int]) -> np.ndarray:
            return np.stack([prims[j](o) for o, j in zip(obs, idx)])

        return act

    return policy_for


def model_policy(model: Any, normalize: Callable[[np.ndarray], np.ndarray]) -> Callable[[list[gym.Env[Any, Any]]], BatchPolicy]:
    def policy_for(envs: list[gym.Env[Any, Any]]) -> BatchPolicy:
        def act(obs: np.ndarray, idx: list[int]) -> np.ndarray:
            actions, _ = model.predict(normalize(obs), deterministic=True)
            return np.asarray(actions, np.float32)

        return act

    return policy_for


def summarize(episodes: list[dict[str, Any]]) -> dict[str, Any]:
    n = len(episodes)
    k = sum(e["success"] for e in episodes)
    lo, hi = stats.wilson_interval(k, n)
    causes = Counter(e["failure_cause"] for e in episodes)
    row: dict[str, Any] = {
        "success_rate": k / n,
        "wilson_lo": lo,
        "wilson_hi": hi,
        "successes": k,
        "episodes": n,
        "mean_return": float(np.mean([e["return"] for e in episodes])),
        "mean_length": float(np.mean([e["length"] for e in episodes])),
    }
    for c in CAUSES:
        row[f"n_{c}"] = causes.get(c, 0)
    row["n_other"] = sum(v for c, v in causes.items() if c not in CAUSES)
    row["other_causes"] = {c: v for c, v in causes.items() if c not in CAUSES}
    return row


def kde_optimum() -> tuple[float, float]:
    opt = json.loads(REPORT.read_text())["peg_in_hole"]["optimum"]
    return (float(opt["x_pih_m"]), math.radians(float(opt["phi_pih_deg"])))
