"""The MuJoCo peer's scenes as MJCF (``bottle.rs``, ``deposit_crate.rs``, ``scene.rs``): the bottle's
hulls, the crate's boxes and hole, the fork, the table, the grasp and the friction pairs.

Kept apart from the episode code so that a model can be built and inspected without running it;
the deviations these choices implement are listed in ``mujoco_peer.py``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from peer_transforms import Iso

__all__ = ["CONTACT_SLOTS", "bottle_sections", "crate_parts", "lathe", "peg_in_hole_mjcf", "pick_up_mjcf"]

# Heavy "kinematic" bodies (deviation 1).
KINEMATIC_MASS_KG = 1.0e4
KINEMATIC_INERTIA = 1.0e2
SOLIMP = (0.95, 0.99, 0.001)
# Contact time constant in substeps: 2 is the stiffest value MuJoCo's ``refsafe`` allows.
SOLREF_TIMECONST_SUBSTEPS = 2.0
# Bottle-crate contacts the force sensor reports per substep (more are never seen).
CONTACT_SLOTS = 64


# --------------------------------------------------------------------------------------------
# Geometry (bottle.rs, deposit_crate.rs)
# --------------------------------------------------------------------------------------------


def bottle_sections(b: dict[str, float]) -> list[list[tuple[float, float]]]:
    """The profile cut into convex sections, ``(z, r)`` points (``bottle::profile_sections``)."""
    big_r, h = b["body_radius_m"], b["heel_radius_m"]
    body = []
    for i in range(5):
        a = -math.pi / 2 + math.pi / 2 * i / 4
        body.append((h + h * math.sin(a), big_r - h + h * math.cos(a)))
    shoulder_h = b["shoulder_top_m"] - b["body_height_m"]
    for i in range(9):
        u = i / 8
        body.append(
            (
                b["body_height_m"] + shoulder_h * math.sin(u * math.pi / 2),
                b["neck_root_radius_m"] + (big_r - b["neck_root_radius_m"]) * math.cos(u * math.pi / 2),
            )
        )
    neck = [(b["shoulder_top_m"], b["neck_root_radius_m"]), (b["finish_bottom_m"], b["neck_top_radius_m"])]
    chamfer = min(max(b["finish_radius_m"] - b["neck_top_radius_m"], 0.0), 0.002)
    bead = [
        (b["finish_bottom_m"], b["finish_radius_m"] - chamfer),
        (b["finish_bottom_m"] + chamfer, b["finish_radius_m"]),
        (b["cap_bottom_m"], b["finish_radius_m"]),
    ]
    cap = [(b["cap_bottom_m"], b["cap_radius_m"]), (b["height_m"], b["cap_radius_m"])]
    return [body, neck, bead, cap]


def lathe(section: list[tuple[float, float]], segments: int, square_base: bool) -> np.ndarray:
    """Rings of equal-area polygons; a square first ring with ``square_base`` (``bottle::lathe``)."""
    pts = []
    for i, (z, r) in enumerate(section):
        sides, phase = (4, math.pi / 4) if square_base and i == 0 else (segments, 0.0)
        scale = 1.0 if sides == 4 else math.sqrt(2 * math.pi / (sides * math.sin(2 * math.pi / sides)))
        for k in range(sides):
            a = phase + 2 * math.pi * k / sides
            pts.append((r * scale * math.cos(a), r * scale * math.sin(a), z))
    return np.array(pts)


def crate_parts(c: dict[str, Any], b: dict[str, float]) -> tuple[list[tuple[np.ndarray, np.ndarray]], np.ndarray]:
    """The crate's boxes ``(centre, half extents)`` in the crate frame and the hole's position
    (``CrateGeometry::build``)."""
    w = 2.0 * (b["body_radius_m"] + c["clearance_m"])
    t, tw, f = c["divider_thickness_m"], c["wall_thickness_m"], c["floor_thickness_m"]
    cols, rows = c["columns"], c["rows"]
    lx, ly = cols * w + (cols - 1) * t, rows * w + (rows - 1) * t
    hd, hw = c["divider_height_m"], c["wall_height_m"] - f
    ox, oy = lx + 2 * tw, ly + 2 * tw
    parts = [((0.0, 0.0, f / 2), (ox / 2, oy / 2, f / 2))]
    for s in (-1.0, 1.0):
        parts.append(((s * (lx + tw) / 2, 0.0, f + hw / 2), (tw / 2, oy / 2, hw / 2)))
        parts.append(((0.0, s * (ly + tw) / 2, f + hw / 2), (lx / 2, tw / 2, hw / 2)))
    for i in range(1, cols):
        parts.append(((-lx / 2 + i * (w + t) - t / 2, 0.0, f + hd / 2), (t / 2, ly / 2, hd / 2)))
    for j in range(1, rows):
        parts.append(((0.0, -ly / 2 + j * (w + t) - t / 2, f + hd / 2), (lx / 2, t / 2, hd / 2)))
    ci, ri = c["target_cell"]
    hole = np.array([-lx / 2 + w / 2 + ci * (w + t), -ly / 2 + w / 2 + ri * (w + t), f + hd])
    return [(np.array(p), np.array(h)) for p, h in parts], hole


# --------------------------------------------------------------------------------------------
# MJCF
# --------------------------------------------------------------------------------------------


def _v(a: Any) -> str:
    return " ".join(repr(float(x)) for x in np.ravel(a))


def _header(name: str, phys: dict[str, Any]) -> tuple[str, float, str]:
    h = phys["dt_s"] / phys["substeps"]
    solref = f"{SOLREF_TIMECONST_SUBSTEPS * h!r} 1"
    refsafe = "" if SOLREF_TIMECONST_SUBSTEPS >= 2.0 else ' refsafe="disable"'
    head = f"""<mujoco model="{name}">
  <compiler angle="radian" inertiafromgeom="auto" autolimits="true"/>
  <option timestep="{h!r}" gravity="0 0 {-phys['gravity_m_per_s2']!r}" integrator="implicitfast"
          cone="elliptic" solver="Newton">
    <flag autoreset="disable"{refsafe}/>
  </option>
  <default><geom contype="0" conaffinity="0" condim="3"/></default>
