"""Compare the paper's KDE grid search with stable-baselines3's PPO on the same episode budget.

Both learners get the same number of simulated episodes of bottlegym/PegInHole-v0: the KDE agent
spends them on an exhaustive grid (``repetitions`` noisy episodes per parameter set), PPO on
training steps (each step is one whole insertion). Then both, and uniformly random actions, are
judged on the same fresh held-out episodes (common random numbers: the same seeds, so the same
perception noise for all three). Run from the repository after
``pip install ./bindings "stable-baselines3"``::

    python examples/compare_with_kde.py            # the paper's grid, 5 repetitions: ~1 minute
    python examples/compare_with_kde.py --quick    # a few seconds: the reduced mode the tests run

The last line reads ``kde success rate X.XX vs ppo Y.YY vs random Z.ZZ over N episodes``.
"""

from __future__ import annotations

import argparse
import time

import torch
from stable_baselines3 import PPO

import bottlegym
from bottlegym.agents import KdeGridSearch
from bottlegym.sb3 import FixedAction, evaluate, make_sb3_vec_env

ENV_ID = "bottlegym/PegInHole-v0"


def main() -> None:
    """Parses the arguments, runs both learners, evaluates them and prints the comparison."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", default="paper", help='"paper", "quick" or "smoke"')
    parser.add_argument("--repetitions", type=int, default=5, help="noisy episodes per grid point")
    parser.add_argument("--eval-episodes", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--quick", action="store_true", help="reduced mode: a tiny run, as in the tests")
    args = parser.parse_args()
    if args.quick:
        args.grid, args.repetitions, args.eval_episodes = "smoke", 1, 50

    start = time.perf_counter()
    kde = KdeGridSearch(task="peg_in_hole", grid=args.grid, repetitions=args.repetitions).run(seed=args.seed)
    optimum = ", ".join(f"{k} = {v:.4g}" for k, v in kde.optimum.items())
    print(f"KDE grid search: {kde.episodes} episodes in {time.perf_counter() - start:.1f} s, optimum {optimum}")

    torch.set_num_threads(1)  # leave the cores to the Rust threads
    venv = make_sb3_vec_env(ENV_ID, n_envs=8, seed=args.seed)
    model = PPO(
        "MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=10, learning_rate=1e-3, seed=args.seed, device="cpu"
    )
    start = time.perf_counter()
    model.learn(kde.episodes)  # the same budget, rounded up to whole rollouts of 8 x 32 steps
    print(f"PPO: {model.num_timesteps} episodes in {time.perf_counter() - start:.1f} s")

    env = bottlegym.PegInHoleEnv()
    fixed = FixedAction(env.to_normalized(kde.optimum_params))
    eval_seed = 10**6 + args.seed  # episodes neither learner saw
    results = {
        name: evaluate(policy, ENV_ID, args.eval_episodes, eval_seed)
        for name, policy in [("kde", fixed), ("ppo", model), ("random", None)]
    }
    print(
        f"kde success rate {results['kde']['success_rate']:.2f} vs ppo {results['ppo']['success_rate']:.2f} "
        f"vs random {results['random']['success_rate']:.2f} over {int(results['kde']['episodes'])} episodes"
    )


if __name__ == "__main__":
    main()
