"""The profile's buckets (benchmarks/profile/bucket.py): each symbol in the bucket of what it does."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks" / "profile"))
import bucket  # noqa: E402


def test_symbols_go_to_the_bucket_of_what_they_do() -> None:
    rows = [
        (40.0, "rapier3d_f64::dynamics::solver::contact_constraint::contact_with_twist_friction::X::solve"),
        (5.0, "rapier3d_f64::dynamics::solver::joint_constraint::joint_velocity_constraint::Y::solve"),
        # Our hull implements parry's trait: it is counted as ours, not as parry's.
        (20.0, "<bottlegym_env::lathe_hull::LatheHull as parry3d_f64::shape::support_map::SupportMap>::local_support_point"),
        (10.0, "parry3d_f64::query::contact::contact_support_map_support_map::f"),
        (2.0, "rapier3d_f64::geometry::broad_phase_bvh::update::f"),
        (3.0, "bottlegym_env::sim_world::SimWorld::normal_force_between"),
        (20.0, "__ieee754_asin_fma"),
    ]
    totals, other = bucket.bucket(rows)
    assert totals["solver: contact constraints"] == 40.0
    assert totals["solver: joint constraints"] == 5.0
    assert totals["narrow phase: the bottle's hulls (LatheHull)"] == 20.0
    assert totals["narrow phase: parry queries and manifolds"] == 10.0
    assert totals["broad phase (BVH)"] == 2.0
    assert totals["bottlegym's own code besides the hulls"] == 3.0
    assert totals["other"] == 20.0 and set(other) == {"__ieee754_asin_fma"}
    assert sum(totals.values()) == pytest.approx(100.0)
