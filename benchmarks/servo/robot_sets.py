"""The robot's parameter sets (§4.2, §4.4) under the paper's noise and under the visual servo.

Runs ``bottlegym reproduce --preset robot`` twice, the same seed and scale: once with the
preset's noise (the paper's σ of §3.3 as the error at the action's start) and once with
``noise.model = "servo"`` for both actions (the frames as the servo's last marker readings
leave them, ``bottlegym_env::servo``), and sets each set's simulated success beside the real
robot's.

    python3 benchmarks/servo/robot_sets.py --out benchmarks/results/servo

``--bin`` names the ``bottlegym`` binary (default ``target/release/bottlegym``, built by
``cargo build --release -p bottlegym-agents``). ``OUT/robot_sets.md`` and
``OUT/robot_sets.json`` hold the table and the command.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

SERVO_TOML = '[noise]\nmodel = "servo"\n'


def reproduce(binary: Path, out: Path, seed: int, servo: bool) -> dict[str, Any]:
    """``report.json`` of one quick reproduction with the robot preset."""
    args = [str(binary), "reproduce", "--preset", "robot", "--seed", str(seed), "--out", str(out), "--quiet"]
    if servo:
        config = out.parent / "servo.toml"
        config.write_text(SERVO_TOML)
        args += ["--pick-up-config", str(config), "--peg-in-hole-config", str(config)]
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL)
    return json.loads((out / "report.json").read_text())


def table(paper: dict[str, Any], servo: dict[str, Any], command: str) -> str:
    lines = [
        "# The robot's sets under the paper's noise and under the visual servo",
        "",
        "Made by `benchmarks/servo/robot_sets.py`:",
        "",
        f"    {command}",
        "",
        f"`bottlegym reproduce --preset robot`, scale `{paper['scale']}`, seed {paper['seed']}; "
        "the servo run adds `[noise] model = \"servo\"` to both actions.",
        "",
        "| task | set | the robot (paper) | paper's noise | servo |",
        "|---|---|---|---|---|",
    ]
    for a, b in zip(paper["real_robot_sets"], servo["real_robot_sets"]):
        real = "—" if a["paper_real_success"] is None else f"{a['paper_real_success']:.0%}"
        params = ", ".join(f"{k} {v:g}" for k, v in a["params"].items())
        lines.append(
            f"| {a['task']} | {params} | {real} ({a['paper']}) | {a['simulated_success']:.0%} of {a['episodes']} "
            f"| {b['simulated_success']:.0%} of {b['episodes']} |"
        )
    met = [sum(t["met"] for t in r["targets"]) for r in (paper, servo)]
    lines += ["", f"Fidelity targets met: {met[0]} of {len(paper['targets'])} (paper's noise), "
              f"{met[1]} of {len(servo['targets'])} (servo).", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--bin", type=Path, default=Path("target/release/bottlegym"))
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        paper = reproduce(args.bin, Path(tmp) / "paper", args.seed, servo=False)
        servo = reproduce(args.bin, Path(tmp) / "servo", args.seed, servo=True)
    command = "python3 benchmarks/servo/robot_sets.py " + " ".join(argv if argv is not None else sys.argv[1:])
    args.out.mkdir(parents=True, exist_ok=True)
    keep = ("scale", "seed", "real_robot_sets", "targets")
    (args.out / "robot_sets.json").write_text(
        json.dumps({"paper_noise": {k: paper[k] for k in keep}, "servo": {k: servo[k] for k in keep}}, indent=2) + "\n"
    )
    text = table(paper, servo, command)
    (args.out / "robot_sets.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
