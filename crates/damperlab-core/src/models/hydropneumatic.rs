//! Semi-active hydropneumatic twin-accumulator spring-damper unit (seed 003,
//! section 3).
//!
//! A main strut of piston area `A` is connected to accumulator 1 through damper 1
//! and to accumulator 2 through damper 2 and valve 3. The input is the extension
//! speed; the strut flow is `q = A·ẋ`. The branch flows `q_i` are positive from
//! accumulator `i` towards the strut.
//!
//! # Accumulators (Eq. 2-5)
//!
//! Each accumulator holds a nitrogen charge of mass `m_i` (from the static
//! pressure, the charge volume and the ambient temperature). The states are the
//! gas temperature `T_i` and the "incompressible" gas volume `V_gi` with
//! `dV_g1/dt = q_1` (Eq. 1) and `dV_g2/dt = q_2 = q − q_1` (Eq. 6). The fluid's
//! compressibility corrects the gas volume (section 3.3): the oil of branch `i`
//! (volume `V_oil,i`, bulk modulus `β`) is taken at the accumulator pressure, so
//! the actual gas volume is `V_i = V_gi + C_i·(P_i − P_s)`, `C_i = V_oil,i/β`, and
//! the ideal gas law `P_i V_i = m_i R T_i` (Eq. 2) is the quadratic
//! `C_i P² + (V_gi − C_i P_s) P − m_i R T_i = 0`, solved in closed form.
//! The temperature follows Eq. 3-5 on the actual gas volume,
//! `dT/dt = (T_0 − T)/τ − (R/c_v)·(T/V)·dV/dt` with
//! `dV/dt = q_i·(1 + C ∂P/∂V_g) + C ∂P/∂T · dT/dt`, an equation linear in `dT/dt`.
//!
//! # Dampers and valve 3 (section 3.2)
//!
//! Damper `i`: `P_di = f_i P_do(q_i) + (1 − f_i) P_dc(q_i)` from the bypass-open
//! and bypass-closed tables (monotone cubic, through zero), `f_i` the open fraction
//! of bypass valve `i` (switching, below). Valve 3, open:
//! `P_v3o = k_3 q_2 |q_2|`, `k_3 = ζ ρ / (2 A_v²)` (loss coefficient `ζ`); while
//! switching `P_v3 = f_3 P_v3o + (1 − f_3) P_v3e`, where `P_v3e = P_4 − (P_1 −
//! P_d1(q))` is the drop across the valve as if it were closed (`q_1 = q`,
//! `q_2 = 0`). Seed 003 blends towards `P_v3e` on closing and towards the drop
//! "before the switching started" (`P_v3i`) on opening; `P_v3i` is `P_v3e` at the
//! switching instant, and this model uses the current `P_v3e` in both cases so
//! that it needs no memory of the switching instant (see docs/models/hydropneumatic.md).
//!
//! # Control channels and valve switching (section 3.1)
//!
//! The three valve commands are control channels ([`DamperModel::control_channels`]),
//! each open when above 0.5:
//!
//! | channel | name | valve | default |
//! |---|---|---|---|
//! | 0 (`u`, the record's `current`) | `valve_3` | valve 3: 1 soft spring, 0 stiff | 0 |
//! | 1 | `bypass_1` | bypass valve 1: 1 low damping, 0 high | [`HydropneumaticParams::bypass_open`] |
//! | 2 | `bypass_2` | bypass valve 2: 1 low damping, 0 high | [`HydropneumaticParams::bypass_open`] |
//!
//! Channels 1 and 2 are read through [`DamperModel::control_taps`] (no dead time).
//! Each valve `i` has a switching progress `σ_i` (in response times) as a state:
//! `dσ_i/dt = +1/t_r(Δp_i)` while commanded open and `σ_i < 1.5`, `−1/t_r(Δp_i)`
//! while commanded closed and `σ_i > 0`, with `Δp_3 = |P_2 − P_3|` across valve 3,
//! `Δp_1 = |P_1 − P_2|` and `Δp_2 = |P_4 − P_3|` across the bypass valves (the drops
//! of dampers 1 and 2), and the response time a least-squares parabola
//! `t_r = a_0 + a_1 Δp + a_2 Δp²` of measured points, the same for all three valves
//! as in seed 003 (Δp clamped to their range, `t_r` to ≥ 1 ms). The open fraction
//! `f_i = H(σ_i)` is the piecewise cubic Hermite (monotone) interpolant through
//! `(0, 0), (0.5, 0.05), (1, 0.95), (1.5, 1)`; at constant `Δp` it passes 0.05,
//! 0.95 and 1 at 0.5, 1 and 1.5 response times after the switch, and the
//! reversed sequence on closing. The initial `σ_i` is 1.5 or 0 from the command at
//! the first sample.
//!
//! # Closed valve 3: third-order system; open or switching: the constraint (Eq. 7-8)
//!
//! With `f_3 = 0`, `q_1 = q`, `q_2 = 0`, `P_2 = P_1 − P_d1(q)`. Otherwise the
//! flow split solves `g(q_2) = P_21 − P_22 = 0` with `P_21 = P_1 − P_d1(q − q_2)`
//! and `P_22 = P_4 − P_d2(q_2) − P_v3(q_2)`. `g` is strictly increasing in `q_2`
//! (every term is), so the root is unique; it is found at every evaluation by a
//! Newton iteration safeguarded by a bracket (bisection whenever a Newton step
//! leaves it). This replaces the DAE (Eq. 8) that seed 003's Simulink solver could
//! not integrate: the state is `(T_1, T_2, V_g1, V_g2, σ_3, V_c, σ_1, σ_2)`, an ODE.
//!
//! # Vapour pressure (Figure 9)
//!
//! The strut pressure cannot fall below the oil's vapour pressure. When the flow
//! split would give `P_2 < P_vap`, or a vapour cavity exists (`V_c > 0`, a sixth
//! state), `P_2 = P_vap` and each branch passes the flow its pressure difference
//! drives: `P_1 − P_d1(q_1) = P_vap` and `P_4 − P_d2(q_2) − P_v3(q_2) = P_vap`;
//! the cavity grows at `dV_c/dt = q − q_1 − q_2` and must collapse on the following
//! compression before the pressure rises again (the delay seed 003 measured and its
//! model, which only clipped P_2, lacked). The displacement the flows give is
//! `(ΔV_g1 + ΔV_g2 + V_c)/A`.
//!
//! # Outputs
//!
//! The force is `F = −(P_2 − P_atm)·A` (no friction, no rod inertia, as the paper
//! explains); `P_3` and the other pressures are clipped at `P_vap` for output.

