"""Closed-loop control environments: the one-step tasks' scenes, stepped by the policy at 20 Hz.

``bottlegym/PegInHoleControl-v0`` and ``bottlegym/PickUpControl-v0`` are the Rust environments of
``bottlegym_env::control`` (their docs hold every rule): the same scenes, presets (``"paper"`` by
default), perception noise and evaluation as ``PegInHoleEnv`` and ``PickUpEnv``, but each step
moves the TCP by a small delta and the policy sees the world again, with an optional wrist
force/torque reading. ``bottlegym/BottleDepositControl-v0`` runs both, with the carry between
them, as one episode (``bottlegym_env::deposit``). ``bottlegym.policies.PaperPrimitive`` runs
the one-step action as a policy of these environments.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from bottlegym._options import ControlKeywords, PegInHoleFrames, PickUpFrames
from bottlegym.envs import BottlegymEnv
from bottlegym.vector import BottlegymVectorEnv

__all__ = [
    "BottleDepositControlEnv",
    "BottleDepositControlVectorEnv",
    "ControlEnv",
    "PegInHoleControlEnv",
    "PegInHoleControlVectorEnv",
    "PickUpControlEnv",
    "PickUpControlVectorEnv",
]

_CONTROL_DOC = """

    ## The loop

    Every step (``control_hz``, 20 Hz by default; 12 physics steps of 1/240 s) the policy commands
    a change of the TCP's pose; the arm moves the TCP from the old command to the new one over the
    step, linearly in position and by slerp in rotation. When the task's contact force exceeds
    ``control.protective_stop_n`` (150 N) the arm halts and the episode ends as a failure
    (``failure_cause = "stopped"``).

    ## Action Space

    ``Box(-1, 1, (6,), float32)``: ``[dx, dy, dz, rx, ry, rz]`` in the TCP's own frame, scaled
    to ``control.max_step_m`` (2 cm) and ``control.max_step_deg`` (6°) per step: a translation,
    then a rotation vector (``action_names`` has the physical names ``dx_m`` ... ``rz_rad``).

    ## Observation Space

    ``Box(float32)``, names in ``observation_names``:

    | Components | Observation | Unit |
    |------------|-------------|------|
    | 6 per target | the perceived target in the TCP frame, ``[x, y, z]`` then a rotation vector: the episode's perception error (a bias) plus a per-step jitter (``control.jitter``: 0.2 mm, 0.1°) | m, rad |
    | 6 | ``prev_dx`` ... ``prev_rz``: the previous action, normalized | 1 |
    | 1 | ``elapsed_fraction``: simulated time over ``time_limit_s`` | 1 |
    | 6 (``obs_mode="state+ft"``) | ``ft_fx_n`` ... ``ft_tz_nm``: the wrist's force/torque in the TCP frame (what the bottle exerts on the hand), with sensor noise (``control.ft_noise``: 1 N, 0.05 N·m) | N, N·m |

    ## Rewards

    ``reward_mode="sparse"``: 1 on the step that succeeds, else 0. ``"dense"``: per step the
    bounded cost ``-(tanh(d / 1 cm) + 0.5·tanh(θ / 10°) + 0.5·tanh(max(0, F - 20 N) / 20 N))``
    (d, θ: the distance in m and misalignment in rad from the task's goal; F: the step's largest
    contact force), plus 50 on the step that succeeds; a failure that ends the episode costs the
    worst step (2) for every step left, so failing early never pays (``control.dense``).

    ## Episode End

    ``terminated`` with ``info["success"]`` once the success conditions have held for 0.2 s, or
    on a failure nothing can undo (``info["failure_cause"]``: ``stopped``, ``dropped``,
    ``tipped``, ``hit_table``, ``out_of_reach``, and with ``robot="ur5"`` ``unreachable``); ``truncated`` at ``time_limit_s`` (10 s), with
    ``failure_cause`` what the one-step evaluation says of the state, or when the physics
    diverged (``diverged``).

    ## Info

    ``success``, ``failure_cause``, ``state_cause`` (the one-step evaluation of the state now),
    ``max_force_n`` (the step's), ``elapsed_s``, ``control_steps``, ``physics_steps`` and
    ``privileged`` (the truth for asymmetric critics: each target's true pose in the true TCP
    frame, the noiseless wrist reading, the step's largest contact force; names in
    ``privileged_names``). ``reset`` reports the episode's seed and poses, as the one-step
    environment's.

    ## Arguments

    ``obs_mode`` (``"state"`` or ``"state+ft"``), ``reward_mode`` (``"sparse"`` or
    ``"dense"``), ``control_hz``, ``time_limit_s``, and those of ``BottlegymEnv`` (``preset``,
    ``config``: every ``control.*`` field is in the ``control`` table, ``noise_model``,
    ``noise``, ``robot``: with ``"ur5"`` each step's TCP command goes through the UR5's
    differential IK; ``render_mode`` and ``render_options``: the current state, one frame per
    control step, ``metadata["render_fps"]`` the control rate, so ``RecordVideo`` plays in real
    time).

    ## Version History

    * v0: this environment.
    """


class ControlEnv(ControlKeywords, BottlegymEnv):
    """The gymnasium interface of the closed-loop environments (see the subclasses).

    Args:
        obs_mode: ``"state"`` (default) or ``"state+ft"`` (adds the wrist's force/torque).
        reward_mode: ``"sparse"`` (default) or ``"dense"``.
        control_hz: policy steps per simulated second (20; must divide the 240 Hz physics).
        time_limit_s: simulated seconds before ``truncated`` (10).
        **kwargs: as for ``BottlegymEnv``.

    Raises:
        ConfigError: an invalid argument, naming the field and its accepted values.
    """

    _live = True

    @property
    def privileged_names(self) -> list[str]:
        """The names of ``info["privileged"]``'s components."""
        return self._native.privileged_names

    def primitive_actions(self, params: Sequence[float]) -> NDArray[np.float64]:
        """The normalized actions (``(steps, 6)``) with which the paper's primitive, with the
        physical one-step action ``params`` (SI units, e.g. ``[x_pih_m, phi_pih_rad]``), executes
        the current episode; call it right after ``reset``. See
        ``bottlegym.policies.PaperPrimitive``.

        Raises:
            InvalidAction: ``params`` outside the one-step action space.
            ResetNeeded: no fresh episode.
        """
        return self._native.primitive_actions(np.asarray(params, dtype=np.float64))


class PegInHoleControlEnv(PegInHoleFrames, ControlEnv):
    __doc__ = (
        """Peg-in-Hole, closed loop: lower the held bottle into a crate cell by TCP deltas.

    ## Description

    The scene, presets and noise of ``PegInHoleEnv``. The episode starts where the paper's
    primitive starts: the bottle upright in the fingers, its bottom centre 0.05 m above the
    *perceived* hole (±5 mm, ±2° of yaw). The targets in the observation are the perceived hole
    (``hole_*``) and the perceived bottle-in-TCP (``bottle_*``). Success: the one-step
    environment's conditions (the bottom centre 15-65 mm deep, within 5 mm of the axis, tilt
    within 8°), held for 0.2 s, the bottle still in the fingers. The stop watches the crate's
    contact force with the bottle and the fingers. Dense reward: d is the bottom centre's
    distance from the hole axis at 15 mm depth (zero once deeper), θ the bottle's tilt from
    the hole axis. ``dropped``: the bottle moved 3 cm or turned 30° in the hand.

    >>> import gymnasium as gym
    >>> import bottlegym
    >>> env = gym.make("bottlegym/PegInHoleControl-v0", obs_mode="state+ft")
    >>> obs, info = env.reset(seed=0)
    >>> obs.shape
    (25,)
    >>> env.unwrapped.observation_names[-6:]
    ['ft_fx_n', 'ft_fy_n', 'ft_fz_n', 'ft_tx_nm', 'ft_ty_nm', 'ft_tz_nm']
    >>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample() * 0)
    >>> bool(terminated or truncated), info["failure_cause"]
    (False, 'none')
"""
        + _CONTROL_DOC
    )

    native_name: ClassVar[str] = "PegInHoleControl"


class PickUpControlEnv(PickUpFrames, ControlEnv):
    __doc__ = (
        """Pick-Up, closed loop: slide the fork onto the neck and lift the bottle by TCP deltas.

    ## Description

    The scene, presets and noise of ``PickUpEnv`` (the TCP's own error included: the command is
    where the robot *believes* the TCP is). The episode starts where the paper's primitive
    starts: the TCP 0.05 m from the *perceived* neck axis at the neck plane (±5 mm, ±2° of
    yaw). The target in the observation is the perceived bottle (``bottle_*``). Success: the
    bottle's lowest point 0.15 m above the table, held for 0.2 s. The stop watches the fork's
    contact force on the bottle. Failures: ``tipped`` (the bottle lies on the table),
    ``hit_table`` (the fork went below the table top). Dense reward: d is the TCP's distance
    from the grasp (the neck against the palm at the neck plane) plus the lift still missing,
    θ the angle between the TCP's and the bottle's z axes.
"""
        + _CONTROL_DOC
    )

    native_name: ClassVar[str] = "PickUpControl"


class BottleDepositControlEnv(ControlEnv):
    __doc__ = (
        """The bottle deposit, closed loop: Pick-Up, the carry and Peg-in-Hole as one episode of
    TCP deltas.

    ## Description

    The episode starts as ``PickUpControlEnv``'s episode of its seed, step for step. On the step
    the Pick-Up succeeds, the arm carries the bottle to the crate from where this episode's
    physics left it in the fork (as ``BottleDepositEnv`` does: the fork turns back to level, the
    bottle settles in the slot, the fingers close), and ``PegInHoleControlEnv``'s episode starts
    with that bottle, perceived through its marker; the same step returns its first
    observation. A failed Pick-Up, or a bottle dropped on the carry (``info["carry_dropped"]``),
    ends the episode. Each stage has its own clock (``time_limit_s``).

    The observation is each stage's own with ``stage`` (0, then 1) in front: ``target_*`` (the
    perceived bottle, then the perceived hole), ``held_*`` (zeros, then the perceived bottle in
    the TCP frame), and the loop's ``prev_*``, ``elapsed_fraction`` (the stage's) and with
    ``obs_mode="state+ft"`` the wrist reading: ``Box(float32, (20,))`` or ``(26,)``.
    ``info["privileged"]`` is laid out alike. Rewards: the stage's own, the Pick-Up's times
    ``reward.pick_up_weight`` (``config={"reward": {"pick_up_weight": 1.0}}``; default 0); with
    ``reward_mode="dense"`` a Pick-Up that ends the episode (failed, out of time, or the bottle
    dropped on the carry) also costs the insertion's whole time limit at the worst step, so
    failing early never pays (not when the physics diverged: reward 0). The time limit below is
    each stage's: an episode lasts up to twice ``time_limit_s``.

    Info: ``stage`` (the step's), the stage's control info (``success`` is the stage's),
    ``deposit_success``; on the step the Pick-Up succeeds also ``carry_dropped``,
    ``carried_bottle_in_gripper`` and the insertion's perception, and its observation and
    ``privileged`` are the insertion's first state. A bottle dropped on the carry ends the
    episode with ``success`` false and ``failure_cause="carry_dropped"``. At the episode's end
    ``success`` (and ``is_success``) is the deposit's. ``PaperPrimitive(env, params)`` takes the
    deposit's five parameters and plans each stage at its start. Arguments: as
    ``BottleDepositEnv``'s (``config`` with ``pick_up``, ``peg_in_hole``, ``reward`` and
    ``control`` tables) and the loop's.

    >>> import gymnasium as gym
    >>> import bottlegym
    >>> env = gym.make("bottlegym/BottleDepositControl-v0")
    >>> obs, info = env.reset(seed=0)
    >>> obs.shape, float(obs[0])
    ((20,), 0.0)
"""
        + _CONTROL_DOC
    )

    native_name: ClassVar[str] = "BottleDepositControl"


class _ControlVectorEnv(ControlKeywords, BottlegymVectorEnv):
    """The native vector environments of the control environments: ``ControlEnv``'s keywords
    and ``BottlegymVectorEnv``'s."""


class PegInHoleControlVectorEnv(PegInHoleFrames, _ControlVectorEnv):
    """Native vector environment of ``PegInHoleControlEnv`` (``bottlegym/PegInHoleControl-v0``).

    See ``PegInHoleControlEnv`` for the task and ``BottlegymVectorEnv`` for the autoreset modes;
    the keywords are both's.
    """

    native_name: ClassVar[str] = "PegInHoleControl"


class PickUpControlVectorEnv(PickUpFrames, _ControlVectorEnv):
    """Native vector environment of ``PickUpControlEnv`` (``bottlegym/PickUpControl-v0``).

    See ``PickUpControlEnv`` for the task and ``BottlegymVectorEnv`` for the autoreset modes;
    the keywords are both's.
    """

    native_name: ClassVar[str] = "PickUpControl"


class BottleDepositControlVectorEnv(_ControlVectorEnv):
    """Native vector environment of ``BottleDepositControlEnv``
    (``bottlegym/BottleDepositControl-v0``).

    See ``BottleDepositControlEnv`` for the task and ``BottlegymVectorEnv`` for the autoreset
    modes; the keywords are both's.
    """

    native_name: ClassVar[str] = "BottleDepositControl"
