//! Peg-in-Hole: insertion physics, determinism and bad input.

use bottlegym_env::math::Iso;
use bottlegym_env::peg_in_hole::{PegInHoleMotion, PegInHoleNoise, TraceSample};
use bottlegym_env::{Env, EnvError, PegInHole, PegInHoleConfig};

use crate::common::{assert_each_names_field, assert_repeatable, distinct_draws};

fn default_env() -> PegInHole {
    PegInHole::new(PegInHoleConfig::default()).unwrap()
}

fn noiseless_config() -> PegInHoleConfig {
    PegInHoleConfig {
        noise: PegInHoleNoise::none(),
        ..Default::default()
    }
}

fn noiseless() -> PegInHole {
    PegInHole::new(noiseless_config()).unwrap()
}

/// Runs the action with the perceived hole offset by `dx` along the hole's x axis.
fn with_lateral_error(env: &mut PegInHole, action: [f64; 2], dx: f64) -> bottlegym_env::PegInHoleOutcome {
    let perceived = env.task().true_hole() * Iso::translation(dx, 0.0, 0.0);
    let bottle = env.task().nominal_bottle_in_gripper();
    env.task_mut().simulate(&action, &perceived, &bottle, None).unwrap()
}

#[test]
fn an_aligned_insertion_succeeds_with_small_forces() {
    let mut env = noiseless();
    let (_obs, _) = env.reset(Some(0)).unwrap();
    let step = env.step(&[0.0, 0.0]).unwrap();
    let o = &step.info.outcome;
    assert!(o.success, "{o:?}");
    assert!(o.max_force_n < 3.0, "max force {} N", o.max_force_n);
    assert!(!o.diverged && step.terminated && !step.truncated);
    assert_eq!(step.reward, 1.0);
    // The bottle went as deep as planned: one stroke below the hole plane.
    let stroke = env.config().motion.insertion_stroke_m;
    assert!(
        (o.bottle_depth_m - stroke).abs() < 1e-3,
        "depth {} for a {stroke} m stroke",
        o.bottle_depth_m
    );
}

#[test]
fn a_fixed_end_depth_brings_every_start_height_to_the_same_depth() {
    // With the stroke a start 10 mm higher ends 10 mm shallower; with an end depth both end at
    // it, measured by the physics (the bottle's bottom centre in the true hole frame).
    let depth_at = |end_depth: Option<f64>, x: f64| {
        let mut config = noiseless_config();
        config.motion.insertion_end_depth_m = end_depth;
        let mut env = PegInHole::new(config).unwrap();
        env.reset(Some(0)).unwrap();
        let o = env.step(&[x, 0.0]).unwrap().info.outcome;
        assert!(o.success, "{o:?}");
        o.bottle_depth_m
    };
    let (low, high) = (depth_at(None, -0.005), depth_at(None, 0.005));
    assert!((low - high - 0.01).abs() < 1e-3, "stroke: {low} vs {high}");
    for x in [-0.005, 0.005] {
        let d = depth_at(Some(0.03), x);
        assert!((d - 0.03).abs() < 1e-3, "end depth 30 mm from x = {x}: {d}");
    }
    // The hole frame's plane 10 mm below the dividers' top: Xpih = 0 and the 0.05 m approach
    // from it are the dividers' Xpih = −10 mm from a 0.04 m approach, to the last bit.
    let shifted = |offset: Option<f64>, approach: f64, x: f64| {
        let mut config = noiseless_config();
        config.motion.hole_plane_offset_m = offset;
        config.motion.approach_height_m = approach;
        let mut env = PegInHole::new(config).unwrap();
        // The observation is the hole seen from the gripper's start, which the plane moves too.
        let (observation, _) = env.reset(Some(3)).unwrap();
        (observation, env.step(&[x, 0.2]).unwrap().info.outcome)
    };
    let offset = -0.01;
    let ((obs_a, a), (obs_b, b)) = (
        shifted(Some(offset), 0.05, 0.0),
        shifted(None, 0.05 + offset, 0.0 + offset),
    );
    assert_eq!(obs_a, obs_b);
    assert_eq!(a.bottle_depth_m.to_bits(), b.bottle_depth_m.to_bits(), "{a:?} {b:?}");
    assert_eq!(a.max_force_n.to_bits(), b.max_force_n.to_bits());
    let higher = shifted(Some(0.01), 0.05, 0.0).1.bottle_depth_m;
    assert!(
        (higher - shifted(None, 0.05, 0.0).1.bottle_depth_m + 0.01).abs() < 1e-3,
        "{higher}"
    );
    // Out of range, named with the bound: the plane's ±3 cm, the end depth's cell.
    let offset: fn(&mut PegInHoleMotion) = |m| m.hole_plane_offset_m = Some(0.05);
    let end_depth: fn(&mut PegInHoleMotion) = |m| m.insertion_end_depth_m = Some(0.07);
    for (set, field, bound) in [
        (offset, "motion.hole_plane_offset_m", "0.03"),
        (end_depth, "motion.insertion_end_depth_m", "max_depth_m"),
    ] {
        let mut bad = PegInHoleConfig::default();
        set(&mut bad.motion);
        let err = bad.validate().unwrap_err().to_string();
        assert!(err.contains(field) && err.contains(bound), "{err}");
    }
}

