"""A MuJoCo peer of bottlegym's Peg-in-Hole and Pick-Up scenes, for comparison only.

The same scenes as ``env/src`` (rapier3d-f64 0.36), rebuilt in MuJoCo (PyPI ``mujoco``, Python
API) from the same configuration TOML (``bottlegym.PegInHoleEnv().config_toml`` /
``PickUpEnv``): the same geometry, masses, friction, time step and substeps, the same scripted
motions and the same outcome rules. Every number comes from the TOML; nothing is fitted to
bottlegym's results.

What is replicated, and from where:

* ``bottle.rs``: the four convex hulls of the revolved profile (body with heel and shoulder,
  neck, bead, cap), ``segments`` sides on the equal-area radius, the square bottom ring; MuJoCo
  takes the convex hull of each vertex cloud, as parry does. Mass, centre of mass and the
  thin-shell inertia are set explicitly on the body (the hulls carry no mass), as in rapier.
* ``deposit_crate.rs``: floor, outer walls and crossing dividers as boxes on one free body with
  uniform density (crossings counted twice, as in rapier); the hole frame of the target cell.
* ``scene.rs``: the fixed table slab with its top at z = 0; the kinematic gripper; the fork's
  palm and prongs; the compliant grasp (see deviations).
* ``trajectory.rs``: min-jerk segments ``s = 10τ³ − 15τ⁴ + 6τ⁵``, straight-line + slerp
  interpolation, the pivot segment, ``move_at``/``pivot_at`` durations (slower of the average
  linear and angular speeds, at least ``min_phase_s``), holds.
* ``peg_in_hole.rs`` / ``pick_up.rs``: each action's phases and parameters, planned in the
  perceived frames and executed in the true world; the template worlds settled for 0.25 s; the
  success rules, the peak bottle-crate force (mean over each 1/240 s step, capped at 150 N), the
  crate displacement, the grasp score and the failure causes; divergence (non-finite state or
  a body faster than 10 m/s, the angular speed judged at 0.1 m).
* ``sim_world.rs``: kinematic bodies are given the pose at the end of each 1/240 s step and move
  towards it at constant velocity over its substeps, as rapier's position-based kinematic bodies
  do.

Where it deviates, and why (MuJoCo has no exact equivalent, or a different native model):

1. **Kinematic bodies.** MuJoCo has none, and mocap bodies have zero velocity in the contact
   solver (friction and restitution would see a moving fork as still). The gripper and the fork
   are free bodies of 10 t with gravity compensation whose position and velocity are overwritten
   at every 1/240 s step with the planned pose and the velocity that reaches the next one; in
   between they coast, so they follow the same piecewise-linear/constant-angular-rate path as
   rapier's kinematic bodies, and contact forces move them by < 1e-8 m per step.
2. **Grasp.** rapier: force-based joint motors on six axes between the TCP and the neck (spring
   k, damper c, each axis clamped at 80 N or 4 N·m), solved implicitly. MuJoCo: the bottle is a
   child body of the gripper on three slide and three hinge joints through the TCP, each driven
   by a position actuator with the same kp, kv and ``forcerange`` (so the grasp saturates and
   "slips" at the same limits). The springs are explicit in MuJoCo (stable here: ω·h ≤ 1.4 at the
   960 Hz substeps), the dampers implicit (``implicitfast``). The three hinges are an Euler chain
   where rapier uses its own angular decomposition: identical for the small angles of a grasp.
3. **Contact softness.** rapier's soft contacts (240 Hz, ζ = 2; 480 Hz against fixed bodies)
   have no MuJoCo counterpart: MuJoCo's ``solref`` time constant below two substeps is clamped
   (``refsafe``), so contacts use the stiffest safe setting, ``solref = (2·h, 1)`` with
   h = dt/substeps, and ``solimp = (0.95, 0.99, 0.001)``. Contacts are hard-ish penalty-free
   constraints solved by Newton to convergence, not 4 TGS substeps of one iteration.
4. **Friction.** rapier averages the two colliders' coefficients; MuJoCo takes the maximum. Every
   colliding pair is therefore an explicit ``<pair>`` with rapier's average (glass-plastic 0.45,
   glass-table 0.45, plastic-table 0.4, glass-fork 0.4). MuJoCo's cone is elliptic Coulomb
   (``cone="elliptic"``, ``condim=3``); rapier uses its "simplified" friction (one friction and
   one twist row per manifold). No torsional/rolling friction on either side.
5. **Collision detection.** MuJoCo's native convex collider (GJK/EPA with multi-contact) replaces
   parry's manifolds; no speculative margin (rapier predicts contacts 5 mm ahead; MuJoCo's
   velocities here move < 0.2 mm per substep, far below every wall thickness), no contact
   recycling.
6. **Force read-out.** A MuJoCo ``contact`` sensor gives the normal force of every bottle-crate
   contact of a substep; their sum, averaged over the substeps of a step, is that step's force
   (rapier: the step's solver-contact impulses over dt).
7. **Perception.** The peer plans from exact perception by default; a perception error can be
   passed in (the same error frames as bottlegym's ``info``), but bottlegym's noise draws are
   not replicated.
8. **Divergence.** MuJoCo's auto-reset on bad accelerations is disabled, so a blow-up shows as a
   non-finite state or a runaway speed, caught by the same rule as bottlegym's.
9. **Rounding.** The paths are computed with nalgebra's formulas (quaternion exponential,
   ``angle_to`` as ``2·atan2``), so Peg-in-Hole episodes have exactly bottlegym's step count; a
   Pick-Up episode can have one more final hold step, because its planned duration lands on a
   whole number of steps and its last bit depends on the settled bottle pose, which differs
   between the engines by micrometres.

Use::

    peer = PegInHolePeer.from_toml(bottlegym.PegInHoleEnv(preset="v0", noise_model="none").config_toml)
    out = peer.run(0.0035, math.radians(5))          # dict like bottlegym's info
    peer = PickUpPeer.from_toml(bottlegym.PickUpEnv(preset="v0", noise_model="none").config_toml)
    out = peer.run(0.0025, -0.0275, math.radians(-7.5))
"""

