"""Train RLlib's PPO on bottlegym/PegInHoleControl-v0 with the native vector environment.

The environment is registered with RLlib's ``register_env``; its creator returns bottlegym's
native vector environment (the sub-environments stepped on Rust threads) when RLlib asks for
``num_envs`` of them, which it does with ``gym_env_vectorize_mode="vector_entry_point"``: RLlib
then uses the vector environment as it is instead of wrapping single ones. Each env runner is a
Ray actor; on a cluster (``--address auto``) they spread over its machines. Run from the
repository after ``pip install ./bindings "ray[rllib]" torch``::

    python examples/train_rllib.py                    # PPO, dense reward, ~10 min on 2 cores
    python examples/train_rllib.py --quick            # one tiny iteration: what the tests run
    python examples/train_rllib.py --address auto --env-runners 8   # on a Ray cluster

The last line reads ``trained success rate X.XX vs random Y.YY over N episodes``.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import gymnasium as gym
import numpy as np

ENV_ID = "bottlegym/PegInHoleControl-v0"
RLLIB_NAME = "bottlegym_peg_in_hole_control"


def make_env(ctx: dict[str, Any]) -> gym.Env | gym.vector.VectorEnv:
    """RLlib's env creator: the native vector environment of ``ctx["num_envs"]`` sub-environments
    when RLlib asks for one (``vector_entry_point`` mode), else a single environment; the other
    keys of ``ctx`` (RLlib's ``env_config``) are the environment's arguments."""
    # Imported here: Ray ships this function to the env runners by value, without this
    # module's imports, and importing bottlegym registers its environments with gymnasium.
    import bottlegym  # noqa: F401

    kwargs = dict(ctx)
    num_envs = kwargs.pop("num_envs", None)
    if num_envs is None:
        return gym.make(ENV_ID, **kwargs)
    return gym.make_vec(ENV_ID, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)


def success_rate(policy: Any, env_config: dict[str, Any], episodes: int, seed: int) -> float:
    """The share of ``episodes`` held-out episodes (episode ``e`` reset with ``seed + e``) that
    ``policy(obs) -> actions`` completes with success: bottlegym's evaluator, 4 at a time."""
    from bottlegym.evaluation import evaluate_policy

    return evaluate_policy(policy, ENV_ID, episodes, seed, num_envs=4, **env_config).success_rate


def main() -> None:
    """Parses the arguments, trains, evaluates and prints the comparison."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=40, help="PPO training iterations")
    parser.add_argument("--env-runners", type=int, default=1, help="Ray actors that sample (0: sample in the driver)")
    parser.add_argument("--num-envs", type=int, default=4, help="sub-environments of each runner's vector env")
    parser.add_argument("--batch", type=int, default=4000, help="environment steps per iteration")
    parser.add_argument("--eval-episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--address", default=None, help="the Ray cluster (auto: the one `ray start` began)")
    parser.add_argument("--quick", action="store_true", help="reduced mode: one tiny iteration, as in the tests")
    args = parser.parse_args()
    env_config: dict[str, Any] = {"reward_mode": "dense"}
    if args.quick:
        args.iterations, args.env_runners, args.num_envs, args.batch, args.eval_episodes = 1, 1, 2, 128, 4
        env_config["time_limit_s"] = 1.0

    import ray
    import torch
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig
    from ray.tune.registry import register_env

    torch.set_num_threads(1)  # leave the cores to the Rust threads
    ray.init(address=args.address, include_dashboard=False, logging_level="WARNING", log_to_driver=False)
    register_env(RLLIB_NAME, make_env)
    config = (
        PPOConfig()
        .environment(RLLIB_NAME, env_config=env_config)
        .env_runners(
            num_env_runners=args.env_runners,
            num_envs_per_env_runner=args.num_envs,
            gym_env_vectorize_mode=gym.VectorizeMode.VECTOR_ENTRY_POINT,
            num_cpus_per_env_runner=1,
        )
        .learners(num_learners=0)
        .training(
            train_batch_size_per_learner=args.batch,
            minibatch_size=min(args.batch, 256),
            num_epochs=5,
            lr=3e-4,
            gamma=0.99,
        )
        .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=[64, 64]))
        .debugging(seed=args.seed)
    )
    algo = config.build_algo()
    kinds = algo.env_runner_group.foreach_env_runner(
        lambda runner: type(runner.env.unwrapped).__name__, local_env_runner=args.env_runners == 0
    )
    print(f"env runners step {', '.join(sorted(set(kinds)))}")
    start = time.perf_counter()
    for _ in range(args.iterations):
        algo.train()
    print(f"trained {args.iterations} iterations of {args.batch} steps in {time.perf_counter() - start:.1f} s")

    module = algo.get_module()
    probe = make_env(env_config)
    space = probe.action_space
    probe.close()
    dist_cls = module.get_inference_action_dist_cls()

    def trained(obs: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            out = module.forward_inference({"obs": torch.as_tensor(obs, dtype=torch.float32)})
        action = dist_cls.from_logits(out["action_dist_inputs"]).to_deterministic().sample().numpy()
        return np.clip(action, space.low, space.high)

    eval_seed = 10**6 + args.seed  # episodes the training never saw
    s_trained = success_rate(trained, env_config, args.eval_episodes, eval_seed)
    s_random = success_rate(None, env_config, args.eval_episodes, eval_seed)  # None: random actions
    algo.stop()
    ray.shutdown()
    print(f"trained success rate {s_trained:.2f} vs random {s_random:.2f} over {args.eval_episodes} episodes")


if __name__ == "__main__":
    main()
