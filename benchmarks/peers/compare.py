"""bottlegym (rapier3d, Rust) against its MuJoCo peer (``mujoco_peer.py``), in one process.

    python3 benchmarks/peers/compare.py [--quick] [--out DIR] [--cpu N]

For each task, every parameter set of a lattice over the paper's ranges is run once in each
simulator without perception noise (bottlegym ``noise_model="none"``; the peer plans from exact
perception). The two simulators alternate episode by episode (which one goes first alternates
too) on one pinned core, with every thread pool set to one thread, so load from other processes
falls on both alike and the throughput ratio is fair even on a shared machine. Reported:
episodes per second of each simulator and their ratio, MuJoCo's share of time inside
``mj_step``, how often the two agree on success (and on the Pick-Up failure cause), and the
correlation of the Peg-in-Hole peak forces and of the Pick-Up grasp scores.

Writes ``mujoco_compare.json`` and ``mujoco_compare.md`` (``mujoco_compare_quick.*`` with
``--quick``) into ``--out`` (default ``benchmarks/results/peers/``).

``--peer-substeps N`` steps the peer N times per 1/240 s step instead of the scene's own 4
(``--peer-substeps 1``: MuJoCo at 240 Hz, one ``mj_step`` a step, the step MuJoCo users run;
written as ``mujoco_compare_substeps1.*``). ``--convergence`` runs the peer alone at 1, 2, 4, 8
and 16 substeps on the same sets and compares each with the finest: whether a coarse step is
adequate for MuJoCo on this scene (``mujoco_convergence.*``).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "RAYON_NUM_THREADS", "NUMEXPR_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

import bottlegym  # noqa: E402
import mujoco  # noqa: E402

import tomllib  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mujoco_peer import PegInHolePeer, PickUpPeer  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_OUT = ROOT / "benchmarks" / "results" / "peers"


def pih_sets(quick: bool) -> list[tuple[float, float]]:
    """Xpih every 5 mm over [-30, 30] mm x Φpih every 7.5° over [-45°, 45°] (13 x 13 = 169);
    quick: 4 x 4 = 16 of them plus the paper's optimum."""
    xs = np.round(np.linspace(-0.03, 0.03, 13), 6)
    phis = np.linspace(-45.0, 45.0, 13)
    if quick:
        xs, phis = xs[[2, 6, 8, 12]], phis[[0, 4, 6, 10]]
    sets = [(float(x), math.radians(float(p))) for x in xs for p in phis]
    if quick:
        sets.append(bottlegym.agents.paper_facts("peg_in_hole")["optimum"])
    return sets


def pu_sets(quick: bool) -> list[tuple[float, float, float]]:
    """Hpu every 10 mm over [-20, 20] mm x Xpu every 15 mm over [-60, 0] mm x Φpu every 15° over
    [-45°, 45°] (5 x 5 x 7 = 175); quick: 2 x 3 x 3 = 18 of them plus the paper's optimum."""
    hs = np.round(np.linspace(-0.02, 0.02, 5), 6)
    xs = np.round(np.linspace(0.0, -0.06, 5), 6)
    phis = np.linspace(-45.0, 45.0, 7)
    if quick:
        hs, xs, phis = hs[[2, 4]], xs[[0, 2, 3]], phis[[1, 3, 5]]
    sets = [(float(h), float(x), math.radians(float(p))) for h in hs for x in xs for p in phis]
    if quick:
        sets.append(bottlegym.agents.paper_facts("pick_up")["optimum"])
    return sets


def timed(fn: Any) -> tuple[Any, float]:
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def task_setup(task: str, quick: bool, peer_substeps: int | None = None) -> tuple[Any, Any, list[Any]]:
    """bottlegym's env, its MuJoCo peer (stepped `peer_substeps` times per 1/240 s step, the
    scene's own substeps when None) and the task's parameter sets."""
    if task == "peg_in_hole":
        env: Any = bottlegym.PegInHoleEnv(preset="v0", noise_model="none")
        peer_cls: Any = PegInHolePeer
        sets: list[Any] = pih_sets(quick)
    else:
        env = bottlegym.PickUpEnv(preset="v0", noise_model="none")
        peer_cls = PickUpPeer
        sets = pu_sets(quick)
    cfg = tomllib.loads(env.config_toml)
    if peer_substeps is not None:
        if peer_substeps < 1:
            raise ValueError(f"--peer-substeps: {peer_substeps}; accepted: an integer >= 1")
        cfg["scene"]["physics"]["substeps"] = peer_substeps
    return env, peer_cls(cfg), sets


