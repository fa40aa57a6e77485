//! The paper's arm (§3.1: a Care-O-Bot with a UR5) as mathematics: the UR5's kinematic chain,
//! its forward kinematics and Jacobian, its joint limits, and differential inverse kinematics as
//! a QP per control step (mink/pink's formulation, solved by clarabel).
//!
//! With `robot.model = "ur5"` the environments execute their TCP paths with it
//! ([`ArmDrive`]): reach, joint limits and speeds that a free-floating TCP does not have, and
//! links that can touch the crate. The facts and their sources are in
//! `shared/reference/robot-and-scene.md` §2-3.
//!
//! **Frames.** The world is the scene's: z up, the table top at z = 0. The arm's base is its DH
//! frame 0 ([`BasePose`], in the world), the flange its DH frame 6 (z out of the tool plate), the
//! tool centre point the flange composed with [`ToolOffset`]. Joint `i` is 0-based, shoulder pan
//! first ([`JOINT_NAMES`]). Jacobians are geometric, in the world frame, linear rows first.
//!
//! **Units.** Metres, radians, seconds in the API; the TOML table takes the base and tool
//! orientations and the speed limits in degrees, as named (`rpy_deg`, `max_joint_speed_deg_s`).
//!
//! | module | owns |
//! |---|---|
//! | `ur5` | [`Ur5`]: DH chain ([`Ur5Variant`] CB3 or serie 1), forward kinematics, Jacobian, [`JointLimits`] |
//! | `ik` | [`DiffIk`]: the per-step QP, [`IkStep`], convergence to a pose, [`IkError`] |
//! | `closed_form` | [`closed_form_ik`]: the up to eight configurations of a pose (Hawkins' solve) |
//! | `drive` | [`ArmDrive`]: the arm in a world, links as kinematic capsules, [`ArmReport`] |
//! | `config` | [`RobotConfig`]: the `[robot]` table (model, variant, base, tool, speeds, IK) |
//! | `qp` | the box QP on clarabel (scaling, settings, polish); private |
//!
//! # Example
//!
//! ```
//! use bottlegym_env::robot::{ConvergeOptions, RobotConfig, RobotModel};
//! let cfg = RobotConfig { model: RobotModel::Ur5, ..RobotConfig::default() };
//! let arm = cfg.arm().unwrap().expect("a UR5");
//! let ik = cfg.diff_ik().unwrap();
//! let q0 = bottlegym_env::robot::JointVector::new(0.0, -1.2, 1.6, -1.9, -1.57, 0.0);
//! // Where is the TCP, and how fast does it move per joint?
//! let tcp = arm.tcp_pose(&q0);
//! let jacobian = arm.jacobian(&q0);
//! assert!(jacobian.determinant().abs() > 1e-6);
//! // Move 5 cm along the world's x: one 4 ms step cannot (the joints' speed limits) ...
//! let target = bottlegym_env::math::Iso::translation(0.05, 0.0, 0.0) * tcp;
//! assert!(ik.step(&arm, &q0, &target, 0.004).is_err());
//! // ... but iterating the QP converges onto it.
//! let solution = ik.converge(&arm, &q0, &target, &ConvergeOptions::default()).unwrap();
//! assert!(solution.residual_m < 1e-9);
//! ```

pub mod closed_form;
pub mod config;
pub mod drive;
pub mod ik;
mod qp;
pub mod ur5;

pub use closed_form::{best_closed_form_ik, closed_form_ik};
pub use config::{BasePose, RobotConfig, RobotModel, ToolOffset};
pub use drive::{ArmDrive, ArmOutcome, ArmReport, LINK_NAMES, LINK_RADII_M, LinkContact, Touched, Unreachable};
pub use ik::{
    ConvergeOptions, DiffIk, IkConfig, IkError, IkSolution, IkStep, LimitKind, LimitSide, LimitingJoint, pose_error,
};
pub use ur5::{
    ChainFrames, DhJoint, ELBOW, JOINT_NAMES, Jacobian, JointLimits, JointVector, N_JOINTS, Ur5, Ur5Variant,
};
