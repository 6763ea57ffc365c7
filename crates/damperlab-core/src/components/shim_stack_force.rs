//! A shim stack solved by the force (flexibility) method (seed 004 §3.2,
//! Eq. 12-19).
//!
//! # The structure
//!
//! Shims `k = 1..n` (first against the piston) are thin annular plates
//! clamped at the clamp radius `b` with free outer edges `a_k`
//! ([`AnnularPlate`], Roark Table 11.2 cases 1L and 2L). The pressure
//! difference `q = Δp` loads the first shim uniformly over its exposed annulus
//! `r0 ≤ r ≤ a_1` (case 2L); `r0` is given, or follows from the port area `A_s`
//! by equating `π (a_1² − r0²) = A_s` (Eq. 15): `r0 = sqrt(a_1² − A_s/π)`.
//! Neighbouring shims touch at the outer radius of the smaller one only
//! (seed 004 Fig. 2a), `r_k = min(a_k, a_{k+1})`, and push each other with a
//! ring force `W_k ≥ 0` (case 1L).
//!
//! # The compatibility equations (Eq. 12, 16)
//!
//! Each shim's deflection is the superposition of its loads (Eq. 16):
//! `y_k(r) = δ_q(r)[k = 1] + W_{k−1} f_k(r, r_{k−1}) − W_k f_k(r, r_k)`, with the
//! flexibility `f_k(r, ρ)` (deflection at `r` per newton at `ρ`, the δ of
//! Eq. 12). A closed contact has no gap, `y_{k+1}(r_k) = y_k(r_k)`: the rows of
//! Eq. 12 `Σ_j δ_ij W_j + Δ_i = 0` with `δ_ij = Σ_k ±f_k(r_i, r_j)` (the
//! "deformed basis" coefficient `d` of Eq. 12-14 is the next shim's own
//! flexibility, kept inside `δ_ii` here). Eq. 13-14's progressive reduction is
//! an elimination order of the same linear system; this module solves it
//! directly.
//!
//! Contacts are unilateral: a contact whose force would be negative (the
//! shims would have to pull each other) is released, a released one whose gap
//! would close is re-engaged. The gaps `g = G W + g_ext` and forces form a
//! linear complementarity problem `W ≥ 0, g ≥ 0, W·g = 0` with `G` symmetric
//! positive definite (Maxwell's reciprocity), which has exactly one solution.
//! It is found by principal pivoting with Murty's least-index rule (flip the
//! first inconsistent contact, re-solve), which terminates for any positive
//! definite `G` and any starting active set.
//!
//! # Preload, seat and backing
//!
//! The seat on the piston holds the first shim's tip at the initial
//! deflection `y0` (Eq. 18, a dished piston or preload washer): the seat is a
//! contact at `a_1` pushing the first shim with gap `y_1(a_1) − y0`. The valve
//! is closed while the seat pushes; the lift is the seat gap, and the flow area
//! `A = 2π a_1 (y_1 − y0)` (Eq. 17-18). A rigid backing shim or spacer of
//! radius `r_s` at axial clearance `c` behind the last shim is a contact with
//! gap `c − y_n(min(r_s, a_n))`.
//!
//! # Outputs
//!
//! Lift, flow area, each shim's tip deflection, the contact forces, and the
//! largest surface bending stress `σ = 6 max(|M_r|, |M_t|)/t²` over each
//! shim (sampled at 33 radii and every load radius) with the shim it is in.
//! The lift is piecewise linear in `Δp` (linear plates, finitely many active
//! sets): [`LiftTable`] tabulates it once per build for the time integration,
//! with the opening pressure as an exact breakpoint.

use super::roark_plate::{AnnularPlate, PlateResponse};
use crate::node_index::NodeIndex;
use crate::param::{non_negative, positive, ParamError};
use std::f64::consts::PI;

/// One shim of a stack.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShimLayer {
    /// Outer radius, m.
    pub outer_radius: f64,
    /// Thickness, m.
    pub thickness: f64,
}

/// One shim's deflected shape: radii (m) and deflections (m).
pub type ShimShape = (Vec<f64>, Vec<f64>);

/// A rigid backing shim or spacer behind the last shim.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBacking {
    /// Radius of its edge, m (above the clamp radius).
    pub radius: f64,
    /// Axial clearance to the undeformed last shim, m (0: touching).
    pub clearance: f64,
}

