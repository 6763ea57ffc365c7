//! Damper oil: density and viscosity against temperature, bulk modulus against
//! pressure, and the vapour (cavitation) pressure.
//!
//! All quantities are SI: temperatures in K, pressures absolute in Pa, dynamic
//! viscosity in Pa·s, kinematic viscosity in m²/s (1 cSt = 1 mm²/s = 1e-6 m²/s).
//!
//! # Density (seed 004 Eq. 7)
//!
//! `ρ(T) = ρ0 / (1 + α·(T − T0))`, with `ρ0` the density at `T0` and `α` the
//! volumetric thermal expansion coefficient (seed 004 gives `α ≈ 0.001 1/K` for
//! damper oils).
//!
//! # Viscosity (seed 004 Eq. 6, Vogel-Fulcher-Tammann type)
//!
//! `η(T) = η0 · exp(E0 / (R·(T − T_η)))`, with `R` the molar gas constant and
//! `E0` an activation energy (J/mol). Seed 004 calls `T_η` "the temperature at
//! which η0 was fixed"; in the formula as written `T_η` is the Vogel temperature
//! where the viscosity diverges and `η0` the high-temperature limit, so that is
//! how this module reads it: `T_η` must lie below every operating temperature,
//! and a temperature within 1 K of it is evaluated as `T_η + 1 K` (finite, no
//! panic). Datasheets give kinematic viscosities at 40 °C and 100 °C; with the
//! Vogel temperature chosen, [`VftViscosity::from_two_points`] fits `η0` and `E0`
//! to two dynamic viscosities exactly.
//!
//! # Bulk modulus (seed 000 Eq. 14-15, after Boes)
//!
//! Either constant, or pressure-dependent after Boes (valid below ≈ 100 bar,
//! where entrained air dominates the compressibility):
//!
//! `β(p) = 0.5·β_ref·log10(99·p/p_ref + 1)`,   `α_oil(p) = 1/β(p)`.
//!
//! The logarithm is the decimal one: only then does the formula return the
//! reference value at the reference pressure, `0.5·β_ref·log10(100) = β_ref`
//! (the natural logarithm would give `0.5·ln(100) = 2.30·β_ref`, contradicting
//! the meaning of `β_ref`). `p` is the absolute pressure, so `β → 0` as `p → 0`;
//! a floor `β_min > 0` keeps the chamber equations finite near vacuum:
//! `β = max(β_Boes(p), β_min)`. The value is a tangent (isothermal) bulk modulus,
//! for use in `dp/dt = β(p)/V · (Q_in − dV/dt)`.
//!
//! # Vapour pressure
//!
//! The absolute pressure below which the oil cavitates. Models clamp chamber
//! pressures at it and report cavitation ([`Oil::clamp_pressure`]).
//!
//! # A typical damper oil ([`OilParams::default`])
//!
//! An ISO VG 15 class damper fluid: `ν40 = 15 mm²/s` (the middle of ISO 3448's
//! VG 15 band, 13.5-16.5 mm²/s), `ν100 = 4.0 mm²/s` (an assumed high viscosity
//! index typical of damper fluids), Vogel temperature 170 K (which then gives
//! ≈ 410 mm²/s at −20 °C and ≈ 31 mm²/s at 20 °C), `ρ = 870 kg/m³` at 15 °C,
//! `α = 0.001 1/K` (seed 004), `β_ref = 1.5 GPa` at `p_ref = 100 bar` (mineral oil
//! without free air is 1.4-1.8 GPa), `β_min = 1.5 MPa`, vapour pressure 1 kPa.
//! These are representative values, not a datasheet: replace them with the
//! supplier's numbers for correlation work.

use crate::node_index::NodeIndex;
use crate::param::{non_negative, positive, ParamError};

/// Molar gas constant, J/(mol·K).
pub const MOLAR_GAS_CONSTANT: f64 = 8.314_462_618;

/// Kelvin at 0 °C.
pub const ZERO_CELSIUS: f64 = 273.15;

/// The fluid properties a flow element needs, at one temperature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluidProperties {
    /// Density, kg/m³.
    pub density: f64,
    /// Dynamic viscosity, Pa·s.
    pub dynamic_viscosity: f64,
}

