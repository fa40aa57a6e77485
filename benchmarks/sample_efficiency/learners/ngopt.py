"""nevergrad's ``NGOpt`` algorithm selector."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bottlegym import derive_seed

from .base import AskTellLearner, Checkpoint, FixedParams, repeats_and_points
from .oracle import Oracle
from .spec import TaskSpec


@dataclass
class NevergradLearner(AskTellLearner):
    """nevergrad's ``NGOpt``, the library's algorithm selector, told the objective is noisy
    (``parametrization.function.deterministic = False``), in the normalized box.

    Each candidate is run ``episodes_per_candidate`` times and scored by minus its mean outcome;
    ``num_workers`` candidates are asked at a time so their episodes run in parallel. The start
    point (the parametrization's initial value, which nevergrad's optimisers sample around) is
    uniform in [-0.8, 0.8]^d, seeded, not nevergrad's default of the centre. The recommendation
    is ``provide_recommendation()``.

    Args:
        episodes_per_candidate: episodes per candidate.
        num_workers: candidates per ask.
    """

    name = "NGOpt (nevergrad)"

    episodes_per_candidate: int = 2
    num_workers: int = 4

    def __post_init__(self) -> None:
        self.batch = self.episodes_per_candidate * self.num_workers

    def start(self, task: TaskSpec, seed: int) -> None:
        """Creates the seeded optimiser for the run's budget."""
        import nevergrad as ng

        self._budget_episodes: int | None = None
        rng = np.random.default_rng(derive_seed(seed, 0))
        x0 = rng.uniform(-0.8, 0.8, size=task.dim)
        # Bounds in the constructor also set the mutation scale to a sixth of the width.
        param = ng.p.Array(init=x0, lower=-1.0, upper=1.0)
        param.function.deterministic = False
        param.random_state = np.random.RandomState(int(derive_seed(seed, 1) % 2**32))
        self._ng = ng
        self._param = param
        self._opt: Any = None
        self._asked: list[Any] = []

    def run(self, oracle: Oracle, checkpoints: Sequence[int], seed: int) -> Iterator[Checkpoint]:
        """As :meth:`AskTellLearner.run`, with the optimiser's budget set from the oracle's."""
        self.start(oracle.task, seed)
        budget = max(1, oracle.budget // self.episodes_per_candidate)
        self._opt = self._ng.optimizers.NGOpt(parametrization=self._param, budget=budget, num_workers=self.num_workers)
        for checkpoint in checkpoints:
            while oracle.episodes_used < checkpoint:
                x = np.atleast_2d(self.ask(min(self.batch, checkpoint - oracle.episodes_used)))
                self.tell(x, oracle.outcomes(x))
            yield Checkpoint(oracle.episodes_used, FixedParams(oracle.task.to_physical(self.recommend())),
                             {"selected": str(self._opt._select_optimizer_cls())})

    def ask(self, n: int) -> NDArray[np.float64]:
        """Up to ``num_workers`` candidates, each repeated."""
        k, m = repeats_and_points(n, self.episodes_per_candidate, self.num_workers)
        self._asked = [self._opt.ask() for _ in range(m)]
        return np.repeat(np.array([c.value for c in self._asked], dtype=np.float64), k, axis=0)

    def tell(self, normalized: NDArray[np.float64], outcomes: NDArray[np.float64]) -> None:
        """Tells each candidate minus its mean outcome."""
        k = len(normalized) // len(self._asked)
        for j, candidate in enumerate(self._asked):
            self._opt.tell(candidate, -float(np.mean(outcomes[j * k : (j + 1) * k])))
        self._asked = []

    def recommend(self) -> NDArray[np.float64]:
        """The optimiser's recommendation."""
        return np.clip(np.asarray(self._opt.provide_recommendation().value, dtype=np.float64), -1.0, 1.0)
