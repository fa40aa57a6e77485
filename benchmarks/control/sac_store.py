"""Where a ``train_sac.py`` run keeps its results: ``evaluations.csv`` and ``episodes.csv`` are
appended and fsynced row by row, so a killed run keeps every evaluation it finished and
``--report-only`` can rebuild the report from them.
"""

from __future__ import annotations

import csv
import os
import time
from pathlib import Path
from typing import Any

from sac_heldout import CAUSES

EVAL_FIELDS = [
    "eval",
    "env_steps",
    "wall_s",
    "train_wall_s",
    "train_episodes",
    "train_success_last100",
    "train_successes_total",
    "success_rate",
    "wilson_lo",
    "wilson_hi",
    "successes",
    "episodes",
    "mean_return",
    "mean_length",
    "eval_s",
    *[f"n_{c}" for c in CAUSES],
    "n_other",
]


def append_csv(path: Path, fields: list[str], row: dict[str, Any]) -> None:
    new = not path.exists()
    with path.open("a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        if new:
            w.writeheader()
        w.writerow(row)
        f.flush()
        os.fsync(f.fileno())


def log(msg: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", flush=True)


def read_rows(path: Path) -> list[dict[str, str]]:
    with path.open() as f:
        return list(csv.DictReader(f))