"""
    return head, h, solref


def _bottle_xml(b: dict[str, Any], pieces: int = 4) -> tuple[str, str]:
    meshes, geoms = [], []
    for i, sec in enumerate(bottle_sections(b)):
        meshes.append(f'    <mesh name="bottle{i}" vertex="{_v(lathe(sec, int(b["segments"]), i == 0))}"/>')
        geoms.append(f'        <geom name="bottle{i}" type="mesh" mesh="bottle{i}"/>')
    m, r, hgt = b["mass_kg"], b["body_radius_m"], b["height_m"]
    axial, trans = m * r * r, m * (r * r / 2 + hgt * hgt / 12)
    inertial = f'<inertial pos="0 0 {b["com_height_m"]!r}" mass="{m!r}" diaginertia="{trans!r} {trans!r} {axial!r}"/>'
    return "\n".join(meshes), inertial + "\n" + "\n".join(geoms)


def _pairs(a: list[str], b: list[str], mu: float, solref: str) -> list[str]:
    imp = _v(SOLIMP)
    return [
        f'    <pair geom1="{g1}" geom2="{g2}" friction="{mu!r} {mu!r} 0 0 0" solref="{solref}" solimp="{imp}"/>'
        for g1 in a
        for g2 in b
    ]


def _table_geom(t: dict[str, Any]) -> str:
    sx, sy = t["size_m"]
    th = t["thickness_m"]
    return f'    <geom name="table" type="box" size="{sx / 2!r} {sy / 2!r} {th / 2!r}" pos="0 0 {-th / 2!r}"/>'


def _free_body(name: str, inner: str, attributes: str = "") -> str:
    return f"""    <body name="{name}"{attributes}>
      <freejoint name="{name}"/>
{inner}
    </body>"""


def _kinematic_body(name: str, pose: Iso, inner: str) -> str:
    inertial = f'      <inertial pos="0 0 0" mass="{KINEMATIC_MASS_KG!r}" diaginertia="{_v([KINEMATIC_INERTIA] * 3)}"/>'
    return _free_body(name, inertial + "\n" + inner, f' pos="{_v(pose.p)}" quat="{_v(pose.q)}" gravcomp="1"')


def _document(head: str, meshes: str, table: dict[str, Any], bodies: list[str], pairs: list[str], tail: str = "") -> str:
    """A scene's MJCF: its assets, the table and ``bodies`` in the world, the contact pairs, then
    ``tail`` (actuators, sensors)."""
    return f"""{head}  <asset>
{meshes}
  </asset>
  <worldbody>
{_table_geom(table)}
{chr(10).join(bodies)}
  </worldbody>
  <contact>
{chr(10).join(pairs)}
  </contact>
{tail}</mujoco>
"""


def peg_in_hole_mjcf(cfg: dict[str, Any]) -> str:
    """The Peg-in-Hole scene: table, free crate, gripper with the bottle in its compliant grasp."""
    sc = cfg["scene"]
    b, c, mat, g = sc["bottle"], sc["deposit_crate"], sc["materials"], sc["grasp"]
    head, _, solref = _header("bottlegym_peg_in_hole", sc["physics"])
    meshes, bottle_inner = _bottle_xml(b)
    parts, _ = crate_parts(c, b)
    volume = sum(8.0 * float(np.prod(hx)) for _, hx in parts)
    density = c["mass_kg"] / volume
    crate_geoms = "\n".join(
        f'      <geom name="crate{i}" type="box" pos="{_v(p)}" size="{_v(hx)}" density="{density!r}"/>'
        for i, (p, hx) in enumerate(parts)
    )
    gh = g["height_m"]
    joints = "\n".join(
        f'        <joint name="grasp_{n}" type="{kind}" axis="{ax}" pos="0 0 {gh!r}"/>'
        for n, kind, ax in [
            ("x", "slide", "1 0 0"),
            ("y", "slide", "0 1 0"),
            ("z", "slide", "0 0 1"),
            ("rx", "hinge", "1 0 0"),
            ("ry", "hinge", "0 1 0"),
            ("rz", "hinge", "0 0 1"),
        ]
    )
    bottle = f"""      <body name="bottle" pos="0 0 {-gh!r}">
{joints}
        {bottle_inner}
      </body>"""
    park = Iso.translation(0.0, 0.0, 1.0)
    lin = (g["linear_stiffness_n_per_m"], g["linear_damping_ns_per_m"], g["max_force_n"])
    ang = (g["angular_stiffness_nm_per_rad"], g["angular_damping_nms_per_rad"], g["max_torque_nm"])
    acts = "\n".join(
        f'    <position name="grasp_{n}" joint="grasp_{n}" kp="{k!r}" kv="{cd!r}" forcerange="{-fm!r} {fm!r}"/>'
        for n, (k, cd, fm) in [("x", lin), ("y", lin), ("z", lin), ("rx", ang), ("ry", ang), ("rz", ang)]
    )
    bottle_g = [f"bottle{i}" for i in range(4)]
    crate_g = [f"crate{i}" for i in range(len(parts))]
    avg = lambda x, y: 0.5 * (x + y)  # noqa: E731 (rapier's friction combine rule)
    pairs = (
        _pairs(bottle_g, crate_g, avg(mat["glass_friction"], mat["plastic_friction"]), solref)
        + _pairs(bottle_g, ["table"], avg(mat["glass_friction"], mat["table_friction"]), solref)
        + _pairs(crate_g, ["table"], avg(mat["plastic_friction"], mat["table_friction"]), solref)
    )
    tail = f"""  <actuator>
{acts}
  </actuator>
  <sensor>
    <contact name="bottle_crate" body1="bottle" body2="crate" data="force" num="{CONTACT_SLOTS}"/>
  </sensor>
