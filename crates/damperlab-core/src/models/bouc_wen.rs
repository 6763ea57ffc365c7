//! The modified Bouc-Wen model of an MR damper (Spencer, Dyke, Sain & Carlson 1997,
//! "Phenomenological model for magnetorheological dampers"):
//!
//! `F = c1·ẏ + k1·(x - x0)`
//!
//! `ẏ = [α·z + c0·ẋ + k0·(x - y)] / (c0 + c1)`
//!
//! `ż = -γ·|ẋ - ẏ|·z·|z|^(n-1) - β·(ẋ - ẏ)·|z|^n + A·(ẋ - ẏ)`
//!
//! with the current-dependent parameters linear in the effective current `u`
//! (the paper's command voltage, here the valve current in A):
//! `α = α_a + α_b·u`, `c1 = c1_a + c1_b·u`, `c0 = c0_a + c0_b·u`, and the
//! first-order filter of the MR fluid's response `u̇ = -η·(u - i_cmd)`.
//!
//! States: `z` (m, the evolutionary variable), `y` (m, internal displacement),
//! `u` (A). Initial state: `z = 0`, `y = x`, `u = i_cmd`. The force is in tension
//! positive (rebound positive), as everywhere in damperlab.

use crate::model::{DamperModel, ModelInput};
use crate::param::{finite, non_negative, positive, ParamError};

/// Validated parameters (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoucWenParams {
    /// α_a, N/m.
    pub alpha_a: f64,
    /// α_b, N/(m·A).
    pub alpha_b: f64,
    /// c0_a, N*s/m.
    pub c0_a: f64,
    /// c0_b, N*s/(m·A).
    pub c0_b: f64,
    /// c1_a, N*s/m.
    pub c1_a: f64,
    /// c1_b, N*s/(m·A).
    pub c1_b: f64,
    /// k0, N/m.
    pub k0: f64,
    /// k1, N/m (accumulator stiffness).
    pub k1: f64,
    /// x0, m (initial displacement of k1).
    pub x0: f64,
    /// γ, 1/m^n.
    pub gamma: f64,
    /// β, 1/m^n.
    pub beta: f64,
    /// A, -.
    pub a: f64,
    /// n, - (>= 1).
    pub n: f64,
    /// η, 1/s.
    pub eta: f64,
}

impl BoucWenParams {
    /// Validates: `c0 > 0` and `c1 > 0` at 0 A (their current slopes are free; the
    /// model keeps both dashpots positive), `k0, k1 >= 0`, `n >= 1`, `η > 0`, the
    /// rest finite.
    pub fn new(p: BoucWenParams) -> Result<Self, ParamError> {
        finite("alpha_a", p.alpha_a, "N/m")?;
        finite("alpha_b", p.alpha_b, "N/(m*A)")?;
        positive("c0_a", p.c0_a, "N*s/m")?;
        finite("c0_b", p.c0_b, "N*s/(m*A)")?;
        positive("c1_a", p.c1_a, "N*s/m")?;
        finite("c1_b", p.c1_b, "N*s/(m*A)")?;
        non_negative("k0", p.k0, "N/m")?;
        non_negative("k1", p.k1, "N/m")?;
        finite("x0", p.x0, "m")?;
        finite("gamma", p.gamma, "1/m^n")?;
        finite("beta", p.beta, "1/m^n")?;
        finite("a", p.a, "")?;
        if !(p.n.is_finite() && p.n >= 1.0) {
            return Err(ParamError::new("n", p.n, "", "must be >= 1"));
        }
        positive("eta", p.eta, "1/s")?;
        Ok(p)
    }
}

/// The model.
#[derive(Debug, Clone)]
pub struct BoucWenDamper {
    p: BoucWenParams,
}

impl BoucWenDamper {
    /// Builds the model.
    pub fn new(p: BoucWenParams) -> Self {
        Self { p }
    }

    /// `(α, c0, c1)` at effective current `u`; the dashpots are kept above
    /// 1e-6 of their 0 A value so that `c0 + c1` never vanishes.
    #[inline]
    pub fn coefficients(&self, u: f64) -> (f64, f64, f64) {
        let p = &self.p;
        let c0 = (p.c0_a + p.c0_b * u).max(1e-6 * p.c0_a);
        let c1 = (p.c1_a + p.c1_b * u).max(1e-6 * p.c1_a);
        (p.alpha_a + p.alpha_b * u, c0, c1)
    }

    /// `ẏ` for the input and state `[z, y, u]`.
    #[inline]
    pub fn y_rate(&self, x: f64, v: f64, s: &[f64]) -> f64 {
        let (alpha, c0, c1) = self.coefficients(s[2]);
        (alpha * s[0] + c0 * v + self.p.k0 * (x - s[1])) / (c0 + c1)
    }
}

