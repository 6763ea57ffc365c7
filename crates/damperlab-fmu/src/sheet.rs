//! Reads a damper build sheet (TOML, `schema = 1`, see `docs/build-sheets.md`)
//! without Python, so an FMU can build its model from `resources/damper.toml`.
//!
//! It mirrors the Python sheet modules `python/damperlab/sheet/{linear,lookup,
//! quadrant,semi_active_linear}.py`: the same keys, the same defaults, unknown
//! keys refused; `twin_tube` is read by [`crate::sheet_twin_tube`], `hydropneumatic` by
//! [`crate::sheet_hydropneumatic`], `adjustable` by [`crate::sheet_adjustable`],
//! `bouc_wen` by [`crate::sheet_bouc_wen`] and `monotube` by [`crate::sheet_monotube`]. The value rules themselves are the core's (`ParamError`), so a
//! sheet the Python loader refuses is refused here with the same key path.

use damperlab_core::components::coulomb_friction::CoulombFriction;
use damperlab_core::components::gas_spring::GasSpring;
use damperlab_core::models::{
    LinearDamper, LinearParams, LookupDamper, LookupParams, QuadrantDamper, QuadrantGroup,
    QuadrantParams, SemiActiveLinear, SemiActiveLinearParams,
};
use damperlab_core::param::format_value;
use damperlab_core::table::{Extrapolation, Interpolation};
use damperlab_core::{DamperModel, ParamError};
use toml::{Table, Value};

/// Atmospheric pressure default of `[damper.gas]`, Pa.
const P_ATM: f64 = 101_325.0;
/// Smoothing velocity default of `[damper.friction]`, m/s.
const V_SMOOTH: f64 = 1e-5;

/// The model kinds this reader builds.
pub const KINDS: [&str; 9] = [
    "adjustable",
    "bouc_wen",
    "hydropneumatic",
    "linear",
    "lookup",
    "monotube",
    "quadrant",
    "semi_active_linear",
    "twin_tube",
];

/// A model built from a sheet, with the sheet's damper name.
pub struct SheetModel {
    /// `damper.name`.
    pub name: String,
    /// The core model.
    pub model: Box<dyn DamperModel>,
    /// `damper.oil.temperature`, K, for the kinds of [`OIL_TEMPERATURE_KINDS`]
    /// (`None` for the others).
    pub oil_temperature: Option<f64>,
}

/// The model kinds whose sheet gives the oil temperature `damper.oil.temperature`
/// (K), which the FMU exposes as a fixed parameter.
pub const OIL_TEMPERATURE_KINDS: [&str; 2] = ["twin_tube", "monotube"];

/// Builds the sheet with `damper.oil.temperature` set to `t` (K); errors name
/// the key path, as [`build_from_text`]'s.
pub fn build_with_oil_temperature(text: &str, t: f64) -> Result<SheetModel, String> {
    let mut doc: Table = text
        .parse()
        .map_err(|e: toml::de::Error| format!("build sheet is not valid TOML: {e}"))?;
    let oil = doc
        .get_mut("damper")
        .and_then(Value::as_table_mut)
        .and_then(|d| d.get_mut("oil"))
        .and_then(Value::as_table_mut)
        .ok_or("damper.oil: is required for an oil temperature")?;
    oil.insert("temperature".to_string(), Value::Float(t));
    build_from_text(&doc.to_string())
}

