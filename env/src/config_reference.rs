//! The configuration reference of the documentation site (`docs/configuration.md`), generated
//! from the configuration types themselves so that it cannot drift from them.
//!
//! For every field of [`PegInHoleConfig`], [`PickUpConfig`], the deposit's own `[reward]`
//! ([`DepositConfig`](crate::deposit::DepositConfig)), the control environments' `[control]`
//! table ([`ControlSettings`]), and of the renderer's settings
//! ([`RenderConfig`](crate::render::RenderConfig)), it gives the dotted path, the type, the unit (from
//! the name's suffix: `_m`, `_deg`, `_s`, `_n`, ...), the provenance tags of its doc comment
//! (SRC sourced, DER derived, EST estimate, CAL calibrated), the doc comment itself (through
//! `schemars`' derive), the accepted values and its value in every [`Preset`].
//!
//! The accepted values are not written down anywhere: they are what `validate()` says when the
//! field is given a value no check lets through (NaN for a number, out-of-range integers), read
//! from the [`EnvError::InvalidConfig`] that names the field, with the rest of the configuration
//! at the `paper` preset's values (a field whose bound depends on another shows that field and
//! its value, as the error does). A field no check refuses NaN for says so (`not checked`).

use schemars::{JsonSchema, Schema, SchemaGenerator, generate::SchemaSettings};
use serde::Serialize;
use serde::de::DeserializeOwned;
use toml::{Table, Value};

use crate::control::ControlSettings;
use crate::error::{EnvError, Result};
use crate::peg_in_hole::PegInHoleConfig;
use crate::pick_up::PickUpConfig;
use crate::preset::Preset;

/// The whole reference: the presets' names (the order of every [`FieldReference::defaults`])
/// and one document per configuration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConfigReference {
    /// The presets' names, in [`Preset::ALL`]'s order.
    pub presets: Vec<String>,
    /// Peg-in-Hole's, Pick-Up's, the control loop's and the renderer's configuration.
    pub documents: Vec<DocumentReference>,
}

/// One configuration: its tables in declaration order, each with its own fields.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DocumentReference {
    /// A short name: `peg_in_hole`, `pick_up`, `control`, `render`.
    pub name: String,
    /// The Rust type, e.g. `bottlegym_env::PegInHoleConfig`.
    pub rust_type: String,
    /// The type's doc comment.
    pub description: String,
    /// The tables, the top level (path `""`) first.
    pub tables: Vec<TableReference>,
}

/// One TOML table of a configuration and the fields that are not tables themselves.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableReference {
    /// The dotted path, e.g. `scene.bottle`; `""` for the top level.
    pub path: String,
    /// The doc comment of the field that holds the table.
    pub description: String,
    /// The table's own fields.
    pub fields: Vec<FieldReference>,
}

/// One field.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldReference {
    /// The dotted path, e.g. `scene.bottle.mass_kg`.
    pub path: String,
    /// The key in its table, e.g. `mass_kg`.
    pub name: String,
    /// The type as TOML spells it: `float`, `integer`, `bool`, `string`, `[float; 6]`, ...
    pub kind: String,
    /// Whether the field may be left out of a complete configuration (an optional switch).
    pub optional: bool,
    /// The unit from the name's suffix (`m`, `°`, `N`, ...), `""` when it has none.
    pub unit: String,
    /// The provenance tags of the doc comment, in the order they appear.
    pub tags: Vec<String>,
    /// What is accepted: `validate()`'s own words, or the choices of an enumeration.
    pub accepted: String,
    /// The field's doc comment.
    pub description: String,
    /// The field's value in every preset, as TOML; `""` when the preset leaves it out.
    pub defaults: Vec<String>,
}

impl ConfigReference {
    /// The reference as one TOML document.
    pub fn to_toml_string(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| EnvError::ConfigParse(e.to_string()))
    }
}

/// Builds the reference.
pub fn config_reference() -> Result<ConfigReference> {
    let documents = vec![
        task_document(
            "peg_in_hole",
            "bottlegym_env::PegInHoleConfig",
            PegInHoleConfig::preset,
            PegInHoleConfig::validate,
        )?,
        task_document(
            "pick_up",
            "bottlegym_env::PickUpConfig",
            PickUpConfig::preset,
            PickUpConfig::validate,
        )?,
        deposit_document()?,
        control_document()?,
        render_document()?,
    ];
    Ok(ConfigReference {
        presets: Preset::ALL.iter().map(|p| p.name().to_owned()).collect(),
        documents,
    })
}

