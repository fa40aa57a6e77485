"""Rendering from Python (issue #18): the render modes of every environment, their arrays, the
same frames for the same seed, gymnasium's RecordVideo, and the errors of bad settings."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import bottlegym
from bottlegym import ConfigError
from helpers import CONTROL_IDS
from bottlegym.policies import PaperPrimitive

SMALL = {"width": 64, "height": 48}


def test_every_environment_renders_colour_and_depth(env_id: str) -> None:
    for mode in ("rgb_array", "depth_array"):
        env = gym.make(env_id, render_mode=mode, render_options=SMALL)
        assert mode in env.metadata["render_modes"]
        env.reset(seed=0)
        first = env.render()
        env.step(env.action_space.sample())
        frame = env.render()
        if mode == "rgb_array":
            assert frame.dtype == np.uint8 and frame.shape == (48, 64, 3)
            # Something is drawn over the background.
            assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 3
        else:
            assert frame.dtype == np.float32 and frame.shape == (48, 64)
            # Metres: bodies within a metre or so of the camera, the far plane (10 m) elsewhere.
            assert 0.05 < frame.min() < 2.0 and frame.max() == pytest.approx(10.0)
        assert first.shape == frame.shape
        env.close()


def test_the_render_fps_is_what_the_frames_show() -> None:
    one_step = gym.make(
        "bottlegym/PegInHole-v1",
        render_mode="rgb_array_list",
        render_options={"fps": 25},
    )
    # 240 Hz physics: every 10th step, 24 frames a second.
    assert one_step.metadata["render_fps"] == pytest.approx(24.0)
    control = gym.make("bottlegym/PegInHoleControl-v0", render_mode="rgb_array")
    assert control.metadata["render_fps"] == pytest.approx(20.0)


def test_a_one_step_episode_renders_all_its_frames_in_the_list_mode() -> None:
    env = gym.make(
        "bottlegym/PegInHole-v1", render_mode="rgb_array_list", render_options=SMALL
    )
    env.reset(seed=1)
    waiting = env.render()
    assert len(waiting) == 1, "after a reset: the scene waiting for the action"
    _, _, _, _, info = env.step(env.unwrapped.to_normalized([0.0035, math.radians(5)]))
    frames = env.render()
    # One frame at the start and one every 8 physics steps (30 per simulated second).
    assert len(frames) == 1 + info["physics_steps"] // 8
    assert not np.array_equal(frames[0], frames[-1])


def test_a_control_environment_in_a_list_mode_keeps_a_frame_per_step() -> None:
    env = gym.make(CONTROL_IDS[0], render_mode="depth_array_list", render_options=SMALL)
    env.reset(seed=0)
    for _ in range(3):
        env.step(np.zeros(6, np.float32))
    frames = env.render()
    assert len(frames) == 4 and all(f.shape == (48, 64) for f in frames)
    assert env.render() == [], "the list is handed over once"


def test_the_same_seed_renders_the_same_frames() -> None:
    def frames(seed: int) -> list[np.ndarray]:
        env = gym.make(
            "bottlegym/PegInHoleControl-v0",
            render_mode="rgb_array",
            render_options=SMALL,
        )
        obs, _ = env.reset(seed=seed)
        policy = PaperPrimitive(env, [0.0035, math.radians(5)])
        out = [env.render()]
        for _ in range(10):
            obs, *_ = env.step(policy(obs))
            out.append(env.render())
        return out

    a, b, c = frames(5), frames(5), frames(6)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert not all(np.array_equal(x, y) for x, y in zip(a, c, strict=True))


def test_the_wrist_camera_moves_with_the_gripper() -> None:
    env = gym.make(
        CONTROL_IDS[0],
        render_mode="depth_array",
        render_options={**SMALL, "camera": "wrist"},
    )
    env.reset(seed=0)
    before = env.render()
    for _ in range(5):
        env.step(np.array([0, 0, 1, 0, 0, 0], np.float32))  # up, in the TCP frame
    after = env.render()
    # Moving away from the crate: what the wrist sees is farther.
    assert np.median(after[after < 10]) > np.median(before[before < 10])


@pytest.mark.parametrize("env_id", ["bottlegym/PegInHole-v1", CONTROL_IDS[1]])
def test_gymnasiums_checker_passes_with_rendering(env_id: str) -> None:
    env = gym.make(env_id, render_mode="rgb_array", render_options=SMALL)
    check_env(env.unwrapped, skip_render_check=False)


def test_record_video_writes_a_video_of_the_steps(tmp_path: Path) -> None:
    pytest.importorskip("moviepy")
    import imageio_ffmpeg

    env = gym.make(CONTROL_IDS[0], render_mode="rgb_array")
    env = gym.wrappers.RecordVideo(
        env, str(tmp_path), episode_trigger=lambda e: e == 0, disable_logger=True
    )
    obs, _ = env.reset(seed=0)
    steps = 0
    done = False
    while not done:
        obs, _, term, trunc, _ = env.step(np.zeros(6, np.float32))
        steps += 1
        done = term or trunc
    env.close()
    (video,) = tmp_path.glob("*.mp4")
    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(video))
    # The reset's frame and one per step.
    assert frames == steps + 1


@pytest.mark.parametrize(
    ("options", "field"),
    [
        ({"width": 8}, "render.width"),
        ({"fps": 0}, "render.fps"),
        ({"camera": "top"}, "camera"),
        ({"side": {"elevation_deg": 95}}, "render.side.elevation_deg"),
        ({"colour": "red"}, "colour"),
    ],
)
def test_bad_render_options_raise_a_config_error_naming_the_field(
    options: dict, field: str
) -> None:
    with pytest.raises(ConfigError, match=field.replace(".", r"\.")):
        gym.make(
            "bottlegym/PegInHole-v1", render_mode="rgb_array", render_options=options
        )


def test_render_modes_and_options_are_checked() -> None:
    with pytest.raises(ConfigError, match="the render modes are"):
        bottlegym.PegInHoleEnv(render_mode="rgb")
    with pytest.raises(ConfigError, match="without a render_mode"):
        bottlegym.PegInHoleEnv(render_options={"width": 64})
    assert bottlegym.PegInHoleEnv().render() is None


def test_a_vector_env_renders_each_sub_environment_as_the_single_env_does() -> None:
    """Sub-environment i of a vector env reset with seed s is episode s + i of a single env:
    the same frame."""
    actions = np.array([[0.2, -0.4], [-0.5, 0.3], [0.0, 0.9]], np.float32)
    vec = gym.make_vec(
        "bottlegym/PegInHole-v1",
        num_envs=3,
        vectorization_mode="vector_entry_point",
        render_mode="rgb_array",
        render_options=SMALL,
    )
    vec.reset(seed=7)
    vec.step(actions)
    frames = vec.render()
    assert isinstance(frames, tuple) and len(frames) == 3
    for i, frame in enumerate(frames):
        single = gym.make(
            "bottlegym/PegInHole-v1", render_mode="rgb_array", render_options=SMALL
        )
        single.reset(seed=7 + i)
        single.step(actions[i])
        assert np.array_equal(frame, single.render()), f"sub-environment {i}"
    assert not np.array_equal(frames[0], frames[1])
    with pytest.raises(ConfigError, match="the render modes are"):
        gym.make_vec(
            "bottlegym/PegInHole-v1",
            num_envs=2,
            vectorization_mode="vector_entry_point",
            render_mode="rgb_array_list",
        )