#[test]
fn a_five_millimetre_lateral_error_fails_or_pushes_hard() {
    let mut env = noiseless();
    let o = with_lateral_error(&mut env, [0.0, 0.0], 0.005);
    assert!(!o.success || o.max_force_n > 20.0, "{o:?}");
    // Pushing the crate is the real robot's sign of force (paper §4.4).
    assert!(
        o.crate_displacement_m > 1e-3,
        "crate moved {} m",
        o.crate_displacement_m
    );
}

#[test]
fn the_peak_force_grows_with_the_lateral_error() {
    let mut env = noiseless();
    let errors = [0.0, 0.002, 0.003, 0.004, 0.005, 0.007];
    let forces: Vec<f64> = errors
        .iter()
        .map(|&dx| with_lateral_error(&mut env, [0.0, 0.0], dx).max_force_n)
        .collect();
    // Within the 2.5 mm clearance nothing touches; beyond it the force rises with the overlap.
    assert!(forces[0] < 1.0 && forces[1] < 1.0, "{forces:?}");
    for w in forces[2..].windows(2) {
        assert!(w[1] > w[0], "force does not grow with the error: {forces:?}");
    }
    assert!(forces[2] > 1.0, "{forces:?}");
}

#[test]
fn the_crate_rests_until_the_bottle_touches_it() {
    let mut env = noiseless();
    let hole = env.task().true_hole();
    let bottle = env.task().nominal_bottle_in_gripper();
    let mut trace: Vec<TraceSample> = Vec::new();
    env.task_mut()
        .simulate(&[0.0, 0.0], &hole, &bottle, Some(&mut trace))
        .unwrap();
    let first = trace[0].crate_pose;
    for s in &trace {
        let drift = (s.crate_pose.translation.vector - first.translation.vector).norm();
        assert!(drift < 1e-5, "crate drifted {drift} m at t = {}", s.t_s);
    }
}

#[test]
fn the_same_seed_gives_bit_identical_outcomes_across_runs_and_threads() {
    let actions = (0..4).map(|k| vec![0.002 * k as f64, 0.1 * k as f64]).collect();
    assert_repeatable(default_env, 42, actions);
}

#[test]
fn different_seeds_draw_different_noise() {
    let [a, b, c] = distinct_draws(&mut default_env());
    assert_ne!(a.perceived_hole, b.perceived_hole);
    assert_ne!(b.perceived_hole, c.perceived_hole);
    // The truth is the same in every episode.
    assert_eq!(a.true_hole, b.true_hole);
}

