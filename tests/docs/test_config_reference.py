"""The configuration reference (`bottlegym._bottlegym.config_reference()`, the site's
reference/configuration page): every field of every preset is listed, and the accepted ranges
it states are the ones the environments enforce (every stated interval is checked): a value just outside a stated interval is a
`ConfigError` naming the field, and the preset's own value lies inside it."""

from __future__ import annotations

import math
import re
import tomllib
import warnings
from typing import Any

import bottlegym
import gymnasium as gym
import pytest
from bottlegym import ConfigError
from bottlegym._bottlegym import config_reference

INTERVAL = re.compile(r"^([\[(])(-?[0-9.e+-]+), (-?[0-9.e+-]+)([\])])$")
#: The environment a document's fields are given to, and how.
ENVS: dict[str, tuple[str, str, dict[str, Any]]] = {
    "peg_in_hole": ("bottlegym/PegInHole-v1", "config", {}),
    "pick_up": ("bottlegym/PickUp-v1", "config", {}),
    "control": ("bottlegym/PegInHoleControl-v0", "config", {}),
    "render": ("bottlegym/PegInHole-v1", "render_options", {"render_mode": "rgb_array"}),
}


@pytest.fixture(scope="module")
def reference() -> dict[str, Any]:
    return tomllib.loads(config_reference())


def fields(reference: dict[str, Any], document: str) -> list[dict[str, Any]]:
    doc = next(d for d in reference["documents"] if d["name"] == document)
    return [f for t in doc["tables"] for f in t["fields"]]


def nested(path: str, value: Any) -> dict[str, Any]:
    out: Any = value
    for key in reversed(path.split(".")):
        out = {key: out}
    return out


def flatten(table: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in table.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, path + "."))
        else:
            out[path] = value
    return out


def test_every_field_of_every_preset_is_in_the_reference(reference: dict[str, Any]) -> None:
    assert reference["presets"] == ["v0", "paper", "robot"]
    listed = {f["path"] for f in fields(reference, "peg_in_hole")}
    for preset in reference["presets"]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            env = gym.make("bottlegym/PegInHole-v1" if preset != "v0" else "bottlegym/PegInHole-v0", preset=preset)
        values = flatten(tomllib.loads(env.unwrapped.config_toml))
        env.close()
        assert set(values) <= listed, sorted(set(values) - listed)
        # The value the reference gives for the preset is the environment's own.
        column = reference["presets"].index(preset)
        for f in fields(reference, "peg_in_hole"):
            if f["path"] in values:
                assert tomllib.loads(f"v = {f['defaults'][column]}")["v"] == values[f["path"]], f["path"]


def outside(low: float, high: float, low_open: bool, high_open: bool) -> list[float]:
    """A value just below the interval and one just above it."""

    def step(v: float) -> float:
        return max(abs(v) * 1e-6, 1e-9)

    return [low if low_open else low - step(low), high if high_open else high + step(high)]


@pytest.mark.parametrize("document", sorted(ENVS))
def test_a_value_just_outside_a_stated_range_is_refused_naming_the_field(
    reference: dict[str, Any], document: str
) -> None:
    env_id, keyword, extra = ENVS[document]
    checked = 0
    for f in fields(reference, document):
        match = INTERVAL.match(f["accepted"])
        if f["kind"] != "float" or not match:
            continue
        low, high = float(match.group(2)), float(match.group(3))
        low_open, high_open = match.group(1) == "(", match.group(4) == ")"
        default = f["defaults"][1]  # the paper preset's
        if default:
            value = float(default)
            assert (low < value if low_open else low <= value) and (value < high if high_open else value <= high), f
        for bad in outside(low, high, low_open, high_open):
            if math.isinf(bad):
                continue
            with pytest.raises(ConfigError, match=re.escape(f["path"])):
                gym.make(env_id, **extra, **{keyword: nested(f["path"], bad)})
            checked += 1
    assert checked >= 8, f"only {checked} values checked in {document}"


def test_the_package_exports_the_reference() -> None:
    assert "config_reference" in dir(bottlegym._bottlegym)
