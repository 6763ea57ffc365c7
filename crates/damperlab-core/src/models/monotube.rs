//! The monotube damper of seed 004 (Skačkauskas et al., §3.1, Eq. 1-11).
//!
//! # Layout
//!
//! A piston of diameter `D_p` (bore area `S2 = A_pt`) on a rod of diameter `d`
//! (`A_rod`) splits the tube into the **rebound chamber** 1 (rod side, annulus
//! `S1 = A_pt − A_rod`) and the **compression chamber** 2; a **floating
//! piston** of area `S3` (the gas chamber's bore) separates chamber 2 from the
//! **gas chamber** 3. With `x` the stroke (positive in extension; seed 004's
//! `x1 = −x`) and `x2` the floating piston's travel towards the gas:
//!
//! - `V1 = S1 (L1 − x)`, `V2 = S2 (L2 + x) + S3 x2`, `V3 = S3 L3 − S3 x2`
//!   (the chamber heights `L1, L2, L3` at `x = 0`, Table 2);
//!
//! # Flows from chamber 1 to chamber 2
//!
//! - `Q1`: the main piston ports through the shim valves (Eq. 4 with the
//!   opening of Eq. 17-18): the rebound stack passes `p1 > p2`, the
//!   compression stack `p2 > p1`. Each path is its ports `A_s` in series with
//!   the valve curtain `A_v(Δp) = 2π a1 (y1 − y0)`: `1/A² = 1/A_s² + 1/A_v²`,
//!   `Q = C_d A sqrt(2|Δp|/ρ)` (Eq. 4 with Bernoulli's factor 2; a regularised
//!   root below the transition pressure as in
//!   [`crate::components::orifice::Orifice`]). The lift comes
//!   from a force-method lift table ([`LiftTable`], seed 004 §3.2) or from the
//!   trapezoidal beam ([`ShimStack`]), chosen per stack.
//! - `Q2`: the additional (bleed) orifices, both ways (Eq. 4).
//! - `Q3`: the variable needle orifice, `A3 = (π/4) d_b² (1 − (1 − n_c/(2 M_c))²)`
//!   (Eq. 8), with its own discharge coefficients for compression and rebound
//!   (seed 004: 0.65 and 0.48).
//! - `Q4`: leakage past the piston band, `(Δp b³/(12 η l) + ẋ b/2) π D_p`
//!   (Eq. 5, [`AnnularGap`]).
//!
//! Oil density and viscosity follow the temperature (Eq. 6-7, [`Oil`]).
//!
//! # Pressures (Eq. 1-3)
//!
//! Eq. 1-2 are `dp/dt = E/V (Q_in − dV/dt)`. They are integrated in the form
//! that keeps the oil exactly: with `W = V·exp(Φ(p))` the oil's volume at the
//! gas charge pressure (`Φ' = 1/E`, [`CompressionLaw`]) and `w = r̄ Q` the flow
//! counted the same way, `dp_i/dt = E(p_i)/V_i (±w e^{−Φ(p_i)} − dV_i/dt)`;
//! `V1 e^{Φ(p1)} + V2 e^{Φ(p2)}` is an invariant (output `oil_volume`). For the
//! pressures seed 004 uses (bars to tens of bars) `e^{−Φ} = 1` to 0.1 %, so
//! this is Eq. 1-2. The gas is adiabatic (Eq. 3), whose integral is
//! `p3 = p30 (V30/V3)^γ`: it is algebraic in `x2`. A chamber pressure below
//! the oil's vapour pressure is clamped there for the flows and the force.
//!
//! # Floating piston (Eq. 9)
//!
//! `m2 ẍ2 = S3 (p2 − p3) − F_f2 tanh(ẋ2/v_s)`. Seed 004 writes the friction
//! against `ẋ2 − ẋ1` and adds `−m2 g`; in the tube's frame the seal slides at
//! `ẋ2`, and gravity (`m2 g/S3`, a few hundred pascals) is left out.
//!
//! # Force (Eq. 10-11) and the load cell
//!
//! Eq. 11 is the force on the main piston and rod,
//! `F = m1 ẍ1 − S1 p1 + S2 p2 + F_f1 sign(ẋ1) + m1 g` (compression positive).
//! On seed 004's stand (Fig. 5a) the rod hangs from the load cell and the body
//! is driven: the piston does not accelerate (`m1 ẍ1 = 0`) and `m1 g` is the
//! tare zeroed before the test. Adding the atmosphere on the rod's outer end
//! (Eq. 11 has absolute pressures on both faces, which counts the rod area
//! twice), the load cell reads, in damperlab's sign (tension positive),
//!
//! `F = S1 p1 − S2 p2 + A_rod p_atm + F_f1 tanh(ẋ/v_s)`.
//!
//! At rest `F = −A_rod (p − p_atm)`: the gas force pushes the rod out.
//!
//! # Numerics
//!
//! States `[p1, p2, x2, ẋ2]`. The floating piston on the oil column is a
//! stiff oscillator (`sqrt(E S3²/(V2 m2))` is 10⁴ rad/s): the default solver
//! is the implicit Radau IIA, with the Jacobian of [`Monotube::jacobian`]
//! (analytic but for the valve-flow slope, a central difference in `Δp`).

