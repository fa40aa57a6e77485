//! Position-based visual servoing on markers (§3.1) as a perception model:
//! `noise.model = "servo"`.
//!
//! The paper's robot does not start an action from a perception error drawn once: it first
//! servos. The head camera reads the marker on the object (the bottle's ALVAR marker for
//! Pick-Up, the crate's ArUco marker for Peg-in-Hole) and the marker on the tool, the arm moves
//! by a fraction of the measured error ("incremental displacements" that "decrease as the
//! Euclidean distance between the markers decreases"), and the loop repeats "until the Euclidean
//! distance between the AR markers ... is smaller than a pre-defined threshold". Then "a final
//! reading of the attached marker" gives the object's pose the action is planned from.
//!
//! [`servo`] runs that loop with each reading drawn from the marker error model
//! ([`crate::marker::MarkerReading`], fitted to OpenCV's ArUco detector on rendered markers by
//! `benchmarks/servo/marker_study.py`) at the geometry the head camera sees the markers from. The
//! loop moves the tool's position (the action's rotation is predefined, §3.3); the final readings
//! become the perceived frames' errors, in each frame's own axes, as the other noise models'.
//!
//! The geometry (EST: the paper gives none): the camera `camera_distance_m` from the middle of the
//! object and the tool's goal, `view_elevation_deg` above the horizontal, on the robot's side (the
//! world's -x), aimed at that middle; each marker faces the robot, its up along the world's up, at
//! its frame's origin (EST: the crate's marker at the hole frame's origin, the bottle's at its
//! frame's).
//!
//! What the loop leaves is the final readings: they are the frames' errors. Where the tool ended
//! (`servo_residual_m`) is reported, not used: the action starts from the environment's own start
//! pose (`start_pose`), as with the other noise models.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::error::{Result, check_positive, check_range, config_error};
use crate::marker::{Intrinsics, MarkerReading};
use crate::math::{Iso, Vec3};
use crate::record::{Record, ToRecord};

/// The servo loop's settings. Each number is EST: the paper names the loop, its stop and its
/// shrinking steps, not their values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ServoConfig {
    /// The loop stops once the measured distance between the tool's marker and where it should
    /// be is below this, m. 5 mm: twice the Peg-in-Hole's positional tolerance (2.5 mm, §3.3),
    /// about what one reading of the crate's marker scatters at the camera's distance, so the
    /// loop ends in a few steps instead of chasing its own noise.
    pub threshold_m: f64,
    /// The fraction of the measured error each step moves (0, 1]: the steps shrink with the
    /// distance, as §3.1 says, and 0.5 does not overshoot a reading that is off.
    pub gain: f64,
    /// At most this many steps; a loop that has not converged by then takes its final readings
    /// where it is (the info says so through its final distance).
    pub max_iterations: u32,
    /// How far from its goal the tool starts, m (a random direction).
    pub start_offset_m: f64,
    /// The head camera's distance from the object, m.
    pub camera_distance_m: f64,
    /// The camera's elevation above the object's horizontal, degrees.
    pub view_elevation_deg: f64,
}

impl Default for ServoConfig {
    fn default() -> Self {
        Self {
            threshold_m: 0.005,
            gain: 0.5,
            max_iterations: 50,
            start_offset_m: 0.10,
            camera_distance_m: 0.9,
            view_elevation_deg: 40.0,
        }
    }
}

impl ServoConfig {
    /// Checks every field; `path` is the table's dotted path, e.g. `noise.servo`.
    pub fn validate(&self, path: &str) -> Result<()> {
        check_positive(&format!("{path}.threshold_m"), self.threshold_m, 0.1)?;
        check_positive(&format!("{path}.gain"), self.gain, 1.0)?;
        if !(1..=10_000).contains(&self.max_iterations) {
            return Err(config_error(
                &format!("{path}.max_iterations"),
                self.max_iterations,
                "must be in [1, 10000]",
            ));
        }
        // The tasks' goals lie about 0.25 m from the object and the camera aims halfway, so a tool
        // at most 0.3 m from its goal stays within 0.43 m of the aim: in front of a camera at
        // least 0.5 m away, where every marker can be read.
        check_range(&format!("{path}.start_offset_m"), self.start_offset_m, 0.0, 0.3)?;
        check_range(&format!("{path}.camera_distance_m"), self.camera_distance_m, 0.5, 3.0)?;
        check_range(
            &format!("{path}.view_elevation_deg"),
            self.view_elevation_deg,
            0.0,
            75.0,
        )
    }
}

