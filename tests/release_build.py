"""The release build of the workspace's programs that the Python tests run: the `bottlegym` CLI,
the identification's maps (`fidelity_map`, `pick_up_map`), two throughput programs and the
`kde_eval` example.

The test command runs this file as a step of its own, after `cargo test --release`; the tests'
fixtures call `release_build()` again, which is then a no-op. Only these targets are built: the
other benchmark programs and the criterion benches are checked, not built, by the test
command's `cargo clippy --all-targets`. The dependencies are the tests' own: `workspace-hack/`
gives this build the tests' feature set (`tests/layout/test_workspace_hack.py` checks it), so
naming targets builds nothing else again.

    python3 tests/release_build.py
"""

from __future__ import annotations

import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
RELEASE = REPO / "target" / "release"
#: The programs (`target/release/<name>`) and examples (`target/release/examples/<name>`).
PROGRAMS = ("bottlegym", "fidelity_map", "pick_up_map", "pick_up_throughput", "pih_throughput")
EXAMPLES = ("kde_eval",)


def release_build() -> Path:
    """Builds the programs and examples the tests run (release) and returns `target/release`."""
    targets = [arg for name in PROGRAMS for arg in ("--bin", name)]
    targets += [arg for name in EXAMPLES for arg in ("--example", name)]
    subprocess.run(["cargo", "build", "--release", "--quiet", *targets], cwd=REPO, check=True)
    return RELEASE


if __name__ == "__main__":
    print(release_build())
