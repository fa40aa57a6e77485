"""The sample-efficiency benchmark (issue #6): true success of each learner's recommendation
against the training episodes it used.

Every learner (``learners/``) gets a budget and yields recommendations at checkpoints; each
recommendation is judged on the same ``--eval-episodes`` held-out episodes (common random
numbers: one vector environment of that many sub-environments reset with the evaluation seed, so
sub-environment ``e`` is the episode seeded ``derive_seed(eval_seed, e)`` for every learner, fixed
sets through ``FixedAction``, policies through their ``predict``). The reference is the best set
of a dense held-out evaluation (``reference.py``, recorded as ``reference_<task>.json`` in the
output folder), judged the same way, with the recorded full-grid KDE optimum
(``benchmarks/results/reproduce_full_<preset>/report.json``) beside it; where no dense reference
is recorded the KDE optimum is the reference.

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
from numpy.typing import NDArray

sys.path.insert(0, str(Path(__file__).resolve().parent))

import gymnasium as gym  # noqa: E402

import bottlegym  # noqa: E402
from bottlegym import derive_seed  # noqa: E402
from bottlegym.sb3 import FixedAction  # noqa: E402

import stats  # noqa: E402
from learners import (  # noqa: E402
    LEARNER_NAMES,
    PRESETS,
    RETIRED,
    Checkpoint,
    FixedParams,
    Learner,
    Oracle,
    PolicyRecommendation,
    TaskSpec,
    make_learner,
)
from learners import BENCHMARK_BOX  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
#: The recorded full reproduction of each preset: its KDE optimum is the reference.
RECORDED_REPORTS = {p: REPO / "benchmarks" / "results" / f"reproduce_full_{p}" / "report.json" for p in PRESETS}
DEFAULT_OUT = REPO / "benchmarks" / "results" / "sample_efficiency"
#: The recorded closed-loop run of issue #16 (residual SAC on ``PegInHoleControl-v0``).
CLOSED_LOOP_RUN = REPO / "benchmarks" / "results" / "control" / "sac_peg_in_hole_residual"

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
#: Seeded random parameter sets judged as baselines (the "is it hard enough" check).
RANDOM_POINTS = 5
#: The labels of the fixed sets judged beside the learners (:func:`baselines`).
BASELINES = ("reference", "KDE optimum", "box centre", "random point")
#: The learners that ship in ``bottlegym.agents`` (the targets are theirs to meet).
BUILT_IN = ("grid+KDE", "online KDE")

DEFAULT_CHECKPOINTS = {
    "peg_in_hole": (10, 25, 50, 100, 146, 300, 600),
    "pick_up": (25, 100, 400, 1000, 1573),
}
QUICK = {"task": "peg_in_hole", "learners": "random,grid_kde,botorch,ngopt", "seeds": 2, "checkpoints": "10,30,70",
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
        kwargs.update(task.env_kwargs())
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
            "grid_max_episodes": args.grid_max_episodes, "preset": args.preset, "box": args.box or BENCHMARK_BOX[task]}


def baseline_key(task: str, label: str, index: int, params: NDArray[np.float64], config: dict[str, Any]) -> str:
    """The resume key of a fixed baseline set: its parameters are part of it, so that a new
    reference is judged again instead of read back."""
    return run_key(task, label, index, {**config, "params": [float(v) for v in params]})


def select_runs(args: argparse.Namespace, task: str, runs: dict[str, dict[str, Any]], out: Path) -> list[dict[str, Any]]:
    """The finished runs that belong to these arguments (other runs in the same file are kept
    there but not reported), in learner then seed order; the baselines first."""
    config = run_config(args, task)
    spec = TaskSpec.create(task, args.preset, args.box)
    keys = [baseline_key(task, label, i, params, config) for label, i, params in baselines(spec, args.recorded_report, args.base_seed, out)]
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


def reference_path(out: Path, task: str) -> Path:
    """Where the reference of ``task`` is written (``<out>/reference_<task>.json``)."""
    return Path(out) / f"reference_{task}.json"


def load_reference(out: Path, spec: TaskSpec) -> NDArray[np.float64] | None:
    """The recorded reference set of ``spec`` in ``out``, ``None`` when there is none.

    Raises:
        ValueError: a reference of another preset or box.
    """
    path = reference_path(out, spec.name)
    if not path.exists():
        return None
    data = json.loads(path.read_text())
    if (data["preset"], data["box"]) != (spec.preset, spec.box):
        raise ValueError(f"{path} is for preset {data['preset']!r}, box {data['box']!r}, not {spec.preset!r}, {spec.box!r}")
    return np.asarray(data["chosen"]["params"], dtype=np.float64)


def baselines(
    task: TaskSpec, recorded_report: Path, base_seed: int, out: Path | None = None
) -> list[tuple[str, int, NDArray[np.float64]]]:
    """``(label, index, params)`` of the fixed sets judged like the learners: the reference, the
    box centre and :data:`RANDOM_POINTS` seeded uniform points of the box. The reference is the
    best set of the dense held-out evaluation recorded in ``out`` (``reference.py``), with the
    recorded full-grid KDE optimum of the same preset beside it (``KDE optimum``); without one
    (a quick run's fresh folder) the KDE optimum is the reference.

    Raises:
        ValueError: the report or the recorded reference is of another preset, or its set lies
            outside the box.
    """

    with open(recorded_report, encoding="utf-8") as handle:
        report = json.load(handle)
    if report.get("preset", "v0") != task.preset:
        raise ValueError(f"{recorded_report} was run on preset {report.get('preset')!r}, not {task.preset!r}")
    from learners import _optimum_value

    reference = np.array([_optimum_value(report[task.name]["optimum"], n) for n in task.parameter_names])
    if not task.contains(reference):
        raise ValueError(f"the reference {reference} lies outside the {task.box} box [{task.low}, {task.high}]")
    dense = None if out is None else load_reference(out, task)
    rng = np.random.default_rng(derive_seed(base_seed, EVAL_STREAM + 1))
    sets = [("reference", 0, reference)] if dense is None else [("reference", 0, dense), ("KDE optimum", 0, reference)]
    sets.append(("box centre", 0, task.to_physical(np.zeros(task.dim))))
    sets += [("random point", i, task.to_physical(rng.uniform(-1.0, 1.0, task.dim))) for i in range(RANDOM_POINTS)]
    return sets


def run_task(args: argparse.Namespace, task_name: str, out: Path, log: Any) -> None:
    """Runs every learner and seed of one task, appending finished runs to ``runs_<task>.jsonl``."""
    task = TaskSpec.create(task_name, args.preset, args.box)
    checkpoints = run_config(args, task_name)["checkpoints"]
    eval_seed = int(derive_seed(args.base_seed, EVAL_STREAM))
    evaluator = Evaluator(task, args.eval_episodes, eval_seed, args.eval_threads)
    path = out / f"runs_{task_name}.jsonl"
    done = load_runs(path)
    config = run_config(args, task_name)

    # The reference, the box centre and random sets, judged exactly like the learners.
    judged_baselines = {}
    for label, index, params in baselines(task, args.recorded_report, args.base_seed, out):
        key = baseline_key(task_name, label, index, params, config)
        if key not in done:
            judged = evaluator(FixedParams(params))
            done[key] = {"key": key, "task": task_name, "learner": label, "seed_index": index, "seed": None,
                         "settings": {}, "points": [{"episodes": 0, **judged, "recommendation": list(map(float, params)), "info": {}, "train_wall_s": 0.0}]}
            _append(path, done[key])
        judged_baselines.setdefault(label, []).append(done[key]["points"][0][METRIC[task_name]])
    ref = judged_baselines["reference"][0]
    centre = judged_baselines["box centre"][0]
    rand = judged_baselines["random point"]
    print(f"[{task_name}] preset {task.preset}, {task.box} box [{', '.join(f'{lo:.4g}..{hi:.4g}' for lo, hi in zip(task.low, task.high, strict=True))}]: "
          f"reference {ref:.3f}, box centre {centre:.3f} ({centre / ref:.0%} of it), random sets "
          f"{', '.join(f'{v:.2f}' for v in rand)} (mean {np.mean(rand) / ref:.0%} of it)", file=log, flush=True)
    if centre >= REFERENCE_FRACTION * ref:
        print(f"[{task_name}] WARNING: the box centre reaches {REFERENCE_FRACTION:.0%} of the reference: "
              "this benchmark cannot separate learners from no learning (see --box)", file=log, flush=True)

    for seed_index in range(args.first_seed, args.seeds):
        # Every run's seed derives from the base seed and the run index (never from time).
        seed = int(derive_seed(args.base_seed, seed_index))
        for name in args.learners:
            key = run_key(task_name, name, seed_index, config)
            learner = make_learner(name, task, recorded_report=str(args.recorded_report), threads=args.threads,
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
    Keys on one side only are derived at run time (CMA-ES's ``batch``), or were added later with
    the earlier behaviour as default, or removed with the behaviour kept (the online KDE's
    ``recommend_rule``, recorded as ``"crate"``)."""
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


def write_outputs(out: Path, tasks: Sequence[str], command: str, args: argparse.Namespace) -> dict[str, Any]:
    """Aggregates the finished runs into ``summary.json``, ``evaluations.csv``, the PNGs and
    ``report.md``; returns the summary."""
    summary: dict[str, Any] = {"date": datetime.date.today().isoformat(), "command": command, "machine": machine(),
                               "preset": args.preset, "eval_episodes": args.eval_episodes, "base_seed": args.base_seed,
                               "eval_seed": int(derive_seed(args.base_seed, EVAL_STREAM)), "tasks": {}}
    rows = []
    for task in tasks:
        records = select_runs(args, task, load_runs(out / f"runs_{task}.jsonl"), out)
        if not any(r["learner"] == "reference" for r in records) or not any(r["learner"] == "box centre" for r in records):
            print(f"[{task}] no finished runs for these arguments in {out}", file=sys.stderr)
            continue
        spec = TaskSpec.create(task, args.preset, args.box)
        data = aggregate(records, task, run_config(args, task)["checkpoints"], args.eval_episodes, seed=args.base_seed)
        data["box"] = {"name": spec.box, "low": spec.low.tolist(), "high": spec.high.tolist(), "parameters": list(spec.parameter_names)}
        if task == "peg_in_hole" and args.preset == "paper" and not args.quick:
            with open(args.recorded_report, encoding="utf-8") as handle:
                grid_episodes = int(json.load(handle)[task]["episodes"])
            data["closed_loop"] = closed_loop_entry(CLOSED_LOOP_RUN, grid_episodes)
        summary["tasks"][task] = data
        plot(task, data, out / f"curves_{task}.png", out / f"ecdf_{task}.png")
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
    for flag, key in (("--preset", "preset"), ("--box", "box"), ("--task", "task"), ("--seeds", "seeds"), ("--base-seed", "base_seed"),
                      ("--eval-episodes", "eval_episodes"), ("--grid-max-episodes", "grid_max_episodes")):
        if getattr(args, key) != getattr(defaults, key):
            parts += [flag, str(getattr(args, key))]
    if args.learners != defaults.learners:
        parts += ["--learners", ",".join(args.learners)]
    if args.checkpoints != defaults.checkpoints:
        parts += ["--checkpoints", ",".join(map(str, args.checkpoints))]
    if args.recorded_report.resolve() != RECORDED_REPORTS[args.preset].resolve():
        parts += ["--recorded-report", str(args.recorded_report)]
    if args.out.resolve() != (DEFAULT_OUT / args.preset).resolve():
        parts += ["--out", str(args.out)]
    return shlex.join(parts)


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """Parses the command line (see ``--help``)."""
    parser = argparse.ArgumentParser(description="bottlegym sample-efficiency benchmark (issues #6, #19)")
    parser.add_argument("--preset", default="paper", choices=list(PRESETS), help="the environments' preset")
    parser.add_argument("--box", default=None, choices=["paper", "offset"],
                        help="the action box (default: per task, Pick-Up offset, Peg-in-Hole paper; see learners.BENCHMARK_BOX)")
    parser.add_argument("--task", default="both", choices=["both", "pick_up", "peg_in_hole"])
    parser.add_argument("--learners", default=",".join(LEARNER_NAMES), help=f"comma-separated from {', '.join(LEARNER_NAMES)}")
    parser.add_argument("--seeds", type=int, default=10, help="runs per learner (seed indices 0..N-1)")
    parser.add_argument("--first-seed", type=int, default=0,
                        help="run only seed indices from this one on (to share one table's runs among processes, "
                             "each with its own --out; their runs_<task>.jsonl files concatenate)")
    parser.add_argument("--base-seed", type=int, default=0)
    parser.add_argument("--checkpoints", default=None, help="comma-separated episode counts (default: per task)")
    parser.add_argument("--eval-episodes", type=int, default=200, help="held-out episodes per recommendation (>= 200)")
    parser.add_argument("--quick", action="store_true", help="the tests' mode: " + json.dumps(QUICK))
    parser.add_argument("--out", type=Path, default=None, help="default: benchmarks/results/sample_efficiency/<preset>")
    parser.add_argument("--recorded-report", type=Path, default=None,
                        help="the recorded full reproduction (default: benchmarks/results/reproduce_full_<preset>/report.json)")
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
    args.out = DEFAULT_OUT / args.preset if args.out is None else args.out
    args.recorded_report = RECORDED_REPORTS[args.preset] if args.recorded_report is None else args.recorded_report
    if args.box == "offset" and args.task != "pick_up":
        parser.error("--box offset exists for Pick-Up only (Peg-in-Hole's bounds are fixed); use --task pick_up")
    args.learners = [n.strip() for n in str(args.learners).split(",") if n.strip()]
    retired = [RETIRED[n] for n in args.learners if n in RETIRED]
    if retired:
        parser.error("; ".join(retired))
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
    if not 0 <= args.first_seed < args.seeds:
        parser.error(f"--first-seed must be in [0, --seeds - 1] = [0, {args.seeds - 1}], got {args.first_seed}")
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
