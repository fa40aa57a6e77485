"""The identification study (benchmarks/identification/, issue #30): its declared unknowns, its
screening on an analytic function with known influential inputs, its objective, and the recovery
test at a small scale (the full study is a benchmark).
"""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "benchmarks" / "identification"))

import features
import identify
import unknowns
from screening import morris_screen


def test_the_readme_carries_the_declared_unknowns() -> None:
    readme = (REPO / "benchmarks" / "results" / "identification" / "README.md").read_text()
    assert unknowns.markdown_table() in readme, "rerun `identify.py table` into the README"
    assert unknowns.markdown_table(unknowns.PICK_UP_UNKNOWNS) in readme, "rerun `identify.py table --task pick_up`"


def test_theta_becomes_the_fields_it_names() -> None:
    theta = {"clearance_m": 0.002, "stop": "cap", "end_depth_m": "stroke", "hole_error_frame": "hole"}
    parsed = tomllib.loads(unknowns.to_toml(theta))
    assert parsed["scene"]["deposit_crate"]["clearance_m"] == 0.002
    assert parsed["motion"]["protective_stop_n"] == 10000.0
    assert "insertion_end_depth_m" not in parsed["motion"]  # the stroke: the preset's own
    assert parsed["noise"]["hole_error_frame"] == "hole"
    with pytest.raises(ValueError, match="not a declared unknown"):
        unknowns.to_toml({"clearence_m": 0.002})
    # The fork's side is a reading of the map, a switch of the program, not a field.
    assert unknowns.to_toml({"fork_side": "+x"}) == ""
    assert unknowns.flags_of({"fork_side": "+x", "clearance_m": 0.002}) == ["--mirror-fork"]
    assert unknowns.flags_of({"fork_side": "-x"}) == []
    assert tomllib.loads(unknowns.to_toml({"hole_plane_m": -0.01})) == {"motion": {"hole_plane_offset_m": -0.01}}
    # The lever is the frame's inline table; it and the frame's choice cannot both be given.
    lever = tomllib.loads(unknowns.to_toml({"hole_error_lever_m": 0.18, "fork_yaw_deg": 90.0}))
    assert lever == {"noise": {"hole_error_frame": {"lever_m": 0.18}}, "motion": {"fork_yaw_deg": 90.0}}
    with pytest.raises(ValueError, match="both set noise.hole_error_frame"):
        unknowns.to_toml({"hole_error_lever_m": 0.18, "hole_error_frame": "hole"})
    # At its paper value the lever leaves the field to the frame's choice, and the other way round.
    paper = unknowns.paper_theta()
    assert tomllib.loads(unknowns.to_toml({**paper, "hole_error_frame": "hole"}))["noise"]["hole_error_frame"] == "hole"
    assert tomllib.loads(unknowns.to_toml(paper))["noise"]["hole_error_frame"] == "crate"
    lever = tomllib.loads(unknowns.to_toml({**paper, "hole_error_lever_m": 0.2}))["noise"]["hole_error_frame"]
    assert lever == {"lever_m": 0.2}
    # With neither moved the choice is written, whatever the order θ lists them in.
    both_paper = {"hole_error_lever_m": 0.13, "hole_error_frame": "crate"}
    assert tomllib.loads(unknowns.to_toml(both_paper))["noise"]["hole_error_frame"] == "crate"
    # The map's mirror and a turned fork are two readings of one side.
    with pytest.raises(ValueError, match="cannot both leave"):
        unknowns.to_toml({"fork_side": "+x", "fork_yaw_deg": 90.0})


def test_the_pick_up_unknowns_become_pick_up_fields() -> None:
    theta = {"approach_m": 0.04, "grasp_length_m": 0.02, "grasp_angle_deg": 30.0, "noise_axes": "isotropic"}
    parsed = tomllib.loads(unknowns.to_toml(theta, unknowns.PICK_UP_UNKNOWNS))
    assert parsed == {
        "motion": {"approach_distance_m": 0.04},
        "reward": {"grasp_score_length_m": 0.02, "grasp_score_angle_deg": 30.0},
        "noise": {"model": "isotropic"},
    }
    # A Peg-in-Hole unknown is not a Pick-Up one.
    with pytest.raises(ValueError, match="not a declared unknown"):
        unknowns.to_toml({"clearance_m": 0.002}, unknowns.PICK_UP_UNKNOWNS)
    assert features.pick_up_discrepancy({"at_paper_optimum": 1.0}) == 0.0
    assert features.pick_up_discrepancy({"at_paper_optimum": 0.6}) == pytest.approx(0.16)


