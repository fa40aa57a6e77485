"""Buckets a flat `perf` profile of a bottlegym run by what the symbols do (issue #31).

    python3 benchmarks/profile/bucket.py PERF_DATA

Prints a markdown table (bucket, share of all samples): the solver's contact and joint
constraints and its island driver, the narrow phase (the bottle's hulls apart), the broad phase,
the rest of rapier, bottlegym's own code and memory traffic. The first matching rule wins; what
matches none is "other", and its largest symbols are printed after the table.
Recorded results: `benchmarks/results/profile/README.md`.
"""

from __future__ import annotations

import collections
import re
import subprocess
import sys

RULES: tuple[tuple[str, str], ...] = (
    ("solver: contact constraints", r"solver::contact_constraint|SolverContactGeneric|solver::solver_body|velocity_solver"),
    ("solver: joint constraints", r"solver::joint_constraint"),
    ("solver: island driver", r"staged_island_solver|interaction_groups|solver::"),
    ("narrow phase: the bottle's hulls (LatheHull)", r"lathe_hull"),
    ("narrow phase: parry queries and manifolds", r"parry3d_f64::query|parry3d_f64::shape|manifold|narrow_phase|contact_pair"),
    ("broad phase (BVH)", r"broad_phase|partitioning::bvh"),
    ("integration, pipeline, CCD, islands", r"rapier3d_f64::"),
    ("bottlegym's own code besides the hulls", r"bottlegym"),
    ("memory", r"mem(move|set|cpy)|malloc|_int_free|cfree|realloc"),
)


def samples(path: str) -> list[tuple[float, str]]:
    """(share in %, symbol) of every symbol in the profile, from `perf report`."""
    out = subprocess.run(
        ["perf", "report", "-i", path, "--no-children", "--sort", "symbol", "--stdio"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    rows = []
    for line in out.splitlines():
        m = re.match(r"\s*([\d.]+)%\s+\[.\]\s+(.*)", line)
        if m:
            rows.append((float(m.group(1)), m.group(2).strip()))
    return rows


def bucket(rows: list[tuple[float, str]]) -> tuple[dict[str, float], dict[str, float]]:
    """The share of each bucket, and the symbols that matched no rule."""
    totals = {name: 0.0 for name, _ in RULES} | {"other": 0.0}
    other: dict[str, float] = collections.defaultdict(float)
    for share, symbol in rows:
        name = next((n for n, pattern in RULES if re.search(pattern, symbol)), "other")
        totals[name] += share
        if name == "other":
            other[symbol[:80]] += share
    return totals, other


def main() -> None:
    if len(sys.argv) != 2:
        sys.exit("usage: bucket.py PERF_DATA")
    totals, other = bucket(samples(sys.argv[1]))
    print("| bucket | share |\n|---|---|")
    for name, share in totals.items():
        print(f"| {name} | {share:.1f} % |")
    largest = sorted(other.items(), key=lambda kv: -kv[1])[:5]
    print("\nlargest in other:", ", ".join(f"{s} ({v:.2f} %)" for s, v in largest))


if __name__ == "__main__":
    main()
