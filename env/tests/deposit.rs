//! The bottle deposit: the insertion runs with the bottle where the Pick-Up's physics and the
//! carry left it (not a fresh grasp), the stages run in order, the same seed gives the same
//! episode.

use bottlegym_env::control::{ControlConfig, PaperPrimitive};
use bottlegym_env::deposit::{
    BottleDeposit, BottleDepositControl, CarryReport, DepositConfig, DepositControlInfo, Stage,
};
use bottlegym_env::episode::BodyRole;
use bottlegym_env::math::{Iso, Vec3};
use bottlegym_env::record::{Record, ToRecord, Value};
use bottlegym_env::render::Scene;
use bottlegym_env::{Env, EnvError, PickUp, PickUpConfig, PickUpControl, Preset, Step};

use crate::common::{PairedDifference, successes};

fn deposit() -> BottleDeposit {
    BottleDeposit::new(DepositConfig::preset(Preset::Paper)).unwrap()
}

/// The Pick-Up the sample-efficiency benchmark's reference chose: the neck ends 7 mm from the palm.
const NEAR_PALM: [f64; 3] = [0.0033, -0.0397, 0.0035];
/// A shallower approach tipped down: the neck ends 12 mm from the palm.
const NEAR_MOUTH: [f64; 3] = [0.0, -0.045, 0.3];
/// The insertion the benchmark's reference chose.
const INSERT: [f64; 2] = [-0.0115, 0.5445];

/// `[x, y, z, rx, ry, rz]` (m, rotation vector in rad) as a frame.
fn iso(v: &[f64]) -> Iso {
    Iso::new(Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]))
}

fn pose(r: &Record, key: &str) -> Iso {
    match r.get(key) {
        Some(Value::Vector(v)) => iso(v),
        other => panic!("{key}: {other:?}"),
    }
}

fn bottle_in_gripper(env: &impl Scene, frame: usize) -> Iso {
    let frames = env.frames();
    let at = |role| frames[frame].bodies.iter().find(|b| b.role == role).unwrap().pose;
    at(BodyRole::Gripper).inverse() * at(BodyRole::Bottle)
}

#[test]
fn step_one_is_the_pick_up_environment_s_episode() {
    let mut alone = PickUp::new(PickUpConfig::preset(Preset::Paper)).unwrap();
    let mut env = deposit();
    for seed in [3, 11] {
        let (obs, _) = alone.reset(Some(seed)).unwrap();
        let (deposit_obs, start) = env.reset(Some(seed)).unwrap();
        assert_eq!(deposit_obs[0], 0.0);
        assert_eq!(&deposit_obs[1..7], obs.as_slice());
        assert_eq!(&deposit_obs[7..], &[0.0; 6]);
        assert_eq!(start.pick_up.seed, alone.reset(Some(seed)).unwrap().1.seed);
        let want = alone.step(&NEAR_PALM).unwrap().info.to_record();
        let got = env.step_stage(Stage::PickUp, &NEAR_PALM).unwrap().info.to_record();
        for (key, value) in want.fields() {
            if *key != "params" {
                assert_eq!(got.get(key), Some(value), "{key}");
            }
        }
        // The deposit's `params` is the whole action, the Pick-Up's its first three.
        let Some(Value::Vector(params)) = got.get("params") else {
            panic!()
        };
        assert_eq!(&params[..3], &NEAR_PALM);
    }
}