def run_task(task: str, quick: bool, warmup: int = 2, peer_substeps: int | None = None) -> dict[str, Any]:
    env, peer, sets = task_setup(task, quick, peer_substeps)

    def bottlegym_episode(params: Any, seed: int) -> dict[str, Any]:
        env.reset(seed=seed)
        _, _, _, _, info = env.step(env.to_normalized(list(params)))
        return info

    for params in sets[:warmup]:
        bottlegym_episode(params, 0)
        peer.run(*params)

    physics0 = peer.physics_s
    t_bg = t_mj = 0.0
    records = []
    for i, params in enumerate(sets):
        # The physical values bottlegym executes (after its normalized round trip) go to both.
        params = tuple(float(v) for v in env.to_physical(env.to_normalized(list(params))))
        if i % 2 == 0:
            bi, dt_bg = timed(lambda: bottlegym_episode(params, i))
            mi, dt_mj = timed(lambda: peer.run(*params))
        else:
            mi, dt_mj = timed(lambda: peer.run(*params))
            bi, dt_bg = timed(lambda: bottlegym_episode(params, i))
        assert np.array_equal(bi["params"], np.array(params)), (bi["params"], params)
        t_bg += dt_bg
        t_mj += dt_mj
        rec: dict[str, Any] = {"params": list(params), "bottlegym": {}, "mujoco": {}}
        keys = (
            ["success", "max_force_n", "crate_displacement_m", "bottle_depth_m", "bottle_lateral_m", "bottle_tilt_rad", "diverged", "physics_steps"]
            if task == "peg_in_hole"
            else ["success", "grasp_score", "failure_cause", "bottle_lift_m", "bottle_tilt_rad", "bottle_displacement_m", "diverged", "physics_steps"]
        )
        for k in keys:
            rec["bottlegym"][k] = _plain(bi[k])
            rec["mujoco"][k] = _plain(mi[k])
        records.append(rec)
    n = len(sets)
    b_succ = np.array([r["bottlegym"]["success"] for r in records])
    m_succ = np.array([r["mujoco"]["success"] for r in records])
    out: dict[str, Any] = {
        "task": task,
        "sets": n,
        "peer_substeps": peer.substeps,
        "episodes_per_s": {"bottlegym": n / t_bg, "mujoco": n / t_mj},
        "ratio_bottlegym_over_mujoco": (n / t_bg) / (n / t_mj),
        "mujoco_mj_step_share": (peer.physics_s - physics0) / t_mj,
        "mujoco_episodes_per_s_physics_only": n / (peer.physics_s - physics0),
        "success_rate": {"bottlegym": float(b_succ.mean()), "mujoco": float(m_succ.mean())},
        "success_agreement": float((b_succ == m_succ).mean()),
        "confusion": {
            "both_succeed": int((b_succ & m_succ).sum()),
            "both_fail": int((~b_succ & ~m_succ).sum()),
            "only_bottlegym_succeeds": int((b_succ & ~m_succ).sum()),
            "only_mujoco_succeeds": int((~b_succ & m_succ).sum()),
        },
        "disagreements": [r["params"] for r in records if r["bottlegym"]["success"] != r["mujoco"]["success"]],
    }
    if task == "peg_in_hole":
        fb = np.array([r["bottlegym"]["max_force_n"] for r in records])
        fm = np.array([r["mujoco"]["max_force_n"] for r in records])
        touched = (fb > 0.5) | (fm > 0.5)
        out["peak_force"] = {
            "pearson_r": _pearson(fb, fm),
            "spearman_rho": _spearman(fb, fm),
            "pearson_r_where_contact": _pearson(fb[touched], fm[touched]),
            "sets_with_contact": int(touched.sum()),
            "mean_abs_diff_n": float(np.abs(fb - fm).mean()),
            "mean_n": {"bottlegym": float(fb.mean()), "mujoco": float(fm.mean())},
        }
    else:
        cb = [r["bottlegym"]["failure_cause"] for r in records]
        cm = [r["mujoco"]["failure_cause"] for r in records]
        both = b_succ & m_succ
        gb = np.array([r["bottlegym"]["grasp_score"] for r in records])
        gm = np.array([r["mujoco"]["grasp_score"] for r in records])
        causes = sorted(set(cb) | set(cm))
        out["failure_cause_agreement"] = float(np.mean([a == b for a, b in zip(cb, cm)]))
        out["failure_cause_matrix"] = {a: {b: sum(1 for x, y in zip(cb, cm) if x == a and y == b) for b in causes} for a in causes}
        out["grasp_score"] = {
            "pearson_r_where_both_succeed": _pearson(gb[both], gm[both]),
            "mean_abs_diff_where_both_succeed": float(np.abs(gb[both] - gm[both]).mean()) if both.any() else None,
        }
    out["records"] = records
    return out


