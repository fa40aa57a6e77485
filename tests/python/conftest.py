"""Fixtures of the tests of the ``bottlegym`` Python package (installed by scripts/test-all.sh)."""

from __future__ import annotations

import gymnasium as gym
import pytest

import bottlegym


@pytest.fixture(params=bottlegym.ENV_IDS)
def env_id(request: pytest.FixtureRequest) -> str:
    """Every registered id, one test each."""
    return request.param


@pytest.fixture
def env(env_id: str) -> bottlegym.BottlegymEnv:
    """The unwrapped single environment of ``env_id``."""
    return gym.make(env_id).unwrapped
