"""Property-based fuzzing of the Python API (issue #8, "Reliability").

Every generated input to the environments (actions, vector actions, configuration overrides,
noise keywords, reset options, seeds) must end in one of two ways:

* success: a finite float32 observation inside the observation space, a finite reward, a
  terminated/truncated flag and the physical action in ``info["params"]``; or
* the documented exception class (``InvalidAction``/``ConfigError``, both ``ValueError``;
  ``InvalidActionType``, a ``TypeError``) with a message that names the field or the problem.

Never a crash, a hang, an ``InternalError`` (a Rust panic) or a foreign exception. Each strategy
draws an input *together with* the outcome it must have, so every test can fail on a wrong class
or message, not just on a crash.

Cases per test come from hypothesis settings profiles: ``regular`` (the default: derandomized,
so CI is reproducible; a few hundred cases in all) and ``long``, chosen by setting
``BOTTLEGYM_FUZZ_CASES`` to the number of cases per test (``BOTTLEGYM_FUZZ_CASES=1500`` runs
about 25,000 cases; see ``benchmarks/results/fuzz/python_fuzz.md``). Tests whose cases
simulate (valid actions, ~5-10 ms each) run a tenth of that, so that most cases are invalid
inputs that fail before simulating.

The tests at the end pin the bugs the first fuzzing runs found (each with the input and what
happened), all fixed since.
"""

from __future__ import annotations

import functools
import math
import os
import re
import subprocess
import sys
import textwrap
import tomllib
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import bottlegym
from helpers import ACT_DIM, DEPOSIT_IDS, OBS_DIM, ONE_STEP_IDS

# --- profiles ---------------------------------------------------------------------------------

_LONG_CASES = int(os.environ.get("BOTTLEGYM_FUZZ_CASES", "0"))
_COMMON: dict[str, Any] = {
    "deadline": None,  # physics cases take 5-130 ms on a loaded machine: no timing flakiness
    "database": None,  # no .hypothesis/ directory in the work tree; reproducibility via seeds
    "suppress_health_check": [HealthCheck.too_slow, HealthCheck.filter_too_much],
    "print_blob": True,
}
settings.register_profile("regular", max_examples=15, derandomize=True, **_COMMON)
settings.register_profile("long", max_examples=max(_LONG_CASES, 1), derandomize=False, **_COMMON)
settings.load_profile("long" if _LONG_CASES > 0 else "regular")