CONVERGENCE_SUBSTEPS = (1, 2, 4, 8, 16)


def convergence(task: str, quick: bool) -> dict[str, Any]:
    """The peer alone at each of `CONVERGENCE_SUBSTEPS` per 1/240 s step, on the task's sets:
    each setting's outcomes against the finest's, and its episodes per second."""
    runs: dict[int, list[dict[str, Any]]] = {}
    rates: dict[int, float] = {}
    step_hz: dict[int, float] = {}
    sets: list[Any] = []
    for n in CONVERGENCE_SUBSTEPS:
        env, peer, sets = task_setup(task, quick, n)
        params = [tuple(float(v) for v in env.to_physical(env.to_normalized(list(p)))) for p in sets]
        peer.run(*params[0])
        t0 = time.perf_counter()
        runs[n] = [peer.run(*p) for p in params]
        rates[n] = len(params) / (time.perf_counter() - t0)
        step_hz[n] = n / peer.dt
    finest = runs[CONVERGENCE_SUBSTEPS[-1]]
    ref = np.array([bool(r["success"]) for r in finest])
    rows = []
    for n in CONVERGENCE_SUBSTEPS:
        ok = np.array([bool(r["success"]) for r in runs[n]])
        row: dict[str, Any] = {
            "substeps": n,
            "step_hz": step_hz[n],
            "episodes_per_s": rates[n],
            "success_rate": float(ok.mean()),
            "agree_with_finest": float((ok == ref).mean()),
            "diverged": int(sum(bool(r["diverged"]) for r in runs[n])),
        }
        if task == "peg_in_hole":
            f = np.array([float(r["max_force_n"]) for r in runs[n]])
            fr = np.array([float(r["max_force_n"]) for r in finest])
            row["peak_force_pearson_r_with_finest"] = _pearson(f, fr)
            row["mean_abs_force_diff_n"] = float(np.abs(f - fr).mean())
        else:
            row["cause_agree_with_finest"] = float(
                np.mean([a["failure_cause"] == b["failure_cause"] for a, b in zip(runs[n], finest, strict=True)])
            )
        rows.append(row)
    return {"task": task, "sets": len(sets), "rows": rows}


def _header(title: str, res: dict[str, Any], machine_end: str) -> list[str]:
    """A report's title, command and machine lines; ``machine_end`` finishes the machine's."""
    return [
        f"# {title}",
        "",
        f"Command: `{res['command']}`  ",
        f"Machine: {res['machine']}; date {res['date']}; one pinned core (CPU {res['cpu']}){machine_end}",
    ]


def convergence_markdown(res: dict[str, Any]) -> str:
    lines = [
        *_header("The MuJoCo peer's own step convergence", res, f"; mujoco {res['versions']['mujoco']}."),
        "",
        "The peer alone (no bottlegym in the loop), the `v0` scene without noise, the same sets as "
        "`compare.py`, at each number of `mj_step`s per 1/240 s step; every setting is compared "
        "with the finest (16, 3,840 Hz).",
        "",
    ]
    for t in res["tasks"]:
        extra = "peak force r with finest | mean abs. ΔF (N)" if t["task"] == "peg_in_hole" else "failure cause agrees"
        lines += [f"## {t['task']} ({t['sets']} sets)", "", f"| substeps | MuJoCo step | eps/s | success | agrees with finest | diverged | {extra} |", "|---|---|---|---|---|---|---|" + ("---|" if t["task"] == "peg_in_hole" else "")]
        for r in t["rows"]:
            more = (
                f"{_fmt(r['peak_force_pearson_r_with_finest'])} | {r['mean_abs_force_diff_n']:.1f}"
                if t["task"] == "peg_in_hole"
                else f"{100 * r['cause_agree_with_finest']:.1f} %"
            )
            lines.append(
                f"| {r['substeps']} | {r['step_hz']:.0f} Hz | {r['episodes_per_s']:.1f} | {100 * r['success_rate']:.0f} % | "
                f"{100 * r['agree_with_finest']:.1f} % | {r['diverged']} | {more} |"
            )
        lines.append("")
    return "\n".join(lines)


