"""The benchmarks' statistics (benchmarks/sample_efficiency/stats.py): the Wilson interval and
the exact McNemar test, pinned against values that do not come from the code under test
(Newcombe's published table, scipy's own Wilson interval, binomial sums by hand)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats as sps

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks" / "sample_efficiency"))

import stats

#: Newcombe, "Two-sided confidence intervals for the single proportion" (Stat. Med. 1998),
#: Table I, method 3 (the Wilson score interval without correction), to his four decimals.
NEWCOMBE = [
    ((81, 263), (0.2553, 0.3662)),
    ((15, 148), (0.0624, 0.1605)),
    ((0, 20), (0.0000, 0.1611)),
    ((1, 29), (0.0061, 0.1718)),
    ((29, 29), (0.8830, 1.0000)),
]


@pytest.mark.parametrize(("counts", "published"), NEWCOMBE)
def test_wilson_interval_matches_newcombes_table(counts: tuple[int, int], published: tuple[float, float]) -> None:
    assert stats.wilson_interval(*counts) == pytest.approx(published, abs=5e-5)


def test_wilson_interval_of_no_trials_is_the_whole_range() -> None:
    assert stats.wilson_interval(0, 0) == (0.0, 1.0)


def test_vectorised_wilson_lower_bound_matches_scipy_on_whole_counts() -> None:
    n = np.repeat(np.arange(1, 41), np.arange(2, 42))
    k = np.concatenate([np.arange(m + 1) for m in range(1, 41)])
    z = float(sps.norm.ppf(0.975))
    expected = [sps.binomtest(int(a), int(b)).proportion_ci(method="wilson").low for a, b in zip(k, n, strict=True)]
    np.testing.assert_allclose(stats.wilson_lower(k.astype(float), n.astype(float), z), expected, rtol=0, atol=1e-12)


def test_vectorised_wilson_lower_bound_takes_fractional_counts_between_whole_ones() -> None:
    # Kernel-weighted counts: 2.5 successes in 5 lie between 2/5 and 3/5 (the bound grows with
    # the rate at a fixed count), and the bound is below the rate itself.
    low = stats.wilson_lower(np.array([2.0, 2.5, 3.0]), np.array([5.0, 5.0, 5.0]), 1.96)
    assert low[0] < low[1] < low[2]
    assert low[1] < 0.5


def paired(only_first: int, only_second: int, both: int, neither: int) -> tuple[list[bool], list[bool]]:
    """Two paired outcome lists with the given counts of each kind of pair, interleaved."""
    pairs = [(True, False)] * only_first + [(False, True)] * only_second + [(True, True)] * both + [(False, False)] * neither
    order = np.random.default_rng(0).permutation(len(pairs))
    return [pairs[i][0] for i in order], [pairs[i][1] for i in order]


@pytest.mark.parametrize(
    ("only_first", "only_second", "p"),
    [
        # Two-sided: twice the lower tail of Binomial(n, 1/2) at the smaller discordant count.
        (9, 1, 2 * (math.comb(10, 0) + math.comb(10, 1)) / 2**10),  # 22 / 1024
        (3, 12, 2 * sum(math.comb(15, i) for i in range(4)) / 2**15),  # 1152 / 32768
        (4, 4, 1.0),
        (0, 0, 1.0),
    ],
)
def test_mcnemar_exact_is_the_binomial_test_of_the_discordant_pairs(only_first: int, only_second: int, p: float) -> None:
    # The concordant pairs (both succeed, neither does) carry no information and must not count.
    a, b = paired(only_first, only_second, both=30, neither=7)
    result = stats.mcnemar_exact(a, b)
    assert (result["only_first"], result["only_second"]) == (only_first, only_second)
    assert result["p_two_sided"] == pytest.approx(p, rel=1e-12)
    assert stats.mcnemar_exact(b, a)["p_two_sided"] == pytest.approx(p, rel=1e-12)


def test_mcnemar_exact_refuses_unpaired_outcomes() -> None:
    with pytest.raises(ValueError, match="different lengths"):
        stats.mcnemar_exact([True, False], [True])
