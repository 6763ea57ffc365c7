//! The twin-tube Advanced Damper Model (seed 000, Figures 2-4 and Eq. 1-4,
//! after Duym).
//!
//! # Layout
//!
//! A piston of diameter `D` (the pressure tube's bore, area `A_pt`) on a rod of
//! diameter `d` (area `A_rod`) splits the pressure tube into the **rebound
//! chamber** above it (annulus `A_ann = A_pt − A_rod`) and the **compression
//! chamber** below. The **base valve** connects the compression chamber to the
//! **reserve tube**, which holds oil and a gas charge. With `x` the stroke
//! (positive in extension, 0 at the design position):
//!
//! - `V_reb = A_ann (L_reb − x) + V_dead,reb`, `V_com = A_pt (L_com + x) + V_dead,com`
//!   (each kept above 0.1 % of its design volume);
//! - gas volume `V_g = V_res − W_res` (the reserve oil `W_res` is taken as
//!   incompressible: the reserve pressure changes by bars, the chambers by
//!   hundreds of bars), gas pressure polytropic,
//!   `p_res = p_g0 (V_g0/V_g)^n` ([`PolytropicCharge`]).
//!
//! # Flows
//!
//! - Piston valve network, forward from the rebound to the compression chamber:
//!   `Q_p = Q_piston(p_reb − p_com)`;
//! - base valve network, forward from the compression chamber to the reserve:
//!   `Q_b = Q_base(p_com − p_res)`.
//!
//! Each network holds its rebound and compression paths (parts in series and
//! parallel, one-way parts reversed where they open the other way), see
//! [`ValveNetwork`].
//!
//! # Pressures from continuity with oil compressibility
//!
//! Oil is counted as its volume at the reference pressure `p_g0`
//! (mass over the reference density), with the equation of state
//! `W = V·exp(Φ(p))`, `Φ' = 1/β(p)` ([`CompressionLaw`], constant β or Boes).
//! A valve passes `w = r̄·Q` of it, with `r̄` the mean density ratio of its two
//! sides (the reserve's is 1):
//!
//! - `dW_reb/dt = −w_p`, `dW_com/dt = w_p − w_b`, `dW_res/dt = w_b`;
//! - `dp_i/dt = β(p_i)/V_i · (Ẇ_i·exp(−Φ(p_i)) − dV_i/dt)` for both chambers,
//!   the familiar `dp/dt = β/V (Q_in − dV/dt)` with the density ratio kept,
//!   which makes the oil content `V_reb e^{Φ(p_reb)} + V_com e^{Φ(p_com)} + W_res`
//!   an exact invariant (reported as the output `oil_volume`).
//!
//! States: `[p_reb, p_com, W_res, z]` (`z`: LuGre bristle deflection, frozen
//! at 0 without friction).
//!
//! # Cavitation
//!
//! The chamber pressure states may fall below the vapour pressure: the state is
//! then a virtual pressure on the continuation of the equation of state with
//! `β(p_vap)`, and its deficit of oil is a vapour cavity of volume
//! `V·(1 − exp(Φ(p) − Φ(p_vap)))` (output `void_volume`). The pressure the
//! model reports, feeds to the valves and uses for the force is
//! `max(p, p_vap)`, and the output `cavitation` is 1 while either chamber
//! cavitates. When the oil returns, the cavity fills first and the pressure
//! rises only once it is gone: no negative absolute pressure, no crash, and the
//! oil is conserved throughout.
//!
//! # Force (seed 000 Eq. 1-4)
//!
//! `F = F_hydraulic + F_friction + F_bumpstops`, with
//! `F_hydraulic = (A_pt − A_rod)·p_reb − A_pt·p_com + A_rod·p_atm`, i.e. Eq. 2-4
//! in gauge pressures (the atmosphere acts on the rod's outer end). At rest
//! all pressures equal the gas pressure and `F = −A_rod (p_res − p_atm)`: the
//! gas force pushes the rod out (negative by the sign convention). Friction is
//! LuGre ([`LuGre`], Eq. 16-18); the bump stops are force-displacement tables
//! ([`BumpStops`]).
//!
//! # Numerics
//!
//! The pressure equations are stiff (`β/V·dQ/dΔp` reaches 1e4-1e6 1/s) and so
//! is LuGre in slip: the default solver is the implicit Radau IIA
//! ([`crate::integrators::Radau5`]). The model provides its analytic Jacobian
//! ([`TwinTube::jacobian`], checked against finite differences); until
//! [`DamperModel`] has a Jacobian hook the engine's runs build it by finite
//! differences (about 25 % more right-hand sides).

use crate::components::bump_stop::BumpStops;
use crate::components::flow_table::FlowTable;
use crate::components::gas_charge::PolytropicCharge;
use crate::components::lugre::LuGre;
use crate::components::oil::{CompressionLaw, FluidProperties, Oil};
use crate::components::valve_network::{PartReport, ValveNetwork};
use crate::components::valve_report_table::ValveReportTable;
use crate::engine::SolverChoice;
use crate::integrators::SolverSettings;
use crate::model::{DamperModel, ModelInput};
use crate::param::{non_negative, positive, ParamError};
use std::f64::consts::PI;

/// Largest number of parts in one valve network (the reports use a stack buffer).
pub const MAX_VALVE_PARTS: usize = 32;

/// Number of fixed outputs before the per-part ones.
const N_FIXED_OUTPUTS: usize = 13;

/// Build-sheet parameters of a twin-tube damper.
#[derive(Debug, Clone)]
pub struct TwinTubeParams {
    /// Piston diameter = pressure tube bore, m.
    pub piston_diameter: f64,
    /// Rod diameter, m.
    pub rod_diameter: f64,
    /// Rebound chamber length at `x = 0`, m (the stroke left in extension).
    pub rebound_length: f64,
    /// Compression chamber length at `x = 0`, m (the stroke left in compression).
    pub compression_length: f64,
    /// Oil volume of the rebound chamber beyond `A_ann·L_reb` (rod guide, piston), m³.
    pub rebound_dead_volume: f64,
    /// Oil volume of the compression chamber beyond `A_pt·L_com` (base valve), m³.
    pub compression_dead_volume: f64,
    /// Volume of the reserve tube (oil + gas), m³.
    pub reserve_volume: f64,
    /// Gas volume in the reserve at `x = 0`, m³.
    pub gas_volume: f64,
    /// Absolute gas pressure at `x = 0`, Pa.
    pub gas_pressure: f64,
    /// Polytropic index of the gas, 1 (isothermal) to 1.4 (adiabatic nitrogen).
    pub gas_polytropic_index: f64,
    /// Atmospheric pressure, Pa.
    pub atmospheric_pressure: f64,
    /// The oil.
    pub oil: Oil,
    /// Oil temperature, K.
    pub oil_temperature: f64,
    /// Piston valve, forward from the rebound to the compression chamber.
    pub piston_valve: ValveNetwork,
    /// Base valve, forward from the compression chamber to the reserve.
    pub base_valve: ValveNetwork,
    /// LuGre friction of the seals and guides; `None` for none.
    pub friction: Option<LuGre>,
    /// Internal bump stops.
    pub bump_stops: BumpStops,
}