impl FluidProperties {
    /// Validated properties (both > 0).
    pub fn new(density: f64, dynamic_viscosity: f64) -> Result<Self, ParamError> {
        Ok(Self {
            density: positive("fluid.density", density, "kg/m^3")?,
            dynamic_viscosity: positive("fluid.dynamic_viscosity", dynamic_viscosity, "Pa*s")?,
        })
    }

    /// Kinematic viscosity `ν = η/ρ`, m²/s.
    #[inline]
    pub fn kinematic_viscosity(&self) -> f64 {
        self.dynamic_viscosity / self.density
    }
}

/// Vogel-Fulcher-Tammann viscosity law `η = η0·exp(E0 / (R (T − T_η)))`
/// (seed 004 Eq. 6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VftViscosity {
    eta0: f64,
    /// `E0 / R`, K.
    b: f64,
    vogel_temperature: f64,
}

impl VftViscosity {
    /// `eta0` (Pa·s, > 0), `activation_energy` E0 (J/mol, > 0),
    /// `vogel_temperature` T_η (K, >= 0).
    pub fn new(
        eta0: f64,
        activation_energy: f64,
        vogel_temperature: f64,
    ) -> Result<Self, ParamError> {
        Ok(Self {
            eta0: positive("viscosity.eta0", eta0, "Pa*s")?,
            b: positive("viscosity.activation_energy", activation_energy, "J/mol")?
                / MOLAR_GAS_CONSTANT,
            vogel_temperature: non_negative("viscosity.vogel_temperature", vogel_temperature, "K")?,
        })
    }

    /// Fits `η0` and `E0` so that the law passes through `(t1, eta1)` and
    /// `(t2, eta2)` for the given Vogel temperature. Needs
    /// `T_η < t1 < t2` and `eta1 > eta2 > 0`.
    pub fn from_two_points(
        t1: f64,
        eta1: f64,
        t2: f64,
        eta2: f64,
        vogel_temperature: f64,
    ) -> Result<Self, ParamError> {
        let tv = non_negative("viscosity.vogel_temperature", vogel_temperature, "K")?;
        positive("viscosity.t1", t1, "K")?;
        positive("viscosity.t2", t2, "K")?;
        positive("viscosity.eta1", eta1, "Pa*s")?;
        positive("viscosity.eta2", eta2, "Pa*s")?;
        if t1 <= tv {
            return Err(ParamError::new(
                "viscosity.vogel_temperature",
                tv,
                "K",
                &format!("must be below the lower fit temperature {t1} K"),
            ));
        }
        if t2 <= t1 {
            return Err(ParamError::new(
                "viscosity.t2",
                t2,
                "K",
                &format!("must be above t1 = {t1} K"),
            ));
        }
        if eta2 >= eta1 {
            return Err(ParamError::new(
                "viscosity.eta2",
                eta2,
                "Pa*s",
                &format!("must be below the viscosity at the lower temperature ({eta1} Pa*s)"),
            ));
        }
        let b = (eta1 / eta2).ln() / (1.0 / (t1 - tv) - 1.0 / (t2 - tv));
        let eta0 = eta1 / (b / (t1 - tv)).exp();
        Ok(Self {
            eta0,
            b,
            vogel_temperature: tv,
        })
    }

    /// Dynamic viscosity at `t` (K), Pa·s. Temperatures closer than 1 K to the
    /// Vogel temperature are evaluated at `T_η + 1 K`.
    #[inline]
    pub fn dynamic_viscosity(&self, t: f64) -> f64 {
        let dt = (t - self.vogel_temperature).max(1.0);
        self.eta0 * (self.b / dt).exp()
    }

    /// `η0`, Pa·s.
    pub fn eta0(&self) -> f64 {
        self.eta0
    }

    /// Activation energy `E0`, J/mol.
    pub fn activation_energy(&self) -> f64 {
        self.b * MOLAR_GAS_CONSTANT
    }

    /// Vogel temperature `T_η`, K.
    pub fn vogel_temperature(&self) -> f64 {
        self.vogel_temperature
    }
}

/// Bulk modulus law (seed 000 Eq. 14-15).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BulkModulus {
    /// Constant bulk modulus, Pa.
    Constant(f64),
    /// Boes: `β(p) = max(0.5 β_ref log10(99 p/p_ref + 1), β_min)`, p absolute.
    Boes {
        /// β at the reference pressure, Pa.
        beta_ref: f64,
        /// Reference (absolute) pressure, Pa.
        p_ref: f64,
        /// Floor, Pa (> 0).
        beta_min: f64,
    },
}

