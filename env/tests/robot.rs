//! The arm's mathematics (`bottlegym_env::robot`, issue #17 stage 1): forward kinematics against
//! the reference's test vectors and an independent 4 × 4 DH product, the Jacobian against finite
//! differences, the crate's closed-form IK (Hawkins' solve order, reference §2.3) against that
//! independent product, the QP IK against the closed form, the QP's bounds on random inputs,
//! unreachable targets, and configuration errors.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use approx::assert_relative_eq;
use bottlegym_env::EnvError;
use bottlegym_env::math::{Iso, Rot, Vec3};
use bottlegym_env::robot::{
    ConvergeOptions, DiffIk, IkConfig, IkError, JointVector, LimitKind, LimitSide, RobotConfig, RobotModel, Ur5,
    Ur5Variant, closed_form_ik, pose_error,
};
use nalgebra::{Matrix4, Translation3};
use proptest::prelude::*;

/// The CB3 DH table as the reference prints it (§2.1): (a, d, alpha) per joint.
const CB3: [(f64, f64, f64); 6] = [
    (0.0, 0.089159, FRAC_PI_2),
    (-0.42500, 0.0, 0.0),
    (-0.39225, 0.0, 0.0),
    (0.0, 0.10915, FRAC_PI_2),
    (0.0, 0.09465, -FRAC_PI_2),
    (0.0, 0.08230, 0.0),
];

/// Serie 1, as the reference prints it.
const SERIE1: [(f64, f64, f64); 6] = [
    (0.0, 0.08920, FRAC_PI_2),
    (-0.42500, 0.0, 0.0),
    (-0.39243, 0.0, 0.0),
    (0.0, 0.10900, FRAC_PI_2),
    (0.0, 0.09300, -FRAC_PI_2),
    (0.0, 0.08200, 0.0),
];

/// One standard-DH link as a homogeneous matrix, written out entry by entry.
fn dh_matrix((a, d, alpha): (f64, f64, f64), theta: f64) -> Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    Matrix4::new(
        ct,
        -st * ca,
        st * sa,
        a * ct,
        st,
        ct * ca,
        -ct * sa,
        a * st,
        0.0,
        sa,
        ca,
        d,
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

/// Forward kinematics as a plain product of 4 × 4 matrices, independent of the crate's.
fn fk_matrix(table: &[(f64, f64, f64); 6], q: &[f64; 6]) -> Matrix4<f64> {
    (0..6).fold(Matrix4::identity(), |t, i| t * dh_matrix(table[i], q[i]))
}

fn to_iso(m: &Matrix4<f64>) -> Iso {
    let r = nalgebra::Rotation3::from_matrix_unchecked(m.fixed_view::<3, 3>(0, 0).into_owned());
    Iso::from_parts(
        Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]),
        Rot::from_rotation_matrix(&r),
    )
}

fn qv(q: [f64; 6]) -> JointVector {
    JointVector::from(q)
}

/// The distance between two configurations with each joint's difference wrapped into (-π, π].
fn wrapped_distance(a: &JointVector, b: &[f64; 6]) -> f64 {
    (0..6)
        .map(|i| {
            let d = (a[i] - b[i]).rem_euclid(TAU);
            d.min(TAU - d)
        })
        .fold(0.0, f64::max)
}

/// A small deterministic generator for the non-proptest loops.
struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn ur5_config() -> RobotConfig {
    RobotConfig {
        model: RobotModel::Ur5,
        ..RobotConfig::default()
    }
}

fn default_arm() -> (Ur5, DiffIk) {
    let cfg = ur5_config();
    (cfg.arm().unwrap().unwrap(), cfg.diff_ik().unwrap())
}

