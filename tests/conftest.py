"""What every test folder shares: how the tests are spread over pytest-xdist's workers.

The test command runs pytest on both cores (`-n 2 --dist loadgroup`, scripts/test-all.sh). The
tests that start a local Ray cluster run in one group, on one worker, one after another: two
clusters at once would compete for Ray's ports and its session folder. They are collected first,
so that the one worker running them is not left running them alone at the end.
"""

from __future__ import annotations

import pytest

# Modules whose tests start Ray, and the example that trains with RLlib (a Ray actor).
RAY_MODULES = frozenset({"test_ray.py", "test_ray_overhead.py"})


def _starts_ray(item: pytest.Item) -> bool:
    return item.path.name in RAY_MODULES or "rllib" in item.name


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        if _starts_ray(item):
            item.add_marker(pytest.mark.xdist_group("ray"))
    # A stable sort: the Ray group first, every other test in its collected order.
    items.sort(key=lambda item: not _starts_ray(item))
