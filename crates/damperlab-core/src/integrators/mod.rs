//! Time integrators behind one solver interface.
//!
//! A solver advances an [`OdeSystem`] `dy/dt = f(t, y)` and reports the state at a
//! list of output times (the sample times of a record) through an observer
//! callback. Explicit solvers ([`Rk4`], [`DormandPrince`]) live here; implicit
//! (stiff) solvers plug into the same [`Solver`] trait and may use
//! [`OdeSystem::jacobian`] when a model provides it.

mod dopri5;
pub mod dopri5_tableau;
mod linalg;
mod radau5;
mod rk4;

pub use dopri5::DormandPrince;
pub use radau5::{Radau5, Radau5Integrator};
pub use rk4::Rk4;

use std::fmt;

/// A first-order system of ordinary differential equations `dy/dt = f(t, y)`.
pub trait OdeSystem {
    /// Number of state variables.
    fn dim(&self) -> usize;

    /// Writes `f(t, y)` into `dydt` (length [`OdeSystem::dim`]).
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]);

    /// Writes the Jacobian `df/dy` in row-major order into `jac` (length `dim * dim`)
    /// and returns `true`; returns `false` when the system provides none, in which
    /// case an implicit solver builds one by finite differences.
    fn jacobian(&mut self, _t: f64, _y: &[f64], _jac: &mut [f64]) -> bool {
        false
    }
}

/// Step-size and tolerance settings shared by the solvers.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverSettings {
    /// Relative tolerance (adaptive solvers).
    pub rtol: f64,
    /// Absolute tolerance (adaptive solvers).
    pub atol: f64,
    /// Initial step; `None` lets the solver choose.
    pub h_init: Option<f64>,
    /// Largest step allowed, s. `f64::INFINITY` for none.
    pub h_max: f64,
    /// Smallest step allowed before the solver gives up, s.
    pub h_min: f64,
    /// Largest number of steps (accepted and rejected) in one `solve` call.
    pub max_steps: u64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: 1e-9,
            h_init: None,
            h_max: f64::INFINITY,
            h_min: 1e-14,
            max_steps: 50_000_000,
        }
    }
}

impl SolverSettings {
    /// Checks that every setting is finite and in range.
    pub fn validate(&self) -> Result<(), SolverError> {
        let bad = |what: &str, value: f64, rule: &str| {
            Err(SolverError::InvalidSettings(format!(
                "{what}: {value} {rule}"
            )))
        };
        if !(self.rtol.is_finite() && self.rtol > 0.0) {
            return bad("rtol", self.rtol, "must be a finite number > 0");
        }
        if !(self.atol.is_finite() && self.atol > 0.0) {
            return bad("atol", self.atol, "must be a finite number > 0");
        }
        if let Some(h) = self.h_init {
            if !(h.is_finite() && h > 0.0) {
                return bad("h_init", h, "s must be a finite number > 0");
            }
        }
        if self.h_max.is_nan() || self.h_max <= 0.0 {
            return bad("h_max", self.h_max, "s must be > 0");
        }
        if !(self.h_min.is_finite() && self.h_min > 0.0 && self.h_min <= self.h_max) {
            return bad("h_min", self.h_min, "s must be finite, > 0 and <= h_max");
        }
        if self.max_steps == 0 {
            return Err(SolverError::InvalidSettings(
                "max_steps: 0 must be >= 1".to_string(),
            ));
        }
        Ok(())
    }
}

/// Work counters of one `solve` call.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SolverStats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Jacobian evaluations (implicit solvers).
    pub jacobian_evals: u64,
    /// Matrix factorisations (implicit solvers).
    pub factorizations: u64,
}

impl SolverStats {
    /// Adds the counters of `other` to `self`.
    pub fn add(&mut self, other: &SolverStats) {
        self.accepted += other.accepted;
        self.rejected += other.rejected;
        self.rhs_evals += other.rhs_evals;
        self.jacobian_evals += other.jacobian_evals;
        self.factorizations += other.factorizations;
    }
}

/// Why a solver stopped. Every variant says where (time) and why.
#[derive(Debug, Clone, PartialEq)]
pub enum SolverError {
    /// A setting is out of range.
    InvalidSettings(String),
    /// The output times are not finite and non-decreasing, or `y0` has the wrong length.
    InvalidInput(String),
    /// The step size fell below `h_min` while trying to meet the tolerance.
    StepSizeTooSmall { t: f64, h: f64, h_min: f64 },
    /// More than `max_steps` steps were taken.
    TooManySteps { t: f64, max_steps: u64 },
    /// The right-hand side or the state became NaN or infinite.
    NonFinite { t: f64, component: usize },
    /// An implicit solver's Newton iteration failed at every step size tried.
    NewtonFailed { t: f64, h: f64 },
}

