//! The Peg-in-Hole path (paper §3.2, Fig. 6): the bottle's planned motion in the perceived hole
//! frame, from the approach through the two linear motions and the circular one, then the
//! release or the hold the preset asks for.

use crate::math::{Iso, Vec3};
use crate::scene_config::ForkConfig;
use crate::trajectory::{Path, PathBuilder, Pivot};

use super::{EvaluationMoment, PegInHoleMotion};

/// A planned action.
pub(super) struct Plan {
    /// The bottle's path in the perceived hole frame.
    pub path: Path,
    /// When the insertion ends (and a release begins).
    pub release_at: f64,
}

/// The bottle's pose in the hole frame with its bottom centre `z` above the hole plane on the
/// hole axis, tilted by `tilt` about the hole's y, and turned about its own axis by
/// `motion.fork_yaw_deg` (which turns the gripper holding it).
pub(super) fn bottle_at(m: &PegInHoleMotion, z: f64, tilt: f64) -> Iso {
    let pose = Iso::new(Vec3::new(0.0, 0.0, z), Vec3::new(0.0, tilt, 0.0));
    match m.fork_turn() {
        Some(turn) => pose * turn,
        None => pose,
    }
}

/// The insertion of the action `[x, phi]` (phases 1-4): the bottle's planned path in the
/// perceived hole frame, up to the end of the second linear motion.
pub(super) fn insertion(m: &PegInHoleMotion, x: f64, phi: f64) -> PathBuilder {
    let (v, w, t_min) = (m.speed_m_per_s, m.angular_speed_deg_per_s.to_radians(), m.min_phase_s);
    // Xpih and the approach are measured from the hole frame's plane; the bottle's poses here
    // are above the dividers' top.
    let start = x + m.hole_plane_m();
    Path::starting_at(bottle_at(m, m.start_height_m(), phi))
        .move_at(bottle_at(m, start, phi), v, w, t_min)
        .move_at(bottle_at(m, start, 0.0), v, w, t_min)
        .move_at(bottle_at(m, insertion_end(m, start), 0.0), v, w, t_min)
}

/// Where the second linear motion leaves the bottom centre, above the dividers' top (negative:
/// below), for a second motion that starts `start` above it.
pub(super) fn insertion_end(m: &PegInHoleMotion, start: f64) -> f64 {
    match m.insertion_end_depth_m {
        Some(depth) => (-depth).min(start),
        None => start - m.insertion_stroke_m,
    }
}

/// The path of the action `[x, phi]` for a bottle held at `perceived_bottle` in the TCP frame.
pub(super) fn plan(
    m: &PegInHoleMotion,
    moment: EvaluationMoment,
    fork: &ForkConfig,
    x: f64,
    phi: f64,
    perceived_bottle: &Iso,
) -> Plan {
    let bottle_to_tcp = perceived_bottle.inverse();
    let (v, w, t_min) = (m.speed_m_per_s, m.angular_speed_deg_per_s.to_radians(), m.min_phase_s);
    let insertion = insertion(m, x, phi);
    let release_at = insertion.clone().build().duration_s();
    let path = match (m.release_tilt_deg, moment) {
        (Some(tilt), _) => {
            // The fingers open and the gripper turns its prongs' tips down about the TCP, so
            // that the bead slides off them (§3.2: "a simple tilt of the gripper").
            let tcp = insertion.current() * bottle_to_tcp;
            let tilted = insertion.pivot_at(
                Pivot {
                    point: tcp.translation.vector,
                    axis: tcp.rotation * Vec3::y(),
                    angle_rad: -tilt.to_radians(),
                    lift: Vec3::zeros(),
                },
                v,
                w,
                t_min,
            );
            // Then it draws back along its own x until the neck has left the slot through
            // its open side: the bottle's body in the cell keeps it from sliding out itself.
            let back = Iso::translation(fork.prong_length_m + fork.gap_m, 0.0, 0.0);
            let tcp_end = tilted.current() * bottle_to_tcp;
            let retreat = tcp_end * back * perceived_bottle;
            tilted.move_at(retreat, v, w, t_min).hold(m.settle_s)
        }
        (None, EvaluationMoment::AfterSettle) => insertion.hold(m.settle_s),
        (None, EvaluationMoment::EndOfInsertion) => insertion,
    }
    .build();
    Plan { path, release_at }
}
