//! The arm's compliance (`scene.compliance.model = "spring"`) against physics: Hooke's law for a
//! steady force and torque on the hand, no overshoot at critical damping, and the bottle's weight
//! sagging the hand by m·g/k.

use bottlegym_env::math::{Iso, Vec3, from_pose};
use bottlegym_env::scene::{SceneAssets, add_compliant_gripper};
use bottlegym_env::scene_config::{ArmModel, ComplianceConfig, SceneConfig};
use bottlegym_env::sim_world::SimWorld;
use bottlegym_env::{Env, NoiseModel, PegInHole, PegInHoleConfig, Preset};
use rapier3d::prelude::*;

fn spring() -> ComplianceConfig {
    ComplianceConfig {
        model: ArmModel::Spring,
        ..ComplianceConfig::default()
    }
}

/// A hand on the spring alone, parked in free space, with a steady `force` and `torque` on it:
/// the hand's displacement and rotation after each step, for `steps` steps.
fn loaded_hand(cfg: &ComplianceConfig, force: Vec3, torque: Vec3, steps: usize) -> Vec<(Vec3, Vec3)> {
    let assets = SceneAssets::build(SceneConfig::default()).unwrap();
    let mut world = SimWorld::new(&assets.config.physics);
    let park = Iso::translation(0.0, 0.0, 1.0);
    let g = add_compliant_gripper(&mut world, &assets, &park, cfg, false);
    let mut pipeline = PhysicsPipeline::new();
    world.bodies_mut()[g.hand].add_force(Vector::new(force.x, force.y, force.z), true);
    world.bodies_mut()[g.hand].add_torque(Vector::new(torque.x, torque.y, torque.z), true);
    (0..steps)
        .map(|_| {
            world.step(&mut pipeline);
            let at = park.inverse() * from_pose(world.bodies()[g.hand].position());
            (at.translation.vector, at.rotation.scaled_axis())
        })
        .collect()
}

#[test]
fn a_steady_force_and_torque_deflect_the_hand_by_hookes_law() {
    let cfg = spring();
    let (f, tau) = (Vec3::new(20.0, -30.0, 10.0), Vec3::new(0.0, 4.0, -2.0));
    let path = loaded_hand(&cfg, f, tau, 240);
    let (x, r) = path.last().unwrap();
    let (dx, dr) = (f / cfg.linear_stiffness_n_per_m, tau / cfg.angular_stiffness_nm_per_rad);
    assert!((x - dx).norm() < 0.02 * dx.norm(), "deflection {x:?}, Hooke {dx:?}");
    assert!((r - dr).norm() < 0.02 * dr.norm(), "rotation {r:?}, Hooke {dr:?}");
}

#[test]
fn critical_damping_does_not_overshoot_and_no_damping_rings() {
    let f = Vec3::new(50.0, 0.0, 0.0);
    let peak = |ratio: f64| {
        let cfg = ComplianceConfig {
            damping_ratio: ratio,
            ..spring()
        };
        let path = loaded_hand(&cfg, f, Vec3::zeros(), 240);
        let max = path.iter().map(|(x, _)| x.x).fold(f64::MIN, f64::max);
        max / (f.x / cfg.linear_stiffness_n_per_m)
    };
    // Critically damped: the approach to F/k is monotone. Undamped: a step load swings to twice
    // its static deflection (less the solver's numerical damping).
    assert!(peak(1.0) < 1.01, "critically damped peak {:.3} of F/k", peak(1.0));
    assert!(peak(0.0) > 1.5, "undamped peak {:.3} of F/k", peak(0.0));
}

#[test]
fn the_held_bottle_sags_the_hand_by_its_weight_over_the_stiffness() {
    let mut cfg = PegInHoleConfig::preset(Preset::Robot);
    cfg.noise.model = NoiseModel::None;
    // Soft enough that the sag is measurable far above the solver's error.
    cfg.scene.compliance.linear_stiffness_n_per_m = 2e3;
    let k = cfg.scene.compliance.linear_stiffness_n_per_m;
    let mass = bottlegym_env::bottle::BottleShapes::build(&cfg.scene.bottle)
        .unwrap()
        .mass_properties
        .mass();
    let mut env = PegInHole::new(cfg).unwrap();
    env.reset(Some(0)).unwrap();
    // The bottle's rest pose in the flange's frame includes the hand's sag; the rigid arm's does not.
    let soft = env.task().nominal_bottle_in_gripper();
    let mut rigid_cfg = PegInHoleConfig::preset(Preset::Robot);
    rigid_cfg.scene.compliance.model = ArmModel::Rigid;
    let rigid = PegInHole::new(rigid_cfg).unwrap().task().nominal_bottle_in_gripper();
    let sag = rigid.translation.z - soft.translation.z;
    let hooke = mass * 9.81 / k;
    assert!(
        (sag - hooke).abs() < 0.1 * hooke,
        "sag {:.3} mm, m g / k = {:.3} mm",
        1e3 * sag,
        1e3 * hooke
    );
}
