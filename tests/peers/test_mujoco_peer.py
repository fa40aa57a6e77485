"""The MuJoCo peer (benchmarks/peers/): both models build from bottlegym's configuration, an
episode at the paper's optimum succeeds and one far off fails in each task, as in bottlegym, and
the comparison script's quick mode writes sane results. Skipped without ``mujoco``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

import bottlegym  # noqa: E402

# First: it puts the peer's folder on sys.path.
from peer_scripts import PEERS, run_python  # noqa: E402

from mujoco_peer import Iso, PegInHolePeer, PickUpPeer  # noqa: E402

PIH_OPTIMUM = bottlegym.agents.paper_facts("peg_in_hole")["optimum"]
PU_OPTIMUM = bottlegym.agents.paper_facts("pick_up")["optimum"]


@pytest.fixture(scope="module")
def pih() -> tuple[bottlegym.PegInHoleEnv, PegInHolePeer]:
    env = bottlegym.PegInHoleEnv(preset="v0", noise_model="none")
    return env, PegInHolePeer.from_toml(env.config_toml)


@pytest.fixture(scope="module")
def pu() -> tuple[bottlegym.PickUpEnv, PickUpPeer]:
    env = bottlegym.PickUpEnv(preset="v0", noise_model="none")
    return env, PickUpPeer.from_toml(env.config_toml)


def bottlegym_info(env: bottlegym.BottlegymEnv, params: tuple[float, ...]) -> dict:
    env.reset(seed=0)
    return env.step(env.to_normalized(list(params)))[4]


def test_models_carry_the_configured_masses_and_timestep(pih, pu) -> None:
    for env, peer in (pih, pu):
        m = peer.model
        phys = peer.cfg["scene"]["physics"]
        assert m.opt.timestep == pytest.approx(phys["dt_s"] / phys["substeps"])
        bottle = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "bottle")
        assert m.body_mass[bottle] == pytest.approx(peer.cfg["scene"]["bottle"]["mass_kg"])
        assert m.body_ipos[bottle][2] == pytest.approx(peer.cfg["scene"]["bottle"]["com_height_m"])
        assert m.nmesh == 4
    peer = pih[1]
    assert peer.model.body_mass[peer.crate] == pytest.approx(peer.cfg["scene"]["deposit_crate"]["mass_kg"])
    # The settled crate stands on the table and its hole is where bottlegym's is.
    np.testing.assert_allclose(peer.true_hole().p, bottlegym_info(pih[0], PIH_OPTIMUM)["true_hole"][:3], atol=1e-5)


def test_peg_in_hole_at_the_optimum_succeeds_and_far_off_fails(pih) -> None:
    env, peer = pih
    assert bottlegym_info(env, PIH_OPTIMUM)["success"]
    out = peer.run(*PIH_OPTIMUM)
    assert out["success"] and not out["diverged"], out
    assert out["max_force_n"] < 5.0 and 0.015 <= out["bottle_depth_m"] <= 0.03, out
    # Far too high: the fixed 25 mm stroke ends with the bottom above the hole plane.
    assert not bottlegym_info(env, (0.03, 0.0))["success"]
    assert not peer.run(0.03, 0.0)["success"]
    # Perceived 20 mm off the hole: the bottom lands on a divider.
    off = peer.run(*PIH_OPTIMUM, hole_error=Iso.translation(0.02, 0.0, 0.0))
    assert not off["success"] and off["max_force_n"] > 20.0, off


def test_pick_up_at_the_optimum_succeeds_and_over_the_crown_misses(pu) -> None:
    env, peer = pu
    assert bottlegym_info(env, PU_OPTIMUM)["success"]
    out = peer.run(*PU_OPTIMUM)
    assert out["success"] and out["failure_cause"] == "none" and out["grasp_score"] > 0.3, out
    assert out["bottle_lift_m"] > 0.25, out
    far = (0.02, -0.03, 0.0)
    assert bottlegym_info(env, far)["failure_cause"] == "missed"
    miss = peer.run(*far)
    assert not miss["success"] and miss["failure_cause"] == "missed", miss


def test_compare_quick_writes_sane_results(tmp_path: Path) -> None:
    proc = run_python(str(PEERS / "compare.py"), "--quick", "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    res = json.loads((tmp_path / "mujoco_compare_quick.json").read_text())
    assert res["noise_model"] == "none" and res["machine"] and res["date"]
    tasks = {t["task"]: t for t in res["tasks"]}
    assert set(tasks) == {"peg_in_hole", "pick_up"}
    for t in tasks.values():
        assert t["sets"] == len(t["records"]) >= 10
        assert t["episodes_per_s"]["bottlegym"] > 0 and t["episodes_per_s"]["mujoco"] > 0
        assert t["ratio_bottlegym_over_mujoco"] == pytest.approx(
            t["episodes_per_s"]["bottlegym"] / t["episodes_per_s"]["mujoco"]
        )
        assert 0.0 < t["mujoco_mj_step_share"] <= 1.0
        assert 0.7 <= t["success_agreement"] <= 1.0
        assert sum(t["confusion"].values()) == t["sets"]
    assert tasks["peg_in_hole"]["peak_force"]["pearson_r"] > 0.8
    md = (tmp_path / "mujoco_compare_quick.md").read_text()
    assert "| task | sets | bottlegym eps/s | MuJoCo eps/s |" in md and "2-core shared build machine" in md


def test_the_peer_at_mujoco_s_own_step_is_one_mj_step_per_control_step() -> None:
    # In a process of its own: compare.py pins every thread pool to one thread at import.
    probe = """
import json, sys
sys.path.insert(0, sys.argv[1])
import compare
env, peer, sets = compare.task_setup("peg_in_hole", quick=True, peer_substeps=1)
out = {"substeps": peer.substeps, "timestep": peer.model.opt.timestep,
       "aligned": bool(peer.run(float(sys.argv[2]), float(sys.argv[3]))["success"])}
try:
    compare.task_setup("pick_up", quick=True, peer_substeps=0)
except ValueError as e:
    out["error"] = str(e)
print(json.dumps(out))
"""
    proc = run_python("-c", probe, str(PEERS), *(str(v) for v in PIH_OPTIMUM))
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["substeps"] == 1
    assert out["timestep"] == pytest.approx(1 / 240)
    # The paper's optimum inserts at 240 Hz too: the coarse step still inserts a bottle.
    assert out["aligned"]
    assert "peer-substeps" in out["error"]


def test_compare_refuses_a_substep_setting_its_convergence_run_would_ignore(tmp_path: Path) -> None:
    proc = run_python(str(PEERS / "compare.py"), "--convergence", "--peer-substeps", "2", "--out", str(tmp_path))
    assert proc.returncode == 2, proc.stderr
    assert "--peer-substeps and --convergence exclude each other" in proc.stderr
    assert not any(tmp_path.iterdir()), "nothing was run or written"