from __future__ import annotations

import math
try:
    import tomllib
except ImportError:  # Python < 3.11
    import tomli as tomllib  # type: ignore[no-redef]
from time import perf_counter
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

__all__ = ["Iso", "PegInHolePeer", "PickUpPeer", "Path", "Pivot", "min_jerk"]

# Heavy "kinematic" bodies (deviation 1).
KINEMATIC_MASS_KG = 1.0e4
KINEMATIC_INERTIA = 1.0e2
SOLIMP = (0.95, 0.99, 0.001)
# Contact time constant in substeps: 2 is the stiffest value MuJoCo's ``refsafe`` allows.
SOLREF_TIMECONST_SUBSTEPS = 2.0
# Bottle-crate contacts the force sensor reports per substep (more are never seen).
CONTACT_SLOTS = 64


# --------------------------------------------------------------------------------------------
# Rigid transforms (quaternions w, x, y, z, as MuJoCo), broadcasting over leading axes.
# --------------------------------------------------------------------------------------------


def qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def qconj(q: np.ndarray) -> np.ndarray:
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a, b = np.broadcast_arrays(a, b)
    return np.stack(
        [
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ],
        axis=-1,
    )


def qrot(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    w = q[..., :1]
    u = q[..., 1:]
    t = 2.0 * _cross(u, v)
    return v + w * t + _cross(u, t)


def q_from_rotvec(rv: np.ndarray) -> np.ndarray:
    """nalgebra's ``UnitQuaternion::new(axis·angle)``: the exponential of ``rv/2`` (computed the
    same way, so that planned durations round like bottlegym's)."""
    half = np.asarray(rv, dtype=float) / 2.0
    n = np.linalg.norm(half, axis=-1, keepdims=True)
    k = np.where(n > 0.0, np.sin(n) / np.where(n > 0.0, n, 1.0), 1.0)
    return np.concatenate([np.cos(n), half * k], axis=-1)


def q_to_rotvec(q: np.ndarray) -> np.ndarray:
    q = np.where(q[..., :1] < 0.0, -q, q)
    s = np.linalg.norm(q[..., 1:], axis=-1, keepdims=True)
    angle = 2.0 * np.arctan2(s, q[..., :1])
    k = np.where(s > 1e-15, angle / np.where(s > 1e-15, s, 1.0), 2.0)
    return q[..., 1:] * k


def q_angle_between(a: np.ndarray, b: np.ndarray) -> float:
    """nalgebra's ``a.angle_to(b)``: the angle of ``b · a⁻¹``, as ``2·atan2(|v|, |w|)``."""
    d = qmul(b, qconj(a))
    return 2.0 * math.atan2(math.sqrt(float(np.dot(d[1:], d[1:]))), abs(float(d[0])))


@dataclass(frozen=True)
class Iso:
    """A rigid transform: translation ``p`` (3,) and unit quaternion ``q`` (4,), w first; both may
    carry leading batch axes."""

    p: np.ndarray
    q: np.ndarray

    @staticmethod
    def identity() -> Iso:
        return Iso(np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0]))

    @staticmethod
    def translation(x: float, y: float, z: float) -> Iso:
        return Iso(np.array([x, y, z], dtype=float), np.array([1.0, 0.0, 0.0, 0.0]))

    @staticmethod
    def new(t: Any, rotvec: Any) -> Iso:
        """nalgebra's ``Isometry3::new(translation, axis·angle)``."""
        return Iso(np.asarray(t, dtype=float), q_from_rotvec(np.asarray(rotvec, dtype=float)))

    @staticmethod
    def from_record(rec: Any) -> Iso:
        """From bottlegym's ``[x, y, z, rx, ry, rz]`` (m, rotation vector in rad)."""
        rec = np.asarray(rec, dtype=float)
        return Iso.new(rec[:3], rec[3:])

    def __mul__(self, other: Iso) -> Iso:
        return Iso(self.p + qrot(self.q, other.p), qmul(self.q, other.q))

    def inverse(self) -> Iso:
        qi = qconj(self.q)
        return Iso(-qrot(qi, self.p), qi)

    def point(self, v: Any) -> np.ndarray:
        return self.p + qrot(self.q, np.asarray(v, dtype=float))

    def z_axis(self) -> np.ndarray:
        return qrot(self.q, np.array([0.0, 0.0, 1.0]))


