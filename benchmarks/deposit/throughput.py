"""What a deposit costs beside its two actions alone, on one thread, in one process.

    python3 benchmarks/deposit/throughput.py [--episodes 100]

Runs ``bottlegym/BottleDeposit-v0``, ``PickUp-v1`` and ``PegInHole-v1`` at the paper's separate
optima (benchmarks/results/deposit/README.md) over the same seeds, twice each (the second pass
is the one printed), and prints episodes per second; the carry's cost is the deposit's time less
its two actions'.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import bottlegym  # noqa: F401  (registers the ids)

PICK_UP = [0.005, -0.045, 0.0]
INSERT = [-0.0083, -0.4666]


def rate(env_id: str, params: list[float], episodes: int) -> tuple[float, float]:
    """Episodes per second and the success rate of fixed ``params`` over seeds ``0..episodes``."""
    env = gym.make(env_id).unwrapped
    action = env.to_normalized(np.asarray(params))
    for _ in range(2):  # the first pass warms caches and the allocator
        start, successes = time.perf_counter(), 0
        for seed in range(episodes):
            env.reset(seed=seed)
            _, _, terminated, truncated, info = env.step(action)
            if not (terminated or truncated):
                _, _, _, _, info = env.step(action)
            successes += bool(info["success"])
        seconds = time.perf_counter() - start
    env.close()
    return episodes / seconds, successes / episodes


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=100)
    args = p.parse_args()
    deposit, s = rate("bottlegym/BottleDeposit-v0", PICK_UP + INSERT, args.episodes)
    pick_up, _ = rate("bottlegym/PickUp-v1", PICK_UP, args.episodes)
    insert, _ = rate("bottlegym/PegInHole-v1", INSERT, args.episodes)
    carry_ms = 1e3 * (1 / deposit - 1 / pick_up - 1 / insert)
    print(f"deposit {deposit:.1f}/s (success {s:.2f}), Pick-Up {pick_up:.1f}/s, Peg-in-Hole {insert:.1f}/s; "
          f"the carry {carry_ms:.1f} ms of a deposit's {1e3 / deposit:.1f} ms")


if __name__ == "__main__":
    main()
