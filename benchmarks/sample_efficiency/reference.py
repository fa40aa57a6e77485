"""The sample-efficiency benchmark's reference: the best parameter set known from a dense held-out
evaluation (issue #30), instead of the full-grid KDE optimum (on the lattice's box, which
held-out sets beat by 0.23 on Peg-in-Hole; on kde2d's default domain, by about 0.04).

Three stages on streams of their own, so that neither the choice nor its value shares episodes
with the benchmark's 200 held-out episodes (the ones learners are judged on) or with each other:

1. **screen** every candidate on ``--screen-episodes`` common episodes: the KDE optimum of the
   recorded full reproduction, every fixed set any run recommended in ``runs_<task>.jsonl``,
   and a lattice over the benchmark's box;
2. **confirm** the ``--confirm`` best of the screen on ``--confirm-episodes`` fresh common
   episodes, and take the best there;
3. **value** the chosen set on as many episodes of a third stream. The screen's and the
   confirmation's maxima are both biased upwards (each the best of many noisy values); the third
   stream's value is not.

    python benchmarks/sample_efficiency/reference.py --task peg_in_hole   # -> <out>/reference_peg_in_hole.json
    python benchmarks/sample_efficiency/harness.py --report-only          # the tables against it

``harness.py`` (`reference_path` and `load_reference` live in ``store.py``, so that this module only reads from it) judges the chosen set on its own held-out episodes like every learner (label
``reference``) and the KDE optimum beside it (label ``KDE optimum``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bottlegym.agents  # noqa: E402
from bottlegym import derive_seed  # noqa: E402
from harness import RECORDED_REPORTS  # noqa: E402
from learners import BENCHMARK_BOX, PRESETS, TaskSpec, _optimum_value  # noqa: E402
from store import load_runs, reference_path  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
DEFAULT_OUT = REPO / "benchmarks" / "results" / "sample_efficiency"
#: The reference's streams, apart from the benchmark's held-out stream (1,000,000) and its
#: random sets (1,000,001).
SCREEN_STREAM = 1_000_002
CONFIRM_STREAM = 1_000_003
VALUE_STREAM = 1_000_004
#: The lattice over the box, in SI steps per parameter (Peg-in-Hole: the paper's; Pick-Up: twice
#: the paper's in H and X, 5° in Φ).
LATTICE_STEPS = {"peg_in_hole": (0.005, math.radians(2.0)), "pick_up": (0.005, 0.005, math.radians(5.0))}
METRIC = {"peg_in_hole": "success_rate", "pick_up": "mean_grasp_score"}


def lattice(spec: TaskSpec, steps: Sequence[float]) -> NDArray[np.float64]:
    """Every point of a lattice over the box with SI ``steps``, both ends kept."""
    axes = [np.unique(np.append(np.arange(lo, hi, step), hi)) for lo, hi, step in zip(spec.low, spec.high, steps, strict=True)]
    return np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)


def candidates(
    spec: TaskSpec, out: Path, recorded_report: Path, steps: Sequence[float] | None = None
) -> list[tuple[str, NDArray[np.float64]]]:
    """``(source, params)`` of every candidate, deduplicated, inside the box; the lattice's SI
    ``steps`` default to :data:`LATTICE_STEPS`."""
    report = json.loads(Path(recorded_report).read_text())
    if report.get("preset", "v0") != spec.preset:
        raise ValueError(f"{recorded_report} was run on preset {report.get('preset')!r}, not {spec.preset!r}")
    found: list[tuple[str, NDArray[np.float64]]] = [
        ("KDE optimum", np.array([_optimum_value(report[spec.name]["optimum"], n) for n in spec.parameter_names]))
    ]
    for record in load_runs(Path(out) / f"runs_{spec.name}.jsonl").values():
        for point in record["points"]:
            if isinstance(point["recommendation"], list):
                found.append((f"run {record['learner']}", np.asarray(point["recommendation"], dtype=np.float64)))
    found += [("lattice", p) for p in lattice(spec, LATTICE_STEPS[spec.name] if steps is None else steps)]
    seen: set[bytes] = set()
    unique = []
    for source, params in found:
        key = np.round(params, 9).tobytes()
        if key not in seen and spec.contains(params):
            seen.add(key)
            unique.append((source, params))
    return unique


def judge(spec: TaskSpec, sets: NDArray[np.float64], episodes: int, seed: int) -> NDArray[np.float64]:
    """The benchmark's metric of each set on ``episodes`` common episodes of ``seed``."""
    result = bottlegym.agents.evaluate(spec.name, sets, episodes=episodes, seed=seed, **spec.env_kwargs())
    return np.asarray(getattr(result, METRIC[spec.name]), dtype=np.float64)