def tilt_between(a: Iso, b: Iso) -> float:
    """The angle between the z axes of two frames (``math.rs``)."""
    return math.acos(float(np.clip(np.dot(a.z_axis(), b.z_axis()), -1.0, 1.0)))


# --------------------------------------------------------------------------------------------
# Planned motions (trajectory.rs)
# --------------------------------------------------------------------------------------------


def min_jerk(tau: np.ndarray) -> np.ndarray:
    t = np.clip(tau, 0.0, 1.0)
    return t * t * t * (10.0 + t * (-15.0 + 6.0 * t))


@dataclass(frozen=True)
class Pivot:
    """A rotation by ``angle`` about ``axis`` through ``point`` (world) while lifting by ``lift``."""

    point: np.ndarray
    axis: np.ndarray
    angle: float
    lift: np.ndarray

    def apply(self, frm: Iso, s: np.ndarray) -> Iso:
        s = np.asarray(s, dtype=float)[..., None]
        r = q_from_rotvec(self.axis * (self.angle * s))
        p = qrot(r, frm.p - self.point) + self.point + self.lift * s
        return Iso(p, qmul(r, np.broadcast_to(frm.q, r.shape)))


def slerp(a: np.ndarray, b: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Shortest-path slerp of two unit quaternions at fractions ``s`` (nalgebra's ``try_slerp``,
    keeping ``a`` when they coincide)."""
    d = float(np.dot(a, b))
    if d < 0.0:
        b, d = -b, -d
    theta = math.acos(min(1.0, d))
    s = np.asarray(s, dtype=float)[..., None]
    if math.sin(theta) < 1e-12:
        return np.broadcast_to(a, s.shape[:-1] + (4,)).copy()
    return (np.sin((1.0 - s) * theta) * a + np.sin(s * theta) * b) / math.sin(theta)


@dataclass
class Segment:
    frm: Iso
    to: Iso
    duration: float
    pivot: Pivot | None = None


class Path:
    """A sequence of min-jerk segments (``trajectory::Path``), built like ``PathBuilder``."""

    def __init__(self, start: Iso) -> None:
        self.segments: list[Segment] = []
        self.at = start

    def move_to(self, to: Iso, duration: float) -> Path:
        self.segments.append(Segment(self.at, to, duration))
        self.at = to
        return self

    def move_at(self, to: Iso, v: float, w: float, t_min: float) -> Path:
        d = float(np.linalg.norm(to.p - self.at.p))
        a = q_angle_between(self.at.q, to.q)
        return self.move_to(to, max(d / v, a / w, t_min))

    def pivot_at(self, pivot: Pivot, v: float, w: float, t_min: float) -> Path:
        t = max(float(np.linalg.norm(pivot.lift)) / v, abs(pivot.angle) / w, t_min)
        end = pivot.apply(self.at, np.array(1.0))
        self.segments.append(Segment(self.at, end, t, pivot))
        self.at = end
        return self

    def hold(self, duration: float) -> Path:
        return self.move_to(self.at, duration)

    def duration(self) -> float:
        return sum(s.duration for s in self.segments)

    def poses_at(self, t: np.ndarray) -> Iso:
        """The poses at times ``t`` (1-D array), clamped to the path's ends."""
        t = np.asarray(t, dtype=float)
        p = np.empty((len(t), 3))
        q = np.empty((len(t), 4))
        done = np.zeros(len(t), dtype=bool)
        t0 = 0.0
        for seg in self.segments:
            sel = ~done & (t < t0 + seg.duration)
            if sel.any():
                s = min_jerk((t[sel] - t0) / seg.duration)
                if seg.pivot is not None:
                    pose = seg.pivot.apply(seg.frm, s)
                    p[sel], q[sel] = pose.p, pose.q
                else:
                    p[sel] = seg.frm.p + (seg.to.p - seg.frm.p) * s[:, None]
                    q[sel] = slerp(seg.frm.q, seg.to.q, s)
                done |= sel
            t0 += seg.duration
        last = self.segments[-1].to
        p[~done], q[~done] = last.p, last.q
        return Iso(p, q)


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


def _kinematic_body(name: str, pose: Iso, inner: str) -> str:
    return f"""    <body name="{name}" pos="{_v(pose.p)}" quat="{_v(pose.q)}" gravcomp="1">
      <freejoint name="{name}"/>
      <inertial pos="0 0 0" mass="{KINEMATIC_MASS_KG!r}" diaginertia="{_v([KINEMATIC_INERTIA] * 3)}"/>
{inner}
    </body>"""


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
    return f"""{head}  <asset>
{meshes}
  </asset>
  <worldbody>
{_table_geom(sc["table"])}
    <body name="crate">
      <freejoint name="crate"/>
{crate_geoms}
    </body>
{_kinematic_body("gripper", park, bottle)}
  </worldbody>
  <contact>
{chr(10).join(pairs)}
  </contact>
  <actuator>
{acts}
  </actuator>
  <sensor>
    <contact name="bottle_crate" body1="bottle" body2="crate" data="force" num="{CONTACT_SLOTS}"/>
  </sensor>
</mujoco>
"""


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
    return f"""{head}  <asset>
{meshes}
  </asset>
  <worldbody>
{_table_geom(sc["table"])}
    <body name="bottle">
      <freejoint name="bottle"/>
      {bottle_inner}
    </body>
{_kinematic_body("fork", Iso.translation(0.0, 0.0, 1.0), fork_geoms)}
  </worldbody>
  <contact>
{chr(10).join(pairs)}
  </contact>
</mujoco>
"""


# --------------------------------------------------------------------------------------------
# Running episodes
# --------------------------------------------------------------------------------------------


class _Peer:
    """Shared machinery: the model, a settled template state, driving the kinematic body."""

    kinematic: str

    def __init__(self, cfg: dict[str, Any], xml: str) -> None:
        self.cfg = cfg
        self.xml = xml
        phys = cfg["scene"]["physics"]
        self.dt = float(phys["dt_s"])
        self.substeps = int(phys["substeps"])
        self.max_speed = float(phys["divergence_speed_m_per_s"])
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.kin_qpos = int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, self.kinematic)])
        self.kin_dof = int(m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, self.kinematic)])
        self.bottle = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "bottle")
        self.kinematic_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, self.kinematic)
        self._vel = np.zeros(6)
        #: Seconds spent inside ``mj_step`` since construction (the rest of an episode is the
        #: Python driver: planning, kinematic updates, force read-out, evaluation).
        self.physics_s = 0.0

    @classmethod
    def from_toml(cls, text: str) -> Any:
        """The peer of the configuration ``text`` (an env's ``config_toml``)."""
        return cls(tomllib.loads(text))  # type: ignore[call-arg]  # subclasses take only cfg

    def settle(self, seconds: float = 0.25) -> None:
        """Steps the freshly built world so that episodes start from bodies at rest (the
        template world of ``SimWorld::settle``), and keeps that state as the template."""
        mujoco.mj_forward(self.model, self.data)
        mujoco.mj_step(self.model, self.data, nstep=math.ceil(seconds / self.dt) * self.substeps)
        self.template = mujoco.MjData(self.model)
        mujoco.mj_copyData(self.template, self.model, self.data)

    def body_pose(self, body: int) -> Iso:
        return Iso(self.data.xpos[body].copy(), self.data.xquat[body].copy())

    def diverged(self, body: int) -> bool:
        """``SimWorld::body_diverged``: non-finite, or faster than the limit (angular speed
        judged at 0.1 m)."""
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_BODY, body, self._vel, 0)
        wx, wy, wz, vx, vy, vz = self._vel.tolist()
        x, y, z = self.data.xpos[body].tolist()
        v = math.sqrt(vx * vx + vy * vy + vz * vz)
        w = math.sqrt(wx * wx + wy * wy + wz * wz)
        if not all(map(math.isfinite, (x, y, z, v, w))):
            return True
        return v > self.max_speed or w * 0.1 > self.max_speed

    def kinematic_schedule(self, poses: Iso) -> tuple[np.ndarray, np.ndarray]:
        """Per step k: the free joint's qpos at its start and the qvel that reaches pose k+1 at
        its end (linear velocity in the world, angular velocity in the body frame)."""
        p, q = poses.p, poses.q
        q = q / np.linalg.norm(q, axis=-1, keepdims=True)
        dq = qmul(q[1:], qconj(q[:-1]))
        w_world = q_to_rotvec(dq) / self.dt
        w_body = qrot(qconj(q[:-1]), w_world)
        v = (p[1:] - p[:-1]) / self.dt
        return np.concatenate([p[:-1], q[:-1]], axis=1), np.concatenate([v, w_body], axis=1)

    def place_kinematic(self, pose: Iso) -> None:
        a, d = self.kin_qpos, self.kin_dof
        self.data.qpos[a : a + 3] = pose.p
        self.data.qpos[a + 3 : a + 7] = pose.q
        self.data.qvel[d : d + 6] = 0.0


