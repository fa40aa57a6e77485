"""Makes the site's pictures (docs/assets/): rendered frames of each environment, and the
paper reproduction's figures and the Ray scaling model from benchmarks/results/, each kept
under 150 KB.

    python3 docs/gen_images.py

Needs the installed package (`pip install ./bindings`) and Pillow. The frames come from the
package's own CPU renderer (`render_mode="rgb_array"`), seeded, so a rerun gives the same files.
"""

from __future__ import annotations

import math
from pathlib import Path

import bottlegym  # noqa: F401  (registers the environments)
import gymnasium as gym
import numpy as np
from PIL import Image

REPO = Path(__file__).resolve().parents[1]
ASSETS = REPO / "docs" / "assets"
#: The full-scale reproduction of the default preset, whose figures the reproduction page shows.
FIGURES = REPO / "benchmarks" / "results" / "reproduce_full_paper"
MAX_BYTES = 150_000
SIZE = {"width": 480, "height": 360}


def save(image: Image.Image, path: Path) -> None:
    """Saves ``image`` as a PNG under MAX_BYTES: as it is, else with a 256-colour palette, else
    smaller."""
    path.parent.mkdir(parents=True, exist_ok=True)
    image.save(path, optimize=True)
    if path.stat().st_size > MAX_BYTES:
        image.quantize(256, dither=Image.Dither.NONE).save(path, optimize=True)
    while path.stat().st_size > MAX_BYTES:
        image = image.resize((image.width * 4 // 5, image.height * 4 // 5), Image.Resampling.LANCZOS)
        image.quantize(256, dither=Image.Dither.NONE).save(path, optimize=True)
    print(f"{path.relative_to(REPO)}: {image.width}x{image.height}, {path.stat().st_size} bytes")


def one_step_frames(env_id: str, physical: list[float], picks: int) -> list[np.ndarray]:
    """``picks`` frames spread over the executed episode of ``physical`` (seed 0)."""
    env = gym.make(env_id, render_mode="rgb_array_list", render_options=SIZE)
    env.reset(seed=0)
    env.step(env.unwrapped.to_normalized(physical))
    frames = env.render()
    env.close()
    index = np.linspace(0, len(frames) - 1, picks).round().astype(int)
    return [frames[i] for i in index]


def strip(frames: list[np.ndarray]) -> Image.Image:
    return Image.fromarray(np.concatenate(frames, axis=1))


def deposit_frames() -> list[np.ndarray]:
    """The deposit at both of the paper's optima (seed 0): the pick-up under way, the bottle
    carried to the crate, the insertion's end."""
    env = gym.make("bottlegym/BottleDeposit-v0", render_mode="rgb_array_list", render_options=SIZE)
    env.reset(seed=0)
    action = env.unwrapped.to_normalized([0.0025, -0.0275, math.radians(-7.5), 0.0035, math.radians(5)])
    env.step(action)
    pick_up = env.render()
    env.step(action)
    insertion = env.render()
    env.close()
    return [pick_up[len(pick_up) // 2], insertion[0], insertion[-1]]


def deposit_control_frames() -> list[np.ndarray]:
    """The closed-loop deposit driven by the paper's primitive at the sample-efficiency
    benchmark's reference parameters (seed 1): the bottle lifted, the insertion's first state
    after the carry, the episode's end."""
    from bottlegym.policies import PaperPrimitive

    env = gym.make("bottlegym/BottleDepositControl-v0", render_mode="rgb_array", render_options=SIZE)
    policy = PaperPrimitive(env, [0.0033, -0.0397, 0.0035, -0.0115, 0.5445])
    obs, _ = env.reset(seed=1)
    frames, stages = [], []
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy(obs))
        frames.append(env.render())
        stages.append(info["stage"] if "carry_dropped" not in info else "peg_in_hole")
        done = terminated or truncated
    env.close()
    handover = stages.index("peg_in_hole")
    return [frames[handover - 1], frames[handover], frames[-1]]


def control_frame(env_id: str, camera: str) -> np.ndarray:
    """The first state of a control episode (seed 0) from ``camera``."""
    env = gym.make(env_id, render_mode="rgb_array", render_options={**SIZE, "camera": camera})
    env.reset(seed=0)
    frame = env.render()
    env.close()
    return frame


def main() -> None:
    # The paper's Peg-in-Hole optimum and Pick-Up optimum, the actions README's examples use.
    pih = one_step_frames("bottlegym/PegInHole-v1", [0.0035, math.radians(5)], 3)
    save(strip(pih), ASSETS / "peg_in_hole.png")
    pu = one_step_frames("bottlegym/PickUp-v1", [0.0025, -0.0275, math.radians(-7.5)], 3)
    save(strip(pu), ASSETS / "pick_up.png")
    save(strip(deposit_frames()), ASSETS / "bottle_deposit.png")
    save(strip(deposit_control_frames()), ASSETS / "bottle_deposit_control.png")
    save(
        strip([control_frame("bottlegym/PegInHoleControl-v0", c) for c in ("side", "wrist")]),
        ASSETS / "peg_in_hole_control.png",
    )
    save(
        strip([control_frame("bottlegym/PickUpControl-v0", c) for c in ("side", "wrist")]),
        ASSETS / "pick_up_control.png",
    )
    for png in sorted(FIGURES.glob("fig*.png")):
        save(Image.open(png).convert("RGB"), ASSETS / "figures" / png.name)
    # The Ray page's scaling model (python benchmarks/ray/overhead.py).
    save(Image.open(REPO / "benchmarks/results/ray/scaling.png").convert("RGB"), ASSETS / "ray_scaling.png")


if __name__ == "__main__":
    main()
