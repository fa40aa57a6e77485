"""What the MuJoCo peer's tests share: the peer's folder on ``sys.path`` (its modules import one
another by name) and how they run its scripts."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

PEERS = Path(__file__).resolve().parents[2] / "benchmarks" / "peers"
sys.path.insert(0, str(PEERS))


def run_python(*args: str) -> subprocess.CompletedProcess[str]:
    """``python *args`` with its output captured as text, within 120 s; the caller checks the exit
    code."""
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=120, check=False)
