//! What a [`Renderer`](super::Renderer) draws: resolution, camera, overlay.

use serde::{Deserialize, Serialize};

use crate::error::{EnvError, Result, check_positive, check_range, config_error};

/// The rendering settings. Every field has a default; from TOML or a Python dict, give only the
/// ones to change (`{"camera": "wrist", "width": 128}`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct RenderConfig {
    /// Image width, pixels, in `[16, 4096]`.
    pub width: u32,
    /// Image height, pixels, in `[16, 4096]`.
    pub height: u32,
    /// Frames per simulated second that a one-step episode records, in `(0, 240]` (rounded to a
    /// whole number of physics steps per frame: 30 is every 8th step at 240 Hz).
    pub fps: f64,
    /// Which camera renders.
    pub camera: CameraKind,
    /// The `"side"` camera.
    pub side: OrbitCamera,
    /// The `"wrist"` camera.
    pub wrist: WristCamera,
    /// The `"fixed"` camera.
    pub fixed: FixedCamera,
    /// Nearest distance drawn, m, in `(0, far_m)`.
    pub near_m: f64,
    /// Farthest distance drawn, m; the depth of empty pixels.
    pub far_m: f64,
    /// Draw the task's contact force (see [`ViewTarget::force`](super::ViewTarget)) as a yellow
    /// line from its contact point and a bar along the bottom edge.
    pub force_overlay: bool,
    /// The force line's length per newton, m/N (1 mm/N: the 150 N protective stop is 15 cm).
    pub force_line_m_per_n: f64,
    /// The force that fills the bar, N (200 N: the protective stop is at three quarters).
    pub force_bar_full_n: f64,
}

impl Default for RenderConfig {
    fn default() -> Self {
        Self {
            width: 256,
            height: 256,
            fps: 30.0,
            camera: CameraKind::Side,
            side: OrbitCamera::default(),
            wrist: WristCamera::default(),
            fixed: FixedCamera::default(),
            near_m: 0.01,
            far_m: 10.0,
            force_overlay: false,
            force_line_m_per_n: 0.001,
            force_bar_full_n: 200.0,
        }
    }
}

/// The camera that renders.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CameraKind {
    /// Orbits the task's focus (the true hole, the bottle's neck): [`OrbitCamera`].
    Side,
    /// Rides on the gripper: [`WristCamera`].
    Wrist,
    /// Stands in the world: [`FixedCamera`].
    Fixed,
}

/// A perspective camera on a sphere around the task's focus.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct OrbitCamera {
    /// Distance from the focus, m, in `(0, 10]`.
    pub distance_m: f64,
    /// Direction from the focus in the table plane, degrees from the world's +x towards +y.
    pub azimuth_deg: f64,
    /// Height above the table plane, degrees, in `[-89, 89]`.
    pub elevation_deg: f64,
    /// Vertical field of view, degrees, in `[1, 170]`.
    pub fov_deg: f64,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        // From the crate's -y side and above: the crate's outer walls (0.25 m) stand higher than
        // the dividers (the hole plane), so a lower camera would see the wall, not the cell.
        Self {
            distance_m: 0.8,
            azimuth_deg: -70.0,
            elevation_deg: 45.0,
            fov_deg: 45.0,
        }
    }
}

/// A perspective camera fixed to the gripper, in its TCP frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct WristCamera {
    /// The eye in the TCP frame, m.
    pub eye_m: [f64; 3],
    /// The point looked at, in the TCP frame, m.
    pub target_m: [f64; 3],
    /// The direction that is up in the image, in the TCP frame.
    pub up: [f64; 3],
    /// Vertical field of view, degrees, in `[1, 170]`.
    pub fov_deg: f64,
}

impl Default for WristCamera {
    fn default() -> Self {
        // Behind and above the palm (+x), looking past the prongs (-x) and down along the held
        // bottle.
        Self {
            eye_m: [0.12, 0.0, 0.08],
            target_m: [-0.03, 0.0, -0.10],
            up: [0.0, 0.0, 1.0],
            fov_deg: 70.0,
        }
    }
}

