//! Gas charges: polytropic compression, and the ideal gas with a thermal time
//! constant.
//!
//! # Polytropic charge ([`PolytropicCharge`])
//!
//! A charge at absolute pressure `p0` in volume `V0` follows
//! `p(V) = p0·(V0/V)^n`, `dp/dV = −n·p/V`, with `n = 1` isothermal and
//! `n = γ` adiabatic (seed 004 Eq. 3 is its rate form, `dp/dt = −γ p/V · dV/dt`).
//! Given its mass instead, `p0 = m R T0 / V0`. The volume is kept above 1 % of
//! `V0`, so an impossible compression gives a large but finite pressure.
//!
//! # Ideal gas with a thermal time constant ([`ThermalGas`], seed 003 Eq. 2-5)
//!
//! After Els & Grobbelaar (1999), as used by seed 003 for the accumulators of a
//! hydropneumatic unit. With specific volume `v = V/m`:
//!
//! - Eq. 2, ideal gas: `p = m R T / V = R T / v`;
//! - Eq. 3, energy balance with Newtonian heat exchange to a wall at `T_0`:
//!   `dT/dt = (T_0 − T)/τ − (T/c_v)·(∂p/∂T)_v·dv/dt`;
//! - Eq. 4, ideal gas: `(∂p/∂T)_v = R/v`;
//! - Eq. 5, substituted: `dT/dt = (T_0 − T)/τ − (R T)/(c_v V)·dV/dt`,
//!   i.e. `dT/dt = (T_0 − T)/τ − (γ − 1)·(T/V)·dV/dt` since `R/c_v = γ − 1`.
//!
//! `R` is the specific gas constant (J/(kg·K)), `c_v` the specific heat at
//! constant volume and `τ` the thermal time constant (seed 003 measured 4.8 s
//! on its accumulators). A fast compression follows the adiabat (`p V^γ`
//! constant, the temperature rises); holding the volume, the gas cools to `T_0`
//! with time constant `τ` and the pressure relaxes to the isotherm. The
//! component holds no state: the model keeps `T` (and `V`, or what sets it) in
//! its state vector and asks the component for `p` and `dT/dt`.
//!
//! Nitrogen: `R = 296.8 J/(kg·K)`, `c_v = 5/2·R = 742 J/(kg·K)`, `γ = 1.4`.

use crate::param::{positive, ParamError};

/// Specific gas constant of nitrogen, J/(kg·K).
pub const NITROGEN_GAS_CONSTANT: f64 = 296.8;

/// Specific heat of nitrogen at constant volume (diatomic ideal gas, 5/2·R), J/(kg·K).
pub const NITROGEN_CV: f64 = 2.5 * NITROGEN_GAS_CONSTANT;

/// A polytropic gas charge `p V^n = const`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolytropicCharge {
    p0: f64,
    v0: f64,
    n: f64,
}

fn check_index(n: f64) -> Result<f64, ParamError> {
    if n.is_finite() && (1.0..=1.67).contains(&n) {
        Ok(n)
    } else {
        Err(ParamError::new(
            "gas.polytropic_index",
            n,
            "",
            "must be from 1 (isothermal) to 1.67",
        ))
    }
}

impl PolytropicCharge {
    /// `p0` absolute pressure (Pa) at volume `v0` (m³), index `n` in [1, 1.67].
    pub fn new(p0: f64, v0: f64, n: f64) -> Result<Self, ParamError> {
        Ok(Self {
            p0: positive("gas.pressure", p0, "Pa")?,
            v0: positive("gas.volume", v0, "m^3")?,
            n: check_index(n)?,
        })
    }

    /// A charge of `mass` (kg) of a gas with specific gas constant `r`
    /// (J/(kg·K)) at `temperature` (K) in `v0` (m³).
    pub fn from_mass(
        mass: f64,
        r: f64,
        temperature: f64,
        v0: f64,
        n: f64,
    ) -> Result<Self, ParamError> {
        let m = positive("gas.mass", mass, "kg")?;
        let r = positive("gas.gas_constant", r, "J/(kg*K)")?;
        let t = positive("gas.temperature", temperature, "K")?;
        let v0 = positive("gas.volume", v0, "m^3")?;
        Ok(Self {
            p0: m * r * t / v0,
            v0,
            n: check_index(n)?,
        })
    }

    /// Pressure at the reference volume, Pa.
    pub fn p0(&self) -> f64 {
        self.p0
    }

    /// Reference volume, m³.
    pub fn v0(&self) -> f64 {
        self.v0
    }

    /// Polytropic index.
    pub fn index(&self) -> f64 {
        self.n
    }

    #[inline]
    fn clamp_volume(&self, v: f64) -> f64 {
        v.max(0.01 * self.v0)
    }

