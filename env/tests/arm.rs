//! The arm in the world (`robot.model = "ur5"`, issue #17 stage 2): episodes with the UR5 against
//! the same episodes without it, unreachable paths and the joint that limits them, links that
//! touch the table or a box, and the joint speeds of a known motion.

use bottlegym_env::control::ControlConfig;
use bottlegym_env::episode::{BodyRole, Episode};
use bottlegym_env::math::{Iso, Rot, Vec3};
use bottlegym_env::peg_in_hole::PegInHoleFailure;
use bottlegym_env::prelude::*;
use bottlegym_env::robot::{ArmDrive, ArmOutcome, LimitKind, RobotConfig, RobotModel};
use bottlegym_env::scene::{SceneAssets, add_gripper, add_table};
use bottlegym_env::sim_world::SimWorld;
use bottlegym_env::{FailureCause as PickUpFailure, PegInHoleControl};
use rapier3d::prelude::{ColliderBuilder, PhysicsPipeline, RigidBodyBuilder, Vector};

use crate::common::{PairedDifference, step_seed, successes};

const UR5: &str = "[robot]\nmodel = \"ur5\"\n";

/// The paper's optima (§4.1, §4.3), SI units.
const PIH_OPTIMUM: [f64; 2] = [0.0035, 0.087_266_462_599_716_47];
const PU_OPTIMUM: [f64; 3] = [0.0025, -0.0275, -0.130_899_693_899_574_72];

/// Two paired success records differ by less than 2.6 standard errors of the mean of their
/// per-episode differences (a 1 % two-sided test), or agree exactly.
fn assert_same_rate(a: &[bool], b: &[bool], what: &str) {
    let PairedDifference { mean, se, .. } = PairedDifference::of(a, b);
    let (ka, kb) = (successes(a), successes(b));
    assert!(
        mean.abs() <= 2.6 * se + 1e-12,
        "{what}: {ka}/{} with the arm vs {kb}/{} without (difference {mean:.3}, se {se:.3})",
        a.len(),
        b.len()
    );
}

/// Episodes `0..n` at `action` with the arm (the `paper` preset under [`UR5`], built by `make`)
/// succeed as often as without it (the preset alone), and the latter sometimes do. The successes
/// and the arm's outcome are read from the step's info by `outcome`; every episode with the arm
/// has an arm's outcome, which `check` sees, and none without it has.
fn assert_same_rate_with_and_without<E: Env>(
    make: fn(&str) -> E,
    n: u64,
    action: &[f64],
    outcome: fn(E::StepInfo) -> (bool, Option<ArmOutcome>),
    check: impl Fn(&ArmOutcome),
    what: &str,
) {
    let (mut with, mut without) = (make(UR5), make(""));
    let (a, b): (Vec<bool>, Vec<bool>) = (0..n)
        .map(|seed| {
            let (arm_success, arm) = outcome(step_seed(&mut with, seed, action));
            let (free_success, free) = outcome(step_seed(&mut without, seed, action));
            check(&arm.expect("an arm's outcome"));
            assert!(free.is_none());
            (arm_success, free_success)
        })
        .unzip();
    assert!(
        b.iter().any(|s| *s),
        "{what}: the optimum never succeeds without the arm"
    );
    assert_same_rate(&a, &b, what);
}

#[test]
fn peg_in_hole_with_the_ur5_at_the_papers_optimum_succeeds_as_often_as_without() {
    let make = |toml: &str| PegInHole::new(PegInHoleConfig::from_toml_str_over(toml, Preset::Paper).unwrap()).unwrap();
    let outcome = |i: PegInHoleInfo| (i.outcome.success, i.outcome.arm);
    let check = |report: &ArmOutcome| {
        assert!(report.ik_steps > 0);
        assert!(report.max_residual_m <= 1e-3, "{report:?}");
    };
    assert_same_rate_with_and_without(make, 24, &PIH_OPTIMUM, outcome, check, "Peg-in-Hole");
}

#[test]
fn pick_up_with_the_ur5_at_the_papers_optimum_succeeds_as_often_as_without() {
    let make = |toml: &str| PickUp::new(PickUpConfig::from_toml_str_over(toml, Preset::Paper).unwrap()).unwrap();
    let outcome = |i: PickUpInfo| (i.outcome.success, i.outcome.arm);
    let check = |report: &ArmOutcome| {
        assert!(report.unreachable.is_none(), "{report:?}");
        // The lift moves the shoulder, the elbow and the wrist.
        assert!(report.peak_joint_speed_rad_s[1] > 0.05, "{report:?}");
    };
    assert_same_rate_with_and_without(make, 16, &PU_OPTIMUM, outcome, check, "Pick-Up");
}

