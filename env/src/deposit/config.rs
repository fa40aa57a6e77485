//! The deposit's configuration: the two actions' own, and what the whole episode adds.

use serde::{Deserialize, Serialize};

use crate::error::{EnvError, Result, check_range, config_error};
use crate::peg_in_hole::{PegInHoleConfig, PegInHoleNoise};
use crate::pick_up::{PickUpConfig, PickUpNoise};
use crate::preset::{Preset, merge_tables, parse_over};

use super::Stage;
use crate::scene_config::GraspModel;

/// Everything that defines a [`BottleDeposit`](super::BottleDeposit). Partial TOML is accepted;
/// unknown fields are errors.
///
/// The two actions are configured as their own environments are (`[pick_up]` is a
/// [`PickUpConfig`], `[peg_in_hole]` a [`PegInHoleConfig`]). They run in one world, so their
/// scenes must describe the same bottle, fork, table, crate, materials and physics; only the
/// scene's `grasp` and `compliance` may differ, as only Peg-in-Hole reads them (the fingers'
/// squeeze, the compliant arm under the held bottle). The insertion needs the `fork` grasp: the
/// `joint` grasp has no slot for the carried bottle to sit in.
///
/// `Default` is the `paper` preset (the `v0` scene has the `joint` grasp).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct DepositConfig {
    /// The Pick-Up: step 1.
    pub pick_up: PickUpConfig,
    /// The Peg-in-Hole: step 2, with the bottle where the Pick-Up and the carry left it.
    pub peg_in_hole: PegInHoleConfig,
    /// How the two steps' rewards add up.
    pub reward: DepositReward,
}

impl Default for DepositConfig {
    fn default() -> Self {
        Self::preset(Preset::Paper)
    }
}

/// How the deposit's steps are rewarded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct DepositReward {
    /// The weight of the Pick-Up's own reward (its success, or its grasp score with
    /// `pick_up.reward.use_grasp_score`) in step 1's reward, in [0, 1]. The default 0 makes the
    /// episode's return the insertion's reward alone: the deposit succeeds or it does not.
    pub pick_up_weight: f64,
}

impl Default for DepositReward {
    fn default() -> Self {
        Self { pick_up_weight: 0.0 }
    }
}

impl DepositConfig {
    /// Both actions' configurations of `preset`. `Preset::V0` builds, but does not validate:
    /// its Peg-in-Hole holds the bottle with the `joint` grasp.
    pub fn preset(preset: Preset) -> Self {
        Self {
            pick_up: PickUpConfig::preset(preset),
            peg_in_hole: PegInHoleConfig::preset(preset),
            reward: DepositReward::default(),
        }
    }

    /// Parses a (partial) TOML document and validates it; its shared tables (`scene`, `robot`,
    /// `noise`) go to the actions first ([`route_shared`]).
    pub fn from_toml_str(text: &str) -> Result<Self> {
        crate::error::from_toml_validated(&routed_text(text)?, Self::validate)
    }

    /// Parses a (partial) TOML document over the complete configuration of `preset` (both
    /// actions' tables merge key by key, its shared tables routed to them first:
    /// [`route_shared`]) and validates it.
    pub fn from_toml_str_over(text: &str, preset: Preset) -> Result<Self> {
        parse_over(&routed_text(text)?, Self::preset(preset), Self::validate)
    }

    /// The whole configuration as TOML.
    pub fn to_toml_string(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| EnvError::ConfigParse(e.to_string()))
    }

    /// Checks every field: each action's as its own environment does (the errors name the
    /// field under `pick_up.` or `peg_in_hole.`), then that they share one world.
    pub fn validate(&self) -> Result<()> {
        let [pick_up, peg_in_hole] = SECTIONS;
        self.pick_up.validate().map_err(|e| under(pick_up, e))?;
        self.peg_in_hole.validate().map_err(|e| under(peg_in_hole, e))?;
        let grasp = self.peg_in_hole.scene.grasp.model;
        if grasp != GraspModel::Fork {
            return Err(config_error(
                "peg_in_hole.scene.grasp.model",
                format!("{grasp:?}").to_lowercase(),
                "must be \"fork\": the carried bottle hangs in the Pick-Up's fork (the \"paper\" and \"robot\" presets)",
            ));
        }
        let mut shared = self.pick_up.scene.clone();
        shared.grasp = self.peg_in_hole.scene.grasp.clone();
        shared.compliance = self.peg_in_hole.scene.compliance;
        if shared != self.peg_in_hole.scene {
            let table = |scene: &crate::SceneConfig| toml::Value::try_from(scene).expect("a scene serialises");
            let (field, ours, theirs) = first_difference(&table(&shared), &table(&self.peg_in_hole.scene))
                .unwrap_or_else(|| (String::new(), "differs".into(), "another value".into()));
            let dotted = |section: &str| format!("{section}.scene{}{field}", if field.is_empty() { "" } else { "." });
            return Err(config_error(
                &dotted(pick_up),
                ours,
                format!(
                    "must equal {} ({theirs}): one bottle, fork, table, crate and physics (only grasp and compliance may differ)",
                    dotted(peg_in_hole)
                ),
            ));
        }
        check_range("reward.pick_up_weight", self.reward.pick_up_weight, 0.0, 1.0)
    }
}

