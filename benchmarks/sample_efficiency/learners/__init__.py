"""Learners of the sample-efficiency benchmark, the one interface they share, and the registry
that maps the names on the command line to configured learners.

One module per concern: the tasks and their boxes (``spec``), the training-episode oracle
(``oracle``), the interface (``base``: :class:`Learner`, :class:`AskTellLearner`, the
recommendation types), the smoothed recommendation rule (``smoothed``), and one module per
learner. Everything the harness, ``reference.py`` and the tests use is importable from here.
"""

from __future__ import annotations

import math
from typing import Any

from .base import (
    AskTellLearner,
    Checkpoint,
    FixedParams,
    Learner,
    PolicyRecommendation,
    Recommendation,
    repeats_and_points,
)
from .cma_es import CmaEsLearner
from .gp_bo import BoTorchLearner, beta_posterior
from .grid_kde import GridKdeLearner, GridVariant, default_grid_ladder
from .ngopt import NevergradLearner
from .online_kde import OnlineKdeLearner
from .oracle import BudgetExceeded, Oracle, outcome_of
from .random_search import RandomSearchLearner
from .sb3 import Sb3Learner
from .smoothed import smoothed_best
from .spec import (
    BENCHMARK_BOX,
    BOX_SHIFT,
    ENV_IDS,
    PAPER_STEPS,
    PRESETS,
    TaskSpec,
    _grid_dict,
    _optimum_value,
    box_config,
)
from .tpe import TpeLearner

__all__ = [
    "BENCHMARK_BOX", "BOX_SHIFT", "ENV_IDS", "LEARNER_NAMES", "PAPER_STEPS", "PRESETS", "RETIRED",
    "AskTellLearner", "BoTorchLearner", "BudgetExceeded", "Checkpoint", "CmaEsLearner", "FixedParams",
    "GridKdeLearner", "GridVariant", "Learner", "NevergradLearner", "OnlineKdeLearner", "Oracle",
    "PolicyRecommendation", "RandomSearchLearner", "Recommendation", "Sb3Learner", "TaskSpec", "TpeLearner",
    "_grid_dict", "_optimum_value", "beta_posterior", "box_config", "default_grid_ladder", "make_learner",
    "outcome_of", "repeats_and_points", "smoothed_best",
]

#: The learner names the harness accepts, in the order of the tables.
LEARNER_NAMES = ("grid_kde", "random", "online_kde", "cma", "tpe", "botorch", "ngopt", "ppo", "sac")

#: Names that were learners of their own and are not any more, with why and what to pass instead.
#: ``online_kde_lcb`` recommended the surviving lattice point of largest Wilson lower bound, which
#: is what the crate's ``recommend()`` already returns: it made the same recommendation as
#: ``online_kde`` at every recorded checkpoint, a tenth row that counted one learner twice.
RETIRED = {
    "online_kde_lcb": "online_kde_lcb is online_kde (OnlineKde.recommend() already takes the largest "
                      "Wilson lower bound); pass online_kde",
}


def make_learner(
    name: str,
    spec: TaskSpec,
    *,
    recorded_report: str | None = None,
    threads: int = 0,
    grid_max_episodes: int | None = None,
) -> Learner:
    """The benchmark's configured learner ``name`` for ``task`` (settings in the README).

    Args:
        name: one of :data:`LEARNER_NAMES`.
        spec: the task, its preset and box.
        recorded_report: the recorded full reproduction's ``report.json``; adds the paper's
            Pick-Up grid as the grid learner's last (recorded, one-seed) point.
        threads: Rust worker threads.
        grid_max_episodes: the grid learner skips variants costing more (``None``: all).

    Raises:
        ValueError: an unknown or retired (:data:`RETIRED`) name.
    """
    if name in RETIRED:
        raise ValueError(RETIRED[name])
    if name == "grid_kde":
        ladder = default_grid_ladder(spec.name, recorded_report if spec.name == "pick_up" else None)
        return GridKdeLearner(ladder, threads, grid_max_episodes)
    if name == "random":
        return RandomSearchLearner()
    if name == "online_kde":
        # Pick-Up: the paper's 15,725-point lattice cannot even be visited once within the
        # target budget, so the online learner works on the 5 mm / 5° lattice (2,223 points).
        grid: Any = "paper" if spec.name == "peg_in_hole" else _grid_dict(spec, (0.005, 0.005, math.radians(5)))
        return OnlineKdeLearner(grid=grid)
    if name == "cma":
        return CmaEsLearner()
    if name == "tpe":
        return TpeLearner()
    if name == "botorch":
        # Pick-Up's larger budget: more episodes per point keep the GP at a few hundred points.
        return BoTorchLearner(episodes_per_point=2 if spec.name == "peg_in_hole" else 4,
                              q=4 if spec.name == "peg_in_hole" else 8)
    if name == "ngopt":
        return NevergradLearner()
    if name == "ppo":
        return Sb3Learner("PPO")
    if name == "sac":
        return Sb3Learner("SAC")
    raise ValueError(f"unknown learner {name!r}; expected one of {', '.join(LEARNER_NAMES)}")
