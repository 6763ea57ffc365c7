//! The four-module functional model of an adjustable damper (seed 001, section 3):
//!
//! `F = F_s(v, i_e) + α(i_e)·z + k·x + F_T·tanh(v / v_s)`, `z = tanh(β·v + δ·sgn(x))`
//!
//! 1. **Static characteristic** `F_s(v, I)` (Eq. 1-2), in one of two forms:
//!    - a 2D table: one force-velocity table per current, linear interpolation
//!      across currents (the current is clamped to the table's range);
//!    - the middle characteristic `F_m(v)` scaled by `K_I(I) = a·I + b`, with its
//!      own `(a, b)` for rebound (`v > 0`) and compression (`v <= 0`):
//!      `F_s = F_m(v)·K_I(I)` (Eq. 1, 2).
//! 2. **Hysteresis** (Eq. 3-5, after Kwok et al.): `α(I)·z + k·x` with
//!    `z = tanh(β·v + δ·sgn(x))`. `α(I) = α_0 + α_1·I` is Eq. 5,
//!    `α = α0'·(p·I + q)`, written with `α_0 = α0'·q`, `α_1 = α0'·p`.
//! 3. **Friction** `F_T·tanh(v / v_s)` (the signum of the seed, smoothed).
//! 4. **Response time**: the effective current `i_e` (the state) follows the
//!    valve command `u` after a dead time `T0` through a first-order lag `Tz`,
//!    `di_e/dt = (u_T0 - i_e) / Tz`, with four `(T0, Tz)` pairs: rebound /
//!    compression (sign of `v`, `v > 0` rebound) × soft-to-hard / hard-to-soft
//!    (whether the command rises or falls, mapped to "harder" by whether the
//!    static characteristic's force magnitude grows with current in that
//!    direction). The switch between the rising- and falling-command lags is
//!    smoothed, weight `½(1 + tanh((u_T0 - i_e)/SWITCH_BAND))` with
//!    `SWITCH_BAND = 1e-4 A`: a hard switch chatters where `i_e` meets `u_T0`.
//!
//! **Dead times.** Each pair's dead time is exact: the engine gives the model
//! the command at each of the four dead times ([`DamperModel::control_taps`]).
//! In the direction of motion, with `u_r = u(t − T0_rise)` and
//! `u_f = u(t − T0_fall)` of that direction's rising- and falling-command pairs,
//! the delayed command is `u_T0 = max(u_r, u_f)` when `T0_rise <= T0_fall` and
//! `min(u_r, u_f)` otherwise: a rise of the command reaches the valve after
//! `T0_rise`, a fall after `T0_fall` (exact for steps further apart than the
//! difference of the two dead times). After a command step at `t_s`, at
//! constant velocity the force reaches 5 % and 90 % of its change at
//! `t_s + T0 + Tz·ln(1/0.95)` and `t_s + T0 + Tz·ln 10` of the pair the step
//! selects.
//! Without a response-time module the effective current is the command itself.

use crate::model::{ControlTap, DamperModel, ModelInput};
use crate::param::{finite, non_negative, positive, ParamError};
use crate::table::Table1D;

/// Index of the motion direction: rebound (`v > 0`) or compression.
pub const REBOUND: usize = 0;
/// Index of the compression direction.
pub const COMPRESSION: usize = 1;
/// Index of soft-to-hard switching.
pub const SOFT_TO_HARD: usize = 0;
/// Index of hard-to-soft switching.
pub const HARD_TO_SOFT: usize = 1;

/// Width of the smooth switch between the rising- and falling-command pairs, A.
pub const SWITCH_BAND: f64 = 1e-4;

