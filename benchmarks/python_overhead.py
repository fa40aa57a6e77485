"""What the Python layer costs on top of the Rust work: vector-env steps per second from Python
beside the same work called from Rust directly, at N = 1, 2, 8, 32 sub-environments.

Each measurement runs the same episodes on both sides: sub-environment ``i`` seeded
``seed + i``, every call one step of each sub-environment with the action at the
centre of the box followed by its reset (Python: ``gymnasium.make_vec(...,
vectorization_mode="vector_entry_point", autoreset_mode=SAME_STEP)``; Rust: the same
``bottlegym_env::vector_env::VectorEnv`` called directly,
``benchmarks/src/bin/vector_throughput.rs``). Rust and Python runs alternate, ``--rounds`` times, and the best round of each counts, so that a machine shared with other work hurts both
alike. Run from the repository after ``pip install ./bindings``::

    python3 benchmarks/python_overhead.py               # PegInHole, ~2 minutes
    python3 benchmarks/python_overhead.py --env PickUp --steps 200
    python3 benchmarks/python_overhead.py --env PegInHoleControl --steps 2000

Writes ``benchmarks/results/python_overhead/<env>.json`` and ``.md``. The target: the Python
layer costs at most 10 % on top of the Rust work.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import pathlib
import platform
import re
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode

import bottlegym  # noqa: F401  (registers the ids)

ROOT = pathlib.Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "python_overhead"
IDS = {
    "PegInHole": "bottlegym/PegInHole-v0",
    "PickUp": "bottlegym/PickUp-v0",
    # The control environments: every call one control step (zero action) of each
    # sub-environment, reset at the end of its 10 s episode.
    "PegInHoleControl": "bottlegym/PegInHoleControl-v0",
    "PickUpControl": "bottlegym/PickUpControl-v0",
}


def rust_binary() -> pathlib.Path:
    """Builds (if needed) and returns the Rust side of the benchmark."""
    subprocess.run(
        ["cargo", "build", "--release", "--quiet", "-p", "bottlegym-benchmarks", "--bin", "vector_throughput"],
        cwd=ROOT,
        check=True,
    )
    return ROOT / "target" / "release" / "vector_throughput"


def rust_steps_per_s(binary: pathlib.Path, env: str, n: int, calls: int, seed: int) -> float:
    """Env steps per second of the Rust side (its own timing, without process start-up)."""
    out = subprocess.run(
        [str(binary), env, str(n), str(calls), str(seed)], capture_output=True, text=True, check=True
    ).stdout
    match = re.search(r"^env steps/s: ([0-9.]+)$", out, re.MULTILINE)
    if match is None:
        raise RuntimeError(f"unexpected output of {binary}: {out}")
    return float(match[1])


def python_steps_per_s(env: str, n: int, calls: int, seed: int) -> float:
    """Env steps per second of the Python vector env doing the same work."""
    venv = gym.make_vec(
        IDS[env], num_envs=n, vectorization_mode="vector_entry_point", autoreset_mode=AutoresetMode.SAME_STEP
    )
    venv.reset(seed=seed)
    actions = np.zeros(venv.action_space.shape, dtype=np.float32)  # the centre of the box
    start = time.perf_counter()
    for _ in range(calls):
        venv.step(actions)
    secs = time.perf_counter() - start
    venv.close()
    return n * calls / secs


def main() -> None:
    """Runs the benchmark and writes its results."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="PegInHole", choices=sorted(IDS))
    parser.add_argument("--sizes", default="1,2,8,32", help="comma-separated numbers of sub-environments")
    parser.add_argument("--steps", type=int, default=400, help="env steps per measurement (at least 2 calls)")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=pathlib.Path, default=RESULTS)
    args = parser.parse_args()

    binary = rust_binary()
    rows = []
    for n in [int(s) for s in args.sizes.split(",")]:
        calls = max(2, math.ceil(args.steps / n))
        rust, python = 0.0, 0.0
        for _ in range(args.rounds):
            rust = max(rust, rust_steps_per_s(binary, args.env, n, calls, args.seed))
            python = max(python, python_steps_per_s(args.env, n, calls, args.seed))
        overhead = rust / python - 1.0
        rows.append({"num_envs": n, "calls": calls, "rust_steps_per_s": rust, "python_steps_per_s": python,
                     "overhead": overhead})
        print(f"N = {n:3d}: Rust {rust:7.1f} steps/s, Python {python:7.1f} steps/s, overhead {100 * overhead:+.1f} %")
        sys.stdout.flush()

    worst = max(r["overhead"] for r in rows)
    command = "python3 benchmarks/python_overhead.py " + " ".join(sys.argv[1:])
    record = {
        "env": args.env,
        "command": command.strip(),
        "date": datetime.date.today().isoformat(),
        "machine": f"{os.cpu_count()} cores, {platform.processor() or platform.machine()}",
        "rounds": args.rounds,
        "rows": rows,
        "worst_overhead": worst,
        "target_met": worst <= 0.10,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / f"{args.env}.json").write_text(json.dumps(record, indent=2) + "\n")
    lines = [
        f"# Python overhead, {args.env}",
        "",
        f"`{record['command']}` on {record['date']}, {record['machine']}; best of {args.rounds} alternating rounds.",
        "",
        "| N | calls | Rust env steps/s | Python env steps/s | Python overhead |",
        "|---:|---:|---:|---:|---:|",
        *(
            f"| {r['num_envs']} | {r['calls']} | {r['rust_steps_per_s']:.1f} | {r['python_steps_per_s']:.1f} | "
            f"{100 * r['overhead']:+.1f} % |"
            for r in rows
        ),
        "",
        f"Worst overhead {100 * worst:+.1f} % (target: at most +10 %): "
        + ("met." if record["target_met"] else "NOT met."),
        "",
    ]
    (args.out / f"{args.env}.md").write_text("\n".join(lines))
    print(f"worst overhead {100 * worst:+.1f} %; wrote {args.out / (args.env + '.md')}")


if __name__ == "__main__":
    main()
