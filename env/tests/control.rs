//! The closed-loop environments against physics and against the one-step environments.

use bottlegym_env::control::{ControlConfig, PaperPrimitive};
use bottlegym_env::prelude::*;
use bottlegym_env::scene_config::ArmModel;
use bottlegym_env::{PegInHoleControl, PickUpControl};
use rand::{Rng, SeedableRng};

use crate::common::{PairedDifference, step_seed, successes};

fn pih(preset: Preset, toml: &str) -> PegInHoleControl {
    let base = ControlConfig::with_task(PegInHoleConfig::preset(preset));
    PegInHoleControl::new(ControlConfig::from_toml_str_over(toml, &base).unwrap()).unwrap()
}

fn pick_up(preset: Preset, toml: &str) -> PickUpControl {
    let base = ControlConfig::with_task(PickUpConfig::preset(preset));
    PickUpControl::new(ControlConfig::from_toml_str_over(toml, &base).unwrap()).unwrap()
}

/// Runs the paper's primitive with `params` to the episode's end; returns whether it succeeded.
fn run_primitive<T: bottlegym_env::control::ControlTask>(
    env: &mut bottlegym_env::control::ControlEnv<T>,
    seed: u64,
    params: &[f64],
) -> (bool, &'static str) {
    env.reset(Some(seed)).unwrap();
    let mut policy = PaperPrimitive::new(params);
    policy.plan(env).unwrap();
    loop {
        let step = env.step(&policy.act()).unwrap();
        if step.terminated || step.truncated {
            return (step.info.success, step.info.failure_cause);
        }
    }
}

/// The two rates differ by less than two standard errors of their difference (paired episodes:
/// the standard error of the mean of the per-seed differences).
fn assert_same_rate(one: &[bool], control: &[bool], what: &str) {
    let n = one.len() as f64;
    let PairedDifference { diffs: d, mean, se } = PairedDifference::of(one, control);
    // At least one episode's worth, so that perfect agreement on a sample is not a zero bound.
    let bound = (2.0 * se).max(1.0 / n);
    let (a, b) = (successes(one), successes(control));
    assert!(
        mean.abs() <= bound,
        "{what}: one-step {a}/{n}, control {b}/{n}: difference {mean:.3} beyond {bound:.3}"
    );
    // And they are the same episodes, not only the same rate: most seeds agree.
    let agree = d.iter().filter(|x| **x == 0.0).count() as f64;
    assert!(agree >= 0.9 * n, "{what}: only {agree} of {n} seeds agree");
}

/// Per episode of `0..n`: the one-step action's success (`one_step`) and that of the paper's
/// primitive with `params` in the control env.
fn one_step_and_control<T: bottlegym_env::control::ControlTask>(
    ctl: &mut bottlegym_env::control::ControlEnv<T>,
    n: u64,
    params: &[f64],
    mut one_step: impl FnMut(u64) -> bool,
) -> (Vec<bool>, Vec<bool>) {
    (0..n)
        .map(|seed| (one_step(seed), run_primitive(ctl, seed, params).0))
        .unzip()
}

#[test]
fn the_paper_primitive_in_the_control_env_succeeds_as_often_as_the_one_step_action() {
    // Peg-in-Hole at the paper's optimum under its noise: about half succeed, so the test sees
    // both outcomes; and at a setting of the success map's edge.
    for params in [[0.0035, 5f64.to_radians()], [-0.01, (-30f64).to_radians()]] {
        let mut one = PegInHole::new(PegInHoleConfig::preset(Preset::Paper)).unwrap();
        let mut ctl = pih(Preset::Paper, "");
        let (a, b) = one_step_and_control(&mut ctl, 120, &params, |seed| {
            step_seed(&mut one, seed, &params).outcome.success
        });
        let k = successes(&a);
        assert!(
            k > 10 && k < 110,
            "{params:?}: {k} of 120 one-step successes: not a test of both outcomes"
        );
        assert_same_rate(&a, &b, &format!("Peg-in-Hole {params:?}"));
    }
    // Pick-Up near the paper's optimum and at a setting where many fail.
    for params in [
        [0.0025, -0.0275, (-7.5f64).to_radians()],
        [0.015, -0.01, 30f64.to_radians()],
    ] {
        let mut one = PickUp::new(PickUpConfig::preset(Preset::Paper)).unwrap();
        let mut ctl = pick_up(Preset::Paper, "");
        let (a, b) = one_step_and_control(&mut ctl, 60, &params, |seed| {
            step_seed(&mut one, seed, &params).outcome.success
        });
        assert_same_rate(&a, &b, &format!("Pick-Up {params:?}"));
    }
}

