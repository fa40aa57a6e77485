"""The deposit benchmark (benchmarks/deposit/paper_vs_joint.py, issue #33) at its quick scale: it
runs, judges every candidate on the same held-out deposits, and its KDE finds a known optimum."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
SCRIPT = REPO / "benchmarks" / "deposit" / "paper_vs_joint.py"


def test_the_quick_run_writes_its_tables(tmp_path: Path) -> None:
    subprocess.run([sys.executable, str(SCRIPT), "--quick", "--out", str(tmp_path)], check=True, cwd=tmp_path)
    out = json.loads((tmp_path / "results.json").read_text())
    held = out["held_out"]
    assert len(held) == 4 and {r["episodes"] for r in held.values()} == {out["held_out_episodes"]}
    for r in held.values():
        lo, hi = r["wilson95"]
        assert lo <= r["rate"] <= hi and r["successes"] == round(r["rate"] * r["episodes"])
    # The joint search gets the paper's way's budget, to within one trial.
    assert 0 <= out["paper_way_budget_episodes"] - out["joint"]["budget_episodes"] < 10
    readme = (tmp_path / "README.md").read_text()
    assert "--quick" in readme and "| joint TPE over all five |" in readme


def test_the_kde_finds_the_peak_of_known_successes() -> None:
    sys.path.insert(0, str(SCRIPT.parent))
    try:
        from paper_vs_joint import pih_kde_optimum
    finally:
        # By value: the import puts the benchmarks' statistics module in front of it.
        sys.path.remove(str(SCRIPT.parent))
    # Successes on a lattice, most at (0.01, -0.3) and a few at the far corner (-0.03, 0.78), so
    # that the estimate's box is not centred on the peak: the maximum lies at the peak (axes
    # swapped, it would not).
    xs, phis = np.meshgrid(np.linspace(-0.03, 0.03, 13), np.linspace(-0.78, 0.78, 19), indexing="ij")
    counts = np.round(5 * np.exp(-(((xs - 0.01) / 0.008) ** 2) - ((phis + 0.3) / 0.2) ** 2)).astype(int)
    counts[0, -1] += 1
    x, phi = pih_kde_optimum(xs.ravel(), phis.ravel(), counts.ravel())
    assert abs(x - 0.01) < 0.003 and abs(phi + 0.3) < 0.06, (x, phi)


def test_the_throughput_script_prints_its_three_rates() -> None:
    out = subprocess.run(
        [sys.executable, str(SCRIPT.parent / "throughput.py"), "--episodes", "3"], check=True, capture_output=True, text=True
    ).stdout
    assert out.startswith("deposit ") and "Pick-Up" in out and "Peg-in-Hole" in out and "the carry" in out
