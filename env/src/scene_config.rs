//! The scene: every dimension, mass, material and solver setting in one serde configuration.
//!
//! Defaults follow `shared/reference/robot-and-scene.md` and `physics-rapier.md`. Each field says
//! where its default comes from: **SRC** read in a source, **DER** derived from sourced numbers,
//! **EST** an engineering estimate (a tunable parameter, not a fact), **CAL** chosen so that the
//! paper's stated behaviour holds in the simulator.
//!
//! Every struct accepts partial TOML: missing fields take their defaults, unknown fields are
//! errors.
//!
//! ```
//! use bottlegym_env::SceneConfig;
//! let scene = SceneConfig::from_toml_str("[deposit_crate]\nclearance_m = 0.003\n").unwrap();
//! assert_eq!(scene.deposit_crate.clearance_m, 0.003);
//! assert_eq!(scene.bottle.mass_kg, 0.30);
//! ```

use serde::{Deserialize, Serialize};

use crate::error::{EnvError, Result, check_positive, check_range, config_error};

/// The whole scene: bottle, crate, table, materials, grasp and solver.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SceneConfig {
    /// The deposit bottle.
    pub bottle: BottleConfig,
    /// The crate with its 6 x 5 cells.
    pub deposit_crate: CrateConfig,
    /// The table the crate stands on.
    pub table: TableConfig,
    /// Friction and restitution per material.
    pub materials: MaterialConfig,
    /// How the gripper holds the bottle in Peg-in-Hole.
    pub grasp: GraspConfig,
    /// The neck fork that picks the bottle up in Pick-Up.
    pub fork: ForkConfig,
    /// How the gripper sits on the arm in Peg-in-Hole: rigidly (the path is executed exactly) or
    /// on the arm's compliance (the `robot` preset).
    pub compliance: ComplianceConfig,
    /// Time step and solver settings.
    pub physics: PhysicsConfig,
}

impl SceneConfig {
    /// Parses a (partial) TOML document; missing fields keep their defaults.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let cfg: Self = toml::from_str(text).map_err(|e| EnvError::ConfigParse(e.to_string()))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks every field against its accepted range and the relations between fields.
    pub fn validate(&self) -> Result<()> {
        self.bottle.validate("scene.bottle")?;
        self.deposit_crate.validate("scene.deposit_crate", &self.bottle)?;
        self.table.validate("scene.table", &self.deposit_crate)?;
        self.materials.validate("scene.materials")?;
        self.grasp.validate("scene.grasp", &self.bottle)?;
        self.fork.validate("scene.fork", &self.bottle)?;
        self.compliance.validate("scene.compliance")?;
        self.physics.validate("scene.physics")
    }
}

/// The Danish 33 cl returnable glass bottle, as a revolved profile (bottle frame: origin at the
/// centre of the bottom, z up the axis).
///
/// The profile is cut into convex pieces where its curvature changes sign: body with heel and
/// shoulder, neck, crown bead, crown cap.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct BottleConfig {
    /// Body radius. EST: 61 mm nominal diameter (reference §1.2).
    pub body_radius_m: f64,
    /// Radius of the rounded heel between bottom and body. EST.
    pub heel_radius_m: f64,
    /// Height where the cylindrical body ends and the shoulder starts. EST: ~110-120 mm.
    pub body_height_m: f64,
    /// Height where the shoulder meets the neck. EST: shoulder 40-50 mm tall.
    pub shoulder_top_m: f64,
    /// Neck radius at the shoulder. EST: neck widening to ~30 mm at the shoulder root.
    pub neck_root_radius_m: f64,
    /// Neck radius just below the crown finish. EST: a 22-24 mm neck under a 26 mm finish leaves
    /// the 2-3 mm ledge that a neck fork carries the bottle by (reference §2.5).
    pub neck_top_radius_m: f64,
    /// Height where the crown finish (bead) starts. EST.
    pub finish_bottom_m: f64,
    /// Radius of the crown finish bead. SRC: 26 mm crown finish family (EN "26 H 180"); EST 27 mm.
    pub finish_radius_m: f64,
    /// Height where the crown cap starts. EST: finish ~10-12 mm tall.
    pub cap_bottom_m: f64,
    /// Radius of the crimped crown cap. EST: crimped 26 mm crown.
    pub cap_radius_m: f64,
    /// Total height including the crown. EST: 220-232 mm (nominal 226 mm).
    pub height_m: f64,
    /// Mass of the empty bottle. DER: 0.300 kg (Bryggeriforeningen fleet table).
    pub mass_kg: f64,
    /// Height of the centre of mass above the bottom. EST: 80-90 mm empty.
    pub com_height_m: f64,
    /// Number of sides of the polygons that approximate the circular sections. The vertices sit
    /// on the radius that keeps each section's area equal to the circle's.
    pub segments: u32,
}

