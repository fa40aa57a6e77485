//! A marker's pose from its four corners in the image: Levenberg-Marquardt on the reprojection
//! error, from a starting guess.

use nalgebra::{Matrix6, Point3, Vector6};

use super::{Intrinsics, behind, marker_corners};
use crate::error::{Result, config_error};
use crate::math::{Iso, Vec3};

const MAX_ITERATIONS: usize = 200;

/// The pose (marker frame in camera frame) that puts the corners of a marker of side `side_m`
/// where `corners` says (pixels, [`marker_corners`]' order), starting from `guess`.
///
/// A square seen from the front has two poses that project almost alike (the planar ambiguity,
/// which OpenCV's `SOLVEPNP_IPPE_SQUARE` resolves by returning both): this finds the one of the
/// guess's basin. The error model starts at the truth, so it never flips; the study reports how
/// often the detector does.
pub fn solve_pose(camera: &Intrinsics, side_m: f64, corners: &[(f64, f64); 4], guess: &Iso) -> Result<Iso> {
    let model = marker_corners(side_m);
    let mut pose = *guess;
    let mut cost = reprojection(camera, &model, corners, &pose)
        .ok_or_else(|| behind(&pose))?
        .0;
    let mut lambda = 1e-3;
    for _ in 0..MAX_ITERATIONS {
        let (_, jtj, jtr) = reprojection(camera, &model, corners, &pose).ok_or_else(|| behind(&pose))?;
        let damped = jtj + Matrix6::from_diagonal(&jtj.diagonal()) * lambda;
        let Some(step) = damped.cholesky().map(|c| c.solve(&jtr)) else {
            lambda *= 10.0;
            continue;
        };
        let trial = Iso::new(step.fixed_rows::<3>(0).into(), step.fixed_rows::<3>(3).into()) * pose;
        match reprojection(camera, &model, corners, &trial) {
            Some((c, ..)) if c <= cost => {
                // Converged: the step is below a nanometre and a nanoradian, or it no longer lowers
                // the error to f64's precision.
                let converged = step.norm() < 1e-9 || cost - c <= 1e-12 * cost;
                pose = trial;
                cost = c;
                lambda = (lambda / 10.0).max(1e-12);
                if converged {
                    return Ok(pose);
                }
            }
            _ => lambda *= 10.0,
        }
        if lambda > 1e12 {
            // No step lowers the error any more: a minimum to the precision of f64.
            return Ok(pose);
        }
    }
    Err(config_error(
        "marker.corners",
        format!("{corners:?}"),
        format!("gave no converged pose within {MAX_ITERATIONS} iterations"),
    ))
}

/// The squared reprojection error of `pose`, and the normal equations of a step `δ = [ρ, φ]`
/// that moves the pose to `Iso::new(ρ, φ) * pose` (a camera-frame point `q` to about
/// `q + ρ + φ × q`); `None` when a corner is not in front of the camera.
fn reprojection(
    camera: &Intrinsics,
    model: &[Vec3; 4],
    corners: &[(f64, f64); 4],
    pose: &Iso,
) -> Option<(f64, Matrix6<f64>, Vector6<f64>)> {
    let f = camera.focal_px;
    let mut cost = 0.0;
    let mut jtj = Matrix6::zeros();
    let mut jtr = Vector6::zeros();
    for (x, &(u, v)) in model.iter().zip(corners) {
        let q = (pose * Point3::from(*x)).coords;
        let (pu, pv) = camera.project(&q)?;
        let (ru, rv) = (u - pu, v - pv);
        cost += ru * ru + rv * rv;
        let (iz, iz2) = (1.0 / q.z, 1.0 / (q.z * q.z));
        // d(pixel)/d(q), then d(q)/d(δ) = [I, -[q]×].
        let du = Vec3::new(f * iz, 0.0, -f * q.x * iz2);
        let dv = Vec3::new(0.0, f * iz, -f * q.y * iz2);
        for (d, r) in [(du, ru), (dv, rv)] {
            let row = Vector6::new(d.x, d.y, d.z, 0.0, 0.0, 0.0) + rotation_part(&d, &q);
            jtj += row * row.transpose();
            jtr += row * r;
        }
    }
    Some((cost, jtj, jtr))
}

