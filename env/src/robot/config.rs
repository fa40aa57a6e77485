//! The arm's configuration, the `[robot]` table: which arm, its DH variant, where its base sits,
//! the tool on its flange, its speed limits and the IK settings.
//!
//! Like [`crate::SceneConfig`], every table accepts partial TOML (missing fields keep their
//! defaults, unknown fields are errors) and each default is tagged: **SRC** read in a source,
//! **DER** derived from sourced numbers, **EST** an estimate (a tunable parameter, not a fact).
//!
//! ```
//! use bottlegym_env::robot::{RobotConfig, RobotModel};
//! let cfg = RobotConfig::from_toml_str("model = \"ur5\"\n[base]\nposition_m = [-0.2, -0.6, 0.1]\n").unwrap();
//! assert_eq!(cfg.model, RobotModel::Ur5);
//! assert_eq!(cfg.base.rpy_deg, RobotConfig::default().base.rpy_deg);
//! let arm = cfg.arm().unwrap().expect("model = ur5 has an arm");
//! assert!((arm.base().translation.x + 0.2).abs() < 1e-12);
//! ```

use serde::{Deserialize, Serialize};

use super::ik::{DiffIk, IkConfig};
use super::ur5::{JOINT_NAMES, JointLimits, JointVector, N_JOINTS, Ur5, Ur5Variant};
use crate::error::{EnvError, Result, check_positive, check_range};
use crate::math::{Iso, Rot};

/// Whether the TCP is carried by an arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RobotModel {
    /// No arm: the TCP moves freely along the planned path (the environments' behaviour so far).
    #[default]
    None,
    /// A UR5 on the Care-O-Bot, the paper's robot (§3.1).
    Ur5,
}

/// The arm: model, variant, mounting, tool, speed limits and IK.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    /// `none` (default: no arm) or `ur5`.
    pub model: RobotModel,
    /// The UR5's DH parameter set, `cb3` (default) or `serie1`. SRC: reference §2.1.
    pub variant: Ur5Variant,
    /// The arm's base (DH frame 0) in the world.
    pub base: BasePose,
    /// The TCP in the flange frame (DH frame 6).
    pub tool: ToolOffset,
    /// Each joint's speed limit (deg/s), shoulder pan first. SRC: 180°/s on every joint
    /// (`ur_description` `joint_limits.yaml`); SDU's RobWork model used 60°/s.
    pub max_joint_speed_deg_s: [f64; N_JOINTS],
    /// The differential IK's weights, damping and thresholds.
    pub ik: IkConfig,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            model: RobotModel::None,
            variant: Ur5Variant::Cb3,
            base: BasePose::default(),
            tool: ToolOffset::default(),
            max_joint_speed_deg_s: [180.0; N_JOINTS],
            ik: IkConfig::default(),
        }
    }
}

/// The UR5's base on the Care-O-Bot, in the world (z up, the table top at z = 0, the crate's
/// and the Pick-Up bottle's nominal place at the origin): DH frame 0, whose z is the shoulder-pan
/// axis and whose -x the arm points along at q = 0. ROS's `base_link` is this frame turned by π
/// about z.
///
/// The Care-O-Bot 3 "cob3-7" carried its UR5 on a rotary connector 0.775 m above the floor, the
/// arm's base 0.0551 m above that and tilted by 30° (SRC: `ipa320/cob_robots`, reference §2.4):
/// 0.830 m above the floor, 0.09 m above a 0.74 m table (DER with an EST table height).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct BasePose {
    /// Position (m). EST: on the table's -y edge (y = -0.5 m for the default 1.2 × 1.0 m table),
    /// 0.1 m to the -x side of the crate and the Pick-Up bottle, 0.09 m above the table top (DER,
    /// see above). Of a 0.1 m grid of base places at that height (x from -0.6 to 0.2 m, y from
    /// -0.7 to -0.2 m) it keeps the arm farthest from singularities over both tasks' start and
    /// end poses: the smallest singular value of the Jacobian over them is 0.22, the grid's best
    /// (`env/tests/robot.rs` checks ≥ 0.15).
    pub position_m: [f64; 3],
    /// Orientation as roll, pitch, yaw about the world's fixed x, y, z axes, in that order (the
    /// URDF convention), in degrees. EST: upright; cob3-7's 30° tilt is relative to its rotary
    /// connector, which this scene does not model.
    pub rpy_deg: [f64; 3],
}

impl Default for BasePose {
    fn default() -> Self {
        Self {
            position_m: [-0.1, -0.5, 0.09],
            rpy_deg: [0.0, 0.0, 0.0],
        }
    }
}

