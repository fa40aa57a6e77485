//! Square fiducial markers (ArUco, ALVAR) seen by a pinhole camera, and a fast model of the pose
//! error their detection makes (§3.1 of the paper).
//!
//! The robot knows where the bottle and the crate are from AR markers read by its head camera:
//! ArUco for the crate (Peg-in-Hole), ALVAR for the bottle (Pick-Up). A marker's pose comes from
//! its four corners found in the image and a perspective-n-point solution. The error of that pose
//! therefore depends on how far away and how obliquely the marker is seen, not on one fixed σ.
//!
//! This module holds the geometry shared by the renderer (which draws a [`Marker`]'s cells, see
//! [`crate::render::render_marker`]) and by the error model ([`MarkerReading`]): each corner's
//! image position is off by an isotropic normal pixel error, and the pose is solved again from the
//! four perturbed corners ([`solve_pose`], Levenberg-Marquardt on the reprojection error). The pixel σ
//! is what `benchmarks/servo/marker_study.py` measures with OpenCV's ArUco detector on images
//! this crate renders; the study then checks the model against the detector on poses it did not
//! fit on.
//!
//! ```
//! use bottlegym_env::marker::{Intrinsics, MarkerReading, solve_pose};
//! use bottlegym_env::math::{Iso, Vec3};
//!
//! let camera = Intrinsics::HEAD;
//! let truth = Iso::new(Vec3::new(0.05, -0.02, 0.8), Vec3::new(0.3, 0.1, 0.0));
//! // Exact corners give the exact pose back.
//! let corners = camera.corners(&truth, 0.08).unwrap();
//! let solved = solve_pose(&camera, 0.08, &corners, &Iso::new(Vec3::new(0.0, 0.0, 0.7), Vec3::zeros())).unwrap();
//! assert!((solved.translation.vector - truth.translation.vector).norm() < 1e-9);
//! // A reading with 0.3 px of corner noise is off by about a millimetre at 0.8 m.
//! let reading = MarkerReading::new(0.08, 0.3).unwrap();
//! let mut rng = bottlegym_env::rng::episode_rng(7);
//! let seen = reading.read(&camera, &truth, &mut rng).unwrap();
//! assert!((seen.translation.vector - truth.translation.vector).norm() < 0.02);
//! ```

mod pnp;

pub use pnp::solve_pose;

use nalgebra::Point3;
use rand::Rng;
use rand_distr::{Distribution, Normal};

use crate::error::{EnvError, Result, check_positive, check_range, config_error};
use crate::math::{Iso, Vec3};

/// A pinhole camera's intrinsics in the renderer's convention: the principal point at the image's
/// centre, pixel `(i, j)` covering `[i, i + 1) × [j, j + 1)` (OpenCV puts pixel centres on
/// integers, so its principal point is this one minus half a pixel), x right, y down, z forward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Focal length, pixels (square pixels).
    pub focal_px: f64,
}

impl Intrinsics {
    /// The Care-O-Bot's head camera as the study models it (EST): the Carmine 1.09's colour
    /// image, 640 × 480 with a 57.5° horizontal field of view as PrimeSense publishes it, so
    /// `f = 320 / tan(28.75°)` ≈ 583 px. The paper names the Carmine and a "high resolution
    /// stereo camera" in the head (§3) without saying which one read the markers, nor their
    /// calibration; the study's pixel σ is measured at this resolution.
    pub const HEAD: Intrinsics = Intrinsics {
        width: 640,
        height: 480,
        focal_px: 582.6,
    };

    /// The principal point, pixels from the top-left corner (the renderer's convention).
    pub fn principal_point(&self) -> (f64, f64) {
        (f64::from(self.width) / 2.0, f64::from(self.height) / 2.0)
    }

    /// Where a camera-frame point appears, pixels; `None` behind the camera or within 1 mm of
    /// its plane.
    pub fn project(&self, c: &Vec3) -> Option<(f64, f64)> {
        (c.z > 1e-3).then(|| {
            let (cx, cy) = self.principal_point();
            (cx + self.focal_px * c.x / c.z, cy + self.focal_px * c.y / c.z)
        })
    }

    /// The image positions of a marker's four outer corners (OpenCV's order, see
    /// [`marker_corners`]) for a marker of side `side_m` at `pose` (marker frame in camera
    /// frame); `None` when one is behind the camera.
    pub fn corners(&self, pose: &Iso, side_m: f64) -> Option<[(f64, f64); 4]> {
        let c = marker_corners(side_m).map(|p| self.project(&(pose * Point3::from(p)).coords));
        Some([c[0]?, c[1]?, c[2]?, c[3]?])
    }