#[test]
fn the_insertion_runs_with_the_bottle_where_the_pick_up_left_it() {
    let mut env = deposit();
    let nominal = env.peg_in_hole().nominal_bottle_in_gripper();
    let fork = env.pick_up().assets().config.fork.clone();
    env.set_frame_rate(Some(1.0 / env.pick_up().assets().config.physics.dt_s))
        .unwrap();
    let mut carried_x = Vec::new();
    for (seed, pick_up) in [(0, NEAR_PALM), (2, NEAR_MOUTH)] {
        env.reset(Some(seed)).unwrap();
        let one = env.step_stage(Stage::PickUp, &pick_up).unwrap();
        assert!(!one.terminated && !one.truncated, "{:?}", one.info.to_record());
        assert_eq!(one.observation[0], 1.0);
        let r1 = one.info.to_record();
        let carried = pose(&r1, "carried_bottle_in_gripper");
        // Physically held: the bead on the prongs (the neck's height as for a fresh grasp), the
        // neck between them, short of the slot's mouth.
        let p = carried.translation.vector;
        assert!((p.z - nominal.translation.z).abs() < 1e-3, "{p:?}");
        assert!(
            p.y.abs() < fork.gap_m / 2.0 && p.x < 0.0 && p.x > -fork.prong_length_m,
            "{p:?}"
        );
        // Not the fresh grasp: the Pick-Up left the neck away from the palm.
        assert!((p - nominal.translation.vector).norm() > 5e-3, "{p:?} vs {nominal:?}");
        // What step 2 observes is the carried bottle through its marker's noise.
        let perceived = iso(&one.observation[7..]);
        assert!((perceived.translation.vector - p).norm() < 0.01);
        let two = env.step_stage(Stage::PegInHole, &INSERT).unwrap();
        let r2 = two.info.to_record();
        assert_eq!(r2.get("true_bottle_in_gripper"), r1.get("carried_bottle_in_gripper"));
        // The world's truth: the bottle in the fork in the insertion's first physics step.
        let world = bottle_in_gripper(&env, 0);
        assert!((world.translation.vector - p).norm() < 5e-4, "{world:?} vs {carried:?}");
        assert!(world.rotation.angle_to(&carried.rotation) < 0.01);
        carried_x.push(p.x);
    }
    assert!((carried_x[0] - carried_x[1]).abs() > 3e-3, "{carried_x:?}");
}

#[test]
fn a_failed_pick_up_ends_the_episode() {
    let mut env = deposit();
    env.reset(Some(1)).unwrap();
    // Xpu = 0: the fork stops 5 cm short of the neck.
    let step = env.step_stage(Stage::PickUp, &[0.0, 0.0, 0.0]).unwrap();
    let r = step.info.to_record();
    assert!(step.terminated && !step.truncated);
    assert_eq!(r.get("success"), Some(&Value::Bool(false)));
    assert_eq!(r.get("deposit_success"), Some(&Value::Bool(false)));
    assert_eq!(r.get("carried_bottle_in_gripper"), None);
    assert_eq!(step.reward, 0.0);
    assert_eq!(env.stage(), None);
    assert_eq!(
        env.step(&[0.0, -0.03, 0.0, 0.0, 0.0]).unwrap_err(),
        EnvError::ResetNeeded
    );
}

#[test]
fn stages_run_in_order_and_each_takes_its_own_parameters() {
    let mut env = deposit();
    let order = |got, expected| EnvError::StageOrder { got, expected };
    assert_eq!(
        env.step_stage(Stage::PickUp, &NEAR_PALM).unwrap_err(),
        order("pick_up", "a reset")
    );
    assert_eq!(
        env.step(&[0.0, -0.03, 0.0, 0.0, 0.0]).unwrap_err(),
        EnvError::ResetNeeded
    );
    env.reset(Some(0)).unwrap();
    assert_eq!(
        env.step_stage(Stage::PegInHole, &INSERT).unwrap_err(),
        order("peg_in_hole", "pick_up")
    );
    assert!(matches!(
        env.step_stage(Stage::PickUp, &INSERT).unwrap_err(),
        EnvError::ActionShape {
            expected: 3,
            got: 2,
            ..
        }
    ));
    assert!(matches!(
        env.step(&[0.0, -0.03, 0.0, 0.5, 0.0]).unwrap_err(),
        EnvError::InvalidAction { field, .. } if field == "x_pih_m"
    ));
    // Nothing ran: the episode still waits for its Pick-Up.
    assert_eq!(env.stage(), Some(Stage::PickUp));
    env.step_stage(Stage::PickUp, &NEAR_PALM).unwrap();
    assert_eq!(
        env.step_stage(Stage::PickUp, &NEAR_PALM).unwrap_err(),
        order("pick_up", "peg_in_hole")
    );
    let end = env.step_stage(Stage::PegInHole, &INSERT).unwrap();
    assert!(end.terminated || end.truncated);
    assert_eq!(
        env.step_stage(Stage::PegInHole, &INSERT).unwrap_err(),
        order("peg_in_hole", "a reset")
    );
}

#[test]
fn the_same_seed_gives_the_same_deposit_bit_for_bit() {
    let run = || {
        let mut env = deposit();
        let mut records = Vec::new();
        env.reset(Some(5)).unwrap();
        for _ in 0..2 {
            let (obs, start) = env.reset(None).unwrap();
            records.push((obs, start.to_record()));
            let one = env.step(&[NEAR_MOUTH.as_slice(), &INSERT].concat()).unwrap();
            records.push((one.observation, one.info.to_record()));
            if !one.terminated {
                let two = env.step(&[NEAR_MOUTH.as_slice(), &INSERT].concat()).unwrap();
                records.push((two.observation, two.info.to_record()));
            }
        }
        records
    };
    let (a, b) = (run(), run());
    assert!(a.len() >= 4);
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
}