/// The static characteristic `F_s(v, I)`.
#[derive(Debug, Clone, PartialEq)]
pub enum StaticCharacteristic {
    /// One signed force-velocity table per current (A, strictly increasing).
    Table {
        /// Currents, A.
        currents: Vec<f64>,
        /// One table per current, velocity m/s → force N.
        tables: Vec<Table1D>,
    },
    /// Middle characteristic scaled by `K_I = a·I + b` per direction.
    Scaled {
        /// The middle characteristic, velocity m/s → force N.
        middle: Table1D,
        /// `(a, b)` of rebound, 1/A and -.
        k_rebound: (f64, f64),
        /// `(a, b)` of compression, 1/A and -.
        k_compression: (f64, f64),
    },
}

impl StaticCharacteristic {
    /// Checks the 2D table form: at least one table, currents finite and strictly
    /// increasing, one table per current.
    pub fn table(currents: Vec<f64>, tables: Vec<Table1D>) -> Result<Self, ParamError> {
        if currents.is_empty() || currents.len() != tables.len() {
            return Err(ParamError::other(
                "static.currents",
                format!("{} currents and {} tables", currents.len(), tables.len()),
                "A",
                "must give one force-velocity table per current (at least one)",
            ));
        }
        for (i, &c) in currents.iter().enumerate() {
            finite(&format!("static.currents[{i}]"), c, "A")?;
            if i > 0 && c <= currents[i - 1] {
                return Err(ParamError::new(
                    format!("static.currents[{i}]"),
                    c,
                    "A",
                    &format!(
                        "must be greater than the previous current {}",
                        currents[i - 1]
                    ),
                ));
            }
        }
        Ok(Self::Table { currents, tables })
    }

    /// The scaled form; the coefficients must be finite.
    pub fn scaled(
        middle: Table1D,
        k_rebound: (f64, f64),
        k_compression: (f64, f64),
    ) -> Result<Self, ParamError> {
        finite("static.rebound.k_slope", k_rebound.0, "1/A")?;
        finite("static.rebound.k_intercept", k_rebound.1, "")?;
        finite("static.compression.k_slope", k_compression.0, "1/A")?;
        finite("static.compression.k_intercept", k_compression.1, "")?;
        Ok(Self::Scaled {
            middle,
            k_rebound,
            k_compression,
        })
    }

    /// `F_s(v, I)`, N.
    #[inline]
    pub fn force(&self, v: f64, current: f64) -> f64 {
        match self {
            Self::Table { currents, tables } => {
                let n = currents.len();
                if n == 1 || current <= currents[0] {
                    return tables[0].eval(v);
                }
                if current >= currents[n - 1] {
                    return tables[n - 1].eval(v);
                }
                let k = currents.partition_point(|&c| c <= current) - 1;
                let s = (current - currents[k]) / (currents[k + 1] - currents[k]);
                let f0 = tables[k].eval(v);
                let f1 = tables[k + 1].eval(v);
                f0 + s * (f1 - f0)
            }
            Self::Scaled {
                middle,
                k_rebound,
                k_compression,
            } => {
                let (a, b) = if v > 0.0 { *k_rebound } else { *k_compression };
                middle.eval(v) * (a * current + b)
            }
        }
    }

    /// Whether a rising current makes direction `dir` harder (larger |F_s|).
    fn harder_with_current(&self, dir: usize) -> bool {
        let v = if dir == REBOUND { 0.1 } else { -0.1 };
        match self {
            Self::Table { currents, .. } => {
                let lo = self.force(v, currents[0]).abs();
                let hi = self.force(v, currents[currents.len() - 1]).abs();
                hi >= lo
            }
            Self::Scaled {
                k_rebound,
                k_compression,
                ..
            } => {
                // |F_m·(aI + b)| grows with I when the slope a is >= 0 (K_I > 0).
                let a = if dir == REBOUND {
                    k_rebound.0
                } else {
                    k_compression.0
                };
                a >= 0.0
            }
        }
    }
}

