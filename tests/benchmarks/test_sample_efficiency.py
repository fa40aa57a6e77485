"""The sample-efficiency benchmark's quick mode (benchmarks/sample_efficiency/, issue #6).

The quick mode runs two learners (random search, grid + KDE) on Peg-in-Hole with tiny budgets,
one seed and 20 held-out episodes, and writes the same files as the recorded benchmark. These
tests keep the harness working; they say nothing about the learners' quality.
"""

from __future__ import annotations

import csv
import json
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("matplotlib")

REPO = Path(__file__).resolve().parents[2]
HARNESS = REPO / "benchmarks" / "sample_efficiency" / "harness.py"
sys.path.insert(0, str(HARNESS.parent))

import harness  # noqa: E402
import learners  # noqa: E402


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, float]:
    """The quick mode run once as a subprocess, as a user would; its output directory and time."""
    out = tmp_path_factory.mktemp("sample_efficiency")
    start = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, str(HARNESS), "--quick", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=REPO,
    )
    elapsed = time.perf_counter() - start
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return out, elapsed


def test_quick_mode_writes_every_output(quick_run: tuple[Path, float]) -> None:
    out, elapsed = quick_run
    for name in ("report.md", "summary.json", "evaluations.csv", "runs_peg_in_hole.jsonl", "curves_peg_in_hole.png"):
        assert (out / name).is_file(), name
    assert (out / "curves_peg_in_hole.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # About 15-20 s on the 2-core machine when idle. The bound is loose on purpose: it catches
    # a quick mode that silently grew into a real run, not a machine shared with builds.
    assert elapsed < 240, f"the quick mode took {elapsed:.1f} s"


def test_quick_mode_curves_are_sane(quick_run: tuple[Path, float]) -> None:
    out, _ = quick_run
    summary = json.loads((out / "summary.json").read_text())
    task = summary["tasks"]["peg_in_hole"]
    assert summary["eval_episodes"] == 20
    ref = task["reference"]["success_rate"]
    assert 0.0 <= ref <= 1.0
    assert task["threshold"] == pytest.approx(0.95 * ref)
    assert task["target_budget"] == 146
    assert set(task["learners"]) == {"random search", "grid+KDE"}
    for name, data in task["learners"].items():
        episodes = [c["episodes"] for c in data["curve"]]
        assert episodes, name
        assert episodes == sorted(set(episodes)), f"{name}: episodes not strictly increasing: {episodes}"
        for c in data["curve"]:
            assert 0.0 <= c["q1"] <= c["median"] <= c["q3"] <= 1.0, (name, c)
            assert c["n_seeds"] == 1
    assert [c["episodes"] for c in task["learners"]["random search"]["curve"]] == [10, 30, 70]
    # The grid ladder, capped at 70 episodes in quick mode: 4 x 7 and 7 x 10 lattices, once each.
    assert [c["episodes"] for c in task["learners"]["grid+KDE"]["curve"]] == [28, 70]


def test_quick_mode_table_and_csv(quick_run: tuple[Path, float]) -> None:
    out, _ = quick_run
    report = (out / "report.md").read_text()
    assert "python benchmarks/sample_efficiency/harness.py --quick --out" in report
    rows = [line for line in report.splitlines() if line.startswith("| ")]
    assert any(r.startswith("| random search | 1 |") for r in rows), rows
    assert any(r.startswith("| grid+KDE | 1 |") for r in rows), rows
    with (out / "evaluations.csv").open() as handle:
        table = list(csv.DictReader(handle))
    learners_seen = {r["learner"] for r in table}
    assert learners_seen == {"reference", "box centre", "random search", "grid+KDE"}
    for r in table:
        assert 0.0 <= float(r["success_rate"]) <= 1.0
        assert float(r["mean_max_force_n"]) >= 0.0


def test_rerun_resumes_without_simulating(quick_run: tuple[Path, float]) -> None:
    """A rerun with the same arguments finds every run finished and rewrites identical results."""
    out, _ = quick_run
    before = (out / "evaluations.csv").read_text()
    lines_before = (out / "runs_peg_in_hole.jsonl").read_text()
    assert harness.main(["--quick", "--out", str(out)]) == 0
    assert (out / "runs_peg_in_hole.jsonl").read_text() == lines_before
    assert (out / "evaluations.csv").read_text() == before


def test_full_mode_refuses_fewer_than_200_eval_episodes() -> None:
    with pytest.raises(SystemExit):
        harness.parse_args(["--eval-episodes", "50"])


def test_oracle_enforces_the_budget_and_seeds_episodes() -> None:
    task = learners.TaskSpec.create("peg_in_hole")
    oracle = learners.Oracle(task, budget=3, run_seed=7)
    first = oracle.outcomes(np.zeros((2, 2)))
    assert first.shape == (2,) and oracle.episodes_used == 2
    with pytest.raises(learners.BudgetExceeded):
        oracle.outcomes(np.zeros((2, 2)))
    assert oracle.episodes_used == 2
    # Same run seed, same episodes: the oracle is deterministic.
    again = learners.Oracle(task, budget=3, run_seed=7).outcomes(np.zeros((2, 2)))
    np.testing.assert_array_equal(first, again)


def test_smoothed_best_prefers_a_repeatedly_good_neighbourhood() -> None:
    rng = np.random.default_rng(0)
    good = rng.normal([0.5, 0.5], 0.02, size=(20, 2))
    lucky = np.array([[-0.8, -0.8]])  # one success alone: the raw argmax would be as good
    x = np.vstack([lucky, good, rng.uniform(-1, 1, size=(40, 2))])
    y = np.concatenate([[1.0], np.ones(20) * 0.9, np.zeros(40)])
    best = learners.smoothed_best(x, y, np.array([0.1, 0.1]))
    assert np.linalg.norm(best - [0.5, 0.5]) < 0.1


class CentreLearner:
    """A user-defined learner through the interface: always the box centre, no episodes."""

    name = "centre"

    def settings(self) -> dict[str, Any]:
        return {}

    def run(self, oracle: learners.Oracle, checkpoints: list[int], seed: int) -> Iterator[learners.Checkpoint]:
        yield learners.Checkpoint(0, learners.FixedParams(oracle.task.to_physical(np.zeros(oracle.task.dim))))


def test_a_user_learner_runs_through_the_interface() -> None:
    task = learners.TaskSpec.create("peg_in_hole")
    evaluator = harness.Evaluator(task, episodes=8, eval_seed=3)
    try:
        assert isinstance(CentreLearner(), learners.Learner)
        points = harness.run_one(CentreLearner(), task, [10], seed=1, evaluator=evaluator, threads=0)
        # Common random numbers: the same set judged twice gives the same answer (from the cache).
        again = evaluator(learners.FixedParams(task.to_physical(np.zeros(2))))
    finally:
        evaluator.close()
    assert len(points) == 1 and points[0]["episodes"] == 0
    assert points[0]["success_rate"] == again["success_rate"]