def test_unit_coordinates_map_onto_each_range_and_back() -> None:
    for u in (*unknowns.UNKNOWNS, *unknowns.PICK_UP_UNKNOWNS):
        for x in (0.0, 0.3, 0.99, 1.0):
            value = u.from_unit(x)
            if u.is_choice:
                assert value in u.choices
                assert u.from_unit(u.to_unit(value)) == value
            else:
                assert u.low <= float(value) <= u.high
                assert u.to_unit(value) == pytest.approx(x)
    # The paper preset's value of every unknown lies in its declared range.
    for u in (*unknowns.UNKNOWNS, *unknowns.PICK_UP_UNKNOWNS):
        assert u.paper in u.choices if u.is_choice else u.low <= float(u.paper) <= u.high, u.name


def test_assignments_are_checked_against_the_declared_ranges() -> None:
    assert identify.parse_assignments(["clearance_m=0.002", "stop=cap"]) == {"clearance_m": 0.002, "stop": "cap"}
    with pytest.raises(ValueError, match=r"clearance_m = 0.01: must be in \[0.001, 0.004\]"):
        identify.parse_assignments(["clearance_m=0.01"])
    with pytest.raises(ValueError, match="must be one of stop, cap"):
        identify.parse_assignments(["stop=halt"])
    with pytest.raises(ValueError, match="not declared"):
        identify.parse_assignments(["friction=0.3"])


def test_the_objective_is_zero_only_for_the_paper_s_figure() -> None:
    paper = {"at_paper_optimum": 1.0, "second_peak_prominence": 1.0, "valley_between_paper_sets": 0.5}
    assert features.discrepancy(paper) == 0.0
    # Today's `paper` preset, as the step study reads it at 240 Hz x 4.
    today = {"at_paper_optimum": 0.47, "second_peak_prominence": 0.93, "valley_between_paper_sets": 1.0}
    assert features.discrepancy(today) == pytest.approx(0.53**2 + 0.07**2 + 0.4**2)
    # Against a synthetic target it is the squared distance, zero at the target itself.
    assert features.discrepancy(today, today) == 0.0
    assert features.discrepancy(paper, today) > 0.0


def test_morris_finds_the_influential_inputs_of_a_known_function() -> None:
    # y = 4 a + 2 b^2 + 0.5 a c, and d does nothing: μ* ranks a > b > c and d gets exactly 0;
    # c acts only through its interaction, so its σ is of the order of its μ*.
    def f(u: np.ndarray, _: int) -> list[float]:
        a, b, c, _d = u
        return [4 * a + 2 * b**2 + 0.5 * a * c]

    result = morris_screen(["a", "b", "c", "d"], ["y"], f, trajectories=10, seed=3)
    ranking = result.ranking("y")
    assert [name for name, _ in ranking] == ["a", "b", "c", "d"]
    mu = dict(ranking)
    assert mu["a"] == pytest.approx(4.0 + 0.25, abs=0.3)  # ∂y/∂a = 4 + 0.5 c, c ~ U{0,1/3,2/3,1}
    assert 1.0 < mu["b"] < 3.0  # (2 b²)' over the grid's steps: between 2·(2/3)Δ and 2·2
    assert mu["d"] == 0.0
    assert result.sigma[2, 0] > 0.1 * mu["c"]


@pytest.fixture(scope="module")
def fidelity_map() -> None:
    """Builds the identification's binaries (`fidelity_map`, `pick_up_map`) once."""
    from evaluator import build

    build()


