//! Helpers shared by the solver tests: an ODE system from a closure, a run that
//! collects every output, and a least-squares slope (for convergence orders).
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