const QUIET: &str = "[noise]\nmodel = 'none'\n[control.jitter]\nposition_sigma_m = 0.0\nrotation_sigma_deg = 0.0\n\
                     [control.ft_noise]\nforce_sigma_n = 0.0\ntorque_sigma_nm = 0.0\n[control]\nobs_mode = 'state+ft'\n";

/// The index of observation component `name`.
fn index(env: &impl Env, name: &str) -> usize {
    env.observation_space().names.iter().position(|n| *n == name).unwrap()
}

#[test]
fn a_zero_action_keeps_the_bottle_still_and_the_wrist_reads_its_weight() {
    let mut env = pih(Preset::Paper, QUIET);
    let (obs0, _) = env.reset(Some(0)).unwrap();
    let mass = env.task().assets().bottle.mass_properties.mass();
    let weight = mass * 9.81;
    let fz = index(&env, "ft_fz_n");
    let mut last = obs0.clone();
    for _ in 0..40 {
        let step = env.step(&[0.0; 6]).unwrap();
        assert!(!step.terminated && !step.truncated);
        last = step.observation;
    }
    // The hole as seen from the TCP has not moved: neither has the TCP, and noise is off.
    assert!(
        (0..3).all(|i| (last[i] - obs0[i]).abs() < 1e-12),
        "{:?} vs {:?}",
        &last[..3],
        &obs0[..3]
    );
    // The bottle in the TCP frame (true) stays within 0.2 mm of where it hung.
    let ep = env.episode().unwrap();
    let bottle = ep.view().bodies().find(|b| b.role == BodyRole::Bottle).unwrap().pose;
    let grip = ep.view().bodies().find(|b| b.role == BodyRole::Gripper).unwrap().pose;
    let rel = grip.inverse() * bottle;
    let nominal = env.task().nominal_bottle_in_gripper();
    assert!(
        (rel.translation.vector - nominal.translation.vector).norm() < 2e-4,
        "the bottle moved by {:?} in the hand",
        rel.translation.vector - nominal.translation.vector
    );
    // The upright TCP carries the bottle's weight straight down, and nothing else.
    let ft = &last[fz - 2..fz + 1];
    assert!(
        (ft[2] + weight).abs() < 0.01 * weight,
        "F = {ft:?}, weight {weight:.3} N"
    );
    assert!(ft[0].hypot(ft[1]) < 0.01 * weight, "F = {ft:?}");
}