class PegInHolePeer(_Peer):
    """Peg-in-Hole in MuJoCo: ``peg_in_hole.rs`` step for step (module docstring for the
    deviations)."""

    kinematic = "gripper"

    def __init__(self, cfg: dict[str, Any]) -> None:
        grasp = cfg["scene"]["grasp"].get("model", "joint")
        arm = cfg["scene"].get("compliance", {}).get("model", "rigid")
        if grasp != "joint" or arm != "rigid":
            raise ValueError(
                f"the peer models the joint grasp on a rigid arm (preset v0), not "
                f"scene.grasp.model = {grasp!r} with scene.compliance.model = {arm!r}"
            )
        if cfg["motion"].get("insertion_end_depth_m") is not None:
            raise ValueError("the peer models the fixed stroke, not motion.insertion_end_depth_m")
        for field, peer_has in (("hole_plane_offset_m", "measures Xpih from the dividers' top"),
                                ("fork_yaw_deg", "holds the gripper unturned")):
            if cfg["motion"].get(field) not in (None, 0.0):
                raise ValueError(f"the peer {peer_has}, not motion.{field}")
        super().__init__(cfg, peg_in_hole_mjcf(cfg))
        m = self.model
        self.crate = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "crate")
        _, hole = crate_parts(cfg["scene"]["deposit_crate"], cfg["scene"]["bottle"])
        self.hole_in_crate = Iso.translation(*hole)
        self.grasp_dofs = [int(m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"grasp_{n}")]) for n in ("x", "y", "z", "rx", "ry", "rz")]
        self.grasp_qpos = [int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"grasp_{n}")]) for n in ("x", "y", "z", "rx", "ry", "rz")]
        sensor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, "bottle_crate")
        adr = int(m.sensor_adr[sensor])
        # The normal components (elliptic cones: the first of each contact's force triple).
        self._normals = slice(adr, adr + 3 * CONTACT_SLOTS, 3)
        self.settle()
        self.crate_rest = self.body_pose_of(self.template, self.crate)

    def body_pose_of(self, d: mujoco.MjData, body: int) -> Iso:
        return Iso(d.xpos[body].copy(), d.xquat[body].copy())

    def true_hole(self) -> Iso:
        return self.crate_rest * self.hole_in_crate

    def nominal_bottle_in_gripper(self) -> Iso:
        return Iso.translation(0.0, 0.0, -self.cfg["scene"]["grasp"]["height_m"])

    def bottle_crate_force(self) -> float:
        """Sum of the normal forces of the bottle-crate contacts of the last substep, read from a
        MuJoCo ``contact`` sensor (force in the contact frame, normal first)."""
        return float(self.data.sensordata[self._normals].sum())

    def bottle_crate_force_from_contacts(self) -> float:
        """The same from ``mjData.contact`` (slower; a cross-check of the sensor)."""
        d, m, total = self.data, self.model, 0.0
        f = np.zeros(6)
        for i in range(d.ncon):
            b1, b2 = m.geom_bodyid[d.contact.geom1[i]], m.geom_bodyid[d.contact.geom2[i]]
            if {b1, b2} == {self.bottle, self.crate}:
                mujoco.mj_contactForce(m, d, i, f)
                total += f[0]
        return total

    def run(
        self,
        x_pih_m: float,
        phi_pih_rad: float,
        hole_error: Iso | None = None,
        bottle_error: Iso | None = None,
        trace: list[dict[str, Any]] | None = None,
    ) -> dict[str, Any]:
        """One insertion (``PegInHole::execute`` + ``evaluate``). ``hole_error`` is the perceived
        hole frame in the true one, ``bottle_error`` the perceived bottle-in-gripper frame in the
        true one (both exact by default). ``trace`` collects the bottle and crate poses and the
        force after every step."""
        cfg = self.cfg
        mo = cfg["motion"]
        v, w, t_min = mo["speed_m_per_s"], math.radians(mo["angular_speed_deg_per_s"]), mo["min_phase_s"]
        true_hole = self.true_hole()
        perceived_hole = true_hole * (hole_error or Iso.identity())
        true_bottle = self.nominal_bottle_in_gripper()
        perceived_bottle = true_bottle * (bottle_error or Iso.identity())

        def bottle_at(z: float, tilt: float) -> Iso:
            return Iso.new([0.0, 0.0, z], [0.0, tilt, 0.0])

        path = (
            Path(bottle_at(mo["approach_height_m"], phi_pih_rad))
            .move_at(bottle_at(x_pih_m, phi_pih_rad), v, w, t_min)
            .move_at(bottle_at(x_pih_m, 0.0), v, w, t_min)
            .move_at(bottle_at(x_pih_m - mo["insertion_stroke_m"], 0.0), v, w, t_min)
            .hold(mo["settle_s"])
        )
        steps = math.ceil(path.duration() / self.dt)
        bottle_to_tcp = perceived_bottle.inverse()
        local = path.poses_at(np.arange(steps + 1) * self.dt)
        gripper = Iso(np.broadcast_to(perceived_hole.p, local.p.shape), np.broadcast_to(perceived_hole.q, local.q.shape)) * local
        gripper = gripper * Iso(np.broadcast_to(bottle_to_tcp.p, local.p.shape), np.broadcast_to(bottle_to_tcp.q, local.q.shape))
        qpos_k, qvel_k = self.kinematic_schedule(gripper)

        m, d = self.model, self.data
        mujoco.mj_copyData(d, m, self.template)
        g0 = Iso(gripper.p[0], gripper.q[0])
        self.place_kinematic(g0)
        # place_at_rest(bottle, g0 * true_bottle): the grasp joints at their zero, at rest.
        rel = true_bottle * self.nominal_bottle_in_gripper().inverse()
        assert np.allclose(rel.p, 0.0), "the true bottle is always the nominal grasp (peg_in_hole.rs)"
        d.qpos[self.grasp_qpos] = 0.0
        d.qvel[self.grasp_dofs] = 0.0
        d.ctrl[:] = 0.0
        a, dof = self.kin_qpos, self.kin_dof
        max_force, diverged, done = 0.0, False, 0
        for k in range(steps):
            d.qpos[a : a + 7] = qpos_k[k]
            d.qvel[dof : dof + 6] = qvel_k[k]
            force = 0.0
            for _ in range(self.substeps):
                t0 = perf_counter()
                mujoco.mj_step(m, d)
                self.physics_s += perf_counter() - t0
                force += self.bottle_crate_force()
            force /= self.substeps
            max_force = max(max_force, force)
            done = k + 1
            if trace is not None:
                trace.append({"t_s": done * self.dt, "bottle": self.body_pose(self.bottle), "crate": self.body_pose(self.crate), "force_n": force})
            if not math.isfinite(force) or self.diverged(self.bottle) or self.diverged(self.crate):
                diverged = True
                break
        return self.evaluate(max_force, diverged, done)

    def evaluate(self, max_force: float, diverged: bool, steps: int) -> dict[str, Any]:
        cap = self.cfg["reward"]["force_cap_n"]
        crate_end = self.body_pose(self.crate)
        bottle_end = self.body_pose(self.bottle)
        out: dict[str, Any] = {
            "max_force_n": min(max_force, cap),
            "max_force_uncapped_n": max_force,
            "crate_displacement_m": float(np.linalg.norm(crate_end.p - self.crate_rest.p)),
            "crate_rotation_rad": q_angle_between(crate_end.q, self.crate_rest.q),
            "physics_steps": steps,
        }
        if diverged or not np.all(np.isfinite(bottle_end.p)):
            return out | {"success": False, "diverged": True, "bottle_depth_m": math.nan, "bottle_lateral_m": math.nan, "bottle_tilt_rad": math.nan}
        hole_end = crate_end * self.hole_in_crate
        rel = hole_end.inverse() * bottle_end
        depth, lateral = -float(rel.p[2]), float(np.linalg.norm(rel.p[:2]))
        tilt = tilt_between(hole_end, bottle_end)
        s = self.cfg["success"]
        success = s["min_depth_m"] <= depth <= s["max_depth_m"] and lateral <= s["max_lateral_m"] and tilt <= math.radians(s["max_tilt_deg"])
        return out | {"success": bool(success), "diverged": False, "bottle_depth_m": depth, "bottle_lateral_m": lateral, "bottle_tilt_rad": tilt}


