"""A MuJoCo peer of bottlegym's closed-loop Peg-in-Hole (``bottlegym/PegInHoleControl-v0``), for
the speed comparison of issue #16 only.

The scene is :class:`mujoco_peer.PegInHolePeer`'s: the same MJCF (table, free crate, kinematic
gripper with the bottle in the compliant six-axis joint grasp), the same settled template state,
time step (1/240 s × 4 substeps), force read-out and divergence rule; only the episode differs.
Instead of one scripted insertion per episode the policy moves the gripper, one control step at a
time:

* **Start** (``reset``): the template state restored, the gripper holding the bottle upright
  with its bottom centre ``motion.approach_height_m`` (0.05 m) above the hole plane on the hole
  axis, the grasp at rest. Perception is exact (bottlegym ``noise_model="none"``): the perceived
  hole is the true one.
* **Action**: 6 numbers in [-1, 1], ``[dx, dy, dz, rx, ry, rz]`` in the TCP frame, scaled by
  ``max_translation_m`` (0.01 m) and ``max_rotation_deg`` (2°) per control step. The commanded
  TCP pose becomes ``target * Delta``, ``Delta`` the translation followed by the rotation vector
  (nalgebra's ``Isometry3::new``), both in the TCP frame of the old target.
* **Motion**: a control step is ``dt_s · control_hz``⁻¹ = 12 physics steps at 20 Hz. Over them
  the kinematic gripper goes from the old commanded pose to the new one, linearly in
  translation and by slerp in rotation; each physics step is given the interpolated pose at its
  end, and the gripper coasts there at constant velocity over the substeps, as bottlegym's
  kinematic bodies do (deviation 1 of ``mujoco_peer.py``). At uniform fractions this is one
  constant velocity for the whole control step (``control_schedule``).
* **After each control step**: the bottle-crate normal force (each physics step's mean over its
  substeps, as ``PegInHolePeer.run``; the control step's force is the largest of its 12 steps),
  the bottle, TCP and crate poses, and the observation: the hole pose (on the crate as it is
  now) in the TCP frame, ``[x, y, z]`` m and a rotation vector ``[rx, ry, rz]`` rad, float32.
* **Episode end**: ``terminated`` when the force exceeds the protective stop
  (``protective_stop_n``, 150 N by default: the ``paper`` preset's ``motion.protective_stop_n``)
  after a control step; ``truncated`` at the time limit (10 s, 200 control steps) or when the
  physics diverges (bottlegym's rule, as in the one-step env). Nothing else ends an episode; in
  particular not an insertion.
* **Reward**: 1 while the bottle is inside the one-step env's success region (``success``:
  depth, lateral offset, tilt in the hole frame), 0 otherwise. A peer of the cost of a step, not
  a training signal.

The grasp is ``v0``'s joint (``scene.grasp.model = "joint"``, rigid arm): the configuration of
``bottlegym.PegInHoleEnv(preset="v0").config_toml``. Other grasps and the arm's compliance are
refused, because ``PegInHolePeer`` models neither.

Use::

    env = bottlegym.PegInHoleEnv(preset="v0", noise_model="none")
    peer = PegInHoleControlPeer.from_toml(env.config_toml)
    obs, info = peer.reset()
    obs, reward, terminated, truncated, info = peer.step(np.array([0, 0, -0.5, 0, 0, 0]))
"""

from __future__ import annotations

import math
from time import perf_counter
from typing import Any

import mujoco
import numpy as np
from mujoco_peer import Iso, PegInHolePeer, slerp

__all__ = ["PegInHoleControlPeer"]


