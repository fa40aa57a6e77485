"""The identification's features and objectives (issue #30): continuous readings of a Peg-in-Hole
map and of a Pick-Up density, never their argmax, and the declared discrepancies to the paper's
Fig. 11c and Fig. 10.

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

Pick-Up (`pick_up_map`, `reproduce::pick_up_features`): `at_paper_optimum`, the density at
[2.5 mm, −27.5 mm, −7.5°] relative to its maximum; the paper has 1 (its optimum, §4.1). Held out:
the optimum's spread over three seeds, the robot set's success (§4.2: 90 %, the failure a slip).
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
    return distance(features, target)


def distance(features: Mapping[str, float], target: Mapping[str, float]) -> float:
    """The squared distance of `features` from a synthetic `target` over the target's features."""
    return sum((features[k] - target[k]) ** 2 for k in target)


def spread(rows: Sequence[Mapping[str, float]], name: str) -> tuple[float, float]:
    """Mean and sample standard deviation of feature `name` over `rows` (e.g. over seeds)."""
    values = [float(r[name]) for r in rows]
    return statistics.mean(values), statistics.stdev(values) if len(values) > 1 else float("nan")


PICK_UP_FEATURES: tuple[str, ...] = ("at_paper_optimum",)
"""The readings of the Pick-Up density that `pick_up_map` reports (`pick_up.features`)."""


def pick_up_features_of(result: Mapping[str, Any]) -> dict[str, float]:
    """The features of one `pick_up_map` result, plus the map's mean grasp score S·G."""
    f = result["pick_up"]["features"]
    out = {name: float(f[name]) for name in PICK_UP_FEATURES}
    out["map_mean"] = float(result["mean_grasp_score_over_map"])
    return out


def pick_up_discrepancy(features: Mapping[str, float], target: Mapping[str, float] | None = None) -> float:
    """The declared Pick-Up objective: (1 − at_paper_optimum)² against the paper, the squared
    distance over the target's features against a synthetic `target`."""
    if target is None:
        return (1.0 - features["at_paper_optimum"]) ** 2
    return distance(features, target)
