//! Our own math types (nalgebra) and the one place where they meet rapier's (glam).
//!
//! Planning, noise and evaluation work in `f64` nalgebra isometries; rapier 0.36 speaks glam
//! (`Pose`, `DVec3`, `DQuat`). Every conversion between the two goes through the functions of this
//! module, so a precision or convention change has exactly one home.
//!
//! The physics runs in `f64` (crate `rapier3d-f64`): in `f32`, parry 0.31's GJK misjudges the
//! distance between a short, wide hull (the bottle's crown bead or cap) and a plate (a gripper
//! finger or a divider) by up to 6 mm, which would make contacts appear and vanish at random; in
//! `f64` the same queries are exact.

use nalgebra as na;
use rapier3d::math::{Pose, Vector};
use serde::{Deserialize, Serialize};

/// A rigid transform in `f64` (metres, radians).
pub type Iso = na::Isometry3<f64>;
/// A 3-vector in `f64`.
pub type Vec3 = na::Vector3<f64>;
/// A unit quaternion in `f64`.
pub type Rot = na::UnitQuaternion<f64>;

/// Converts our isometry into rapier's pose.
pub fn to_pose(iso: &Iso) -> Pose {
    (*iso).into()
}

/// Converts rapier's pose into our isometry.
pub fn from_pose(pose: &Pose) -> Iso {
    (*pose).into()
}

/// Converts our vector into rapier's.
pub fn to_vector(v: &Vec3) -> Vector {
    (*v).into()
}

/// Converts rapier's vector into ours.
pub fn from_vector(v: Vector) -> Vec3 {
    v.into()
}

/// Converts rapier's 3×3 matrix (an inertia tensor) into ours.
pub fn from_matrix(m: rapier3d::math::Matrix) -> na::Matrix3<f64> {
    na::Matrix3::from_columns(&[from_vector(m.x_axis), from_vector(m.y_axis), from_vector(m.z_axis)])
}

/// The angle (rad, in `[0, π]`) between the z axes of two frames: the tilt of one relative to the
/// other, whatever the rotation about the axis.
pub fn tilt_between(a: &Iso, b: &Iso) -> f64 {
    let za = a.rotation * Vec3::z();
    let zb = b.rotation * Vec3::z();
    za.dot(&zb).clamp(-1.0, 1.0).acos()
}

/// The names of poses' six numbers in observations and records, each with its prefix:
/// `pose_names!("hole")` is `["hole_x_m", "hole_y_m", "hole_z_m", "hole_rx_rad", "hole_ry_rad",
/// "hole_rz_rad"]`; several prefixes give their names one pose after the other.
macro_rules! pose_names {
    ($($p:literal),+) => {
        [$(
            concat!($p, "_x_m"),
            concat!($p, "_y_m"),
            concat!($p, "_z_m"),
            concat!($p, "_rx_rad"),
            concat!($p, "_ry_rad"),
            concat!($p, "_rz_rad"),
        )+]
    };
}
pub(crate) use pose_names;

/// The bounds of a relative pose in an observation: within a metre, and a rotation vector's
/// components within ±π.
pub(crate) const POSE_LOW: [f64; 6] = [
    -1.0,
    -1.0,
    -1.0,
    -std::f64::consts::PI,
    -std::f64::consts::PI,
    -std::f64::consts::PI,
];
/// See [`POSE_LOW`].
pub(crate) const POSE_HIGH: [f64; 6] = [
    1.0,
    1.0,
    1.0,
    std::f64::consts::PI,
    std::f64::consts::PI,
    std::f64::consts::PI,
];

/// A pose as plain numbers for logs, JSON and observations: translation in metres and rotation
/// as a rotation vector (axis times angle) in radians.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseRecord {
    /// Translation `[x, y, z]` in metres.
    pub translation_m: [f64; 3],
    /// Rotation vector `[rx, ry, rz]` (axis × angle) in radians.
    pub rotation_vector_rad: [f64; 3],
}

impl PoseRecord {
    /// The six numbers `[x, y, z, rx, ry, rz]`.
    pub fn to_array(&self) -> [f64; 6] {
        let [x, y, z] = self.translation_m;
        let [rx, ry, rz] = self.rotation_vector_rad;
        [x, y, z, rx, ry, rz]
    }
}

impl From<&Iso> for PoseRecord {
    fn from(iso: &Iso) -> Self {
        let t = iso.translation.vector;
        let r = iso.rotation.scaled_axis();
        Self {
            translation_m: [t.x, t.y, t.z],
            rotation_vector_rad: [r.x, r.y, r.z],
        }
    }
}

impl From<&PoseRecord> for Iso {
    fn from(p: &PoseRecord) -> Self {
        Iso::new(Vec3::from(p.translation_m), Vec3::from(p.rotation_vector_rad))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn pose_round_trip_is_exact_enough() {
        let iso = Iso::new(Vec3::new(0.1, -0.2, 0.3), Vec3::new(0.2, -0.1, 0.4));
        let back = from_pose(&to_pose(&iso));
        assert_relative_eq!(back.translation.vector, iso.translation.vector, epsilon = 1e-7);
        assert!(back.rotation.angle_to(&iso.rotation) < 1e-6);
        // The conversion must also agree with rapier's own transform of a point.
        let p = Vec3::new(0.01, 0.02, -0.03);
        let rapier_p = from_vector(to_pose(&iso) * to_vector(&p));
        assert_relative_eq!(rapier_p, (iso * na::Point3::from(p)).coords, epsilon = 1e-15);
    }

    #[test]
    fn pose_record_round_trip() {
        let iso = Iso::new(Vec3::new(0.1, 0.0, -0.3), Vec3::new(0.0, 0.5, 0.0));
        let rec = PoseRecord::from(&iso);
        let back = Iso::from(&rec);
        assert_relative_eq!(back.to_homogeneous(), iso.to_homogeneous(), epsilon = 1e-12);
        assert_relative_eq!(rec.rotation_vector_rad[1], 0.5, epsilon = 1e-12);
    }

    #[test]
    fn tilt_ignores_rotation_about_the_axis() {
        let a = Iso::identity();
        let b = Iso::new(Vec3::zeros(), Vec3::new(0.0, 0.0, 1.3));
        assert_relative_eq!(tilt_between(&a, &b), 0.0, epsilon = 1e-12);
        let c = Iso::new(Vec3::zeros(), Vec3::new(0.2, 0.0, 0.0));
        assert_relative_eq!(tilt_between(&a, &c), 0.2, epsilon = 1e-12);
    }
}