/// A camera fixed in the world; orthographic when `orthographic_half_height_m` is positive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct FixedCamera {
    /// The eye, world, m.
    pub eye_m: [f64; 3],
    /// The point looked at, world, m.
    pub target_m: [f64; 3],
    /// The direction that is up in the image, world.
    pub up: [f64; 3],
    /// Vertical field of view of the perspective projection, degrees, in `[1, 170]`.
    pub fov_deg: f64,
    /// Half the image height in metres for an orthographic projection; 0: perspective.
    pub orthographic_half_height_m: f64,
}

impl Default for FixedCamera {
    fn default() -> Self {
        Self {
            eye_m: [0.0, -0.8, 0.6],
            target_m: [0.0, 0.0, 0.1],
            up: [0.0, 0.0, 1.0],
            fov_deg: 45.0,
            orthographic_half_height_m: 0.0,
        }
    }
}

fn invalid(field: &str, value: impl ToString, expected: &str) -> EnvError {
    config_error(&format!("render.{field}"), value, expected)
}

fn check_in(field: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
    check_range(&format!("render.{field}"), v, lo, hi)
}

fn check_finite(field: &str, v: &[f64; 3]) -> Result<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(invalid(field, format!("{v:?}"), "must be three finite numbers"))
    }
}

fn check_look(field: &str, eye: &[f64; 3], target: &[f64; 3], up: &[f64; 3]) -> Result<()> {
    check_finite(&format!("{field}.eye_m"), eye)?;
    check_finite(&format!("{field}.target_m"), target)?;
    check_finite(&format!("{field}.up"), up)?;
    let d = nalgebra::Vector3::from(*target) - nalgebra::Vector3::from(*eye);
    let u = nalgebra::Vector3::from(*up);
    if d.norm() < 1e-6 {
        return Err(invalid(
            &format!("{field}.target_m"),
            format!("{target:?}"),
            "must differ from eye_m",
        ));
    }
    if d.normalize().cross(&u).norm() < 1e-6 {
        return Err(invalid(
            &format!("{field}.up"),
            format!("{up:?}"),
            "must not be parallel to the line of sight (target_m - eye_m)",
        ));
    }
    Ok(())
}

impl RenderConfig {
    /// Checks every field; the error names the field (`render.width`) and its accepted range.
    pub fn validate(&self) -> Result<()> {
        for (field, v) in [("width", self.width), ("height", self.height)] {
            if !(16..=4096).contains(&v) {
                return Err(invalid(field, v, "must be a whole number in [16, 4096]"));
            }
        }
        check_positive("render.fps", self.fps, 240.0)?;
        check_in("far_m", self.far_m, 0.02, 1000.0)?;
        if !(self.near_m.is_finite() && self.near_m > 0.0 && self.near_m < self.far_m) {
            return Err(invalid("near_m", self.near_m, "must be a finite number in (0, far_m)"));
        }
        check_in("side.distance_m", self.side.distance_m, 1e-3, 10.0)?;
        check_in("side.azimuth_deg", self.side.azimuth_deg, -360.0, 360.0)?;
        check_in("side.elevation_deg", self.side.elevation_deg, -89.0, 89.0)?;
        check_in("side.fov_deg", self.side.fov_deg, 1.0, 170.0)?;
        check_look("wrist", &self.wrist.eye_m, &self.wrist.target_m, &self.wrist.up)?;
        check_in("wrist.fov_deg", self.wrist.fov_deg, 1.0, 170.0)?;
        check_look("fixed", &self.fixed.eye_m, &self.fixed.target_m, &self.fixed.up)?;
        check_in("fixed.fov_deg", self.fixed.fov_deg, 1.0, 170.0)?;
        check_in(
            "fixed.orthographic_half_height_m",
            self.fixed.orthographic_half_height_m,
            0.0,
            100.0,
        )?;
        check_in("force_line_m_per_n", self.force_line_m_per_n, 0.0, 1.0)?;
        if !(self.force_bar_full_n.is_finite() && self.force_bar_full_n > 0.0) {
            return Err(invalid(
                "force_bar_full_n",
                self.force_bar_full_n,
                "must be a finite number > 0",
            ));
        }
        Ok(())
    }

    /// The configuration of a TOML string (only the fields to change), validated.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        crate::error::from_toml_validated(text, Self::validate)
    }
}
