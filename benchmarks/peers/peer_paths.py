"""Planned motions of the MuJoCo peer (``trajectory.rs``): min-jerk segments, slerp, pivots and
``move_at``/``pivot_at`` timing, evaluated vectorized over an episode's steps."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from peer_transforms import Iso, q_angle_between, q_from_rotvec, qmul, qrot

__all__ = ["Path", "Pivot", "Segment", "min_jerk", "slerp"]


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
