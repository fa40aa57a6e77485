"""stable-baselines3's PPO and SAC on the one-step environment (one learner, two algorithms)."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from bottlegym import derive_seed

from .base import Checkpoint, PolicyRecommendation
from .oracle import Oracle


class Sb3Learner:
    """stable-baselines3 PPO or SAC on the one-step environment (one episode per env step).

    The recommendation is the policy itself (deterministic actions, observation-dependent),
    judged on the same held-out episodes as every fixed set. Training runs in SB3's own vector
    environment seeded with the run's seed (``bottlegym.sb3.make_sb3_vec_env``); the reward is
    the environment's (success, 0/1). Training stops at the largest multiple of the rollout
    (PPO: ``n_envs · n_steps``; SAC: ``n_envs``) that fits each checkpoint.

    The untrained policy is moved off the box centre (where SB3's initial deterministic action
    sits) with ``bottlegym.sb3.start_at``: its first deterministic action is a seeded point
    uniform in [-0.8, 0.8]^d, like CMA-ES's start.

    Args:
        algo: ``"PPO"`` or ``"SAC"``.
        n_envs: parallel sub-environments.
        net: hidden layer sizes of policy and value networks.
        kwargs: further constructor arguments of the algorithm.
    """

    def __init__(self, algo: str, n_envs: int = 4, net: Sequence[int] = (32, 32), **kwargs: Any) -> None:
        if algo not in ("PPO", "SAC"):
            raise ValueError(f"algo must be PPO or SAC, got {algo!r}")
        self.algo = algo
        self.name = f"SB3 {algo}"
        self.n_envs = n_envs
        self.net = tuple(net)
        defaults: dict[str, Any] = (
            {"n_steps": 4, "batch_size": 16, "n_epochs": 10, "learning_rate": 1e-3, "gamma": 0.0}
            if algo == "PPO"
            else {"learning_starts": 32, "batch_size": 64, "train_freq": 1, "gradient_steps": 1, "learning_rate": 1e-3, "gamma": 0.0}
        )
        defaults.update(kwargs)
        self.kwargs = defaults

    def settings(self) -> dict[str, Any]:
        """The algorithm's settings."""
        return {"algo": self.algo, "n_envs": self.n_envs, "net": list(self.net), **self.kwargs}

    @property
    def rollout(self) -> int:
        """Episodes per training unit (PPO: a rollout; SAC: one vector step)."""
        return self.n_envs * (self.kwargs["n_steps"] if self.algo == "PPO" else 1)

    def run(self, oracle: Oracle, checkpoints: Sequence[int], seed: int) -> Iterator[Checkpoint]:
        """Trains to each checkpoint (rounded down to whole rollouts) and yields the policy."""
        import stable_baselines3
        import torch

        from bottlegym.sb3 import make_sb3_vec_env, start_at

        torch.set_num_threads(1)  # the cores belong to the Rust threads
        venv = make_sb3_vec_env(
            oracle.task.env_id, n_envs=self.n_envs, seed=int(derive_seed(seed, 0) % 2**63), **oracle.task.env_kwargs()
        )
        cls = getattr(stable_baselines3, self.algo)
        policy_kwargs = {"net_arch": list(self.net)}
        model = cls(
            "MlpPolicy",
            venv,
            seed=int(derive_seed(seed, 1) % 2**31),
            device="cpu",
            policy_kwargs=policy_kwargs,
            verbose=0,
            **self.kwargs,
        )
        start = np.random.default_rng(derive_seed(seed, 2)).uniform(-0.8, 0.8, size=oracle.task.dim)
        start_at(model, start)
        try:
            for checkpoint in checkpoints:
                target = (checkpoint // self.rollout) * self.rollout
                if target > model.num_timesteps:
                    # reset_num_timesteps=False: learn(n) trains n *more* steps.
                    model.learn(target - model.num_timesteps, reset_num_timesteps=False)
                yield Checkpoint(int(model.num_timesteps), PolicyRecommendation(model))
        finally:
            venv.close()

