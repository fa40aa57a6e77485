"""Learners of the sample-efficiency benchmark and the one interface they share.

A learner is anything with a ``name`` and a ``run(oracle, checkpoints, seed)`` generator that
yields :class:`Checkpoint` objects: "after ``episodes`` training episodes, I recommend this". The
harness evaluates every recommendation on the same held-out episodes (common random numbers) and
never shows those episodes to the learner. A recommendation is either a fixed parameter set
(:class:`FixedParams`, SI units) or an observation-dependent policy with stable-baselines3's
``predict`` (:class:`PolicyRecommendation`); both are judged through the same vector environment.

Most parameter learners are easiest to write as :class:`AskTellLearner` subclasses: implement
``start``, ``ask``, ``tell`` and ``recommend``; the base class spends the budget through the
oracle and yields at every checkpoint. See ``README.md`` in this directory for an example.

Parameters inside learners are *normalized* to the action box [-1, 1]^d (the environments'
action space, linear in the physical ranges) unless a name says ``physical``.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

import bottlegym
from bottlegym import _bottlegym, agents, derive_seed

#: The gymnasium id of each task (v1: the fidelity presets; the preset is a keyword).
ENV_IDS = {"peg_in_hole": "bottlegym/PegInHole-v1", "pick_up": "bottlegym/PickUp-v1"}

#: The presets the benchmark runs on (``bottlegym`` presets with a recorded full reproduction).
PRESETS = ("paper", "robot")

#: The paper's lattice steps per task in SI units (Pick-Up 2.5 mm, 2.5 mm, 2.5°; Peg-in-Hole
#: 5 mm, 2°), used as kernel bandwidths by the smoothed recommendation rule.
PAPER_STEPS = {t: tuple(axis[2] for axis in agents.paper_facts(t)["lattice"]) for t in ("pick_up", "peg_in_hole")}

#: How far the ``offset`` box moves each axis of the paper's box, as a fraction of its width.
BOX_SHIFT = 1.0 / 3.0

#: The action box the benchmark uses per task. Pick-Up: ``offset``, the paper's box moved up by
#: a third of its width on every axis, because on the ``paper`` preset the centre of the paper's
#: box already succeeds in every held-out episode (1.000 against the reference's 0.995): a
#: benchmark where the untrained centre wins cannot rank learners. Peg-in-Hole: the paper's box
#: (its bounds are fixed in the environment); its centre scores 85 % of the reference, below the
#: 90 % and 95 % marks, and its optimum lies near the Φ edge. The harness measures and prints
#: both checks on every run (``report.md``, "Is the benchmark hard enough?").
BENCHMARK_BOX = {"pick_up": "offset", "peg_in_hole": "paper"}


def box_config(task: str, box: str) -> dict[str, Any] | None:
    """The configuration override that sets the action box ``box`` (``"paper"``: none).

    Raises:
        ValueError: an unknown box, or ``offset`` for Peg-in-Hole (whose bounds are fixed).
    """
    if box == "paper":
        return None
    if box != "offset" or task != "pick_up":
        raise ValueError(f"box {box!r} for {task}: expected 'paper', or 'offset' for pick_up")
    bounds = {}
    env = bottlegym.PickUpEnv()
    low, high = (np.asarray(env.to_physical(np.full(3, v)), dtype=np.float64) for v in (-1.0, 1.0))
    env.close()
    for i, name in enumerate(_bottlegym.task_parameter_names("pick_up")):
        shift = BOX_SHIFT * (high[i] - low[i])
        lo, hi = low[i] + shift, high[i] + shift
        if name.endswith("_rad"):
            bounds[name[: -len("_rad")] + "_deg"] = [math.degrees(lo), math.degrees(hi)]
        else:
            bounds[name] = [lo, hi]
    return {"action_bounds": bounds}


class BudgetExceeded(RuntimeError):
    """A learner asked the oracle for more episodes than its budget allows."""


# --------------------------------------------------------------------------------------------
# Tasks and the training-episode oracle
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TaskSpec:
    """A task's name, gymnasium id, preset and action box.

    Attributes:
        name: ``"pick_up"`` or ``"peg_in_hole"``.
        env_id: the gymnasium id.
        parameter_names: the physical parameters, SI units, in action order.
        low, high: the physical bounds of the action box.
        preset: the environments' preset (``"paper"`` or ``"robot"``).
        box: the action box's name (``"paper"`` or ``"offset"``, see :data:`BENCHMARK_BOX`).
        config: the configuration override that sets the box (``None`` for the paper's).
    """

    name: str
    env_id: str
    parameter_names: tuple[str, ...]
    low: NDArray[np.float64]
    high: NDArray[np.float64]
    preset: str = "paper"
    box: str = "paper"
    config: dict[str, Any] | None = None

    @classmethod
    def create(cls, name: str, preset: str = "paper", box: str | None = None) -> TaskSpec:
        """The spec of task ``name`` on ``preset`` with action box ``box`` (``None``: the
        benchmark's, :data:`BENCHMARK_BOX`), read from its environment's action box."""
        if name not in ENV_IDS:
            raise ValueError(f"unknown task {name!r}; expected one of {sorted(ENV_IDS)}")
        box = BENCHMARK_BOX[name] if box is None else box
        config = box_config(name, box)
        kwargs: dict[str, Any] = {"preset": preset} if config is None else {"preset": preset, "config": config}
        env = bottlegym.PegInHoleEnv(**kwargs) if name == "peg_in_hole" else bottlegym.PickUpEnv(**kwargs)
        names = tuple(_bottlegym.task_parameter_names(name))
        low = np.asarray(env.to_physical(-np.ones(len(names))), dtype=np.float64)
        high = np.asarray(env.to_physical(np.ones(len(names))), dtype=np.float64)
        env.close()
        return cls(name, ENV_IDS[name], names, low, high, preset, box, config)

    def env_kwargs(self) -> dict[str, Any]:
        """The keywords that make an environment of this preset and box."""
        return {"preset": self.preset} if self.config is None else {"preset": self.preset, "config": self.config}

    def contains(self, physical: Any) -> bool:
        """Whether SI parameters lie in the box (edges included, to float round-off)."""
        p = np.asarray(physical, dtype=np.float64)
        tol = 1e-9 * (self.high - self.low)
        return bool(np.all(p >= self.low - tol) and np.all(p <= self.high + tol))

    @property
    def dim(self) -> int:
        """The number of parameters."""
        return len(self.parameter_names)

    def to_physical(self, normalized: Any) -> NDArray[np.float64]:
        """Maps normalized actions ``(..., d)`` in [-1, 1] onto SI parameters (clipping first)."""
        u = np.clip(np.asarray(normalized, dtype=np.float64), -1.0, 1.0)
        return self.low + (u + 1.0) * 0.5 * (self.high - self.low)

    def to_normalized(self, physical: Any) -> NDArray[np.float64]:
        """Maps SI parameters ``(..., d)`` onto the normalized box [-1, 1]."""
        p = np.asarray(physical, dtype=np.float64)
        return 2.0 * (p - self.low) / (self.high - self.low) - 1.0

    def paper_steps_normalized(self) -> NDArray[np.float64]:
        """The paper's lattice steps in normalized units (2 · step / range)."""
        return 2.0 * np.asarray(PAPER_STEPS[self.name]) / (self.high - self.low)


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


# --------------------------------------------------------------------------------------------
# Recommendations and the learner interface
# --------------------------------------------------------------------------------------------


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


# --------------------------------------------------------------------------------------------
# Shared recommendation rule for samplers without a model of their own
# --------------------------------------------------------------------------------------------


def wilson_lower(successes: NDArray[np.float64], n: NDArray[np.float64], z: float) -> NDArray[np.float64]:
    """Wilson score lower bound of a rate from (possibly fractional, kernel-weighted) counts."""
    n = np.maximum(n, 1e-12)
    p = np.clip(successes / n, 0.0, 1.0)
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * np.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return centre - half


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
        score = wilson_lower(k @ y, k.sum(1), z)
        i = int(np.argmax(score))
        if score[i] > best:
            best, out_idx = float(score[i]), start + i
    return x[out_idx].copy()


# --------------------------------------------------------------------------------------------
# The learners
# --------------------------------------------------------------------------------------------


def _grid_dict(spec: TaskSpec, steps: Sequence[float]) -> dict[str, tuple[float, float, float]]:
    """A ``KdeGridSearch`` grid over the task's whole box with the given SI steps (both ends kept)."""
    return {
        name: (float(lo), float(hi), float(step))
        for name, lo, hi, step in zip(spec.parameter_names, spec.low, spec.high, steps, strict=True)
    }


@dataclass(frozen=True)
class GridVariant:
    """One exhaustive grid run: a lattice (``"paper"`` or SI steps) and repetitions per set.

    ``recorded`` names a recorded ``bottlegym reproduce`` report whose optimum is used instead of
    running the grid (the 157,250-episode Pick-Up paper grid is far too costly to rerun).
    """

    label: str
    grid: str | tuple[float, ...]
    repetitions: int
    sets: int
    recorded: str | None = None

    @property
    def episodes(self) -> int:
        """Episodes one run of the variant costs."""
        return self.sets * self.repetitions


def default_grid_ladder(task: str, recorded_report: str | None = None) -> list[GridVariant]:
    """The grid + KDE variants per task, cheapest first (coarser grids and fewer repetitions).

    Peg-in-Hole: 20 mm × 15° (4 × 7) and 10 mm × 10° (7 × 10) lattices once each, then the
    paper's 13 × 46 lattice with 1, 2 and 5 repetitions (5 = the paper's 2,990 episodes).
    Pick-Up: 20 mm × 20 mm × 15° (3 × 4 × 7) with 1 and 3 repetitions, 10 mm × 10 mm × 10°
    (5 × 7 × 10) with 1 and 3, 5 mm × 5 mm × 5° (9 × 13 × 19) once, and the paper's grid × 10
    taken from the recorded full reproduction.
    """
    deg = math.radians
    if task == "peg_in_hole":
        return [
            GridVariant("4x7 x1", (0.02, deg(15)), 1, 28),
            GridVariant("7x10 x1", (0.01, deg(10)), 1, 70),
            GridVariant("paper 13x46 x1", "paper", 1, 598),
            GridVariant("paper 13x46 x2", "paper", 2, 598),
            GridVariant("paper 13x46 x5", "paper", 5, 598),
        ]
    ladder = [
        GridVariant("3x4x7 x1", (0.02, 0.02, deg(15)), 1, 84),
        GridVariant("3x4x7 x3", (0.02, 0.02, deg(15)), 3, 84),
        GridVariant("5x7x10 x1", (0.01, 0.01, deg(10)), 1, 350),
        GridVariant("5x7x10 x3", (0.01, 0.01, deg(10)), 3, 350),
        GridVariant("9x13x19 x1", (0.005, 0.005, deg(5)), 1, 2223),
    ]
    if recorded_report is not None:
        ladder.append(GridVariant("paper 17x25x37 x10 (recorded)", "paper", 10, 15725, recorded_report))
    return ladder


class GridKdeLearner:
    """The paper's exhaustive grid + KDE (``bottlegym.agents.KdeGridSearch``) as a ladder of
    independent runs.

    Every variant of the ladder runs from scratch with its own seed and yields its KDE optimum
    with ``episodes`` = that variant's cost. The curve is therefore a set of points, one per
    variant, each the cost a user would pay choosing that variant up front (costs are not
    summed), and it ignores the checkpoints: the variants are the grid's checkpoints. Variants
    marked ``recorded`` are read from the recorded report (one seed only; every run yields the
    same recorded optimum).

    Args:
        ladder: the variants, cheapest first (:func:`default_grid_ladder`).
        threads: Rust worker threads, 0 for one per core.
        max_episodes: skip variants costing more (``None``: run the whole ladder).
    """

    name = "grid+KDE"

    def __init__(self, ladder: Sequence[GridVariant], threads: int = 0, max_episodes: int | None = None) -> None:
        self.ladder = sorted(ladder, key=lambda v: v.episodes)
        self.threads = threads
        self.max_episodes = max_episodes

    def settings(self) -> dict[str, Any]:
        """The ladder, for the results file."""
        return {
            "ladder": [{"label": v.label, "episodes": v.episodes, "recorded": v.recorded} for v in self.ladder],
            "max_episodes": self.max_episodes,
        }

    def run(self, oracle: Oracle, checkpoints: Sequence[int], seed: int) -> Iterator[Checkpoint]:
        """Yields one checkpoint per variant (``checkpoints`` is not used, see the class)."""
        import json

        task = oracle.task.name
        for index, variant in enumerate(self.ladder):
            if variant.recorded is not None:
                with open(variant.recorded, encoding="utf-8") as handle:
                    recorded = json.load(handle)
                if recorded.get("preset", "v0") != oracle.task.preset:
                    raise ValueError(f"{variant.recorded} was run on preset {recorded.get('preset')!r}, not {oracle.task.preset!r}")
                optimum = recorded[task]["optimum"]
                params = np.array([_optimum_value(optimum, n) for n in oracle.task.parameter_names])
                yield Checkpoint(variant.episodes, FixedParams(params), {"variant": variant.label, "recorded": True})
                continue
            if self.max_episodes is not None and variant.episodes > self.max_episodes:
                continue
            grid = variant.grid if isinstance(variant.grid, str) else _grid_dict(oracle.task, variant.grid)
            search = agents.KdeGridSearch(
                task, grid=grid, repetitions=variant.repetitions, threads=self.threads, **oracle.task.env_kwargs()
            )
            # Each variant is its own run: its seed derives from the run's seed and its index.
            result = search.run(seed=derive_seed(seed, index))
            if result.episodes != variant.episodes:
                raise RuntimeError(f"{variant.label}: expected {variant.episodes} episodes, ran {result.episodes}")
            yield Checkpoint(
                variant.episodes,
                FixedParams(np.asarray(result.optimum_params, dtype=np.float64)),
                {"variant": variant.label, "warnings": list(result.warnings)},
            )


def _optimum_value(optimum: Mapping[str, float], name: str) -> float:
    """A parameter from a report's optimum, whose angles are stored in degrees."""
    if name in optimum:
        return float(optimum[name])
    return math.radians(float(optimum[name[: -len("_rad")] + "_deg"]))


class RandomSearchLearner(AskTellLearner):
    """Uniform random search: one episode per uniformly drawn point of the box; the
    recommendation is :func:`smoothed_best` with a bandwidth of ``bandwidth_steps`` paper
    lattice steps.

    Args:
        bandwidth_steps: kernel bandwidth in units of the paper's lattice steps.
        z: the Wilson bound's z.
        batch: points per batch.
    """

    name = "random search"

    def __init__(self, bandwidth_steps: float = 2.0, z: float = 1.96, batch: int = 16) -> None:
        self.bandwidth_steps = bandwidth_steps
        self.z = z
        self.batch = batch

    def start(self, task: TaskSpec, seed: int) -> None:
        """Seeds the sampler and clears the history."""
        self._rng = np.random.default_rng(derive_seed(seed, 0))
        self._d = task.dim
        self._h = task.paper_steps_normalized() * self.bandwidth_steps
        self._x: list[NDArray[np.float64]] = []
        self._y: list[NDArray[np.float64]] = []

    def ask(self, n: int) -> NDArray[np.float64]:
        """``n`` uniform points."""
        return self._rng.uniform(-1.0, 1.0, size=(n, self._d))

    def tell(self, normalized: NDArray[np.float64], outcomes: NDArray[np.float64]) -> None:
        """Stores the outcomes."""
        self._x.append(normalized)
        self._y.append(outcomes)

    def recommend(self) -> NDArray[np.float64]:
        """The smoothed best tried point (a seeded random point before any episode)."""
        if not self._x:
            return self._rng.uniform(-1.0, 1.0, size=self._d)
        return smoothed_best(np.concatenate(self._x), np.concatenate(self._y), self._h, self.z)


class OnlineKdeLearner(AskTellLearner):
    """Online KDE with action elimination after Sørensen et al. (2016), implemented in the agents
    crate (``bottlegym.agents.OnlineKde``): a lattice, kernel-weighted Wilson bounds per lattice
    point, points whose upper bound falls below the best lower bound eliminated, the survivors
    sampled; the recommendation is the crate's ``recommend()``.

    With ``recommend="lower"`` the recommendation is instead the surviving lattice point of
    largest *lower* confidence bound (Sørensen's "best lower bound"). Why offer it: the crate's
    rule takes the largest kernel-smoothed mean, and while most of the lattice is far from any
    sample that mean is a ratio of tiny kernel weights that copies the nearest sample's outcome,
    so an unvisited corner can win; the lower bound needs support.

    Args:
        grid: the lattice (``"paper"``, ``"quick"``, ``"smoke"`` or a dict, as ``KdeGridSearch``).
        bandwidth_steps, confidence_z, initial_samples: ``OnlineKde``'s arguments.
        batch: episodes per ask.
        recommend: ``"crate"`` (``OnlineKde.recommend()``) or ``"lower"`` (see above).
    """

    name = "online KDE"

    def __init__(
        self,
        grid: Any = "paper",
        bandwidth_steps: float = 1.0,
        confidence_z: float = 1.96,
        initial_samples: int = 1,
        batch: int = 8,
        recommend: str = "crate",
    ) -> None:
        if recommend not in ("crate", "lower"):
            raise ValueError(f"recommend must be 'crate' or 'lower', got {recommend!r}")
        self.recommend_rule = recommend
        if recommend == "lower":
            self.name = "online KDE (lower-bound rec.)"
        self.grid = grid
        self.bandwidth_steps = bandwidth_steps
        self.confidence_z = confidence_z
        self.initial_samples = initial_samples
        self.batch = batch

    def run(self, oracle: Oracle, checkpoints: Sequence[int], seed: int) -> Iterator[Checkpoint]:
        """Like :meth:`AskTellLearner.run`, but over the crate's lattice indices."""
        if not hasattr(agents, "OnlineKde"):
            raise RuntimeError("bottlegym.agents.OnlineKde is missing: rebuild the bindings (pip install ./bindings)")
        kde = agents.OnlineKde(
            oracle.task.name,
            grid=self.grid,
            bandwidth_steps=self.bandwidth_steps,
            confidence_z=self.confidence_z,
            initial_samples=self.initial_samples,
            seed=derive_seed(seed, 0),
        )
        lattice = self._lattice(oracle.task, kde) if self.recommend_rule == "lower" else None
        for checkpoint in checkpoints:
            while oracle.episodes_used < checkpoint:
                indices, params = kde.ask(min(self.batch, checkpoint - oracle.episodes_used))
                batch = oracle.run(params)
                kde.tell(indices, outcome_of(oracle.task.name, batch))
            if self.recommend_rule == "crate":
                params = np.asarray(kde.recommend(), dtype=np.float64)
            else:
                lower = np.where(np.asarray(kde.alive), np.asarray(kde.lower, dtype=np.float64), -np.inf)
                assert lattice is not None  # built above for this rule
                params = lattice[int(np.argmax(lower))]
            yield Checkpoint(oracle.episodes_used, FixedParams(params), {"n_alive": int(kde.n_alive)})


    def _lattice(self, task: TaskSpec, kde: Any) -> NDArray[np.float64]:
        """The lattice's parameter sets in grid order (last parameter fastest), checked against
        the crate's own ``recommend``/``recommend_index`` pair."""
        if isinstance(self.grid, Mapping):
            steps = tuple(float(self.grid[n][2]) for n in task.parameter_names)
        elif self.grid == "paper" and task.box == "paper":
            steps = PAPER_STEPS[task.name]
        else:
            raise ValueError(f"recommend='lower' knows the 'paper' lattice of the paper's box and dict grids, not {self.grid!r}")
        shape = tuple(int(n) for n in kde.grid_shape)
        axes = [lo + step * np.arange(n) for lo, step, n in zip(task.low, steps, shape, strict=True)]
        if not np.allclose([axis[-1] for axis in axes], task.high, rtol=0, atol=1e-9):
            raise ValueError("the crate's lattice does not span the action box as expected")
        lattice = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, task.dim)
        if not np.allclose(lattice[int(kde.recommend_index())], np.asarray(kde.recommend()), atol=1e-9):
            raise ValueError("lattice order differs from the crate's")
        return lattice


class CmaEsLearner(AskTellLearner):
    """CMA-ES (the ``cma`` package) in the normalized box with bounds [-1, 1].

    Each candidate is run ``episodes_per_candidate`` times and its objective is minus the mean
    outcome. The start point is uniform in the box (seeded): the box centre happens to be
    near-optimal in both tasks (see the README), and starting there would measure luck, not
    learning. The recommendation is CMA-ES's distribution mean (``xfavorite``).

    Args:
        popsize: λ; ``None`` for cma's default 4 + ⌊3 ln d⌋ (6 for PiH, 7 for Pick-Up).
        sigma0: initial step size in normalized units.
        episodes_per_candidate: repeated episodes per candidate (a success rate from one
            Bernoulli trial ranks poorly).
    """

    name = "CMA-ES"

    def __init__(self, popsize: int | None = None, sigma0: float = 0.5, episodes_per_candidate: int = 2) -> None:
        self.popsize = popsize
        self.sigma0 = sigma0
        self.episodes_per_candidate = episodes_per_candidate

    def start(self, task: TaskSpec, seed: int) -> None:
        """Creates the CMA-ES instance with a seeded random start point."""
        import cma

        rng = np.random.default_rng(derive_seed(seed, 0))
        x0 = rng.uniform(-0.8, 0.8, size=task.dim)
        opts: dict[str, Any] = {
            "bounds": [-1.0, 1.0],
            "seed": int(derive_seed(seed, 1) % (2**32 - 1)) + 1,  # cma treats seed 0 as "random"
            "verbose": -9,
        }
        if self.popsize is not None:
            opts["popsize"] = self.popsize
        self._es = cma.CMAEvolutionStrategy(x0, self.sigma0, opts)
        self._pop: list[NDArray[np.float64]] | None = None
        self._scores: list[float] = []
        self._next = 0
        self._asked = (0, 0, 0)
        # One population per ask when the budget allows, so its episodes run in parallel.
        self.batch = int(self._es.popsize) * self.episodes_per_candidate

    def ask(self, n: int) -> NDArray[np.float64]:
        """The next unscored candidates of the population, each repeated; fewer repeats (and a
        population left unfinished) only when the budget runs out."""
        if self._pop is None:
            self._pop = [np.asarray(c, dtype=np.float64) for c in self._es.ask()]
            self._scores = [0.0] * len(self._pop)
            self._next = 0
        k = self.episodes_per_candidate
        reps = min(k, n)
        m = min(max(1, n // k), len(self._pop) - self._next)
        self._asked = (self._next, m, reps)
        return np.repeat(np.array(self._pop[self._next : self._next + m]), reps, axis=0)

    def tell(self, normalized: NDArray[np.float64], outcomes: NDArray[np.float64]) -> None:
        """Scores the asked candidates by their mean outcome; tells CMA-ES a finished population."""
        first, m, reps = self._asked
        for j in range(m):
            self._scores[first + j] = -float(np.mean(outcomes[j * reps : (j + 1) * reps]))
        self._next = first + m
        if self._pop is not None and self._next == len(self._pop):
            self._es.tell(self._pop, self._scores)
            self._pop = None

    def recommend(self) -> NDArray[np.float64]:
        """The distribution mean, clipped to the box."""
        return np.clip(np.asarray(self._es.result.xfavorite, dtype=np.float64), -1.0, 1.0)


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

    def __init__(
        self,
        n_startup_trials: int = 10,
        episodes_per_trial: int = 1,
        parallel: int = 4,
        bandwidth_steps: float = 2.0,
        z: float = 1.96,
    ) -> None:
        self.n_startup_trials = n_startup_trials
        self.episodes_per_trial = episodes_per_trial
        self.parallel = parallel
        self.bandwidth_steps = bandwidth_steps
        self.z = z
        self.batch = parallel * episodes_per_trial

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


def beta_posterior(total: NDArray[np.float64], n: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Mean and variance of a rate's Beta(1 + s, 1 + n - s) posterior from ``s`` = ``total``
    successes (or summed outcomes in [0, 1]) out of ``n`` episodes: how a point's successes out
    of n become one noisy observation with a known variance (never 0, even at 0/n or n/n)."""
    a, b = 1.0 + total, 1.0 + n - total
    mean = a / (a + b)
    return mean, a * b / ((a + b) ** 2 * (a + b + 1.0))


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

    def __init__(self, episodes_per_point: int = 2, q: int = 4, n_init: int = 8, num_restarts: int = 4, raw_samples: int = 128) -> None:
        self.kernel = "Matern52, lengthscale prior Gamma(3, 6)"
        self.episodes_per_point = episodes_per_point
        self.q = q
        self.n_init = n_init
        self.num_restarts = num_restarts
        self.raw_samples = raw_samples
        self.batch = q * episodes_per_point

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


class NevergradLearner(AskTellLearner):
    """nevergrad's ``NGOpt``, the library's algorithm selector, told the objective is noisy
    (``parametrization.function.deterministic = False``), in the normalized box.

    Each candidate is run ``episodes_per_candidate`` times and scored by minus its mean outcome;
    ``num_workers`` candidates are asked at a time so their episodes run in parallel. The start
    point (the parametrization's initial value, which nevergrad's optimisers sample around) is
    uniform in [-0.8, 0.8]^d, seeded, not nevergrad's default of the centre. The recommendation
    is ``provide_recommendation()``.

    Args:
        episodes_per_candidate: episodes per candidate.
        num_workers: candidates per ask.
    """

    name = "NGOpt (nevergrad)"

    def __init__(self, episodes_per_candidate: int = 2, num_workers: int = 4) -> None:
        self.episodes_per_candidate = episodes_per_candidate
        self.num_workers = num_workers
        self.batch = episodes_per_candidate * num_workers

    def start(self, task: TaskSpec, seed: int) -> None:
        """Creates the seeded optimiser for the run's budget."""
        import nevergrad as ng

        self._budget_episodes: int | None = None
        rng = np.random.default_rng(derive_seed(seed, 0))
        x0 = rng.uniform(-0.8, 0.8, size=task.dim)
        # Bounds in the constructor also set the mutation scale to a sixth of the width.
        param = ng.p.Array(init=x0, lower=-1.0, upper=1.0)
        param.function.deterministic = False
        param.random_state = np.random.RandomState(int(derive_seed(seed, 1) % 2**32))
        self._ng = ng
        self._param = param
        self._opt: Any = None
        self._asked: list[Any] = []

    def run(self, oracle: Oracle, checkpoints: Sequence[int], seed: int) -> Iterator[Checkpoint]:
        """As :meth:`AskTellLearner.run`, with the optimiser's budget set from the oracle's."""
        self.start(oracle.task, seed)
        budget = max(1, oracle.budget // self.episodes_per_candidate)
        self._opt = self._ng.optimizers.NGOpt(parametrization=self._param, budget=budget, num_workers=self.num_workers)
        for checkpoint in checkpoints:
            while oracle.episodes_used < checkpoint:
                x = np.atleast_2d(self.ask(min(self.batch, checkpoint - oracle.episodes_used)))
                self.tell(x, oracle.outcomes(x))
            yield Checkpoint(oracle.episodes_used, FixedParams(oracle.task.to_physical(self.recommend())),
                             {"selected": str(self._opt._select_optimizer_cls())})

    def ask(self, n: int) -> NDArray[np.float64]:
        """Up to ``num_workers`` candidates, each repeated."""
        k, m = repeats_and_points(n, self.episodes_per_candidate, self.num_workers)
        self._asked = [self._opt.ask() for _ in range(m)]
        return np.repeat(np.array([c.value for c in self._asked], dtype=np.float64), k, axis=0)

    def tell(self, normalized: NDArray[np.float64], outcomes: NDArray[np.float64]) -> None:
        """Tells each candidate minus its mean outcome."""
        k = len(normalized) // len(self._asked)
        for j, candidate in enumerate(self._asked):
            self._opt.tell(candidate, -float(np.mean(outcomes[j * k : (j + 1) * k])))
        self._asked = []

    def recommend(self) -> NDArray[np.float64]:
        """The optimiser's recommendation."""
        return np.clip(np.asarray(self._opt.provide_recommendation().value, dtype=np.float64), -1.0, 1.0)


class Sb3Learner:
    """stable-baselines3 PPO or SAC on the one-step environment (one episode per env step).

    The recommendation is the policy itself (deterministic actions, observation-dependent),
    judged on the same held-out episodes as every fixed set. Training runs in SB3's own vector
    environment seeded with the run's seed (``bottlegym.sb3.make_sb3_vec_env``); the reward is
    the environment's (success, 0/1). Training stops at the largest multiple of the rollout
    (PPO: ``n_envs · n_steps``; SAC: ``n_envs``) that fits each checkpoint.

    The untrained policy is moved off the box centre (where SB3's initial deterministic action
    sits) with ``bottlegym.sb3.start_at``: its first deterministic action is a seeded point
    uniform in [-0.8, 0.8]^d, like CMA-ES's start.

    Args:
        algo: ``"PPO"`` or ``"SAC"``.
        n_envs: parallel sub-environments.
        net: hidden layer sizes of policy and value networks.
        kwargs: further constructor arguments of the algorithm.
    """

    def __init__(self, algo: str, n_envs: int = 4, net: Sequence[int] = (32, 32), **kwargs: Any) -> None:
        if algo not in ("PPO", "SAC"):
            raise ValueError(f"algo must be PPO or SAC, got {algo!r}")
        self.algo = algo
        self.name = f"SB3 {algo}"
        self.n_envs = n_envs
        self.net = tuple(net)
        defaults: dict[str, Any] = (
            {"n_steps": 4, "batch_size": 16, "n_epochs": 10, "learning_rate": 1e-3, "gamma": 0.0}
            if algo == "PPO"
            else {"learning_starts": 32, "batch_size": 64, "train_freq": 1, "gradient_steps": 1, "learning_rate": 1e-3, "gamma": 0.0}
        )
        defaults.update(kwargs)
        self.kwargs = defaults

    def settings(self) -> dict[str, Any]:
        """The algorithm's settings."""
        return {"algo": self.algo, "n_envs": self.n_envs, "net": list(self.net), **self.kwargs}

    @property
    def rollout(self) -> int:
        """Episodes per training unit (PPO: a rollout; SAC: one vector step)."""
        return self.n_envs * (self.kwargs["n_steps"] if self.algo == "PPO" else 1)

    def run(self, oracle: Oracle, checkpoints: Sequence[int], seed: int) -> Iterator[Checkpoint]:
        """Trains to each checkpoint (rounded down to whole rollouts) and yields the policy."""
        import stable_baselines3
        import torch

        from bottlegym.sb3 import make_sb3_vec_env, start_at

        torch.set_num_threads(1)  # the cores belong to the Rust threads
        venv = make_sb3_vec_env(
            oracle.task.env_id, n_envs=self.n_envs, seed=int(derive_seed(seed, 0) % 2**63), **oracle.task.env_kwargs()
        )
        cls = getattr(stable_baselines3, self.algo)
        policy_kwargs = {"net_arch": list(self.net)}
        model = cls(
            "MlpPolicy",
            venv,
            seed=int(derive_seed(seed, 1) % 2**31),
            device="cpu",
            policy_kwargs=policy_kwargs,
            verbose=0,
            **self.kwargs,
        )
        start = np.random.default_rng(derive_seed(seed, 2)).uniform(-0.8, 0.8, size=oracle.task.dim)
        start_at(model, start)
        try:
            for checkpoint in checkpoints:
                target = (checkpoint // self.rollout) * self.rollout
                if target > model.num_timesteps:
                    # reset_num_timesteps=False: learn(n) trains n *more* steps.
                    model.learn(target - model.num_timesteps, reset_num_timesteps=False)
                yield Checkpoint(int(model.num_timesteps), PolicyRecommendation(model))
        finally:
            venv.close()


# --------------------------------------------------------------------------------------------
# The registry: learner names on the command line → configured learners per task
# --------------------------------------------------------------------------------------------

#: The learner names the harness accepts, in the order of the tables.
LEARNER_NAMES = ("grid_kde", "random", "online_kde", "online_kde_lcb", "cma", "tpe", "botorch", "ngopt", "ppo", "sac")


def make_learner(
    name: str,
    spec: TaskSpec,
    *,
    recorded_report: str | None = None,
    threads: int = 0,
    grid_max_episodes: int | None = None,
) -> Learner:
    """The benchmark's configured learner ``name`` for ``task`` (settings in the README).

    Args:
        name: one of :data:`LEARNER_NAMES`.
        spec: the task, its preset and box.
        recorded_report: the recorded full reproduction's ``report.json``; adds the paper's
            Pick-Up grid as the grid learner's last (recorded, one-seed) point.
        threads: Rust worker threads.
        grid_max_episodes: the grid learner skips variants costing more (``None``: all).
    """
    if name == "grid_kde":
        ladder = default_grid_ladder(spec.name, recorded_report if spec.name == "pick_up" else None)
        return GridKdeLearner(ladder, threads, grid_max_episodes)
    if name == "random":
        return RandomSearchLearner()
    if name in ("online_kde", "online_kde_lcb"):
        # Pick-Up: the paper's 15,725-point lattice cannot even be visited once within the
        # target budget, so the online learner works on the 5 mm / 5° lattice (2,223 points).
        grid: Any = "paper" if spec.name == "peg_in_hole" else _grid_dict(spec, (0.005, 0.005, math.radians(5)))
        return OnlineKdeLearner(grid=grid, recommend="crate" if name == "online_kde" else "lower")
    if name == "cma":
        return CmaEsLearner()
    if name == "tpe":
        return TpeLearner()
    if name == "botorch":
        # Pick-Up's larger budget: more episodes per point keep the GP at a few hundred points.
        return BoTorchLearner(episodes_per_point=2 if spec.name == "peg_in_hole" else 4,
                              q=4 if spec.name == "peg_in_hole" else 8)
    if name == "ngopt":
        return NevergradLearner()
    if name == "ppo":
        return Sb3Learner("PPO")
    if name == "sac":
        return Sb3Learner("SAC")
    raise ValueError(f"unknown learner {name!r}; expected one of {', '.join(LEARNER_NAMES)}")
