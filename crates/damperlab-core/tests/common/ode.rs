//! Helpers shared by the solver tests: an ODE system from a closure, Robertson's
//! stiff kinetics with its reference values, a run that collects every output,
//! and a least-squares slope (for convergence orders).
//! Include with `#[path = "common/ode.rs"] mod ode;`.
#![allow(dead_code)]

use damperlab_core::integrators::*;

/// An [`OdeSystem`] from a closure (no Jacobian: implicit solvers use finite
/// differences).
pub struct FnSys<F: FnMut(f64, &[f64], &mut [f64])> {
    pub dim: usize,
    pub f: F,
}

impl<F: FnMut(f64, &[f64], &mut [f64])> OdeSystem for FnSys<F> {
    fn dim(&self) -> usize {
        self.dim
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        (self.f)(t, y, dydt)
    }
}

pub fn sys<F: FnMut(f64, &[f64], &mut [f64])>(dim: usize, f: F) -> FnSys<F> {
    FnSys { dim, f }
}

/// Runs `solver` and collects the observed states, checking that every output
/// index is reported once, in order.
pub fn run(
    solver: &mut dyn Solver,
    system: &mut dyn OdeSystem,
    y0: &[f64],
    t_out: &[f64],
) -> Result<(Vec<Vec<f64>>, SolverStats), SolverError> {
    let mut out: Vec<Vec<f64>> = Vec::with_capacity(t_out.len());
    let stats = solver.solve(system, y0, t_out, &mut |i, y| {
        assert_eq!(i, out.len(), "output index out of order");
        assert_eq!(y.len(), y0.len());
        out.push(y.to_vec());
    })?;
    assert_eq!(out.len(), t_out.len(), "not every output time was reported");
    Ok((out, stats))
}

/// Least-squares slope of `ys` against `xs`.
pub fn slope(xs: &[f64], ys: &[f64]) -> f64 {
    let n = xs.len() as f64;
    let mx = xs.iter().sum::<f64>() / n;
    let my = ys.iter().sum::<f64>() / n;
    let sxy: f64 = xs.iter().zip(ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// Robertson (1966): y1' = -k1 y1 + k3 y2 y3, y2' = k1 y1 - k3 y2 y3 - k2 y2²,
/// y3' = k2 y2², with k1 = 0.04, k2 = 3e7, k3 = 1e4 (Hairer & Wanner II, IV.1).
/// `analytic`: whether it provides its Jacobian (else implicit solvers use
/// finite differences); it counts its right-hand sides and Jacobians.
pub struct Robertson {
    pub analytic: bool,
    pub rhs_calls: u64,
    pub jac_calls: u64,
}

impl Robertson {
    pub fn new(analytic: bool) -> Self {
        Self {
            analytic,
            rhs_calls: 0,
            jac_calls: 0,
        }
    }
}

impl OdeSystem for Robertson {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
        self.rhs_calls += 1;
        d[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        d[1] = 0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] * y[1];
        d[2] = 3e7 * y[1] * y[1];
    }
    fn jacobian(&mut self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        if !self.analytic {
            return false;
        }
        self.jac_calls += 1;
        j.copy_from_slice(&[
            -0.04,
            1e4 * y[2],
            1e4 * y[1],
            0.04,
            -1e4 * y[2] - 6e7 * y[1],
            -1e4 * y[1],
            0.0,
            6e7 * y[1],
            0.0,
        ]);
        true
    }
}

/// Hairer & Wanner's reference values of [`Robertson`] at t = 40.
pub const ROBERTSON_40: [f64; 3] = [0.7158270687193135, 9.185534764529399e-6, 0.2841637457458749];
