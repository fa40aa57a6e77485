"""The closed-loop MuJoCo peer (benchmarks/peers/control_peer.py), physically: a zero action
keeps the bottle still, a descent follows the command until the bottle meets the crate's floor,
a push into the floor trips the protective stop; the motion is ``kinematic_schedule``'s; the
speed harness's quick mode writes sane results. Skipped without ``mujoco``."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")

import bottlegym  # noqa: E402

# First: it puts the peer's folder on sys.path.
from peer_scripts import PEERS, run_python  # noqa: E402

from control_peer import PegInHoleControlPeer  # noqa: E402
from mujoco_peer import Iso, slerp  # noqa: E402

DESCEND = np.array([0.0, 0.0, -0.5, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def peer() -> PegInHoleControlPeer:
    return PegInHoleControlPeer.from_toml(bottlegym.PegInHoleEnv(preset="v0", noise_model="none").config_toml)


def test_the_loop_is_the_documented_one(peer: PegInHoleControlPeer) -> None:
    assert peer.physics_steps_per_control == 12 and peer.substeps == 4
    assert peer.dt == pytest.approx(1.0 / 240.0)
    assert peer.max_control_steps == 200
    obs, info = peer.reset()
    # The bottom centre 0.05 m above the hole plane on its axis, upright: the hole is straight
    # below the TCP, 0.05 m + the grasp height (0.19 m).
    grasp_m = peer.cfg["scene"]["grasp"]["height_m"]
    np.testing.assert_allclose(obs, [0.0, 0.0, -(0.05 + grasp_m), 0.0, 0.0, 0.0], atol=1e-6)
    assert obs.dtype == np.float32 and obs.shape == (6,)
    assert info["bottle_depth_m"] == pytest.approx(-0.05, abs=1e-9)
    assert info["bottle_lateral_m"] < 1e-9 and info["bottle_tilt_rad"] < 1e-9


def test_the_paper_preset_is_refused() -> None:
    with pytest.raises(ValueError, match="joint grasp"):
        PegInHoleControlPeer.from_toml(bottlegym.PegInHoleEnv(noise_model="none").config_toml)


def test_zero_action_keeps_the_bottle_still_until_the_time_limit(peer: PegInHoleControlPeer) -> None:
    obs0, info0 = peer.reset()
    start = info0["bottle_pose"]
    for k in range(1, 201):
        obs, reward, terminated, truncated, info = peer.step(np.zeros(6))
        assert not terminated and info["force_n"] == 0.0
        assert truncated == (k == 200)
        if k == 40:  # 2 s
            drift = np.linalg.norm(info["bottle_pose"][:3] - start[:3])
            assert drift < 1e-3, drift
            # What is left is the grasp's sag under the bottle's weight, m g / k = 59 µm.
            assert drift == pytest.approx(0.3 * 9.81 / 5.0e4, rel=0.05)
            assert np.linalg.norm(info["bottle_pose"][3:] - start[3:]) < 1e-6
            np.testing.assert_allclose(obs, obs0, atol=1e-7)
    assert info["elapsed_s"] == pytest.approx(10.0) and reward == 0.0
    # reset restores the start.
    obs, info = peer.reset()
    np.testing.assert_allclose(obs, obs0, atol=0)
    np.testing.assert_allclose(info["bottle_pose"], start, atol=0)


def test_descent_follows_the_command_until_the_floor_and_the_grasp_then_saturates(peer: PegInHoleControlPeer) -> None:
    _, info = peer.reset()
    z0 = info["bottle_pose"][2]
    contact = None
    for k in range(1, 201):
        _, reward, terminated, truncated, info = peer.step(DESCEND)
        assert not terminated, info
        if info["force_n"] > 1.0:
            contact = k if contact is None else contact
        if contact is None:
            # 5 mm per control step; the bottle lags the gripper only by the grasp's sag.
            assert info["bottle_pose"][2] - z0 == pytest.approx(-0.005 * k, abs=2e-4), k
            assert info["bottle_lateral_m"] < 1e-6 and info["bottle_tilt_rad"] < 1e-6
            # Inside the success depths the bottle counts as inserted.
            assert info["inserted"] == (0.015 <= info["bottle_depth_m"] <= 0.065) and reward == float(info["inserted"])
        elif k >= contact + 2:
            # On the floor (0.12 m below the hole plane), pressed by the grasp's 80 N limit plus
            # the bottle's weight, while the gripper goes on down: below the 150 N stop.
            assert info["bottle_depth_m"] == pytest.approx(0.12, abs=1e-3), k
            assert info["force_n"] == pytest.approx(80.0 + 0.3 * 9.81, abs=1.0), k
    # The bottom centre starts 0.05 m above the hole plane, the cell is 0.12 m deep: 34 steps.
    assert contact in (34, 35), contact
    assert truncated and info["max_force_n"] < peer.protective_stop_n


def test_a_tilting_push_into_the_floor_trips_the_protective_stop(peer: PegInHoleControlPeer) -> None:
    peer.reset()
    for _ in range(17):  # 10 mm per step: the bottom reaches the floor after 17 steps
        _, _, terminated, _, info = peer.step(np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]))
        assert not terminated
    assert info["bottle_depth_m"] == pytest.approx(0.12, abs=2e-3)
    # Pressing on while tipping about the TCP's y axis swings the bottom into a divider: with the
    # floor's 83 N the normal forces add up past the stop.
    for k in range(1, 21):
        _, _, terminated, truncated, info = peer.step(np.array([0.0, 0.0, -1.0, 0.0, 1.0, 0.0]))
        if terminated:
            break
    assert terminated and not truncated and info["stopped"] and not info["diverged"], info
    assert info["force_n"] > peer.protective_stop_n and info["max_force_n"] == info["force_n"]
    assert k <= 10


def test_the_schedule_is_kinematic_schedules(peer: PegInHoleControlPeer) -> None:
    rng = np.random.default_rng(3)
    peer.reset()
    for _ in range(5):
        a = rng.uniform(-1.0, 1.0, 6)
        old = peer.target
        qpos, qvel = peer.control_schedule(a)
        new = old * Iso.new(a[:3] * 0.01, a[3:] * math.radians(2.0))
        np.testing.assert_allclose(peer.target.p, new.p, atol=1e-15)
        np.testing.assert_allclose(peer.target.q, new.q / np.linalg.norm(new.q), atol=1e-15)
        s = np.arange(13) / 12
        poses = Iso(old.p + (new.p - old.p) * s[:, None], slerp(old.q, new.q, s))
        ref_qpos, ref_qvel = peer.kinematic_schedule(poses)
        np.testing.assert_allclose(qpos[:, :3], ref_qpos[:, :3], atol=1e-15)
        np.testing.assert_allclose(qpos[:, 3:] / np.linalg.norm(qpos[:, 3:], axis=1, keepdims=True), ref_qpos[:, 3:], atol=1e-14)
        np.testing.assert_allclose(np.broadcast_to(qvel, ref_qvel.shape), ref_qvel, atol=1e-9)


@pytest.mark.parametrize("action", [np.full(6, np.nan), np.zeros(5), np.array([0, 0, 1.5, 0, 0, 0]), [[0.0] * 6]])
def test_bad_actions_raise(peer: PegInHoleControlPeer, action: object) -> None:
    peer.reset()
    with pytest.raises(ValueError, match=r"\[-1, 1\]"):
        peer.step(action)


def test_control_speed_quick_writes_sane_results(tmp_path: Path) -> None:
    proc = run_python(
        str(PEERS / "control_speed.py"), "--quick", "--rounds", "2", "--steps-per-round", "20", "--out", str(tmp_path)
    )
    assert proc.returncode == 0, proc.stderr
    res = json.loads((tmp_path / "mujoco_control_speed_quick.json").read_text())
    assert res["loop"]["physics_steps_per_control"] == 12 and res["loop"]["control_hz"] == pytest.approx(20.0)
    assert [p["policy"] for p in res["policies"]] == ["zero", "random", "descend"]
    registered = res["bottlegym_status"] == "measured"
    for p in res["policies"]:
        m = p["mujoco"]
        assert m["control_steps"] == 40 and m["steps_per_s"] > 0 and 0.0 < m["mj_step_share"] <= 1.0
        if registered:
            assert p["ratio_bottlegym_over_mujoco"] == pytest.approx(p["bottlegym"]["steps_per_s"] / m["steps_per_s"])
        else:
            assert p["bottlegym"] is None and p["ratio_bottlegym_over_mujoco"] is None
    contact = {p["policy"]: p["mujoco"]["contact_step_share"] for p in res["policies"]}
    assert contact["zero"] == 0.0 and contact["descend"] > 0.0
    md = (tmp_path / "mujoco_control_speed_quick.md").read_text()
    assert "| policy | control steps per side | bottlegym steps/s | MuJoCo steps/s |" in md
    assert registered or "bottlegym side not measured" in md