impl Default for BottleConfig {
    fn default() -> Self {
        Self {
            body_radius_m: 0.0305,
            heel_radius_m: 0.005,
            body_height_m: 0.118,
            shoulder_top_m: 0.158,
            neck_root_radius_m: 0.0146,
            neck_top_radius_m: 0.0120,
            finish_bottom_m: 0.206,
            finish_radius_m: 0.0135,
            cap_bottom_m: 0.218,
            cap_radius_m: 0.0145,
            height_m: 0.226,
            mass_kg: 0.30,
            com_height_m: 0.085,
            segments: 32,
        }
    }
}

impl BottleConfig {
    fn validate(&self, path: &str) -> Result<()> {
        let f = |name: &str| format!("{path}.{name}");
        check_positive(&f("body_radius_m"), self.body_radius_m, 0.1)?;
        check_positive(&f("height_m"), self.height_m, 0.5)?;
        check_positive(&f("mass_kg"), self.mass_kg, 5.0)?;
        check_range(&f("heel_radius_m"), self.heel_radius_m, 0.0, self.body_radius_m * 0.5)?;
        let heights = [
            ("heel_radius_m", self.heel_radius_m),
            ("body_height_m", self.body_height_m),
            ("shoulder_top_m", self.shoulder_top_m),
            ("finish_bottom_m", self.finish_bottom_m),
            ("cap_bottom_m", self.cap_bottom_m),
            ("height_m", self.height_m),
        ];
        for pair in heights.windows(2) {
            let ((_, lo), (name, hi)) = (pair[0], pair[1]);
            if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
                return Err(config_error(
                    &f(name),
                    hi,
                    format!("must be greater than {} = {lo}", pair[0].0),
                ));
            }
        }
        for (name, r) in [
            ("neck_root_radius_m", self.neck_root_radius_m),
            ("neck_top_radius_m", self.neck_top_radius_m),
            ("finish_radius_m", self.finish_radius_m),
            ("cap_radius_m", self.cap_radius_m),
        ] {
            check_positive(&f(name), r, self.body_radius_m)?;
        }
        check_positive(&f("com_height_m"), self.com_height_m, self.height_m)?;
        if !(8..=128).contains(&self.segments) {
            return Err(config_error(
                &f("segments"),
                self.segments,
                "must be an integer in [8, 128]",
            ));
        }
        Ok(())
    }
}