use crate::components::annular_gap::AnnularGap;
use crate::components::gas_charge::PolytropicCharge;
use crate::components::oil::{CompressionLaw, FluidProperties, Oil};
use crate::components::orifice::{check_cd, regularized_root, transition_pressure};
use crate::components::shim_stack_beam::ShimStack;
use crate::components::shim_stack_force::LiftTable;
use crate::engine::SolverChoice;
use crate::integrators::SolverSettings;
use crate::model::{DamperModel, ModelInput};
use crate::param::{non_negative, positive, ParamError};
use std::f64::consts::PI;

/// Transition Reynolds number of the ports, needle and bleeds.
const TRANSITION_REYNOLDS: f64 = 12.0;

/// Where a valve's lift comes from.
#[derive(Debug, Clone)]
pub enum ValveLift {
    /// A force-method lift table (seed 004 §3.2).
    ForceMethod(LiftTable),
    /// The trapezoidal beam (seed 000 Eq. 6-11).
    Beam(ShimStack),
}

impl ValveLift {
    /// Curtain area (m²) at `dp` (Pa, ≥ 0 opens).
    #[inline]
    pub fn area(&self, dp: f64) -> f64 {
        match self {
            ValveLift::ForceMethod(t) => t.area(dp),
            ValveLift::Beam(s) => s.effective_area(dp),
        }
    }

    /// Lift (m) at `dp`.
    #[inline]
    pub fn lift(&self, dp: f64) -> f64 {
        match self {
            ValveLift::ForceMethod(t) => t.lift_and_slope(dp).0,
            ValveLift::Beam(s) => s.lift(dp),
        }
    }
}

/// One shim valve of the main piston.
#[derive(Debug, Clone)]
pub struct MonotubeValve {
    /// The stack's lift.
    pub lift: ValveLift,
    /// Port area `A_s` feeding the stack, m².
    pub port_area: f64,
    /// Discharge coefficient of the path.
    pub discharge_coefficient: f64,
}

/// The variable needle orifice (Eq. 8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Needle {
    /// Orifice diameter `d_b`, m.
    pub diameter: f64,
    /// Click setting `n_c` (0: closed).
    pub clicks: f64,
    /// Clicks from closed to fully open `M_c`.
    pub max_clicks: f64,
    /// Discharge coefficient in compression (flow 2 → 1).
    pub cd_compression: f64,
    /// Discharge coefficient in rebound (flow 1 → 2).
    pub cd_rebound: f64,
}

impl Needle {
    /// Open area of Eq. 8, `(π/4) d_b² (1 − (1 − n_c/(2 M_c))²)`, m².
    pub fn area(&self) -> f64 {
        needle_area(self.diameter, self.clicks, self.max_clicks)
    }
}

/// Eq. 8: open area (m²) of a blunt-needle orifice of diameter `d` (m) at
/// `clicks` of `max_clicks`.
pub fn needle_area(d: f64, clicks: f64, max_clicks: f64) -> f64 {
    let s = 1.0 - clicks / (2.0 * max_clicks);
    0.25 * PI * d * d * (1.0 - s * s)
}

