"""Every error case: a clear ValueError or TypeError that names the problem, never a crash."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import bottlegym
from helpers import ACT_DIM


def with_component(env_id: str, i: int, value: float) -> np.ndarray:
    """The zero action of ``env_id`` with component ``i`` set to ``value``."""
    action = np.zeros(ACT_DIM[env_id], np.float64)
    action[i] = value
    return action


@pytest.fixture
def ready(env: bottlegym.BottlegymEnv) -> bottlegym.BottlegymEnv:
    """An environment with a running episode."""
    env.reset(seed=0)
    return env


# --- actions ---------------------------------------------------------------------------------


@pytest.mark.parametrize("shape", [(1,), (4,), (1, 2), (), (2, 3)])
def test_wrong_action_shape_is_a_value_error_naming_the_shape(
    env_id: str, ready: bottlegym.BottlegymEnv, shape: tuple[int, ...]
) -> None:
    if shape == (ACT_DIM[env_id],):
        pytest.skip("that is the right shape")
    with pytest.raises(bottlegym.InvalidAction, match=r"must have shape \(\d,\) \[.*\], got shape") as err:
        ready.step(np.zeros(shape, np.float32))
    assert isinstance(err.value, ValueError)
    assert ready.action_names[0] in str(err.value)


@pytest.mark.parametrize("dtype", [np.int64, np.int32, np.bool_, np.complex64, object, "U4"])
def test_non_float_action_dtype_is_a_type_error_naming_the_dtype(
    env_id: str, ready: bottlegym.BottlegymEnv, dtype: object
) -> None:
    action = np.zeros(ACT_DIM[env_id], dtype=dtype)
    with pytest.raises(bottlegym.InvalidActionType, match="floating-point dtype") as err:
        ready.step(action)
    assert isinstance(err.value, TypeError)


def test_non_numeric_action_is_a_type_error(ready: bottlegym.BottlegymEnv) -> None:
    with pytest.raises(TypeError):
        ready.step(["a", "b"])
    with pytest.raises(TypeError):
        ready.step({"x": 1})
    with pytest.raises(TypeError):
        ready.step([[0.0], [0.0, 1.0]])  # ragged


@pytest.mark.parametrize(
    ("value", "problem"),
    [
        (np.nan, "is NaN"),
        (np.inf, r"= inf is outside \[-1, 1\]"),
        (-np.inf, r"= -inf is outside \[-1, 1\]"),
        (1.5, r"= 1.5 is outside \[-1, 1\]"),
        (-1.0001, r"= -1.0001 is outside \[-1, 1\]"),
    ],
)
@pytest.mark.one_step
def test_bad_action_value_is_a_value_error_naming_the_component(env_id: str, value: float, problem: str) -> None:
    # strict_actions: every component outside [-1, 1] raises (the default clips finite ones).
    strict = gym.make(env_id, strict_actions=True).unwrapped
    strict.reset(seed=0)
    name = strict.action_names[1]
    with pytest.raises(bottlegym.InvalidAction, match=rf"action\[1\] \({name}\) {problem}"):
        strict.step(with_component(env_id, 1, value))
    # Nothing was simulated: the episode is still running.
    _, _, terminated, truncated, _ = strict.step(np.zeros(ACT_DIM[env_id], np.float32))
    assert terminated or truncated


@pytest.mark.parametrize("value", [1.5, -1.0001, 1e300])
@pytest.mark.one_step
def test_a_finite_action_outside_the_box_is_clipped_by_default(
    env_id: str, ready: bottlegym.BottlegymEnv, value: float
) -> None:
    *_, info = ready.step(with_component(env_id, 1, value))
    assert info["action_clipped"] is True
    edge = ready.action_high[1] if value > 0 else ready.action_low[1]
    assert info["params"][1] == edge
    ready.reset(seed=0)
    *_, info = ready.step(np.zeros(ACT_DIM[env_id], np.float32))
    assert info["action_clipped"] is False


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
@pytest.mark.one_step
def test_nan_and_infinite_actions_raise_even_when_clipping(
    env_id: str, ready: bottlegym.BottlegymEnv, value: float
) -> None:
    with pytest.raises(bottlegym.InvalidAction, match=rf"action\[0\] \({ready.action_names[0]}\)"):
        ready.step(with_component(env_id, 0, value))


def test_strict_actions_must_be_a_bool(env_id: str) -> None:
    with pytest.raises(bottlegym.ConfigError, match="strict_actions must be a bool"):
        gym.make(env_id, strict_actions="yes")


def test_float32_edges_are_accepted(env_id: str, ready: bottlegym.BottlegymEnv) -> None:
    ready.step(np.ones(ACT_DIM[env_id], np.float32))
    ready.reset()
    ready.step(-np.ones(ACT_DIM[env_id], np.float16))


def test_step_before_reset_is_reset_needed(env_id: str) -> None:
    env = gym.make(env_id).unwrapped
    with pytest.raises(bottlegym.ResetNeeded, match=r"call reset\(\) first"):
        env.step(np.zeros(ACT_DIM[env_id], np.float32))


# --- options and overrides ---------------------------------------------------------------------


def test_unknown_reset_option_names_it_and_the_accepted_ones(env: bottlegym.BottlegymEnv) -> None:
    with pytest.raises(bottlegym.ConfigError, match=r"unknown reset option\(s\) 'noise_levle'.*noise_model"):
        env.reset(options={"noise_levle": 1})
    with pytest.raises(bottlegym.ConfigError, match="options must be a dict"):
        env.reset(options=["noise_model"])  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"noise_model": "gaussian"}, r"unknown variant `gaussian`, expected one of `paper`, `isotropic`, `none`"),
        ({"noise_model": 3}, "noise_model must be a string"),
        ({"noise": 0.1}, "noise must be a dict"),
        ({"config": 3}, "config must be a dict or a TOML string"),
        ({"config": {"noise": {"modle": "none"}}}, r"unknown field `modle`"),
        ({"config": {"reward": {"force_penalty": "high"}}}, r"force_penalty = \"high\"[\s\S]*invalid type: string"),
        ({"config": {"motion": {"speed_m_per_s": -1.0}}}, r"motion.speed_m_per_s = -1: must be a finite number in \[0.01, 5\]"),
        ({"config": {"noise": {"hole": {"position_sigma_m": float("nan")}}}}, r"noise.hole.position_sigma_m = NaN"),
        ({"config": "[noise\nmodel = 'none'"}, "could not parse the configuration TOML"),
        ({"config": {1: 2}}, "config keys must be strings"),
        ({"config": {"noise": None}}, r"config field noise: a value of type NoneType"),
        ({"config": {"noise": {"model": object()}}}, r"config field noise.model: a value of type object"),
    ],
)
def test_invalid_override_is_a_config_error_naming_the_field(kwargs: dict, message: str) -> None:
    with pytest.raises(bottlegym.ConfigError, match=message) as err:
        bottlegym.PegInHoleEnv(**kwargs)
    assert isinstance(err.value, ValueError)


def test_invalid_override_in_options_is_a_config_error(env: bottlegym.BottlegymEnv) -> None:
    with pytest.raises(bottlegym.ConfigError, match="unknown field `nonsense`"):
        env.reset(options={"config": {"nonsense": 1}})
    # The environment is still usable with its old configuration.
    env.reset(seed=0)
    env.step(env.action_space.sample())


def test_pick_up_overrides_are_validated_by_pick_up() -> None:
    with pytest.raises(bottlegym.ConfigError, match="unknown field `hole`"):
        bottlegym.PickUpEnv(noise={"hole": {"position_sigma_m": 0.001}})
    with pytest.raises(bottlegym.ConfigError, match="action_bounds"):
        bottlegym.PickUpEnv(config={"action_bounds": {"x_pu_m": [0.01, -0.01]}})


@pytest.mark.parametrize("seed", [2**64, -1, 1.5, "1"])
def test_bad_seeds_are_errors(env: bottlegym.BottlegymEnv, seed: object) -> None:
    with pytest.raises((bottlegym.ConfigError, gym.error.Error)):
        env.reset(seed=seed)  # type: ignore[arg-type]


# --- vector environments -----------------------------------------------------------------------


@pytest.fixture
def envs(env_id: str) -> bottlegym.BottlegymVectorEnv:
    """A vector environment of 3 sub-environments, reset."""
    envs = gym.make_vec(env_id, num_envs=3)
    envs.reset(seed=0)
    return envs


def test_vector_action_errors_name_the_sub_environment(env_id: str, envs: bottlegym.BottlegymVectorEnv) -> None:
    dim = ACT_DIM[env_id]
    with pytest.raises(bottlegym.InvalidAction, match=rf"actions must have shape \(3, {dim}\)"):
        envs.step(np.zeros((2, dim), np.float32))
    with pytest.raises(bottlegym.InvalidActionType, match="floating-point dtype"):
        envs.step(np.zeros((3, dim), np.int64))
    bad = np.zeros((3, dim), np.float32)
    bad[2, 1] = np.nan
    with pytest.raises(bottlegym.InvalidAction, match=r"sub-environment 2: action\[1\] \(\w+\) is NaN"):
        envs.step(bad)
    envs.step(np.zeros((3, dim), np.float32))  # nothing was stepped before


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"num_envs": 0}, "num_envs must be a positive int"),
        ({"num_envs": 2.0}, "num_envs must be a positive int"),
        ({"num_envs": 2, "num_threads": -1}, r"num_threads must be None or an int >= 0 \(0: one per core\)"),
        ({"num_envs": 2, "num_threads": 1.5}, r"num_threads must be None or an int >= 0"),
        ({"num_envs": 2, "autoreset_mode": "EveryStep"}, "autoreset_mode='EveryStep'"),
        ({"num_envs": 2, "noise_model": "gaussian"}, "unknown variant `gaussian`"),
    ],
)
def test_vector_constructor_errors(env_id: str, kwargs: dict, message: str) -> None:
    cls = type(gym.make_vec(env_id, num_envs=1))
    with pytest.raises(bottlegym.ConfigError, match=message):
        cls(**kwargs)


def test_vector_reset_errors(envs: bottlegym.BottlegymVectorEnv) -> None:
    with pytest.raises(bottlegym.ConfigError, match=r"one per sub-environment \(3\), got 2"):
        envs.reset(seed=[1, 2])
    with pytest.raises(bottlegym.ConfigError, match=r"seed\[1\] must be None or an integer"):
        envs.reset(seed=[1, -2, 3])
    with pytest.raises(bottlegym.ConfigError, match=r"reset_mask must have shape \(3,\)"):
        envs.reset(options={"reset_mask": np.ones(2, np.bool_)})
    with pytest.raises(TypeError, match="reset_mask must have dtype bool"):
        envs.reset(options={"reset_mask": np.ones(3, np.int64)})
    with pytest.raises(bottlegym.ConfigError, match="cannot be combined with reset_mask"):
        envs.reset(options={"reset_mask": np.ones(3, np.bool_), "noise_model": "none"})
    with pytest.raises(bottlegym.ConfigError, match=r"unknown reset option\(s\) 'mask'"):
        envs.reset(options={"mask": np.ones(3, np.bool_)})


@pytest.mark.one_step
def test_disabled_autoreset_needs_an_explicit_reset(env_id: str) -> None:
    envs = gym.make_vec(env_id, num_envs=2, autoreset_mode=AutoresetMode.DISABLED)
    with pytest.raises(bottlegym.ResetNeeded, match=r"sub-environments \[0, 1\] have no running episode"):
        envs.step(envs.action_space.sample())
    envs.reset(seed=0)
    envs.step(envs.action_space.sample())
    with pytest.raises(bottlegym.ResetNeeded):
        envs.step(envs.action_space.sample())
