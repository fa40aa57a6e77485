"""The soak script (benchmarks/soak/soak_vector_env.py) runs in its tiny mode and writes its JSON."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "soak" / "soak_vector_env.py"


@pytest.mark.parametrize("env", ["PegInHole", "PickUp"])
def test_tiny_soak_writes_a_passing_json(tmp_path: Path, env: str) -> None:
    """2,000 fast steps: exit code 0 and a JSON with the counts, the RSS samples and the
    verdict. The growth limit is loose here: 200 warm-up steps are too few for a steady RSS;
    the real limit (1 %) applies to the long soak."""
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--steps", "2000", "--num-envs", "4", "--fast", "--env", env,
         "--out", str(tmp_path), "--max-growth-pct", "50"],
        capture_output=True, text=True, timeout=120, check=False,
    )
    assert proc.returncode == 0, proc.stderr + proc.stdout
    result = json.loads((tmp_path / f"soak_{env}.json").read_text(encoding="utf-8"))
    assert result["passed"] is True and result["env"] == env and result["fast"] is True
    assert result["steps"] >= 2000 and result["steps"] % 4 == 0
    assert result["vector_step_calls"] == result["steps"] // 4
    assert 0 < result["episodes_simulated"] <= result["steps"]
    # Every error path ran and was caught.
    assert result["error_paths"]["invalid_action"] > 0
    assert result["error_paths"]["invalid_action_type"] > 0
    assert result["error_paths"]["config_error"] > 0
    assert result["rss_warmup_bytes"] > 0 and len(result["samples"]) >= 2
    assert (tmp_path / f"soak_{env}.md").read_text(encoding="utf-8").startswith(f"# Soak: {env} vector env — PASS")


def test_soak_fails_on_an_impossible_limit(tmp_path: Path) -> None:
    """A negative growth limit cannot be met: exit code 1 and ``passed: false`` (the verdict
    is computed, not assumed)."""
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--steps", "400", "--num-envs", "2", "--fast",
         "--out", str(tmp_path), "--max-growth-pct", "-100"],
        capture_output=True, text=True, timeout=120, check=False,
    )
    assert proc.returncode == 1, proc.stderr
    assert json.loads((tmp_path / "soak_PegInHole.json").read_text(encoding="utf-8"))["passed"] is False
