//! Configuration overrides from Python: nested dicts or TOML strings, merged as TOML tables.
//!
//! An environment is built from a list of *layers*, each a (partial) configuration: a mapping
//! (`{"noise": {"model": "none"}}`) or a TOML document (`"[noise]\nmodel = 'none'"`). Later layers
//! override earlier ones key by key, tables merge recursively (over the complete configuration
//! of the chosen preset, so that a partial table keeps the preset's values of the fields it leaves
//! out), and the merged table is handed as
//! TOML to the environment's own `from_toml_str`, so that unknown fields, wrong types and ranges are
//! checked by the environment, in one place, with its messages.

use bottlegym_env::Preset;
use bottlegym_env::options::{Keywords, Spelling};
use bottlegym_env::preset::merge_tables;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyMapping, PyString, PyTuple};
use toml::{Table, Value};

use crate::conv::type_name;
use crate::errors::{config_error, raise};

/// Merges the configuration layers (`None`, mappings and TOML strings; later ones win) over
/// `base` (a preset's complete configuration) into one TOML document.
pub fn merge_layers(py: Python<'_>, base: &str, layers: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
    merge_routed_layers(py, base, layers, Ok)
}

/// [`merge_layers`], each layer passed through `route` first (an environment's
/// `BindableEnv::route_layer`).
pub fn merge_routed_layers(
    py: Python<'_>,
    base: &str,
    layers: Option<&Bound<'_, PyAny>>,
    route: fn(Table) -> Result<Table, bottlegym_env::EnvError>,
) -> PyResult<String> {
    let mut merged: Table = base.parse().map_err(|e| {
        raise(
            crate::errors::internal_error(py),
            format!("the preset's configuration is not valid TOML: {e}"),
        )
    })?;
    let Some(layers) = layers else {
        return Ok(base.to_owned());
    };
    let items: Vec<Bound<'_, PyAny>> = if layers.is_instance_of::<PyList>() || layers.is_instance_of::<PyTuple>() {
        layers.try_iter()?.collect::<PyResult<_>>()?
    } else {
        return Err(raise(
            config_error(py),
            format!(
                "configuration layers must be a list of dicts or TOML strings, got {}",
                type_name(layers)
            ),
        ));
    };
    for layer in &items {
        if layer.is_none() {
            continue;
        }
        let table = if let Ok(text) = layer.cast::<PyString>() {
            let text = utf8(text, "the configuration TOML")?;
            text.parse::<Table>()
                .map_err(|e| raise(config_error(py), format!("could not parse the configuration TOML: {e}")))?
        } else if let Ok(mapping) = layer.cast::<PyMapping>() {
            mapping_to_table(mapping, "")?
        } else {
            return Err(raise(
                config_error(py),
                format!("config must be a dict or a TOML string, got {}", type_name(layer)),
            ));
        };
        let table = route(table).map_err(|e| crate::errors::map_env_err(py, e))?;
        merge_tables(&mut merged, table);
    }
    toml::to_string(&merged).map_err(|e| {
        raise(
            config_error(py),
            format!("could not write the configuration as TOML: {e}"),
        )
    })
}

/// The preset named `name` (`"v0"`, `"paper"` or `"robot"`; `None`: the default, `"paper"`), or a
/// `ConfigError` that lists the names.
pub fn preset(py: Python<'_>, name: Option<&str>) -> PyResult<Preset> {
    name.map_or(Ok(Preset::default()), |n| {
        n.parse()
            .map_err(|e: bottlegym_env::EnvError| raise(config_error(py), e.to_string()))
    })
}

/// The text of `s`, or a `ConfigError` naming `what` when it is not valid Unicode (a lone
/// surrogate such as `"\ud800"` cannot be encoded as UTF-8).
pub fn utf8<'a>(s: &'a Bound<'_, PyString>, what: &str) -> PyResult<std::borrow::Cow<'a, str>> {
    s.to_cow().map_err(|e| {
        raise(
            config_error(s.py()),
            format!(
                "{what} is not valid text ({}): use plain Unicode without lone surrogates",
                e.value(s.py())
            ),
        )
    })
}