/// The `[control]` table of both control environments: its values are the same whichever the
/// task and the preset (`ControlConfig::with_task`), and it is checked against the physics
/// step of the preset's scene.
fn control_document() -> Result<DocumentReference> {
    let dt_s = PegInHoleConfig::preset(Preset::Paper).scene.physics.dt_s;
    table_document::<ControlWrapper, ControlSettings, _>(
        "control",
        "bottlegym_env::control::ControlSettings",
        "control",
        |p| crate::control::ControlConfig::with_task(PegInHoleConfig::preset(p)).control,
        &|cfg: &ControlWrapper| cfg.control.validate(dt_s),
    )
}

/// The deposit's own table (`[reward]`); its `[pick_up]` and `[peg_in_hole]` tables are the
/// two documents before it. The `v0` preset has no deposit (its Peg-in-Hole has no fork), so its
/// column repeats the default.
fn deposit_document() -> Result<DocumentReference> {
    use crate::deposit::DepositConfig;
    table_document::<DepositWrapper, DepositConfig, _>(
        "deposit",
        "bottlegym_env::deposit::DepositConfig",
        "reward",
        |p| DepositConfig::preset(p).reward,
        &|cfg: &DepositWrapper| {
            DepositConfig {
                reward: cfg.reward,
                ..DepositConfig::preset(Preset::Paper)
            }
            .validate()
        },
    )
}

/// The document of one table that sits beside others in its configuration: `W` holds it under
/// `key` (as the configuration's TOML does), `preset` gives its value in each preset, and the
/// document's description is `D`'s, the type the table belongs to.
fn table_document<W, D, T>(
    name: &str,
    rust_type: &str,
    key: &str,
    preset: impl Fn(Preset) -> T,
    validate: &dyn Fn(&W) -> Result<()>,
) -> Result<DocumentReference>
where
    W: JsonSchema + DeserializeOwned,
    D: JsonSchema,
    T: Serialize,
{
    let tables: Vec<Table> = Preset::ALL
        .iter()
        .map(|p| {
            let mut outer = Table::new();
            outer.insert(key.into(), Value::Table(to_table(&preset(*p))?));
            Ok(outer)
        })
        .collect::<Result<_>>()?;
    let mut doc = document::<W>(name, rust_type, &tables, "", validate)?;
    doc.description = description(&generator().into_root_schema_for::<D>());
    Ok(doc)
}

/// The deposit's `[reward]` as a table of its own (the actions' tables sit beside it).
#[derive(serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct DepositWrapper {
    /// How the deposit's two steps' rewards add up.
    reward: crate::deposit::DepositReward,
}

/// The renderer's settings (`render_options` in Python, `bottlegym_env::render::RenderConfig`):
/// the same for every preset.
fn render_document() -> Result<DocumentReference> {
    let table = to_table(&crate::render::RenderConfig::default())?;
    let tables = vec![table; Preset::ALL.len()];
    document::<crate::render::RenderConfig>(
        "render",
        "bottlegym_env::render::RenderConfig",
        &tables,
        "render.",
        &|cfg: &crate::render::RenderConfig| cfg.validate(),
    )
}

/// `[control]` as a table of its own, the way the control environments' TOML holds it.
#[derive(serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct ControlWrapper {
    /// The control loop (the one-step task's tables sit beside it, as in the one-step
    /// environment's TOML).
    control: ControlSettings,
}

/// The document of a task's whole configuration: `preset` gives it in each preset.
fn task_document<T: JsonSchema + DeserializeOwned + Serialize>(
    name: &str,
    rust_type: &str,
    preset: fn(Preset) -> T,
    validate: fn(&T) -> Result<()>,
) -> Result<DocumentReference> {
    let tables: Vec<Table> = Preset::ALL
        .iter()
        .map(|p| to_table(&preset(*p)))
        .collect::<Result<_>>()?;
    document::<T>(name, rust_type, &tables, "", &validate)
}

fn to_table<T: Serialize>(value: &T) -> Result<Table> {
    Table::try_from(value).map_err(|e| EnvError::ConfigParse(e.to_string()))
}

fn generator() -> SchemaGenerator {
    SchemaSettings::draft2020_12()
        .with(|s| s.inline_subschemas = true)
        .into_generator()
}

