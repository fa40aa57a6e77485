"""`bottlegym episode ... --video`: the file decodes, with one frame per recorded step."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest
from PIL import Image

PIH = ["episode", "pih", "--x", "0.0035", "--phi-deg", "5", "--seed", "2", "--json"]


def run(
    cli: Path, *args: str, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(cli), *args], capture_output=True, text=True, env=env, timeout=120
    )


def no_ffmpeg_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "IMAGEIO_FFMPEG_EXE"}
    env["PATH"] = os.pathsep.join(
        p
        for p in env.get("PATH", "").split(os.pathsep)
        if not (Path(p) / "ffmpeg").is_file()
    )
    return env


def test_a_gif_has_a_frame_per_recorded_step(cli: Path, tmp_path: Path) -> None:
    out = tmp_path / "pih.gif"
    done = run(cli, *PIH, "--video", str(out), "--video-fps", "24")
    assert done.returncode == 0, done.stderr
    steps = json.loads(done.stdout)["physics_steps"]
    with Image.open(out) as gif:
        # 24 frames a second at 240 Hz: the start and every 10th step.
        assert gif.n_frames == 1 + steps // 10
        assert gif.size == (256, 256)
    assert f"{1 + steps // 10} frames at 24.0 fps" in done.stderr


def test_an_mp4_is_written_through_ffmpeg_and_decodes(
    cli: Path, tmp_path: Path
) -> None:
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    out = tmp_path / "pu.mp4"
    env = {**os.environ, "IMAGEIO_FFMPEG_EXE": imageio_ffmpeg.get_ffmpeg_exe()}
    done = run(
        cli,
        "episode",
        "pick-up",
        "--h",
        "0.0025",
        "--x",
        "-0.0275",
        "--phi-deg",
        "-7.5",
        "--json",
        "--camera",
        "wrist",
        "--video",
        str(out),
        env=env,
    )
    assert done.returncode == 0, done.stderr
    steps = json.loads(done.stdout)["physics_steps"]
    frames, seconds = imageio_ffmpeg.count_frames_and_secs(str(out))
    assert frames == 1 + steps // 8
    assert seconds == pytest.approx(frames / 30.0, abs=0.05)


def test_without_an_encoder_an_mp4_request_writes_a_gif_beside_it(
    cli: Path, tmp_path: Path
) -> None:
    done = run(cli, *PIH, "--video", str(tmp_path / "pih.mp4"), env=no_ffmpeg_env())
    assert done.returncode == 0, done.stderr
    assert not (tmp_path / "pih.mp4").exists()
    with Image.open(tmp_path / "pih.gif") as gif:
        assert gif.n_frames > 5


def test_a_bad_video_request_fails_before_the_episode(
    cli: Path, tmp_path: Path
) -> None:
    done = run(cli, *PIH, "--video", str(tmp_path / "pih.avi"))
    assert done.returncode != 0
    assert "must be .mp4 or .gif" in done.stderr and done.stdout == ""
    done = run(cli, *PIH, "--video", str(tmp_path / "pih.gif"), "--video-fps", "0")
    assert done.returncode != 0 and "render.fps" in done.stderr
