"""Optuna's TPE sampler with the smoothed recommendation."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bottlegym import derive_seed

from .base import AskTellLearner, repeats_and_points
from .smoothed import smoothed_best
from .spec import TaskSpec


@dataclass
class TpeLearner(AskTellLearner):
    """Optuna's TPE sampler (seeded, multivariate) over the normalized box, one trial =
    ``episodes_per_trial`` episodes, value = mean outcome (maximised).

    Trials are asked in batches of ``parallel`` with the constant-liar strategy so that their
    episodes run in parallel. The recommendation is :func:`smoothed_best` over all trials (each
    trial weighted by its episodes), not Optuna's ``best_trial``, which with one 0/1 episode
    per trial is merely the first success.

    Args:
        n_startup_trials: random trials before TPE (Optuna's default 10).
        episodes_per_trial: episodes per trial.
        parallel: trials per batch.
        bandwidth_steps, z: the recommendation rule's bandwidth (paper lattice steps) and z.
    """

    name = "TPE (Optuna)"

    n_startup_trials: int = 10
    episodes_per_trial: int = 1
    parallel: int = 4
    bandwidth_steps: float = 2.0
    z: float = 1.96

    def __post_init__(self) -> None:
        self.batch = self.parallel * self.episodes_per_trial

    def start(self, task: TaskSpec, seed: int) -> None:
        """Creates a seeded in-memory study."""
        import optuna

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        with warnings.catch_warnings():
            # multivariate and constant_liar are flagged experimental; both are long-standing.
            warnings.simplefilter("ignore")
            sampler = optuna.samplers.TPESampler(
                n_startup_trials=self.n_startup_trials,
                multivariate=True,
                constant_liar=True,
                seed=int(derive_seed(seed, 0) % 2**32),
            )
        self._study = optuna.create_study(direction="maximize", sampler=sampler)
        self._seed = seed
        self._d = task.dim
        self._h = task.paper_steps_normalized() * self.bandwidth_steps
        self._trials: list[Any] = []
        self._x: list[NDArray[np.float64]] = []
        self._y: list[float] = []

    def ask(self, n: int) -> NDArray[np.float64]:
        """Up to ``parallel`` trials, each repeated ``episodes_per_trial`` times."""
        import optuna

        k, m = repeats_and_points(n, self.episodes_per_trial, self.parallel)
        rows = []
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            for _ in range(m):
                trial = self._study.ask()
                self._trials.append(trial)
                rows.append([trial.suggest_float(f"u{i}", -1.0, 1.0) for i in range(self._d)])
        return np.repeat(np.array(rows), k, axis=0)

    def tell(self, normalized: NDArray[np.float64], outcomes: NDArray[np.float64]) -> None:
        """Tells each pending trial its mean outcome."""
        m = len(self._trials)
        k = len(normalized) // m
        for j, trial in enumerate(self._trials):
            value = float(np.mean(outcomes[j * k : (j + 1) * k]))
            self._study.tell(trial, value)
        self._trials = []
        self._x.append(normalized)
        self._y.extend(float(v) for v in outcomes)

    def recommend(self) -> NDArray[np.float64]:
        """The smoothed best tried point (a seeded random point before any trial)."""
        if not self._x:
            return np.random.default_rng(derive_seed(self._seed, 2)).uniform(-1.0, 1.0, size=self._d)
        return smoothed_best(np.concatenate(self._x), np.asarray(self._y), self._h, self.z)
