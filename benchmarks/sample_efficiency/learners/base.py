"""The one interface every learner of the benchmark shares.

A learner is anything with a ``name``, ``settings()`` and a ``run(oracle, checkpoints, seed)``
generator that yields :class:`Checkpoint` objects: "after ``episodes`` training episodes, I
recommend this" (:class:`Learner`). The harness evaluates every recommendation on the same
held-out episodes (common random numbers) and never shows those episodes to the learner. A
recommendation is either a fixed parameter set (:class:`FixedParams`, SI units) or an
observation-dependent policy with stable-baselines3's ``predict``
(:class:`PolicyRecommendation`); both are judged through the same vector environment.

Most parameter learners are easiest to write as :class:`AskTellLearner` subclasses: implement
``start``, ``ask``, ``tell`` and ``recommend``; the base class spends the budget through the
oracle and yields at every checkpoint. See ``README.md`` in the benchmark's folder for an example.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from .oracle import Oracle
from .spec import TaskSpec


@dataclass(frozen=True)
class FixedParams:
    """A fixed parameter set, SI units in the task's order."""

    params: NDArray[np.float64]

    def describe(self) -> list[float]:
        """The parameters as a JSON-ready list."""
        return [float(v) for v in np.asarray(self.params).ravel()]


@dataclass(frozen=True)
class PolicyRecommendation:
    """An observation-dependent policy: anything with SB3's ``predict(obs, deterministic)``."""

    policy: Any

    def describe(self) -> str:
        """A short label (policies have no parameter vector to print)."""
        return f"policy:{type(self.policy).__name__}"


Recommendation = FixedParams | PolicyRecommendation


@dataclass(frozen=True)
class Checkpoint:
    """What a learner yields: its recommendation after ``episodes`` training episodes.

    Attributes:
        episodes: training episodes used so far (at most the checkpoint it answers).
        recommendation: a :class:`FixedParams` or :class:`PolicyRecommendation`.
        info: free-form notes (e.g. the grid variant or KDE warnings), stored in the results.
    """

    episodes: int
    recommendation: Recommendation
    info: Mapping[str, Any] = field(default_factory=dict)


@runtime_checkable
class Learner(Protocol):
    """The benchmark's learner interface.

    ``run`` receives an oracle whose budget is the largest checkpoint, the sorted checkpoints and
    the run's seed, and yields a :class:`Checkpoint` whenever it has a recommendation to be
    judged, normally once per checkpoint with ``episodes <= checkpoint``. Yields must not
    decrease in ``episodes``. Learners that simulate outside the oracle (the grid search in Rust,
    stable-baselines3 in its own vector environment) count their own episodes honestly.
    """

    name: str

    def run(self, oracle: Oracle, checkpoints: Sequence[int], seed: int) -> Iterator[Checkpoint]:
        """Trains and yields recommendations; see the class docstring."""
        ...

    def settings(self) -> dict[str, Any]:
        """The learner's settings, stored with the results."""
        ...


class AskTellLearner:
    """Base class for parameter learners written as ask/tell: implement ``start``, ``ask``,
    ``tell`` and ``recommend``; ``run`` spends the budget in batches and yields at every
    checkpoint.

    Attributes:
        name: the learner's label in tables and plots.
        batch: most episodes per ``ask`` (batches run in parallel in Rust).
    """

    name = "ask-tell"
    batch = 8

    def start(self, task: TaskSpec, seed: int) -> None:
        """Initialises the learner for one run."""
        raise NotImplementedError

    def ask(self, n: int) -> NDArray[np.float64]:
        """Up to ``n`` normalized parameter sets ``(m, d)``, ``1 <= m <= n``, to run once each."""
        raise NotImplementedError

    def tell(self, normalized: NDArray[np.float64], outcomes: NDArray[np.float64]) -> None:
        """The outcomes in [0, 1] (see :func:`outcome_of`) of the sets ``ask`` returned."""
        raise NotImplementedError

    def recommend(self) -> NDArray[np.float64]:
        """The current best normalized parameter set ``(d,)``."""
        raise NotImplementedError

    def settings(self) -> dict[str, Any]:
        """The public attributes, for the results file."""
        return {k: v for k, v in vars(self).items() if not k.startswith("_")}

    def run(self, oracle: Oracle, checkpoints: Sequence[int], seed: int) -> Iterator[Checkpoint]:
        """Runs ask/tell rounds up to each checkpoint and yields the recommendation there."""
        self.start(oracle.task, seed)
        for checkpoint in checkpoints:
            while oracle.episodes_used < checkpoint:
                x = np.atleast_2d(self.ask(min(self.batch, checkpoint - oracle.episodes_used)))
                self.tell(x, oracle.outcomes(x))
            yield Checkpoint(oracle.episodes_used, FixedParams(oracle.task.to_physical(self.recommend())))


def repeats_and_points(n: int, repeats: int, points: int) -> tuple[int, int]:
    """How an ask of at most ``n`` episodes is spent by a learner that runs each point
    ``repeats`` times and asks up to ``points`` points: ``(k, m)`` = episodes per point and
    points, fewer repeats only when the budget's end leaves less than one full point."""
    k = min(repeats, n)
    return k, max(1, min(points, n // k))