/// The twin-tube damper model.
#[derive(Debug, Clone)]
pub struct TwinTube {
    p: TwinTubeParams,
    a_pt: f64,
    a_rod: f64,
    a_ann: f64,
    v_reb_min: f64,
    v_com_min: f64,
    gas: PolytropicCharge,
    law: CompressionLaw,
    fluid: FluidProperties,
    p_vap: f64,
    phi_vap: f64,
    /// Oil content at reference density, m³.
    oil_total: f64,
    /// The piston and base valves' `Q(Δp)`, tabulated (see
    /// [`crate::components::flow_table`]).
    piston_table: FlowTable,
    base_table: FlowTable,
    /// Their parts' reports, tabulated on the same nodes (the outputs).
    piston_reports: ValveReportTable,
    base_reports: ValveReportTable,
}

/// Range of the valve tables, Pa (beyond it the networks are solved exactly).
const VALVE_TABLE_RANGE: f64 = 1e8;
/// Relative tolerance of the valve tables.
const VALVE_TABLE_RTOL: f64 = 1e-9;

/// The network's `Q(Δp)` tabulated to [`VALVE_TABLE_RTOL`] on ±[`VALVE_TABLE_RANGE`].
fn valve_table(net: &ValveNetwork, fluid: &FluidProperties) -> FlowTable {
    let f = |dp: f64| net.flow(dp, fluid);
    let q_max = f(VALVE_TABLE_RANGE)
        .0
        .abs()
        .max(f(-VALVE_TABLE_RANGE).0.abs());
    let (op, om) = net.opening_pressures();
    FlowTable::new(
        f,
        VALVE_TABLE_RANGE,
        VALVE_TABLE_RTOL,
        1e-13 * q_max,
        &[op, om],
    )
}

/// Everything the state equations, the force and the Jacobian share.
#[derive(Debug, Clone, Copy, Default)]
struct Eval {
    v_reb: f64,
    v_com: f64,
    dv_reb: f64,
    dv_com: f64,
    /// Pressures fed to valves and force (clamped).
    p_reb: f64,
    p_com: f64,
    p_res: f64,
    cav_reb: bool,
    cav_com: bool,
    /// (Φ, Φ', Φ'') of each chamber.
    law_reb: (f64, f64, f64),
    law_com: (f64, f64, f64),
    r_reb: f64,
    r_com: f64,
    v_gas: f64,
    gas_on_floor: bool,
    q_p: f64,
    dq_p: f64,
    q_b: f64,
    dq_b: f64,
    w_p: f64,
    w_b: f64,
}

