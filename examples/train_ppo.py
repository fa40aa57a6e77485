"""Train stable-baselines3's PPO on bottlegym/PegInHole-v0 and compare it with random actions.

The policy sees the perceived hole pose and chooses the normalized action (Xpih, Φpih); the
native vector environment steps the sub-environments on Rust threads. Run from the repository
after ``pip install ./bindings "stable-baselines3"``::

    python examples/train_ppo.py                 # ~1-2 minutes on 2 cores
    python examples/train_ppo.py --quick         # a few seconds: the reduced mode the tests run

The last line reads ``trained success rate X.XX vs random Y.YY over N episodes``.
"""

from __future__ import annotations

import argparse
import math
import time

import gymnasium as gym
import torch
from stable_baselines3 import PPO

from bottlegym.sb3 import evaluate, make_sb3_vec_env


def main() -> None:
    """Parses the arguments, trains, evaluates and prints the comparison."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env-id", default="bottlegym/PegInHole-v0")
    parser.add_argument("--timesteps", type=int, default=8192, help="environment steps to train for")
    parser.add_argument("--n-envs", type=int, default=8, help="sub-environments of the vector env")
    parser.add_argument("--eval-episodes", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--noise-model", default="paper", choices=["paper", "isotropic", "none"])
    parser.add_argument("--save", help="where to save the trained model (.zip)")
    parser.add_argument("--quick", action="store_true", help="reduced mode: a tiny run, as in the tests")
    args = parser.parse_args()
    if args.quick:
        args.timesteps, args.n_envs, args.eval_episodes = 256, 4, 100

    torch.set_num_threads(1)  # leave the cores to the Rust threads
    venv = make_sb3_vec_env(args.env_id, n_envs=args.n_envs, seed=args.seed, noise_model=args.noise_model)
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=32,
        batch_size=64,
        n_epochs=10,
        learning_rate=1e-3,
        seed=args.seed,
        device="cpu",
    )
    start = time.perf_counter()
    model.learn(args.timesteps)
    print(f"trained for {args.timesteps} steps in {time.perf_counter() - start:.1f} s")
    if args.save:
        model.save(args.save)

    eval_seed = 10**6 + args.seed  # episodes the training never saw
    kwargs = {"noise_model": args.noise_model}
    trained = evaluate(model, args.env_id, args.eval_episodes, eval_seed, **kwargs)
    random = evaluate(None, args.env_id, args.eval_episodes, eval_seed, **kwargs)
    single = gym.make(args.env_id).unwrapped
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