/// A configuration away from the UR5's singularities: wrist 2 not at 0 or π (|sin q5| > 0.2), the
/// elbow bent (|sin q3| > 0.2), the wrist centre away from the shoulder-pan axis.
fn regular_configuration(rng: &mut Lcg) -> JointVector {
    loop {
        let q = qv([
            rng.uniform(-PI, PI),
            rng.uniform(-PI, 0.0),
            rng.uniform(-2.8, 2.8),
            rng.uniform(-PI, PI),
            rng.uniform(-PI, PI),
            rng.uniform(-PI, PI),
        ]);
        let wrist = fk_matrix(&CB3, &[q[0], q[1], q[2], q[3], 0.0, 0.0]);
        let radial = wrist[(0, 3)].hypot(wrist[(1, 3)]);
        if q[4].sin().abs() > 0.2 && q[2].sin().abs() > 0.2 && radial > 0.2 {
            return q;
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Forward kinematics and the Jacobian
// ---------------------------------------------------------------------------------------------

/// The reference's three vectors (§2.1) at their printed precision (5 decimals for positions, 4
/// for the tool axis), and the first two to 1e-9 in the closed form they come from: at q = 0
/// `(a2 + a3, -(d4 + d6), d1 - d5)`, straight up `(0, -(d4 + d6), d1 - a2 - a3 + d5)`. The third
/// has no closed form; it is checked to 1e-9 against the independent 4 × 4 product instead.
#[test]
fn fk_matches_the_reference_test_vectors() {
    let arm = Ur5::new(Ur5Variant::Cb3);
    /// Joint angles (rad), the flange's position (m), its z axis where the reference gives it.
    type TestVector = ([f64; 6], [f64; 3], Option<[f64; 3]>);
    let vectors: [TestVector; 3] = [
        ([0.0; 6], [-0.81725, -0.19145, -0.00549], Some([0.0, -1.0, 0.0])),
        (
            [0.0, -FRAC_PI_2, 0.0, -FRAC_PI_2, 0.0, 0.0],
            [0.0, -0.19145, 1.00106],
            None,
        ),
        (
            [0.3, -1.2, 1.5, -1.9, -1.57, 0.4],
            [-0.56552, -0.28926, 0.28986],
            Some([-0.0277, -0.0094, -0.9996]),
        ),
    ];
    for (q, position, z_axis) in vectors {
        let flange = arm.flange_pose(&qv(q));
        assert_relative_eq!(flange.translation.vector, Vec3::from(position), epsilon = 5e-6);
        if let Some(z) = z_axis {
            assert_relative_eq!(flange.rotation * Vec3::z(), Vec3::from(z), epsilon = 5e-5);
        }
        let independent = to_iso(&fk_matrix(&CB3, &q));
        assert_relative_eq!(
            flange.translation.vector,
            independent.translation.vector,
            epsilon = 1e-9
        );
        assert!(flange.rotation.angle_to(&independent.rotation) < 1e-9);
    }
    let exact_zero = Vec3::new(-0.42500 - 0.39225, -(0.10915 + 0.08230), 0.089159 - 0.09465);
    let exact_up = Vec3::new(0.0, -(0.10915 + 0.08230), 0.089159 + 0.42500 + 0.39225 + 0.09465);
    let up = qv([0.0, -FRAC_PI_2, 0.0, -FRAC_PI_2, 0.0, 0.0]);
    assert_relative_eq!(
        arm.flange_pose(&JointVector::zeros()).translation.vector,
        exact_zero,
        epsilon = 1e-9
    );
    assert_relative_eq!(arm.flange_pose(&up).translation.vector, exact_up, epsilon = 1e-9);
}

/// Both variants, with a base pose and a tool, against `base · ∏ A_i(q_i) · tool` as plain 4 × 4
/// matrices with the reference's DH tables typed in here.
#[test]
fn fk_equals_an_independent_dh_product_for_both_variants() {
    let base = Iso::translation(-0.1, -0.5, 0.09) * Iso::rotation(Vec3::new(0.2, -0.1, 0.7));
    let tool = RobotConfig::default().tool.iso();
    let mut rng = Lcg(3);
    for (variant, table) in [(Ur5Variant::Cb3, CB3), (Ur5Variant::Serie1, SERIE1)] {
        let arm = Ur5::new(variant).with_base(base).with_tool(tool);
        for _ in 0..200 {
            let q: [f64; 6] = std::array::from_fn(|_| rng.uniform(-TAU, TAU));
            let expected = base.to_homogeneous() * fk_matrix(&table, &q) * tool.to_homogeneous();
            let tcp = arm.tcp_pose(&qv(q)).to_homogeneous();
            assert_relative_eq!(tcp, expected, epsilon = 1e-12);
        }
    }
}

/// Serie 1 and CB3 differ by at most 1.65 mm in their parameters (reference §2.1); their flanges
/// by no more than the sum of the differences.
#[test]
fn serie1_and_cb3_flanges_differ_by_millimetres() {
    let (cb3, serie1) = (Ur5::new(Ur5Variant::Cb3), Ur5::new(Ur5Variant::Serie1));
    let mut rng = Lcg(5);
    let mut largest: f64 = 0.0;
    for _ in 0..500 {
        let q = qv(std::array::from_fn(|_| rng.uniform(-PI, PI)));
        let d = cb3.flange_pose(&q).translation.vector - serie1.flange_pose(&q).translation.vector;
        largest = largest.max(d.norm());
    }
    // Each parameter moves the flange along a unit vector: at most the sum of the differences.
    let bound: f64 = CB3
        .iter()
        .zip(&SERIE1)
        .map(|(c, s)| (c.0 - s.0).abs() + (c.1 - s.1).abs())
        .sum();
    assert!(largest > 1e-3 && largest <= bound + 1e-12, "{largest} vs {bound}");
}

/// Each column against central differences of forward kinematics: the TCP point's velocity and
/// the rotation vector of `R(q + h) R(q - h)ᵀ`, over random configurations with a base and a tool.
#[test]
fn the_jacobian_is_the_derivative_of_forward_kinematics() {
    let base = Iso::translation(0.3, -0.2, 0.1) * Iso::rotation(Vec3::new(-0.3, 0.4, 1.0));
    let arm = Ur5::new(Ur5Variant::Cb3)
        .with_base(base)
        .with_tool(RobotConfig::default().tool.iso());
    let mut rng = Lcg(11);
    let h = 1e-6;
    for _ in 0..200 {
        let q = qv(std::array::from_fn(|_| rng.uniform(-TAU, TAU)));
        let j = arm.jacobian(&q);
        for i in 0..6 {
            let (mut plus, mut minus) = (q, q);
            plus[i] += h;
            minus[i] -= h;
            let (tp, tm) = (arm.tcp_pose(&plus), arm.tcp_pose(&minus));
            let v = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
            let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
            assert_relative_eq!(j.fixed_view::<3, 1>(0, i).into_owned(), v, epsilon = 1e-8);
            assert_relative_eq!(j.fixed_view::<3, 1>(3, i).into_owned(), w, epsilon = 1e-8);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The QP IK against the closed form
// ---------------------------------------------------------------------------------------------

/// The closed form first: each of its (up to 8) solutions reproduces the pose in the independent
/// DH product, and the configuration the pose came from is among them.
#[test]
fn the_closed_form_ik_inverts_forward_kinematics() {
    let mut rng = Lcg(17);
    for _ in 0..300 {
        let q = regular_configuration(&mut rng);
        let t = fk_matrix(&CB3, &q.into());
        let solutions: Vec<[f64; 6]> = closed_form_ik(&Ur5::new(Ur5Variant::Cb3), &to_iso(&t))
            .into_iter()
            .map(Into::into)
            .collect();
        // 8 where every branch reaches; the flipped shoulder's branches can fall out of reach.
        assert!(
            solutions.len().is_multiple_of(2) && !solutions.is_empty(),
            "{} solutions",
            solutions.len()
        );
        for s in &solutions {
            assert_relative_eq!(fk_matrix(&CB3, s), t, epsilon = 1e-9);
        }
        let nearest = solutions
            .iter()
            .map(|s| wrapped_distance(&q, s))
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-9, "{q:?}: nearest closed-form solution {nearest:e} away");
    }
}

/// From a start 0.25 rad away per joint, the iterated QP converges onto the pose to 1e-9 and onto
/// one of the closed form's solutions to 1e-7 rad (the arm with its default base and tool: the
/// closed form solves for the flange in the base frame).
#[test]
fn the_qp_converges_onto_a_closed_form_solution() {
    let (arm, ik) = default_arm();
    let mut rng = Lcg(23);
    let mut iterations = Vec::new();
    for _ in 0..60 {
        let q = regular_configuration(&mut rng);
        let target = arm.tcp_pose(&q);
        let start = q + qv(std::array::from_fn(|_| rng.uniform(-0.25, 0.25)));
        let start = start.zip_zip_map(arm.limits().lower(), arm.limits().upper(), |v, l, u| v.clamp(l, u));
        let solution = ik.converge(&arm, &start, &target, &ConvergeOptions::default()).unwrap();
        assert!(
            solution.residual_m < 1e-9 && solution.residual_rad < 1e-9,
            "{solution:?}"
        );
        let closed_form = closed_form_ik(&arm, &target);
        let nearest = closed_form
            .iter()
            .map(|s| wrapped_distance(&solution.q, &(*s).into()))
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < 1e-7,
            "QP solution {:?} is {nearest:e} rad from every closed-form one",
            solution.q
        );
        iterations.push(solution.iterations);
    }
    iterations.sort_unstable();
    assert!(
        iterations[iterations.len() / 2] <= 10,
        "median iterations {iterations:?}"
    );
}

/// The default base reaches both tasks' nominal poses (Peg-in-Hole's start at Φpih = -45°, 0°,
/// 45° and its deepest end; Pick-Up's start, its slot entry and the lift's end at Φpu = ±45°)
/// away from singularities: for each, some closed-form solution has a Jacobian whose smallest
/// singular value is at least 0.15, and the QP converges onto the pose from that solution
/// perturbed by 0.2 rad per joint.
#[test]
fn the_default_base_reaches_both_tasks_nominal_poses() {
    let (arm, ik) = default_arm();
    let rot = |axis: Vec3, deg: f64| Rot::from_axis_angle(&nalgebra::Unit::new_normalize(axis), deg.to_radians());
    let assets = bottlegym_env::scene::SceneAssets::build(bottlegym_env::SceneConfig::default()).unwrap();
    let hole = assets.nominal_hole_pose();
    // The fork's TCP sits 0.205 m up the bottle, 12.5 mm behind the neck's axis (towards the palm).
    let tcp_in_bottle = Iso::translation(0.0125, 0.0, 0.205);
    let mut poses = Vec::new();
    for phi in [-45.0, 0.0, 45.0] {
        let bottle =
            hole * Iso::translation(0.0, 0.0, 0.05) * Iso::from_parts(Translation3::identity(), rot(Vec3::y(), phi));
        poses.push(bottle * tcp_in_bottle);
    }
    poses.push(hole * Iso::translation(0.0, 0.0, -0.025) * tcp_in_bottle);
    // Pick-Up: the bottle at the origin, the neck plane 0.199 m up, the TCP's x towards -x.
    for (x, h) in [(0.0, -0.02), (0.0, 0.02), (-0.06, 0.0)] {
        poses.push(Iso::from_parts(
            Translation3::new(-0.05 - x, 0.0, 0.199 + h),
            rot(Vec3::z(), 180.0),
        ));
    }
    for phi in [-45.0, 45.0] {
        poses.push(Iso::from_parts(
            Translation3::new(-0.08, 0.0, 0.5),
            rot(Vec3::z(), 180.0) * rot(Vec3::y(), -phi),
        ));
    }
    let mut rng = Lcg(29);
    for pose in &poses {
        let (best, q) = closed_form_ik(&arm, pose)
            .into_iter()
            .map(|q| (arm.jacobian(&q).singular_values().min(), q))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .expect("the pose is reachable");
        assert!(best >= 0.15, "{pose}: best smallest singular value {best}");
        let start = q + qv(std::array::from_fn(|_| rng.uniform(-0.2, 0.2)));
        let solution = ik.converge(&arm, &start, pose, &ConvergeOptions::default()).unwrap();
        assert!(solution.residual_m < 1e-9, "{pose}: {solution:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// The QP's bounds and its typed outcomes
// ---------------------------------------------------------------------------------------------

fn joint_value(lower: f64, upper: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => lower..=upper,
        1 => Just(lower),
        1 => Just(upper),
        1 => (0.0..1e-6f64).prop_map(move |d| upper - d),
    ]
}

fn configuration() -> impl Strategy<Value = JointVector> {
    let l = bottlegym_env::robot::JointLimits::ur5();
    let (lo, hi) = (*l.lower(), *l.upper());
    (
        joint_value(lo[0], hi[0]),
        joint_value(lo[1], hi[1]),
        joint_value(lo[2], hi[2]),
        joint_value(lo[3], hi[3]),
        joint_value(lo[4], hi[4]),
        joint_value(lo[5], hi[5]),
    )
        .prop_map(|(a, b, c, d, e, f)| qv([a, b, c, d, e, f]))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Random configurations (some exactly at a limit), random targets up to 1.5 m and π away,
    /// random step lengths and speed limits: every step solves, `|dq_i| ≤ q̇_max,i dt` and
    /// `q_min ≤ q + dq ≤ q_max` hold exactly, and `q` is `q + dq`.
    #[test]
    fn every_qp_step_respects_the_speed_and_position_limits(
        q in configuration(),
        offset in prop::array::uniform3(-0.9..0.9f64),
        rotation in prop::array::uniform3(-1.8..1.8f64),
        dt in 1e-4..0.2f64,
        speed_deg in 10.0..360.0f64,
        gain in 0.1..1.0f64,
        weights in (0.0..10.0f64, 0.1..10.0f64),
    ) {
        let cfg = RobotConfig {
            max_joint_speed_deg_s: [speed_deg; 6],
            ik: IkConfig { limit_gain: gain, position_cost: weights.0, orientation_cost: weights.1, ..IkConfig::default() },
            ..ur5_config()
        };
        let (arm, ik) = (cfg.arm().unwrap().unwrap(), cfg.diff_ik().unwrap());
        let target = Iso::from_parts(Translation3::from(Vec3::from(offset)), Rot::from_scaled_axis(Vec3::from(rotation)))
            * arm.tcp_pose(&q);
        let step = ik.qp_step(&arm, &q, &target, dt).unwrap();
        let l = arm.limits();
        for i in 0..6 {
            prop_assert!(step.dq[i].abs() <= l.max_speed()[i] * dt, "joint {i}: |{}| > {}", step.dq[i], l.max_speed()[i] * dt);
            let next = q[i] + step.dq[i];
            prop_assert!(next >= l.lower()[i] && next <= l.upper()[i], "joint {i}: {next} outside limits");
            prop_assert_eq!(step.q[i], next);
        }
        prop_assert!(l.contains(&step.q));
    }

    /// Any numbers at all, NaN and infinities included: a result or a typed error, never a panic.
    #[test]
    fn no_input_makes_the_ik_panic(
        q in prop::array::uniform6(prop::num::f64::ANY),
        t in prop::array::uniform3(prop::num::f64::ANY),
        r in prop::array::uniform3(prop::num::f64::ANY),
        dt in prop::num::f64::ANY,
    ) {
        let (arm, ik) = default_arm();
        let target = Iso::from_parts(Translation3::from(Vec3::from(t)), Rot::from_scaled_axis(Vec3::from(r)));
        let _ = ik.step(&arm, &qv(q), &target, dt);
    }
}

/// A target 0.6 m beyond the arm's reach (position only: orientation cost 0) converges to a
/// stretched arm (elbow at 0) whose TCP is closest to it: no small move of any joint brings the
/// TCP nearer. The outcome is `Unreachable` with the closest configuration and no joint limit,
/// and a single control step towards it is `Unreachable` too.
#[test]
fn a_target_beyond_reach_converges_to_the_closest_reachable_pose() {
    let (arm, _) = default_arm();
    let ik = DiffIk::new(&IkConfig {
        orientation_cost: 0.0,
        ..IkConfig::default()
    })
    .unwrap();
    let q0 = qv([0.3, -1.2, 1.5, -1.9, -1.57, 0.4]);
    let target = Iso::translation(-1.3, -1.0, 0.5);
    let err = ik
        .converge(&arm, &q0, &target, &ConvergeOptions::default())
        .unwrap_err();
    let IkError::Unreachable {
        residual_m,
        limiting_joint,
        closest,
        ..
    } = err
    else {
        panic!("expected Unreachable, got {err}");
    };
    assert_eq!(limiting_joint, None);
    assert!(closest[2].sin().abs() < 1e-6, "the elbow is straight: {closest:?}");
    let distance = |q: &JointVector| (arm.tcp_pose(q).translation.vector - target.translation.vector).norm();
    assert_relative_eq!(distance(&closest), residual_m, epsilon = 1e-12);
    assert!(residual_m > 0.3);
    let mut rng = Lcg(31);
    for _ in 0..500 {
        let nearby = closest + qv(std::array::from_fn(|_| rng.uniform(-1e-3, 1e-3)));
        assert!(
            distance(&nearby) >= residual_m - 1e-12,
            "a nearby configuration is closer"
        );
    }
    let (arm, ik) = default_arm();
    assert!(matches!(
        ik.step(&arm, &q0, &target, 0.004),
        Err(IkError::Unreachable { .. })
    ));
}

/// A pose that lies beyond a joint's position limit along the way: the shoulder pan from 6.0 rad
/// to 6.6 rad (past 2π), the elbow from 3.0 to 3.3 rad (past π), wrist 3 from -6.0 to -6.6 rad.
/// The QP runs the joint onto its limit, stops there and names it.
#[test]
fn a_joint_limit_that_binds_is_named() {
    let (arm, ik) = default_arm();
    for (joint, from, to, side) in [
        (0, 6.0, 6.6, LimitSide::Upper),
        (2, 3.0, 3.3, LimitSide::Upper),
        (2, -2.9, -3.4, LimitSide::Lower),
        (5, -6.0, -6.6, LimitSide::Lower),
    ] {
        let mut q = qv([0.3, -1.2, 1.5, -1.9, -1.57, 0.4]);
        q[joint] = from;
        let mut beyond = q;
        beyond[joint] = to;
        let err = ik
            .converge(&arm, &q, &arm.tcp_pose(&beyond), &ConvergeOptions::default())
            .unwrap_err();
        let IkError::Unreachable {
            limiting_joint: Some(limit),
            closest,
            ..
        } = &err
        else {
            panic!("joint {joint}: expected Unreachable with a limit, got {err:?}");
        };
        assert_eq!(
            (limit.joint, limit.kind, limit.side),
            (joint, LimitKind::Position, side),
            "{err}"
        );
        let bound = match side {
            LimitSide::Upper => arm.limits().upper()[joint],
            LimitSide::Lower => arm.limits().lower()[joint],
        };
        assert!((closest[joint] - bound).abs() < 1e-9, "{closest:?}");
        assert!(
            err.to_string().contains(bottlegym_env::robot::JOINT_NAMES[joint]),
            "{err}"
        );
        assert!(arm.limits().contains(closest));
    }
}

/// 5 cm in one 4 ms step is 12 m/s: the speed limits bind, the step ends short and names the
/// joint as speed-limited; a 0.4 mm step (0.1 m/s) is within every threshold, short of the
/// target only by the damping's lag (a few per cent of the step, made up in the next steps).
#[test]
fn a_step_too_fast_for_the_joints_names_a_speed_limit() {
    let (arm, ik) = default_arm();
    let q = qv([0.3, -1.2, 1.5, -1.9, -1.57, 0.4]);
    let tcp = arm.tcp_pose(&q);
    let far = Iso::translation(0.05, 0.0, 0.0) * tcp;
    match ik.step(&arm, &q, &far, 0.004) {
        Err(IkError::Unreachable {
            limiting_joint: Some(l),
            residual_m,
            ..
        }) => {
            assert_eq!(l.kind, LimitKind::Velocity);
            assert!(residual_m > 0.01);
        }
        other => panic!("expected a speed limit, got {other:?}"),
    }
    let near = Iso::translation(0.0004, 0.0, 0.0) * tcp;
    let step = ik.step(&arm, &q, &near, 0.004).unwrap();
    assert!(
        step.residual_m < 0.03 * 0.0004 && step.limiting_joint.is_none(),
        "{step:?}"
    );
    let next = ik.step(&arm, &step.q, &near, 0.004).unwrap();
    assert!(next.residual_m < 0.03 * step.residual_m, "{next:?}");
    let (dp, _) = pose_error(&step.tcp, &near);
    assert_relative_eq!(dp.norm(), step.residual_m, epsilon = 1e-15);
}

/// With no task error the step is zero; the posture term, when on, moves towards its reference.
#[test]
fn the_posture_term_pulls_towards_its_reference() {
    let (arm, ik) = default_arm();
    let q = qv([0.3, -1.2, 1.5, -1.9, -1.57, 0.4]);
    let here = arm.tcp_pose(&q);
    let still = ik.qp_step(&arm, &q, &here, 0.01).unwrap();
    assert!(still.dq.amax() < 1e-15, "{:?}", still.dq);
    let cfg = IkConfig {
        posture_cost: 1.0,
        position_cost: 1e-3,
        orientation_cost: 1e-3,
        ..IkConfig::default()
    };
    let posture = qv(cfg.posture_deg.map(f64::to_radians));
    let pulled = DiffIk::new(&cfg).unwrap().qp_step(&arm, &q, &here, 0.01).unwrap();
    assert!(pulled.dq.dot(&(posture - q)) > 0.0, "{:?}", pulled.dq);
}

#[test]
fn bad_ik_inputs_are_typed_errors() {
    let (arm, ik) = default_arm();
    let q = qv([0.3, -1.2, 1.5, -1.9, -1.57, 0.4]);
    let target = arm.tcp_pose(&q);
    let mut nan = q;
    nan[4] = f64::NAN;
    let err = ik.step(&arm, &nan, &target, 0.01).unwrap_err();
    assert!(
        matches!(err, IkError::InvalidInput { .. }) && err.to_string().contains("wrist_2"),
        "{err}"
    );
    let mut outside = q;
    outside[2] = 3.2;
    assert!(matches!(
        ik.step(&arm, &outside, &target, 0.01),
        Err(IkError::OutsideLimits { joint: 2, .. })
    ));
    for dt in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        let err = ik.step(&arm, &q, &target, dt).unwrap_err();
        assert!(err.to_string().contains("dt_s"), "{err}");
    }
    let bad_target = Iso::translation(f64::NAN, 0.0, 0.0);
    assert!(matches!(
        ik.converge(&arm, &q, &bad_target, &ConvergeOptions::default()),
        Err(IkError::InvalidInput { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// Configuration
// ---------------------------------------------------------------------------------------------

#[test]
fn the_default_configuration_is_valid_and_has_no_arm() {
    let cfg = RobotConfig::default();
    cfg.validate().unwrap();
    assert_eq!(cfg.model, RobotModel::None);
    assert!(cfg.arm().unwrap().is_none());
    let round_trip: RobotConfig = toml::from_str(&toml::to_string(&ur5_config()).unwrap()).unwrap();
    assert_eq!(round_trip, ur5_config());
    let serie1 = RobotConfig::from_toml_str("model = \"ur5\"\nvariant = \"serie1\"\n").unwrap();
    assert_eq!(serie1.arm().unwrap().unwrap().variant(), Ur5Variant::Serie1);
    // The default tool turns the flange's z into the TCP's -x and its x into the TCP's z.
    let tool = cfg.tool.iso();
    assert_relative_eq!(tool.rotation * Vec3::x(), -Vec3::z(), epsilon = 1e-15);
    assert_relative_eq!(tool.rotation * Vec3::z(), Vec3::x(), epsilon = 1e-15);
    let slow = RobotConfig::from_toml_str("max_joint_speed_deg_s = [60, 60, 60, 60, 60, 60]\n").unwrap();
    assert_relative_eq!(slow.joint_limits().max_speed()[3], 60f64.to_radians());
}

#[test]
fn bad_config_values_give_invalid_config_naming_the_field() {
    let cases = [
        ("[ik]\ndamping = 0.0\n", "robot.ik.damping"),
        ("[ik]\nlimit_gain = 1.5\n", "robot.ik.limit_gain"),
        ("[ik]\nmax_residual_m = 0.0\n", "robot.ik.max_residual_m"),
        ("[ik]\nmax_residual_deg = nan\n", "robot.ik.max_residual_deg"),
        ("[ik]\nposture_deg = [0, 0, 0, 1000, 0, 0]\n", "robot.ik.posture_deg[3]"),
        (
            "[ik]\nposition_cost = 0.0\norientation_cost = 0.0\n",
            "robot.ik.orientation_cost",
        ),
        ("[ik]\nlm_damping = -1.0\n", "robot.ik.lm_damping"),
        (
            "max_joint_speed_deg_s = [180, 180, -1, 180, 180, 180]\n",
            "robot.max_joint_speed_deg_s[2]",
        ),
        ("[base]\nposition_m = [0.0, inf, 0.0]\n", "robot.base.position_m[1]"),
        ("[base]\nrpy_deg = [0.0, 0.0, 400.0]\n", "robot.base.rpy_deg[2]"),
        ("[tool]\nposition_m = [0.0, 0.0, 2.0]\n", "robot.tool.position_m[2]"),
    ];
    for (toml_text, field) in cases {
        match RobotConfig::from_toml_str(toml_text) {
            Err(EnvError::InvalidConfig { field: f, expected, .. }) => {
                assert_eq!(f, field, "{toml_text}");
                assert!(!expected.is_empty());
            }
            other => panic!("{toml_text}: expected InvalidConfig for {field}, got {other:?}"),
        }
    }
    let err = RobotConfig::from_toml_str("max_joint_speed_deg_s = [180, 180, 180, 180, 180, 0]\n").unwrap_err();
    assert!(err.to_string().contains("wrist_3"), "{err}");
    for unparsable in [
        "model = \"ur10\"\n",
        "[ik]\ngain = 1\n",
        "variant = \"cb2\"\n",
        "reach_m = 1\n",
    ] {
        assert!(
            matches!(RobotConfig::from_toml_str(unparsable), Err(EnvError::ConfigParse(_))),
            "{unparsable}"
        );
    }
    // The IK's own constructor checks its table too.
    let err = DiffIk::new(&IkConfig {
        damping: -1.0,
        ..IkConfig::default()
    })
    .unwrap_err();
    assert!(err.to_string().contains("robot.ik.damping"), "{err}");
}
