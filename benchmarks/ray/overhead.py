"""Ray's cost and reach for bottlegym's sweeps (issue #20).

1. **Overhead on one machine**: the quick reproduction (``python -m bottlegym reproduce --scale
   quick``) run locally (2 Rust threads) and with ``--executor ray`` on a local Ray of the same
   CPUs (one task per chunk, one Rust thread per task), alternated, ``--rounds`` times each. It
   reports the sweeps' time (what Ray changes; the KDEs, figures and robot sets after it run
   locally in both) and the whole command's, with Ray's start-up and shut-down apart, each as the
   median over rounds of the round's own Ray/local ratio (the machine's speed drifts between
   rounds more than Ray costs), with the smallest and largest; and checks that both runs wrote
   the same sweep files.
2. **Scaling** (an analytic model from the figures measured in 1, no cluster needed): a sweep of
   ``S`` sets of ``d`` CPU-seconds each goes out in the chunks ``distributed.chunk_sizes`` gives
   it; a chunk of ``c`` sets costs its task ``c·d + o`` (``o``: the measured fixed cost of a task,
   an empty Ray task plus a chunk's own set-up, building the task's environment), and each task
   starts on the CPU that frees first (Ray starts queued tasks in about that order), after the start-up
   ``u``. It prints and plots the speed-up over one node up to 64 nodes for the quick and the
   full reproduction's sweeps, at the default (guided) chunks, at the even chunks of before (four
   per CPU, at most 64 sets) and at 1 set per task.

Run from the repository on an otherwise idle machine (ratios are only meaningful side by side in
one run)::

    python benchmarks/ray/overhead.py                     # 2 rounds: ~6 min on 2 cores
    python benchmarks/ray/overhead.py --scale smoke --rounds 1   # seconds: a check that it runs

Writes ``--out`` (default ``benchmarks/results/ray``): ``overhead.json``, ``overhead.md`` and
``scaling.png``.
"""

from __future__ import annotations

import argparse
import filecmp
import heapq
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from bottlegym import _bottlegym, cli, distributed
from bottlegym.distributed import MAX_CHUNK, chunk_sizes

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "results" / "ray"
SWEEP_FILES = ("pick_up_sweep.csv", "pick_up_sweep.meta.json", "peg_in_hole_sweep.csv", "peg_in_hole_sweep.meta.json")
SWEEP_PHASES = {"pick_up": "Pick-Up sweep", "peg_in_hole": "Peg-in-Hole sweep"}
#: Empty Ray tasks timed for the per-task overhead: a sweep's few dozen tasks cannot resolve it.
NOOP_TASKS = 400
NODES = (1, 2, 4, 8, 16, 32, 64)


def plan(scale: str, out: str) -> list[dict[str, Any]]:
    """The reproduction's sweeps at ``scale`` as the command line plans them for Ray."""
    return _bottlegym.cli_ray_plan(["bottlegym", "reproduce", "--scale", scale, "--out", out, "--executor", "ray"])["sweeps"]


def sweep_args(planned: dict[str, Any]) -> dict[str, Any]:
    """A planned sweep's arguments to ``sweep_pending`` and ``sweep_chunk`` (all but the sets and
    the results file), as ``fill_results`` passes them."""
    return {k: planned[k] for k in ("task", "grid", "repetitions", "seed", "preset")} | {"config": [planned["config"]]}


def reproduction_sweeps(scale: str) -> dict[str, tuple[int, int]]:
    """``(sets, repetitions)`` of each sweep of the reproduction at ``scale``, as the command line
    plans it (the model scales them; an episode's cost is measured, so the full reproduction's
    follows from the quick one's)."""
    with tempfile.TemporaryDirectory() as tmp:
        sweeps = {}
        for s in plan(scale, tmp):
            pending = _bottlegym.sweep_pending(results_path=s["results_path"], **sweep_args(s))
            sweeps[s["task"]] = (int(pending["n_sets"]), int(pending["repetitions"]))
    return sweeps


def ray_import_seconds() -> float:
    """What importing Ray adds to a fresh process that imports bottlegym (median of 3): the Ray
    command pays it, the local one does not."""
    def run(code: str) -> float:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True)
        return time.perf_counter() - t0

    return statistics.median(run("import bottlegym, ray") - run("import bottlegym") for _ in range(3))


def phase_seconds(report_dir: Path) -> dict[str, float]:
    """Each sweep's wall time in a reproduction's report, by task."""
    timings = {t["phase"]: t["seconds"] for t in json.loads((report_dir / "report.json").read_text())["timings"]}
    return {task: timings[phase] for task, phase in SWEEP_PHASES.items()}


def sweep_seconds(report_dir: Path) -> float:
    """The sweeps' wall time in a reproduction's report."""
    return sum(phase_seconds(report_dir).values())


