//! The UR5's kinematic chain in standard Denavit-Hartenberg form: forward kinematics of every
//! link frame, the flange and the tool centre point, the TCP's geometric Jacobian, and the joint
//! limits.
//!
//! Joint `i` (0-based, shoulder pan first) turns link frame `i` into link frame `i + 1` by
//! `Rz(q_i) · Tz(d_i) · Tx(a_i) · Rx(α_i)` (standard DH, the UR manual's convention). Frame 0 is
//! the arm's base (z up the shoulder-pan axis), frame 6 the flange (z out of the tool plate).
//! `ur_kinematics`' `base_link` is frame 0 turned by π about z, its `ee_link` frame 6 with the
//! axes permuted (reference §2.3); this module uses the raw DH frames only.

use nalgebra as na;
use serde::{Deserialize, Serialize};

use crate::error::{Result, config_error};
use crate::math::{Iso, Rot, Vec3};

/// The number of joints of the arm.
pub const N_JOINTS: usize = 6;

/// Joint angles (rad), velocities (rad/s) or displacements (rad), shoulder pan first.
pub type JointVector = na::Vector6<f64>;

/// A 6 × 6 geometric Jacobian: rows 0-2 the TCP's linear velocity (m/s), rows 3-5 its angular
/// velocity (rad/s), both in the world frame, per unit speed of each joint (columns).
pub type Jacobian = na::Matrix6<f64>;

/// The joints' names, as Universal Robots and ROS call them (SRC `ur_description`).
pub const JOINT_NAMES: [&str; N_JOINTS] = [
    "shoulder_pan",
    "shoulder_lift",
    "elbow",
    "wrist_1",
    "wrist_2",
    "wrist_3",
];

/// The index of the elbow joint, the one joint limited to ±π (reference §2.2).
pub const ELBOW: usize = 2;

/// Which UR5 generation's DH parameters the chain uses (reference §2.1).
///
/// The two differ by at most 1.65 mm (d5); SDU's RobWork model of 2013-2015 used serie 1, the
/// current CB3 manual and `ur_kinematics` give CB3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Ur5Variant {
    /// The CB3 ("serie 3") arm. SRC: UR CB3 manual, appendix B; `ur_kin.cpp` `UR5_PARAMS`.
    #[default]
    Cb3,
    /// The original UR-6-85-5-A ("serie 1"). SRC: RobWork `UR-6-85-5-A/UR.wc.xml`.
    Serie1,
}

impl Ur5Variant {
    /// The six joints' DH parameters, shoulder pan first.
    pub fn dh(self) -> [DhJoint; N_JOINTS] {
        use std::f64::consts::FRAC_PI_2;
        let (d1, a2, a3, d4, d5, d6) = match self {
            Self::Cb3 => (0.089159, -0.42500, -0.39225, 0.10915, 0.09465, 0.08230),
            Self::Serie1 => (0.08920, -0.42500, -0.39243, 0.10900, 0.09300, 0.08200),
        };
        [
            DhJoint::new(0.0, d1, FRAC_PI_2),
            DhJoint::new(a2, 0.0, 0.0),
            DhJoint::new(a3, 0.0, 0.0),
            DhJoint::new(0.0, d4, FRAC_PI_2),
            DhJoint::new(0.0, d5, -FRAC_PI_2),
            DhJoint::new(0.0, d6, 0.0),
        ]
    }
}

/// One joint's standard DH parameters: link length `a` (m), offset `d` (m), twist `alpha` (rad).
/// The joint angle is the variable; the UR5 has no angle offsets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhJoint {
    /// Link length along the new x axis (m).
    pub a: f64,
    /// Offset along the old z axis (m).
    pub d: f64,
    /// Twist about the new x axis (rad).
    pub alpha: f64,
}

impl DhJoint {
    /// A joint with the given parameters.
    pub const fn new(a: f64, d: f64, alpha: f64) -> Self {
        Self { a, d, alpha }
    }

    /// The transform from this joint's frame to the next at joint angle `q` (rad):
    /// `Rz(q) · Tz(d) · Tx(a) · Rx(alpha)`.
    pub fn transform(&self, q: f64) -> Iso {
        let (s, c) = q.sin_cos();
        let rotation = Rot::from_axis_angle(&Vec3::z_axis(), q) * Rot::from_axis_angle(&Vec3::x_axis(), self.alpha);
        Iso::from_parts(na::Translation3::new(self.a * c, self.a * s, self.d), rotation)
    }
}

/// The joints' position (rad) and speed (rad/s) limits.
///
/// The defaults ([`JointLimits::ur5`]) are the reference's (§2.2): ±2π on every joint (SRC: UR
/// CB3 manual, ±360°) except the elbow at ±π (SRC: `ur_description`, which limits it because the
/// forearm cannot fold through the upper arm), and π rad/s on every joint (SRC:
/// `joint_limits.yaml`, 180°/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    lower: JointVector,
    upper: JointVector,
    max_speed: JointVector,
}

