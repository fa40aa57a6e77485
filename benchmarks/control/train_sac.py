"""SB3 SAC on bottlegym/PegInHoleControl-v0 against the open-loop primitive at the KDE optimum.

The benchmark of issue #16: SAC trained on the closed-loop Peg-in-Hole (``paper`` preset, its
perception noise, ``obs_mode="state+ft"``, ``reward_mode="dense"``) is judged every
``--eval-every`` environment steps on the same ``--eval-episodes`` held-out episodes (seeds
``1_000_000 + i``, each ``env.reset(seed=s)`` of a single environment) as the paper's primitive
(``bottlegym.policies.PaperPrimitive``) at the KDE optimum of the recorded full paper-preset
reproduction, and at the paper's own optimum [3.5 mm, 5°] for context. Every evaluation is
appended to ``evaluations.csv`` (and its episodes to ``episodes.csv``) as soon as it is done, so a
kill loses nothing; ``--budget-min`` stops training in time for a last evaluation and the
summary (``summary.json``, ``summary.md``, ``curve.png``). Run from the repository::

    OMP_NUM_THREADS=1 RAYON_NUM_THREADS=1 nice -n 5 python3 benchmarks/control/train_sac.py \\
        --budget-min 70 --out benchmarks/results/control/sac_peg_in_hole
    python3 benchmarks/control/train_sac.py --smoke --out /tmp/sac_smoke   # ~2 minutes
    python3 benchmarks/control/train_sac.py --report-only --out DIR        # plot + summary again

See ``benchmarks/control/README.md`` for what is measured and how to read it. This file is the
CLI, the training loop and the run's record; the held-out evaluation is in ``sac_heldout.py``,
the results files in ``sac_store.py`` and the report (``--report-only``) in ``sac_report.py``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import bottlegym
import bottlegym._bottlegym
from bottlegym import derive_seed  # bottlegym_env::rng::derive_seed: episode k after reset(seed=base)
from bottlegym.policies import PaperPrimitive, SpiralSearch

# Re-exported: baselines.py and older notes import these from train_sac.
from sac_heldout import (  # noqa: F401
    CAUSES,
    ENV_ID,
    ENV_KWARGS,
    HELD_OUT_BASE,
    PAPER_OPTIMUM,
    REPO,
    REPORT,
    RESIDUAL,
    TRAIN_CONTROL,
    BatchPolicy,
    HeldOut,
    Residual,
    env_kwargs,
    kde_optimum,
    make_env,
    model_policy,
    primitive_policy,
    summarize,
)
from sac_report import BUILD_NOTE, plot_curve, report, summarize_run, write_markdown  # noqa: F401
from sac_store import EVAL_FIELDS, append_csv, log, read_rows

#: Demonstration episodes (``--demos``) are ``reset(seed=DEMO_BASE + i)``: below the held-out seeds.
DEMO_BASE = 500_000
#: How many cores the run had (set from ``--torch-threads`` and ``--cores-note``).
CORES_NOTE = "torch.set_num_threads(1), OMP/MKL/RAYON_NUM_THREADS=1, nice 5; the other core was in use by another session"
#: The extension's file time when this process loaded it (a reinstall during a run replaces the
#: file, not the library the process runs).
BUILD_AT_START = time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime(os.path.getmtime(bottlegym._bottlegym.__file__)))

#: What ``model.save`` leaves out: ``--critic-warmup`` wraps ``_update_learning_rate`` in a closure
#: over the model, which would otherwise be saved with the whole replay buffer (hundreds of MB).
SAVE_EXCLUDE = ["_update_learning_rate"]


# --- demonstrations -----------------------------------------------------------------------------


def collect_demos(model: Any, venv: Any, args: argparse.Namespace, out: Path) -> dict[str, Any]:
    """Plays ``args.demos`` scripted episodes on the training environment's configuration and
    puts their transitions into SAC's replay buffer, as SACfD and RLPD do: the primitive at the
    KDE optimum (open loop) and/or the force-guided spiral search, ``reset(seed=DEMO_BASE + i)``,
    ``n_envs`` at a time because the buffer takes one transition per sub-environment. The
    buffer keeps raw observations (VecNormalize normalises them when it samples), so the demos'
    observations also update VecNormalize's statistics."""
    kde = kde_optimum()
    n = args.n_envs
    envs = [make_env(train=True) for _ in range(n)]
    kinds = {"primitive": ["primitive"], "spiral": ["spiral"], "both": ["primitive", "spiral"]}[args.demo_policy]
    seeds = iter(range(DEMO_BASE, DEMO_BASE + args.demos))
    made = 0
    demo_counts: Counter[str] = Counter()
    policies: list[Any] = [None] * n
    obs = np.zeros((n,) + envs[0].observation_space.shape, np.float32)

    def start(j: int) -> bool:
        nonlocal made
        seed = next(seeds, None)
        if seed is None:
            return False
        kind = kinds[made % len(kinds)]
        made += 1
        policies[j] = (kind, PaperPrimitive(envs[j], kde) if kind == "primitive" else SpiralSearch(envs[j]))
        obs[j], _ = envs[j].reset(seed=seed)
        return True

    live = [start(j) for j in range(n)]
    transitions = 0
    while any(live):
        actions = np.zeros((n, envs[0].action_space.shape[0]), np.float32)
        next_obs = obs.copy()
        rewards = np.zeros(n, np.float32)
        dones = np.zeros(n, bool)
        infos: list[dict[str, Any]] = [{} for _ in range(n)]
        finished = []
        for j in range(n):
            if not live[j]:
                continue
            actions[j] = policies[j][1](obs[j])
            o, r, term, trunc, info = envs[j].step(actions[j])
            next_obs[j], rewards[j], dones[j] = o, r, term or trunc
            infos[j] = {"TimeLimit.truncated": bool(trunc and not term)}
            if term or trunc:
                finished.append(j)
                demo_counts[f"{policies[j][0]}_episodes"] += 1
                demo_counts[f"{policies[j][0]}_successes"] += int(bool(info["success"]))
        # A sub-environment without an episode left repeats a live one's transition, so the
        # buffer's rows stay complete (at most n-1 duplicates at the very end).
        donor = next(j for j in range(n) if live[j])
        for j in range(n):
            if not live[j]:
                obs[j], next_obs[j], actions[j] = obs[donor], next_obs[donor], actions[donor]
                rewards[j], dones[j], infos[j] = rewards[donor], dones[donor], infos[donor]
        model.replay_buffer.add(obs.copy(), next_obs.copy(), actions, rewards, dones, infos)
        if args.vecnorm:
            venv.obs_rms.update(obs[[j for j in range(n) if live[j]]])
        transitions += sum(live)
        obs = next_obs
        for j in finished:
            live[j] = start(j)
    result = {"episodes": made, "transitions": transitions, "policy": args.demo_policy,
              "seeds": f"{DEMO_BASE} .. {DEMO_BASE + args.demos - 1}", **demo_counts}
    (out / "demos.json").write_text(json.dumps(result, indent=1))
    log(f"demonstrations in the replay buffer: {result}")
    return result


