"""The identification's features and objective (issue #30): continuous readings of a Peg-in-Hole
map, never its argmax, and the declared discrepancy to the paper's Fig. 11c.

`fidelity_map` computes the readings in Rust (`reproduce::peg_in_hole_features`, from the KDE
product surface); this module only names them and weighs them. What the paper's figure shows,
read as features:

- `at_paper_optimum`: the product at [3.5 mm, 5°] relative to the surface's maximum; the paper
  has 1 (its optimum).
- `second_peak_prominence`: the product at [-10 mm, -30°] relative to the largest within 5 mm and
  10° of it; the paper has 1 (a peak there).
- `valley_between_paper_sets`: the lowest product on the segment between the two relative to
  the lower end; the paper says success "drops in-between these two peaks" (§4.3). Its depth is
  not given; the reproduction's target is below 0.6, so anything below 0.6 costs nothing.

Held out, never in the objective: §3.3's tolerance, the optimum's spread over seeds, the robot's
sets, the crate's displacement (`identify.py validate`).
"""

from __future__ import annotations

import statistics
from collections.abc import Mapping, Sequence
from typing import Any

FEATURES: tuple[str, ...] = (
    "at_paper_optimum",
    "at_paper_second_peak",
    "second_peak_prominence",
    "valley_between_paper_sets",
)
"""The readings of the product surface that `fidelity_map` reports (`peg_in_hole.features`)."""

OBJECTIVE_FEATURES: tuple[str, ...] = ("at_paper_optimum", "second_peak_prominence", "valley_between_paper_sets")
"""The features the objective weighs."""

ALL_FEATURES: tuple[str, ...] = (*FEATURES, "map_mean")
"""Everything a simulated map gives, for a recovery test against a synthetic paper: the paper
publishes no number for the map's mean, so only a synthetic target can be matched on it."""

VALLEY_TARGET = 0.6
"""A valley at or below this (relative to the lower peak) meets the paper's 'drops'."""


def features_of(result: Mapping[str, Any]) -> dict[str, float]:
    """The features of one `fidelity_map` result, plus the map's mean success.

    Raises:
        KeyError: a result without `peg_in_hole.features` (a `fidelity_map` from before #30).
    """
    f = result["peg_in_hole"]["features"]
    out = {name: float(f[name]) for name in FEATURES}
    out["map_mean"] = float(result["mean_success_over_map"])
    return out


def discrepancy(features: Mapping[str, float], target: Mapping[str, float] | None = None) -> float:
    """The declared objective: the squared distance of the features from the paper's (or from a
    synthetic `target`'s, for the recovery test), each feature in [0, 1].

    Against the paper: (1 − at_paper_optimum)² + (1 − second_peak_prominence)² +
    max(0, valley − 0.6)². Against a target: the plain squared distance over the target's
    features (a simulated target's valley is a number, not a bound).
    """
    if target is None:
        return (
            (1.0 - features["at_paper_optimum"]) ** 2
            + (1.0 - features["second_peak_prominence"]) ** 2
            + max(0.0, features["valley_between_paper_sets"] - VALLEY_TARGET) ** 2
        )
    return sum((features[k] - target[k]) ** 2 for k in target)


def spread(rows: Sequence[Mapping[str, float]], name: str) -> tuple[float, float]:
    """Mean and sample standard deviation of feature `name` over `rows` (e.g. over seeds)."""
    values = [float(r[name]) for r in rows]
    return statistics.mean(values), statistics.stdev(values) if len(values) > 1 else float("nan")
