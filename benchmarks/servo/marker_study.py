"""How wrong is a marker reading? OpenCV's ArUco detector on markers bottlegym renders (§3.1).

The paper's robot knows where the bottle and the crate are from AR markers read by its head
camera (ALVAR on the bottle for Pick-Up, ArUco on the crate for Peg-in-Hole, the crate's image
equalised with CLAHE), and simulates that knowledge as a normal error of fixed σ (§3.3). This
study measures the error as it arises instead:

1. Render a marker with the project's CPU renderer (``bottlegym._bottlegym.render_marker``,
   supersampled, so edges are grey where pixels straddle them) from the head camera
   (``head_camera()``: 640 × 480, f ≈ 583 px, EST), blur it a little and add sensor noise (both
   EST), detect it with ``cv2.aruco.ArucoDetector`` (sub-pixel corners) and solve its pose with
   ``cv2.solvePnP(SOLVEPNP_IPPE_SQUARE)``; compare with the truth, over distances 0.5-1.3 m and
   viewing angles 0-60°.
2. Fit the fast model the episodes can afford (``bottlegym_env::marker::MarkerReading``): each
   corner moved ``shrink_px`` towards the square's centre and off by a normal ``sigma_px``, the
   pose solved again. Both numbers are CAL, fitted on the training poses' corners alone.
3. Validate it on held-out poses (another seed): the model's pose errors against the
   detector's, per distance band, and the detector's pose flips (the planar ambiguity), which the
   model does not make.
4. Set the detector's spread beside the paper's σ (§3.3).

    python3 benchmarks/servo/marker_study.py --out benchmarks/results/servo

``--quick`` runs a few dozen poses (the test of this script). ``OUT/results.json`` holds every
figure and ``OUT/README.md`` the tables with the command that made them.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from bottlegym import _bottlegym as native


@dataclass(frozen=True)
class MarkerSpec:
    """One of the paper's markers as the study models it."""

    name: str
    #: OpenCV's dictionary: ArUco's own for the crate (the paper's ArUco ROS tracker); for the
    #: bottle's ALVAR marker, whose dictionary OpenCV does not read, a 5 × 5-bit ArUco one of
    #: the same layout (a 5 × 5 data field in a one-cell black border).
    dictionary: int
    marker_id: int
    #: The printed side, m (EST: the paper gives none; a crate's side wall takes 10 cm, a
    #: bottle's neck-high label about 4 cm of flat face).
    side_m: float
    #: CLAHE before detection: the paper's fix for the ArUco tracker under daylight (§3.1, SRC).
    clahe: bool
    #: What the paper simulates for this frame (§3.3, SRC): position σ (m), rotation σ (deg).
    paper_sigma: tuple[float, float]


MARKERS = (
    MarkerSpec("crate", cv2.aruco.DICT_ARUCO_ORIGINAL, 7, 0.10, True, (0.0035, 3.0)),
    MarkerSpec("bottle", cv2.aruco.DICT_5X5_50, 7, 0.04, False, (0.001, 0.5)),
)

#: Image formation (EST): supersampling 4 × 4 per pixel; a Gaussian blur of 0.7 px (lens and
#: demosaicing of a consumer RGB-D sensor's colour camera); sensor noise of 2 grey levels.
SUPERSAMPLE = 4
BLUR_PX = 0.7
NOISE_GREY = 2.0
#: The poses: distance from the camera (m), viewing angle (deg), and the marker's centre within
#: the middle 60 % of the image, the spread of a head camera looking at a table.
DISTANCE_M = (0.5, 1.3)
VIEW_DEG = (0.0, 60.0)
BANDS_M = ((0.5, 0.77), (0.77, 1.03), (1.03, 1.3))
#: A reading whose rotation is this far off has flipped to the other pose of the planar
#: ambiguity rather than scattered around the right one.
FLIP_DEG = 10.0
#: The validation's tolerance: the model's median position error within this factor of the
#: detector's in every distance band.
TOLERANCE = 1.5


def camera_matrix(camera: tuple[int, int, float]) -> np.ndarray:
    """OpenCV's K for the renderer's camera: OpenCV puts pixel centres on integers, the renderer
    on half-integers, so the principal point is the image centre minus half a pixel."""
    w, h, f = camera
    return np.array([[f, 0.0, w / 2 - 0.5], [0.0, f, h / 2 - 0.5], [0.0, 0.0, 1.0]])


def object_corners(side_m: float) -> np.ndarray:
    """The marker's corners in its frame, OpenCV's order (= ``bottlegym_env::marker::marker_corners``)."""
    h = side_m / 2
    return np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])