/// Parses the sheet text and builds its model. Errors name the key path
/// (`damper.rebound.c: ...`).
pub fn build_from_text(text: &str) -> Result<SheetModel, String> {
    let doc: Table = text
        .parse()
        .map_err(|e: toml::de::Error| format!("build sheet is not valid TOML: {e}"))?;
    only_keys(&doc, "", &["schema", "damper", "meta"])?;
    match doc.get("schema") {
        Some(Value::Integer(1)) => {}
        Some(v) => {
            return Err(format!(
                "schema: {v} is not a version this release reads (1)"
            ))
        }
        None => return Err("schema: is required (build-sheet format version, 1)".to_string()),
    }
    let damper = table(&doc, "damper", "")?.ok_or("damper: is required (the damper)")?;
    let name = text_of(damper, "name", "damper.")?.ok_or("damper.name: is required")?;
    let kind = text_of(damper, "model", "damper.")?.ok_or("damper.model: is required")?;
    let p = "damper.";
    let common = ["name", "model", "description"];
    let model: Box<dyn DamperModel> = match kind.as_str() {
        "linear" => {
            only_keys(
                damper,
                p,
                &[
                    &common[..],
                    &["c", "rebound", "compression", "gas", "friction", "series"],
                ]
                .concat(),
            )?;
            linear(damper)?
        }
        "lookup" => {
            only_keys(
                damper,
                p,
                &[
                    &common[..],
                    &["interpolation", "extrapolation", "rebound", "compression"],
                ]
                .concat(),
            )?;
            lookup(damper)?
        }
        "quadrant" => {
            only_keys(
                damper,
                p,
                &[&common[..], &["q1", "q2", "q3", "q4"]].concat(),
            )?;
            quadrant(damper)?
        }
        "semi_active_linear" => {
            let keys = [
                "c_min",
                "c_max",
                "current_max",
                "dead_time",
                "time_constant",
            ];
            only_keys(damper, p, &[&common[..], &keys[..]].concat())?;
            let v = |k: &str| number(damper, k, p)?.ok_or(format!("damper.{k}: is required"));
            let params = SemiActiveLinearParams::new(
                v("c_min")?,
                v("c_max")?,
                v("current_max")?,
                v("dead_time")?,
                v("time_constant")?,
            )
            .map_err(|e| format!("damper.{e}"))?;
            Box::new(SemiActiveLinear::new(params))
        }
        "twin_tube" => crate::sheet_twin_tube::build(damper).map_err(|e| format!("damper.{e}"))?,
        "hydropneumatic" => {
            crate::sheet_hydropneumatic::build(damper).map_err(|e| format!("damper.{e}"))?
        }
        "adjustable" => crate::sheet_adjustable::build(damper)?,
        "bouc_wen" => crate::sheet_bouc_wen::build(damper)?,
        "monotube" => crate::sheet_monotube::build(damper)?,
        other => {
            return Err(format!(
                "damper.model: '{other}' is not a model this FMU library builds (known: {})",
                KINDS.join(", ")
            ))
        }
    };
    // Read (and checked) by the model's reader: here only kept.
    let oil_temperature = if OIL_TEMPERATURE_KINDS.contains(&kind.as_str()) {
        damper
            .get("oil")
            .and_then(Value::as_table)
            .and_then(|oil| oil.get("temperature"))
            .and_then(|t| t.as_float().or(t.as_integer().map(|i| i as f64)))
    } else {
        None
    };
    Ok(SheetModel {
        name,
        model,
        oil_temperature,
    })
}

/// Keys every `[damper]` table may have besides its model's.
pub(crate) const COMMON: [&str; 3] = ["name", "model", "description"];

/// A bound of a number field, as in the Python schema
/// (`damperlab.sheet.schema.Number(gt=, ge=, le=, lt=)`).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Bound {
    /// `> x`.
    Gt(f64),
    /// `>= x`.
    Ge(f64),
    /// `<= x`.
    Le(f64),
    /// `< x`.
    Lt(f64),
}

/// The number `key` of `t` (`None` when absent), checked finite and within
/// `bounds` with the Python schema's messages (`damper.k0: -1 N/m must be >= 0`).
pub(crate) fn bounded(
    t: &Table,
    key: &str,
    prefix: &str,
    unit: &str,
    bounds: &[Bound],
) -> Result<Option<f64>, String> {
    let Some(v) = number(t, key, prefix)? else {
        return Ok(None);
    };
    let path = format!("{prefix}{key}");
    if !v.is_finite() {
        return Err(ParamError::new(path, v, unit, "must be a finite number").to_string());
    }
    for b in bounds {
        let (ok, op, x) = match *b {
            Bound::Gt(x) => (v > x, ">", x),
            Bound::Ge(x) => (v >= x, ">=", x),
            Bound::Le(x) => (v <= x, "<=", x),
            Bound::Lt(x) => (v < x, "<", x),
        };
        if !ok {
            let rule = format!("must be {op} {}", format_value(x));
            return Err(ParamError::new(path, v, unit, &rule).to_string());
        }
    }
    Ok(Some(v))
}

/// [`bounded`] for a key without a default: absent is an error.
pub(crate) fn required(
    t: &Table,
    key: &str,
    prefix: &str,
    unit: &str,
    bounds: &[Bound],
) -> Result<f64, String> {
    bounded(t, key, prefix, unit, bounds)?.ok_or_else(|| {
        if unit.is_empty() {
            format!("{prefix}{key}: is required")
        } else {
            format!("{prefix}{key}: is required ({unit})")
        }
    })
}