    /// Absolute pressure at volume `v`, Pa.
    #[inline]
    pub fn pressure(&self, v: f64) -> f64 {
        let r = self.v0 / self.clamp_volume(v);
        // `powf(r, 1)` is `r` exactly: the isothermal charge without the pow.
        self.p0 * if self.n == 1.0 { r } else { r.powf(self.n) }
    }

    /// `dp/dV` at volume `v`, Pa/m³ (0 below the volume floor).
    #[inline]
    pub fn dpressure_dvolume(&self, v: f64) -> f64 {
        if v < 0.01 * self.v0 {
            return 0.0;
        }
        -self.n * self.pressure(v) / v
    }

    /// The volume at absolute pressure `p` (> 0), m³.
    #[inline]
    pub fn volume(&self, p: f64) -> f64 {
        self.v0 * (self.p0 / p.max(f64::MIN_POSITIVE)).powf(1.0 / self.n)
    }
}

/// Ideal gas charge with a thermal time constant (seed 003 Eq. 2-5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThermalGas {
    mass: f64,
    r: f64,
    cv: f64,
    tau: f64,
    t_wall: f64,
}

impl ThermalGas {
    /// `mass` (kg), specific gas constant `r` and `cv` (J/(kg·K)), thermal time
    /// constant `tau` (s) and the wall (ambient) temperature `t_wall` (K).
    pub fn new(mass: f64, r: f64, cv: f64, tau: f64, t_wall: f64) -> Result<Self, ParamError> {
        Ok(Self {
            mass: positive("gas.mass", mass, "kg")?,
            r: positive("gas.gas_constant", r, "J/(kg*K)")?,
            cv: positive("gas.specific_heat_cv", cv, "J/(kg*K)")?,
            tau: positive("gas.thermal_time_constant", tau, "s")?,
            t_wall: positive("gas.wall_temperature", t_wall, "K")?,
        })
    }

    /// Nitrogen charged to absolute pressure `p` (Pa) in `v` (m³) at the wall
    /// temperature `t_wall` (K), with time constant `tau` (s).
    pub fn nitrogen_charged(p: f64, v: f64, t_wall: f64, tau: f64) -> Result<Self, ParamError> {
        let p = positive("gas.pressure", p, "Pa")?;
        let v = positive("gas.volume", v, "m^3")?;
        let t = positive("gas.wall_temperature", t_wall, "K")?;
        Self::new(
            p * v / (NITROGEN_GAS_CONSTANT * t),
            NITROGEN_GAS_CONSTANT,
            NITROGEN_CV,
            tau,
            t,
        )
    }

    /// Gas mass, kg.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// `γ = 1 + R/c_v`.
    pub fn gamma(&self) -> f64 {
        1.0 + self.r / self.cv
    }

    /// Thermal time constant, s.
    pub fn time_constant(&self) -> f64 {
        self.tau
    }

    /// Wall temperature, K.
    pub fn wall_temperature(&self) -> f64 {
        self.t_wall
    }

    /// Absolute pressure `m R T / V` (Eq. 2), Pa. `V` and `T` are kept above
    /// tiny positive floors so the result stays finite.
    #[inline]
    pub fn pressure(&self, volume: f64, temperature: f64) -> f64 {
        self.mass * self.r * temperature.max(1e-3) / volume.max(1e-15)
    }

    /// `dT/dt = (T_0 − T)/τ − (R T)/(c_v V)·dV/dt` (Eq. 5), K/s.
    #[inline]
    pub fn dtemperature_dt(&self, volume: f64, dvolume_dt: f64, temperature: f64) -> f64 {
        (self.t_wall - temperature) / self.tau
            - self.r * temperature / (self.cv * volume.max(1e-15)) * dvolume_dt
    }

    /// Partial derivatives of `dT/dt` with respect to `T` and `V`:
    /// `(−1/τ − (R/c_v)·V̇/V, (R/c_v)·T·V̇/V²)`.
    #[inline]
    pub fn dtemperature_dt_partials(
        &self,
        volume: f64,
        dvolume_dt: f64,
        temperature: f64,
    ) -> (f64, f64) {
        let v = volume.max(1e-15);
        let k = self.r / self.cv;
        (
            -1.0 / self.tau - k * dvolume_dt / v,
            k * temperature * dvolume_dt / (v * v),
        )
    }