/// One configuration's reference; `tables` are its presets' values in [`Preset::ALL`]'s order.
fn document<T: JsonSchema + DeserializeOwned>(
    name: &str,
    rust_type: &str,
    tables: &[Table],
    prefix: &str,
    validate: &dyn Fn(&T) -> Result<()>,
) -> Result<DocumentReference> {
    let root = generator().into_root_schema_for::<T>();
    let probe = Probe {
        tables,
        prefix,
        validate: &|table: &Table| {
            let cfg: T = Value::Table(table.clone())
                .try_into()
                .map_err(|e: toml::de::Error| EnvError::ConfigParse(e.to_string()))?;
            validate(&cfg)
        },
    };
    let mut out = Vec::new();
    walk(&root, "", description(&root), &probe, &mut out);
    Ok(DocumentReference {
        name: name.to_owned(),
        rust_type: rust_type.to_owned(),
        description: description(&root),
        tables: out,
    })
}

/// The presets' tables and the check a probed table goes through.
struct Probe<'a> {
    tables: &'a [Table],
    /// What `validate()`'s errors put before a field's path (`render.` for the renderer's).
    prefix: &'a str,
    validate: &'a dyn Fn(&Table) -> Result<()>,
}

/// Appends the table at `path` (schema `schema`) and, after it, the tables inside it.
fn walk(schema: &Schema, path: &str, table_description: String, probe: &Probe<'_>, out: &mut Vec<TableReference>) {
    let Some(properties) = object_schema(schema)
        .and_then(|s| s.get("properties"))
        .and_then(|p| p.as_object())
    else {
        return;
    };
    let index = out.len();
    out.push(TableReference {
        path: path.to_owned(),
        description: table_description,
        fields: Vec::new(),
    });
    for (key, value) in properties {
        let Ok(field): std::result::Result<&Schema, _> = value.try_into() else {
            continue;
        };
        let field_path = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        let text = description(field);
        if let Some(table) = object_schema(field).filter(|s| s.get("properties").is_some()) {
            walk(table, &field_path, text, probe, out);
            continue;
        }
        let (kind, optional) = kind(field);
        let defaults = probe
            .tables
            .iter()
            .map(|t| lookup(t, &field_path).map(value_text).unwrap_or_default())
            .collect();
        out[index].fields.push(FieldReference {
            accepted: accepted(field, &field_path, &kind, probe),
            name: key.clone(),
            unit: unit(key).to_owned(),
            tags: tags(&text),
            description: text,
            path: field_path,
            kind,
            optional,
            defaults,
        });
    }
}

/// The schema itself if it describes an object, or the object among an optional's choices.
fn object_schema(schema: &Schema) -> Option<&Schema> {
    if schema.get("type").and_then(|t| t.as_str()) == Some("object") {
        return Some(schema);
    }
    let choices = schema.get("anyOf").or_else(|| schema.get("oneOf"))?.as_array()?;
    let objects: Vec<&Schema> = choices
        .iter()
        .filter_map(|c| <&Schema>::try_from(c).ok())
        .filter(|c| c.get("type").and_then(|t| t.as_str()) == Some("object"))
        .collect();
    let rest_null = choices.iter().filter_map(|c| <&Schema>::try_from(c).ok()).all(|c| {
        c.get("type")
            .and_then(|t| t.as_str())
            .is_some_and(|t| t == "object" || t == "null")
    });
    (objects.len() == 1 && rest_null).then(|| objects[0])
}

fn description(schema: &Schema) -> String {
    schema
        .get("description")
        .and_then(|d| d.as_str())
        .unwrap_or_default()
        .to_owned()
}

/// The TOML type of a leaf and whether it may be left out.
fn kind(schema: &Schema) -> (String, bool) {
    let types: Vec<&str> = match schema.get("type") {
        Some(t) if t.is_string() => t.as_str().into_iter().collect(),
        Some(t) => t
            .as_array()
            .map(|a| a.iter().filter_map(|v| v.as_str()).collect())
            .unwrap_or_default(),
        None => Vec::new(),
    };
    let optional = types.contains(&"null");
    let main = types.iter().find(|t| **t != "null").copied();
    let name = match main {
        Some("number") => "float".to_owned(),
        Some("integer") => "integer".to_owned(),
        Some("boolean") => "bool".to_owned(),
        Some("string") => "string".to_owned(),
        Some("array") => {
            let item = schema
                .get("items")
                .and_then(|i| <&Schema>::try_from(i).ok())
                .map(|i| kind(i).0)
                .unwrap_or_else(|| "value".to_owned());
            match schema.get("minItems").and_then(|n| n.as_u64()) {
                Some(n) if schema.get("maxItems").and_then(|m| m.as_u64()) == Some(n) => format!("[{item}; {n}]"),
                _ => format!("[{item}]"),
            }
        }
        _ => {
            let choices = choices(schema);
            if choices.is_empty() {
                "value".to_owned()
            } else if choices.iter().all(|c| c.starts_with('"')) {
                "string".to_owned()
            } else {
                "string or table".to_owned()
            }
        }
    };
    (
        name,
        optional
            || schema
                .get("anyOf")
                .is_some_and(|_| choices(schema).iter().any(|c| c == "null")),
    )
}

