"""The sample-efficiency benchmark's figures and markdown report, drawn from the summary that
``summary.aggregate`` builds (``harness.write_outputs`` puts them in the output folder).
"""

from __future__ import annotations

import math
import os
import platform
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import bottlegym
import numpy as np

import stats
from summary import EVAL_STREAM, MARKS, METRIC_LABEL, TARGET_FRACTION


def plot(task: str, summary: dict[str, Any], path: Path, ecdf_path: Path) -> None:
    """Two figures (PNG). ``path``: the IQM of true success with its 95 % interval against
    episodes (log axis), and the IQM of simple regret (log-log). ``ecdf_path``: over seeds, the
    fraction of runs that reached 90 % and 95 % of the reference within x episodes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(15, 5.8), dpi=110)
    metric = summary["metric"]
    label = METRIC_LABEL[metric]
    ref = summary["reference"][metric]
    for i, (name, data) in enumerate(summary["learners"].items()):
        curve = data["curve"]
        if not curve:
            continue
        # Log axis: a zero-episode recommendation sits at 1.
        x = np.maximum(np.array([c["episodes"] for c in curve], dtype=float), 1.0)
        colour = f"C{i % 10}"
        style = "s--" if data["built_in"] else "o-"
        iq = np.array([c["iqm"] for c in curve])
        axes[0].plot(x, iq, style, color=colour, label=name, ms=3.5, lw=1.4)
        axes[0].fill_between(x, [c["ci_low"] for c in curve], [c["ci_high"] for c in curve], color=colour, alpha=0.12)
        floor = summary["regret_floor"]
        rg = np.maximum([c["regret_iqm"] for c in curve], floor)
        axes[1].plot(x, rg, style, color=colour, label=name, ms=3.5, lw=1.4)
        axes[1].fill_between(x, np.maximum([c["regret_ci_low"] for c in curve], floor),
                             np.maximum([c["regret_ci_high"] for c in curve], floor), color=colour, alpha=0.12)
    axes[0].axhline(ref, color="k", lw=1, label=f"reference ({summary.get('reference_source', 'full-grid KDE optimum')}) {ref:.3f}")
    if summary.get("reference_source") == "dense held-out evaluation":
        kde = summary["kde_optimum"][metric]
        axes[0].axhline(kde, color="0.5", lw=1, ls=":", label=f"full-grid KDE optimum {kde:.3f}")
    axes[0].axhline(summary["threshold"], color="k", lw=1, ls="--", label=f"95 % of reference {summary['threshold']:.3f}")
    centre = summary["box_centre"][metric]
    axes[0].axhline(centre, color="grey", lw=1, ls="-.", label=f"box centre, no learning {centre:.3f}")
    loop = summary.get("closed_loop")
    if loop and metric == "success_rate":
        xs = [c["episodes"] for c in loop["curve"]]
        axes[0].plot(xs, [c["success_rate"] for c in loop["curve"]], "-", color="k", alpha=0.5, lw=1,
                     label="closed-loop residual SAC (1 seed, own held-out control episodes)")
    for ax in axes:
        ax.axvline(summary["target_budget"], color="r", lw=1, ls=":", label=f"target budget {summary['target_budget']}")
        ax.set_xscale("log")
        ax.set_xlabel("training episodes used")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylim(-0.02, 1.02)
    axes[0].set_ylabel(f"{label} on the held-out episodes")
    axes[0].set_title(f"{task}: IQM over seeds, 95 % bootstrap interval")
    axes[1].set_yscale("log")
    axes[1].set_ylabel(f"simple regret (best known {summary['best_known']:.3f} − {label})")
    axes[1].set_title("simple regret of the recommendation, IQM")
    axes[0].legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)

    xmax = max((c["episodes"] for d in summary["learners"].values() for c in d["curve"]), default=1)
    xmax = min(xmax, 10 * summary["target_budget"])  # the recorded 157,250-episode grid point aside
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8), dpi=110, sharey=True)
    for ax, mark in zip(axes, MARKS, strict=True):
        key = f"{int(mark * 100)}"
        for i, (name, data) in enumerate(summary["learners"].items()):
            samples = data["episodes_to_pct"][key]
            xs, frac = stats.ecdf(samples)
            colour = f"C{i % 10}"
            if len(xs) == 0:
                ax.plot([], [], color=colour, label=f"{name} (never)")
                continue
            # The step runs on to the largest budget: the fraction stays where the last run got.
            ax.step(np.concatenate([[max(1.0, xs[0])], np.maximum(xs, 1.0), [max(xmax, xs[-1])]]),
                    np.concatenate([[0.0], frac, [frac[-1]]]),
                    where="post", color=colour, label=name, lw=1.4, ls="--" if data["built_in"] else "-")
        ax.axvline(summary["target_budget"], color="r", lw=1, ls=":")
        ax.set_xscale("log")
        ax.set_xlabel("training episodes")
        ax.set_title(f"reached {key} % of the reference")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_ylim(-0.02, 1.02)
    axes[0].set_ylabel("fraction of seeds")
    axes[1].legend(fontsize=7, loc="upper left")
    fig.suptitle(f"{task}: episodes needed, over seeds (ECDF)")
    fig.tight_layout()
    fig.savefig(ecdf_path)
    plt.close(fig)


def machine() -> str:
    """A one-line description of the machine."""
    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as handle:
            cpu = next((line.split(":", 1)[1].strip() for line in handle if line.startswith("model name")), cpu)
    except OSError:
        pass
    return f"{platform.system()} {platform.machine()}, {os.cpu_count()} cores ({cpu}), Python {platform.python_version()}, bottlegym {bottlegym.__version__}"


def _fmt(v: Any, digits: int = 3) -> str:
    return "—" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}f}"


def _ci(d: dict[str, Any], digits: int = 3) -> str:
    return "—" if d.get("iqm") is None else f"{d['iqm']:.{digits}f} [{d['ci_low']:.{digits}f}, {d['ci_high']:.{digits}f}]"


def _episodes(samples: Sequence[float]) -> str:
    """Median over seeds of episodes to a mark, with how many seeds got there."""
    finite = [s for s in samples if math.isfinite(s)]
    if not finite:
        return f"never (0/{len(samples)})"
    median = float(np.median(samples)) if len(finite) * 2 > len(samples) else math.inf
    shown = "—" if not math.isfinite(median) else f"{median:,.0f}"
    return f"{shown} ({len(finite)}/{len(samples)})"


def report_markdown(summary: dict[str, Any]) -> str:
    """The markdown report: the hardness check, the table per task, the winners per budget and
    the target verdicts."""
    lines = [
        f"# Sample-efficiency benchmark, preset `{summary['preset']}` (issue #19)",
        "",
        f"Regenerate (from the repository root): `{summary['command']}`",
        "",
        f"Machine: {summary['machine']}. Date: {summary['date']}.",
        f"Held-out evaluation: {summary['eval_episodes']} episodes per recommendation, seed "
        f"`derive_seed({summary['base_seed']}, {EVAL_STREAM})` = {summary['eval_seed']} for every learner "
        "(common random numbers). Statistics over seeds: interquartile mean (IQM) with a 95 % bootstrap "
        f"interval ({stats.N_RESAMPLES} resamples of the seeds, percentile method).",
        "",
    ]
    for task, data in summary["tasks"].items():
        ref = data["reference"]
        box = data["box"]
        bounds = ", ".join(f"{n} [{lo:.4g}, {hi:.4g}]" for n, lo, hi in zip(box["parameters"], box["low"], box["high"], strict=True))
        check = data["check"]
        metric = data["metric"]
        label = METRIC_LABEL[metric]
        randoms = ", ".join(f"{p[metric]:.3f}" for p in data["random_points"])
        lines += [
            f"## {task}",
            "",
            f"Action box `{box['name']}`: {bounds} (SI units). Reference ("
            + ("the best set of a dense held-out evaluation, `reference.py`" if data.get("reference_source") == "dense held-out evaluation"
               else "the recorded full-grid KDE optimum of this preset")
            + f", {ref['recommendation']}): true success **{ref['success_rate']:.3f}**"
            + (f", mean max force {ref['mean_max_force_n']:.1f} N" if task == "peg_in_hole" else f", mean S·G {ref['mean_grasp_score']:.3f}")
            + f". Judged by **{label}**"
            + ("" if metric == "success_rate" else " (success × grasp score, the objective the paper's Pick-Up KDE and every oracle learner maximise)")
            + f": the reference's {ref[metric]:.3f}, 95 % of it {data['threshold']:.3f}; best held-out {label} of any judged set: "
            f"{data['best_known']:.3f}."
            + (f" The full-grid KDE optimum ({data['kde_optimum']['recommendation']}) scores {data['kde_optimum'][metric]:.3f} "
               "on the same episodes." if data.get("reference_source") == "dense held-out evaluation" else ""),
            "",
            f"**Is the benchmark hard enough?** Box centre without learning: {label} {data['box_centre'][metric]:.3f} "
            f"({check['centre_fraction_of_reference']:.0%} of the reference, "
            + ("below" if check["centre_below_threshold"] else "**not below**")
            + f" the 95 % mark); {len(data['random_points'])} seeded random sets: {randoms} "
            f"(mean {check['random_mean_fraction_of_reference']:.0%} of the reference).",
            "",
            f"Target budget: {data['target_budget']:,} episodes ({TARGET_FRACTION[task]:.0%} of the paper's {data['paper_budget']:,}).",
            "",
            f"| learner | seeds | {label} at target budget, IQM [95 % CI] | median [IQR] | seeds ≥ 95 % at target | "
            + ("median max force at target (N) | " if task == "peg_in_hole" else "true success at target, IQM [95 % CI] | ")
            + "episodes to 90 %, median (seeds reaching) | episodes to 95 %, median (seeds reaching) | target met (IQM ≥ 95 %) | last point: episodes, IQM [CI] | wall time (all seeds) |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for name, d in data["learners"].items():
            at = d["at_target_budget"]
            last = d["curve"][-1] if d["curve"] else None
            row = [
                name + (" (built-in)" if d["built_in"] else ""),
                str(d["seeds"]),
                _ci(at) if at["iqm"] is not None else "— (no recommendation yet)",
                "—" if at["median"] is None else f"{at['median']:.3f} [{at['q1']:.3f}, {at['q3']:.3f}]",
                f"{at['seeds_reaching']}/{d['seeds']}",
            ]
            if task == "peg_in_hole":
                row.append(_fmt(at["median_max_force_n"], 1))
            else:
                row.append(_ci(at["success"]) if "success" in at else "—")
            row += [_episodes(d["episodes_to_pct"]["90"]), _episodes(d["episodes_to_pct"]["95"]),
                    "yes" if d["target_met"] else "no",
                    "—" if last is None else f"{last['episodes']:,}: {_ci(last)}",
                    f"{d['wall_s_total']:.0f} s"]
            lines.append("| " + " | ".join(row) + " |")
        met = [n for n, d in data["learners"].items() if d["target_met"]]
        built_in_met = [n for n in met if data["learners"][n]["built_in"]]
        lines += [
            "",
            f"Target ({data['target_budget']:,} episodes, IQM ≥ {data['threshold']:.3f}): met by "
            + (", ".join(met) if met else "none")
            + (f"; by a built-in learner: **{'yes' if built_in_met else 'no'}**" + (f" ({', '.join(built_in_met)})" if built_in_met else "")) + ".",
            "",
            f"Which learner wins at which budget (IQM of {label} at the budget; *separated* = the best one's "
            "interval lies wholly above the runner-up's):",
            "",
            "| budget | best, IQM [95 % CI] | runner-up, IQM [95 % CI] | separated | not told apart from the best |",
            "|---|---|---|---|---|",
        ]
        for w in data["winners"]:
            best = w["ranking"][0]
            second = w["ranking"][1] if len(w["ranking"]) > 1 else None
            lines.append(
                f"| {w['budget']:,} | {best['learner']} {_ci(best)} | "
                + ("—" if second is None else f"{second['learner']} {_ci(second)}")
                + f" | {'yes' if w['separated'] else 'no'} | {', '.join(w['tied_with_best']) or '—'} |"
            )
        lines += ["", f"![{task}](curves_{task}.png)", "", f"![{task} ECDF](ecdf_{task}.png)", ""]
        loop = data.get("closed_loop")
        if loop and loop["final"]:
            beyond = loop["first_above_primitive_interval"]
            lines += [
                "### Closed loop: residual SAC on `PegInHoleControl-v0` (recorded, one seed)",
                "",
                f"From `{loop['source']}` (issue #16; command in its `summary.json`). Counted in episodes like the others: "
                f"the {loop['reference_episodes']:,} episodes of the KDE grid that gave the primitive its parameters, plus "
                "SAC's training episodes. Judged on its own 200 held-out control episodes (the control environment's "
                f"success, not the one-step table's). The primitive alone: {loop['primitive_success']:.3f}; SAC first above "
                "the primitive's Wilson interval at "
                + ("never" if beyond is None else f"{beyond['episodes']:,} episodes ({beyond['train_episodes']:,} of training): {beyond['success_rate']:.3f}")
                + f"; final {loop['final']['success_rate']:.3f} [{loop['final']['wilson_lo']:.3f}, {loop['final']['wilson_hi']:.3f}] "
                f"after {loop['final']['episodes']:,} episodes ({loop['final']['env_steps']:,} control steps, one core, "
                f"{(loop['train_wall_s'] or 0) / 60:.0f} min). Plain SAC driving the TCP from scratch never succeeded in the "
                "runs of issue #16; the entry is 10 seeds short of the others because one run takes two hours here.",
                "",
            ]
    lines += [
        "## Reading the results",
        "",
        "* Every learner starts from seeded random points, never the box centre: random search, TPE, BoTorch (Sobol) and "
        "the online KDE sample the box; CMA-ES and NGOpt start at a uniform point of [-0.8, 0.8]^d; SB3's policies are "
        "initialised (`bottlegym.sb3.start_at`) so that their first deterministic action is such a point.",
        "* The grid + KDE points are independent runs, each costing its own episodes; the Pick-Up grid's recorded "
        "157,250-episode point is the reference itself (one seed).",
        "* Regret is against the best held-out success of any judged set, which can exceed the reference's: a learner "
        "may find a better set than the paper's grid + KDE on the same episodes.",
        "* Episodes to a mark are resolved only at the checkpoints (and the grid variants' costs); \"never\" means not "
        "within the largest checkpoint.",
        "",
    ]
    return "\n".join(lines) + "\n"