#[test]
fn the_observation_is_the_perceived_hole_in_the_gripper_frame() {
    let mut env = default_env();
    let (obs, info) = env.reset(Some(3)).unwrap();
    let g = Iso::from(&info.gripper_start);
    let h = Iso::from(&info.perceived_hole);
    let expected = bottlegym_env::math::PoseRecord::from(&(g.inverse() * h)).to_array();
    for (a, b) in obs.iter().zip(expected) {
        assert!((a - b).abs() < 1e-12, "{obs:?} vs {expected:?}");
    }
    assert!(env.observation_space().contains(&obs));
}

#[test]
fn bad_actions_are_rejected_with_the_field_and_range() {
    let mut env = noiseless();
    assert_eq!(env.step(&[0.0, 0.0]).unwrap_err(), EnvError::ResetNeeded);
    env.reset(Some(0)).unwrap();
    for (action, field) in [
        (vec![f64::NAN, 0.0], "x_pih_m"),
        (vec![0.0, f64::INFINITY], "phi_pih_rad"),
        (vec![0.031, 0.0], "x_pih_m"),
        (vec![0.0, -0.8], "phi_pih_rad"),
    ] {
        let e = env.step(&action).unwrap_err();
        assert!(matches!(e, EnvError::InvalidAction { .. }), "{e}");
        let msg = e.to_string();
        assert!(msg.contains(field) && msg.contains('['), "{msg}");
    }
    let e = env.step(&[0.0]).unwrap_err();
    assert!(
        matches!(
            e,
            EnvError::ActionShape {
                expected: 2,
                got: 1,
                ..
            }
        ),
        "{e}"
    );
    // A rejected action leaves the episode running; after the step it is over.
    env.step(&[0.0, 0.0]).unwrap();
    assert_eq!(env.step(&[0.0, 0.0]).unwrap_err(), EnvError::ResetNeeded);
}

#[test]
fn bad_configurations_name_the_field() {
    assert_each_names_field(
        PegInHoleConfig::from_toml_str,
        &[
            (
                "[scene.deposit_crate]\nclearance_m = -0.001",
                "scene.deposit_crate.clearance_m",
            ),
            ("[scene.bottle]\nmass_kg = 0.0", "scene.bottle.mass_kg"),
            ("[scene.physics]\ndt_s = 0.0", "scene.physics.dt_s"),
            (
                "[noise.hole]\nposition_sigma_m = -1.0\nrotation_sigma_deg = 3.0",
                "noise.hole.position_sigma_m",
            ),
            (
                "[success]\nmin_depth_m = 0.05\nmax_depth_m = 0.01",
                "success.max_depth_m",
            ),
            ("[motion]\nspeed_m_per_s = nan", "motion.speed_m_per_s"),
        ],
    );
    let e = PegInHoleConfig::from_toml_str("[noise]\nmodel = \"gaussian\"").unwrap_err();
    assert!(matches!(e, EnvError::ConfigParse(_)), "{e}");
    let e = PegInHoleConfig::from_toml_str("bogus = 1").unwrap_err();
    assert!(e.to_string().contains("bogus"), "{e}");
    let bad = PegInHoleConfig {
        scene: bottlegym_env::SceneConfig {
            physics: bottlegym_env::scene_config::PhysicsConfig {
                substeps: 0,
                ..Default::default()
            },
            ..Default::default()
        },
        ..Default::default()
    };
    let e = PegInHole::new(bad).err().expect("substeps = 0 must be rejected");
    assert!(e.to_string().contains("scene.physics.substeps"), "{e}");
}