/// A marker's printed side and its reading error as the study fitted it (CAL, on 400 training
/// poses, `benchmarks/results/servo/`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarkerModel {
    /// The printed side, m (EST).
    pub side_m: f64,
    /// The corners' normal error, px (CAL).
    pub sigma_px: f64,
    /// The corners' shift towards the centre, px (CAL).
    pub shrink_px: f64,
}

impl MarkerModel {
    /// The crate's ArUco marker, and the end effector's for Peg-in-Hole: 10 cm.
    pub const CRATE_ARUCO: MarkerModel = MarkerModel {
        side_m: 0.10,
        sigma_px: 0.087,
        shrink_px: 0.170,
    };
    /// The bottle's and the tool's ALVAR marker: 4 cm (read as a 5 × 5-bit ArUco marker of the
    /// same layout).
    pub const ALVAR_4CM: MarkerModel = MarkerModel {
        side_m: 0.04,
        sigma_px: 0.381,
        shrink_px: 0.341,
    };

    fn reading(&self) -> MarkerReading {
        MarkerReading::new(self.side_m, self.sigma_px)
            .and_then(|r| r.with_shrink(self.shrink_px))
            .expect("the fitted constants are in range")
    }
}

/// What the loop did, for the episode's info.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ServoReport {
    /// Readings of both markers taken before the final one (each followed by a step unless it
    /// was below the threshold).
    pub iterations: u32,
    /// Readings in which a marker was not found (out of the image or its pose unsolvable).
    pub lost_readings: u32,
    /// The measured distance between the tool and its goal when the loop stopped, m (NaN when no
    /// reading found both markers).
    pub final_distance_m: f64,
    /// The true distance between the tool and its goal when the loop stopped, m (reported; the
    /// action starts from the environment's start pose).
    pub residual_m: f64,
}

impl ToRecord for ServoReport {
    fn write_record(&self, r: &mut Record) {
        r.uint("servo_iterations", u64::from(self.iterations))
            .uint("servo_lost_readings", u64::from(self.lost_readings))
            .float("servo_final_distance_m", self.final_distance_m)
            .float("servo_residual_m", self.residual_m);
    }
}

/// The loop's result: the report and the final readings' errors, each in its frame's own axes
/// (the perceived frame is `true_frame * error`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoResult {
    /// What the loop did.
    pub report: ServoReport,
    /// The object's final reading: its frame's error, in the object's axes.
    pub object_error: Iso,
    /// The tool's final reading: its frame's error, in the object's axes.
    pub tool_error: Iso,
}

