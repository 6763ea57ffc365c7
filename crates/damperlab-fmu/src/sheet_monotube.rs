//! The seed 004 monotube damper from the `[damper]` table of a build sheet,
//! without Python: the keys, defaults and rules of `python/damperlab/sheet/monotube.py`
//! (its `FIELDS`, and `check` with `damperlab.valve.valve_problems` for the two
//! shim valves) and the PyO3 constructor `monotube` of
//! `crates/damperlab-py/src/monotube.rs` (how the values become core parameters)
//! ported to TOML tables. Unknown keys are refused; errors name the key path
//! (`damper.rebound_valve.shims[2].thickness: ...`).
//!
//! Defaults, as in Python: `gas_chamber_diameter = piston_diameter`,
//! `gas_adiabatic_index = 1.4`, `atmospheric_pressure = 101325` Pa,
//! `piston_friction = 0`, `friction_smoothing_velocity = 5e-3` m/s, the oil's
//! [`OilParams::default`] values, `floating_piston.friction = 0`, no needle, no band
//! leakage, no bleed; per valve `shim_model = "force_method"`, `preload = 0`, the load
//! radius from `port_area` (seed 004 Eq. 15) unless `load_radius` is given, lift
//! table `max_pressure = 1e7` Pa with `points = 64`, beam `max_lift = 2e-3` m and
//! `thickness_rule = "cubic_sum"`.
//!
//! The model reads no control input: the FMU has `displacement` and `velocity`.

use crate::sheet::{bounded, choice, only_keys, required, table, Bound, COMMON};
use damperlab_core::components::annular_gap::AnnularGap;
use damperlab_core::components::oil::{BulkModulus, Oil, OilParams};
use damperlab_core::components::shim_stack_beam::{
    ShimDisc, ShimStack, ShimStackParams, StackThickness,
};
use damperlab_core::components::shim_stack_force::{
    load_radius_from_port_area, ForceMethodStack, ForceMethodStackParams, RigidBacking, ShimLayer,
};
use damperlab_core::models::monotube::{
    Monotube, MonotubeParams, MonotubeValve, Needle, ValveLift,
};
use damperlab_core::{DamperModel, ParamError};
use toml::{Table, Value};

type R<T> = Result<T, String>;

const GT0: &[Bound] = &[Bound::Gt(0.0)];
const GE0: &[Bound] = &[Bound::Ge(0.0)];
const CD: &[Bound] = &[Bound::Gt(0.0), Bound::Le(1.0)];

/// Keys of `[damper]` besides the common ones.
const KEYS: [&str; 18] = [
    "piston_diameter",
    "rod_diameter",
    "gas_chamber_diameter",
    "rebound_length",
    "compression_length",
    "gas_length",
    "gas_pressure",
    "gas_adiabatic_index",
    "atmospheric_pressure",
    "piston_friction",
    "friction_smoothing_velocity",
    "oil",
    "floating_piston",
    "needle",
    "band",
    "bleed",
    "rebound_valve",
    "compression_valve",
];

/// Keys of a valve: a valve sheet's `[valve]` plus the damper's own.
const VALVE_KEYS: [&str; 12] = [
    "clamp_radius",
    "load_radius",
    "port_area",
    "preload",
    "material",
    "shims",
    "backing",
    "table",
    "shim_model",
    "discharge_coefficient",
    "max_lift",
    "thickness_rule",
];

/// A core error of a component re-rooted below `damper.<prefix>.`.
fn at(prefix: &str, e: ParamError) -> String {
    format!("damper.{prefix}.{e}")
}

/// The number `key` or its default.
fn or(t: &Table, key: &str, prefix: &str, unit: &str, bounds: &[Bound], default: f64) -> R<f64> {
    Ok(bounded(t, key, prefix, unit, bounds)?.unwrap_or(default))
}

