"""What the single and vector environments both read from their native environment: the
physical names and ranges behind the normalized spaces, and the configuration in force."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from bottlegym._bottlegym import ConfigError
from bottlegym._options import ConfigLike, check_id_preset, config_layers


def check_render_mode(render_mode: str | None, modes: Sequence[str]) -> None:
    """Rejects a render mode the environment does not have.

    Raises:
        ConfigError: ``render_mode`` is neither ``None`` nor one of ``modes``.
    """
    if render_mode is not None and render_mode not in modes:
        accepted = ", ".join(repr(m) for m in modes) if modes else "none (metadata['render_modes'] is empty)"
        raise ConfigError(f"render_mode={render_mode!r}: the render modes are None, {accepted}")


class NativeSpaces:
    """The properties shared by ``BottlegymEnv`` and ``BottlegymVectorEnv`` (``_native`` is a
    ``NativeEnv`` or a ``NativeVectorEnv``, which answer alike, their ``spaces`` the action's and
    the observation's ``BoxBounds``; ``_preset`` the preset name)."""

    _native: Any
    _preset: str
    _clip_actions: bool
    render_mode: str | None
    _render_options: Mapping[str, Any] | str | None
    _base_layers: list[Mapping[str, Any] | str]
    _option_layers: list[Mapping[str, Any] | str]

    def _check_keywords(
        self,
        preset: str,
        id_preset: str | None,
        strict_actions: bool,
        render_mode: str | None,
        render_options: Mapping[str, Any] | str | None,
        render_modes: Sequence[str],
    ) -> None:
        """Checks the keywords both kinds of environment take and keeps ``strict_actions`` and
        the render settings.

        Raises:
            ConfigError: a preset the id does not allow, a ``strict_actions`` that is not a bool,
                a render mode the environment does not have, render options without a mode.
        """
        check_id_preset(preset, id_preset)
        check_render_mode(render_mode, render_modes)
        if not isinstance(strict_actions, bool):
            raise ConfigError(f"strict_actions must be a bool, got {strict_actions!r}")
        if render_options is not None and render_mode is None:
            raise ConfigError("render_options without a render_mode: nothing would render")
        self._clip_actions = not strict_actions
        self.render_mode = render_mode
        self._render_options = render_options

    def _keep_configuration(
        self,
        preset: str,
        config: ConfigLike | None,
        noise_model: str | None,
        noise: Mapping[str, Any] | None,
        frame_errors: Mapping[str, Any] | None,
        control: Mapping[str, Any] | None,
        robot: str | None,
    ) -> None:
        """Keeps the constructor's configuration: its layers, which ``reset``'s options are
        added to (none yet), and its preset.

        Raises:
            ConfigError: as ``config_layers``.
        """
        self._base_layers = config_layers(config, noise_model, noise, frame_errors, control, robot)
        self._option_layers = []
        self._preset = preset

    def _single_spaces(self) -> tuple[spaces.Box, spaces.Box]:
        """One environment's normalized action space and its observation space (``float32``)."""
        _, bounds = self._native.spaces
        action = spaces.Box(-1.0, 1.0, shape=(len(self.action_names),), dtype=np.float32)
        observation = spaces.Box(
            bounds.low.astype(np.float32), bounds.high.astype(np.float32), dtype=np.float32
        )
        return action, observation

    @property
    def action_names(self) -> list[str]:
        """The physical parameters behind the action's components, with units (``x_pih_m``)."""
        return self._native.spaces[0].names

    @property
    def action_low(self) -> NDArray[np.float64]:
        """The physical value of each component at normalized -1 (SI units)."""
        return self._native.spaces[0].low

    @property
    def action_high(self) -> NDArray[np.float64]:
        """The physical value of each component at normalized 1 (SI units)."""
        return self._native.spaces[0].high

    @property
    def observation_names(self) -> list[str]:
        """The observation's components, with units."""
        return self._native.spaces[1].names

    @property
    def config_toml(self) -> str:
        """The whole configuration in force, as TOML (defaults included; a vector environment's
        is the same for every sub-environment)."""
        return self._native.config_toml

    @property
    def preset(self) -> str:
        """The preset the configuration is merged over (``"paper"``, ``"robot"`` or ``"v0"``)."""
        return self._preset