use crate::engine::SolverChoice;
use crate::integrators::SolverSettings;
use crate::model::{ControlChannel, ControlTap, DamperModel, ModelInput};
use crate::param::{finite, non_negative, positive, ParamError};
use crate::table::{Extrapolation, Interpolation, Table1D};

/// Specific gas constant of nitrogen, J/(kg·K).
const R_N2: f64 = crate::components::gas_charge::NITROGEN_GAS_CONSTANT;
/// Specific heat of nitrogen at constant volume, J/(kg·K).
const CV_N2: f64 = crate::components::gas_charge::NITROGEN_CV;
/// Smallest response time used, s.
const MIN_RESPONSE_TIME: f64 = 1e-3;
/// Valve progress (in response times) at which the valve is fully open.
const SIGMA_OPEN: f64 = 1.5;
/// A valve command above this opens the valve.
const OPEN_THRESHOLD: f64 = 0.5;
/// State indices of the switching progress of valves 1, 2 and 3.
const SIGMA: [usize; 3] = [6, 7, 4];

/// A pressure-drop against flow table of a damper (flow m³/s, drop Pa).
#[derive(Debug, Clone, PartialEq)]
pub struct DamperCurve {
    table: Table1D,
}

impl DamperCurve {
    /// Signed flows (m³/s, strictly increasing, spanning 0) and pressure drops
    /// (Pa, strictly increasing, 0 at zero flow). Monotone cubic, linear beyond.
    /// Errors name `{flow_path}[i]` and `{drop_path}[i]`.
    pub fn new(
        flow_path: &str,
        drop_path: &str,
        flow: Vec<f64>,
        pressure_drop: Vec<f64>,
    ) -> Result<Self, ParamError> {
        if flow.len() != pressure_drop.len() || flow.len() < 3 {
            return Err(ParamError::other(
                drop_path,
                format!(
                    "{} flows and {} pressure drops",
                    flow.len(),
                    pressure_drop.len()
                ),
                "",
                &format!("must have as many values as {flow_path}, at least 3"),
            ));
        }
        for i in 0..flow.len() {
            finite(&format!("{flow_path}[{i}]"), flow[i], "m^3/s")?;
            finite(&format!("{drop_path}[{i}]"), pressure_drop[i], "Pa")?;
            if i > 0 && flow[i] <= flow[i - 1] {
                return Err(ParamError::new(
                    format!("{flow_path}[{i}]"),
                    flow[i],
                    "m^3/s",
                    &format!("must be greater than the previous value {}", flow[i - 1]),
                ));
            }
        }
        let path = drop_path;
        let table = Table1D::new(
            path,
            flow,
            pressure_drop,
            "m^3/s",
            "Pa",
            Interpolation::MonotoneCubic,
            Extrapolation::Linear,
        )?;
        let (x, y) = (table.x(), table.y());
        for i in 1..y.len() {
            if y[i] <= y[i - 1] {
                return Err(ParamError::new(
                    format!("{path}[{i}]"),
                    y[i],
                    "Pa",
                    &format!(
                        "must be greater than the previous value {} (the drop must rise with the flow)",
                        y[i - 1]
                    ),
                ));
            }
        }
        if x[0] >= 0.0 || x[x.len() - 1] <= 0.0 {
            return Err(ParamError::other(
                flow_path.to_string(),
                format!("{} .. {}", x[0], x[x.len() - 1]),
                "m^3/s",
                "must span negative and positive flows",
            ));
        }
        let scale = y.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        let at_zero = table.eval(0.0);
        if at_zero.abs() > 1e-9 * scale {
            return Err(ParamError::new(
                path.to_string(),
                at_zero,
                "Pa",
                "at zero flow must be 0 (give the point flow = 0, pressure_drop = 0)",
            ));
        }
        Ok(Self { table })
    }