/// The crate: a 6 x 5 grid of square cells separated by dividers, on a floor, inside outer walls
/// (crate frame: origin at the centre of the floor's underside, x along the 6 columns).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct CrateConfig {
    /// Cells along x. SRC: 30 bottles in a 6 x 5 grid.
    pub columns: u32,
    /// Cells along y. SRC: 30 bottles in a 6 x 5 grid.
    pub rows: u32,
    /// Gap between the bottle body and a cell wall on each side when centred. CAL: 2.5 mm, so
    /// that a lateral error above 2.5 mm makes the bottle touch the dividers (paper §3.3); within
    /// the reference's 2-4 mm.
    pub clearance_m: f64,
    /// Divider thickness. EST: ~2 mm dividers (reference cell pitch 66-70 mm); 3 mm gives a
    /// 69 mm pitch.
    pub divider_thickness_m: f64,
    /// Divider height above the floor; their top is the hole plane. EST: 100-150 mm.
    pub divider_height_m: f64,
    /// Floor thickness. EST.
    pub floor_thickness_m: f64,
    /// Outer wall thickness. EST.
    pub wall_thickness_m: f64,
    /// Outer height of the crate. EST: 250-280 mm, "full height".
    pub wall_height_m: f64,
    /// Mass of the empty crate. DER: 2.0 kg (Bryggeriforeningen fleet table).
    pub mass_kg: f64,
    /// The target cell `[column, row]`, counted from 0 at the crate's -x, -y corner.
    pub target_cell: [u32; 2],
}

impl Default for CrateConfig {
    fn default() -> Self {
        Self {
            columns: 6,
            rows: 5,
            clearance_m: 0.0025,
            divider_thickness_m: 0.003,
            divider_height_m: 0.12,
            floor_thickness_m: 0.006,
            wall_thickness_m: 0.006,
            wall_height_m: 0.25,
            mass_kg: 2.0,
            target_cell: [2, 2],
        }
    }
}

impl CrateConfig {
    fn validate(&self, path: &str, bottle: &BottleConfig) -> Result<()> {
        let f = |name: &str| format!("{path}.{name}");
        if !(1..=20).contains(&self.columns) {
            return Err(config_error(
                &f("columns"),
                self.columns,
                "must be an integer in [1, 20]",
            ));
        }
        if !(1..=20).contains(&self.rows) {
            return Err(config_error(&f("rows"), self.rows, "must be an integer in [1, 20]"));
        }
        check_positive(&f("clearance_m"), self.clearance_m, 0.02)?;
        check_positive(&f("divider_thickness_m"), self.divider_thickness_m, 0.05)?;
        check_positive(&f("divider_height_m"), self.divider_height_m, 0.5)?;
        check_positive(&f("floor_thickness_m"), self.floor_thickness_m, 0.05)?;
        check_positive(&f("wall_thickness_m"), self.wall_thickness_m, 0.05)?;
        check_positive(&f("mass_kg"), self.mass_kg, 100.0)?;
        let min_wall = self.floor_thickness_m + self.divider_height_m;
        if !(self.wall_height_m.is_finite() && self.wall_height_m >= min_wall && self.wall_height_m <= 1.0) {
            return Err(config_error(
                &f("wall_height_m"),
                self.wall_height_m,
                format!("must be in [floor_thickness_m + divider_height_m = {min_wall}, 1.0]"),
            ));
        }
        let [c, r] = self.target_cell;
        if c >= self.columns || r >= self.rows {
            return Err(config_error(
                &f("target_cell"),
                format!("[{c}, {r}]"),
                format!("must be within [0, {}) x [0, {})", self.columns, self.rows),
            ));
        }
        let _ = bottle;
        Ok(())
    }

    /// Inner width of one square cell: the bottle diameter plus the clearance on both sides.
    pub fn cell_width_m(&self, bottle: &BottleConfig) -> f64 {
        2.0 * (bottle.body_radius_m + self.clearance_m)
    }

    /// Distance between the centres of neighbouring cells.
    pub fn pitch_m(&self, bottle: &BottleConfig) -> f64 {
        self.cell_width_m(bottle) + self.divider_thickness_m
    }

    /// Inner size of the crate (between the outer walls) along x and y.
    pub fn cavity_m(&self, bottle: &BottleConfig) -> [f64; 2] {
        let w = self.cell_width_m(bottle);
        let t = self.divider_thickness_m;
        [
            self.columns as f64 * w + (self.columns - 1) as f64 * t,
            self.rows as f64 * w + (self.rows - 1) as f64 * t,
        ]
    }

