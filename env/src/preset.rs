//! Named configurations of both environments: `v0`, `paper` and `robot`.
//!
//! A preset is a complete configuration that a (partial) TOML document is merged over
//! ([`PegInHoleConfig::from_toml_str_over`], [`PickUpConfig::from_toml_str_over`]):
//!
//! * `v0`: the original scene, exactly `Default::default()` of each configuration (the
//!   environments' first version, gymnasium ids `*-v0`);
//! * `paper`: the scene as close to the paper's simulation as the fidelity study gets it (the
//!   default of the command line and of the `*-v1` ids);
//! * `robot`: the scene as close to the real Care-O-Bot's trials (paper §4.2, §4.4).

use std::fmt;

use serde::{Deserialize, Serialize};
use toml::{Table, Value};

use crate::error::{EnvError, Result};
use crate::peg_in_hole::{EvaluationMoment, HoleErrorFrame, PegInHoleConfig};
use crate::pick_up::PickUpConfig;
use crate::scene_config::{ArmModel, GraspModel};

/// A named base configuration of both environments. The default is [`Preset::Paper`], the one
/// the command line and the `*-v1` environments start from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// The original scene: each configuration's `Default`.
    V0,
    /// The paper's simulation (Thulesen & Krüger §3).
    #[default]
    Paper,
    /// The real robot's trials (§4.2, §4.4).
    Robot,
}

impl Preset {
    /// Every preset, in the order of [`NAMES`](Self::NAMES).
    pub const ALL: [Self; 3] = [Self::V0, Self::Paper, Self::Robot];
    /// The names [`FromStr`](std::str::FromStr) accepts.
    pub const NAMES: [&'static str; 3] = ["v0", "paper", "robot"];

    /// The preset's name, e.g. `paper`.
    pub fn name(self) -> &'static str {
        match self {
            Self::V0 => "v0",
            Self::Paper => "paper",
            Self::Robot => "robot",
        }
    }
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Preset {
    type Err = EnvError;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| EnvError::InvalidConfig {
                field: "preset".into(),
                value: format!("{s:?}"),
                expected: format!("must be one of {}", Self::NAMES.join(", ")),
            })
    }
}

impl PegInHoleConfig {
    /// The complete configuration of `preset`.
    pub fn preset(preset: Preset) -> Self {
        build(preset, paper_peg_in_hole, robot_peg_in_hole)
    }

    /// Parses a (partial) TOML document over the complete configuration of `preset` (tables
    /// merge key by key, so a partial table keeps the preset's other fields) and validates it.
    pub fn from_toml_str_over(text: &str, preset: Preset) -> Result<Self> {
        parse_over(text, Self::preset(preset), Self::validate)
    }
}

impl PickUpConfig {
    /// The complete configuration of `preset`.
    pub fn preset(preset: Preset) -> Self {
        build(preset, paper_pick_up, robot_pick_up)
    }

    /// Parses a (partial) TOML document over the complete configuration of `preset` (tables
    /// merge key by key, so a partial table keeps the preset's other fields) and validates it.
    pub fn from_toml_str_over(text: &str, preset: Preset) -> Result<Self> {
        parse_over(text, Self::preset(preset), Self::validate)
    }
}

/// `Default` (the v0 configuration) changed by the preset's function.
fn build<T: Default>(preset: Preset, paper: fn(&mut T), robot: fn(&mut T)) -> T {
    let mut cfg = T::default();
    match preset {
        Preset::V0 => {}
        Preset::Paper => paper(&mut cfg),
        Preset::Robot => robot(&mut cfg),
    }
    cfg
}

/// `text` merged over `base`, then checked with `validate`.
pub(crate) fn parse_over<T: Serialize + serde::de::DeserializeOwned>(
    text: &str,
    base: T,
    validate: fn(&T) -> Result<()>,
) -> Result<T> {
    let cfg = merge_over(&base, text)?;
    validate(&cfg)?;
    Ok(cfg)
}

