"""Control steps per second on one core: bottlegym's closed-loop Peg-in-Hole against its MuJoCo
peer driving the same control loop (``control_peer.py``), in one process (issue #16).

    python3 benchmarks/peers/control_speed.py [--quick] [--rounds R] [--steps-per-round N]
        [--policies zero,random,descend] [--seed S] [--out DIR] [--cpu N]

Both sides run the ``v0`` scene without perception noise: bottlegym through
``gymnasium.make("bottlegym/PegInHoleControl-v0", preset="v0", noise_model="none")``, the peer
built from ``bottlegym.PegInHoleEnv(preset="v0", noise_model="none").config_toml``. Each policy
is driven for ``--rounds`` rounds of ``--steps-per-round`` control steps on each side (20 Hz,
12 physics steps of 1/240 s each); the two sides alternate round by round (which one goes first
alternates too) on one pinned core with every thread pool at one thread, as ``compare.py`` does,
so load from other processes falls on both alike. Ended episodes (protective stop, time limit,
divergence) are reset inside the timed loop, on both sides. Policies, the same action sequence on
both sides:

* ``zero``: the zero action (the gripper holds still; contact-free);
* ``random``: uniform in [-1, 1]⁶, float32, from ``numpy.random.default_rng(--seed)``;
* ``descend``: ``dz = -0.5`` every step (5 mm per step down the hole axis: into the hole, onto
  the crate's floor after 34 steps, then pushing on it for the rest of the 10 s).

Reported per policy: control steps per second of each side, their ratio, MuJoCo's share of time
inside ``mj_step``, episodes and how they ended. Writes ``mujoco_control_speed.json`` and
``.md`` (``mujoco_control_speed_quick.*`` with ``--quick``) into ``--out`` (default
``benchmarks/results/control/``). While ``bottlegym/PegInHoleControl-v0`` is not registered,
only the MuJoCo side is measured, and the results say so.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "RAYON_NUM_THREADS", "NUMEXPR_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import datetime  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

try:
    import tomllib  # noqa: E402
except ImportError:  # Python < 3.11
    import tomli as tomllib  # type: ignore[no-redef]  # noqa: E402

import bottlegym  # noqa: E402
import gymnasium as gym  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from control_peer import PegInHoleControlPeer  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_OUT = ROOT / "benchmarks" / "results" / "control"
ENV_ID = "bottlegym/PegInHoleControl-v0"
ENV_KWARGS: dict[str, Any] = {"preset": "v0", "noise_model": "none"}
#: The control env with the peer's action scale (1 cm and 2° per step; bottlegym's default is
#: 2 cm and 6°), so that both sides move the same way.
CONTROL_KWARGS: dict[str, Any] = {**ENV_KWARGS, "config": {"control": {"max_step_m": 0.01, "max_step_deg": 2.0}}}
POLICIES = ("zero", "random", "descend")
WARMUP_STEPS = 5
#: A control step counts as "in contact" above this bottle-crate force (the peer's info).
CONTACT_N = 0.5

Policy = Callable[[int], np.ndarray]


def make_policy(name: str, steps: int, seed: int) -> Policy:
    """The action of control step ``i`` (counted over the whole run, across episodes)."""
    if name == "zero":
        zero = np.zeros(6, dtype=np.float32)
        return lambda i: zero
    if name == "descend":
        down = np.array([0.0, 0.0, -0.5, 0.0, 0.0, 0.0], dtype=np.float32)
        return lambda i: down
    if name == "random":
        actions = np.random.default_rng(seed).uniform(-1.0, 1.0, size=(steps, 6)).astype(np.float32)
        return lambda i: actions[i]
    raise ValueError(f"unknown policy {name!r}; choose from {', '.join(POLICIES)}")


class Runner:
    """One side: an env with gymnasium's reset/step, driven by a policy over a stream of
    episodes, timed chunk by chunk."""

    def __init__(self, env: Any, policy: Policy, seed: int, force_key: str | None = None) -> None:
        self.env, self.policy, self.seed, self.force_key = env, policy, seed, force_key
        self.clear()

    def clear(self) -> None:
        self.i = 0
        self.time_s = 0.0
        self.episodes = self.terminated = self.truncated = 0
        self.contact_steps = 0
        self.max_force_n = 0.0
        self.in_episode = False
        self.info_keys: list[str] = []

    def run(self, n: int) -> None:
        env, policy, key = self.env, self.policy, self.force_key
        t0 = time.perf_counter()
        for _ in range(n):
            if not self.in_episode:
                env.reset(seed=self.seed if self.episodes == 0 else None)
                self.episodes += 1
                self.in_episode = True
            _, _, terminated, truncated, info = env.step(policy(self.i))
            self.i += 1
            if key is not None:
                f = info[key]
                self.contact_steps += f > CONTACT_N
                self.max_force_n = max(self.max_force_n, f)
            if terminated or truncated:
                self.terminated += bool(terminated)
                self.truncated += bool(truncated and not terminated)
                self.in_episode = False
        self.time_s += time.perf_counter() - t0
        if not self.info_keys:
            self.info_keys = sorted(info)

    def summary(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "control_steps": self.i,
            "time_s": self.time_s,
            "steps_per_s": self.i / self.time_s,
            "episodes_started": self.episodes,
            "episodes_terminated": self.terminated,
            "episodes_truncated": self.truncated,
            "info_keys": self.info_keys,
        }
        if self.force_key is not None:
            out["contact_step_share"] = self.contact_steps / self.i
            out["max_force_n"] = self.max_force_n
        return out


def bottlegym_env() -> tuple[Any | None, str]:
    """``gymnasium.make(ENV_ID, ...)`` when bottlegym registers it, else ``None`` and why."""
    if ENV_ID not in gym.registry:
        return None, f"{ENV_ID} is not registered by bottlegym {bottlegym.__version__} (installed at {Path(bottlegym.__file__).parent})"
    env = gym.make(ENV_ID, **CONTROL_KWARGS)
    space = env.action_space
    if not (isinstance(space, gym.spaces.Box) and space.shape == (6,) and np.all(space.low == -1.0) and np.all(space.high == 1.0)):
        raise SystemExit(f"{ENV_ID}'s action space is {space}, not the peer's Box(-1, 1, (6,)): the loops differ")
    return env, "measured"


def scene_check(env: Any, peer_cfg: dict[str, Any]) -> bool | None:
    """Whether the control env's scene (its ``config_toml``, when it has one) is the peer's."""
    text = getattr(env.unwrapped, "config_toml", None) if env is not None else None
    if not isinstance(text, str):
        return None
    return bool(tomllib.loads(text).get("scene") == peer_cfg["scene"])


def run_policy(name: str, peer: PegInHoleControlPeer, env: Any | None, rounds: int, per_round: int, seed: int) -> dict[str, Any]:
    total = rounds * per_round + WARMUP_STEPS
    mj = Runner(peer, make_policy(name, total, seed), seed, force_key="force_n")
    bg = Runner(env, make_policy(name, total, seed), seed) if env is not None else None
    sides = [s for s in (mj, bg) if s is not None]
    for s in sides:
        s.run(WARMUP_STEPS)
        s.clear()
    physics0 = peer.physics_s
    for r in range(rounds):
        for s in sides if r % 2 == 0 else sides[::-1]:
            s.run(per_round)
    m = mj.summary()
    physics = peer.physics_s - physics0
    m["mj_step_share"] = physics / mj.time_s
    m["steps_per_s_mj_step_only"] = mj.i / physics
    out: dict[str, Any] = {"policy": name, "mujoco": m, "bottlegym": None, "ratio_bottlegym_over_mujoco": None}
    if bg is not None:
        out["bottlegym"] = bg.summary()
        out["ratio_bottlegym_over_mujoco"] = out["bottlegym"]["steps_per_s"] / m["steps_per_s"]
    return out


def markdown(res: dict[str, Any]) -> str:
    lo = res["loop"]
    measured = res["bottlegym_status"] == "measured"
    lines = [
        "# Closed-loop Peg-in-Hole: bottlegym vs its MuJoCo peer, control steps per second per core",
        "",
        f"Command: `{res['command']}`  ",
        (
            f"Machine: {res['machine']}; date {res['date']}; one pinned core (CPU {res['cpu']}), every thread pool at 1 thread; "
            f"load average {res['loadavg_start'][0]:.2f} at the start, {res['loadavg_end'][0]:.2f} at the end.  "
        ),
        (
            f"Versions: bottlegym {res['versions']['bottlegym']}, mujoco {res['versions']['mujoco']}, gymnasium {res['versions']['gymnasium']}, "
            f"numpy {res['versions']['numpy']}, Python {res['versions']['python']}."
        ),
        "",
        (
            f"The loop: preset `v0`, no perception noise; {lo['control_hz']:g} Hz control, {lo['physics_steps_per_control']} physics steps of "
            f"{lo['dt_s']:.6g} s x {lo['substeps']} substeps per control step; action `[dx, dy, dz, rx, ry, rz]` in [-1, 1] in the TCP frame, "
            f"{lo['max_translation_m']:g} m and {lo['max_rotation_deg']:g}° per control step; protective stop above {lo['protective_stop_n']:g} N; "
            f"time limit {lo['time_limit_s']:g} s. {res['rounds']} rounds of {res['steps_per_round']} control steps per side and policy, "
            "the sides alternating round by round; resets inside the timed loop."
        ),
        "",
    ]
    if not measured:
        lines += [f"**bottlegym side not measured**: {res['bottlegym_status']}. Only the MuJoCo side is reported.", ""]
    elif res["scene_matches_peer"] is False:
        lines += ["**Warning**: the control env's `[scene]` differs from the peer's (`v0` one-step env's).", ""]
    lines += [
        "| policy | control steps per side | bottlegym steps/s | MuJoCo steps/s | ratio bottlegym / MuJoCo | MuJoCo time in `mj_step` | MuJoCo steps/s, `mj_step` only | MuJoCo steps in contact | episodes bottlegym / MuJoCo (stopped, truncated) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for p in res["policies"]:
        m, b = p["mujoco"], p["bottlegym"]
        eps_m = f"{m['episodes_started']} ({m['episodes_terminated']}, {m['episodes_truncated']})"
        eps_b = f"{b['episodes_started']} ({b['episodes_terminated']}, {b['episodes_truncated']})" if b else "-"
        bg = f"{b['steps_per_s']:.1f}" if b else "not measured"
        ratio = f"**{p['ratio_bottlegym_over_mujoco']:.2f}**" if b else "-"
        lines.append(
            f"| {p['policy']} | {m['control_steps']} | {bg} | {m['steps_per_s']:.1f} | {ratio} | {100 * m['mj_step_share']:.0f} % | "
            f"{m['steps_per_s_mj_step_only']:.1f} | {100 * m['contact_step_share']:.0f} % | {eps_b} / {eps_m} |"
        )
    if measured:
        worst = min(p["ratio_bottlegym_over_mujoco"] for p in res["policies"])
        lines += ["", f"Smallest ratio {worst:.2f} (target: at least 3): {'met' if worst >= 3.0 else 'not met'}."]
    lines.append("")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="2 rounds of 50 control steps instead of the defaults")
    ap.add_argument("--rounds", type=int, default=None, help="rounds per policy (default 10; quick 2)")
    ap.add_argument("--steps-per-round", type=int, default=None, help="control steps per side and round (default 200, one episode; quick 50)")
    ap.add_argument("--policies", default=",".join(POLICIES), help="comma-separated, from: " + ", ".join(POLICIES))
    ap.add_argument("--seed", type=int, default=0, help="seed of the random policy and of the first reset")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT, help="directory for the JSON and markdown results")
    ap.add_argument("--cpu", type=int, default=None, help="the core to pin to (default: the last allowed one)")
    ap.add_argument("--machine", default="2-core shared build machine")
    ap.add_argument("--date", default=datetime.date.today().isoformat())
    args = ap.parse_args()
    rounds = args.rounds if args.rounds is not None else (2 if args.quick else 10)
    per_round = args.steps_per_round if args.steps_per_round is not None else (50 if args.quick else 200)
    policies = [p for p in args.policies.split(",") if p]
    for p in policies:
        make_policy(p, 1, 0)  # unknown names fail before anything runs
    if rounds < 1 or per_round < 1:
        raise SystemExit("--rounds and --steps-per-round must be positive")

    allowed = sorted(os.sched_getaffinity(0))
    cpu = args.cpu if args.cpu is not None else allowed[-1]
    os.sched_setaffinity(0, {cpu})

    peer = PegInHoleControlPeer.from_toml(bottlegym.PegInHoleEnv(**ENV_KWARGS).config_toml)
    env, status = bottlegym_env()
    res: dict[str, Any] = {
        "command": " ".join(["python3", "benchmarks/peers/control_speed.py", *sys.argv[1:]]),
        "machine": args.machine,
        "date": args.date,
        "cpu": cpu,
        "loadavg_start": list(os.getloadavg()),
        "versions": {
            "bottlegym": bottlegym.__version__,
            "mujoco": mujoco.__version__,
            "gymnasium": gym.__version__,
            "numpy": np.__version__,
            "python": platform.python_version(),
        },
        "env_id": ENV_ID,
        "env_kwargs": ENV_KWARGS,
        "bottlegym_status": status,
        "scene_matches_peer": scene_check(env, peer.cfg),
        "loop": {
            "control_hz": 1.0 / (peer.physics_steps_per_control * peer.dt),
            "physics_steps_per_control": peer.physics_steps_per_control,
            "dt_s": peer.dt,
            "substeps": peer.substeps,
            "max_translation_m": peer.max_translation_m,
            "max_rotation_deg": math.degrees(peer.max_rotation_rad),
            "protective_stop_n": peer.protective_stop_n,
            "time_limit_s": peer.max_control_steps * peer.physics_steps_per_control * peer.dt,
        },
        "rounds": rounds,
        "steps_per_round": per_round,
        "seed": args.seed,
        "policies": [],
    }
    if env is None:
        print(f"bottlegym side not measured: {status}; MuJoCo side only", flush=True)
    elif res["scene_matches_peer"] is False:
        print(f"warning: {ENV_ID}'s [scene] differs from the peer's (the v0 one-step env's)", flush=True)
    t0 = time.perf_counter()
    print(f"{'policy':<8} {'bottlegym steps/s':>18} {'MuJoCo steps/s':>15} {'ratio':>7} {'mj_step share':>14}", flush=True)
    for name in policies:
        p = run_policy(name, peer, env, rounds, per_round, args.seed)
        res["policies"].append(p)
        m, b = p["mujoco"], p["bottlegym"]
        bg = f"{b['steps_per_s']:.1f}" if b else "not measured"
        ratio = f"{p['ratio_bottlegym_over_mujoco']:.2f}" if b else "-"
        print(f"{name:<8} {bg:>18} {m['steps_per_s']:>15.1f} {ratio:>7} {100 * m['mj_step_share']:>13.0f}%", flush=True)
    res["wall_time_s"] = time.perf_counter() - t0
    res["loadavg_end"] = list(os.getloadavg())
    args.out.mkdir(parents=True, exist_ok=True)
    stem = "mujoco_control_speed_quick" if args.quick else "mujoco_control_speed"
    (args.out / f"{stem}.json").write_text(json.dumps(res, indent=1) + "\n")
    (args.out / f"{stem}.md").write_text(markdown(res))
    print(f"wrote {args.out / (stem + '.json')} and {args.out / (stem + '.md')} ({res['wall_time_s']:.0f} s)")


if __name__ == "__main__":
    main()
