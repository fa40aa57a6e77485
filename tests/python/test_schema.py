"""One outcome schema: the command line's ``--json`` and the Python ``info`` of the same episode
carry the same fields with the same names, units and values (both come from
``bottlegym_env::record``)."""

from __future__ import annotations

import functools
import json
import math
import pathlib
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import bottlegym  # noqa: F401  (registers the ids)

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))

from release_build import release_build  # noqa: E402

#: What the JSON adds to the step's info.
EPISODE_KEYS = {"task", "reward", "terminated", "truncated"}
#: What the Python step adds: whether its normalized action was clipped to the box (the command
#: line takes physical values and refuses one outside its range).
PYTHON_KEYS = {"action_clipped"}


@functools.cache
def _cli() -> pathlib.Path:
    return release_build() / "bottlegym"


def cli_json(*args: str) -> dict:
    out = subprocess.run(
        [str(_cli()), "episode", *args, "--json"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout)


CASES = [
    (
        "bottlegym/PegInHole-v1",
        ["pih", "--x", "0.0035", "--phi-deg", "5", "--seed", "7"],
        [0.0035, math.radians(5)],
    ),
    (
        "bottlegym/PickUp-v1",
        ["pick-up", "--h", "0.0025", "--x", "-0.0275", "--phi-deg", "-7.5", "--seed", "7"],
        [0.0025, -0.0275, math.radians(-7.5)],
    ),
]


@pytest.mark.parametrize(("env_id", "args", "action"), CASES, ids=["peg_in_hole", "pick_up"])
def test_the_cli_json_and_the_python_info_are_one_schema(env_id: str, args: list[str], action: list[float]) -> None:
    doc = cli_json(*args)
    env = gym.make(env_id)
    env.reset(seed=7)
    # The command line's --seed s runs the episode a Python reset(seed=s) runs.
    _, reward, terminated, truncated, info = env.step(env.unwrapped.to_normalized(action))
    assert set(doc) - EPISODE_KEYS == set(info) - PYTHON_KEYS, set(doc) ^ set(info)
    assert info["action_clipped"] is False
    assert doc["reward"] == reward and doc["terminated"] == terminated and doc["truncated"] == truncated
    for key, value in info.items():
        if key in PYTHON_KEYS:
            continue
        if isinstance(value, np.ndarray):
            np.testing.assert_allclose(doc[key], value, rtol=0, atol=1e-12, err_msg=key)
        elif isinstance(value, float) and math.isnan(value):
            assert doc[key] is None, key
        else:
            assert doc[key] == value, key
    assert isinstance(info["failure_cause"], str)
