"""bottlegym.viz: an episode logged to a rerun file holds the bodies' meshes and poses, the
contacts and the planned path, frame by frame; without the extra, a clear ImportError."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from bottlegym.policies import PaperPrimitive


def test_without_rerun_the_error_names_the_extra(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from bottlegym import viz

    monkeypatch.setitem(sys.modules, "rerun", None)
    env = gym.make("bottlegym/PegInHole-v1")
    with pytest.raises(ImportError, match=r"bottlegym\[viz\]"):
        viz.log_episode(env, np.zeros(2, np.float32), tmp_path / "x.rrd")


def entity_rows(path: Path) -> dict[str, int]:
    """Rows logged on the timeline per entity path of a recording, by rerun's own reader; static
    entities count -1."""
    from rerun.chunk import RrdReader

    counts: dict[str, int] = {}
    for chunk in RrdReader(path).stream():
        if chunk.is_static:
            counts.setdefault(chunk.entity_path, -1)
        else:
            counts[chunk.entity_path] = (
                max(counts.get(chunk.entity_path, 0), 0) + chunk.num_rows
            )
    return counts


def test_a_one_step_episode_is_logged_frame_by_frame(tmp_path: Path) -> None:
    pytest.importorskip("rerun")
    from bottlegym.viz import log_episode

    env = gym.make("bottlegym/PegInHole-v1")
    action = env.unwrapped.to_normalized([0.0035, math.radians(5)])
    out = log_episode(env, action, tmp_path / "pih.rrd", seed=3, fps=24)
    assert out.stat().st_size > 10_000
    # The same episode without logging: its length gives the frames.
    env.reset(seed=3)
    steps = env.step(action)[4]["physics_steps"]
    rows = entity_rows(out)
    frames = 1 + steps // 10
    assert rows["/world/bottle/0"] == frames
    assert rows["/world/crate/0"] == frames
    assert rows["/world/contacts"] == frames and rows["/world/contact_forces"] == frames
    assert rows["/world/planned_path"] == -1, "the path: static, drawn once"
    # Logging left the environment as it was: no rendering, no recording.
    assert env.render() is None


def test_a_control_episode_is_logged_step_by_step(tmp_path: Path) -> None:
    pytest.importorskip("rerun")
    from bottlegym.viz import log_episode

    env = gym.make("bottlegym/PegInHoleControl-v0")
    obs, _ = env.reset(seed=0)
    policy = PaperPrimitive(env, [0.0035, math.radians(5)])
    out = log_episode(env, policy, tmp_path / "control.rrd", seed=0)
    # The same episode again, counted.
    steps, done = 0, False
    obs, _ = env.reset(seed=0)
    while not done:
        obs, _, term, trunc, _ = env.step(policy(obs))
        steps += 1
        done = term or trunc
    rows = entity_rows(out)
    assert rows["/world/bottle/0"] == steps + 1
    with pytest.raises(TypeError, match="policy"):
        log_episode(env, np.zeros(6, np.float32), tmp_path / "bad.rrd")
    with pytest.raises(TypeError, match="bottlegym environment"):
        log_episode(gym.make("CartPole-v1"), policy, tmp_path / "bad.rrd")