class PegInHoleControlPeer(PegInHolePeer):
    """Closed-loop Peg-in-Hole on :class:`PegInHolePeer`'s scene: ``reset()`` / ``step(action)``
    with gymnasium's return values (module docstring for the loop)."""

    def __init__(
        self,
        cfg: dict[str, Any],
        control_hz: float = 20.0,
        time_limit_s: float = 10.0,
        max_translation_m: float = 0.01,
        max_rotation_deg: float = 2.0,
        protective_stop_n: float = 150.0,
    ) -> None:
        super().__init__(cfg)
        per_control = 1.0 / (control_hz * self.dt)
        self.physics_steps_per_control = round(per_control)
        if self.physics_steps_per_control < 1 or abs(per_control - self.physics_steps_per_control) > 1e-9:
            raise ValueError(f"control_hz = {control_hz} is not a whole number of {self.dt} s physics steps")
        self.max_control_steps = round(time_limit_s * control_hz)
        self.max_translation_m = float(max_translation_m)
        self.max_rotation_rad = math.radians(max_rotation_deg)
        self.protective_stop_n = float(protective_stop_n)
        m = self.model
        self.crate_qpos = int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "crate")])
        bottle_in_gripper = self.nominal_bottle_in_gripper()
        self.start_tcp = self.true_hole() * Iso.translation(0.0, 0.0, cfg["motion"]["approach_height_m"]) * bottle_in_gripper.inverse()
        # Interpolation fractions at the end of each physics step of a control step (0 first).
        self._s = np.arange(self.physics_steps_per_control + 1) / self.physics_steps_per_control
        success = cfg["success"]
        self._depth = (success["min_depth_m"], success["max_depth_m"])
        self._max_lateral = success["max_lateral_m"]
        self._max_tilt = math.radians(success["max_tilt_deg"])
        self.target = self.start_tcp
        self.control_steps = 0
        self.max_force_n = 0.0

    # ----------------------------------------------------------------------------------------

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Restores the settled template and grasps the bottle at the start pose. ``seed`` and
        ``options`` are accepted for gymnasium's signature; without noise nothing is random."""
        del seed, options
        m, d = self.model, self.data
        mujoco.mj_copyData(d, m, self.template)
        self.place_kinematic(self.start_tcp)
        d.qpos[self.grasp_qpos] = 0.0
        d.qvel[self.grasp_dofs] = 0.0
        d.ctrl[:] = 0.0
        mujoco.mj_kinematics(m, d)
        self.target = self.start_tcp
        self.control_steps = 0
        self.max_force_n = 0.0
        obs, info = self._observe(0.0)
        return obs, info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One control step: the action in [-1, 1]⁶ (a ``ValueError`` otherwise), 12 physics
        steps, the read-out. Returns ``(obs, reward, terminated, truncated, info)``."""
        a = np.asarray(action, dtype=float)
        if a.shape != (6,) or not np.all(np.abs(a) <= 1.0):
            raise ValueError(f"action must be 6 finite numbers in [-1, 1], got {action!r}")
        qpos_k, qvel = self.control_schedule(a)
        m, d = self.model, self.data
        a0, dof, substeps = self.kin_qpos, self.kin_dof, self.substeps
        normals = d.sensordata[self._normals]  # a view: the sensor's normal forces, updated in place
        force_max = 0.0
        for k in range(self.physics_steps_per_control):
            d.qpos[a0 : a0 + 7] = qpos_k[k]
            d.qvel[dof : dof + 6] = qvel
            force = 0.0
            for _ in range(substeps):
                t0 = perf_counter()
                mujoco.mj_step(m, d)
                self.physics_s += perf_counter() - t0
                force += float(normals.sum())
            force_max = max(force_max, force / substeps)
        # The poses after the last substep (mj_step leaves xpos one substep behind qpos).
        mujoco.mj_kinematics(m, d)
        self.control_steps += 1
        self.max_force_n = max(self.max_force_n, force_max)

        diverged = not math.isfinite(force_max) or self.diverged(self.bottle) or self.diverged(self.crate)
        stopped = not diverged and force_max > self.protective_stop_n
        obs, info = self._observe(force_max)
        info["stopped"] = stopped
        info["diverged"] = diverged
        terminated = stopped
        truncated = diverged or (not terminated and self.control_steps >= self.max_control_steps)
        reward = 1.0 if info["inserted"] else 0.0
        return obs, reward, terminated, truncated, info

    def control_schedule(self, action: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Moves the commanded TCP pose by ``action`` and returns the kinematic gripper's qpos at
        the start of each physics step of the control step, ``(n, 7)``, and its qvel, ``(6,)``.

        The motion from the old to the new target is linear in translation and a slerp in
        rotation at uniform fractions ``k/n``: one constant linear velocity (world) and one
        constant angular velocity (body frame) over the whole control step, so
        ``kinematic_schedule`` of the interpolated poses gives the same qvel at every step (a
        test checks it to 1e-9). It is computed once here, with MuJoCo's pose functions
        (numpy's overhead on single poses would be a sizeable part of a step)."""
        old_p, old_q = self.target.p, self.target.q
        dq = np.array([1.0, 0.0, 0.0, 0.0])
        mujoco.mju_quatIntegrate(dq, action[3:] * self.max_rotation_rad, 1.0)
        new_p, new_q = np.empty(3), np.empty(4)
        mujoco.mju_mulPose(new_p, new_q, old_p, old_q, action[:3] * self.max_translation_m, dq)
        mujoco.mju_normalize4(new_q)
        s = self._s[:-1, None]
        qpos = np.empty((self.physics_steps_per_control, 7))
        qpos[:, :3] = old_p + (new_p - old_p) * s
        qpos[:, 3:] = slerp(old_q, new_q, self._s[:-1])
        duration = self.physics_steps_per_control * self.dt
        qvel = np.empty(6)
        qvel[:3] = (new_p - old_p) / duration
        mujoco.mju_subQuat(qvel[3:], new_q, old_q)  # old · exp(w) = new, w in the old frame
        qvel[3:] /= duration
        self.target = Iso(new_p, new_q)
        return qpos, qvel

    # ----------------------------------------------------------------------------------------

    def tcp_pose(self) -> Iso:
        """The gripper's (TCP's) pose, from its free joint."""
        q = self.data.qpos[self.kin_qpos : self.kin_qpos + 7]
        return Iso(q[:3].copy(), q[3:].copy())

    def crate_pose(self) -> Iso:
        q = self.data.qpos[self.crate_qpos : self.crate_qpos + 7]
        return Iso(q[:3].copy(), q[3:].copy())

    def _observe(self, force_n: float) -> tuple[np.ndarray, dict[str, Any]]:
        """The observation and the info, with MuJoCo's pose functions (module docstring)."""
        tcp, crate, bottle = self.tcp_pose(), self.crate_pose(), self.body_pose(self.bottle)
        # The hole: the crate's frame moved to the target cell's opening.
        hole_p = np.empty(3)
        mujoco.mju_rotVecQuat(hole_p, self.hole_in_crate.p, crate.q)
        hole_p += crate.p
        inv_p, inv_q, rel_p, rel_q = np.empty(3), np.empty(4), np.empty(3), np.empty(4)
        mujoco.mju_negPose(inv_p, inv_q, tcp.p, tcp.q)
        mujoco.mju_mulPose(rel_p, rel_q, inv_p, inv_q, hole_p, crate.q)
        obs = np.concatenate([rel_p, _rotvec(rel_q)]).astype(np.float32)
        # The bottle in the hole frame: depth, lateral offset, tilt (the one-step env's rules).
        mujoco.mju_negPose(inv_p, inv_q, hole_p, crate.q)
        mujoco.mju_mulPose(rel_p, rel_q, inv_p, inv_q, bottle.p, bottle.q)
        depth, lateral = -float(rel_p[2]), math.hypot(float(rel_p[0]), float(rel_p[1]))
        # The angle between the z axes: cos = 1 - 2 (qx² + qy²) of the relative rotation.
        tilt = math.acos(min(1.0, max(-1.0, 1.0 - 2.0 * float(rel_q[1] ** 2 + rel_q[2] ** 2))))
        inserted = self._depth[0] <= depth <= self._depth[1] and lateral <= self._max_lateral and tilt <= self._max_tilt
        info: dict[str, Any] = {
            "force_n": force_n,
            "max_force_n": self.max_force_n,
            "bottle_pose": _record(bottle),
            "tcp_pose": _record(tcp),
            "crate_pose": _record(crate),
            "bottle_depth_m": depth,
            "bottle_lateral_m": lateral,
            "bottle_tilt_rad": tilt,
            "inserted": bool(inserted),
            "control_steps": self.control_steps,
            "elapsed_s": self.control_steps * self.physics_steps_per_control * self.dt,
            "stopped": False,
            "diverged": False,
        }
        return obs, info


def _rotvec(q: np.ndarray) -> np.ndarray:
    """The rotation vector of a unit quaternion, angle in [0, π] (``q_to_rotvec``'s)."""
    out = np.empty(3)
    mujoco.mju_quat2Vel(out, q, 1.0)
    return out


def _record(pose: Iso) -> np.ndarray:
    """``[x, y, z, rx, ry, rz]`` (m, rotation vector in rad), bottlegym's pose record."""
    return np.concatenate([pose.p, _rotvec(pose.q)])
