"""What the sample-efficiency benchmark measures and how its runs are summarised: the targets,
the metric per task, and the aggregation of finished runs into curves over seeds, episodes to a
mark and the winner at each budget (the statistics themselves are ``stats.py``'s).

``report.py`` renders what :func:`aggregate` returns; ``harness.py`` runs and stores.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import bottlegym.agents
import numpy as np

import stats

REPO = Path(__file__).resolve().parents[2]

#: The paper's budgets (its simulation counts, §3.3: Pick-Up 17 × 25 × 37 × 10; Peg-in-Hole 585
#: sets × 5) and the targets.
PAPER_BUDGET = {t: bottlegym.agents.paper_facts(t)["episodes"] for t in ("pick_up", "peg_in_hole")}
TARGET_FRACTION = {"pick_up": 0.01, "peg_in_hole": 0.05}
TARGET_BUDGET = {t: int(PAPER_BUDGET[t] * TARGET_FRACTION[t] + 0.5) for t in PAPER_BUDGET}  # 1,573 / 146
#: 95 % of the reference's true success is "reached"; 90 % is the ECDF's second mark.
REFERENCE_FRACTION = 0.95
MARKS = (0.90, 0.95)
#: What a recommendation is judged by, per task: Peg-in-Hole its held-out success rate; Pick-Up
#: its mean S·G (success times grasp score, 0 for a failure) on the held-out episodes, the
#: objective of the paper's Pick-Up KDE (§4.1) and of every oracle learner here. Success alone
#: cannot rank Pick-Up learners: a fifth of the offset box succeeds in nearly every episode, and
#: any learner that has seen one success recommends a set there.
METRIC = {"peg_in_hole": "success_rate", "pick_up": "mean_grasp_score"}
METRIC_LABEL = {"success_rate": "true success", "mean_grasp_score": "mean S·G"}
#: The labels of the fixed sets judged beside the learners (``harness.baselines``).
BASELINES = ("reference", "KDE optimum", "box centre", "random point")
#: The learners that ship in ``bottlegym.agents`` (the targets are theirs to meet).
BUILT_IN = ("grid+KDE", "online KDE")

#: The held-out stream: the evaluation seed is ``derive_seed(base_seed, EVAL_STREAM)``, runs use
#: ``derive_seed(base_seed, run_index)`` with small run indices, so the streams never meet.
EVAL_STREAM = 1_000_000


def step_values(points: list[dict[str, Any]], xs: Sequence[int], field: str) -> np.ndarray:
    """A run's ``field`` at each ``x``: the value of its last recommendation with ``episodes <= x``
    (NaN before its first)."""
    out = np.full(len(xs), np.nan)
    for i, x in enumerate(xs):
        before = [p for p in points if p["episodes"] <= x]
        if before:
            out[i] = before[-1][field]
    return out


def _interval(values: Sequence[float], seed: int) -> dict[str, float]:
    point, low, high = stats.iqm_ci(values, seed)
    return {"iqm": point, "ci_low": low, "ci_high": high}


def aggregate(records: list[dict[str, Any]], task: str, budgets: Sequence[int], eval_episodes: int, seed: int = 0) -> dict[str, Any]:
    """Per-learner curves over seeds (IQM with its 95 % bootstrap interval, median and quartiles
    of true success; IQM of simple regret), the episodes each run needed to reach 90 % and 95 %
    of the reference, the state at the target budget, and the winner at each of ``budgets``.

    Simple regret of a recommendation = the best held-out success of any judged fixed set (the
    reference, the baselines and every learner's recommendations) minus its own.
    """
    by_label = {label: [r for r in records if r["learner"] == label] for label in BASELINES}
    reference = by_label["reference"][0]["points"][0]
    centre = by_label["box centre"][0]["points"][0]
    randoms = [r["points"][0] for r in sorted(by_label["random point"], key=lambda r: r["seed_index"])]
    metric = METRIC[task]
    ref = reference[metric]
    threshold = REFERENCE_FRACTION * ref
    budget = TARGET_BUDGET[task]
    best_known = max(p[metric] for r in records for p in r["points"] if isinstance(p["recommendation"], list))
    # A regret below half a held-out episode cannot be told from 0; the log axis shows it there.
    regret_floor = 0.5 / eval_episodes
    learners: dict[str, Any] = {}
    names = [r["learner"] for r in records if r["learner"] not in by_label]
    for li, name in enumerate(dict.fromkeys(names)):
        runs = sorted((r for r in records if r["learner"] == name), key=lambda r: r["seed_index"])
        xs = sorted({p["episodes"] for r in runs for p in r["points"]})
        success = np.array([step_values(r["points"], xs, metric) for r in runs])
        force = np.array([step_values(r["points"], xs, "mean_max_force_n") for r in runs])
        curve = []
        for j, x in enumerate(xs):
            col = success[:, j]
            # A point of the curve needs a recommendation from every seed.
            if np.isnan(col).any():
                continue
            fcol = force[:, j][~np.isnan(force[:, j])]
            q1, med, q3 = np.percentile(col, [25, 50, 75])
            regret = np.maximum(best_known - col, 0.0)
            r_iqm, r_lo, r_hi = stats.iqm_ci(regret, seed + 7919 * li + j)
            curve.append({"episodes": x, **_interval(col, seed + 7919 * li + j), "median": float(med), "q1": float(q1),
                          "q3": float(q3), "n_seeds": int(len(col)), "regret_iqm": r_iqm, "regret_ci_low": r_lo,
                          "regret_ci_high": r_hi, "median_max_force_n": float(np.median(fcol)) if len(fcol) else math.nan})
        to_mark = {
            f"{int(m * 100)}": [stats.first_reaching([p["episodes"] for p in r["points"]], [p[metric] for p in r["points"]], m * ref)
                                for r in runs]
            for m in MARKS
        }
        at = np.array([step_values(r["points"], [budget], metric)[0] for r in runs])
        force_at = np.array([step_values(r["points"], [budget], "mean_max_force_n")[0] for r in runs])
        complete = not np.isnan(at).any()
        at_budget: dict[str, Any] = {"budget": budget, "iqm": None, "ci_low": None, "ci_high": None, "median": None,
                                     "q1": None, "q3": None, "seeds_reaching": int(np.sum(at[~np.isnan(at)] >= threshold)),
                                     "median_max_force_n": None}
        if complete:
            at_budget.update(_interval(at, seed + 104729 + li))
            at_budget.update(median=float(np.median(at)), q1=float(np.percentile(at, 25)), q3=float(np.percentile(at, 75)))
            if task == "peg_in_hole":
                at_budget["median_max_force_n"] = float(np.nanmedian(force_at))
            else:
                # Success beside the judged S·G.
                rate = np.array([step_values(r["points"], [budget], "success_rate")[0] for r in runs])
                at_budget["success"] = _interval(rate, seed + 224737 + li)
        learners[name] = {
            "settings": runs[0]["settings"],
            "seeds": len(runs),
            "built_in": name in BUILT_IN,
            "curve": curve,
            "episodes_to_pct": to_mark,
            "at_target_budget": at_budget,
            "target_met": bool(at_budget["iqm"] is not None and at_budget["iqm"] >= threshold),
            "wall_s_total": float(sum(r.get("wall_s", 0.0) for r in runs)),
        }
    kde = by_label["KDE optimum"]
    return {
        "reference": reference,
        # The dense held-out evaluation's best set when one is recorded (reference.py), else the
        # full-grid KDE optimum, which is then the reference itself.
        "reference_source": "dense held-out evaluation" if kde else "full-grid KDE optimum",
        "kde_optimum": kde[0]["points"][0] if kde else reference,
        "box_centre": centre,
        "random_points": randoms,
        "check": {
            "centre_fraction_of_reference": centre[metric] / ref if ref > 0 else math.nan,
            "random_mean_fraction_of_reference": float(np.mean([p[metric] for p in randoms])) / ref if ref > 0 else math.nan,
            "centre_below_threshold": bool(centre[metric] < threshold),
        },
        "best_known": best_known,
        "regret_floor": regret_floor,
        "threshold": threshold,
        "target_budget": budget,
        "paper_budget": PAPER_BUDGET[task],
        "learners": learners,
        "metric": metric,
        "winners": winners(records, learners, sorted(set(budgets) | {budget}), metric, seed),
    }


def winners(
    records: list[dict[str, Any]], learners: dict[str, Any], budgets: Sequence[int], metric: str, seed: int
) -> list[dict[str, Any]]:
    """At each budget, the learners ranked by the IQM of their recommendation's ``metric``
    (each seed's last recommendation within the budget): the best, the runner-up, and whether
    the best's 95 % interval lies wholly above the runner-up's."""
    out = []
    for bi, b in enumerate(budgets):
        ranked = []
        for li, name in enumerate(learners):
            runs = [r for r in records if r["learner"] == name]
            values = np.array([step_values(r["points"], [b], metric)[0] for r in runs])
            if len(values) and not np.isnan(values).any():
                ranked.append((name, stats.iqm_ci(values, seed + 31 * bi + li)))
        ranked.sort(key=lambda item: -item[1][0])
        if not ranked:
            continue
        row: dict[str, Any] = {"budget": b, "ranking": [{"learner": n, "iqm": v[0], "ci_low": v[1], "ci_high": v[2]} for n, v in ranked]}
        row["separated"] = bool(len(ranked) > 1 and stats.separated(ranked[0][1], ranked[1][1]))
        # Every learner whose interval overlaps the best one's is not told apart from it.
        row["tied_with_best"] = [n for n, v in ranked[1:] if not stats.separated(ranked[0][1], v)]
        out.append(row)
    return out


def closed_loop_entry(path: Path, reference_episodes: int) -> dict[str, Any] | None:
    """The recorded closed-loop run (issue #16): residual SAC on ``PegInHoleControl-v0`` around
    the primitive at the KDE optimum, counted in episodes: the KDE grid that found the
    primitive's parameters (``reference_episodes``) plus SAC's training episodes. One seed; its
    own 200 held-out control episodes (the control environment's success), so it is reported
    beside the one-step table, not in it."""
    evaluations = path / "evaluations.csv"
    summary_path = path / "summary.json"
    if not evaluations.is_file() or not summary_path.is_file():
        return None
    with evaluations.open(encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    run = json.loads(summary_path.read_text(encoding="utf-8"))
    primitive = float(run["primitive_kde_optimum"]["success_rate"])
    curve = [{"episodes": reference_episodes + int(r["train_episodes"]), "train_episodes": int(r["train_episodes"]),
              "env_steps": int(r["env_steps"]), "success_rate": float(r["success_rate"]),
              "wilson_lo": float(r["wilson_lo"]), "wilson_hi": float(r["wilson_hi"])} for r in rows]
    beyond = next((c for c in curve if c["wilson_lo"] > run["primitive_kde_optimum"]["wilson_hi"]), None)
    return {
        "source": str(path.relative_to(REPO)) if path.is_relative_to(REPO) else str(path),
        "command": run.get("command"),
        "primitive_success": primitive,
        "reference_episodes": reference_episodes,
        "curve": curve,
        "first_above_primitive_interval": beyond,
        "final": curve[-1] if curve else None,
        "train_wall_s": run.get("train_wall_s"),
    }