#[test]
fn a_push_into_a_divider_trips_the_protective_stop_and_reports_the_force() {
    let mut env = pih(Preset::Paper, QUIET);
    env.reset(Some(0)).unwrap();
    // Half a cell pitch along the hole's x: the bottle's axis above the divider.
    let pitch = env
        .task()
        .assets()
        .config
        .deposit_crate
        .pitch_m(&env.task().assets().config.bottle);
    let mut moved = 0.0;
    while moved < pitch / 2.0 - 1e-12 {
        let dx = (pitch / 2.0 - moved).min(0.005);
        let step = env.step(&[dx, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
        assert!(!step.terminated, "{:?}", step.info);
        moved += dx;
    }
    let mut last = None;
    for _ in 0..40 {
        let step = env.step(&[0.0, 0.0, -0.01, 0.0, 0.0, 0.0]).unwrap();
        if step.terminated || step.truncated {
            last = Some(step);
            break;
        }
    }
    let step = last.expect("the push never ended");
    assert!(step.terminated && !step.info.success);
    assert_eq!(step.info.failure_cause, "stopped");
    assert!(step.info.max_force_n > 150.0, "{}", step.info.max_force_n);
    // The bottle did not get past the divider's top: it stands on it.
    assert_eq!(step.info.state_cause, "stuck");
    assert!(env.step(&[0.0; 6]).is_err(), "the episode is over");
}

#[test]
fn the_wrist_reading_agrees_with_the_force_in_the_compliant_arms_springs() {
    // The `robot` preset's hand hangs on spring-damper motors behind the flange: under a steady
    // push, the force they apply to the hand (the joint solver's motor impulses) is the force
    // through the wrist, measured independently of the sensor's contacts and momenta.
    // (A success threshold no bottle reaches keeps the episode going on the floor.)
    let mut env = pih(
        Preset::Robot,
        &format!("{QUIET}[success]\nmin_depth_m = 0.45\nmax_depth_m = 0.5\n"),
    );
    assert_eq!(env.task().config().scene.compliance.model, ArmModel::Spring);
    env.reset(Some(0)).unwrap();
    let fz = index(&env, "ft_fz_n");
    // Lower the bottle straight into the hole (perception is exact) in 1 mm steps until it
    // stands on the cell's floor and pushes, then hold still: a flat, static contact.
    let mut pushing = false;
    for _ in 0..190 {
        let s = env.step(&[0.0, 0.0, -0.001, 0.0, 0.0, 0.0]).unwrap();
        assert!(!s.terminated, "{:?}", s.info);
        if s.info.max_force_n > 20.0 {
            pushing = true;
            break;
        }
    }
    assert!(pushing, "never touched");
    let mut obs = Vec::new();
    for _ in 0..10 {
        obs = env.step(&[0.0; 6]).unwrap().observation;
    }
    let world = env.episode().unwrap().world();
    let view = env.episode().unwrap().view();
    let flange = view.bodies().find(|b| b.role == BodyRole::Gripper).unwrap();
    let flange_body = world
        .bodies()
        .iter()
        .find(|(_, rb)| rb.is_kinematic() && bottlegym_env::math::from_pose(rb.position()) == flange.pose)
        .map(|(h, _)| h)
        .unwrap();
    let (_, spring) = world
        .impulse_joints()
        .iter()
        .find(|(_, j)| j.body1() == flange_body)
        .expect("the arm's springs");
    // Each motor's impulse is its last substep's, in the flange's (= the TCP's) frame.
    let substep = world.params().dt / world.params().num_solver_iterations as f64;
    let motor = |axis| spring.data.motor(axis).unwrap().impulse / substep;
    use rapier3d::prelude::JointAxis;
    let springs = [motor(JointAxis::LinX), motor(JointAxis::LinY), motor(JointAxis::LinZ)];
    let sensor = &obs[fz - 2..=fz];
    assert!(sensor[2] > 15.0, "the bottle pushes the hand up: {sensor:?}");
    for (s, m) in sensor.iter().zip(springs) {
        assert!(
            (s - m).abs() < 0.02 * sensor[2],
            "sensor {sensor:?} N, springs {springs:?} N"
        );
    }
}

#[test]
fn bad_actions_raise_typed_errors_and_leave_the_episode_steppable() {
    let mut env = pih(Preset::Paper, "");
    assert!(matches!(env.step(&[0.0; 6]), Err(EnvError::ResetNeeded)));
    env.reset(Some(1)).unwrap();
    let e = env.step(&[f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap_err();
    assert!(
        matches!(&e, EnvError::InvalidAction { field, .. } if field == "dx_m"),
        "{e}"
    );
    let e = env.step(&[0.0; 5]).unwrap_err();
    assert!(
        matches!(
            e,
            EnvError::ActionShape {
                expected: 6,
                got: 5,
                ..
            }
        ),
        "{e}"
    );
    let e = env.step(&[0.0, 0.0, 0.0, 0.0, 0.2, 0.0]).unwrap_err();
    assert!(e.to_string().contains("ry_rad"), "{e}");
    let step = env.step(&[0.0; 6]).unwrap();
    assert_eq!(step.info.control_steps, 1);
}

#[test]
fn the_same_seed_gives_the_same_trajectory_bit_for_bit() {
    let run = |seed: u64| {
        let mut env = pick_up(
            Preset::Paper,
            "[control]\nobs_mode = 'state+ft'\nreward_mode = 'dense'\n",
        );
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        let (mut out, _) = env.reset(Some(seed)).unwrap();
        let high = env.action_space().high.clone();
        for _ in 0..60 {
            let a: Vec<f64> = high.iter().map(|h| rng.random_range(-1.0..=1.0) * h).collect();
            let s = env.step(&a).unwrap();
            out.extend(s.observation);
            out.push(s.reward);
            if s.terminated || s.truncated {
                break;
            }
        }
        out.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    };
    assert_eq!(run(5), run(5));
    assert_ne!(run(5), run(6));
}

#[test]
fn the_time_limit_truncates_and_says_what_the_state_is() {
    let mut env = pih(Preset::Paper, "[control]\ntime_limit_s = 0.5\n");
    env.reset(Some(0)).unwrap();
    let mut steps = 0;
    let last = loop {
        let s = env.step(&[0.0; 6]).unwrap();
        steps += 1;
        if s.terminated || s.truncated {
            break s;
        }
    };
    assert_eq!(steps, 10);
    assert!(last.truncated && !last.terminated && !last.info.success);
    assert_eq!(last.info.failure_cause, "stuck", "held above the hole, not in it");
    assert_eq!(last.observation[index(&env, "elapsed_fraction")], 1.0);
}

#[test]
fn a_pick_up_that_drives_the_fork_into_the_table_ends_there() {
    let mut env = pick_up(Preset::Paper, "");
    env.reset(Some(0)).unwrap();
    // Away from the bottle first, then straight down.
    for _ in 0..5 {
        env.step(&[0.02, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
    }
    let end = (0..40)
        .map(|_| env.step(&[0.0, 0.0, -0.02, 0.0, 0.0, 0.0]).unwrap())
        .find(|s| s.terminated || s.truncated)
        .unwrap();
    assert_eq!(end.info.failure_cause, "hit_table");
}

#[test]
fn the_force_guided_spiral_finds_a_hole_the_open_loop_primitive_misses() {
    use bottlegym_env::control::{SpiralSearch, SpiralSettings};
    // The hole perceived 8 mm off along its x: beyond what the clearance and the heel's rounding take up.
    let toml = "[noise]\nmodel = 'fixed'\nhole.fixed_error = [0.008, 0.0, 0.0, 0.0, 0.0, 0.0]\n\
                [control]\nobs_mode = 'state+ft'\n";
    let mut env = pih(Preset::Paper, toml);
    let (ok, cause) = run_primitive(&mut env, 0, &[0.0, 0.0]);
    assert!(!ok, "straight down onto the rim should not go in ({cause})");
    let names = env.observation_space().names.clone();
    let high = env.action_space().high.clone();
    let mut search = SpiralSearch::new(&names, &high, SpiralSettings::default()).unwrap();
    let (mut obs, _) = env.reset(Some(0)).unwrap();
    let end = loop {
        let a = search.act(&obs);
        let step = env.step(&env.action_space().to_physical(&a).unwrap()).unwrap();
        obs = step.observation.clone();
        if step.terminated || step.truncated {
            break step;
        }
    };
    assert!(end.info.success, "{:?}", end.info);
    // The search needs the force reading: without it there is nothing to search with.
    let e = SpiralSearch::new(
        &pih(Preset::Paper, "").observation_space().names,
        &high,
        SpiralSettings::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("state+ft"), "{e}");
}

#[test]
fn failing_early_never_pays_under_the_dense_reward() {
    // Holding still above the hole until the time limit against running off sideways at full
    // speed (the swing shakes the bottle out of the fingers, or the arm leaves its reach): with a
    // failure priced at the worst cost for every step left, the early end is the worse return.
    let dense = "[control]\nreward_mode = 'dense'\n";
    let episode_return = |action: [f64; 6]| {
        let mut env = pih(Preset::Paper, dense);
        env.reset(Some(2)).unwrap();
        let mut total = 0.0;
        loop {
            let s = env.step(&action).unwrap();
            total += s.reward;
            if s.terminated || s.truncated {
                return (total, s.info.failure_cause, s.info.control_steps);
            }
        }
    };
    let (hold, hold_cause, hold_steps) = episode_return([0.0; 6]);
    assert_eq!((hold_cause, hold_steps), ("stuck", 200));
    let (flee, flee_cause, flee_steps) = episode_return([0.02, 0.0, 0.0, 0.0, 0.0, 0.0]);
    assert!(matches!(flee_cause, "dropped" | "out_of_reach"), "{flee_cause}");
    assert!(flee_steps < 30, "{flee_steps}");
    assert!(flee < hold, "fleeing returns {flee:.1}, holding still {hold:.1}");
    // Every step's cost is bounded by the worst step's.
    assert!(hold >= -2.0 * 200.0, "{hold}");
}

#[test]
fn a_turned_fork_turns_the_gripper_s_start_in_both_environments() {
    // The fork turned by 90 degrees about the bottle's axis turns the TCP's start with it: on
    // the same seed both environments see the hole turned by a quarter turn the other way about
    // its axis (to within the half degree the hanging bottle leans in the fork).
    let hole_rz = |toml: &str| {
        let mut control = pih(Preset::Paper, &format!("{QUIET}{toml}"));
        let (obs, _) = control.reset(Some(0)).unwrap();
        let in_control = obs[index(&control, "hole_rz_rad")];
        let config = PegInHoleConfig::from_toml_str_over(&format!("[noise]\nmodel = 'none'\n{toml}"), Preset::Paper);
        let mut one_step = PegInHole::new(config.unwrap()).unwrap();
        let (obs, _) = one_step.reset(Some(0)).unwrap();
        (in_control, obs[index(&one_step, "hole_rz_rad")])
    };
    let (control, one_step) = hole_rz("");
    let (control_turned, one_step_turned) = hole_rz("[motion]\nfork_yaw_deg = 90.0\n");
    let quarter = -std::f64::consts::FRAC_PI_2;
    assert!(
        (control_turned - control - quarter).abs() < 0.02,
        "control env: {control} -> {control_turned}"
    );
    assert!(
        (one_step_turned - one_step - quarter).abs() < 0.02,
        "one-step env: {one_step} -> {one_step_turned}"
    );
}
