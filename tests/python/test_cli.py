"""The command line from Python (``python -m bottlegym``, ``bottlegym.cli.main``): the Rust
binary's command line, built into the extension."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bottlegym import _bottlegym
from bottlegym.cli import main


def run_module(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bottlegym", *args], capture_output=True, text=True, timeout=120, check=False
    )


def test_python_dash_m_runs_an_episode_as_the_binary_does() -> None:
    result = run_module("episode", "pih", "--x", "0", "--phi-deg", "0", "--noise", "none", "--json")
    assert result.returncode == 0, result.stderr
    outcome = json.loads(result.stdout)
    assert outcome["success"] is True and outcome["diverged"] is False
    # The same episode through the Python API: the command line is the same engine.
    import gymnasium as gym

    env = gym.make("bottlegym/PegInHole-v1", noise_model="none")
    env.reset(seed=0)
    _, _, _, _, info = env.step([0.0, 0.0])
    assert info["max_force_n"] == pytest.approx(outcome["max_force_n"], rel=1e-12)


def test_the_cli_flags_and_the_python_keywords_mean_the_same_and_fail_alike() -> None:
    # Both go through one options layer (bottlegym_env::options::Keywords): the same fixed error
    # and arm give the same episode, and the same mistake the same rule, each in its own spelling.
    error = [0.004, -0.002, 0.0, 0.0, 6.0, 0.0]
    result = run_module(
        "episode", "pick-up", "--h", "0", "--x", "-0.03", "--phi-deg", "0", "--noise", "fixed",
        "--bottle-error", ",".join(map(str, error)), "--robot", "ur5", "--json",
    )
    assert result.returncode == 0, result.stderr
    outcome = json.loads(result.stdout)
    import bottlegym

    env = bottlegym.PickUpEnv(noise_model="fixed", bottle_error=error, robot="ur5", strict_actions=True)
    env.reset(seed=0)
    low, high = env.action_low, env.action_high
    physical = np.array([0.0, -0.03, 0.0])
    _, _, _, _, info = env.step(2 * (physical - low) / (high - low) - 1)
    assert info["bottle_lift_m"] == outcome["bottle_lift_m"]
    assert info["failure_cause"] == outcome["failure_cause"] and info["physics_steps"] == outcome["physics_steps"]

    cli = run_module("episode", "pih", "--x", "0", "--phi-deg", "0", "--hole-error", "0,0,0,0,0,0")
    assert cli.returncode == 1 and "--hole-error needs --noise fixed (got --noise paper)" in cli.stderr
    with pytest.raises(bottlegym.ConfigError, match=r"hole_error needs noise_model='fixed' \(got noise_model=None\)"):
        bottlegym.PegInHoleEnv(hole_error=[0] * 6)
    cli = run_module("episode", "pih", "--x", "0", "--phi-deg", "0", "--noise", "fixed", "--hole-error", "0,0,0,0,46,0")
    assert cli.returncode == 1 and "--hole-error component 5 = 46" in cli.stderr
    with pytest.raises(bottlegym.ConfigError, match=r"hole_error\[4\] = 46"):
        bottlegym.PegInHoleEnv(noise_model="fixed", hole_error=[0, 0, 0, 0, 46, 0])


def test_help_version_and_usage_errors_return_their_codes(capfd: pytest.CaptureFixture[str]) -> None:
    version = run_module("--version")
    assert version.returncode == 0 and version.stdout.strip() == f"bottlegym {_bottlegym.__version__}"
    assert "--executor" in run_module("reproduce", "--help").stdout
    bad = run_module("reproduce", "--scale", "huge")
    assert bad.returncode == 2 and "invalid value 'huge' for '--scale" in bad.stderr
    # In-process too: main returns the code, it does not exit the interpreter.
    assert main(["episode", "pih", "--x", "1", "--phi-deg", "0"]) == 1
    assert "--x = 1 is outside the accepted range [-0.03, 0.03] m" in capfd.readouterr().err


def test_ray_flags_need_the_ray_executor_and_a_readable_config(capfd: pytest.CaptureFixture[str]) -> None:
    assert main(["reproduce", "--scale", "smoke", "--address", "auto", "--out", "/nonexistent/x"]) == 1
    assert "--address needs --executor ray" in capfd.readouterr().err
    assert main(["reproduce", "--executor", "ray", "--pick-up-config", "/no/such.toml"]) == 1
    assert "cannot read configuration '/no/such.toml'" in capfd.readouterr().err


def test_the_ray_plan_is_the_reproductions_sweeps(tmp_path: Path) -> None:
    plan = _bottlegym.cli_ray_plan(
        ["bottlegym", "reproduce", "--scale", "smoke", "--seed", "5", "--out", str(tmp_path), "--executor", "ray"]
    )
    assert plan is not None and plan["address"] is None and plan["progress"] is True
    tasks = [(s["task"], s["grid"], Path(s["results_path"]).name, s["seed"]) for s in plan["sweeps"]]
    assert tasks == [
        ("pick_up", "smoke", "pick_up_sweep.csv", _bottlegym.derive_seed(5, 1)),
        ("peg_in_hole", "smoke", "peg_in_hole_sweep.csv", _bottlegym.derive_seed(5, 2)),
    ]
    assert _bottlegym.cli_ray_plan(["bottlegym", "reproduce", "--scale", "smoke"]) is None
