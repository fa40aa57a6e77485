"""The sample-efficiency benchmark (benchmarks/sample_efficiency/, issues #6 and #19).

The quick mode runs four learners (random search, grid + KDE, BoTorch, NGOpt) on Peg-in-Hole
with tiny budgets, two seeds and 20 held-out episodes, and writes the same files as the recorded
benchmark. Besides keeping the harness working, the tests check its statistics against hand
computations, that the benchmark's box is hard (the centre fails where the reference succeeds),
that no learner starts at the centre, and that the two model-based learners find the optimum of
a known function.
"""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import bottlegym

pytest.importorskip("matplotlib")

REPO = Path(__file__).resolve().parents[2]
HARNESS = REPO / "benchmarks" / "sample_efficiency" / "harness.py"
sys.path.insert(0, str(HARNESS.parent))

import harness  # noqa: E402
import learners  # noqa: E402
import reference  # noqa: E402
import stats  # noqa: E402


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
    assert summary["eval_episodes"] == 20 and summary["preset"] == "paper"
    ref = task["reference"]["success_rate"]
    assert 0.0 <= ref <= 1.0
    assert task["threshold"] == pytest.approx(0.95 * ref)
    assert task["target_budget"] == 146
    assert set(task["learners"]) == {"random search", "grid+KDE", "GP-BO (BoTorch)", "NGOpt (nevergrad)"}
    assert len(task["random_points"]) == harness.RANDOM_POINTS
    for name, data in task["learners"].items():
        episodes = [c["episodes"] for c in data["curve"]]
        assert episodes, name
        assert episodes == sorted(set(episodes)), f"{name}: episodes not strictly increasing: {episodes}"
        for c in data["curve"]:
            assert 0.0 <= c["q1"] <= c["median"] <= c["q3"] <= 1.0, (name, c)
            assert 0.0 <= c["ci_low"] <= c["iqm"] <= c["ci_high"] <= 1.0, (name, c)
            assert c["regret_iqm"] >= 0.0
            assert c["n_seeds"] == 2
        for mark in ("90", "95"):
            assert len(data["episodes_to_pct"][mark]) == 2
    assert [c["episodes"] for c in task["learners"]["random search"]["curve"]] == [10, 30, 70]
    # The grid ladder, capped at 70 episodes in quick mode: 4 x 7 and 7 x 10 lattices, once each.
    assert [c["episodes"] for c in task["learners"]["grid+KDE"]["curve"]] == [28, 70]


def test_quick_mode_table_and_csv(quick_run: tuple[Path, float]) -> None:
    out, _ = quick_run
    report = (out / "report.md").read_text()
    assert "python benchmarks/sample_efficiency/harness.py --quick --out" in report
    rows = [line for line in report.splitlines() if line.startswith("| ")]
    assert any(r.startswith("| random search | 2 |") for r in rows), rows
    assert any(r.startswith("| grid+KDE (built-in) | 2 |") for r in rows), rows
    assert "**Is the benchmark hard enough?**" in report
    with (out / "evaluations.csv").open() as handle:
        table = list(csv.DictReader(handle))
    learners_seen = {r["learner"] for r in table}
    assert learners_seen == {"reference", "box centre", "random point", "random search", "grid+KDE", "GP-BO (BoTorch)",
                             "NGOpt (nevergrad)"}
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


