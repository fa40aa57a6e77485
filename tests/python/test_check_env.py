"""gymnasium's and stable-baselines3's environment checkers over every registered id."""

from __future__ import annotations

import warnings

import gymnasium as gym
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from helpers import CONTROL_IDS, DEPOSIT_ID


def made(env_id: str) -> gym.Env:
    """``gym.make(env_id)`` outside the checks: for the ``-v0`` ids gymnasium's registry warns
    that a newer version exists, which says nothing about the environment."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*is out of date", category=DeprecationWarning)
        return gym.make(env_id)


def test_gymnasium_check_env_passes_without_warnings(env_id: str) -> None:
    env = made(env_id).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=False)


def test_sb3_check_env_passes_without_warnings(env_id: str) -> None:
    env = made(env_id).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(env, warn=True)


def test_made_env_steps_through_the_passive_checker_without_warnings(env_id: str) -> None:
    env = made(env_id)  # OrderEnforcing(PassiveEnvChecker(env))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env.reset(seed=0)
        env.action_space.seed(0)
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        if env_id == DEPOSIT_ID and info["stage"] == "pick_up" and not (terminated or truncated):
            # A deposit whose Pick-Up held the bottle ends with its insertion.
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
    # A one-step episode ends with its step (a deposit with its last); a control episode goes on.
    assert (terminated or truncated) == (env_id not in CONTROL_IDS)
