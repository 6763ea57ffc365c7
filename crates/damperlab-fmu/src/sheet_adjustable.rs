//! The four-module functional model of an adjustable damper (seed 001 section 3)
//! from the `[damper]` table of a build sheet, without Python: the keys, defaults
//! and rules of `python/damperlab/sheet/adjustable.py` (its `FIELDS` and `check`)
//! and the PyO3 constructor `adjustable` of `crates/damperlab-py/src/models.rs`
//! (how the values become core parameters) ported to TOML tables. Unknown keys are
//! refused; errors name the key path (`damper.response.rebound.soft_to_hard.dead_time: ...`).
//!
//! Defaults, as in Python: `interpolation = "linear"`, `extrapolation = "linear"`,
//! `k_rebound = k_compression = [0, 1]` (K_I = 1), no hysteresis, friction
//! `(0 N, 1e-3 m/s)` without a `[damper.friction]` table (the PyO3 default) and
//! `smoothing_velocity = 0.005` m/s in one, no response-time module (the effective
//! current is the command).
//!
//! The FMU's input `current` (value reference 4) is the valve command; with a
//! response-time module the model reads it at its four dead times (control taps).

use crate::sheet::{choice, only_keys, required, table, Bound, COMMON};
use damperlab_core::models::{
    AdjustableDamper, AdjustableParams, Hysteresis, ResponseTime, StaticCharacteristic,
};
use damperlab_core::table::{Extrapolation, Interpolation, Table1D};
use damperlab_core::DamperModel;
use toml::{Table, Value};

type R<T> = Result<T, String>;

/// Keys of `[damper]` besides the common ones.
const KEYS: [&str; 6] = [
    "interpolation",
    "extrapolation",
    "static",
    "hysteresis",
    "friction",
    "response",
];
/// Keys of `[damper.static]`.
const STATIC_KEYS: [&str; 6] = [
    "velocity",
    "force",
    "k_rebound",
    "k_compression",
    "currents",
    "forces",
];
const DIRECTIONS: [&str; 2] = ["rebound", "compression"];
const SWITCHINGS: [&str; 2] = ["soft_to_hard", "hard_to_soft"];

fn show(v: &Value) -> String {
    match v {
        Value::Array(a) => format!("a list of {}", a.len()),
        Value::Table(_) => "a table".to_string(),
        other => other.to_string(),
    }
}

/// A non-empty list of finite numbers at `path` (`n` values when given), as
/// `damperlab.sheet.adjustable._numbers`.
fn finite_list(v: Option<&Value>, path: &str, unit: &str, n: Option<usize>) -> R<Vec<f64>> {
    let a = match v {
        Some(Value::Array(a)) if !a.is_empty() => a,
        Some(v) => {
            return Err(format!(
                "{path}: {} must be a list of numbers ({unit})",
                show(v)
            ))
        }
        None => return Err(format!("{path}: is required ({unit})")),
    };
    if let Some(n) = n {
        if a.len() != n {
            return Err(format!(
                "{path}: a list of {} must have {n} values",
                a.len()
            ));
        }
    }
    a.iter()
        .enumerate()
        .map(|(i, x)| {
            let f = match x {
                Value::Float(f) => Some(*f),
                Value::Integer(i) => Some(*i as f64),
                _ => None,
            };
            match f {
                Some(f) if f.is_finite() => Ok(f),
                _ => Err(format!("{path}[{i}]: {x} {unit} must be a finite number")),
            }
        })
        .collect()
}

/// `(a, b)` of `K_I = a I + b`, `(0, 1)` when absent.
fn k_pair(st: &Table, key: &str) -> R<(f64, f64)> {
    if !st.contains_key(key) {
        return Ok((0.0, 1.0));
    }
    let k = finite_list(
        st.get(key),
        &format!("damper.static.{key}"),
        "1/A, -",
        Some(2),
    )?;
    Ok((k[0], k[1]))
}

/// Module 1, `[damper.static]`: the middle characteristic scaled by `K_I` or one
/// force row per current.
fn static_characteristic(
    st: &Table,
    interp: Interpolation,
    extrap: Extrapolation,
) -> R<StaticCharacteristic> {
    only_keys(st, "damper.static.", &STATIC_KEYS)?;
    let vel = finite_list(st.get("velocity"), "damper.static.velocity", "m/s", None)?;
    let n = vel.len();
    let core = |e: damperlab_core::ParamError| format!("damper.{e}");
    if st.contains_key("currents") {
        if st.contains_key("force") {
            return Err("damper.static.force: must not be given with currents/forces".to_string());
        }
        let currents = finite_list(st.get("currents"), "damper.static.currents", "A", None)?;
        let rows = match st.get("forces") {
            Some(Value::Array(rows)) if rows.len() == currents.len() => rows,
            other => {
                return Err(format!(
                    "damper.static.forces: {} must be a list of force rows (N), one per current",
                    other.map_or("None".to_string(), show)
                ))
            }
        };
        let mut tables = Vec::with_capacity(rows.len());
        for (k, row) in rows.iter().enumerate() {
            let f = finite_list(
                Some(row),
                &format!("damper.static.forces[{k}]"),
                "N",
                Some(n),
            )?;
            tables.push(
                Table1D::new(
                    &format!("static.table[{k}]"),
                    vel.clone(),
                    f,
                    "m/s",
                    "N",
                    interp,
                    extrap,
                )
                .map_err(core)?,
            );
        }
        StaticCharacteristic::table(currents, tables).map_err(core)
    } else if st.contains_key("force") {
        let f = finite_list(st.get("force"), "damper.static.force", "N", Some(n))?;
        let kr = k_pair(st, "k_rebound")?;
        let kc = k_pair(st, "k_compression")?;
        let middle =
            Table1D::new("static.middle", vel, f, "m/s", "N", interp, extrap).map_err(core)?;
        StaticCharacteristic::scaled(middle, kr, kc).map_err(core)
    } else {
        Err("damper.static: needs force (middle characteristic) or currents+forces".to_string())
    }
}

