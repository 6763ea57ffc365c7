//! The seed 003 hydropneumatic twin-accumulator unit from the `[damper]` table of a
//! build sheet, without Python: a port of `crates/damperlab-py/src/hydropneumatic.rs`
//! (the PyO3 constructor) and `python/damperlab/sheet/hydropneumatic.py` (the keys
//! and defaults) to TOML tables. Unknown keys are refused, as by the Python loader.
//!
//! Errors name the sheet key path below `damper.` (e.g. `damper_1.pressure_drop_closed[5]`);
//! the value rules are the core's.
//!
//! The FMU's inputs are the model's control channels: `valve_3` (value reference 4),
//! `bypass_1` (10) and `bypass_2` (11), whose start values are the sheet's
//! `bypass_1`/`bypass_2` settings.

use damperlab_core::models::{DamperCurve, Hydropneumatic, HydropneumaticParams, ResponseParabola};
use damperlab_core::DamperModel;
use toml::{Table, Value};

type R<T> = Result<T, String>;

/// Keys of the `[damper]` table (besides `name`, `model`, `description`).
const KEYS: [&str; 13] = [
    "piston_area",
    "static_pressure",
    "ambient_temperature",
    "atmospheric_pressure",
    "bypass_1",
    "bypass_2",
    "accumulator_1",
    "accumulator_2",
    "damper_1",
    "damper_2",
    "valve_3",
    "valve_response",
    "oil",
];

fn only_keys(t: &Table, path: &str, known: &[&str]) -> R<()> {
    for k in t.keys() {
        if !known.contains(&k.as_str()) {
            let at = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            return Err(format!(
                "{at}: is not a known key (known here: {})",
                known.join(", ")
            ));
        }
    }
    Ok(())
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

fn as_number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(f) => Some(*f),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn num(t: &Table, key: &str, path: &str) -> R<f64> {
    match t.get(key) {
        None => Err(format!("{}: is required", join(path, key))),
        Some(v) => as_number(v).ok_or_else(|| format!("{}: {v} must be a number", join(path, key))),
    }
}

fn num_or(t: &Table, key: &str, path: &str, default: f64) -> R<f64> {
    if t.contains_key(key) {
        num(t, key, path)
    } else {
        Ok(default)
    }
}

fn list(t: &Table, key: &str, path: &str) -> R<Vec<f64>> {
    let at = join(path, key);
    match t.get(key) {
        None => Err(format!("{at}: is required")),
        Some(Value::Array(a)) => a
            .iter()
            .enumerate()
            .map(|(i, v)| as_number(v).ok_or_else(|| format!("{at}[{i}]: {v} must be a number")))
            .collect(),
        Some(v) => Err(format!("{at}: {v} must be a list of numbers")),
    }
}

fn table<'a>(t: &'a Table, key: &str) -> R<Option<&'a Table>> {
    match t.get(key) {
        None => Ok(None),
        Some(Value::Table(x)) => Ok(Some(x)),
        Some(v) => Err(format!("{key}: {v} must be a table")),
    }
}

fn required<'a>(t: &'a Table, key: &str) -> R<&'a Table> {
    table(t, key)?.ok_or_else(|| format!("{key}: is required"))
}

/// `bypass_i` = "open" (default) or "closed".
fn bypass(t: &Table, key: &str) -> R<bool> {
    match t.get(key) {
        None => Ok(true),
        Some(Value::String(s)) if s == "open" => Ok(true),
        Some(Value::String(s)) if s == "closed" => Ok(false),
        Some(v) => Err(format!("{key}: {v} must be one of open, closed")),
    }
}

/// `(gas_volume, thermal_time_constant, oil_volume)` of `[damper.accumulator_i]`.
fn accumulator(t: &Table, key: &str) -> R<(f64, f64, f64)> {
    let a = required(t, key)?;
    only_keys(
        a,
        key,
        &["gas_volume", "thermal_time_constant", "oil_volume"],
    )?;
    Ok((
        num(a, "gas_volume", key)?,
        num(a, "thermal_time_constant", key)?,
        num_or(a, "oil_volume", key, 0.0)?,
    ))
}

/// The bypass-closed and bypass-open curves of `[damper.{key}]`.
fn curves(d: &Table, key: &str) -> R<(DamperCurve, DamperCurve)> {
    let t = required(d, key)?;
    only_keys(
        t,
        key,
        &["flow", "pressure_drop_closed", "pressure_drop_open"],
    )?;
    let flow = list(t, "flow", key)?;
    let flow_path = format!("{key}.flow");
    let closed = DamperCurve::new(
        &flow_path,
        &format!("{key}.pressure_drop_closed"),
        flow.clone(),
        list(t, "pressure_drop_closed", key)?,
    )
    .map_err(|e| e.to_string())?;
    let open = DamperCurve::new(
        &flow_path,
        &format!("{key}.pressure_drop_open"),
        flow,
        list(t, "pressure_drop_open", key)?,
    )
    .map_err(|e| e.to_string())?;
    Ok((closed, open))
}