impl BulkModulus {
    /// A constant bulk modulus (Pa, > 0).
    pub fn constant(beta: f64) -> Result<Self, ParamError> {
        Ok(BulkModulus::Constant(positive(
            "oil.bulk_modulus",
            beta,
            "Pa",
        )?))
    }

    /// Boes' pressure-dependent law: `beta_ref` (Pa) at `p_ref` (absolute Pa),
    /// floor `beta_min` (Pa, `0 < beta_min <= beta_ref`).
    pub fn boes(beta_ref: f64, p_ref: f64, beta_min: f64) -> Result<Self, ParamError> {
        positive("oil.bulk_modulus", beta_ref, "Pa")?;
        positive("oil.bulk_modulus_reference_pressure", p_ref, "Pa")?;
        positive("oil.bulk_modulus_min", beta_min, "Pa")?;
        if beta_min > beta_ref {
            return Err(ParamError::new(
                "oil.bulk_modulus_min",
                beta_min,
                "Pa",
                &format!("must be <= oil.bulk_modulus ({beta_ref} Pa)"),
            ));
        }
        Ok(BulkModulus::Boes {
            beta_ref,
            p_ref,
            beta_min,
        })
    }

    /// β at absolute pressure `p`, Pa (> 0 for every `p`).
    #[inline]
    pub fn value(&self, p: f64) -> f64 {
        match *self {
            BulkModulus::Constant(b) => b,
            BulkModulus::Boes {
                beta_ref,
                p_ref,
                beta_min,
            } => {
                let arg = 99.0 * p.max(0.0) / p_ref + 1.0;
                (0.5 * beta_ref * arg.log10()).max(beta_min)
            }
        }
    }

    /// `dβ/dp` at `p` (0 on the floor and for the constant law).
    #[inline]
    pub fn derivative(&self, p: f64) -> f64 {
        match *self {
            BulkModulus::Constant(_) => 0.0,
            BulkModulus::Boes {
                beta_ref,
                p_ref,
                beta_min,
            } => {
                let pp = p.max(0.0);
                let arg = 99.0 * pp / p_ref + 1.0;
                if p <= 0.0 || 0.5 * beta_ref * arg.log10() <= beta_min {
                    0.0
                } else {
                    0.5 * beta_ref * 99.0 / (p_ref * arg * std::f64::consts::LN_10)
                }
            }
        }
    }
}

/// Build-sheet parameters of an oil. [`Default`] is a typical damper oil (see
/// the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OilParams {
    /// Density `ρ0` at `density_temperature`, kg/m³.
    pub density: f64,
    /// Temperature `T0` of `density`, K.
    pub density_temperature: f64,
    /// Volumetric thermal expansion coefficient `α`, 1/K.
    pub thermal_expansion: f64,
    /// Kinematic viscosity at 40 °C, m²/s.
    pub viscosity_40c: f64,
    /// Kinematic viscosity at 100 °C, m²/s.
    pub viscosity_100c: f64,
    /// Vogel temperature `T_η` of the VFT law, K.
    pub vogel_temperature: f64,
    /// Bulk modulus law.
    pub bulk_modulus: BulkModulus,
    /// Vapour (cavitation) pressure, absolute Pa.
    pub vapour_pressure: f64,
}

impl Default for OilParams {
    fn default() -> Self {
        Self {
            density: 870.0,
            density_temperature: ZERO_CELSIUS + 15.0,
            thermal_expansion: 1.0e-3,
            viscosity_40c: 15.0e-6,
            viscosity_100c: 4.0e-6,
            vogel_temperature: 170.0,
            bulk_modulus: BulkModulus::Boes {
                beta_ref: 1.5e9,
                p_ref: 100.0e5,
                beta_min: 1.5e6,
            },
            vapour_pressure: 1.0e3,
        }
    }
}

/// A validated oil.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oil {
    rho0: f64,
    t0: f64,
    alpha: f64,
    viscosity: VftViscosity,
    bulk: BulkModulus,
    p_vap: f64,
}