/// The choices of an enumeration, as TOML spells them (`"paper"`, `{ lever_m = float }`).
fn choices(schema: &Schema) -> Vec<String> {
    if let Some(values) = schema.get("enum").and_then(|e| e.as_array()) {
        return values.iter().map(|v| format!("{v}")).collect();
    }
    if let Some(value) = schema.get("const") {
        return vec![format!("{value}")];
    }
    let Some(list) = schema
        .get("oneOf")
        .or_else(|| schema.get("anyOf"))
        .and_then(|o| o.as_array())
    else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for choice in list.iter().filter_map(|c| <&Schema>::try_from(c).ok()) {
        if choice.get("type").and_then(|t| t.as_str()) == Some("null") {
            out.push("null".to_owned());
        } else if let Some(props) = choice.get("properties").and_then(|p| p.as_object()) {
            let inner: Vec<String> = props
                .iter()
                .map(|(k, v)| {
                    let k_kind = <&Schema>::try_from(v).map(|s| kind(s).0).unwrap_or_default();
                    format!("{k} = {k_kind}")
                })
                .collect();
            out.push(format!("{{ {} }}", inner.join(", ")));
        } else {
            out.extend(choices(choice));
        }
    }
    out
}

/// What is accepted: the choices of an enumeration, `validate()`'s words for a number.
fn accepted(schema: &Schema, path: &str, kind: &str, probe: &Probe<'_>) -> String {
    let mut choices: Vec<String> = choices(schema).into_iter().filter(|c| c != "null").collect();
    if kind == "bool" {
        return "true, false".to_owned();
    }
    let numeric = kind == "float" || kind == "integer";
    if !choices.is_empty() && !numeric {
        // A table choice's numbers are checked too: probe its float with NaN.
        for choice in &mut choices {
            if let Some(inner) = choice.strip_prefix("{ ").and_then(|c| c.strip_suffix(" = float }")) {
                let value = Value::Table(Table::from_iter([(inner.to_owned(), nan())]));
                let words = refusal(probe, path, &value, &format!("{path}.{inner}"));
                if let Some(words) = words {
                    choice.push_str(&format!(" ({inner}: {words})"));
                }
            }
        }
        return choices.join(", ");
    }
    let probes: Vec<Value> = match kind {
        "float" => vec![nan()],
        "integer" => vec![
            Value::Integer(-1),
            Value::Integer(0),
            Value::Integer(i64::from(u32::MAX)),
        ],
        _ => Vec::new(),
    };
    if let Some(len) = kind
        .strip_prefix("[float; ")
        .and_then(|k| k.strip_suffix(']'))
        .and_then(|n| n.parse().ok())
    {
        return array_refusals(probe, path, len);
    }
    if probes.is_empty() {
        return String::new();
    }
    let mut words: Vec<String> = Vec::new();
    for value in &probes {
        if let Some(w) = refusal(probe, path, value, path)
            && !words.contains(&w)
        {
            words.push(w);
        }
    }
    if words.is_empty() {
        "not checked".to_owned()
    } else {
        words.join("; ")
    }
}

fn nan() -> Value {
    Value::Float(f64::NAN)
}

