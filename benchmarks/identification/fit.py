"""The fit (issue #30, step 2): Bayesian optimisation of a noisy objective over the unit cube of
the few unknowns the screening kept (BoTorch: a GP with a learnt noise level, qLogNEI).

The objective is evaluated on a different seed at each point, so its sampling noise is in the GP's
noise term rather than frozen into the surface; the answer is the evaluated point of lowest
posterior mean, not the lowest single draw, which on a noisy objective is mostly luck.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class FitResult:
    """A finished fit.

    Attributes:
        best: the unit-cube point of lowest posterior mean among those evaluated.
        best_mean, best_sd: the posterior mean and standard deviation of the objective there.
        x: every point evaluated, `(n, d)`, in order.
        y: the objective at each.
    """

    best: NDArray[np.float64]
    best_mean: float
    best_sd: float
    x: NDArray[np.float64]
    y: NDArray[np.float64]


def _posterior(x: NDArray[np.float64], y: NDArray[np.float64]) -> object:
    import torch
    from botorch.fit import fit_gpytorch_mll
    from botorch.models import SingleTaskGP
    from botorch.models.transforms.outcome import Standardize
    from gpytorch.mlls import ExactMarginalLogLikelihood

    train_x = torch.tensor(x, dtype=torch.float64)
    # BoTorch maximises: the GP models the negated objective.
    train_y = torch.tensor(-y, dtype=torch.float64).unsqueeze(-1)
    model = SingleTaskGP(train_x, train_y, outcome_transform=Standardize(m=1))
    fit_gpytorch_mll(ExactMarginalLogLikelihood(model.likelihood, model))
    return model


def minimise(
    objective: Callable[[NDArray[np.float64], int], float],
    dim: int,
    budget: int,
    seed: int,
    n_init: int | None = None,
) -> FitResult:
    """Minimises `objective(u, index)` over [0, 1]^dim with `budget` evaluations: a scrambled
    Sobol start of `n_init` (default 2·dim + 2) points, then one qLogNEI point at a time.

    Raises:
        ValueError: `dim` < 1, or `budget` not above `n_init`.
    """
    import torch
    from botorch.acquisition.logei import qLogNoisyExpectedImprovement
    from botorch.optim import optimize_acqf
    from botorch.sampling import SobolQMCNormalSampler
    from scipy.stats import qmc

    if dim < 1:
        raise ValueError(f"dim = {dim}: must be at least 1")
    n_init = 2 * dim + 2 if n_init is None else n_init
    if budget <= n_init:
        raise ValueError(f"budget = {budget}: must exceed n_init = {n_init}")
    torch.manual_seed(seed)
    start = qmc.Sobol(d=dim, scramble=True, seed=seed).random(n_init)
    xs = [np.asarray(u, dtype=np.float64) for u in start]
    ys = [float(objective(u, i)) for i, u in enumerate(xs)]
    bounds = torch.stack([torch.zeros(dim, dtype=torch.float64), torch.ones(dim, dtype=torch.float64)])
    while len(xs) < budget:
        x, y = np.array(xs), np.array(ys)
        model = _posterior(x, y)
        acq = qLogNoisyExpectedImprovement(
            model,
            X_baseline=torch.tensor(x, dtype=torch.float64),
            sampler=SobolQMCNormalSampler(torch.Size([128]), seed=seed + len(xs)),
            prune_baseline=True,
        )
        candidate, _ = optimize_acqf(acq, bounds=bounds, q=1, num_restarts=8, raw_samples=256)
        u = candidate.detach().numpy()[0].astype(np.float64)
        xs.append(u)
        ys.append(float(objective(u, len(xs) - 1)))
    x, y = np.array(xs), np.array(ys)
    model = _posterior(x, y)
    with torch.no_grad():
        post = model.posterior(torch.tensor(x, dtype=torch.float64))  # type: ignore[attr-defined]
        mean = -post.mean.squeeze(-1).numpy()
        sd = post.variance.squeeze(-1).sqrt().numpy()
    k = int(np.argmin(mean))
    return FitResult(best=x[k], best_mean=float(mean[k]), best_sd=float(sd[k]), x=x, y=y)
