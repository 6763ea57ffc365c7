//! A vehicle as a network of rigid bodies joined by springs and dampers, on tyres.
//!
//! The coordinates `z` (one per degree of freedom: vertical displacements in m,
//! rotations in rad) are measured from the static equilibrium, so gravity and
//! the static spring preloads drop out. Every element acts along a *lever*
//! vector `a` (length = number of DOFs): its deflection is `delta = a . z`,
//! positive in extension, and a tension `F` in it gives the generalized forces
//! `-a F`. For a suspension between the body point above a wheel and the wheel,
//! `delta = z_body_point - z_wheel`, so the lever has `+1` (and the body's
//! rotation arms) on the body DOFs and `-1` on the wheel DOF.
//!
//! Elements:
//! - [`Link`]: a linear spring `k` with an optional linear dashpot `c` in parallel;
//! - [`Damper`]: a suspension damper, either a linear coefficient or any
//!   [`DamperModel`] (stroke `x = r delta`, velocity `v = r d(delta)/dt`,
//!   extension positive, with the motion ratio `r`; the force on the vehicle is
//!   `r F`), with its internal states in the loop;
//! - [`Tyre`]: a linear spring `k_t` and dashpot `c_t` between a wheel DOF and
//!   the road height `q` under it; its force on the wheel is
//!   `F_t = k_t (q - z_w) + c_t (dq/dt - dz_w/dt)`, upwards. The tyre's
//!   longitudinal `offset` behind the front axle delays its road input by
//!   `offset / V`; its `track` (0 left, 1 right) selects the road track.
//!
//! The linear matrices of `M z'' + C z' + K z = K_t q + C_t q'` are
//! [`Vehicle::mass_matrix`], [`Vehicle::stiffness_matrix`],
//! [`Vehicle::damping_matrix`], [`Vehicle::road_stiffness`] and
//! [`Vehicle::road_damping`] (row-major).

use crate::model::{checked_controls, DamperModel};
use crate::param::{finite, non_negative, positive, ParamError};
use std::fmt;
use std::sync::Arc;

/// What a degree of freedom measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DofKind {
    /// Vertical displacement, m (inertia: mass, kg).
    Translation,
    /// Rotation, rad (inertia: moment of inertia, kg m^2).
    Rotation,
}

/// One degree of freedom.
#[derive(Debug, Clone, PartialEq)]
pub struct Dof {
    /// Name, e.g. `body`, `pitch`.
    pub name: String,
    /// Translation or rotation.
    pub kind: DofKind,
    /// Mass (kg) or moment of inertia (kg m^2).
    pub inertia: f64,
}

/// A linear spring with an optional dashpot in parallel.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Name, e.g. `spring_1`.
    pub name: String,
    /// Lever vector: deflection `a . z`.
    pub lever: Vec<f64>,
    /// Stiffness, N/m.
    pub k: f64,
    /// Damping coefficient, N*s/m.
    pub c: f64,
}

/// A tyre: spring and dashpot between a wheel and the road.
#[derive(Debug, Clone, PartialEq)]
pub struct Tyre {
    /// Name, e.g. `tyre_1`.
    pub name: String,
    /// The wheel DOF.
    pub dof: usize,
    /// Stiffness, N/m.
    pub k: f64,
    /// Damping coefficient, N*s/m.
    pub c: f64,
    /// Distance behind the front axle, m (the rear axle: the wheelbase).
    pub offset: f64,
    /// Road track: 0 left, 1 right.
    pub track: usize,
}

/// The control input of a damper model (valve current, A).
#[derive(Debug, Clone, PartialEq)]
pub enum Control {
    /// A constant value.
    Constant(f64),
    /// Samples `u(t)`, linearly interpolated, end values held.
    Signal { t: Vec<f64>, u: Vec<f64> },
}

impl Control {
    /// The control at time `t`.
    pub fn at(&self, t: f64) -> f64 {
        match self {
            Control::Constant(u) => *u,
            Control::Signal { t: tt, u } => {
                let n = tt.len();
                if t <= tt[0] {
                    return u[0];
                }
                if t >= tt[n - 1] {
                    return u[n - 1];
                }
                let k = tt.partition_point(|&s| s <= t).clamp(1, n - 1) - 1;
                let s = (t - tt[k]) / (tt[k + 1] - tt[k]);
                u[k] + s * (u[k + 1] - u[k])
            }
        }
    }