/// Build-sheet parameters of a monotube damper.
#[derive(Debug, Clone)]
pub struct MonotubeParams {
    /// Piston diameter `D_p`, m.
    pub piston_diameter: f64,
    /// Rod diameter, m.
    pub rod_diameter: f64,
    /// Gas chamber (floating piston) diameter, m.
    pub gas_chamber_diameter: f64,
    /// Rebound chamber height at `x = 0`, m.
    pub rebound_length: f64,
    /// Compression chamber height at `x = 0`, m.
    pub compression_length: f64,
    /// Gas chamber height at `x = 0`, m.
    pub gas_length: f64,
    /// Absolute pressure of every chamber at `x = 0` and rest, Pa.
    pub gas_pressure: f64,
    /// Adiabatic index γ of the gas (1.4 for nitrogen).
    pub gas_adiabatic_index: f64,
    /// Atmospheric pressure, Pa.
    pub atmospheric_pressure: f64,
    /// The oil.
    pub oil: Oil,
    /// Oil temperature, K.
    pub oil_temperature: f64,
    /// Rebound shim valve (flow 1 → 2).
    pub rebound_valve: MonotubeValve,
    /// Compression shim valve (flow 2 → 1).
    pub compression_valve: MonotubeValve,
    /// Additional (bleed) orifice area, m² (0: none).
    pub bleed_area: f64,
    /// Its discharge coefficient.
    pub bleed_discharge_coefficient: f64,
    /// The needle orifice; `None` for none.
    pub needle: Option<Needle>,
    /// The piston band gap (Eq. 5); `None` for no leakage.
    pub band_gap: Option<AnnularGap>,
    /// Main piston (rod guide and band) friction `F_f1`, N.
    pub piston_friction: f64,
    /// Floating piston mass `m2`, kg.
    pub floating_piston_mass: f64,
    /// Floating piston friction `F_f2`, N.
    pub floating_piston_friction: f64,
    /// Velocity scale of the friction's `tanh`, m/s.
    pub friction_smoothing_velocity: f64,
}

/// The monotube damper model.
#[derive(Debug, Clone)]
pub struct Monotube {
    p: MonotubeParams,
    a_pt: f64,
    a_rod: f64,
    a_ann: f64,
    s3: f64,
    v1_min: f64,
    v2_min: f64,
    gas: PolytropicCharge,
    law: CompressionLaw,
    fluid: FluidProperties,
    p_vap: f64,
    phi_vap: f64,
    oil_total: f64,
    needle_area: f64,
    dp_tr: [f64; 4],
}

/// The flows of one evaluation, m³/s from chamber 1 to chamber 2.
#[derive(Debug, Clone, Copy, Default)]
struct Flows {
    rebound_valve: f64,
    compression_valve: f64,
    bleed: f64,
    needle: f64,
    leakage: f64,
}

impl Flows {
    fn total(&self) -> f64 {
        self.rebound_valve + self.compression_valve + self.bleed + self.needle + self.leakage
    }
}

#[derive(Debug, Clone, Copy)]
struct Eval {
    v1: f64,
    v2: f64,
    dv1: f64,
    dv2: f64,
    p1: f64,
    p2: f64,
    p3: f64,
    phi1: (f64, f64, f64),
    phi2: (f64, f64, f64),
    w: f64,
    flows: Flows,
}

fn cd_path(path: &str, cd: f64) -> Result<f64, ParamError> {
    check_cd(path, cd)
}