    /// Height of the hole plane (the dividers' top) above the crate's underside.
    pub fn hole_plane_height_m(&self) -> f64 {
        self.floor_thickness_m + self.divider_height_m
    }
}

/// The fixed table: a slab whose top is the world plane z = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct TableConfig {
    /// Table size along x and y. EST.
    pub size_m: [f64; 2],
    /// Slab thickness. EST.
    pub thickness_m: f64,
}

impl Default for TableConfig {
    fn default() -> Self {
        Self {
            size_m: [1.2, 1.0],
            thickness_m: 0.04,
        }
    }
}

impl TableConfig {
    fn validate(&self, path: &str, crate_cfg: &CrateConfig) -> Result<()> {
        check_positive(&format!("{path}.size_m[0]"), self.size_m[0], 20.0)?;
        check_positive(&format!("{path}.size_m[1]"), self.size_m[1], 20.0)?;
        check_positive(&format!("{path}.thickness_m"), self.thickness_m, 1.0)?;
        let _ = crate_cfg;
        Ok(())
    }
}

/// Friction and restitution per material. Rapier averages the two colliders' coefficients, so
/// the pair values are glass-plastic (bottle on crate) 0.45 and plastic-table 0.4 by default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct MaterialConfig {
    /// Friction coefficient of glass (bottle). EST: glass-plastic 0.4-0.5 with plastic 0.4.
    pub glass_friction: f64,
    /// Friction coefficient of the crate's plastic. SRC: plastic-plastic 0.4 (RobWorkSim database).
    pub plastic_friction: f64,
    /// Friction coefficient of the table top. EST: plastic-table 0.4.
    pub table_friction: f64,
    /// Friction coefficient of the gripper's finger pads. SRC: plastic-rubber 0.7, rubber-rubber 1.0.
    pub pad_friction: f64,
    /// Restitution of every material. SRC: cr = 0.0 (RobWorkSim "Newton" contact data).
    pub restitution: f64,
}

impl Default for MaterialConfig {
    fn default() -> Self {
        Self {
            glass_friction: 0.5,
            plastic_friction: 0.4,
            table_friction: 0.4,
            pad_friction: 1.0,
            restitution: 0.0,
        }
    }
}

impl MaterialConfig {
    fn validate(&self, path: &str) -> Result<()> {
        for (name, v) in [
            ("glass_friction", self.glass_friction),
            ("plastic_friction", self.plastic_friction),
            ("table_friction", self.table_friction),
            ("pad_friction", self.pad_friction),
        ] {
            check_range(&format!("{path}.{name}"), v, 0.0, 2.0)?;
        }
        check_range(&format!("{path}.restitution"), self.restitution, 0.0, 1.0)
    }
}

/// The arm's compliance at the gripper: the hand is a dynamic body on a six-axis spring-damper
/// to the flange, which follows the planned path; contact forces deflect it.
///
/// Why: "the compliance and curved shape of the bottle, which makes the insertion possible even
/// if the edge of the hole is touched" (§4.4) on the real robot, whose UR5 is position
/// controlled through harmonic drives. The stiffness is what those drives give at the tool (EST):
/// torsional stiffness of a size-20 wrist drive ≈ 2.5·10⁴ N·m/rad and of a size-32
/// shoulder/elbow drive ≈ 1.1·10⁵ N·m/rad, levers 0.3-0.5 m to the bottle, in series ≈ 10⁵ N/m
/// and, for the three wrist drives in series, ≈ 8·10³ N·m/rad. The controller compensates the
/// hand's own weight (it is not pulled by gravity); the bottle's weight loads the spring.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ComplianceConfig {
    /// `rigid` (the default: the gripper is kinematic) or `spring` (the hand on the spring-dampers
    /// below).
    pub model: ArmModel,
    /// Translational stiffness at the TCP, per axis. EST: ≈ 10⁵ N/m (see above).
    pub linear_stiffness_n_per_m: f64,
    /// Rotational stiffness about the TCP, per axis. EST: ≈ 8·10³ N·m/rad (see above).
    pub angular_stiffness_nm_per_rad: f64,
    /// Mass of the hand that moves on the spring. EST: a 1 kg two-finger hand.
    pub hand_mass_kg: f64,
    /// Damping as a fraction of each axis's critical damping. EST: 1, no ringing after a contact.
    pub damping_ratio: f64,
}