    fn validate(&self, path: &str) -> Result<(), ParamError> {
        match self {
            Control::Constant(u) => finite(path, *u, "A").map(|_| ()),
            Control::Signal { t, u } => {
                if t.is_empty() || t.len() != u.len() {
                    return Err(ParamError::other(
                        path,
                        format!("{} times, {} values", t.len(), u.len()),
                        "",
                        "must have as many times as values, at least one",
                    ));
                }
                if let Some(i) = t.iter().chain(u).position(|v| !v.is_finite()) {
                    return Err(ParamError::other(
                        path,
                        format!("sample {i}"),
                        "",
                        "must be finite",
                    ));
                }
                if let Some(i) = (1..t.len()).find(|&i| t[i] <= t[i - 1]) {
                    return Err(ParamError::new(
                        format!("{path}.t[{i}]"),
                        t[i],
                        "s",
                        "must be strictly increasing",
                    ));
                }
                Ok(())
            }
        }
    }
}

/// What a suspension damper is.
#[derive(Clone)]
pub enum DamperKind {
    /// A linear coefficient `F = c v`, N*s/m.
    Linear { c: f64 },
    /// Any damper model, with the motion ratio `ratio` (damper stroke per unit
    /// suspension deflection) and its control input.
    Model {
        model: Arc<dyn DamperModel>,
        ratio: f64,
        control: Control,
        /// The model's further control channels 1, 2, ... (e.g. bypass valve
        /// commands); a channel beyond the list holds its default.
        extra_controls: Vec<Control>,
    },
}

impl DamperKind {
    /// A model installed with ratio 1 and zero control.
    pub fn model(model: Arc<dyn DamperModel>) -> Self {
        DamperKind::Model {
            model,
            ratio: 1.0,
            control: Control::Constant(0.0),
            extra_controls: Vec::new(),
        }
    }

    /// Number of internal states.
    pub fn n_states(&self) -> usize {
        match self {
            DamperKind::Linear { .. } => 0,
            DamperKind::Model { model, .. } => model.n_states(),
        }
    }
}

impl fmt::Debug for DamperKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DamperKind::Linear { c } => write!(f, "Linear {{ c: {c} }}"),
            DamperKind::Model {
                model,
                ratio,
                control,
                extra_controls,
            } => write!(
                f,
                "Model {{ kind: {:?}, n_states: {}, ratio: {ratio}, control: {control:?}, \
                 extra_controls: {extra_controls:?} }}",
                model.kind(),
                model.n_states()
            ),
        }
    }
}

/// A suspension damper at a lever.
#[derive(Debug, Clone)]
pub struct Damper {
    /// Name, e.g. `s1`.
    pub name: String,
    /// Lever vector: suspension deflection `a . z`, extension positive.
    pub lever: Vec<f64>,
    /// Linear coefficient or model.
    pub kind: DamperKind,
}

/// A vehicle: DOFs, links, dampers, tyres.
#[derive(Debug, Clone)]
pub struct Vehicle {
    name: String,
    dofs: Vec<Dof>,
    links: Vec<Link>,
    dampers: Vec<Damper>,
    tyres: Vec<Tyre>,
}

fn check_lever(path: &str, lever: &[f64], n: usize) -> Result<(), ParamError> {
    if lever.len() != n {
        return Err(ParamError::other(
            format!("{path}.lever"),
            format!("{} values", lever.len()),
            "",
            &format!("must have one value per DOF ({n})"),
        ));
    }
    if let Some(i) = lever.iter().position(|v| !v.is_finite()) {
        return Err(ParamError::new(
            format!("{path}.lever[{i}]"),
            lever[i],
            "",
            "must be a finite number",
        ));
    }
    if lever.iter().all(|&v| v == 0.0) {
        return Err(ParamError::other(
            format!("{path}.lever"),
            "all zero",
            "",
            "must connect at least one DOF",
        ));
    }
    Ok(())
}