def test_the_retired_online_kde_lcb_says_it_is_online_kde(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        harness.parse_args(["--learners", "random,online_kde_lcb"])
    assert "online_kde_lcb is online_kde" in capsys.readouterr().err
    with pytest.raises(ValueError, match="pass online_kde"):
        learners.make_learner("online_kde_lcb", learners.TaskSpec.create("peg_in_hole"))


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


# --------------------------------------------------------------------------------------------
# Statistics (issue #19), against hand computations
# --------------------------------------------------------------------------------------------


def test_iqm_is_the_mean_of_the_middle_half() -> None:
    assert stats.iqm([8, 1, 7, 2, 6, 3, 5, 4]) == pytest.approx(4.5)  # mean of 3, 4, 5, 6
    assert stats.iqm([0, 0, 1, 1, 1, 1, 1, 1, 100, 100]) == pytest.approx(1.0)  # outliers cut


def test_iqm_interval_covers_and_narrows_with_more_seeds() -> None:
    rng = np.random.default_rng(3)
    few = rng.normal(0.6, 0.1, 10)
    many = rng.normal(0.6, 0.1, 200)
    point, low, high = stats.iqm_ci(few, seed=1)
    assert low <= point <= high and high - low > 0.02
    _, low_m, high_m = stats.iqm_ci(many, seed=1)
    assert high_m - low_m < (high - low) / 2
    assert low_m < 0.6 < high_m
    assert stats.iqm_ci(few, seed=1) == (point, low, high)  # seeded
    assert stats.iqm_ci([0.5, 0.5, 0.5], seed=1) == (0.5, 0.5, 0.5)


def test_episodes_to_a_mark_and_their_ecdf() -> None:
    assert stats.first_reaching([10, 20, 40], [0.1, 0.9, 0.5], 0.8) == 20
    assert stats.first_reaching([10, 20], [0.1, 0.2], 0.8) == float("inf")
    x, frac = stats.ecdf([40.0, 10.0, float("inf"), 20.0])
    assert x.tolist() == [10.0, 20.0, 40.0] and frac.tolist() == [0.25, 0.5, 0.75]


def _record(learner: str, seed_index: int, points: list[tuple[int, float]]) -> dict[str, Any]:
    return {"learner": learner, "seed_index": seed_index, "settings": {}, "wall_s": 1.0,
            "points": [{"episodes": e, "success_rate": v, "mean_max_force_n": 10.0, "recommendation": [0.0, 0.0]}
                       for e, v in points]}


def test_aggregate_regret_targets_and_winners_by_hand() -> None:
    records = [_record("reference", 0, [(0, 0.8)]), _record("box centre", 0, [(0, 0.1)])]
    records += [_record("random point", i, [(0, 0.0)]) for i in range(3)]
    # "good" reaches 0.9 at 100 episodes on every seed; "poor" stays at 0.2.
    records += [_record("good", i, [(10, 0.3), (100, 0.9)]) for i in range(4)]
    records += [_record("poor", i, [(10, 0.2), (100, 0.2)]) for i in range(4)]
    data = harness.aggregate(records, "peg_in_hole", [10, 100], eval_episodes=200)
    assert data["best_known"] == pytest.approx(0.9)  # a learner beat the reference
    assert data["threshold"] == pytest.approx(0.76)
    good, poor = data["learners"]["good"], data["learners"]["poor"]
    assert [c["regret_iqm"] for c in good["curve"]] == pytest.approx([0.6, 0.0])
    assert [c["regret_iqm"] for c in poor["curve"]] == pytest.approx([0.7, 0.7])
    assert good["episodes_to_pct"]["95"] == [100.0] * 4 and poor["episodes_to_pct"]["90"] == [float("inf")] * 4
    # The target budget (146) takes each seed's last recommendation within it.
    assert good["at_target_budget"]["iqm"] == pytest.approx(0.9) and good["target_met"]
    assert not poor["target_met"]
    assert data["check"]["centre_fraction_of_reference"] == pytest.approx(0.125)
    by_budget = {w["budget"]: w for w in data["winners"]}
    assert by_budget[100]["ranking"][0]["learner"] == "good" and by_budget[100]["separated"]
    assert by_budget[10]["ranking"][0]["learner"] == "good"


# --------------------------------------------------------------------------------------------
# The box (issue #19): the centre is not the answer
# --------------------------------------------------------------------------------------------


def test_pick_up_offset_box_moves_the_paper_box_by_a_third() -> None:
    paper = learners.TaskSpec.create("pick_up", box="paper")
    offset = learners.TaskSpec.create("pick_up")
    assert offset.box == learners.BENCHMARK_BOX["pick_up"] == "offset"
    np.testing.assert_allclose(offset.high - offset.low, paper.high - paper.low)
    np.testing.assert_allclose(offset.low - paper.low, (paper.high - paper.low) / 3)
    with pytest.raises(ValueError, match="offset"):
        learners.TaskSpec.create("peg_in_hole", box="offset")


def test_the_benchmark_centre_fails_where_the_reference_succeeds() -> None:
    """On the paper preset, the Pick-Up benchmark box's centre fails while the recorded KDE
    optimum succeeds on the same episodes: the box centre is not the answer."""
    task = learners.TaskSpec.create("pick_up")
    (_, _, reference), (_, _, centre), *_ = harness.baselines(task, harness.RECORDED_REPORTS["paper"], 0)
    result = bottlegym.agents.evaluate("pick_up", np.stack([reference, centre]), episodes=40, seed=5, **task.env_kwargs())
    ref_rate, centre_rate = (float(v) for v in result.success_rate)
    assert ref_rate >= 0.9 and centre_rate <= 0.2, (ref_rate, centre_rate)


def test_baselines_refuse_a_report_of_another_preset() -> None:
    task = learners.TaskSpec.create("peg_in_hole", preset="robot")
    with pytest.raises(ValueError, match="preset"):
        harness.baselines(task, harness.RECORDED_REPORTS["paper"], 0)


@pytest.mark.parametrize("algo", ["PPO", "SAC"])
def test_sb3_learners_start_at_a_seeded_random_point(algo: str) -> None:
    task = learners.TaskSpec.create("peg_in_hole")
    learner = learners.Sb3Learner(algo)
    oracle = learners.Oracle(task, budget=1, run_seed=11)
    checkpoint = next(iter(learner.run(oracle, [0], seed=11)))
    assert checkpoint.episodes == 0
    obs = np.random.default_rng(0).normal(0.0, 0.01, size=(5, 6)).astype(np.float32)
    actions, _ = checkpoint.recommendation.policy.predict(obs, deterministic=True)
    expected = np.random.default_rng(bottlegym.derive_seed(11, 2)).uniform(-0.8, 0.8, size=2)
    np.testing.assert_allclose(actions, np.broadcast_to(expected, actions.shape), atol=0.03)
    assert np.abs(expected).max() > 0.1  # not the centre


# --------------------------------------------------------------------------------------------
# The model-based learners find a known optimum
# --------------------------------------------------------------------------------------------


class BumpOracle:
    """An oracle whose success probability is a Gaussian bump at ``peak`` (normalized units)."""

    def __init__(self, budget: int, peak: np.ndarray, seed: int) -> None:
        self.task = learners.TaskSpec.create("peg_in_hole")
        self.budget = budget
        self.episodes_used = 0
        self.peak = peak
        self._rng = np.random.default_rng(seed)

    def outcomes(self, normalized: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(normalized)
        assert len(x) <= self.budget - self.episodes_used
        self.episodes_used += len(x)
        p = 0.95 * np.exp(-(((x - self.peak) / 0.3) ** 2).sum(axis=1))
        return (self._rng.random(len(x)) < p).astype(np.float64)


def test_beta_posterior_by_hand() -> None:
    mean, var = learners.beta_posterior(np.array([0.0, 2.0]), np.array([2.0, 2.0]))
    np.testing.assert_allclose(mean, [0.25, 0.75])
    np.testing.assert_allclose(var, [3 / 80, 3 / 80])  # Beta(1, 3): ab / ((a+b)^2 (a+b+1))


@pytest.mark.parametrize("name", ["botorch", "ngopt"])
def test_model_based_learners_find_a_known_optimum(name: str) -> None:
    peak = np.array([0.55, -0.45])
    task = learners.TaskSpec.create("peg_in_hole")
    learner = learners.make_learner(name, task)
    oracle = BumpOracle(160, peak, seed=2)
    checkpoints = list(learner.run(oracle, [16, 160], seed=4))  # type: ignore[arg-type]
    first, last = (task.to_normalized(c.recommendation.params) for c in checkpoints)
    assert oracle.episodes_used == 160
    assert np.linalg.norm(last - peak) < 0.25, (first, last)


# --------------------------------------------------------------------------------------------
# The dense reference (issue #30): the best set of a held-out evaluation, not the KDE optimum
# --------------------------------------------------------------------------------------------


def test_the_dense_reference_confirms_the_best_screened_sets_and_becomes_the_baseline(tmp_path: Path) -> None:
    task = learners.TaskSpec.create("peg_in_hole")
    grid = reference.lattice(task, (0.03, math.radians(45.0)))
    assert len(grid) == 9 and all(task.contains(p) for p in grid)
    np.testing.assert_allclose(grid.min(axis=0), task.low)
    np.testing.assert_allclose(grid.max(axis=0), task.high)
    out = reference.dense_reference(task, tmp_path, harness.RECORDED_REPORTS["paper"], screen_episodes=12, confirm=3,
                                    confirm_episodes=30, steps=(0.03, math.radians(45.0)))
    assert out["candidates"] == 10 and out["candidate_sources"] == {"KDE optimum": 1, "run": 0, "lattice": 9}
    confirmed = out["confirmed"]
    # The three best of the screen, confirmed on their own episodes; the chosen is the best there.
    assert len(confirmed) == 3 and [r["screen"] for r in confirmed] == sorted((r["screen"] for r in confirmed), reverse=True)
    assert out["chosen"]["confirmed"] == max(r["confirmed"] for r in confirmed)
    # The confirmation's values are on its own stream, independent of the screen's.
    again = bottlegym.agents.evaluate("peg_in_hole", np.array([out["chosen"]["params"]]), episodes=30,
                                      seed=int(harness.derive_seed(0, reference.CONFIRM_STREAM)), **task.env_kwargs())
    assert float(again.success_rate[0]) == out["chosen"]["confirmed"]
    # Its value is measured once more, on a third stream that chose nothing.
    valued = bottlegym.agents.evaluate("peg_in_hole", np.array([out["chosen"]["params"]]), episodes=30,
                                       seed=int(harness.derive_seed(0, reference.VALUE_STREAM)), **task.env_kwargs())
    assert float(valued.success_rate[0]) == out["chosen"]["value"]
    harness.reference_path(tmp_path, "peg_in_hole").write_text(json.dumps(out))
    labels = [(label, list(params)) for label, _, params in harness.baselines(task, harness.RECORDED_REPORTS["paper"], 0, tmp_path)]
    assert labels[0] == ("reference", out["chosen"]["params"]) and labels[1][0] == "KDE optimum"
    robot = learners.TaskSpec.create("peg_in_hole", preset="robot")
    with pytest.raises(ValueError, match="preset"):
        harness.load_reference(tmp_path, robot)