def sample_poses(rng: np.random.Generator, n: int, camera: tuple[int, int, float]) -> list[np.ndarray]:
    """``n`` poses ``[x, y, z, rx, ry, rz]`` of a marker facing the camera, ``VIEW_DEG`` off its axis."""
    w, h, f = camera
    facing = cv2.Rodrigues(np.array([np.pi, 0.0, 0.0]))[0]
    poses = []
    for _ in range(n):
        z = rng.uniform(*DISTANCE_M)
        tilt = np.radians(rng.uniform(*VIEW_DEG))
        axis = rng.uniform(0, 2 * np.pi)
        spin = rng.uniform(0, 2 * np.pi)
        r = (
            facing
            @ cv2.Rodrigues(tilt * np.array([np.cos(axis), np.sin(axis), 0.0]))[0]
            @ cv2.Rodrigues(np.array([0.0, 0.0, spin]))[0]
        )
        x = rng.uniform(-0.3, 0.3) * z * w / 2 / f
        y = rng.uniform(-0.3, 0.3) * z * h / 2 / f
        poses.append(np.array([x, y, z, *cv2.Rodrigues(r)[0].ravel()]))
    return poses


def rotation_error_deg(a: np.ndarray, b: np.ndarray) -> float:
    """The angle between two rotation vectors' rotations, degrees."""
    ra, rb = cv2.Rodrigues(a)[0], cv2.Rodrigues(b)[0]
    return float(np.degrees(np.arccos(np.clip((np.trace(ra.T @ rb) - 1) / 2, -1.0, 1.0))))