fn check_damper_kind(path: &str, kind: &DamperKind) -> Result<(), ParamError> {
    match kind {
        DamperKind::Linear { c } => non_negative(&format!("{path}.c"), *c, "N*s/m").map(|_| ()),
        DamperKind::Model {
            model,
            ratio,
            control,
            extra_controls,
        } => {
            positive(&format!("{path}.ratio"), *ratio, "")?;
            control.validate(&format!("{path}.control"))?;
            let (channels, _) = checked_controls(model.as_ref())
                .map_err(|e| ParamError::other(format!("{path}.model"), model.kind(), "", &e))?;
            if extra_controls.len() + 1 > channels.len().max(1) {
                return Err(ParamError::other(
                    format!("{path}.controls"),
                    format!("{} channels", extra_controls.len()),
                    "",
                    &format!(
                        "the {} model has {} further control channels",
                        model.kind(),
                        channels.len().saturating_sub(1)
                    ),
                ));
            }
            for (k, c) in extra_controls.iter().enumerate() {
                c.validate(&format!("{path}.controls.{}", channels[k + 1].name))?;
            }
            Ok(())
        }
    }
}

impl Vehicle {
    /// A vehicle with the given DOFs and no elements yet.
    pub fn new(name: impl Into<String>, dofs: Vec<Dof>) -> Result<Self, ParamError> {
        if dofs.is_empty() {
            return Err(ParamError::other(
                "dofs",
                "none",
                "",
                "must have at least one DOF",
            ));
        }
        for d in &dofs {
            let unit = match d.kind {
                DofKind::Translation => "kg",
                DofKind::Rotation => "kg*m^2",
            };
            positive(&format!("{}.inertia", d.name), d.inertia, unit)?;
        }
        Ok(Self {
            name: name.into(),
            dofs,
            links: Vec::new(),
            dampers: Vec::new(),
            tyres: Vec::new(),
        })
    }

    fn check_name(&self, name: &str) -> Result<(), ParamError> {
        let taken = self.links.iter().any(|l| l.name == name)
            || self.dampers.iter().any(|d| d.name == name)
            || self.tyres.iter().any(|t| t.name == name);
        if taken {
            Err(ParamError::other(
                name,
                name,
                "",
                "is already the name of an element",
            ))
        } else {
            Ok(())
        }
    }

    /// Adds a spring (N/m) with a parallel dashpot (N*s/m) at a lever.
    pub fn add_link(
        &mut self,
        name: impl Into<String>,
        lever: Vec<f64>,
        k: f64,
        c: f64,
    ) -> Result<&mut Self, ParamError> {
        let name = name.into();
        self.check_name(&name)?;
        check_lever(&name, &lever, self.dofs.len())?;
        non_negative(&format!("{name}.k"), k, "N/m")?;
        non_negative(&format!("{name}.c"), c, "N*s/m")?;
        self.links.push(Link { name, lever, k, c });
        Ok(self)
    }

    /// Adds a suspension damper at a lever.
    pub fn add_damper(
        &mut self,
        name: impl Into<String>,
        lever: Vec<f64>,
        kind: DamperKind,
    ) -> Result<&mut Self, ParamError> {
        let name = name.into();
        self.check_name(&name)?;
        check_lever(&name, &lever, self.dofs.len())?;
        check_damper_kind(&name, &kind)?;
        self.dampers.push(Damper { name, lever, kind });
        Ok(self)
    }

    /// Adds a tyre under a wheel DOF.
    #[allow(clippy::too_many_arguments)]
    pub fn add_tyre(
        &mut self,
        name: impl Into<String>,
        dof: usize,
        k: f64,
        c: f64,
        offset: f64,
        track: usize,
    ) -> Result<&mut Self, ParamError> {
        let name = name.into();
        self.check_name(&name)?;
        if dof >= self.dofs.len() {
            return Err(ParamError::other(
                format!("{name}.dof"),
                dof.to_string(),
                "",
                &format!("must be a DOF index below {}", self.dofs.len()),
            ));
        }
        positive(&format!("{name}.k"), k, "N/m")?;
        non_negative(&format!("{name}.c"), c, "N*s/m")?;
        non_negative(&format!("{name}.offset"), offset, "m")?;
        if track > 1 {
            return Err(ParamError::other(
                format!("{name}.track"),
                track.to_string(),
                "",
                "must be 0 (left) or 1 (right)",
            ));
        }
        self.tyres.push(Tyre {
            name,
            dof,
            k,
            c,
            offset,
            track,
        });
        Ok(self)
    }

