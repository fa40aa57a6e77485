"""The training-episode oracle: how oracle learners run episodes, seeded and within a budget,
and the per-episode signal they all maximise."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from bottlegym import agents, derive_seed

from .spec import TaskSpec


class BudgetExceeded(RuntimeError):
    """A learner asked the oracle for more episodes than its budget allows."""


def outcome_of(task: str, batch: Any) -> NDArray[np.float64]:
    """The per-episode learning signal in [0, 1] that every oracle learner optimises.

    Peg-in-Hole: success (0/1). Pick-Up: the grasp score of successful episodes, 0 for failures
    (the paper's S·G weighting, §4.1; graded, so more informative per episode than success). The
    same signal feeds ``OnlineKde.tell``, so all oracle learners chase the same objective.
    """
    success = np.asarray(batch.success, dtype=np.float64)
    if task == "pick_up":
        return success * np.clip(np.asarray(batch.grasp_score, dtype=np.float64), 0.0, 1.0)
    return success


class Oracle:
    """Runs training episodes for a learner, seeds them and counts them against a budget.

    Training episode ``k`` of a run is seeded ``derive_seed(run_seed, k)``; the held-out
    evaluation uses a separate stream (see ``harness.py``), so no evaluation episode is ever a
    training episode.

    Args:
        task: the task spec.
        budget: the most training episodes the learner may use.
        run_seed: the run's seed (derived from the base seed and the run index).
        threads: Rust worker threads, 0 for one per core.
    """

    def __init__(self, task: TaskSpec, budget: int, run_seed: int, threads: int = 0) -> None:
        self.task = task
        self.budget = int(budget)
        self.run_seed = int(run_seed)
        self.threads = int(threads)
        self.episodes_used = 0

    @property
    def remaining(self) -> int:
        """Training episodes left in the budget."""
        return self.budget - self.episodes_used

    def run(self, params_physical: Any) -> Any:
        """Runs one episode per row of ``params_physical`` ``(n, d)`` (SI), each with its own seed.

        Returns:
            ``bottlegym.agents.run_episodes``' ``EpisodeBatch`` (``success``, ``grasp_score``,
            ``max_force_n``, ``crate_displacement_m``, ``failure_cause``).

        Raises:
            BudgetExceeded: the batch would exceed the budget.
        """
        params = np.atleast_2d(np.asarray(params_physical, dtype=np.float64))
        n = params.shape[0]
        if n > self.remaining:
            raise BudgetExceeded(f"{n} episodes asked with {self.remaining} of {self.budget} left")
        seeds = np.array(
            [derive_seed(self.run_seed, self.episodes_used + k) for k in range(n)], dtype=np.uint64
        )
        self.episodes_used += n
        # The box edges map exactly onto the bounds; clipping guards against float round-off.
        params = np.clip(params, self.task.low, self.task.high)
        return agents.run_episodes(
            self.task.name, np.ascontiguousarray(params), seeds, threads=self.threads, **self.task.env_kwargs()
        )

    def outcomes(self, normalized: Any) -> NDArray[np.float64]:
        """Runs one episode per normalized row and returns :func:`outcome_of` per episode."""
        batch = self.run(self.task.to_physical(normalized))
        return outcome_of(self.task.name, batch)