/// The Peg-in-Hole scene of the paper's simulation (each switch's reason is the fidelity
/// study's row of the same name, benchmarks/results/fidelity/README.md):
///
/// * the bottle hangs in the Pick-Up's fork by its bead, held by the fingers' squeeze
///   (`scene.grasp.model = "fork"`): "a simple tilt of the gripper would cause the bottle to
///   slide from in-between the fingers into the hole" (§3.2) is the same gripper as Pick-Up's;
/// * `scene.grasp.squeeze.force_n = 30` (DER + EST): the fork alone cannot carry the paper's
///   ±45° tilts (the bottle swings back or slides out, `env/tests/fork_grasp.rs`); the friction
///   law `mu N L / 2 = m g d sin 45°` needs 25 N per pad (mu = 1, L = 20 mm, d = 0.12 m), and
///   20 % more (EST) keeps the tilt within 1° either way;
/// * `motion.protective_stop_n = 150` (SRC, §3.4 "the maximum allowed force is limited to
///   150N", read as a limit the arm respects): the action stops and fails there;
/// * `success.moment = "end_of_insertion"` (SRC, §3.2 "After the second linear motion, the PiH
///   action is evaluated"): no hold, the bottle still in the fingers;
/// * `noise.hole_error_frame = "crate"` (DER, §3.3): the paper puts its tolerances at 2.5 mm
///   and 0.8°, which are the same error only with a lever of 0.18 m between the rotation and
///   the hole; the hole is found from the crate's marker, whose frame is 0.13 m from it.
fn paper_peg_in_hole(cfg: &mut PegInHoleConfig) {
    held_in_the_fork(cfg);
    cfg.motion.protective_stop_n = Some(150.0);
    cfg.success.moment = EvaluationMoment::EndOfInsertion;
}

/// The Peg-in-Hole scene of the real robot's trials: the paper's scene and perception, with
///
/// * no protective stop: the Care-O-Bot has no force-torque sensor (§2, §4.4); the crate,
///   free on the table, yields instead (§5);
/// * the release by tilting (§3.2, "the robot just drops the bottle down the hole"):
///   `motion.release_tilt_deg = 30` (EST: steeper than the 22° at which the bead slides on the
///   prongs, tan 22° = 0.4 = the glass-fork friction) and `motion.settle_s = 0.4` (EST: the
///   bottle's 120 mm drop to the cell's floor takes 0.16 s free fall after the slide), and the
///   evaluation after it;
/// * the arm's compliance that the paper credits (§4.4, "the compliance and curved shape of the
///   bottle"): `scene.compliance.model = "spring"` with the stiffness the UR5's harmonic drives
///   give at the tool ([`ComplianceConfig`](crate::scene_config::ComplianceConfig), EST). The
///   fidelity study measures what it does (little: 0.5 mm at 50 N).
fn robot_peg_in_hole(cfg: &mut PegInHoleConfig) {
    held_in_the_fork(cfg);
    cfg.scene.compliance.model = ArmModel::Spring;
    cfg.motion.release_tilt_deg = Some(30.0);
    cfg.motion.settle_s = 0.4;
}

/// What the `paper` and `robot` Peg-in-Hole scenes share: the fork grasp and the perception.
fn held_in_the_fork(cfg: &mut PegInHoleConfig) {
    cfg.scene.grasp.model = GraspModel::Fork;
    cfg.scene.grasp.squeeze.force_n = 30.0;
    cfg.noise.hole_error_frame = HoleErrorFrame::Crate;
}

/// The Pick-Up scene of the paper's simulation: the v0 scene. Its gripper is already the fork,
/// it is evaluated at the end of the second linear motion (after a 0.2 s hold in which a
/// slipping bottle falls), and the fidelity study found no switch with a reason to change it.
fn paper_pick_up(cfg: &mut PickUpConfig) {
    let _ = cfg;
}

/// The Pick-Up scene of the real robot's trials: as the paper's (see [`paper_pick_up`]).
fn robot_pick_up(cfg: &mut PickUpConfig) {
    paper_pick_up(cfg);
}