class PickUpPeer(_Peer):
    """Pick-Up in MuJoCo: ``pick_up.rs`` step for step (module docstring for the deviations)."""

    kinematic = "fork"

    def __init__(self, cfg: dict[str, Any]) -> None:
        super().__init__(cfg, pick_up_mjcf(cfg))
        self.settle()
        self.bottle_rest = Iso(self.template.xpos[self.bottle].copy(), self.template.xquat[self.bottle].copy())

    def true_bottle(self) -> Iso:
        return self.bottle_rest

    def approach_frame(self, perceived_bottle: Iso) -> Iso:
        """Origin on the perceived neck axis at the neck plane, x from the bottle to the gripper
        (world −x)."""
        neck = perceived_bottle.point([0.0, 0.0, self.cfg["motion"]["neck_plane_height_m"]])
        return Iso.new(neck, [0.0, 0.0, math.pi])

    def plan(self, h: float, x: float, phi: float, perceived_bottle: Iso) -> Path:
        mo = self.cfg["motion"]
        v, w, t_min = mo["speed_m_per_s"], math.radians(mo["angular_speed_deg_per_s"]), mo["min_phase_s"]
        a = self.approach_frame(perceived_bottle)
        start = a * Iso.translation(mo["approach_distance_m"], 0.0, h)
        in_slot = a * Iso.translation(mo["approach_distance_m"] + x, 0.0, h)
        pivot = Pivot(
            point=a.point([0.0, 0.0, h]),
            axis=qrot(a.q, np.array([0.0, 1.0, 0.0])),
            angle=-phi,  # Φpu > 0 lowers the prongs' tips
            lift=np.array([0.0, 0.0, mo["circular_lift_m"]]),
        )
        path = Path(start).move_at(in_slot, v, w, t_min).pivot_at(pivot, v, w, t_min)
        top = path.at
        end = Iso(top.p + np.array([0.0, 0.0, mo["final_lift_m"]]), top.q)
        return path.move_at(end, v, w, t_min).hold(mo["settle_s"])

    def clearance(self, bottle: Iso) -> float:
        """Height of the bottle's lowest point above the table, the bottle taken as its body
        (``pick_up::clearance``)."""
        return self._clearance(float(bottle.p[2]), float(bottle.z_axis()[2]))

    def _clearance(self, base: float, axis_z: float) -> float:
        b = self.cfg["scene"]["bottle"]
        top = base + b["body_height_m"] * axis_z
        spread = b["body_radius_m"] * math.sqrt(max(0.0, 1.0 - axis_z * axis_z))
        return min(base, top) - spread - float(self.bottle_rest.p[2])

    def run(
        self,
        h_pu_m: float,
        x_pu_m: float,
        phi_pu_rad: float,
        bottle_error: Iso | None = None,
        gripper_error: Iso | None = None,
        trace: list[dict[str, Any]] | None = None,
    ) -> dict[str, Any]:
        """One pick-up (``PickUp::execute`` + ``evaluate``). ``bottle_error``: the perceived bottle
        in the true bottle's frame; ``gripper_error``: the true TCP in the commanded one. ``trace``
        collects the bottle and fork poses after every step."""
        perceived = self.true_bottle() * (bottle_error or Iso.identity())
        err = gripper_error or Iso.identity()
        path = self.plan(h_pu_m, x_pu_m, phi_pu_rad, perceived)
        steps = math.ceil(path.duration() / self.dt)
        tcp = path.poses_at(np.arange(steps + 1) * self.dt)
        tcp = tcp * Iso(np.broadcast_to(err.p, tcp.p.shape), np.broadcast_to(err.q, tcp.q.shape))
        qpos_k, qvel_k = self.kinematic_schedule(tcp)

        m, d = self.model, self.data
        mujoco.mj_copyData(d, m, self.template)
        self.place_kinematic(Iso(tcp.p[0], tcp.q[0]))
        a, dof, bottle = self.kin_qpos, self.kin_dof, self.bottle
        max_lift, diverged, done = 0.0, False, 0
        for k in range(steps):
            d.qpos[a : a + 7] = qpos_k[k]
            d.qvel[dof : dof + 6] = qvel_k[k]
            t0 = perf_counter()
            mujoco.mj_step(m, d, nstep=self.substeps)
            self.physics_s += perf_counter() - t0
            done = k + 1
            if trace is not None:
                trace.append({"t_s": done * self.dt, "bottle": self.body_pose(bottle), "fork": self.body_pose(self.kinematic_body)})
            # The bottle's z axis is the last column of its rotation matrix (xmat, row-major).
            max_lift = max(max_lift, self._clearance(float(d.xpos[bottle, 2]), float(d.xmat[bottle, 8])))
            if self.diverged(self.bottle):
                diverged = True
                break
        return self.evaluate(max_lift, diverged, done)

    def grasp_score(self, gripper: Iso, bottle: Iso) -> float:
        f = self.cfg["scene"]["fork"]
        rel = gripper.inverse() * bottle
        axis = rel.z_axis()
        if axis[2] < 1e-3:
            return 0.0
        at = rel.p - axis * (rel.p[2] / axis[2])
        dist = math.hypot(at[0] + f["gap_m"] / 2, at[1])
        theta = math.acos(float(np.clip(axis[2], -1.0, 1.0)))
        # G's scales: the reward's, or the prongs' length and 45° (bottlegym's defaults).
        reward = self.cfg.get("reward", {})
        length = reward.get("grasp_score_length_m") or f["prong_length_m"]
        angle = math.radians(reward.get("grasp_score_angle_deg") or 45.0)
        return max(0.0, 1.0 - dist / length) * max(0.0, 1.0 - theta / angle)

    def evaluate(self, max_lift: float, diverged: bool, steps: int) -> dict[str, Any]:
        o = self.cfg["outcome"]
        bottle = self.body_pose(self.bottle)
        fork = self.body_pose(self.kinematic_body)
        finite = bool(np.all(np.isfinite(bottle.p)))
        diverged = diverged or not finite
        lift = self.clearance(bottle) if finite else math.nan
        tilt = tilt_between(Iso.identity(), bottle) if finite else math.nan
        disp = float(np.linalg.norm(bottle.p[:2] - self.bottle_rest.p[:2])) if finite else math.nan
        success = not diverged and lift >= o["min_lift_m"]
        if diverged:
            failure = "diverged"
        elif success:
            failure = "none"
        elif max_lift > o["lifted_threshold_m"]:
            failure = "slipped"
        elif tilt > math.radians(o["tipped_tilt_deg"]):
            failure = "tipped"
        elif disp > o["pushed_distance_m"]:
            failure = "pushed_away"
        else:
            failure = "missed"
        nan_if = (lambda v: math.nan) if diverged else (lambda v: v)  # noqa: E731
        return {
            "success": bool(success),
            "grasp_score": self.grasp_score(fork, bottle) if success else 0.0,
            "failure_cause": failure,
            "diverged": diverged,
            "bottle_lift_m": nan_if(lift),
            "max_lift_m": nan_if(max_lift),
            "bottle_tilt_rad": nan_if(tilt),
            "bottle_displacement_m": nan_if(disp),
            "physics_steps": steps,
        }
