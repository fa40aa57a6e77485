"""What the single and vector environments both read from their native environment: the
physical names and ranges behind the normalized spaces, and the configuration in force."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray


class NativeSpaces:
    """The properties shared by ``BottlegymEnv`` and ``BottlegymVectorEnv`` (``_native`` is a
    ``NativeEnv`` or a ``NativeVectorEnv``, which answer alike; ``_preset`` the preset name)."""

    _native: Any
    _preset: str

    @property
    def action_names(self) -> list[str]:
        """The physical parameters behind the action's components, with units (``x_pih_m``)."""
        return self._native.action_names

    @property
    def action_low(self) -> NDArray[np.float64]:
        """The physical value of each component at normalized -1 (SI units)."""
        return self._native.action_low

    @property
    def action_high(self) -> NDArray[np.float64]:
        """The physical value of each component at normalized 1 (SI units)."""
        return self._native.action_high

    @property
    def observation_names(self) -> list[str]:
        """The observation's components, with units."""
        return self._native.observation_names

    @property
    def config_toml(self) -> str:
        """The whole configuration in force, as TOML (defaults included; a vector environment's
        is the same for every sub-environment)."""
        return self._native.config_toml

    @property
    def preset(self) -> str:
        """The preset the configuration is merged over (``"paper"``, ``"robot"`` or ``"v0"``)."""
        return self._preset
