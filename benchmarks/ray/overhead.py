"""Ray's cost and reach for bottlegym's sweeps (issue #20).

1. **Overhead on one machine**: the quick reproduction (``python -m bottlegym reproduce --scale
   quick``) run locally (2 Rust threads) and with ``--executor ray`` on a local Ray of the same
   CPUs (one task per chunk, one Rust thread per task), alternated, ``--rounds`` times each. It
   reports the sweeps' time (what Ray changes; the KDEs, figures and robot sets after it run
   locally in both) and the whole command's, with Ray's start-up apart, and checks that both runs
   wrote the same sweep files.
2. **Scaling** (an analytic model from the figures measured in 1, no cluster needed): a sweep of
   ``S`` sets of ``d`` CPU-seconds each in chunks of ``c`` sets costs each task ``c·d + o`` (``o``:
   the measured per-task overhead: scheduling, argument and result transfer, the driver's
   append); ``N`` nodes of ``p`` CPUs finish ``K = S/c`` tasks in ``⌈K / (N·p)⌉`` waves, plus the
   start-up ``u``. It prints and plots the speed-up over one node up to 64 nodes for the quick
   and the full reproduction's sweeps, at the default chunk size (four tasks per CPU, at most 64
   sets) and at 1 set per task.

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
import json
import math
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from bottlegym import _bottlegym, cli, distributed
from bottlegym.distributed import default_chunk_size

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "results" / "ray"
SWEEP_FILES = ("pick_up_sweep.csv", "pick_up_sweep.meta.json", "peg_in_hole_sweep.csv", "peg_in_hole_sweep.meta.json")
SWEEP_PHASES = {"pick_up": "Pick-Up sweep", "peg_in_hole": "Peg-in-Hole sweep"}
#: Empty Ray tasks timed for the per-task overhead: a sweep's few dozen tasks cannot resolve it.
NOOP_TASKS = 400
NODES = (1, 2, 4, 8, 16, 32, 64)


def reproduction_sweeps(scale: str) -> dict[str, tuple[int, int]]:
    """``(sets, repetitions)`` of each sweep of the reproduction at ``scale``, as the command line
    plans it (the model scales them; an episode's cost is measured, so the full reproduction's
    follows from the quick one's)."""
    with tempfile.TemporaryDirectory() as tmp:
        plan = _bottlegym.cli_ray_plan(["bottlegym", "reproduce", "--scale", scale, "--out", tmp, "--executor", "ray"])
        sweeps = {}
        for s in plan["sweeps"]:
            pending = _bottlegym.sweep_pending(
                s["task"], s["grid"], s["results_path"], repetitions=s["repetitions"], seed=s["seed"],
                config=[s["config"]], preset=s["preset"],
            )
            sweeps[s["task"]] = (int(pending["n_sets"]), int(pending["repetitions"]))
    return sweeps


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


def run_ray(out: Path, common: list[str], cpus: int) -> dict[str, float]:
    """One reproduction on a fresh local Ray: start-up, the sweeps on Ray (timed around
    ``fill_results``), the rest locally."""
    import ray

    filled: list[tuple[int, float]] = []
    fill = distributed.fill_results

    def timed_fill(*args: Any, **kwargs: Any) -> int:
        t0 = time.perf_counter()
        n = fill(*args, **kwargs)
        filled.append((n, time.perf_counter() - t0))
        return n

    distributed.fill_results = timed_fill
    try:
        start = time.perf_counter()
        ray.init(num_cpus=cpus, include_dashboard=False, logging_level="WARNING", log_to_driver=False)
        # The first task starts the worker processes; a cluster's are up before a sweep.
        ray.get(ray.remote(lambda: None).remote())
        startup = time.perf_counter() - start
        noop = ray.remote(lambda: None)
        t0 = time.perf_counter()
        ray.get([noop.remote() for _ in range(NOOP_TASKS)])
        noop_s = (time.perf_counter() - t0) * cpus / NOOP_TASKS
        start += time.perf_counter() - t0  # not part of the reproduction
        assert cli.main([*common, "--out", str(out), "--executor", "ray"]) == 0
        total = time.perf_counter() - start
    finally:
        distributed.fill_results = fill
        ray.shutdown()
    sets = sum(n for n, _ in filled)
    # The resumed reproduction still reads the filled files and rewrites them in order.
    return {"total_s": total, "startup_s": startup, "sweeps_s": sum(t for _, t in filled) + sweep_seconds(out), "sets": sets,
            "noop_task_cpu_s": noop_s}


def model_time(sets: int, d: float, o: float, nodes: int, per_node: int, chunk: int | None) -> float:
    """The model's time of one sweep of ``sets`` sets of ``d`` CPU-seconds on ``nodes`` nodes."""
    cpus = nodes * per_node
    c = chunk or default_chunk_size(sets, cpus)
    tasks = math.ceil(sets / c)
    return math.ceil(tasks / cpus) * (c * d + o)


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
    sweep_overhead = ray_["sweeps_s"] / local["sweeps_s"] - 1
    total_overhead = ray_["total_s"] / local["total_s"] - 1
    work_overhead = (ray_["total_s"] - ray_["startup_s"]) / local["total_s"] - 1
    # Per-task overhead o: the CPU-seconds the Ray sweeps spent beyond the local sweeps', per task.
    tasks = sum(math.ceil(n / default_chunk_size(n, args.cpus)) for n, _ in measured.values())
    o_sweeps = (ray_["sweeps_s"] - local["sweeps_s"]) * args.cpus / tasks
    # The model takes the larger: the sweeps' difference is within the machine's noise when small.
    o = max(o_sweeps, ray_["noop_task_cpu_s"])
    d_episode = local["sweeps_s"] * args.cpus / episodes
    # CPU-seconds per episode of each task: a Pick-Up episode costs more than a Peg-in-Hole one.
    d_task = {task: local[f"{task}_s"] * args.cpus / (n * reps) for task, (n, reps) in measured.items()}
    result: dict[str, Any] = {
        "command": "python benchmarks/ray/overhead.py" + ("" if args.scale == "quick" else f" --scale {args.scale}")
        + ("" if args.rounds == 2 else f" --rounds {args.rounds}"),
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version()},
        "date": time.strftime("%Y-%m-%d"),
        "scale": args.scale, "rounds": args.rounds, "cpus": args.cpus, "runs": rows, "median": med,
        "sweep_sets": sets, "tasks": tasks,
        "overhead": {"sweeps": sweep_overhead, "total": total_overhead, "total_without_startup": work_overhead},
        "per_task_overhead_s": o, "per_task_overhead_from_sweeps_s": o_sweeps, "noop_task_cpu_s": ray_["noop_task_cpu_s"],
        "startup_s": ray_["startup_s"], "cpu_s_per_episode": d_task,
    }
    d_text = ", ".join(f"{task} {d * 1e3:.1f}" for task, d in d_task.items())
    lines = [
        "# Sweeps on Ray: overhead on one machine, scaling by model (issue #20)",
        "",
        f"Command: `{result['command']}` ({result['date']}, {os.cpu_count()} CPUs, {platform.platform()}). "
        f"Median of {args.rounds} rounds, local and Ray alternated; the reproduction's sweep files were identical in every round.",
        "",
        "| | local (Rust threads) | Ray (local, same CPUs) | overhead |",
        "|---|---|---|---|",
        f"| both sweeps ({sets} sets) | {local['sweeps_s']:.1f} s | {ray_['sweeps_s']:.1f} s | {sweep_overhead:+.1%} |",
        f"| whole command, without Ray's start-up | {local['total_s']:.1f} s | {ray_['total_s'] - ray_['startup_s']:.1f} s | {work_overhead:+.1%} |",
        f"| whole command | {local['total_s']:.1f} s | {ray_['total_s']:.1f} s (start-up {ray_['startup_s']:.1f} s) | {total_overhead:+.1%} |",
        "",
        f"Per-task overhead: the Ray sweeps' extra CPU-seconds per task, {o_sweeps * 1e3:.1f} ms over {tasks} tasks, "
        f"and an empty task's, {ray_['noop_task_cpu_s'] * 1e3:.2f} CPU-ms ({NOOP_TASKS} tasks); the model takes "
        f"o = {o * 1e3:.2f} ms. An episode costs d = {d_text} CPU-ms (mean {d_episode * 1e3:.1f}).",
    ]
    sweeps = {args.scale: measured, "full": reproduction_sweeps("full")}
    lines += scaling(result, sweeps, d_task, o, ray_["startup_s"], args.per_node, args.out)
    (args.out / "overhead.json").write_text(json.dumps(result, indent=2) + "\n")
    (args.out / "overhead.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


def scaling(
    result: dict[str, Any], sweeps_by_scale: dict[str, dict[str, tuple[int, int]]], d_task: dict[str, float], o: float, u: float, per_node: int, out: Path) -> list[str]:
    """The model's speed-ups, as a table and ``scaling.png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lines = ["", f"## Scaling model: nodes of {per_node} CPUs, speed-up over one node", "",
             "| sweeps | chunks | " + " | ".join(f"{n} nodes" for n in NODES) + " |",
             "|---|---|" + "---|" * len(NODES)]
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    model: dict[str, Any] = {}
    for scale, sweeps in sweeps_by_scale.items():
        for label, chunk in (("default", None), ("1 set", 1)):
            times = []
            for n in NODES:
                # Ray starts once; the two sweeps run one after the other, each over the whole cluster.
                times.append(u + sum(model_time(sets, reps * d_task[task], o, n, per_node, chunk) for task, (sets, reps) in sweeps.items()))
            speedup = [times[0] / t for t in times]
            model[f"{scale}/{label}"] = {"seconds": times, "speedup": speedup}
            lines.append(f"| {scale} | {label} | " + " | ".join(f"{s:.1f}× ({t:.0f} s)" for s, t in zip(speedup, times, strict=True)) + " |")
            ax.plot(NODES, speedup, marker="o", label=f"{scale} reproduction, {label} chunks")
    ax.plot(NODES, NODES, color="grey", linestyle=":", label="ideal")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log", base=2)
    ax.set_xlabel(f"nodes ({per_node} CPUs each)")
    ax.set_ylabel("speed-up over one node")
    d_text = ", ".join(f"{d * 1e3:.1f}" for d in d_task.values())
    ax.set_title(f"Sweeps on Ray, model: d = {d_text} ms/episode, o = {o * 1e3:.2f} ms/task, start-up {u:.1f} s", fontsize=8)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "scaling.png", dpi=120)
    result["model"] = {"nodes": list(NODES), "per_node": per_node, "sweeps": sweeps_by_scale, **model}
    lines += ["", "![scaling](scaling.png)"]
    return lines


if __name__ == "__main__":
    sys.exit(main())
