"""CMA-ES (the ``cma`` package)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bottlegym import derive_seed

from .base import AskTellLearner
from .spec import TaskSpec


@dataclass
class CmaEsLearner(AskTellLearner):
    """CMA-ES (the ``cma`` package) in the normalized box with bounds [-1, 1].

    Each candidate is run ``episodes_per_candidate`` times and its objective is minus the mean
    outcome. The start point is uniform in the box (seeded): the box centre happens to be
    near-optimal in both tasks (see the README), and starting there would measure luck, not
    learning. The recommendation is CMA-ES's distribution mean (``xfavorite``).

    Args:
        popsize: λ; ``None`` for cma's default 4 + ⌊3 ln d⌋ (6 for PiH, 7 for Pick-Up).
        sigma0: initial step size in normalized units.
        episodes_per_candidate: repeated episodes per candidate (a success rate from one
            Bernoulli trial ranks poorly).
    """

    name = "CMA-ES"

    popsize: int | None = None
    sigma0: float = 0.5
    episodes_per_candidate: int = 2

    def start(self, task: TaskSpec, seed: int) -> None:
        """Creates the CMA-ES instance with a seeded random start point."""
        import cma

        rng = np.random.default_rng(derive_seed(seed, 0))
        x0 = rng.uniform(-0.8, 0.8, size=task.dim)
        opts: dict[str, Any] = {
            "bounds": [-1.0, 1.0],
            "seed": int(derive_seed(seed, 1) % (2**32 - 1)) + 1,  # cma treats seed 0 as "random"
            "verbose": -9,
        }
        if self.popsize is not None:
            opts["popsize"] = self.popsize
        self._es = cma.CMAEvolutionStrategy(x0, self.sigma0, opts)
        self._pop: list[NDArray[np.float64]] | None = None
        self._scores: list[float] = []
        self._next = 0
        self._asked = (0, 0, 0)
        # One population per ask when the budget allows, so its episodes run in parallel.
        self.batch = int(self._es.popsize) * self.episodes_per_candidate

    def ask(self, n: int) -> NDArray[np.float64]:
        """The next unscored candidates of the population, each repeated; fewer repeats (and a
        population left unfinished) only when the budget runs out."""
        if self._pop is None:
            self._pop = [np.asarray(c, dtype=np.float64) for c in self._es.ask()]
            self._scores = [0.0] * len(self._pop)
            self._next = 0
        k = self.episodes_per_candidate
        reps = min(k, n)
        m = min(max(1, n // k), len(self._pop) - self._next)
        self._asked = (self._next, m, reps)
        return np.repeat(np.array(self._pop[self._next : self._next + m]), reps, axis=0)

    def tell(self, normalized: NDArray[np.float64], outcomes: NDArray[np.float64]) -> None:
        """Scores the asked candidates by their mean outcome; tells CMA-ES a finished population."""
        first, m, reps = self._asked
        for j in range(m):
            self._scores[first + j] = -float(np.mean(outcomes[j * reps : (j + 1) * reps]))
        self._next = first + m
        if self._pop is not None and self._next == len(self._pop):
            self._es.tell(self._pop, self._scores)
            self._pop = None

    def recommend(self) -> NDArray[np.float64]:
        """The distribution mean, clipped to the box."""
        return np.clip(np.asarray(self._es.result.xfavorite, dtype=np.float64), -1.0, 1.0)