impl JointLimits {
    /// The UR5's limits (see the type's docs).
    pub fn ur5() -> Self {
        use std::f64::consts::{PI, TAU};
        let mut upper = JointVector::repeat(TAU);
        upper[ELBOW] = PI;
        Self {
            lower: -upper,
            upper,
            max_speed: JointVector::repeat(PI),
        }
    }

    /// Limits of your own; each lower bound must lie below its upper bound and each speed limit
    /// must be positive (all finite).
    pub fn new(lower: JointVector, upper: JointVector, max_speed: JointVector) -> Result<Self> {
        for i in 0..N_JOINTS {
            let name = JOINT_NAMES[i];
            if !(lower[i].is_finite() && upper[i].is_finite() && lower[i] < upper[i]) {
                return Err(config_error(
                    &format!("joint_limits.{name}"),
                    format!("[{}, {}]", lower[i], upper[i]),
                    "must be finite with lower < upper (rad)",
                ));
            }
            if !(max_speed[i].is_finite() && max_speed[i] > 0.0) {
                return Err(config_error(
                    &format!("joint_limits.{name}.max_speed"),
                    max_speed[i],
                    "must be a finite speed > 0 (rad/s)",
                ));
            }
        }
        Ok(Self {
            lower,
            upper,
            max_speed,
        })
    }

    /// The same position limits with other speed limits (rad/s, each finite and > 0).
    pub fn with_max_speed(self, max_speed: JointVector) -> Result<Self> {
        Self::new(self.lower, self.upper, max_speed)
    }

    /// The lower position limits (rad).
    pub fn lower(&self) -> &JointVector {
        &self.lower
    }

    /// The upper position limits (rad).
    pub fn upper(&self) -> &JointVector {
        &self.upper
    }

    /// The speed limits (rad/s), the same in both directions.
    pub fn max_speed(&self) -> &JointVector {
        &self.max_speed
    }

    /// The first joint of `q` outside its position limits (or NaN), if any.
    pub fn violated(&self, q: &JointVector) -> Option<usize> {
        (0..N_JOINTS).find(|&i| !(q[i] >= self.lower[i] && q[i] <= self.upper[i]))
    }

    /// Whether every joint of `q` is within its position limits.
    pub fn contains(&self, q: &JointVector) -> bool {
        self.violated(q).is_none()
    }
}

impl Default for JointLimits {
    fn default() -> Self {
        Self::ur5()
    }
}

/// A UR5 at a base pose in the world, with a tool on its flange.
///
/// ```
/// use bottlegym_env::robot::{JointVector, Ur5, Ur5Variant};
/// let arm = Ur5::new(Ur5Variant::Cb3);
/// // Straight up: the flange is d1 + |a2| + |a3| + d5 above the base.
/// let q = JointVector::new(0.0, -std::f64::consts::FRAC_PI_2, 0.0, -std::f64::consts::FRAC_PI_2, 0.0, 0.0);
/// let up = arm.flange_pose(&q).translation.vector;
/// assert!((up.z - 1.001059).abs() < 1e-9);
/// let j = arm.jacobian(&q); // 6 x 6, linear rows first, world frame
/// assert_eq!(j.nrows(), 6);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Ur5 {
    variant: Ur5Variant,
    dh: [DhJoint; N_JOINTS],
    base: Iso,
    tool: Iso,
    limits: JointLimits,
}

/// The frames of one configuration, from one pass along the chain.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainFrames {
    /// Link frames 0 (the base) to 6 (the flange), in the world.
    pub links: [Iso; N_JOINTS + 1],
    /// The tool centre point in the world (the flange composed with the tool offset).
    pub tcp: Iso,
}

impl Ur5 {
    /// The arm of `variant` at the world origin, no tool (TCP = flange), the UR5's limits.
    pub fn new(variant: Ur5Variant) -> Self {
        Self {
            variant,
            dh: variant.dh(),
            base: Iso::identity(),
            tool: Iso::identity(),
            limits: JointLimits::ur5(),
        }
    }

    /// The same arm with its base (link frame 0) at `base` in the world.
    #[must_use]
    pub fn with_base(mut self, base: Iso) -> Self {
        self.base = base;
        self
    }

    /// The same arm with the tool centre point at `tool` in the flange frame.
    #[must_use]
    pub fn with_tool(mut self, tool: Iso) -> Self {
        self.tool = tool;
        self
    }

    /// The same arm with other joint limits.
    #[must_use]
    pub fn with_limits(mut self, limits: JointLimits) -> Self {
        self.limits = limits;
        self
    }

    /// Which DH parameter set the chain uses.
    pub fn variant(&self) -> Ur5Variant {
        self.variant
    }

    /// The DH parameters, shoulder pan first.
    pub fn dh(&self) -> &[DhJoint; N_JOINTS] {
        &self.dh
    }

    /// The base (link frame 0) in the world.
    pub fn base(&self) -> &Iso {
        &self.base
    }

    /// The TCP in the flange frame.
    pub fn tool(&self) -> &Iso {
        &self.tool
    }

