"""One evaluation of the identification: θ → the Peg-in-Hole map of the `paper` preset with θ
merged over it (`fidelity_map`) → its features, appended to the study's CSV.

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
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from features import FEATURES, features_of
from unknowns import UNKNOWNS, Value, to_toml

REPO = Path(__file__).resolve().parents[2]
FIDELITY_MAP = REPO / "target" / "release" / "fidelity_map"


def build() -> Path:
    """Builds `fidelity_map` (release) and returns its path."""
    subprocess.run(
        ["cargo", "build", "--release", "-q", "-p", "bottlegym-benchmarks", "--bin", "fidelity_map"],
        cwd=REPO,
        check=True,
    )
    return FIDELITY_MAP


def run_map(
    theta: Mapping[str, Value],
    *,
    seed: int,
    scale: str = "full",
    reps: int = 5,
    robot_episodes: int = 0,
    preset: str = "paper",
    extra_toml: str = "",
    extra_args: Sequence[str] = (),
) -> dict[str, Any]:
    """`fidelity_map`'s JSON for θ over `preset` (`extra_toml` is merged after θ).

    Raises:
        RuntimeError: `fidelity_map` failed (its message included), e.g. a θ out of a field's range.
    """
    text = to_toml(theta) + extra_toml
    with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as f:
        f.write(text)
        path = f.name
    try:
        done = subprocess.run(
            [
                str(FIDELITY_MAP),
                "--preset",
                preset,
                "--config",
                path,
                "--seed",
                str(seed),
                "--scale",
                scale,
                "--reps",
                str(reps),
                "--robot-episodes",
                str(robot_episodes),
                *extra_args,
            ],
            capture_output=True,
            text=True,
            check=False,
        )
    finally:
        os.unlink(path)
    if done.returncode != 0:
        raise RuntimeError(f"fidelity_map failed for {dict(theta)}: {done.stderr.strip()}")
    result: dict[str, Any] = json.loads(done.stdout)
    return result


COLUMNS: tuple[str, ...] = (
    "study",
    "index",
    *(u.name for u in UNKNOWNS),
    "seed",
    "scale",
    "reps",
    *FEATURES,
    "map_mean",
    "objective",
    "optimum_x_mm",
    "optimum_phi_deg",
    "wall_time_s",
)


@dataclass
class Evaluator:
    """Evaluates θs and keeps every row in `csv_path`.

    Attributes:
        csv_path: the study's CSV (appended to; created with its header).
        study: the name written in each row's `study` column (`screen`, `fit`, `recover`...).
        scale, reps: the lattice and repetitions of each map.
        objective: the function of a row's features that the study minimises.
    """

    csv_path: Path
    study: str
    objective: Any
    scale: str = "full"
    reps: int = 5

    def __post_init__(self) -> None:
        self.csv_path = Path(self.csv_path)
        self._done: dict[tuple[str, ...], dict[str, str]] = {}
        if self.csv_path.exists():
            for row in read_rows(self.csv_path):
                self._done[_key(row)] = row

    def _identity(self, theta: Mapping[str, Value], seed: int) -> dict[str, str]:
        """The columns that name an evaluation: the study, θ, the seed, scale and repetitions."""
        return {
            "study": self.study,
            **{u.name: _text(theta.get(u.name, u.paper)) for u in UNKNOWNS},
            "seed": str(seed),
            "scale": self.scale,
            "reps": str(self.reps),
        }

    def __call__(self, theta: Mapping[str, Value], seed: int, index: int = 0) -> dict[str, float]:
        """The features (and `objective`) of θ's map on `seed`, from the CSV when it has them."""
        identity = self._identity(theta, seed)
        key = _key(identity)
        if key in self._done:
            # The features are the map's; the objective is this study's, so it is worked out
            # again (a recovery test's target differs from run to run).
            row = self._done[key]
            cached = {k: float(row[k]) for k in (*FEATURES, "map_mean")}
            cached["objective"] = float(self.objective(cached))
            return cached
        started = time.perf_counter()
        result = run_map(theta, seed=seed, scale=self.scale, reps=self.reps)
        feats = features_of(result)
        feats["objective"] = float(self.objective(feats))
        optimum = result["peg_in_hole"]["optimum"]
        row = {
            **identity,
            "index": str(index),
            **{k: repr(v) for k, v in feats.items()},
            "optimum_x_mm": repr(1e3 * optimum["x_pih_m"]),
            "optimum_phi_deg": repr(optimum["phi_pih_deg"]),
            "wall_time_s": f"{time.perf_counter() - started:.2f}",
        }
        new = not self.csv_path.exists()
        self.csv_path.parent.mkdir(parents=True, exist_ok=True)
        with self.csv_path.open("a", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=COLUMNS)
            if new:
                writer.writeheader()
            writer.writerow(row)
        self._done[key] = row
        return feats

def _key(row: Mapping[str, str]) -> tuple[str, ...]:
    return (row["study"], *(row[u.name] for u in UNKNOWNS), row["seed"], row["scale"], row["reps"])


def _text(value: Value) -> str:
    return value if isinstance(value, str) else repr(float(value))


def read_rows(path: Path) -> list[dict[str, str]]:
    """The rows of a study CSV."""
    with Path(path).open(newline="") as f:
        return list(csv.DictReader(f))