#: Cases per test of the loaded profile; tests that simulate use a tenth (at least 3).
CASES = settings.default.max_examples
PHYSICS_CASES = max(3, CASES // 10)

ENV_IDS = list(bottlegym.ENV_IDS)
_SINGLE: dict[tuple[str, bool], bottlegym.BottlegymEnv] = {}
_VECTOR: dict[tuple[str, bool], bottlegym.BottlegymVectorEnv] = {}
_DEFAULT_TOML: dict[str, str] = {}

#: The number of sub-environments of the fuzzed vector environments.
NUM_ENVS = 3


def single(env_id: str, strict: bool = False) -> bottlegym.BottlegymEnv:
    """One cached, unwrapped single environment per id and ``strict_actions`` (hypothesis runs
    many examples per test, and pytest's function-scoped fixtures are not rebuilt between them)."""
    if (env_id, strict) not in _SINGLE:
        _SINGLE[env_id, strict] = gym.make(env_id, strict_actions=strict).unwrapped
    return _SINGLE[env_id, strict]


def vector(env_id: str, strict: bool = False) -> bottlegym.BottlegymVectorEnv:
    """One cached ``SAME_STEP`` vector environment per id and ``strict_actions``, reset.

    ``SAME_STEP`` validates every row on every call; in the default ``NEXT_STEP`` mode the call
    after an episode resets and ignores the action values (see
    ``test_next_step_reset_call_ignores_nan_actions``), which would make the expected outcome
    depend on the previous example.
    """
    if (env_id, strict) not in _VECTOR:
        envs = gym.make_vec(
            env_id, num_envs=NUM_ENVS, autoreset_mode=AutoresetMode.SAME_STEP, strict_actions=strict
        )
        envs.reset(seed=0)
        _VECTOR[env_id, strict] = envs
    return _VECTOR[env_id, strict]


def default_config(env_id: str) -> dict[str, Any]:
    """The complete default configuration of ``env_id`` as a nested dict."""
    if env_id not in _DEFAULT_TOML:
        _DEFAULT_TOML[env_id] = single(env_id).config_toml
    return tomllib.loads(_DEFAULT_TOML[env_id])


def leaves(table: dict[str, Any], prefix: tuple[str, ...] = ()) -> list[tuple[tuple[str, ...], Any]]:
    """Every (path, value) of a nested configuration whose value is not a table."""
    out: list[tuple[tuple[str, ...], Any]] = []
    for key, value in table.items():
        if isinstance(value, dict):
            out.extend(leaves(value, (*prefix, key)))
        else:
            out.append(((*prefix, key), value))
    return out


def tables(table: dict[str, Any], prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    """Every table path of a nested configuration, the top level ``()`` included."""
    out = [prefix]
    for key, value in table.items():
        if isinstance(value, dict):
            out.extend(tables(value, (*prefix, key)))
    return out


def nest(path: tuple[str, ...], value: Any) -> Any:
    """``{"a": {"b": value}}`` for path ``("a", "b")``."""
    for key in reversed(path):
        value = {key: value}
    return value


def toml_value(value: Any) -> str:
    """A TOML literal of a generated value (floats, ints, bools, strings, lists)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise TypeError(value)


def toml_override(path: tuple[str, ...], value: Any) -> str:
    """One field as a TOML document: ``[scene.bottle]\\nmass_kg = -1.0``."""
    *table, key = path
    head = f"[{'.'.join(table)}]\n" if table else ""
    return f"{head}{key} = {toml_value(value)}\n"


# --- outcome checks -----------------------------------------------------------------------------


def check_step(env: bottlegym.BottlegymEnv, action: np.ndarray, out: tuple[Any, ...]) -> None:
    """A successful single step: finite, in the spaces, and the physical action as mapped."""
    obs, reward, terminated, truncated, info = out
    assert obs.shape == env.observation_space.shape and obs.dtype == np.float32
    assert np.isfinite(obs).all(), obs
    assert env.observation_space.contains(obs), obs
    assert isinstance(reward, float) and math.isfinite(reward), reward
    if isinstance(env, bottlegym.ControlEnv):
        # A control step: the episode ends only by success, a decided failure, the time limit
        # or diverged physics, never both ways.
        assert not (terminated and truncated)
        assert np.isfinite(info["privileged"]).all()
        if terminated:
            assert info["success"] != (info["failure_cause"] != "none"), info
        return
    # Every episode is one step: it ends, by termination or (diverged physics) truncation.
    assert bool(terminated) != bool(truncated)
    assert bool(truncated) == bool(info["diverged"])
    params = np.asarray(info["params"])
    assert np.isfinite(params).all()
    assert (params >= env.action_low).all() and (params <= env.action_high).all()
    np.testing.assert_allclose(params, env.to_physical(np.asarray(action, np.float64)), atol=1e-12)


def check_reset(env: bottlegym.BottlegymEnv, out: tuple[Any, ...]) -> None:
    """A successful reset: a finite observation inside the space and an integer seed."""
    obs, info = out
    assert obs.shape == env.observation_space.shape and obs.dtype == np.float32
    assert np.isfinite(obs).all() and env.observation_space.contains(obs), obs
    # The episode seed is a numpy uint64 (a Rust u64).
    assert isinstance(info["seed"], (int, np.integer)) and 0 <= int(info["seed"]) < 2**64


def expect_error(
    call: Callable[[], Any], exc: type[BaseException], pattern: str
) -> BaseException:
    """Runs ``call``; it must raise exactly class ``exc`` (or a subclass) matching ``pattern``.

    An ``InternalError`` (a Rust panic) or any other class fails the test with the message.
    """
    try:
        call()
    except exc as err:
        assert not isinstance(err, bottlegym.InternalError), err
        assert re.search(pattern, str(err), re.DOTALL), f"{type(err).__name__}: {err!s} !~ {pattern!r}"
        return err
    except BaseException as err:  # noqa: BLE001 (any other class is the failure being tested)
        pytest.fail(f"expected {exc.__name__} matching {pattern!r}, got {type(err).__name__}: {err}")
    pytest.fail(f"expected {exc.__name__} matching {pattern!r}, nothing was raised")


# --- action strategies --------------------------------------------------------------------------

#: Values outside [-1, 1] or not finite, as a normalized action component.
BAD_VALUES = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 1e300, -1e300, 1.5, -1.0001, 3.4e38]),
    st.floats(min_value=1.0, exclude_min=True, allow_infinity=True),
    st.floats(max_value=-1.0, exclude_max=True, allow_infinity=True),
)
GOOD_VALUES = st.floats(-1.0, 1.0)
FLOAT_DTYPES = st.sampled_from([np.float16, np.float32, np.float64])
NON_FLOAT_DTYPES = st.sampled_from(
    [np.int8, np.int32, np.int64, np.uint8, np.uint64, np.bool_, np.complex64, np.complex128, object, "U3", "S3"]
)


def _bad_value_problem(value: float) -> str:
    """The message the bindings give for one bad component value."""
    return "is NaN" if math.isnan(value) else r"= \S+ is outside \[-1, 1\]"


@st.composite
def invalid_actions(draw: st.DrawFn, dim: int, names: list[str]) -> tuple[Any, type[BaseException], str]:
    """An invalid single-env action with the exception class and message pattern it must give."""
    kind = draw(st.sampled_from(["value", "shape", "dtype", "list_value", "object", "scalar"]))
    if kind == "value":
        # One or more bad components in a float array of the right shape: the first one is named.
        action = np.asarray(draw(st.lists(GOOD_VALUES, min_size=dim, max_size=dim)), np.float64)
        bad = draw(st.lists(st.integers(0, dim - 1), min_size=1, max_size=dim, unique=True))
        for i in bad:
            action[i] = draw(BAD_VALUES)
        dtype = draw(FLOAT_DTYPES)
        with np.errstate(over="ignore", invalid="ignore"):
            action = action.astype(dtype)
        # float16/float32 turn 1.0001 into 1.0 or huge values into inf: judge what is passed.
        first = next((i for i in range(dim) if not -1.0 <= float(action[i]) <= 1.0 or math.isnan(action[i])), None)
        assume(first is not None)
        problem = _bad_value_problem(float(action[first]))
        return action, bottlegym.InvalidAction, rf"action\[{first}\] \({names[first]}\) {problem}"
    if kind == "shape":
        shape = draw(
            st.one_of(
                st.just(()),
                st.just((0,)),
                st.tuples(st.integers(0, 6)),
                st.tuples(st.integers(0, 4), st.integers(0, 4)),
                st.tuples(st.integers(1, 3), st.integers(1, 3), st.integers(1, 2)),
            )
        )
        assume(shape != (dim,))
        action = np.zeros(shape, draw(FLOAT_DTYPES))
        got = re.escape(str(shape) if len(shape) != 1 else f"({shape[0]},)")
        return action, bottlegym.InvalidAction, rf"must have shape \({dim},\) \[{names[0]}, .*\], got shape {got}"
    if kind == "dtype":
        dtype = draw(NON_FLOAT_DTYPES)
        action = np.zeros(draw(st.sampled_from([(dim,), (dim + 1,), ()])), dtype)
        return action, bottlegym.InvalidActionType, "must have a floating-point dtype"
    if kind == "list_value":
        # Python lists and tuples are converted to float64 by the package, then checked.
        values = draw(st.lists(GOOD_VALUES, min_size=dim, max_size=dim))
        i = draw(st.integers(0, dim - 1))
        values[i] = draw(BAD_VALUES)
        seq = draw(st.sampled_from([list, tuple]))(values)
        return seq, bottlegym.InvalidAction, rf"action\[{i}\] \({names[i]}\) {_bad_value_problem(values[i])}"
    if kind == "object":
        obj = draw(
            st.sampled_from(
                [None, "ab", b"ab", {"x": 1.0}, [None] * dim, ["a"] * dim, [1j] * dim, [True] * dim, object()]
            )
        )
        return obj, bottlegym.InvalidActionType, "must have a floating-point dtype|must be a numpy array"
    scalar = draw(st.one_of(GOOD_VALUES, BAD_VALUES, st.integers(-3, 3)))
    return scalar, bottlegym.InvalidAction, rf"must have shape \({dim},\).*got shape \(\)"


@st.composite
def valid_actions(draw: st.DrawFn, dim: int) -> Any:
    """A valid action: a float16/32/64 array, or a list/tuple of floats or ints, in [-1, 1]."""
    values = draw(st.lists(st.one_of(GOOD_VALUES, st.sampled_from([-1.0, 1.0, 0.0, -0.0])), min_size=dim, max_size=dim))
    kind = draw(st.sampled_from(["array", "list", "tuple", "ints"]))
    if kind == "array":
        return np.asarray(values, draw(FLOAT_DTYPES))
    if kind == "ints":
        return [draw(st.integers(-1, 1)) for _ in range(dim)]
    return list(values) if kind == "list" else tuple(values)


# --- actions: single environments ---------------------------------------------------------------


@pytest.mark.parametrize("env_id", ENV_IDS)
@given(data=st.data())
def test_invalid_single_actions_raise_the_documented_class(env_id: str, data: st.DataObject) -> None:
    """NaN, inf, huge, out-of-range (``strict_actions``), wrong shape or dtype, None, strings:
    the documented class and a message naming the component or the shape; nothing is simulated,
    so a valid step afterwards still runs the same episode."""
    env = single(env_id, strict=True)
    env.reset(seed=data.draw(st.integers(0, 2**64 - 1), label="seed"))
    action, exc, pattern = data.draw(invalid_actions(ACT_DIM[env_id], env.action_names), label="action")
    err = expect_error(lambda: env.step(action), exc, pattern)
    assert isinstance(err, ValueError if exc is bottlegym.InvalidAction else TypeError)
    # to_physical checks the same way (it shares the conversion).
    expect_error(lambda: env.to_physical(action), exc, pattern)


@pytest.mark.parametrize("env_id", ONE_STEP_IDS)
@settings(max_examples=PHYSICS_CASES)
@given(data=st.data())
def test_valid_single_actions_simulate_to_finite_results(env_id: str, data: st.DataObject) -> None:
    """Any action inside [-1, 1], in any float dtype or as a list, simulates one episode whose
    observation, reward and info are finite and inside their spaces."""
    env = single(env_id)
    check_reset(env, env.reset(seed=data.draw(st.integers(0, 2**64 - 1), label="seed")))
    action = data.draw(valid_actions(ACT_DIM[env_id]), label="action")
    check_step(env, action, env.step(action))
    # The episode is over: a second step is ResetNeeded, not a second simulation.
    expect_error(lambda: env.step(np.zeros(ACT_DIM[env_id])), bottlegym.ResetNeeded, r"call reset\(\) first")


@pytest.mark.parametrize("env_id", ONE_STEP_IDS)
@settings(max_examples=PHYSICS_CASES)
@given(data=st.data())
def test_finite_actions_outside_the_box_are_clipped_and_nan_still_raises(env_id: str, data: st.DataObject) -> None:
    """By default (gymnasium's ``ClipAction``), a finite component outside ``[-1, 1]`` runs as
    the box's nearest point: ``info["params"]`` is the clipped action's physical value and
    ``info["action_clipped"]`` says whether anything was clipped; NaN and infinities raise."""
    env = single(env_id)
    dim = ACT_DIM[env_id]
    finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
    action = np.asarray(data.draw(st.lists(finite, min_size=dim, max_size=dim), label="action"))
    env.reset(seed=data.draw(st.integers(0, 2**64 - 1), label="seed"))
    bad = action.copy()
    bad[data.draw(st.integers(0, dim - 1), label="bad")] = data.draw(st.sampled_from([math.nan, math.inf, -math.inf]))
    expect_error(lambda: env.step(bad), bottlegym.InvalidAction, r"action\[\d\] \(\w+\) (is NaN|= -?inf is outside)")
    *_, info = env.step(action)
    inside = np.clip(action, -1.0, 1.0)
    assert info["action_clipped"] == bool((inside != action).any())
    np.testing.assert_array_equal(info["params"], env.to_physical(inside))


# --- actions: vector environments ---------------------------------------------------------------


@st.composite
def invalid_batches(draw: st.DrawFn, dim: int, names: list[str]) -> tuple[Any, type[BaseException], str]:
    """An invalid vector-env action batch with its exception class and message pattern."""
    n = NUM_ENVS
    kind = draw(st.sampled_from(["batch_size", "shape", "value", "dtype"]))
    if kind == "batch_size":
        rows = draw(st.integers(0, 2 * n).filter(lambda r: r != n))
        return np.zeros((rows, dim), np.float32), bottlegym.InvalidAction, rf"actions must have shape \({n}, {dim}\).*got shape \({rows}, {dim}\)"
    if kind == "shape":
        shape = draw(st.sampled_from([(), (dim,), (n,), (n, dim + 1), (n, dim, 1), (1, n, dim), (dim, n)]))
        assume(shape != (n, dim))
        return np.zeros(shape, np.float64), bottlegym.InvalidAction, rf"actions must have shape \({n}, {dim}\)"
    if kind == "dtype":
        return np.zeros((n, dim), draw(NON_FLOAT_DTYPES)), bottlegym.InvalidActionType, "floating-point dtype"
    batch = np.asarray(draw(st.lists(st.lists(GOOD_VALUES, min_size=dim, max_size=dim), min_size=n, max_size=n)))
    i, j = draw(st.integers(0, n - 1)), draw(st.integers(0, dim - 1))
    batch[i, j] = draw(BAD_VALUES)
    problem = _bad_value_problem(batch[i, j])
    # The first bad component in C order is named (only one here).
    return batch, bottlegym.InvalidAction, rf"sub-environment {i}: action\[{j}\] \({names[j]}\) {problem}"


@pytest.mark.parametrize("env_id", ENV_IDS)
@given(data=st.data())
def test_invalid_vector_actions_raise_the_documented_class(env_id: str, data: st.DataObject) -> None:
    """Wrong batch size or shape, non-float dtypes and bad values in any row: the documented
    class, a message naming the expected shape or ``actions[i, j]``; nothing is stepped
    (``strict_actions``: out-of-range values raise too)."""
    envs = vector(env_id, strict=True)
    batch, exc, pattern = data.draw(invalid_batches(ACT_DIM[env_id], envs.action_names), label="batch")
    expect_error(lambda: envs.step(batch), exc, pattern)


@pytest.mark.parametrize("env_id", ONE_STEP_IDS)
@settings(max_examples=PHYSICS_CASES)
@given(data=st.data())
def test_valid_vector_actions_step_every_sub_env(env_id: str, data: st.DataObject) -> None:
    """A valid batch (float16/32/64 or nested lists) steps every sub-environment: finite arrays
    of the batch shapes, every episode ended, and SAME_STEP's final observations finite."""
    envs = vector(env_id)
    dim = ACT_DIM[env_id]
    rows = data.draw(st.lists(st.lists(GOOD_VALUES, min_size=dim, max_size=dim), min_size=NUM_ENVS, max_size=NUM_ENVS))
    batch = data.draw(st.sampled_from(["list", "array"]))
    actions: Any = rows if batch == "list" else np.asarray(rows, data.draw(FLOAT_DTYPES))
    obs, rewards, terminated, truncated, info = envs.step(actions)
    assert obs.shape == (NUM_ENVS, OBS_DIM[env_id]) and obs.dtype == np.float32
    assert np.isfinite(obs).all() and envs.observation_space.contains(obs)
    assert rewards.shape == (NUM_ENVS,) and np.isfinite(rewards).all()
    assert (terminated ^ truncated).all()
    assert np.isfinite(np.stack(info["final_obs"])).all()


@pytest.mark.parametrize("env_id", ENV_IDS)
@given(data=st.data())
def test_vector_seeds(env_id: str, data: st.DataObject) -> None:
    """Vector reset seeds: ints and numpy ints in [0, 2**64 - num_envs] (each sub-env gets
    ``s + i``), lists of one int-or-None per sub-env, and the documented ``ConfigError`` for
    anything else (an int whose ``s + i`` would not fit a u64 included)."""
    envs = vector(env_id)
    n = NUM_ENVS
    u64 = st.integers(0, 2**64 - 1)
    kind = data.draw(
        st.sampled_from(["int", "numpy", "list", "overflow", "too_big", "negative", "list_len", "list_bad", "type"])
    )
    if kind in ("int", "numpy"):
        seed = data.draw(st.integers(0, 2**64 - n))
        arg = int(seed) if kind == "int" else np.uint64(seed)
        _, info = envs.reset(seed=arg)
        # Sub-env i runs the episodes of a single env reset with seed + i.
        expected = [single(env_id).reset(seed=seed + i)[1]["seed"] for i in range(n)]
        assert info["seed"].tolist() == expected
        return
    if kind == "overflow":
        seed = data.draw(st.integers(2**64 - n + 1, 2**64 - 1))
        expect_error(lambda: envs.reset(seed=seed), bottlegym.ConfigError, r"must stay below 2\*\*64")
        return
    if kind == "list":
        seeds = data.draw(st.lists(st.one_of(st.none(), u64), min_size=n, max_size=n))
        _, info = envs.reset(seed=seeds)
        for i, s in enumerate(seeds):
            if s is not None:
                assert info["seed"][i] == single(env_id).reset(seed=s)[1]["seed"]
        return
    if kind in ("too_big", "negative"):
        seed = data.draw(st.integers(min_value=2**64) if kind == "too_big" else st.integers(max_value=-1))
        expect_error(lambda: envs.reset(seed=seed), bottlegym.ConfigError, r"seed must be in \[0, 2\*\*64\)")
        return
    if kind == "list_len":
        length = data.draw(st.integers(0, 2 * n).filter(lambda k: k != n))
        expect_error(lambda: envs.reset(seed=[0] * length), bottlegym.ConfigError, rf"one per sub-environment \({n}\), got {length}")
        return
    if kind == "list_bad":
        bad = data.draw(st.one_of(st.integers(max_value=-1), st.integers(min_value=2**64), st.floats(), st.text(max_size=3)))
        seeds: list[Any] = [0] * n
        k = data.draw(st.integers(0, n - 1))
        seeds[k] = bad
        expect_error(lambda: envs.reset(seed=seeds), bottlegym.ConfigError, rf"seed\[{k}\] must be None or an integer in \[0, 2\*\*64\)")
        return
    bad_type = data.draw(st.one_of(st.floats(), st.text(max_size=4), st.just(b"1"), st.just({0: 1})))
    expect_error(lambda: envs.reset(seed=bad_type), bottlegym.ConfigError, "seed must be None, an int or a list")


# --- seeds: single environments -----------------------------------------------------------------


@pytest.mark.parametrize("env_id", ENV_IDS)
@given(seed=st.one_of(st.integers(0, 2**64 - 1), st.sampled_from([0, 1, 2**63, 2**64 - 1])))
def test_single_seeds_in_range_reset(env_id: str, seed: int) -> None:
    """Every int in [0, 2**64) is a seed: a finite observation, and the same seed twice gives
    the same episode."""
    env = single(env_id)
    first = env.reset(seed=seed)
    check_reset(env, first)
    again = env.reset(seed=seed)
    np.testing.assert_array_equal(first[0], again[0])
    assert first[1]["seed"] == again[1]["seed"]


@pytest.mark.parametrize("env_id", ENV_IDS)
@given(seed=st.integers(min_value=2**64))
def test_single_seeds_too_large_are_config_errors(env_id: str, seed: int) -> None:
    """Seeds >= 2**64 do not fit the Rust u64: ConfigError naming the range."""
    env = single(env_id)
    expect_error(lambda: env.reset(seed=seed), bottlegym.ConfigError, r"seed must be in \[0, 2\*\*64\), got \d+")


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_single_bool_seed_is_a_config_error(env_id: str) -> None:
    """``True`` is an int to Python but not a seed."""
    env = single(env_id)
    expect_error(lambda: env.reset(seed=True), bottlegym.ConfigError, "seed must be an int, got bool")


# --- configurations -----------------------------------------------------------------------------

#: Values of a wrong type for a numeric field (serde rejects them with "invalid type").
WRONG_TYPE_VALUES = st.one_of(st.text(max_size=5), st.just([1.0, 2.0]), st.just([]), st.just({"x": 1.0}))
#: Numbers that no field accepts, or only a few do: judged by the field's own validation.
ABSURD_NUMBERS = st.sampled_from([0.0, -0.0, -1.0, -1e-3, math.nan, math.inf, -math.inf, 1e3, 1e300, -1e300])


@st.composite
def config_cases(draw: st.DrawFn, env_id: str) -> tuple[Any, str, tuple[str, ...]]:
    """A configuration override and what it must do: ``("ok", ...)``, ``("error", pattern)`` or
    ``("either", leaf path)`` (accepted or a ConfigError naming the field)."""
    cfg = default_config(env_id)
    kind = draw(st.sampled_from(["unknown", "wrong_type", "absurd", "default", "python_type", "bad_key"]))
    if kind == "unknown":
        # An unknown field at any nesting level, top level included.
        table = draw(st.sampled_from(tables(cfg)))
        name = draw(st.from_regex(r"[a-z][a-z_]{0,10}", fullmatch=True))
        existing = cfg
        for key in table:
            existing = existing[key]
        assume(name not in existing)
        return nest((*table, name), draw(st.one_of(st.floats(), st.integers(-5, 5), st.booleans()))), "error", (rf"unknown field `{name}`",)
    path, default = draw(st.sampled_from(leaves(cfg)))
    if kind == "wrong_type":
        value = draw(WRONG_TYPE_VALUES)
        if isinstance(default, list) and isinstance(value, list):
            assume(False)  # a list for a pair field is judged by length: the "absurd" case covers it
        if isinstance(default, str):
            value = draw(st.sampled_from([1.5, 2, [1], {"x": 1}]))
        return nest(path, value), "error", (rf"invalid (type|length)|unknown variant|{re.escape(path[-1])}",)
    if kind == "absurd":
        if isinstance(default, bool):
            value: Any = draw(st.sampled_from([1, 0.5, "true"]))
            return nest(path, value), "error", ("invalid type",)
        if isinstance(default, int):
            value = draw(st.sampled_from([0, -1, 2**31, 2**40, 10**6]))
        elif isinstance(default, float):
            value = draw(ABSURD_NUMBERS)
        elif isinstance(default, list):
            value = [draw(ABSURD_NUMBERS) if isinstance(v, float) else draw(st.sampled_from([0, -1, 10**6])) for v in default]
        else:
            value = draw(st.text(max_size=6))
        return nest(path, value), "either", path
    if kind == "default":
        # Partial tables keep the defaults of the fields they leave out: a field set to its
        # default changes nothing.
        return nest(path, default), "ok", ()
    if kind == "python_type":
        value = draw(st.sampled_from([None, object(), b"x", {1, 2}, 1j, np.zeros(2), 2**64, -(2**63) - 1]))
        if isinstance(value, int):
            return nest(path, value), "error", (rf"config field {re.escape('.'.join(path))}: integer -?\d+ does not fit in 64 bits",)
        return nest(path, value), "error", (rf"config field {re.escape('.'.join(path))}: a value of type \w+ is not a configuration value",)
    bad_key = draw(st.sampled_from([1, 2.5, None, (1, 2), b"k"]))
    return nest(path[:-1], {bad_key: 1.0}), "error", ("config keys must be strings",)


def _build_and_run(cls: Callable[..., bottlegym.BottlegymEnv], **kwargs: Any) -> bottlegym.BottlegymEnv:
    """Builds an environment; on success resets it and checks the observation (no step: the
    accepted configurations that simulate are in ``test_accepted_configs_simulate``)."""
    env = cls(**kwargs)
    check_reset(env, env.reset(seed=0))
    return env


@pytest.mark.parametrize("env_id", ENV_IDS)
@given(data=st.data())
def test_config_overrides(env_id: str, data: st.DataObject) -> None:
    """Unknown fields at every level, wrong types, absurd numbers, Python objects that are not
    configuration values, non-string keys, and defaults in partial tables; as a dict or as a
    TOML string. Accepted configurations reset to finite observations."""
    cls = functools.partial(type(single(env_id)), **gym.spec(env_id).kwargs)
    override, expectation, detail = data.draw(config_cases(env_id), label="override")
    as_toml = data.draw(st.booleans(), label="as TOML") and expectation in ("either", "ok")
    if as_toml:
        # The same single field as a TOML document (strings, numbers, lists only).
        flat = leaves(override)
        assume(len(flat) == 1)
        path, value = flat[0]
        try:
            override = toml_override(path, value)
        except TypeError:
            assume(False)
    if expectation == "ok":
        env = _build_and_run(cls, config=override)
        assert env.config_toml == single(env_id).config_toml
    elif expectation == "error":
        expect_error(lambda: cls(config=override), bottlegym.ConfigError, detail[0])
    else:
        try:
            _build_and_run(cls, config=override)
        except bottlegym.ConfigError as err:
            assert not isinstance(err, bottlegym.InternalError)
            # The message names the field: its dotted path (range checks) or its key in the
            # quoted TOML line (parse errors).
            dotted, key = ".".join(detail), detail[-1]
            assert dotted in str(err) or f"{key} = " in str(err) or f"{key}[" in str(err), str(err)


#: (field path, bad value, pattern) for the cases the issue names explicitly: every one must be a
#: ConfigError naming the field and the accepted range.
NAMED_BAD_FIELDS: list[tuple[tuple[str, ...], Any]] = [
    (("scene", "bottle", "mass_kg"), 0.0),
    (("scene", "bottle", "mass_kg"), -0.3),
    (("scene", "deposit_crate", "mass_kg"), 0.0),
    (("scene", "deposit_crate", "mass_kg"), -2.0),
    (("scene", "deposit_crate", "clearance_m"), 0.0),
    (("scene", "deposit_crate", "clearance_m"), -0.001),
    (("scene", "physics", "dt_s"), 0.0),
    (("scene", "physics", "dt_s"), -0.004),
    (("scene", "physics", "dt_s"), 1e3),
    (("scene", "physics", "dt_s"), math.nan),
    (("scene", "physics", "dt_s"), math.inf),
    (("scene", "bottle", "body_radius_m"), -0.03),
    (("scene", "bottle", "height_m"), 0.0),
    (("scene", "table", "thickness_m"), -0.04),
    (("scene", "table", "size_m"), [-1.2, 1.0]),
    (("scene", "fork", "gap_m"), -0.025),
    (("scene", "grasp", "max_force_n"), -80.0),
    (("motion", "speed_m_per_s"), 0.0),
    (("motion", "speed_m_per_s"), -0.1),
    (("motion", "angular_speed_deg_per_s"), 0.0),
    (("motion", "settle_s"), -1.0),
    (("start_pose", "position_range_m"), -0.02),
]


@pytest.mark.parametrize("env_id", ENV_IDS)
@given(case=st.sampled_from(NAMED_BAD_FIELDS), as_toml=st.booleans())
def test_named_bad_fields_are_config_errors_naming_the_field(env_id: str, case: tuple[tuple[str, ...], Any], as_toml: bool) -> None:
    """Zero or negative masses and sizes, clearance <= 0, absurd time steps (0, negative, 1e3,
    NaN, inf), zero speeds: ``invalid configuration: <dotted.path> = <value>: must be ...``."""
    path, value = case
    cls = type(single(env_id))
    # The deposit takes the scene once for both actions (named under the first that refuses
    # it) and the other tables under an action's own.
    prefix = ""
    if env_id in DEPOSIT_IDS:
        if path[0] == "scene":
            prefix = r"(pick_up|peg_in_hole)\."
        else:
            path = ("pick_up", *path)
    override: Any = toml_override(path, value) if as_toml else nest(path, value)
    field = prefix + re.escape(".".join(path))
    shown = r"-?[\w.]+"  # a list field names its bad element: size_m[0] = -1.2
    err = expect_error(
        lambda: cls(config=override),
        bottlegym.ConfigError,
        rf"invalid configuration: {field}(\[\d\])? = {shown}: must be",
    )
    assert isinstance(err, ValueError)


@pytest.mark.parametrize("env_id", ENV_IDS)
@settings(max_examples=PHYSICS_CASES)
@given(data=st.data())
def test_accepted_configs_simulate(env_id: str, data: st.DataObject) -> None:
    """Valid values at the edges of the accepted ranges still simulate to finite results."""
    cls = type(single(env_id))
    override = data.draw(
        st.sampled_from(
            [
                {"scene": {"physics": {"dt_s": 0.05}}},
                {"scene": {"physics": {"gravity_m_per_s2": 0.0}}},
                {"scene": {"physics": {"gravity_m_per_s2": 100.0}}},
                {"scene": {"physics": {"divergence_speed_m_per_s": 1e-9}}},  # truncates at once
                {"scene": {"bottle": {"mass_kg": 5.0}}},
                {"scene": {"bottle": {"mass_kg": 1e-6}}},
                {"scene": {"deposit_crate": {"clearance_m": 1e-9}}},
                {"motion": {"speed_m_per_s": 5.0, "angular_speed_deg_per_s": 1000.0, "settle_s": 0.0}},
                {"start_pose": {"position_range_m": 0.2, "yaw_range_deg": 180.0}},
                {"noise": {"model": "isotropic"}},
                {"noise": {"model": "none"}},
            ]
        ),
        label="override",
    )
    if env_id in DEPOSIT_IDS and not {"scene", "noise"} >= override.keys():
        override = {"pick_up": override}
    env = _build_and_run(cls, config=override)
    action = data.draw(valid_actions(ACT_DIM[env_id]), label="action")
    check_step(env, action, env.step(action))


@pytest.mark.parametrize("env_id", ENV_IDS)
@given(data=st.data())
def test_noise_keywords(env_id: str, data: st.DataObject) -> None:
    """``noise_model=`` (any string, or not a string) and ``noise=`` (dicts of valid and invalid
    frames, fields and values, or not a dict)."""
    cls = type(single(env_id))
    cfg = default_config(env_id)
    # The deposit's shared noise table takes the frames of both its actions.
    noises = [cfg["pick_up"]["noise"], cfg["peg_in_hole"]["noise"]] if env_id in DEPOSIT_IDS else [cfg["noise"]]
    # The frames are the tables with a spread (not the servo's settings, `noise.servo`).
    frames = sorted({k for noise in noises for k, v in noise.items() if isinstance(v, dict) and "position_sigma_m" in v})
    kind = data.draw(st.sampled_from(["model", "model_type", "noise", "noise_type"]))
    if kind == "model":
        model = data.draw(st.one_of(st.sampled_from(["paper", "isotropic", "none", "servo", "Paper", "NONE", "", " none"]),
                                    st.text(alphabet=st.characters(exclude_categories=("Cs",)), max_size=8)))
        if model in ("paper", "isotropic", "none", "servo"):
            assert f'model = "{model}"' in _build_and_run(cls, noise_model=model).config_toml
        else:
            expect_error(lambda: cls(noise_model=model), bottlegym.ConfigError, r"unknown variant `.*`, expected one of `paper`, `isotropic`, `none`")
        return
    if kind == "model_type":
        model = data.draw(st.sampled_from([1, 1.5, True, ["none"], {"model": "none"}, b"none"]))
        expect_error(lambda: cls(noise_model=model), bottlegym.ConfigError, "noise_model must be a string")
        return
    if kind == "noise_type":
        noise = data.draw(st.sampled_from([0.1, "paper", ["hole"], 3, True]))
        expect_error(lambda: cls(noise=noise), bottlegym.ConfigError, "noise must be a dict")
        return
    frame = data.draw(st.one_of(st.sampled_from(frames), st.sampled_from(["hole", "gripper", "bottle", "crate", "x"])))
    field = data.draw(st.sampled_from(["position_sigma_m", "rotation_sigma_deg", "sigma", "position_sigma"]))
    value = data.draw(st.one_of(st.floats(0.0, 0.01), ABSURD_NUMBERS))
    noise = {frame: {field: value}}
    if frame not in frames:
        expect_error(lambda: cls(noise=noise), bottlegym.ConfigError, rf"unknown field `{frame}`")
    elif field not in ("position_sigma_m", "rotation_sigma_deg"):
        expect_error(lambda: cls(noise=noise), bottlegym.ConfigError, rf"unknown field `{field}`")
    else:
        limit = 0.1 if field == "position_sigma_m" else 45.0
        if math.isfinite(value) and 0.0 <= value <= limit:
            _build_and_run(cls, noise=noise)
        else:
            section = r"(pick_up|peg_in_hole)\." if env_id in DEPOSIT_IDS else ""
            expect_error(lambda: cls(noise=noise), bottlegym.ConfigError, rf"invalid configuration: {section}noise\.{frame}\.{field} = ")


@pytest.mark.parametrize("env_id", ENV_IDS)
@given(data=st.data())
def test_reset_options(env_id: str, data: st.DataObject) -> None:
    """Reset options: unknown keys and non-dicts are ConfigErrors naming them; bad overrides
    are ConfigErrors that leave the environment usable with its previous configuration; good
    ones rebuild it."""
    env = single(env_id)
    kind = data.draw(st.sampled_from(["unknown", "not_dict", "bad_config", "good"]))
    if kind == "unknown":
        key = data.draw(st.text(min_size=1, max_size=8).filter(lambda k: k not in ("config", "noise_model", "noise")))
        expect_error(lambda: env.reset(options={key: 1}), bottlegym.ConfigError, r"unknown reset option\(s\) .*the accepted options are config, noise_model, noise")
    elif kind == "not_dict":
        options = data.draw(st.sampled_from([[], ["config"], "config", 1, ("noise",)]))
        expect_error(lambda: env.reset(options=options), bottlegym.ConfigError, "options must be a dict")
    elif kind == "bad_config":
        override, expectation, detail = data.draw(config_cases(env_id).filter(lambda c: c[1] == "error"))
        expect_error(lambda: env.reset(options={"config": override}), bottlegym.ConfigError, detail[0])
    else:
        model = data.draw(st.sampled_from(["paper", "isotropic", "none"]))
        check_reset(env, env.reset(seed=0, options={"noise_model": model}))
        assert f'model = "{model}"' in env.config_toml
        check_reset(env, env.reset(seed=0, options={}))  # back to the constructor's configuration
    # Whatever happened, the environment still runs an episode.
    check_reset(env, env.reset(seed=1))


@pytest.mark.parametrize("env_id", ENV_IDS)
@given(
    num_envs=st.one_of(st.integers(-3, 0), st.sampled_from([1.0, 2.5, "2", None, True, False, [2]])),
)
def test_vector_constructor_rejects_bad_num_envs(env_id: str, num_envs: Any) -> None:
    """``num_envs`` must be a positive int (bools and floats are not)."""
    cls = type(vector(env_id))
    expect_error(lambda: cls(num_envs=num_envs), bottlegym.ConfigError, "num_envs must be a positive int")


# --- documented behaviour worth knowing -------------------------------------------------------


@pytest.mark.parametrize("env_id", ONE_STEP_IDS)
def test_next_step_reset_call_ignores_nan_actions(env_id: str) -> None:
    """In the default NEXT_STEP mode, the call after an episode ended resets and ignores the
    action *values* (documented: "ignores its action"); the shape and dtype are still checked.
    With one-step episodes that is every other call, so half of a NaN-emitting policy's steps
    pass silently; the next real step catches it."""
    envs = gym.make_vec(env_id, num_envs=2)
    envs.reset(seed=0)
    dim = ACT_DIM[env_id]
    envs.step(np.zeros((2, dim), np.float32))  # both episodes end
    nan = np.full((2, dim), np.nan, np.float32)
    _, rewards, terminated, truncated, _ = envs.step(nan)  # the reset call: accepted
    assert not terminated.any() and not truncated.any() and (rewards == 0).all()
    expect_error(lambda: envs.step(np.zeros((3, dim), np.float32)), bottlegym.InvalidAction, r"must have shape \(2,")
    expect_error(lambda: envs.step(nan), bottlegym.InvalidAction, r"sub-environment 0: action\[0\] \(\w+\) is NaN")


# --- regression tests of the bugs the fuzzer found (all fixed) ----------------------------------


# Regression test of a bug the fuzzer found: a negative seed to a single env raises
# gymnasium.error.Error ('Seed must be greater or equal to zero'), which is not a ValueError,
# instead of the documented ConfigError: BottlegymEnv.reset calls super().reset(seed) before
# check_seed
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_single_negative_seed_is_a_config_error(env_id: str) -> None:
    env = single(env_id)
    try:
        env.reset(seed=-1)
    except bottlegym.ConfigError as err:
        assert re.search(r"seed must be in \[0, 2\*\*64\), got -1", str(err))
    except Exception as err:  # noqa: BLE001
        raise AssertionError(f"{type(err).__module__}.{type(err).__name__}: {err}") from err


# Regression test of a bug the fuzzer found: a single env rejects numpy integer seeds
# (np.int64(5), np.uint64(2**64-1)) with gymnasium.error.Error 'Seed must be a python integer',
# although check_seed accepts np.integer and the vector env accepts them: super().reset(seed) runs
# before check_seed
@pytest.mark.parametrize("seed", [np.int64(5), np.uint64(2**64 - 1), np.int32(0)])
def test_single_numpy_int_seed_resets(seed: Any) -> None:
    env = single(ENV_IDS[0])
    try:
        obs, info = env.reset(seed=seed)
    except Exception as err:  # noqa: BLE001
        raise AssertionError(f"{type(err).__module__}.{type(err).__name__}: {err}") from err
    assert info["seed"] == env.reset(seed=int(seed))[1]["seed"]


# Regression tests of two bugs the fuzzer found:
# - non-int seeds (1.0, '1', np.float64(1)) to a single env raise gymnasium.error.Error (not a
#   ValueError/TypeError, not a BottlegymError) instead of check_seed's ConfigError 'seed must be
#   an int, got float';
# - the vector env accepts bool seeds (reset(seed=True) seeds like 1; seed=[True, 0, 0] too)
#   where the single env raises ConfigError 'seed must be an int, got bool'.
@pytest.mark.parametrize(
    ("make", "seed", "message"),
    [
        *((single, seed, "seed must be an int") for seed in (1.0, "1", np.float64(1.0))),
        *((vector, seed, "bool") for seed in (True, [True, 0, 0])),
    ],
    ids=["single-float", "single-str", "single-np.float64", "vector-bool", "vector-bool-list"],
)
def test_a_seed_of_the_wrong_type_is_a_config_error(
    make: Callable[[str], Any], seed: Any, message: str
) -> None:
    env = make(ENV_IDS[0])
    try:
        env.reset(seed=seed)
    except bottlegym.ConfigError as err:
        assert message in str(err)
        return
    except Exception as err:  # noqa: BLE001
        raise AssertionError(f"{type(err).__module__}.{type(err).__name__}: {err}") from err
    raise AssertionError(f"reset(seed={seed!r}) was accepted")


# Regression test of a bug the fuzzer found: a str with a lone surrogate ('\ud800') as
# noise_model, as a config key or value, or as a TOML config raises UnicodeEncodeError from pyo3's
# to_cow() ('utf-8' codec can't encode ...), not a ConfigError naming the field
@pytest.mark.parametrize(
    "kwargs",
    [
        {"noise_model": "\ud800"},
        {"config": "\ud800"},
        {"config": {"noise": {"model": "x\ud800"}}},
        {"config": {"\ud800": 1}},
    ],
    ids=["noise_model", "toml", "value", "key"],
)
def test_surrogate_strings_are_config_errors(kwargs: dict[str, Any]) -> None:
    try:
        bottlegym.PegInHoleEnv(**kwargs)
    except bottlegym.ConfigError:
        return
    except Exception as err:  # noqa: BLE001
        raise AssertionError(f"{type(err).__name__}: {err}") from err
    raise AssertionError("accepted")


# Regression test of a bug the fuzzer found: an InvalidAction message prints huge values in full:
# action[0] = 1e300 gives '=
# 10000000000000000052504760255204420248704468581108159154915854115111802457988908195786371...'
# (301 digits; Rust's {} formatting of f64), where '= 1e300' is meant (low severity)
def test_huge_action_value_message_is_short() -> None:
    env = single(ENV_IDS[0], strict=True)
    env.reset(seed=0)
    err = expect_error(lambda: env.step(np.array([1e300, 0.0])), bottlegym.InvalidAction, r"action\[0\]")
    assert len(str(err)) < 200, f"{len(str(err))} characters"


_HANG_SCRIPT = textwrap.dedent(
    """
    import sys, numpy as np, bottlegym
    cls = getattr(bottlegym, sys.argv[1])
    try:
        env = cls(config={"motion": {sys.argv[2]: 1e-9}})
    except bottlegym.ConfigError as err:
        assert sys.argv[2] in str(err), err
        print("rejected"); sys.exit(0)
    env.reset(seed=0)
    out = env.step(np.ones(len(env.action_names)))
    assert np.isfinite(out[0]).all()
    print("finished"); sys.exit(0)
    """
)


# Regression test of a bug the fuzzer found (hang): motion.speed_m_per_s = 1e-9 (accepted: the
# check is (0, 5]) makes one step simulate ~1e8 s, i.e. days of wall time (the step runs in Rust,
# so Ctrl-C is probably not seen until it returns; not verified) (measured: 1e-3 m/s takes 18,036
# physics steps, 0.4 s; the time is linear in 1/speed); same for angular_speed_deg_per_s = 1e-9
# with a tilted action. Expected: a lower bound in the validation (ConfigError naming the field)
# or a cap on an episode's physics steps
def test_tiny_motion_speeds_do_not_hang() -> None:
    # Subprocesses, so that the hang can be timed out and killed; all four run at once.
    cases = [(cls, field) for cls in ("PegInHoleEnv", "PickUpEnv") for field in ("speed_m_per_s", "angular_speed_deg_per_s")]
    procs = [subprocess.Popen([sys.executable, "-c", _HANG_SCRIPT, cls, field], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for cls, field in cases]
    hung = []
    for (cls, field), proc in zip(cases, procs, strict=True):
        try:
            out, err = proc.communicate(timeout=6)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            hung.append(f"{cls} motion.{field} = 1e-9")
            continue
        assert proc.returncode == 0, err
    assert not hung, f"still running after 6 s: {hung}"


# Regression test of a bug the fuzzer found: after a vector reset whose options change the
# configuration (e.g. options={'noise_model': 'none'}), every later reset(options={'reset_mask':
# m}) raises ConfigError 'options config, noise_model and noise rebuild every sub-environment and
# cannot be combined with reset_mask': option_layers() returns [] for mask-only options, which
# differs from the stored layers and reads as 'back to the constructor configuration'. DISABLED
# autoreset then cannot reset finished sub-envs at all
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_vector_reset_mask_after_reset_with_options(env_id: str) -> None:
    envs = gym.make_vec(env_id, num_envs=2, autoreset_mode=AutoresetMode.DISABLED)
    envs.reset(seed=0, options={"noise_model": "none"})
    envs.step(np.zeros((2, ACT_DIM[env_id]), np.float32))
    try:
        _, info = envs.reset(options={"reset_mask": np.array([True, False])})
    except bottlegym.ConfigError as err:
        raise AssertionError(str(err)) from err
    assert info["_seed"].tolist() == [True, False]
    assert 'model = "none"' in envs.config_toml