impl Oil {
    /// Validates `p` and fits the viscosity law to its two datasheet points.
    pub fn new(p: &OilParams) -> Result<Self, ParamError> {
        let rho0 = positive("oil.density", p.density, "kg/m^3")?;
        let t0 = positive("oil.density_temperature", p.density_temperature, "K")?;
        let alpha = non_negative("oil.thermal_expansion", p.thermal_expansion, "1/K")?;
        if alpha >= 0.01 {
            return Err(ParamError::new(
                "oil.thermal_expansion",
                alpha,
                "1/K",
                "must be < 0.01 (oils expand by about 0.001 per K)",
            ));
        }
        positive("oil.viscosity_40c", p.viscosity_40c, "m^2/s")?;
        positive("oil.viscosity_100c", p.viscosity_100c, "m^2/s")?;
        if p.viscosity_100c >= p.viscosity_40c {
            return Err(ParamError::new(
                "oil.viscosity_100c",
                p.viscosity_100c,
                "m^2/s",
                &format!(
                    "must be below oil.viscosity_40c ({} m^2/s)",
                    p.viscosity_40c
                ),
            ));
        }
        let t40 = ZERO_CELSIUS + 40.0;
        let t100 = ZERO_CELSIUS + 100.0;
        let dens = |t: f64| rho0 / (1.0 + alpha * (t - t0));
        if 1.0 + alpha * (ZERO_CELSIUS - 60.0 - t0) <= 0.0 {
            return Err(ParamError::new(
                "oil.density_temperature",
                t0,
                "K",
                "gives a non-positive density at -60 C",
            ));
        }
        let tv = p.vogel_temperature;
        if !(tv.is_finite() && tv >= 0.0 && tv < t40) {
            return Err(ParamError::new(
                "oil.vogel_temperature",
                tv,
                "K",
                &format!("must be finite, >= 0 and below 40 C ({t40} K)"),
            ));
        }
        let viscosity = VftViscosity::from_two_points(
            t40,
            p.viscosity_40c * dens(t40),
            t100,
            p.viscosity_100c * dens(t100),
            tv,
        )
        .map_err(|mut e| {
            e.path = format!("oil.{}", e.path);
            e
        })?;
        let bulk = match p.bulk_modulus {
            BulkModulus::Constant(b) => BulkModulus::constant(b)?,
            BulkModulus::Boes {
                beta_ref,
                p_ref,
                beta_min,
            } => BulkModulus::boes(beta_ref, p_ref, beta_min)?,
        };
        Ok(Self {
            rho0,
            t0,
            alpha,
            viscosity,
            bulk,
            p_vap: non_negative("oil.vapour_pressure", p.vapour_pressure, "Pa")?,
        })
    }

    /// The typical damper oil of [`OilParams::default`].
    pub fn typical_damper_oil() -> Self {
        Self::new(&OilParams::default()).expect("default oil parameters are valid")
    }

    /// Replaces the viscosity law.
    pub fn with_viscosity(mut self, viscosity: VftViscosity) -> Self {
        self.viscosity = viscosity;
        self
    }

    /// Density at `t` (K), kg/m³ (seed 004 Eq. 7). The denominator is kept
    /// above 0.5, so an absurd temperature gives a finite density.
    #[inline]
    pub fn density(&self, t: f64) -> f64 {
        self.rho0 / (1.0 + self.alpha * (t - self.t0)).max(0.5)
    }

    /// Dynamic viscosity at `t` (K), Pa·s (seed 004 Eq. 6).
    #[inline]
    pub fn dynamic_viscosity(&self, t: f64) -> f64 {
        self.viscosity.dynamic_viscosity(t)
    }

    /// Kinematic viscosity at `t` (K), m²/s.
    #[inline]
    pub fn kinematic_viscosity(&self, t: f64) -> f64 {
        self.dynamic_viscosity(t) / self.density(t)
    }

    /// Density and viscosity at `t` (K).
    #[inline]
    pub fn properties(&self, t: f64) -> FluidProperties {
        FluidProperties {
            density: self.density(t),
            dynamic_viscosity: self.dynamic_viscosity(t),
        }
    }

    /// The viscosity law.
    pub fn viscosity_law(&self) -> &VftViscosity {
        &self.viscosity
    }

    /// The bulk modulus law.
    pub fn bulk_modulus_law(&self) -> &BulkModulus {
        &self.bulk
    }