impl TwinTube {
    /// Validates the parameters and builds the model.
    pub fn new(p: TwinTubeParams) -> Result<Self, ParamError> {
        let d = positive("twin_tube.piston_diameter", p.piston_diameter, "m")?;
        let dr = positive("twin_tube.rod_diameter", p.rod_diameter, "m")?;
        if dr >= d {
            return Err(ParamError::new(
                "twin_tube.rod_diameter",
                dr,
                "m",
                &format!("must be below twin_tube.piston_diameter ({d} m)"),
            ));
        }
        let l_reb = positive("twin_tube.rebound_length", p.rebound_length, "m")?;
        let l_com = positive("twin_tube.compression_length", p.compression_length, "m")?;
        let vd_reb = non_negative(
            "twin_tube.rebound_dead_volume",
            p.rebound_dead_volume,
            "m^3",
        )?;
        let vd_com = non_negative(
            "twin_tube.compression_dead_volume",
            p.compression_dead_volume,
            "m^3",
        )?;
        let v_res = positive("twin_tube.reserve_volume", p.reserve_volume, "m^3")?;
        let v_g0 = positive("twin_tube.gas_volume", p.gas_volume, "m^3")?;
        if v_g0 >= v_res {
            return Err(ParamError::new(
                "twin_tube.gas_volume",
                v_g0,
                "m^3",
                &format!("must be below twin_tube.reserve_volume ({v_res} m^3)"),
            ));
        }
        positive(
            "twin_tube.atmospheric_pressure",
            p.atmospheric_pressure,
            "Pa",
        )?;
        let p_g0 = positive("twin_tube.gas_pressure", p.gas_pressure, "Pa")?;
        let p_vap = p.oil.vapour_pressure();
        if p_g0 <= p_vap {
            return Err(ParamError::new(
                "twin_tube.gas_pressure",
                p_g0,
                "Pa",
                &format!("must be above the oil's vapour pressure ({p_vap} Pa)"),
            ));
        }
        let gas = PolytropicCharge::new(p_g0, v_g0, p.gas_polytropic_index).map_err(|mut e| {
            e.path = e.path.replacen("gas.", "twin_tube.gas_", 1);
            e
        })?;
        let t_oil = positive("twin_tube.oil_temperature", p.oil_temperature, "K")?;
        for (name, net) in [
            ("piston_valve", &p.piston_valve),
            ("base_valve", &p.base_valve),
        ] {
            if net.n_parts() > MAX_VALVE_PARTS {
                return Err(ParamError::other(
                    format!("twin_tube.{name}"),
                    format!("{} parts", net.n_parts()),
                    "",
                    &format!("must have at most {MAX_VALVE_PARTS} parts"),
                ));
            }
        }
        let law = CompressionLaw::new(p.oil.bulk_modulus_law(), p_g0, p_vap, 1e9)?;
        let a_pt = PI * d * d / 4.0;
        let a_rod = PI * dr * dr / 4.0;
        let a_ann = a_pt - a_rod;
        let v_reb0 = a_ann * l_reb + vd_reb;
        let v_com0 = a_pt * l_com + vd_com;
        let fluid = p.oil.properties(t_oil);
        let piston_table = valve_table(&p.piston_valve, &fluid);
        let base_table = valve_table(&p.base_valve, &fluid);
        // An incomplete flow table is not used, nor are reports on its nodes.
        fn usable(t: &FlowTable) -> &[f64] {
            if t.is_complete() {
                t.nodes()
            } else {
                &[]
            }
        }
        let piston_reports = ValveReportTable::new(&p.piston_valve, &fluid, usable(&piston_table));
        let base_reports = ValveReportTable::new(&p.base_valve, &fluid, usable(&base_table));
        let phi_vap = law.log_density_ratio(p_vap).0;
        Ok(Self {
            a_pt,
            a_rod,
            a_ann,
            v_reb_min: 1e-3 * v_reb0,
            v_com_min: 1e-3 * v_com0,
            gas,
            law,
            fluid,
            p_vap,
            phi_vap,
            oil_total: v_reb0 + v_com0 + (v_res - v_g0),
            piston_reports,
            base_reports,
            piston_table,
            base_table,
            p,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &TwinTubeParams {
        &self.p
    }

    /// `(A_pt, A_rod)`, m².
    pub fn areas(&self) -> (f64, f64) {
        (self.a_pt, self.a_rod)
    }

    /// The oil's properties at the model's temperature.
    pub fn fluid(&self) -> &FluidProperties {
        &self.fluid
    }

    /// The oil's equation of state.
    pub fn compression_law(&self) -> &CompressionLaw {
        &self.law
    }

    /// Oil content (volume at the reference pressure), m³: the invariant.
    pub fn oil_content(&self) -> f64 {
        self.oil_total
    }

    /// Piston-valve flow (m³/s) and `dQ/dΔp` at the drop `dp` from the rebound
    /// to the compression chamber (the table within its range).
    #[inline]
    pub fn piston_flow(&self, dp: f64) -> (f64, f64) {
        self.piston_table
            .eval(dp)
            .unwrap_or_else(|| self.p.piston_valve.flow(dp, &self.fluid))
    }

    /// Base-valve flow (m³/s) and `dQ/dΔp` at the drop `dp` from the
    /// compression chamber to the reserve (the table within its range).
    #[inline]
    pub fn base_flow(&self, dp: f64) -> (f64, f64) {
        self.base_table
            .eval(dp)
            .unwrap_or_else(|| self.p.base_valve.flow(dp, &self.fluid))
    }

    /// `(V_reb, V_com, dV_reb/dt, dV_com/dt)` at stroke `x`, velocity `v`.
    #[inline]
    fn volumes(&self, x: f64, v: f64) -> (f64, f64, f64, f64) {
        let vr = self.a_ann * (self.p.rebound_length - x) + self.p.rebound_dead_volume;
        let vc = self.a_pt * (self.p.compression_length + x) + self.p.compression_dead_volume;
        let (vr, dvr) = if vr > self.v_reb_min {
            (vr, -self.a_ann * v)
        } else {
            (self.v_reb_min, 0.0)
        };
        let (vc, dvc) = if vc > self.v_com_min {
            (vc, self.a_pt * v)
        } else {
            (self.v_com_min, 0.0)
        };
        (vr, vc, dvr, dvc)
    }

    #[inline]
    fn eval(&self, x: f64, v: f64, y: &[f64]) -> Eval {
        let (v_reb, v_com, dv_reb, dv_com) = self.volumes(x, v);
        let (pt_reb, pt_com, w_res) = (y[0], y[1], y[2]);
        let cav_reb = pt_reb < self.p_vap;
        let cav_com = pt_com < self.p_vap;
        let p_reb = pt_reb.max(self.p_vap);
        let p_com = pt_com.max(self.p_vap);
        let law_reb = self.law.log_density_ratio(pt_reb);
        let law_com = self.law.log_density_ratio(pt_com);
        // Density ratio of the oil (the liquid part when cavitating).
        let r_reb = law_reb.0.max(self.phi_vap).exp();
        let r_com = law_com.0.max(self.phi_vap).exp();
        let v_gas_raw = self.p.reserve_volume - w_res;
        let gas_floor = 0.01 * self.gas.v0();
        let (v_gas, gas_on_floor) = if v_gas_raw > gas_floor {
            (v_gas_raw, false)
        } else {
            (gas_floor, true)
        };
        let p_res = self.gas.pressure(v_gas);
        let (q_p, dq_p) = self.piston_flow(p_reb - p_com);
        let (q_b, dq_b) = self.base_flow(p_com - p_res);
        let w_p = 0.5 * (r_reb + r_com) * q_p;
        let w_b = 0.5 * (r_com + 1.0) * q_b;
        Eval {
            v_reb,
            v_com,
            dv_reb,
            dv_com,
            p_reb,
            p_com,
            p_res,
            cav_reb,
            cav_com,
            law_reb,
            law_com,
            r_reb,
            r_com,
            v_gas,
            gas_on_floor,
            q_p,
            dq_p,
            q_b,
            dq_b,
            w_p,
            w_b,
        }
    }

    /// Hydraulic force (Eq. 2-4 in gauge pressures), N.
    #[inline]
    fn hydraulic_force(&self, p_reb: f64, p_com: f64) -> f64 {
        self.a_ann * p_reb - self.a_pt * p_com + self.a_rod * self.p.atmospheric_pressure
    }

    /// The analytic Jacobian `∂(dy/dt)/∂y` (row-major, 4×4) at `input`, `y`.
    /// Returns `true` (it always provides one).
    pub fn jacobian(&self, input: &ModelInput, y: &[f64], jac: &mut [f64]) -> bool {
        let e = self.eval(input.x, input.v, y);
        jac.iter_mut().for_each(|j| *j = 0.0);
        // Chamber pressure sensitivities of the clamped pressures.
        let c_reb = if e.cav_reb { 0.0 } else { 1.0 };
        let c_com = if e.cav_com { 0.0 } else { 1.0 };
        // d r / d p̃ (0 when cavitating: the liquid sits at the vapour density).
        let dr_reb = if e.law_reb.0 > self.phi_vap {
            e.r_reb * e.law_reb.1
        } else {
            0.0
        };
        let dr_com = if e.law_com.0 > self.phi_vap {
            e.r_com * e.law_com.1
        } else {
            0.0
        };
        let rbar_p = 0.5 * (e.r_reb + e.r_com);
        let rbar_b = 0.5 * (e.r_com + 1.0);
        // w_p(p̃_reb, p̃_com), w_b(p̃_com, W_res).
        let dwp_dreb = 0.5 * dr_reb * e.q_p + rbar_p * e.dq_p * c_reb;
        let dwp_dcom = 0.5 * dr_com * e.q_p - rbar_p * e.dq_p * c_com;
        let dpres_dw = if e.gas_on_floor {
            0.0
        } else {
            -self.gas.dpressure_dvolume(e.v_gas)
        };
        let dwb_dcom = 0.5 * dr_com * e.q_b + rbar_b * e.dq_b * c_com;
        let dwb_dres = -rbar_b * e.dq_b * dpres_dw;
        // W-rates: Ẇ_reb = −w_p, Ẇ_com = w_p − w_b, Ẇ_res = w_b.
        let wdot_reb = -e.w_p;
        let wdot_com = e.w_p - e.w_b;
        // dp̃_i/dt = (Ẇ_i / r_i − V̇_i) / (V_i Φ'_i), with r_i = exp(Φ(p̃_i)) here.
        let chamber = |law: (f64, f64, f64), v: f64, dv: f64, wdot: f64, dwdot: [f64; 3]| {
            let (phi, d1, d2) = law;
            let r = phi.exp();
            let u = wdot / r - dv;
            // The chamber's own pressure also enters through e^{−Φ} and 1/Φ':
            // ∂/∂p̃ [u/(V Φ')] ⊃ −Ẇ/(r V) − u Φ''/(V Φ'²).
            let df_self_extra = -wdot / (r * v) - u * d2 / (v * d1 * d1);
            [
                dwdot[0] / (r * v * d1),
                dwdot[1] / (r * v * d1),
                dwdot[2] / (r * v * d1),
                df_self_extra,
            ]
        };
        let row_reb = chamber(
            e.law_reb,
            e.v_reb,
            e.dv_reb,
            wdot_reb,
            [-dwp_dreb, -dwp_dcom, 0.0],
        );
        let row_com = chamber(
            e.law_com,
            e.v_com,
            e.dv_com,
            wdot_com,
            [dwp_dreb, dwp_dcom - dwb_dcom, -dwb_dres],
        );
        jac[0] = row_reb[0] + row_reb[3];
        jac[1] = row_reb[1];
        jac[2] = row_reb[2];
        jac[4] = row_com[0];
        jac[5] = row_com[1] + row_com[3];
        jac[6] = row_com[2];
        jac[9] = dwb_dcom;
        jac[10] = dwb_dres;
        if let Some(f) = &self.p.friction {
            jac[15] = f.dzdt_partial_z(input.v);
        }
        true
    }

    /// The gas pressure with incompressible oil at stroke `x` (quasi-static), Pa.
    pub fn quasi_static_gas_pressure(&self, x: f64) -> f64 {
        self.gas.pressure(self.gas.v0() + self.a_rod * x)
    }

    /// The steady-flow force at stroke `x` and constant velocity `v`, with
    /// incompressible oil: `Q_p = A_ann v`, `Q_b = −A_rod v`, the pressure drops
    /// from the valves' inverses, `p_com = p_res + Δp_b`, `p_reb = p_com + Δp_p`,
    /// plus the steady LuGre force and the bump stops. Returns the force and
    /// `(p_reb, p_com, p_res)`; pressures below the vapour pressure are clamped
    /// (the calculation then no longer holds).
    pub fn steady_flow_force(&self, x: f64, v: f64) -> (f64, [f64; 3]) {
        let p_res = self.quasi_static_gas_pressure(x);
        let dp_b = self
            .p
            .base_valve
            .pressure_drop(-self.a_rod * v, &self.fluid)
            .0;
        let dp_p = self
            .p
            .piston_valve
            .pressure_drop(self.a_ann * v, &self.fluid)
            .0;
        let p_com = (p_res + dp_b).max(self.p_vap);
        let p_reb = (p_com + dp_p).max(self.p_vap);
        let mut f = self.hydraulic_force(p_reb, p_com) + self.p.bump_stops.force(x);
        if let Some(fr) = &self.p.friction {
            f += fr.steady_force(v);
        }
        (f, [p_reb, p_com, p_res])
    }

    /// The equilibrium state at rest at stroke `x`: all pressures at the gas
    /// pressure that holds the model's oil content.
    pub fn equilibrium_state(&self, x: f64) -> [f64; 4] {
        let (vr, vc, _, _) = self.volumes(x, 0.0);
        let vres = self.p.reserve_volume;
        // g(V_g) = (V_reb + V_com) e^{Φ(p_gas(V_g))} + V_res − V_g − W_total, decreasing.
        let g = |vg: f64| {
            let p = self.gas.pressure(vg);
            (vr + vc) * self.law.log_density_ratio(p).0.exp() + vres - vg - self.oil_total
        };
        let (mut lo, mut hi) = (0.01 * self.gas.v0(), vres);
        if g(lo) <= 0.0 {
            hi = lo;
        } else if g(hi) >= 0.0 {
            lo = hi;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if hi - lo <= 1e-15 * hi {
                break;
            }
            if g(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let vg = 0.5 * (lo + hi);
        let p = self.gas.pressure(vg);
        [p, p, vres - vg, 0.0]
    }

    /// Oil content of state `y` at stroke `x`, m³ at reference density.
    pub fn oil_content_of(&self, x: f64, y: &[f64]) -> f64 {
        let (vr, vc, _, _) = self.volumes(x, 0.0);
        vr * self.law.log_density_ratio(y[0]).0.exp()
            + vc * self.law.log_density_ratio(y[1]).0.exp()
            + y[2]
    }
}

impl DamperModel for TwinTube {
    fn jacobian(&self, input: &ModelInput, y: &[f64], jac: &mut [f64]) -> bool {
        TwinTube::jacobian(self, input, y, jac)
    }

    fn kind(&self) -> &'static str {
        "twin_tube"
    }

    fn n_states(&self) -> usize {
        4
    }

    fn state_names(&self) -> Vec<String> {
        ["p_rebound", "p_compression", "reserve_oil", "friction_z"]
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    fn outputs(&self) -> Vec<(String, String)> {
        let mut out: Vec<(String, String)> = [
            ("p_rebound", "Pa"),
            ("p_compression", "Pa"),
            ("p_reserve", "Pa"),
            ("q_piston", "m^3/s"),
            ("q_base", "m^3/s"),
            ("cavitation", ""),
            ("void_volume", "m^3"),
            ("oil_volume", "m^3"),
            ("gas_volume", "m^3"),
            ("force_hydraulic", "N"),
            ("force_friction", "N"),
            ("force_bump_stops", "N"),
            ("power_dissipated_valves", "W"),
        ]
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect();
        debug_assert_eq!(out.len(), N_FIXED_OUTPUTS);
        for (valve, net) in [
            ("piston", &self.p.piston_valve),
            ("base", &self.p.base_valve),
        ] {
            for name in net.part_names() {
                out.push((format!("{valve}.{name}.flow"), "m^3/s".to_string()));
                out.push((format!("{valve}.{name}.lift"), "m".to_string()));
            }
        }
        out
    }

    fn initial_state(&self, input: &ModelInput, y: &mut [f64]) {
        y.copy_from_slice(&self.equilibrium_state(input.x));
    }

    fn derivatives(&self, input: &ModelInput, y: &[f64], dydt: &mut [f64]) {
        let e = self.eval(input.x, input.v, y);
        let wdot_reb = -e.w_p;
        let wdot_com = e.w_p - e.w_b;
        let (phi_r, d_r, _) = e.law_reb;
        let (phi_c, d_c, _) = e.law_com;
        dydt[0] = (wdot_reb * (-phi_r).exp() - e.dv_reb) / (e.v_reb * d_r);
        dydt[1] = (wdot_com * (-phi_c).exp() - e.dv_com) / (e.v_com * d_c);
        dydt[2] = e.w_b;
        dydt[3] = match &self.p.friction {
            Some(f) => f.dzdt(y[3], input.v),
            None => 0.0,
        };
    }

    fn force(&self, input: &ModelInput, y: &[f64], outputs: &mut [f64]) -> f64 {
        let e = self.eval(input.x, input.v, y);
        let f_hyd = self.hydraulic_force(e.p_reb, e.p_com);
        let f_fr = match &self.p.friction {
            Some(f) => f.force(y[3], input.v),
            None => 0.0,
        };
        let f_bump = self.p.bump_stops.force(input.x);
        let void = |v: f64, phi: f64| {
            if phi < self.phi_vap {
                v * (1.0 - (phi - self.phi_vap).exp())
            } else {
                0.0
            }
        };
        let fixed = [
            e.p_reb,
            e.p_com,
            e.p_res,
            e.q_p,
            e.q_b,
            if e.cav_reb || e.cav_com { 1.0 } else { 0.0 },
            void(e.v_reb, e.law_reb.0) + void(e.v_com, e.law_com.0),
            e.v_reb * e.law_reb.0.exp() + e.v_com * e.law_com.0.exp() + y[2],
            e.v_gas,
            f_hyd,
            f_fr,
            f_bump,
            e.q_p * (e.p_reb - e.p_com) + e.q_b * (e.p_com - e.p_res),
        ];
        for (o, v) in outputs.iter_mut().zip(fixed) {
            *o = v;
        }
        let mut k = N_FIXED_OUTPUTS;
        let mut buf = [PartReport::default(); MAX_VALVE_PARTS];
        for (net, table, dp) in [
            (
                &self.p.piston_valve,
                &self.piston_reports,
                e.p_reb - e.p_com,
            ),
            (&self.p.base_valve, &self.base_reports, e.p_com - e.p_res),
        ] {
            let n = net.n_parts();
            if !table.eval(dp, &mut buf[..n]) {
                net.report(dp, &self.fluid, &mut buf[..n]);
            }
            for r in &buf[..n] {
                if k < outputs.len() {
                    outputs[k] = r.flow;
                }
                if k + 1 < outputs.len() {
                    outputs[k + 1] = r.lift;
                }
                k += 2;
            }
        }
        f_hyd + f_fr + f_bump
    }

    /// The model is stiff: the implicit Radau IIA (the engine caps its steps
    /// at a few sample intervals), with the analytic Jacobian.
    fn default_solver(&self) -> SolverChoice {
        SolverChoice::Radau5(SolverSettings {
            rtol: 1e-6,
            atol: 1e-9,
            ..SolverSettings::default()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::components::bleed_disc::{BleedDisc, DiscOpening};
    use crate::components::check_valve::{CheckValve, CheckValveParams};
    use crate::components::lugre::LuGreParams;
    use crate::components::oil::{BulkModulus, OilParams, ZERO_CELSIUS};
    use crate::components::orifice::Orifice;
    use crate::components::shim_stack_beam::{ShimDisc, ShimStack, ShimStackParams};
    use crate::components::valve_network::{ValvePart, ValveTopology};
    use crate::integrators::{OdeSystem, Radau5, Solver};

    fn check(seat: f64, lift: f64, preload: f64) -> ValvePart {
        ValvePart::CheckValve(
            CheckValve::new(&CheckValveParams {
                wire_diameter: 0.5e-3,
                active_coils: 3.0,
                radius_small: 4e-3,
                radius_large: 8e-3,
                youngs_modulus: 206e9,
                poisson_ratio: 0.33,
                preload_compression: preload,
                seat_diameter: seat,
                max_lift: lift,
                discharge_coefficient: 0.7,
            })
            .unwrap(),
        )
    }

    fn stack(thicknesses: &[f64], d: f64, clamp: f64, preload: f64) -> ValvePart {
        ValvePart::ShimStack(
            ShimStack::new(&ShimStackParams {
                discs: thicknesses
                    .iter()
                    .map(|&t| ShimDisc {
                        diameter: d,
                        thickness: t,
                    })
                    .collect(),
                clamp_diameter: clamp,
                youngs_modulus: 206e9,
                discharge_coefficient: 0.7,
                max_lift: 0.5e-3,
                preload_deflection: preload,
                thickness_rule: Default::default(),
                beam_widths: None,
            })
            .unwrap(),
        )
    }

    fn slots(n: u32, w: f64, t: f64) -> ValvePart {
        ValvePart::Disc(BleedDisc::new(DiscOpening::Slots { width: w }, t, n, 0.7, 12.0).unwrap())
    }

    /// A test damper of compact-car size (numbers chosen for plausible
    /// forces: ~300 N at 0.05 m/s and ~2.5 kN at 1.5 m/s in rebound).
    fn params(bulk: BulkModulus, intake_seat: f64, friction: bool) -> TwinTubeParams {
        let piston = ValveTopology::Parallel(vec![
            ValveTopology::Series(vec![
                ValveTopology::part(
                    "ports",
                    ValvePart::Orifice(Orifice::new(0.8, 4.0 * PI * 2.25e-6, 3e-3, 12.0).unwrap()),
                ),
                ValveTopology::Parallel(vec![
                    ValveTopology::part("bleed", slots(3, 2.5e-3, 0.2e-3)),
                    ValveTopology::part(
                        "rebound_stack",
                        stack(&[0.15e-3, 0.15e-3], 18e-3, 10e-3, 0.04e-3),
                    ),
                ]),
            ]),
            ValveTopology::reversed(ValveTopology::part(
                "compression_check",
                check(20e-3, 1.0e-3, 0.5e-3),
            )),
        ]);
        let base = ValveTopology::Parallel(vec![
            ValveTopology::part("bleed", slots(1, 0.8e-3, 0.2e-3)),
            ValveTopology::part(
                "compression_stack",
                stack(&[0.2e-3, 0.2e-3, 0.2e-3, 0.2e-3], 16e-3, 8e-3, 0.01e-3),
            ),
            ValveTopology::reversed(ValveTopology::part(
                "intake_check",
                check(intake_seat, 1.0e-3, 0.3e-3),
            )),
        ]);
        TwinTubeParams {
            piston_diameter: 32e-3,
            rod_diameter: 12.5e-3,
            rebound_length: 0.1,
            compression_length: 0.1,
            rebound_dead_volume: 5e-6,
            compression_dead_volume: 5e-6,
            reserve_volume: 2e-4,
            gas_volume: 1e-4,
            gas_pressure: 5e5,
            gas_polytropic_index: 1.0,
            atmospheric_pressure: 1.01325e5,
            oil: Oil::new(&OilParams {
                bulk_modulus: bulk,
                ..OilParams::default()
            })
            .unwrap(),
            oil_temperature: ZERO_CELSIUS + 40.0,
            piston_valve: ValveNetwork::new("piston_valve", &piston).unwrap(),
            base_valve: ValveNetwork::new("base_valve", &base).unwrap(),
            friction: if friction {
                Some(
                    LuGre::new(&LuGreParams {
                        bristle_stiffness: 1e6,
                        bristle_damping: 200.0,
                        viscous: 30.0,
                        coulomb: 40.0,
                        stiction: 60.0,
                        stribeck_velocity: 3e-3,
                        stribeck_exponent: 2.0,
                    })
                    .unwrap(),
                )
            } else {
                None
            },
            bump_stops: BumpStops::none(),
        }
    }

    fn boes() -> BulkModulus {
        BulkModulus::Boes {
            beta_ref: 1.5e9,
            p_ref: 1e7,
            beta_min: 1.5e6,
        }
    }

    fn model() -> TwinTube {
        TwinTube::new(params(boes(), 16e-3, true)).unwrap()
    }

    /// The model driven by an analytic stroke, with its Jacobian.
    struct Drive<'a, F: Fn(f64) -> (f64, f64)> {
        m: &'a TwinTube,
        stroke: F,
    }

    impl<F: Fn(f64) -> (f64, f64)> OdeSystem for Drive<'_, F> {
        fn dim(&self) -> usize {
            4
        }
        fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
            let (x, v) = (self.stroke)(t);
            self.m.derivatives(
                &ModelInput {
                    t,
                    x,
                    v,
                    u: 0.0,
                    ..Default::default()
                },
                y,
                dydt,
            );
        }
        fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut [f64]) -> bool {
            let (x, v) = (self.stroke)(t);
            self.m.jacobian(
                &ModelInput {
                    t,
                    x,
                    v,
                    u: 0.0,
                    ..Default::default()
                },
                y,
                jac,
            )
        }
    }

    struct Run {
        t: Vec<f64>,
        x: Vec<f64>,
        v: Vec<f64>,
        f: Vec<f64>,
        out: Vec<Vec<f64>>,
    }

    fn run(
        m: &TwinTube,
        stroke: impl Fn(f64) -> (f64, f64),
        t_end: f64,
        dt: f64,
        rtol: f64,
    ) -> Run {
        let n = (t_end / dt).round() as usize + 1;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let (x0, v0) = stroke(0.0);
        let mut y0 = [0.0; 4];
        m.initial_state(
            &ModelInput {
                t: 0.0,
                x: x0,
                v: v0,
                u: 0.0,
                ..Default::default()
            },
            &mut y0,
        );
        let mut solver = Radau5::new(SolverSettings {
            rtol,
            atol: 1e-12,
            h_max: dt,
            ..SolverSettings::default()
        })
        .unwrap();
        let mut ys = vec![[0.0; 4]; n];
        let mut sys = Drive { m, stroke: &stroke };
        solver
            .solve(&mut sys, &y0, &t, &mut |i, y| ys[i].copy_from_slice(y))
            .unwrap();
        let n_out = m.outputs().len();
        let mut r = Run {
            t: t.clone(),
            x: vec![0.0; n],
            v: vec![0.0; n],
            f: vec![0.0; n],
            out: vec![vec![0.0; n_out]; n],
        };
        for i in 0..n {
            let (x, v) = stroke(t[i]);
            r.x[i] = x;
            r.v[i] = v;
            r.f[i] = m.force(
                &ModelInput {
                    t: t[i],
                    x,
                    v,
                    u: 0.0,
                    ..Default::default()
                },
                &ys[i],
                &mut r.out[i],
            );
        }
        r
    }

    fn output_index(m: &TwinTube, name: &str) -> usize {
        m.outputs().iter().position(|(n, _)| n == name).unwrap()
    }

    #[test]
    fn at_rest_the_force_is_the_gas_force() {
        let m = model();
        let (_, a_rod) = m.areas();
        let y = m.equilibrium_state(0.0);
        assert!((y[0] - 5e5).abs() < 1e-6 && (y[1] - 5e5).abs() < 1e-6);
        let mut out = vec![0.0; m.outputs().len()];
        let f = m.force(&ModelInput::default(), &y, &mut out);
        assert!((f + a_rod * (5e5 - 1.01325e5)).abs() < 1e-6, "{f}");
        let mut d = [0.0; 4];
        m.derivatives(&ModelInput::default(), &y, &mut d);
        assert!(d.iter().all(|v| v.abs() < 1e-9), "{d:?}");
        // Away from x = 0 the equilibrium holds the same oil.
        let y = m.equilibrium_state(-0.05);
        assert!((m.oil_content_of(-0.05, &y) / m.oil_content() - 1.0).abs() < 1e-13);
        assert!(y[0] > 5e5);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let m = model();
        let cases = [
            (0.01, 0.8, [2.5e6, 6e5, 1.0e-4, 2e-5]),
            (-0.02, -1.2, [1.4e6, 3.0e6, 1.02e-4, -3e-5]),
            (0.0, 0.05, [7e5, 4.8e5, 0.99e-4, 1e-5]),
            (0.03, 1.5, [4e6, -2e4, 1.01e-4, 4e-5]), // cavitating compression chamber
        ];
        for (x, v, y) in cases {
            let input = ModelInput {
                t: 0.0,
                x,
                v,
                u: 0.0,
                ..Default::default()
            };
            let mut jac = [0.0; 16];
            assert!(m.jacobian(&input, &y, &mut jac));
            // Typical magnitudes of the states, to judge tiny entries.
            let scale = [1e6, 1e6, 1e-4, 1e-5];
            let mut fd = [0.0; 16];
            crate::model::central_difference_jacobian(&m, &input, &y, &scale, &mut fd);
            for j in 0..4 {
                for i in 0..4 {
                    let row: f64 = (0..4).map(|k| jac[i * 4 + k].abs() * scale[k]).sum();
                    let tol = 1e-5 * jac[i * 4 + j].abs() + 1e-7 * row / scale[j];
                    assert!(
                        (fd[i * 4 + j] - jac[i * 4 + j]).abs() <= tol,
                        "x {x} v {v}: J[{i}][{j}] = {} vs fd {}",
                        jac[i * 4 + j],
                        fd[i * 4 + j]
                    );
                }
            }
        }
    }

    #[test]
    fn quasi_static_gfba_gas_force_is_charge_pressure_times_rod_area() {
        // GFBA: compress and extend at 5 mm/s over +-40 mm with friction; the gas
        // force is the mean of the two branches at each stroke (friction and
        // valve forces cancel) and must be (p_gas(x) - p_atm) A_rod, with
        // p_gas following the compression of the gas by the rod.
        let m = model();
        let (_, a_rod) = m.areas();
        let s = 5e-3;
        let a = 0.04;
        let t_half = 2.0 * a / s;
        // x: +a -> -a (compression) -> +a (extension), smoothed corners.
        let stroke = move |t: f64| {
            let tt = t.rem_euclid(2.0 * t_half);
            if tt < t_half {
                (a - s * tt, -s)
            } else {
                (-a + s * (tt - t_half), s)
            }
        };
        let r = run(&m, stroke, 2.0 * t_half, 0.02, 1e-7);
        let n = r.t.len();
        let mut worst: f64 = 0.0;
        for i in (n / 8)..(3 * n / 8) {
            // Compression sample at x; the extension sample at the same x.
            let x = r.x[i];
            let j = n - 1 - i;
            assert!((r.x[j] - x).abs() < 1e-9);
            let gas_est = 0.5 * (r.f[i] + r.f[j]);
            let expected = -(m.quasi_static_gas_pressure(x) - 1.01325e5) * a_rod;
            worst = worst.max((gas_est / expected - 1.0).abs());
        }
        assert!(worst < 0.02, "{worst}");
        // Friction + valves open the loop: compression force below extension.
        assert!(r.f[n / 4] < r.f[3 * n / 4]);
    }

    #[test]
    fn oil_volume_is_conserved_over_a_long_run() {
        // 20 cycles of 40 mm at 3 Hz (0.75 m/s). The content is a nonlinear
        // invariant, so it holds to the solver's tolerance: with rtol 1e-7,
        // atol 1e-12 (the reserve state, in m^3) over ~13000 steps it stays
        // within 1e-11 m^3 (0.01 mm^3) of the 2.3e5 mm^3 of oil.
        let m = model();
        let (a, w) = (0.04, 2.0 * PI * 3.0);
        let stroke = move |t: f64| (-a * (w * t).cos(), a * w * (w * t).sin());
        let r = run(&m, stroke, 20.0 / 3.0, 5e-4, 1e-7);
        let k = output_index(&m, "oil_volume");
        let w0 = m.oil_content();
        let mut worst: f64 = 0.0;
        for o in &r.out {
            worst = worst.max((o[k] - w0).abs());
        }
        assert!(worst < 1e-11, "{worst:e} m^3 of {w0:e}");
    }

    fn cycle_energies(m: &TwinTube, r: &Run, from: usize, to: usize) -> (f64, f64, f64) {
        let (kp, kf) = (
            output_index(m, "power_dissipated_valves"),
            output_index(m, "force_friction"),
        );
        let (mut loop_area, mut fv, mut diss) = (0.0, 0.0, 0.0);
        for i in from..to {
            let dx = r.x[i + 1] - r.x[i];
            loop_area += 0.5 * (r.f[i] + r.f[i + 1]) * dx;
            let dt = r.t[i + 1] - r.t[i];
            fv += 0.5 * (r.f[i] * r.v[i] + r.f[i + 1] * r.v[i + 1]) * dt;
            let p = |j: usize| r.out[j][kp] + r.out[j][kf] * r.v[j];
            diss += 0.5 * (p(i) + p(i + 1)) * dt;
        }
        (loop_area, fv, diss)
    }

    #[test]
    fn energy_per_cycle_equals_the_loop_area_and_is_never_created() {
        let m = model();
        let (a, f) = (0.04, 2.0);
        let w = 2.0 * PI * f;
        let stroke = move |t: f64| (-a * (w * t).cos(), a * w * (w * t).sin());
        let dt = 2.5e-4;
        let r = run(&m, stroke, 3.0 / f, dt, 1e-8);
        let per = (1.0 / f / dt).round() as usize;
        let (from, to) = (per, 2 * per);
        let (loop_area, fv, diss) = cycle_energies(&m, &r, from, to);
        assert!(loop_area > 0.0);
        assert!((fv / loop_area - 1.0).abs() < 1e-3, "{fv} vs {loop_area}");
        assert!(
            (diss / loop_area - 1.0).abs() < 0.01,
            "{diss} vs {loop_area}"
        );
        let kp = output_index(&m, "power_dissipated_valves");
        for o in &r.out {
            assert!(o[kp] >= 0.0);
        }
    }

    #[test]
    fn stiff_oil_limit_matches_the_steady_flow_calculation() {
        // "Compressibility removed": beta = 1e13 Pa. 1e11 is not enough near
        // the reversals: the compression force rides on the small base flow
        // A_rod v, and 1.6e-4 m^3 of oil at 1e11 Pa still stores ~4 % of it
        // while the pressure ramps at 1.5e8 Pa/s.
        let m = TwinTube::new(params(BulkModulus::Constant(1e13), 16e-3, false)).unwrap();
        let (a, f) = (0.04, 1.5);
        let w = 2.0 * PI * f;
        let stroke = move |t: f64| (-a * (w * t).cos(), a * w * (w * t).sin());
        let r = run(&m, stroke, 1.5 / f, 2.5e-4, 1e-10);
        let n = r.t.len();
        let mut fmax: f64 = 0.0;
        let mut worst: f64 = 0.0;
        for i in n / 3..n {
            let (fs, _) = m.steady_flow_force(r.x[i], r.v[i]);
            fmax = fmax.max(fs.abs());
            worst = worst.max((r.f[i] - fs).abs());
        }
        assert!(fmax > 500.0, "{fmax}");
        assert!(worst < 2e-3 * fmax, "{worst} of {fmax}");
    }

    #[test]
    fn hysteresis_grows_with_frequency() {
        // Same peak velocity 0.3 m/s at 1 Hz and 12 Hz: the compressible oil
        // opens the force-velocity loop at high frequency.
        let m = model();
        let width = |f: f64| {
            let w = 2.0 * PI * f;
            let a = 0.3 / w;
            let stroke = move |t: f64| (-a * (w * t).cos(), a * w * (w * t).sin());
            let dt = 1.0 / f / 2000.0;
            let r = run(&m, stroke, 2.0 / f, dt, 1e-7);
            // Force at v = +0.15 m/s accelerating (x < 0) and decelerating (x > 0).
            let per = 2000;
            let (mut f_acc, mut f_dec) = (0.0, 0.0);
            for i in per..2 * per {
                if r.v[i] < 0.15 && r.v[i + 1] >= 0.15 {
                    f_acc = r.f[i];
                }
                if r.v[i] > 0.15 && r.v[i + 1] <= 0.15 {
                    f_dec = r.f[i];
                }
            }
            (f_acc - f_dec).abs()
        };
        let (lo, hi) = (width(1.0), width(12.0));
        assert!(hi > 2.0 * lo, "1 Hz: {lo} N, 12 Hz: {hi} N");
    }

    #[test]
    fn cavitation_is_reported_not_a_negative_pressure() {
        // A tiny base intake starves the compression chamber in rebound.
        let m = TwinTube::new(params(boes(), 1e-3, false)).unwrap();
        let (a, f) = (0.04, 3.0);
        let w = 2.0 * PI * f;
        let stroke = move |t: f64| (-a * (w * t).cos(), a * w * (w * t).sin());
        let r = run(&m, stroke, 2.0 / f, 2.5e-4, 1e-7);
        let (kc, kcav, kvoid, koil) = (
            output_index(&m, "p_compression"),
            output_index(&m, "cavitation"),
            output_index(&m, "void_volume"),
            output_index(&m, "oil_volume"),
        );
        let mut cavitated = false;
        for o in &r.out {
            assert!(o[kc] >= 1e3 && o[kc].is_finite());
            if o[kcav] == 1.0 {
                cavitated = true;
                assert!(o[kvoid] > 0.0);
            }
            assert!((o[koil] / m.oil_content() - 1.0).abs() < 1e-8);
        }
        assert!(cavitated);
    }

    #[test]
    fn tabulated_valves_match_the_exact_networks() {
        let m = model();
        let mut exact = [PartReport::default(); MAX_VALVE_PARTS];
        let mut tab = [PartReport::default(); MAX_VALVE_PARTS];
        for (net, table, reports, flow) in [
            (
                &m.p.piston_valve,
                &m.piston_table,
                &m.piston_reports,
                TwinTube::piston_flow as fn(&TwinTube, f64) -> (f64, f64),
            ),
            (
                &m.p.base_valve,
                &m.base_table,
                &m.base_reports,
                TwinTube::base_flow,
            ),
        ] {
            assert!(table.len() < 20_000, "{} nodes", table.len());
            let q_scale = net.flow(1e7, &m.fluid).0.abs();
            let q_max = net
                .flow(VALVE_TABLE_RANGE, &m.fluid)
                .0
                .abs()
                .max(net.flow(-VALVE_TABLE_RANGE, &m.fluid).0.abs());
            let n = net.n_parts();
            let (mut worst_q, mut worst_part) = (0.0_f64, 0.0_f64);
            for i in 0..4001 {
                let s = i as f64 / 4000.0;
                for dp in [1e-1 * 1e8_f64.powf(s), -1e-1 * 1e8_f64.powf(s)] {
                    let (q, _) = flow(&m, dp);
                    let (qe, _) = net.flow(dp, &m.fluid);
                    // In units of the table's tolerance.
                    let tol = 1e-13 * q_max + VALVE_TABLE_RTOL * qe.abs();
                    worst_q = worst_q.max((q - qe).abs() / tol);
                    net.report(dp, &m.fluid, &mut exact[..n]);
                    assert!(reports.eval(dp, &mut tab[..n]));
                    for (a, b) in exact[..n].iter().zip(&tab[..n]) {
                        worst_part = worst_part.max((a.flow - b.flow).abs() / q_scale);
                        assert!(b.lift >= 0.0, "{dp}: lift {}", b.lift);
                    }
                }
            }
            // The three-point acceptance test of an interval is no proof: allow 10x.
            assert!(worst_q < 10.0, "flow error {worst_q} times the tolerance");
            assert!(
                worst_part < 5e-5,
                "part flow error {worst_part} of full scale"
            );
            // Beyond the table: the exact network.
            assert_eq!(flow(&m, 2e8), net.flow(2e8, &m.fluid));
        }
    }

    #[test]
    fn outputs_name_every_valve_part() {
        let m = model();
        let names: Vec<String> = m.outputs().into_iter().map(|(n, _)| n).collect();
        for part in ["ports", "bleed", "rebound_stack", "compression_check"] {
            assert!(names.contains(&format!("piston.{part}.flow")));
            assert!(names.contains(&format!("piston.{part}.lift")));
        }
        for part in ["bleed", "compression_stack", "intake_check"] {
            assert!(names.contains(&format!("base.{part}.flow")));
        }
        // In rebound at speed the rebound stack lifts and the intake check opens.
        let y = [3e6, 4e5, 1.0e-4, 5e-5];
        let mut out = vec![0.0; names.len()];
        m.force(
            &ModelInput {
                t: 0.0,
                x: 0.0,
                v: 1.0,
                u: 0.0,
                ..Default::default()
            },
            &y,
            &mut out,
        );
        let get = |n: &str| out[names.iter().position(|s| s == n).unwrap()];
        assert!(get("piston.rebound_stack.lift") > 0.0);
        assert!(get("base.intake_check.lift") > 0.0);
        assert!(get("base.intake_check.flow") > 0.0);
        assert_eq!(get("piston.compression_check.flow"), 0.0);
    }

    #[test]
    fn runs_in_the_engine_like_the_direct_implicit_run() {
        use crate::engine::{simulate, InputRecord};
        let m = model();
        let (a, w) = (0.03, 2.0 * PI * 2.0);
        let stroke = move |t: f64| (-a * (w * t).cos(), a * w * (w * t).sin());
        let direct = run(&m, stroke, 0.25, 5e-4, 1e-8);
        let out = simulate(
            &m,
            &InputRecord::new(&direct.t, &direct.x, &direct.v, None),
            &SolverChoice::Auto,
            None,
        )
        .unwrap();
        assert_eq!(out.outputs.len(), m.outputs().len());
        let peak = direct.f.iter().fold(0.0f64, |a, f| a.max(f.abs()));
        for (fe, fd) in out.force.iter().zip(&direct.f) {
            assert!((fe - fd).abs() < 5e-3 * peak, "{fe} vs {fd}");
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        let mut p = params(boes(), 16e-3, false);
        p.rod_diameter = 40e-3;
        assert_eq!(TwinTube::new(p).unwrap_err().path, "twin_tube.rod_diameter");
        let mut p = params(boes(), 16e-3, false);
        p.gas_volume = 3e-4;
        assert_eq!(TwinTube::new(p).unwrap_err().path, "twin_tube.gas_volume");
        let mut p = params(boes(), 16e-3, false);
        p.gas_polytropic_index = 2.0;
        assert_eq!(
            TwinTube::new(p).unwrap_err().path,
            "twin_tube.gas_polytropic_index"
        );
    }
}
