"""What every test folder shares: how the tests are spread over pytest-xdist's workers.

The test command runs pytest on both cores (`-n 2 --dist loadgroup`, scripts/test-all.sh). Each
module is one group, run by one worker, so that a module-scoped fixture (a quick benchmark run,
a built env) runs once, as without xdist. The modules that start a local Ray cluster share one
group, one after another: two clusters at once would compete for Ray's ports and its session
folder. That group is collected first, so that its worker is not left running it alone at the end.
"""

from __future__ import annotations

import pytest

# Modules whose tests start Ray, and the example that trains with RLlib (a Ray actor).
RAY_MODULES = frozenset({"test_ray.py", "test_ray_overhead.py"})
RAY_GROUP = "ray"


def _group(item: pytest.Item) -> str:
    if item.path.name in RAY_MODULES or "rllib" in item.name:
        return RAY_GROUP
    return str(item.path)


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        item.add_marker(pytest.mark.xdist_group(_group(item)))
    # A stable sort: the Ray group first, every other test in its collected order.
    items.sort(key=lambda item: _group(item) != RAY_GROUP)
