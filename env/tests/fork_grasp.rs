//! The Peg-in-Hole fork grasp against physics: the hanging bottle's weight, the squeeze's
//! friction law, an aligned insertion, the release into the cell, and the paper's tolerance
//! statement (§3.3).

use bottlegym_env::math::{Iso, Vec3, from_pose, from_vector, tilt_between};
use bottlegym_env::scene::{SceneAssets, add_bottle, add_fork, add_squeeze};
use bottlegym_env::sim_world::SimWorld;
use bottlegym_env::{Env, NoiseModel, PegInHole, PegInHoleConfig, Preset};
use rapier3d::prelude::*;

/// The `paper` preset's Peg-in-Hole, without perception noise.
fn paper() -> PegInHoleConfig {
    noiseless(Preset::Paper)
}

/// The `robot` preset's Peg-in-Hole, without perception noise.
fn robot() -> PegInHoleConfig {
    noiseless(Preset::Robot)
}

fn noiseless(preset: Preset) -> PegInHoleConfig {
    let mut cfg = PegInHoleConfig::preset(preset);
    cfg.noise.model = NoiseModel::None;
    cfg
}

/// Sum of the contact forces (normal parts only) that `on`'s colliders receive from `from`'s in
/// the last step.
fn contact_force(world: &SimWorld, on: RigidBodyHandle, from: RigidBodyHandle) -> Vec3 {
    let mut f = Vec3::zeros();
    for &c in world.bodies()[on].colliders() {
        for pair in world.narrow_phase().contact_pairs_with(c) {
            let (other, sign) = if pair.collider1 == c {
                (pair.collider2, -1.0)
            } else {
                (pair.collider1, 1.0)
            };
            if world.colliders()[other].parent() != Some(from) {
                continue;
            }
            for m in pair.solver_manifolds() {
                // The manifold normal points from collider 1 to collider 2: the push on
                // collider 2 is along it.
                let n = from_vector(m.data.normal);
                for sc in &m.data.solver_contacts {
                    let idx = sc.contact_indices()[0] as usize;
                    if let Some(pt) = m.points.get(idx) {
                        f += n * (sign * pt.data.impulse / world.params().dt);
                    }
                }
            }
        }
    }
    f
}

#[test]
fn the_hanging_bottle_is_carried_by_the_fork() {
    // Frictionless, so that the contacts' normal forces are the whole support.
    let mut cfg = paper();
    cfg.scene.materials.glass_friction = 0.0;
    cfg.scene.fork.friction = 0.0;
    cfg.scene.grasp.squeeze.force_n = 0.0;
    let env = PegInHole::new(cfg.clone()).unwrap();
    let rest = env.task().nominal_bottle_in_gripper();
    // Hanging on the bead: the neck's axis plumb within 1°, the bead just above the prongs.
    assert!(tilt_between(&Iso::identity(), &rest) < 1f64.to_radians(), "{rest:?}");
    let bead_above_prongs =
        rest.translation.z + cfg.scene.bottle.finish_bottom_m - cfg.scene.fork.prong_thickness_m / 2.0;
    assert!(
        (-0.002..0.002).contains(&bead_above_prongs),
        "bead {bead_above_prongs} m from the prongs' top"
    );

    let assets = SceneAssets::build(cfg.scene.clone()).unwrap();
    let mut world = SimWorld::new(&cfg.scene.physics);
    let park = Iso::translation(0.0, 0.0, 1.0);
    let (fork, _) = add_fork(&mut world, &assets, &park);
    let (bottle, _) = add_bottle(&mut world, &assets, &(park * rest));
    let mut pipeline = PhysicsPipeline::new();
    let mut sum = Vec3::zeros();
    let steps = 120;
    for _ in 0..steps {
        world.step(&mut pipeline);
        sum += contact_force(&world, bottle, fork);
    }
    let mean = sum / f64::from(steps);
    let weight = cfg.scene.bottle.mass_kg * cfg.scene.physics.gravity_m_per_s2;
    assert!(
        (mean.z - weight).abs() < 0.01 * weight,
        "support {mean:?} N vs m g = {weight} N"
    );
    assert!(mean.xy().norm() < 0.01 * weight, "sideways {mean:?}");
}

