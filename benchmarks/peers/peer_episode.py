"""What both MuJoCo peers share when running an episode (``sim_world.rs``): the compiled model, the
settled template state, the kinematic body's per-step schedule and the divergence rule."""

from __future__ import annotations

import math
try:
    import tomllib
except ImportError:  # Python < 3.11
    import tomli as tomllib  # type: ignore[no-redef]
from typing import Any

import mujoco
import numpy as np

from peer_transforms import Iso, q_to_rotvec, qconj, qmul, qrot

__all__ = ["PeerBase"]


class PeerBase:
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