#[test]
fn divergence_ends_the_episode_with_a_flag_not_a_crash() {
    // The detector must tell a body moving faster than the threshold from one that does not:
    // below the arm's own speed (0.1 m/s here) every episode counts as diverged, within its
    // first steps, and the plumbing reports it as truncation with a finite observation, zero
    // reward and no made-up readings; just above the fastest the bottle moves, none does.
    let run = |threshold: f64| {
        let mut cfg = noiseless_config();
        cfg.scene.physics.divergence_speed_m_per_s = threshold;
        let mut env = PegInHole::new(cfg).unwrap();
        env.reset(Some(0)).unwrap();
        env.step(&[0.0, 0.0]).unwrap()
    };
    let whole = run(10.0);
    assert!(!whole.info.outcome.diverged && whole.terminated);
    let s = run(1e-4);
    let o = &s.info.outcome;
    assert!(o.diverged && s.truncated && !s.terminated);
    assert!(!o.success);
    assert_eq!(s.reward, 0.0);
    assert!(s.observation.iter().all(|v| v.is_finite()));
    assert!(
        o.steps < whole.info.outcome.steps / 10,
        "stopped after {} of {} steps",
        o.steps,
        whole.info.outcome.steps
    );
    // The bottle's readings are unknown (NaN), not the last pose's; the crate's stay measured.
    assert!(
        o.bottle_depth_m.is_nan() && o.bottle_lateral_m.is_nan() && o.bottle_tilt_rad.is_nan(),
        "{o:?}"
    );
    assert!(o.crate_displacement_m.is_finite(), "{o:?}");
    // The path's fastest point is 0.1 m/s plus the turn's; twice that never trips the detector.
    let calm = run(0.3);
    assert!(!calm.info.outcome.diverged, "{:?}", calm.info.outcome);
    assert_eq!(calm.info.outcome.steps, whole.info.outcome.steps);
}

#[test]
fn the_force_penalty_lowers_the_reward_of_a_forceful_success() {
    let mut cfg = PegInHoleConfig::default();
    cfg.reward.force_penalty = 1.0;
    let mut env = PegInHole::new(cfg).unwrap();
    let mut seen = false;
    for seed in 0..20 {
        env.reset(Some(seed)).unwrap();
        let s = env.step(&[0.0, 0.0]).unwrap();
        let o = &s.info.outcome;
        let expected = f64::from(u8::from(o.success)) - o.max_force_n / 150.0;
        assert!((s.reward - expected).abs() < 1e-12);
        seen |= o.success && o.max_force_n > 1.0;
    }
    assert!(seen, "no forceful success among 20 noisy episodes");
}

#[test]
fn each_failure_names_the_first_success_condition_it_missed() {
    use bottlegym_env::peg_in_hole::PegInHoleFailure as F;
    use std::collections::BTreeSet;
    let mut seen = BTreeSet::new();
    for preset in [bottlegym_env::Preset::Paper, bottlegym_env::Preset::V0] {
        let mut env = PegInHole::new(PegInHoleConfig::preset(preset)).unwrap();
        let s = env.config().success;
        for (k, action) in [[0.0035, 0.09], [-0.03, -0.7], [0.03, 0.7], [-0.01, -0.5], [0.02, 0.0]]
            .iter()
            .enumerate()
        {
            for seed in 0..8 {
                env.reset(Some(100 * k as u64 + seed)).unwrap();
                let o = env.step(action).unwrap().info.outcome;
                assert_eq!(o.success, o.failure == F::None, "{o:?}");
                let deep_enough = o.bottle_depth_m >= s.min_depth_m;
                match o.failure {
                    F::None | F::Diverged => {}
                    // No arm in these presets: nothing can be out of its reach.
                    F::Unreachable => panic!("unreachable without an arm: {o:?}"),
                    F::Stopped => assert!(o.stopped, "{o:?}"),
                    F::Stuck => assert!(!o.stopped && !deep_enough, "{o:?}"),
                    // Neither preset releases the bottle, so the depth bound is `max_depth_m`.
                    F::TooDeep => assert!(!o.stopped && o.bottle_depth_m > s.max_depth_m, "{o:?}"),
                    F::OffAxis => assert!(deep_enough && o.bottle_lateral_m > s.max_lateral_m, "{o:?}"),
                    F::Tilted => assert!(
                        deep_enough
                            && o.bottle_lateral_m <= s.max_lateral_m
                            && o.bottle_tilt_rad > s.max_tilt_deg.to_radians(),
                        "{o:?}"
                    ),
                }
                seen.insert(o.failure.as_str());
            }
        }
    }
    // The cases above reach success, the stop and a bottle stuck on the edge at least.
    for cause in ["none", "stopped", "stuck"] {
        assert!(seen.contains(cause), "{cause} never occurred: {seen:?}");
    }
}