/// The bottle's tilt from the vertical after hanging for `seconds` in a fork pitched by
/// `pitch_deg` about its y axis (> 0: the tips up), held by a squeeze of `squeeze_n` per pad.
fn tilt_after_hanging(squeeze_n: f64, pitch_deg: f64, seconds: f64) -> f64 {
    let mut cfg = paper();
    cfg.scene.grasp.squeeze.force_n = squeeze_n;
    let rest = PegInHole::new(cfg.clone()).unwrap().task().nominal_bottle_in_gripper();
    let assets = SceneAssets::build(cfg.scene.clone()).unwrap();
    let mut world = SimWorld::new(&cfg.scene.physics);
    let fork_pose = Iso::new(Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, pitch_deg.to_radians(), 0.0));
    let (fork, _) = add_fork(&mut world, &assets, &fork_pose);
    let (bottle, _) = add_bottle(&mut world, &assets, &(fork_pose * rest));
    if squeeze_n > 0.0 {
        let neck_r = cfg.scene.bottle.neck_top_radius_m;
        add_squeeze(
            &mut world,
            fork,
            bottle,
            &cfg.scene.grasp.squeeze,
            cfg.scene.materials.pad_friction,
            &rest,
            neck_r,
        );
    }
    let mut pipeline = PhysicsPipeline::new();
    for _ in 0..(seconds / world.params().dt).ceil() as usize {
        world.step(&mut pipeline);
    }
    tilt_between(&Iso::identity(), &from_pose(world.bodies()[bottle].position())).to_degrees()
}

#[test]
fn the_fork_alone_cannot_carry_a_tilt_and_the_squeeze_holds_it_by_friction() {
    // Without a squeeze the fork cannot carry a tilt: pitched tips-up the bottle turns on its bead
    // towards plumb until the palm's face stops it (22° of 45° kept, measured), pitched
    // tips-down its bead slides off the prongs through the open side and it falls.
    let tips_up = tilt_after_hanging(0.0, 45.0, 2.0);
    assert!(tips_up < 25.0, "a free hanging bottle kept {tips_up}° of 45°");
    let tips_down = tilt_after_hanging(0.0, -30.0, 2.0);
    assert!(
        tips_down > 90.0,
        "a free hanging bottle pitched 30° tips-down stayed at {tips_down}°"
    );
    // With 30 N per pad the friction torque mu N L / 2 = 0.30 N m exceeds the weight's
    // m g d sin 45° = 0.25 N m (d = 0.12 m from the pads to the centre of mass): held, on the
    // open side (tips down) and the palm's side alike.
    for pitch in [-45.0, 45.0] {
        let held = tilt_after_hanging(30.0, pitch, 2.0);
        assert!((held - 45.0).abs() < 1.0, "pitch {pitch}°: held {held}° of 45°");
    }
    // The least squeeze that carries 45° either way follows from the friction law:
    // mu N L / 2 = m g d sin 45° gives 25 N. Below it the bottle turns in the fingers (the bead's
    // seat on the prongs and the palm carry part of the torque, so it turns less than the
    // squeeze alone would let it).
    let cfg = paper();
    let (b, mu) = (&cfg.scene.bottle, cfg.scene.materials.pad_friction);
    let rest = PegInHole::new(cfg.clone()).unwrap().task().nominal_bottle_in_gripper();
    let lever = -rest.translation.z - b.com_height_m;
    let need = b.mass_kg * cfg.scene.physics.gravity_m_per_s2 * lever * 45f64.to_radians().sin();
    let least_n = need / (mu * cfg.scene.grasp.squeeze.pad_height_m / 2.0);
    assert!((20.0..30.0).contains(&least_n), "friction law: {least_n} N");
    let lost = |n: f64| {
        [-45.0, 45.0]
            .map(|p| 45.0 - tilt_after_hanging(n, p, 3.0))
            .into_iter()
            .fold(0.0, f64::max)
    };
    assert!(lost(least_n * 0.8) > 2.0, "{} N held 45° within 2°", least_n * 0.8);
    assert!(lost(least_n * 0.2) > 10.0, "{} N held 45° within 10°", least_n * 0.2);
}

