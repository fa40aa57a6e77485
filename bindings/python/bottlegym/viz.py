"""3D logs of episodes for `rerun <https://rerun.io>`_: body meshes and poses, contact points
and forces, and the planned path, step by step, in a ``.rrd`` file.

Needs the optional extra: ``pip install "bottlegym[viz]"`` (the ``rerun-sdk`` package). Open the
file with ``rerun episode.rrd``.

>>> import gymnasium as gym, math
>>> import bottlegym
>>> from bottlegym.viz import log_episode
>>> env = gym.make("bottlegym/PegInHole-v1")
>>> action = env.unwrapped.to_normalized([0.0035, math.radians(5)])
>>> path = log_episode(env, action, "/tmp/pih.rrd", seed=0)  # doctest: +SKIP
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

__all__ = ["ROLE_COLOURS", "log_episode"]

#: The colour of each body role, as the renderer draws it (RGB).
ROLE_COLOURS: dict[str, tuple[int, int, int]] = {
    "table": (160, 135, 105),
    "crate": (205, 55, 45),
    "bottle": (45, 160, 75),
    "gripper": (55, 100, 215),
    "hand": (95, 95, 130),
    "arm": (185, 185, 195),
}
#: Length of a contact's force arrow per newton, m (1 mm/N, as the renderer's overlay).
FORCE_M_PER_N = 0.001

Policy = Callable[[NDArray[Any]], NDArray[Any]]


def _rerun() -> Any:
    try:
        import rerun
    except ImportError as e:  # pragma: no cover - exercised with the extra missing
        raise ImportError(
            'bottlegym.viz needs the rerun-sdk package: pip install "bottlegym[viz]"'
        ) from e
    return rerun


class _Logger:
    def __init__(self, rr: Any, name: str, path: Path) -> None:
        self.rr = rr
        self.rec = rr.RecordingStream(name)
        self.rec.save(str(path))
        self.meshes: dict[int, tuple[NDArray[np.float32], NDArray[np.uint32]]] = {}
        self.logged: set[str] = set()
        self.path: list[list[float]] = []
        self.rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)

    def frames(self, log: dict[str, Any], clock: float | None = None) -> None:
        rr = self.rr
        self.meshes.update(log["meshes"])
        for frame in log["frames"]:
            self.rec.set_time(
                "sim_time", duration=frame["t_s"] if clock is None else clock
            )
            for role, index, key, pose in frame["shapes"]:
                entity = f"world/{role}/{index}"
                if entity not in self.logged:
                    vertices, triangles = self.meshes[key]
                    self.rec.log(
                        entity,
                        rr.Mesh3D(
                            vertex_positions=vertices,
                            triangle_indices=triangles,
                            albedo_factor=ROLE_COLOURS[role],
                        ),
                        static=True,
                    )
                    self.logged.add(entity)
                self.rec.log(
                    entity,
                    rr.Transform3D(
                        translation=pose[:3], quaternion=rr.Quaternion(xyzw=pose[3:])
                    ),
                )
            contacts = frame["contacts"]
            points = np.array([c[2] for c in contacts], dtype=np.float64).reshape(-1, 3)
            forces = np.array(
                [np.asarray(c[3]) * c[4] * FORCE_M_PER_N for c in contacts]
            ).reshape(-1, 3)
            labels = [f"{a}-{b}: {f:.1f} N" for a, b, _, _, f in contacts]
            self.rec.log(
                "world/contacts",
                rr.Points3D(points, radii=0.002, colors=(255, 215, 0), labels=labels),
            )
            self.rec.log(
                "world/contact_forces",
                rr.Arrows3D(origins=points, vectors=forces, colors=(255, 215, 0)),
            )
            if frame["commanded"] is not None:
                self.path.append(frame["commanded"][:3])

    def close(self) -> None:
        if len(self.path) > 1:
            self.rec.log(
                "world/planned_path",
                self.rr.LineStrips3D([self.path], colors=(55, 100, 215)),
                static=True,
            )
        self.rec.flush()
        self.rec.disconnect()


def log_episode(
    env: gym.Env[Any, Any],
    action: NDArray[Any] | Policy,
    path: str | os.PathLike[str],
    *,
    seed: int | None = None,
    fps: float = 30.0,
    name: str = "bottlegym",
) -> Path:
    """Runs one episode of ``env`` and logs it to the rerun file ``path``.

    A one-step environment executes ``action`` (a normalized action) and its whole motion is
    logged at ``fps`` frames per simulated second; a control environment is stepped by
    ``action`` (a policy: observation to normalized action) until the episode ends, one frame a
    step. Each body's shapes are logged once as meshes (``world/<role>/<k>``) and moved by a
    transform per frame; the step's contacts as points and force arrows (``world/contacts``,
    ``world/contact_forces``, 1 mm per newton); the commanded TCP poses as the planned path
    (``world/planned_path``). The timeline ``sim_time`` is the simulated time.

    Args:
        env: a bottlegym environment (or a wrapper of one).
        action: a normalized action (one-step environments) or a policy (control ones).
        path: the ``.rrd`` file to write.
        seed: the episode's seed (``reset(seed=...)``).
        fps: frames per simulated second of a one-step episode, in ``(0, 240]``.
        name: the recording's application id.

    Returns:
        The file written.

    Raises:
        ImportError: the ``rerun-sdk`` package (the ``viz`` extra) is not installed.
        TypeError: ``env`` is not a bottlegym environment, or ``action`` is not a policy for a
            control environment.
    """
    rr = _rerun()
    base = env.unwrapped
    native = getattr(base, "_native", None)
    if native is None:
        raise TypeError(
            f"log_episode needs a bottlegym environment, got {type(base).__name__}"
        )
    out = Path(path)
    logger = _Logger(rr, name, out)
    try:
        if getattr(base, "_live", False):
            if not callable(action):
                raise TypeError(
                    "a control environment is stepped by a policy: pass a callable observation -> action"
                )
            obs, _ = env.reset(seed=seed)
            logger.frames(native.scene_log())
            done = False
            while not done:
                obs, _, terminated, truncated, info = env.step(action(obs))
                logger.frames(native.scene_log(), clock=float(info["elapsed_s"]))
                done = terminated or truncated
        else:
            native.set_frame_rate(fps)
            try:
                env.reset(seed=seed)
                env.step(np.asarray(action))
                logger.frames(native.scene_log())
            finally:
                # Back to what rendering recorded (nothing without a render mode).
                native.set_frame_rate(
                    base.metadata["render_fps"]
                    if base.render_mode is not None
                    else None
                )
    finally:
        logger.close()
    return out