fn oil(damper: &Table) -> R<(Oil, f64)> {
    let d = table(damper, "oil", "damper.")?.ok_or("damper.oil: is required")?;
    let p = "damper.oil.";
    only_keys(
        d,
        p,
        &[
            "temperature",
            "density",
            "density_temperature",
            "thermal_expansion",
            "viscosity_40c",
            "viscosity_100c",
            "vogel_temperature",
            "bulk_modulus",
            "vapour_pressure",
        ],
    )?;
    let t = required(d, "temperature", p, "K", GT0)?;
    let def = OilParams::default();
    let bulk = match bounded(d, "bulk_modulus", p, "Pa", GT0)? {
        None => def.bulk_modulus,
        Some(b) => BulkModulus::constant(b).map_err(|e| {
            ParamError::other("damper.oil.bulk_modulus", e.value, "Pa", &e.rule).to_string()
        })?,
    };
    let params = OilParams {
        density: or(d, "density", p, "kg/m^3", GT0, def.density)?,
        density_temperature: or(
            d,
            "density_temperature",
            p,
            "K",
            GT0,
            def.density_temperature,
        )?,
        thermal_expansion: or(d, "thermal_expansion", p, "1/K", GE0, def.thermal_expansion)?,
        viscosity_40c: or(d, "viscosity_40c", p, "m^2/s", GT0, def.viscosity_40c)?,
        viscosity_100c: or(d, "viscosity_100c", p, "m^2/s", GT0, def.viscosity_100c)?,
        vogel_temperature: or(d, "vogel_temperature", p, "K", GE0, def.vogel_temperature)?,
        bulk_modulus: bulk,
        vapour_pressure: or(d, "vapour_pressure", p, "Pa", GE0, def.vapour_pressure)?,
    };
    let o = Oil::new(&params).map_err(|mut e| {
        e.path = e.path.replacen("oil.", "", 1);
        at("oil", e)
    })?;
    Ok((o, t))
}

/// `[[damper.<key>.shims]]`: at least one, each `outer_radius` and `thickness`.
fn shims(v: &Table, key: &str) -> R<Vec<ShimLayer>> {
    let path = format!("damper.{key}.shims");
    let list = match v.get("shims") {
        None => {
            return Err(format!(
                "{path}: is required (at least one [[shims]] entry)"
            ))
        }
        Some(Value::Array(a)) if !a.is_empty() => a,
        Some(_) => return Err(format!("{path}: must be a list of [[shims]] tables")),
    };
    let mut out = Vec::with_capacity(list.len());
    for (i, item) in list.iter().enumerate() {
        let sp = format!("{path}[{i}].");
        let Value::Table(s) = item else {
            return Err(format!("{path}[{i}]: {item} must be a table"));
        };
        only_keys(s, &sp, &["outer_radius", "thickness"])?;
        out.push(ShimLayer {
            outer_radius: required(s, "outer_radius", &sp, "m", GT0)?,
            thickness: required(s, "thickness", &sp, "m", GT0)?,
        });
    }
    Ok(out)
}

/// One shim valve of the main piston, `[damper.rebound_valve]` or
/// `[damper.compression_valve]`.
fn valve(damper: &Table, key: &str) -> R<MonotubeValve> {
    let v = table(damper, key, "damper.")?.ok_or(format!("damper.{key}: is required"))?;
    let p = format!("damper.{key}.");
    only_keys(v, &p, &VALVE_KEYS)?;
    let model = choice(
        v,
        "shim_model",
        &p,
        "force_method",
        &["force_method", "beam"],
    )?;
    let cd = required(v, "discharge_coefficient", &p, "", CD)?;
    let max_lift = bounded(v, "max_lift", &p, "m", GT0)?;
    let rule = choice(
        v,
        "thickness_rule",
        &p,
        "cubic_sum",
        &["cubic_sum", "summed"],
    )?;
    let port_area = required(v, "port_area", &p, "m^2", GT0)?;
    let b = required(v, "clamp_radius", &p, "m", GT0)?;
    let load_radius = bounded(v, "load_radius", &p, "m", GT0)?;
    let preload = or(v, "preload", &p, "m", GE0, 0.0)?;
    let mat = table(v, "material", &p)?.ok_or(format!("{p}material: is required"))?;
    let mp = format!("{p}material.");
    only_keys(mat, &mp, &["E", "nu"])?;
    let e = required(mat, "E", &mp, "Pa", GT0)?;
    let nu = required(mat, "nu", &mp, "", &[Bound::Gt(0.0), Bound::Lt(0.5)])?;
    let layers = shims(v, key)?;
    let backing = match table(v, "backing", &p)? {
        None => None,
        Some(bk) => {
            let bp = format!("{p}backing.");
            only_keys(bk, &bp, &["radius", "clearance"])?;
            Some(RigidBacking {
                radius: required(bk, "radius", &bp, "m", GT0)?,
                clearance: or(bk, "clearance", &bp, "m", GE0, 0.0)?,
            })
        }
    };
    let (dp_max, points) = match table(v, "table", &p)? {
        None => (1e7, 64.0),
        Some(t) => {
            let tp = format!("{p}table.");
            only_keys(t, &tp, &["max_pressure", "points"])?;
            let points = or(
                t,
                "points",
                &tp,
                "",
                &[Bound::Ge(2.0), Bound::Le(100000.0)],
                64.0,
            )?;
            if points.fract() != 0.0 {
                return Err(ParamError::new(
                    format!("{tp}points"),
                    points,
                    "",
                    "must be a whole number",
                )
                .to_string());
            }
            (or(t, "max_pressure", &tp, "Pa", GT0, 1e7)?, points)
        }
    };
    // The force-method stack: the valve's lift for "force_method"; for "beam" the
    // Python check builds it too (`damperlab.valve.build_stack`), so a stack it
    // refuses is refused here.
    let a1 = layers.first().map_or(0.0, |s| s.outer_radius);
    let r0 = match load_radius {
        Some(r) => r,
        None => load_radius_from_port_area(a1, port_area).map_err(|e| at(key, e))?,
    };
    let stack = ForceMethodStack::new(ForceMethodStackParams {
        clamp_radius: b,
        load_radius: r0,
        preload,
        youngs_modulus: e,
        poisson_ratio: nu,
        shims: layers.clone(),
        backing,
    })
    .map_err(|e| at(key, e))?;
    let lift = match model.as_str() {
        "force_method" => {
            let table = stack.lift_table(dp_max, points as usize).map_err(|mut e| {
                e.path = format!("table.{}", e.path.replace("table_", ""));
                at(key, e)
            })?;
            ValveLift::ForceMethod(table)
        }
        _ => {
            let rule = if rule == "summed" {
                StackThickness::Summed
            } else {
                StackThickness::CubicSum
            };
            let s = ShimStack::new(&ShimStackParams {
                discs: layers
                    .iter()
                    .map(|l| ShimDisc {
                        diameter: 2.0 * l.outer_radius,
                        thickness: l.thickness,
                    })
                    .collect(),
                clamp_diameter: 2.0 * b,
                youngs_modulus: e,
                discharge_coefficient: cd,
                max_lift: max_lift.unwrap_or(2e-3),
                preload_deflection: preload,
                thickness_rule: rule,
                beam_widths: None,
            })
            .map_err(|e| at(key, e))?;
            ValveLift::Beam(s)
        }
    };
    Ok(MonotubeValve {
        lift,
        port_area,
        discharge_coefficient: cd,
    })
}