/// The rotation columns of one Jacobian row: `d · (-[q]× φ) = (q × d) · φ`.
fn rotation_part(d: &Vec3, q: &Vec3) -> Vector6<f64> {
    let c = q.cross(d);
    Vector6::new(0.0, 0.0, 0.0, c.x, c.y, c.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::marker::MarkerReading;
    use crate::rng::episode_rng;

    fn poses() -> Vec<Iso> {
        vec![
            Iso::new(Vec3::new(0.0, 0.0, 0.6), Vec3::zeros()),
            Iso::new(Vec3::new(0.1, -0.05, 0.9), Vec3::new(0.5, -0.2, 0.3)),
            Iso::new(Vec3::new(-0.12, 0.08, 1.2), Vec3::new(-0.9, 0.1, 2.0)),
        ]
    }

    #[test]
    fn exact_corners_give_the_exact_pose_from_a_guess_centimetres_and_degrees_off() {
        let camera = Intrinsics::HEAD;
        for truth in poses() {
            let corners = camera.corners(&truth, 0.1).unwrap();
            let guess = Iso::new(Vec3::new(0.02, -0.03, 0.05), Vec3::new(0.1, -0.05, 0.08)) * truth;
            let solved = solve_pose(&camera, 0.1, &corners, &guess).unwrap();
            assert!((solved.translation.vector - truth.translation.vector).norm() < 1e-9);
            assert!(solved.rotation.angle_to(&truth.rotation) < 1e-9);
        }
    }

    /// First-order propagation: with corner noise σ, the reading's error has the covariance
    /// σ² (JᵀJ)⁻¹ at the truth. The model's sample covariance of the depth must match it.
    #[test]
    fn the_readings_depth_spread_matches_the_linearised_covariance() {
        let camera = Intrinsics::HEAD;
        let truth = Iso::new(Vec3::new(0.05, 0.02, 0.8), Vec3::new(0.4, 0.2, 0.0));
        let (sigma, side) = (0.5, 0.08);
        let (_, jtj, _) = reprojection(
            &camera,
            &marker_corners(side),
            &camera.corners(&truth, side).unwrap(),
            &truth,
        )
        .unwrap();
        // δ's covariance; the depth of the marker's centre moves with ρ_z + (φ × t)_z.
        let cov = jtj.try_inverse().unwrap() * sigma * sigma;
        let t = truth.translation.vector;
        let g = Vector6::new(0.0, 0.0, 1.0, t.y, -t.x, 0.0);
        let predicted = (g.transpose() * cov * g)[0].sqrt();
        let reading = MarkerReading::new(side, sigma).unwrap();
        let mut rng = episode_rng(3);
        let n = 4000;
        let dz: Vec<f64> = (0..n)
            .map(|_| reading.read(&camera, &truth, &mut rng).unwrap().translation.z - t.z)
            .collect();
        let mean = dz.iter().sum::<f64>() / n as f64;
        let sd = (dz.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        assert!(
            (sd / predicted - 1.0).abs() < 0.06,
            "sample {sd}, linearised {predicted}"
        );
        assert!(mean.abs() < 4.0 * sd / (n as f64).sqrt() + 1e-4, "bias {mean}");
    }

    /// A facing marker whose corners all move `s` px inwards looks like the same square at the
    /// depth where its half-diagonal is `r - s` px: `z' = z · r / (r - s)`, the rest unchanged.
    #[test]
    fn a_shrink_reads_a_facing_marker_farther_by_the_pinhole_ratio() {
        let camera = Intrinsics::HEAD;
        let facing = Iso::new(Vec3::new(0.0, 0.0, 0.9), Vec3::new(std::f64::consts::PI, 0.0, 0.0));
        let side = 0.1;
        let r = camera.focal_px * side / 2.0 * std::f64::consts::SQRT_2 / 0.9;
        let reading = MarkerReading::new(side, 0.0).unwrap().with_shrink(0.3).unwrap();
        let seen = reading.read(&camera, &facing, &mut episode_rng(0)).unwrap();
        let expected = 0.9 * r / (r - 0.3);
        assert!(
            (seen.translation.z - expected).abs() < 1e-9,
            "{} against {expected}",
            seen.translation.z
        );
        assert!(seen.translation.x.abs() < 1e-9 && seen.rotation.angle_to(&facing.rotation) < 1e-9);
    }

    /// A small far marker nearly upside down: the valley is flat and the error falls by parts in
    /// 10¹³ a step; this once ran out of iterations.
    #[test]
    fn a_flat_valley_still_converges() {
        let camera = Intrinsics::HEAD;
        let truth = Iso::new(Vec3::new(0.0856, 0.0817, 1.1761), Vec3::new(3.1096, 0.2217, -0.1395));
        let reading = MarkerReading::new(0.1, 0.0867).unwrap().with_shrink(0.17).unwrap();
        let mut rng = episode_rng(1_000_033);
        for _ in 0..200 {
            reading.read(&camera, &truth, &mut rng).unwrap();
        }
    }

    #[test]
    fn a_corner_behind_the_camera_is_an_error_naming_the_pose() {
        let camera = Intrinsics::HEAD;
        let truth = Iso::new(Vec3::new(0.0, 0.0, -0.5), Vec3::zeros());
        let reading = MarkerReading::new(0.08, 0.3).unwrap();
        let err = reading.read(&camera, &truth, &mut episode_rng(0)).unwrap_err();
        assert!(err.to_string().contains("marker.pose"), "{err}");
    }
}
