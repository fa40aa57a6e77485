"""The two MuJoCo peers, one per task (``peg_in_hole.rs``, ``pick_up.rs``): each action's plan, its
episode loop and bottlegym's outcome rules. The deviations are in ``mujoco_peer.py``'s docstring."""

from __future__ import annotations

import math
from time import perf_counter
from typing import Any

import mujoco
import numpy as np

from peer_episode import PeerBase
from peer_paths import Path, Pivot
from peer_scene import CONTACT_SLOTS, crate_parts, peg_in_hole_mjcf, pick_up_mjcf
from peer_transforms import Iso, q_angle_between, qrot, tilt_between

__all__ = ["PegInHolePeer", "PickUpPeer"]


class PegInHolePeer(PeerBase):
    """Peg-in-Hole in MuJoCo: ``peg_in_hole.rs`` step for step (``mujoco_peer.py``'s docstring for
    the deviations)."""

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


class PickUpPeer(PeerBase):
    """Pick-Up in MuJoCo: ``pick_up.rs`` step for step (``mujoco_peer.py``'s docstring for the
    deviations)."""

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