    /// The joint limits.
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }

    /// Every link frame and the TCP at `q` (rad), in the world.
    pub fn frames(&self, q: &JointVector) -> ChainFrames {
        let mut links = [self.base; N_JOINTS + 1];
        for i in 0..N_JOINTS {
            links[i + 1] = links[i] * self.dh[i].transform(q[i]);
        }
        let tcp = links[N_JOINTS] * self.tool;
        ChainFrames { links, tcp }
    }

    /// The flange (link frame 6) in the world at `q` (rad).
    pub fn flange_pose(&self, q: &JointVector) -> Iso {
        self.frames(q).links[N_JOINTS]
    }

    /// The tool centre point in the world at `q` (rad).
    pub fn tcp_pose(&self, q: &JointVector) -> Iso {
        self.frames(q).tcp
    }

    /// The TCP's geometric Jacobian at `q`: `[v; ω] = J · q̇`, with `v` the velocity of the TCP
    /// point and `ω` the angular velocity, both in the world frame.
    pub fn jacobian(&self, q: &JointVector) -> Jacobian {
        Self::jacobian_of(&self.frames(q))
    }

    /// The TCP pose and its Jacobian from one pass along the chain (what each IK step needs).
    pub fn tcp_pose_and_jacobian(&self, q: &JointVector) -> (Iso, Jacobian) {
        let frames = self.frames(q);
        (frames.tcp, Self::jacobian_of(&frames))
    }

    /// Column `i` is joint `i`'s axis `z_i` (z of link frame `i`) crossed with the lever from the
    /// frame's origin to the TCP, over the axis itself.
    fn jacobian_of(frames: &ChainFrames) -> Jacobian {
        let p = frames.tcp.translation.vector;
        let mut j = Jacobian::zeros();
        for i in 0..N_JOINTS {
            let frame = &frames.links[i];
            let z = frame.rotation * Vec3::z();
            let v = z.cross(&(p - frame.translation.vector));
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
        }
        j
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::FRAC_PI_2;

    /// The reference's first two test vectors follow from the DH table in closed form, so they
    /// can be checked exactly: at q = 0 the arm lies along -x at d1 - d5 height, straight up it
    /// stands d1 + |a2| + |a3| + d5 tall.
    #[test]
    fn closed_form_poses_of_both_variants() {
        for variant in [Ur5Variant::Cb3, Ur5Variant::Serie1] {
            let arm = Ur5::new(variant);
            let [j1, j2, j3, j4, j5, j6] = variant.dh();
            let zero = arm.flange_pose(&JointVector::zeros());
            let expected = Vec3::new(j2.a + j3.a, -(j4.d + j6.d), j1.d - j5.d);
            assert_relative_eq!(zero.translation.vector, expected, epsilon = 1e-12);
            assert_relative_eq!(zero.rotation * Vec3::z(), -Vec3::y(), epsilon = 1e-12);
            let up = JointVector::new(0.0, -FRAC_PI_2, 0.0, -FRAC_PI_2, 0.0, 0.0);
            let expected = Vec3::new(0.0, -(j4.d + j6.d), j1.d - j2.a - j3.a + j5.d);
            assert_relative_eq!(arm.flange_pose(&up).translation.vector, expected, epsilon = 1e-12);
        }
    }

    #[test]
    fn the_tool_offset_is_applied_in_the_flange_frame() {
        let tool = Iso::translation(0.0, 0.0, 0.1);
        let arm = Ur5::new(Ur5Variant::Cb3).with_tool(tool);
        let flange = arm.flange_pose(&JointVector::zeros());
        let tcp = arm.tcp_pose(&JointVector::zeros());
        // At q = 0 the flange's z points along -y.
        assert_relative_eq!(
            tcp.translation.vector,
            flange.translation.vector - Vec3::new(0.0, 0.1, 0.0),
            epsilon = 1e-12
        );
    }

    #[test]
    fn the_elbow_alone_is_limited_to_pi() {
        let l = JointLimits::ur5();
        assert_eq!(l.upper()[ELBOW], std::f64::consts::PI);
        assert_eq!(l.upper()[0], std::f64::consts::TAU);
        assert_eq!(l.violated(&JointVector::new(0.0, 0.0, 3.2, 0.0, 0.0, 0.0)), Some(ELBOW));
        assert_eq!(l.violated(&JointVector::repeat(f64::NAN)), Some(0));
        assert!(l.contains(&JointVector::new(6.0, -6.0, 3.0, 6.2, -6.2, 0.0)));
    }

    #[test]
    fn inconsistent_limits_are_refused_with_the_joint_named() {
        let l = JointLimits::ur5();
        let mut lower = *l.lower();
        lower[3] = 7.0;
        let err = JointLimits::new(lower, *l.upper(), *l.max_speed()).unwrap_err();
        assert!(err.to_string().contains("joint_limits.wrist_1"), "{err}");
        let err = l.with_max_speed(JointVector::repeat(-1.0)).unwrap_err();
        assert!(err.to_string().contains("shoulder_pan.max_speed"), "{err}");
    }
}