#[test]
fn a_deposit_needs_the_fork_and_one_world() {
    let err = BottleDeposit::new(DepositConfig::preset(Preset::V0)).err().unwrap();
    assert!(err.to_string().contains("peg_in_hole.scene.grasp.model"), "{err}");
    let mut config = DepositConfig::preset(Preset::Paper);
    config.pick_up.scene.bottle.body_radius_m *= 1.05;
    let err = BottleDeposit::new(config).err().unwrap().to_string();
    // The field that differs, with both values.
    assert!(err.contains("pick_up.scene.bottle.body_radius_m"), "{err}");
    assert!(err.contains("peg_in_hole.scene.bottle.body_radius_m"), "{err}");
    let err = DepositConfig::from_toml_str("[peg_in_hole.noise.hole]\nposition_sigma_m = -1\n").unwrap_err();
    assert!(err.to_string().contains("peg_in_hole.noise.hole"), "{err}");
}

#[test]
fn a_bottle_carried_from_its_fresh_grasp_stays_there() {
    // The carry of a bottle hanging where a fresh grasp hangs it, the fork level: nothing to
    // slide, so the insertion gets the one-step environment's bottle (within the settling's
    // sub-millimetre).
    let env = deposit();
    let nominal = env.peg_in_hole().nominal_bottle_in_gripper();
    let carried = env
        .peg_in_hole()
        .carry(&nominal, &bottlegym_env::math::Rot::identity())
        .expect("held");
    let rest = carried.bottle_in_gripper();
    assert!(
        (rest.translation.vector - nominal.translation.vector).norm() < 5e-4,
        "{rest:?} vs {nominal:?}"
    );
    let tilt = |r: &Iso| (r.rotation * Vec3::z()).angle(&Vec3::z());
    assert!((tilt(rest) - tilt(&nominal)).abs() < 0.5f64.to_radians());
}

// The closed-loop deposit (`BottleDepositControl`).

fn deposit_control(toml: &str) -> BottleDepositControl {
    let base = ControlConfig::with_task(DepositConfig::preset(Preset::Paper));
    BottleDepositControl::new(ControlConfig::from_toml_str_over(toml, &base).unwrap()).unwrap()
}

fn pick_up_control(toml: &str) -> PickUpControl {
    let base = ControlConfig::with_task(PickUpConfig::preset(Preset::Paper));
    PickUpControl::new(ControlConfig::from_toml_str_over(toml, &base).unwrap()).unwrap()
}

/// The deposit's whole one-step action: the Pick-Up's parameters, then the insertion's.
fn whole(pick_up: &[f64; 3]) -> Vec<f64> {
    [pick_up.as_slice(), &INSERT].concat()
}

/// Runs the paper's primitive with `params` (planned again at each stage's start) to the
/// episode's end: every step, and the stage's start where the carry handed over.
fn run_deposit_primitive(env: &mut BottleDepositControl, seed: u64, params: &[f64]) -> Vec<Step<DepositControlInfo>> {
    env.reset(Some(seed)).unwrap();
    let mut policy = PaperPrimitive::new(params);
    policy.plan(env).unwrap();
    let mut steps = Vec::new();
    loop {
        let step = env.step(&policy.act()).unwrap();
        let (end, handover) = (step.terminated || step.truncated, step.info.carry.is_some());
        steps.push(step);
        if end {
            return steps;
        }
        if handover {
            policy.plan(env).unwrap();
        }
    }
}

