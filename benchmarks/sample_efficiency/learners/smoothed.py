"""The recommendation rule of samplers without a model of their own (random search, TPE)."""

from __future__ import annotations

import numpy as np
import stats
from numpy.typing import NDArray


def smoothed_best(
    x: NDArray[np.float64], y: NDArray[np.float64], bandwidth: NDArray[np.float64], z: float = 1.96
) -> NDArray[np.float64]:
    """The tried point whose kernel-smoothed outcome has the highest Wilson lower bound.

    Every tried point ``x_i`` gets Gaussian-kernel-weighted counts n_i = Σ_j K(x_i, x_j) and
    s_i = Σ_j K(x_i, x_j) y_j (bandwidth per axis, normalized units), and the recommendation is
    the argmax of the Wilson lower bound of s_i / n_i (the WS-KDE idea of Sørensen et al. 2020).
    Why not the raw best: with one noisy 0/1 episode per point the raw argmax is just the first
    success (the winner's curse); the lower bound prefers points whose neighbourhood succeeds
    repeatedly.
    """
    x = np.atleast_2d(x)
    out_idx = 0
    best = -np.inf
    # Blocks keep the n × n kernel matrix small for a few thousand points.
    for start in range(0, len(x), 512):
        block = x[start : start + 512]
        d2 = (((block[:, None, :] - x[None, :, :]) / bandwidth) ** 2).sum(-1)
        k = np.exp(-0.5 * d2)
        score = stats.wilson_lower(k @ y, k.sum(1), z)
        i = int(np.argmax(score))
        if score[i] > best:
            best, out_idx = float(score[i]), start + i
    return x[out_idx].copy()
