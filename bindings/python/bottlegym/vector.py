"""Native vector environments: N Rust environments stepped on Rust threads with the GIL released.

``gymnasium.make_vec("bottlegym/PegInHole-v1", num_envs=8)`` builds one. The vector environment
is ``bottlegym_env::vector_env::VectorEnv`` (Rust): every call steps all sub-environments in one
native call, autoresetting them as gymnasium's ``SyncVectorEnv`` does in the same mode, and
returns whole numpy arrays; the class here speaks gymnasium's ``VectorEnv`` protocol. A reset
with seed ``s`` seeds sub-environment ``i`` with ``s + i``, as gymnasium's own vector envs do, so
that ``vectorization_mode="vector_entry_point"`` and ``"sync"`` give the same episodes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from bottlegym._bottlegym import ConfigError, NativeVectorEnv
from bottlegym._native_spaces import NativeSpaces
from bottlegym._options import (
    RESET_OPTIONS,
    ConfigLike,
    PegInHoleFrames,
    PickUpFrames,
    as_action_array,
    check_seed,
    draw_seed,
    option_layers,
)
from bottlegym.envs import frame_kind

if TYPE_CHECKING:
    from bottlegym._bottlegym import _VectorStep

#: The render modes of the vector environments (``metadata["render_modes"]``).
VECTOR_RENDER_MODES = ("rgb_array", "depth_array")

__all__ = ["BottleDepositVectorEnv", "BottlegymVectorEnv", "PegInHoleVectorEnv", "PickUpVectorEnv"]


def _autoreset_mode(mode: AutoresetMode | str) -> AutoresetMode:
    try:
        return mode if isinstance(mode, AutoresetMode) else AutoresetMode(mode)
    except ValueError:
        accepted = ", ".join(m.value for m in AutoresetMode)
        raise ConfigError(
            f"autoreset_mode={mode!r}: expected an AutoresetMode or one of {accepted}"
        ) from None


class BottlegymVectorEnv(
    NativeSpaces, VectorEnv[NDArray[np.float32], NDArray[np.float32], NDArray[Any]]
):
    """The native vector environment shared by every bottlegym environment.

    Observations are ``float32`` arrays of shape ``(num_envs, obs_dim)``; actions are
    normalized, ``(num_envs, act_dim)`` in ``[-1, 1]``; rewards, terminations and truncations
    are arrays of shape ``(num_envs,)``; infos use gymnasium's vector layout (``info[key]`` an
    array over the sub-environments, ``info["_" + key]`` the mask of those that report it).

    Args:
        num_envs: the number of sub-environments.
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (default: a sub-environment whose episode
            ended is reset by the next ``step``, which ignores its action and reports reward 0),
            ``SAME_STEP`` (reset within the step that ended it; the last observation and info
            are in ``info["final_obs"]`` and ``info["final_info"]``) or ``DISABLED`` (reset them
            yourself with ``reset(options={"reset_mask": mask})``).
        num_threads: threads to step on; ``None`` or ``0`` uses one per core (rayon's global
            pool; ``0`` as ``threads=0`` in ``bottlegym.agents``).
        preset: the configuration the overrides merge over, as for the single environments.
        config: configuration overrides, as for the single environments.
        noise_model: the perception noise model, as for the single environments.
        noise: the noise levels, as for the single environments.
        render_mode: ``None`` (default), ``"rgb_array"`` or ``"depth_array"``: ``render()``
            returns a tuple of each sub-environment's frame, as for the single environments
            (gymnasium's vector convention).
        render_options: the renderer's settings, as for the single environments.
        frame_errors: the fixed errors by frame, from the subclasses' ``*_error`` keywords (as
            for the single environments).
        control: the ``control`` table of the control environments, from their keywords.
        robot: ``"none"`` or ``"ur5"``, as for ``bottlegym.envs.BottlegymEnv``.
        strict_actions: as for the single environments: ``False`` (default) clips each row to
            the box (``info["action_clipped"]`` per sub-environment), ``True`` raises.

        id_preset: set by the registration of the ``-v0`` ids (``"v0"``): they are the
            original scene, and another ``preset`` is refused (it is a ``-v1`` id's).
    Raises:
        ConfigError: an invalid argument.
    """

    #: The name of the Rust environment (``bottlegym._bottlegym.env_names()``).
    native_name: ClassVar[str]

    def __init__(
        self,
        num_envs: int = 1,
        *,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        num_threads: int | None = None,
        preset: str = "paper",
        config: ConfigLike | None = None,
        noise_model: str | None = None,
        noise: Mapping[str, Any] | None = None,
        render_mode: str | None = None,
        render_options: Mapping[str, Any] | str | None = None,
        frame_errors: Mapping[str, Any] | None = None,
        control: Mapping[str, Any] | None = None,
        robot: str | None = None,
        strict_actions: bool = False,
        id_preset: str | None = None,
    ) -> None:
        self._check_keywords(preset, id_preset, strict_actions, render_mode, render_options, VECTOR_RENDER_MODES)
        if (
            isinstance(num_envs, bool)
            or not isinstance(num_envs, (int, np.integer))
            or num_envs < 1
        ):
            raise ConfigError(f"num_envs must be a positive int, got {num_envs!r}")
        if num_threads is not None and (
            isinstance(num_threads, bool)
            or not isinstance(num_threads, (int, np.integer))
            or num_threads < 0
        ):
            raise ConfigError(
                f"num_threads must be None or an int >= 0 (0: one per core), got {num_threads!r}"
            )
        self.autoreset_mode = _autoreset_mode(autoreset_mode)
        self.metadata = {"render_modes": list(VECTOR_RENDER_MODES), "autoreset_mode": self.autoreset_mode}
        self.num_envs = int(num_envs)
        self._num_threads = None if not num_threads else int(num_threads)
        self._keep_configuration(preset, config, noise_model, noise, frame_errors, control, robot)
        self._native = self._build(self._base_layers)
        self._native_seeded = False
        self.single_action_space, self.single_observation_space = self._single_spaces()
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(
            self.single_observation_space, self.num_envs
        )

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Resets all sub-environments, or those in ``options["reset_mask"]``.

        Args:
            seed: ``None`` continues each sub-environment's seed (the first reset of an
                environment never seeded draws one seed per sub-environment from
                ``np_random``); an int ``s`` reseeds ``np_random`` and sub-environment ``i``
                with ``s + i`` (as gymnasium's vector envs do); a list gives one seed (or
                ``None``) per sub-environment.
            options: ``reset_mask`` (a bool array of shape ``(num_envs,)``: reset only those),
                and ``config``, ``noise_model``, ``noise`` as for the single environments
                (they rebuild every sub-environment, so they cannot be combined with
                ``reset_mask``).

        Returns:
            The observations (``(num_envs, obs_dim)``, those not reset unchanged) and the reset
            infos.

        Raises:
            ConfigError: an unknown option, an invalid override or seed, or a mask of the
                wrong shape.
        """
        reset_mask = None if options is None else options.get("reset_mask")
        layers = option_layers(options, extra=("reset_mask",))
        if reset_mask is not None and not any(key in options for key in RESET_OPTIONS):
            # A mask alone keeps the configuration in force (an empty layer list would mean
            # "back to the constructor's configuration").
            layers = None
        if isinstance(seed, (int, np.integer)):  # bool too: check_seed refuses it
            seed = check_seed(seed)
            super().reset(seed=seed)
        if layers is not None and layers != self._option_layers:
            if reset_mask is not None:
                raise ConfigError(
                    "options config, noise_model and noise rebuild every sub-environment and "
                    "cannot be combined with reset_mask"
                )
            self._native = self._build(self._base_layers + layers)
            self._option_layers = layers
            self._native_seeded = False
        if seed is None and not self._native_seeded:
            # One draw per sub-environment, as gymnasium's sub-environments each draw their own.
            seed = [draw_seed(self.np_random) for _ in range(self.num_envs)]
        native_seed = list(seed) if isinstance(seed, (list, tuple)) else seed
        observations, info = self._native.reset(native_seed, reset_mask)
        if reset_mask is None:
            self._native_seeded = True
        return observations, info

    def step(self, actions: NDArray[np.floating[Any]]) -> _VectorStep:
        """Steps every sub-environment with its row of ``actions``, autoresetting as configured.

        Args:
            actions: normalized actions, float32 or float64 of shape ``(num_envs, act_dim)``,
                every component in ``[-1, 1]``.

        Returns:
            ``(observations, rewards, terminations, truncations, infos)``.

        Raises:
            InvalidAction: wrong shape, NaN, infinite or out-of-range component (the message
                names the sub-environment and component).
            InvalidActionType: not a floating-point array.
            ResetNeeded: a sub-environment has no running episode (``DISABLED`` mode, or no
                ``reset`` yet).
        """
        return self._native.step(as_action_array(actions))

    def render(self) -> tuple[NDArray[Any], ...] | None:
        """Each sub-environment's frame of ``render_mode`` (``None`` without one)."""
        if self.render_mode is None:
            return None
        return tuple(self._native.render(frame_kind(self.render_mode)))

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Unpickling: the attributes and every sub-environment's random stream come back;
        rendering, which the native copy does not carry, starts again."""
        self.__dict__.update(state)
        if self.render_mode is not None:
            self.metadata["render_fps"] = self._native.enable_render(self._render_options)

    def _build(self, layers: list[Mapping[str, Any] | str]) -> NativeVectorEnv:
        native = self._make_native(layers)
        if self.render_mode is not None:
            self.metadata["render_fps"] = native.enable_render(self._render_options)
        return native

    def _make_native(self, layers: list[Mapping[str, Any] | str]) -> NativeVectorEnv:
        return NativeVectorEnv(
            self.native_name,
            self.num_envs,
            layers,
            self._num_threads,
            self._preset,
            self.autoreset_mode.value,
            self._clip_actions,
        )

    @property
    def num_threads(self) -> int:
        """The number of threads the sub-environments are stepped on."""
        return self._native.num_threads


class PegInHoleVectorEnv(PegInHoleFrames, BottlegymVectorEnv):
    """Native vector environment of ``PegInHoleEnv`` (``bottlegym/PegInHole-v0``).

    See ``PegInHoleEnv`` for the task, spaces, reward and info keys, and ``BottlegymVectorEnv``
    for the arguments and the autoreset modes.

    >>> import gymnasium as gym
    >>> import bottlegym
    >>> envs = gym.make_vec("bottlegym/PegInHole-v0", num_envs=4)
    >>> obs, info = envs.reset(seed=0)
    >>> obs.shape, obs.dtype.name
    ((4, 6), 'float32')
    >>> obs, rewards, terminated, truncated, info = envs.step(envs.action_space.sample())
    >>> bool(terminated.all()), info["success"].shape
    (True, (4,))
    """

    native_name: ClassVar[str] = "PegInHole"


class PickUpVectorEnv(PickUpFrames, BottlegymVectorEnv):
    """Native vector environment of ``PickUpEnv`` (``bottlegym/PickUp-v0``).

    See ``PickUpEnv`` for the task, spaces, reward and info keys, and ``BottlegymVectorEnv``
    for the arguments and the autoreset modes.
    """

    native_name: ClassVar[str] = "PickUp"


class BottleDepositVectorEnv(BottlegymVectorEnv):
    """Native vector environment of ``BottleDepositEnv`` (``bottlegym/BottleDeposit-v0``).

    See ``BottleDepositEnv`` for the task, spaces, reward and info keys, and
    ``BottlegymVectorEnv`` for the arguments and the autoreset modes.
    """

    native_name: ClassVar[str] = "BottleDeposit"
