"""The paper's way against a joint search, on the whole deposit (``bottlegym/BottleDeposit-v0``).

The paper optimises its two actions apart (§4): the Pick-Up's KDE optimum of S·G, then the
Peg-in-Hole's KDE optimum of a bottle grasped afresh. On the deposit the insertion gets the
bottle where the Pick-Up left it, so three questions can be asked, each answered on held-out
deposits (evaluation seeds the searches never saw, the same episodes for every candidate):

1. Does the Pick-Up that maximises S·G also maximise the deposit's success? The Pick-Up sweep's
   sets ranked by S·G against their deposit success, with the insertion fixed at the standalone
   Peg-in-Hole optimum.
2. The paper's way: the Pick-Up KDE optimum, then the Peg-in-Hole KDE optimum *given it*
   (a sweep of the Peg-in-Hole lattice on the deposit, the same KDE as the paper's: Botev's
   kde2d, here ``kde_diffusion.kde2d``), against the paper's two separate optima.
3. One search over all five parameters (optuna's TPE, trials of ``--trial-episodes`` deposits)
   with the same budget of episodes as the paper's way.

    python3 benchmarks/deposit/paper_vs_joint.py --out benchmarks/results/deposit

``--quick`` shrinks everything to seconds (the test of this script). The figures and the
command that made them go to ``OUT/README.md`` and ``OUT/results.json``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import optuna
from gymnasium.vector import AutoresetMode
from kde_diffusion import kde2d
from scipy import stats as sstats

import bottlegym
from bottlegym.agents import KdeGridSearch
from bottlegym.evaluation import evaluate_policy

# The benchmarks' statistics, beside the sample-efficiency harness.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "sample_efficiency"))
from stats import wilson_interval  # noqa: E402

DEPOSIT = "bottlegym/BottleDeposit-v0"
#: The held-out episodes' base seed: the searches' seeds are small.
HELD_OUT_SEED = 1_000_000


class Deposits:
    """One vector environment of the deposit, kept open, and the deposits run on it."""

    def __init__(self, num_envs: int) -> None:
        self.env = gym.make_vec(
            DEPOSIT, num_envs=num_envs, vectorization_mode="vector_entry_point", autoreset_mode=AutoresetMode.DISABLED
        )
        self.single = gym.make(DEPOSIT).unwrapped
        self.episodes = 0

    def rate(self, params: np.ndarray, episodes: int, seed: int) -> tuple[int, int]:
        """Successes of the deposit with physical parameters ``params`` (5, SI) over ``episodes``."""
        action = self.single.to_normalized(np.asarray(params, np.float64)).astype(np.float32)
        result = evaluate_policy(lambda obs: np.tile(action, (len(obs), 1)), self.env, episodes, seed)
        self.episodes += episodes
        return result.successes, episodes

    def close(self) -> None:
        self.env.close()


def pih_kde_optimum(xs: np.ndarray, phis: np.ndarray, successes: np.ndarray) -> tuple[float, float]:
    """The maximum of kde2d over the successful (Xpih, Φpih) points: the paper's success KDE
    (§4.3), without its force factor."""
    x = np.repeat(xs, successes)
    y = np.repeat(phis, successes)
    density, grid, _ = kde2d(x, y, n=256)
    i, j = np.unravel_index(np.argmax(density), density.shape)
    # kde_diffusion's density is in (x, y) index order over grid = (x axis, y axis).
    return float(grid[0][i]), float(grid[1][j])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--quick", action="store_true", help="a minute's run, for the test")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--held-out", type=int, default=400, help="held-out deposits per candidate")
    p.add_argument("--trial-episodes", type=int, default=10, help="deposits per TPE trial")
    p.add_argument("--num-envs", type=int, default=4)
    args = p.parse_args(argv)
    grid = "smoke" if args.quick else "quick"
    held_out = 24 if args.quick else args.held_out
    top_k, others = (3, 3) if args.quick else (20, 20)
    screen = 6 if args.quick else 30
    started = time.time()
    deposits = Deposits(args.num_envs)
    out: dict[str, Any] = {"grid": grid, "seed": args.seed, "held_out_episodes": held_out}

    # The paper's two searches, each on its own action.
    pick_up = KdeGridSearch("pick_up", grid=grid, preset="paper").run(seed=args.seed)
    pih_alone = KdeGridSearch("peg_in_hole", grid=grid, preset="paper").run(seed=args.seed)
    pu_opt = np.asarray(pick_up.optimum_params)
    pih_opt = np.asarray(pih_alone.optimum_params)
    out["pick_up_optimum"] = pick_up.optimum
    out["peg_in_hole_alone_optimum"] = pih_alone.optimum

    # 1. S·G against the deposit's success, the insertion at the standalone optimum.
    sets = np.asarray(pick_up.params)
    sg = np.asarray(pick_up.success_rate) * np.asarray(pick_up.mean_grasp_score)
    order = np.argsort(-sg, kind="stable")
    rng = np.random.default_rng(args.seed)
    held = [i for i in order if sg[i] > 0]
    chosen = list(held[:top_k]) + list(rng.choice(held[top_k:], size=min(others, max(0, len(held) - top_k)), replace=False))
    ranked = []
    for i in chosen:
        k, n = deposits.rate(np.concatenate([sets[i], pih_opt]), screen, HELD_OUT_SEED)
        ranked.append({"params": sets[i].tolist(), "sg": float(sg[i]), "deposit_rate": k / n, "n": n})
    rho, p_rho = sstats.spearmanr([r["sg"] for r in ranked], [r["deposit_rate"] for r in ranked])
    best_sg = max(ranked, key=lambda r: r["sg"])
    best_dep = max(ranked, key=lambda r: r["deposit_rate"])
    out["sg_vs_deposit"] = {
        "sets": ranked,
        "spearman_rho": float(rho),
        "spearman_p": float(p_rho),
        "best_by_sg": best_sg,
        "best_by_deposit": best_dep,
    }

    # 2. The paper's way on the deposit: the Peg-in-Hole lattice swept with the bottle where the
    # Pick-Up optimum leaves it.
    lattice = bottlegym.agents.paper_facts("peg_in_hole")["lattice"]
    if args.quick:
        lattice = [(-0.03, 0.03, 0.01), (-math.pi / 4, math.pi / 4, math.radians(10))]
    # Both ends included and exact (an arange would overshoot the box by a rounding).
    axes = [np.linspace(lo, hi, round((hi - lo) / step) + 1) for lo, hi, step in lattice]
    reps = 1 if args.quick else 3
    xs, phis, succ = [], [], []
    before = deposits.episodes
    for s, (x, phi) in enumerate((x, phi) for x in axes[0] for phi in axes[1]):
        k, _ = deposits.rate(np.concatenate([pu_opt, [x, phi]]), reps, args.seed * 1_000_003 + s * reps)
        xs.append(x)
        phis.append(phi)
        succ.append(k)
    pih_sweep_episodes = deposits.episodes - before
    given = pih_kde_optimum(np.array(xs), np.array(phis), np.array(succ))
    out["peg_in_hole_given_pick_up_optimum"] = {"x_pih_m": given[0], "phi_pih_deg": math.degrees(given[1])}

    # 3. One search over all five, with the paper's way's budget of episodes.
    budget = pick_up.episodes + pih_sweep_episodes
    low, high = deposits.single.to_physical(-np.ones(5)), deposits.single.to_physical(np.ones(5))
    trials = max(1, budget // args.trial_episodes)
    sampler = optuna.samplers.TPESampler(seed=args.seed)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(direction="maximize", sampler=sampler)
    names = ["h_pu_m", "x_pu_m", "phi_pu_rad", "x_pih_m", "phi_pih_rad"]

    def objective(trial: optuna.Trial) -> float:
        params = np.array([trial.suggest_float(n, lo, hi) for n, lo, hi in zip(names, low, high)])
        k, n = deposits.rate(params, args.trial_episodes, 2_000_000 + trial.number * args.trial_episodes)
        return k / n

    study.optimize(objective, n_trials=trials)
    joint = np.array([study.best_params[n] for n in names])
    out["joint"] = {"trials": trials, "budget_episodes": trials * args.trial_episodes, "best": dict(zip(names, joint.tolist()))}
    out["paper_way_budget_episodes"] = budget

    # Held-out: the same episodes for every candidate.
    candidates = {
        "paper's separate optima (Pick-Up KDE, Peg-in-Hole KDE of a fresh grasp)": np.concatenate([pu_opt, pih_opt]),
        "paper's way on the deposit (Pick-Up KDE, then Peg-in-Hole KDE given it)": np.concatenate([pu_opt, given]),
        "joint TPE over all five": joint,
        "best S·G-screened Pick-Up by deposit, standalone insertion": np.concatenate([best_dep["params"], pih_opt]),
    }
    judged = {}
    for name, params in candidates.items():
        k, n = deposits.rate(params, held_out, HELD_OUT_SEED + 10_000)
        judged[name] = {"params": params.tolist(), "successes": k, "episodes": n, "rate": k / n, "wilson95": wilson_interval(k, n)}
    out["held_out"] = judged
    out["wall_s"] = time.time() - started
    deposits.close()
    write(args, out)
    return 0


def write(args: argparse.Namespace, out: dict[str, Any]) -> None:
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "results.json").write_text(json.dumps(out, indent=2, default=float) + "\n")
    command = "python3 benchmarks/deposit/paper_vs_joint.py " + " ".join(sys.argv[1:] if sys.argv[0].endswith(".py") else [])
    sg = out["sg_vs_deposit"]
    lines = [
        "# The deposit: the paper's way against a joint search",
        "",
        f"Made by `{command.strip()}` ({out['wall_s']:.0f} s, grid `{out['grid']}`, seed {out['seed']}).",
        "",
        "## Does the Pick-Up that maximises S·G maximise the deposit's success?",
        "",
        f"{len(sg['sets'])} Pick-Up sets (the top by S·G and a random sample of the other held ones), each on "
        "the same held-out deposits with the insertion at the standalone Peg-in-Hole optimum: Spearman "
        f"ρ = {sg['spearman_rho']:.2f} (p = {sg['spearman_p']:.2g}) between S·G and the deposit's success.",
        f"The set best by S·G reaches {sg['best_by_sg']['deposit_rate']:.2f}; the best by the deposit "
        f"{sg['best_by_deposit']['deposit_rate']:.2f} (S·G {sg['best_by_deposit']['sg']:.2f}).",
        "",
        "## Held out",
        "",
        "| candidate | parameters [Hpu m, Xpu m, Φpu rad, Xpih m, Φpih rad] | success | 95 % Wilson |",
        "|---|---|---|---|",
    ]
    for name, r in out["held_out"].items():
        params = ", ".join(f"{v:.4f}" for v in r["params"])
        lo, hi = r["wilson95"]
        lines.append(f"| {name} | [{params}] | {r['successes']}/{r['episodes']} = {r['rate']:.3f} | [{lo:.3f}, {hi:.3f}] |")
    lines += [
        "",
        f"Budgets: the paper's way {out['paper_way_budget_episodes']} episodes (the Pick-Up sweep and the "
        f"Peg-in-Hole sweep on the deposit); the joint TPE {out['joint']['budget_episodes']} "
        f"({out['joint']['trials']} trials).",
        "",
    ]
    (args.out / "README.md").write_text("\n".join(lines))


if __name__ == "__main__":
    raise SystemExit(main())
