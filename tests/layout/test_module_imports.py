"""The crates' module layout: no module imports a module that imports it (issue #15)."""

from __future__ import annotations

import itertools
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def module_imports(crate: str) -> dict[str, set[str]]:
    """Top-level module -> the top-level modules its code (not its docs or tests) names."""
    src = ROOT / crate / "src"
    mods: dict[str, set[str]] = {}
    for path in src.rglob("*.rs"):
        rel = path.relative_to(src)
        if rel.parts[0] == "bin" or rel.name in ("lib.rs", "main.rs") and len(rel.parts) == 1:
            continue
        name = rel.parts[0].removesuffix(".rs")
        text = re.sub(r"#\[cfg\(test\)\]\s*mod tests\s*\{.*", "", path.read_text(), flags=re.S)
        code = "\n".join(line for line in text.splitlines() if not line.strip().startswith("//"))
        mods.setdefault(name, set()).update(set(re.findall(r"crate::([a-z_0-9]+)", code)) - {name})
    return mods


@pytest.mark.parametrize("crate", ["env", "agents", "bindings"])
def test_no_module_imports_a_module_that_imports_it(crate: str) -> None:
    mods = module_imports(crate)
    assert len(mods) > 3, mods  # the scan found the crate's modules
    mutual = [(a, b) for a, b in itertools.combinations(sorted(mods), 2) if b in mods[a] and a in mods[b]]
    assert not mutual, f"{crate}: modules importing each other: {mutual}"