def pretrain(model: Any, steps: int) -> None:
    """SAC updates on the replay buffer (the demonstrations) before any online step."""
    from stable_baselines3.common.logger import configure

    model.set_logger(configure(None, []))
    t = time.perf_counter()
    done = 0
    while done < steps:
        k = min(1000, steps - done)
        model.train(gradient_steps=k, batch_size=model.batch_size)
        done += k
    log(f"pretrained on the buffer: {steps} updates in {time.perf_counter() - t:.0f} s")


# --- training -----------------------------------------------------------------------------------


def build_train_env(args: argparse.Namespace) -> Any:
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor, VecNormalize

    if args.vec == "dummy" or RESIDUAL:  # the residual wrapper is a Python gym.Wrapper
        venv = DummyVecEnv([lambda: Monitor(make_env(train=True), info_keywords=("failure_cause",)) for _ in range(args.n_envs)])
        venv.seed(args.seed)
    else:
        from bottlegym.sb3 import make_sb3_vec_env

        venv = make_sb3_vec_env(ENV_ID, n_envs=args.n_envs, seed=args.seed, num_threads=1, **env_kwargs(train=True))
        venv = VecMonitor(venv, info_keywords=("failure_cause",))
    if args.vecnorm:
        venv = VecNormalize(venv, norm_obs=True, norm_reward=False, clip_obs=10.0, gamma=args.gamma)
    return venv


