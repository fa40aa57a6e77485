"""A smoke test of an installed bottlegym wheel: run with the interpreter it is installed in.

    python tests/wheel/smoke.py

scripts/test-all.sh and scripts/build-wheel.sh run it in a fresh venv that has the wheel, its
dependencies from PyPI and no cargo or rustc on PATH; it needs nothing else (no pytest, no repo
on sys.path). It makes, resets and steps every registered environment, runs the KDE agent on
its smoke grid, and runs `python -m bottlegym --version` and one episode through the command line.
"""

import json
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium

import bottlegym

REPO = Path(__file__).resolve().parents[2]


def main() -> None:
    where = Path(bottlegym.__file__).resolve()
    # The installed package, not the work tree's bindings/python (no -e install, no sys.path).
    assert REPO / "bindings" not in where.parents, where
    print(f"bottlegym {bottlegym.__version__} on Python {sys.version.split()[0]} from {where.parent}")

    assert bottlegym.ENV_IDS, "no registered environment ids"
    # gymnasium's note that a -v0 id has a -v1.
    warnings.filterwarnings("ignore", message=".*is out of date", category=DeprecationWarning)
    for env_id in bottlegym.ENV_IDS:
        env = gymnasium.make(env_id)
        obs, _ = env.reset(seed=0)
        assert env.observation_space.contains(obs), env_id
        obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs), env_id
        assert isinstance(terminated, bool) and isinstance(truncated, bool), env_id
        float(reward)
        env.close()
    print(f"made, reset and stepped {len(bottlegym.ENV_IDS)} ids: {', '.join(bottlegym.ENV_IDS)}")

    for task in bottlegym.agents.TASKS:
        result = bottlegym.agents.KdeGridSearch(task, grid="smoke", repetitions=1).run(seed=0)
        assert result.optimum, task
        print(f"KDE agent, {task}, smoke grid: optimum {result.optimum}")

    cli = [sys.executable, "-m", "bottlegym"]
    version = subprocess.run([*cli, "--version"], check=True, capture_output=True, text=True).stdout
    assert version.split() == ["bottlegym", bottlegym.__version__], version
    episode = subprocess.run(
        [*cli, "episode", "peg-in-hole", "--x", "0", "--phi-deg", "0", "--json"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    outcome = json.loads(episode)
    assert outcome["task"] == "peg_in_hole", outcome
    print(f"{version.strip()}; one episode through the command line: success = {outcome['success']}")


if __name__ == "__main__":
    main()