def run_local(out: Path, common: list[str]) -> dict[str, float]:
    start = time.perf_counter()
    assert cli.main([*common, "--out", str(out)]) == 0
    phases = phase_seconds(out)
    return {"total_s": time.perf_counter() - start, "sweeps_s": sum(phases.values()), **{f"{k}_s": v for k, v in phases.items()}}


def ray_parts(cpus: int) -> dict[str, float]:
    """Ray's costs measured apart, on a local Ray of their own: an empty task's CPU-seconds
    (``NOOP_TASKS`` of them: a sweep's few dozen tasks cannot resolve it) and ``ray.shutdown``."""
    import ray

    ray.init(num_cpus=cpus, include_dashboard=False, logging_level="WARNING", log_to_driver=False)
    try:
        noop = ray.remote(lambda: None)
        ray.get([noop.remote() for _ in range(2 * cpus)])  # the workers are up
        t0 = time.perf_counter()
        ray.get([noop.remote() for _ in range(NOOP_TASKS)])
        noop_s = (time.perf_counter() - t0) * cpus / NOOP_TASKS
    finally:
        t0 = time.perf_counter()
        ray.shutdown()
    return {"noop_task_cpu_s": noop_s, "shutdown_s": time.perf_counter() - t0}


def run_ray(out: Path, common: list[str], cpus: int) -> dict[str, float]:
    """One reproduction as ``python -m bottlegym reproduce --executor ray`` runs it with no Ray
    running: it starts a local Ray (``ray.init``, timed; given ``cpus``, where the command would
    take all the machine's), shares the sweeps out (``fill_results``, timed), and shuts Ray down
    beside the local rest of the reproduction."""
    import ray

    inits: list[float] = []
    filled: list[tuple[int, float]] = []
    fill, init = distributed.fill_results, ray.init

    def timed_fill(*args: Any, **kwargs: Any) -> int:
        t0 = time.perf_counter()
        n = fill(*args, **kwargs)
        filled.append((n, time.perf_counter() - t0))
        return n

    def timed_init(*args: Any, **kwargs: Any) -> Any:
        t0 = time.perf_counter()
        context = init(*args, **{**kwargs, "num_cpus": cpus})
        inits.append(time.perf_counter() - t0)
        return context

    distributed.fill_results, ray.init = timed_fill, timed_init
    try:
        t0 = time.perf_counter()
        assert cli.main([*common, "--out", str(out), "--executor", "ray"]) == 0
        total = time.perf_counter() - t0
    finally:
        distributed.fill_results, ray.init = fill, init
    assert len(inits) == 1 and not ray.is_initialized(), "the command starts a local Ray and stops it"
    # The first fill_results starts Ray; the resumed reproduction then still reads the filled
    # files and rewrites them in order.
    sweeps = sum(t for _, t in filled) - inits[0] + sweep_seconds(out)
    return {"total_s": total, "startup_s": inits[0], "sweeps_s": sweeps, "sets": sum(n for n, _ in filled)}


def even_chunk(sets: int, cpus: int) -> int:
    """The chunk size before guided chunks (kept for comparison): four tasks per CPU, at most
    ``MAX_CHUNK`` sets each."""
    return min(MAX_CHUNK, math.ceil(sets / (4 * cpus)))


def model_time(sets: int, d: float, o: float, nodes: int, per_node: int, chunk: int | None) -> float:
    """The model's time of one sweep of ``sets`` sets of ``d`` CPU-seconds on ``nodes`` nodes of
    ``per_node`` CPUs: the chunks go out in order, each to the CPU that frees first, and take
    ``c·d + o``."""
    free = [0.0] * (nodes * per_node)
    for c in chunk_sizes(sets, nodes * per_node, chunk):
        heapq.heappush(free, heapq.heappop(free) + c * d + o)
    return max(free)