/// Build-sheet parameters of a force-method stack.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceMethodStackParams {
    /// Clamp radius b, m.
    pub clamp_radius: f64,
    /// Inner radius r0 of the pressure annulus on the first shim, m.
    pub load_radius: f64,
    /// Initial deflection y0 at the first shim's tip, m (Eq. 18).
    pub preload: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
    /// The shims, the first (against the piston) first.
    pub shims: Vec<ShimLayer>,
    /// Optional rigid backing shim or spacer.
    pub backing: Option<RigidBacking>,
}

/// The load radius of seed 004 Eq. 15 from the first shim's outer radius `a1`
/// (m) and the port area `A_s` (m²): `r0 = sqrt(a1² − A_s/π)`.
pub fn load_radius_from_port_area(a1: f64, port_area: f64) -> Result<f64, ParamError> {
    let a1 = positive("shims[0].outer_radius", a1, "m")?;
    let s = positive("port_area", port_area, "m^2")?;
    if s >= PI * a1 * a1 {
        return Err(ParamError::new(
            "port_area",
            s,
            "m^2",
            &format!(
                "must be below the first shim's area pi*a1^2 ({} m^2)",
                PI * a1 * a1
            ),
        ));
    }
    Ok((a1 * a1 - s / PI).sqrt())
}