def _plain(v: Any) -> Any:
    if isinstance(v, (np.bool_, bool)):
        return bool(v)
    if isinstance(v, (np.integer, int)):
        return int(v)
    if isinstance(v, (np.floating, float)):
        return None if not math.isfinite(float(v)) else float(v)
    return v


def _pearson(a: np.ndarray, b: np.ndarray) -> float | None:
    if len(a) < 3 or a.std() == 0 or b.std() == 0:
        return None
    return float(np.corrcoef(a, b)[0, 1])


def _spearman(a: np.ndarray, b: np.ndarray) -> float | None:
    def rank(x: np.ndarray) -> np.ndarray:
        order = np.argsort(x, kind="mergesort")
        r = np.empty(len(x))
        r[order] = np.arange(len(x))
        # average ranks of ties
        for v in np.unique(x):
            m = x == v
            r[m] = r[m].mean()
        return r

    return _pearson(rank(a), rank(b))


def markdown(res: dict[str, Any]) -> str:
    lines = [
        *_header("bottlegym vs its MuJoCo peer", res, ", every thread pool at 1 thread.  "),
        f"Versions: bottlegym {res['versions']['bottlegym']} (rapier3d-f64 0.36), mujoco {res['versions']['mujoco']}, "
        f"numpy {res['versions']['numpy']}, Python {res['versions']['python']}.",
        "",
        "Both simulators ran in the same process, alternating episode by episode on the same parameter sets "
        "(no perception noise), so load from other processes on the shared machine falls on both alike: "
        "the absolute rates are noisy, their ratio much less so.",
        "",
        "## Throughput (episodes per second, one core, including Python overhead on both sides)",
        "",
        f"bottlegym at its scene's 4 substeps per 1/240 s step; MuJoCo at {res['tasks'][0]['peer_substeps']} "
        "`mj_step`s per 1/240 s step.",
        "",
        "| task | sets | bottlegym eps/s | MuJoCo eps/s | ratio bottlegym / MuJoCo | MuJoCo time in `mj_step` | MuJoCo eps/s, `mj_step` only |",
        "|---|---|---|---|---|---|---|",
    ]
    for t in res["tasks"]:
        e = t["episodes_per_s"]
        lines.append(
            f"| {t['task']} | {t['sets']} | {e['bottlegym']:.1f} | {e['mujoco']:.1f} | {t['ratio_bottlegym_over_mujoco']:.2f} | "
            f"{100 * t['mujoco_mj_step_share']:.0f} % | {t['mujoco_episodes_per_s_physics_only']:.1f} |"
        )
    lines += [
        "",
        "## Agreement (same parameter sets, no noise)",
        "",
        "| task | success rate bottlegym | success rate MuJoCo | agree on success | both succeed | both fail | only bottlegym | only MuJoCo | further |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for t in res["tasks"]:
        c = t["confusion"]
        if t["task"] == "peg_in_hole":
            pf = t["peak_force"]
            extra = (
                f"peak force: Pearson r = {_fmt(pf['pearson_r'])}, Spearman ρ = {_fmt(pf['spearman_rho'])}, "
                f"r = {_fmt(pf['pearson_r_where_contact'])} over the {pf['sets_with_contact']} sets with contact; "
                f"mean abs. ΔF = {pf['mean_abs_diff_n']:.1f} N"
            )
        else:
            g = t["grasp_score"]
            extra = (
                f"failure cause agrees {100 * t['failure_cause_agreement']:.0f} %; grasp score r = "
                f"{_fmt(g['pearson_r_where_both_succeed'])} where both succeed"
            )
        lines.append(
            f"| {t['task']} | {100 * t['success_rate']['bottlegym']:.0f} % | {100 * t['success_rate']['mujoco']:.0f} % | "
            f"**{100 * t['success_agreement']:.1f} %** | {c['both_succeed']} | {c['both_fail']} | {c['only_bottlegym_succeeds']} | "
            f"{c['only_mujoco_succeeds']} | {extra} |"
        )
    for t in res["tasks"]:
        if t["task"] == "pick_up":
            causes = list(t["failure_cause_matrix"])
            lines += ["", "Pick-Up failure causes (rows bottlegym, columns MuJoCo):", "", "| | " + " | ".join(causes) + " |", "|---" * (len(causes) + 1) + "|"]
            for a in causes:
                lines.append(f"| {a} | " + " | ".join(str(t["failure_cause_matrix"][a][b]) for b in causes) + " |")
    lines += ["", "Disagreements on success (physical parameters; Φ in degrees):", ""]
    for t in res["tasks"]:
        ds = [", ".join(f"{v:.4g}" for v in p[:-1]) + f", {math.degrees(p[-1]):.1f}°" for p in t["disagreements"]]
        lines.append(f"- {t['task']}: " + ("; ".join(f"[{d}]" for d in ds) if ds else "none"))
    lines.append("")
    return "\n".join(lines)


def _fmt(v: float | None) -> str:
    return "n/a" if v is None else f"{v:.3f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="about 20 sets per task instead of ~170")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT, help="directory for the JSON and markdown results")
    ap.add_argument("--cpu", type=int, default=None, help="the core to pin to (default: the last allowed one)")
    ap.add_argument("--machine", default="2-core shared build machine")
    ap.add_argument("--date", default="2026-12-14")
    ap.add_argument("--peer-substeps", type=int, default=None,
                    help="mj_steps per 1/240 s step (default: the scene's own 4; 1 is MuJoCo at 240 Hz)")
    ap.add_argument("--convergence", action="store_true", help="the peer alone at 1-16 substeps against its finest")
    args = ap.parse_args()
    if args.peer_substeps is not None and args.peer_substeps < 1:
        ap.error(f"--peer-substeps: {args.peer_substeps}; accepted: an integer >= 1")
    if args.peer_substeps is not None and args.convergence:
        # The convergence run steps the peer at every setting 1-16 itself: one given would be ignored.
        ap.error("--peer-substeps and --convergence exclude each other: the convergence run tries 1, 2, 4, 8 and 16")

    allowed = sorted(os.sched_getaffinity(0))
    cpu = args.cpu if args.cpu is not None else allowed[-1]
    os.sched_setaffinity(0, {cpu})

    flags = (" --quick" if args.quick else "") + (
        f" --peer-substeps {args.peer_substeps}" if args.peer_substeps is not None else ""
    ) + (" --convergence" if args.convergence else "")
    res: dict[str, Any] = {
        "command": "python3 benchmarks/peers/compare.py" + flags,
        "machine": args.machine,
        "date": args.date,
        "cpu": cpu,
        "versions": {
            "bottlegym": bottlegym.__version__,
            "mujoco": mujoco.__version__,
            "numpy": np.__version__,
            "python": platform.python_version(),
        },
        "noise_model": "none",
        "tasks": [],
    }
    t0 = time.perf_counter()
    stem = "mujoco_compare" + ("_quick" if args.quick else "")
    if args.convergence:
        for task in ("peg_in_hole", "pick_up"):
            res["tasks"].append(convergence(task, args.quick))
            for r in res["tasks"][-1]["rows"]:
                print(f"{task}: {r['substeps']} substeps, {r['episodes_per_s']:.1f} eps/s, agrees with finest {100 * r['agree_with_finest']:.1f} %", flush=True)
        res["wall_time_s"] = time.perf_counter() - t0
        write(args.out, "mujoco_convergence" + ("_quick" if args.quick else ""), res, convergence_markdown(res))
        return
    if args.peer_substeps is not None:
        stem += f"_substeps{args.peer_substeps}"
    for task in ("peg_in_hole", "pick_up"):
        r = run_task(task, args.quick, peer_substeps=args.peer_substeps)
        res["tasks"].append(r)
        e = r["episodes_per_s"]
        print(
            f"{task}: {r['sets']} sets; eps/s bottlegym {e['bottlegym']:.1f}, MuJoCo {e['mujoco']:.1f}, "
            f"ratio {r['ratio_bottlegym_over_mujoco']:.2f}; success agreement {100 * r['success_agreement']:.1f} %"
            + (f"; peak-force r {_fmt(r['peak_force']['pearson_r'])}" if task == "peg_in_hole" else f"; cause agreement {100 * r['failure_cause_agreement']:.1f} %"),
            flush=True,
        )
    res["wall_time_s"] = time.perf_counter() - t0
    write(args.out, stem, res, markdown(res))


def write(out: Path, stem: str, res: dict[str, Any], md: str) -> None:
    """Writes ``res`` as ``STEM.json`` and its markdown ``md`` as ``STEM.md`` into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{stem}.json").write_text(json.dumps(res, indent=1) + "\n")
    (out / f"{stem}.md").write_text(md)
    print(f"wrote {out / (stem + '.json')} and {out / (stem + '.md')} ({res['wall_time_s']:.0f} s)")


if __name__ == "__main__":
    main()
