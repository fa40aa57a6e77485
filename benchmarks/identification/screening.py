"""Screening (issue #30, step 1): Morris elementary effects over the unknowns' unit cube, with
SALib, to find the few unknowns that move the features before any is fitted.

μ* (Campolongo et al. 2007: the mean absolute elementary effect) ranks an input's influence on an
output; σ large against μ* marks interactions or a non-linear effect. An input whose μ* lies below
the output's sampling noise (the spread of the same θ over seeds) moves nothing measurable.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class MorrisResult:
    """The elementary effects of each input on each output.

    Attributes:
        names: the inputs, in the order of `mu_star` and `sigma`'s rows.
        outputs: the outputs, in the order of their columns.
        mu_star: `(inputs, outputs)` mean absolute elementary effect (per unit of the input's
            range).
        mu_star_conf: its bootstrap 95 % half-width.
        sigma: `(inputs, outputs)` standard deviation of the elementary effects.
        samples: the unit-cube points evaluated, `(n, inputs)`.
        values: the outputs there, `(n, outputs)`.
    """

    names: tuple[str, ...]
    outputs: tuple[str, ...]
    mu_star: NDArray[np.float64]
    mu_star_conf: NDArray[np.float64]
    sigma: NDArray[np.float64]
    samples: NDArray[np.float64]
    values: NDArray[np.float64]

    def ranking(self, output: str) -> list[tuple[str, float]]:
        """The inputs by μ* on `output`, largest first."""
        j = self.outputs.index(output)
        order = np.argsort(-self.mu_star[:, j], kind="stable")
        return [(self.names[i], float(self.mu_star[i, j])) for i in order]


def morris_samples(names: Sequence[str], trajectories: int, seed: int, levels: int = 4) -> NDArray[np.float64]:
    """The Morris design on the unit cube: `trajectories × (len(names) + 1)` points.

    Raises:
        ValueError: fewer than 2 trajectories or inputs, or an odd `levels`.
    """
    from SALib.sample import morris

    if trajectories < 2 or len(names) < 2:
        raise ValueError(f"trajectories = {trajectories}, inputs = {len(names)}: both must be at least 2")
    if levels % 2:
        raise ValueError(f"levels = {levels}: must be even (Morris' Δ = levels / (2 (levels − 1)))")
    problem = {"num_vars": len(names), "names": list(names), "bounds": [[0.0, 1.0]] * len(names)}
    out: NDArray[np.float64] = morris.sample(problem, trajectories, num_levels=levels, seed=seed)
    return out


def morris_screen(
    names: Sequence[str],
    outputs: Sequence[str],
    evaluate: Callable[[NDArray[np.float64], int], Sequence[float]],
    trajectories: int,
    seed: int,
    levels: int = 4,
) -> MorrisResult:
    """Screens `evaluate(u, index)` (one output per name in `outputs`) over the Morris design."""
    from SALib.analyze import morris

    x = morris_samples(names, trajectories, seed, levels)
    y = np.array([list(evaluate(u, i)) for i, u in enumerate(x)], dtype=np.float64)
    problem = {"num_vars": len(names), "names": list(names), "bounds": [[0.0, 1.0]] * len(names)}
    mu_star = np.zeros((len(names), len(outputs)))
    conf = np.zeros_like(mu_star)
    sigma = np.zeros_like(mu_star)
    for j in range(len(outputs)):
        a = morris.analyze(problem, x, y[:, j], num_levels=levels, seed=seed)
        mu_star[:, j] = a["mu_star"]
        conf[:, j] = a["mu_star_conf"]
        sigma[:, j] = a["sigma"]
    return MorrisResult(tuple(names), tuple(outputs), mu_star, conf, sigma, x, y)