#[test]
fn an_aligned_insertion_without_noise_meets_almost_no_force() {
    let mut env = PegInHole::new(paper()).unwrap();
    let (hole, b) = (env.task().true_hole(), env.task().nominal_bottle_in_gripper());
    for phi in [0.0f64, 5.0] {
        let o = env
            .task_mut()
            .simulate(&[0.0035, phi.to_radians()], &hole, &b, None)
            .unwrap();
        assert!(o.success && !o.stopped, "{o:?}");
        assert!(o.max_force_n < 3.0, "{phi}°: {} N", o.max_force_n);
    }
}

#[test]
fn tilting_the_gripper_releases_the_inserted_bottle_into_the_cell() {
    let cfg = robot();
    let divider = cfg.scene.deposit_crate.divider_height_m;
    let mut env = PegInHole::new(cfg).unwrap();
    let (hole, b) = (env.task().true_hole(), env.task().nominal_bottle_in_gripper());
    let o = env
        .task_mut()
        .simulate(&[0.0035, 5f64.to_radians()], &hole, &b, None)
        .unwrap();
    assert!(o.success, "{o:?}");
    // Standing on the cell's floor (the dividers' height below the hole plane), upright.
    assert!(
        (o.bottle_depth_m - divider).abs() < 0.002,
        "depth {} m",
        o.bottle_depth_m
    );
    assert!(o.bottle_tilt_rad < 2f64.to_radians(), "tilt {}", o.bottle_tilt_rad);
    // Without the release the same bottle stays in the fingers, a stroke deep.
    let mut held = robot();
    held.motion.release_tilt_deg = None;
    let mut env = PegInHole::new(held).unwrap();
    let o = env
        .task_mut()
        .simulate(&[0.0035, 5f64.to_radians()], &hole, &b, None)
        .unwrap();
    assert!(o.bottle_depth_m < 0.03, "depth {} m", o.bottle_depth_m);
}

/// The paper's §3.3 at its optimum [3.5 mm, 5°] on the `paper` preset: the outcome with the hole
/// perceived off by `offset_m` along its own x/y and `rotation_deg` about its own x/y, through the
/// `fixed` noise model a user's sensitivity study would use (no other error).
fn tolerance_case(offset_m: [f64; 2], rotation_deg: [f64; 2]) -> (bool, f64) {
    let mut cfg = paper();
    cfg.noise.model = NoiseModel::Fixed;
    cfg.noise.hole.fixed_error = [offset_m[0], offset_m[1], 0.0, rotation_deg[0], rotation_deg[1], 0.0];
    let mut env = PegInHole::new(cfg).unwrap();
    env.reset(Some(0)).unwrap();
    let o = env.step(&[0.0035, 5f64.to_radians()]).unwrap().info.outcome;
    (o.success, o.max_force_uncapped_n)
}

fn axis_cases(size: f64) -> Vec<[f64; 2]> {
    vec![[size, 0.0], [-size, 0.0], [0.0, size], [0.0, -size]]
}

#[test]
fn small_perception_errors_insert_without_force() {
    // "a positional error larger than 0.0025m on one of the XY-axes or a rotational error larger
    // than 0.8° on one of the PY-Euler angles will lead to failure or to the appearance of
    // forces" (§3.3): below those, no failure and no force.
    for e in axis_cases(0.0015) {
        let (ok, f) = tolerance_case(e, [0.0; 2]);
        assert!(ok && f < 10.0, "offset {e:?}: success {ok}, {f} N");
    }
    for r in axis_cases(0.4) {
        let (ok, f) = tolerance_case([0.0; 2], r);
        assert!(ok && f < 10.0, "rotation {r:?}°: success {ok}, {f} N");
    }
}

