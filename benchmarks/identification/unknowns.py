"""The declared unknowns of the Peg-in-Hole scene (`UNKNOWNS`) and of the Pick-Up scene
(`PICK_UP_UNKNOWNS`) (issue #30): what the paper does not state, each with the range it may take
and the source of that range.

One home for the table: `identify.py table` prints it for README.md beside the results, and
`tests/benchmarks/test_identification.py` checks that the README's copy is current.

A value θ of the unknowns is a dict `{name: value}`; `to_toml` turns it into the partial
`PegInHoleConfig` TOML that `fidelity_map --config` merges over the `paper` preset. Every unknown
also has a unit coordinate u ∈ [0, 1] (`from_unit`), which the screening and the fit work in: a
continuous unknown maps u linearly onto its range, a choice splits [0, 1] into equal parts.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

Value = float | str


@dataclass(frozen=True)
class Unknown:
    """One unknown of the scene.

    Attributes:
        name: short name, the column in the study's CSV.
        path: the dotted `PegInHoleConfig` field it sets (`scene.deposit_crate.clearance_m`).
        low, high: the range of a continuous unknown, in the field's unit.
        choices: the values of a discrete unknown (then `low`/`high` are unused).
        paper: the `paper` preset's value today.
        unit: the field's unit, as a person reads it.
        source: where the range comes from (a sentence of the paper, a measured object, a law).
        to_field: turns the unknown's value into the field's (e.g. "cap" into 10 kN).
        flags: the map program's switches that a value turns on instead of a field (the fork's
            side is a reading of the map, `fidelity_map --mirror-fork`).
        inline_key: the field takes an inline table `{inline_key = value}` (the lever of
            `noise.hole_error_frame = { lever_m = 0.18 }`).
        excludes: another unknown that may not leave its `paper` value together with this one
            (the map's mirror `fork_side = +x` and a turned fork, `fork_yaw_deg`).
    """

    name: str
    path: str
    paper: Value
    source: str
    unit: str = ""
    low: float = math.nan
    high: float = math.nan
    choices: tuple[Value, ...] = ()
    to_field: Mapping[Value, Any] = field(default_factory=dict)
    flags: Mapping[Value, str] = field(default_factory=dict)
    inline_key: str = ""
    excludes: str = ""

    @property
    def is_choice(self) -> bool:
        return bool(self.choices)

    def from_unit(self, u: float) -> Value:
        """The value at unit coordinate `u` (clipped into [0, 1])."""
        u = min(max(float(u), 0.0), 1.0)
        if self.is_choice:
            return self.choices[min(int(u * len(self.choices)), len(self.choices) - 1)]
        # This form hits both ends exactly (low + u·(high − low) overshoots high by an ulp).
        return (1.0 - u) * self.low + u * self.high

    def to_unit(self, value: Value) -> float:
        """The unit coordinate of `value`: a choice's at the middle of its part."""
        if self.is_choice:
            return (self.choices.index(value) + 0.5) / len(self.choices)
        return (float(value) - self.low) / (self.high - self.low)

    def range_text(self) -> str:
        scale = 1e3 if self.unit == "mm" else 1.0
        if self.is_choice:
            return " / ".join(f"{c * scale:g} {self.unit}" if isinstance(c, float) else str(c) for c in self.choices)
        return f"{self.low * scale:g} to {self.high * scale:g} {self.unit}".strip()


# Both tasks' noise has the paper's one-axis law or the isotropic one.
NOISE_AXES = Unknown(
    "noise_axes",
    "noise.model",
    paper="paper",
    choices=("paper", "isotropic"),
    source="§3.3 'randomly choosing a direction from the XYZ-axes': one axis, or (another reading) all three",
)

# The clearance per side and the heel radius change the cell and the bottle; everything else is a
# field of the action, the noise or the success rule. Values in SI except where the unit says.
UNKNOWNS: tuple[Unknown, ...] = (
    Unknown(
        "stroke_m",
        "motion.insertion_stroke_m",
        paper=0.025,
        low=0.015,
        high=0.045,
        unit="mm",
        source="§3.2 gives no length for the second linear motion; from below, the 15 mm least depth "
        "from Xpih = 0; from above, a bottle from Xpih = +30 mm still ends 15 mm deep",
    ),
    Unknown(
        "end_depth_m",
        "motion.insertion_end_depth_m",
        paper="stroke",
        choices=("stroke", 0.03, 0.045),
        unit="mm",
        source="§3.2 'moved linearly down the hole': a fixed stroke, or to a fixed depth below the hole "
        "plane (30 mm: a quarter of the 120 mm divider; 45 mm: below the 65 mm limit with margin)",
        to_field={"stroke": None},
    ),
    Unknown(
        "hole_plane_m",
        "motion.hole_plane_offset_m",
        paper=0.0,
        low=-0.015,
        high=0.015,
        unit="mm",
        source="§3.2 measures Xpih from 'the horizontal plane defined by the hole', whose height Fig. 5 "
        "draws at the hole's top without a dimension: the dividers' top (today) ± 15 mm, a crate "
        "model's chamfer, bead or rim",
    ),
    Unknown(
        "min_depth_m",
        "success.min_depth_m",
        paper=0.015,
        low=0.005,
        high=0.03,
        unit="mm",
        source="§3.2 'partially inside the crate hole': from the 5 mm heel (only the rounded heel in) "
        "to 30 mm (a quarter of the divider)",
    ),
    Unknown(
        "max_lateral_m",
        "success.max_lateral_m",
        paper=0.005,
        low=0.0025,
        high=0.008,
        unit="mm",
        source="the cell's clearance per side (2.5 mm) to the bottle's heel radius plus it, plus margin",
    ),
    Unknown(
        "max_tilt_deg",
        "success.max_tilt_deg",
        paper=8.0,
        low=4.0,
        high=15.0,
        unit="°",
        source="§3.2 'checking the alignment between the bottle frame and the hole frame': from half "
        "the ≈ 7° a bottle in the cell can lean to twice it",
    ),
    Unknown(
        "clearance_m",
        "scene.deposit_crate.clearance_m",
        paper=0.0025,
        low=0.001,
        high=0.004,
        unit="mm",
        source="§3.3: errors above 2.5 mm start to fail; crates: radial 2-4 mm "
        "(robot-and-scene.md), RobWorkSim's PiH example 0.6 mm; 1 mm keeps the 61 mm bottle insertable",
    ),
    Unknown(
        "heel_radius_m",
        "scene.bottle.heel_radius_m",
        paper=0.005,
        low=0.002,
        high=0.008,
        unit="mm",
        source="the bottle's heel, the chamfer that captures lateral errors (Whitney): a moulded glass "
        "heel of 2-8 mm (EST, no drawing)",
    ),
    Unknown(
        "hole_error_frame",
        "noise.hole_error_frame",
        paper="crate",
        choices=("hole", "crate"),
        source="§3.3 adds the noise 'to ... the crate hole frames'; the marker is on the crate "
        "(§3.1), and §3.3's 2.5 mm / 0.8° pair needs a 0.18 m lever",
    ),
    Unknown(
        "hole_error_lever_m",
        "noise.hole_error_frame",
        paper=0.13,
        low=0.0,
        high=0.3,
        unit="mm",
        inline_key="lever_m",
        source="the place of the marker the hole is found from (§3.1: on the crate), as a pivot on the "
        "line from the hole to the crate's origin: 0 is the hole's own frame, 0.13 m the crate's origin "
        "(`hole_error_frame`), §3.3's 2.5 mm / 0.8° pair needs 0.18 m, and a marker anywhere on the "
        "crate lies within 0.3 m of the hole",
    ),
    NOISE_AXES,
    Unknown(
        "fork_side",
        "",
        paper="-x",
        choices=("-x", "+x"),
        to_field={"-x": None, "+x": None},
        flags={"+x": "--mirror-fork"},
        excludes="fork_yaw_deg",
        source="§3.2 does not say which way the fingers' open side faces in the hole frame (Fig. 6 draws "
        "the bottle, not the fingers): −x (today) or +x, the map mirrored in Φpih (`fidelity_map "
        "--mirror-fork`: exact on the hole's frame; on the crate's the target cell sits 34.5 mm off the "
        "crate's centre in x, so a 3° tilt error also lifts the hole by ±1.8 mm, a sign the mirror "
        "flips); `fork_yaw_deg` = 180° is the exact +x, and gives every other side",
    ),
    Unknown(
        "fork_yaw_deg",
        "motion.fork_yaw_deg",
        paper=0.0,
        low=0.0,
        high=180.0,
        unit="°",
        source="as `fork_side`, for any side: the gripper turned about the bottle's axis, 0° the open "
        "side towards the hole's −x (today), 90° towards +y, 180° towards +x (the target cell is the "
        "crate's middle row, so the cell, the crate and the noise on either frame are symmetric under "
        "y → −y, which turns the yaw's sign: 0-180° covers every side)",
    ),
    Unknown(
        "grasp_model",
        "scene.grasp.model",
        paper="fork",
        choices=("fork", "joint"),
        source="§3.2 holds the bottle 'in-between the fingers' (the fork and its squeeze, today); a "
        "RobWorkSim set-up often attaches the object to the gripper instead: the `v0` scene's "
        "compliant six-axis spring at the grasp height (50 kN/m, 500 N·m/rad, force-limited), "
        "nearly rigid against the cell's forces",
    ),
    Unknown(
        "squeeze_n",
        "scene.grasp.squeeze.force_n",
        paper=30.0,
        low=15.0,
        high=60.0,
        unit="N",
        source="the friction law: 25 N per pad holds the bottle at 45° (fidelity study, H2); from "
        "0.6 of it to a firm grip",
    ),
    Unknown(
        "stop",
        "motion.protective_stop_n",
        paper="stop",
        choices=("stop", "cap"),
        source="§3.4 'the maximum allowed force is limited to 150N': a stop the arm respects, or a "
        "cap on the record only",
        to_field={"stop": 150.0, "cap": 10000.0},
    ),
    Unknown(
        "glass_friction",
        "scene.materials.glass_friction",
        paper=0.5,
        low=0.3,
        high=0.9,
        source="RobWorkSim's material database: glass-metal 0.5, glass-glass μs 0.9; glass on "
        "plastic 0.3-0.5",
    ),
)

BY_NAME: dict[str, Unknown] = {u.name: u for u in UNKNOWNS}

# The Pick-Up scene's unknowns: `PickUpConfig` fields, merged over the `paper` preset by
# `pick_up_map --config`. The fork's geometry is the measured bottle's (EST in the scene); what
# the paper leaves open is where Xpu starts and what the grasp score G weighs.
PICK_UP_UNKNOWNS: tuple[Unknown, ...] = (
    Unknown(
        "approach_m",
        "motion.approach_distance_m",
        paper=0.05,
        low=0.04,
        high=0.0785,
        unit="mm",
        source="§3.2 'the gripper's TCP is at a horizontal distance of 0.05m from the bottle's neck' "
        "(SRC), from a TCP whose place on the hand the paper does not give, to the neck's axis or its "
        "surface (+12.5 mm, the neck's radius at the neck plane); the physics sees only the slot's back "
        "(this fork's TCP): a TCP from the palm's back face (−10 mm) to the prongs' middle (+16 mm)",
    ),
    Unknown(
        "grasp_length_m",
        "reward.grasp_score_length_m",
        paper=0.032,
        low=0.0125,
        high=0.064,
        unit="mm",
        source="§3.2 'the more alignment will there be between the two frames' names no distance "
        "scale for G: from half the slot's width (12.5 mm) to twice the prongs' length (64 mm); "
        "today the 32 mm prongs",
    ),
    Unknown(
        "grasp_angle_deg",
        "reward.grasp_score_angle_deg",
        paper=45.0,
        low=15.0,
        high=90.0,
        unit="°",
        source="as `grasp_length_m`, for G's angle scale: from 15° to 90° (a bottle lying in the fork "
        "scores 0); today 45°",
    ),
    NOISE_AXES,
)


def select(names: Sequence[str] | None, table: Sequence[Unknown] = UNKNOWNS) -> tuple[Unknown, ...]:
    """The unknowns of `table` named, in declaration order; all of them for `None`.

    Raises:
        ValueError: a name that is not declared, naming the declared ones.
    """
    if names is None:
        return tuple(table)
    declared = [u.name for u in table]
    unknown = [n for n in names if n not in declared]
    if unknown:
        raise ValueError(f"unknowns: {unknown} not declared; declared: {', '.join(declared)}")
    return tuple(u for u in table if u.name in names)


def parse_value(text: str) -> Value:
    """A value as the CSV and the command line write it: a number, or a choice's name."""
    try:
        return float(text)
    except ValueError:
        return text


def paper_theta(unknowns: Sequence[Unknown] = UNKNOWNS) -> dict[str, Value]:
    """The `paper` preset's value of each unknown."""
    return {u.name: u.paper for u in unknowns}


def from_unit(unknowns: Sequence[Unknown], u: Sequence[float]) -> dict[str, Value]:
    """θ at unit coordinates `u` (one per unknown)."""
    if len(u) != len(unknowns):
        raise ValueError(f"u: {len(u)} coordinates for {len(unknowns)} unknowns")
    return {k.name: k.from_unit(x) for k, x in zip(unknowns, u, strict=True)}


def to_toml(theta: Mapping[str, Value], table: Sequence[Unknown] = UNKNOWNS) -> str:
    """The partial configuration TOML (`PegInHoleConfig` for the default `table`) that sets θ (a
    field whose value maps to `None` is left as the preset has it).

    Raises:
        ValueError: a name that is not declared, or two unknowns of one field both moved off
            their `paper` values.
    """
    by_name = {u.name: u for u in table}
    undeclared = [n for n in theta if n not in by_name]
    if undeclared:
        raise ValueError(f"theta: {undeclared[0]!r} is not a declared unknown; declared: {', '.join(by_name)}")
    # Unknowns on one field are readings of it: at most one may leave its `paper` value, and
    # that one is written (the lever at its paper value leaves the frame to `hole_error_frame`).
    moved = {n for n in theta if theta[n] != by_name[n].paper}
    for n in sorted(moved):
        other = by_name[n].excludes
        if other in moved:
            raise ValueError(f"theta: {n!r} and {other!r} cannot both leave their paper values; give one")
    on_path: dict[str, list[str]] = {}
    for u in table:  # declaration order: with none moved, the first declared (the choice) is kept
        if u.name in theta:
            on_path.setdefault(u.path, []).append(u.name)
    skipped: set[str] = set()
    for path, names in on_path.items():
        if len(names) > 1:
            off = [n for n in names if n in moved]
            if len(off) > 1:
                raise ValueError(f"theta: {off[0]!r} and {off[1]!r} both set {path}; give one")
            keep = off[0] if off else names[0]
            skipped.update(n for n in names if n != keep)
    tables: dict[str, dict[str, Any]] = {}
    for name, value in theta.items():
        if name in skipped:
            continue
        unknown = by_name[name]
        field_value = unknown.to_field.get(value, value)
        if field_value is None:
            continue
        if unknown.inline_key:
            field_value = {unknown.inline_key: field_value}
        section, _, key = unknown.path.rpartition(".")
        tables.setdefault(section, {})[key] = field_value
    lines: list[str] = []
    for section in sorted(tables):
        lines.append(f"[{section}]")
        for key, value in sorted(tables[section].items()):
            lines.append(f"{key} = {_toml_value(value)}")
    return "\n".join(lines) + ("\n" if lines else "")


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, Mapping):
        return "{ " + ", ".join(f"{k} = {_toml_value(v)}" for k, v in sorted(value.items())) + " }"
    return repr(float(value))


def markdown_table(table: Sequence[Unknown] = UNKNOWNS) -> str:
    """The README's table of the unknowns of `table`."""
    rows = ["| unknown | field | range | `paper` today | source of the range |", "|---|---|---|---|---|"]
    for u in table:
        paper = u.paper
        if isinstance(paper, float) and u.unit == "mm":
            paper = f"{paper * 1e3:g} mm"
        where = f"`{u.path}`" if u.path else " ".join(f"`{f}`" for f in u.flags.values())
        rows.append(f"| `{u.name}` | {where} | {u.range_text()} | {paper} | {u.source} |")
    return "\n".join(rows) + "\n"


def flags_of(theta: Mapping[str, Value], table: Sequence[Unknown] = UNKNOWNS) -> list[str]:
    """The map program's switches that θ turns on (`Unknown.flags`)."""
    return [u.flags[theta[u.name]] for u in table if u.name in theta and theta[u.name] in u.flags]