/// How the gripper sits on the arm ([`ComplianceConfig`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ArmModel {
    /// The gripper follows the planned path exactly (a kinematic body).
    #[default]
    Rigid,
    /// The hand is a dynamic body on six spring-dampers to the kinematic flange.
    Spring,
}

impl Default for ComplianceConfig {
    fn default() -> Self {
        Self {
            model: ArmModel::Rigid,
            linear_stiffness_n_per_m: 1e5,
            angular_stiffness_nm_per_rad: 8e3,
            hand_mass_kg: 1.0,
            damping_ratio: 1.0,
        }
    }
}

impl ComplianceConfig {
    fn validate(&self, path: &str) -> Result<()> {
        check_positive(
            &format!("{path}.linear_stiffness_n_per_m"),
            self.linear_stiffness_n_per_m,
            1e7,
        )?;
        check_positive(
            &format!("{path}.angular_stiffness_nm_per_rad"),
            self.angular_stiffness_nm_per_rad,
            1e6,
        )?;
        check_positive(&format!("{path}.hand_mass_kg"), self.hand_mass_kg, 20.0)?;
        check_range(&format!("{path}.damping_ratio"), self.damping_ratio, 0.0, 10.0)
    }
}

/// The grasp of the Peg-in-Hole action: a compliant, force-limited six-axis spring between the
/// gripper's tool centre point and the bottle's neck.
///
/// Why this model: the paper's gripper holds the bottle by friction; what matters for insertion is
/// that the hold is stiff enough to carry the planned path (sag under gravity below 0.1 mm and
/// 0.05°), gives way like a real friction grasp when the bottle jams (force and torque limits),
/// and passes every contact force on to the kinematic arm. A spring-damper per axis, solved
/// implicitly by rapier's force-based joint motors, does all three for the cost of one joint;
/// simulated fingers would add two jointed bodies and their contacts to every step for no
/// insertion fidelity. Past the limits the bottle lags behind the gripper, and it springs back
/// once the load is gone (a real grasp that slipped would stay slipped).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct GraspConfig {
    /// What holds the bottle: `joint` (v0: the six-axis spring below) or `fork` (the Pick-Up's
    /// fork, the bottle hanging in it by its crown bead, plus the fingers' [`squeeze`](Self::squeeze)).
    pub model: GraspModel,
    /// The fingers' squeeze on the neck, used by the `fork` model.
    pub squeeze: SqueezeConfig,
    /// Height of the tool centre point on the bottle's neck, above the bottom. EST: mid-neck.
    /// Used by the `joint` model; the `fork` hangs the bottle wherever its bead comes to rest.
    pub height_m: f64,
    /// Translational stiffness of the grasp. EST.
    pub linear_stiffness_n_per_m: f64,
    /// Translational damping. EST: about critical for the bottle's mass.
    pub linear_damping_ns_per_m: f64,
    /// Rotational stiffness. EST.
    pub angular_stiffness_nm_per_rad: f64,
    /// Rotational damping. EST: about critical for the bottle's inertia about the grasp.
    pub angular_damping_nms_per_rad: f64,
    /// Largest force the grasp transmits before the bottle slips. EST: ~40 N squeeze x 2 pads x μ≈1.
    pub max_force_n: f64,
    /// Largest torque the grasp transmits before the bottle turns in the fingers. EST.
    pub max_torque_nm: f64,
}

