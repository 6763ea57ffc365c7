//! The modified Bouc-Wen MR-damper model (Spencer et al. 1997) from the `[damper]`
//! table of a build sheet, without Python: `python/damperlab/sheet/bouc_wen.py`
//! (the keys, defaults `x0 = 0`, `a = 1`, `n = 2`, and bounds) and the PyO3
//! constructor `bouc_wen` of `crates/damperlab-py/src/models.rs` ported to TOML
//! tables. Unknown keys are refused; errors name the key path (`damper.eta: ...`).
//!
//! The FMU's input `current` (value reference 4) is the command `i` the filtered
//! current `u` follows (`u̇ = -η (u - i)`).

use crate::sheet::{only_keys, required, Bound, COMMON};
use damperlab_core::models::{BoucWenDamper, BoucWenParams};
use damperlab_core::DamperModel;
use toml::Table;

/// Each key, its unit, its bounds and its default (`None`: required), in the
/// order of the Python schema (`damperlab.sheet.bouc_wen.FIELDS`).
const FIELDS: [(&str, &str, &[Bound], Option<f64>); 14] = [
    ("alpha_a", "N/m", &[], None),
    ("alpha_b", "N/(m*A)", &[], None),
    ("c0_a", "N*s/m", &[Bound::Gt(0.0)], None),
    ("c0_b", "N*s/(m*A)", &[], None),
    ("c1_a", "N*s/m", &[Bound::Gt(0.0)], None),
    ("c1_b", "N*s/(m*A)", &[], None),
    ("k0", "N/m", &[Bound::Ge(0.0)], None),
    ("k1", "N/m", &[Bound::Ge(0.0)], None),
    ("x0", "m", &[], Some(0.0)),
    ("gamma", "1/m^n", &[], None),
    ("beta", "1/m^n", &[], None),
    ("a", "", &[], Some(1.0)),
    ("n", "", &[Bound::Ge(1.0)], Some(2.0)),
    ("eta", "1/s", &[Bound::Gt(0.0)], None),
];

/// The Bouc-Wen model of a `[damper]` table. Errors carry the full key path.
pub fn build(damper: &Table) -> Result<Box<dyn DamperModel>, String> {
    let p = "damper.";
    let keys: Vec<&str> = COMMON
        .iter()
        .copied()
        .chain(FIELDS.iter().map(|f| f.0))
        .collect();
    only_keys(damper, p, &keys)?;
    let mut v = [0.0; 14];
    for (slot, &(key, unit, bounds, default)) in v.iter_mut().zip(FIELDS.iter()) {
        *slot = match (damper.contains_key(key), default) {
            (false, Some(d)) => d,
            _ => required(damper, key, p, unit, bounds)?,
        };
    }
    let [alpha_a, alpha_b, c0_a, c0_b, c1_a, c1_b, k0, k1, x0, gamma, beta, a, n, eta] = v;
    let params = BoucWenParams::new(BoucWenParams {
        alpha_a,
        alpha_b,
        c0_a,
        c0_b,
        c1_a,
        c1_b,
        k0,
        k1,
        x0,
        gamma,
        beta,
        a,
        n,
        eta,
    })
    .map_err(|e| format!("damper.{e}"))?;
    Ok(Box::new(BoucWenDamper::new(params)))
}

#[cfg(test)]
mod tests {
    use crate::sheet::build_from_text;

    const SHEET: &str = include_str!("../../../examples/dampers/semi_active/mr_bouc_wen.toml");

    #[test]
    fn builds_the_example_with_its_states_and_current() {
        let m = build_from_text(SHEET).unwrap().model;
        assert_eq!(m.kind(), "bouc_wen");
        assert_eq!(m.n_states(), 3);
        assert!(m.uses_control());
    }

    #[test]
    fn defaults_are_the_python_schemas() {
        // x0 = 0, a = 1, n = 2 when absent: the same model as with them written out.
        let short = "schema = 1\n[damper]\nname = 'b'\nmodel = 'bouc_wen'\nalpha_a = 1.4e4\n\
                     alpha_b = 6.95e4\nc0_a = 2100.0\nc0_b = 350.0\nc1_a = 28300.0\n\
                     c1_b = 295.0\nk0 = 4690.0\nk1 = 500.0\ngamma = 3.6e6\nbeta = 3.6e6\n\
                     eta = 190.0\n";
        let full = format!("{short}x0 = 0.0\na = 1.0\nn = 2.0\n");
        let a = build_from_text(short).unwrap().model;
        let b = build_from_text(&full).unwrap().model;
        let other = build_from_text(&format!("{short}a = 301.0\n"))
            .unwrap()
            .model;
        let input = damperlab_core::ModelInput {
            t: 0.0,
            x: 0.01,
            v: 0.2,
            u: 0.5,
            taps: [0.0; damperlab_core::model::MAX_CONTROL_TAPS],
        };
        let y = [0.003, 0.004, 0.5];
        let (mut da, mut db, mut dc) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        a.derivatives(&input, &y, &mut da);
        b.derivatives(&input, &y, &mut db);
        other.derivatives(&input, &y, &mut dc);
        assert_eq!(da, db);
        assert_ne!(da[0], dc[0]);
    }

    #[test]
    fn bad_keys_are_refused_with_their_path() {
        let typo = SHEET.replace("eta = 190.0", "etta = 190.0");
        let e = build_from_text(&typo).err().unwrap();
        assert!(e.starts_with("damper.etta: is not a known key"), "{e}");
        let missing = SHEET.replace("eta = 190.0", "");
        let e = build_from_text(&missing).err().unwrap();
        assert!(e.starts_with("damper.eta: is required"), "{e}");
        let bad = SHEET.replace("c1_a = 28300.0", "c1_a = -5.0");
        let e = build_from_text(&bad).err().unwrap();
        assert_eq!(e, "damper.c1_a: -5 N*s/m must be > 0");
        let text = SHEET.replace("n = 2.0", "n = 'two'");
        let e = build_from_text(&text).err().unwrap();
        assert!(e.starts_with("damper.n: \"two\" must be a number"), "{e}");
    }
}
