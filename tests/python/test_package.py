"""The package surface: registration, exceptions, metadata, docstrings, typing marker."""

from __future__ import annotations

import importlib.metadata
import inspect
import json
import pathlib
import re
import subprocess
import sys
import tomllib

import gymnasium as gym
import pytest
from gymnasium.vector import AutoresetMode

import bottlegym
import bottlegym._bottlegym as native
import bottlegym.envs
import bottlegym.registration
import bottlegym.sb3
import bottlegym.vector

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _toml(path: str) -> dict:
    return tomllib.loads((ROOT / path).read_text(encoding="utf-8"))


def _wheel_tags(dist: importlib.metadata.Distribution) -> list[str]:
    """The tags of the wheel ``dist`` was installed from (its ``.dist-info/WHEEL``)."""
    lines = (dist.read_text("WHEEL") or "").splitlines()
    return [line.split(":", 1)[1].strip() for line in lines if line.startswith("Tag:")]


def test_one_version_for_the_crates_the_package_the_cli_and_the_wheel() -> None:
    workspace = _toml("Cargo.toml")["workspace"]
    version = workspace["package"]["version"]
    for member in workspace["members"]:
        assert _toml(f"{member}/Cargo.toml")["package"]["version"] == {"workspace": True}, member
    assert bottlegym.__version__ == version
    dist = importlib.metadata.distribution("bottlegym")
    assert dist.version == version  # the wheel's METADATA
    cli = subprocess.run([sys.executable, "-m", "bottlegym", "--version"], capture_output=True, text=True, check=True)
    assert cli.stdout.split() == ["bottlegym", version]
    # The file pip installed it from (scripts/test-all.sh: target/wheels-test/*.whl), when a wheel.
    url = json.loads(dist.read_text("direct_url.json") or "{}").get("url", "")
    if url.endswith(".whl"):
        assert url.rsplit("/", 1)[-1].startswith(f"bottlegym-{version}-"), url


def test_the_wheel_is_abi3_from_the_oldest_python_the_package_supports() -> None:
    """requires-python, pyo3's abi3 feature, the classifiers and the installed wheel's tag name
    one oldest CPython."""
    project = _toml("bindings/pyproject.toml")["project"]
    oldest = re.fullmatch(r">=3\.(\d+)", project["requires-python"])
    assert oldest, project["requires-python"]
    minor = int(oldest[1])
    assert f"abi3-py3{minor}" in _toml("bindings/Cargo.toml")["dependencies"]["pyo3"]["features"]
    classifier = re.compile(r"Programming Language :: Python :: (3\.\d+)")
    versions = [m[1] for m in map(classifier.fullmatch, project["classifiers"]) if m]
    assert versions and versions[0] == f"3.{minor}", versions
    dist = importlib.metadata.distribution("bottlegym")
    assert dist.metadata["Requires-Python"] == project["requires-python"]
    tags = _wheel_tags(dist)
    assert tags and all(t.startswith(f"cp3{minor}-abi3-") for t in tags), tags


def test_every_registered_id_has_its_section_in_the_changelog() -> None:
    """CHANGELOG.md carries each id's history: a new id needs its own ``### <id>`` section."""
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    sections = {line.removeprefix("### ").strip() for line in changelog.splitlines() if line.startswith("### ")}
    missing = [env_id for env_id in bottlegym.ENV_IDS if env_id not in sections]
    assert not missing, f"ids without a section in CHANGELOG.md: {missing}"


def test_every_id_is_registered_with_both_entry_points() -> None:
    assert bottlegym.ENV_IDS == (
        "bottlegym/PegInHole-v1",
        "bottlegym/PickUp-v1",
        "bottlegym/PegInHole-v0",
        "bottlegym/PickUp-v0",
        "bottlegym/BottleDeposit-v0",
        "bottlegym/PegInHoleControl-v0",
        "bottlegym/PickUpControl-v0",
        "bottlegym/BottleDepositControl-v0",
    )
    for env_id in bottlegym.ENV_IDS:
        spec = gym.spec(env_id)
        assert spec.entry_point and spec.vector_entry_point, env_id
    bottlegym.register_envs()  # a second registration is a no-op, not an error


def test_native_names_match_the_classes() -> None:
    assert native.env_names() == [
        bottlegym.PegInHoleEnv.native_name,
        bottlegym.PickUpEnv.native_name,
        bottlegym.BottleDepositEnv.native_name,
        bottlegym.PegInHoleControlEnv.native_name,
        bottlegym.PickUpControlEnv.native_name,
        bottlegym.BottleDepositControlEnv.native_name,
    ]
    assert bottlegym.PegInHoleVectorEnv.native_name == bottlegym.PegInHoleEnv.native_name
    assert bottlegym.PickUpVectorEnv.native_name == bottlegym.PickUpEnv.native_name
    assert bottlegym.BottleDepositVectorEnv.native_name == bottlegym.BottleDepositEnv.native_name
    assert bottlegym.PegInHoleControlVectorEnv.native_name == bottlegym.PegInHoleControlEnv.native_name
    assert bottlegym.PickUpControlVectorEnv.native_name == bottlegym.PickUpControlEnv.native_name
    assert (
        bottlegym.BottleDepositControlVectorEnv.native_name
        == bottlegym.BottleDepositControlEnv.native_name
    )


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
