//! `noise.model = "servo"`: the frames as the visual servo's last marker readings leave them.

use bottlegym_env::prelude::*;
use bottlegym_env::record::ToRecord;

const SERVO: &str = "[noise]\nmodel = \"servo\"\n";

fn peg_in_hole(extra: &str) -> PegInHole {
    PegInHole::new(PegInHoleConfig::from_toml_str_over(&format!("{SERVO}{extra}"), Preset::Paper).unwrap()).unwrap()
}

/// Every servo episode's info carries the loop's record, the loop stopped below its threshold,
/// and the perceived hole is off by millimetres, as the marker study measured the detector at the
/// camera's distance (3.7 mm median position error between 0.77 and 1.03 m).
#[test]
fn a_servo_episode_reports_its_loop_and_perceives_within_millimetres() {
    let mut env = peg_in_hole("");
    let mut squares = 0.0;
    let n = 60;
    for seed in 0..n {
        let (_, perception) = env.reset(Some(seed)).unwrap();
        let servo = perception.servo.expect("servo's report");
        assert!(servo.iterations >= 1 && servo.lost_readings == 0, "{servo:?}");
        assert!(servo.final_distance_m < 0.005, "{servo:?}");
        let error: Vec<f64> = (0..3)
            .map(|i| perception.perceived_hole.translation_m[i] - perception.true_hole.translation_m[i])
            .collect();
        squares += error.iter().map(|e| e * e).sum::<f64>();
        let record = perception.to_record();
        for key in [
            "servo_iterations",
            "servo_lost_readings",
            "servo_final_distance_m",
            "servo_residual_m",
        ] {
            assert!(record.get(key).is_some(), "{key} missing");
        }
    }
    let rms = (squares / (3.0 * n as f64)).sqrt();
    assert!((0.0008..0.006).contains(&rms), "RMS per axis {rms}");
}

#[test]
fn the_same_seed_reads_the_same_frames_and_another_seed_others() {
    let mut env = peg_in_hole("");
    let a = env.reset(Some(5)).unwrap().1;
    let b = env.reset(Some(5)).unwrap().1;
    let c = env.reset(Some(6)).unwrap().1;
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    assert_ne!(a.perceived_hole, c.perceived_hole);
}

/// A tighter threshold takes more steps to reach (the steps halve the distance); the loop never
/// reports having stopped above its threshold unless it ran out of iterations.
#[test]
fn a_tighter_threshold_takes_more_steps() {
    let mean_iterations = |threshold: f64| {
        let mut env = peg_in_hole(&format!("[noise.servo]\nthreshold_m = {threshold}\n"));
        let runs: Vec<_> = (0..40).map(|s| env.reset(Some(s)).unwrap().1.servo.unwrap()).collect();
        for r in &runs {
            assert!(r.final_distance_m < threshold || r.iterations == 50, "{r:?}");
        }
        runs.iter().map(|r| f64::from(r.iterations)).sum::<f64>() / runs.len() as f64
    };
    let (loose, tight) = (mean_iterations(0.02), mean_iterations(0.003));
    assert!(tight > loose + 1.0, "tight {tight}, loose {loose}");
}

/// Pick-Up servos on the bottle's ALVAR markers: its perceived bottle moves, its rotation does
/// not (the action's rotation is predefined, §3.3), and the gripper's error is a translation.
#[test]
fn pick_up_servo_perturbs_positions_only() {
    let config = PickUpConfig::from_toml_str_over(SERVO, Preset::Paper).unwrap();
    let mut env = PickUp::new(config).unwrap();
    for seed in 0..10 {
        let (_, p) = env.reset(Some(seed)).unwrap();
        assert!(p.servo.is_some());
        assert_ne!(p.perceived_bottle.translation_m, p.true_bottle.translation_m);
        assert_eq!(
            p.perceived_bottle.rotation_vector_rad,
            p.true_bottle.rotation_vector_rad
        );
        assert_eq!(p.gripper_error.rotation_vector_rad, [0.0; 3]);
    }
}

#[test]
fn bad_servo_settings_name_the_field() {
    let err =
        PegInHoleConfig::from_toml_str_over(&format!("{SERVO}[noise.servo]\ngain = 2.0\n"), Preset::Paper).unwrap_err();
    assert!(err.to_string().contains("noise.servo.gain"), "{err}");
    let err = PickUpConfig::from_toml_str_over(&format!("{SERVO}[noise.servo]\nthreshold_m = 0.5\n"), Preset::Paper)
        .unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("noise.servo.threshold_m") && text.contains("(0, 0.1]"),
        "{text}"
    );
}

/// The other noise models carry no servo record (that their draws are unchanged is
/// `outcome_check`'s comparison of whole dumps).
#[test]
fn other_models_have_no_servo_record() {
    let mut env = PegInHole::new(PegInHoleConfig::preset(Preset::Paper)).unwrap();
    assert!(env.reset(Some(0)).unwrap().1.servo.is_none());
}