/// The text `key` of `t`, one of `choices`, `default` when absent.
pub(crate) fn choice(
    t: &Table,
    key: &str,
    prefix: &str,
    default: &str,
    choices: &[&str],
) -> Result<String, String> {
    let s = text_of(t, key, prefix)?.unwrap_or_else(|| default.to_string());
    if choices.contains(&s.as_str()) {
        Ok(s)
    } else {
        let known: Vec<String> = choices.iter().map(|c| format!("'{c}'")).collect();
        Err(format!(
            "{prefix}{key}: '{s}' must be one of {}",
            known.join(", ")
        ))
    }
}

pub(crate) fn only_keys(t: &Table, prefix: &str, known: &[&str]) -> Result<(), String> {
    for k in t.keys() {
        if !known.contains(&k.as_str()) {
            return Err(format!(
                "{prefix}{k}: is not a known key (known here: {})",
                known.join(", ")
            ));
        }
    }
    Ok(())
}

pub(crate) fn table<'a>(
    t: &'a Table,
    key: &str,
    prefix: &str,
) -> Result<Option<&'a Table>, String> {
    match t.get(key) {
        None => Ok(None),
        Some(Value::Table(x)) => Ok(Some(x)),
        Some(v) => Err(format!("{prefix}{key}: {v} must be a table")),
    }
}

pub(crate) fn text_of(t: &Table, key: &str, prefix: &str) -> Result<Option<String>, String> {
    match t.get(key) {
        None => Ok(None),
        Some(Value::String(s)) => Ok(Some(s.clone())),
        Some(v) => Err(format!("{prefix}{key}: {v} must be text")),
    }
}

pub(crate) fn as_number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(f) => Some(*f),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

pub(crate) fn number(t: &Table, key: &str, prefix: &str) -> Result<Option<f64>, String> {
    match t.get(key) {
        None => Ok(None),
        Some(v) => as_number(v)
            .map(Some)
            .ok_or_else(|| format!("{prefix}{key}: {v} must be a number")),
    }
}

pub(crate) fn numbers(t: &Table, key: &str, prefix: &str) -> Result<Vec<f64>, String> {
    match t.get(key) {
        None => Err(format!("{prefix}{key}: is required")),
        Some(Value::Array(a)) => a
            .iter()
            .enumerate()
            .map(|(i, v)| {
                as_number(v).ok_or_else(|| format!("{prefix}{key}[{i}]: {v} must be a number"))
            })
            .collect(),
        Some(v) => Err(format!("{prefix}{key}: {v} must be a list of numbers")),
    }
}

fn linear(d: &Table) -> Result<Box<dyn DamperModel>, String> {
    let p = "damper.";
    let c = number(d, "c", p)?;
    let mut coeff = [0.0; 2];
    for (slot, dir) in coeff.iter_mut().zip(["rebound", "compression"]) {
        let own = match table(d, dir, p)? {
            Some(t) => {
                let pre = format!("damper.{dir}.");
                only_keys(t, &pre, &["c"])?;
                number(t, "c", &pre)?
            }
            None => None,
        };
        *slot = own.or(c).ok_or(format!(
            "damper.{dir}.c: is required (N*s/m) unless damper.c gives both directions"
        ))?;
    }
    let params = LinearParams::new(coeff[0], coeff[1]).map_err(|e| format!("damper.{e}"))?;
    let mut m = LinearDamper::new(params);
    if let Some(g) = table(d, "gas", p)? {
        let pre = "damper.gas.";
        only_keys(
            g,
            pre,
            &[
                "pressure",
                "volume",
                "rod_diameter",
                "polytropic_index",
                "atmospheric_pressure",
            ],
        )?;
        let req = |k: &str| number(g, k, pre)?.ok_or(format!("{pre}{k}: is required"));
        let gas = GasSpring::new(
            req("pressure")?,
            req("volume")?,
            req("rod_diameter")?,
            number(g, "polytropic_index", pre)?.unwrap_or(1.0),
            number(g, "atmospheric_pressure", pre)?.unwrap_or(P_ATM),
        )
        .map_err(|e| format!("damper.{e}"))?;
        m = m.with_gas(gas);
    }
    if let Some(f) = table(d, "friction", p)? {
        let pre = "damper.friction.";
        only_keys(f, pre, &["coulomb", "smoothing_velocity"])?;
        let fr = CoulombFriction::new(
            number(f, "coulomb", pre)?.ok_or(format!("{pre}coulomb: is required"))?,
            number(f, "smoothing_velocity", pre)?.unwrap_or(V_SMOOTH),
        )
        .map_err(|e| format!("damper.{e}"))?;
        m = m.with_friction(fr);
    }
    if let Some(s) = table(d, "series", p)? {
        let pre = "damper.series.";
        only_keys(s, pre, &["stiffness"])?;
        let k = number(s, "stiffness", pre)?.ok_or(format!("{pre}stiffness: is required"))?;
        m = m
            .with_series_stiffness(k)
            .map_err(|e| format!("damper.{e}"))?;
    }
    Ok(Box::new(m))
}

