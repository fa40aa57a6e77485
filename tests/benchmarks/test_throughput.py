"""The throughput programs' `--preset` (issue #31: every speed figure names the scene it was
measured on): the figure they print is the preset's, and a bad preset is refused by name."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from release_build import release_build  # noqa: E402


@pytest.fixture(scope="module")
def release() -> Path:
    return release_build()


def run(binary: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(binary), *args], capture_output=True, text=True, timeout=600)


def figures(stdout: str) -> dict[str, str]:
    return dict(line.split(": ", 1) for line in stdout.splitlines() if ": " in line)


def test_pick_up_throughput_runs_the_named_preset(release: Path) -> None:
    # Stride 12 of the 17 x 25 x 37 grid: 2 x 3 x 4 = 24 sets, a second or two.
    out = run(release / "pick_up_throughput", "12", "--preset", "robot")
    assert out.returncode == 0, out.stderr
    seen = figures(out.stdout)
    assert seen["preset"] == "robot"
    assert seen["episodes"].startswith("24 (2 x 3 x 4 sets)")
    assert float(seen["episodes/s"]) > 0


def test_the_peg_in_hole_presets_differ_in_their_episodes(release: Path) -> None:
    # `paper` evaluates at the end of the second linear motion, `v0` after a 0.1 s hold: fewer
    # physics steps per episode (245 against 297 on the grid). Were `--preset` ignored, both
    # runs would be `v0`'s, step for step.
    steps = {}
    for preset in ("v0", "paper"):
        out = run(release / "pih_throughput", "--preset", preset)
        assert out.returncode == 0, out.stderr
        seen = figures(out.stdout)
        assert seen["preset"] == preset
        steps[preset] = float(seen["physics steps/episode"])
    assert steps["paper"] < steps["v0"] - 20, steps


@pytest.mark.parametrize("binary", ["pih_throughput", "pick_up_throughput"])
def test_an_unknown_preset_is_refused_with_the_names(release: Path, binary: str) -> None:
    out = run(release / binary, "--preset", "papr")
    assert out.returncode != 0
    assert "preset" in out.stderr and "paper" in out.stderr and "robot" in out.stderr, out.stderr