/// The first leaf where `a` and `b` differ: its dotted path and both values.
fn first_difference(a: &toml::Value, b: &toml::Value) -> Option<(String, String, String)> {
    match (a, b) {
        (toml::Value::Table(x), toml::Value::Table(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|key| {
                let missing = toml::Value::String("absent".into());
                let (p, q) = (x.get(key).unwrap_or(&missing), y.get(key).unwrap_or(&missing));
                first_difference(p, q).map(|(path, v, w)| {
                    let dotted = if path.is_empty() {
                        key.clone()
                    } else {
                        format!("{key}.{path}")
                    };
                    (dotted, v, w)
                })
            })
        }
        _ if a == b => None,
        _ => Some((String::new(), a.to_string(), b.to_string())),
    }
}

/// `error` with its field named under `section` (`noise.hole` -> `peg_in_hole.noise.hole`).
fn under(section: &str, error: EnvError) -> EnvError {
    match error {
        EnvError::InvalidConfig { field, value, expected } => EnvError::InvalidConfig {
            field: format!("{section}.{field}"),
            value,
            expected,
        },
        other => other,
    }
}

/// The deposit's actions' tables, in order: its stages' names.
pub const SECTIONS: [&str; 2] = [Stage::PickUp.as_str(), Stage::PegInHole.as_str()];

/// The tables a deposit's configuration layer may give once for both actions, moved into the
/// actions' own: `scene` and `robot` go to both (one world, one arm), `noise.model` to both, and
/// each noise frame to the actions that perceive it (`bottle`: both; `gripper`: the Pick-Up;
/// `hole`, `hole_error_frame`: the Peg-in-Hole). The layer's own `pick_up` and `peg_in_hole`
/// tables then override what was routed. The Python keywords (`noise_model=`, `noise=`,
/// `robot=`) and the command line's flags give such tables.
pub fn route_shared(mut layer: toml::Table) -> Result<toml::Table> {
    let noise_keys = |noise: toml::Table| -> Vec<String> { noise.keys().cloned().collect() };
    let own_noise = [
        noise_keys(toml::Table::try_from(PickUpNoise::default()).expect("the noise serialises")),
        noise_keys(toml::Table::try_from(PegInHoleNoise::default()).expect("the noise serialises")),
    ];
    let mut routed = toml::Table::new();
    let mut give = |section: &str, key: &str, value: toml::Value| {
        let mut one = toml::Table::new();
        one.insert(key.to_owned(), value);
        let mut outer = toml::Table::new();
        outer.insert(section.to_owned(), toml::Value::Table(one));
        merge_tables(&mut routed, outer);
    };
    for key in ["scene", "robot"] {
        if let Some(value) = layer.remove(key) {
            for section in SECTIONS {
                give(section, key, value.clone());
            }
        }
    }
    if let Some(noise) = layer.remove("noise") {
        let toml::Value::Table(noise) = noise else {
            return Err(config_error(
                "noise",
                noise,
                "must be a table of the actions' noise settings",
            ));
        };
        for (frame, value) in noise {
            let mut taken = false;
            for (section, keys) in SECTIONS.iter().zip(&own_noise) {
                if keys.contains(&frame) {
                    let mut one = toml::Table::new();
                    one.insert(frame.clone(), value.clone());
                    give(section, "noise", toml::Value::Table(one));
                    taken = true;
                }
            }
            if !taken {
                let mut known: Vec<&String> = own_noise.iter().flatten().collect();
                known.sort();
                known.dedup();
                let known: Vec<&str> = known.iter().map(|k| k.as_str()).collect();
                // Worded as serde words an unknown field, as the actions' own tables would.
                let expected: Vec<String> = known.iter().map(|k| format!("`{k}`")).collect();
                return Err(EnvError::ConfigParse(format!(
                    "unknown field `{frame}` in the deposit's shared noise table, expected one of {}",
                    expected.join(", ")
                )));
            }
        }
    }
    merge_tables(&mut routed, layer);
    Ok(routed)
}

/// The TOML document `text` with its shared tables routed ([`route_shared`]).
fn routed_text(text: &str) -> Result<String> {
    let parse = |e: &dyn std::fmt::Display| EnvError::ConfigParse(e.to_string());
    let table: toml::Table = text.parse().map_err(|e| parse(&e))?;
    toml::to_string(&route_shared(table)?).map_err(|e| parse(&e))
}
