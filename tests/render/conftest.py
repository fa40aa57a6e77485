"""Fixtures of the rendering tests: the release `bottlegym` command line, built once."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `bottlegym` binary of this checkout, release build."""
    subprocess.run(
        [
            "cargo",
            "build",
            "--release",
            "--quiet",
            "-p",
            "bottlegym-agents",
            "--bin",
            "bottlegym",
        ],
        cwd=REPO,
        check=True,
    )
    return REPO / "target" / "release" / "bottlegym"
