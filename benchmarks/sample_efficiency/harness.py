"""The sample-efficiency benchmark (issue #6): true success of each learner's recommendation
against the training episodes it used.

Every learner (``learners.py``) gets a budget and yields recommendations at checkpoints; each
recommendation is judged on the same ``--eval-episodes`` held-out episodes (common random
numbers: one vector environment of that many sub-environments reset with the evaluation seed, so
sub-environment ``e`` is the episode seeded ``derive_seed(eval_seed, e)`` for every learner, fixed
sets through ``FixedAction``, policies through their ``predict``). The reference is the recorded
full-grid KDE optimum (``benchmarks/results/reproduce_full/report.json``), judged the same way.

Run from the repository root::

    python benchmarks/sample_efficiency/harness.py                      # the recorded benchmark
    python benchmarks/sample_efficiency/harness.py --quick --out /tmp/q  # the tests' quick mode

Outputs in ``--out``: ``evaluations.csv`` (one row per judged recommendation), ``summary.json``,
``curves_<task>.png``, ``report.md`` (tables, the regenerating command, machine, date) and
``runs_<task>.jsonl``, the finished runs: a rerun with the same arguments skips them, so a killed
run resumes.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import hashlib
import json
import math
import os
import platform
import shlex
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import gymnasium as gym  # noqa: E402

import bottlegym  # noqa: E402
from bottlegym import derive_seed  # noqa: E402
from bottlegym.sb3 import FixedAction  # noqa: E402

from learners import (  # noqa: E402
    LEARNER_NAMES,
    Checkpoint,
    FixedParams,
    Learner,
    Oracle,
    PolicyRecommendation,
    TaskSpec,
    make_learner,
)

REPO = Path(__file__).resolve().parents[2]
DEFAULT_REPORT = REPO / "benchmarks" / "results" / "reproduce_full" / "report.json"
DEFAULT_OUT = REPO / "benchmarks" / "results" / "sample_efficiency"

#: The paper's budgets (its simulation counts, §3.3: Pick-Up 17 × 25 × 37 × 10; Peg-in-Hole 585
#: sets × 5) and the targets.
PAPER_BUDGET = {t: bottlegym.agents.paper_facts(t)["episodes"] for t in ("pick_up", "peg_in_hole")}
TARGET_FRACTION = {"pick_up": 0.01, "peg_in_hole": 0.05}
TARGET_BUDGET = {t: int(PAPER_BUDGET[t] * TARGET_FRACTION[t] + 0.5) for t in PAPER_BUDGET}  # 1,573 / 146
#: 95 % of the reference's true success is "reached".
REFERENCE_FRACTION = 0.95

DEFAULT_CHECKPOINTS = {
    "peg_in_hole": (10, 25, 50, 100, 146, 300, 600),
    "pick_up": (25, 100, 400, 1000, 1573),
}
QUICK = {"task": "peg_in_hole", "learners": "random,grid_kde", "seeds": 1, "checkpoints": "10,30,70",
         "eval_episodes": 20, "grid_max_episodes": 70}

#: The held-out stream: the evaluation seed is ``derive_seed(base_seed, EVAL_STREAM)``, runs use
#: ``derive_seed(base_seed, run_index)`` with small run indices, so the streams never meet.
EVAL_STREAM = 1_000_000


class Evaluator:
    """Judges recommendations on the same held-out episodes (common random numbers).

    One vector environment with one sub-environment per held-out episode is reset with the
    evaluation seed (sub-environment ``e`` gets ``derive_seed(eval_seed, e)``) and stepped once:
    fixed sets through ``FixedAction``, policies with their deterministic ``predict`` on the
    same observations. Fixed sets are cached by their float32 action, so a recommendation that
    did not change between checkpoints costs nothing.

    Args:
        task: the task spec.
        episodes: held-out episodes per judgement.
        eval_seed: the evaluation seed.
        threads: Rust threads of the vector environment (``None``: one per core).
    """

    def __init__(self, task: TaskSpec, episodes: int, eval_seed: int, threads: int | None = None) -> None:
        self.task = task
        self.episodes = episodes
        self.eval_seed = eval_seed
        kwargs: dict[str, Any] = {} if threads is None else {"num_threads": threads}
        self._env = gym.make_vec(task.env_id, num_envs=episodes, vectorization_mode="vector_entry_point", **kwargs)
        self._cache: dict[bytes, dict[str, float]] = {}
        self.episodes_simulated = 0

    def __call__(self, recommendation: FixedParams | PolicyRecommendation) -> dict[str, float]:
        """``{"success_rate", "mean_max_force_n", "mean_grasp_score"}`` over the held-out episodes."""
        key = None
        if isinstance(recommendation, FixedParams):
            action = np.clip(self.task.to_normalized(recommendation.params), -1.0, 1.0).astype(np.float32)
            key = action.tobytes()
            if key in self._cache:
                return dict(self._cache[key])
            policy: Any = FixedAction(action)
        else:
            policy = recommendation.policy
        observations, _ = self._env.reset(seed=self.eval_seed)
        actions, _ = policy.predict(observations, deterministic=True)
        actions = np.clip(np.asarray(actions, dtype=np.float32), -1.0, 1.0)
        _, _, _, _, info = self._env.step(actions)
        self.episodes_simulated += self.episodes
        result = {
            "success_rate": float(np.mean(np.asarray(info["success"], dtype=np.float64))),
            "mean_max_force_n": float(np.mean(info["max_force_n"])) if "max_force_n" in info else math.nan,
            "mean_grasp_score": float(np.mean(info["grasp_score"])) if "grasp_score" in info else math.nan,
        }
        if key is not None:
            self._cache[key] = result
        return dict(result)

    def close(self) -> None:
        """Closes the vector environment."""
        self._env.close()


# --------------------------------------------------------------------------------------------
# Running
# --------------------------------------------------------------------------------------------


def run_key(task: str, learner: str, seed_index: int, config: dict[str, Any]) -> str:
    """The resume key of one run: everything that changes its result."""
    blob = json.dumps({"task": task, "learner": learner, "seed_index": seed_index, **config}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def run_config(args: argparse.Namespace, task: str) -> dict[str, Any]:
    """The arguments besides task, learner and seed index that a run's result depends on."""
    checkpoints = sorted(set(args.checkpoints or DEFAULT_CHECKPOINTS[task]))
    return {"checkpoints": checkpoints, "eval_episodes": args.eval_episodes, "base_seed": args.base_seed,
            "grid_max_episodes": args.grid_max_episodes}


