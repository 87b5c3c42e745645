//! `frta.SimConfig`'s validation: keyword arguments named as the fields of
//! [`frta_sim::SimConfig`]'s JSON form, laid over the defaults, checked by the crate itself.

use frta_sim::SimConfig;
use pyo3::prelude::*;
use serde_json::{Map, Value};

use crate::errors;

/// The JSON object of the default configuration.
fn defaults() -> Map<String, Value> {
    match serde_json::to_value(SimConfig::default()) {
        Ok(Value::Object(m)) => m,
        _ => Map::new(),
    }
}

/// The configuration that `fields` (a JSON object) lays over the defaults, or a
/// `frta.ConfigError` naming the first field at fault.
pub(crate) fn parse(py: Python<'_>, fields: &str) -> PyResult<SimConfig> {
    let given: Map<String, Value> = serde_json::from_str(fields).map_err(|e| {
        errors::config(
            py,
            "config",
            format!("the settings are not a JSON object: {e}"),
        )
    })?;
    let base = defaults();
    let mut merged = base.clone();
    for (k, v) in &given {
        if !base.contains_key(k) {
            let known: Vec<&str> = base.keys().map(String::as_str).collect();
            return Err(errors::config(
                py,
                k,
                format!(
                    "unknown SimConfig field '{k}' (the fields: {})",
                    known.join(", ")
                ),
            ));
        }
        // Each field alone over the defaults first, so that the error names it.
        let mut one = base.clone();
        one.insert(k.clone(), v.clone());
        if let Err(e) = serde_json::from_value::<SimConfig>(Value::Object(one)) {
            return Err(errors::config(py, k, format!("SimConfig field '{k}': {e}")));
        }
        merged.insert(k.clone(), v.clone());
    }
    let config: SimConfig = serde_json::from_value(Value::Object(merged))
        .map_err(|e| errors::config(py, "config", format!("SimConfig: {e}")))?;
    config.validate().map_err(|e| errors::sim(py, &e))?;
    Ok(config)
}

/// Validates `fields` (JSON) and returns the whole configuration as JSON, every field given.
#[pyfunction]
fn sim_config(py: Python<'_>, fields: &str) -> PyResult<String> {
    let config = parse(py, fields)?;
    serde_json::to_string(&config).map_err(|e| errors::config(py, "config", e.to_string()))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(sim_config, m)?)
}
