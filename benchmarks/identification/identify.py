"""The identification study of the Peg-in-Hole and Pick-Up scenes (issue #30): declared unknowns
(`unknowns.py`), continuous features and a declared objective (`features.py`), screening by Morris
elementary effects (`screening.py`), a BoTorch fit (`fit.py`), a recovery test on a synthetic
paper, every evaluation a row of `benchmarks/results/identification/evaluations.csv`.

    python benchmarks/identification/identify.py table            # the unknowns, for the README
    bash benchmarks/identification/step_study.sh                  # step 0: the maps at 9 steps
    python benchmarks/identification/identify.py step             # ... tabulated (step.md)
    python benchmarks/identification/identify.py screen --trajectories 6
    python benchmarks/identification/identify.py fit --unknowns clearance_m,heel_radius_m --budget 30
    python benchmarks/identification/identify.py recover --unknowns clearance_m --truth clearance_m=0.0015
    python benchmarks/identification/identify.py plot             # the objective against each unknown
    python benchmarks/identification/identify.py screen --task pick_up --scale quick   # Pick-Up's unknowns

`--task pick_up` runs any of them on the Pick-Up scene (`pick_up_map`, its own CSV
`evaluations_pick_up.csv`).

Each command appends to the CSV and skips the evaluations it already holds, so a killed study
resumes. `--scale smoke --reps 2` runs any of them at a test's size.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from evaluator import PEG_IN_HOLE, PROBLEMS, RESULTS, Evaluator, Problem, build, read_rows
from features import features_of, spread
from unknowns import (
    UNKNOWNS,
    Unknown,
    Value,
    from_unit,
    markdown_table,
    paper_theta,
    parse_value,
    select,
)


def parse_assignments(items: Sequence[str], table: Sequence[Unknown] = UNKNOWNS) -> dict[str, Value]:
    """`name=value` pairs as θ (a choice's value as its text, a number as a float).

    Raises:
        ValueError: a pair without `=`, an undeclared name, or a value outside the unknown's range
            or choices.
    """
    out: dict[str, Value] = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep:
            raise ValueError(f"{item!r}: expected name=value")
        unknown = select([name], table)[0]
        value = parse_value(text)
        if unknown.is_choice:
            if value not in unknown.choices:
                raise ValueError(f"{name} = {text}: must be one of {', '.join(map(str, unknown.choices))}")
        elif not isinstance(value, float) or not unknown.low <= value <= unknown.high:
            raise ValueError(f"{name} = {text}: must be in [{unknown.low}, {unknown.high}]")
        out[name] = value
    return out


def _problem(args: argparse.Namespace) -> Problem:
    return PROBLEMS[getattr(args, "task", PEG_IN_HOLE.name)]


def cmd_table(args: argparse.Namespace) -> None:
    print(markdown_table(_problem(args).unknowns), end="")


def cmd_step(args: argparse.Namespace) -> None:
    folder = Path(args.folder)
    groups: dict[str, list[dict[str, Any]]] = {}
    for path in sorted(folder.glob("*_seed*.json")):
        setting = path.stem.rsplit("_seed", 1)[0]
        groups.setdefault(setting, []).append(json.loads(path.read_text()))

    def order(setting: str) -> tuple[int, int]:
        rate, substeps = setting.split("x")
        return int(rate) * int(substeps), int(rate)

    lines = [
        ("| step × substeps (substep rate) | seeds | map mean | at [3.5 mm, 5°] | prominence at [-10 mm, -30°] "
        "| valley | optimum (seed 0) | robot sets [3.5, 5] / [-10, -30] / [-2.5, -15] / [5, 25] (seed 0) "
        "| s per map |"),
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for setting in sorted(groups, key=order):
        results = groups[setting]
        feats = [features_of(r) for r in results]
        cells = []
        for name in ("map_mean", "at_paper_optimum", "second_peak_prominence", "valley_between_paper_sets"):
            mean, sd = spread(feats, name)
            cells.append(f"{mean:.2f} ± {sd:.2f}")
        first = min(results, key=lambda r: r["seed"])
        o = first["peg_in_hole"]["optimum"]
        robot = " / ".join(f"{s['success']:.2f}" for s in first["robot_sets"])
        wall = np.median([r["wall_time_s"] for r in results])
        rate, substeps = setting.split("x")
        lines.append(
            f"| {rate} Hz × {substeps} ({int(rate) * int(substeps):,} Hz) | {len(results)} | "
            + " | ".join(cells)
            + f" | [{1e3 * o['x_pih_m']:.1f} mm, {o['phi_pih_deg']:+.1f}°] | {robot} | {wall:.1f} |"
        )
    text = "\n".join(lines) + "\n"
    (RESULTS / "step.md").write_text(text)
    print(text, end="")


def _evaluator(args: argparse.Namespace, study: str, target: Mapping[str, float] | None = None) -> Evaluator:
    build()
    problem = _problem(args)
    return Evaluator(
        Path(args.csv) if args.csv else problem.csv,
        study=study,
        objective=lambda f: problem.discrepancy(f, target),
        scale=args.scale,
        reps=args.reps or problem.reps,
        problem=problem,
    )


def cmd_noise(args: argparse.Namespace) -> None:
    """The features' sampling noise at the `paper` preset: the same θ over seeds."""
    problem = _problem(args)
    ev = _evaluator(args, "noise")
    rows = [ev(paper_theta(problem.unknowns), seed, i) for i, seed in enumerate(range(args.seeds))]
    for name in (*problem.features, "map_mean", "objective"):
        mean, sd = spread(rows, name)
        print(f"{name}: {mean:.3f} ± {sd:.3f} over {len(rows)} seeds")


def cmd_screen(args: argparse.Namespace) -> None:
    from screening import morris_screen

    problem = _problem(args)
    unknowns = select(args.unknowns.split(",") if args.unknowns else None, problem.unknowns)
    names = [u.name for u in unknowns]
    ev = _evaluator(args, "screen")
    outputs = (*problem.features, "map_mean", "objective")

    def evaluate(u: np.ndarray, index: int) -> list[float]:
        # Common random numbers: every point on one seed, so an elementary effect is the
        # unknown's, not the noise's.
        theta = {**paper_theta(problem.unknowns), **from_unit(unknowns, u)}
        f = ev(theta, args.seed, index)
        return [f[k] for k in outputs]

    result = morris_screen(names, outputs, evaluate, args.trajectories, seed=args.seed)
    lines = [
        (f"Morris screening, {args.trajectories} trajectories × {len(names) + 1} points = "
        f"{len(result.samples)} maps ({args.scale}, {ev.reps} reps, seed {args.seed}). μ* per unit "
        "of each unknown's range (± its bootstrap 95 % half-width); σ in brackets."),
        "",
        "| unknown | " + " | ".join(outputs) + " |",
        "|---|" + "---|" * len(outputs),
    ]
    for i, name in enumerate(names):
        cells = [
            f"{result.mu_star[i, j]:.3f} ± {result.mu_star_conf[i, j]:.3f} ({result.sigma[i, j]:.3f})"
            for j in range(len(outputs))
        ]
        lines.append(f"| `{name}` | " + " | ".join(cells) + " |")
    lines += ["", "Ranked by μ* on the objective: " + ", ".join(f"{n} {v:.3f}" for n, v in result.ranking("objective"))]
    text = "\n".join(lines) + "\n"
    out = Path(args.out) if args.out else RESULTS / ("screen.md" if problem is PEG_IN_HOLE else f"screen_{problem.name}.md")
    out.write_text(text)
    print(text, end="")


def _fit(
    args: argparse.Namespace, study: str, target: Mapping[str, float] | None, fixed: Mapping[str, Value]
) -> tuple[dict[str, Value], Any]:
    from fit import minimise

    problem = _problem(args)
    unknowns = select(args.unknowns.split(","), problem.unknowns)
    choices = [u.name for u in unknowns if u.is_choice]
    if choices:
        raise ValueError(f"--unknowns: {choices} are choices; fix them with --fixed name=value and fit each")
    ev = _evaluator(args, study, target)
    base = {**paper_theta(problem.unknowns), **fixed}

    def objective(u: np.ndarray, index: int) -> float:
        # A fresh seed per point: the GP sees the objective's sampling noise as noise.
        theta = {**base, **from_unit(unknowns, u)}
        return ev(theta, args.seed + 1 + index, index)["objective"]

    result = minimise(objective, len(unknowns), args.budget, seed=args.seed)
    best = {**base, **from_unit(unknowns, result.best)}
    return best, result


def cmd_fit(args: argparse.Namespace) -> None:
    fixed = parse_assignments(args.fixed, _problem(args).unknowns)
    best, result = _fit(args, "fit", None, fixed)
    names = args.unknowns.split(",")
    print(json.dumps({"best": {n: best[n] for n in names}, "fixed": fixed, "posterior_mean": result.best_mean,
                      "posterior_sd": result.best_sd, "evaluations": len(result.y)}, indent=2))


def recover(args: argparse.Namespace) -> dict[str, Any]:
    """The recovery test: the features of θ* on a seed of its own (the synthetic paper), then the
    fit against them on other seeds; the recovered θ beside θ*."""
    problem = _problem(args)
    truth = parse_assignments(args.truth, problem.unknowns)
    fixed = parse_assignments(args.fixed, problem.unknowns)
    names = args.unknowns.split(",")
    missing = [n for n in names if n not in truth]
    if missing:
        raise ValueError(f"--truth: no value for {missing}")
    synthetic = _evaluator(args, "recover-target")
    # The target's seed is kept apart from the fit's seeds (seed + 1 + index).
    target = synthetic({**paper_theta(problem.unknowns), **fixed, **truth}, seed=args.seed + 100_000)
    label = "recover " + " ".join(f"{n}={truth[n]}" for n in names)
    matched = problem.objective_features if args.features == "paper" else (*problem.features, "map_mean")
    label += f" on {args.features}"
    best, result = _fit(args, label, {k: target[k] for k in matched}, fixed)
    return {
        "truth": {n: truth[n] for n in names},
        "recovered": {n: best[n] for n in names},
        "error_in_range": {n: abs(float(best[n]) - float(truth[n])) / (u.high - u.low) for u in select(names, problem.unknowns) for n in [u.name]},
        "target_features": {k: target[k] for k in matched},
        "posterior_mean": result.best_mean,
        "posterior_sd": result.best_sd,
        "evaluations": len(result.y),
    }


def cmd_recover(args: argparse.Namespace) -> None:
    print(json.dumps(recover(args), indent=2))


#: What the robot's own scene takes from θ: everything but the stop (the Care-O-Bot has no
#: force sensor, §2, §4.4; the `robot` preset has none).
ROBOT_EXCLUDES = ("stop",)


def validate(args: argparse.Namespace) -> dict[str, Any]:
    """The held-out checks of θ for the task of `args` (`validate_peg_in_hole`,
    `validate_pick_up`)."""
    return validate_pick_up(args) if _problem(args).name == "pick_up" else validate_peg_in_hole(args)


def slipping_is_the_main_failure(failures: Mapping[str, int]) -> bool:
    """Whether more episodes slipped than failed in any other way (a tie is not a main failure)."""
    return failures["slipped"] > max(n for cause, n in failures.items() if cause != "slipped")


def validate_pick_up(args: argparse.Namespace) -> dict[str, Any]:
    """The held-out checks of a Pick-Up θ, none of which is in the objective: the optimum's spread
    over `--seeds` maps (the issue: 3) within one lattice step, and the `robot` preset built on θ
    at the paper's optimum: 80-100 % with slipping the main failure (§4.2: 9 of 10, a slip)."""
    from evaluator import PICK_UP, run_map

    theta = {**paper_theta(PICK_UP.unknowns), **parse_assignments(args.theta, PICK_UP.unknowns)}
    build()
    maps = [run_map(theta, seed=s, problem=PICK_UP, scale=args.scale, reps=args.reps) for s in range(args.seeds)]
    # Only the robot set is read from this run: its map is the smallest there is.
    robot = run_map(
        theta, seed=0, problem=PICK_UP, scale="smoke", reps=1, robot_episodes=args.robot_episodes, preset="robot"
    )
    optima = [PICK_UP.optimum_of(m) for m in maps]
    h_step, x_step, phi_step = (axis[2] for axis in maps[0]["pick_up"]["lattice"])
    limits = {"optimum_h_mm": 1e3 * h_step, "optimum_x_mm": 1e3 * x_step, "optimum_phi_deg": float(np.degrees(phi_step))}
    within = all(max(o[k] for o in optima) - min(o[k] for o in optima) <= limit + 1e-9 for k, limit in limits.items())
    r = robot["robot_set"]
    failures = {cause: n for cause, n in r["causes"].items() if cause != "none"}
    checks = {
        f"optimum's spread over {args.seeds} seeds within one step ({limits['optimum_x_mm']:g} mm, "
        f"{limits['optimum_phi_deg']:g}°)": within,
        "robot: the paper's optimum succeeds 80-100 % (§4.2: 90 %)": r["success"] >= 0.8,
        "robot: slipping is the main failure (§4.2)": slipping_is_the_main_failure(failures),
    }
    return {
        "task": PICK_UP.name,
        "theta": theta,
        "checks": checks,
        "met": sum(checks.values()),
        "features_seed0": PICK_UP.features_of(maps[0]),
        "optima": optima,
        "robot_set": r,
        "robot_failures": failures,
    }


def validate_peg_in_hole(args: argparse.Namespace) -> dict[str, Any]:
    """The held-out checks of θ, none of which is in the objective: §3.3's tolerance at
    [3.5 mm, 5°], the optimum's spread over seeds, the `robot` preset built on θ at the robot's
    sets (§4.2, §4.4), and the crate's displacement there."""
    from evaluator import run_map

    theta = {**paper_theta(), **parse_assignments(args.theta)}
    build()
    maps = [run_map(theta, seed=s, scale=args.scale, reps=args.reps) for s in range(1, args.seeds)]
    first = run_map(
        theta, seed=0, scale=args.scale, reps=args.reps, robot_episodes=args.robot_episodes, extra_args=["--tolerance"]
    )
    maps.insert(0, first)
    robot_theta = {k: v for k, v in theta.items() if k not in ROBOT_EXCLUDES}
    robot = run_map(
        robot_theta, seed=0, scale=args.scale, reps=args.reps, robot_episodes=args.robot_episodes, preset="robot"
    )
    optima = [(1e3 * m["peg_in_hole"]["optimum"]["x_pih_m"], m["peg_in_hole"]["optimum"]["phi_pih_deg"]) for m in maps]
    spread_x = max(o[0] for o in optima) - min(o[0] for o in optima)
    spread_phi = max(o[1] for o in optima) - min(o[1] for o in optima)
    small = [t for t in first["tolerance"] if not t["large"]]
    large = [t for t in first["tolerance"] if t["large"]]
    sets = {(round(1e3 * s["x_pih_m"], 1), round(s["phi_pih_deg"])): s for s in robot["robot_sets"]}
    best, second = sets[(3.5, 5)], sets[(-10.0, -30)]
    checks = {
        "small errors insert below 10 N (§3.3)": all(t["success"] and t["max_force_uncapped_n"] < 10 for t in small),
        "large errors fail or exceed 10 N (§3.3)": all(
            not t["success"] or t["max_force_uncapped_n"] > 10 for t in large
        ),
        "optimum's spread over seeds within one step (5 mm, 2°)": spread_x <= 5 + 1e-9 and spread_phi <= 2 + 1e-9,
        "robot: [3.5 mm, 5°] at least 95 % (§4.4: 100 %)": best["success"] >= 0.95,
        "robot: [-10 mm, -30°] clearly lower (§4.4: 70 %)": second["success"] <= best["success"] - 0.1,
        "robot: [-2.5 mm, -15°] and [5 mm, 25°] at least 80 % (§4.4: good)": all(
            sets[k]["success"] >= 0.8 for k in ((-2.5, -15), (5.0, 25))
        ),
        "robot: the crate moves more at [-10 mm, -30°] than at [3.5 mm, 5°] (§4.4)": second[
            "mean_crate_displacement_m"
        ]
        > best["mean_crate_displacement_m"],
    }
    return {
        "theta": theta,
        "checks": checks,
        "met": sum(checks.values()),
        "features_seed0": features_of(first),
        "optima": optima,
        "tolerance": first["tolerance"],
        "robot_sets": robot["robot_sets"],
        "paper_sets_in_the_paper_scene": first["robot_sets"],
    }


def cmd_validate(args: argparse.Namespace) -> None:
    out = validate(args)
    prefix = "validation_" if _problem(args) is PEG_IN_HOLE else f"validation_{_problem(args).name}_"
    path = Path(args.out) if args.out else RESULTS / f"{prefix}{args.label}.json"
    path.write_text(json.dumps(out, indent=2) + "\n")
    for name, ok in out["checks"].items():
        print(f"{'met    ' if ok else 'not met'} {name}")
    print(f"{out['met']} of {len(out['checks'])} held-out checks met; {path}")


def cmd_validations(_: argparse.Namespace) -> None:
    """The held-out checks of every `validation_*.json`, side by side (`validation.md`)."""
    results = {
        p.stem.removeprefix("validation_"): json.loads(p.read_text())
        for p in sorted(RESULTS.glob("validation_*.json"))
        if not p.stem.startswith("validation_pick_up_")
    }
    if not results:
        raise ValueError(f"no validation_*.json in {RESULTS}: run `identify.py validate` first")
    labels = list(results)
    lines = ["| check | " + " | ".join(f"`{k}`" for k in labels) + " |", "|---|" + "---|" * len(labels)]
    for check in next(iter(results.values()))["checks"]:
        lines.append(f"| {check} | " + " | ".join("met" if results[k]["checks"][check] else "not met" for k in labels) + " |")

    def row(name: str, cell: Any) -> None:
        lines.append(f"| {name} | " + " | ".join(cell(results[k]) for k in labels) + " |")

    def robot(i: int) -> Any:
        return lambda d: f"{d['robot_sets'][i]['success']:.2f} ({1e3 * d['robot_sets'][i]['mean_crate_displacement_m']:.1f} mm)"

    for i, name in enumerate(("[3.5 mm, 5°]", "[-10 mm, -30°]", "[-2.5 mm, -15°]", "[5 mm, 25°]")):
        row(f"robot: success at {name} (crate moved)", robot(i))
    row("large §3.3 errors inserting at ≤ 10 N", lambda d: str(sum(t["success"] and t["max_force_uncapped_n"] <= 10 for t in d["tolerance"] if t["large"])) + " of 8")
    row("optima over seeds 0, 1, ...", lambda d: ", ".join(f"[{x:.1f}, {p:+.0f}°]" for x, p in d["optima"]))
    row("map mean, seed 0", lambda d: f"{d['features_seed0']['map_mean']:.2f}")
    row("met", lambda d: f"{d['met']} of {len(d['checks'])}")
    text = "\n".join(lines) + "\n"
    (RESULTS / "validation.md").write_text(text)
    print(text, end="")


def cmd_plot(args: argparse.Namespace) -> None:
    """The objective and the two peak features against each unknown, over every screened or
    fitted map (`objective_by_unknown.png`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    problem = _problem(args)
    rows = [r for r in read_rows(Path(args.csv) if args.csv else problem.csv) if r["study"] in ("screen", "fit")]
    if problem is PEG_IN_HOLE:
        series = (
            ("objective", "objective", "tab:red"),
            ("at_paper_optimum", "at [3.5 mm, 5°]", "tab:blue"),
            ("second_peak_prominence", "prominence at [-10 mm, -30°]", "tab:green"),
        )
    else:
        series = (("objective", "objective", "tab:red"), ("at_paper_optimum", "at [2.5, -27.5 mm, -7.5°]", "tab:blue"))
    columns = 4
    fig, axes = plt.subplots(-(-len(problem.unknowns) // columns), columns, figsize=(15, 3.4 * -(-len(problem.unknowns) // columns)), squeeze=False)
    for ax in axes.flat[len(problem.unknowns):]:
        ax.set_visible(False)
    for ax, u in zip(axes.flat, problem.unknowns, strict=False):
        # Rows from before an unknown was declared had the preset's value.
        value = [r.get(u.name) or str(u.paper) for r in rows]
        if u.is_choice:
            xs = np.array([u.choices.index(parse_value(v)) for v in value], dtype=float)
            ax.set_xticks(range(len(u.choices)), [str(c) for c in u.choices])
            xs += np.linspace(-0.15, 0.15, len(xs))  # spread the points of one choice
        else:
            scale = 1e3 if u.unit == "mm" else 1.0
            xs = np.array([float(v) * scale for v in value])
        for key, label, colour in series:
            ax.scatter(xs, [float(r[key]) for r in rows], s=8, alpha=0.5, color=colour, label=label)
        ax.set_title(f"{u.name} ({u.unit})" if u.unit else u.name, fontsize=9)
        ax.set_ylim(-0.05, 1.05)
    axes.flat[0].legend(fontsize=7, loc="lower left")
    fig.suptitle(f"{len(rows)} maps of the screening and the fits (identify.py plot)")
    fig.tight_layout()
    out = RESULTS / ("objective_by_unknown.png" if problem is PEG_IN_HOLE else f"objective_by_unknown_{problem.name}.png")
    fig.savefig(out, dpi=80)
    print(f"{out} ({len(rows)} maps)")


def main_parser() -> argparse.ArgumentParser:
    """The command line's parser."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)

    def task(q: argparse.ArgumentParser) -> None:
        q.add_argument("--task", choices=tuple(PROBLEMS), default=PEG_IN_HOLE.name, help="the scene identified")

    def common(q: argparse.ArgumentParser) -> None:
        task(q)
        q.add_argument(
            "--csv", default="", help="the study's CSV, appended (default: results/identification/evaluations[_pick_up].csv)"
        )
        q.add_argument("--scale", choices=("full", "quick", "smoke"), default="full", help="the lattice")
        q.add_argument("--reps", type=int, default=None, help="repetitions per set (default: the paper's, 5 or 10)")
        q.add_argument("--seed", type=int, default=0, help="the study's base seed")

    q = sub.add_parser("table", help="the unknowns as a markdown table")
    task(q)
    q.set_defaults(run=cmd_table)
    q = sub.add_parser("step", help="tabulate the step study (step_study.sh)")
    q.add_argument("--folder", default=str(RESULTS / "step"))
    q.set_defaults(run=cmd_step)
    q = sub.add_parser("noise", help="the features' spread over seeds at the paper preset")
    common(q)
    q.add_argument("--seeds", type=int, default=5)
    q.set_defaults(run=cmd_noise)
    q = sub.add_parser("screen", help="Morris screening over the unknowns")
    common(q)
    q.add_argument("--trajectories", type=int, default=6)
    q.add_argument("--unknowns", default="", help="comma-separated (default: all)")
    q.add_argument("--out", default="", help="the markdown table (default: results/identification/screen.md)")
    q.set_defaults(run=cmd_screen)
    for name, run in (("fit", cmd_fit), ("recover", cmd_recover)):
        q = sub.add_parser(name, help=f"{name}: BoTorch over the continuous unknowns named")
        common(q)
        q.add_argument("--unknowns", required=True, help="comma-separated continuous unknowns")
        q.add_argument("--budget", type=int, default=30, help="maps evaluated")
        q.add_argument("--fixed", nargs="*", default=[], help="name=value held fixed (e.g. a choice)")
        if name == "recover":
            q.add_argument("--truth", nargs="+", required=True, help="name=value of the synthetic paper")
            q.add_argument(
                "--features",
                choices=("paper", "all"),
                default="paper",
                help="match the objective's features (paper) or also the map's mean (all)",
            )
        q.set_defaults(run=run)
    q = sub.add_parser("validate", help="the held-out checks of a θ")
    common(q)
    q.add_argument("--theta", nargs="*", default=[], help="name=value over the paper preset's")
    q.add_argument("--seeds", type=int, default=5, help="maps for the optimum's spread (the issue: 5, Pick-Up 3)")
    q.add_argument("--robot-episodes", type=int, default=200, help="episodes per robot set")
    q.add_argument("--label", default="paper", help="names the output validation_LABEL.json")
    q.add_argument("--out", default="", help="the JSON written (default: results/identification/validation_LABEL.json)")
    q.set_defaults(run=cmd_validate)
    sub.add_parser("validations", help="tabulate every validation (validation.md)").set_defaults(run=cmd_validations)
    q = sub.add_parser("plot", help="the objective against each unknown (objective_by_unknown[_pick_up].png)")
    task(q)
    q.add_argument("--csv", default="", help="default: the task's CSV")
    q.set_defaults(run=cmd_plot)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    p = main_parser()
    args = p.parse_args(argv)
    try:
        args.run(args)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
