"""Guided chunks against even ones on a local Ray (issue #20): how long the reproduction's two
sweeps take and how far apart the CPUs finish.

Both sweeps of the reproduction at ``--scale`` go out as Ray tasks of ``sweep_chunk`` (one Rust
thread each) on a local Ray of ``--cpus`` CPUs, alternated round by round:

- ``guided``: ``distributed.chunk_sizes``'s default, what ``fill_results`` sends;
- ``even``: chunks of ``min(64, ⌈sets / (4 · CPUs)⌉)`` sets, the rule before it
  (``overhead.even_chunk``).

Each task reports when it started and ended and in which worker; the *tail* of a sweep is the
time between the first and the last worker's last task ending (a CPU idle while another ends the
sweep). Run on an otherwise idle machine::

    python benchmarks/ray/chunks.py --rounds 3         # ~4 min on 2 cores
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from bottlegym import _bottlegym
from bottlegym.distributed import _chunks, chunk_sizes

sys.path.insert(0, str(Path(__file__).resolve().parent))

from overhead import even_chunk, plan, sweep_args  # noqa: E402


def timed_chunk(args: dict[str, Any], sets: list[int]) -> tuple[float, float, int]:
    """One task: its sets' rows are dropped; when it started and ended, and its worker."""
    import os
    import time

    from bottlegym import _bottlegym

    start = time.time()
    _bottlegym.sweep_chunk(sets=sets, threads=1, **args)
    return start, time.time(), os.getpid()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", default="quick", choices=["quick", "smoke"])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--cpus", type=int, default=os.cpu_count() or 2)
    args = parser.parse_args(argv)
    if args.rounds < 1:
        parser.error("--rounds must be >= 1")
    import ray

    with tempfile.TemporaryDirectory() as tmp:
        sweeps = []
        for s in plan(args.scale, tmp):
            pending = _bottlegym.sweep_pending(results_path=s["results_path"], **sweep_args(s))["pending"]
            sweeps.append((sweep_args(s), list(pending)))
    ray.init(num_cpus=args.cpus, include_dashboard=False, logging_level="WARNING", log_to_driver=False)
    try:
        remote = ray.remote(timed_chunk).options(num_cpus=1)
        # Start every worker and import bottlegym in it before anything is timed.
        ray.get([remote.remote(sweeps[0][0], []) for _ in range(2 * args.cpus)])
        rows: dict[str, list[tuple[float, float, int]]] = {"guided": [], "even": []}
        for r in range(args.rounds):
            for kind in ("guided", "even") if r % 2 == 0 else ("even", "guided"):
                wall = tail = 0.0
                tasks = 0
                for chunk_args, pending in sweeps:
                    even = even_chunk(len(pending), args.cpus)
                    sizes = chunk_sizes(len(pending), args.cpus, even if kind == "even" else None)
                    t0 = time.perf_counter()
                    out = ray.get([remote.remote(chunk_args, c) for c in _chunks(pending, sizes)])
                    wall += time.perf_counter() - t0
                    last: dict[int, float] = {}
                    for _, end, worker in out:
                        last[worker] = max(last.get(worker, end), end)
                    tail += max(last.values()) - min(last.values()) if last else 0.0
                    tasks += len(sizes)
                rows[kind].append((wall, tail, tasks))
                print(f"round {r + 1} {kind}: sweeps {wall:.2f} s, tail {tail:.2f} s, {tasks} tasks", flush=True)
    finally:
        ray.shutdown()
    print(f"\nmedian of {args.rounds} rounds ({args.scale} reproduction's sweeps, {args.cpus} CPUs):")
    for kind, rs in rows.items():
        print(f"  {kind}: sweeps {statistics.median(w for w, _, _ in rs):.2f} s, "
              f"tail {statistics.median(t for _, t, _ in rs):.2f} s, {rs[0][2]} tasks")
    return 0


if __name__ == "__main__":
    sys.exit(main())