/// Runs the loop for a tool whose goal is `goal_m` (the tool's position in the object frame),
/// with markers of `marker`'s kind on the object (whose frame is `object_rotation` in the world)
/// and on the tool: one tracker reads both (§3.1: ALVAR for Pick-Up, ArUco for Peg-in-Hole).
pub fn servo(
    config: &ServoConfig,
    marker: &MarkerModel,
    object_rotation: &UnitQuaternion<f64>,
    goal_m: &Vec3,
    rng: &mut impl Rng,
) -> ServoResult {
    let view = View::new(config, object_rotation, &(goal_m / 2.0));
    let reading = marker.reading();
    let direction = loop {
        let d = Vec3::from_fn(|_, _| StandardNormal.sample(rng));
        if d.norm() > 1e-9 {
            break d.normalize();
        }
    };
    let mut tool_at = goal_m + direction * config.start_offset_m;
    let (mut iterations, mut lost) = (0, 0);
    let mut measured = f64::NAN;
    // The last pair of readings that found both markers: what the robot believes if the final
    // reading loses one.
    let mut last_seen = None;
    while iterations < config.max_iterations {
        let seen = view
            .read(&reading, &Vec3::zeros(), rng)
            .zip(view.read(&reading, &tool_at, rng));
        iterations += 1;
        let Some((seen_object, seen_tool)) = seen else {
            // A marker out of sight or unsolvable: the tracker has no reading this time.
            lost += 1;
            continue;
        };
        last_seen = Some((seen_object, seen_tool));
        let error = (tool_at + seen_tool.translation.vector) - seen_object.translation.vector - goal_m;
        measured = error.norm();
        if measured < config.threshold_m {
            break;
        }
        tool_at -= error * config.gain;
    }
    // "A final reading of the attached marker"; when it is lost, the last that found both.
    let object_error = view.read(&reading, &Vec3::zeros(), rng);
    let tool_error = view.read(&reading, &tool_at, rng);
    lost += u32::from(object_error.is_none()) + u32::from(tool_error.is_none());
    // No reading ever found both markers (a camera that cannot see them): the head would turn
    // to them, so the model reads them wherever they are in front of it.
    let (last_object, last_tool) = last_seen.unzip();
    let object_error = object_error
        .or(last_object)
        .or_else(|| view.read_anywhere(&reading, &Vec3::zeros(), rng));
    let tool_error = tool_error
        .or(last_tool)
        .or_else(|| view.read_anywhere(&reading, &tool_at, rng));
    ServoResult {
        report: ServoReport {
            iterations,
            lost_readings: lost,
            final_distance_m: measured,
            residual_m: (tool_at - goal_m).norm(),
        },
        // Behind the camera even then: not within the validated ranges (see `validate`).
        object_error: object_error.unwrap_or_else(Iso::identity),
        tool_error: tool_error.unwrap_or_else(Iso::identity),
    }
}

/// [`servo`] for a tool whose goal is the world pose `tool_goal`, on an object at the world pose
/// `object`.
pub fn servo_to(
    config: &ServoConfig,
    marker: &MarkerModel,
    object: &Iso,
    tool_goal: &Iso,
    rng: &mut impl Rng,
) -> ServoResult {
    let goal = (object.inverse() * tool_goal).translation.vector;
    servo(config, marker, &object.rotation, &goal, rng)
}

/// An error given in the axes of a frame rotated `from` in the world, in the axes of one rotated
/// `to`: the same displacement and turn, other coordinates.
pub fn in_axes(error: &Iso, from: &UnitQuaternion<f64>, to: &UnitQuaternion<f64>) -> Iso {
    let r = to.inverse() * from;
    Iso::from_parts((r * error.translation.vector).into(), r * error.rotation * r.inverse())
}

/// The head camera and the markers' mounting, in the object frame.
struct View {
    camera: Intrinsics,
    /// Camera frame in the object frame.
    camera_pose: Iso,
    /// Marker frame in the object frame (rotation only; the marker sits at the point read).
    mount: UnitQuaternion<f64>,
}