    /// Bulk modulus at absolute pressure `p`, Pa.
    #[inline]
    pub fn bulk_modulus(&self, p: f64) -> f64 {
        self.bulk.value(p)
    }

    /// `dβ/dp` at `p`.
    #[inline]
    pub fn bulk_modulus_derivative(&self, p: f64) -> f64 {
        self.bulk.derivative(p)
    }

    /// Compressibility `α_oil = 1/β` at `p`, 1/Pa (seed 000 Eq. 15).
    #[inline]
    pub fn compressibility(&self, p: f64) -> f64 {
        1.0 / self.bulk.value(p)
    }

    /// Vapour pressure, absolute Pa.
    #[inline]
    pub fn vapour_pressure(&self) -> f64 {
        self.p_vap
    }

    /// `(max(p, p_vap), cavitating)`: the pressure a chamber can hold and
    /// whether it is at the vapour pressure.
    #[inline]
    pub fn clamp_pressure(&self, p: f64) -> (f64, bool) {
        if p <= self.p_vap {
            (self.p_vap, true)
        } else {
            (p, false)
        }
    }
}

/// The oil's equation of state under pressure, for mass-conserving chamber
/// models:
///
/// `ρ(p)/ρ(p0) = exp(Φ(p))`,  `Φ(p) = ∫_{p0}^{p} dp'/β(p')`,
///
/// so that `dΦ/dp = 1/β` and a chamber of volume `V` holding oil `W`
/// (volume at the reference pressure `p0`) has `W = V·exp(Φ(p))`. A model that
/// integrates `dW/dt` (the oil flowing in, at reference density) and writes the
/// pressure equation as
///
/// `dp/dt = β(p)/V · (Ẇ·exp(−Φ(p)) − dV/dt)`
///
/// conserves the oil exactly in exact arithmetic, and to the solver tolerance
/// numerically, whatever the pressure history: the equation of state and the
/// pressure equation use the same `β`.
///
/// - Constant β: `Φ = (p − p0)/β` exactly.
/// - Boes: `Φ` has no closed form (a logarithmic integral). It is tabulated at
///   construction on a geometric grid (60 nodes per decade, plus `p0`, `p_ref`
///   and the pressure where the floor takes over), integrated node to node by
///   4-point Gauss-Legendre quadrature, and interpolated by cubic Hermite
///   polynomials whose slopes at the nodes are the exact `1/β`. The law's
///   `β` is the interpolant's `1/Φ'`, within about 1e-6 of Boes' formula and
///   exactly equal to it at the nodes, so `β(p_ref) = β_ref` still holds.
/// - Below the vapour pressure the law continues with the constant
///   `β(p_vap)`: a model may then treat its pressure state as a "virtual"
///   pressure below vapour, whose deficit `V·(1 − exp(Φ(p) − Φ(p_vap)))` is the
///   volume of the vapour cavity, and clamp the pressure it reports and feeds to
///   the valves at `p_vap` (cavitation). Above the last node (1 GPa by default)
///   it continues with the constant `β(p_max)`.
#[derive(Debug, Clone, PartialEq)]
pub struct CompressionLaw {
    p0: f64,
    p_lo: f64,
    p_hi: f64,
    kind: LawKind,
}

#[derive(Debug, Clone, PartialEq)]
enum LawKind {
    Constant(f64),
    Table {
        p: Vec<f64>,
        phi: Vec<f64>,
        slope: Vec<f64>,
        /// Bucket index of `p`.
        index: NodeIndex,
    },
}

