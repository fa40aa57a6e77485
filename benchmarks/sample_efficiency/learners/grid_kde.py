"""The paper's exhaustive grid + KDE (``bottlegym.agents.KdeGridSearch``, a built-in learner) as
a ladder of grids from coarse to the paper's."""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bottlegym import agents, derive_seed

from .base import Checkpoint, FixedParams
from .oracle import Oracle
from .spec import _grid_dict, _optimum_value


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
