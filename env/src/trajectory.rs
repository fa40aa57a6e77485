//! Planned motions: piecewise, minimum-jerk timed paths of a frame.
//!
//! Each segment moves a frame from one pose to another: the origin along a straight line and the
//! orientation along the shortest rotation, both timed by the minimum-jerk profile
//! s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, whose velocity and acceleration are zero at both ends, so the
//! kinematic gripper never jerks the bottle. Rotating about the frame's own origin is a segment
//! whose two poses share their translation. A pivot segment turns the frame about an axis through
//! a fixed point while lifting it, along a circular arc.

use crate::error::{Result, check_range};
use crate::math::{Iso, Rot, Vec3};

/// The slowest translation speed a motion accepts (`motion.speed_m_per_s`): slower, an episode
/// would simulate minutes to days and a step would seem to hang.
pub const MIN_SPEED_M_PER_S: f64 = 0.01;

/// The slowest rotation speed a motion accepts (`motion.angular_speed_deg_per_s`), for the same
/// reason.
pub const MIN_ANGULAR_SPEED_DEG_PER_S: f64 = 1.0;

/// Checks the timing fields that both environments' `motion` tables share: `speed_m_per_s` in
/// [[`MIN_SPEED_M_PER_S`], 5], `angular_speed_deg_per_s` in [[`MIN_ANGULAR_SPEED_DEG_PER_S`],
/// 1000], `min_phase_s` and `settle_s` in [0, 10]. The lower bounds keep an episode to minutes of
/// simulated time, not days.
pub fn check_motion_timing(
    speed_m_per_s: f64,
    angular_speed_deg_per_s: f64,
    min_phase_s: f64,
    settle_s: f64,
) -> Result<()> {
    check_range("motion.speed_m_per_s", speed_m_per_s, MIN_SPEED_M_PER_S, 5.0)?;
    check_range(
        "motion.angular_speed_deg_per_s",
        angular_speed_deg_per_s,
        MIN_ANGULAR_SPEED_DEG_PER_S,
        1000.0,
    )?;
    check_range("motion.min_phase_s", min_phase_s, 0.0, 10.0)?;
    check_range("motion.settle_s", settle_s, 0.0, 10.0)
}

/// The minimum-jerk profile on `τ ∈ [0, 1]` (clamped outside).
pub fn min_jerk(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    t * t * t * (10.0 + t * (-15.0 + 6.0 * t))
}

/// One segment of a path.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Pose at the start.
    pub from: Iso,
    /// Pose at the end.
    pub to: Iso,
    /// Duration in seconds.
    pub duration_s: f64,
    /// `Some` for a rotation about a fixed point, `None` for straight-line interpolation.
    pub pivot: Option<Pivot>,
}

/// A rotation by `angle_rad` about `axis` through `point` (world frame), while the whole
/// frame is lifted by `lift`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pivot {
    /// A point on the rotation axis.
    pub point: Vec3,
    /// The rotation axis (unit length).
    pub axis: Vec3,
    /// The rotation angle, right-hand rule about `axis`.
    pub angle_rad: f64,
    /// The translation added over the segment.
    pub lift: Vec3,
}

impl Pivot {
    fn apply(&self, from: &Iso, s: f64) -> Iso {
        let r = Rot::from_scaled_axis(self.axis * (self.angle_rad * s));
        let about = Iso::from_parts((self.point + self.lift * s).into(), r)
            * Iso::translation(-self.point.x, -self.point.y, -self.point.z);
        about * from
    }
}

/// A sequence of segments, each starting where the last ended.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Path {
    /// The segments in order.
    pub segments: Vec<Segment>,
}

impl Path {
    /// A path standing still at `start`.
    pub fn starting_at(start: Iso) -> PathBuilder {
        PathBuilder {
            path: Path::default(),
            at: start,
        }
    }

    /// Total duration in seconds.
    pub fn duration_s(&self) -> f64 {
        self.segments.iter().map(|s| s.duration_s).sum()
    }

    /// The pose at time `t` (clamped to the path's ends).
    pub fn pose_at(&self, t: f64) -> Iso {
        let mut t0 = 0.0;
        for seg in &self.segments {
            if t < t0 + seg.duration_s {
                let s = min_jerk((t - t0) / seg.duration_s);
                return match &seg.pivot {
                    Some(p) => p.apply(&seg.from, s),
                    None => interpolate(&seg.from, &seg.to, s),
                };
            }
            t0 += seg.duration_s;
        }
        self.segments.last().map(|s| s.to).unwrap_or_else(Iso::identity)
    }

    /// The index of the segment active at time `t`, or `len` once the path is over.
    pub fn segment_at(&self, t: f64) -> usize {
        let mut t0 = 0.0;
        for (i, seg) in self.segments.iter().enumerate() {
            if t < t0 + seg.duration_s {
                return i;
            }
            t0 += seg.duration_s;
        }
        self.segments.len()
    }
}

/// Builds a [`Path`] segment by segment.
#[derive(Debug, Clone)]
#[must_use = "a path builder does nothing until `build` is called"]
pub struct PathBuilder {
    path: Path,
    at: Iso,
}

impl PathBuilder {
    /// Moves to `to` in `duration_s` seconds.
    pub fn move_to(mut self, to: Iso, duration_s: f64) -> Self {
        self.path.segments.push(Segment {
            from: self.at,
            to,
            duration_s,
            pivot: None,
        });
        self.at = to;
        self
    }