/// `text` (partial TOML) deep-merged over `base`, deserialized (not validated).
fn merge_over<T: Serialize + serde::de::DeserializeOwned>(base: &T, text: &str) -> Result<T> {
    let parse = |e: &dyn fmt::Display| EnvError::ConfigParse(e.to_string());
    let mut merged = Table::try_from(base).map_err(|e| parse(&e))?;
    let over: Table = toml::from_str(text).map_err(|e| parse(&e))?;
    merge_tables(&mut merged, over);
    merged.try_into().map_err(|e| parse(&e))
}

/// `over` merged into `base`: tables key by key, recursively; anything else is replaced.
pub fn merge_tables(base: &mut Table, over: Table) {
    for (key, value) in over {
        match (base.get_mut(&key), value) {
            (Some(Value::Table(old)), Value::Table(new)) => merge_tables(old, new),
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::NoiseModel;

    #[test]
    fn every_preset_validates_and_v0_is_the_default() {
        for p in Preset::ALL {
            PegInHoleConfig::preset(p).validate().unwrap();
            PickUpConfig::preset(p).validate().unwrap();
            assert_eq!(
                PegInHoleConfig::from_toml_str_over("", p).unwrap(),
                PegInHoleConfig::preset(p)
            );
            assert_eq!(
                PickUpConfig::from_toml_str_over("", p).unwrap(),
                PickUpConfig::preset(p)
            );
        }
        assert_eq!(PegInHoleConfig::preset(Preset::V0), PegInHoleConfig::default());
        assert_eq!(PickUpConfig::preset(Preset::V0), PickUpConfig::default());
        assert_eq!(Preset::default(), Preset::Paper);
    }

    #[test]
    fn names_round_trip_and_an_unknown_name_lists_them() {
        for (p, name) in Preset::ALL.into_iter().zip(Preset::NAMES) {
            assert_eq!(p.to_string(), name);
            assert_eq!(name.parse::<Preset>().unwrap(), p);
            let toml = toml::to_string(&PresetDoc { preset: p }).unwrap();
            assert_eq!(toml.trim(), format!("preset = \"{name}\""));
        }
        let err = "v2".parse::<Preset>().unwrap_err().to_string();
        assert!(err.contains("preset") && err.contains("v0, paper, robot"), "{err}");
    }

    #[derive(Serialize)]
    struct PresetDoc {
        preset: Preset,
    }

    #[test]
    fn toml_over_a_preset_keeps_the_preset_s_other_fields() {
        // A base that differs from the defaults in fields the TOML does not name, and in one
        // field of the same table.
        let mut base = PegInHoleConfig::default();
        base.noise.hole.position_sigma_m = 0.002;
        base.noise.bottle.fixed_error = [0.001, 0.0, 0.0, 0.0, 0.0, 1.0];
        base.motion.settle_s = 0.3;
        let cfg: PegInHoleConfig =
            merge_over(&base, "[noise]\nmodel = 'none'\n[noise.hole]\nrotation_sigma_deg = 1.0").unwrap();
        let mut expected = base.clone();
        expected.noise.model = NoiseModel::None;
        expected.noise.hole.rotation_sigma_deg = 1.0;
        assert_eq!(cfg, expected);
        for p in Preset::ALL {
            let cfg = PickUpConfig::from_toml_str_over("[noise]\nmodel='none'", p).unwrap();
            let mut expected = PickUpConfig::preset(p);
            expected.noise.model = NoiseModel::None;
            assert_eq!(cfg, expected, "{p}");
        }
    }

    #[test]
    fn toml_over_a_preset_is_still_checked() {
        let err = PegInHoleConfig::from_toml_str_over("[noise]\nmodle = 'none'", Preset::Paper).unwrap_err();
        assert!(matches!(err, EnvError::ConfigParse(_)), "{err}");
        let err = PickUpConfig::from_toml_str_over("[noise.bottle]\nfixed_error = [0.5, 0, 0, 0, 0, 0]", Preset::Robot)
            .unwrap_err()
            .to_string();
        assert!(err.contains("noise.bottle.fixed_error[0]"), "{err}");
    }
}