    /// Pressure drop at flow `q`, Pa.
    #[inline]
    pub fn drop(&self, q: f64) -> f64 {
        self.table.eval(q)
    }

    /// Largest tabulated flow magnitude, m³/s.
    pub fn flow_scale(&self) -> f64 {
        let x = self.table.x();
        x[0].abs().max(x[x.len() - 1].abs())
    }
}

/// The valve response time, a least-squares parabola in the pressure drop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResponseParabola {
    /// `t_r = a[0] + a[1] Δp + a[2] Δp²`.
    pub coefficients: [f64; 3],
    /// The fitted pressure-drop range, Pa.
    pub range: (f64, f64),
}

impl ResponseParabola {
    /// Fits the parabola to measured `(pressure_drop Pa, response_time s)` points
    /// (at least 3, distinct drops). With all times equal it is that constant.
    pub fn fit(pressure_drop: &[f64], response_time: &[f64]) -> Result<Self, ParamError> {
        let path = "valve_response";
        if pressure_drop.len() != response_time.len() {
            return Err(ParamError::other(
                path,
                format!(
                    "{} pressure drops and {} response times",
                    pressure_drop.len(),
                    response_time.len()
                ),
                "",
                "must have as many values in each list",
            ));
        }
        if pressure_drop.len() < 3 {
            return Err(ParamError::other(
                format!("{path}.pressure_drop"),
                format!("{} point(s)", pressure_drop.len()),
                "Pa",
                "must have at least 3 points for the parabola",
            ));
        }
        for (i, (&p, &t)) in pressure_drop.iter().zip(response_time).enumerate() {
            non_negative(&format!("{path}.pressure_drop[{i}]"), p, "Pa")?;
            positive(&format!("{path}.response_time[{i}]"), t, "s")?;
        }
        let lo = pressure_drop.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = pressure_drop.iter().cloned().fold(0.0, f64::max);
        if hi <= lo {
            return Err(ParamError::new(
                format!("{path}.pressure_drop"),
                hi,
                "Pa",
                "must hold at least two different pressure drops",
            ));
        }
        // Normal equations in the scaled drop s = Δp / hi.
        let mut m = [[0.0f64; 3]; 3];
        let mut r = [0.0f64; 3];
        for (&p, &t) in pressure_drop.iter().zip(response_time) {
            let s = p / hi;
            let b = [1.0, s, s * s];
            for i in 0..3 {
                r[i] += b[i] * t;
                for j in 0..3 {
                    m[i][j] += b[i] * b[j];
                }
            }
        }
        let c = solve3(m, r).ok_or_else(|| {
            ParamError::other(
                format!("{path}.pressure_drop"),
                "degenerate",
                "Pa",
                "must hold at least three different pressure drops",
            )
        })?;
        Ok(Self {
            coefficients: [c[0], c[1] / hi, c[2] / (hi * hi)],
            range: (lo, hi),
        })
    }

    /// Response time at pressure drop `dp` (clamped to the fitted range), s.
    #[inline]
    pub fn eval(&self, dp: f64) -> f64 {
        let p = dp.abs().clamp(self.range.0, self.range.1);
        let [a0, a1, a2] = self.coefficients;
        (a0 + p * (a1 + p * a2)).max(MIN_RESPONSE_TIME)
    }
}