def half_width(value: float, episodes: int) -> float:
    """Two standard errors of a mean of values in [0, 1]: exact for a success rate, an upper bound
    for the mean S·G (whose variance is at most m(1 − m))."""
    return 2.0 * math.sqrt(max(value * (1.0 - value), 0.0) / episodes)


def dense_reference(
    spec: TaskSpec,
    out: Path,
    recorded_report: Path,
    *,
    base_seed: int = 0,
    screen_episodes: int = 200,
    confirm: int = 20,
    confirm_episodes: int = 2000,
    steps: Sequence[float] | None = None,
) -> dict[str, Any]:
    """The reference of ``spec``: the two stages of the module's docs, as a JSON-able dict."""
    found = candidates(spec, out, recorded_report, steps)
    sets = np.stack([p for _, p in found])
    started = time.perf_counter()
    screen = judge(spec, sets, screen_episodes, int(derive_seed(base_seed, SCREEN_STREAM)))
    top = np.argsort(-screen, kind="stable")[:confirm]
    confirmed = judge(spec, sets[top], confirm_episodes, int(derive_seed(base_seed, CONFIRM_STREAM)))
    best = int(np.argmax(confirmed))
    kde = next((i for i, (source, _) in enumerate(found) if source == "KDE optimum"), None)
    if kde is None:
        raise ValueError(f"the KDE optimum of {recorded_report} lies outside the {spec.box} box")
    rows = [
        {"source": found[i][0], "params": list(map(float, sets[i])), "screen": float(screen[i]), "confirmed": float(c)}
        for i, c in zip(top, confirmed, strict=True)
    ]
    chosen = rows[best]
    value = float(judge(spec, sets[top[best]][None, :], confirm_episodes, int(derive_seed(base_seed, VALUE_STREAM)))[0])
    return {
        "task": spec.name,
        "preset": spec.preset,
        "box": spec.box,
        "parameter_names": list(spec.parameter_names),
        "metric": METRIC[spec.name],
        "base_seed": base_seed,
        "screen_episodes": screen_episodes,
        "confirm_episodes": confirm_episodes,
        "candidates": len(found),
        "candidate_sources": {s: sum(1 for src, _ in found if src.startswith(s)) for s in ("KDE optimum", "run", "lattice")},
        "chosen": {**chosen, "value": value, "half_width": half_width(value, confirm_episodes)},
        "kde_optimum": {"params": list(map(float, sets[kde])), "screen": float(screen[kde]),
                        "screen_rank": int(np.sum(screen > screen[kde])) + 1},
        "confirmed": rows,
        "wall_s": round(time.perf_counter() - started, 1),
    }


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", choices=tuple(BENCHMARK_BOX), required=True)
    p.add_argument("--preset", choices=PRESETS, default="paper")
    p.add_argument("--out", default="", help="the benchmark's folder (default: results/sample_efficiency/<preset>)")
    p.add_argument("--screen-episodes", type=int, default=200)
    p.add_argument("--confirm", type=int, default=20, help="sets confirmed")
    p.add_argument("--confirm-episodes", type=int, default=2000)
    p.add_argument("--base-seed", type=int, default=0)
    args = p.parse_args(argv)
    spec = TaskSpec.create(args.task, args.preset)
    out = Path(args.out) if args.out else DEFAULT_OUT / args.preset
    result = dense_reference(
        spec, out, RECORDED_REPORTS[args.preset], base_seed=args.base_seed, screen_episodes=args.screen_episodes,
        confirm=args.confirm, confirm_episodes=args.confirm_episodes,
    )
    path = reference_path(out, args.task)
    path.write_text(json.dumps(result, indent=2) + "\n")
    c, k = result["chosen"], result["kde_optimum"]
    print(f"{args.task} ({args.preset}): {result['candidates']} candidates; chosen {c['params']} ({c['source']}): "
          f"{c['value']:.3f} ± {c['half_width']:.3f} on {args.confirm_episodes} episodes of its own; the KDE optimum ranks "
          f"{k['screen_rank']} on the screen ({k['screen']:.3f}). {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