#[test]
fn a_base_too_far_away_makes_the_start_unreachable_before_any_step() {
    let toml = "[robot]\nmodel = \"ur5\"\n[robot.base]\nposition_m = [-1.5, -0.5, 0.09]\n";
    let mut env = PegInHole::new(PegInHoleConfig::from_toml_str_over(toml, Preset::Paper).unwrap()).unwrap();
    env.reset(Some(3)).unwrap();
    let step = env.step(&PIH_OPTIMUM).unwrap();
    let o = &step.info.outcome;
    assert_eq!(o.failure, PegInHoleFailure::Unreachable);
    assert!(!o.success);
    assert_eq!(o.steps, 0);
    let u = o.arm.unwrap().unreachable.unwrap();
    assert_eq!(u.t_s, 0.0);
    // The closest pose is more than a metre short: the 0.85 m arm on a base 1.4 m from the hole.
    assert!(u.residual_m > 0.3, "{u:?}");
    let record = bottlegym_env::record::ToRecord::to_record(&step.info);
    assert_eq!(
        record.get("failure_cause"),
        Some(&bottlegym_env::record::Value::Text("unreachable"))
    );
    assert_eq!(
        record.get("arm_unreachable"),
        Some(&bottlegym_env::record::Value::Bool(true))
    );
}

#[test]
fn joints_too_slow_for_the_lift_end_the_pick_up_naming_a_speed_limit() {
    // 10°/s per joint: the lift's 0.1 m in about a quarter of a second needs several times that.
    let toml = "[robot]\nmodel = \"ur5\"\nmax_joint_speed_deg_s = [10, 10, 10, 10, 10, 10]\n";
    let mut env = PickUp::new(PickUpConfig::from_toml_str_over(toml, Preset::Paper).unwrap()).unwrap();
    env.reset(Some(1)).unwrap();
    let o = env.step(&PU_OPTIMUM).unwrap().info.outcome;
    assert_eq!(o.failure, PickUpFailure::Unreachable);
    let arm = o.arm.unwrap();
    let u = arm.unreachable.unwrap();
    let joint = u.limiting_joint.expect("a limiting joint");
    assert_eq!(joint.kind, LimitKind::Velocity);
    assert!(u.t_s > 0.0 && u.residual_m > 1e-3, "{u:?}");
    // No joint ever went faster than its limit.
    let limit = 10f64.to_radians();
    assert!(
        arm.peak_joint_speed_rad_s.iter().all(|v| *v <= limit * (1.0 + 1e-6)),
        "{arm:?}"
    );
    assert!(arm.peak_joint_speed_rad_s[joint.joint] >= limit * 0.999, "{arm:?}");
}

/// An arm in an empty world but for a table, its TCP at `tcp`.
fn arm_world(base_z: f64, tcp: &Iso) -> (Episode, bottlegym_env::robot::Ur5) {
    let assets = SceneAssets::build(SceneConfig::default()).unwrap();
    let mut world = SimWorld::new(&assets.config.physics);
    let table = add_table(&mut world, &assets);
    let gripper = add_gripper(&mut world, tcp);
    let cfg = RobotConfig {
        model: RobotModel::Ur5,
        base: bottlegym_env::robot::BasePose {
            position_m: [-0.1, -0.5, base_z],
            rpy_deg: [0.0; 3],
        },
        ..RobotConfig::default()
    };
    let (arm, ik) = cfg.build().unwrap().unwrap();
    let drive = ArmDrive::start(&mut world, arm.clone(), ik, tcp, &[gripper]);
    let episode = Episode::new(world, PhysicsPipeline::new(), gripper, &[], 10.0)
        .with_roles(&[(table, BodyRole::Table), (gripper, BodyRole::Gripper)])
        .with_arm(Some(drive));
    (episode, arm)
}

fn tcp_above_crate() -> Iso {
    Iso::from_parts(nalgebra::Translation3::new(-0.022, 0.0, 0.38), Rot::identity())
}