/// Solves a 3×3 linear system by Gaussian elimination with partial pivoting.
fn solve3(mut m: [[f64; 3]; 3], mut r: [f64; 3]) -> Option<[f64; 3]> {
    for k in 0..3 {
        let p = (k..3).max_by(|&a, &b| m[a][k].abs().total_cmp(&m[b][k].abs()))?;
        if m[p][k].abs() < 1e-12 {
            return None;
        }
        m.swap(k, p);
        r.swap(k, p);
        let pivot = m[k];
        for i in k + 1..3 {
            let f = m[i][k] / pivot[k];
            for (a, b) in m[i].iter_mut().zip(&pivot).skip(k) {
                *a -= f * b;
            }
            r[i] -= f * r[k];
        }
    }
    let mut x = [0.0; 3];
    for k in (0..3).rev() {
        let s: f64 = (k + 1..3).map(|j| m[k][j] * x[j]).sum();
        x[k] = (r[k] - s) / m[k][k];
    }
    Some(x)
}

/// Validated parameters of the unit.
#[derive(Debug, Clone, PartialEq)]
pub struct HydropneumaticParams {
    /// Main strut piston area, m².
    pub piston_area: f64,
    /// Static (charge) pressure at the first sample, Pa absolute.
    pub static_pressure: f64,
    /// Gas volumes of accumulators 1 and 2 at the static pressure, m³.
    pub gas_volume: [f64; 2],
    /// Ambient (wall and charge) temperature, K.
    pub ambient_temperature: f64,
    /// Thermal time constants of the accumulators, s.
    pub thermal_time_constant: [f64; 2],
    /// Oil bulk modulus, Pa.
    pub bulk_modulus: f64,
    /// Oil volume of each branch (taken at that accumulator's pressure), m³.
    pub oil_volume: [f64; 2],
    /// Damper curves, bypass closed (high damping), for dampers 1 and 2.
    pub damper_closed: [DamperCurve; 2],
    /// Damper curves, bypass open (low damping), for dampers 1 and 2.
    pub damper_open: [DamperCurve; 2],
    /// Default commands of bypass valves 1 and 2 (control channels `bypass_1`,
    /// `bypass_2` when a record or host does not give them): open (low damping)
    /// or closed (high damping).
    pub bypass_open: [bool; 2],
    /// Valve 3 loss factor `k_3` in `P_v3o = k_3 q|q|`, Pa·s²/m⁶.
    pub valve_3_loss: f64,
    /// Valve response time parabola.
    pub response: ResponseParabola,
    /// Vapour pressure of the oil, Pa absolute.
    pub vapour_pressure: f64,
    /// Atmospheric pressure, Pa.
    pub atmospheric_pressure: f64,
}

impl HydropneumaticParams {
    /// Checks every value (paths relative to the model's section).
    pub fn validate(self) -> Result<Self, ParamError> {
        positive("piston_area", self.piston_area, "m^2")?;
        positive("static_pressure", self.static_pressure, "Pa")?;
        positive("accumulator_1.gas_volume", self.gas_volume[0], "m^3")?;
        positive("accumulator_2.gas_volume", self.gas_volume[1], "m^3")?;
        positive("ambient_temperature", self.ambient_temperature, "K")?;
        positive(
            "accumulator_1.thermal_time_constant",
            self.thermal_time_constant[0],
            "s",
        )?;
        positive(
            "accumulator_2.thermal_time_constant",
            self.thermal_time_constant[1],
            "s",
        )?;
        positive("oil.bulk_modulus", self.bulk_modulus, "Pa")?;
        non_negative("accumulator_1.oil_volume", self.oil_volume[0], "m^3")?;
        non_negative("accumulator_2.oil_volume", self.oil_volume[1], "m^3")?;
        positive("valve_3.loss_factor", self.valve_3_loss, "Pa*s^2/m^6")?;
        non_negative("oil.vapour_pressure", self.vapour_pressure, "Pa")?;
        finite("atmospheric_pressure", self.atmospheric_pressure, "Pa")?;
        positive("atmospheric_pressure", self.atmospheric_pressure, "Pa")?;
        if self.vapour_pressure >= self.static_pressure {
            return Err(ParamError::new(
                "oil.vapour_pressure",
                self.vapour_pressure,
                "Pa",
                &format!(
                    "must be below the static pressure {} Pa",
                    self.static_pressure
                ),
            ));
        }
        Ok(self)
    }
}