impl View {
    /// The camera aims at `aim` (object frame): the middle between the object and the tool's goal,
    /// so that both markers stay in the image as the head would keep them.
    fn new(config: &ServoConfig, object_rotation: &UnitQuaternion<f64>, aim: &Vec3) -> Self {
        // The world's up and the robot's side (-x, horizontal) in the object frame.
        let up = object_rotation.inverse() * Vec3::z();
        let toward_robot = {
            let x = object_rotation.inverse() * -Vec3::x();
            (x - up * x.dot(&up)).normalize()
        };
        let el = config.view_elevation_deg.to_radians();
        let sight = toward_robot * el.cos() + up * el.sin();
        let eye = aim + sight * config.camera_distance_m;
        let forward = -sight;
        let right = forward.cross(&up).normalize();
        let down = forward.cross(&right);
        let camera_rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[right, down, forward]));
        // The marker faces the robot (its z out of the face), its y up: OpenCV's marker frame.
        let z = toward_robot;
        let x = up.cross(&z);
        let mount = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, up, z]));
        Self {
            camera: Intrinsics::HEAD,
            camera_pose: Iso::from_parts(eye.into(), UnitQuaternion::from_rotation_matrix(&camera_rotation)),
            mount: UnitQuaternion::from_rotation_matrix(&mount),
        }
    }

    /// One reading of a marker at `at` (object frame): its error as an isometry in the object's
    /// axes (translation: where the reading puts the marker minus where it is).
    /// `None` when the marker is not wholly in the image or its pose does not solve.
    fn read(&self, reading: &MarkerReading, at: &Vec3, rng: &mut impl Rng) -> Option<Iso> {
        let in_camera = self.in_camera(at);
        self.camera
            .sees(&in_camera, reading.side_m(), 2.0)
            .then(|| self.read_at(reading, &in_camera, rng))
            .flatten()
    }

    /// [`Self::read`] without the image's bounds: `None` only behind the camera or unsolvable.
    fn read_anywhere(&self, reading: &MarkerReading, at: &Vec3, rng: &mut impl Rng) -> Option<Iso> {
        self.read_at(reading, &self.in_camera(at), rng)
    }

    /// The marker at `at` (object frame) in the camera frame.
    fn in_camera(&self, at: &Vec3) -> Iso {
        self.camera_pose.inverse() * Iso::from_parts((*at).into(), self.mount)
    }

    fn read_at(&self, reading: &MarkerReading, in_camera: &Iso, rng: &mut impl Rng) -> Option<Iso> {
        let seen = reading.read(&self.camera, in_camera, rng).ok()?;
        // The error in the marker's frame, then in the object's axes.
        Some(in_axes(
            &(in_camera.inverse() * seen),
            &self.mount,
            &UnitQuaternion::identity(),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::episode_rng;

    fn run(config: &ServoConfig, seed: u64) -> ServoResult {
        run_with(
            config,
            MarkerModel::CRATE_ARUCO,
            [0.0, 0.0, 0.0],
            [-0.1, 0.0, 0.2],
            seed,
        )
    }

    /// The loop with `marker`, the object turned by Euler angles `rpy`, the tool's goal `goal`.
    fn run_with(config: &ServoConfig, marker: MarkerModel, rpy: [f64; 3], goal: [f64; 3], seed: u64) -> ServoResult {
        let rotation = UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        servo(config, &marker, &rotation, &Vec3::from(goal), &mut episode_rng(seed))
    }

    fn noiseless(side_m: f64, shrink_px: f64) -> MarkerModel {
        MarkerModel {
            side_m,
            sigma_px: 0.0,
            shrink_px,
        }
    }

    /// From 10 cm and from 20 cm (the image at 0.9 m holds not much more) the loop ends below its
    /// threshold, in the steps a gain of 0.5 needs to halve the distance to under it
    /// (log2(d / threshold) plus a few for the noise).
    #[test]
    fn the_loop_converges_from_far_starts_and_stops_at_the_threshold() {
        for start in [0.1, 0.2] {
            let config = ServoConfig {
                start_offset_m: start,
                ..ServoConfig::default()
            };
            for seed in 0..50 {
                let r = run(&config, seed).report;
                assert!(r.final_distance_m < config.threshold_m, "seed {seed}: {r:?}");
                let halvings = (start / config.threshold_m).log2().ceil() as u32;
                assert!(
                    r.iterations >= halvings.saturating_sub(2) && r.iterations <= halvings + 8,
                    "seed {seed}: {r:?}"
                );
                // The true residual is the measured one give or take the readings' error.
                assert!(r.residual_m < 0.03, "seed {seed}: {r:?}");
                assert_eq!(r.lost_readings, 0);
            }
        }
    }

    /// Exact markers (no pixel error, no shrink): the loop's residual is the measured distance,
    /// the final readings are exact.
    #[test]
    fn exact_markers_read_exact_frames() {
        let exact = noiseless(0.1, 0.0);
        let r = run_with(&ServoConfig::default(), exact, [0.0, 0.0, 0.7], [-0.1, 0.05, 0.2], 4);
        assert!(
            (r.report.residual_m - r.report.final_distance_m).abs() < 1e-9,
            "{:?}",
            r.report
        );
        assert!(r.object_error.translation.vector.norm() < 1e-9);
        assert!(r.object_error.rotation.angle() < 1e-9);
    }

    /// The crate's final reading scatters as the study measured the detector at this distance
    /// (3 mm RMS per axis between 0.77 and 1.03 m), mostly along the line of sight.
    #[test]
    fn the_object_reading_scatters_by_millimetres_mostly_along_the_line_of_sight() {
        let config = ServoConfig::default();
        let errors: Vec<Vec3> = (0..400)
            .map(|s| run(&config, s).object_error.translation.vector)
            .collect();
        let rms = (errors.iter().map(|e| e.norm_squared()).sum::<f64>() / (3.0 * errors.len() as f64)).sqrt();
        assert!((0.0008..0.006).contains(&rms), "RMS per axis {rms}");
        let el = config.view_elevation_deg.to_radians();
        let sight = Vec3::new(-el.cos(), 0.0, el.sin());
        let along = errors.iter().map(|e| e.dot(&sight).powi(2)).sum::<f64>();
        let total = errors.iter().map(|e| e.norm_squared()).sum::<f64>();
        assert!(along / total > 0.6, "share along the line of sight {}", along / total);
    }

    /// Markers the camera cannot see (both 30 cm beside where it aims, at 0.5 m): every reading
    /// is lost and counted, the loop runs out of iterations, and the frames are still read (as
    /// the head would turn to them), not left exact.
    #[test]
    fn markers_out_of_sight_are_lost_readings_and_still_perceived_with_an_error() {
        let config = ServoConfig {
            camera_distance_m: 0.5,
            start_offset_m: 0.0,
            ..ServoConfig::default()
        };
        let r = run_with(&config, MarkerModel::CRATE_ARUCO, [0.0; 3], [0.0, 0.6, 0.0], 1);
        assert_eq!(r.report.lost_readings, config.max_iterations + 2, "{:?}", r.report);
        assert!(r.report.final_distance_m.is_nan());
        assert!(r.object_error.translation.vector.norm() > 1e-5, "{:?}", r.object_error);
        assert!(r.tool_error.translation.vector.norm() > 1e-5, "{:?}", r.tool_error);
    }

    /// The shrink reads every marker farther than it is; with one tracker for both markers the
    /// relative error (what the action meets: the tool against the object) is much smaller than
    /// either reading's, which is why the servo's frames are closer than one reading would be.
    #[test]
    fn a_shared_bias_cancels_between_the_object_and_the_tool() {
        let biased = noiseless(0.04, 0.3);
        let r = run_with(&ServoConfig::default(), biased, [0.0; 3], [-0.1, 0.0, 0.1], 2);
        let (o, t) = (r.object_error.translation.vector, r.tool_error.translation.vector);
        assert!(
            o.norm() > 0.005,
            "the bias alone moves a 4 cm marker by millimetres: {o:?}"
        );
        assert!((t - o).norm() < 0.3 * o.norm(), "object {o:?}, tool {t:?}");
    }

    #[test]
    fn an_error_in_other_axes_is_the_same_displacement() {
        let e = Iso::new(Vec3::new(0.001, 0.002, -0.003), Vec3::new(0.01, 0.0, 0.02));
        let a = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0);
        let b = UnitQuaternion::from_euler_angles(-0.5, 0.1, 0.4);
        let in_b = in_axes(&e, &a, &b);
        // The world displacement agrees, and going back gives the error again.
        assert!((b * in_b.translation.vector - a * e.translation.vector).norm() < 1e-15);
        let back = in_axes(&in_b, &b, &a);
        assert!((back.translation.vector - e.translation.vector).norm() < 1e-15);
        assert!(back.rotation.angle_to(&e.rotation) < 1e-12);
    }

    #[test]
    fn bad_settings_are_refused_by_name() {
        type Spoil = fn(&mut ServoConfig);
        let cases: [(Spoil, &str); 3] = [
            (|c| c.gain = 1.5, "noise.servo.gain"),
            (|c| c.max_iterations = 0, "noise.servo.max_iterations"),
            (|c| c.threshold_m = 0.0, "noise.servo.threshold_m"),
        ];
        for (spoil, field) in cases {
            let mut bad = ServoConfig::default();
            spoil(&mut bad);
            let err = bad.validate("noise.servo").unwrap_err().to_string();
            assert!(err.contains(field), "{err}");
        }
        assert!(ServoConfig::default().validate("noise.servo").is_ok());
    }
}