impl DamperModel for BoucWenDamper {
    fn kind(&self) -> &'static str {
        "bouc_wen"
    }

    fn n_states(&self) -> usize {
        3
    }

    fn state_names(&self) -> Vec<String> {
        vec![
            "hysteretic_z".to_string(),
            "internal_displacement".to_string(),
            "effective_current".to_string(),
        ]
    }

    fn outputs(&self) -> Vec<(String, String)> {
        vec![
            ("effective_current".to_string(), "A".to_string()),
            ("hysteretic_z".to_string(), "m".to_string()),
        ]
    }

    fn uses_control(&self) -> bool {
        true
    }

    fn initial_state(&self, input: &ModelInput, y: &mut [f64]) {
        y[0] = 0.0;
        y[1] = input.x;
        y[2] = input.u;
    }

    fn derivatives(&self, input: &ModelInput, y: &[f64], dydt: &mut [f64]) {
        let p = &self.p;
        let yd = self.y_rate(input.x, input.v, y);
        let w = input.v - yd;
        let z = y[0];
        let za = z.abs();
        let zn = za.powf(p.n);
        let zn1 = if p.n == 1.0 { 1.0 } else { za.powf(p.n - 1.0) };
        dydt[0] = -p.gamma * w.abs() * z * zn1 - p.beta * w * zn + p.a * w;
        dydt[1] = yd;
        dydt[2] = -p.eta * (y[2] - input.u);
    }

    fn force(&self, input: &ModelInput, y: &[f64], outputs: &mut [f64]) -> f64 {
        let (_, _, c1) = self.coefficients(y[2]);
        outputs[0] = y[2];
        outputs[1] = y[0];
        c1 * self.y_rate(input.x, input.v, y) + self.p.k1 * (input.x - self.p.x0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::{simulate, InputRecord, SolverChoice};

    /// Spencer et al. (1997) Table 1, in SI.
    pub fn spencer() -> BoucWenParams {
        BoucWenParams::new(BoucWenParams {
            alpha_a: 14000.0,
            alpha_b: 69500.0,
            c0_a: 2100.0,
            c0_b: 350.0,
            c1_a: 28300.0,
            c1_b: 295.0,
            k0: 4690.0,
            k1: 500.0,
            x0: 0.143,
            gamma: 3.63e6,
            beta: 3.63e6,
            a: 301.0,
            n: 2.0,
            eta: 190.0,
        })
        .unwrap()
    }

    #[test]
    fn derivatives_and_force_match_the_equations() {
        let p = spencer();
        let m = BoucWenDamper::new(p);
        let (x, v, z, yv, u, cmd) = (0.004, 0.12, 0.003, 0.001, 0.5, 1.0);
        let alpha = p.alpha_a + p.alpha_b * u;
        let c0 = p.c0_a + p.c0_b * u;
        let c1 = p.c1_a + p.c1_b * u;
        let yd = (alpha * z + c0 * v + p.k0 * (x - yv)) / (c0 + c1);
        let w = v - yd;
        let zd = -p.gamma * w.abs() * z * z.abs() - p.beta * w * z * z + p.a * w;
        let f = c1 * yd + p.k1 * (x - p.x0);
        let input = ModelInput {
            t: 0.0,
            x,
            v,
            u: cmd,
            ..Default::default()
        };
        let mut d = [0.0; 3];
        m.derivatives(&input, &[z, yv, u], &mut d);
        assert!((d[0] - zd).abs() < 1e-12 * zd.abs().max(1.0));
        assert!((d[1] - yd).abs() < 1e-15);
        assert!((d[2] + p.eta * (u - cmd)).abs() < 1e-12);
        let mut out = [0.0; 2];
        assert!((m.force(&input, &[z, yv, u], &mut out) - f).abs() < 1e-9);
    }

    #[test]
    fn sine_loop_saturates_and_current_raises_force() {
        let m = BoucWenDamper::new(spencer());
        let n = 4001;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 5e-4).collect();
        let w = 2.0 * std::f64::consts::PI * 2.5;
        let x: Vec<f64> = t.iter().map(|&s| 0.01 * (w * s).sin()).collect();
        let v: Vec<f64> = t.iter().map(|&s| 0.01 * w * (w * s).cos()).collect();
        let peak = |i: f64| {
            let u = vec![i; n];
            let rec = InputRecord::new(&t, &x, &v, Some(&u));
            let out = simulate(&m, &rec, &SolverChoice::Auto, None).unwrap();
            out.force[n / 2..]
                .iter()
                .fold(0.0_f64, |a, &b| a.max(b.abs()))
        };
        let (p0, p1) = (peak(0.0), peak(1.0));
        // Spencer et al.'s 0 V loop peaks near 500 N; 1 A (read as 1 V) doubles it.
        assert!(p0 > 200.0 && p0 < 1000.0, "{p0}");
        assert!(p1 > 1.8 * p0, "{p1} vs {p0}");
    }
}
