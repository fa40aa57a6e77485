"""The package surface: registration, exceptions, metadata, docstrings, typing marker."""

from __future__ import annotations

import importlib.metadata
import inspect
import pathlib

import gymnasium as gym
import pytest
from gymnasium.vector import AutoresetMode

import bottlegym
import bottlegym._bottlegym as native
import bottlegym.envs
import bottlegym.registration
import bottlegym.sb3
import bottlegym.vector


def test_version_matches_the_installed_distribution() -> None:
    assert bottlegym.__version__ == importlib.metadata.version("bottlegym")


def test_every_id_is_registered_with_both_entry_points() -> None:
    assert bottlegym.ENV_IDS == (
        "bottlegym/PegInHole-v1",
        "bottlegym/PickUp-v1",
        "bottlegym/PegInHole-v0",
        "bottlegym/PickUp-v0",
        "bottlegym/PegInHoleControl-v0",
        "bottlegym/PickUpControl-v0",
    )
    for env_id in bottlegym.ENV_IDS:
        spec = gym.spec(env_id)
        assert spec.entry_point and spec.vector_entry_point, env_id
    bottlegym.register_envs()  # a second registration is a no-op, not an error


def test_native_names_match_the_classes() -> None:
    assert native.env_names() == [
        bottlegym.PegInHoleEnv.native_name,
        bottlegym.PickUpEnv.native_name,
        bottlegym.PegInHoleControlEnv.native_name,
        bottlegym.PickUpControlEnv.native_name,
    ]
    assert bottlegym.PegInHoleVectorEnv.native_name == bottlegym.PegInHoleEnv.native_name
    assert bottlegym.PickUpVectorEnv.native_name == bottlegym.PickUpEnv.native_name
    assert bottlegym.PegInHoleControlVectorEnv.native_name == bottlegym.PegInHoleControlEnv.native_name
    assert bottlegym.PickUpControlVectorEnv.native_name == bottlegym.PickUpControlEnv.native_name


def test_make_and_make_vec_build_the_registered_classes(env_id: str) -> None:
    env = gym.make(env_id)
    assert isinstance(env.unwrapped, bottlegym.BottlegymEnv)
    envs = gym.make_vec(env_id, num_envs=2)
    assert isinstance(envs, bottlegym.BottlegymVectorEnv)
    assert envs.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP


def test_metadata_lists_the_render_modes(env_id: str) -> None:
    assert gym.make(env_id).metadata["render_modes"] == ["rgb_array", "depth_array", "rgb_array_list", "depth_array_list"]
    assert gym.make_vec(env_id, num_envs=1).metadata["render_modes"] == ["rgb_array", "depth_array"]
    cls = type(gym.make(env_id).unwrapped)
    with pytest.raises(bottlegym.ConfigError, match="render_mode='human'"):
        cls(render_mode="human")


@pytest.mark.parametrize(
    ("name", "bases"),
    [
        ("InvalidAction", (ValueError,)),
        ("InvalidActionType", (TypeError,)),
        ("ConfigError", (ValueError,)),
        ("ResetNeeded", (RuntimeError,)),
        ("InternalError", (RuntimeError,)),
    ],
)
def test_exceptions_derive_from_ours_and_the_builtin(name: str, bases: tuple[type, ...]) -> None:
    cls = getattr(bottlegym, name)
    assert issubclass(cls, bottlegym.BottlegymError)
    assert all(issubclass(cls, b) for b in bases)
    assert cls.__module__ == "bottlegym"
    assert cls.__doc__


@pytest.mark.parametrize(
    "module",
    [bottlegym, bottlegym.envs, bottlegym.vector, bottlegym.registration, bottlegym.sb3, native],
    ids=lambda m: m.__name__,
)
def test_every_public_name_has_a_docstring(module: object) -> None:
    assert inspect.getdoc(module)
    missing = []
    for name in getattr(module, "__all__", []):
        obj = getattr(module, name)
        if isinstance(obj, (str, tuple)):  # constants
            continue
        if not inspect.getdoc(obj):
            missing.append(name)
        if inspect.isclass(obj):
            for member_name, member in vars(obj).items():
                if member_name.startswith("_") or not (callable(member) or isinstance(member, property)):
                    continue
                if not inspect.getdoc(member):
                    missing.append(f"{name}.{member_name}")
    assert not missing, f"without a docstring: {missing}"


def test_the_package_is_typed() -> None:
    package = pathlib.Path(bottlegym.__file__).parent
    assert (package / "py.typed").exists()
    assert (package / "_bottlegym.pyi").exists()


@pytest.mark.parametrize("threaded", [False, True])
def test_a_rust_panic_becomes_internal_error(threaded: bool) -> None:
    with pytest.raises(bottlegym.InternalError, match=r"a Rust panic\): boom"):
        native._check_panic_guard("boom", threaded)
    # The interpreter and the module keep working.
    env = bottlegym.PegInHoleEnv()
    env.reset(seed=0)


@pytest.mark.parametrize("module", [bottlegym.envs, bottlegym.vector, bottlegym.sb3], ids=lambda m: m.__name__)
def test_docstring_examples_run(module: object) -> None:
    import doctest

    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)  # type: ignore[arg-type]
    assert result.failed == 0 and result.attempted > 0, result