def chunk_setup_seconds(sweeps: list[dict[str, Any]]) -> dict[str, float]:
    """Each task's fixed cost of a chunk in CPU-seconds: ``sweep_chunk`` with no sets (build the
    task, check the arguments, build the environment the sets would run on), median of 10."""
    costs = {}
    for s in sweeps:
        times = []
        for _ in range(10):
            t0 = time.process_time()
            _bottlegym.sweep_chunk(sets=[], threads=1, **sweep_args(s))
            times.append(time.process_time() - t0)
        costs[s["task"]] = statistics.median(times)
    return costs


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", default="quick", choices=["quick", "smoke"])
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--cpus", type=int, default=os.cpu_count() or 2, help="local Ray CPUs and local threads")
    parser.add_argument("--per-node", type=int, default=2, help="CPUs per node in the scaling model")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = parser.parse_args(argv)
    if args.rounds < 1:
        parser.error("--rounds must be >= 1")
    args.out.mkdir(parents=True, exist_ok=True)
    common = ["reproduce", "--scale", args.scale, "--quiet", "--threads", str(args.cpus)]
    rows: dict[str, list[dict[str, float]]] = {"local": [], "ray": []}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            # Alternate which goes first, so that drift in the machine's speed cancels.
            order = ("local", "ray") if r % 2 == 0 else ("ray", "local")
            for kind in order:
                out = Path(tmp) / f"{kind}{r}"
                rows[kind].append(run_local(out, common) if kind == "local" else run_ray(out, common, args.cpus))
                print(f"round {r + 1} {kind}: " + ", ".join(f"{k} {v:.2f}" for k, v in rows[kind][-1].items()), flush=True)
            for name in SWEEP_FILES:
                if not filecmp.cmp(Path(tmp) / f"local{r}" / name, Path(tmp) / f"ray{r}" / name, shallow=False):
                    print(f"MISMATCH: {name} differs between the local and the Ray run", file=sys.stderr)
                    return 1

    med = {kind: {k: statistics.median(row[k] for row in rs) for k in rs[0]} for kind, rs in rows.items()}
    local, ray_ = med["local"], med["ray"]
    sets = int(ray_["sets"])
    measured = reproduction_sweeps(args.scale)
    episodes = sum(n * reps for n, reps in measured.values())
    import_s = ray_import_seconds()

    def spent(row: dict[str, float], kind: str) -> float:
        return row["total_s"] + (import_s if kind == "ray" else 0.0)

    # Each round's own ratio: both runs of a round meet the same machine speed.
    paired = {
        "sweeps": [r["sweeps_s"] / l_["sweeps_s"] - 1 for l_, r in zip(rows["local"], rows["ray"], strict=True)],
        "total_without_startup": [(r["total_s"] - r["startup_s"]) / l_["total_s"] - 1
                                  for l_, r in zip(rows["local"], rows["ray"], strict=True)],
        "total": [spent(r, "ray") / spent(l_, "local") - 1 for l_, r in zip(rows["local"], rows["ray"], strict=True)],
    }
    overhead = {k: {"median": statistics.median(v), "min": min(v), "max": max(v)} for k, v in paired.items()}
    # A task's fixed cost o, measured in its parts: an empty Ray task, and a chunk's own set-up.
    parts = ray_parts(args.cpus)
    with tempfile.TemporaryDirectory() as tmp:
        setup = chunk_setup_seconds(plan(args.scale, tmp))
    o_task = {task: parts["noop_task_cpu_s"] + setup[task] for task in measured}
    tasks = sum(len(chunk_sizes(n, args.cpus)) for n, _ in measured.values())
    # The same cost seen from outside, for comparison: the Ray sweeps' extra CPU-seconds per task
    # (within the machine's noise, which is larger).
    o_sweeps = (ray_["sweeps_s"] - local["sweeps_s"]) * args.cpus / tasks
    d_episode = local["sweeps_s"] * args.cpus / episodes
    # CPU-seconds per episode of each task: a Pick-Up episode costs less than a Peg-in-Hole one.
    d_task = {task: local[f"{task}_s"] * args.cpus / (n * reps) for task, (n, reps) in measured.items()}
    result: dict[str, Any] = {
        "command": "python benchmarks/ray/overhead.py" + ("" if args.scale == "quick" else f" --scale {args.scale}")
        + ("" if args.rounds == 2 else f" --rounds {args.rounds}"),
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version()},
        "date": time.strftime("%Y-%m-%d"),
        "scale": args.scale, "rounds": args.rounds, "cpus": args.cpus, "runs": rows, "median": med,
        "sweep_sets": sets, "tasks": tasks, "overhead": overhead, "overhead_by_round": paired,
        "ray_import_s": import_s, "chunk_setup_cpu_s": setup, "per_task_overhead_s": o_task,
        "per_task_overhead_from_sweeps_s": o_sweeps, "noop_task_cpu_s": parts["noop_task_cpu_s"],
        "startup_s": ray_["startup_s"], "shutdown_s": parts["shutdown_s"], "cpu_s_per_episode": d_task,
    }

    def cell(key: str) -> str:
        o = overhead[key]
        return f"**{o['median']:+.1%}** ({o['min']:+.1%} to {o['max']:+.1%})" if args.rounds > 1 else f"**{o['median']:+.1%}**"

    # What Ray costs a command on one machine: its import, start-up and shut-down (the shut-down
    # runs beside the local rest of the reproduction, so only what outlasts that adds).
    fixed = ray_["startup_s"] + parts["shutdown_s"] + import_s
    lines = [
        "# Sweeps on Ray: overhead on one machine, scaling by model (issue #20)",
        "",
        f"Command: `{result['command']}` ({result['date']}, {os.cpu_count()} CPUs, {platform.platform()}). "
        f"{args.rounds} rounds, local and Ray alternated; the reproduction's sweep files were identical in every round. "
        "Times are medians over rounds; an overhead is the median (smallest to largest) of each round's own Ray/local ratio.",
        "",
        "| | local (Rust threads) | Ray (local, same CPUs) | overhead |",
        "|---|---|---|---|",
        f"| both sweeps ({sets} sets, {tasks} tasks) | {local['sweeps_s']:.1f} s | {ray_['sweeps_s']:.1f} s | {cell('sweeps')} |",
        f"| whole command, without importing and starting Ray | {local['total_s']:.1f} s | "
        f"{ray_['total_s'] - ray_['startup_s']:.1f} s | {cell('total_without_startup')} |",
        f"| whole command | {local['total_s']:.1f} s | {ray_['total_s'] + import_s:.1f} s | {cell('total')} |",
        "",
        f"Ray's own cost, once per command: import {import_s:.1f} s and `ray.init` {ray_['startup_s']:.1f} s before "
        f"the sweeps; `ray.shutdown` {parts['shutdown_s']:.1f} s (timed on a Ray of its own), which the command runs "
        "beside the local rest of the reproduction, so only what outlasts that adds to it.",
        "",
        f"A task's fixed cost o = an empty Ray task ({parts['noop_task_cpu_s'] * 1e3:.2f} CPU-ms, {NOOP_TASKS} tasks) + a "
        "chunk's set-up (" + ", ".join(f"{t} {c * 1e3:.1f}" for t, c in setup.items()) + " CPU-ms) = "
        + ", ".join(f"{t} {c * 1e3:.1f}" for t, c in o_task.items()) + " ms. From outside, the Ray sweeps spent "
        f"{o_sweeps * 1e3:+.1f} CPU-ms per task beyond the local sweeps. An episode costs d = "
        + ", ".join(f"{t} {d * 1e3:.1f}" for t, d in d_task.items()) + f" CPU-ms (mean {d_episode * 1e3:.1f}).",
    ]
    sweeps = {args.scale: measured, "full": reproduction_sweeps("full")}
    lines += scaling(result, sweeps, d_task, o_task, fixed, args.per_node, args.out)
    (args.out / "overhead.json").write_text(json.dumps(result, indent=2) + "\n")
    (args.out / "overhead.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


def scaling(
    result: dict[str, Any], sweeps_by_scale: dict[str, dict[str, tuple[int, int]]], d_task: dict[str, float],
    o_task: dict[str, float], u: float, per_node: int, out: Path) -> list[str]:
    """The model's speed-ups, as a table and ``scaling.png``; ``u`` is Ray's fixed cost per command."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lines = ["", f"## Scaling model: nodes of {per_node} CPUs, speed-up over one node", "",
             "| sweeps | chunks | " + " | ".join(f"{n} nodes" for n in NODES) + " |",
             "|---|---|" + "---|" * len(NODES)]
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    model: dict[str, Any] = {}
    for scale, sweeps in sweeps_by_scale.items():
        rules: tuple[tuple[str, Callable[[int, int], int | None]], ...] = (
            ("guided (default)", lambda sets, cpus: None), ("even, 4 per CPU (before)", even_chunk), ("1 set", lambda sets, cpus: 1))
        for label, rule in rules:
            times = []
            for n in NODES:
                # Ray starts once; the two sweeps run one after the other, each over the whole cluster.
                times.append(u + sum(model_time(sets, reps * d_task[task], o_task[task], n, per_node, rule(sets, n * per_node))
                                     for task, (sets, reps) in sweeps.items()))
            speedup = [times[0] / t for t in times]
            model[f"{scale}/{label}"] = {"seconds": times, "speedup": speedup}
            lines.append(f"| {scale} | {label} | " + " | ".join(f"{s:.1f}× ({t:.0f} s)" for s, t in zip(speedup, times, strict=True)) + " |")
            ax.plot(NODES, speedup, marker="o", label=f"{scale} reproduction, {label}")
    ax.plot(NODES, NODES, color="grey", linestyle=":", label="ideal")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log", base=2)
    ax.set_xlabel(f"nodes ({per_node} CPUs each)")
    ax.set_ylabel("speed-up over one node")
    d_text = ", ".join(f"{d * 1e3:.1f}" for d in d_task.values())
    o_text = ", ".join(f"{o * 1e3:.1f}" for o in o_task.values())
    ax.set_title(f"Sweeps on Ray, model: d = {d_text} ms/episode, o = {o_text} ms/task, fixed {u:.1f} s", fontsize=8)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "scaling.png", dpi=120)
    result["model"] = {"nodes": list(NODES), "per_node": per_node, "sweeps": sweeps_by_scale, **model}
    lines += ["", "![scaling](scaling.png)"]
    return lines


if __name__ == "__main__":
    sys.exit(main())