    /// Whether all four corners of the marker at `pose` lie inside the image, `margin_px` from its
    /// border.
    pub fn sees(&self, pose: &Iso, side_m: f64, margin_px: f64) -> bool {
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        self.corners(pose, side_m).is_some_and(|c| {
            c.iter()
                .all(|&(u, v)| u >= margin_px && v >= margin_px && u <= w - margin_px && v <= h - margin_px)
        })
    }
}

/// A marker's four outer corners in its own frame, in OpenCV's ArUco order and frame: top-left,
/// top-right, bottom-right, bottom-left of the printed square, with x to the right, y up and z
/// out of the face (so a marker facing the camera has its z towards it).
pub fn marker_corners(side_m: f64) -> [Vec3; 4] {
    let h = side_m / 2.0;
    [
        Vec3::new(-h, h, 0.0),
        Vec3::new(h, h, 0.0),
        Vec3::new(h, -h, 0.0),
        Vec3::new(-h, -h, 0.0),
    ]
}

/// A printed marker: its cells (the black border included) and its side.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    cells: usize,
    white: Vec<bool>,
    side_m: f64,
}

impl Marker {
    /// A marker of `cells` × `cells` cells, `white` row by row from the top-left (as OpenCV's
    /// `generateImageMarker` draws it, one value per cell), `side_m` across its outer border.
    pub fn new(cells: usize, white: Vec<bool>, side_m: f64) -> Result<Self> {
        if !(3..=64).contains(&cells) {
            return Err(config_error("marker.cells", cells, "must be in [3, 64]"));
        }
        if white.len() != cells * cells {
            return Err(config_error(
                "marker.white",
                format!("{} values", white.len()),
                format!("must hold cells × cells = {} values", cells * cells),
            ));
        }
        check_positive("marker.side_m", side_m, 2.0)?;
        Ok(Self { cells, white, side_m })
    }

    /// Cells per side, the border included.
    pub fn cells(&self) -> usize {
        self.cells
    }

    /// Whether cell (`row`, `col`) is white (rows from the top).
    pub fn is_white(&self, row: usize, col: usize) -> bool {
        self.white[row * self.cells + col]
    }

    /// The side of the printed square, m.
    pub fn side_m(&self) -> f64 {
        self.side_m
    }
}

/// The fast model of one marker reading: each of the four corners moved `shrink_px` towards the
/// square's centre in the image and off by an isotropic normal pixel error of `sigma_px`, the
/// pose solved again from them.
///
/// The shrink is what OpenCV's ArUco detector does on rendered markers (the study measures
/// 0.15-0.35 px): its corners sit inside the printed square, so a reading sees the marker a
/// little smaller, hence farther, than it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarkerReading {
    side_m: f64,
    sigma_px: f64,
    shrink_px: f64,
}

impl MarkerReading {
    /// A reading of a marker of side `side_m` with corner error `sigma_px` (≥ 0; 0 is exact) and
    /// no shrink.
    pub fn new(side_m: f64, sigma_px: f64) -> Result<Self> {
        check_positive("marker.side_m", side_m, 2.0)?;
        check_range("marker.sigma_px", sigma_px, 0.0, 20.0)?;
        Ok(Self {
            side_m,
            sigma_px,
            shrink_px: 0.0,
        })
    }

    /// The same reading with its corners moved `shrink_px` towards the centre (negative: away).
    pub fn with_shrink(self, shrink_px: f64) -> Result<Self> {
        check_range("marker.shrink_px", shrink_px, -5.0, 5.0)?;
        Ok(Self { shrink_px, ..self })
    }

    /// The printed side, m.
    pub fn side_m(&self) -> f64 {
        self.side_m
    }

    /// The pose the model reads for a marker truly at `truth` (marker in camera frame); an error
    /// when a corner falls behind the camera or the solution does not converge.
    pub fn read(&self, camera: &Intrinsics, truth: &Iso, rng: &mut impl Rng) -> Result<Iso> {
        let corners = camera.corners(truth, self.side_m).ok_or_else(|| behind(truth))?;
        let noise = Normal::new(0.0, self.sigma_px)
            .map_err(|e| config_error("marker.sigma_px", self.sigma_px, e.to_string()))?;
        let (cu, cv) = corners
            .iter()
            .fold((0.0, 0.0), |(a, b), (u, v)| (a + u / 4.0, b + v / 4.0));
        let seen = corners.map(|(u, v)| {
            let r = ((cu - u).powi(2) + (cv - v).powi(2)).sqrt().max(1e-12);
            let k = self.shrink_px / r;
            (
                u + k * (cu - u) + noise.sample(rng),
                v + k * (cv - v) + noise.sample(rng),
            )
        });
        solve_pose(camera, self.side_m, &seen, truth)
    }
}

fn behind(pose: &Iso) -> EnvError {
    config_error(
        "marker.pose",
        format!("{:?}", pose.translation.vector.as_slice()),
        "must put all four corners in front of the camera",
    )
}
