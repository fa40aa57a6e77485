"""The ``robot`` keyword from Python: the UR5 executes the paths (issue #17).

The physics of the arm is tested in Rust (``env/tests/arm.rs``); here: the keyword reaches the
``[robot]`` table of every kind of environment, the ``arm_*`` fields arrive in ``info`` only
with the arm, an unreachable path ends as ``unreachable`` naming the joint, and bad values are
``ConfigError``s that name the field.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import bottlegym

ARM_FIELDS = (
    "arm_unreachable",
    "arm_limiting_joint",
    "arm_unreachable_t_s",
    "arm_peak_joint_speed_rad_s",
    "arm_max_residual_m",
    "arm_max_residual_rad",
    "arm_first_contact",
    "arm_link_contact_s",
    "arm_ik_steps",
)

#: The paper's Peg-in-Hole optimum (§4.3), SI units.
PIH_PAPER = [0.0035, math.radians(5.0)]


def test_the_ur5_executes_the_peg_in_hole_and_reports_its_joints() -> None:
    env = gym.make("bottlegym/PegInHole-v1", robot="ur5")
    env.reset(seed=2)
    _, _, terminated, _, info = env.step(env.unwrapped.to_normalized(PIH_PAPER))
    assert terminated
    for field in ARM_FIELDS:
        assert field in info, field
    speeds = np.asarray(info["arm_peak_joint_speed_rad_s"])
    assert speeds.shape == (6,)
    # The primitive moves the arm, and no joint beats its 180°/s limit.
    assert speeds.max() > 0.1 and speeds.max() <= math.pi * (1 + 1e-9)
    assert info["arm_ik_steps"] == info["physics_steps"]
    assert info["arm_max_residual_m"] <= 1e-3
    free = gym.make("bottlegym/PegInHole-v1")
    free.reset(seed=2)
    _, _, _, _, free_info = free.step(free.unwrapped.to_normalized(PIH_PAPER))
    assert not any(field in free_info for field in ARM_FIELDS)


def test_a_base_out_of_reach_ends_the_pick_up_as_unreachable() -> None:
    far = {"robot": {"base": {"position_m": [-1.5, -0.5, 0.09]}}}
    env = gym.make("bottlegym/PickUp-v1", robot="ur5", config=far)
    env.reset(seed=0)
    _, reward, _, _, info = env.step(np.zeros(3, np.float32))
    assert info["failure_cause"] == "unreachable"
    assert info["arm_unreachable"] and info["arm_unreachable_t_s"] == 0.0
    assert not info["success"] and reward <= 0.0


def test_slow_joints_end_a_control_step_naming_the_joint() -> None:
    slow = {"robot": {"max_joint_speed_deg_s": [1, 1, 1, 1, 1, 1]}}
    env = gym.make("bottlegym/PegInHoleControl-v0", robot="ur5", config=slow)
    env.reset(seed=1)
    action = np.zeros(6, np.float32)
    action[0] = 1.0
    _, _, terminated, truncated, info = env.step(action)
    assert terminated and not truncated
    assert info["failure_cause"] == "unreachable"
    # A joint's name (``bottlegym_env::robot::JOINT_NAMES``), never empty once it limits.
    assert info["arm_limiting_joint"].startswith(("shoulder", "elbow", "wrist"))


def test_the_vector_env_takes_the_keyword_too() -> None:
    envs = gym.make_vec("bottlegym/PegInHole-v1", num_envs=2, vectorization_mode="vector_entry_point", robot="ur5")
    envs.reset(seed=0)
    _, _, _, _, infos = envs.step(np.zeros((2, 2), np.float32))
    assert np.asarray(infos["arm_peak_joint_speed_rad_s"]).shape == (2, 6)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"robot": "ur6"}, "robot: unknown variant `ur6`, expected `none` or `ur5`"),
        ({"robot": 5}, "robot must be a string"),
        ({"robot": "ur5", "config": {"robot": {"max_joint_speed_deg_s": [0, 1, 1, 1, 1, 1]}}}, r"robot\.max_joint_speed_deg_s\[0\]"),
    ],
)
def test_bad_robot_settings_are_config_errors_naming_the_field(kwargs: dict, field: str) -> None:
    # An unknown model is a TOML error that quotes the line and the accepted names.
    with pytest.raises(bottlegym.ConfigError, match=field):
        gym.make("bottlegym/PegInHole-v1", **kwargs)