/// Hysteresis module: `α(I)·tanh(β·v + δ·sgn(x)) + k·x` with `α = α_0 + α_1·I`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hysteresis {
    /// α_0, N.
    pub alpha_0: f64,
    /// α_1, N/A.
    pub alpha_1: f64,
    /// β, s/m.
    pub beta: f64,
    /// δ, -.
    pub delta: f64,
    /// k, N/m.
    pub stiffness: f64,
}

impl Hysteresis {
    /// Validates: all finite, `β >= 0`.
    pub fn new(
        alpha_0: f64,
        alpha_1: f64,
        beta: f64,
        delta: f64,
        stiffness: f64,
    ) -> Result<Self, ParamError> {
        Ok(Self {
            alpha_0: finite("hysteresis.alpha_0", alpha_0, "N")?,
            alpha_1: finite("hysteresis.alpha_1", alpha_1, "N/A")?,
            beta: non_negative("hysteresis.beta", beta, "s/m")?,
            delta: finite("hysteresis.delta", delta, "")?,
            stiffness: finite("hysteresis.stiffness", stiffness, "N/m")?,
        })
    }

    /// The module's force at displacement `x`, velocity `v`, current `i`.
    #[inline]
    pub fn force(&self, x: f64, v: f64, i: f64) -> f64 {
        let sgn = if x > 0.0 {
            1.0
        } else if x < 0.0 {
            -1.0
        } else {
            0.0
        };
        let z = (self.beta * v + self.delta * sgn).tanh();
        (self.alpha_0 + self.alpha_1 * i) * z + self.stiffness * x
    }
}

/// Response-time module: `(T0, Tz)` pairs, `[direction][switching]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResponseTime {
    /// `pairs[REBOUND | COMPRESSION][SOFT_TO_HARD | HARD_TO_SOFT] = (T0 s, Tz s)`.
    pub pairs: [[(f64, f64); 2]; 2],
}

impl ResponseTime {
    /// Validates: `T0 >= 0`, `Tz > 0`.
    pub fn new(pairs: [[(f64, f64); 2]; 2]) -> Result<Self, ParamError> {
        for (d, dn) in ["rebound", "compression"].iter().enumerate() {
            for (s, sn) in ["soft_to_hard", "hard_to_soft"].iter().enumerate() {
                non_negative(&format!("response.{dn}.{sn}.dead_time"), pairs[d][s].0, "s")?;
                positive(
                    &format!("response.{dn}.{sn}.time_constant"),
                    pairs[d][s].1,
                    "s",
                )?;
            }
        }
        Ok(Self { pairs })
    }
}

/// Validated parameters of the model.
#[derive(Debug, Clone, PartialEq)]
pub struct AdjustableParams {
    /// Module 1.
    pub static_characteristic: StaticCharacteristic,
    /// Module 2 (none: no hysteresis).
    pub hysteresis: Option<Hysteresis>,
    /// Module 3: friction force F_T, N (>= 0) and smoothing velocity, m/s (> 0).
    pub friction: (f64, f64),
    /// Module 4 (none: the effective current is the command).
    pub response: Option<ResponseTime>,
}

impl AdjustableParams {
    /// Checks the friction pair.
    pub fn new(
        static_characteristic: StaticCharacteristic,
        hysteresis: Option<Hysteresis>,
        friction: (f64, f64),
        response: Option<ResponseTime>,
    ) -> Result<Self, ParamError> {
        non_negative("friction.force", friction.0, "N")?;
        positive("friction.smoothing_velocity", friction.1, "m/s")?;
        Ok(Self {
            static_characteristic,
            hysteresis,
            friction,
            response,
        })
    }
}

/// The model. State: the effective current (with a response-time module).
#[derive(Debug, Clone)]
pub struct AdjustableDamper {
    p: AdjustableParams,
    /// Whether a rising current hardens rebound / compression.
    harder_rising: [bool; 2],
}

/// The control tap of pair `(direction, switching)`.
#[inline]
fn tap_index(direction: usize, switching: usize) -> usize {
    2 * direction + switching
}