#[test]
fn the_template_world_is_public_and_at_rest() {
    // Every episode starts from a copy of it: the crate settled, the bottle hanging still.
    for preset in [bottlegym_env::Preset::Paper, bottlegym_env::Preset::V0] {
        let env = PegInHole::new(PegInHoleConfig::preset(preset)).unwrap();
        let world = env.task().template();
        let dynamic: Vec<_> = world.bodies().iter().filter(|(_, b)| b.is_dynamic()).collect();
        assert!(dynamic.len() >= 2, "crate and bottle: {}", dynamic.len());
        for (_, b) in dynamic {
            assert!(
                b.linvel().length() < 1e-3 && b.angvel().length() < 1e-2,
                "{:?}",
                b.linvel()
            );
        }
    }
}

#[test]
fn a_rotation_error_about_a_lever_moves_the_hole_by_the_chord() {
    use bottlegym_env::math::Vec3;
    use bottlegym_env::peg_in_hole::HoleErrorFrame;
    let task_with = |frame: HoleErrorFrame| {
        let mut config = PegInHoleConfig::default();
        config.noise.hole_error_frame = frame;
        PegInHole::new(config).unwrap()
    };
    let hole_env = task_with(HoleErrorFrame::Hole);
    let true_hole = hole_env.task().true_hole();
    // From the hole towards the crate's origin, in the hole frame.
    let towards = (true_hole.inverse() * task_with(HoleErrorFrame::Crate).task().true_hole())
        .translation
        .vector;
    let hole_in_crate = hole_env.task().assets().crate_geometry.hole_in_crate;
    let crate_lever = hole_in_crate.translation.vector.norm();
    assert!(towards.norm() < 1e-12, "both frames see one true hole");
    // A rotation of theta about an axis perpendicular to the lever moves the hole by the chord
    // 2 L sin(theta/2) (a rigid rotation about the pivot); §3.3's 2.5 mm at 0.8 deg needs 0.18 m.
    let lever_dir = -hole_in_crate.translation.vector.normalize();
    let axis = lever_dir.cross(&Vec3::z()).normalize();
    let theta = 0.8f64.to_radians();
    let error = Iso::rotation(axis * theta);
    let moved = |frame: HoleErrorFrame| {
        let p = task_with(frame).task().perceived_hole(&error);
        (true_hole.inverse() * p).translation.vector
    };
    for lever in [0.05, 0.18, 0.3] {
        let chord = moved(HoleErrorFrame::LeverM(lever)).norm();
        let expected = 2.0 * lever * (theta / 2.0).sin();
        assert!((chord - expected).abs() < 1e-12, "lever {lever}: {chord} vs {expected}");
    }
    assert!((2.0 * 0.18 * (theta / 2.0).sin() - 0.0025).abs() < 1e-4);
    // Its ends are the two named frames.
    assert_eq!(moved(HoleErrorFrame::LeverM(0.0)), moved(HoleErrorFrame::Hole));
    assert!((moved(HoleErrorFrame::LeverM(crate_lever)) - moved(HoleErrorFrame::Crate)).norm() < 1e-12);
    let parsed = PegInHoleConfig::from_toml_str("[noise]\nhole_error_frame = { lever_m = 0.18 }\n").unwrap();
    assert_eq!(parsed.noise.hole_error_frame, HoleErrorFrame::LeverM(0.18));
    let err = PegInHoleConfig::from_toml_str("[noise]\nhole_error_frame = { lever_m = 0.5 }\n")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("noise.hole_error_frame.lever_m") && err.contains("0.3"),
        "{err}"
    );
}
