"""Fixtures for the KDE cross-checks: the Rust estimators behind a JSON-in/JSON-out example."""

import json
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BINARY = REPO / "target" / "release" / "examples" / "kde_eval"


@pytest.fixture(scope="session")
def kde_eval():
    """Build `agents/examples/kde_eval.rs` once, and return `call(request) -> (status, reply)`."""
    subprocess.run(
        ["cargo", "build", "--release", "-p", "bottlegym-agents", "--example", "kde_eval"],
        cwd=REPO,
        check=True,
        capture_output=True,
    )

    def call(request, expect_ok=True):
        done = subprocess.run(
            [str(BINARY)], input=json.dumps(request), capture_output=True, text=True, timeout=60
        )
        reply = json.loads(done.stdout)
        if expect_ok:
            assert done.returncode == 0, reply
            return reply
        return done.returncode, reply

    return call
