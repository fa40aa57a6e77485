//! The arm's differential IK per control step (issue #17): wall time of one
//! `DiffIk::qp_step` (TCP pose and Jacobian, the clarabel QP with its scaling and polish, the
//! forward kinematics of the result), median and p99 in µs, over random small steps.
//!
//! Each run follows `--walks` random walks of `--steps-per-walk` steps from random regular
//! configurations of the default UR5 (CB3, default base and tool, default IK settings): the
//! target moves by a random twist per step whose speed drifts smoothly up to the paper's peaks
//! (0.375 m/s, 113 °/s), so the QP sees what tracking a path sees, including steps where a joint
//! is speed-limited. Two step lengths: the physics step (1/240 s) and the control environments'
//! step (1/20 s). A step that ends above the IK's residual thresholds (1 mm, 0.5°) is counted and
//! the walk re-anchored where the arm got to. Seeded; 200 untimed warm-up steps first.
//!
//! `cargo run --release -p bottlegym-benchmarks --bin ik_timing [-- --walks 20 --steps-per-walk 250 --seed 0
//! --lm-damping 1]`

use std::time::Instant;

use bottlegym_benchmarks::flag_or;
use bottlegym_env::math::{Iso, Rot, Vec3};
use bottlegym_env::rng::episode_rng;
use bottlegym_env::robot::{DiffIk, JointVector, RobotConfig, RobotModel, Ur5};
use rand::Rng;

/// What one step length's run measured.
struct Run {
    micros: Vec<f64>,
    qp_iterations: Vec<u32>,
    speed_limited: usize,
    position_limited: usize,
    unreachable: usize,
    failed: usize,
}

fn random_unit(rng: &mut impl Rng) -> Vec3 {
    loop {
        let v = Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        if v.norm() > 0.1 && v.norm() <= 1.0 {
            return v.normalize();
        }
    }
}

fn run(arm: &Ur5, ik: &DiffIk, dt: f64, walks: usize, steps: usize, seed: u64, warmup: usize) -> Run {
    let mut rng = episode_rng(seed);
    let mut out = Run {
        micros: Vec::with_capacity(walks * steps),
        qp_iterations: Vec::with_capacity(walks * steps),
        speed_limited: 0,
        position_limited: 0,
        unreachable: 0,
        failed: 0,
    };
    let (max_v, max_w) = (0.375, 113f64.to_radians());
    let mut done = 0usize;
    for _ in 0..walks {
        let mut q = JointVector::from_fn(|i, _| match i {
            1 => rng.random_range(-2.8..-0.3),
            2 => rng.random_range(0.4..2.6) * if rng.random_bool(0.5) { 1.0 } else { -1.0 },
            4 => rng.random_range(0.4..2.7) * if rng.random_bool(0.5) { 1.0 } else { -1.0 },
            _ => rng.random_range(-3.0..3.0),
        });
        let mut target = arm.tcp_pose(&q);
        let (mut v, mut w) = (random_unit(&mut rng) * max_v * 0.5, random_unit(&mut rng) * max_w * 0.5);
        for _ in 0..steps {
            // The twist drifts: a smooth, bounded random walk of the target's velocity.
            v = (v * 0.95 + random_unit(&mut rng) * max_v * 0.1).cap_magnitude(max_v);
            w = (w * 0.95 + random_unit(&mut rng) * max_w * 0.1).cap_magnitude(max_w);
            target = Iso::from_parts(
                (target.translation.vector + v * dt).into(),
                Rot::from_scaled_axis(w * dt) * target.rotation,
            );
            let start = Instant::now();
            let result = ik.qp_step(arm, &q, &target, dt);
            let elapsed = start.elapsed().as_secs_f64() * 1e6;
            done += 1;
            match result {
                Ok(step) => {
                    if done > warmup {
                        out.micros.push(elapsed);
                        out.qp_iterations.push(step.qp_iterations);
                        match step.limiting_joint.map(|l| l.kind) {
                            Some(bottlegym_env::robot::LimitKind::Velocity) => out.speed_limited += 1,
                            Some(bottlegym_env::robot::LimitKind::Position) => out.position_limited += 1,
                            None => {}
                        }
                        let c = ik.config();
                        if step.residual_m > c.max_residual_m || step.residual_rad > c.max_residual_deg.to_radians() {
                            out.unreachable += 1;
                        }
                    }
                    q = step.q;
                    // A target the arm could not follow within the thresholds (a speed limit near
                    // a singularity, a position limit) is re-anchored where the arm got to: the
                    // walk goes on from there instead of counting one lag many times.
                    let c = ik.config();
                    if step.residual_m > c.max_residual_m || step.residual_rad > c.max_residual_deg.to_radians() {
                        target = step.tcp;
                    }
                }
                Err(_) => {
                    out.failed += 1;
                    target = arm.tcp_pose(&q);
                }
            }
        }
    }
    out
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i]
}

fn main() {
    let walks: usize = flag_or("--walks", 20);
    let steps: usize = flag_or("--steps-per-walk", 250);
    let seed: u64 = flag_or("--seed", 0);
    let mut cfg = RobotConfig {
        model: RobotModel::Ur5,
        ..RobotConfig::default()
    };
    cfg.ik.lm_damping = flag_or("--lm-damping", cfg.ik.lm_damping);
    let arm = cfg.arm().expect("default configuration").expect("a UR5");
    let ik = cfg.diff_ik().expect("default IK settings");

    // The chain alone, for scale: forward kinematics and Jacobian per step.
    let q = JointVector::new(0.3, -1.2, 1.5, -1.9, -1.57, 0.4);
    let reps = 20_000;
    let start = Instant::now();
    let mut sink = 0.0;
    for k in 0..reps {
        let (tcp, j) = arm.tcp_pose_and_jacobian(&(q * (1.0 + 1e-9 * k as f64)));
        sink += tcp.translation.x + j[(0, 0)];
    }
    let chain_us = start.elapsed().as_secs_f64() * 1e6 / reps as f64;
    std::hint::black_box(sink);

    println!(
        "UR5 CB3, default base/tool/IK settings (lm_damping {}); {walks} walks x {steps} steps per step length, seed {seed}",
        cfg.ik.lm_damping
    );
    println!("TCP pose + Jacobian alone: {chain_us:.2} µs");
    println!();
    println!(
        "| step length | timed steps | median µs | p90 µs | p99 µs | max µs | mean QP iterations | speed-limited | position-limited | above residual threshold | failed |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (label, dt) in [("1/240 s (physics)", 1.0 / 240.0), ("1/20 s (control)", 1.0 / 20.0)] {
        let mut r = run(&arm, &ik, dt, walks, steps, seed, 200);
        r.micros.sort_by(f64::total_cmp);
        let n = r.micros.len();
        let mean_iter = r.qp_iterations.iter().map(|&i| f64::from(i)).sum::<f64>() / n as f64;
        println!(
            "| {label} | {n} | {:.1} | {:.1} | {:.1} | {:.1} | {mean_iter:.1} | {} | {} | {} | {} |",
            percentile(&r.micros, 0.5),
            percentile(&r.micros, 0.9),
            percentile(&r.micros, 0.99),
            r.micros[n - 1],
            r.speed_limited,
            r.position_limited,
            r.unreachable,
            r.failed,
        );
    }
}
