"""The native module's stubs (``_bottlegym.pyi``) agree with the module: ``mypy.stubtest``."""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys

import pytest


@pytest.mark.skipif(
    os.environ.get("BOTTLEGYM_STUBTEST_DONE") == "1",
    reason="scripts/test-all.sh runs mypy.stubtest as a step of its own (its verdict follows pytest's)",
)
def test_stubtest_finds_no_difference(tmp_path: pathlib.Path) -> None:
    # Run from a temporary folder, so that mypy's cache does not land in the work tree.
    result = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "bottlegym._bottlegym"],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
        check=False,
    )
    assert result.returncode == 0, result.stdout + result.stderr