fn lookup(d: &Table) -> Result<Box<dyn DamperModel>, String> {
    let p = "damper.";
    let interpolation = match text_of(d, "interpolation", p)?.as_deref() {
        None | Some("monotone_cubic") => Interpolation::MonotoneCubic,
        Some("linear") => Interpolation::Linear,
        Some(o) => {
            return Err(format!(
                "damper.interpolation: '{o}' is not one of monotone_cubic, linear"
            ))
        }
    };
    let extrapolation = match text_of(d, "extrapolation", p)?.as_deref() {
        None | Some("linear") => Extrapolation::Linear,
        Some("constant") => Extrapolation::Constant,
        Some(o) => {
            return Err(format!(
                "damper.extrapolation: '{o}' is not one of linear, constant"
            ))
        }
    };
    let mut dirs = Vec::with_capacity(2);
    for dir in ["rebound", "compression"] {
        let t = table(d, dir, p)?.ok_or(format!("damper.{dir}: is required"))?;
        let pre = format!("damper.{dir}.");
        only_keys(t, &pre, &["velocity", "force"])?;
        dirs.push((numbers(t, "velocity", &pre)?, numbers(t, "force", &pre)?));
    }
    let params = LookupParams::new(
        &dirs[0].0,
        &dirs[0].1,
        &dirs[1].0,
        &dirs[1].1,
        interpolation,
        extrapolation,
    )
    .map_err(|e| format!("damper.{e}"))?;
    Ok(Box::new(
        LookupDamper::new(params).map_err(|e| format!("damper.{e}"))?,
    ))
}

fn quadrant(d: &Table) -> Result<Box<dyn DamperModel>, String> {
    let mut groups = [QuadrantGroup {
        c1: 0.0,
        c2: 0.0,
        c3: 0.0,
        c4: 1.0,
    }; 4];
    for (g, key) in groups.iter_mut().zip(["q1", "q2", "q3", "q4"]) {
        let t = table(d, key, "damper.")?.ok_or(format!("damper.{key}: is required"))?;
        let pre = format!("damper.{key}.");
        only_keys(t, &pre, &["c1", "c2", "c3", "c4"])?;
        let req = |k: &str| number(t, k, &pre)?.ok_or(format!("{pre}{k}: is required"));
        *g = QuadrantGroup {
            c1: req("c1")?,
            c2: req("c2")?,
            c3: req("c3")?,
            c4: req("c4")?,
        };
    }
    let params = QuadrantParams::new(groups).map_err(|e| format!("damper.{e}"))?;
    Ok(Box::new(QuadrantDamper::new(params)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builds_linear_and_names_bad_keys() {
        let ok = "schema = 1\n[damper]\nname = 'a'\nmodel = 'linear'\nc = 1500.0\n\
                  [damper.rebound]\nc = 2500\n";
        let m = build_from_text(ok).unwrap();
        assert_eq!(m.model.kind(), "linear");
        let bad = "schema = 1\n[damper]\nname = 'a'\nmodel = 'linear'\nc = -1.0\n";
        let e = build_from_text(bad).err().unwrap();
        assert!(e.starts_with("damper.rebound.c: -1"), "{e}");
        let typo = "schema = 1\n[damper]\nname = 'a'\nmodel = 'linear'\nc_rebound = 1.0\n";
        let e = build_from_text(typo).err().unwrap();
        assert!(e.starts_with("damper.c_rebound: is not a known key"), "{e}");
    }

    #[test]
    fn builds_semi_active() {
        let s = "schema = 1\n[damper]\nname = 'a'\nmodel = 'semi_active_linear'\nc_min = 600.0\n\
                 c_max = 4500.0\ncurrent_max = 1.6\ndead_time = 0.006\ntime_constant = 0.01\n";
        let m = build_from_text(s).unwrap();
        assert!(m.model.uses_control());
        assert_eq!(m.model.n_states(), 1);
    }
}