class Detector:
    """One marker's rendering and detection, as the robot's tracker would see it."""

    def __init__(self, spec: MarkerSpec, camera: tuple[int, int, float]) -> None:
        self.spec = spec
        self.camera = camera
        dictionary = cv2.aruco.getPredefinedDictionary(spec.dictionary)
        self.white = dictionary.generateImageMarker(spec.marker_id, dictionary.markerSize + 2) > 127
        params = cv2.aruco.DetectorParameters()
        params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        self.detector = cv2.aruco.ArucoDetector(dictionary, params)
        self.clahe = cv2.createCLAHE(clipLimit=2.0, tileGridSize=(8, 8)) if spec.clahe else None
        self.k = camera_matrix(camera)
        self.obj = object_corners(spec.side_m)

    def image(self, pose: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """The camera's grey image of the marker at ``pose``."""
        grey = native.render_marker(self.white, self.spec.side_m, pose, self.camera, SUPERSAMPLE).astype(np.float64)
        grey = cv2.GaussianBlur(grey, (0, 0), BLUR_PX)
        return np.clip(grey + rng.normal(0.0, NOISE_GREY, grey.shape), 0, 255).astype(np.uint8)

    def true_corners(self, pose: np.ndarray) -> np.ndarray:
        """Where the corners truly project, OpenCV's pixel convention, ``(4, 2)``."""
        c, _ = cv2.projectPoints(self.obj, pose[3:], pose[:3], self.k, None)
        return c.reshape(4, 2)

    def read(self, pose: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray] | None:
        """The detected corners ``(4, 2)`` and the solved pose, or ``None`` when not detected."""
        image = self.image(pose, rng)
        if self.clahe is not None:
            image = self.clahe.apply(image)
        corners, ids, _ = self.detector.detectMarkers(image)
        if ids is None or len(ids) == 0 or self.spec.marker_id not in ids.ravel():
            return None
        c = corners[list(ids.ravel()).index(self.spec.marker_id)].reshape(4, 2).astype(np.float64)
        ok, rvec, tvec = cv2.solvePnP(self.obj, c, self.k, None, flags=cv2.SOLVEPNP_IPPE_SQUARE)
        if not ok:
            return None
        return c, np.concatenate([tvec.ravel(), rvec.ravel()])


def inward(true: np.ndarray) -> np.ndarray:
    """Each corner's unit vector towards the square's centre in the image, ``(4, 2)``."""
    d = true.mean(axis=0) - true
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def fit(detector: Detector, poses: list[np.ndarray], rng: np.random.Generator) -> dict[str, Any]:
    """The model's ``shrink_px`` (mean inward corner error) and ``sigma_px`` (RMS of the rest, per
    image axis), from the detected corners of ``poses`` alone."""
    errors, directions, missed = [], [], 0
    for pose in poses:
        got = detector.read(pose, rng)
        if got is None:
            missed += 1
            continue
        true = detector.true_corners(pose)
        errors.append(got[0] - true)
        directions.append(inward(true))
    e, d = np.concatenate(errors), np.concatenate(directions)
    shrink = float(np.mean((e * d).sum(axis=1)))
    rest = e - shrink * d
    return {
        "shrink_px": shrink,
        "sigma_px": float(np.sqrt(np.mean(rest**2))),
        "poses": len(poses),
        "missed": missed,
    }


def pose_errors(truth: np.ndarray, seen: np.ndarray) -> dict[str, float]:
    """Position error norm and depth error (m) and rotation error (deg) of one reading."""
    return {
        "position_m": float(np.linalg.norm(seen[:3] - truth[:3])),
        "depth_m": float(seen[2] - truth[2]),
        "xy_m": float(np.linalg.norm(seen[:2] - truth[:2])),
        "rotation_deg": rotation_error_deg(truth[3:], seen[3:]),
    }


def validate(detector: Detector, model: dict[str, Any], poses: list[np.ndarray], seed: int) -> dict[str, Any]:
    """The detector's and the model's errors on held-out ``poses``, one reading each, per band."""
    rng = np.random.default_rng(seed)
    rows = []
    for i, pose in enumerate(poses):
        got = detector.read(pose, rng)
        drawn = native.marker_readings(
            pose, detector.spec.side_m, model["sigma_px"], detector.camera, 1, seed + i, model["shrink_px"]
        )[0]
        rows.append({"z": float(pose[2]), "detector": None if got is None else pose_errors(pose, got[1]),
                     "model": pose_errors(pose, drawn)})
    bands = []
    for lo, hi in BANDS_M:
        band = [r for r in rows if lo <= r["z"] < hi or (hi == BANDS_M[-1][1] and r["z"] == hi)]
        seen = [r for r in band if r["detector"] is not None]
        det = [r["detector"] for r in seen]
        mod = [r["model"] for r in band]
        flips = [d for d in det if d["rotation_deg"] > FLIP_DEG]
        kept = [d for d in det if d["rotation_deg"] <= FLIP_DEG]

        def med(xs: list[dict[str, float]], key: str) -> float:
            return float(np.median([x[key] for x in xs])) if xs else float("nan")

        entry = {
            "band_m": [lo, hi],
            "poses": len(band),
            "detected": len(seen),
            "flips": len(flips),
            "detector_position_mm": 1e3 * med(det, "position_m"),
            "model_position_mm": 1e3 * med(mod, "position_m"),
            "detector_depth_bias_mm": 1e3 * float(np.mean([d["depth_m"] for d in det])) if det else float("nan"),
            "model_depth_bias_mm": 1e3 * float(np.mean([m["depth_m"] for m in mod])) if mod else float("nan"),
            "detector_rotation_deg": med(kept, "rotation_deg"),
            "model_rotation_deg": med(mod, "rotation_deg"),
        }
        entry["position_ratio"] = entry["model_position_mm"] / entry["detector_position_mm"]
        entry["within_tolerance"] = bool(1 / TOLERANCE <= entry["position_ratio"] <= TOLERANCE)
        bands.append(entry)
    det_all = [r["detector"] for r in rows if r["detector"] is not None]
    kept = [d for d in det_all if d["rotation_deg"] <= FLIP_DEG]
    return {
        "bands": bands,
        "detected": len(det_all),
        "poses": len(rows),
        "flip_rate": (len(det_all) - len(kept)) / max(1, len(det_all)),
        # The detector's spread in the convention of the paper's σ (§3.3; `NoiseModel::Paper`:
        # one random axis by N(0, σ), a rotation about one random axis by N(0, σ_rot)), whose
        # error's RMS length is σ and RMS angle σ_rot: the RMS of the position error's length (m)
        # and of the rotation angle (deg), flips excluded.
        "detector_rms_m": float(np.sqrt(np.mean([d["position_m"] ** 2 for d in kept]))) if kept else float("nan"),
        "detector_rms_deg": float(np.sqrt(np.mean([d["rotation_deg"] ** 2 for d in kept]))) if kept else float("nan"),
        "detector_depth_bias_m": float(np.mean([d["depth_m"] for d in kept])) if kept else float("nan"),
        "all_within_tolerance": all(b["within_tolerance"] for b in bands),
    }


def markdown(results: dict[str, Any], command: str) -> str:
    """The README of the results."""
    lines = [
        "# The marker perception study (issue #33, §3.1)",
        "",
        "Made by `benchmarks/servo/marker_study.py`:",
        "",
        f"    {command}",
        "",
        f"{results['train_poses']} training and {results['heldout_poses']} held-out poses per marker, "
        f"{DISTANCE_M[0]}-{DISTANCE_M[1]} m from the head camera, {VIEW_DEG[0]:.0f}-{VIEW_DEG[1]:.0f}° off its axis; "
        f"images {SUPERSAMPLE}×{SUPERSAMPLE} supersampled, blur {BLUR_PX} px, noise {NOISE_GREY} grey levels (EST). "
        f"Wall time {results['seconds']:.0f} s.",
        "",
        "## The fitted model (CAL, on the training poses' corners)",
        "",
        "| marker | side | shrink_px | sigma_px | missed |",
        "|---|---|---|---|---|",
    ]
    for m in results["markers"]:
        f = m["fit"]
        lines.append(f"| {m['name']} | {m['side_m'] * 100:.0f} cm | {f['shrink_px']:.3f} | {f['sigma_px']:.3f} | {f['missed']} of {f['poses']} |")
    lines += [
        "",
        f"## Held-out poses: model against detector (tolerance: median position error within ×{TOLERANCE})",
        "",
        "| marker | band (m) | detected | flips | position mm (det / model) | depth bias mm (det / model) | rotation ° (det / model) | within |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for m in results["markers"]:
        for b in m["validation"]["bands"]:
            lines.append(
                f"| {m['name']} | {b['band_m'][0]}-{b['band_m'][1]} | {b['detected']} of {b['poses']} | {b['flips']} | "
                f"{b['detector_position_mm']:.2f} / {b['model_position_mm']:.2f} | "
                f"{b['detector_depth_bias_mm']:+.2f} / {b['model_depth_bias_mm']:+.2f} | "
                f"{b['detector_rotation_deg']:.2f} / {b['model_rotation_deg']:.2f} | {'yes' if b['within_tolerance'] else 'no'} |"
            )
    lines += [
        "",
        "## Against the paper's σ (§3.3)",
        "",
        "| marker | detector RMS position error (mm) | of it, mean depth bias (mm) | paper σ position (mm) | detector RMS angle (°) | paper σ rotation (°) | flip rate |",
        "|---|---|---|---|---|---|---|",
    ]
    for m in results["markers"]:
        v = m["validation"]
        lines.append(
            f"| {m['name']} | {1e3 * v['detector_rms_m']:.2f} | {1e3 * v['detector_depth_bias_m']:+.2f} | "
            f"{1e3 * m['paper_sigma'][0]:.1f} | {v['detector_rms_deg']:.2f} | {m['paper_sigma'][1]:.1f} | {v['flip_rate']:.3f} |"
        )
    lines += [
        "",
        "Both sides in one convention: the paper's model draws N(0, σ) along one random axis and a",
        "rotation of N(0, σ_rot) about one random axis, so its error's RMS length is σ and its RMS angle",
        "σ_rot; the detector's columns are the RMS length of the held-out readings' position error and",
        "the RMS of their rotation angle (flips excluded). The position medians of the table above",
        "include the flipped readings. A flip is a reading more than "
        f"{FLIP_DEG:.0f}° off: the other pose of the planar ambiguity, which `SOLVEPNP_IPPE_SQUARE` picks",
        "when the two reproject alike (a marker seen nearly head-on); the fast model starts at the truth and",
        "never flips.",
        "",
    ]
    return "\n".join(lines)


def run(train: int, heldout: int, seed: int) -> dict[str, Any]:
    camera = tuple(native.head_camera())
    start = time.perf_counter()
    out: dict[str, Any] = {"camera": list(camera), "seed": seed, "train_poses": train, "heldout_poses": heldout}
    markers = []
    for spec in MARKERS:
        detector = Detector(spec, camera)  # type: ignore[arg-type]
        model = fit(detector, sample_poses(np.random.default_rng([seed, 0]), train, camera), np.random.default_rng([seed, 1]))  # type: ignore[arg-type]
        held = sample_poses(np.random.default_rng([seed, 2]), heldout, camera)  # type: ignore[arg-type]
        markers.append({
            "name": spec.name,
            "side_m": spec.side_m,
            "paper_sigma": list(spec.paper_sigma),
            "fit": model,
            "validation": validate(detector, model, held, 1_000_000 + seed),
        })
    out["markers"] = markers
    out["seconds"] = time.perf_counter() - start
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="folder for results.json and README.md")
    parser.add_argument("--train", type=int, default=400, help="training poses per marker")
    parser.add_argument("--heldout", type=int, default=300, help="held-out poses per marker")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--quick", action="store_true", help="30 and 30 poses: seconds")
    args = parser.parse_args(argv)
    if args.quick:
        args.train, args.heldout = 30, 30
    results = run(args.train, args.heldout, args.seed)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    command = "python3 benchmarks/servo/marker_study.py " + " ".join(argv if argv is not None else sys.argv[1:])
    (args.out / "README.md").write_text(markdown(results, command))
    print(markdown(results, command))
    return 0


if __name__ == "__main__":
    sys.exit(main())