#[test]
fn the_closed_loop_deposit_starts_as_pick_up_control_s_episode() {
    // With the Pick-Up's reward weighted 1, its stage is `PickUpControl`'s episode, step by step.
    let mut env = deposit_control("[reward]\npick_up_weight = 1.0\n[control]\nobs_mode = 'state+ft'\n");
    let mut alone = pick_up_control("[control]\nobs_mode = 'state+ft'\n");
    assert_eq!(env.observation_space().dim(), alone.observation_space().dim() + 7);
    for seed in [3, 11] {
        let (obs, _) = alone.reset(Some(seed)).unwrap();
        let (got, start) = env.reset(Some(seed)).unwrap();
        assert_eq!(start.pick_up.seed, alone.reset(Some(seed)).unwrap().1.seed);
        let laid_out = |own: &[f64], flag: bool| {
            let head: &[f64] = if flag { &[0.0] } else { &[] };
            [head, &own[..6], &[0.0; 6], &own[6..]].concat()
        };
        assert_eq!(got, laid_out(&obs, true));
        let mut policy = PaperPrimitive::new(&NEAR_PALM);
        policy.plan(&alone).unwrap();
        let mut steps = 0;
        loop {
            let action = policy.act();
            let (want, got) = (alone.step(&action).unwrap(), env.step(&action).unwrap());
            steps += 1;
            assert_eq!(got.info.stage, Stage::PickUp);
            assert_eq!(got.reward, want.reward);
            let (want_r, got_r) = (want.info.to_record(), got.info.to_record());
            for (key, value) in want_r.fields() {
                if *key != "privileged" {
                    assert_eq!(got_r.get(key), Some(value), "{key}");
                }
            }
            if want.terminated || want.truncated {
                // The Pick-Up succeeded: the deposit goes on to the insertion.
                assert!(want.info.success, "{want_r:?}");
                assert!(!got.terminated && !got.truncated);
                // Its observation and privileged vector are the insertion's first state.
                assert_eq!(got.observation[0], 1.0);
                assert!(got.info.control.privileged[6..12].iter().any(|v| *v != 0.0));
                assert_eq!(env.stage(), Some(Stage::PegInHole));
                break;
            }
            assert_eq!(got.observation, laid_out(&want.observation, true));
            assert_eq!(got.info.control.privileged, laid_out(&want.info.privileged, false));
        }
        assert!(steps > 5, "{steps}");
    }
}

#[test]
fn the_closed_loop_insertion_starts_from_the_bottle_the_pick_up_left() {
    let mut env = deposit_control("");
    let nominal = env.peg_in_hole().task().nominal_bottle_in_gripper();
    let mut carried_x = Vec::new();
    for seed in [0, 3] {
        env.reset(Some(seed)).unwrap();
        let mut policy = PaperPrimitive::new(&whole(&NEAR_PALM));
        policy.plan(&env).unwrap();
        let handover = loop {
            let step = env.step(&policy.act()).unwrap();
            assert!(!step.terminated && !step.truncated, "{:?}", step.info.to_record());
            if step.info.carry.is_some() {
                break step;
            }
        };
        let r = handover.info.to_record();
        assert_eq!(r.get("carry_dropped"), Some(&Value::Bool(false)));
        let carried = pose(&r, "carried_bottle_in_gripper");
        // The insertion's truth is the carried bottle, and its perception is off it by the
        // marker's noise.
        assert_eq!(r.get("true_bottle_in_gripper"), r.get("carried_bottle_in_gripper"));
        let p = carried.translation.vector;
        assert!((iso(&handover.observation[7..13]).translation.vector - p).norm() < 0.01);
        assert!((p.z - nominal.translation.z).abs() < 1e-3, "{p:?}");
        // The world's truth after the insertion's still first control step: the bottle where
        // the carry left it, in the fingers.
        let world = bottle_in_gripper(&env, 0);
        assert!((world.translation.vector - p).norm() < 1e-3, "{world:?} vs {carried:?}");
        carried_x.push(p.x);
    }
    // One Pick-Up under two seeds' perception errors, two bottles in the fingers (the
    // one-step insertion's fresh grasp always has the nominal one): seed 0's perception left
    // the neck at the slot's mouth.
    assert!((carried_x[0] - carried_x[1]).abs() > 5e-3, "{carried_x:?}");
    assert!(
        carried_x.iter().any(|x| (x - nominal.translation.x).abs() > 5e-3),
        "{carried_x:?} vs {nominal:?}"
    );
}

#[test]
fn the_closed_loop_deposit_succeeds_where_the_one_step_deposit_does() {
    // The same world two ways: the paper's primitive, step by step, deposits the bottles the
    // one-step deposit deposits with the same parameters (not every one: the control's
    // Pick-Up ends once the bottle is up, the one-step one at its path's end).
    let (mut one, mut env) = (deposit(), deposit_control(""));
    let n = 16;
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for seed in 0..n {
        one.reset(Some(seed)).unwrap();
        let first = one.step(&whole(&NEAR_PALM)).unwrap();
        a.push(!first.terminated && one.step(&whole(&NEAR_PALM)).unwrap().info.deposit_success());
        let steps = run_deposit_primitive(&mut env, seed, &whole(&NEAR_PALM));
        b.push(steps.last().unwrap().info.deposit_success());
    }
    let PairedDifference { mean, se, diffs } = PairedDifference::of(&a, &b);
    let (sa, sb) = (successes(&a), successes(&b));
    assert!(sa >= n as usize / 2, "the one-step deposit: {sa}/{n}");
    assert!(
        mean.abs() <= (2.0 * se).max(1.0 / n as f64),
        "one-step {sa}/{n}, control {sb}/{n}"
    );
    assert!(
        diffs.iter().filter(|d| **d == 0.0).count() as f64 >= 0.8 * n as f64,
        "{a:?} {b:?}"
    );
}