/// The solution of a stack at one pressure difference.
#[derive(Debug, Clone, PartialEq)]
pub struct StackSolution {
    /// Pressure difference, Pa.
    pub dp: f64,
    /// Lift of the first shim's tip off the seat, `y_1 − y0 ≥ 0`, m.
    pub lift: f64,
    /// Flow area `2π a_1 · lift`, m² (Eq. 17-18).
    pub flow_area: f64,
    /// Each shim's tip deflection from the clamp plane, m.
    pub tip_deflections: Vec<f64>,
    /// Contact force between shim k and k+1 (N, ≥ 0), then the backing's if any.
    pub contact_forces: Vec<f64>,
    /// Seat reaction on the first shim, N (≥ 0, 0 once open).
    pub seat_force: f64,
    /// Largest surface bending stress, Pa.
    pub max_stress: f64,
    /// Index (0-based) of the shim holding it.
    pub max_stress_shim: usize,
    /// Active-set iterations used.
    pub iterations: usize,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Contact {
    radius: f64,
    /// (body, sign): +1 for the body behind (pushed in +), −1 for the front one.
    bodies: [(usize, f64); 2],
    n_bodies: usize,
    g0: f64,
}

/// A validated stack, its flexibility matrix precomputed.
#[derive(Debug, Clone)]
pub struct ForceMethodStack {
    p: ForceMethodStackParams,
    plates: Vec<AnnularPlate>,
    contacts: Vec<Contact>,
    g: Vec<f64>,
    /// Gap of each contact per pascal (the pressure's Δ_i of Eq. 12).
    g_q: Vec<f64>,
    n_seat_interfaces: usize,
}

/// Largest active-set iterations per contact before giving up.
const MAX_PIVOTS_PER_CONTACT: usize = 64;

impl ForceMethodStack {
    /// Validates the parameters and builds the flexibility matrix.
    pub fn new(p: ForceMethodStackParams) -> Result<Self, ParamError> {
        let b = positive("clamp_radius", p.clamp_radius, "m")?;
        non_negative("preload", p.preload, "m")?;
        if p.shims.is_empty() {
            return Err(ParamError::other(
                "shims",
                "0 shims",
                "",
                "must have at least one shim",
            ));
        }
        let mut plates = Vec::with_capacity(p.shims.len());
        for (i, s) in p.shims.iter().enumerate() {
            let pl = AnnularPlate::new(
                b,
                s.outer_radius,
                s.thickness,
                p.youngs_modulus,
                p.poisson_ratio,
            )
            .map_err(|mut e| {
                if !e.path.starts_with("material") && e.path != "clamp_radius" {
                    e.path = format!("shims[{i}].{}", e.path);
                }
                e
            })?;
            plates.push(pl);
        }
        let a1 = p.shims[0].outer_radius;
        let r0 = positive("load_radius", p.load_radius, "m")?;
        if r0 < b || r0 >= a1 {
            return Err(ParamError::new(
                "load_radius",
                r0,
                "m",
                &format!("must be >= clamp_radius ({b} m) and below the first shim's outer radius ({a1} m)"),
            ));
        }
        let n = plates.len();
        let mut contacts = vec![Contact {
            radius: a1,
            bodies: [(0, 1.0), (0, 0.0)],
            n_bodies: 1,
            g0: -p.preload,
        }];
        for k in 0..n - 1 {
            contacts.push(Contact {
                radius: p.shims[k].outer_radius.min(p.shims[k + 1].outer_radius),
                bodies: [(k + 1, 1.0), (k, -1.0)],
                n_bodies: 2,
                g0: 0.0,
            });
        }
        let n_seat_interfaces = contacts.len();
        if let Some(bk) = p.backing {
            let rs = positive("backing.radius", bk.radius, "m")?;
            if rs <= b * (1.0 + 1e-6) {
                return Err(ParamError::new(
                    "backing.radius",
                    rs,
                    "m",
                    &format!("must be above clamp_radius ({b} m); a backing at the clamp is part of the clamp"),
                ));
            }
            let c = non_negative("backing.clearance", bk.clearance, "m")?;
            contacts.push(Contact {
                radius: rs.min(p.shims[n - 1].outer_radius),
                bodies: [(n - 1, -1.0), (0, 0.0)],
                n_bodies: 1,
                g0: c,
            });
        }
        let m = contacts.len();
        let mut g = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                let (ci, cj) = (&contacts[i], &contacts[j]);
                let mut s = 0.0;
                for &(bi, si) in &ci.bodies[..ci.n_bodies] {
                    for &(bj, sj) in &cj.bodies[..cj.n_bodies] {
                        if bi == bj {
                            s += si * sj * plates[bi].flexibility(ci.radius, cj.radius);
                        }
                    }
                }
                g[i * m + j] = s;
            }
        }
        let g_q = contacts
            .iter()
            .map(|c| {
                c.bodies[..c.n_bodies]
                    .iter()
                    .filter(|(k, _)| *k == 0)
                    .map(|(_, s)| s * plates[0].annular_pressure(1.0, r0, c.radius).deflection)
                    .sum()
            })
            .collect();
        Ok(Self {
            p,
            plates,
            contacts,
            g,
            g_q,
            n_seat_interfaces,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &ForceMethodStackParams {
        &self.p
    }

    /// The shims as plates.
    pub fn plates(&self) -> &[AnnularPlate] {
        &self.plates
    }

    /// Number of unilateral contacts (seat, interfaces, backing).
    pub fn n_contacts(&self) -> usize {
        self.contacts.len()
    }

    /// Circumference of the valve opening `2π a_1`, m.
    pub fn circumference(&self) -> f64 {
        2.0 * PI * self.p.shims[0].outer_radius
    }

    /// Solves the contact problem at `dp` (Pa) starting from `active` (one flag
    /// per contact; `None`: all closed). Returns the forces of all contacts and
    /// the pivots used.
    pub fn contact_forces(
        &self,
        dp: f64,
        active: Option<&[bool]>,
    ) -> Result<(Vec<f64>, usize), ParamError> {
        let m = self.contacts.len();
        let g_ext: Vec<f64> = (0..m)
            .map(|i| dp * self.g_q[i] + self.contacts[i].g0)
            .collect();
        let mut act: Vec<bool> = match active {
            Some(a) if a.len() == m => a.to_vec(),
            Some(a) => {
                return Err(ParamError::other(
                    "active",
                    format!("{} flags", a.len()),
                    "",
                    &format!("must have one flag per contact ({m})"),
                ))
            }
            None => vec![true; m],
        };
        let g_scale = g_ext.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(1e-15);
        let diag_max = (0..m).fold(0.0f64, |s, i| s.max(self.g[i * m + i]));
        let tol_g = 1e-10 * g_scale;
        let tol_z = 1e-10 * g_scale / diag_max;
        let mut z = vec![0.0; m];
        let mut a_mat = Vec::with_capacity(m * m);
        let mut rhs = Vec::with_capacity(m);
        let max_pivots = MAX_PIVOTS_PER_CONTACT * m + 8;
        for it in 0..max_pivots {
            let idx: Vec<usize> = (0..m).filter(|&i| act[i]).collect();
            a_mat.clear();
            rhs.clear();
            for &i in &idx {
                for &j in &idx {
                    a_mat.push(self.g[i * m + j]);
                }
                rhs.push(-g_ext[i]);
            }
            solve_dense(&mut a_mat, &mut rhs, idx.len());
            z.iter_mut().for_each(|v| *v = 0.0);
            for (k, &i) in idx.iter().enumerate() {
                z[i] = rhs[k];
            }
            let flip = (0..m).find(|&i| {
                if act[i] {
                    z[i] < -tol_z
                } else {
                    let gi: f64 = (0..m).map(|j| self.g[i * m + j] * z[j]).sum::<f64>() + g_ext[i];
                    gi < -tol_g
                }
            });
            match flip {
                None => {
                    z.iter_mut().for_each(|v| *v = v.max(0.0));
                    return Ok((z, it + 1));
                }
                Some(i) => act[i] = !act[i],
            }
        }
        Err(ParamError::new(
            "shims",
            dp,
            "Pa",
            "contact iteration did not converge (degenerate stack)",
        ))
    }

    /// The response of shim `k` at `r` to the pressure and the contact forces `z`.
    fn shim_response(&self, k: usize, dp: f64, z: &[f64], r: f64) -> PlateResponse {
        let pl = &self.plates[k];
        let mut out = if k == 0 {
            pl.annular_pressure(dp, self.p.load_radius, r)
        } else {
            PlateResponse::default()
        };
        for (c, &zc) in self.contacts.iter().zip(z) {
            if zc == 0.0 {
                continue;
            }
            for &(bk, s) in &c.bodies[..c.n_bodies] {
                if bk == k {
                    out = out.plus(s * zc, &pl.ring_load(1.0, c.radius, r));
                }
            }
        }
        out
    }

    /// Lift only (no stresses), m.
    pub fn lift(&self, dp: f64) -> Result<f64, ParamError> {
        if dp <= 0.0 {
            return Ok(0.0);
        }
        let (z, _) = self.contact_forces(dp, None)?;
        if z[0] > 0.0 {
            // The seat still pushes: closed.
            return Ok(0.0);
        }
        let m = self.contacts.len();
        let g0: f64 =
            (0..m).map(|j| self.g[j] * z[j]).sum::<f64>() + dp * self.g_q[0] + self.contacts[0].g0;
        Ok(g0.max(0.0))
    }

    /// The full solution at `dp` (Pa).
    pub fn solve(&self, dp: f64) -> Result<StackSolution, ParamError> {
        if !dp.is_finite() {
            return Err(ParamError::new("dp", dp, "Pa", "must be finite"));
        }
        let (z, iterations) = self.contact_forces(dp, None)?;
        let n = self.plates.len();
        let tip: Vec<f64> = (0..n)
            .map(|k| {
                self.shim_response(k, dp, &z, self.plates[k].outer_radius())
                    .deflection
            })
            .collect();
        let lift = if z[0] > 0.0 {
            0.0
        } else {
            (tip[0] - self.p.preload).max(0.0)
        };
        let (mut s_max, mut k_max) = (0.0f64, 0usize);
        for k in 0..n {
            let pl = &self.plates[k];
            let (b, a) = (pl.inner_radius(), pl.outer_radius());
            let mut radii: Vec<f64> = (0..=32).map(|i| b + (a - b) * i as f64 / 32.0).collect();
            radii.extend(self.contacts.iter().map(|c| c.radius).filter(|&r| r <= a));
            radii.push(self.p.load_radius.min(a));
            for r in radii {
                let s = self
                    .shim_response(k, dp, &z, r)
                    .bending_stress(pl.thickness());
                if s > s_max {
                    s_max = s;
                    k_max = k;
                }
            }
        }
        let mut contact_forces: Vec<f64> = z[1..self.n_seat_interfaces].to_vec();
        contact_forces.extend_from_slice(&z[self.n_seat_interfaces..]);
        Ok(StackSolution {
            dp,
            lift,
            flow_area: self.circumference() * lift,
            tip_deflections: tip,
            contact_forces,
            seat_force: z[0],
            max_stress: s_max,
            max_stress_shim: k_max,
            iterations,
        })
    }

    /// Deflection of every shim at `points` radii from the clamp to its tip at
    /// `dp` (Pa): for each shim the radii (m) and deflections (m).
    pub fn deflected_shape(&self, dp: f64, points: usize) -> Result<Vec<ShimShape>, ParamError> {
        let (z, _) = self.contact_forces(dp, None)?;
        let n = points.max(2);
        Ok((0..self.plates.len())
            .map(|k| {
                let (b, a) = (self.plates[k].inner_radius(), self.plates[k].outer_radius());
                let r: Vec<f64> = (0..n)
                    .map(|i| b + (a - b) * i as f64 / (n - 1) as f64)
                    .collect();
                let y = r
                    .iter()
                    .map(|&ri| self.shim_response(k, dp, &z, ri).deflection)
                    .collect();
                (r, y)
            })
            .collect())
    }

    /// Tabulates the lift on `[0, dp_max]` with `points` samples (≥ 2) plus
    /// the opening pressure.
    pub fn lift_table(&self, dp_max: f64, points: usize) -> Result<LiftTable, ParamError> {
        let dp_max = positive("table_max_pressure", dp_max, "Pa")?;
        if points < 2 {
            return Err(ParamError::new(
                "table_points",
                points as f64,
                "",
                "must be >= 2",
            ));
        }
        let mut dp: Vec<f64> = (0..points)
            .map(|i| dp_max * i as f64 / (points - 1) as f64)
            .collect();
        // Opening pressure: the lift is 0 below it and increasing above.
        if self.p.preload > 0.0 {
            let (mut lo, mut hi) = (0.0, dp_max);
            if self.lift(hi)? > 0.0 {
                for _ in 0..80 {
                    let mid = 0.5 * (lo + hi);
                    if self.lift(mid)? > 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                dp.push(lo);
                dp.sort_by(|a, b| a.partial_cmp(b).unwrap());
                dp.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * dp_max);
            }
        }
        let lift = dp
            .iter()
            .map(|&q| self.lift(q))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(LiftTable {
            index: NodeIndex::new(&dp),
            dp,
            lift,
            circumference: self.circumference(),
        })
    }
}

/// The lift-pressure relation of a stack, tabulated once per build.
#[derive(Debug, Clone, PartialEq)]
pub struct LiftTable {
    dp: Vec<f64>,
    lift: Vec<f64>,
    circumference: f64,
    /// Bucket index of `dp`.
    index: NodeIndex,
}

impl LiftTable {
    /// The pressure samples, Pa.
    pub fn pressures(&self) -> &[f64] {
        &self.dp
    }

    /// The lifts, m.
    pub fn lifts(&self) -> &[f64] {
        &self.lift
    }

    /// Valve circumference `2π a_1`, m.
    pub fn circumference(&self) -> f64 {
        self.circumference
    }

    /// Lift (m) and `d lift/d Δp` (m/Pa) at `dp`: linear interpolation, 0 for
    /// `dp ≤ 0`, the last segment extended beyond the table.
    #[inline]
    pub fn lift_and_slope(&self, dp: f64) -> (f64, f64) {
        if dp <= 0.0 {
            return (0.0, 0.0);
        }
        let i = self.index.interval(&self.dp, dp);
        let s = (self.lift[i + 1] - self.lift[i]) / (self.dp[i + 1] - self.dp[i]);
        ((self.lift[i] + s * (dp - self.dp[i])).max(0.0), s)
    }

    /// Flow area `2π a_1 · lift` (m²) at `dp`.
    pub fn area(&self, dp: f64) -> f64 {
        self.circumference * self.lift_and_slope(dp).0
    }
}

/// Solves `A x = b` in place (dense, partial pivoting); `b` holds `x` after.
fn solve_dense(a: &mut [f64], b: &mut [f64], n: usize) {
    for col in 0..n {
        let mut piv = col;
        for r in col + 1..n {
            if a[r * n + col].abs() > a[piv * n + col].abs() {
                piv = r;
            }
        }
        if piv != col {
            for c in 0..n {
                a.swap(col * n + c, piv * n + c);
            }
            b.swap(col, piv);
        }
        let d = a[col * n + col];
        if d == 0.0 {
            continue;
        }
        for r in col + 1..n {
            let f = a[r * n + col] / d;
            if f != 0.0 {
                for c in col..n {
                    a[r * n + c] -= f * a[col * n + c];
                }
                b[r] -= f * b[col];
            }
        }
    }
    for col in (0..n).rev() {
        let mut s = b[col];
        for c in col + 1..n {
            s -= a[col * n + c] * b[c];
        }
        let d = a[col * n + col];
        b[col] = if d == 0.0 { 0.0 } else { s / d };
    }
}