#[test]
fn a_shoulder_sunk_into_the_table_is_reported_and_a_clear_one_is_not() {
    let tcp = tcp_above_crate();
    for (base_z, touches) in [(0.0, true), (0.09, false)] {
        let (mut ep, _) = arm_world(base_z, &tcp);
        for _ in 0..3 {
            ep.step(&tcp);
        }
        let arm = ep.arm_outcome().unwrap();
        assert!(arm.unreachable.is_none(), "{arm:?}");
        if touches {
            // The shoulder's capsule (radius 45 mm) reaches 45 mm below its base.
            assert_eq!(arm.first_contact, "shoulder:table", "{arm:?}");
            assert!(arm.link_contact_s[0] > 0.0);
        } else {
            assert_eq!(arm.first_contact, "", "{arm:?}");
            assert!(arm.link_contact_s.iter().all(|t| *t < 0.0));
        }
    }
}

#[test]
fn a_box_where_the_forearm_passes_is_touched_and_pushed() {
    let tcp = tcp_above_crate();
    let (mut ep, arm) = arm_world(0.09, &tcp);
    let q = *ep.arm().unwrap().joints();
    // A 4 cm dynamic box at the forearm's middle, resting on nothing (gravity pulls it down
    // through the capsule in one step; what counts is that the link holds it up or pushes it).
    let frames = arm.frames(&q);
    let mid = (frames.links[2].translation.vector + frames.links[3].translation.vector) / 2.0;
    let world = ep.world_mut();
    let body = world
        .bodies_mut()
        .insert(RigidBodyBuilder::dynamic().translation(Vector::new(mid.x, mid.y, mid.z)));
    world.insert_collider(ColliderBuilder::cuboid(0.02, 0.02, 0.02), body);
    let start = Vec3::new(mid.x, mid.y, mid.z);
    for _ in 0..5 {
        ep.step(&tcp);
    }
    let report = ep.arm().unwrap().report();
    assert!(
        report
            .link_contacts
            .iter()
            .any(|c| c.link == "forearm" && c.body == body),
        "{report:?}"
    );
    let moved = bottlegym_env::math::from_pose(ep.world().bodies()[body].position())
        .translation
        .vector
        - start;
    assert!(
        moved.norm() > 1e-3,
        "the forearm should push the box out: moved {moved:?}"
    );
}

#[test]
fn a_turn_about_the_flange_axis_moves_wrist_3_alone_at_the_commanded_rate() {
    let tcp = tcp_above_crate();
    let (mut ep, arm) = arm_world(0.09, &tcp);
    let dt = ep.world().params().dt;
    // The flange's z axis in the world: wrist 3's axis. Turning the TCP about it at 1 rad/s is
    // wrist 3 alone at 1 rad/s.
    let flange = arm.flange_pose(ep.arm().unwrap().joints());
    let axis = flange.rotation * Vec3::z_axis();
    let omega = 1.0;
    let pivot = flange.translation.vector;
    for k in 1..=48 {
        let turn = Iso::rotation_wrt_point(
            Rot::from_axis_angle(&axis, omega * f64::from(k) * dt),
            nalgebra::Point3::from(pivot),
        );
        ep.step(&(turn * tcp));
    }
    let report = ep.arm().unwrap().report().clone();
    assert!(report.unreachable.is_none(), "{report:?}");
    let v = report.peak_joint_speed_rad_s;
    assert!((v[5] - omega).abs() < 0.02 * omega, "{v:?}");
    assert!(v[..5].iter().all(|w| *w < 0.02 * omega), "{v:?}");
    assert!(
        report.max_residual_m < 1e-4 && report.max_residual_rad < 1e-3,
        "{report:?}"
    );
}

#[test]
fn the_control_env_with_the_ur5_holds_still_and_ends_an_unreachable_command() {
    let base = ControlConfig::with_task(PegInHoleConfig::preset(Preset::Paper));
    let mut env = PegInHoleControl::new(ControlConfig::from_toml_str_over(UR5, &base).unwrap()).unwrap();
    env.reset(Some(5)).unwrap();
    let still = env.step(&[0.0; 6]).unwrap();
    assert!(!still.terminated && !still.truncated, "{:?}", still.info);
    let arm = still.info.arm.expect("the arm's report");
    assert!(arm.max_residual_m < 1e-6, "{arm:?}");
    // Too slow joints: the same env at 1°/s cannot follow a 2 cm step in 50 ms.
    let slow = "[robot]\nmodel = \"ur5\"\nmax_joint_speed_deg_s = [1, 1, 1, 1, 1, 1]\n";
    let mut env = PegInHoleControl::new(ControlConfig::from_toml_str_over(slow, &base).unwrap()).unwrap();
    env.reset(Some(5)).unwrap();
    let step = env.step(&[0.02, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
    assert!(step.terminated);
    assert_eq!(step.info.failure_cause, "unreachable");
    assert!(step.info.arm.unwrap().unreachable.unwrap().limiting_joint.is_some());
}
