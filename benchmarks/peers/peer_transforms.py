"""Rigid transforms for the MuJoCo peer (``mujoco_peer.py``): quaternions w, x, y, z, as MuJoCo,
broadcasting over leading axes.

The formulas are nalgebra's, not the shortest numpy ones, so that planned durations round like
bottlegym's (deviation 9 of ``mujoco_peer.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Iso", "q_angle_between", "q_from_rotvec", "q_to_rotvec", "qconj", "qmul", "qrot", "tilt_between"]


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