/// The core path of a `Monotube::new` error mapped to the sheet's key path.
fn sheet_path(core: &str) -> String {
    let leaf = core.strip_prefix("monotube.").unwrap_or(core);
    match leaf {
        "oil_temperature" => "oil.temperature".to_string(),
        "bleed_area" => "bleed.area".to_string(),
        "bleed_discharge_coefficient" => "bleed.discharge_coefficient".to_string(),
        "floating_piston_mass" => "floating_piston.mass".to_string(),
        "floating_piston_friction" => "floating_piston.friction".to_string(),
        other => other.to_string(),
    }
}

/// The monotube model of a `[damper]` table. Errors carry the full key path.
pub fn build(damper: &Table) -> R<Box<dyn DamperModel>> {
    let d = damper;
    let p = "damper.";
    only_keys(d, p, &[&COMMON[..], &KEYS[..]].concat())?;
    let (oil, t) = oil(d)?;
    let piston_diameter = required(d, "piston_diameter", p, "m", GT0)?;
    let needle = match table(d, "needle", p)? {
        None => None,
        Some(n) => {
            let np = "damper.needle.";
            only_keys(
                n,
                np,
                &[
                    "diameter",
                    "clicks",
                    "max_clicks",
                    "cd_compression",
                    "cd_rebound",
                ],
            )?;
            Some(Needle {
                diameter: required(n, "diameter", np, "m", GT0)?,
                clicks: required(n, "clicks", np, "", GE0)?,
                max_clicks: required(n, "max_clicks", np, "", GT0)?,
                cd_compression: required(n, "cd_compression", np, "", CD)?,
                cd_rebound: required(n, "cd_rebound", np, "", CD)?,
            })
        }
    };
    let band_gap = match table(d, "band", p)? {
        None => None,
        Some(b) => {
            let bp = "damper.band.";
            only_keys(b, bp, &["gap", "length"])?;
            Some(
                AnnularGap::new(
                    required(b, "gap", bp, "m", GT0)?,
                    required(b, "length", bp, "m", GT0)?,
                    piston_diameter,
                    0.0,
                )
                .map_err(|mut e| {
                    e.path = e
                        .path
                        .replace("annular_gap.width", "gap")
                        .replace("annular_gap.", "");
                    at("band", e)
                })?,
            )
        }
    };
    let (bleed_area, bleed_cd) = match table(d, "bleed", p)? {
        None => (0.0, 0.7),
        Some(b) => {
            let bp = "damper.bleed.";
            only_keys(b, bp, &["area", "discharge_coefficient"])?;
            (
                required(b, "area", bp, "m^2", GE0)?,
                required(b, "discharge_coefficient", bp, "", CD)?,
            )
        }
    };
    let fp = table(d, "floating_piston", p)?.ok_or("damper.floating_piston: is required")?;
    let fpp = "damper.floating_piston.";
    only_keys(fp, fpp, &["mass", "friction"])?;
    let (fp_mass, fp_friction) = (
        required(fp, "mass", fpp, "kg", GT0)?,
        or(fp, "friction", fpp, "N", GE0, 0.0)?,
    );
    let params = MonotubeParams {
        piston_diameter,
        rod_diameter: required(d, "rod_diameter", p, "m", GT0)?,
        gas_chamber_diameter: or(d, "gas_chamber_diameter", p, "m", GT0, piston_diameter)?,
        rebound_length: required(d, "rebound_length", p, "m", GT0)?,
        compression_length: required(d, "compression_length", p, "m", GT0)?,
        gas_length: required(d, "gas_length", p, "m", GT0)?,
        gas_pressure: required(d, "gas_pressure", p, "Pa", GT0)?,
        gas_adiabatic_index: or(
            d,
            "gas_adiabatic_index",
            p,
            "",
            &[Bound::Ge(1.0), Bound::Le(1.67)],
            1.4,
        )?,
        atmospheric_pressure: or(d, "atmospheric_pressure", p, "Pa", GT0, 101_325.0)?,
        oil,
        oil_temperature: t,
        rebound_valve: valve(d, "rebound_valve")?,
        compression_valve: valve(d, "compression_valve")?,
        bleed_area,
        bleed_discharge_coefficient: bleed_cd,
        needle,
        band_gap,
        piston_friction: or(d, "piston_friction", p, "N", GE0, 0.0)?,
        floating_piston_mass: fp_mass,
        floating_piston_friction: fp_friction,
        friction_smoothing_velocity: or(d, "friction_smoothing_velocity", p, "m/s", GT0, 5e-3)?,
    };
    let m = Monotube::new(params).map_err(|mut e| {
        e.path = sheet_path(&e.path);
        format!("damper.{e}")
    })?;
    Ok(Box::new(m))
}

