"""The benchmarks' statistics, one module for every benchmark folder and the tests.

Over seeds (the sample-efficiency benchmark): interquartile mean with bootstrap confidence
intervals, simple regret, and the episodes each run needed to reach a fraction of the reference.
Over episodes (every benchmark that counts successes): Wilson score intervals of a success rate
and the exact McNemar test of two policies judged on the same episodes.

The interquartile mean (IQM, the mean of the middle 50 % of runs) and its stratified bootstrap
confidence interval follow Agarwal et al., "Deep RL at the edge of the statistical precipice"
(NeurIPS 2021, the ``rliable`` library): the IQM is robust to a few failed seeds like the median
but uses half of the runs instead of one or two, so ten seeds give a usable interval. Each table
of the benchmark is one task, so the bootstrap has one stratum, and resampling the seeds with
replacement is the stratified bootstrap of ``rliable`` for one task; ``scipy.stats.bootstrap``
does it (percentile intervals: the IQM of 0/1-heavy success rates is often flat, where BCa's
jackknife degenerates).

The Wilson interval and the McNemar test are scipy's (``binomtest``), except the vectorised
Wilson lower bound that the learners rank thousands of kernel-weighted points by: their counts
are fractional, which ``binomtest`` refuses, so it is the closed form (tested against scipy on
whole counts).

It lives beside the sample-efficiency harness, whose folder its importers elsewhere (``control/``,
the tests) put on ``sys.path``: ``benchmarks/`` itself on the path would let its ``ray/`` folder
pass for the ``ray`` package where that is not installed (a namespace package imports).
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


def wilson_interval(successes: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The Wilson score interval of ``successes`` out of ``n`` trials (``(0, 1)`` for none)."""
    if n == 0:
        return 0.0, 1.0
    ci = sps.binomtest(int(successes), int(n)).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)


def wilson_lower(successes: Any, n: Any, z: float) -> NDArray[np.float64]:
    """The Wilson score lower bound, elementwise, of rates from counts that may be fractional
    (kernel-weighted); ``z`` is the normal quantile (1.96 for 95 %)."""
    n = np.maximum(np.asarray(n, dtype=np.float64), 1e-12)
    p = np.clip(np.asarray(successes, dtype=np.float64) / n, 0.0, 1.0)
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * np.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return centre - half


def mcnemar_exact(a: Sequence[bool], b: Sequence[bool]) -> dict[str, Any]:
    """The exact two-sided McNemar test of paired outcomes (``a[i]`` and ``b[i]`` on the same
    episode): the binomial test of the discordant pairs at 1/2. Returns how many episodes only
    ``a`` (``only_first``) and only ``b`` (``only_second``) succeeded in, and ``p_two_sided``."""
    if len(a) != len(b):
        raise ValueError(f"paired outcomes of different lengths: {len(a)} and {len(b)}")
    only_a = sum(1 for x, y in zip(a, b, strict=True) if x and not y)
    only_b = sum(1 for x, y in zip(a, b, strict=True) if y and not x)
    n = only_a + only_b
    p = 1.0 if n == 0 else float(sps.binomtest(only_a, n, 0.5).pvalue)
    return {"only_first": only_a, "only_second": only_b, "p_two_sided": p}
