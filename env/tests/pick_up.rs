//! Pick-Up: grasp outcomes from the physics, the resting bottle, determinism and bad input.

use bottlegym_env::math::Iso;
use bottlegym_env::pick_up::{PickUpNoise, PickUpTraceSample};
use bottlegym_env::{Env, EnvError, FailureCause, PickUp, PickUpConfig, PickUpOutcome};

use crate::common::{assert_each_names_field, assert_repeatable, distinct_draws};

fn default_env() -> PickUp {
    PickUp::new(PickUpConfig::default()).unwrap()
}

fn noiseless_config() -> PickUpConfig {
    PickUpConfig {
        noise: PickUpNoise::none(),
        ..Default::default()
    }
}

/// A noiseless environment whose Hpu bounds are widened to ±6 cm, so that the fork can be put on
/// the shoulder or above the crown.
fn noiseless() -> PickUp {
    let mut cfg = noiseless_config();
    cfg.action_bounds.h_pu_m = [-0.06, 0.06];
    PickUp::new(cfg).unwrap()
}

fn run(env: &mut PickUp, h: f64, x: f64, phi_deg: f64) -> PickUpOutcome {
    let bottle = env.task().true_bottle();
    env.task_mut()
        .simulate(&[h, x, phi_deg.to_radians()], &bottle, &Iso::identity(), None)
        .unwrap()
}

#[test]
fn a_central_grasp_succeeds_with_a_high_score() {
    // Neck just in front of the palm, fork 2.5 mm above the neck plane, tips raised 5°.
    let mut env = noiseless();
    let o = run(&mut env, 0.0025, -0.036, -5.0);
    assert!(o.success && o.failure == FailureCause::None, "{o:?}");
    assert!(o.grasp_score > 0.8, "grasp score {}", o.grasp_score);
    assert!(
        o.bottle_lift_m > 0.28,
        "lifted only {} m of the planned 0.3 m",
        o.bottle_lift_m
    );
}

#[test]
fn a_gripper_that_never_reaches_the_neck_misses() {
    let mut env = noiseless();
    let o = run(&mut env, 0.0025, 0.0, 0.0);
    assert_eq!(o.failure, FailureCause::Missed, "{o:?}");
    assert_eq!(o.grasp_score, 0.0);
    assert!(
        o.bottle_displacement_m < 1e-4,
        "the bottle moved {} m",
        o.bottle_displacement_m
    );
}

#[test]
fn a_fork_on_the_shoulder_tips_the_bottle_and_one_above_the_crown_misses_it() {
    let mut env = noiseless();
    let low = run(&mut env, -0.045, -0.0275, 0.0);
    assert!(
        matches!(low.failure, FailureCause::Tipped | FailureCause::PushedAway),
        "{low:?}"
    );
    let high = run(&mut env, 0.03, -0.0275, 0.0);
    assert_eq!(high.failure, FailureCause::Missed, "{high:?}");
}

#[test]
fn tilting_the_tips_down_lets_the_bottle_slip_through() {
    let mut env = noiseless();
    let o = run(&mut env, 0.0025, -0.0275, 40.0);
    assert_eq!(o.failure, FailureCause::Slipped, "{o:?}");
    assert!(o.max_lift_m > 0.05, "it was never lifted: {o:?}");
}

#[test]
fn a_large_overshoot_pushes_the_bottle() {
    let mut env = noiseless();
    let gentle = run(&mut env, 0.0, -0.036, 0.0);
    let overshoot = run(&mut env, 0.0, -0.06, 0.0);
    // The palm reaches 10 mm past the neck axis: it shoves the bottle along the table.
    assert!(overshoot.bottle_displacement_m > 0.02, "{overshoot:?}");
    assert!(
        overshoot.bottle_displacement_m > 2.0 * gentle.bottle_displacement_m,
        "{gentle:?} vs {overshoot:?}"
    );
}