def train(args: argparse.Namespace, out: Path) -> None:
    import torch
    from stable_baselines3 import SAC
    from stable_baselines3.common.callbacks import BaseCallback

    torch.set_num_threads(args.torch_threads)
    t0 = time.perf_counter()
    budget_s = args.budget_min * 60.0
    evals_csv, episodes_csv = out / "evaluations.csv", out / "episodes.csv"
    for p in (evals_csv, episodes_csv):
        if p.exists():
            p.unlink()
    held = HeldOut(args.eval_episodes)
    held_sac = HeldOut(args.eval_episodes, train=True) if TRAIN_CONTROL or RESIDUAL else held

    # References: the open-loop primitive on the same held-out episodes.
    refs: dict[str, Any] = {}
    kde = kde_optimum()
    for name, params in (("primitive_kde_optimum", kde), ("primitive_paper_optimum", PAPER_OPTIMUM)):
        t = time.perf_counter()
        eps = held.run(primitive_policy(params))
        s = summarize(eps)
        s.update(params={"x_pih_m": params[0], "phi_pih_rad": params[1], "phi_pih_deg": math.degrees(params[1])},
                 eval_s=time.perf_counter() - t, per_seed_success=[e["success"] for e in eps])
        refs[name] = s
        for e in eps:
            append_csv(episodes_csv, ["eval", "env_steps", *e.keys()], {"eval": name, "env_steps": "", **e})
        log(f"{name} {params}: {s['successes']}/{s['episodes']} = {s['success_rate']:.3f} "
            f"[{s['wilson_lo']:.3f}, {s['wilson_hi']:.3f}] causes "
            f"{ {c: s[f'n_{c}'] for c in CAUSES if s[f'n_{c}']} } ({s['eval_s']:.1f} s)")
    (out / "references.json").write_text(json.dumps(refs, indent=1))

    venv = build_train_env(args)
    model = SAC(
        "MlpPolicy",
        venv,
        learning_rate=args.lr,
        buffer_size=args.buffer_size,
        learning_starts=args.learning_starts,
        batch_size=args.batch_size,
        gamma=args.gamma,
        train_freq=1,
        gradient_steps=args.gradient_steps,
        policy_kwargs={"net_arch": args.net_arch},
        ent_coef=args.ent_coef,
        seed=args.seed,
        device="cpu",
        verbose=0,
    )
    if RESIDUAL:
        # A zero residual at the start: the untrained deterministic policy is the primitive.
        with torch.no_grad():
            model.actor.mu.weight.zero_()
            model.actor.mu.bias.zero_()
    if args.critic_warmup:
        # The critics learn first, the actor held (learning rate 0) until --critic-warmup env
        # steps: an untrained critic's gradient would move the actor away from the primitive
        # before it knows anything (residual RL's burn-in, Johannink et al. 2019).
        update_lr = model._update_learning_rate

        def held_actor(optimizers: Any) -> None:
            update_lr(optimizers)
            if model.num_timesteps < args.critic_warmup:
                for group in model.actor.optimizer.param_groups:
                    group["lr"] = 0.0

        model._update_learning_rate = held_actor
    normalize = venv.normalize_obs if args.vecnorm else (lambda o: o)
    if args.demos:
        collect_demos(model, venv, args, out)
        if args.pretrain_steps:
            pretrain(model, args.pretrain_steps)

    state: dict[str, Any] = {
        "evals": 0,
        "eval_total_s": 0.0,
        "eval_s_max": 0.0,
        "train_start": None,
        "best": None,
        "train_successes": [],
        "train_episodes": 0,
        "stopped_by_budget": False,
    }

    def train_s() -> float:
        """Wall time spent training (collecting and updating), evaluations excluded."""
        if state["train_start"] is None:
            return 0.0
        return time.perf_counter() - state["train_start"] - state["eval_total_s"]

    def evaluate_now(steps: int) -> dict[str, Any]:
        t = time.perf_counter()
        trained_s = train_s()
        eps = held_sac.run(model_policy(model, normalize))
        s = summarize(eps)
        last = state["train_successes"][-100:]
        s.update(
            eval=state["evals"],
            env_steps=steps,
            wall_s=time.perf_counter() - t0,
            train_wall_s=trained_s,
            train_episodes=state["train_episodes"],
            train_success_last100=(sum(last) / len(last)) if last else "",
            train_successes_total=sum(state["train_successes"]),
        )
        for e in eps:
            append_csv(episodes_csv, ["eval", "env_steps", *e.keys()], {"eval": state["evals"], "env_steps": steps, **e})
        s["eval_s"] = time.perf_counter() - t
        append_csv(evals_csv, EVAL_FIELDS, s)
        state["evals"] += 1
        if state["best"] is None or s["success_rate"] > state["best"]["success_rate"]:
            state["best"] = {k: s[k] for k in ("eval", "env_steps", "success_rate", "wilson_lo", "wilson_hi")}
            if args.save_model:
                model.save(out / "model_best.zip", exclude=SAVE_EXCLUDE)
                if args.vecnorm:
                    venv.save(str(out / "vecnormalize_best.pkl"))
        dt = time.perf_counter() - t
        state["eval_s_max"] = max(state["eval_s_max"], dt)
        if state["train_start"] is not None:
            state["eval_total_s"] += dt
        log(f"eval {s['eval']} @ {steps} steps: {s['successes']}/{s['episodes']} = {s['success_rate']:.3f} "
            f"[{s['wilson_lo']:.3f}, {s['wilson_hi']:.3f}], len {s['mean_length']:.1f}, ret {s['mean_return']:.1f}, "
            f"causes { {c: s[f'n_{c}'] for c in CAUSES if s[f'n_{c}']} }, train eps {state['train_episodes']} "
            f"(succ last100 {s['train_success_last100']}, total {s['train_successes_total']}), train {s['train_wall_s']:.0f} s "
            f"({steps / max(s['train_wall_s'], 1e-9):.0f} steps/s), eval {dt:.1f} s")
        return s

    class Loop(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.next_eval = args.eval_every

        def _on_step(self) -> bool:
            for info, done in zip(self.locals["infos"], self.locals["dones"]):
                if done:
                    state["train_episodes"] += 1
                    state["train_successes"].append(bool(info.get("is_success", info.get("success", False))))
            if self.num_timesteps >= self.next_eval:
                evaluate_now(self.num_timesteps)
                self.next_eval += args.eval_every
            # Stop in time for one more evaluation and the report.
            reserve = 1.3 * state["eval_s_max"] + 20.0
            if time.perf_counter() - t0 > budget_s - reserve:
                state["stopped_by_budget"] = True
                return False
            return True

    log(f"training: {args}")
    evaluate_now(0)
    state["train_start"] = time.perf_counter()
    model.learn(args.total_steps, callback=Loop(), progress_bar=False)
    steps = int(model.num_timesteps)
    train_wall = train_s()
    if int(read_rows(evals_csv)[-1]["env_steps"]) != steps:
        evaluate_now(steps)
    if args.save_model:
        model.save(out / "model_final.zip", exclude=SAVE_EXCLUDE)
        if args.vecnorm:
            venv.save(str(out / "vecnormalize_final.pkl"))
    meta = {
        "command": " ".join([Path(sys.executable).name, *sys.argv]),
        "args": {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()},
        "env_id": ENV_ID,
        "env_kwargs": ENV_KWARGS,
        "residual": ({"scale": RESIDUAL["scale"], "params": list(RESIDUAL["params"])} if RESIDUAL else None),
        "preset": "paper (the default)",
        "held_out_seeds": f"{HELD_OUT_BASE} .. {HELD_OUT_BASE + args.eval_episodes - 1}",
        "training_seeds": f"reset(seed={args.seed}) of the training env: sub-env i base seed {args.seed}+i, "
        "episodes derive_seed(base, k)",
        "held_out_disjoint_from_training": seeds_disjoint(held.episode_seeds, args, state["train_episodes"]),
        "total_wall_s": time.perf_counter() - t0,
        "train_wall_s": train_wall,
        "env_steps": steps,
        "train_episodes": state["train_episodes"],
        "stopped_by_budget": state["stopped_by_budget"],
        "machine": machine(),
    }
    (out / "run.json").write_text(json.dumps(meta, indent=1))
    report(out)


def seeds_disjoint(held_episode_seeds: list[int], args: argparse.Namespace, train_episodes: int) -> dict[str, Any]:
    """Checks that no training episode seed is a held-out episode seed (the episode seeds the
    environment derives; checks ``derive_seed`` against the environment's own ``info["seed"]``)."""
    held = set(held_episode_seeds)
    ok_formula = derive_seed(HELD_OUT_BASE, 0) == held_episode_seeds[0]
    per_env = train_episodes // max(1, args.n_envs) + 2
    train = {derive_seed(args.seed + i, k) for i in range(args.n_envs) for k in range(per_env)}
    return {
        "derive_seed_matches_env": ok_formula,
        "training_episode_seeds_checked": len(train),
        "overlap": len(train & held),
    }


def machine() -> dict[str, Any]:
    import stable_baselines3
    import torch

    try:
        rev = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
        dirty = bool(subprocess.run(["git", "-C", str(REPO), "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True).stdout.strip())
    except OSError:
        rev, dirty = "?", None
    return {
        "nproc": os.cpu_count(),
        "load_avg": os.getloadavg(),
        "cores_used": CORES_NOTE,
        "python": platform.python_version(),
        "bottlegym": getattr(bottlegym, "__version__", "?"),
        "bottlegym_build": BUILD_AT_START,
        "stable_baselines3": stable_baselines3.__version__,
        "torch": torch.__version__,
        "gymnasium": gym.__version__,
        "numpy": np.__version__,
        "git": f"{rev}{' + uncommitted changes' if dirty else ''}",
        "date": time.strftime("%Y-%m-%d %H:%M"),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=REPO / "benchmarks/results/control/sac_peg_in_hole")
    parser.add_argument("--budget-min", type=float, default=70.0, help="wall-clock budget of the whole run")
    parser.add_argument("--total-steps", type=int, default=5_000_000, help="env steps cap (the budget usually ends it)")
    parser.add_argument("--eval-every", type=int, default=20_000, help="env steps between held-out evaluations")
    parser.add_argument("--eval-episodes", type=int, default=200)
    parser.add_argument("--n-envs", type=int, default=4, help="training environments stepped together")
    parser.add_argument("--vec", choices=["native", "dummy"], default="native",
                        help="the native vector env through bottlegym.sb3, or SB3's DummyVecEnv of single envs")
    parser.add_argument("--gradient-steps", type=int, default=1, help="per vector step (n-envs transitions)")
    parser.add_argument("--learning-starts", type=int, default=2000)
    parser.add_argument("--batch-size", type=int, default=256)
    parser.add_argument("--buffer-size", type=int, default=1_000_000)
    parser.add_argument("--lr", type=float, default=3e-4)
    parser.add_argument("--gamma", type=float, default=0.99)
    parser.add_argument("--net-arch", type=int, nargs="+", default=[256, 256])
    parser.add_argument("--no-vecnorm", dest="vecnorm", action="store_false", help="no VecNormalize of observations")
    parser.add_argument("--no-save-model", dest="save_model", action="store_false")
    parser.add_argument("--distance-scale-m", type=float, default=None,
                        help="control.dense.distance_scale_m of the training and evaluation envs "
                        "(default: the environment's, 1 cm)")
    parser.add_argument("--ent-coef", default="auto", help="SAC's ent_coef: 'auto', 'auto_0.1' (learned, from 0.1) or a number")
    parser.add_argument("--demos", type=int, default=0, help="scripted episodes put into the replay buffer first")
    parser.add_argument("--demo-policy", choices=["primitive", "spiral", "both"], default="both",
                        help="who plays the demonstrations: the primitive at the KDE optimum, the spiral search, or both in turn")
    parser.add_argument("--pretrain-steps", type=int, default=0, help="SAC updates on the demonstrations before training")
    parser.add_argument("--max-step-m", type=float, default=None, help="control.max_step_m of SAC's envs (default 0.02)")
    parser.add_argument("--max-step-deg", type=float, default=None, help="control.max_step_deg of SAC's envs (default 6)")
    parser.add_argument("--residual", type=float, default=None, metavar="SCALE",
                        help="residual RL: SAC's action times SCALE is added to the primitive's at the KDE optimum")
    parser.add_argument("--critic-warmup", type=int, default=0, metavar="STEPS",
                        help="env steps during which only the critics (and the entropy coefficient) learn")
    parser.add_argument("--torch-threads", type=int, default=1)
    parser.add_argument("--cores-note", default=None, help="what the run had of the machine, for the record")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--smoke", action="store_true", help="~2 min: budget 2 min, evaluations every 2,000 steps")
    parser.add_argument("--report-only", action="store_true", help="only redo the plot and summary of --out")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    if args.report_only:
        report(args.out)
        return
    if args.distance_scale_m is not None:
        ENV_KWARGS["config"] = {"control": {"dense": {"distance_scale_m": args.distance_scale_m}}}
    if args.max_step_m is not None:
        TRAIN_CONTROL["max_step_m"] = args.max_step_m
    if args.max_step_deg is not None:
        TRAIN_CONTROL["max_step_deg"] = args.max_step_deg
    if args.residual is not None:
        if args.demos:
            parser.error("--residual and --demos: the demonstrations are the primitive's own actions, not residuals")
        RESIDUAL.update(params=kde_optimum(), scale=args.residual)
    global CORES_NOTE
    CORES_NOTE = args.cores_note or f"torch.set_num_threads({args.torch_threads}), OMP/MKL/RAYON_NUM_THREADS=1"
    if args.ent_coef not in ("auto",) and not args.ent_coef.startswith("auto_"):
        args.ent_coef = float(args.ent_coef)
    if args.smoke:
        args.budget_min, args.eval_every, args.learning_starts = 2.0, 2000, 500
    train(args, args.out)


if __name__ == "__main__":
    main()