def select_runs(args: argparse.Namespace, task: str, runs: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """The finished runs that belong to these arguments (other runs in the same file are kept
    there but not reported), in learner then seed order; reference and box centre first."""
    config = run_config(args, task)
    keys = [run_key(task, label, 0, config) for label in ("reference", "box centre")]
    keys += [run_key(task, name, s, config) for name in args.learners for s in range(args.seeds)]
    return [runs[k] for k in keys if k in runs]


def load_runs(path: Path) -> dict[str, dict[str, Any]]:
    """The finished runs of a ``runs_<task>.jsonl`` file, by key (a torn last line is ignored)."""
    runs: dict[str, dict[str, Any]] = {}
    if path.exists():
        for line in path.read_text(encoding="utf-8").splitlines():
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                continue
            runs[record["key"]] = record
    return runs


def run_one(
    learner: Learner, task: TaskSpec, checkpoints: Sequence[int], seed: int, evaluator: Evaluator, threads: int
) -> list[dict[str, Any]]:
    """Runs one learner on one seed and judges every yielded recommendation.

    Raises:
        RuntimeError: the learner broke the interface (episodes beyond the budget or decreasing).
    """
    oracle = Oracle(task, max(checkpoints), seed, threads)
    points: list[dict[str, Any]] = []
    start = time.perf_counter()
    last = -1
    for cp in learner.run(oracle, checkpoints, seed):
        if not isinstance(cp, Checkpoint):
            raise RuntimeError(f"{learner.name} yielded {type(cp).__name__}, not a Checkpoint")
        # The oracle enforces the budget of oracle learners; the grid ladder counts its own.
        if cp.episodes < last:
            raise RuntimeError(f"{learner.name}: checkpoint at {cp.episodes} episodes after {last}")
        last = cp.episodes
        train_s = time.perf_counter() - start
        judged = evaluator(cp.recommendation)
        points.append(
            {
                "episodes": int(cp.episodes),
                **judged,
                "recommendation": cp.recommendation.describe(),
                "info": dict(cp.info),
                "train_wall_s": round(train_s, 3),
            }
        )
        start = time.perf_counter()
    return points


def run_task(args: argparse.Namespace, task_name: str, out: Path, log: Any) -> None:
    """Runs every learner and seed of one task, appending finished runs to ``runs_<task>.jsonl``."""
    task = TaskSpec.create(task_name)
    checkpoints = run_config(args, task_name)["checkpoints"]
    eval_seed = int(derive_seed(args.base_seed, EVAL_STREAM))
    evaluator = Evaluator(task, args.eval_episodes, eval_seed, args.eval_threads)
    path = out / f"runs_{task_name}.jsonl"
    done = load_runs(path)
    config = run_config(args, task_name)

    # The reference and the box centre, judged exactly like the learners.
    with open(args.recorded_report, encoding="utf-8") as handle:
        optimum = json.load(handle)[task_name]["optimum"]
    from learners import _optimum_value

    ref_params = np.array([_optimum_value(optimum, n) for n in task.parameter_names])
    for label, params in (("reference", ref_params), ("box centre", task.to_physical(np.zeros(task.dim)))):
        key = run_key(task_name, label, 0, config)
        if key not in done:
            judged = evaluator(FixedParams(params))
            record = {"key": key, "task": task_name, "learner": label, "seed_index": 0, "seed": None,
                      "settings": {}, "points": [{"episodes": 0, **judged, "recommendation": list(map(float, params)), "info": {}, "train_wall_s": 0.0}]}
            _append(path, record)
            print(f"[{task_name}] {label}: success {judged['success_rate']:.3f}", file=log, flush=True)

    for seed_index in range(args.seeds):
        # Every run's seed derives from the base seed and the run index (never from time).
        seed = int(derive_seed(args.base_seed, seed_index))
        for name in args.learners:
            key = run_key(task_name, name, seed_index, config)
            learner = make_learner(name, task_name, recorded_report=str(args.recorded_report), threads=args.threads,
                                   grid_max_episodes=args.grid_max_episodes)
            # A finished run counts only if it was made with the learner's current settings.
            if key in done and _same_settings(done[key]["settings"], learner.settings()):
                continue
            t0 = time.perf_counter()
            points = run_one(learner, task, checkpoints, seed, evaluator, args.threads)
            wall = time.perf_counter() - t0
            record = {"key": key, "task": task_name, "learner": learner.name, "cli_name": name, "seed_index": seed_index,
                      "seed": seed, "settings": learner.settings(), "wall_s": round(wall, 2), "points": points}
            _append(path, record)
            curve = ", ".join(f"{p['episodes']}:{p['success_rate']:.2f}" for p in points)
            print(f"[{task_name}] {learner.name} seed {seed_index}: {wall:.1f} s; {curve}", file=log, flush=True)
    evaluator.close()


def _same_settings(recorded: dict[str, Any], current: dict[str, Any]) -> bool:
    """Whether a finished run's settings match the learner's: equal on every key both have.
    Keys on one side only are derived at run time (CMA-ES's ``batch``) or were added later with
    the earlier behaviour as default (``recommend_rule``)."""
    a = json.loads(json.dumps(recorded, default=_json_default))
    b = json.loads(json.dumps(current, default=_json_default))
    return all(a[k] == b[k] for k in a.keys() & b.keys())


def _append(path: Path, record: dict[str, Any]) -> None:
    with path.open("a", encoding="utf-8") as handle:
        handle.write(json.dumps(record, default=_json_default) + "\n")


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


# --------------------------------------------------------------------------------------------
# Aggregation, tables, plots
# --------------------------------------------------------------------------------------------


def step_values(points: list[dict[str, Any]], xs: Sequence[int], field: str) -> np.ndarray:
    """A run's ``field`` at each ``x``: the value of its last recommendation with ``episodes <= x``
    (NaN before its first)."""
    out = np.full(len(xs), np.nan)
    for i, x in enumerate(xs):
        before = [p for p in points if p["episodes"] <= x]
        if before:
            out[i] = before[-1][field]
    return out


def aggregate(records: list[dict[str, Any]], task: str) -> dict[str, Any]:
    """Per-learner curves (median, quartiles over seeds), episodes to 95 % of the reference and the
    state at the target budget, for one task."""
    reference = next(r for r in records if r["learner"] == "reference")["points"][0]
    centre = next(r for r in records if r["learner"] == "box centre")["points"][0]
    threshold = REFERENCE_FRACTION * reference["success_rate"]
    budget = TARGET_BUDGET[task]
    learners: dict[str, Any] = {}
    names = [r["learner"] for r in records if r["learner"] not in ("reference", "box centre")]
    for name in dict.fromkeys(names):
        runs = sorted((r for r in records if r["learner"] == name), key=lambda r: r["seed_index"])
        xs = sorted({p["episodes"] for r in runs for p in r["points"]})
        success = np.array([step_values(r["points"], xs, "success_rate") for r in runs])
        force = np.array([step_values(r["points"], xs, "mean_max_force_n") for r in runs])
        # A point of the curve needs a recommendation from every seed.
        complete = ~np.isnan(success).any(axis=0)
        curve = []
        for j, x in enumerate(xs):
            col = success[:, j][~np.isnan(success[:, j])]
            if not complete[j] or len(col) == 0:
                continue
            fcol = force[:, j][~np.isnan(force[:, j])]
            q1, med, q3 = np.percentile(col, [25, 50, 75])
            curve.append({"episodes": x, "median": float(med), "q1": float(q1), "q3": float(q3), "n_seeds": int(len(col)),
                          "median_max_force_n": float(np.median(fcol)) if len(fcol) else math.nan})
        reached = next((c["episodes"] for c in curve if c["median"] >= threshold and c["n_seeds"] == len(runs)), None)
        # Where the median reaches the threshold and never falls below it again (a learner can
        # drift away, PPO does), up to the last point.
        stays = None
        for c in reversed(curve):
            if c["median"] < threshold:
                break
            stays = c["episodes"]
        per_seed_first = []
        for r in runs:
            first = next((p["episodes"] for p in r["points"] if p["success_rate"] >= threshold), None)
            per_seed_first.append(first)
        at_budget = np.array([step_values(r["points"], [budget], "success_rate")[0] for r in runs])
        force_at_budget = np.array([step_values(r["points"], [budget], "mean_max_force_n")[0] for r in runs])
        valid = at_budget[~np.isnan(at_budget)]
        learners[name] = {
            "settings": runs[0]["settings"],
            "seeds": len(runs),
            "curve": curve,
            "episodes_to_95pct_median_curve": reached,
            "episodes_to_95pct_and_stays": stays,
            "episodes_to_95pct_per_seed": per_seed_first,
            "at_target_budget": {
                "budget": budget,
                "median": float(np.median(valid)) if len(valid) == len(runs) and len(valid) else None,
                "q1": float(np.percentile(valid, 25)) if len(valid) == len(runs) and len(valid) else None,
                "q3": float(np.percentile(valid, 75)) if len(valid) == len(runs) and len(valid) else None,
                "seeds_reaching": int(np.sum(valid >= threshold)),
                "median_max_force_n": float(np.nanmedian(force_at_budget)) if task == "peg_in_hole" and len(valid) else None,
            },
            "wall_s_total": float(sum(r.get("wall_s", 0.0) for r in runs)),
        }
        learners[name]["target_met"] = bool(
            learners[name]["at_target_budget"]["median"] is not None and learners[name]["at_target_budget"]["median"] >= threshold
        )
    return {
        "reference": reference,
        "box_centre": centre,
        "threshold": threshold,
        "target_budget": budget,
        "paper_budget": PAPER_BUDGET[task],
        "learners": learners,
    }


def plot(task: str, summary: dict[str, Any], path: Path) -> None:
    """Median and interquartile range of true success against episodes, per learner (PNG): the
    whole range on the left, the top of it (where most learners sit) on the right."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(14, 5.5), dpi=110)
    ref = summary["reference"]["success_rate"]
    floor = min(0.8, summary["threshold"] - 0.05)
    for ax, ylim in zip(axes, ((-0.02, 1.02), (floor, 1.005)), strict=True):
        for i, (name, data) in enumerate(summary["learners"].items()):
            curve = data["curve"]
            if not curve:
                continue
            # Log axis: a zero-episode recommendation (SB3 before its first rollout) sits at 1.
            x = np.maximum(np.array([c["episodes"] for c in curve], dtype=float), 1.0)
            med = np.array([c["median"] for c in curve])
            q1 = np.array([c["q1"] for c in curve])
            q3 = np.array([c["q3"] for c in curve])
            colour = f"C{i}"
            if name == "grid+KDE":
                ax.errorbar(x, med, yerr=[med - q1, q3 - med], fmt="s-", color=colour, label=name, capsize=3, ms=5, lw=1)
            else:
                ax.plot(x, med, "o-", color=colour, label=name, ms=3, lw=1.5)
                ax.fill_between(x, q1, q3, color=colour, alpha=0.15)
        ax.axhline(ref, color="k", lw=1, label=f"reference (full-grid KDE optimum) {ref:.3f}")
        ax.axhline(summary["threshold"], color="k", lw=1, ls="--", label=f"95 % of reference {summary['threshold']:.3f}")
        ax.axvline(summary["target_budget"], color="r", lw=1, ls=":", label=f"target budget {summary['target_budget']}")
        centre = summary["box_centre"]["success_rate"]
        ax.axhline(centre, color="grey", lw=1, ls="-.", label=f"box centre, no learning {centre:.3f}")
        ax.set_xscale("log")
        ax.set_xlabel("training episodes used")
        ax.set_ylim(*ylim)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("true success on the held-out episodes")
    axes[0].set_title(f"{task}: median and IQR over seeds")
    axes[1].set_title("zoom on the top")
    axes[0].legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def write_outputs(out: Path, tasks: Sequence[str], command: str, args: argparse.Namespace) -> dict[str, Any]:
    """Aggregates the finished runs into ``summary.json``, ``evaluations.csv``, the PNGs and
    ``report.md``; returns the summary."""
    summary: dict[str, Any] = {"date": datetime.date.today().isoformat(), "command": command, "machine": machine(),
                               "eval_episodes": args.eval_episodes, "base_seed": args.base_seed,
                               "eval_seed": int(derive_seed(args.base_seed, EVAL_STREAM)), "tasks": {}}
    rows = []
    for task in tasks:
        records = select_runs(args, task, load_runs(out / f"runs_{task}.jsonl"))
        if len(records) < 2:
            print(f"[{task}] no finished runs for these arguments in {out}", file=sys.stderr)
            continue
        summary["tasks"][task] = aggregate(records, task)
        plot(task, summary["tasks"][task], out / f"curves_{task}.png")
        for r in records:
            for p in r["points"]:
                rows.append({"task": task, "learner": r["learner"], "seed_index": r["seed_index"], "seed": r["seed"],
                             "episodes": p["episodes"], "success_rate": p["success_rate"],
                             "mean_max_force_n": p["mean_max_force_n"], "mean_grasp_score": p["mean_grasp_score"],
                             "recommendation": json.dumps(p["recommendation"]), "info": json.dumps(p["info"], default=str)})
    with (out / "evaluations.csv").open("w", newline="", encoding="utf-8") as handle:
        fields = ["task", "learner", "seed_index", "seed", "episodes", "success_rate", "mean_max_force_n",
                  "mean_grasp_score", "recommendation", "info"]
        writer = csv.DictWriter(handle, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=_json_default) + "\n", encoding="utf-8")
    (out / "report.md").write_text(report_markdown(summary), encoding="utf-8")
    return summary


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


def report_markdown(summary: dict[str, Any]) -> str:
    """The markdown report: reference, the table of episodes to 95 % and the target verdicts."""
    lines = [
        "# Sample-efficiency benchmark (issue #6)",
        "",
        f"Regenerate (from the repository root): `{summary['command']}`",
        "",
        f"Machine: {summary['machine']}. Date: {summary['date']}.",
        f"Held-out evaluation: {summary['eval_episodes']} episodes per recommendation, seed "
        f"`derive_seed({summary['base_seed']}, {EVAL_STREAM})` = {summary['eval_seed']} for every learner.",
        "",
    ]
    for task, data in summary["tasks"].items():
        ref = data["reference"]
        lines += [
            f"## {task}",
            "",
            f"Reference (recorded full-grid KDE optimum {ref['recommendation']}): true success "
            f"{ref['success_rate']:.3f}" + (f", mean max force {ref['mean_max_force_n']:.1f} N" if task == "peg_in_hole" else "")
            + f"; 95 % of it: {data['threshold']:.3f}. Box centre without learning: {data['box_centre']['success_rate']:.3f}.",
            f"Target budget: {data['target_budget']} episodes ({TARGET_FRACTION[task]:.0%} of the paper's {data['paper_budget']:,}).",
            "",
            "| learner | seeds | episodes to 95 % of reference (median curve) | … and staying above | per seed (first) | true success at target budget, median [IQR] | seeds ≥ 95 % at target | "
            + ("median max force at target (N) | " if task == "peg_in_hole" else "")
            + "target met | last point: episodes, median success |",
            "|---|---|---|---|---|---|---|" + ("---|" if task == "peg_in_hole" else "") + "---|---|",
        ]
        for name, d in data["learners"].items():
            at = d["at_target_budget"]
            last = d["curve"][-1] if d["curve"] else None
            per_seed = ", ".join("—" if v is None else str(v) for v in d["episodes_to_95pct_per_seed"])
            reached = d["episodes_to_95pct_median_curve"]
            row = [
                name,
                str(d["seeds"]),
                "not reached" if reached is None else f"{reached:,}",
                "—" if d["episodes_to_95pct_and_stays"] is None else f"{d['episodes_to_95pct_and_stays']:,}",
                per_seed,
                "— (no recommendation yet)" if at["median"] is None else f"{at['median']:.3f} [{at['q1']:.3f}, {at['q3']:.3f}]",
                f"{at['seeds_reaching']}/{d['seeds']}",
            ]
            if task == "peg_in_hole":
                row.append(_fmt(at["median_max_force_n"], 1))
            row += ["yes" if d["target_met"] else "no", "—" if last is None else f"{last['episodes']:,}: {last['median']:.3f}"]
            lines.append("| " + " | ".join(row) + " |")
        met = [n for n, d in data["learners"].items() if d["target_met"]]
        short = [n for n, d in data["learners"].items() if not d["target_met"]]
        lines += [
            "",
            f"Target ({data['target_budget']} episodes, median ≥ {data['threshold']:.3f}): met by "
            + (", ".join(met) if met else "none")
            + (("; not met by " + ", ".join(short)) if short else "; every learner met it") + ".",
            "",
            f"![{task}](curves_{task}.png)",
            "",
        ]
    centre = {t: d["box_centre"]["success_rate"] for t, d in summary["tasks"].items()}
    easy = [t for t, d in summary["tasks"].items() if d["box_centre"]["success_rate"] >= d["threshold"]]
    lines += [
        "## Reading the results",
        "",
        "* The box centre (every action 0, no learning) scores "
        + ", ".join(f"{c:.3f} ({t})" for t, c in centre.items())
        + " on the same held-out episodes"
        + (
            f"; it already reaches 95 % of the reference in {', '.join(easy)}: broad plateaus of near-certain "
            "success around the centre make that an easy bar in this scene."
            if easy
            else "; it does not reach 95 % of the reference."
        ),
        "* SB3's initial deterministic action is ≈ 0, the box centre; an SB3 point at 0 episodes is that "
        "untrained policy (the first checkpoint came before the first rollout). Their curves show whether "
        "training keeps a good start, not how fast they learn. CMA-ES starts from a random point for this reason.",
        "* The grid + KDE points are independent runs, each costing its own episodes; the last Pick-Up point is "
        "the recorded 157,250-episode run (one seed, shared by every run).",
        "* Episodes to 95 % are resolved only at the checkpoints (and the grid variants' costs).",
        "",
    ]
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# The command line
# --------------------------------------------------------------------------------------------


def canonical_command(args: argparse.Namespace) -> str:
    """The command that regenerates these results from scratch: the arguments that differ from
    the defaults (``--report-only`` and thread counts, which change nothing, are left out)."""
    defaults = parse_args([])
    parts = ["python", "benchmarks/sample_efficiency/harness.py"]
    if args.quick:
        parts.append("--quick")
        defaults = parse_args(["--quick"])
    for flag, key in (("--task", "task"), ("--seeds", "seeds"), ("--base-seed", "base_seed"),
                      ("--eval-episodes", "eval_episodes"), ("--grid-max-episodes", "grid_max_episodes")):
        if getattr(args, key) != getattr(defaults, key):
            parts += [flag, str(getattr(args, key))]
    if args.learners != defaults.learners:
        parts += ["--learners", ",".join(args.learners)]
    if args.checkpoints != defaults.checkpoints:
        parts += ["--checkpoints", ",".join(map(str, args.checkpoints))]
    if args.recorded_report.resolve() != DEFAULT_REPORT.resolve():
        parts += ["--recorded-report", str(args.recorded_report)]
    if args.out.resolve() != DEFAULT_OUT.resolve():
        parts += ["--out", str(args.out)]
    return shlex.join(parts)


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """Parses the command line (see ``--help``)."""
    parser = argparse.ArgumentParser(description="bottlegym sample-efficiency benchmark (issue #6)")
    parser.add_argument("--task", default="both", choices=["both", "pick_up", "peg_in_hole"])
    parser.add_argument("--learners", default=",".join(LEARNER_NAMES), help=f"comma-separated from {', '.join(LEARNER_NAMES)}")
    parser.add_argument("--seeds", type=int, default=5, help="runs per learner (seed indices 0..N-1)")
    parser.add_argument("--base-seed", type=int, default=0)
    parser.add_argument("--checkpoints", default=None, help="comma-separated episode counts (default: per task)")
    parser.add_argument("--eval-episodes", type=int, default=200, help="held-out episodes per recommendation (>= 200)")
    parser.add_argument("--quick", action="store_true", help="the tests' mode: " + json.dumps(QUICK))
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--recorded-report", type=Path, default=DEFAULT_REPORT)
    parser.add_argument("--threads", type=int, default=0, help="Rust worker threads, 0 = one per core")
    parser.add_argument("--eval-threads", type=int, default=None)
    parser.add_argument("--grid-max-episodes", type=int, default=None,
                        help="the grid learner skips ladder variants costing more (default: the whole ladder)")
    parser.add_argument("--report-only", action="store_true", help="only aggregate the finished runs in --out")
    args = parser.parse_args(argv)
    if args.quick:
        defaults = parser.parse_args([])
        for key, value in QUICK.items():
            if getattr(args, key) == getattr(defaults, key):
                setattr(args, key, value)
    args.learners = [n.strip() for n in str(args.learners).split(",") if n.strip()]
    unknown = [n for n in args.learners if n not in LEARNER_NAMES]
    if unknown:
        parser.error(f"unknown learners {unknown}; expected {', '.join(LEARNER_NAMES)}")
    if isinstance(args.checkpoints, str):
        args.checkpoints = [int(c) for c in args.checkpoints.split(",") if c.strip()]
        if any(c < 1 for c in args.checkpoints):
            parser.error("checkpoints must be positive")
    if args.eval_episodes < 200 and not args.quick:
        parser.error("--eval-episodes must be at least 200 (issue #6); --quick allows fewer")
    if args.seeds < 1:
        parser.error("--seeds must be >= 1")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the benchmark and writes its outputs; returns the exit code."""
    args = parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    tasks = ["peg_in_hole", "pick_up"] if args.task == "both" else [args.task]
    command = canonical_command(args)
    if not args.report_only:
        for task in tasks:
            run_task(args, task, args.out, sys.stdout)
            write_outputs(args.out, tasks, command, args)
    write_outputs(args.out, tasks, command, args)
    print(f"wrote {args.out}/report.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
