//! The Pick-Up path (paper §3.2, Fig. 4): the TCP's planned motion from the approach through the
//! first linear motion, the circular motion about the TCP and the final lift.

use crate::math::{Iso, Rot, Vec3};
use crate::trajectory::{Path, Pivot};

use super::PickUpMotion;

/// The approach frame: origin on the perceived neck axis at the neck plane, axes those of the
/// TCP in the initial position (x from the bottle towards the gripper, along world −x).
pub(super) fn approach_frame(m: &PickUpMotion, perceived_bottle: &Iso) -> Iso {
    let neck = perceived_bottle * nalgebra::Point3::new(0.0, 0.0, m.neck_plane_height_m);
    Iso::from_parts(neck.into(), Rot::from_axis_angle(&Vec3::z_axis(), std::f64::consts::PI))
}

/// The planned TCP path for `action` `[h, x, phi]`.
pub(super) fn plan(m: &PickUpMotion, action: &[f64], perceived_bottle: &Iso) -> Path {
    let (h, x, phi) = (action[0], action[1], action[2]);
    let (v, w, t_min) = (m.speed_m_per_s, m.angular_speed_deg_per_s.to_radians(), m.min_phase_s);
    let a = approach_frame(m, perceived_bottle);
    let start = a * Iso::translation(m.approach_distance_m, 0.0, h);
    let in_slot = a * Iso::translation(m.approach_distance_m + x, 0.0, h);
    let pivot_point = (a * nalgebra::Point3::new(0.0, 0.0, h)).coords;
    let y_axis = a.rotation * Vec3::y();
    let circular = Pivot {
        point: pivot_point,
        // Φpu > 0 lowers the prongs' tips: a rotation by -Φpu about the TCP's y axis.
        axis: y_axis,
        angle_rad: -phi,
        lift: Vec3::new(0.0, 0.0, m.circular_lift_m),
    };
    let builder = Path::starting_at(start)
        .move_at(in_slot, v, w, t_min)
        .pivot_at(circular, v, w, t_min);
    let top = builder.current();
    let end = Iso::from_parts(
        (top.translation.vector + Vec3::new(0.0, 0.0, m.final_lift_m)).into(),
        top.rotation,
    );
    builder.move_at(end, v, w, t_min).hold(m.settle_s).build()
}
