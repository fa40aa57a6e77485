"""The Ray benchmark's scaling model (benchmarks/ray/overhead.py), checked by hand: it must be
right before its figure says anything."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from bottlegym.distributed import default_chunk_size

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks" / "ray"))

import overhead  # noqa: E402


def test_the_default_chunk_size_is_four_tasks_per_cpu_at_most_64_sets() -> None:
    assert default_chunk_size(128, 2) == 16  # 8 tasks on 2 CPUs
    assert default_chunk_size(15725, 2) == 64  # capped
    assert default_chunk_size(3, 64) == 1


def test_the_model_splits_work_into_waves_of_tasks() -> None:
    # 128 sets of 1 s on one node of 2 CPUs: chunks of 16, 8 tasks, 4 waves of 16 s.
    assert overhead.model_time(128, 1.0, 0.0, 1, 2, None) == pytest.approx(64.0)
    # On 64 nodes: chunks of 1, 128 tasks on 128 CPUs, one wave: a set plus the task overhead.
    assert overhead.model_time(128, 1.0, 0.25, 64, 2, None) == pytest.approx(1.25)
    # One set per task: the overhead is paid per set.
    assert overhead.model_time(10, 1.0, 0.5, 1, 2, 1) == pytest.approx(5 * 1.5)
    # A last, partly filled wave costs as much as a full one.
    assert overhead.model_time(9, 1.0, 0.0, 1, 2, 1) == pytest.approx(5.0)


def test_the_modelled_sweeps_are_the_reproductions() -> None:
    # agents/src/paper.rs: the smoke lattices are 5 × 5 × 7 and 7 × 10, one repetition; the
    # paper's are 17 × 25 × 37 (10 repetitions) and 13 × 46 (5).
    assert overhead.reproduction_sweeps("smoke") == {"pick_up": (175, 1), "peg_in_hole": (70, 1)}
    assert overhead.reproduction_sweeps("full") == {"pick_up": (15725, 10), "peg_in_hole": (598, 5)}
