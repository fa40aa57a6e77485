"""Sweeps on Ray (issue #20), on a local Ray of two CPUs: the CSV is byte-identical to a local
run's, a killed driver resumes to the same file, and a task that raises is retried, then
reported with nothing lost."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import bottlegym
import numpy as np
import pytest
from bottlegym import agents, distributed
from bottlegym.distributed import MAX_CHUNK, ChunksFailed, chunk_sizes

ray = pytest.importorskip("ray")
from ray_faults import failing_chunks  # noqa: E402 (after the skip when Ray is missing)

#: 5 × 5 Peg-in-Hole sets, 2 episodes each: big enough for many chunks, small enough for CI.
GRID = {"x_pih_m": (-0.01, 0.01, 0.005), "phi_pih_rad": (-0.2, 0.2, 0.1)}
ARGS: dict[str, Any] = {"grid": GRID, "repetitions": 2}


def test_a_given_chunk_size_cuts_the_sets_evenly_and_the_last_chunk_takes_the_rest() -> None:
    assert chunk_sizes(10, 2, 3) == [3, 3, 3, 1]
    assert chunk_sizes(6, 2, 3) == [3, 3]
    assert chunk_sizes(0, 2, 3) == chunk_sizes(0, 2) == []


def test_default_chunks_are_guided_a_share_of_what_is_left_large_first_single_sets_last() -> None:
    # 8 sets on 2 CPUs: a quarter of what is left, rounded up: 8/4, 6/4, 4/4, 3/4, ...
    assert chunk_sizes(8, 2) == [2, 2, 1, 1, 1, 1]
    for sets, cpus in ((2223, 2), (598, 2), (70, 2), (15725, 128), (3, 64), (1, 1)):
        sizes = chunk_sizes(sets, cpus)
        assert sum(sizes) == sets
        assert all(1 <= c <= MAX_CHUNK for c in sizes)
        assert sizes == sorted(sizes, reverse=True), "large chunks first"
        assert sizes[-1] == 1, "the sweep ends on single sets"
    assert chunk_sizes(2223, 2)[:30] == [MAX_CHUNK] * 30, "capped while much is left"
    # Tasks of 2 CPUs on 4 CPUs: 2 run at once, so the chunks are those of 2 slots.
    assert chunk_sizes(8, 4 / 2) == [2, 2, 1, 1, 1, 1]


def test_chunk_sizes_refuses_what_would_drop_or_never_end() -> None:
    for bad, field in (((-1, 2), "sets"), ((8, 0), "slots"), ((8, 2, 0), "chunk_size"), ((8, 2, -1), "chunk_size")):
        with pytest.raises(ValueError, match=field):
            chunk_sizes(*bad)


@pytest.fixture(scope="module")
def local_ray() -> Iterator[str]:
    """A local Ray of two CPUs for the module; its address, for drivers in other processes."""
    ray.init(num_cpus=2, include_dashboard=False, logging_level="WARNING", log_to_driver=False)
    try:
        yield ray.get_runtime_context().gcs_address
    finally:
        ray.shutdown()


@pytest.fixture(scope="module")
def local_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[bytes, str, Any]:
    """The local run every Ray run must equal: its CSV, its metadata and its KDE result."""
    path = tmp_path_factory.mktemp("local") / "sweep.csv"
    result = agents.KdeGridSearch("peg_in_hole", results_path=path, threads=2, **ARGS).run(seed=3)
    return path.read_bytes(), path.with_suffix(".meta.json").read_text(), result


def test_ray_grid_search_writes_the_local_csv_byte_for_byte(
    local_ray: str, local_run: tuple[bytes, str, Any], tmp_path: Path
) -> None:
    expected_csv, expected_meta, local = local_run
    path = tmp_path / "sweep.csv"
    search = agents.KdeGridSearch(
        "peg_in_hole", results_path=path, executor="ray", executor_options={"chunk_size": 3}, **ARGS
    )
    result = search.run(seed=3)
    assert path.read_bytes() == expected_csv
    assert path.with_suffix(".meta.json").read_text() == expected_meta
    assert result.episodes == 25 * 2
    assert result.optimum == local.optimum
    np.testing.assert_array_equal(result.density, local.density)
    np.testing.assert_array_equal(result.success_rate, local.success_rate)


DRIVER = textwrap.dedent(
    """
    import sys, ray
    from bottlegym import agents
    ray.init(address=sys.argv[1], log_to_driver=False, logging_level="WARNING")
    grid = {"x_pih_m": (-0.01, 0.01, 0.005), "phi_pih_rad": (-0.2, 0.2, 0.1)}
    agents.sweep("peg_in_hole", grid=grid, repetitions=2, seed=3, results_path=sys.argv[2],
                 executor="ray", executor_options={"chunk_size": 1})
    """
)


def rows(path: Path) -> int:
    return max(0, path.read_text().count("\n") - 1) if path.exists() else 0


def test_a_killed_driver_resumes_to_the_same_csv(local_ray: str, local_run: tuple[bytes, str, Any], tmp_path: Path) -> None:
    expected = local_run[0]
    path = tmp_path / "ray" / "sweep.csv"
    driver = subprocess.Popen([sys.executable, "-c", DRIVER, local_ray, str(path)], start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while rows(path) < 3 and driver.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        before_kill = rows(path)
        os.killpg(driver.pid, signal.SIGKILL)
    finally:
        driver.wait()
    assert 3 <= before_kill < 25, f"the driver was killed after {before_kill} of 25 sets (too late to test resuming)"
    kept = rows(path)
    assert kept >= before_kill, "finished chunks are kept"
    agents.sweep("peg_in_hole", seed=3, results_path=path, executor="ray", **ARGS)
    assert path.read_bytes() == expected


TWO_NODES = textwrap.dedent(
    """
    import json, sys, threading, time
    from pathlib import Path
    import ray
    from ray.cluster_utils import Cluster
    from bottlegym import agents

    out, reps = Path(sys.argv[1]), int(sys.argv[2])
    cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 1, "include_dashboard": False})
    worker = cluster.add_node(num_cpus=1)
    cluster.wait_for_nodes()
    ray.init(address=cluster.address, logging_level="WARNING", log_to_driver=False)
    grid = {"x_pih_m": (-0.01, 0.01, 0.005), "phi_pih_rad": (-0.2, 0.2, 0.1)}
    done = {}

    def sweep():
        try:
            agents.sweep("peg_in_hole", grid=grid, repetitions=reps, seed=3, results_path=str(out),
                         executor="ray", executor_options={"chunk_size": 1, "max_retries": 3})
            done["ok"] = True
        except BaseException as err:
            done["error"] = repr(err)

    def rows():
        return max(0, out.read_text().count("\\n") - 1) if out.exists() else 0

    # Both nodes must have taken tasks before the worker goes: wait for a few finished sets.
    thread = threading.Thread(target=sweep)
    thread.start()
    deadline = time.monotonic() + 120
    while rows() < 4 and thread.is_alive() and time.monotonic() < deadline:
        time.sleep(0.01)
    removed_at = rows()
    cluster.remove_node(worker)
    thread.join(300)
    print(json.dumps({"removed_at": removed_at, **done}))
    ray.shutdown()
    cluster.shutdown()
    """
)


def test_a_sweep_survives_losing_a_node_of_a_two_node_cluster(tmp_path: Path) -> None:
    """A two-node local cluster (``ray.cluster_utils.Cluster``, one CPU each) loses its worker
    node mid-sweep: the tasks that ran there are retried on the head, and the CSV equals the
    local run's byte for byte."""
    reps = 12  # 25 sets of 12 episodes: a few seconds, so the node goes while tasks are out
    local = tmp_path / "local.csv"
    agents.sweep("peg_in_hole", grid=GRID, repetitions=reps, seed=3, results_path=local, threads=2)
    path = tmp_path / "ray" / "sweep.csv"
    out = subprocess.run(
        [sys.executable, "-c", TWO_NODES, str(path), str(reps)], capture_output=True, text=True, timeout=400, check=False
    )
    assert out.returncode == 0, out.stderr[-3000:]
    report = json.loads(out.stdout.strip().splitlines()[-1])
    assert report.get("ok"), report
    assert 4 <= report["removed_at"] < 25, f"the node went after {report['removed_at']} of 25 sets"
    assert path.read_bytes() == local.read_bytes()


