"""The benchmark's statistics over seeds: interquartile mean with bootstrap confidence intervals,
simple regret, and the episodes each run needed to reach a fraction of the reference.

The interquartile mean (IQM, the mean of the middle 50 % of runs) and its stratified bootstrap
confidence interval follow Agarwal et al., "Deep RL at the edge of the statistical precipice"
(NeurIPS 2021, the ``rliable`` library): the IQM is robust to a few failed seeds like the median
but uses half of the runs instead of one or two, so ten seeds give a usable interval. Each table
of the benchmark is one task, so the bootstrap has one stratum, and resampling the seeds with
replacement is the stratified bootstrap of ``rliable`` for one task; ``scipy.stats.bootstrap``
does it (percentile intervals: the IQM of 0/1-heavy success rates is often flat, where BCa's
jackknife degenerates).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import stats as sps

#: Bootstrap resamples per interval.
N_RESAMPLES = 2000
#: The confidence level of every interval.
CONFIDENCE = 0.95


def iqm(values: Any, axis: int = -1) -> Any:
    """The interquartile mean: the mean of the values between the 25th and 75th percentiles
    (``scipy.stats.trim_mean`` with 25 % cut from each end)."""
    return sps.trim_mean(np.asarray(values, dtype=np.float64), 0.25, axis=axis)


def iqm_ci(values: Sequence[float], seed: int) -> tuple[float, float, float]:
    """``(iqm, low, high)``: the IQM over runs and its 95 % bootstrap interval (percentile method,
    :data:`N_RESAMPLES` resamples of the runs, seeded). One run has no interval (low = high)."""
    x = np.asarray(values, dtype=np.float64)
    point = float(iqm(x))
    if len(x) < 2 or np.all(x == x[0]):
        return point, point, point
    result = sps.bootstrap(
        (x,),
        iqm,
        n_resamples=N_RESAMPLES,
        confidence_level=CONFIDENCE,
        method="percentile",
        vectorized=True,
        rng=np.random.default_rng(seed),
    )
    return point, float(result.confidence_interval.low), float(result.confidence_interval.high)


def first_reaching(episodes: Sequence[int], values: Sequence[float], threshold: float) -> float:
    """The first episode count whose value reaches ``threshold``; ``inf`` if none does."""
    for e, v in zip(episodes, values, strict=True):
        if not math.isnan(v) and v >= threshold:
            return float(e)
    return math.inf


def ecdf(samples: Sequence[float]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The empirical CDF of ``samples`` (``inf`` = never) as step points ``(x, fraction)``: the
    fraction of runs that reached the mark with at most ``x`` episodes."""
    x = np.sort(np.asarray([s for s in samples if math.isfinite(s)], dtype=np.float64))
    n = len(samples)
    return x, np.arange(1, len(x) + 1, dtype=np.float64) / max(n, 1)


def separated(a: tuple[float, float, float], b: tuple[float, float, float]) -> bool:
    """Whether interval ``a`` (point, low, high) lies wholly above interval ``b``."""
    return a[1] > b[2]