#[test]
fn the_bottle_rests_on_the_table_before_the_gripper_arrives() {
    let mut env = noiseless();
    let rest = env.task().true_bottle();
    // Settling in the template moved it by far less than 0.1 mm from where it was put.
    assert!(
        rest.translation.vector.norm() < 1e-4,
        "settled at {:?}",
        rest.translation.vector
    );
    let mut trace: Vec<PickUpTraceSample> = Vec::new();
    env.task_mut()
        .simulate(&[0.0025, 0.0, 0.0], &rest, &Iso::identity(), Some(&mut trace))
        .unwrap();
    for s in &trace {
        let drift = (s.bottle.translation.vector - rest.translation.vector).norm();
        assert!(drift < 1e-4, "the bottle drifted {drift} m at t = {}", s.t_s);
    }
}

#[test]
fn the_same_seed_gives_bit_identical_outcomes_across_runs_and_threads() {
    let actions = (0..3)
        .map(|k| vec![0.0025, -0.0275 - 0.003 * k as f64, -0.13])
        .collect();
    assert_repeatable(default_env, 7, actions);
}

#[test]
fn different_seeds_draw_different_noise_on_positions_only() {
    let [a, b, _] = distinct_draws(&mut default_env());
    assert_ne!(a.perceived_bottle, b.perceived_bottle);
    assert_ne!(a.gripper_error, b.gripper_error);
    // Rotations are not perturbed (paper §3.3).
    assert_eq!(
        a.perceived_bottle.rotation_vector_rad,
        a.true_bottle.rotation_vector_rad
    );
    assert_eq!(a.gripper_error.rotation_vector_rad, [0.0; 3]);
}

#[test]
fn bad_actions_and_configurations_are_rejected_with_the_field() {
    let mut env = default_env();
    assert_eq!(env.step(&[0.0, -0.03, 0.0]).unwrap_err(), EnvError::ResetNeeded);
    env.reset(Some(0)).unwrap();
    for (action, field) in [
        (vec![0.03, -0.03, 0.0], "h_pu_m"),
        (vec![0.0, 0.01, 0.0], "x_pu_m"),
        (vec![0.0, -0.03, f64::NAN], "phi_pu_rad"),
        (vec![f64::NEG_INFINITY, -0.03, 0.0], "h_pu_m"),
    ] {
        let e = env.step(&action).unwrap_err().to_string();
        assert!(e.contains(field), "{action:?}: {e}");
    }
    assert!(matches!(
        env.step(&[0.0, 0.0]),
        Err(EnvError::ActionShape {
            expected: 3,
            got: 2,
            ..
        })
    ));
    assert_each_names_field(
        PickUpConfig::from_toml_str,
        &[
            ("[motion]\nneck_plane_height_m = 0.1", "motion.neck_plane_height_m"),
            ("[scene.fork]\ngap_m = 0.0", "scene.fork.gap_m"),
            ("[action_bounds]\nx_pu_m = [0.0, -0.06]", "action_bounds.x_pu_m"),
            (
                "[noise.bottle]\nposition_sigma_m = -0.002\nrotation_sigma_deg = 0.0",
                "noise.bottle.position_sigma_m",
            ),
        ],
    );
}