impl Monotube {
    /// Validates the parameters and builds the model.
    pub fn new(p: MonotubeParams) -> Result<Self, ParamError> {
        let d = positive("monotube.piston_diameter", p.piston_diameter, "m")?;
        let dr = positive("monotube.rod_diameter", p.rod_diameter, "m")?;
        if dr >= d {
            return Err(ParamError::new(
                "monotube.rod_diameter",
                dr,
                "m",
                &format!("must be below monotube.piston_diameter ({d} m)"),
            ));
        }
        let dg = positive("monotube.gas_chamber_diameter", p.gas_chamber_diameter, "m")?;
        let l1 = positive("monotube.rebound_length", p.rebound_length, "m")?;
        let l2 = positive("monotube.compression_length", p.compression_length, "m")?;
        let l3 = positive("monotube.gas_length", p.gas_length, "m")?;
        positive(
            "monotube.atmospheric_pressure",
            p.atmospheric_pressure,
            "Pa",
        )?;
        let p0 = positive("monotube.gas_pressure", p.gas_pressure, "Pa")?;
        let p_vap = p.oil.vapour_pressure();
        if p0 <= p_vap {
            return Err(ParamError::new(
                "monotube.gas_pressure",
                p0,
                "Pa",
                &format!("must be above the oil's vapour pressure ({p_vap} Pa)"),
            ));
        }
        let gamma = p.gas_adiabatic_index;
        if !(gamma.is_finite() && (1.0..=1.67).contains(&gamma)) {
            return Err(ParamError::new(
                "monotube.gas_adiabatic_index",
                gamma,
                "",
                "must be >= 1 and <= 1.67",
            ));
        }
        let s3 = PI * dg * dg / 4.0;
        let gas = PolytropicCharge::new(p0, s3 * l3, gamma)?;
        let t = positive("monotube.oil_temperature", p.oil_temperature, "K")?;
        for (name, v) in [
            ("rebound_valve", &p.rebound_valve),
            ("compression_valve", &p.compression_valve),
        ] {
            positive(&format!("monotube.{name}.port_area"), v.port_area, "m^2")?;
            cd_path(
                &format!("monotube.{name}.discharge_coefficient"),
                v.discharge_coefficient,
            )?;
        }
        non_negative("monotube.bleed_area", p.bleed_area, "m^2")?;
        if p.bleed_area > 0.0 {
            cd_path(
                "monotube.bleed_discharge_coefficient",
                p.bleed_discharge_coefficient,
            )?;
        }
        let needle_area = match &p.needle {
            None => 0.0,
            Some(n) => {
                positive("monotube.needle.diameter", n.diameter, "m")?;
                let mc = positive("monotube.needle.max_clicks", n.max_clicks, "")?;
                if !(n.clicks.is_finite() && n.clicks >= 0.0 && n.clicks <= mc) {
                    return Err(ParamError::new(
                        "monotube.needle.clicks",
                        n.clicks,
                        "",
                        &format!("must be >= 0 and <= needle.max_clicks ({mc})"),
                    ));
                }
                cd_path("monotube.needle.cd_compression", n.cd_compression)?;
                cd_path("monotube.needle.cd_rebound", n.cd_rebound)?;
                n.area()
            }
        };
        non_negative("monotube.piston_friction", p.piston_friction, "N")?;
        positive(
            "monotube.floating_piston_mass",
            p.floating_piston_mass,
            "kg",
        )?;
        non_negative(
            "monotube.floating_piston_friction",
            p.floating_piston_friction,
            "N",
        )?;
        positive(
            "monotube.friction_smoothing_velocity",
            p.friction_smoothing_velocity,
            "m/s",
        )?;
        let law = CompressionLaw::new(p.oil.bulk_modulus_law(), p0, p_vap, 1e9)?;
        let fluid = p.oil.properties(t);
        let a_pt = PI * d * d / 4.0;
        let a_rod = PI * dr * dr / 4.0;
        let a_ann = a_pt - a_rod;
        let v10 = a_ann * l1;
        let v20 = a_pt * l2;
        let dh = |area: f64| (4.0 * area / PI).sqrt();
        let tr = |cd: f64, area: f64| {
            if area > 0.0 {
                transition_pressure(cd, dh(area), TRANSITION_REYNOLDS, &fluid)
            } else {
                1.0
            }
        };
        let dp_tr = [
            tr(
                p.rebound_valve.discharge_coefficient,
                p.rebound_valve.port_area,
            ),
            tr(
                p.compression_valve.discharge_coefficient,
                p.compression_valve.port_area,
            ),
            tr(p.bleed_discharge_coefficient.max(0.1), p.bleed_area),
            tr(
                p.needle.map_or(0.6, |n| n.cd_rebound.min(n.cd_compression)),
                needle_area,
            ),
        ];
        let phi_vap = law.log_density_ratio(p_vap).0;
        Ok(Self {
            a_pt,
            a_rod,
            a_ann,
            s3,
            v1_min: 1e-3 * v10,
            v2_min: 1e-3 * v20,
            gas,
            law,
            fluid,
            p_vap,
            phi_vap,
            oil_total: v10 + v20,
            needle_area,
            dp_tr,
            p,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &MonotubeParams {
        &self.p
    }

    /// `(S2 = A_pt, A_rod, S3)`, m².
    pub fn areas(&self) -> (f64, f64, f64) {
        (self.a_pt, self.a_rod, self.s3)
    }

    /// Oil properties at the model's temperature (Eq. 6-7).
    pub fn fluid(&self) -> &FluidProperties {
        &self.fluid
    }

    /// Needle area of Eq. 8, m².
    pub fn needle_area(&self) -> f64 {
        self.needle_area
    }

    /// Oil content (volume at the charge pressure), m³.
    pub fn oil_content(&self) -> f64 {
        self.oil_total
    }

    #[inline]
    fn volumes(&self, x: f64, v: f64, x2: f64, v2: f64) -> (f64, f64, f64, f64) {
        let v1 = self.a_ann * (self.p.rebound_length - x);
        let v2v = self.a_pt * (self.p.compression_length + x) + self.s3 * x2;
        let (v1, dv1) = if v1 > self.v1_min {
            (v1, -self.a_ann * v)
        } else {
            (self.v1_min, 0.0)
        };
        let (v2v, dv2) = if v2v > self.v2_min {
            (v2v, self.a_pt * v + self.s3 * v2)
        } else {
            (self.v2_min, 0.0)
        };
        (v1, v2v, dv1, dv2)
    }

    /// Gas pressure (Pa) at floating-piston travel `x2` (m).
    #[inline]
    pub fn gas_pressure(&self, x2: f64) -> f64 {
        let v3 = (self.gas.v0() - self.s3 * x2).max(0.01 * self.gas.v0());
        self.gas.pressure(v3)
    }

    #[inline]
    fn orifice(&self, cd_area: f64, dp: f64, dp_tr: f64) -> f64 {
        if cd_area <= 0.0 {
            return 0.0;
        }
        cd_area * (2.0 / self.fluid.density).sqrt() * regularized_root(dp, dp_tr).0
    }

    #[inline]
    fn valve_flow(&self, v: &MonotubeValve, dp: f64, dp_tr: f64) -> f64 {
        // dp >= 0 opens this valve.
        let av = v.lift.area(dp.max(0.0));
        if av <= 0.0 {
            return 0.0;
        }
        let a = av * v.port_area / (av * av + v.port_area * v.port_area).sqrt();
        self.orifice(v.discharge_coefficient * a, dp.max(0.0), dp_tr)
    }

    fn flows(&self, dp: f64, v: f64) -> Flows {
        let mut f = Flows {
            rebound_valve: self.valve_flow(&self.p.rebound_valve, dp, self.dp_tr[0]),
            compression_valve: -self.valve_flow(&self.p.compression_valve, -dp, self.dp_tr[1]),
            ..Flows::default()
        };
        if self.p.bleed_area > 0.0 {
            f.bleed = self.orifice(
                self.p.bleed_discharge_coefficient * self.p.bleed_area,
                dp,
                self.dp_tr[2],
            );
        }
        if let Some(n) = &self.p.needle {
            let cd = if dp >= 0.0 {
                n.cd_rebound
            } else {
                n.cd_compression
            };
            f.needle = self.orifice(cd * self.needle_area, dp, self.dp_tr[3]);
        }
        if let Some(g) = &self.p.band_gap {
            f.leakage = g.flow(dp, v, &self.fluid);
        }
        f
    }

    #[inline]
    fn eval(&self, x: f64, v: f64, y: &[f64]) -> Eval {
        let (v1, v2, dv1, dv2) = self.volumes(x, v, y[2], y[3]);
        let p1 = y[0].max(self.p_vap);
        let p2 = y[1].max(self.p_vap);
        let phi1 = self.law.log_density_ratio(y[0]);
        let phi2 = self.law.log_density_ratio(y[1]);
        let r1 = phi1.0.max(self.phi_vap).exp();
        let r2 = phi2.0.max(self.phi_vap).exp();
        let flows = self.flows(p1 - p2, v);
        let w = 0.5 * (r1 + r2) * flows.total();
        Eval {
            v1,
            v2,
            dv1,
            dv2,
            p1,
            p2,
            p3: self.gas_pressure(y[2]),
            phi1,
            phi2,
            w,
            flows,
        }
    }

    /// The Jacobian `∂(dy/dt)/∂y` (row-major, 4×4) at `input`, `y`:
    /// analytic in every term but the slope of the total valve flow
    /// `dQ/dΔp`, which is the central difference of the flows alone over
    /// `Δp ± 1e-6·max(|Δp|, 100 Pa)` (two flow evaluations, against the four
    /// right-hand sides of a finite-difference Jacobian; the lift tables are
    /// piecewise linear, so an exact slope would jump at every table node
    /// anyway). Returns `true`.
    pub fn jacobian(&self, input: &ModelInput, y: &[f64], jac: &mut [f64]) -> bool {
        let e = self.eval(input.x, input.v, y);
        jac.iter_mut().for_each(|j| *j = 0.0);
        let dp = e.p1 - e.p2;
        let delta = 1e-6 * dp.abs().max(100.0);
        let q = e.flows.total();
        let dq = (self.flows(dp + delta, input.v).total()
            - self.flows(dp - delta, input.v).total())
            / (2.0 * delta);
        // Clamps at the vapour pressure: no slope of the clamped pressure.
        let c1 = if y[0] > self.p_vap { 1.0 } else { 0.0 };
        let c2 = if y[1] > self.p_vap { 1.0 } else { 0.0 };
        let r1 = e.phi1.0.max(self.phi_vap).exp();
        let r2 = e.phi2.0.max(self.phi_vap).exp();
        let dr1 = if e.phi1.0 > self.phi_vap {
            r1 * e.phi1.1
        } else {
            0.0
        };
        let dr2 = if e.phi2.0 > self.phi_vap {
            r2 * e.phi2.1
        } else {
            0.0
        };
        let rbar = 0.5 * (r1 + r2);
        // w = r̄ Q(p1 − p2).
        let dw_d1 = 0.5 * dr1 * q + rbar * dq * c1;
        let dw_d2 = 0.5 * dr2 * q - rbar * dq * c2;
        // dp1/dt = N1/D1, N1 = −w e^{−Φ1} − dV1/dt, D1 = V1 Φ1'.
        let (g1, g2) = ((-e.phi1.0).exp(), (-e.phi2.0).exp());
        let (n1, d1) = (-e.w * g1 - e.dv1, e.v1 * e.phi1.1);
        jac[0] = (-dw_d1 * g1 + e.w * g1 * e.phi1.1) / d1 - n1 * e.v1 * e.phi1.2 / (d1 * d1);
        jac[1] = -dw_d2 * g1 / d1;
        // dp2/dt = N2/D2, N2 = w e^{−Φ2} − dV2/dt, D2 = V2 Φ2'; V2 and dV2/dt
        // move with x2 and ẋ2 unless V2 sits on its floor.
        let (n2, d2) = (e.w * g2 - e.dv2, e.v2 * e.phi2.1);
        let v2_free = self.a_pt * (self.p.compression_length + input.x) + self.s3 * y[2];
        let moving = if v2_free > self.v2_min { 1.0 } else { 0.0 };
        jac[4] = dw_d1 * g2 / d2;
        jac[5] = (dw_d2 * g2 - e.w * g2 * e.phi2.1) / d2 - n2 * e.v2 * e.phi2.2 / (d2 * d2);
        jac[6] = -moving * n2 * self.s3 * e.phi2.1 / (d2 * d2);
        jac[7] = -moving * self.s3 / d2;
        // dx2/dt = ẋ2.
        jac[11] = 1.0;
        // m2 dẋ2/dt = S3 (p2 − p3(x2)) − F_f2 tanh(ẋ2/v_s).
        let m2 = self.p.floating_piston_mass;
        let v3_free = self.gas.v0() - self.s3 * y[2];
        let dp3_dx2 = if v3_free > 0.01 * self.gas.v0() {
            -self.s3 * self.gas.dpressure_dvolume(v3_free)
        } else {
            0.0
        };
        let vs = self.p.friction_smoothing_velocity;
        let th = (y[3] / vs).tanh();
        jac[13] = self.s3 * c2 / m2;
        jac[14] = -self.s3 * dp3_dx2 / m2;
        jac[15] = -self.p.floating_piston_friction * (1.0 - th * th) / vs / m2;
        true
    }

    /// Oil content of state `y` at stroke `x`, m³.
    pub fn oil_content_of(&self, x: f64, y: &[f64]) -> f64 {
        let (v1, v2, _, _) = self.volumes(x, 0.0, y[2], y[3]);
        v1 * self.law.log_density_ratio(y[0]).0.exp()
            + v2 * self.law.log_density_ratio(y[1]).0.exp()
    }

    /// The rest state at stroke `x`: all pressures equal, the oil content kept.
    pub fn equilibrium_state(&self, x: f64) -> [f64; 4] {
        let content = |x2: f64| {
            let p = self.gas_pressure(x2);
            self.oil_content_of(x, &[p, p, x2, 0.0]) - self.oil_total
        };
        // content increases with x2 (more oil room, and more pressure).
        let span = 0.99 * self.p.gas_length;
        let (mut lo, mut hi) = (-span, span);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if content(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let x2 = 0.5 * (lo + hi);
        let p = self.gas_pressure(x2);
        [p, p, x2, 0.0]
    }

    /// Quasi-static gas pressure (Pa) at stroke `x`.
    pub fn quasi_static_gas_pressure(&self, x: f64) -> f64 {
        self.equilibrium_state(x)[0]
    }
}

impl DamperModel for Monotube {
    fn kind(&self) -> &'static str {
        "monotube"
    }

    fn n_states(&self) -> usize {
        4
    }

    fn state_names(&self) -> Vec<String> {
        [
            "p_rebound",
            "p_compression",
            "floating_piston_x",
            "floating_piston_v",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    }

    fn outputs(&self) -> Vec<(String, String)> {
        [
            ("p_rebound", "Pa"),
            ("p_compression", "Pa"),
            ("p_gas", "Pa"),
            ("floating_piston_x", "m"),
            ("flow_rebound_valve", "m^3/s"),
            ("flow_compression_valve", "m^3/s"),
            ("flow_bleed", "m^3/s"),
            ("flow_needle", "m^3/s"),
            ("flow_leakage", "m^3/s"),
            ("lift_rebound", "m"),
            ("lift_compression", "m"),
            ("oil_volume", "m^3"),
            ("force_friction", "N"),
            ("power_dissipated", "W"),
        ]
        .iter()
        .map(|(n, u)| (n.to_string(), u.to_string()))
        .collect()
    }

    fn initial_state(&self, input: &ModelInput, y: &mut [f64]) {
        y.copy_from_slice(&self.equilibrium_state(input.x));
    }

    fn derivatives(&self, input: &ModelInput, y: &[f64], dydt: &mut [f64]) {
        let e = self.eval(input.x, input.v, y);
        dydt[0] = (-e.w * (-e.phi1.0).exp() - e.dv1) / (e.v1 * e.phi1.1);
        dydt[1] = (e.w * (-e.phi2.0).exp() - e.dv2) / (e.v2 * e.phi2.1);
        dydt[2] = y[3];
        let ff2 =
            self.p.floating_piston_friction * (y[3] / self.p.friction_smoothing_velocity).tanh();
        dydt[3] = (self.s3 * (e.p2 - e.p3) - ff2) / self.p.floating_piston_mass;
    }

    fn jacobian(&self, input: &ModelInput, y: &[f64], jac: &mut [f64]) -> bool {
        Monotube::jacobian(self, input, y, jac)
    }

    fn force(&self, input: &ModelInput, y: &[f64], out: &mut [f64]) -> f64 {
        let e = self.eval(input.x, input.v, y);
        let ff1 = self.p.piston_friction * (input.v / self.p.friction_smoothing_velocity).tanh();
        let ff2 =
            self.p.floating_piston_friction * (y[3] / self.p.friction_smoothing_velocity).tanh();
        let dp = e.p1 - e.p2;
        let f = &e.flows;
        // Every flow from 1 to 2 (the band's drag flow too) drops dp.
        let power = dp * f.total() + ff1 * input.v + ff2 * y[3];
        if out.len() >= 14 {
            out[0] = e.p1;
            out[1] = e.p2;
            out[2] = e.p3;
            out[3] = y[2];
            out[4] = f.rebound_valve;
            out[5] = f.compression_valve;
            out[6] = f.bleed;
            out[7] = f.needle;
            out[8] = f.leakage;
            out[9] = self.p.rebound_valve.lift.lift(dp.max(0.0));
            out[10] = self.p.compression_valve.lift.lift((-dp).max(0.0));
            out[11] = self.oil_content_of(input.x, y);
            out[12] = ff1;
            out[13] = power;
        }
        self.a_ann * e.p1 - self.a_pt * e.p2 + self.a_rod * self.p.atmospheric_pressure + ff1
    }

    fn default_solver(&self) -> SolverChoice {
        SolverChoice::Radau5(SolverSettings {
            rtol: 3e-5,
            atol: 1e-6,
            ..SolverSettings::default()
        })
    }
}
