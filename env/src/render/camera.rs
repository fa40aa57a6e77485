//! A pinhole or orthographic camera: where it stands and how it projects.

use nalgebra::{Matrix3, Point3, Rotation3};

use super::ViewTarget;
use super::config::{CameraKind, RenderConfig};
use crate::episode::{BodyRole, Snapshot};
use crate::math::{Iso, Vec3};

#[derive(Debug, Clone, Copy, PartialEq)]
enum Projection {
    /// Focal length in pixels.
    Perspective(f64),
    /// Pixels per metre.
    Orthographic(f64),
}

/// A camera of a [`RenderConfig`] at one moment. Its frame is the computer-vision one: x to the
/// image's right, y down, z forward along the line of sight; depth is the z of that frame (the
/// distance along the optical axis, as depth cameras report it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    eye: Vec3,
    /// World to camera.
    rotation: Rotation3<f64>,
    projection: Projection,
    width: u32,
    height: u32,
    near_m: f64,
    far_m: f64,
}

impl Camera {
    /// A camera at `eye` looking at `target` with `up` up in the image.
    fn look_at(eye: Vec3, target: Vec3, up: Vec3, projection: Projection, config: &RenderConfig) -> Self {
        let forward = (target - eye).normalize();
        let right = forward.cross(&up).normalize();
        let down = forward.cross(&right);
        let to_world = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[right, down, forward]));
        Self {
            eye,
            rotation: to_world.inverse(),
            projection,
            width: config.width,
            height: config.height,
            near_m: config.near_m,
            far_m: config.far_m,
        }
    }

    /// A pinhole camera at the origin looking along +z in its own (computer-vision) frame, so
    /// that world and camera frame agree: what [`super::render_marker`] sees poses in.
    pub(crate) fn pinhole(width: u32, height: u32, focal_px: f64) -> Self {
        Self {
            eye: Vec3::zeros(),
            rotation: Rotation3::identity(),
            projection: Projection::Perspective(focal_px),
            width,
            height,
            near_m: 0.01,
            far_m: 100.0,
        }
    }

    fn perspective(config: &RenderConfig, fov_deg: f64) -> Projection {
        Projection::Perspective(f64::from(config.height) / 2.0 / (fov_deg.to_radians() / 2.0).tan())
    }

    /// The camera `config` selects, in the world of `snapshot`.
    pub(crate) fn of(config: &RenderConfig, snapshot: &Snapshot, target: &ViewTarget) -> Self {
        match config.camera {
            CameraKind::Side => {
                let s = &config.side;
                let (az, el) = (s.azimuth_deg.to_radians(), s.elevation_deg.to_radians());
                let dir = Vec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
                let eye = target.focus + s.distance_m * dir;
                Self::look_at(
                    eye,
                    target.focus,
                    Vec3::z(),
                    Self::perspective(config, s.fov_deg),
                    config,
                )
            }
            CameraKind::Wrist => {
                let w = &config.wrist;
                // The fork rides on the hand when there is a compliant one, on the gripper body
                // otherwise.
                let tcp = snapshot
                    .bodies
                    .iter()
                    .find(|b| b.role == BodyRole::Hand)
                    .or_else(|| snapshot.bodies.iter().find(|b| b.role == BodyRole::Gripper))
                    .map_or_else(Iso::identity, |b| b.pose);
                let at = |p: [f64; 3]| (tcp * Point3::from(Vec3::from(p))).coords;
                Self::look_at(
                    at(w.eye_m),
                    at(w.target_m),
                    tcp.rotation * Vec3::from(w.up),
                    Self::perspective(config, w.fov_deg),
                    config,
                )
            }
            CameraKind::Fixed => {
                let f = &config.fixed;
                let projection = if f.orthographic_half_height_m > 0.0 {
                    Projection::Orthographic(f64::from(config.height) / 2.0 / f.orthographic_half_height_m)
                } else {
                    Self::perspective(config, f.fov_deg)
                };
                Self::look_at(f.eye_m.into(), f.target_m.into(), f.up.into(), projection, config)
            }
        }
    }

    /// A world point in the camera frame (x right, y down, z forward), m.
    pub fn to_camera(&self, p: &Vec3) -> Vec3 {
        self.rotation * (p - self.eye)
    }

    /// A camera-frame point's position in the image, pixels from the top-left corner (pixel
    /// `(i, j)` covers `[i, i + 1) × [j, j + 1)`). The point must lie in front of the camera
    /// (`z > 0`) for a perspective projection.
    pub fn project(&self, c: &Vec3) -> (f64, f64) {
        let (cx, cy) = (f64::from(self.width) / 2.0, f64::from(self.height) / 2.0);
        match self.projection {
            Projection::Perspective(f) => (cx + f * c.x / c.z, cy + f * c.y / c.z),
            Projection::Orthographic(s) => (cx + s * c.x, cy + s * c.y),
        }
    }

    /// Whether depth interpolates linearly in the image (orthographic) or as its inverse
    /// (perspective).
    pub(crate) fn is_orthographic(&self) -> bool {
        matches!(self.projection, Projection::Orthographic(_))
    }

    /// The eye, world, m.
    pub fn eye(&self) -> Vec3 {
        self.eye
    }

    /// The unit line of sight, world.
    pub fn forward(&self) -> Vec3 {
        self.rotation.inverse() * Vec3::z()
    }

    /// Nearest depth drawn, m.
    pub fn near_m(&self) -> f64 {
        self.near_m
    }

    /// Farthest depth drawn and the depth of empty pixels, m.
    pub fn far_m(&self) -> f64 {
        self.far_m
    }

    /// Image width and height, pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
}