#[test]
fn a_closed_loop_pick_up_that_fails_costs_the_insertion_s_time_in_the_dense_reward() {
    // Straight down onto the bottle: a failure nothing undoes (the protective stop).
    let down = [0.0, 0.0, -0.02, 0.0, 0.0, 0.0];
    let dense = "[reward]\npick_up_weight = 1.0\n[control]\nreward_mode = 'dense'\n";
    let mut env = deposit_control(dense);
    let mut alone = pick_up_control("[control]\nreward_mode = 'dense'\n");
    env.reset(Some(4)).unwrap();
    alone.reset(Some(4)).unwrap();
    let (want, got) = loop {
        let (want, got) = (alone.step(&down).unwrap(), env.step(&down).unwrap());
        if got.terminated || got.truncated {
            break (want, got);
        }
        assert_eq!(got.reward, want.reward);
    };
    assert!(
        got.terminated && !got.info.control.success,
        "{:?}",
        got.info.to_record()
    );
    assert_eq!(got.info.control.failure_cause, want.info.failure_cause);
    // The insertion's 200 steps (10 s at 20 Hz) at the worst cost, 2 each.
    let s = env.config().control;
    let skipped = s.dense.max_cost() * s.time_limit_s * s.control_hz;
    assert_eq!(skipped, 400.0);
    assert!(
        (got.reward - (want.reward - skipped)).abs() < 1e-9,
        "{} vs {}",
        got.reward,
        want.reward
    );
    assert_eq!(env.step(&down).unwrap_err(), EnvError::ResetNeeded);
}

#[test]
fn the_closed_loop_deposit_refuses_steps_out_of_order() {
    let mut env = deposit_control("");
    let still = [0.0; 6];
    assert_eq!(env.step(&still).unwrap_err(), EnvError::ResetNeeded);
    assert_eq!(
        env.primitive_actions(&whole(&NEAR_PALM)).unwrap_err(),
        EnvError::ResetNeeded
    );
    env.reset(Some(0)).unwrap();
    // The primitive takes the deposit's whole one-step action, naming its components.
    let err = env.primitive_actions(&NEAR_PALM).unwrap_err();
    assert!(
        matches!(&err, EnvError::ActionShape { expected: 5, got: 3, fields } if fields.contains("x_pih_m")),
        "{err:?}"
    );
    assert!(matches!(
        env.step(&[0.0, 0.0, 0.5, 0.0, 0.0, 0.0]).unwrap_err(),
        EnvError::InvalidAction { field, .. } if field == "dz_m"
    ));
    env.step(&still).unwrap();
    // A stage part-way through has no primitive to plan.
    assert_eq!(
        env.primitive_actions(&whole(&NEAR_PALM)).unwrap_err(),
        EnvError::ResetNeeded
    );
    assert_eq!(env.stage(), Some(Stage::PickUp));
}

#[test]
fn the_same_seed_gives_the_same_closed_loop_deposit_bit_for_bit() {
    let run = || {
        let mut env = deposit_control("[control]\nobs_mode = 'state+ft'\n");
        let steps = run_deposit_primitive(&mut env, 7, &whole(&NEAR_MOUTH));
        assert!(steps.iter().any(|s| s.info.stage == Stage::PegInHole));
        format!("{steps:?}")
    };
    let a = run();
    assert_eq!(a, run());
    assert_eq!(a, std::thread::spawn(run).join().unwrap());
}

/// The insertion's hand on a spring far too soft to carry the bottle: the Pick-Up (which does
/// not read `compliance`) succeeds, the carry drops it.
const SOFT_HAND: &str = "[peg_in_hole.scene.compliance]\nmodel = 'spring'\nlinear_stiffness_n_per_m = 1.0\n";