fn mapping_to_table(mapping: &Bound<'_, PyMapping>, path: &str) -> PyResult<Table> {
    let py = mapping.py();
    let mut table = Table::new();
    for item in mapping.items()?.iter() {
        let (key, value): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item.extract()?;
        let key = key.cast::<PyString>().map_err(|_| {
            raise(
                config_error(py),
                format!(
                    "config keys must be strings, got {} {} at {}",
                    type_name(&key),
                    key.repr().map(|r| r.to_string()).unwrap_or_default(),
                    if path.is_empty() { "the top level" } else { path }
                ),
            )
        })?;
        let key = utf8(
            key,
            &format!(
                "a config key at {}",
                if path.is_empty() { "the top level" } else { path }
            ),
        )?
        .into_owned();
        let child = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        table.insert(key, to_value(&value, &child)?);
    }
    Ok(table)
}

fn to_value(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<Value> {
    let py = obj.py();
    let unsupported = || {
        raise(
            config_error(py),
            format!(
                "config field {path}: a value of type {} is not a configuration value (use a \
                 bool, int, float, str, list or dict; leave a field out to keep its default)",
                type_name(obj)
            ),
        )
    };
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        let v: i64 = obj.extract().map_err(|_| {
            raise(
                config_error(py),
                format!("config field {path}: integer {obj} does not fit in 64 bits"),
            )
        })?;
        return Ok(Value::Integer(v));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(Value::Float(obj.extract()?));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(utf8(s, &format!("config field {path}"))?.into_owned()));
    }
    if let Ok(mapping) = obj.cast::<PyMapping>() {
        return Ok(Value::Table(mapping_to_table(mapping, path)?));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut values = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            values.push(to_value(&item?, &format!("{path}[{i}]"))?);
        }
        return Ok(Value::Array(values));
    }
    if obj.is_none() {
        return Err(unsupported());
    }
    // numpy scalars: numpy.bool_, integers (via __index__) and floats (via __float__).
    if let Ok(v) = obj.extract::<bool>() {
        return Ok(Value::Boolean(v));
    }
    if obj.hasattr("__index__")?
        && let Ok(v) = obj.extract::<i64>()
    {
        return Ok(Value::Integer(v));
    }
    if obj.hasattr("__float__")?
        && let Ok(v) = obj.extract::<f64>()
    {
        return Ok(Value::Float(v));
    }
    Err(unsupported())
}

/// The configuration layer of the keywords `noise_model`, the fixed errors (`{frame: [x, y, z,
/// rx, ry, rz]}`, m and degrees) and `robot`, as TOML: `bottlegym_env::options::Keywords`, which
/// holds the rules (a fixed error needs `noise_model='fixed'`, its ranges) and their messages.
#[pyfunction]
#[pyo3(signature = (noise_model = None, frame_errors = None, robot = None))]
pub fn keyword_layer(
    py: Python<'_>,
    noise_model: Option<Bound<'_, PyString>>,
    frame_errors: Option<Vec<(String, [f64; 6])>>,
    robot: Option<Bound<'_, PyString>>,
) -> PyResult<String> {
    let mut keywords = Keywords::new()
        .noise_model(named(py, "noise_model", noise_model)?)
        .robot(named(py, "robot", robot)?);
    for (frame, error) in frame_errors.unwrap_or_default() {
        keywords = keywords.fixed_error(&frame, Some(error));
    }
    let layer = keywords
        .layer(Spelling::Python)
        .map_err(|e| crate::errors::map_env_err(py, e))?;
    toml::to_string(&layer).map_err(|e| raise(crate::errors::internal_error(py), e.to_string()))
}

/// The enum variant of keyword `keyword`'s value, if given ([`variant`]).
fn named<T: serde::de::DeserializeOwned>(
    py: Python<'_>,
    keyword: &str,
    name: Option<Bound<'_, PyString>>,
) -> PyResult<Option<T>> {
    name.map(|n| variant(py, keyword, &utf8(&n, keyword)?)).transpose()
}

/// The enum variant `name` of the configuration's spelling (serde's: `'paper'`, `'ur5'`), or a
/// `ConfigError` naming `keyword` and listing the accepted names.
fn variant<T: serde::de::DeserializeOwned>(py: Python<'_>, keyword: &str, name: &str) -> PyResult<T> {
    T::deserialize(Value::from(name))
        .map_err(|e| raise(config_error(py), format!("{keyword}: {}", e.to_string().trim_end())))
}
