"""The benchmark's tasks: their gymnasium ids, presets, action boxes and parameter units.

Parameters inside learners are *normalized* to the action box [-1, 1]^d (the environments'
action space, linear in the physical ranges) unless a name says ``physical``; :class:`TaskSpec`
maps between the two.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

import bottlegym
from bottlegym import _bottlegym, agents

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


def _grid_dict(spec: TaskSpec, steps: Sequence[float]) -> dict[str, tuple[float, float, float]]:
    """A ``KdeGridSearch`` grid over the task's whole box with the given SI steps (both ends kept)."""
    return {
        name: (float(lo), float(hi), float(step))
        for name, lo, hi, step in zip(spec.parameter_names, spec.low, spec.high, steps, strict=True)
    }


def _optimum_value(optimum: Mapping[str, float], name: str) -> float:
    """A parameter from a report's optimum, whose angles are stored in degrees."""
    if name in optimum:
        return float(optimum[name])
    return math.radians(float(optimum[name[: -len("_rad")] + "_deg"]))
