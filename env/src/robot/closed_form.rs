//! The UR5's closed-form inverse kinematics: up to eight joint configurations that put the TCP
//! on a pose, from the chain's geometry in Hawkins' solve order (reference §2.3). The arm in the
//! world ([`super::ArmDrive`]) starts each episode on one of them, then the differential IK
//! ([`super::DiffIk`]) tracks the path from there.

use std::f64::consts::{PI, TAU};

use super::ur5::{JointVector, N_JOINTS, Ur5};
use crate::math::{Iso, Vec3};

/// The configurations within the arm's joint limits whose TCP is at `tcp` (world frame), each
/// joint wrapped into (-π, π] and then, where that leaves the limits, by ±2π into them.
/// Empty when the pose is out of reach; at a wrist singularity (`sin q5 ≈ 0`, q6 free) those
/// branches are left out.
///
/// The solve, on the flange pose `T` in the base frame:
/// 1. the wrist centre `p5 = p - d6 z6` lies `d4` off the arm's plane: `p5x s1 - p5y c1 = d4`;
/// 2. the flange's offset from that plane is `d4 + d6 c5`: `px s1 - py c1 = d4 + d6 c5`;
/// 3. the flange's x and y axes projected on the plane's normal give `c6 s5` and `-s6 s5`;
/// 4. `¹T₄ = A1⁻¹ T (A5 A6)⁻¹` is the planar two-link arm (a2, a3) plus `q4`.
pub fn closed_form_ik(arm: &Ur5, tcp: &Iso) -> Vec<JointVector> {
    let dh = arm.dh();
    let (a2, a3, d4, d6) = (dh[1].a, dh[2].a, dh[3].d, dh[5].d);
    let flange = arm.base().inverse() * tcp * arm.tool().inverse();
    let r = flange.rotation.to_rotation_matrix();
    let axis = |j: usize| -> Vec3 { r.matrix().column(j).into() };
    let (x6, y6, z6) = (axis(0), axis(1), axis(2));
    let p = flange.translation.vector;
    let p5 = p - z6 * d6;
    let rho = p5.x.hypot(p5.y);
    let mut out = Vec::new();
    if rho < d4.abs() {
        return out;
    }
    let (phi, alpha) = (p5.y.atan2(p5.x), (d4 / rho).asin());
    for q1 in [phi + alpha, phi + PI - alpha] {
        let (s1, c1) = q1.sin_cos();
        let c5 = (p.x * s1 - p.y * c1 - d4) / d6;
        if c5.abs() > 1.0 {
            continue;
        }
        for q5 in [c5.acos(), -c5.acos()] {
            let s5 = q5.sin();
            if s5.abs() < 1e-9 {
                continue;
            }
            let q6 = (-(y6.x * s1 - y6.y * c1) / s5).atan2((x6.x * s1 - x6.y * c1) / s5);
            let t14 = dh[0].transform(q1).inverse() * flange * (dh[4].transform(q5) * dh[5].transform(q6)).inverse();
            let (px, py) = (t14.translation.x, t14.translation.y);
            let rot = t14.rotation.to_rotation_matrix();
            let q234 = rot[(1, 0)].atan2(rot[(0, 0)]);
            let c3 = (px * px + py * py - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
            if c3.abs() > 1.0 {
                continue;
            }
            for q3 in [c3.acos(), -c3.acos()] {
                let q2 = py.atan2(px) - (a3 * q3.sin()).atan2(a2 + a3 * q3.cos());
                let q = [q1, q2, q3, q234 - q2 - q3, q5, q6];
                if let Some(q) = into_limits(arm, q) {
                    out.push(q);
                }
            }
        }
    }
    out
}

/// `q` with each joint wrapped into (-π, π], then shifted by ±2π where that brings it within
/// the limits; `None` when some joint cannot be.
fn into_limits(arm: &Ur5, q: [f64; N_JOINTS]) -> Option<JointVector> {
    let limits = arm.limits();
    let mut v = JointVector::zeros();
    for i in 0..N_JOINTS {
        let wrapped = PI - (PI - q[i]).rem_euclid(TAU);
        let (lo, hi) = (limits.lower()[i], limits.upper()[i]);
        v[i] = [wrapped, wrapped - TAU, wrapped + TAU]
            .into_iter()
            .find(|x| (lo..=hi).contains(x))?;
    }
    Some(v)
}

/// How much lower (m) than the highest-held branch's a branch's lowest joint may be and still
/// count as holding the arm high ([`best_closed_form_ik`]). EST: 2 cm, well under the 0.19 m
/// between the elbow-up and elbow-down branches at Peg-in-Hole's start.
pub const HEIGHT_TIE_M: f64 = 0.02;

/// Of the closed-form solutions for `tcp`, the one that keeps the arm high and away from
/// singularities: among the branches whose lowest elbow or wrist joint (link frames 2 to 5) is
/// within [`HEIGHT_TIE_M`] of the highest such height, the one with the largest smallest
/// singular value of its Jacobian. Elbow-up, the way a robot reaches over a crate on a table:
/// an elbow-down branch runs the forearm through the crate's walls, and of the two elbow-up
/// branches at Peg-in-Hole's start one has its wrist 16° from the wrist singularity and hits
/// wrist 3's speed limit during the primitive's turn (both seen from the default base).
pub fn best_closed_form_ik(arm: &Ur5, tcp: &Iso) -> Option<JointVector> {
    let scored: Vec<(f64, f64, JointVector)> = closed_form_ik(arm, tcp)
        .into_iter()
        .map(|q| {
            let frames = arm.frames(&q);
            let lowest = frames.links[2..=5]
                .iter()
                .map(|f| f.translation.z)
                .fold(f64::INFINITY, f64::min);
            (lowest, arm.jacobian(&q).singular_values().min(), q)
        })
        .collect();
    let highest = scored.iter().map(|s| s.0).fold(f64::NEG_INFINITY, f64::max);
    scored
        .into_iter()
        .filter(|s| s.0 >= highest - HEIGHT_TIE_M)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(_, _, q)| q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::Ur5Variant;

    #[test]
    fn every_solution_reaches_the_pose_it_was_solved_for() {
        let arm = Ur5::new(Ur5Variant::Cb3)
            .with_base(Iso::translation(-0.1, -0.5, 0.09))
            .with_tool(Iso::translation(0.0, 0.0, 0.093));
        let q = JointVector::new(0.3, -1.2, 1.5, -1.9, -1.57, 0.4);
        let target = arm.tcp_pose(&q);
        let solutions = closed_form_ik(&arm, &target);
        assert_eq!(solutions.len(), 8);
        for s in &solutions {
            let (dp, dr) = crate::robot::pose_error(&arm.tcp_pose(s), &target);
            assert!(dp.norm() < 1e-9 && dr.norm() < 1e-9, "{s:?}");
        }
        assert!(solutions.iter().any(|s| (s - q).amax() < 1e-9));
        assert!(best_closed_form_ik(&arm, &Iso::translation(3.0, 0.0, 0.0)).is_none());
    }
}
