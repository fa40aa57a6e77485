//! One schema for what an episode reports: a flat, ordered record of named values, from which the
//! Python `info` dicts (bindings), the command line's JSON and the sweep's failure columns are all
//! derived, so a field has one name and one unit everywhere.
//!
//! Names carry their unit (`max_force_n`, `bottle_tilt_rad`); angles are radians (degrees only in
//! what people read: the command line's tables). Poses are `[x, y, z, rx, ry, rz]` (m, rotation
//! vector in rad), like the observations.
//!
//! ```
//! use bottlegym_env::record::{Record, ToRecord};
//! use bottlegym_env::{Env, PegInHole, PegInHoleConfig};
//! let mut env = PegInHole::new(PegInHoleConfig::default()).unwrap();
//! env.reset(Some(0)).unwrap();
//! let step = env.step(&[0.0035, 5f64.to_radians()]).unwrap();
//! let record = step.info.to_record();
//! assert!(record.get("success").is_some() && record.get("physics_steps").is_some());
//! let json = serde_json::to_value(&record).unwrap();
//! assert_eq!(json["params"][0], 0.0035);
//! ```

use serde::ser::{SerializeMap, Serializer};

use crate::math::PoseRecord;

/// One value of a record.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A flag, e.g. `success`.
    Bool(bool),
    /// A count, e.g. the number of physics steps.
    Int(i64),
    /// A seed (the full `u64` range).
    UInt(u64),
    /// A measurement in SI units, e.g. `max_force_n`.
    Float(f64),
    /// A fixed-length vector, e.g. a pose `[x, y, z, rx, ry, rz]` (m, rad) or the action.
    Vector(Vec<f64>),
    /// A name, e.g. a failure cause.
    Text(&'static str),
}

/// A record: values in the order they were written, keys unique.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Record {
    fields: Vec<(&'static str, Value)>,
}

impl Record {
    /// Adds a flag.
    pub fn bool(&mut self, key: &'static str, v: bool) -> &mut Self {
        self.push(key, Value::Bool(v))
    }
    /// Adds a count.
    pub fn int(&mut self, key: &'static str, v: i64) -> &mut Self {
        self.push(key, Value::Int(v))
    }
    /// Adds a seed.
    pub fn uint(&mut self, key: &'static str, v: u64) -> &mut Self {
        self.push(key, Value::UInt(v))
    }
    /// Adds a measurement.
    pub fn float(&mut self, key: &'static str, v: f64) -> &mut Self {
        self.push(key, Value::Float(v))
    }
    /// Adds a vector.
    pub fn vector(&mut self, key: &'static str, v: &[f64]) -> &mut Self {
        self.push(key, Value::Vector(v.to_vec()))
    }
    /// Adds a pose as `[x, y, z, rx, ry, rz]` (m, rotation vector in rad), like the observations.
    pub fn pose(&mut self, key: &'static str, p: &PoseRecord) -> &mut Self {
        self.vector(key, &p.to_array())
    }
    /// Adds the episode's verdict as `success` and again as `is_success`, the key that
    /// stable-baselines3's `Monitor` and `EvalCallback` read (so its success rates need no
    /// adapter).
    pub fn success(&mut self, v: bool) -> &mut Self {
        self.bool("success", v).bool("is_success", v)
    }
    /// Adds a name.
    pub fn text(&mut self, key: &'static str, v: &'static str) -> &mut Self {
        self.push(key, Value::Text(v))
    }
    /// Adds the fields of a part of the report (nothing for an absent one: a `None` arm).
    pub fn part(&mut self, part: &impl ToRecord) -> &mut Self {
        part.write_record(self);
        self
    }
    /// Adds the fields of `other` but those named in `skip`, in their order.
    pub fn extend_except(&mut self, other: &Record, skip: &[&str]) -> &mut Self {
        for (key, value) in other.fields() {
            if !skip.contains(key) {
                self.push(key, value.clone());
            }
        }
        self
    }
    fn push(&mut self, key: &'static str, v: Value) -> &mut Self {
        debug_assert!(self.fields.iter().all(|(k, _)| *k != key), "duplicate key {key}");
        self.fields.push((key, v));
        self
    }
    /// The fields, in order.
    pub fn fields(&self) -> &[(&'static str, Value)] {
        &self.fields
    }
    /// The value of `key`, if the record has it.
    pub fn get(&self, key: &str) -> Option<&Value> {
        self.fields.iter().find(|(k, _)| *k == key).map(|(_, v)| v)
    }
}

/// A JSON object (or any serde map) of the fields in order; a NaN measurement (a diverged
/// episode's) becomes `null` in JSON.
impl serde::Serialize for Record {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.fields.len()))?;
        for (key, value) in &self.fields {
            match value {
                Value::Bool(v) => map.serialize_entry(key, v)?,
                Value::Int(v) => map.serialize_entry(key, v)?,
                Value::UInt(v) => map.serialize_entry(key, v)?,
                Value::Float(v) => map.serialize_entry(key, v)?,
                Value::Vector(v) => map.serialize_entry(key, v)?,
                Value::Text(v) => map.serialize_entry(key, v)?,
            }
        }
        map.end()
    }
}

/// What the reports of an episode implement: write their fields into a record.
pub trait ToRecord {
    /// Appends this report's fields to `record`.
    fn write_record(&self, record: &mut Record);

    /// This report as a new record.
    fn to_record(&self) -> Record {
        let mut record = Record::default();
        self.write_record(&mut record);
        record
    }
}

/// A part a report may lack (the arm's, without an arm) writes no fields.
impl<T: ToRecord> ToRecord for Option<T> {
    fn write_record(&self, record: &mut Record) {
        if let Some(part) = self {
            part.write_record(record);
        }
    }
}

/// `impl serde::Serialize` for report types through their [`ToRecord`]: the JSON of a report is
/// its record, so it cannot drift from what Python sees.
macro_rules! serialize_as_record {
    ($($t:ty),*) => {
        $(impl serde::Serialize for $t {
            fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
                crate::record::ToRecord::to_record(self).serialize(s)
            }
        })*
    };
}
pub(crate) use serialize_as_record;