impl Default for GraspConfig {
    fn default() -> Self {
        Self {
            model: GraspModel::Joint,
            squeeze: SqueezeConfig::default(),
            height_m: 0.19,
            linear_stiffness_n_per_m: 50_000.0,
            linear_damping_ns_per_m: 250.0,
            angular_stiffness_nm_per_rad: 500.0,
            angular_damping_nms_per_rad: 3.0,
            max_force_n: 80.0,
            max_torque_nm: 4.0,
        }
    }
}

impl GraspConfig {
    fn validate(&self, path: &str, bottle: &BottleConfig) -> Result<()> {
        let f = |name: &str| format!("{path}.{name}");
        if !(self.height_m.is_finite() && self.height_m > bottle.shoulder_top_m && self.height_m < bottle.height_m) {
            return Err(config_error(
                &f("height_m"),
                self.height_m,
                format!(
                    "must lie on the neck, in ({}, {})",
                    bottle.shoulder_top_m, bottle.height_m
                ),
            ));
        }
        check_positive(&f("linear_stiffness_n_per_m"), self.linear_stiffness_n_per_m, 1e7)?;
        check_range(&f("linear_damping_ns_per_m"), self.linear_damping_ns_per_m, 0.0, 1e5)?;
        check_positive(
            &f("angular_stiffness_nm_per_rad"),
            self.angular_stiffness_nm_per_rad,
            1e6,
        )?;
        check_range(
            &f("angular_damping_nms_per_rad"),
            self.angular_damping_nms_per_rad,
            0.0,
            1e4,
        )?;
        check_positive(&f("max_force_n"), self.max_force_n, 1e4)?;
        check_positive(&f("max_torque_nm"), self.max_torque_nm, 1e3)?;
        self.squeeze.validate(&f("squeeze"))
    }
}

/// How the Peg-in-Hole gripper holds the bottle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum GraspModel {
    /// A compliant, force-limited six-axis spring at `height_m` (v0).
    #[default]
    Joint,
    /// The Pick-Up's neck fork ([`ForkConfig`]): the bead rests on the prongs, the neck lies in the
    /// slot against the palm, and the fingers' squeeze ([`SqueezeConfig`]) holds the tilt by
    /// friction. The open side of the slot faces the hole frame's -x.
    Fork,
}

/// The fingers' squeeze on the neck: two pads press on the neck from either side of the slot
/// with `force_n` each; what they hold is Coulomb friction (`materials.pad_friction`), modelled
/// as a joint that holds the pose the fingers closed on with at most the friction the squeeze
/// can give: `2 mu N` along the slot and the neck, the torsional friction `mu N L / 2` of two
/// line contacts of length `L = pad_height_m` about the axis through the pads (the tilt of
/// Peg-in-Hole's Φpih), and `2 mu N r` about the neck; the pads hold the neck across the slot
/// and against rolling about it. Past the friction the bottle slides with it; unlike a real
/// friction grasp it returns towards the closing pose once the load is gone (stiff, capped
/// springs: a pure friction model drifted, see `scene::add_squeeze`). The prongs carry the
/// bottle's weight through its bead; `force_n = 0` leaves the bottle hanging freely in the fork.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SqueezeConfig {
    /// Normal force of each pad on the neck. EST (see the fidelity study).
    pub force_n: f64,
    /// Length of each pad's line contact along the neck. EST: a 20 mm finger pad.
    pub pad_height_m: f64,
}

impl Default for SqueezeConfig {
    fn default() -> Self {
        Self {
            force_n: 0.0,
            pad_height_m: 0.02,
        }
    }
}

impl SqueezeConfig {
    fn validate(&self, path: &str) -> Result<()> {
        check_range(&format!("{path}.force_n"), self.force_n, 0.0, 1e3)?;
        check_positive(&format!("{path}.pad_height_m"), self.pad_height_m, 0.05)
    }
}