impl CompressionLaw {
    /// The law for `bulk` with reference pressure `p0` (absolute Pa, where
    /// `Φ = 0`), valid from the vapour pressure `p_vap` to `p_max`
    /// (`p_vap < p0 < p_max`).
    pub fn new(bulk: &BulkModulus, p0: f64, p_vap: f64, p_max: f64) -> Result<Self, ParamError> {
        positive("oil.reference_pressure", p0, "Pa")?;
        non_negative("oil.vapour_pressure", p_vap, "Pa")?;
        if p_vap >= p0 {
            return Err(ParamError::new(
                "oil.vapour_pressure",
                p_vap,
                "Pa",
                &format!("must be below the reference pressure {p0} Pa"),
            ));
        }
        if !(p_max.is_finite() && p_max > p0) {
            return Err(ParamError::new(
                "oil.max_pressure",
                p_max,
                "Pa",
                &format!("must be finite and above the reference pressure {p0} Pa"),
            ));
        }
        let p_lo = p_vap.max(1e-6 * p0).max(1.0).min(0.5 * p0);
        let kind = match *bulk {
            BulkModulus::Constant(b) => LawKind::Constant(b),
            BulkModulus::Boes {
                beta_ref,
                p_ref,
                beta_min,
            } => {
                let decades = (p_max / p_lo).log10();
                let n = (60.0 * decades).ceil().max(2.0) as usize;
                let mut p: Vec<f64> = (0..=n)
                    .map(|k| p_lo * (p_max / p_lo).powf(k as f64 / n as f64))
                    .collect();
                let p_floor = (10f64.powf(2.0 * beta_min / beta_ref) - 1.0) * p_ref / 99.0;
                for extra in [p0, p_ref, p_floor] {
                    if extra > p_lo && extra < p_max {
                        p.push(extra);
                    }
                }
                p.sort_by(|a, b| a.total_cmp(b));
                p.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs());
                // Keep the special nodes exact: replace near-duplicates by them.
                for extra in [p0, p_ref, p_floor] {
                    if let Some(q) = p.iter_mut().find(|q| (**q - extra).abs() <= 1e-9 * extra) {
                        *q = extra;
                    }
                }
                let inv_beta = |x: f64| 1.0 / bulk.value(x);
                // 4-point Gauss-Legendre on [-1, 1].
                const GX: [f64; 4] = [
                    -0.861_136_311_594_052_6,
                    -0.339_981_043_584_856_3,
                    0.339_981_043_584_856_3,
                    0.861_136_311_594_052_6,
                ];
                const GW: [f64; 4] = [
                    0.347_854_845_137_453_9,
                    0.652_145_154_862_546_1,
                    0.652_145_154_862_546_1,
                    0.347_854_845_137_453_9,
                ];
                let mut phi = vec![0.0; p.len()];
                for k in 1..p.len() {
                    let (a, b) = (p[k - 1], p[k]);
                    let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
                    let mut s = 0.0;
                    for (x, w) in GX.iter().zip(GW) {
                        s += w * inv_beta(m + h * x);
                    }
                    phi[k] = phi[k - 1] + h * s;
                }
                let k0 = p.iter().position(|&q| q == p0).unwrap_or(0);
                let shift = phi[k0];
                for v in &mut phi {
                    *v -= shift;
                }
                let slope = p.iter().map(|&q| inv_beta(q)).collect();
                let index = NodeIndex::new(&p);
                LawKind::Table {
                    p,
                    phi,
                    slope,
                    index,
                }
            }
        };
        Ok(Self {
            p0,
            p_lo,
            p_hi: p_max,
            kind,
        })
    }

    /// Reference pressure `p0`, Pa.
    pub fn reference_pressure(&self) -> f64 {
        self.p0
    }

    /// `(Φ, dΦ/dp, d²Φ/dp²)` at `p` (any finite `p`; linear beyond the range).
    #[inline]
    pub fn log_density_ratio(&self, p: f64) -> (f64, f64, f64) {
        match &self.kind {
            LawKind::Constant(b) => ((p - self.p0) / b, 1.0 / b, 0.0),
            LawKind::Table {
                p: pp,
                phi,
                slope,
                index,
            } => {
                let n = pp.len();
                if p <= pp[0] {
                    return (phi[0] + slope[0] * (p - pp[0]), slope[0], 0.0);
                }
                if p >= pp[n - 1] {
                    return (
                        phi[n - 1] + slope[n - 1] * (p - pp[n - 1]),
                        slope[n - 1],
                        0.0,
                    );
                }
                let k = index.interval(pp, p);
                let h = pp[k + 1] - pp[k];
                let s = (p - pp[k]) / h;
                let (y0, y1, d0, d1) = (phi[k], phi[k + 1], slope[k] * h, slope[k + 1] * h);
                let s2 = s * s;
                let s3 = s2 * s;
                let y = (2.0 * s3 - 3.0 * s2 + 1.0) * y0
                    + (s3 - 2.0 * s2 + s) * d0
                    + (-2.0 * s3 + 3.0 * s2) * y1
                    + (s3 - s2) * d1;
                let dy = ((6.0 * s2 - 6.0 * s) * y0
                    + (3.0 * s2 - 4.0 * s + 1.0) * d0
                    + (-6.0 * s2 + 6.0 * s) * y1
                    + (3.0 * s2 - 2.0 * s) * d1)
                    / h;
                let d2y = ((12.0 * s - 6.0) * y0
                    + (6.0 * s - 4.0) * d0
                    + (-12.0 * s + 6.0) * y1
                    + (6.0 * s - 2.0) * d1)
                    / (h * h);
                (y, dy, d2y)
            }
        }
    }

    /// Density ratio `ρ(p)/ρ(p0) = exp(Φ(p))`.
    #[inline]
    pub fn density_ratio(&self, p: f64) -> f64 {
        self.log_density_ratio(p).0.exp()
    }

    /// The law's tangent bulk modulus `1/Φ'(p)`, Pa.
    #[inline]
    pub fn bulk_modulus(&self, p: f64) -> f64 {
        1.0 / self.log_density_ratio(p).1
    }

    /// The tabulated range `(p_lo, p_max)`, Pa.
    pub fn range(&self) -> (f64, f64) {
        (self.p_lo, self.p_hi)
    }

    /// The pressure at which `Φ(p) = phi` (the inverse; Newton's method with
    /// bisection, for initial states rather than hot paths).
    pub fn pressure_at(&self, phi: f64) -> f64 {
        // Bracket: Φ is increasing with slope >= min(1/β) > 0.
        let (mut lo, mut hi) = (self.p0 - 1.0, self.p0 + 1.0);
        while self.log_density_ratio(lo).0 > phi {
            lo = self.p0 - 2.0 * (self.p0 - lo);
            if lo < -1e12 {
                break;
            }
        }
        while self.log_density_ratio(hi).0 < phi {
            hi = self.p0 + 2.0 * (hi - self.p0);
            if hi > 1e13 {
                break;
            }
        }
        let mut p = 0.5 * (lo + hi);
        for _ in 0..200 {
            let (f, d, _) = self.log_density_ratio(p);
            let r = f - phi;
            if r.abs() <= 1e-15 * (1.0 + phi.abs()) {
                break;
            }
            if r < 0.0 {
                lo = p;
            } else {
                hi = p;
            }
            let pn = p - r / d;
            p = if pn > lo && pn < hi {
                pn
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo <= 1e-14 * p.abs().max(1.0) {
                break;
            }
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn density_follows_thermal_expansion() {
        let oil = Oil::typical_damper_oil();
        let t = ZERO_CELSIUS + 80.0;
        let expected = 870.0 / (1.0 + 1e-3 * 65.0);
        assert!((oil.density(t) - expected).abs() < 1e-9);
        assert!((oil.density(ZERO_CELSIUS + 15.0) - 870.0).abs() < 1e-12);
    }

    #[test]
    fn viscosity_hits_its_datasheet_points_and_falls_with_temperature() {
        let oil = Oil::typical_damper_oil();
        let nu40 = oil.kinematic_viscosity(ZERO_CELSIUS + 40.0);
        let nu100 = oil.kinematic_viscosity(ZERO_CELSIUS + 100.0);
        assert!((nu40 / 15e-6 - 1.0).abs() < 1e-12, "{nu40}");
        assert!((nu100 / 4e-6 - 1.0).abs() < 1e-12, "{nu100}");
        let mut prev = f64::INFINITY;
        for i in 0..=150 {
            let t = ZERO_CELSIUS - 30.0 + i as f64;
            let eta = oil.dynamic_viscosity(t);
            assert!(eta < prev && eta.is_finite());
            prev = eta;
        }
        // Vogel form: ln(eta/eta0) * (T - Tv) is constant (= E0/R).
        let law = oil.viscosity_law();
        let b = law.activation_energy() / MOLAR_GAS_CONSTANT;
        for t in [250.0, 300.0, 350.0] {
            let lhs = (law.dynamic_viscosity(t) / law.eta0()).ln() * (t - 170.0);
            assert!((lhs - b).abs() < 1e-9 * b);
        }
        // Near and below the Vogel temperature: finite.
        assert!(law.dynamic_viscosity(100.0).is_finite());
    }

    #[test]
    fn boes_bulk_modulus_equals_reference_at_reference_pressure() {
        let b = BulkModulus::boes(1.6e9, 80e5, 1e6).unwrap();
        assert!((b.value(80e5) - 1.6e9).abs() < 1e-6);
        // Decimal log: one tenth of p_ref gives 0.5 log10(10.9).
        assert!((b.value(8e5) - 0.5 * 1.6e9 * 10.9f64.log10()).abs() < 1e-3);
        // Floor at and below vacuum.
        assert_eq!(b.value(0.0), 1e6);
        assert_eq!(b.value(-1e5), 1e6);
        // Monotone, derivative matches finite differences.
        let p = 20e5;
        let h = 1.0;
        let fd = (b.value(p + h) - b.value(p - h)) / (2.0 * h);
        assert!((b.derivative(p) - fd).abs() < 1e-6 * fd);
        assert!(BulkModulus::boes(1e9, 1e7, 2e9).is_err());
        assert_eq!(BulkModulus::constant(1.2e9).unwrap().value(3e5), 1.2e9);
    }

    #[test]
    fn cavitation_clamp() {
        let oil = Oil::typical_damper_oil();
        assert_eq!(oil.clamp_pressure(-2e5), (1e3, true));
        assert_eq!(oil.clamp_pressure(2e5), (2e5, false));
    }

    #[test]
    fn rejects_bad_parameters_naming_the_key() {
        let e = Oil::new(&OilParams {
            viscosity_100c: 20e-6,
            ..OilParams::default()
        })
        .unwrap_err();
        assert_eq!(e.path, "oil.viscosity_100c");
        let e = Oil::new(&OilParams {
            density: -1.0,
            ..OilParams::default()
        })
        .unwrap_err();
        assert_eq!(e.path, "oil.density");
        assert_eq!(e.to_string(), "oil.density: -1 kg/m^3 must be > 0");
        let e = Oil::new(&OilParams {
            vogel_temperature: 400.0,
            ..OilParams::default()
        })
        .unwrap_err();
        assert_eq!(e.path, "oil.vogel_temperature");
    }

    #[test]
    fn compression_law_is_consistent_with_boes() {
        let bulk = BulkModulus::boes(1.5e9, 1e7, 1.5e6).unwrap();
        let law = CompressionLaw::new(&bulk, 5e5, 1e3, 1e9).unwrap();
        assert_eq!(law.log_density_ratio(5e5).0, 0.0);
        assert!((law.bulk_modulus(1e7) / 1.5e9 - 1.0).abs() < 1e-14);
        let mut worst: f64 = 0.0;
        for i in 0..=3000 {
            let p = 1.001e3 * 10f64.powf(5.99 * i as f64 / 3000.0);
            worst = worst.max((law.bulk_modulus(p) / bulk.value(p) - 1.0).abs());
            // Derivatives of the interpolant against finite differences.
            let (f, d, d2) = law.log_density_ratio(p);
            let h = 1e-4 * p;
            let (fp, dp, _) = law.log_density_ratio(p + h);
            let (fm, dm, _) = law.log_density_ratio(p - h);
            assert!(
                ((fp - fm) / (2.0 * h) - d).abs() < 1e-6 * d,
                "{p}: {} vs {d}",
                (fp - fm) / (2.0 * h)
            );
            assert!(((dp - dm) / (2.0 * h) - d2).abs() < 1e-3 * d2.abs() + 1e-3 * d / p);
            assert!((law.pressure_at(f) - p).abs() < 1e-9 * p);
        }
        assert!(worst < 1e-5, "{worst}");
        // Φ against a fine direct quadrature of 1/β from p0 to 100 bar.
        let n = 200_000;
        let (a, b) = (5e5, 1e7);
        let h = (b - a) / n as f64;
        let mut s = 0.0;
        for k in 0..n {
            s += h / bulk.value(a + (k as f64 + 0.5) * h);
        }
        assert!((law.log_density_ratio(b).0 / s - 1.0).abs() < 1e-8);
        // Constant law: exact.
        let c = CompressionLaw::new(&BulkModulus::Constant(1.4e9), 3e5, 1e3, 1e9).unwrap();
        assert_eq!(
            c.log_density_ratio(1.7e6),
            (1.4e6 / 1.4e9, 1.0 / 1.4e9, 0.0)
        );
        assert!(CompressionLaw::new(&bulk, 5e5, 6e5, 1e9).is_err());
    }
}
