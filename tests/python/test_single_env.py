"""The single environments: spaces, the action mapping, infos, seeding and options."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import bottlegym
from helpers import ACT_DIM, OBS_DIM, random_actions

#: The paper's parameter ranges (§3.3), SI units: the physical ends of normalized -1 and 1.
PAPER_RANGES = {
    "bottlegym/PegInHole-v0": (
        ["x_pih_m", "phi_pih_rad"],
        [-0.03, -math.pi / 4],
        [0.03, math.pi / 4],
    ),
    "bottlegym/PickUp-v0": (
        ["h_pu_m", "x_pu_m", "phi_pu_rad"],
        [-0.02, -0.06, -math.pi / 4],
        [0.02, 0.0, math.pi / 4],
    ),
}

#: Info keys every step must report besides the poses.
STEP_KEYS = {
    "bottlegym/PegInHole-v0": {"params", "success", "max_force_n", "crate_displacement_m", "diverged", "seed"},
    "bottlegym/PickUp-v0": {"params", "success", "grasp_score", "failure_cause", "diverged", "seed"},
}

#: The true and perceived poses every reset and step reports.
POSE_KEYS = {
    "bottlegym/PegInHole-v0": {
        "true_hole",
        "perceived_hole",
        "true_bottle_in_gripper",
        "perceived_bottle_in_gripper",
        "gripper_start",
    },
    "bottlegym/PickUp-v0": {"true_bottle", "perceived_bottle", "gripper_error", "gripper_start"},
}


# Both versions of each environment share its spaces and infos.
for _table in (PAPER_RANGES, STEP_KEYS, POSE_KEYS):
    _table.update({k.replace("-v0", "-v1"): v for k, v in list(_table.items())})  # type: ignore[attr-defined]


def test_spaces_are_normalized_float32_boxes(env_id: str, env: bottlegym.BottlegymEnv) -> None:
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, shape=(ACT_DIM[env_id],), dtype=np.float32)
    assert isinstance(env.observation_space, gym.spaces.Box)
    assert env.observation_space.dtype == np.float32
    assert env.observation_space.shape == (OBS_DIM[env_id],)
    obs, _ = env.reset(seed=3)
    assert obs.dtype == np.float32 and obs in env.observation_space
    obs, *_ = env.step(env.action_space.sample())
    assert obs in env.observation_space


@pytest.mark.one_step
def test_actions_map_linearly_onto_the_paper_ranges(env_id: str, env: bottlegym.BottlegymEnv) -> None:
    names, low, high = PAPER_RANGES[env_id]
    assert env.action_names == names
    np.testing.assert_allclose(env.action_low, low, rtol=0, atol=1e-15)
    np.testing.assert_allclose(env.action_high, high, rtol=0, atol=1e-15)
    dim = len(names)
    # The ends map exactly onto the bounds, the centre onto the midpoint.
    np.testing.assert_array_equal(env.to_physical(-np.ones(dim, np.float32)), env.action_low)
    np.testing.assert_array_equal(env.to_physical(np.ones(dim, np.float32)), env.action_high)
    for a in random_actions(20, dim, seed=1):
        expected = env.action_low + (a.astype(np.float64) + 1) / 2 * (env.action_high - env.action_low)
        np.testing.assert_allclose(env.to_physical(a), expected, rtol=0, atol=1e-15)
        np.testing.assert_allclose(env.to_normalized(env.to_physical(a)), a, rtol=0, atol=1e-12)


@pytest.mark.one_step
def test_info_params_are_the_executed_physical_action(env: bottlegym.BottlegymEnv) -> None:
    env.reset(seed=0)
    a = env.action_space.sample()
    _, _, _, _, info = env.step(a)
    np.testing.assert_array_equal(info["params"], env.to_physical(a))
    assert info["params"].dtype == np.float64


@pytest.mark.one_step
def test_infos_carry_outcome_and_poses(env_id: str, env: bottlegym.BottlegymEnv) -> None:
    _, reset_info = env.reset(seed=0)
    assert set(reset_info) == {"seed"} | POSE_KEYS[env_id]
    _, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert STEP_KEYS[env_id] | POSE_KEYS[env_id] <= set(info)
    for key in POSE_KEYS[env_id]:
        assert info[key].shape == (6,) and info[key].dtype == np.float64, key
        np.testing.assert_array_equal(info[key], reset_info[key])
    assert isinstance(info["success"], bool)
    assert terminated != truncated, "every step ends the episode, one way"
    if env_id.startswith("bottlegym/PegInHole-"):
        assert 0 <= info["max_force_n"] <= 150.0
        assert info["crate_displacement_m"] >= 0
    else:
        assert 0 <= info["grasp_score"] <= 1
        assert info["failure_cause"] in {"none", "missed", "tipped", "pushed_away", "slipped", "diverged"}
        assert (info["failure_cause"] == "none") == info["success"]
    assert reward == pytest.approx(float(info["success"])) or info.get("diverged")


def test_the_paper_optimum_inserts_without_noise() -> None:
    env = bottlegym.PegInHoleEnv(noise_model="none")
    env.reset(seed=1)
    _, reward, terminated, _, info = env.step(env.to_normalized([0.0035, math.radians(5)]))
    assert terminated and info["success"] and reward == 1.0
    np.testing.assert_allclose(info["params"], [0.0035, math.radians(5)], rtol=0, atol=1e-15)


def test_reset_seed_is_the_rust_seed(env: bottlegym.BottlegymEnv) -> None:
    """reset(seed=s) seeds the Rust environment with s: its episode k has seed derive_seed(s, k),
    as in the `bottlegym episode --seed s` command line."""
    _, info = env.reset(seed=7)
    assert info["seed"] == bottlegym.derive_seed(7, 0)
    env.step(env.action_space.sample())
    _, info = env.reset()
    assert info["seed"] == bottlegym.derive_seed(7, 1)


@pytest.mark.one_step
def test_noise_model_none_makes_perception_exact(env_id: str) -> None:
    env = gym.make(env_id, noise_model="none").unwrapped
    _, info = env.reset(seed=5)
    perceived_key = None
    for key in POSE_KEYS[env_id]:
        if key.startswith("perceived_"):
            perceived_key = key
            true_key = "true_" + key.removeprefix("perceived_")
            np.testing.assert_allclose(info[perceived_key], info[true_key], rtol=0, atol=1e-12)
    assert perceived_key is not None


def test_noise_levels_and_config_overrides_reach_the_configuration() -> None:
    env = bottlegym.PegInHoleEnv(
        config={"reward": {"force_penalty": 0.5}},
        noise={"hole": {"position_sigma_m": 0.002}},
        noise_model="isotropic",
    )
    toml = env.config_toml
    assert 'model = "isotropic"' in toml
    assert "position_sigma_m = 0.002" in toml
    assert "rotation_sigma_deg = 3.0" in toml, "a partial noise table keeps the other defaults"
    assert "force_penalty = 0.5" in toml
    same = bottlegym.PegInHoleEnv(
        config='[reward]\nforce_penalty = 0.5\n[noise]\nmodel = "isotropic"\n[noise.hole]\nposition_sigma_m = 0.002\n'
    )
    assert same.config_toml == toml, "a TOML string and a dict configure alike"


def test_noise_keywords_override_config() -> None:
    env = bottlegym.PegInHoleEnv(config={"noise": {"model": "isotropic"}}, noise_model="none")
    assert 'model = "none"' in env.config_toml


def test_reset_options_reconfigure_until_other_options(env_id: str) -> None:
    env = gym.make(env_id).unwrapped
    assert 'model = "paper"' in env.config_toml
    env.reset(seed=0, options={"noise_model": "none"})
    assert 'model = "none"' in env.config_toml
    env.reset()  # no options: the configuration stays
    assert 'model = "none"' in env.config_toml
    env.reset(options={})  # empty options: back to the constructor's configuration
    assert 'model = "paper"' in env.config_toml


def test_reset_options_with_a_seed_are_reproducible() -> None:
    a = bottlegym.PegInHoleEnv()
    b = bottlegym.PegInHoleEnv()
    options = {"noise": {"hole": {"position_sigma_m": 0.001}}}
    obs_a, info_a = a.reset(seed=11, options=options)
    obs_b, info_b = b.reset(seed=11, options=options)
    np.testing.assert_array_equal(obs_a, obs_b)
    assert info_a["seed"] == info_b["seed"] == bottlegym.derive_seed(11, 0)


@pytest.mark.one_step
def test_every_step_terminates_and_needs_a_reset(env: bottlegym.BottlegymEnv) -> None:
    env.reset(seed=0)
    _, _, terminated, truncated, _ = env.step(env.action_space.sample())
    assert terminated or truncated
    with pytest.raises(bottlegym.ResetNeeded, match="reset"):
        env.step(env.action_space.sample())


@pytest.mark.one_step
def test_lists_and_float64_arrays_are_accepted_as_actions(env_id: str, env: bottlegym.BottlegymEnv) -> None:
    dim = ACT_DIM[env_id]
    env.reset(seed=0)
    _, _, _, _, info_list = env.step([0.0] * dim)
    env.reset(seed=0)
    _, _, _, _, info_f64 = env.step(np.zeros(dim, np.float64))
    env.reset(seed=0)
    _, _, _, _, info_int_list = env.step([0] * dim)
    for info in (info_f64, info_int_list):
        np.testing.assert_array_equal(info["params"], info_list["params"])
        assert info["success"] == info_list["success"]


def test_a_fixed_error_is_the_perceived_frame_in_the_true_frame() -> None:
    env = bottlegym.PegInHoleEnv(preset="v0", noise_model="fixed", hole_error=[0.01, 0, 0, 0, 0, 5.0])
    _, info = env.reset(seed=2)
    true_hole, perceived = info["true_hole"], info["perceived_hole"]
    # The hole frame is level: 10 mm along its own x and 5° about its own z.
    assert np.linalg.norm(perceived[:3] - true_hole[:3]) == pytest.approx(0.01, abs=1e-12)
    assert perceived[5] - true_hole[5] == pytest.approx(math.radians(5.0), abs=1e-9)
    # On the paper preset the error perturbs the crate's frame, level and parallel to the hole's:
    # the same offset moves the hole by the same 10 mm, a turn about z also swings it about the
    # crate's centre (the world origin), on a chord of 2 r sin(2.5°).
    paper = bottlegym.PegInHoleEnv(preset="paper", noise_model="fixed", hole_error=[0.01, 0, 0, 0, 0, 0])
    _, info = paper.reset(seed=2)
    assert np.linalg.norm(info["perceived_hole"][:3] - info["true_hole"][:3]) == pytest.approx(0.01, abs=1e-12)
    turned = bottlegym.PegInHoleEnv(preset="paper", noise_model="fixed", hole_error=[0, 0, 0, 0, 0, 5.0])
    _, info = turned.reset(seed=2)
    true_hole, perceived = info["true_hole"], info["perceived_hole"]
    chord = 2 * np.linalg.norm(true_hole[:2]) * math.sin(math.radians(2.5))
    assert np.linalg.norm(perceived[:2] - true_hole[:2]) == pytest.approx(chord, rel=1e-3)
    np.testing.assert_array_equal(info["perceived_bottle_in_gripper"], info["true_bottle_in_gripper"])
    # A zero fixed error is exact perception, draw for draw.
    zero = bottlegym.PickUpEnv(noise_model="fixed", gripper_error=(0,) * 6, bottle_error=np.zeros(6))
    exact = bottlegym.PickUpEnv(noise_model="none")
    for a, b in zip(zero.reset(seed=4), exact.reset(seed=4)):
        np.testing.assert_equal(a, b)
    assert 'fixed_error = [0.01, 0.0, 0.0, 0.0, 0.0, 5.0]' in env.config_toml


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"hole_error": [0.01] * 6}, bottlegym.ConfigError, "hole_error needs noise_model='fixed'"),
        ({"noise_model": "paper", "bottle_error": [0] * 6}, bottlegym.ConfigError, "bottle_error needs"),
        ({"noise_model": "fixed", "hole_error": [0, 0, 0]}, bottlegym.ConfigError, "hole_error must be .* got 3"),
        ({"noise_model": "fixed", "hole_error": 0.01}, TypeError, "hole_error must be a sequence"),
        ({"noise_model": "fixed", "hole_error": "0,0,0,0,0,0"}, TypeError, "hole_error"),
        ({"noise_model": "fixed", "bottle_error": [0, 0, 0, 0, 0, "x"]}, TypeError, "bottle_error"),
        ({"noise_model": "fixed", "hole_error": [0, 0, 0, 50, 0, 0]}, bottlegym.ConfigError, r"hole_error\[3\] = 50.*\[-45, 45\]"),
    ],
)
def test_bad_fixed_errors_name_the_keyword(kwargs: dict[str, object], error: type[Exception], match: str) -> None:
    with pytest.raises(error, match=match):
        bottlegym.PegInHoleEnv(**kwargs)  # type: ignore[arg-type]


def test_pick_up_takes_a_gripper_error_and_the_vector_envs_the_same_keywords() -> None:
    with pytest.raises(TypeError):
        bottlegym.PickUpEnv(noise_model="fixed", hole_error=[0] * 6)  # type: ignore[call-arg]
    envs = gym.make_vec("bottlegym/PickUp-v0", num_envs=2, noise_model="fixed", gripper_error=[0, 0.002, 0, 0, 0, 0])
    _, info = envs.reset(seed=0)
    np.testing.assert_allclose(info["gripper_error"][:, :3], [[0, 0.002, 0]] * 2, atol=1e-15)


@pytest.mark.parametrize("name", ["PegInHole", "PickUp"])
def test_v0_is_the_v0_preset_and_v1_the_paper_preset(name: str) -> None:
    v0 = gym.make(f"bottlegym/{name}-v0").unwrapped
    v1 = gym.make(f"bottlegym/{name}-v1").unwrapped
    assert (v0.preset, v1.preset) == ("v0", "paper")
    assert gym.make(f"bottlegym/{name}-v1", preset="robot").unwrapped.preset == "robot"
    cls = {"PegInHole": bottlegym.PegInHoleEnv, "PickUp": bottlegym.PickUpEnv}[name]
    direct = cls(preset="v0")
    assert v0.config_toml == direct.config_toml
    v0.reset(seed=11)
    direct.reset(seed=11)
    action = np.full(v0.action_space.shape, 0.1, dtype=np.float32)
    out_v0, out_direct = v0.step(action), direct.step(action)
    assert out_v0[1:4] == out_direct[1:4]
    for key, value in out_v0[4].items():
        np.testing.assert_equal(value, out_direct[4][key], err_msg=key)
    envs = gym.make_vec(f"bottlegym/{name}-v0", num_envs=2)
    assert envs.unwrapped._preset == "v0"  # type: ignore[attr-defined]


def test_an_unknown_preset_names_the_keyword_and_lists_the_presets() -> None:
    for make in (
        lambda: bottlegym.PegInHoleEnv(preset="v2"),
        lambda: gym.make_vec("bottlegym/PickUp-v1", num_envs=2, preset="sim"),
        lambda: bottlegym.agents.evaluate("peg_in_hole", [0.0, 0.0], episodes=1, preset="Paper"),
    ):
        with pytest.raises(ValueError, match=r"preset.*v0, paper, robot"):
            make()