/// The TCP in the flange frame (DH frame 6: origin on the tool plate, z out of it).
///
/// The environments' TCP frame has z up the held bottle's axis and x from the bottle towards the
/// gripper, so the flange, behind the gripper, faces along the TCP's -x: the default turns the
/// flange frame by 90° about its y axis (TCP x = -flange z, TCP z = flange x).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ToolOffset {
    /// Position of the TCP in the flange frame (m). EST: 0.093 m out along the flange's z, the
    /// Schunk PG70's TCP distance (SRC: RobWork `PG70.xml`, reference §2.5); the paper names no
    /// gripper.
    pub position_m: [f64; 3],
    /// Orientation of the TCP in the flange frame: roll, pitch, yaw about the flange's fixed x,
    /// y, z axes (deg). DER: `[0, 90, 0]` (see above).
    pub rpy_deg: [f64; 3],
}

impl Default for ToolOffset {
    fn default() -> Self {
        Self {
            position_m: [0.0, 0.0, 0.093],
            rpy_deg: [0.0, 90.0, 0.0],
        }
    }
}

/// The transform of a position (m) and roll-pitch-yaw (deg, fixed axes x, y, z).
fn iso_of(position_m: &[f64; 3], rpy_deg: &[f64; 3]) -> Iso {
    let [r, p, y] = rpy_deg.map(f64::to_radians);
    Iso::from_parts(
        nalgebra::Translation3::new(position_m[0], position_m[1], position_m[2]),
        Rot::from_euler_angles(r, p, y),
    )
}

impl BasePose {
    /// The base in the world.
    pub fn iso(&self) -> Iso {
        iso_of(&self.position_m, &self.rpy_deg)
    }

    fn validate(&self, path: &str) -> Result<()> {
        for (i, v) in self.position_m.iter().enumerate() {
            check_range(&format!("{path}.position_m[{i}]"), *v, -10.0, 10.0)?;
        }
        for (i, v) in self.rpy_deg.iter().enumerate() {
            check_range(&format!("{path}.rpy_deg[{i}]"), *v, -360.0, 360.0)?;
        }
        Ok(())
    }
}

impl ToolOffset {
    /// The TCP in the flange frame.
    pub fn iso(&self) -> Iso {
        iso_of(&self.position_m, &self.rpy_deg)
    }

    fn validate(&self, path: &str) -> Result<()> {
        for (i, v) in self.position_m.iter().enumerate() {
            check_range(&format!("{path}.position_m[{i}]"), *v, -0.5, 0.5)?;
        }
        for (i, v) in self.rpy_deg.iter().enumerate() {
            check_range(&format!("{path}.rpy_deg[{i}]"), *v, -360.0, 360.0)?;
        }
        Ok(())
    }
}

impl RobotConfig {
    /// Parses a (partial) TOML `[robot]` table; missing fields keep their defaults.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        crate::error::from_toml_validated(text, Self::validate)
    }

    /// Checks every field against its accepted range; errors name the field as `robot.*`.
    pub fn validate(&self) -> Result<()> {
        self.validate_at("robot")
    }

    /// [`Self::validate`] with the fields named under `path` (the table's place in a larger
    /// configuration).
    pub fn validate_at(&self, path: &str) -> Result<()> {
        self.base.validate(&format!("{path}.base"))?;
        self.tool.validate(&format!("{path}.tool"))?;
        for (i, v) in self.max_joint_speed_deg_s.iter().enumerate() {
            check_positive(&format!("{path}.max_joint_speed_deg_s[{i}]"), *v, 360.0).map_err(|e| with_joint(e, i))?;
        }
        self.ik.validate(&format!("{path}.ik"))
    }

    /// The UR5's limits with this configuration's speed limits.
    pub fn joint_limits(&self) -> JointLimits {
        let speed = JointVector::from_iterator(self.max_joint_speed_deg_s.iter().map(|d| d.to_radians()));
        JointLimits::ur5()
            .with_max_speed(speed)
            .expect("validated speeds are positive")
    }

    /// The arm this configuration describes (validated): `None` for `model = "none"`.
    pub fn arm(&self) -> Result<Option<Ur5>> {
        self.validate()?;
        Ok(match self.model {
            RobotModel::None => None,
            RobotModel::Ur5 => Some(
                Ur5::new(self.variant)
                    .with_base(self.base.iso())
                    .with_tool(self.tool.iso())
                    .with_limits(self.joint_limits()),
            ),
        })
    }

    /// The arm and its IK, ready to put into a world ([`super::ArmDrive::start`]); `None` for
    /// `model = "none"`.
    pub fn build(&self) -> Result<Option<(Ur5, DiffIk)>> {
        Ok(match self.arm()? {
            Some(arm) => Some((arm, self.diff_ik()?)),
            None => None,
        })
    }

    /// The differential IK with this configuration's settings (validated).
    pub fn diff_ik(&self) -> Result<DiffIk> {
        self.validate()?;
        DiffIk::new(&self.ik)
    }
}

/// Adds the joint's name to a per-joint error's expectation.
fn with_joint(err: EnvError, joint: usize) -> EnvError {
    match err {
        EnvError::InvalidConfig { field, value, expected } => EnvError::InvalidConfig {
            field,
            value,
            expected: format!("{expected} ({} speed limit, deg/s)", JOINT_NAMES[joint]),
        },
        other => other,
    }
}