/// The Pick-Up gripper: a rigid neck fork on the kinematic arm (TCP frame: origin at the back of
/// the slot between the prongs, at mid-thickness; x from the bottle towards the gripper, z up).
///
/// Why a fork: the paper's Pick-Up never closes the gripper. The neck is put between the fingers,
/// the gripper rises and tilts, and "the bottle will slide backwards in-between the gripper's
/// fingers" (§3.2); the real failure was the bottle slipping through the fingers while lifting
/// (§4.2). A fork whose slot is narrower than the crown bead and wider than the neck under it
/// carries the bottle by that ledge, lets it slide along the slot and through the tips, pushes it
/// when it meets the wider neck or the shoulder, and misses it above the crown: every outcome of
/// the paper arises from contact, with no joint to tune. Closing jaws would add force-limited
/// prismatic joints and a squeeze the paper's action has no step for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ForkConfig {
    /// Width of the slot between the prongs. EST: between the 24 mm neck under the bead and the
    /// 27 mm bead.
    pub gap_m: f64,
    /// Length of the prongs from the back of the slot. EST: short enough that the neck is outside
    /// the slot in the initial position (0.05 m from the neck axis).
    pub prong_length_m: f64,
    /// Width of each prong. EST.
    pub prong_width_m: f64,
    /// Thickness of the prongs. EST.
    pub prong_thickness_m: f64,
    /// Depth of the palm behind the slot. EST.
    pub palm_depth_m: f64,
    /// Height of the palm, centred on the prongs. EST.
    pub palm_height_m: f64,
    /// Friction coefficient of the fork. EST: a polished metal or POM fork (glass-metal 0.5).
    pub friction: f64,
}

impl Default for ForkConfig {
    fn default() -> Self {
        Self {
            gap_m: 0.025,
            prong_length_m: 0.032,
            prong_width_m: 0.010,
            prong_thickness_m: 0.003,
            palm_depth_m: 0.010,
            palm_height_m: 0.020,
            friction: 0.3,
        }
    }
}

impl ForkConfig {
    fn validate(&self, path: &str, bottle: &BottleConfig) -> Result<()> {
        let f = |name: &str| format!("{path}.{name}");
        check_positive(&f("gap_m"), self.gap_m, 2.0 * bottle.body_radius_m)?;
        check_positive(&f("prong_length_m"), self.prong_length_m, 0.2)?;
        check_positive(&f("prong_width_m"), self.prong_width_m, 0.1)?;
        check_positive(&f("prong_thickness_m"), self.prong_thickness_m, 0.05)?;
        check_positive(&f("palm_depth_m"), self.palm_depth_m, 0.1)?;
        check_positive(&f("palm_height_m"), self.palm_height_m, 0.2)?;
        check_range(&f("friction"), self.friction, 0.0, 2.0)
    }
}

/// Time step and solver settings. Defaults are the physics reference's recommended configuration
/// (§9), which inserted 40/40 bottles with 2.5 mm clearance at the lowest cost measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PhysicsConfig {
    /// Step length. SRC (reference §5.1): 1/240 s.
    pub dt_s: f64,
    /// Solver substeps per step (rapier's `num_solver_iterations`). SRC: 4, i.e. 960 Hz substeps.
    pub substeps: u32,
    /// Contact natural frequency between moving bodies. SRC: 240 Hz.
    pub contact_frequency_hz: f64,
    /// Contact natural frequency against fixed bodies. SRC: 480 Hz.
    pub static_contact_frequency_hz: f64,
    /// Contact damping ratio. SRC: ζ = 2.
    pub contact_damping_ratio: f64,
    /// Speculative contact margin. SRC: 5 mm.
    pub prediction_distance_m: f64,
    /// Contact recycling drift window; never the 5 cm default for insertion. SRC: 1 mm.
    pub contact_recycle_distance_m: f64,
    /// Speed above which a body counts as diverged. EST: far above anything the action does.
    pub divergence_speed_m_per_s: f64,
    /// Gravity along -z. SRC: standard gravity.
    pub gravity_m_per_s2: f64,
    /// Continuous collision detection of fast dynamic bodies against fixed ones (rapier 0.36 sweeps
    /// every body that can move more than half the smallest half-extent of its pieces in a step,
    /// 2 mm for the bottle's 8 mm tall cap, unless `max_ccd_substeps` is 0). EST: off. The speculative contacts
    /// (`prediction_distance_m`) already catch everything at this step length: over 2,000 noisy
    /// episodes of each task (`outcome_check`) every outcome was the same bit for bit with and
    /// without, while the sweeps took a fifth of Pick-Up's step time (rapier recomputes each
    /// hull's mass properties per sweep). Turn it on for scenes with faster motions.
    pub ccd: bool,
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        Self {
            dt_s: 1.0 / 240.0,
            substeps: 4,
            contact_frequency_hz: 240.0,
            static_contact_frequency_hz: 480.0,
            contact_damping_ratio: 2.0,
            prediction_distance_m: 0.005,
            contact_recycle_distance_m: 0.001,
            divergence_speed_m_per_s: 10.0,
            gravity_m_per_s2: 9.81,
            ccd: false,
        }
    }
}

