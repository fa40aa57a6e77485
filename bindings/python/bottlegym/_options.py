"""Keyword arguments, reset options and seeds shared by every bottlegym environment.

The noise and configuration keywords of the environments (and the same keys in ``reset``'s
``options``) become *configuration layers*: partial configurations that the native module merges
in order and hands to the Rust environment's own validation. Nothing is validated here beyond the
Python types; the ranges, the field names and the noise models are the Rust environment's to check.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from typing import Any, Union

import numpy as np
from numpy.typing import NDArray

from bottlegym._bottlegym import ConfigError, InvalidActionType, keyword_layer

#: The keys accepted in ``options`` by ``reset`` (the vector environments also take
#: ``reset_mask``).
RESET_OPTIONS = ("config", "noise_model", "noise")

# Union, not `|`: an alias is evaluated at run time, and Python 3.9 has no `|` of types.
#: A configuration override: a (partial, nested) dict or a TOML document.
ConfigLike = Union[Mapping[str, Any], str]

_U64 = 2**64


def config_layers(
    config: ConfigLike | None,
    noise_model: str | None,
    noise: Mapping[str, Any] | None,
    frame_errors: Mapping[str, Any] | None = None,
    control: Mapping[str, Any] | None = None,
    robot: str | None = None,
) -> list[Mapping[str, Any] | str]:
    """The configuration layers of the environment keywords, in the order they apply.

    Args:
        config: a partial configuration, as a nested dict or a TOML string.
        noise_model: ``"paper"``, ``"isotropic"``, ``"none"``, ``"fixed"`` or ``"servo"``; overrides
            ``config``.
        noise: partial ``noise`` table (the noise levels, e.g. ``{"hole": {"position_sigma_m":
            0.002}}``); overrides ``config``.
        frame_errors: the fixed errors of ``noise_model="fixed"`` by frame (``{"hole":
            hole_error, ...}``; ``None`` values are left out), each 6 numbers ``[x, y, z, rx, ry,
            rz]`` in m and degrees; they become ``noise.<frame>.fixed_error`` and override
            ``noise``.
        control: the control environments' keywords (``obs_mode``, ``reward_mode``, ...; ``None``
            values are left out): the ``control`` table, overriding ``config``'s.
        robot: the arm that carries the TCP, ``"none"`` or ``"ur5"``: ``robot.model``,
            overriding ``config``'s.

    Returns:
        The layers, later ones overriding earlier ones.

    Raises:
        ConfigError: an argument has the wrong type or a fixed error the wrong length, a
            fixed error is given without ``noise_model="fixed"`` or out of its range, or
            ``noise_model`` or ``robot`` is not one of their names.
        TypeError: a fixed error is not a sequence of numbers.
    """
    layers: list[Mapping[str, Any] | str] = []
    if config is not None:
        if isinstance(config, str):
            layers.append(config)
        elif isinstance(config, Mapping):
            layers.append(copy.deepcopy(dict(config)))
        else:
            raise ConfigError(
                f"config must be a dict or a TOML string, got {type(config).__name__}"
            )
    if robot is not None and not isinstance(robot, str):
        raise ConfigError(f"robot must be a string ('none' or 'ur5'), got {type(robot).__name__}")
    if noise is not None:
        if not isinstance(noise, Mapping):
            raise ConfigError(
                "noise must be a dict of noise settings (e.g. {'hole': {'position_sigma_m': "
                f"0.002}}), got {type(noise).__name__}"
            )
        layers.append({"noise": copy.deepcopy(dict(noise))})
    if noise_model is not None and not isinstance(noise_model, str):
        raise ConfigError(
            "noise_model must be a string ('paper', 'isotropic', 'none', 'fixed' or 'servo'), got "
            f"{type(noise_model).__name__}"
        )
    errors = [
        (frame, fixed_error(f"{frame}_error", error))
        for frame, error in (frame_errors or {}).items()
        if error is not None
    ]
    # The keywords' rules (a fixed error needs noise_model='fixed', its ranges) are the Rust
    # options layer's, shared with the command line.
    keywords = keyword_layer(noise_model, errors, robot)
    if keywords:
        layers.append(keywords)
    control_layer = {k: v for k, v in (control or {}).items() if v is not None}
    if control_layer:
        layers.append({"control": control_layer})
    return layers


def fixed_error(keyword: str, value: Any) -> list[float]:
    """``value`` as the 6 floats of a ``fixed_error`` (the ranges are the Rust environment's).

    Raises:
        TypeError: ``value`` is not a sequence of real numbers.
        ConfigError: it does not have 6 of them.
    """
    shape = "a sequence of 6 numbers [x, y, z, rx, ry, rz] (m and degrees)"
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise TypeError(f"{keyword} must be {shape}, got {type(value).__name__}")
    items = list(value)
    if len(items) != 6:
        raise ConfigError(f"{keyword} must be {shape}, got {len(items)} values")
    for item in items:
        if isinstance(item, (bool, np.bool_)) or not isinstance(item, (int, float, np.integer, np.floating)):
            raise TypeError(f"{keyword} must be {shape}, got a {type(item).__name__} in it")
    return [float(item) for item in items]


def option_layers(
    options: Mapping[str, Any] | None, extra: Sequence[str] = ()
) -> list[Mapping[str, Any] | str] | None:
    """The configuration layers of ``reset``'s options, or ``None`` without options.

    Args:
        options: the options given to ``reset``.
        extra: further keys the caller handles itself (they are accepted and ignored here).

    Returns:
        The layers of ``config``, ``noise_model`` and ``noise``, or ``None`` if ``options`` is
        ``None``.

    Raises:
        ConfigError: ``options`` is not a dict or has an unknown key.
    """
    if options is None:
        return None
    if not isinstance(options, Mapping):
        raise ConfigError(f"options must be a dict, got {type(options).__name__}")
    accepted = (*RESET_OPTIONS, *extra)
    unknown = [key for key in options if key not in accepted]
    if unknown:
        raise ConfigError(
            f"unknown reset option(s) {', '.join(map(repr, unknown))}: "
            f"the accepted options are {', '.join(accepted)}"
        )
    return config_layers(
        options.get("config"), options.get("noise_model"), options.get("noise")
    )


def check_seed(seed: int) -> int:
    """``seed`` as a Rust ``u64``.

    Raises:
        ConfigError: ``seed`` is not an integer in ``[0, 2**64)``.
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise ConfigError(f"seed must be an int, got {type(seed).__name__}")
    if not 0 <= int(seed) < _U64:
        raise ConfigError(f"seed must be in [0, 2**64), got {seed}")
    return int(seed)


def draw_seed(rng: np.random.Generator) -> int:
    """A Rust seed drawn from ``rng`` (the environment's ``np_random``)."""
    return int(rng.integers(0, _U64, dtype=np.uint64))


def check_id_preset(preset: str, id_preset: str | None) -> None:
    """Refuses a ``preset=`` that contradicts the id's scene.

    An id names one behaviour: the ``-v0`` ids are the original scene, registered with
    ``preset="v0"`` and ``id_preset="v0"``; another preset is another id's (``-v1``).

    Raises:
        ConfigError: ``preset`` is not ``id_preset``.
    """
    if id_preset is not None and preset != id_preset:
        raise ConfigError(
            f"preset={preset!r}: this id is the {id_preset!r} scene; the other presets are the "
            f"-v1 ids' (e.g. gymnasium.make('bottlegym/PegInHole-v1', preset={preset!r}))"
        )


def as_action_array(action: Any) -> NDArray[Any]:
    """``action`` as a numpy array for the native module, which checks dtype and shape.

    numpy arrays pass through unchanged (an integer array is rejected there, as by
    ``gymnasium.spaces.Box.contains``); other sequences of numbers, such as lists, are converted
    to ``float64``.
    """
    if isinstance(action, np.ndarray):
        return action
    try:
        array = np.asarray(action)
    except (TypeError, ValueError) as err:
        raise InvalidActionType(
            f"action must be a numpy array or a sequence of numbers: {err}"
        ) from err
    if array.dtype.kind in "iu":
        array = array.astype(np.float64)
    return array


class PegInHoleFrames:
    """The Peg-in-Hole keywords of ``noise_model="fixed"``, for every Peg-in-Hole class (single,
    vector, control): ``hole_error`` and ``bottle_error``, each 6 numbers ``[x, y, z, rx, ry,
    rz]`` (m, then a rotation vector in degrees) in the frame's own axes."""

    def __init__(
        self,
        *args: Any,
        hole_error: Sequence[float] | None = None,
        bottle_error: Sequence[float] | None = None,
        **kwargs: Any,
    ) -> None:
        frame_errors = {"hole": hole_error, "bottle": bottle_error}
        super().__init__(*args, frame_errors=frame_errors, **kwargs)


class PickUpFrames:
    """The Pick-Up keywords of ``noise_model="fixed"``, for every Pick-Up class:
    ``gripper_error`` (the true TCP in the commanded one's frame) and ``bottle_error``, 6
    numbers each as for ``PegInHoleFrames``."""

    def __init__(
        self,
        *args: Any,
        gripper_error: Sequence[float] | None = None,
        bottle_error: Sequence[float] | None = None,
        **kwargs: Any,
    ) -> None:
        frame_errors = {"gripper": gripper_error, "bottle": bottle_error}
        super().__init__(*args, frame_errors=frame_errors, **kwargs)


class ControlKeywords:
    """The control environments' keywords (single and vector): the ``control`` table's
    ``obs_mode``, ``reward_mode``, ``control_hz`` and ``time_limit_s`` (``None``: the
    configuration's value)."""

    def __init__(
        self,
        *args: Any,
        obs_mode: str | None = None,
        reward_mode: str | None = None,
        control_hz: float | None = None,
        time_limit_s: float | None = None,
        **kwargs: Any,
    ) -> None:
        control = {
            "obs_mode": obs_mode,
            "reward_mode": reward_mode,
            "control_hz": control_hz,
            "time_limit_s": time_limit_s,
        }
        super().__init__(*args, control=control, **kwargs)
