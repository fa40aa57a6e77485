"""Fixtures of the rendering tests: the release `bottlegym` command line, built once."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests"))

from release_build import release_build  # noqa: E402


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `bottlegym` binary of this checkout, release build."""
    return release_build() / "bottlegym"