    /// Turns about `pivot` while lifting, taking as long as the slower of the lift at
    /// `speed_m_per_s` and the turn at `angular_speed_rad_per_s` (average speeds), and at least
    /// `min_s`.
    pub fn pivot_at(mut self, pivot: Pivot, speed_m_per_s: f64, angular_speed_rad_per_s: f64, min_s: f64) -> Self {
        let t = (pivot.lift.norm() / speed_m_per_s)
            .max(pivot.angle_rad.abs() / angular_speed_rad_per_s)
            .max(min_s);
        let to = pivot.apply(&self.at, 1.0);
        self.path.segments.push(Segment {
            from: self.at,
            to,
            duration_s: t,
            pivot: Some(pivot),
        });
        self.at = to;
        self
    }

    /// The pose the path has reached so far.
    pub fn current(&self) -> Iso {
        self.at
    }

    /// Moves to `to` taking as long as the slower of translation at `speed_m_per_s` and rotation at
    /// `angular_speed_rad_per_s` (average speeds), and at least `min_s`.
    pub fn move_at(self, to: Iso, speed_m_per_s: f64, angular_speed_rad_per_s: f64, min_s: f64) -> Self {
        let d = (to.translation.vector - self.at.translation.vector).norm();
        let a = self.at.rotation.angle_to(&to.rotation);
        let t = (d / speed_m_per_s).max(a / angular_speed_rad_per_s).max(min_s);
        self.move_to(to, t)
    }

    /// Holds the current pose for `duration_s`.
    pub fn hold(self, duration_s: f64) -> Self {
        let at = self.at;
        self.move_to(at, duration_s)
    }

    /// The finished path.
    pub fn build(self) -> Path {
        self.path
    }
}

pub(crate) fn interpolate(a: &Iso, b: &Iso, s: f64) -> Iso {
    let t = a.translation.vector.lerp(&b.translation.vector, s);
    let r = a.rotation.try_slerp(&b.rotation, s, 1e-12).unwrap_or(a.rotation);
    Iso::from_parts(t.into(), r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;
    use approx::assert_relative_eq;

    #[test]
    fn min_jerk_has_zero_velocity_and_acceleration_at_the_ends() {
        let h = 1e-4;
        for t in [0.0, 1.0] {
            let v = (min_jerk(t + h) - min_jerk(t - h)) / (2.0 * h);
            assert!(v.abs() < 1e-6, "velocity at {t}: {v}");
        }
        assert_relative_eq!(min_jerk(0.5), 0.5, epsilon = 1e-12);
        // Peak velocity of the profile is 15/8 at the middle.
        let v_mid = (min_jerk(0.5 + h) - min_jerk(0.5 - h)) / (2.0 * h);
        assert_relative_eq!(v_mid, 1.875, epsilon = 1e-6);
    }

    #[test]
    fn a_path_passes_through_its_waypoints_and_rotates_about_the_origin() {
        let a = Iso::new(Vec3::new(0.0, 0.0, 0.05), Vec3::new(0.0, 0.5, 0.0));
        let b = Iso::new(Vec3::new(0.0, 0.0, 0.01), Vec3::new(0.0, 0.5, 0.0));
        let c = Iso::new(Vec3::new(0.0, 0.0, 0.01), Vec3::zeros());
        let p = Path::starting_at(a).move_to(b, 0.4).move_to(c, 0.5).build();
        assert_relative_eq!(p.duration_s(), 0.9, epsilon = 1e-12);
        assert_relative_eq!(p.pose_at(0.4).to_homogeneous(), b.to_homogeneous(), epsilon = 1e-12);
        assert_relative_eq!(p.pose_at(10.0).to_homogeneous(), c.to_homogeneous(), epsilon = 1e-12);
        // During the rotation the origin stays put and the angle falls monotonically.
        let mut last = 0.5;
        for k in 1..10 {
            let q = p.pose_at(0.4 + 0.05 * k as f64);
            assert_relative_eq!(q.translation.vector, b.translation.vector, epsilon = 1e-12);
            let angle = q.rotation.angle();
            assert!(angle < last);
            last = angle;
        }
        assert_eq!(p.segment_at(0.1), 0);
        assert_eq!(p.segment_at(0.45), 1);
        assert_eq!(p.segment_at(1.0), 2);
    }

    #[test]
    fn a_pivot_moves_on_a_circle_about_its_point() {
        let start = Iso::translation(0.05, 0.0, 0.0);
        let pivot = Pivot {
            point: Vec3::zeros(),
            axis: Vec3::y(),
            angle_rad: 0.5,
            lift: Vec3::new(0.0, 0.0, 0.2),
        };
        let p = Path::starting_at(start).pivot_at(pivot, 0.2, 1.0, 0.0).build();
        assert_relative_eq!(p.duration_s(), 1.0, epsilon = 1e-12);
        for k in 0..=10 {
            let q = p.pose_at(0.1 * k as f64);
            let s = min_jerk(0.1 * k as f64);
            // Distance to the lifted pivot stays 5 cm; the frame turns with the arc.
            let lifted = Vec3::new(0.0, 0.0, 0.2 * s);
            assert_relative_eq!((q.translation.vector - lifted).norm(), 0.05, epsilon = 1e-12);
            assert_relative_eq!(q.rotation.angle(), 0.5 * s, epsilon = 1e-12);
        }
        let end = p.pose_at(1.0);
        assert_relative_eq!(
            end.translation.vector,
            Vec3::new(0.05 * 0.5f64.cos(), 0.0, 0.2 - 0.05 * 0.5f64.sin()),
            epsilon = 1e-12
        );
    }
}
