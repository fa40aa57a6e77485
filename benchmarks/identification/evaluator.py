"""One evaluation of the identification: θ → the map of the `paper` preset with θ merged over it
(`fidelity_map` for Peg-in-Hole, `pick_up_map` for Pick-Up: a `Problem`) → its features, appended
to the study's CSV.

Every evaluation is a row (θ, features, seed, scale, repetitions, wall time), written as soon as
it is done, so a study killed part-way loses nothing: a rerun finds the rows it has (same θ, seed,
scale and repetitions) and runs only the rest. The key holds nothing of the code: after a change
of the scene, the presets or the features, move the CSV aside, or its rows are reused.
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from features import FEATURES, PICK_UP_FEATURES, discrepancy, features_of, pick_up_discrepancy, pick_up_features_of
from unknowns import PICK_UP_UNKNOWNS, UNKNOWNS, Unknown, Value, flags_of, to_toml

REPO = Path(__file__).resolve().parents[2]
RESULTS = REPO / "benchmarks" / "results" / "identification"


@dataclass(frozen=True)
class Problem:
    """What one task's identification evaluates.

    Attributes:
        name: `peg_in_hole` or `pick_up` (the `--task` of `identify.py`).
        program: the release binary that simulates one map (`target/release/<program>`).
        unknowns: the declared unknowns.
        features: the features the program reports (each row's columns).
        objective_features: those the paper's objective weighs (a recovery test matches them).
        features_of: a program's JSON result → the features and `map_mean`.
        discrepancy: features (and an optional synthetic target) → the objective.
        optimum_of: a program's JSON result → the optimum's CSV columns (`optimum_columns`).
        optimum_columns: the columns `optimum_of` fills.
        reps: the repetitions per set of a full map (the paper's).
        csv: the study's CSV.
    """

    name: str
    program: str
    unknowns: tuple[Unknown, ...]
    features: tuple[str, ...]
    objective_features: tuple[str, ...]
    features_of: Callable[[Mapping[str, Any]], dict[str, float]]
    discrepancy: Callable[[Mapping[str, float], Mapping[str, float] | None], float]
    optimum_of: Callable[[Mapping[str, Any]], dict[str, float]]
    optimum_columns: tuple[str, ...]
    reps: int
    csv: Path

    @property
    def binary(self) -> Path:
        return REPO / "target" / "release" / self.program

    @property
    def columns(self) -> tuple[str, ...]:
        return (
            "study",
            "index",
            *(u.name for u in self.unknowns),
            "seed",
            "scale",
            "reps",
            *self.features,
            "map_mean",
            "objective",
            *self.optimum_columns,
            "wall_time_s",
        )


def _pih_optimum(result: Mapping[str, Any]) -> dict[str, float]:
    o = result["peg_in_hole"]["optimum"]
    return {"optimum_x_mm": 1e3 * o["x_pih_m"], "optimum_phi_deg": o["phi_pih_deg"]}


def _pu_optimum(result: Mapping[str, Any]) -> dict[str, float]:
    o = result["pick_up"]["optimum"]
    return {"optimum_h_mm": 1e3 * o["h_pu_m"], "optimum_x_mm": 1e3 * o["x_pu_m"], "optimum_phi_deg": o["phi_pu_deg"]}


PEG_IN_HOLE = Problem(
    name="peg_in_hole",
    program="fidelity_map",
    unknowns=UNKNOWNS,
    features=FEATURES,
    objective_features=("at_paper_optimum", "second_peak_prominence", "valley_between_paper_sets"),
    features_of=features_of,
    discrepancy=discrepancy,
    optimum_of=_pih_optimum,
    optimum_columns=("optimum_x_mm", "optimum_phi_deg"),
    reps=5,
    csv=RESULTS / "evaluations.csv",
)

PICK_UP = Problem(
    name="pick_up",
    program="pick_up_map",
    unknowns=PICK_UP_UNKNOWNS,
    features=PICK_UP_FEATURES,
    objective_features=PICK_UP_FEATURES,
    features_of=pick_up_features_of,
    discrepancy=pick_up_discrepancy,
    optimum_of=_pu_optimum,
    optimum_columns=("optimum_h_mm", "optimum_x_mm", "optimum_phi_deg"),
    reps=10,
    csv=RESULTS / "evaluations_pick_up.csv",
)

PROBLEMS: dict[str, Problem] = {p.name: p for p in (PEG_IN_HOLE, PICK_UP)}


def build() -> None:
    """Builds the identification's programs (release). Its dependencies are the test command's
    (`workspace-hack/` gives this build the tests' feature set; `tests/layout/test_workspace_hack.py`
    checks it), so after that command only these two are compiled, if anything."""
    programs = [arg for problem in PROBLEMS.values() for arg in ("--bin", problem.program)]
    subprocess.run(["cargo", "build", "--release", "--quiet", *programs], cwd=REPO, check=True)


def run_map(
    theta: Mapping[str, Value],
    *,
    seed: int,
    problem: Problem = PEG_IN_HOLE,
    scale: str = "full",
    reps: int | None = None,
    robot_episodes: int = 0,
    preset: str = "paper",
    extra_toml: str = "",
    extra_args: Sequence[str] = (),
) -> dict[str, Any]:
    """The JSON of `problem`'s program for θ over `preset` (`extra_toml` is merged after θ;
    `reps` defaults to the problem's).

    Raises:
        RuntimeError: the program failed (its message included), e.g. a θ out of a field's range.
    """
    text = to_toml(theta, problem.unknowns) + extra_toml
    with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as f:
        f.write(text)
        path = f.name
    try:
        done = subprocess.run(
            [
                str(problem.binary),
                "--preset",
                preset,
                "--config",
                path,
                "--seed",
                str(seed),
                "--scale",
                scale,
                "--reps",
                str(problem.reps if reps is None else reps),
                "--robot-episodes",
                str(robot_episodes),
                *flags_of(theta, problem.unknowns),
                *extra_args,
            ],
            capture_output=True,
            text=True,
            check=False,
        )
    finally:
        os.unlink(path)
    if done.returncode != 0:
        raise RuntimeError(f"{problem.program} failed for {dict(theta)}: {done.stderr.strip()}")
    result: dict[str, Any] = json.loads(done.stdout)
    return result


@dataclass
class Evaluator:
    """Evaluates θs and keeps every row in `csv_path`.

    Attributes:
        csv_path: the study's CSV (appended to; created with its header).
        study: the name written in each row's `study` column (`screen`, `fit`, `recover`...).
        scale, reps: the lattice and repetitions of each map (`None`: the problem's, the paper's).
        objective: the function of a row's features that the study minimises.
        problem: the task whose maps these are.
    """

    csv_path: Path
    study: str
    objective: Any
    scale: str = "full"
    reps: int | None = None
    problem: Problem = PEG_IN_HOLE

    def __post_init__(self) -> None:
        self.csv_path = Path(self.csv_path)
        if self.reps is None:
            self.reps = self.problem.reps
        self._done: dict[tuple[str, ...], dict[str, str]] = {}
        if self.csv_path.exists():
            rows = read_rows(self.csv_path)
            columns = self.problem.columns
            if rows and tuple(rows[0]) != columns:
                rows = self._migrate(rows)
            for row in rows:
                self._done[self._key(row)] = row

    def _migrate(self, rows: list[dict[str, str]]) -> list[dict[str, str]]:
        """Rows written before an unknown was declared get its column with the preset's value
        (what their maps had), so that they keep their keys; the file is replaced atomically.

        Raises:
            ValueError: the file is not this problem's study (a column it lacks, or one missing
                that is not an unknown), e.g. a Peg-in-Hole CSV given to a Pick-Up study.
        """
        columns = self.problem.columns
        defaults = {u.name: _text(u.paper) for u in self.problem.unknowns}
        old = set(rows[0])
        foreign = sorted(old - set(columns))
        missing = sorted(c for c in columns if c not in old and c not in defaults)
        if foreign or missing:
            raise ValueError(
                f"{self.csv_path} is not a {self.problem.name} study's CSV "
                f"(columns {foreign} not expected, {missing} missing); choose another --csv"
            )
        rows = [{c: row.get(c, defaults.get(c, "")) for c in columns} for row in rows]
        tmp = self.csv_path.with_suffix(".csv.tmp")
        with tmp.open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=columns)
            writer.writeheader()
            writer.writerows(rows)
        os.replace(tmp, self.csv_path)
        return rows

    def _identity(self, theta: Mapping[str, Value], seed: int) -> dict[str, str]:
        """The columns that name an evaluation: the study, θ, the seed, scale and repetitions."""
        return {
            "study": self.study,
            **{u.name: _text(theta.get(u.name, u.paper)) for u in self.problem.unknowns},
            "seed": str(seed),
            "scale": self.scale,
            "reps": str(self.reps),
        }

    def __call__(self, theta: Mapping[str, Value], seed: int, index: int = 0) -> dict[str, float]:
        """The features (and `objective`) of θ's map on `seed`, from the CSV when it has them."""
        identity = self._identity(theta, seed)
        key = self._key(identity)
        if key in self._done:
            # The features are the map's; the objective is this study's, so it is worked out
            # again (a recovery test's target differs from run to run).
            row = self._done[key]
            cached = {k: float(row[k]) for k in (*self.problem.features, "map_mean")}
            cached["objective"] = float(self.objective(cached))
            return cached
        started = time.perf_counter()
        result = run_map(theta, seed=seed, problem=self.problem, scale=self.scale, reps=self.reps)
        feats = self.problem.features_of(result)
        feats["objective"] = float(self.objective(feats))
        row = {
            **identity,
            "index": str(index),
            **{k: repr(v) for k, v in feats.items()},
            **{k: repr(v) for k, v in self.problem.optimum_of(result).items()},
            "wall_time_s": f"{time.perf_counter() - started:.2f}",
        }
        new = not self.csv_path.exists()
        self.csv_path.parent.mkdir(parents=True, exist_ok=True)
        with self.csv_path.open("a", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=self.problem.columns)
            if new:
                writer.writeheader()
            writer.writerow(row)
        self._done[key] = row
        return feats

    def _key(self, row: Mapping[str, str]) -> tuple[str, ...]:
        return (row["study"], *(row[u.name] for u in self.problem.unknowns), row["seed"], row["scale"], row["reps"])


def _text(value: Value) -> str:
    return value if isinstance(value, str) else repr(float(value))


def read_rows(path: Path) -> list[dict[str, str]]:
    """The rows of a study CSV."""
    with Path(path).open(newline="") as f:
        return list(csv.DictReader(f))