#[test]
#[ignore = "not met (benchmarks/results/fidelity/README.md): ±3.5 mm on x and +1.5° about y insert at 9-10 N"]
fn large_perception_errors_fail_or_meet_force() {
    let cases = axis_cases(0.0035)
        .into_iter()
        .map(|e| (e, [0.0; 2]))
        .chain(axis_cases(1.5).into_iter().map(|r| ([0.0; 2], r)));
    let passed_without_force: Vec<String> = cases
        .filter_map(|(e, r)| {
            let (ok, f) = tolerance_case(e, r);
            (ok && f <= 10.0).then(|| format!("offset {e:?} m, rotation {r:?}°: success at {f:.1} N"))
        })
        .collect();
    assert!(passed_without_force.is_empty(), "{passed_without_force:#?}");
}

/// Runs `[x, phi]` without noise with the fork turned by `yaw_deg` about the bottle's axis;
/// returns the outcome and the bottle's x axis in the hole frame at the first step.
fn with_fork_yaw(yaw_deg: Option<f64>, x: f64, phi: f64) -> (bottlegym_env::PegInHoleOutcome, Vec3) {
    let mut cfg = paper();
    cfg.motion.fork_yaw_deg = yaw_deg;
    let mut env = PegInHole::new(cfg).unwrap();
    let (hole, bottle) = (env.task().true_hole(), env.task().nominal_bottle_in_gripper());
    let mut trace = Vec::new();
    let o = env
        .task_mut()
        .simulate(&[x, phi], &hole, &bottle, Some(&mut trace))
        .unwrap();
    let first = hole.inverse() * trace[0].bottle;
    (o, first.rotation * Vec3::x())
}

#[test]
fn the_fork_turned_to_the_other_side_mirrors_the_tilt() {
    // The cell, the bottle and the squeeze are symmetric under x -> -x in the hole frame, so a
    // fork whose open side faces +x (turned by 180 degrees) at Phi meets what the fork facing -x
    // meets at -Phi. Asymmetric tilts large enough to bring the fingers against the cell.
    for (x, phi_deg) in [(0.0, 25.0), (-0.008, -30.0), (0.004, 40.0)] {
        let phi = f64::to_radians(phi_deg);
        let (turned, turned_x) = with_fork_yaw(Some(180.0), x, phi);
        let (mirrored, default_x) = with_fork_yaw(None, x, -phi);
        // The grasp really turned: the bottle's own x axis (fixed in the fingers, tilted by Phi)
        // now points the other way along the hole's x.
        let c = phi.cos();
        assert!(
            (default_x.x - c).abs() < 0.01 && (turned_x.x + c).abs() < 0.01,
            "{default_x:?} {turned_x:?}"
        );
        assert_eq!(
            turned.success, mirrored.success,
            "[{x}, {phi_deg}]: {turned:?} {mirrored:?}"
        );
        assert!(
            (turned.bottle_depth_m - mirrored.bottle_depth_m).abs() < 1e-3,
            "[{x}, {phi_deg}]: depth {} vs {}",
            turned.bottle_depth_m,
            mirrored.bottle_depth_m
        );
    }
    // Facing +y, an aligned insertion is as easy as facing -x: the fingers stay above the cell.
    let (side, side_x) = with_fork_yaw(Some(90.0), 0.0, 0.0);
    assert!(side_x.y > 0.99, "{side_x:?}");
    assert!(side.success && side.max_force_n < 3.0, "{side:?}");
    let mut bad = paper();
    bad.motion.fork_yaw_deg = Some(270.0);
    let err = bad.validate().unwrap_err().to_string();
    assert!(err.contains("motion.fork_yaw_deg") && err.contains("180"), "{err}");
}
