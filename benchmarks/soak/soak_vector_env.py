#!/usr/bin/env python3
"""Soak test of the native vector environments: many steps, resident memory must stay flat.

Issue #8 ("Reliability"). The point is leaks in the Python bindings and the vector environment
(numpy arrays and info dicts handed to Python, autoreset masks, rebuilt native environments,
exceptions raised from Rust), not the physics. The loop therefore mixes into plain stepping:

* autoresets: the default ``NEXT_STEP`` mode resets every sub-environment on the call after its
  (one-step) episode ended, and a second vector env in ``SAME_STEP`` mode returns
  ``final_obs``/``final_info`` on every call;
* explicit resets: ``reset(seed=...)``, ``reset()`` continuing the seed, ``reset_mask`` resets and
  every so often a reset whose ``options`` change the noise model (it rebuilds every native
  sub-environment);
* error paths, each caught and checked: NaN / out-of-range actions (``InvalidAction``), a wrong
  batch size, an integer action array (``InvalidActionType``), a bad seed and an invalid
  configuration override (``ConfigError``).

**What a step counts.** As usual for vector environments (stable-baselines3, gymnasium's
``total_timesteps``), one ``step()`` call of a vector env with N sub-environments counts N
environment steps, whatever each sub-environment did in it (simulated its one-step episode, or,
in ``NEXT_STEP`` mode, was reset and ignored its action). ``--steps`` is that count, summed over
both vector envs; the JSON also reports the episodes actually simulated.

**Memory.** The resident set size is read from ``/proc/self/statm`` (no dependency), after a
warm-up (``--warmup-fraction`` of the steps, 25 %: allocator pools, numpy caches and rayon's
threads reach their steady state; the rebuilds of all sub-environments mixed into the run raise
the allocator's high-water mark by about 1 MiB once, within the first 20 % of 10**6 steps, and the
RSS is flat after that, see benchmarks/results/soak/) and then at ``--samples`` evenly spaced points. The run passes when the
RSS at the end exceeds the RSS after the warm-up by less than ``--max-growth-pct`` (1 %), and the
largest sample by less than twice that (a leak that a late ``gc``/allocator trim hides would still
show there).

**Speed.** Every step of a sub-environment is a whole simulated episode: with the default physics
about 150 (Peg-in-Hole) or 80 (Pick-Up) env steps/s on 2 loaded cores, so 10**6 steps would take
2-3.5 hours. ``--fast`` overrides the configuration to make episodes cheap (``FAST_OVERRIDE``:
50 ms time steps, one substep, the fastest accepted motions, no settling), which keeps every
binding path but not the physics' cost.

Usage::

    python benchmarks/soak/soak_vector_env.py --steps 20000            # measure the rate
    nice -n 19 python benchmarks/soak/soak_vector_env.py --fast        # the 10**6-step soak
    python benchmarks/soak/soak_vector_env.py --steps 2000 --fast --out /tmp/soak   # tiny mode

Writes ``soak_<env>.json`` and ``soak_<env>.md`` into ``--out`` (default
``benchmarks/results/soak``) and exits 1 when the memory check fails (2 on any other failure).
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode

import bottlegym

#: The ``--fast`` configuration override: the largest accepted time step with one substep, the
#: fastest accepted motions and no settling. Every episode still builds, steps and evaluates its
#: rapier world (2-60 physics steps instead of 216-444), so every binding path runs; only the
#: physics gets cheaper (about 60x). The values are inside the ranges the environments accept
#: (``scene.physics.dt_s`` <= 0.05, ``motion.speed_m_per_s`` <= 5,
#: ``motion.angular_speed_deg_per_s`` <= 1000).
FAST_OVERRIDE: dict[str, Any] = {
    "scene": {"physics": {"dt_s": 0.05, "substeps": 1}},
    "motion": {
        "speed_m_per_s": 5.0,
        "angular_speed_deg_per_s": 1000.0,
        "min_phase_s": 0.0,
        "settle_s": 0.0,
    },
}

#: ``--env`` choices and their gymnasium ids.
ENVS = {"PegInHole": "bottlegym/PegInHole-v0", "PickUp": "bottlegym/PickUp-v0"}

_PAGE_SIZE = os.sysconf("SC_PAGE_SIZE")


def rss_bytes() -> int:
    """The resident set size of this process in bytes, from ``/proc/self/statm``."""
    with open("/proc/self/statm", encoding="ascii") as statm:
        return int(statm.read().split()[1]) * _PAGE_SIZE


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """The command line (see the module docstring)."""
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--steps", type=int, default=1_000_000,
                        help="env steps in all (a vector step() of N sub-envs counts N)")
    parser.add_argument("--num-envs", type=int, default=8, help="sub-environments per vector env")
    parser.add_argument("--env", choices=sorted(ENVS), default="PegInHole")
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "results" / "soak",
                        help="directory for soak_<env>.json and soak_<env>.md")
    parser.add_argument("--fast", action="store_true",
                        help="cheap episodes through FAST_OVERRIDE (the soak is about leaks, not physics)")
    parser.add_argument("--num-threads", type=int, default=None,
                        help="threads per vector env (default: one per core)")
    parser.add_argument("--warmup-fraction", type=float, default=0.25,
                        help="fraction of --steps before the baseline RSS is taken")
    parser.add_argument("--samples", type=int, default=20, help="RSS samples after the warm-up")
    parser.add_argument("--max-growth-pct", type=float, default=1.0,
                        help="largest accepted RSS growth after the warm-up, in percent")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    if args.steps < 1 or args.num_envs < 1 or args.samples < 1:
        parser.error("--steps, --num-envs and --samples must be positive")
    if not 0.0 < args.warmup_fraction < 1.0:
        parser.error("--warmup-fraction must be in (0, 1)")
    return args


class Soak:
    """The soak loop's state: two vector envs, counters, and the RSS samples."""

    def __init__(self, args: argparse.Namespace) -> None:
        self.args = args
        env_id = ENVS[args.env]
        config = FAST_OVERRIDE if args.fast else None
        kwargs: dict[str, Any] = {"num_envs": args.num_envs, "config": config,
                                  "num_threads": args.num_threads}
        self.next_step = gym.make_vec(env_id, autoreset_mode=AutoresetMode.NEXT_STEP, **kwargs)
        self.same_step = gym.make_vec(env_id, autoreset_mode=AutoresetMode.SAME_STEP, **kwargs)
        self.rng = np.random.default_rng(args.seed)
        self.act_dim = self.next_step.single_action_space.shape[0]
        self.steps = 0
        self.calls = 0
        self.episodes = 0
        self.counts = {"invalid_action": 0, "invalid_action_type": 0, "config_error": 0,
                       "explicit_resets": 0, "mask_resets": 0, "rebuilds": 0}
        self.next_step.reset(seed=args.seed)
        self.same_step.reset(seed=args.seed + 1)

    def actions(self) -> np.ndarray:
        """A batch of valid normalized actions."""
        return self.rng.uniform(-1.0, 1.0, (self.args.num_envs, self.act_dim)).astype(np.float32)

    def check(self, out: tuple[Any, ...]) -> None:
        """Fails loudly on a non-finite observation or reward (a soak must not hide those)."""
        obs, rewards = out[0], out[1]
        if not (np.isfinite(obs).all() and np.isfinite(rewards).all()):
            raise AssertionError(f"non-finite observation or reward at step {self.steps}")

    def expect(self, exc: type[BaseException], key: str, call: Any, *args: Any, **kwargs: Any) -> None:
        """Runs an error path: ``call`` must raise ``exc``; counted under ``key``."""
        try:
            call(*args, **kwargs)
        except exc:
            self.counts[key] += 1
        else:
            raise AssertionError(f"{key}: {call} did not raise {exc.__name__}")

    def one_round(self) -> None:
        """One call of the loop: a step of one vector env, plus now and then a reset or an error."""
        n = self.args.num_envs
        i = self.calls
        self.calls += 1
        env = self.next_step if i % 2 == 0 else self.same_step
        out = env.step(self.actions())
        self.check(out)
        self.steps += n
        # Episodes are one step long; in NEXT_STEP mode the sub-environments reset by a call
        # report neither terminated nor truncated, so this counts simulated episodes only.
        self.episodes += int(np.logical_or(out[2], out[3]).sum())
        if env is self.same_step and "final_obs" not in out[4]:
            raise AssertionError("SAME_STEP autoreset returned no final_obs")
        # Error paths: nothing is stepped, the env stays usable. Roughly one call in 8 has one.
        k = i % 64
        if k == 3:
            bad = self.actions()
            bad[self.rng.integers(n), self.rng.integers(self.act_dim)] = np.nan
            self.expect(bottlegym.InvalidAction, "invalid_action", self.same_step.step, bad)
        elif k == 11:
            self.expect(bottlegym.InvalidAction, "invalid_action", self.same_step.step,
                        np.full((n, self.act_dim), np.inf, np.float32))
        elif k == 19:
            self.expect(bottlegym.InvalidAction, "invalid_action", self.next_step.step,
                        np.zeros((n + 1, self.act_dim), np.float32))
        elif k == 27:
            self.expect(bottlegym.InvalidActionType, "invalid_action_type", self.next_step.step,
                        np.zeros((n, self.act_dim), np.int64))
        elif k == 35:
            self.expect(bottlegym.ConfigError, "config_error", self.same_step.reset, seed=-1)
        elif k == 43:
            self.expect(bottlegym.ConfigError, "config_error", self.same_step.reset,
                        options={"config": {"scene": {"bottle": {"mass_kg": -1.0}}}})
        elif k == 51:
            self.next_step.reset(seed=int(self.rng.integers(2**63)))
            self.counts["explicit_resets"] += 1
        elif k == 59:
            mask = self.rng.random(n) < 0.5
            self.same_step.reset(options={"reset_mask": mask})
            self.counts["mask_resets"] += 1
        if i % 1024 == 1023:
            # Rebuilds every native sub-environment (a changed configuration layer), and back.
            # On the NEXT_STEP env, so that the SAME_STEP env's reset_mask resets keep running
            # on the constructor's configuration.
            model = "none" if (i // 1024) % 2 == 0 else "paper"
            self.next_step.reset(options={"noise_model": model})
            self.counts["rebuilds"] += 1


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Runs the soak and returns its result (also what goes into the JSON)."""
    soak = Soak(args)
    warmup_steps = max(args.num_envs, int(args.steps * args.warmup_fraction))
    interval = max(args.num_envs, (args.steps - warmup_steps) // args.samples)
    start = time.perf_counter()
    rss_start = rss_bytes()
    while soak.steps < warmup_steps:
        soak.one_round()
    gc.collect()
    rss_warm = rss_bytes()
    warm_time = time.perf_counter() - start
    samples = [{"steps": soak.steps, "seconds": round(warm_time, 3), "rss_bytes": rss_warm}]
    next_sample = soak.steps + interval
    while soak.steps < args.steps:
        soak.one_round()
        if soak.steps >= next_sample or soak.steps >= args.steps:
            gc.collect()
            samples.append({"steps": soak.steps,
                            "seconds": round(time.perf_counter() - start, 3),
                            "rss_bytes": rss_bytes()})
            next_sample += interval
    wall = time.perf_counter() - start
    rss_end = samples[-1]["rss_bytes"]
    rss_max = max(s["rss_bytes"] for s in samples)
    growth_pct = 100.0 * (rss_end - rss_warm) / rss_warm
    max_growth_pct = 100.0 * (rss_max - rss_warm) / rss_warm
    passed = growth_pct < args.max_growth_pct and max_growth_pct < 2 * args.max_growth_pct
    # Informational, not part of the verdict: a leak grows linearly with the steps, allocator
    # high-water marks (one-off jumps, e.g. at the first native rebuilds) do not. The least-
    # squares slope over the samples after the warm-up and the growth over their second half
    # tell the two apart.
    xs = np.array([s["steps"] for s in samples], np.float64)
    ys = np.array([s["rss_bytes"] for s in samples], np.float64)
    slope = float(np.polyfit(xs, ys, 1)[0]) if len(samples) >= 3 else 0.0
    mid = samples[len(samples) // 2]["rss_bytes"]
    second_half_pct = 100.0 * (rss_end - mid) / mid
    return {
        "env": args.env,
        "command": " ".join([os.path.basename(sys.executable), *sys.argv]),
        "steps": soak.steps,
        "step_definition": "one vector step() call with N sub-environments counts N env steps",
        "vector_step_calls": soak.calls,
        "episodes_simulated": soak.episodes,
        "num_envs": args.num_envs,
        "num_threads": soak.next_step.num_threads,
        "fast": args.fast,
        "config_override": FAST_OVERRIDE if args.fast else None,
        "error_paths": soak.counts,
        "wall_seconds": round(wall, 2),
        "env_steps_per_second": round(soak.steps / wall, 1),
        "warmup_steps": warmup_steps,
        "rss_start_bytes": rss_start,
        "rss_warmup_bytes": rss_warm,
        "rss_end_bytes": rss_end,
        "rss_max_bytes": rss_max,
        "rss_growth_pct": round(growth_pct, 4),
        "rss_max_growth_pct": round(max_growth_pct, 4),
        "max_growth_pct_allowed": args.max_growth_pct,
        "passed": passed,
        "rss_slope_bytes_per_million_steps": round(slope * 1e6, 1),
        "rss_growth_second_half_pct": round(second_half_pct, 4),
        "samples": samples,
        "bottlegym_version": bottlegym.__version__,
        "python": platform.python_version(),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "nice": os.nice(0),
        "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }


def markdown(result: dict[str, Any]) -> str:
    """A short human-readable report of ``result``."""
    mib = 1024 * 1024
    lines = [
        f"# Soak: {result['env']} vector env — {'PASS' if result['passed'] else 'FAIL'}",
        "",
        f"`{result['command']}`",
        "",
        "| | |",
        "|---|---|",
        f"| env steps | {result['steps']:,} ({result['step_definition']}) |",
        f"| vector step() calls / episodes simulated | {result['vector_step_calls']:,} / {result['episodes_simulated']:,} |",
        f"| sub-envs × threads | {result['num_envs']} × {result['num_threads']} |",
        f"| fast override | {json.dumps(result['config_override']) if result['fast'] else 'no (default physics)'} |",
        f"| error paths caught | {', '.join(f'{k} {v}' for k, v in result['error_paths'].items())} |",
        f"| wall time | {result['wall_seconds']:.1f} s ({result['env_steps_per_second']:,.0f} env steps/s, nice {result['nice']}) |",
        f"| RSS at start / after warm-up ({result['warmup_steps']:,} steps) | {result['rss_start_bytes'] / mib:.1f} / {result['rss_warmup_bytes'] / mib:.1f} MiB |",
        f"| RSS at end / max | {result['rss_end_bytes'] / mib:.1f} / {result['rss_max_bytes'] / mib:.1f} MiB |",
        f"| growth after warm-up (end / max) | {result['rss_growth_pct']:+.3f} % / {result['rss_max_growth_pct']:+.3f} % (limit {result['max_growth_pct_allowed']} %) |",
        f"| trend (informational): slope / growth over the second half | {result['rss_slope_bytes_per_million_steps'] / mib:+.2f} MiB per 10^6 steps / {result['rss_growth_second_half_pct']:+.3f} % |",
        f"| bottlegym / Python / machine | {result['bottlegym_version']} / {result['python']} / {result['machine']} |",
        f"| finished | {result['finished']} |",
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Runs the soak, writes the JSON and markdown results; 0 on pass, 1 on a memory failure."""
    args = parse_args(argv)
    result = run(args)
    args.out.mkdir(parents=True, exist_ok=True)
    stem = args.out / f"soak_{args.env}"
    stem.with_suffix(".json").write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    stem.with_suffix(".md").write_text(markdown(result), encoding="utf-8")
    print(markdown(result))
    return 0 if result["passed"] else 1


if __name__ == "__main__":
    try:
        sys.exit(main())
    except Exception as err:  # noqa: BLE001 (any other failure is a failed soak, exit code 2)
        print(f"soak failed: {type(err).__name__}: {err}", file=sys.stderr)
        raise SystemExit(2) from err