/// The solved hydraulic state at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct UnitState {
    /// Accumulator pressures P1, P4, Pa.
    pub p_acc: [f64; 2],
    /// Actual gas volumes, m³.
    pub gas_volume: [f64; 2],
    /// `∂P/∂V_g` of each accumulator, Pa/m³.
    pub dp_dvg: [f64; 2],
    /// `∂P/∂T` of each accumulator, Pa/K.
    pub dp_dt: [f64; 2],
    /// Branch flows q1, q2 (from the accumulators to the strut), m³/s.
    pub q: [f64; 2],
    /// Strut pressure P2 (not clipped), Pa.
    pub p2: f64,
    /// Pressure between damper 2 and valve 3 (not clipped), Pa.
    pub p3: f64,
    /// `P_21 − P_22` at the solution, Pa.
    pub residual: f64,
    /// Valve 3 open fraction.
    pub f3: f64,
    /// Open fractions of bypass valves 1 and 2.
    pub f_bypass: [f64; 2],
    /// Growth rate of the vapour cavity in the strut, m³/s (0 without one).
    pub cavity_rate: f64,
}

/// The unit.
#[derive(Debug, Clone)]
pub struct Hydropneumatic {
    p: HydropneumaticParams,
    mass: [f64; 2],
    compliance: [f64; 2],
    fraction: Table1D,
}

