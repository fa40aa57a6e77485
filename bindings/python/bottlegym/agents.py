"""The paper's KDE grid-search agent, parameter sweeps and held-out evaluation, from Python.

The work runs in Rust (``bottlegym-agents``) on all cores with the GIL released; results come
back as numpy arrays. Parameters are physical, SI units, in the task's order:

=============== ==================================== ===========================
task            parameters                           paper optimum
=============== ==================================== ===========================
``pick_up``     ``h_pu_m``, ``x_pu_m``, ``phi_pu_rad`` 0.0025 m, -0.0275 m, -7.5°
``peg_in_hole`` ``x_pih_m``, ``phi_pih_rad``           0.0035 m, 5°
=============== ==================================== ===========================

Example::

    import bottlegym
    from bottlegym.agents import KdeGridSearch, evaluate

    result = KdeGridSearch(task="peg_in_hole", repetitions=5).run(seed=0)
    print(result.optimum)                     # {'x_pih_m': ..., 'phi_pih_rad': ..., 'phi_pih_deg': ...}
    held_out = evaluate("peg_in_hole", result.optimum_params, episodes=200, seed=1)
    print(held_out.success_rate[0])

    env = bottlegym.PegInHoleEnv()
    env.reset(seed=0)
    env.step(env.to_normalized(result.optimum_params))   # the optimum as a gymnasium action

Seeds: episode ``r`` of grid point ``i`` is seeded ``derive_seed(seed, i * repetitions + r)``;
an evaluation's episode ``e`` is an environment's ``reset(seed=seed + e)`` for every parameter
set (common random numbers), the rule of ``bottlegym.evaluation.evaluate_policy`` for policies.
Results are identical whatever the thread count.
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from os import PathLike
from typing import Any, Union

import numpy as np
from numpy.typing import NDArray

from bottlegym import _bottlegym
from bottlegym._options import ConfigLike, check_seed, config_layers

__all__ = [
    "TASKS",
    "EpisodeBatch",
    "EvaluationResult",
    "GridLike",
    "KdeGridResult",
    "KdeGridSearch",
    "OnlineKde",
    "SweepResult",
    "evaluate",
    "paper_facts",
    "run_episodes",
    "sweep",
]

#: The task names.
TASKS: tuple[str, ...] = tuple(_bottlegym.task_names())

# Union, not `|`: an alias is evaluated at run time, and Python 3.9 has no `|` of types.
#: A grid: ``"paper"`` (alias ``"full"``: the paper's lattices), ``"quick"``, ``"smoke"``, or a
#: dict ``{parameter name: (min, max, step)}`` in SI units, both ends included.
GridLike = Union[str, Mapping[str, tuple[float, float, float]]]


def paper_facts(task: str) -> dict[str, Any]:
    """The paper's facts about ``task`` (``"pick_up"`` or ``"peg_in_hole"``), read from the Rust
    crate that holds them (``bottlegym_agents::paper``), SI units in the parameter order of
    :func:`sweep`: ``optimum``, ``lattice`` (``(min, max, step)`` per axis, the paper's grid),
    ``repetitions``, ``episodes`` (the paper's own simulation count, §3.3) and, for Peg-in-Hole,
    ``second_peak``.

    >>> paper_facts("peg_in_hole")["episodes"]
    2925
    """
    facts = _bottlegym.paper_facts(task)
    for key in ("optimum", "second_peak"):
        if key in facts:
            facts[key] = tuple(facts[key])
    facts["lattice"] = [tuple(axis) for axis in facts["lattice"]]
    return facts


def _check_count(name: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an int, got {type(value).__name__}")
    if not minimum <= int(value) < 2**32:
        raise ValueError(f"{name} must be an int in [{minimum}, 2**32), got {value}")
    return int(value)


def _degrees(names: Sequence[str], values: Sequence[float]) -> dict[str, float]:
    """``{name: value}``, and each angle again in degrees (``phi_pu_rad`` → ``phi_pu_deg``)."""
    # What zip(strict=True) checks, which Python 3.9 lacks.
    if len(names) != len(values):
        raise ValueError(f"{len(names)} names for {len(values)} values")
    out = {n: float(v) for n, v in zip(names, values)}
    for n, v in zip(names, values):
        if n.endswith("_rad"):
            out[n[: -len("_rad")] + "_deg"] = math.degrees(float(v))
    return out


@dataclass(frozen=True)
class SweepResult:
    """The statistics of every parameter set of a sweep, in grid order (the last parameter
    varies fastest, as ``numpy.meshgrid(..., indexing="ij")``).

    Attributes:
        task: ``pick_up`` or ``peg_in_hole``.
        parameter_names: the parameters, SI units, in column order of ``params``.
        grid_shape: points per parameter; ``success_rate.reshape(grid_shape)`` is the map.
        repetitions: noisy episodes per set.
        params: ``(n_sets, n_params)`` parameter sets.
        success_rate: ``(n_sets,)`` success rate S.
        mean_grasp_score: ``(n_sets,)`` mean grasp score G, failures counting 0 (Pick-Up).
        mean_max_force_n: ``(n_sets,)`` mean per-episode peak contact force (Peg-in-Hole).
        mean_crate_displacement_m: ``(n_sets,)`` mean crate displacement (Peg-in-Hole).
        failure_counts: ``(n_sets, len(failure_causes))`` episodes per outcome.
        failure_causes: the outcome names of ``failure_counts``' columns (``none`` = success).
        wall_time_s: wall time of the run.
    """

    task: str
    parameter_names: list[str]
    grid_shape: tuple[int, ...]
    repetitions: int
    params: NDArray[np.float64]
    success_rate: NDArray[np.float64]
    mean_grasp_score: NDArray[np.float64]
    mean_max_force_n: NDArray[np.float64]
    mean_crate_displacement_m: NDArray[np.float64]
    failure_counts: NDArray[np.uint32]
    failure_causes: list[str]
    wall_time_s: float

    @property
    def episodes(self) -> int:
        """Episodes simulated (sets × repetitions)."""
        return int(self.params.shape[0]) * self.repetitions

    @classmethod
    def _fields_from(cls, raw: dict[str, Any]) -> dict[str, Any]:
        return {
            "task": raw["task"],
            "parameter_names": list(raw["parameter_names"]),
            "grid_shape": tuple(raw["grid_shape"]),
            "repetitions": int(raw["repetitions"]),
            "params": raw["params"],
            "success_rate": raw["success_rate"],
            "mean_grasp_score": raw["mean_grasp_score"],
            "mean_max_force_n": raw["mean_max_force_n"],
            "mean_crate_displacement_m": raw["mean_crate_displacement_m"],
            "failure_counts": raw["failure_counts"],
            "failure_causes": list(raw["failure_causes"]),
            "wall_time_s": float(raw["wall_time_s"]),
        }


@dataclass(frozen=True)
class KdeGridResult(SweepResult):
    """A sweep and the paper's KDE over it.

    Attributes:
        optimum: the KDE optimum, ``{parameter: value}`` in SI units, angles also in degrees.
        optimum_params: the same as an array in ``parameter_names`` order, ready for
            ``env.to_normalized`` or :func:`evaluate`.
        density: Pick-Up: the weighted product-Gaussian density at every grid point,
            ``(n_sets,)`` (reshape with ``grid_shape``); Peg-in-Hole: the product of the success
            and force densities on the ``(256, 256)`` mesh ``x_mesh`` × ``y_mesh`` (first axis
            x_pih).
        success_density: Peg-in-Hole's success-weighted density (``None`` for Pick-Up).
        force_density: Peg-in-Hole's force-score-weighted density (``None`` for Pick-Up).
        x_mesh, y_mesh: Peg-in-Hole's mesh, m and rad (``None`` for Pick-Up).
        peaks: Peg-in-Hole's secondary peaks above 10 % of the optimum, highest first.
        warnings: notes from the estimator, e.g. a bandwidth that collapsed.
    """

    optimum: dict[str, float] = field(default_factory=dict)
    optimum_params: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    density: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    success_density: NDArray[np.float64] | None = None
    force_density: NDArray[np.float64] | None = None
    x_mesh: NDArray[np.float64] | None = None
    y_mesh: NDArray[np.float64] | None = None
    peaks: list[dict[str, float]] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class EvaluationResult:
    """Held-out statistics of given parameter sets, each run on the same episode seeds.

    Attributes:
        task: ``pick_up`` or ``peg_in_hole``.
        parameter_names: the parameters, SI units.
        episodes: episodes per set.
        params: ``(n_sets, n_params)`` the sets evaluated.
        success_rate, mean_grasp_score, mean_max_force_n, mean_crate_displacement_m,
        failure_counts, failure_causes: as in :class:`SweepResult`.
    """

    task: str
    parameter_names: list[str]
    episodes: int
    params: NDArray[np.float64]
    success_rate: NDArray[np.float64]
    mean_grasp_score: NDArray[np.float64]
    mean_max_force_n: NDArray[np.float64]
    mean_crate_displacement_m: NDArray[np.float64]
    failure_counts: NDArray[np.uint32]
    failure_causes: list[str]


class KdeGridSearch:
    """The paper's agent: sweep a grid of parameter sets under noise, smooth the success (and
    force) maps by KDE, take the maximum (§4.1, §4.3).

    Args:
        task: ``"pick_up"`` or ``"peg_in_hole"``.
        grid: ``"paper"`` (the paper's lattices: Pick-Up 17 × 25 × 37, Peg-in-Hole 13 × 46),
            ``"quick"``, ``"smoke"``, or ``{parameter: (min, max, step)}`` in SI units.
        repetitions: noisy episodes per set; ``None`` uses the grid's own (paper: 10 for
            Pick-Up, 5 for Peg-in-Hole).
        preset: the configuration the overrides merge over, ``"paper"`` (default), ``"robot"``
            or ``"v0"``, as for the environments.
        config: configuration overrides, as for the environments (dict or TOML string).
        noise_model: ``"paper"``, ``"isotropic"``, ``"none"``, ``"fixed"`` or ``"servo"``.
        noise: partial ``noise`` table.
        threads: worker threads, 0 for one per core. Results do not depend on it.
        results_path: a CSV file the sweep streams its finished sets to; a rerun with the same
            arguments resumes from it, and one with other arguments is refused.
        progress: show a progress bar on stderr.
        executor: ``"local"`` (default: this machine's cores, ``threads``) or ``"ray"``: the
            parameter sets go out in chunks as Ray tasks (``bottlegym.distributed``), the rows
            come back to ``results_path`` (a temporary file when ``None``), and the result, CSV
            included, is the local run's, bit for bit. Needs ``pip install "bottlegym[ray]"``.
        executor_options: for ``"ray"``: ``address`` (``"auto"`` for the cluster of ``ray
            start``; ``None``: a local Ray, or the one already initialised), ``chunk_size``
            (sets per task; ``None``: guided chunks of 1 to 64 sets, large first, see
            :func:`bottlegym.distributed.chunk_sizes`), ``num_cpus``
            (per task, 1: one Rust thread each), ``max_retries`` (3).
        kde_domain: the box of Peg-in-Hole's diffusion KDE: ``"data"`` (default, kde2d's own:
            the lattice's range widened by a quarter on each side) or ``"lattice"`` (the lattice
            plus half a step, bottlegym 0.1's; its reflecting walls pull the optimum onto the
            box's edge). Pick-Up's fixed-bandwidth KDE ignores it.

    Raises:
        ConfigError: an unknown task, grid, parameter or configuration field (on ``run``), an
            unknown executor or executor option.
        ChunksFailed: (``"ray"``, on ``run``) tasks that still failed after their retries; the
            finished sets are saved in ``results_path`` and a rerun runs only the rest.
    """

    def __init__(
        self,
        task: str = "peg_in_hole",
        *,
        grid: GridLike = "paper",
        repetitions: int | None = None,
        preset: str = "paper",
        config: ConfigLike | None = None,
        noise_model: str | None = None,
        noise: Mapping[str, Any] | None = None,
        threads: int = 0,
        results_path: str | PathLike[str] | None = None,
        progress: bool = False,
        executor: str = "local",
        executor_options: Mapping[str, Any] | None = None,
        kde_domain: str = "data",
    ) -> None:
        from bottlegym.distributed import check_executor

        self._ray = check_executor(executor, executor_options)
        self.executor = executor
        self.task = task
        self.grid = grid
        self.repetitions = None if repetitions is None else _check_count("repetitions", repetitions, 1)
        self.threads = _check_count("threads", threads, 0)
        self.results_path = results_path
        self.progress = bool(progress)
        self.preset = preset
        self.kde_domain = kde_domain
        self._layers = config_layers(config, noise_model, noise)

    def run(self, seed: int = 0) -> KdeGridResult:
        """Runs the sweep and the KDE; returns the result with the optimum.

        Raises:
            ConfigError: invalid arguments or configuration.
            BottlegymError: the KDE failed (e.g. no set ever succeeded).
            OSError: ``results_path`` cannot be written.
            KeyboardInterrupt: Ctrl-C; the sets in flight finish first, and with
                ``results_path`` every finished set is saved and a rerun resumes.
        """
        raw = _run_grid(self, seed, kde=True)
        names = list(raw["parameter_names"])
        optimum = np.asarray(raw["optimum"], dtype=np.float64)
        return KdeGridResult(
            **SweepResult._fields_from(raw),
            optimum=_degrees(names, optimum),
            optimum_params=optimum,
            density=raw["density"],
            success_density=raw.get("success_density"),
            force_density=raw.get("force_density"),
            x_mesh=raw.get("x_mesh"),
            y_mesh=raw.get("y_mesh"),
            peaks=[dict(p) for p in raw["peaks"]],
            warnings=list(raw["warnings"]),
        )

    def __repr__(self) -> str:
        return (
            f"KdeGridSearch(task={self.task!r}, grid={self.grid!r}, "
            f"repetitions={self.repetitions!r}, threads={self.threads})"
        )


def _run_grid(search: KdeGridSearch, seed: int, *, kde: bool) -> dict[str, Any]:
    if search._ray is None:
        return _grid_search(search, seed, kde, None if search.results_path is None else str(search.results_path))
    from bottlegym.distributed import fill_results

    # The rows need a file to come back to: a scratch one when the caller keeps none.
    scratch = (
        tempfile.TemporaryDirectory(prefix="bottlegym-sweep-")
        if search.results_path is None
        else contextlib.nullcontext(None)
    )
    with scratch as folder:
        path = str(search.results_path) if folder is None else os.path.join(folder, "sweep.csv")
        fill_results(
            search.task,
            search.grid,
            path,
            repetitions=search.repetitions,
            seed=check_seed(seed),
            config=search._layers,
            preset=search.preset,
            options=search._ray,
            progress=search.progress,
        )
        # Every set is in the file now: the local sweep only rewrites it in set order (and
        # runs the KDE), so the result is the local one.
        return _grid_search(search, seed, kde, path)


def _grid_search(search: KdeGridSearch, seed: int, kde: bool, path: str | None) -> dict[str, Any]:
    raw: dict[str, Any] = _bottlegym.grid_search(
        search.task,
        search.grid,
        repetitions=search.repetitions,
        seed=check_seed(seed),
        config=search._layers,
        threads=search.threads,
        results_path=path,
        progress=search.progress,
        kde=kde,
        preset=search.preset,
        kde_domain=search.kde_domain,
    )
    return raw


def sweep(
    task: str,
    *,
    grid: GridLike = "paper",
    repetitions: int | None = None,
    seed: int = 0,
    preset: str = "paper",
    config: ConfigLike | None = None,
    noise_model: str | None = None,
    noise: Mapping[str, Any] | None = None,
    threads: int = 0,
    results_path: str | PathLike[str] | None = None,
    progress: bool = False,
    executor: str = "local",
    executor_options: Mapping[str, Any] | None = None,
) -> SweepResult:
    """Sweeps ``task`` over ``grid`` without the KDE (arguments as :class:`KdeGridSearch`,
    ``executor="ray"`` included)."""
    search = KdeGridSearch(
        task,
        grid=grid,
        repetitions=repetitions,
        preset=preset,
        config=config,
        noise_model=noise_model,
        noise=noise,
        threads=threads,
        results_path=results_path,
        progress=progress,
        executor=executor,
        executor_options=executor_options,
    )
    return SweepResult(**SweepResult._fields_from(_run_grid(search, seed, kde=False)))


def evaluate(
    task: str,
    params: Any,
    *,
    episodes: int = 200,
    seed: int = 0,
    preset: str = "paper",
    config: ConfigLike | None = None,
    noise_model: str | None = None,
    noise: Mapping[str, Any] | None = None,
    threads: int = 0,
) -> EvaluationResult:
    """Runs each parameter set on the same ``episodes`` held-out episodes (common random numbers).

    Args:
        task: ``"pick_up"`` or ``"peg_in_hole"``.
        params: one set ``(n_params,)`` or several ``(n_sets, n_params)``, SI units, in the
            task's parameter order (a dict ``{name: value}`` is accepted for one set).
        episodes: episodes per set.
        seed: the base seed; episode ``e`` of every set is an environment's
            ``reset(seed=seed + e)``, as in ``bottlegym.evaluation.evaluate_policy``, so a policy
            evaluated there with the same seed meets the same episodes.
        preset, config, noise_model, noise: the base configuration and its overrides, as for
            the environments.
        threads: worker threads, 0 for one per core.

    Raises:
        InvalidAction: a set of the wrong length, a NaN or a value outside the parameter range.
        ConfigError: an unknown task or invalid configuration.
    """
    layers = config_layers(config, noise_model, noise)
    array = _as_sets(task, params)
    raw: dict[str, Any] = _bottlegym.evaluate(
        task,
        array,
        _check_count("episodes", episodes, 1),
        seed=check_seed(seed),
        config=layers,
        threads=_check_count("threads", threads, 0),
        preset=preset,
    )
    return EvaluationResult(
        task=raw["task"],
        parameter_names=list(raw["parameter_names"]),
        episodes=int(raw["episodes"]),
        params=raw["params"],
        success_rate=raw["success_rate"],
        mean_grasp_score=raw["mean_grasp_score"],
        mean_max_force_n=raw["mean_max_force_n"],
        mean_crate_displacement_m=raw["mean_crate_displacement_m"],
        failure_counts=raw["failure_counts"],
        failure_causes=list(raw["failure_causes"]),
    )



@dataclass(frozen=True)
class EpisodeBatch:
    """One episode per parameter set, each with its own seed.

    Attributes:
        success: ``(n,)`` bool.
        grasp_score: ``(n,)`` Pick-Up grasp score in [0, 1] (0 on failure and for Peg-in-Hole).
        max_force_n: ``(n,)`` Peg-in-Hole peak contact force, capped (0 for Pick-Up).
        crate_displacement_m: ``(n,)`` Peg-in-Hole crate displacement (0 for Pick-Up).
        failure_cause: ``n`` outcome names (``none`` on success).
    """

    success: NDArray[np.bool_]
    grasp_score: NDArray[np.float64]
    max_force_n: NDArray[np.float64]
    crate_displacement_m: NDArray[np.float64]
    failure_cause: list[str]


def _as_sets(task: str, params: Any) -> NDArray[np.float64]:
    """``params`` as a C-ordered ``(n_sets, n_params)`` float64 array (a dict for one set)."""
    if isinstance(params, Mapping):
        names = _bottlegym.task_parameter_names(task)
        missing = [n for n in names if n not in params]
        unknown = [k for k in params if k not in names]
        if missing or unknown:
            raise ValueError(
                f"params dict must give exactly {', '.join(names)}; missing {missing}, unknown {unknown}"
            )
        params = [params[n] for n in names]
    array = np.asarray(params, dtype=np.float64)
    if array.ndim == 1:
        array = array[np.newaxis, :]
    return np.ascontiguousarray(array)


def run_episodes(
    task: str,
    params: Any,
    seeds: Any,
    *,
    preset: str = "paper",
    config: ConfigLike | None = None,
    noise_model: str | None = None,
    noise: Mapping[str, Any] | None = None,
    threads: int = 0,
) -> EpisodeBatch:
    """Runs one episode per row of ``params`` (SI units), row ``k`` seeded ``seeds[k]``.

    The training-episode oracle of an online learner: fresh seeds give fresh noise draws. Runs
    in Rust on every core with the GIL released; the result does not depend on ``threads``.

    Raises:
        InvalidAction: a row of the wrong length, a NaN or a value outside the parameter range.
        ConfigError: an unknown task, invalid configuration, or not one seed per row.
    """
    sets = _as_sets(task, params)
    # A list of Python ints stays exact: numpy would turn seeds above 2**63 into floats.
    values = seeds.reshape(-1).tolist() if isinstance(seeds, np.ndarray) else list(seeds)
    seed_list = [check_seed(s) for s in values]
    raw = _bottlegym.run_episodes(
        task,
        sets,
        seed_list,
        config=config_layers(config, noise_model, noise),
        threads=_check_count("threads", threads, 0),
        preset=preset,
    )
    return EpisodeBatch(
        success=raw["success"],
        grasp_score=raw["grasp_score"],
        max_force_n=raw["max_force_n"],
        crate_displacement_m=raw["crate_displacement_m"],
        failure_cause=list(raw["failure_cause"]),
    )


class OnlineKde:
    """Online KDE learning with action elimination (Sørensen et al. 2016) over a task's grid.

    Ask for grid points, run them, tell the outcomes; the learner smooths them with a Gaussian
    kernel, keeps Wilson-score bounds on the kernel-weighted counts (WS-KDE) and eliminates the
    points whose upper bound falls below the best lower bound. Outcomes are in [0, 1]: the success
    (Peg-in-Hole) or the grasp score (Pick-Up).

    Example::

        learner = OnlineKde("peg_in_hole", seed=0)
        for k in range(10):
            indices, params = learner.ask(16)
            seeds = [bottlegym.derive_seed(1, 16 * k + j) for j in range(16)]
            outcomes = run_episodes("peg_in_hole", params, seeds).success
            learner.tell(indices, outcomes)
        learner.recommend()        # the parameters, SI units

    Args:
        task: ``"pick_up"`` or ``"peg_in_hole"``.
        grid: as for :class:`KdeGridSearch` (default the paper's grid).
        bandwidth_steps: the kernel's standard deviation per axis, in grid steps.
        confidence_z: z of the bounds (2.576 eliminates fewer equally good points by chance).
        initial_samples: outcomes every point gets before the first elimination.
        seed: seed of the learner's own choices (the order of sampling).
    """

    def __init__(
        self,
        task: str = "peg_in_hole",
        *,
        grid: GridLike = "paper",
        bandwidth_steps: float = 1.0,
        confidence_z: float = 1.96,
        initial_samples: int = 1,
        seed: int = 0,
    ) -> None:
        self.task = task
        self._native = _bottlegym.NativeOnlineKde(
            task,
            grid,
            bandwidth_steps=float(bandwidth_steps),
            confidence_z=float(confidence_z),
            initial_samples=_check_count("initial_samples", initial_samples, 0),
            seed=check_seed(seed),
        )

    def ask(self, n: int) -> tuple[NDArray[np.uint64], NDArray[np.float64]]:
        """The next ``n`` grid points to run: their indices and parameters ``(n, n_params)``."""
        indices = self._native.ask(_check_count("n", n, 0))
        return indices, self._native.params(indices.tolist())

    def tell(self, indices: Any, outcomes: Any) -> None:
        """Reports outcomes in [0, 1] (bools count 0/1) of episodes run at grid ``indices``.

        Raises:
            ConfigError: lengths differ, an index is outside the grid or an outcome outside
                [0, 1]; nothing is applied then.
        """
        index_list = [int(i) for i in np.asarray(indices).reshape(-1)]
        if any(i < 0 for i in index_list):
            raise _bottlegym.ConfigError(f"indices must be >= 0, got {min(index_list)}")
        outcome_list = np.asarray(outcomes, dtype=np.float64).reshape(-1).tolist()
        self._native.tell(index_list, outcome_list)

    def recommend(self) -> NDArray[np.float64]:
        """The recommended parameters (SI units): the surviving point of largest lower bound."""
        return self._native.params([self._native.recommend()])[0]

    def recommend_index(self) -> int:
        """The grid index of :meth:`recommend`."""
        return int(self._native.recommend())

    @property
    def parameter_names(self) -> list[str]:
        """The parameters, SI units."""
        return list(self._native.parameter_names)

    @property
    def grid_shape(self) -> tuple[int, ...]:
        """Points per parameter."""
        return tuple(self._native.grid_shape)

    @property
    def mean(self) -> NDArray[np.float64]:
        """The kernel-smoothed mean outcome per grid point (NaN where no data is in reach)."""
        return self._native.mean

    @property
    def lower(self) -> NDArray[np.float64]:
        """The lower confidence bound per grid point."""
        return self._native.lower

    @property
    def upper(self) -> NDArray[np.float64]:
        """The upper confidence bound per grid point."""
        return self._native.upper

    @property
    def alive(self) -> NDArray[np.bool_]:
        """Which grid points survive."""
        return self._native.alive

    @property
    def n_alive(self) -> int:
        """How many grid points survive."""
        return int(self._native.n_alive)

    @property
    def episodes(self) -> int:
        """Outcomes told so far."""
        return int(self._native.episodes)

    @property
    def counts(self) -> NDArray[np.uint64]:
        """Outcomes told per grid point."""
        return self._native.counts

    def __repr__(self) -> str:
        return f"OnlineKde({self.task!r}, {self._native!r})"
