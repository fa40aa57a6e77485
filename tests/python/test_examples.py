"""The examples in examples/, each run in its reduced mode (``--quick``) as a subprocess."""

from __future__ import annotations

import pathlib
import re
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"


def run_example(script: str, *args: str, cwd: pathlib.Path) -> list[str]:
    """Runs ``examples/<script> --quick *args`` in ``cwd``; asserts it succeeds and returns its
    output lines."""
    result = subprocess.run(
        [sys.executable, str(EXAMPLES / script), "--quick", *args],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=cwd,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    return result.stdout.strip().splitlines()


#: The last line every training example prints.
LAST_LINE = re.compile(r"^trained success rate (\d\.\d\d) vs random (\d\.\d\d) over (\d+) episodes$")


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_sb3_example_runs_in_reduced_mode(algo: str, tmp_path: pathlib.Path) -> None:
    model = tmp_path / "model.zip"
    last = run_example("train_sb3.py", "--algo", algo, "--save", str(model), cwd=tmp_path)[-1]
    match = LAST_LINE.match(last)
    assert match, last
    trained, random, episodes = float(match[1]), float(match[2]), int(match[3])
    assert episodes == 100 and 0.0 <= random <= 1.0 and 0.0 <= trained <= 1.0
    assert model.exists()


#: The last line of examples/compare_with_kde.py.
COMPARE_LINE = re.compile(
    r"^kde success rate (\d\.\d\d) vs ppo (\d\.\d\d) vs random (\d\.\d\d) over (\d+) episodes$"
)


def test_compare_with_kde_runs_in_reduced_mode(tmp_path: pathlib.Path) -> None:
    lines = run_example("compare_with_kde.py", cwd=tmp_path)
    assert lines[0].startswith("KDE grid search: 70 episodes"), lines[0]
    match = COMPARE_LINE.match(lines[-1])
    assert match, lines[-1]
    assert int(match[4]) == 50
    # The smoke grid's KDE optimum inserts reliably; random actions often miss.
    assert float(match[1]) >= 0.9 and float(match[1]) > float(match[3])


def test_rllib_example_trains_ppo_on_the_native_vector_env(tmp_path: pathlib.Path) -> None:
    """examples/train_rllib.py in its reduced mode: RLlib's PPO, one env runner (a Ray actor)
    stepping the native vector environment through ``vector_entry_point``, one iteration."""
    pytest.importorskip("ray.rllib")
    result = subprocess.run(
        [sys.executable, str(EXAMPLES / "train_rllib.py"), "--quick"],
        capture_output=True,
        text=True,
        timeout=900,  # Ray's start and RLlib's imports; an actor at Ray's niceness is slow on a busy machine
        cwd=tmp_path,
        check=False,
    )
    assert result.returncode == 0, result.stderr[-4000:]
    lines = result.stdout.strip().splitlines()
    # RLlib steps bottlegym's own vector environment, not a vector of single ones it built.
    assert lines[0] == "env runners step PegInHoleControlVectorEnv", lines
    assert lines[1].startswith("trained 1 iterations of 128 steps"), lines
    match = LAST_LINE.match(lines[-1])
    assert match, lines[-1]
    assert int(match[3]) == 4