/// Module 2, `[damper.hysteresis]`.
fn hysteresis(h: &Table) -> R<Hysteresis> {
    let p = "damper.hysteresis.";
    only_keys(h, p, &["alpha_0", "alpha_1", "beta", "delta", "stiffness"])?;
    Hysteresis::new(
        required(h, "alpha_0", p, "N", &[])?,
        required(h, "alpha_1", p, "N/A", &[])?,
        required(h, "beta", p, "s/m", &[Bound::Ge(0.0)])?,
        required(h, "delta", p, "", &[])?,
        required(h, "stiffness", p, "N/m", &[])?,
    )
    .map_err(|e| format!("damper.{e}"))
}

/// Module 3, `[damper.friction]`: `(F_T N, v_s m/s)`.
fn friction(f: &Table) -> R<(f64, f64)> {
    let p = "damper.friction.";
    only_keys(f, p, &["force", "smoothing_velocity"])?;
    let force = required(f, "force", p, "N", &[Bound::Ge(0.0)])?;
    let vs = if f.contains_key("smoothing_velocity") {
        required(f, "smoothing_velocity", p, "m/s", &[Bound::Gt(0.0)])?
    } else {
        0.005
    };
    Ok((force, vs))
}

/// Module 4, `[damper.response]`: all four `(T0, Tz)` pairs.
fn response(r: &Table) -> R<ResponseTime> {
    only_keys(r, "damper.response.", &DIRECTIONS)?;
    let mut pairs = [[(0.0, 0.0); 2]; 2];
    for (d, dn) in DIRECTIONS.iter().enumerate() {
        let dp = format!("damper.response.{dn}");
        let dt = table(r, dn, "damper.response.")?.ok_or(format!("{dp}: is required"))?;
        only_keys(dt, &format!("{dp}."), &SWITCHINGS)?;
        for (s, sn) in SWITCHINGS.iter().enumerate() {
            let sp = format!("{dp}.{sn}");
            let st = table(dt, sn, &format!("{dp}."))?.ok_or(format!("{sp}: is required"))?;
            let pre = format!("{sp}.");
            only_keys(st, &pre, &["dead_time", "time_constant"])?;
            pairs[d][s] = (
                required(st, "dead_time", &pre, "s", &[Bound::Ge(0.0)])?,
                required(st, "time_constant", &pre, "s", &[Bound::Gt(0.0)])?,
            );
        }
    }
    ResponseTime::new(pairs).map_err(|e| format!("damper.{e}"))
}

/// The adjustable model of a `[damper]` table. Errors carry the full key path.
pub fn build(damper: &Table) -> R<Box<dyn DamperModel>> {
    let p = "damper.";
    only_keys(damper, p, &[&COMMON[..], &KEYS[..]].concat())?;
    let interp = match choice(
        damper,
        "interpolation",
        p,
        "linear",
        &["linear", "monotone_cubic"],
    )?
    .as_str()
    {
        "monotone_cubic" => Interpolation::MonotoneCubic,
        _ => Interpolation::Linear,
    };
    let extrap = match choice(
        damper,
        "extrapolation",
        p,
        "linear",
        &["linear", "constant"],
    )?
    .as_str()
    {
        "constant" => Extrapolation::Constant,
        _ => Extrapolation::Linear,
    };
    let st =
        table(damper, "static", p)?.ok_or("damper.static: is required (static characteristic)")?;
    let st = static_characteristic(st, interp, extrap)?;
    let h = table(damper, "hysteresis", p)?
        .map(hysteresis)
        .transpose()?;
    let fr = match table(damper, "friction", p)? {
        Some(f) => friction(f)?,
        // The PyO3 constructor's default when the sheet has no friction table.
        None => (0.0, 1e-3),
    };
    let r = table(damper, "response", p)?.map(response).transpose()?;
    let params = AdjustableParams::new(st, h, fr, r).map_err(|e| format!("damper.{e}"))?;
    Ok(Box::new(AdjustableDamper::new(params)))
}

