"""The tests' build, the programs' and the wheel's resolve one feature set for every crate they
share (issue #31).

`cargo test --release` builds the default members with their dev-dependencies; `cargo build
--release --bin X` (`tests/release_build.py`, the identification's `evaluator.build()`) builds
them without; maturin builds `bottlegym-py` alone. Cargo resolves features per build, so a crate
asked for with other features by one of them is compiled twice, with everything above it.
`workspace-hack/Cargo.toml` asks for the union; this test reads the three resolutions from `cargo
tree` and names any crate they disagree on.
"""

from __future__ import annotations

import pathlib
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[2]


def features(*selection: str) -> dict[str, set[str]]:
    """Package (name and version) -> the feature sets `cargo tree` resolves for it in `selection`."""
    out = subprocess.run(
        ["cargo", "tree", "--locked", "--prefix", "none", "-f", "{p}|{f}", *selection],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    resolved: dict[str, set[str]] = {}
    for line in out.splitlines():
        package, sep, feats = line.removesuffix(" (*)").partition("|")
        if sep:
            resolved.setdefault(package.split(" (")[0], set()).add(feats)
    return resolved


def test_the_tests_the_programs_and_the_wheel_build_their_shared_crates_alike() -> None:
    tests = features("-e", "normal,build,dev")
    for name, selection in (("programs", ("-e", "normal,build")), ("wheel", ("-p", "bottlegym-py", "-e", "normal,build"))):
        other = features(*selection)
        assert "serde v" in " ".join(other), f"cargo tree printed no packages for the {name}"
        differ = {p: (tests[p], other[p]) for p in sorted(tests.keys() & other.keys()) if tests[p] != other[p]}
        assert not differ, f"add the union to workspace-hack/Cargo.toml (tests' features, the {name}'s): {differ}"
