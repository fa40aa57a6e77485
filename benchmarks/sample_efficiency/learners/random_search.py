"""Uniform random search with the smoothed recommendation."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bottlegym import derive_seed

from .base import AskTellLearner
from .smoothed import smoothed_best
from .spec import TaskSpec


@dataclass
class RandomSearchLearner(AskTellLearner):
    """Uniform random search: one episode per uniformly drawn point of the box; the
    recommendation is :func:`smoothed_best` with a bandwidth of ``bandwidth_steps`` paper
    lattice steps.

    Args:
        bandwidth_steps: kernel bandwidth in units of the paper's lattice steps.
        z: the Wilson bound's z.
        batch: points per batch.
    """

    name = "random search"

    bandwidth_steps: float = 2.0
    z: float = 1.96
    batch: int = 16

    def start(self, task: TaskSpec, seed: int) -> None:
        """Seeds the sampler and clears the history."""
        self._rng = np.random.default_rng(derive_seed(seed, 0))
        self._d = task.dim
        self._h = task.paper_steps_normalized() * self.bandwidth_steps
        self._x: list[NDArray[np.float64]] = []
        self._y: list[NDArray[np.float64]] = []

    def ask(self, n: int) -> NDArray[np.float64]:
        """``n`` uniform points."""
        return self._rng.uniform(-1.0, 1.0, size=(n, self._d))

    def tell(self, normalized: NDArray[np.float64], outcomes: NDArray[np.float64]) -> None:
        """Stores the outcomes."""
        self._x.append(normalized)
        self._y.append(outcomes)

    def recommend(self) -> NDArray[np.float64]:
        """The smoothed best tried point (a seeded random point before any episode)."""
        if not self._x:
            return self._rng.uniform(-1.0, 1.0, size=self._d)
        return smoothed_best(np.concatenate(self._x), np.concatenate(self._y), self._h, self.z)