#[test]
fn deciding_failures_early_gives_the_outcomes_of_the_whole_path() {
    // Noisy episodes over the action box, each run once stopped early and once in full.
    let full_cfg = PickUpConfig {
        early_stop: false,
        ..Default::default()
    };
    let mut early = default_env();
    let mut full = PickUp::new(full_cfg).unwrap();
    let (mut early_steps, mut full_steps, mut failures) = (0u64, 0u64, 0u32);
    for i in 0..36u64 {
        let action = [
            -0.02 + 0.04 * ((i * 7) % 9) as f64 / 8.0,
            -0.06 + 0.06 * ((i * 5) % 7) as f64 / 6.0,
            (-45.0 + 90.0 * (i % 6) as f64 / 5.0).to_radians(),
        ];
        early.reset(Some(i)).unwrap();
        full.reset(Some(i)).unwrap();
        let a = early.step(&action).unwrap().info.outcome;
        let b = full.step(&action).unwrap().info.outcome;
        assert_eq!(
            (a.success, a.failure, a.grasp_score.to_bits()),
            (b.success, b.failure, b.grasp_score.to_bits()),
            "{action:?}: early {a:?} full {b:?}"
        );
        if a.success {
            assert_eq!(a, b, "a success is never cut short");
        } else {
            failures += 1;
        }
        early_steps += u64::from(a.steps);
        full_steps += u64::from(b.steps);
    }
    assert!(failures >= 10, "only {failures} failures");
    assert!(
        early_steps * 10 < full_steps * 9,
        "early stopping saved too little: {early_steps} of {full_steps} steps"
    );
}

#[test]
fn the_grasp_score_s_scales_act_on_its_own_two_terms() {
    // d and θ read independently from the episode's last poses (the bottle's axis met at the
    // TCP's height, against the ideal neck at x = −gap/2), then G for each pair of scales
    // rebuilt from them: a scale applied to the wrong term, or not at all, fails.
    let action = [0.0025, -0.03, (-10.0f64).to_radians()];
    let episode = |length: Option<f64>, angle: Option<f64>| {
        let mut cfg = noiseless_config();
        cfg.reward.grasp_score_length_m = length;
        cfg.reward.grasp_score_angle_deg = angle;
        let mut env = PickUp::new(cfg).unwrap();
        let bottle = env.task().true_bottle();
        let mut trace: Vec<PickUpTraceSample> = Vec::new();
        let o = env
            .task_mut()
            .simulate(&action, &bottle, &Iso::identity(), Some(&mut trace))
            .unwrap();
        (o, *trace.last().unwrap())
    };
    let (base, last) = episode(None, None);
    assert!(base.success, "{base:?}");
    let fork = PickUpConfig::default().scene.fork;
    let rel = last.gripper.inverse() * last.bottle;
    let axis = rel.rotation * nalgebra::Vector3::z();
    let at_tcp = rel.translation.vector - axis * (rel.translation.vector.z / axis.z);
    let d = (at_tcp.x + fork.gap_m / 2.0).hypot(at_tcp.y);
    let theta = axis.z.acos();
    assert!(
        d > 1e-4 && theta > 1e-3,
        "a case with both terms below 1: d {d}, θ {theta}"
    );
    let expected =
        |d0: f64, theta0_deg: f64| (1.0 - d / d0).max(0.0) * (1.0 - theta / theta0_deg.to_radians()).max(0.0);
    assert!((base.grasp_score - expected(fork.prong_length_m, 45.0)).abs() < 1e-9);
    for (length, angle) in [
        (0.06, 45.0),
        (fork.prong_length_m, 20.0),
        (0.015, 80.0),
        (0.5 * d, 45.0),
    ] {
        let (o, _) = episode(Some(length), Some(angle));
        let want = expected(length, angle);
        assert!(
            (o.grasp_score - want).abs() < 1e-9,
            "d₀ {length}, θ₀ {angle}: G {} against {want}",
            o.grasp_score
        );
    }
}

#[test]
fn the_grasp_score_s_scales_are_validated() {
    for (length, angle, field) in [
        (Some(0.0), None, "reward.grasp_score_length_m"),
        (Some(0.3), None, "reward.grasp_score_length_m"),
        (None, Some(f64::NAN), "reward.grasp_score_angle_deg"),
        (None, Some(120.0), "reward.grasp_score_angle_deg"),
    ] {
        let mut cfg = PickUpConfig::default();
        cfg.reward.grasp_score_length_m = length;
        cfg.reward.grasp_score_angle_deg = angle;
        let err = PickUp::new(cfg).err().expect("rejected").to_string();
        assert!(err.contains(field), "{err}");
    }
}
