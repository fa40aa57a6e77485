"""Train stable-baselines3's PPO or SAC on bottlegym/PegInHole-v0 and compare it with random actions.

The policy sees the perceived hole pose and chooses the normalized action (Xpih, Φpih); the
native vector environment steps the sub-environments on Rust threads. PPO learns on-policy from
short rollouts; SAC is off-policy: every one-step episode goes into the replay buffer, and its
squashed Gaussian policy outputs actions in [-1, 1], the environments' normalized action space.
Run from the repository after ``pip install ./bindings "stable-baselines3"``::

    python examples/train_sb3.py --algo ppo           # ~1-2 minutes on 2 cores
    python examples/train_sb3.py --algo sac           # ~1-2 minutes on 2 cores
    python examples/train_sb3.py --algo sac --quick   # a few seconds: the reduced mode the tests run

The last line reads ``trained success rate X.XX vs random Y.YY over N episodes``.
"""

from __future__ import annotations

import argparse
import math
import time
from typing import Any

import gymnasium as gym
import torch
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.base_class import BaseAlgorithm

from bottlegym.sb3 import evaluate, make_sb3_vec_env


def make_ppo(venv: Any, args: argparse.Namespace) -> BaseAlgorithm:
    """PPO with short rollouts: each step is a whole insertion."""
    return PPO(
        "MlpPolicy",
        venv,
        n_steps=32,
        batch_size=64,
        n_epochs=10,
        learning_rate=1e-3,
        seed=args.seed,
        device="cpu",
    )


def make_sac(venv: Any, args: argparse.Namespace) -> BaseAlgorithm:
    """SAC, updated once per environment step after a short random warm-up."""
    return SAC(
        "MlpPolicy",
        venv,
        learning_starts=min(200, args.timesteps // 2),
        batch_size=128,
        train_freq=1,
        gradient_steps=1,
        # One-step episodes: there is no future to discount.
        gamma=0.0,
        seed=args.seed,
        device="cpu",
    )


#: Per algorithm: the model, and the (timesteps, sub-environments) of a full run and of --quick.
ALGOS = {
    "ppo": (make_ppo, (8192, 8), (256, 4)),
    "sac": (make_sac, (3000, 4), (128, 2)),
}


def main() -> None:
    """Parses the arguments, trains, evaluates and prints the comparison."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algo", default="ppo", choices=list(ALGOS))
    parser.add_argument("--env-id", default="bottlegym/PegInHole-v0")
    parser.add_argument("--timesteps", type=int, help="environment steps to train for (ppo 8192, sac 3000)")
    parser.add_argument("--n-envs", type=int, help="sub-environments of the vector env (ppo 8, sac 4)")
    parser.add_argument("--eval-episodes", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--noise-model", default="paper", choices=["paper", "isotropic", "none", "servo"])
    parser.add_argument("--save", help="where to save the trained model (.zip)")
    parser.add_argument("--quick", action="store_true", help="reduced mode: a tiny run, as in the tests")
    args = parser.parse_args()
    make_model, full, quick = ALGOS[args.algo]
    if args.quick:
        args.timesteps, args.n_envs, args.eval_episodes = *quick, 100
    else:
        args.timesteps = full[0] if args.timesteps is None else args.timesteps
        args.n_envs = full[1] if args.n_envs is None else args.n_envs


    torch.set_num_threads(1)  # leave the cores to the Rust threads
    venv = make_sb3_vec_env(args.env_id, n_envs=args.n_envs, seed=args.seed, noise_model=args.noise_model)
    model = make_model(venv, args)
    start = time.perf_counter()
    model.learn(args.timesteps)
    print(f"trained for {args.timesteps} steps in {time.perf_counter() - start:.1f} s")
    if args.save:
        model.save(args.save)

    eval_seed = 10**6 + args.seed  # episodes the training never saw
    kwargs = {"noise_model": args.noise_model}
    trained = evaluate(model, args.env_id, args.eval_episodes, eval_seed, **kwargs)
    random = evaluate(None, args.env_id, args.eval_episodes, eval_seed, **kwargs)
    single = gym.make(args.env_id, **kwargs).unwrapped
    observation, _ = single.reset(seed=eval_seed)
    action, _ = model.predict(observation, deterministic=True)
    physical = single.to_physical(action)
    print(
        "the policy's action in a fresh episode: "
        + ", ".join(
            f"{n} = {math.degrees(v):.1f} deg" if n.endswith("_rad") else f"{n} = {v * 1000:.1f} mm"
            for n, v in zip(single.action_names, physical, strict=True)
        )
    )
    print(
        f"trained success rate {trained['success_rate']:.2f} vs random {random['success_rate']:.2f} "
        f"over {int(trained['episodes'])} episodes"
    )


if __name__ == "__main__":
    main()