def test_a_ray_sweep_without_results_path_equals_the_local_one_and_leaves_no_file(
    local_ray: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Without ``results_path`` the rows come back to a scratch file, removed afterwards."""
    import dataclasses
    import tempfile

    local = agents.sweep("peg_in_hole", seed=3, threads=2, **ARGS)
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    on_ray = agents.sweep("peg_in_hole", seed=3, executor="ray", executor_options={"chunk_size": 4}, **ARGS)
    for f in dataclasses.fields(local):
        a, b = getattr(local, f.name), getattr(on_ray, f.name)
        if f.name == "wall_time_s":
            continue
        assert np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b, f.name
    assert list(tmp_path.iterdir()) == [], "the scratch folder is removed"


def test_tasks_of_two_cpus_are_chunked_for_the_tasks_that_run_at_once(
    local_ray: str, local_run: tuple[bytes, str, Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``num_cpus=2`` on 2 CPUs: one task at a time, each on 2 Rust threads; the same file."""
    from bottlegym import distributed

    seen: list[float] = []

    def recording(sets: int, slots: float, chunk_size: int | None = None) -> list[int]:
        seen.append(slots)
        return chunk_sizes(sets, slots, chunk_size)

    monkeypatch.setattr(distributed, "chunk_sizes", recording)
    path = tmp_path / "sweep.csv"
    agents.sweep("peg_in_hole", seed=3, results_path=path, executor="ray", executor_options={"num_cpus": 2}, **ARGS)
    assert seen == [1.0]
    assert path.read_bytes() == local_run[0]


def failing(monkeypatch: pytest.MonkeyPatch, tmp_path: Path, times: int, only_sets: tuple[int, ...] = ()) -> Path:
    """Makes the chunk tasks of the sweeps that follow fail ``times`` times (only the chunks
    holding one of ``only_sets``, if given); returns the folder their attempts are counted in."""
    marks = tmp_path / "marks"
    marks.mkdir()
    monkeypatch.setattr(distributed, "_run_chunk", failing_chunks(marks, times, only_sets))
    return marks


def test_a_failing_task_is_retried(
    local_ray: str, local_run: tuple[bytes, str, Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    expected = local_run[0]
    path = tmp_path / "ray" / "sweep.csv"
    marks = failing(monkeypatch, tmp_path, times=2)
    options = {"chunk_size": 5, "max_retries": 2}
    agents.sweep("peg_in_hole", seed=3, results_path=path, executor="ray", executor_options=options, **ARGS)
    assert path.read_bytes() == expected
    attempts = sorted(int(p.read_text()) for p in marks.iterdir())
    assert attempts == [3] * 5, "each of the 5 chunks failed twice and succeeded on its third attempt"


def test_a_task_that_keeps_failing_is_reported_and_nothing_is_lost(
    local_ray: str, local_run: tuple[bytes, str, Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    expected = local_run[0]
    path = tmp_path / "ray" / "sweep.csv"
    marks = failing(monkeypatch, tmp_path, times=99, only_sets=(7,))
    options = {"chunk_size": 5, "max_retries": 1}
    with pytest.raises(ChunksFailed, match=r"1 of 5 Ray tasks failed after 1 retries \(5 sets, the first starting at set 5") as info:
        agents.sweep("peg_in_hole", seed=3, results_path=path, executor="ray", executor_options=options, **ARGS)
    assert info.value.failed[0][0] == [5, 6, 7, 8, 9]
    assert rows(path) == 20, "the other four chunks are saved"
    assert (marks / "attempts-5").read_text() == "2", "one try and one retry"
    monkeypatch.undo()
    agents.sweep("peg_in_hole", seed=3, results_path=path, executor="ray", **ARGS)
    assert path.read_bytes() == expected


def test_executor_arguments_are_checked() -> None:
    with pytest.raises(bottlegym.ConfigError, match="executor = 'dask'"):
        agents.KdeGridSearch("peg_in_hole", executor="dask")
    with pytest.raises(bottlegym.ConfigError, match="executor_options are for executor='ray'"):
        agents.KdeGridSearch("peg_in_hole", executor_options={"chunk_size": 2})
    with pytest.raises(bottlegym.ConfigError, match="unknown \\['chunks'\\]"):
        agents.KdeGridSearch("peg_in_hole", executor="ray", executor_options={"chunks": 2})
    for bad, field in (({"chunk_size": 0}, "chunk_size"), ({"num_cpus": -1}, "num_cpus"), ({"max_retries": 1000}, "max_retries")):
        with pytest.raises(bottlegym.ConfigError, match=f"executor_options.{field}"):
            agents.sweep("peg_in_hole", executor="ray", executor_options=bad)


def test_reproduce_on_ray_writes_the_local_runs_files(
    local_ray: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``python -m bottlegym reproduce --executor ray``: both sweeps run as Ray tasks, then the
    reproduction resumes them; every sweep file and the report's results equal a local run's."""
    from bottlegym import cli, distributed

    ran: list[tuple[str, int]] = []
    fill = distributed.fill_results

    chunk_size: list[int | None] = []

    def counting_fill(task: str, *args: Any, **kwargs: Any) -> int:
        n = fill(task, *args, **kwargs)
        ran.append((task, n))
        chunk_size.append(kwargs["options"].chunk_size)
        return n

    monkeypatch.setattr(distributed, "fill_results", counting_fill)
    common = ["reproduce", "--scale", "smoke", "--seed", "4", "--quiet"]
    local, on_ray = tmp_path / "local", tmp_path / "ray"
    assert cli.main([*common, "--out", str(local)]) == 0
    assert ran == []
    # The default, guided chunks: 44, 33, 25, ... sets down to single ones.
    assert cli.main([*common, "--out", str(on_ray), "--executor", "ray"]) == 0
    sizes = {"pick_up": 5 * 5 * 7, "peg_in_hole": 7 * 10}  # the smoke lattices
    assert ran == list(sizes.items())
    assert chunk_size == [None, None]
    for name in ("pick_up_sweep.csv", "pick_up_sweep.meta.json", "peg_in_hole_sweep.csv", "peg_in_hole_sweep.meta.json"):
        assert (on_ray / name).read_bytes() == (local / name).read_bytes(), name
    a, b = (json.loads((d / "report.json").read_text()) for d in (local, on_ray))
    for key in ("pick_up", "peg_in_hole", "real_robot_sets", "targets", "episodes"):
        assert a[key] == b[key], key
    # A rerun finds both sweeps done and sends nothing to Ray.
    ran.clear()
    chunk_size.clear()
    assert cli.main([*common, "--out", str(on_ray), "--executor", "ray", "--chunk-size", "7"]) == 0
    assert ran == [("pick_up", 0), ("peg_in_hole", 0)]
    assert chunk_size == [7, 7], "--chunk-size reaches the sweeps"


def test_reproduce_shuts_down_the_local_ray_it_started_before_it_returns(tmp_path: Path) -> None:
    """Without a Ray running, ``reproduce --executor ray`` starts a local one, and stops it beside
    the local rest of the reproduction; none of its processes outlive the command."""
    code = textwrap.dedent(
        """
        import sys, psutil, ray
        from bottlegym import cli
        rc = cli.main(["reproduce", "--scale", "smoke", "--quiet", "--out", sys.argv[1], "--executor", "ray"])
        left = [p.name() for p in psutil.Process().children(recursive=True) if p.is_running()]
        print("RESULT", rc, ray.is_initialized(), left)
        """
    )
    run = subprocess.run([sys.executable, "-c", code, str(tmp_path / "out")], capture_output=True, text=True,
                         timeout=300, env={**os.environ, "RAY_ADDRESS": ""})
    result = [line for line in run.stdout.splitlines() if line.startswith("RESULT")]
    assert result == ["RESULT 0 False []"], run.stdout + run.stderr
    assert (tmp_path / "out" / "report.json").exists()