impl PhysicsConfig {
    fn validate(&self, path: &str) -> Result<()> {
        let f = |name: &str| format!("{path}.{name}");
        check_range(&f("dt_s"), self.dt_s, 1e-5, 0.05)?;
        if !(1..=64).contains(&self.substeps) {
            return Err(config_error(
                &f("substeps"),
                self.substeps,
                "must be an integer in [1, 64]",
            ));
        }
        check_positive(&f("contact_frequency_hz"), self.contact_frequency_hz, 1e5)?;
        check_positive(&f("static_contact_frequency_hz"), self.static_contact_frequency_hz, 1e5)?;
        check_positive(&f("contact_damping_ratio"), self.contact_damping_ratio, 100.0)?;
        check_range(&f("prediction_distance_m"), self.prediction_distance_m, 0.0, 0.1)?;
        check_range(
            &f("contact_recycle_distance_m"),
            self.contact_recycle_distance_m,
            0.0,
            0.1,
        )?;
        check_positive(&f("divergence_speed_m_per_s"), self.divergence_speed_m_per_s, 1e4)?;
        check_range(&f("gravity_m_per_s2"), self.gravity_m_per_s2, 0.0, 100.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_give_the_reference_crate() {
        let s = SceneConfig::default();
        s.validate().unwrap();
        let pitch = s.deposit_crate.pitch_m(&s.bottle);
        assert!((0.066..=0.070).contains(&pitch), "pitch {pitch}");
        let [lx, ly] = s.deposit_crate.cavity_m(&s.bottle);
        assert!(
            (0.400..=0.420).contains(&lx) && (0.335..=0.350).contains(&ly),
            "{lx} x {ly}"
        );
    }

    #[test]
    fn unknown_and_out_of_range_fields_are_named() {
        let err = SceneConfig::from_toml_str("[deposit_crate]\nclearence_m = 0.1\n").unwrap_err();
        assert!(
            matches!(err, EnvError::ConfigParse(ref m) if m.contains("clearence_m")),
            "{err}"
        );
        let err = SceneConfig::from_toml_str("[deposit_crate]\nclearance_m = 0.0\n").unwrap_err();
        assert!(err.to_string().contains("scene.deposit_crate.clearance_m"), "{err}");
        let err = SceneConfig::from_toml_str("[bottle]\nmass_kg = -1.0\n").unwrap_err();
        assert!(err.to_string().contains("scene.bottle.mass_kg"), "{err}");
        let err = SceneConfig::from_toml_str("[physics]\ndt_s = 1.0\n").unwrap_err();
        assert!(err.to_string().contains("scene.physics.dt_s"), "{err}");
        let err = SceneConfig::from_toml_str("[deposit_crate]\ntarget_cell = [6, 0]\n").unwrap_err();
        assert!(err.to_string().contains("target_cell"), "{err}");
    }
}