#[cfg(test)]
mod tests {
    use crate::sheet::build_from_text;
    use damperlab_core::{ModelInput, MAX_CONTROL_TAPS};

    const SHEET: &str = include_str!("../../../examples/dampers/semi_active/cdc_adjustable.toml");

    fn input(x: f64, v: f64, u: f64) -> ModelInput {
        ModelInput {
            t: 0.0,
            x,
            v,
            u,
            taps: [u; MAX_CONTROL_TAPS],
        }
    }

    #[test]
    fn builds_the_example_with_four_dead_times() {
        let m = build_from_text(SHEET).unwrap().model;
        assert_eq!(m.kind(), "adjustable");
        assert_eq!(m.n_states(), 1);
        let taps: Vec<f64> = m.control_taps().iter().map(|t| t.delay).collect();
        assert_eq!(taps, vec![0.004, 0.002, 0.004, 0.002]);
    }

    #[test]
    fn force_is_the_seed_001_modules_with_the_python_defaults() {
        // No hysteresis, friction or response table: F = F_m(v) K_I(i), with the
        // PyO3 default friction (0 N) and the command as the effective current.
        let text = "schema = 1\n[damper]\nname = 'a'\nmodel = 'adjustable'\n\
                    [damper.static]\nvelocity = [-1.0, 0.0, 1.0]\nforce = [-1000.0, 0.0, 2000.0]\n\
                    k_rebound = [-0.5, 1.5]\n";
        let m = build_from_text(text).unwrap().model;
        assert_eq!(m.n_states(), 0);
        let mut out = [0.0; 2];
        // Rebound: 1000 N at 0.5 m/s (linear table) x (1.5 - 0.5 * 0.8).
        let f = m.force(&input(0.01, 0.5, 0.8), &[], &mut out);
        assert!((f - 1000.0 * 1.1).abs() < 1e-9, "{f}");
        // Compression: k_compression defaults to [0, 1].
        let f = m.force(&input(0.01, -0.5, 0.8), &[], &mut out);
        assert!((f + 500.0).abs() < 1e-9, "{f}");
        // The example's friction with its smoothing velocity 0.005 m/s.
        let with_friction = format!("{text}[damper.friction]\nforce = 40.0\n");
        let m = build_from_text(&with_friction).unwrap().model;
        let f = m.force(&input(0.0, 0.005, 0.0), &[], &mut out);
        let expect = 2000.0 * 0.005 * 1.5 + 40.0 * 1.0_f64.tanh();
        assert!((f - expect).abs() < 1e-9, "{f} vs {expect}");
    }

    #[test]
    fn the_current_table_form_interpolates_across_currents() {
        let text = "schema = 1\n[damper]\nname = 'a'\nmodel = 'adjustable'\n\
                    [damper.static]\nvelocity = [-1.0, 0.0, 1.0]\ncurrents = [0.0, 2.0]\n\
                    forces = [[-500.0, 0.0, 500.0], [-1500.0, 0.0, 2500.0]]\n";
        let m = build_from_text(text).unwrap().model;
        let mut out = [0.0; 2];
        let f = m.force(&input(0.0, 1.0, 1.0), &[], &mut out);
        assert!((f - 1500.0).abs() < 1e-9, "{f}");
    }

    #[test]
    fn bad_keys_are_refused_with_their_path() {
        let typo = SHEET.replace(
            "[damper.response.compression.hard_to_soft]\ndead_time",
            "[damper.response.compression.hard_to_soft]\ndeadtime",
        );
        let e = build_from_text(&typo).err().unwrap();
        assert!(
            e.starts_with("damper.response.compression.hard_to_soft.deadtime: is not a known key"),
            "{e}"
        );
        let bad = SHEET.replace("time_constant = 0.003", "time_constant = 0.0");
        let e = build_from_text(&bad).err().unwrap();
        assert_eq!(
            e,
            "damper.response.rebound.hard_to_soft.time_constant: 0 s must be > 0"
        );
        let short = SHEET.replace("k_rebound = [-0.71, 1.74]", "k_rebound = [-0.71]");
        let e = build_from_text(&short).err().unwrap();
        assert!(
            e.starts_with("damper.static.k_rebound: a list of 1 must have 2 values"),
            "{e}"
        );
        let e = build_from_text(&SHEET.replace("[damper.static]", "[damper.static]\nslope = 1.0"))
            .err()
            .unwrap();
        assert!(
            e.starts_with("damper.static.slope: is not a known key"),
            "{e}"
        );
        let e = build_from_text(
            &SHEET.replace("interpolation = \"linear\"", "interpolation = \"pchip\""),
        )
        .err()
        .unwrap();
        assert!(
            e.starts_with("damper.interpolation: 'pchip' must be one of"),
            "{e}"
        );
        let e = build_from_text(&SHEET.replace("0.0, 0.06, 0.13", "0.0, 0.2, 0.13"))
            .err()
            .unwrap();
        assert!(
            e.starts_with("damper.static.middle.x[7]: 0.13 m/s must be greater than"),
            "{e}"
        );
    }
}
