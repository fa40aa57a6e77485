"""The Ray benchmark's scaling model (benchmarks/ray/overhead.py), checked by hand: it must be
right before its figure says anything."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest


sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks" / "ray"))

import overhead  # noqa: E402


def test_the_even_rule_of_before_is_four_tasks_per_cpu_at_most_64_sets() -> None:
    assert overhead.even_chunk(128, 2) == 16  # 8 tasks on 2 CPUs
    assert overhead.even_chunk(15725, 2) == 64  # capped
    assert overhead.even_chunk(3, 64) == 1


def test_the_model_runs_each_chunk_on_the_cpu_that_frees_first() -> None:
    # 8 sets of 1 s on 2 CPUs: guided chunks 2, 2, 1, 1, 1, 1; both CPUs take 2 + 1 + 1 sets.
    assert overhead.model_time(8, 1.0, 0.0, 1, 2, None) == pytest.approx(4.0)
    # With 0.5 s per task, each CPU runs three tasks: 2.5 + 1.5 + 1.5.
    assert overhead.model_time(8, 1.0, 0.5, 1, 2, None) == pytest.approx(5.5)
    # On 64 nodes: chunks of 1, 128 tasks on 128 CPUs at once: a set plus the task overhead.
    assert overhead.model_time(128, 1.0, 0.25, 64, 2, None) == pytest.approx(1.25)
    # One set per task: the overhead is paid per set.
    assert overhead.model_time(10, 1.0, 0.5, 1, 2, 1) == pytest.approx(5 * 1.5)
    # A last, partly filled round of tasks costs as much as a full one.
    assert overhead.model_time(9, 1.0, 0.0, 1, 2, 1) == pytest.approx(5.0)
    # 128 sets on 3 CPUs: chunks of 11 leave a last round of 11 on one CPU (4 × 11 = 44 s); the
    # guided chunks end within a set of the even 128 / 3 = 42.7 s.
    assert overhead.model_time(128, 1.0, 0.0, 1, 3, 11) == pytest.approx(44.0)
    assert 128 / 3 <= overhead.model_time(128, 1.0, 0.0, 1, 3, None) <= 128 / 3 + 1


def test_the_modelled_sweeps_are_the_reproductions() -> None:
    # agents/src/paper.rs: the smoke lattices are 5 × 5 × 7 and 7 × 10, one repetition; the
    # paper's are 17 × 25 × 37 (10 repetitions) and 13 × 46 (5).
    assert overhead.reproduction_sweeps("smoke") == {"pick_up": (175, 1), "peg_in_hole": (70, 1)}
    assert overhead.reproduction_sweeps("full") == {"pick_up": (15725, 10), "peg_in_hole": (598, 5)}


def test_the_chunks_benchmark_runs_both_rules_on_the_smoke_sweeps() -> None:
    """``benchmarks/ray/chunks.py`` on the smoke lattices (175 and 70 sets, 2 CPUs): guided chunks
    16 + 13 tasks (175/4, then a quarter of what is left each time; 70 likewise), even chunks of
    ⌈175/8⌉ = 22 and ⌈70/8⌉ = 9 sets, 8 + 8 tasks."""
    pytest.importorskip("ray")
    script = Path(__file__).resolve().parents[2] / "benchmarks" / "ray" / "chunks.py"
    run = subprocess.run([sys.executable, str(script), "--scale", "smoke", "--rounds", "1", "--cpus", "2"],
                         capture_output=True, text=True, timeout=300, check=True)
    assert "guided: sweeps" in run.stdout and ", 29 tasks" in run.stdout.split("guided: sweeps")[-1].splitlines()[0]
    assert ", 16 tasks" in run.stdout.split("even: sweeps")[-1].splitlines()[0]