#[test]
fn a_bottle_dropped_on_the_carry_ends_the_deposit_as_a_failure() {
    let mut one = BottleDeposit::new(DepositConfig::from_toml_str_over(SOFT_HAND, Preset::Paper).unwrap()).unwrap();
    one.reset(Some(0)).unwrap();
    let step = one.step_stage(Stage::PickUp, &NEAR_PALM).unwrap();
    let r = step.info.to_record();
    assert!(step.terminated, "{r:?}");
    assert_eq!(r.get("carry_dropped"), Some(&Value::Bool(true)));
    assert_eq!(r.get("success"), Some(&Value::Bool(false)));
    assert_eq!(r.get("is_success"), Some(&Value::Bool(false)));
    assert_eq!(r.get("failure_cause"), Some(&Value::Text("carry_dropped")));
    // The closed loop: the dense price of the insertion never run, on a failure.
    let mut env = deposit_control(&format!("{SOFT_HAND}[control]\nreward_mode = 'dense'\n"));
    let steps = run_deposit_primitive(&mut env, 0, &whole(&NEAR_PALM));
    let end = steps.last().unwrap();
    let r = end.info.to_record();
    assert!(
        end.terminated && matches!(end.info.carry, Some(CarryReport::Dropped)),
        "{r:?}"
    );
    assert_eq!(r.get("success"), Some(&Value::Bool(false)));
    assert_eq!(r.get("failure_cause"), Some(&Value::Text("carry_dropped")));
    assert!(end.reward <= -400.0, "{}", end.reward);
}

#[test]
fn a_closed_loop_pick_up_out_of_time_or_diverged_ends_the_deposit() {
    let still = [0.0; 6];
    // Out of time: truncated, and with the dense reward the insertion's time at the worst cost.
    let mut env = deposit_control("[control]\nreward_mode = 'dense'\ntime_limit_s = 0.5\n");
    env.reset(Some(1)).unwrap();
    let mut steps = 0;
    let end = loop {
        let step = env.step(&still).unwrap();
        steps += 1;
        if step.terminated || step.truncated {
            break step;
        }
    };
    assert!(
        end.truncated && !end.terminated && steps == 10,
        "{steps} {:?}",
        end.info.to_record()
    );
    let s = env.config().control;
    assert!((end.reward + s.dense.max_cost() * 10.0).abs() < 1e-9, "{}", end.reward);
    assert_eq!(env.stage(), None);
    // Diverged at once: truncated, reward 0, no price.
    // (`ControlConfig` takes the deposit's tables as they are: the scene under both actions.)
    let diverging = "divergence_speed_m_per_s = 1e-9\n";
    let mut env = deposit_control(&format!(
        "[control]\nreward_mode = 'dense'\n[pick_up.scene.physics]\n{diverging}[peg_in_hole.scene.physics]\n{diverging}"
    ));
    env.reset(Some(1)).unwrap();
    let end = env.step(&still).unwrap();
    assert!(end.truncated, "{:?}", end.info.to_record());
    assert_eq!(end.info.control.failure_cause, "diverged");
    assert_eq!(end.reward, 0.0);
}

#[test]
fn a_reset_during_the_insertion_starts_a_fresh_pick_up() {
    let mut env = deposit_control("");
    let steps = run_deposit_primitive(&mut env, 2, &whole(&NEAR_PALM));
    let handover = steps.iter().position(|s| s.info.carry.is_some()).unwrap();
    // Again to the handover, then a reset in the middle of the insertion.
    env.reset(Some(2)).unwrap();
    let mut policy = PaperPrimitive::new(&whole(&NEAR_PALM));
    policy.plan(&env).unwrap();
    for _ in 0..=handover + 3 {
        env.step(&policy.act()).unwrap();
    }
    assert_eq!(env.stage(), Some(Stage::PegInHole));
    let (obs, _) = env.reset(Some(5)).unwrap();
    assert_eq!(obs, deposit_control("").reset(Some(5)).unwrap().0);
    assert_eq!(env.stage(), Some(Stage::PickUp));
    // The handover's privileged vector is the insertion's first state, as its observation.
    let info = &steps[handover].info.control;
    let held = &info.privileged[6..12];
    assert!(held.iter().any(|v| *v != 0.0), "{held:?}");
    let Some(CarryReport::Carried {
        bottle_in_gripper: carried,
        ..
    }) = &steps[handover].info.carry
    else {
        panic!("{:?}", steps[handover].info.carry)
    };
    let truth = iso(held).translation.vector;
    assert!(
        (truth - iso(&carried.to_array()).translation.vector).norm() < 1e-3,
        "{truth:?}"
    );
}
