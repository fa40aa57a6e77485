"""The report of a ``train_sac.py`` run, rebuilt from what the run stored (``references.json``,
``run.json``, ``evaluations.csv``, ``episodes.csv``) so that ``--report-only`` gives the same
files as the end of a run: ``curve.png``, ``summary.json`` and ``summary.md``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from sac_heldout import CAUSES, ENV_ID, ENV_KWARGS
from sac_store import log, read_rows

# The McNemar test comes from the benchmarks' one statistics module (see sac_heldout).
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "sample_efficiency"))
import stats

#: For run.json files written before the build time was recorded.
BUILD_NOTE = "not recorded"


def report(out: Path) -> None:
    refs = json.loads((out / "references.json").read_text())
    meta = json.loads((out / "run.json").read_text()) if (out / "run.json").exists() else {}
    rows = read_rows(out / "evaluations.csv")
    kde, pap = refs["primitive_kde_optimum"], refs["primitive_paper_optimum"]
    plot_curve(out, rows, kde, pap)
    summary = summarize_run(out, rows, meta, kde, pap)
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    write_markdown(out, summary, rows, kde, pap)
    log(f"report written to {out}")


def plot_curve(out: Path, rows: list[dict[str, str]], kde: dict[str, Any], pap: dict[str, Any]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = np.array([int(r["env_steps"]) for r in rows])
    y = np.array([float(r["success_rate"]) for r in rows])
    lo = np.array([float(r["wilson_lo"]) for r in rows])
    hi = np.array([float(r["wilson_hi"]) for r in rows])

    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8, 7.5), sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    ax.fill_between(x, lo, hi, color="C0", alpha=0.2, lw=0)
    ax.plot(x, y, "o-", color="C0", ms=3, label="SAC (deterministic), Wilson 95 %")
    ax.axhspan(kde["wilson_lo"], kde["wilson_hi"], color="C3", alpha=0.15, lw=0)
    ax.axhline(kde["success_rate"], color="C3", lw=2,
               label=f"primitive at the KDE optimum [{kde['params']['x_pih_m'] * 1e3:.1f} mm, "
               f"{kde['params']['phi_pih_deg']:.1f}°]: {kde['success_rate']:.3f}")
    ax.axhline(pap["success_rate"], color="C7", lw=1.5, ls="--",
               label=f"primitive at the paper's optimum [3.5 mm, 5°]: {pap['success_rate']:.3f}")
    ax.set_ylabel(f"held-out success ({kde['episodes']} episodes)")
    ax.set_ylim(0, 1)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("SB3 SAC on PegInHoleControl-v0 (preset paper, its noise, state+ft, dense)", fontsize=10)
    n = np.array([int(r["episodes"]) for r in rows])
    bottom = np.zeros(len(rows))
    colors = {"none": "C0", "stopped": "C1", "dropped": "C2", "stuck": "C3", "off_axis": "C4", "tilted": "C5",
              "too_deep": "C6", "out_of_reach": "C8", "diverged": "C9"}
    for c, color in colors.items():
        v = np.array([int(r[f"n_{c}"]) for r in rows]) / n
        if v.any():
            ax2.fill_between(x, bottom, bottom + v, alpha=0.6, lw=0, color=color,
                             label="success" if c == "none" else c)
            bottom = bottom + v
    other = 1 - bottom
    if (other > 1e-9).any():
        ax2.fill_between(x, bottom, bottom + other, alpha=0.6, lw=0, color="0.5", label="other")
    ax2.set_ylim(0, 1)
    ax2.set_xlabel("environment steps (control steps at 20 Hz)")
    ax2.set_ylabel("held-out outcome share")
    ax2.legend(loc="upper left", fontsize=7, ncol=5)
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "curve.png", dpi=120)
    plt.close(fig)


def summarize_run(out: Path, rows: list[dict[str, str]], meta: dict[str, Any], kde: dict[str, Any],
                  pap: dict[str, Any]) -> dict[str, Any]:
    # Paired comparison of the final and best evaluation with the primitive (same seeds).
    ep_rows = read_rows(out / "episodes.csv")
    per_eval: dict[str, list[bool]] = {}
    for r in ep_rows:
        per_eval.setdefault(r["eval"], []).append(r["success"] == "True")
    final = rows[-1]
    best = max(rows, key=lambda r: (float(r["success_rate"]), -int(r["eval"])))
    kde_seeds = per_eval["primitive_kde_optimum"]

    def card(r: dict[str, str]) -> dict[str, Any]:
        return {
            "eval": int(r["eval"]),
            "env_steps": int(r["env_steps"]),
            "success_rate": float(r["success_rate"]),
            "wilson_95": [float(r["wilson_lo"]), float(r["wilson_hi"])],
            "successes": int(r["successes"]),
            "episodes": int(r["episodes"]),
            "mean_length": float(r["mean_length"]),
            "causes": {c: int(r[f"n_{c}"]) for c in CAUSES if int(r[f"n_{c}"])},
            "vs_primitive_kde_mcnemar": stats.mcnemar_exact(per_eval[r["eval"]], kde_seeds),
        }

    steps = int(meta.get("env_steps", final["env_steps"]))
    train_s = float(meta.get("train_wall_s", final["train_wall_s"]))
    summary = {
        **{k: meta[k] for k in ("command", "env_id", "env_kwargs", "preset", "held_out_seeds", "training_seeds",
                                "held_out_disjoint_from_training", "total_wall_s", "train_wall_s", "env_steps",
                                "train_episodes", "stopped_by_budget", "machine", "args") if k in meta},
        "steps_per_s_training": steps / train_s if train_s else None,
        "steps_per_s_overall": steps / float(meta["total_wall_s"]) if meta.get("total_wall_s") else None,
        "primitive_kde_optimum": {k: kde[k] for k in ("params", "success_rate", "wilson_lo", "wilson_hi", "successes", "episodes", "mean_length")}
        | {"causes": {c: kde[f"n_{c}"] for c in CAUSES if kde[f"n_{c}"]}},
        "primitive_paper_optimum": {k: pap[k] for k in ("params", "success_rate", "wilson_lo", "wilson_hi", "successes", "episodes", "mean_length")}
        | {"causes": {c: pap[f"n_{c}"] for c in CAUSES if pap[f"n_{c}"]}},
        "final": card(final),
        "best": card(best),
        "sac_beats_primitive_final": float(final["success_rate"]) > kde["success_rate"],
        "sac_beats_primitive_final_significant": float(final["wilson_lo"]) > kde["wilson_hi"]
        or (card(final)["vs_primitive_kde_mcnemar"]["p_two_sided"] < 0.05 and float(final["success_rate"]) > kde["success_rate"]),
        "curve": [{"env_steps": int(r["env_steps"]), "success_rate": float(r["success_rate"]),
                   "wilson_95": [float(r["wilson_lo"]), float(r["wilson_hi"])], "mean_length": float(r["mean_length"])} for r in rows],
    }
    return summary


def write_markdown(out: Path, summary: dict[str, Any], rows: list[dict[str, str]], kde: dict[str, Any],
                   pap: dict[str, Any]) -> None:
    def pct(v: float) -> str:
        return f"{100 * v:.1f} %"

    def ci(d: dict[str, Any]) -> str:
        lo_, hi_ = d.get("wilson_95", (d.get("wilson_lo"), d.get("wilson_hi")))
        return f"{pct(d['success_rate'])} [{pct(lo_)}, {pct(hi_)}] ({d['successes']}/{d['episodes']})"

    lines = [
        "# SB3 SAC on PegInHoleControl-v0 vs the open-loop primitive (issue #16)",
        "",
        f"Command: `{summary.get('command', '?')}`  ",
        f"Machine: {summary.get('machine', {}).get('nproc', '?')}-core VM, "
        f"**{summary.get('args', {}).get('torch_threads', 1)} torch thread(s)** "
        f"({summary.get('machine', {}).get('cores_used', '')}); {summary.get('machine', {}).get('date', '')}; "
        f"git {summary.get('machine', {}).get('git', '?')}  ",
        f"Versions: bottlegym {summary.get('machine', {}).get('bottlegym')} (extension built "
        f"{summary.get('machine', {}).get('bottlegym_build', BUILD_NOTE)}), stable-baselines3 "
        f"{summary.get('machine', {}).get('stable_baselines3')}, torch {summary.get('machine', {}).get('torch')}, "
        f"gymnasium {summary.get('machine', {}).get('gymnasium')}, Python {summary.get('machine', {}).get('python')}  ",
        f"Environment: `{ENV_ID}`, {summary.get('env_kwargs', ENV_KWARGS)}, preset `paper` with its noise. Held-out episodes: "
        f"seeds {summary.get('held_out_seeds')}; training seeds: {summary.get('training_seeds')} "
        f"(overlap with the held-out episode seeds: {summary.get('held_out_disjoint_from_training', {}).get('overlap')}).",
        f"Training: SAC on {summary.get('args', {}).get('n_envs')} envs "
        + (
            f"(SB3's DummyVecEnv of single envs in the Python `Residual` wrapper: **residual RL**, the env gets "
            f"clip(primitive + {summary['args']['residual']} · action) with the primitive at the KDE optimum; actor "
            f"output layer zeroed; the actor held for the first {summary['args'].get('critic_warmup', 0)} steps), "
            if summary.get("args", {}).get("residual") is not None
            else f"({summary.get('args', {}).get('vec')} vector env), "
        )
        + f"the environment's dense reward "
        f"({'distance_scale_m = ' + str(summary.get('args', {}).get('distance_scale_m')) + ' m' if summary.get('args', {}).get('distance_scale_m') else 'its defaults'}), "
        f"net {summary.get('args', {}).get('net_arch')}, batch {summary.get('args', {}).get('batch_size')}, "
        f"gradient steps {summary.get('args', {}).get('gradient_steps')} per vector step, learning_starts "
        f"{summary.get('args', {}).get('learning_starts')}, VecNormalize(obs) {summary.get('args', {}).get('vecnorm')}, "
        f"gamma {summary.get('args', {}).get('gamma')}, seed {summary.get('args', {}).get('seed')}.",
        "",
        "| policy | held-out success, Wilson 95 % | mean episode length (steps) | failure causes |",
        "|---|---|---|---|",
        f"| primitive at the KDE optimum [{kde['params']['x_pih_m'] * 1e3:.2f} mm, {kde['params']['phi_pih_deg']:.2f}°] "
        f"| {ci(summary['primitive_kde_optimum'])} | {kde['mean_length']:.1f} | {summary['primitive_kde_optimum']['causes']} |",
        f"| primitive at the paper's optimum [3.5 mm, 5°] | {ci(summary['primitive_paper_optimum'])} | "
        f"{pap['mean_length']:.1f} | {summary['primitive_paper_optimum']['causes']} |",
        f"| SAC, final ({summary['final']['env_steps']} steps) | {ci(summary['final'])} | "
        f"{summary['final']['mean_length']:.1f} | {summary['final']['causes']} |",
        f"| SAC, best evaluation ({summary['best']['env_steps']} steps) | {ci(summary['best'])} | "
        f"{summary['best']['mean_length']:.1f} | {summary['best']['causes']} |",
        "",
        f"Paired on the same seeds (exact McNemar), final SAC vs the primitive at the KDE optimum: "
        f"SAC alone succeeds on {summary['final']['vs_primitive_kde_mcnemar']['only_first']} episodes, the primitive "
        f"alone on {summary['final']['vs_primitive_kde_mcnemar']['only_second']}, p = "
        f"{summary['final']['vs_primitive_kde_mcnemar']['p_two_sided']:.3g}.  ",
        f"**SAC beats the primitive (final evaluation): {'yes' if summary['sac_beats_primitive_final'] else 'no'}**"
        f"{' (significant)' if summary['sac_beats_primitive_final_significant'] else ''}. "
        f"(The best evaluation is the maximum over {len(rows)} evaluations on the same 200 episodes and is "
        f"optimistically biased; the final one is the verdict.)",
        "",
        f"Training: {summary.get('env_steps')} environment steps, {summary.get('train_episodes')} episodes, "
        f"{(summary.get('train_wall_s') or 0) / 60:.1f} min of training ({(summary.get('total_wall_s') or 0) / 60:.1f} min "
        f"with the evaluations); **{summary['steps_per_s_training'] or 0:.0f} env steps/s** while training "
        f"(SAC updates included), {summary['steps_per_s_overall'] or 0:.0f} overall; stopped by the budget: "
        f"{summary.get('stopped_by_budget')}.",
        "",
        "![curve](curve.png)",
        "",
        "| env steps | held-out success | Wilson 95 % | mean length | stopped | dropped | stuck | other failures |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        fails = int(r["episodes"]) - int(r["successes"]) - int(r["n_stopped"]) - int(r["n_dropped"]) - int(r["n_stuck"])
        lines.append(
            f"| {int(r['env_steps'])} | {pct(float(r['success_rate']))} | [{pct(float(r['wilson_lo']))}, "
            f"{pct(float(r['wilson_hi']))}] | {float(r['mean_length']):.1f} | {r['n_stopped']} | {r['n_dropped']} | "
            f"{r['n_stuck']} | {fails} |"
        )
    (out / "summary.md").write_text("\n".join(lines) + "\n")