    /// Temperature after holding the volume for `t` s from `t_start`:
    /// `T_0 + (T_start − T_0)·exp(−t/τ)` (the exact solution of Eq. 5 at constant V).
    pub fn relax_at_constant_volume(&self, t_start: f64, t: f64) -> f64 {
        self.t_wall + (t_start - self.t_wall) * (-t / self.tau).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polytropic_law_and_inverse() {
        let g = PolytropicCharge::new(3e5, 2e-4, 1.4).unwrap();
        for v in [1e-4, 1.5e-4, 2e-4, 3e-4] {
            let p = g.pressure(v);
            assert!((p * v.powf(1.4) - 3e5 * 2e-4f64.powf(1.4)).abs() < 1e-9 * p * v.powf(1.4));
            assert!((g.volume(p) - v).abs() < 1e-15);
            let h = 1e-9;
            let fd = (g.pressure(v + h) - g.pressure(v - h)) / (2.0 * h);
            assert!((g.dpressure_dvolume(v) - fd).abs() < 1e-5 * fd.abs());
        }
        assert!(g.pressure(-1.0).is_finite());
        let m =
            PolytropicCharge::from_mass(1e-3, NITROGEN_GAS_CONSTANT, 293.15, 1e-4, 1.0).unwrap();
        assert!((m.p0() - 1e-3 * 296.8 * 293.15 / 1e-4).abs() < 1e-6);
        assert_eq!(
            PolytropicCharge::new(3e5, 2e-4, 2.0).unwrap_err().path,
            "gas.polytropic_index"
        );
    }

    /// Integrates Eq. 5 with RK4 for a volume history `v(t)`.
    fn integrate(
        g: &ThermalGas,
        v: impl Fn(f64) -> (f64, f64),
        t0: f64,
        t_end: f64,
        n: usize,
    ) -> f64 {
        let h = t_end / n as f64;
        let mut temp = t0;
        let f = |t: f64, temp: f64| {
            let (vv, dv) = v(t);
            g.dtemperature_dt(vv, dv, temp)
        };
        for i in 0..n {
            let t = i as f64 * h;
            let k1 = f(t, temp);
            let k2 = f(t + h / 2.0, temp + h / 2.0 * k1);
            let k3 = f(t + h / 2.0, temp + h / 2.0 * k2);
            let k4 = f(t + h, temp + h * k3);
            temp += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        temp
    }

    #[test]
    fn fast_compression_is_adiabatic() {
        let g = ThermalGas::nitrogen_charged(5e5, 2e-4, 293.15, 4.8).unwrap();
        assert!((g.gamma() - 1.4).abs() < 1e-12);
        // Halve the volume in 1 ms (tau = 4.8 s): p V^gamma is kept to ~1e-3.
        let dur = 1e-3;
        let vol = |t: f64| (2e-4 - 1e-4 * t / dur, -1e-4 / dur);
        let t_end = integrate(&g, vol, 293.15, dur, 2000);
        let p_end = g.pressure(1e-4, t_end);
        let ratio = p_end * 1e-4f64.powf(1.4) / (5e5 * 2e-4f64.powf(1.4));
        assert!((ratio - 1.0).abs() < 1e-3, "{ratio}");
        // Adiabatic temperature: T V^(gamma-1) constant.
        assert!((t_end / (293.15 * 2f64.powf(0.4)) - 1.0).abs() < 1e-3);
    }

    #[test]
    fn holding_relaxes_with_the_time_constant_to_the_isotherm() {
        let g = ThermalGas::nitrogen_charged(5e5, 2e-4, 293.15, 4.8).unwrap();
        let hot = 380.0;
        let t_num = integrate(&g, |_| (1e-4, 0.0), hot, 4.8, 2000);
        let expected = 293.15 + (hot - 293.15) * (-1.0f64).exp();
        assert!((t_num - expected).abs() < 1e-8, "{t_num} vs {expected}");
        assert!((g.relax_at_constant_volume(hot, 4.8) - expected).abs() < 1e-12);
        // After many time constants: the isothermal pressure p0 V0 / V.
        let t_late = g.relax_at_constant_volume(hot, 20.0 * 4.8);
        assert!((g.pressure(1e-4, t_late) / 10e5 - 1.0).abs() < 1e-6);
    }

    #[test]
    fn slow_compression_is_isothermal() {
        let g = ThermalGas::nitrogen_charged(5e5, 2e-4, 293.15, 0.01).unwrap();
        let dur = 100.0;
        let vol = |t: f64| (2e-4 - 1e-4 * t / dur, -1e-4 / dur);
        let t_end = integrate(&g, vol, 293.15, dur, 100_000);
        assert!((g.pressure(1e-4, t_end) / 10e5 - 1.0).abs() < 1e-3);
    }

    #[test]
    fn partials_match_finite_differences() {
        let g = ThermalGas::nitrogen_charged(5e5, 2e-4, 293.15, 4.8).unwrap();
        let (v, dv, t) = (1.3e-4, -2e-3, 330.0);
        let (dt, dvv) = g.dtemperature_dt_partials(v, dv, t);
        let h = 1e-4;
        let fdt = (g.dtemperature_dt(v, dv, t + h) - g.dtemperature_dt(v, dv, t - h)) / (2.0 * h);
        let hv = 1e-10;
        let fdv =
            (g.dtemperature_dt(v + hv, dv, t) - g.dtemperature_dt(v - hv, dv, t)) / (2.0 * hv);
        assert!((dt - fdt).abs() < 1e-6 * fdt.abs());
        assert!((dvv - fdv).abs() < 1e-5 * fdv.abs());
    }
}