impl fmt::Display for SolverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SolverError::InvalidSettings(msg) => write!(f, "invalid solver setting: {msg}"),
            SolverError::InvalidInput(msg) => write!(f, "invalid solver input: {msg}"),
            SolverError::StepSizeTooSmall { t, h, h_min } => write!(
                f,
                "at t = {t:.9} s the step size {h:.3e} s fell below h_min = {h_min:.3e} s \
                 while trying to meet the tolerance (the model may be discontinuous or too stiff \
                 for this solver)"
            ),
            SolverError::TooManySteps { t, max_steps } => write!(
                f,
                "at t = {t:.9} s the solver exceeded max_steps = {max_steps} \
                 (tolerance too tight, or a stiff model on an explicit solver)"
            ),
            SolverError::NonFinite { t, component } => write!(
                f,
                "at t = {t:.9} s state component {component} became NaN or infinite"
            ),
            SolverError::NewtonFailed { t, h } => write!(
                f,
                "at t = {t:.9} s the Newton iteration did not converge (last step {h:.3e} s)"
            ),
        }
    }
}

impl std::error::Error for SolverError {}

/// A time integrator.
pub trait Solver {
    /// Short name, e.g. `"rk4"`.
    fn name(&self) -> &'static str;

    /// Integrates `sys` from `t_out[0]`, where the state is `y0`, to the last output time.
    ///
    /// `observe(i, y)` is called once for every output time `t_out[i]`, in order,
    /// `i = 0` included (with `y0`). `t_out` must be finite and non-decreasing.
    /// Adaptive solvers fill intermediate output times by dense output; fixed-step
    /// solvers land on each output time exactly.
    fn solve(
        &mut self,
        sys: &mut dyn OdeSystem,
        y0: &[f64],
        t_out: &[f64],
        observe: &mut dyn FnMut(usize, &[f64]),
    ) -> Result<SolverStats, SolverError>;
}

/// Reports the output times at the initial time `t_out[0]` (possibly
/// repeated) with `y0`, and all of them for an empty state (nothing to
/// integrate). Returns `(t0, t_end, next)`, `next` the first output time still
/// to be reached, or `None` when every output time has been reported. Shared by
/// the adaptive solvers.
pub(crate) fn observe_initial(
    y0: &[f64],
    t_out: &[f64],
    observe: &mut dyn FnMut(usize, &[f64]),
) -> Option<(f64, f64, usize)> {
    let (&t0, &t_end) = t_out.first().zip(t_out.last())?;
    observe(0, y0);
    let mut next = 1;
    while next < t_out.len() && t_out[next] <= t0 {
        observe(next, y0);
        next += 1;
    }
    if next == t_out.len() {
        return None;
    }
    if y0.is_empty() {
        for i in next..t_out.len() {
            observe(i, y0);
        }
        return None;
    }
    Some((t0, t_end, next))
}

/// Checks the arguments common to every solver.
pub(crate) fn check_solve_input(
    sys: &dyn OdeSystem,
    y0: &[f64],
    t_out: &[f64],
) -> Result<(), SolverError> {
    if y0.len() != sys.dim() {
        return Err(SolverError::InvalidInput(format!(
            "y0 has {} components, the system has {}",
            y0.len(),
            sys.dim()
        )));
    }
    if let Some(i) = y0.iter().position(|v| !v.is_finite()) {
        return Err(SolverError::InvalidInput(format!(
            "y0[{i}] = {} is not finite",
            y0[i]
        )));
    }
    for (i, w) in t_out.windows(2).enumerate() {
        if !(w[0].is_finite() && w[1].is_finite()) || w[1] < w[0] {
            return Err(SolverError::InvalidInput(format!(
                "output times must be finite and non-decreasing: t[{i}] = {}, t[{}] = {}",
                w[0],
                i + 1,
                w[1]
            )));
        }
    }
    if t_out.len() == 1 && !t_out[0].is_finite() {
        return Err(SolverError::InvalidInput(format!(
            "output time t[0] = {} is not finite",
            t_out[0]
        )));
    }
    Ok(())
}
