"""The online KDE of ``bottlegym.agents`` (a built-in learner)."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bottlegym import agents, derive_seed

from .base import AskTellLearner, Checkpoint, FixedParams
from .oracle import Oracle, outcome_of


@dataclass
class OnlineKdeLearner(AskTellLearner):
    """Online KDE with action elimination after Sørensen et al. (2016), implemented in the agents
    crate (``bottlegym.agents.OnlineKde``): a lattice, kernel-weighted Wilson bounds per lattice
    point, points whose upper bound falls below the best lower bound eliminated, the survivors
    sampled; the recommendation is the crate's ``recommend()``, the surviving point of largest
    Wilson lower bound (ties: larger smoothed mean). Why the lower bound and not the mean: while
    most of the lattice is far from any sample, the smoothed mean is a ratio of tiny kernel
    weights that copies the nearest sample's outcome, so an unvisited corner could win; the lower
    bound needs support.

    Args:
        grid: the lattice (``"paper"``, ``"quick"``, ``"smoke"`` or a dict, as ``KdeGridSearch``).
        bandwidth_steps, confidence_z, initial_samples: ``OnlineKde``'s arguments.
        batch: episodes per ask.
    """

    name = "online KDE"

    grid: Any = "paper"
    bandwidth_steps: float = 1.0
    confidence_z: float = 1.96
    initial_samples: int = 1
    batch: int = 8

    def run(self, oracle: Oracle, checkpoints: Sequence[int], seed: int) -> Iterator[Checkpoint]:
        """Like :meth:`AskTellLearner.run`, but over the crate's lattice indices."""
        if not hasattr(agents, "OnlineKde"):
            raise RuntimeError("bottlegym.agents.OnlineKde is missing: rebuild the bindings (pip install ./bindings)")
        kde = agents.OnlineKde(
            oracle.task.name,
            grid=self.grid,
            bandwidth_steps=self.bandwidth_steps,
            confidence_z=self.confidence_z,
            initial_samples=self.initial_samples,
            seed=derive_seed(seed, 0),
        )
        for checkpoint in checkpoints:
            while oracle.episodes_used < checkpoint:
                indices, params = kde.ask(min(self.batch, checkpoint - oracle.episodes_used))
                batch = oracle.run(params)
                kde.tell(indices, outcome_of(oracle.task.name, batch))
            params = np.asarray(kde.recommend(), dtype=np.float64)
            yield Checkpoint(oracle.episodes_used, FixedParams(params), {"n_alive": int(kde.n_alive)})