/// The validated parameters of a `[damper]` table of model `hydropneumatic`.
pub fn params(d: &Table) -> R<HydropneumaticParams> {
    let known: Vec<&str> = ["name", "model", "description"]
        .into_iter()
        .chain(KEYS)
        .collect();
    only_keys(d, "", &known)?;
    let a1 = accumulator(d, "accumulator_1")?;
    let a2 = accumulator(d, "accumulator_2")?;
    let (c1, o1) = curves(d, "damper_1")?;
    let (c2, o2) = if d.contains_key("damper_2") {
        curves(d, "damper_2")?
    } else {
        (c1.clone(), o1.clone())
    };
    let v3 = required(d, "valve_3")?;
    only_keys(v3, "valve_3", &["loss_factor"])?;
    let resp = required(d, "valve_response")?;
    only_keys(resp, "valve_response", &["pressure_drop", "response_time"])?;
    let response = ResponseParabola::fit(
        &list(resp, "pressure_drop", "valve_response")?,
        &list(resp, "response_time", "valve_response")?,
    )
    .map_err(|e| e.to_string())?;
    let empty = Table::new();
    let oil = table(d, "oil")?.unwrap_or(&empty);
    only_keys(oil, "oil", &["bulk_modulus", "vapour_pressure"])?;
    let p = HydropneumaticParams {
        piston_area: num(d, "piston_area", "")?,
        static_pressure: num(d, "static_pressure", "")?,
        gas_volume: [a1.0, a2.0],
        ambient_temperature: num_or(d, "ambient_temperature", "", 293.15)?,
        thermal_time_constant: [a1.1, a2.1],
        bulk_modulus: num_or(oil, "bulk_modulus", "oil", 1.5e9)?,
        oil_volume: [a1.2, a2.2],
        damper_closed: [c1, c2],
        damper_open: [o1, o2],
        bypass_open: [bypass(d, "bypass_1")?, bypass(d, "bypass_2")?],
        valve_3_loss: num(v3, "loss_factor", "valve_3")?,
        response,
        vapour_pressure: num_or(oil, "vapour_pressure", "oil", 1e3)?,
        atmospheric_pressure: num_or(d, "atmospheric_pressure", "", 101_325.0)?,
    };
    p.validate().map_err(|e| e.to_string())
}

/// The model of a `[damper]` table of model `hydropneumatic`; errors name the key
/// path below `damper.`.
pub fn build(damper: &Table) -> R<Box<dyn DamperModel>> {
    let m = Hydropneumatic::new(params(damper)?).map_err(|e| e.to_string())?;
    Ok(Box::new(m))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHEET: &str =
        include_str!("../../../examples/dampers/physical/hydropneumatic_seed003.toml");

    fn damper(text: &str) -> Table {
        let doc: Table = text.parse().unwrap();
        doc["damper"].as_table().unwrap().clone()
    }

    #[test]
    fn builds_the_example_with_its_channels() {
        let m = build(&damper(SHEET)).unwrap();
        assert_eq!(m.kind(), "hydropneumatic");
        let ch = m.control_channels();
        let names: Vec<&str> = ch.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["valve_3", "bypass_1", "bypass_2"]);
        assert_eq!((ch[1].default, ch[2].default), (1.0, 1.0));
        let closed = SHEET.replace("bypass_2 = \"open\"", "bypass_2 = \"closed\"");
        let m = build(&damper(&closed)).unwrap();
        assert_eq!(m.control_channels()[2].default, 0.0);
    }

    #[test]
    fn bad_values_and_keys_are_named() {
        let bad = SHEET.replace("1.4e6, 3.0e6, 5.0e6]", "1.4e6, 1.0e6, 5.0e6]");
        let e = build(&damper(&bad)).err().unwrap();
        assert!(e.starts_with("damper_1.pressure_drop_closed[5]"), "{e}");
        let bad = SHEET.replace("bypass_1 = \"open\"", "bypass_1 = \"half\"");
        let e = build(&damper(&bad)).err().unwrap();
        assert!(e.starts_with("bypass_1:"), "{e}");
        let bad = SHEET.replace("[damper.oil]", "[damper.oil]\nboiling = 1.0");
        let e = build(&damper(&bad)).err().unwrap();
        assert!(e.starts_with("oil.boiling: is not a known key"), "{e}");
    }
}
