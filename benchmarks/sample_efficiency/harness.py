"""The sample-efficiency benchmark (issue #6): true success of each learner's recommendation
against the training episodes it used.

Every learner (``learners/``) gets a budget and yields recommendations at checkpoints; each
recommendation is judged on the same ``--eval-episodes`` held-out episodes (common random
numbers: ``bottlegym.evaluation.evaluate_policy`` on one vector environment of that many
sub-environments, episode ``e`` reset with ``eval_seed + e`` for every learner, fixed sets through
``FixedAction``, policies through their ``predict``). The reference is the best set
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

The run store and its keys are ``store.py``, the targets and the aggregation over seeds
``summary.py``, the figures and the markdown ``report.py``; this module judges, runs and writes.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import json
import math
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
from gymnasium.vector import AutoresetMode  # noqa: E402

from bottlegym import derive_seed  # noqa: E402
from bottlegym.evaluation import evaluate_policy  # noqa: E402
from bottlegym.sb3 import FixedAction  # noqa: E402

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
from report import machine, plot, report_markdown  # noqa: E402
from store import (  # noqa: E402
    append_record,
    baseline_key,
    json_default,
    load_reference,
    load_runs,
    reference_path,  # noqa: F401  (the tests reach it as harness.reference_path)
    run_key,
    same_settings,
)
from summary import (  # noqa: E402
    EVAL_STREAM,
    METRIC,
    REFERENCE_FRACTION,
    REPO,
    aggregate,
    closed_loop_entry,
)

#: The recorded full reproduction of each preset: its KDE optimum is the reference.
RECORDED_REPORTS = {p: REPO / "benchmarks" / "results" / f"reproduce_full_{p}" / "report.json" for p in PRESETS}
DEFAULT_OUT = REPO / "benchmarks" / "results" / "sample_efficiency"
#: The recorded closed-loop run of issue #16 (residual SAC on ``PegInHoleControl-v0``).
CLOSED_LOOP_RUN = REPO / "benchmarks" / "results" / "control" / "sac_peg_in_hole_residual"

#: Seeded random parameter sets judged as baselines (the "is it hard enough" check).
RANDOM_POINTS = 5

DEFAULT_CHECKPOINTS = {
    "peg_in_hole": (10, 25, 50, 100, 146, 300, 600),
    "pick_up": (25, 100, 400, 1000, 1573),
}
QUICK = {"task": "peg_in_hole", "learners": "random,grid_kde,botorch,ngopt", "seeds": 2, "checkpoints": "10,30,70",
         "eval_episodes": 20, "grid_max_episodes": 70}


class Evaluator:
    """Judges recommendations on the same held-out episodes (common random numbers).

    ``bottlegym.evaluation.evaluate_policy`` on one vector environment with one sub-environment
    per held-out episode (episode ``e`` reset with ``eval_seed + e``, the rule of every
    evaluator), kept open between judgements: fixed sets through ``FixedAction``, policies with
    their deterministic ``predict`` on the same observations. Fixed sets are cached by their float32 action, so a recommendation that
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
        self._env = gym.make_vec(task.env_id, num_envs=episodes, vectorization_mode="vector_entry_point",
                                 autoreset_mode=AutoresetMode.DISABLED, **kwargs)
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
        def act(observations: np.ndarray) -> np.ndarray:
            actions, _ = policy.predict(observations, deterministic=True)
            return np.clip(np.asarray(actions, dtype=np.float32), -1.0, 1.0)

        episodes = evaluate_policy(act, self._env, self.episodes, self.eval_seed).episodes
        self.episodes_simulated += self.episodes
        infos = [e.info for e in episodes]

        def mean(key: str) -> float:
            return float(np.mean([i[key] for i in infos])) if key in infos[0] else math.nan

        result = {
            "success_rate": float(np.mean([e.success for e in episodes])),
            "mean_max_force_n": mean("max_force_n"),
            "mean_grasp_score": mean("grasp_score"),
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

def run_config(args: argparse.Namespace, task: str) -> dict[str, Any]:
    """The arguments besides task, learner and seed index that a run's result depends on."""
    checkpoints = sorted(set(args.checkpoints or DEFAULT_CHECKPOINTS[task]))
    return {"checkpoints": checkpoints, "eval_episodes": args.eval_episodes, "base_seed": args.base_seed,
            "grid_max_episodes": args.grid_max_episodes, "preset": args.preset, "box": args.box or BENCHMARK_BOX[task]}


def select_runs(args: argparse.Namespace, task: str, runs: dict[str, dict[str, Any]], out: Path) -> list[dict[str, Any]]:
    """The finished runs that belong to these arguments (other runs in the same file are kept
    there but not reported), in learner then seed order; the baselines first."""
    config = run_config(args, task)
    spec = TaskSpec.create(task, args.preset, args.box)
    keys = [baseline_key(task, label, i, params, config) for label, i, params in baselines(spec, args.recorded_report, args.base_seed, out)]
    keys += [run_key(task, name, s, config) for name in args.learners for s in range(args.seeds)]
    return [runs[k] for k in keys if k in runs]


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
            append_record(path, done[key])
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
            if key in done and same_settings(done[key]["settings"], learner.settings()):
                continue
            t0 = time.perf_counter()
            points = run_one(learner, task, checkpoints, seed, evaluator, args.threads)
            wall = time.perf_counter() - t0
            record = {"key": key, "task": task_name, "learner": learner.name, "cli_name": name, "seed_index": seed_index,
                      "seed": seed, "settings": learner.settings(), "wall_s": round(wall, 2), "points": points}
            append_record(path, record)
            curve = ", ".join(f"{p['episodes']}:{p['success_rate']:.2f}" for p in points)
            print(f"[{task_name}] {learner.name} seed {seed_index}: {wall:.1f} s; {curve}", file=log, flush=True)
    evaluator.close()


# --------------------------------------------------------------------------------------------
# Outputs
# --------------------------------------------------------------------------------------------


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
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=json_default) + "\n", encoding="utf-8")
    (out / "report.md").write_text(report_markdown(summary), encoding="utf-8")
    return summary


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