impl AdjustableDamper {
    /// Builds the model.
    pub fn new(p: AdjustableParams) -> Self {
        let harder_rising = [
            p.static_characteristic.harder_with_current(REBOUND),
            p.static_characteristic.harder_with_current(COMPRESSION),
        ];
        Self { p, harder_rising }
    }

    /// The delayed command `u_T0` the valve sees in the direction of `v`, from
    /// the four delayed commands `taps`, and the `(T_z rise, T_z fall)` lags.
    #[inline]
    fn delayed_command(&self, r: &ResponseTime, v: f64, taps: &[f64]) -> (f64, f64, f64) {
        let (d, s_rise) = self.pair_index(v, true);
        let (_, s_fall) = self.pair_index(v, false);
        let (t0_r, tz_r) = r.pairs[d][s_rise];
        let (t0_f, tz_f) = r.pairs[d][s_fall];
        let (u_r, u_f) = (taps[tap_index(d, s_rise)], taps[tap_index(d, s_fall)]);
        let u = if t0_r <= t0_f {
            u_r.max(u_f)
        } else {
            u_r.min(u_f)
        };
        (u, tz_r, tz_f)
    }

    /// The parameters.
    pub fn params(&self) -> &AdjustableParams {
        &self.p
    }

    /// The pair index `(direction, switching)` for velocity `v` and a command
    /// `target` above (`rising`) or below the effective current.
    #[inline]
    pub fn pair_index(&self, v: f64, rising: bool) -> (usize, usize) {
        let dir = if v > 0.0 { REBOUND } else { COMPRESSION };
        let to_hard = rising == self.harder_rising[dir];
        (dir, if to_hard { SOFT_TO_HARD } else { HARD_TO_SOFT })
    }

    /// The force at an effective current (modules 1-3).
    #[inline]
    pub fn force_at(&self, x: f64, v: f64, i_e: f64) -> f64 {
        let mut f = self.p.static_characteristic.force(v, i_e);
        if let Some(h) = &self.p.hysteresis {
            f += h.force(x, v, i_e);
        }
        let (ft, vs) = self.p.friction;
        f + ft * (v / vs).tanh()
    }
}