def test_the_recovery_test_finds_a_known_clearance_at_smoke_scale(tmp_path: Path, fidelity_map: None) -> None:
    """The pipeline's own check (issue #30, step 3) at a test's size: a synthetic paper at a known
    clearance, fitted on other seeds, is recovered within a third of the range, and two truths
    at opposite ends come back in order. At this size the figure's three features alone do not
    identify the clearance (their noise over seeds is as large as its effect; README), so the
    synthetic paper also gives its map's mean. The full-scale run is `identify.py recover`."""
    pytest.importorskip("botorch")
    recovered = {}
    for truth in (0.0015, 0.0035):
        args = identify.main_parser().parse_args(
            [
                "recover",
                "--scale",
                "smoke",
                "--reps",
                "3",
                "--budget",
                "9",
                "--unknowns",
                "clearance_m",
                "--truth",
                f"clearance_m={truth}",
                "--features",
                "all",
                "--csv",
                str(tmp_path / "evaluations.csv"),
            ]
        )
        out = identify.recover(args)
        recovered[truth] = out["recovered"]["clearance_m"]
        assert out["error_in_range"]["clearance_m"] < 1 / 3, out
    assert recovered[0.0015] < recovered[0.0035], recovered
    # Every map is a row of the study's CSV: 2 targets + 2 × 9 fit evaluations.
    rows = (tmp_path / "evaluations.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 + 18


def test_the_held_out_checks_read_the_physics_of_the_paper_preset(tmp_path: Path, fidelity_map: None) -> None:
    """`identify.py validate` at a test's size on today's `paper` preset: §3.3's sixteen cases
    are run and judged (the small errors insert below 10 N, as `env/tests/fork_grasp.rs` also
    finds), the robot's four sets come from the `robot` preset, and the seven checks are booleans
    none of which the objective saw."""
    out = tmp_path / "validation.json"
    code = identify.main(
        ["validate", "--scale", "smoke", "--reps", "1", "--seeds", "2", "--robot-episodes", "10", "--out", str(out)]
    )
    assert code == 0
    import json

    result = json.loads(out.read_text())
    assert len(result["tolerance"]) == 16 and sum(t["large"] for t in result["tolerance"]) == 8
    assert result["checks"]["small errors insert below 10 N (§3.3)"] is True
    assert len(result["checks"]) == 7
    assert [(round(1e3 * s["x_pih_m"], 1), s["phi_pih_deg"]) for s in result["robot_sets"]] == [
        (3.5, 5.0),
        (-10.0, -30.0),
        (-2.5, -15.0),
        (5.0, 25.0),
    ]
    assert identify.main(["validate", "--theta", "clearance_m=9"]) == 2


def test_the_pick_up_recovery_finds_a_known_approach_at_smoke_scale(tmp_path: Path, fidelity_map: None) -> None:
    """Pick-Up's recovery test at a test's size: a synthetic paper whose Xpu starts 45 mm or
    70 mm from the neck, fitted on other seeds from the density's reading at the paper's optimum
    and the map's mean S·G, comes back within a third of the range and in order."""
    pytest.importorskip("botorch")
    recovered = {}
    for truth in (0.045, 0.07):
        out = identify.recover(
            identify.main_parser().parse_args(
                [
                    "recover", "--task", "pick_up", "--scale", "smoke", "--reps", "2", "--budget", "8",
                    "--unknowns", "approach_m", "--truth", f"approach_m={truth}", "--features", "all",
                    "--csv", str(tmp_path / "pick_up.csv"),
                ]
            )
        )
        recovered[truth] = out["recovered"]["approach_m"]
        assert out["error_in_range"]["approach_m"] < 1 / 3, out
    assert recovered[0.045] < recovered[0.07], recovered
    header = (tmp_path / "pick_up.csv").read_text().splitlines()[0].split(",")
    assert {"approach_m", "grasp_length_m", "optimum_h_mm", "at_paper_optimum"} <= set(header)


def test_the_pick_up_held_out_checks_run_on_the_robot_preset(tmp_path: Path, fidelity_map: None) -> None:
    out = tmp_path / "validation.json"
    code = identify.main(
        ["validate", "--task", "pick_up", "--scale", "smoke", "--reps", "1", "--seeds", "2",
         "--robot-episodes", "20", "--out", str(out)]
    )
    assert code == 0
    import json

    result = json.loads(out.read_text())
    assert len(result["checks"]) == 3 and all(isinstance(v, bool) for v in result["checks"].values())
    assert sum(result["robot_failures"].values()) == round(20 * (1 - result["robot_set"]["success"]))
    assert len(result["optima"]) == 2
    assert identify.main(["validate", "--task", "pick_up", "--theta", "approach_m=0.2"]) == 2


def test_slipping_is_the_main_failure_only_when_it_outnumbers_every_other() -> None:
    none = {"missed": 0, "tipped": 0, "pushed_away": 0, "slipped": 0, "diverged": 0, "unreachable": 0}
    assert identify.slipping_is_the_main_failure({**none, "slipped": 2, "missed": 1})
    assert not identify.slipping_is_the_main_failure({**none, "slipped": 1, "missed": 1})  # a tie
    assert not identify.slipping_is_the_main_failure(none)  # no failure at all
    assert not identify.slipping_is_the_main_failure({**none, "slipped": 3, "tipped": 4})


def test_a_csv_of_the_other_task_is_refused_not_rewritten(tmp_path: Path) -> None:
    from evaluator import PEG_IN_HOLE, PICK_UP, Evaluator

    path = tmp_path / "evaluations.csv"
    header = ",".join(PEG_IN_HOLE.columns)
    path.write_text(header + "\n" + ",".join("0" for _ in PEG_IN_HOLE.columns) + "\n")
    with pytest.raises(ValueError, match="not a pick_up study"):
        Evaluator(path, study="x", objective=lambda f: 0.0, problem=PICK_UP)
    assert path.read_text().startswith(header)
    # A row from before an unknown was declared gets the preset's value in its new column.
    old = [c for c in PEG_IN_HOLE.columns if c != "fork_side"]
    path.write_text(",".join(old) + "\n" + ",".join("0" for _ in old) + "\n")
    Evaluator(path, study="x", objective=lambda f: 0.0)
    rows = identify.read_rows(path)
    assert list(rows[0]) == list(PEG_IN_HOLE.columns) and rows[0]["fork_side"] == "-x"