"""
    bodies = [_free_body("crate", crate_geoms), _kinematic_body("gripper", park, bottle)]
    return _document(head, meshes, sc["table"], bodies, pairs, tail)


def pick_up_mjcf(cfg: dict[str, Any]) -> str:
    """The Pick-Up scene: table, free standing bottle, the kinematic neck fork."""
    sc = cfg["scene"]
    b, mat, f = sc["bottle"], sc["materials"], sc["fork"]
    head, _, solref = _header("bottlegym_pick_up", sc["physics"])
    meshes, bottle_inner = _bottle_xml(b)
    prong_y = f["gap_m"] / 2 + f["prong_width_m"] / 2
    boxes = [
        ((-f["prong_length_m"] / 2, prong_y, 0.0), (f["prong_length_m"] / 2, f["prong_width_m"] / 2, f["prong_thickness_m"] / 2)),
        ((-f["prong_length_m"] / 2, -prong_y, 0.0), (f["prong_length_m"] / 2, f["prong_width_m"] / 2, f["prong_thickness_m"] / 2)),
        ((f["palm_depth_m"] / 2, 0.0, 0.0), (f["palm_depth_m"] / 2, f["gap_m"] / 2 + f["prong_width_m"], f["palm_height_m"] / 2)),
    ]
    names = ["prong_left", "prong_right", "palm"]
    fork_geoms = "\n".join(
        f'      <geom name="{n}" type="box" pos="{_v(p)}" size="{_v(hx)}"/>' for n, (p, hx) in zip(names, boxes)
    )
    bottle_g = [f"bottle{i}" for i in range(4)]
    pairs = _pairs(bottle_g, ["table"], 0.5 * (mat["glass_friction"] + mat["table_friction"]), solref) + _pairs(
        bottle_g, names, 0.5 * (mat["glass_friction"] + f["friction"]), solref
    )
    bodies = [
        _free_body("bottle", "      " + bottle_inner),
        _kinematic_body("fork", Iso.translation(0.0, 0.0, 1.0), fork_geoms),
    ]
    return _document(head, meshes, sc["table"], bodies, pairs)
