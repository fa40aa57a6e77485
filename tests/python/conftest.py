"""Fixtures of the tests of the ``bottlegym`` Python package (installed by scripts/test-all.sh)."""

from __future__ import annotations

import gymnasium as gym
import pytest

import bottlegym


from helpers import ONE_STEP_IDS


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers",
        "one_step: a test of the one-step environments' semantics (every episode one step "
        "long, info['params']): its env_id runs over the one-step ids only",
    )


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    """``env_id``: every registered id, one test each; the one-step ids for tests marked
    ``one_step`` (the control environments have their own tests of those rules in
    test_control.py)."""
    if "env_id" in metafunc.fixturenames and not any(
        m.name == "parametrize" and "env_id" in m.args[0] for m in metafunc.definition.iter_markers()
    ):
        one_step = metafunc.definition.get_closest_marker("one_step") is not None
        metafunc.parametrize("env_id", ONE_STEP_IDS if one_step else bottlegym.ENV_IDS)


@pytest.fixture
def env(env_id: str) -> bottlegym.BottlegymEnv:
    """The unwrapped single environment of ``env_id``."""
    return gym.make(env_id).unwrapped