    /// Replaces the damper called `name`; its lever stays.
    pub fn set_damper(&mut self, name: &str, kind: DamperKind) -> Result<(), ParamError> {
        check_damper_kind(name, &kind)?;
        match self.dampers.iter_mut().find(|d| d.name == name) {
            Some(d) => {
                d.kind = kind;
                Ok(())
            }
            None => Err(ParamError::other(
                "damper",
                name,
                "",
                &format!(
                    "must be one of the vehicle's dampers: {}",
                    self.dampers
                        .iter()
                        .map(|d| d.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )),
        }
    }

    /// Name of the vehicle.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The DOFs.
    pub fn dofs(&self) -> &[Dof] {
        &self.dofs
    }

    /// Number of DOFs.
    pub fn n_dof(&self) -> usize {
        self.dofs.len()
    }

    /// Index of the DOF called `name`.
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.dofs.iter().position(|d| d.name == name)
    }

    /// The links.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// The dampers.
    pub fn dampers(&self) -> &[Damper] {
        &self.dampers
    }

    /// The tyres.
    pub fn tyres(&self) -> &[Tyre] {
        &self.tyres
    }

    /// The largest tyre offset, m (the wheelbase of a two-axle vehicle).
    pub fn wheelbase(&self) -> f64 {
        self.tyres.iter().map(|t| t.offset).fold(0.0, f64::max)
    }

    /// Mass matrix `M`, n x n row-major (diagonal).
    pub fn mass_matrix(&self) -> Vec<f64> {
        let n = self.n_dof();
        let mut m = vec![0.0; n * n];
        for (i, d) in self.dofs.iter().enumerate() {
            m[i * n + i] = d.inertia;
        }
        m
    }

    fn add_outer(mat: &mut [f64], n: usize, a: &[f64], k: f64) {
        for i in 0..n {
            if a[i] == 0.0 {
                continue;
            }
            for j in 0..n {
                mat[i * n + j] += k * a[i] * a[j];
            }
        }
    }

    /// Stiffness matrix `K` (links and tyres), n x n row-major.
    pub fn stiffness_matrix(&self) -> Vec<f64> {
        let n = self.n_dof();
        let mut k = vec![0.0; n * n];
        for l in &self.links {
            Self::add_outer(&mut k, n, &l.lever, l.k);
        }
        for t in &self.tyres {
            k[t.dof * n + t.dof] += t.k;
        }
        k
    }

    /// Damping matrix `C` of the linear parts: link dashpots, linear dampers and
    /// tyre damping, n x n row-major. Model dampers are not included (they are
    /// nonlinear); [`Vehicle::damping_matrix_with`] takes an equivalent coefficient.
    pub fn damping_matrix(&self) -> Vec<f64> {
        self.damping_matrix_with(&vec![0.0; self.dampers.len()])
    }

    /// Damping matrix with the coefficient `c_equiv[i]` (N*s/m, at the damper) for
    /// every model damper `i` (ignored for linear dampers).
    pub fn damping_matrix_with(&self, c_equiv: &[f64]) -> Vec<f64> {
        let n = self.n_dof();
        let mut c = vec![0.0; n * n];
        for l in &self.links {
            Self::add_outer(&mut c, n, &l.lever, l.c);
        }
        for (i, d) in self.dampers.iter().enumerate() {
            let ci = match &d.kind {
                DamperKind::Linear { c } => *c,
                DamperKind::Model { ratio, .. } => {
                    c_equiv.get(i).copied().unwrap_or(0.0) * ratio * ratio
                }
            };
            Self::add_outer(&mut c, n, &d.lever, ci);
        }
        for t in &self.tyres {
            c[t.dof * n + t.dof] += t.c;
        }
        c
    }

    /// Road stiffness matrix `K_t`, n x (number of tyres) row-major.
    pub fn road_stiffness(&self) -> Vec<f64> {
        let m = self.tyres.len();
        let mut k = vec![0.0; self.n_dof() * m];
        for (j, t) in self.tyres.iter().enumerate() {
            k[t.dof * m + j] = t.k;
        }
        k
    }

    /// Road damping matrix `C_t`, n x (number of tyres) row-major.
    pub fn road_damping(&self) -> Vec<f64> {
        let m = self.tyres.len();
        let mut c = vec![0.0; self.n_dof() * m];
        for (j, t) in self.tyres.iter().enumerate() {
            c[t.dof * m + j] = t.c;
        }
        c
    }
}
