"""Gaussian-process Bayesian optimisation with BoTorch."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bottlegym import derive_seed

from .base import AskTellLearner, repeats_and_points
from .spec import TaskSpec


def beta_posterior(total: NDArray[np.float64], n: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Mean and variance of a rate's Beta(1 + s, 1 + n - s) posterior from ``s`` = ``total``
    successes (or summed outcomes in [0, 1]) out of ``n`` episodes: how a point's successes out
    of n become one noisy observation with a known variance (never 0, even at 0/n or n/n)."""
    a, b = 1.0 + total, 1.0 + n - total
    mean = a / (a + b)
    return mean, a * b / ((a + b) ** 2 * (a + b + 1.0))


@dataclass
class BoTorchLearner(AskTellLearner):
    """Gaussian-process Bayesian optimisation with BoTorch: ``SingleTaskGP`` with a known,
    per-point noise and ``qLogNoisyExpectedImprovement``.

    Each point is run ``episodes_per_point`` times; its successes out of n (Pick-Up: summed
    outcomes) enter the GP as the mean of their Beta posterior with that posterior's variance
    as the observation noise (``train_Yvar``), so 0/2 and 2/2 are uncertain observations, not
    exact ones. The first ``n_init`` points are a scrambled Sobol design (seeded); after that
    each round fits the GP's hyperparameters (``fit_gpytorch_mll``) and picks ``q`` points by
    maximising qLogNEI (``optimize_acqf``, ``num_restarts`` starts from ``raw_samples``
    candidates). The recommendation is the tried point of highest posterior mean (the usual
    choice for noisy BO; the best observed value would be the luckiest point).

    Args:
        episodes_per_point: episodes per point.
        q: points per round (their episodes run in parallel).
        n_init: points of the initial Sobol design.
        num_restarts, raw_samples: ``optimize_acqf``'s settings.
    """

    name = "GP-BO (BoTorch)"

    episodes_per_point: int = 2
    q: int = 4
    n_init: int = 8
    num_restarts: int = 4
    raw_samples: int = 128

    def __post_init__(self) -> None:
        # Not a setting one chooses, but one the results should name (``settings()``).
        self.kernel = "Matern52, lengthscale prior Gamma(3, 6)"
        self.batch = self.q * self.episodes_per_point

    def start(self, task: TaskSpec, seed: int) -> None:
        """Seeds torch and draws the Sobol design."""
        import torch
        from torch.quasirandom import SobolEngine

        torch.set_num_threads(1)  # the cores belong to the Rust threads
        torch.manual_seed(int(derive_seed(seed, 0) % 2**63))
        self._torch = torch
        self._d = task.dim
        self._seed = seed
        self._round = 0
        self._init = SobolEngine(task.dim, scramble=True, seed=int(derive_seed(seed, 1) % 2**31)).draw(self.n_init)
        self._init = self._init.to(torch.float64)
        self._x: list[NDArray[np.float64]] = []  # unit cube, one row per point
        self._s: list[float] = []
        self._n: list[float] = []
        self._model: Any = None
        self._pending = 0

    def ask(self, n: int) -> NDArray[np.float64]:
        """The next Sobol points, or the next qLogNEI batch; each repeated."""
        k, m = repeats_and_points(n, self.episodes_per_point, self.q)
        done = len(self._x)
        if done < self.n_init:
            unit = self._init[done : done + m].numpy()
        else:
            unit = self._next_batch(m)
        self._pending = len(unit)
        return np.repeat(2.0 * unit - 1.0, k, axis=0)

    def _fit(self) -> Any:
        from botorch.fit import fit_gpytorch_mll
        from botorch.models import SingleTaskGP
        from botorch.models.transforms.outcome import Standardize
        from gpytorch.kernels import MaternKernel, ScaleKernel
        from gpytorch.mlls import ExactMarginalLogLikelihood
        from gpytorch.priors import GammaPrior

        torch = self._torch
        x = torch.tensor(np.array(self._x), dtype=torch.float64)
        mean, var = beta_posterior(np.array(self._s), np.array(self._n))
        y = torch.tensor(mean, dtype=torch.float64).unsqueeze(-1)
        yvar = torch.tensor(var, dtype=torch.float64).unsqueeze(-1)
        # Matérn-5/2 with a Gamma(3, 6) lengthscale prior (mode 1/3 of the unit cube), BoTorch's
        # default before 0.12: the newer dimension-scaled prior (median ≈ 6 cube widths in 2-3
        # dimensions) smooths a success peak a fifth of the box wide into a trend to an edge.
        kernel = ScaleKernel(MaternKernel(nu=2.5, ard_num_dims=self._d, lengthscale_prior=GammaPrior(3.0, 6.0)),
                             outputscale_prior=GammaPrior(2.0, 0.15))
        model = SingleTaskGP(x, y, train_Yvar=yvar, covar_module=kernel, outcome_transform=Standardize(m=1))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # optimiser chatter on flat 0/1 data
            fit_gpytorch_mll(ExactMarginalLogLikelihood(model.likelihood, model))
        return model

    def _next_batch(self, m: int) -> NDArray[np.float64]:
        from botorch.acquisition.logei import qLogNoisyExpectedImprovement
        from botorch.optim import optimize_acqf
        from botorch.sampling import SobolQMCNormalSampler

        torch = self._torch
        model = self._fit()
        self._round += 1
        x = torch.tensor(np.array(self._x), dtype=torch.float64)
        sampler = SobolQMCNormalSampler(torch.Size([128]), seed=int(derive_seed(self._seed, 100 + self._round) % 2**31))
        acqf = qLogNoisyExpectedImprovement(model, X_baseline=x, sampler=sampler, prune_baseline=True)
        bounds = torch.stack([torch.zeros(self._d, dtype=torch.float64), torch.ones(self._d, dtype=torch.float64)])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            candidates, _ = optimize_acqf(acqf, bounds=bounds, q=m, num_restarts=self.num_restarts, raw_samples=self.raw_samples)
        return candidates.detach().numpy()

    def tell(self, normalized: NDArray[np.float64], outcomes: NDArray[np.float64]) -> None:
        """Adds each point's successes out of n."""
        m = self._pending
        k = len(normalized) // m
        for j in range(m):
            self._x.append((normalized[j * k] + 1.0) / 2.0)
            self._s.append(float(np.sum(outcomes[j * k : (j + 1) * k])))
            self._n.append(float(k))
        self._model = None

    def recommend(self) -> NDArray[np.float64]:
        """The tried point of highest posterior mean (a Sobol point before any data)."""
        if not self._x:
            return 2.0 * self._init[0].numpy() - 1.0
        if len(self._x) < 2:
            return 2.0 * self._x[0] - 1.0
        torch = self._torch
        model = self._fit()
        x = torch.tensor(np.array(self._x), dtype=torch.float64)
        with torch.no_grad():
            mean = model.posterior(x).mean.squeeze(-1).numpy()
        return 2.0 * self._x[int(np.argmax(mean))] - 1.0
