"""Fixtures for the KDE cross-checks: the Rust estimators behind a JSON-in/JSON-out example."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests"))

from release_build import release_build  # noqa: E402


@pytest.fixture(scope="session")
def kde_eval():
    """Build `agents/examples/kde_eval.rs` once, and return `call(request) -> (status, reply)`."""
    binary = release_build() / "examples" / "kde_eval"

    def call(request, expect_ok=True):
        done = subprocess.run(
            [str(binary)], input=json.dumps(request), capture_output=True, text=True, timeout=60
        )
        reply = json.loads(done.stdout)
        if expect_ok:
            assert done.returncode == 0, reply
            return reply
        return done.returncode, reply

    return call