#[cfg(test)]
mod tests {
    use crate::sheet::build_from_text;

    const SHEET: &str = include_str!("../../../examples/dampers/seed004_damper1_closed.toml");

    #[test]
    fn builds_the_seed_004_examples() {
        for text in [
            SHEET,
            include_str!("../../../examples/dampers/seed004_damper1_open.toml"),
            include_str!("../../../examples/dampers/seed004_damper2_open.toml"),
        ] {
            let m = build_from_text(text).unwrap().model;
            assert_eq!(m.kind(), "monotube");
            assert_eq!(m.n_states(), 4);
            assert!(!m.uses_control());
        }
    }

    #[test]
    fn the_beam_shim_model_builds_too() {
        let beam = SHEET.replace("shim_model = \"force_method\"", "shim_model = \"beam\"");
        assert_ne!(beam, SHEET);
        let m = build_from_text(&beam).unwrap().model;
        assert_eq!(m.kind(), "monotube");
        let bad = SHEET.replace("shim_model = \"force_method\"", "shim_model = \"plate\"");
        let e = build_from_text(&bad).err().unwrap();
        assert!(
            e.starts_with("damper.rebound_valve.shim_model: 'plate' must be one of"),
            "{e}"
        );
    }

    #[test]
    fn bad_keys_are_refused_with_their_path() {
        let typo = SHEET.replace("[damper.band]\ngap", "[damper.band]\nwidth");
        let e = build_from_text(&typo).err().unwrap();
        assert!(
            e.starts_with("damper.band.width: is not a known key"),
            "{e}"
        );
        // The third shim of the compression valve.
        let mut n = 0;
        let bad: String = SHEET
            .split_inclusive('\n')
            .map(|l| {
                if l.starts_with("[[damper.compression_valve.shims]]") {
                    n += 1;
                }
                if n == 3 && l.starts_with("thickness") {
                    n += 1;
                    "thickness = -0.0003\n".to_string()
                } else {
                    l.to_string()
                }
            })
            .collect();
        let e = build_from_text(&bad).err().unwrap();
        assert_eq!(
            e,
            "damper.compression_valve.shims[2].thickness: -0.0003 m must be > 0"
        );
        let e = build_from_text(&SHEET.replace("nu = 0.28", "nu = 0.6"))
            .err()
            .unwrap();
        assert_eq!(e, "damper.rebound_valve.material.nu: 0.6 must be < 0.5");
        let e = build_from_text(&SHEET.replace("clicks = 0\n", "clicks = 40\n"))
            .err()
            .unwrap();
        assert!(
            e.starts_with("damper.needle.clicks: 40 must be >= 0 and <= needle.max_clicks"),
            "{e}"
        );
        let e = build_from_text(&SHEET.replace(
            "[damper.floating_piston]\nmass = 0.05\n",
            "[damper.floating_piston]\n",
        ))
        .err()
        .unwrap();
        assert_eq!(e, "damper.floating_piston.mass: is required (kg)");
    }
}
