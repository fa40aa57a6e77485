"""The gymnasium environments: thin classes over the Rust environments of ``bottlegym._bottlegym``.

Every environment executes one whole parameterised action per step, so every episode is one step
long. Actions are normalized: each component in ``[-1, 1]`` maps linearly onto the paper's range
of that parameter (``-1`` to the lower bound, ``1`` to the upper one); the physical values that
were executed are in ``info["params"]`` (SI units: metres and radians).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from bottlegym._bottlegym import NativeEnv
from bottlegym._native_spaces import NativeSpaces
from bottlegym._options import (
    ConfigLike,
    PegInHoleFrames,
    PickUpFrames,
    as_action_array,
    check_seed,
    draw_seed,
    option_layers,
)

__all__ = ["BottleDepositEnv", "BottlegymEnv", "PegInHoleEnv", "PickUpEnv"]


#: The render modes of every single environment (``metadata["render_modes"]``).
RENDER_MODES = ("rgb_array", "depth_array", "rgb_array_list", "depth_array_list")


def frame_kind(render_mode: str) -> str:
    """The native frame kind of a render mode: ``"rgb"`` or ``"depth"``."""
    return "rgb" if render_mode.startswith("rgb") else "depth"


class BottlegymEnv(NativeSpaces, gym.Env[NDArray[np.float32], NDArray[np.float32]]):
    """The gymnasium interface shared by every bottlegym environment.

    Subclasses only name their native environment (``native_name``) and document it.

    Args:
        preset: the complete configuration that the overrides merge over: ``"paper"`` (default:
            the paper's simulation), ``"robot"`` (the real robot's trials) or ``"v0"`` (the
            original scene, the ``-v0`` ids).
        config: configuration overrides, a partial nested dict (``{"noise": {"model": "none"}}``)
            or a TOML string, validated by the Rust environment's ``from_toml_str``: unknown
            fields, wrong types and values out of range raise ``ConfigError`` naming the field.
        noise_model: the perception noise model, ``"paper"`` (default), ``"isotropic"``,
            ``"none"``, ``"fixed"`` (the same error in every episode, given by the subclasses'
            ``*_error`` keywords) or ``"servo"`` (the frames as the visual servo's last marker
            readings leave them, §3.1; the info gains ``servo_iterations``,
            ``servo_lost_readings``, ``servo_final_distance_m`` and ``servo_residual_m``; the
            loop's threshold is ``noise={"servo": {"threshold_m": ...}}``, 5 mm by default);
            overrides ``config``.
        noise: noise levels as a partial ``noise`` table, e.g. ``{"hole": {"position_sigma_m":
            0.002, "rotation_sigma_deg": 1.0}}``; overrides ``config``.
        render_mode: ``None`` (default: nothing renders), ``"rgb_array"`` (``render()`` returns
            a ``uint8`` image ``(height, width, 3)``), ``"depth_array"`` (``float32`` metres
            along the optical axis, ``(height, width)``; the far plane, 10 m, where nothing is),
            or ``"rgb_array_list"`` / ``"depth_array_list"`` (a list of them). A one-step
            environment shows its executed episode: the single modes its last frame, the list
            modes every frame at ``render_options["fps"]`` (30 per simulated second); after a
            reset, the scene waiting for the action (the empty crate, the standing bottle). A
            control environment shows its current state, the list modes one frame per step
            since the last ``render()`` or reset. Rendering is on the CPU, headless.
        render_options: the renderer's settings (only the ones to change), e.g. ``{"camera":
            "wrist", "width": 128}``: ``width``, ``height`` (256), ``fps`` (30), ``camera``
            (``"side"``: orbiting the hole or the bottle, ``"wrist"``: on the gripper, or
            ``"fixed"``: in the world, perspective or orthographic), the cameras' tables
            ``side`` (``distance_m``, ``azimuth_deg``, ``elevation_deg``, ``fov_deg``),
            ``wrist`` and ``fixed`` (``eye_m``, ``target_m``, ``up``, ``fov_deg``, and
            ``orthographic_half_height_m`` for ``fixed``), ``near_m``, ``far_m`` and
            ``force_overlay`` (draw the task's contact force as a yellow line and a bar). See
            ``bottlegym_env::render::RenderConfig``.
        frame_errors: the fixed errors by frame, from the subclasses' keywords (``hole_error``,
            ``gripper_error``, ``bottle_error``).
        control: the ``control`` table of the control environments, from their keywords.
        robot: the arm that carries the TCP: ``"none"`` (default: the TCP moves freely along the
            path) or ``"ur5"`` (the paper's UR5 executes it through differential IK; the
            ``[robot]`` table in ``config`` sets its base, tool, speed limits and IK). With the
            arm, a path it cannot follow ends with ``failure_cause == "unreachable"``, and
            ``info`` gains ``arm_unreachable``, ``arm_limiting_joint``, ``arm_unreachable_t_s``,
            ``arm_peak_joint_speed_rad_s`` (6 joints), ``arm_max_residual_m``,
            ``arm_max_residual_rad``, ``arm_first_contact`` (``"link:body"`` of the first link
            to touch the table, crate or bottle, ``""`` for none), ``arm_link_contact_s`` (per
            link, when it first touched one; -1: never) and ``arm_ik_steps``.
        strict_actions: ``False`` (default) clips an action component outside ``[-1, 1]`` to
            the box, as gymnasium's ``ClipAction`` does, and says so in
            ``info["action_clipped"]``: agents that sample outside the box (CleanRL without the
            wrapper, RLlib with ``clip_actions`` off) do not crash mid-training. ``True``
            raises ``InvalidAction`` instead (the earlier behaviour, docs/version-history.md). NaN, infinite
            components and wrong shapes raise either way.

        id_preset: set by the registration of the ``-v0`` ids (``"v0"``): they are the
            original scene, and another ``preset`` is refused (it is a ``-v1`` id's).
    Raises:
        ConfigError: an invalid preset, override, noise setting or render mode.
    """

    metadata: dict[str, Any] = {"render_modes": list(RENDER_MODES), "render_fps": 30}  # noqa: RUF012 (gymnasium's convention)
    #: The environment is stepped live (a control environment): it shows its current state.
    _live: ClassVar[bool] = False

    #: The name of the Rust environment (``bottlegym._bottlegym.env_names()``).
    native_name: ClassVar[str]

    def __init__(
        self,
        *,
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
        self._check_keywords(preset, id_preset, strict_actions, render_mode, render_options, RENDER_MODES)
        self._collected: list[NDArray[Any]] = []
        self._keep_configuration(preset, config, noise_model, noise, frame_errors, control, robot)
        self._native = NativeEnv(self.native_name, self._base_layers, preset, self._clip_actions)
        self._start_render()
        self._native_seeded = False
        self.action_space, self.observation_space = self._single_spaces()

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Starts an episode.

        Args:
            seed: reseeds the environment (``np_random`` and the Rust episode stream). Without it,
                the next episode of the current seed; the first reset of an environment never
                seeded draws its Rust seed from ``np_random``, so unseeded runs differ.
            options: ``config``, ``noise_model`` and ``noise``, as the constructor's keywords,
                applied on top of the constructor's configuration from this episode on, until a
                reset with other options (``options={}`` returns to the constructor's
                configuration). A reset whose options change the configuration rebuilds the
                environment and starts a new seed stream (from ``seed`` or ``np_random``).

        Returns:
            The observation and the reset info (``seed`` of the episode, true and perceived
            poses as ``[x, y, z, rx, ry, rz]`` in m and rad).

        Raises:
            ConfigError: an unknown option, an invalid override or a seed outside
                ``[0, 2**64)``.
        """
        # Checked first: gymnasium's own check raises its generic Error, not our ConfigError,
        # and refuses numpy integers.
        if seed is not None:
            seed = check_seed(seed)
        super().reset(seed=seed)
        layers = option_layers(options)
        if layers is not None and layers != self._option_layers:
            self._native = NativeEnv(
                self.native_name, self._base_layers + layers, self._preset, self._clip_actions
            )
            self._start_render()
            self._option_layers = layers
            self._native_seeded = False
        if seed is not None:
            rust_seed: int | None = seed
        elif not self._native_seeded:
            rust_seed = draw_seed(self.np_random)
        else:
            rust_seed = None
        observation, info = self._native.reset(rust_seed)
        self._native_seeded = True
        self._collected = []
        self._collect()
        return observation, info

    def step(
        self, action: NDArray[np.floating[Any]]
    ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Executes one whole action; the episode ends with it.

        Args:
            action: the normalized action, a float32 or float64 array of shape ``(n,)``, each
                component in ``[-1, 1]`` (lists of numbers are accepted too); one outside is
                clipped to the box unless ``strict_actions``.

        Returns:
            ``(observation, reward, terminated, truncated, info)``; ``info["params"]`` holds
            the physical action executed, ``info["action_clipped"]`` whether it was clipped,
            ``info["success"]`` (and ``info["is_success"]``, the key SB3 reads) the verdict.

        Raises:
            InvalidAction: wrong shape, NaN or infinite component, or (``strict_actions``) a
                component outside ``[-1, 1]``.
            InvalidActionType: not a floating-point array.
            ResetNeeded: no running episode.
        """
        out = self._native.step(as_action_array(action))
        self._collect()
        return out

    def render(self) -> NDArray[Any] | list[NDArray[Any]] | None:
        """The picture of ``render_mode`` (see the class's arguments); ``None`` without one."""
        if self.render_mode is None:
            return None
        kind = frame_kind(self.render_mode)
        if not self.render_mode.endswith("_list"):
            return self._native.render(kind, True)[0]
        if not self._live:
            return self._native.render(kind, False)
        frames, self._collected = self._collected, []
        return frames

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Unpickling: the attributes and the native environment's random stream come back (a
        one-step episode that was running runs again; a control environment needs a reset);
        rendering, which the native copy does not carry, starts again."""
        self.__dict__.update(state)
        self._start_render()

    def _start_render(self) -> None:
        if self.render_mode is not None:
            fps = self._native.enable_render(self._render_options)
            self.metadata = {**type(self).metadata, "render_fps": fps}

    def _collect(self) -> None:
        """A live environment in a list mode keeps a frame of every reset and step."""
        if self._live and self.render_mode is not None and self.render_mode.endswith("_list"):
            self._collected.extend(self._native.render(frame_kind(self.render_mode), True))

    def to_physical(self, action: Any) -> NDArray[np.float64]:
        """The physical action (SI units) that a normalized action maps to."""
        return self._native.to_physical(as_action_array(action))

    def to_normalized(self, physical: Any) -> NDArray[np.float64]:
        """The normalized action of a physical one (SI units, inside the action's ranges)."""
        return self._native.to_normalized(as_action_array(physical))


class PegInHoleEnv(PegInHoleFrames, BottlegymEnv):
    """Peg-in-Hole: insert the bottle held by its neck into a cell of a deposit crate.

    ## Description

    The gripper holds the bottle above the crate, where visual servoing left it. One step
    executes the whole action of the paper's §3.2, planned from the **perceived** hole and
    bottle poses and executed in the **true** world: the bottle's bottom centre starts 0.05 m
    above the hole plane on the hole axis, tilted by Φpih; moves straight down the hole axis
    until it is Xpih above the hole plane; rotates back upright about the bottom centre; and
    moves straight down by a fixed stroke (``motion.insertion_stroke_m``, 25 mm: the robot then
    lets go), so that the bottom centre ends 25 mm − Xpih below the hole plane. The crate is a
    free 2 kg body, so contact pushes it. The physics is rapier3d, in Rust.

    ## Action Space

    ``Box(-1, 1, (2,), float32)``, mapped linearly onto the paper's ranges (§3.3):

    | Num | Action | Physical parameter | Min (at -1) | Max (at 1) |
    |-----|--------|--------------------|-------------|------------|
    | 0 | Xpih: height of the bottom centre above the hole plane after phase 2 | ``x_pih_m`` | -0.03 m | 0.03 m |
    | 1 | Φpih: tilt about the hole's y axis (+ tilts the top towards +x) | ``phi_pih_rad`` | -π/4 rad | π/4 rad |

    ## Observation Space

    ``Box(float32, (6,))``: the perceived hole pose in the gripper's TCP frame at the start of
    the episode (what the robot believes, never the truth). The gripper's start pose varies by
    ±2 cm and ±5° of yaw per episode, so the observation does not give the perception error
    away.

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 0-2 | ``hole_x_m``, ``hole_y_m``, ``hole_z_m`` | -1 | 1 | m |
    | 3-5 | ``hole_rx_rad``, ``hole_ry_rad``, ``hole_rz_rad`` (rotation vector) | -π | π | rad |

    ## Rewards

    1 for a successful insertion, 0 otherwise, minus ``reward.force_penalty · min(F, 150 N) /
    150 N`` with F the largest bottle-crate contact force (the penalty is 0 by default). A
    diverged physics run gives 0.

    ## Success

    In the crate's final hole frame, the bottle's bottom centre is 20-60 mm below the hole plane,
    within 5 mm of the hole axis, and the bottle's axis within ``success.max_tilt_deg`` of the
    hole's.

    ## Starting State

    The perceived hole and bottle-in-gripper frames are drawn from the perception noise of the
    paper's §3.3 (``noise.model = "paper"``: an offset along one random axis, N(0, 3.5 mm) for
    the hole and N(0, 1 mm) for the bottle, and a rotation about one random axis, N(0, 3°) and
    N(0, 0.5°)); ``isotropic`` perturbs all axes, ``none`` is exact, ``fixed`` applies
    ``hole_error`` and ``bottle_error`` in every episode.

    ## Episode End

    Every step terminates the episode. A physics run that diverged truncates it instead
    (``info["diverged"]``).

    ## Info

    ``params`` (the physical action, ``[x_pih_m, phi_pih_rad]``), ``success``, ``max_force_n``
    (capped at 150 N) and ``max_force_uncapped_n``, ``crate_displacement_m``,
    ``crate_rotation_rad``, ``diverged``, ``stopped`` (the protective stop halted the arm),
    ``bottle_depth_m``, ``bottle_lateral_m``, ``bottle_tilt_rad``, ``physics_steps``, the episode's ``seed``, and the poses
    ``true_hole``, ``perceived_hole`` (world frame), ``true_bottle_in_gripper``,
    ``perceived_bottle_in_gripper`` (TCP frame) and ``gripper_start`` (world), each
    ``[x, y, z, rx, ry, rz]`` in m and rad. ``reset`` reports the seed and the poses.

    ## Arguments

    ``config``, ``noise_model``, ``noise``, ``robot`` (``"ur5"``: the UR5 executes the path, and
    ``info`` gains the ``arm_*`` fields; see ``BottlegymEnv``), ``render_mode`` and
    ``render_options`` (``"rgb_array"``: the executed episode's last frame, ``"rgb_array_list"``:
    all its frames, 30 per simulated second; ``"depth_array"``, ``"depth_array_list"`` in
    metres; the side camera over the hole by default); with ``noise_model="fixed"``,
    ``hole_error`` and ``bottle_error``: the error of the perceived hole and bottle-in-gripper
    frames, 6 numbers ``[x, y, z, rx, ry, rz]`` each, an offset in m and a rotation vector in
    degrees in the frame's own axes (perceived = true · error; zero when left out), e.g.

    >>> import gymnasium as gym
    >>> import bottlegym
    >>> env = gym.make("bottlegym/PegInHole-v0", noise_model="none")
    >>> obs, info = env.reset(seed=1)
    >>> obs, reward, terminated, truncated, info = env.step(env.unwrapped.to_normalized([0.0035, 0.0873]))
    >>> bool(terminated), info["params"].round(4).tolist()
    (True, [0.0035, 0.0873])

    ## Version History

    * v1: presets (``preset="paper"`` by default, ``"robot"``).
    * v0: the original scene, reachable as ``preset="v0"`` (``bottlegym/PegInHole-v0``).
    """

    native_name: ClassVar[str] = "PegInHole"


class PickUpEnv(PickUpFrames, BottlegymEnv):
    """Pick-Up: lift a standing deposit bottle by its neck with a neck fork.

    ## Description

    A bottle stands on the table; the gripper is a rigid fork whose slot is wider than the neck
    and narrower than the crown bead. One step executes the whole action of the paper's §3.2,
    planned from the **perceived** bottle pose and executed by a gripper whose true TCP is off by
    its own error: the TCP starts 0.05 m horizontally from the neck axis, Hpu above the neck
    plane; moves by Xpu towards the bottle (the neck enters the slot); rises 0.2 m on a circle
    about the neck while pitching to Φpu; and rises another 0.1 m.

    ## Action Space

    ``Box(-1, 1, (3,), float32)``, mapped linearly onto the paper's ranges (§3.3; configurable
    in ``action_bounds``):

    | Num | Action | Physical parameter | Min (at -1) | Max (at 1) |
    |-----|--------|--------------------|-------------|------------|
    | 0 | Hpu: height of the TCP above the neck plane | ``h_pu_m`` | -0.02 m | 0.02 m |
    | 1 | Xpu: approach along the TCP's x axis (≤ 0: towards the bottle) | ``x_pu_m`` | -0.06 m | 0 m |
    | 2 | Φpu: pitch of the fork (+ tips it down) | ``phi_pu_rad`` | -π/4 rad | π/4 rad |

    ## Observation Space

    ``Box(float32, (6,))``: the perceived bottle pose in the gripper's TCP frame at the start of
    the episode, ``bottle_x_m``, ``bottle_y_m``, ``bottle_z_m`` (m) and a rotation vector
    ``bottle_rx_rad``, ``bottle_ry_rad``, ``bottle_rz_rad`` (rad). The start pose varies per
    episode.

    ## Rewards

    1 when the bottle is in the gripper at the end, else 0; with ``reward.use_grasp_score`` the
    grasp score instead.

    ## Success and grasp score

    Success: the bottle's lowest point ends at least ``outcome.min_lift_m`` above the table. The
    grasp score G in [0, 1] is 0 for a failure, otherwise ``max(0, 1 - d / prong_length) ·
    max(0, 1 - θ / 45°)`` with d the distance of the bottle's axis from the ideal one (against
    the palm) and θ the bottle's tilt in the TCP frame.

    ## Starting State

    The perceived bottle pose and the gripper's own error are drawn from the perception noise
    (``noise.model``: ``paper`` by default, ``isotropic``, ``none`` or ``fixed``; 2 mm on each by
    default).

    ## Episode End

    Every step terminates the episode; a diverged physics run truncates it.

    ## Info

    ``params`` (``[h_pu_m, x_pu_m, phi_pu_rad]``), ``success``, ``grasp_score``,
    ``failure_cause`` (``none``, ``missed``, ``tipped``, ``pushed_away``, ``slipped`` or
    ``diverged``), ``diverged``, ``bottle_lift_m``, ``max_lift_m``, ``bottle_tilt_rad``,
    ``bottle_displacement_m``, ``physics_steps`` (the steps simulated: a failure settled early
    ends there, with its displacement and tilt at that moment), the episode's ``seed``, and the
    poses ``true_bottle``, ``perceived_bottle`` (world), ``gripper_error`` (true TCP in the commanded
    TCP's frame) and ``gripper_start`` (world), each ``[x, y, z, rx, ry, rz]`` in m and rad.

    ## Arguments

    ``config``, ``noise_model``, ``noise``, ``robot`` (``"ur5"``: the UR5 executes the path, and
    ``info`` gains the ``arm_*`` fields; see ``BottlegymEnv``), ``render_mode`` and
    ``render_options`` (as for Peg-in-Hole; the side camera aims at the standing bottle's top;
    with recording on, the whole path is simulated, not stopped once a failure is settled: the
    same outcome); with ``noise_model="fixed"``, ``gripper_error`` (the true TCP in the commanded one's frame) and ``bottle_error`` (the
    perceived bottle frame), 6 numbers ``[x, y, z, rx, ry, rz]`` each, m and degrees in the
    frame's own axes (zero when left out).

    ## Version History

    * v1: presets (``preset="paper"`` by default, ``"robot"``).
    * v0: the original scene, reachable as ``preset="v0"`` (``bottlegym/PickUp-v0``).
    """

    native_name: ClassVar[str] = "PickUp"


class BottleDepositEnv(BottlegymEnv):
    """The bottle deposit: Pick-Up, the carry to the crate and Peg-in-Hole as one two-step episode.

    ## Description

    The paper's behaviour (§3, Fig. 1) rather than its two actions apart. Step 1 executes a whole
    Pick-Up (``PickUpEnv``). If the bottle is in the fork, the arm carries it to the crate: the
    fork turns back to level from the pitch Φpu left it at (1 s, fingers open), the bottle slides
    and settles in the slot under its weight (0.5 s), the fingers close on it where it hangs.
    Step 2 executes a whole Peg-in-Hole (``PegInHoleEnv``) with the bottle **where the carry left
    it** (the physics' result, not a fresh grasp), which the robot perceives through the bottle's
    marker, off by ``peg_in_hole.noise.bottle``.

    ## Action Space

    ``Box(-1, 1, (5,), float32)``: step 1 reads components 0-2, step 2 components 3-4 (the others
    are ignored, but clipped or checked like the rest).

    | Num | Action | Physical parameter | Step | Min (at -1) | Max (at 1) |
    |-----|--------|--------------------|------|-------------|------------|
    | 0 | Hpu | ``h_pu_m`` | 1 | -0.02 m | 0.02 m |
    | 1 | Xpu | ``x_pu_m`` | 1 | -0.06 m | 0 m |
    | 2 | Φpu | ``phi_pu_rad`` | 1 | -π/4 rad | π/4 rad |
    | 3 | Xpih | ``x_pih_m`` | 2 | -0.03 m | 0.03 m |
    | 4 | Φpih | ``phi_pih_rad`` | 2 | -π/4 rad | π/4 rad |

    ## Observation Space

    ``Box(float32, (13,))``: ``stage`` (0 before the Pick-Up, 1 before the insertion), the
    perceived target in the gripper's TCP frame (``target_*``: the standing bottle, then the hole)
    and the perceived bottle in the gripper's TCP frame (``held_*``: zeros, then the carried
    bottle as its marker shows it), each ``[x, y, z]`` m and a rotation vector in rad.

    ## Rewards

    Step 1: ``reward.pick_up_weight`` (default 0) times the Pick-Up's reward; step 2: the
    Peg-in-Hole's reward (1 for an insertion).

    ## Episode End

    Step 1 terminates the episode when the Pick-Up fails or the bottle leaves the fork during the
    carry (``info["carry_dropped"]``, then ``success`` is false and ``failure_cause`` is
    ``"carry_dropped"``); step 2 always does. A diverged physics run truncates it.

    ## Info

    ``stage`` (``"pick_up"`` or ``"peg_in_hole"``), the step's action's own info (as
    ``PickUpEnv``'s or ``PegInHoleEnv``'s), ``deposit_success``; after step 1 also
    ``carry_dropped`` and ``carried_bottle_in_gripper`` (the truth step 2 runs with, which its
    ``true_bottle_in_gripper`` repeats). At the episode's end ``success`` (and ``is_success``) is
    the deposit's.

    ## Arguments

    ``preset`` (``"paper"`` default, ``"robot"``; ``"v0"`` is refused: its Peg-in-Hole has no
    fork), ``config`` with a ``pick_up`` and a ``peg_in_hole`` table (each as its own
    environment's configuration; their scenes must agree but for ``grasp`` and ``compliance``)
    and a ``reward`` table, ``render_mode``, ``render_options`` and ``strict_actions`` as in
    ``BottlegymEnv``. ``noise_model``, ``noise`` and ``robot`` are the one-action environments'
    keywords: here they go in each action's table of ``config``.

    ## Version History

    * v0: the first version.

    >>> import gymnasium as gym
    >>> import bottlegym
    >>> env = gym.make("bottlegym/BottleDeposit-v0")
    >>> obs, info = env.reset(seed=0)
    >>> obs.shape, info["stage"]
    ((13,), 'pick_up')
    """

    native_name: ClassVar[str] = "BottleDeposit"