impl Hydropneumatic {
    /// Builds the model.
    pub fn new(p: HydropneumaticParams) -> Result<Self, ParamError> {
        let p = p.validate()?;
        let mass =
            [0, 1].map(|i| p.static_pressure * p.gas_volume[i] / (R_N2 * p.ambient_temperature));
        let compliance = [0, 1].map(|i| p.oil_volume[i] / p.bulk_modulus);
        let fraction = Table1D::new(
            "valve_fraction",
            vec![0.0, 0.5, 1.0, SIGMA_OPEN],
            vec![0.0, 0.05, 0.95, 1.0],
            "",
            "",
            Interpolation::MonotoneCubic,
            Extrapolation::Constant,
        )?;
        Ok(Self {
            p,
            mass,
            compliance,
            fraction,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &HydropneumaticParams {
        &self.p
    }

    /// Gas mass of each accumulator, kg.
    pub fn gas_mass(&self) -> [f64; 2] {
        self.mass
    }

    /// Valve open fraction at progress `sigma` (response times since the switch).
    #[inline]
    pub fn open_fraction(&self, sigma: f64) -> f64 {
        self.fraction.eval(sigma)
    }

    /// Accumulator `i` pressure, `∂P/∂V_g`, `∂P/∂T` and actual gas volume at
    /// incompressible gas volume `vg` and temperature `t`.
    #[inline]
    fn accumulator(&self, i: usize, vg: f64, t: f64) -> (f64, f64, f64, f64) {
        let c = self.compliance[i];
        let vg = vg.max(1e-3 * self.p.gas_volume[i]);
        let mrt = self.mass[i] * R_N2 * t.max(1.0);
        let b = vg - c * self.p.static_pressure;
        let disc = (b * b + 4.0 * c * mrt).sqrt();
        let p = 2.0 * mrt / (b + disc);
        let denom = 2.0 * c * p + b;
        (p, -p / denom, self.mass[i] * R_N2 / denom, mrt / p)
    }

    /// Drop over damper `i` at flow `q` with its bypass valve open fraction `f`:
    /// `P_d = f P_do + (1 - f) P_dc` (section 3.2).
    #[inline]
    fn damper_drop(&self, i: usize, f: f64, q: f64) -> f64 {
        if f >= 1.0 {
            self.p.damper_open[i].drop(q)
        } else if f <= 0.0 {
            self.p.damper_closed[i].drop(q)
        } else {
            f * self.p.damper_open[i].drop(q) + (1.0 - f) * self.p.damper_closed[i].drop(q)
        }
    }

    #[inline]
    fn damper_slope(&self, i: usize, f: f64, q: f64) -> f64 {
        let h = 1e-7 * self.p.damper_closed[i].flow_scale().max(1e-12);
        (self.damper_drop(i, f, q + h) - self.damper_drop(i, f, q - h)) / (2.0 * h)
    }

    /// Response times of valves 1, 2 and 3 at their current pressure drops, s:
    /// bypass valve `i` across damper `i`, valve 3 between the strut and `P_3`.
    #[inline]
    fn response_times(&self, s: &UnitState) -> [f64; 3] {
        [
            self.p.response.eval(s.p_acc[0] - s.p2),
            self.p.response.eval(s.p_acc[1] - s.p3),
            self.p.response.eval(s.p2 - s.p3),
        ]
    }

    /// The commands of valves 1, 2 and 3 in an input.
    #[inline]
    fn commands(input: &ModelInput) -> [f64; 3] {
        [input.taps[0], input.taps[1], input.u]
    }

    /// Solves the unit at strut flow `q` (m³/s) and state `y`.
    pub fn solve(&self, q: f64, y: &[f64]) -> UnitState {
        let (p1, dv1, dt1, v1) = self.accumulator(0, y[2], y[0]);
        let (p4, dv4, dt4, v4) = self.accumulator(1, y[3], y[1]);
        let f3 = self.open_fraction(y[SIGMA[2]]);
        let fb = [
            self.open_fraction(y[SIGMA[0]]),
            self.open_fraction(y[SIGMA[1]]),
        ];
        let mut s = UnitState {
            p_acc: [p1, p4],
            gas_volume: [v1, v4],
            dp_dvg: [dv1, dv4],
            dp_dt: [dt1, dt4],
            f3,
            f_bypass: fb,
            ..UnitState::default()
        };
        if f3 <= 0.0 {
            // Valve 3 closed: the third-order system.
            s.q = [q, 0.0];
            s.p2 = p1 - self.damper_drop(0, fb[0], q);
            s.p3 = p4;
        } else {
            self.solve_split(q, f3, &mut s);
        }
        let pv = self.p.vapour_pressure;
        if y[5] > 0.0 || s.p2 < pv {
            // The strut is at the vapour pressure: each branch passes the flow its
            // pressure difference drives; the rest of the strut flow is vapour.
            let drive1 = p1 - pv;
            let q1 = self.root(0.0, &|q1| self.damper_drop(0, fb[0], q1) - drive1, &|q1| {
                self.damper_slope(0, fb[0], q1)
            });
            let k3 = self.p.valve_3_loss;
            let q2 = if f3 > 0.0 {
                // P_v3 blend with the as-if-closed drop P_4 - P_vap.
                let drive2 = f3 * (p4 - pv);
                self.root(
                    0.0,
                    &|q2| self.damper_drop(1, fb[1], q2) + f3 * k3 * q2 * q2.abs() - drive2,
                    &|q2| self.damper_slope(1, fb[1], q2) + 2.0 * f3 * k3 * q2.abs(),
                )
            } else {
                0.0
            };
            let rate = q - q1 - q2;
            if y[5] > 0.0 || rate > 0.0 {
                s.q = [q1, q2];
                s.p2 = pv;
                s.p3 = p4 - self.damper_drop(1, fb[1], q2);
                let pv3 = f3 * k3 * q2 * q2.abs() + (1.0 - f3) * (p4 - pv);
                s.residual = if f3 > 0.0 {
                    (p1 - self.damper_drop(0, fb[0], q1)) - (s.p3 - pv3)
                } else {
                    0.0
                };
                s.cavity_rate = rate;
            }
        }
        s
    }

    /// The flow split with valve 3 open or switching (Eq. 7), into `s`.
    fn solve_split(&self, q: f64, f3: f64, s: &mut UnitState) {
        let [p1, p4] = s.p_acc;
        let [f1, f2] = s.f_bypass;
        let k3 = self.p.valve_3_loss;
        let pv3e = p4 - (p1 - self.damper_drop(0, f1, q));
        let g = |q2: f64| -> f64 {
            let p21 = p1 - self.damper_drop(0, f1, q - q2);
            let pv3 = f3 * k3 * q2 * q2.abs() + (1.0 - f3) * pv3e;
            let p22 = p4 - self.damper_drop(1, f2, q2) - pv3;
            p21 - p22
        };
        let dg = |q2: f64| -> f64 {
            self.damper_slope(0, f1, q - q2)
                + self.damper_slope(1, f2, q2)
                + 2.0 * f3 * k3 * q2.abs()
        };
        let w = self.p.gas_volume[1] / (self.p.gas_volume[0] + self.p.gas_volume[1]);
        let q2 = self.root(q * w, &g, &dg);
        s.q = [q - q2, q2];
        s.p2 = p1 - self.damper_drop(0, f1, q - q2);
        s.p3 = p4 - self.damper_drop(1, f2, q2);
        s.residual = g(q2);
    }

    /// The root of the increasing `g`: Newton steps kept inside a bracket, bisection
    /// when a step leaves it or does not halve the residual.
    fn root(&self, guess: f64, g: &impl Fn(f64) -> f64, dg: &impl Fn(f64) -> f64) -> f64 {
        let p_tol = 1e-10 * self.p.static_pressure;
        let scale = self.p.damper_closed[1]
            .flow_scale()
            .max(self.p.damper_open[1].flow_scale())
            .max(guess.abs())
            .max(1e-9);
        let mut x = guess;
        let mut gx = g(x);
        if gx.abs() <= p_tol {
            return x;
        }
        // Bracket.
        let (mut lo, mut hi, mut glo, mut ghi);
        let mut step = 0.1 * scale;
        if gx > 0.0 {
            hi = x;
            ghi = gx;
            lo = x - step;
            glo = g(lo);
            while glo > 0.0 {
                hi = lo;
                ghi = glo;
                step *= 2.0;
                lo -= step;
                glo = g(lo);
                if step > 1e6 * scale {
                    break;
                }
            }
        } else {
            lo = x;
            glo = gx;
            hi = x + step;
            ghi = g(hi);
            while ghi < 0.0 {
                lo = hi;
                glo = ghi;
                step *= 2.0;
                hi += step;
                ghi = g(hi);
                if step > 1e6 * scale {
                    break;
                }
            }
        }
        if glo.abs() <= p_tol {
            return lo;
        }
        if ghi.abs() <= p_tol {
            return hi;
        }
        x = if ghi > glo {
            lo - glo * (hi - lo) / (ghi - glo)
        } else {
            0.5 * (lo + hi)
        };
        gx = g(x);
        for _ in 0..100 {
            if gx.abs() <= p_tol || (hi - lo) <= 1e-14 * scale {
                break;
            }
            if gx > 0.0 {
                hi = x;
            } else {
                lo = x;
            }
            let d = dg(x);
            let newton = if d > 0.0 { x - gx / d } else { f64::NAN };
            let inside = newton.is_finite() && newton > lo && newton < hi;
            let next = if inside { newton } else { 0.5 * (lo + hi) };
            let gn = g(next);
            if inside && gn.abs() > 0.5 * gx.abs() {
                // Poor Newton progress: bisect the bracket it narrowed.
                if gn > 0.0 {
                    hi = next;
                } else {
                    lo = next;
                }
                x = 0.5 * (lo + hi);
                gx = g(x);
            } else {
                x = next;
                gx = gn;
            }
        }
        x
    }

    /// `dT/dt` of accumulator `i` on its actual gas volume (Eq. 5 with the
    /// compressibility correction).
    #[inline]
    fn temperature_rate(&self, i: usize, s: &UnitState, t: f64) -> f64 {
        let k = R_N2 / CV_N2;
        let c = self.compliance[i];
        let v = s.gas_volume[i];
        let a = (self.p.ambient_temperature - t) / self.p.thermal_time_constant[i];
        let kt = k * t / v;
        (a - kt * s.q[i] * (1.0 + c * s.dp_dvg[i])) / (1.0 + kt * c * s.dp_dt[i])
    }

    /// The strut flow of an input, m³/s.
    #[inline]
    fn strut_flow(&self, input: &ModelInput) -> f64 {
        self.p.piston_area * input.v
    }
}

/// Names and units of the outputs, in order.
const OUTPUTS: [(&str, &str); 20] = [
    ("pressure_1", "Pa"),
    ("pressure_2", "Pa"),
    ("pressure_3", "Pa"),
    ("pressure_4", "Pa"),
    ("gas_temperature_1", "K"),
    ("gas_temperature_2", "K"),
    ("gas_volume_1", "m^3"),
    ("gas_volume_2", "m^3"),
    ("flow_1", "m^3/s"),
    ("flow_2", "m^3/s"),
    ("flow_strut", "m^3/s"),
    ("valve_fraction_1", ""),
    ("valve_fraction_2", ""),
    ("valve_fraction_3", ""),
    ("valve_3_response_time", "s"),
    ("constraint_residual", "Pa"),
    ("displacement_from_flows", "m"),
    ("cavity_volume", "m^3"),
    ("valve_1_response_time", "s"),
    ("valve_2_response_time", "s"),
];

impl DamperModel for Hydropneumatic {
    fn kind(&self) -> &'static str {
        "hydropneumatic"
    }

    fn n_states(&self) -> usize {
        8
    }

    fn state_names(&self) -> Vec<String> {
        [
            "gas_temperature_1",
            "gas_temperature_2",
            "gas_volume_incompressible_1",
            "gas_volume_incompressible_2",
            "valve_3_progress",
            "cavity_volume",
            "valve_1_progress",
            "valve_2_progress",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    }

    fn outputs(&self) -> Vec<(String, String)> {
        OUTPUTS
            .iter()
            .map(|(n, u)| (n.to_string(), u.to_string()))
            .collect()
    }

    fn uses_control(&self) -> bool {
        true
    }

    fn control_channels(&self) -> Vec<ControlChannel> {
        let default = |open: bool| if open { 1.0 } else { 0.0 };
        vec![
            ControlChannel::new(
                "valve_3",
                "",
                0.0,
                "valve 3 command (the record's current channel): 1 open, soft spring \
                 (accumulator 2 connected); 0 closed, stiff spring; open when > 0.5",
            ),
            ControlChannel::new(
                "bypass_1",
                "",
                default(self.p.bypass_open[0]),
                "bypass valve 1 command: 1 open, low damping (damper 1 short-circuited); \
                 0 closed, high damping; open when > 0.5",
            ),
            ControlChannel::new(
                "bypass_2",
                "",
                default(self.p.bypass_open[1]),
                "bypass valve 2 command: 1 open, low damping (damper 2 short-circuited); \
                 0 closed, high damping; open when > 0.5",
            ),
        ]
    }

    fn control_taps(&self) -> Vec<ControlTap> {
        vec![
            ControlTap {
                channel: 1,
                delay: 0.0,
            },
            ControlTap {
                channel: 2,
                delay: 0.0,
            },
        ]
    }

    fn initial_state(&self, input: &ModelInput, y: &mut [f64]) {
        y[0] = self.p.ambient_temperature;
        y[1] = self.p.ambient_temperature;
        y[2] = self.p.gas_volume[0];
        y[3] = self.p.gas_volume[1];
        y[5] = 0.0;
        for (&k, u) in SIGMA.iter().zip(Self::commands(input)) {
            y[k] = if u > OPEN_THRESHOLD { SIGMA_OPEN } else { 0.0 };
        }
    }

    fn derivatives(&self, input: &ModelInput, y: &[f64], dydt: &mut [f64]) {
        let s = self.solve(self.strut_flow(input), y);
        dydt[0] = self.temperature_rate(0, &s, y[0]);
        dydt[1] = self.temperature_rate(1, &s, y[1]);
        dydt[2] = s.q[0];
        dydt[3] = s.q[1];
        dydt[5] = s.cavity_rate;
        let tr = self.response_times(&s);
        for ((&k, u), tr) in SIGMA.iter().zip(Self::commands(input)).zip(tr) {
            dydt[k] = if u > OPEN_THRESHOLD {
                if y[k] < SIGMA_OPEN {
                    1.0 / tr
                } else {
                    0.0
                }
            } else if y[k] > 0.0 {
                -1.0 / tr
            } else {
                0.0
            };
        }
    }

    fn force(&self, input: &ModelInput, y: &[f64], outputs: &mut [f64]) -> f64 {
        let q = self.strut_flow(input);
        let s = self.solve(q, y);
        let pv = self.p.vapour_pressure;
        let p2 = s.p2.max(pv);
        let p3 = s.p3.max(pv);
        let tr = self.response_times(&s);
        let values = [
            s.p_acc[0].max(pv),
            p2,
            p3,
            s.p_acc[1].max(pv),
            y[0],
            y[1],
            s.gas_volume[0],
            s.gas_volume[1],
            s.q[0],
            s.q[1],
            q,
            s.f_bypass[0],
            s.f_bypass[1],
            s.f3,
            tr[2],
            s.residual,
            (y[2] - self.p.gas_volume[0] + y[3] - self.p.gas_volume[1] + y[5]) / self.p.piston_area,
            y[5].max(0.0),
            tr[0],
            tr[1],
        ];
        outputs.copy_from_slice(&values);
        -(p2 - self.p.atmospheric_pressure) * self.p.piston_area
    }

    fn default_solver(&self) -> SolverChoice {
        SolverChoice::DormandPrince(SolverSettings::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parabola_fit_recovers_coefficients() {
        let dp = [0.5e6, 1e6, 2e6, 3e6, 4e6];
        let t: Vec<f64> = dp.iter().map(|p| 0.08 - 1e-8 * p + 1e-15 * p * p).collect();
        let r = ResponseParabola::fit(&dp, &t).unwrap();
        for (&p, &tt) in dp.iter().zip(&t) {
            assert!((r.eval(p) - tt).abs() < 1e-12);
        }
        assert!(ResponseParabola::fit(&[1.0, 1.0, 1.0], &[0.1, 0.1, 0.1]).is_err());
    }

    #[test]
    fn damper_curve_rules() {
        let c = |q: Vec<f64>, p: Vec<f64>| DamperCurve::new("d.flow", "d.drop", q, p);
        assert!(c(vec![-1.0, 0.0, 1.0], vec![-1.0, 0.0, 1.0]).is_ok());
        let e = c(vec![-1.0, 0.0, 1.0], vec![-1.0, 0.5, 1.0]).unwrap_err();
        assert!(e.rule.contains("zero flow"), "{e}");
        let e = c(vec![-1.0, 0.0, 1.0], vec![1.0, 0.0, 1.0]).unwrap_err();
        assert_eq!(e.path, "d.drop[1]");
        let e = c(vec![-1.0, 0.0, 0.0], vec![-1.0, 0.0, 1.0]).unwrap_err();
        assert_eq!(e.path, "d.flow[2]");
    }
}