impl DamperModel for AdjustableDamper {
    fn kind(&self) -> &'static str {
        "adjustable"
    }

    fn n_states(&self) -> usize {
        usize::from(self.p.response.is_some())
    }

    fn state_names(&self) -> Vec<String> {
        if self.p.response.is_some() {
            vec!["effective_current".to_string()]
        } else {
            Vec::new()
        }
    }

    fn outputs(&self) -> Vec<(String, String)> {
        vec![
            ("effective_current".to_string(), "A".to_string()),
            ("static_force".to_string(), "N".to_string()),
        ]
    }

    fn uses_control(&self) -> bool {
        true
    }

    fn control_taps(&self) -> Vec<ControlTap> {
        let Some(r) = &self.p.response else {
            return Vec::new();
        };
        let mut taps = Vec::with_capacity(4);
        for d in [REBOUND, COMPRESSION] {
            for s in [SOFT_TO_HARD, HARD_TO_SOFT] {
                debug_assert_eq!(taps.len(), tap_index(d, s));
                taps.push(ControlTap {
                    channel: 0,
                    delay: r.pairs[d][s].0,
                });
            }
        }
        taps
    }

    fn initial_state(&self, input: &ModelInput, y: &mut [f64]) {
        if let Some(r) = &self.p.response {
            y[0] = self.delayed_command(r, input.v, &input.taps).0;
        }
    }

    fn derivatives(&self, input: &ModelInput, y: &[f64], dydt: &mut [f64]) {
        let Some(r) = &self.p.response else {
            return;
        };
        let i_e = y[0];
        let (u, tz_r, tz_f) = self.delayed_command(r, input.v, &input.taps);
        // Weight of the rising-command lag: a smooth switch over SWITCH_BAND (a hard
        // switch on sign(u - i_e) chatters where i_e meets u).
        let w = 0.5 * (1.0 + ((u - i_e) / SWITCH_BAND).tanh());
        dydt[0] = (u - i_e) * (w / tz_r + (1.0 - w) / tz_f);
    }

    fn force(&self, input: &ModelInput, y: &[f64], outputs: &mut [f64]) -> f64 {
        let i_e = if self.p.response.is_some() {
            y[0]
        } else {
            input.u
        };
        outputs[0] = i_e;
        outputs[1] = self.p.static_characteristic.force(input.v, i_e);
        self.force_at(input.x, input.v, i_e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::{simulate, InputRecord, SolverChoice};
    use crate::table::{Extrapolation, Interpolation};

    fn middle() -> Table1D {
        Table1D::new(
            "static.middle",
            vec![-1.0, -0.1, 0.0, 0.1, 1.0],
            vec![-1500.0, -400.0, 0.0, 600.0, 2500.0],
            "m/s",
            "N",
            Interpolation::Linear,
            Extrapolation::Linear,
        )
        .unwrap()
    }

    fn model(response: Option<ResponseTime>) -> AdjustableDamper {
        let st = StaticCharacteristic::scaled(middle(), (-0.71, 1.74), (-0.55, 1.59)).unwrap();
        let h = Hysteresis::new(100.0, -30.0, 20.0, 0.3, 2000.0).unwrap();
        AdjustableDamper::new(AdjustableParams::new(st, Some(h), (25.0, 0.01), response).unwrap())
    }

    #[test]
    fn force_matches_direct_evaluation() {
        let m = model(None);
        for &(x, v, i) in &[(0.01, 0.3, 0.4), (-0.02, -0.5, 1.2), (0.005, -0.05, 0.0)] {
            let fm = middle().eval(v);
            let k = if v > 0.0 {
                -0.71 * i + 1.74
            } else {
                -0.55 * i + 1.59
            };
            let sg: f64 = if x > 0.0 { 1.0 } else { -1.0 };
            let z = (20.0 * v + 0.3 * sg).tanh();
            let direct =
                fm * k + (100.0 - 30.0 * i) * z + 2000.0 * x + 25.0 * (v / 0.01_f64).tanh();
            let mut out = [0.0; 2];
            let input = ModelInput {
                t: 0.0,
                x,
                v,
                u: i,
                ..Default::default()
            };
            let f = m.force(&input, &[], &mut out);
            assert!(
                (f - direct).abs() < 1e-9 * direct.abs().max(1.0),
                "{f} vs {direct}"
            );
        }
    }

    #[test]
    fn table_form_interpolates_across_currents() {
        let t = |f: f64| {
            Table1D::new(
                "t",
                vec![-1.0, 0.0, 1.0],
                vec![-f, 0.0, 2.0 * f],
                "m/s",
                "N",
                Interpolation::Linear,
                Extrapolation::Linear,
            )
            .unwrap()
        };
        let st = StaticCharacteristic::table(vec![0.0, 1.0], vec![t(100.0), t(300.0)]).unwrap();
        assert!((st.force(0.5, 0.25) - 0.5 * 2.0 * 150.0).abs() < 1e-9);
        assert!((st.force(-0.5, 2.0) + 150.0).abs() < 1e-9);
        assert!(st.harder_with_current(REBOUND));
    }

    fn crossing(t: &[f64], y: &[f64], level: f64) -> f64 {
        for k in 1..t.len() {
            if (y[k - 1] - level) * (y[k] - level) <= 0.0 && y[k] != y[k - 1] {
                let s = (level - y[k - 1]) / (y[k] - y[k - 1]);
                return t[k - 1] + s * (t[k] - t[k - 1]);
            }
        }
        f64::NAN
    }

    #[test]
    fn step_response_times_are_analytic() {
        // Rising current softens this (CDC) valve: a rising step is hard-to-soft.
        let pairs = [
            [(0.004, 0.005), (0.004, 0.003)],
            [(0.004, 0.005), (0.004, 0.003)],
        ];
        let m = model(Some(ResponseTime::new(pairs).unwrap()));
        let n = 20001;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-5).collect();
        let x = vec![0.0; n];
        let v = vec![0.3; n];
        let u: Vec<f64> = t
            .iter()
            .map(|&ti| if ti < 0.05 { 0.0 } else { 1.0 })
            .collect();
        let rec = InputRecord::new(&t, &x, &v, Some(&u));
        let out = simulate(&m, &rec, &SolverChoice::Rk4 { h: 1e-5 }, None).unwrap();
        let (f0, f1) = (out.force[0], out.force[n - 1]);
        let f5 = f0 + 0.05 * (f1 - f0);
        let f90 = f0 + 0.9 * (f1 - f0);
        let t5 = crossing(&t, &out.force, f5) - 0.05;
        let t90 = crossing(&t, &out.force, f90) - 0.05;
        // Rising current, rebound: hard-to-soft pair (0.004, 0.003).
        let t5_exact = 0.004 + 0.003 * (1.0_f64 / 0.95).ln();
        let t90_exact = 0.004 + 0.003 * 10f64.ln();
        assert!((t5 - t5_exact).abs() < 2e-5, "{t5} vs {t5_exact}");
        assert!((t90 - t90_exact).abs() < 2e-5, "{t90} vs {t90_exact}");
    }

    #[test]
    fn each_pair_has_its_own_exact_dead_time() {
        // Soft-to-hard dead time 4 ms, hard-to-soft 2 ms (seed 001, damper A),
        // and other lags in compression.
        let pairs = [
            [(0.004, 0.005), (0.002, 0.003)],
            [(0.006, 0.002), (0.001, 0.004)],
        ];
        let m = model(Some(ResponseTime::new(pairs).unwrap()));
        assert_eq!(m.control_delay(), 0.0);
        assert_eq!(m.n_states(), 1);
        assert_eq!(m.control_taps().len(), 4);
        let n = 30001;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-5).collect();
        let x = vec![0.0; n];
        for (v0, dir) in [(0.3, REBOUND), (-0.3, COMPRESSION)] {
            let v = vec![v0; n];
            // The command falls at 0.05 s and rises again at 0.2 s.
            let u: Vec<f64> = t
                .iter()
                .map(|&ti| if (0.05..0.2).contains(&ti) { 0.0 } else { 1.0 })
                .collect();
            let rec = InputRecord::new(&t, &x, &v, Some(&u));
            let out = simulate(&m, &rec, &SolverChoice::Rk4 { h: 1e-5 }, None).unwrap();
            let f_hi = out.force[0];
            let i_lo = t.iter().position(|&ti| ti >= 0.199).unwrap();
            let f_lo = out.force[i_lo];
            for (t_s, from, to, rising) in [(0.05, f_hi, f_lo, false), (0.2, f_lo, f_hi, true)] {
                let (_, sw) = m.pair_index(v0, rising);
                let (t0, tz) = pairs[dir][sw];
                let i0 = t.iter().position(|&ti| ti >= t_s).unwrap();
                let seg_t = &t[i0..i0 + 10000];
                let seg_f = &out.force[i0..i0 + 10000];
                let t5 = crossing(seg_t, seg_f, from + 0.05 * (to - from)) - t_s;
                let t90 = crossing(seg_t, seg_f, from + 0.9 * (to - from)) - t_s;
                let t5_exact = t0 + tz * (1.0_f64 / 0.95).ln();
                let t90_exact = t0 + tz * 10f64.ln();
                assert!(
                    (t5 - t5_exact).abs() < 2e-5,
                    "{v0} {t_s}: {t5} vs {t5_exact}"
                );
                assert!(
                    (t90 - t90_exact).abs() < 2e-5,
                    "{v0} {t_s}: {t90} vs {t90_exact}"
                );
            }
        }
    }
}
