"""The release build of the workspace's programs that the Python tests run (the `bottlegym` CLI,
`kde_eval`, `fidelity_map`, `pick_up_map`).

One command for all of them, with the same package selection and dev targets as the test
command's `cargo test --release`: cargo resolves features per invocation, so `-p X --bin Y` would
build every dependency again with another feature set. After `cargo test --release` this is a
no-op.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
RELEASE = REPO / "target" / "release"


def release_build() -> Path:
    """Builds the default members' binaries and examples (release) and returns `target/release`."""
    subprocess.run(["cargo", "build", "--release", "--quiet", "--bins", "--examples"], cwd=REPO, check=True)
    return RELEASE