/// For each component of a float array, what NaN there is refused with, equal runs merged.
fn array_refusals(probe: &Probe<'_>, path: &str, len: usize) -> String {
    let mut runs: Vec<(usize, usize, String)> = Vec::new();
    for i in 0..len {
        let Some(base) = probe
            .tables
            .get(1)
            .and_then(|t| lookup(t, path))
            .and_then(|v| v.as_array())
        else {
            return String::new();
        };
        let mut array = base.clone();
        array[i] = nan();
        let words = refusal(probe, path, &Value::Array(array), &format!("{path}[{i}]")).unwrap_or("not checked".into());
        match runs.last_mut() {
            Some((_, end, last)) if *last == words => *end = i,
            _ => runs.push((i, i, words)),
        }
    }
    if runs.len() == 1 {
        return runs.remove(0).2;
    }
    runs.into_iter()
        .map(|(a, b, w)| {
            if a == b {
                format!("[{a}]: {w}")
            } else {
                format!("[{a}..{b}]: {w}")
            }
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// `validate()`'s words when `path` is set to `value` over the `paper` preset (over the
/// others, in turn, if `paper` finds nothing), from the error that names `field` (after the
/// probe's prefix).
fn refusal(probe: &Probe<'_>, path: &str, value: &Value, field: &str) -> Option<String> {
    let order = [1, 0, 2];
    for table in order.iter().filter_map(|i| probe.tables.get(*i)) {
        let mut table = table.clone();
        set(&mut table, path, value.clone());
        match (probe.validate)(&table) {
            Err(EnvError::InvalidConfig {
                field: named, expected, ..
            }) if named
                .strip_prefix(probe.prefix)
                .is_some_and(|n| n == field || n == field.split('[').next().unwrap_or(field)) =>
            {
                let words = expected
                    .strip_prefix("must be a finite number in ")
                    .unwrap_or(&expected);
                return Some(words.to_owned());
            }
            _ => {}
        }
    }
    None
}

fn lookup<'a>(table: &'a Table, path: &str) -> Option<&'a Value> {
    let mut keys = path.split('.');
    let first = table.get(keys.next()?)?;
    keys.try_fold(first, |v, k| v.as_table()?.get(k))
}

fn set(table: &mut Table, path: &str, value: Value) {
    let keys: Vec<&str> = path.split('.').collect();
    let (last, parents) = keys.split_last().expect("a path has a key");
    let mut current = table;
    for key in parents {
        let entry = current
            .entry((*key).to_owned())
            .or_insert_with(|| Value::Table(Table::new()));
        if !entry.is_table() {
            *entry = Value::Table(Table::new());
        }
        current = entry.as_table_mut().expect("made a table just above");
    }
    current.insert((*last).to_owned(), value);
}

/// A value as TOML writes it inline.
fn value_text(value: &Value) -> String {
    value.to_string()
}

/// The unit a field's name ends in.
fn unit(name: &str) -> &'static str {
    const SUFFIXES: [(&str, &str); 17] = [
        ("_nms_per_rad", "N·m·s/rad"),
        ("_nm_per_rad", "N·m/rad"),
        ("_ns_per_m", "N·s/m"),
        ("_n_per_m", "N/m"),
        ("_m_per_s2", "m/s²"),
        ("_m_per_s", "m/s"),
        ("_deg_per_s", "°/s"),
        ("_deg_s", "°/s"),
        ("_rad_s", "rad/s"),
        ("_nm", "N·m"),
        ("_hz", "Hz"),
        ("_kg", "kg"),
        ("_deg", "°"),
        ("_rad", "rad"),
        ("_m", "m"),
        ("_s", "s"),
        ("_n", "N"),
    ];
    SUFFIXES
        .iter()
        .find(|(suffix, _)| name.ends_with(suffix))
        .map(|(_, unit)| *unit)
        .unwrap_or("")
}

/// The provenance tags (SRC, DER, EST, CAL) a doc comment names, each once, in order.
fn tags(text: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for word in text.split(|c: char| !c.is_ascii_alphanumeric()) {
        if ["SRC", "DER", "EST", "CAL"].contains(&word) && !out.iter().any(|t| t == word) {
            out.push(word.to_owned());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_come_from_the_suffix() {
        assert_eq!(unit("mass_kg"), "kg");
        assert_eq!(unit("speed_m_per_s"), "m/s");
        assert_eq!(unit("linear_stiffness_n_per_m"), "N/m");
        assert_eq!(unit("max_torque_nm"), "N·m");
        assert_eq!(unit("protective_stop_n"), "N");
        assert_eq!(unit("segments"), "");
    }

    #[test]
    fn every_field_of_every_preset_is_listed_with_its_accepted_values() {
        let reference = config_reference().unwrap();
        assert_eq!(reference.presets, ["v0", "paper", "robot"]);
        let pih = &reference.documents[0];
        let field = |path: &str| {
            pih.tables
                .iter()
                .flat_map(|t| &t.fields)
                .find(|f| f.path == path)
                .unwrap_or_else(|| panic!("{path} is missing"))
        };
        let approach = field("motion.approach_height_m");
        assert_eq!(approach.unit, "m");
        assert_eq!(approach.accepted, "[0, 0.3]");
        assert_eq!(approach.defaults.len(), 3);
        assert_eq!(field("scene.bottle.mass_kg").tags, ["DER"]);
        assert_eq!(field("scene.bottle.mass_kg").unit, "kg");
        assert!(reference.to_toml_string().unwrap().contains("motion.approach_height_m"));
        // The renderer's errors put `render.` before the path.
        let render = reference.documents.iter().find(|d| d.name == "render").unwrap();
        let fov = render
            .tables
            .iter()
            .flat_map(|t| &t.fields)
            .find(|f| f.path == "side.fov_deg")
            .unwrap();
        assert_eq!(fov.accepted, "[1, 170]");
    }
}
