"""The scripted baselines of the closed-loop Peg-in-Hole on the held-out episodes (issue #16).

What force feedback buys: the open-loop primitive (``bottlegym.policies.PaperPrimitive``) at the
KDE optimum of the recorded full paper-preset reproduction and at the paper's own optimum,
against the force-guided spiral search (``bottlegym.policies.SpiralSearch``), on the same held-out
episodes as ``train_sac.py`` (seeds ``1_000_000 + i``; the ``paper`` preset and its noise,
``obs_mode="state+ft"``), with Wilson 95 % intervals and an exact McNemar test of the paired
outcomes. Run from the repository::

    python3 benchmarks/control/baselines.py            # 200 episodes each, about a minute

Writes ``benchmarks/results/control/baselines.{json,md}``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

# This folder's train_sac.py, and the benchmarks' statistics beside the sample-efficiency harness.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "sample_efficiency"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from stats import mcnemar_exact
from train_sac import PAPER_OPTIMUM, REPO, HeldOut, kde_optimum, primitive_policy, summarize  # noqa: E402

from bottlegym.policies import SpiralSearch  # noqa: E402

OUT = REPO / "benchmarks/results/control"


def spiral_policy(envs: list[gym.Env[Any, Any]]) -> Any:
    searches = [SpiralSearch(e) for e in envs]

    def act(obs: np.ndarray, idx: list[int]) -> np.ndarray:
        return np.stack([searches[j](o) for o, j in zip(obs, idx)])

    return act


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    held_out = HeldOut(args.episodes)
    kde = kde_optimum()
    runs = {
        "primitive at the KDE optimum": primitive_policy(kde),
        "primitive at the paper's optimum": primitive_policy(PAPER_OPTIMUM),
        "spiral search (force feedback)": spiral_policy,
    }
    rows: dict[str, Any] = {}
    episodes: dict[str, list[dict[str, Any]]] = {}
    for name, policy in runs.items():
        start = time.perf_counter()
        episodes[name] = held_out.run(policy)
        rows[name] = {**summarize(episodes[name]), "wall_s": time.perf_counter() - start}
        print(f"{name}: {rows[name]['successes']}/{rows[name]['episodes']}", flush=True)
    spiral = [e["success"] for e in episodes["spiral search (force feedback)"]]
    primitive = [e["success"] for e in episodes["primitive at the KDE optimum"]]
    result = {
        "command": "python3 benchmarks/control/baselines.py" + (f" --episodes {args.episodes}" if args.episodes != 200 else ""),
        "kde_optimum": {"x_pih_m": kde[0], "phi_pih_rad": kde[1]},
        "held_out_seeds": f"{held_out.seeds[0]}..{held_out.seeds[-1]}",
        "policies": rows,
        "spiral_vs_kde_primitive_mcnemar": mcnemar_exact(spiral, primitive),
    }
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "baselines.json").write_text(json.dumps(result, indent=2) + "\n")
    lines = [
        "# Closed-loop Peg-in-Hole: scripted baselines on the held-out episodes",
        "",
        f"`{result['command']}`; preset `paper` with its perception noise, `obs_mode=\"state+ft\"`, "
        f"{args.episodes} held-out episodes (seeds {result['held_out_seeds']}), the same for every policy.",
        "",
        "| policy | success | 95 % interval (Wilson) | failure causes |",
        "|---|---|---|---|",
    ]
    for name, r in rows.items():
        causes = ", ".join(f"{k[2:]} {v}" for k, v in r.items() if k.startswith("n_") and k != "n_none" and v)
        lines.append(f"| {name} | {r['success_rate']:.3f} ({r['successes']}/{r['episodes']}) | [{r['wilson_lo']:.3f}, {r['wilson_hi']:.3f}] | {causes} |")
    m = result["spiral_vs_kde_primitive_mcnemar"]
    lines += ["", f"Spiral search vs the primitive at the KDE optimum, paired (exact McNemar): {json.dumps(m)}", ""]
    (args.out / "baselines.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
