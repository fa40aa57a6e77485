"""The marker perception study (benchmarks/servo/, issue #33) and the servo noise model: the
renderer, the pose solver and the error model checked against OpenCV, an independent
implementation of each."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import cv2
import gymnasium as gym
import numpy as np
import pytest

import bottlegym
from bottlegym import _bottlegym as native

REPO = Path(__file__).resolve().parents[2]
STUDY = REPO / "benchmarks" / "servo" / "marker_study.py"
sys.path.insert(0, str(STUDY.parent))
import marker_study as ms  # noqa: E402

CAMERA = tuple(native.head_camera())


def _pose(z: float, tilt_deg: float, spin: float, x: float = 0.02, y: float = -0.01) -> np.ndarray:
    facing = cv2.Rodrigues(np.array([np.pi, 0.0, 0.0]))[0]
    r = facing @ cv2.Rodrigues(np.array([np.radians(tilt_deg), 0.0, spin]))[0]
    return np.array([x, y, z, *cv2.Rodrigues(r)[0].ravel()])


def test_a_rendered_marker_is_found_where_the_pinhole_law_puts_its_corners() -> None:
    """OpenCV finds the marker's id, and its corners within half a pixel of ``projectPoints`` of
    the true pose (with no blur or noise added: the renderer's geometry alone)."""
    spec = ms.MARKERS[0]
    det = ms.Detector(spec, CAMERA)  # type: ignore[arg-type]
    for pose in (_pose(0.6, 0.0, 0.3), _pose(0.9, 35.0, 1.0), _pose(1.2, 50.0, -2.0)):
        image = native.render_marker(det.white, spec.side_m, pose, CAMERA, 4)
        corners, ids, _ = det.detector.detectMarkers(image)
        assert ids is not None and spec.marker_id in ids.ravel()
        found = corners[list(ids.ravel()).index(spec.marker_id)].reshape(4, 2)
        assert np.abs(found - det.true_corners(pose)).max() < 0.5


def test_the_pose_solver_agrees_with_opencvs_on_the_same_noisy_corners() -> None:
    """``solve_marker_pose`` (Levenberg-Marquardt, the renderer's pixel convention) and
    ``cv2.solvePnP(SOLVEPNP_ITERATIVE)`` (OpenCV's convention) give the same pose."""
    rng = np.random.default_rng(0)
    det = ms.Detector(ms.MARKERS[0], CAMERA)  # type: ignore[arg-type]
    for pose in (_pose(0.7, 20.0, 0.5), _pose(1.1, 45.0, 2.0, x=-0.1, y=0.05)):
        noisy = det.true_corners(pose) + rng.normal(0.0, 0.5, (4, 2))
        ours = native.solve_marker_pose((noisy + 0.5).tolist(), 0.10, pose, CAMERA)
        ok, rvec, tvec = cv2.solvePnP(det.obj, noisy, det.k, None, rvec=pose[3:].copy(), tvec=pose[:3].copy(),
                                      useExtrinsicGuess=True, flags=cv2.SOLVEPNP_ITERATIVE)
        assert ok
        assert np.abs(ours[:3] - tvec.ravel()).max() < 1e-6
        assert ms.rotation_error_deg(ours[3:], rvec.ravel()) < 1e-4


def test_the_quick_study_fits_and_validates_the_model(tmp_path: Path) -> None:
    """The fast model's median position error is within the stated tolerance of the detector's
    in every distance band, on poses the fit never saw; the tables and the command are written."""
    subprocess.run([sys.executable, str(STUDY), "--quick", "--out", str(tmp_path)], check=True, cwd=tmp_path,
                   stdout=subprocess.DEVNULL)
    out = json.loads((tmp_path / "results.json").read_text())
    for marker in out["markers"]:
        assert 0.0 < marker["fit"]["sigma_px"] < 2.0 and 0.0 < marker["fit"]["shrink_px"] < 1.0
        assert marker["validation"]["all_within_tolerance"], marker["validation"]["bands"]
    assert "--quick" in (tmp_path / "README.md").read_text()


def test_the_recorded_model_is_the_one_the_env_runs() -> None:
    """The constants of ``bottlegym_env::servo::MarkerModel`` are the recorded study's fit."""
    recorded = json.loads((REPO / "benchmarks" / "results" / "servo" / "results.json").read_text())
    fits = {m["name"]: m["fit"] for m in recorded["markers"]}
    source = (REPO / "env" / "src" / "servo.rs").read_text()
    for name, const in (("crate", "CRATE_ARUCO"), ("bottle", "ALVAR_4CM")):
        block = source[source.index(f"pub const {const}"):][:200]
        assert f"sigma_px: {fits[name]['sigma_px']:.3f}" in block, (name, block)
        assert f"shrink_px: {fits[name]['shrink_px']:.3f}" in block, (name, block)


@pytest.mark.parametrize("env_id", ["bottlegym/PegInHole-v1", "bottlegym/PickUp-v1", "bottlegym/BottleDeposit-v0"])
def test_noise_model_servo_reports_its_loop_in_the_info(env_id: str) -> None:
    env = gym.make(env_id, noise_model="servo")
    _, info = env.reset(seed=3)
    for key in ("servo_iterations", "servo_lost_readings", "servo_final_distance_m", "servo_residual_m"):
        assert key in info
    assert info["servo_final_distance_m"] < 0.005
    _, _, _, _, step_info = env.step(np.zeros(env.action_space.shape, np.float32))
    assert step_info["servo_iterations"] == info["servo_iterations"]


@pytest.mark.parametrize("env_id", ["bottlegym/PegInHoleControl-v0", "bottlegym/PickUpControl-v0"])
def test_the_control_envs_start_from_the_servos_readings(env_id: str) -> None:
    """A control episode perceives what the one-step episode of its seed perceives, the servo
    included."""
    one_step = env_id.replace("Control-v0", "-v1")
    _, control = gym.make(env_id, noise_model="servo").reset(seed=4)
    _, single = gym.make(one_step, noise_model="servo").reset(seed=4)
    assert control["servo_iterations"] == single["servo_iterations"] >= 1
    assert control["servo_final_distance_m"] == single["servo_final_distance_m"]


def test_a_bad_servo_setting_is_a_config_error_naming_the_field() -> None:
    with pytest.raises(bottlegym.ConfigError, match=r"noise\.servo\.gain"):
        gym.make("bottlegym/PegInHole-v1", noise_model="servo", noise={"servo": {"gain": 3.0}})
