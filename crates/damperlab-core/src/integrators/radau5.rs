//! Adaptive implicit Runge-Kutta method Radau IIA of order 5 (three stages) for
//! stiff systems, with dense output: see [`Radau5`].

use super::linalg::{lu_factor, lu_factor_complex, lu_solve, lu_solve_complex};
use super::{
    check_solve_input, observe_initial, OdeSystem, Solver, SolverError, SolverSettings, SolverStats,
};

/// Unit of round-off used in the safeguards below.
const UROUND: f64 = f64::EPSILON;

/// `√6`.
const SQ6: f64 = 2.449489742783178;
// Nodes c1, c2 (c3 = 1) and the differences used by the dense output.
const C1: f64 = (4.0 - SQ6) / 10.0;
const C2: f64 = (4.0 + SQ6) / 10.0;
const C1M1: f64 = C1 - 1.0;
const C2M1: f64 = C2 - 1.0;
const C1MC2: f64 = C1 - C2;

// Error-estimate weights `γ̂ e_i` (the `dd_i` of RADAU5).
const DD1: f64 = -(13.0 + 7.0 * SQ6) / 3.0;
const DD2: f64 = (-13.0 + 7.0 * SQ6) / 3.0;
const DD3: f64 = -1.0 / 3.0;

// Eigenvalues of A⁻¹: γ̂ (real) and α̂ ± iβ̂, with
// γ̂ = 30 / (6 + 81^(1/3) - 9^(1/3)),
// α̂ + iβ̂ = 60 / (12 - 81^(1/3) + 9^(1/3) - i √3 (81^(1/3) + 9^(1/3))).
const GAMMA: f64 = 3.637834252744496;
const ALPHA: f64 = 2.6810828736277523;
const BETA: f64 = 3.0504301992474105;

// T with T⁻¹ A⁻¹ T = [[γ̂, 0, 0], [0, α̂, -β̂], [0, β̂, α̂]] (T32 = 1, T33 = 0), and T⁻¹,
// the matrices of Hairer's RADAU5.
const T11: f64 = 0.09123239487089295;
const T12: f64 = -0.1412552950209542;
const T13: f64 = -0.030029194105147424;
const T21: f64 = 0.241717932707107;
const T22: f64 = 0.20412935229379994;
const T23: f64 = 0.3829421127572619;
const T31: f64 = 0.966048182615093;
const TI11: f64 = 4.325579890063155;
const TI12: f64 = 0.33919925181580984;
const TI13: f64 = 0.5417705399358749;
const TI21: f64 = -4.178718591551905;
const TI22: f64 = -0.32768282076106237;
const TI23: f64 = 0.47662355450055044;
const TI31: f64 = -0.5028726349457868;
const TI32: f64 = 2.571926949855605;
const TI33: f64 = -0.5960392048282249;

/// Largest number of simplified-Newton iterations per step.
const NIT: u32 = 7;
/// Extra factor on the retried step after a Newton failure with a Jacobian
/// evaluated at the step's start (see [`Radau5`], "Step-size control").
const FRESH_JACOBIAN_CUT: f64 = 0.5;
/// Safety factor of the step-size prediction.
const SAFE: f64 = 0.9;
/// Keep the Jacobian after an accepted step when the Newton contraction rate was below this.
const THET: f64 = 0.001;
/// Keep the step (and the factorisation) when `h_new / h` lies in `[QUOT1, QUOT2]`.
const QUOT1: f64 = 1.0;
const QUOT2: f64 = 1.2;
/// Largest ratio `h / h_new` (the step shrinks at most 5x per attempt).
const FACL: f64 = 5.0;
/// Smallest ratio `h / h_new` (the step grows at most 8x per step).
const FACR: f64 = 1.0 / 8.0;
/// Exponent of the tolerance transformation `rtol' = 0.1 rtol^(2/3)`.
const TOL_EXPONENT: f64 = 2.0 / 3.0;

/// Adaptive Radau IIA solver of order 5 (three stages) for stiff systems, with
/// simplified Newton iterations on the transformed real/complex systems, an
/// embedded error estimate, a predictive step-size controller and dense output
/// from the collocation polynomial: a Rust implementation of the method of
/// E. Hairer and G. Wanner's RADAU5 code.
///
/// The method is A-stable and L-stable, so the step is limited by accuracy
/// only, not by the stiffness of the model (e.g. the fast pressure dynamics of
/// compressible oil). Each Jacobian update costs one real and one complex LU
/// factorisation of an `n × n` matrix; each Newton iteration three
/// right-hand-side evaluations and two forward/back substitutions. All work
/// arrays are allocated once per [`Solver::solve`] call; nothing is allocated
/// in the step loop. To integrate over many short intervals (co-simulation
/// steps) without starting afresh and allocating each time, use a
/// [`Radau5Integrator`] ([`Radau5::integrator`]).
///
/// A fixed-step mode, useful for convergence studies, is obtained with
/// `h_init = Some(h)`, `h_max = h` and tolerances so loose that no step is
/// rejected (e.g. `rtol = atol = 1e10`). Note that the Newton iteration is then
/// stopped after the first iteration too (its tolerance follows `rtol`), which
/// gives the exact Runge-Kutta solution only for linear problems.
///
/// # Method
///
/// Radau IIA with `s = 3` is the collocation method at the nodes
/// `c = ((4 - √6)/10, (4 + √6)/10, 1)` (E. Hairer, G. Wanner, *Solving Ordinary
/// Differential Equations II*, 2nd ed., Springer 1996, section IV.5):
///
/// ```text
///  (4-√6)/10 | (88-7√6)/360     (296-169√6)/1800  (-2+3√6)/225
///  (4+√6)/10 | (296+169√6)/1800 (88+7√6)/360      (-2-3√6)/225
///      1     | (16-√6)/36       (16+√6)/36        1/9
///  ----------+-----------------------------------------------
///            | (16-√6)/36       (16+√6)/36        1/9
/// ```
///
/// It has order 5 (local error `O(h^6)`), stage order 3, and its stability
/// function is the (2,3) Padé approximant of `e^z`, with `R(∞) = 0`. With the
/// stage increments `Z_i = Y_i - y0` a step of size `h` from `(t0, y0)` solves
///
/// ```text
/// Z = h (A ⊗ I) F(Z),   F(Z)_i = f(t0 + c_i h, y0 + Z_i),   y1 = y0 + Z_3
/// ```
///
/// (`b` equals the last row of `A`). The implementation follows section IV.8 of
/// Hairer & Wanner and E. Hairer, G. Wanner, "Stiff differential equations
/// solved by Radau methods", *J. Comput. Appl. Math.* 111 (1999) 93-111:
///
/// * **Simplified Newton on the transformed system.** With `J ≈ ∂f/∂y(t0, y0)`
///   and `T` such that `T⁻¹ A⁻¹ T = diag(γ̂, [[α̂, -β̂], [β̂, α̂]])`
///   (`γ̂ = 3.6378…`, `α̂ ± iβ̂ = 2.6811… ± 3.0504…i`), the iterates
///   `W = (T⁻¹ ⊗ I) Z` are corrected by one real and one complex `n × n` solve:
///
///   ```text
///   (γ̂/h I - J) ΔW1            = (T⁻¹F)_1 - γ̂/h W1
///   ((α̂+iβ̂)/h I - J)(ΔW2+iΔW3) = (T⁻¹F)_2 + i(T⁻¹F)_3 - (α̂+iβ̂)/h (W2+iW3)
///   ```
///
///   with `(T⁻¹F)_k = Σ_j (T⁻¹)_kj F(Z)_j`, then `W += ΔW`, `Z = (T ⊗ I) W`.
///   The first step starts from `Z = 0`; later steps from the collocation
///   polynomial of the previous step, extrapolated.
/// * **Stopping criterion.** With `θ_k = ‖ΔW_k‖ / ‖ΔW_{k-1}‖` (geometric mean of
///   the last two ratios from `k = 3` on) and `η_k = θ_k / (1 - θ_k)`, the iteration
///   stops when `η_k ‖ΔW_k‖ <= κ`, `κ = max(10 u / rtol', min(0.03, √rtol'))`.
///   It is abandoned (the step is halved) when `θ_k >= 0.99` or after 7
///   iterations, and the step is reduced by `0.8 q^(-1/(4 + 6 - k))`,
///   `q = clamp(θ_k^(6-k) η_k ‖ΔW_k‖ / κ, 1e-4, 20)`, when the iteration is
///   predicted not to converge in time (`q >= 1`).
/// * **Error estimate** (the embedded formula of order 3 filtered by the
///   implicit Euler-like factor, Hairer & Wanner IV.8):
///
///   ```text
///   err = (I - h γ0 J)⁻¹ [ γ0 h f(t0, y0) + e1 Z1 + e2 Z2 + e3 Z3 ],   γ0 = 1/γ̂,
///   (e1, e2, e3) = γ0 ( -(13 + 7√6)/3, (-13 + 7√6)/3, -1/3 ),
///   ```
///
///   measured as `‖err‖ = sqrt( (1/n) Σ_i (err_i / (atol' + rtol' |y0_i|))² )`.
///   On the first step and after a rejection, when `‖err‖ >= 1`, the estimate is
///   refined once with `f(t0, y0 + err)` in place of `f(t0, y0)`, which removes
///   the spurious large values the first formula gives for very stiff components.
/// * **Tolerances.** As in RADAU5 the user's tolerances are transformed to
///   `rtol' = 0.1 rtol^(2/3)`, `atol' = rtol' · atol / rtol`, so that the global
///   error of the order-5 solution is close to the requested tolerance although
///   the estimate is of lower order. `rtol` must exceed `10 ε`.
///
/// # Step-size control
///
/// A step is accepted when `‖err‖ < 1`. With `k` the number of Newton iterations
/// of the step and `fac = min(0.9, 0.9 (1 + 2·7) / (k + 2·7))`,
///
/// ```text
/// q = clamp( ‖err‖^(1/4) / fac, 1/8, 5 ),
/// q = max( q, clamp( (h_acc / h) (‖err‖² / ‖err_acc‖)^(1/4) / 0.9, 1/8, 5 ) ),
/// h_new = h / q,
/// ```
///
/// where the second line, the predictive controller of K. Gustafsson
/// ("Control-theoretic techniques for stepsize selection in implicit Runge-Kutta
/// methods", *ACM TOMS* 20 (1994) 496-517; Hairer & Wanner IV.8), is
/// used from the second accepted step on, with `h_acc`, `‖err_acc‖ = max(‖err‖, 0.01)`
/// of the previous accepted step. A rejected step is retried with `h_new` (with
/// `h/10` on the very first step); after a rejection the step may not grow.
/// After an accepted step the Jacobian is kept when the Newton contraction rate
/// was `θ <= 0.001`, and then the step (and its LU factors) too when
/// `1 <= h_new / h <= 1.2`. When the Newton iteration fails, the step is halved
/// (or cut by Hairer's factor for slow convergence) and the Jacobian is
/// re-evaluated unless it is current; when it was current (evaluated at the
/// step's start), the cut is doubled: the simplified iteration then failed with
/// the best Jacobian it can have, because the slope of the system changes
/// strongly across the step (a stiff chamber pressure at a valve's opening or
/// stop), and in the stiff regime `h·|λ| ≫ 1` its contraction rate hardly
/// improves until the step is well below `1/|λ|`. On the twin-tube FMU at a
/// 1 ms communication step this takes a quarter off the worst step's work. The step never exceeds
/// `h_max`; only the last step is clipped to end exactly at the last output time.
///
/// A given `h_init` is used as the first step (limited to `[h_min, h_max]`). When
/// `h_init` is `None` it is chosen as in Hairer's `hinit` (Hairer, Nørsett, Wanner,
/// *Solving ODEs I*, section II.4) in the norm above: `h0 = 0.01 ‖y0‖ / ‖f0‖`
/// (or `1e-6`), `d2 = ‖f(t0 + h0, y0 + h0 f0) - f0‖ / h0`,
/// `h = min(100 h0, (0.01 / max(‖f0‖, d2))^(1/4), h_max)`; one extra rhs evaluation.
///
/// # Jacobian
///
/// [`OdeSystem::jacobian`] is used when it returns `true`. Otherwise the
/// Jacobian is built by forward differences, column by column, with the
/// increment `δ_j = √ε · max(|y_j|, 1e-5)` (`n` rhs evaluations; if a column
/// gives NaN/infinite values the backward difference is tried). A Jacobian that
/// is not finite stops the solver with [`SolverError::NonFinite`] naming the
/// offending row. [`SolverStats::rhs_evals`] counts every evaluation, those of
/// the finite differences included; [`SolverStats::jacobian_evals`] counts
/// Jacobian updates (analytic or not) and [`SolverStats::factorizations`] the
/// (real + complex) factorisation pairs. [`SolverStats::rejected`] counts every
/// attempt that was not accepted (error test, Newton failure, singular matrix,
/// NaN); `accepted + rejected` is what [`SolverSettings::max_steps`] limits.
///
/// # Dense output
///
/// Output times inside an accepted step `[t0, t0 + h]` take the value of the
/// collocation polynomial `u` of degree 3 through `(t0, y0)` and
/// `(t0 + c_i h, y0 + Z_i)`, in Newton form with `s = (t - t0)/h - 1 ∈ [-1, 0]`:
///
/// ```text
/// u = y1 + s (d1 + (s - c2 + 1)(d2 + (s - c1 + 1) d3)),
/// d1 = (Z2 - Z3)/(c2 - 1),  a = (Z1 - Z2)/(c1 - c2),
/// d2 = (a - d1)/(c1 - 1),   d3 = d2 - (a - Z1/c1)/c2,
/// ```
///
/// accurate to `O(h^4)` between the steps (stage order 3) and exact at the step ends.
///
/// # Accuracy on stiff components
///
/// The filter `(I - h γ0 J)⁻¹` makes the estimate of a very stiff component
/// that is slaved to a slow forcing (`y ≈ g(t)`, like an oil pressure following
/// the piston velocity) as small as that component's step-end error, which is
/// `O(h³/|λ|)`. Two consequences, shared with RADAU5 itself:
///
/// * the achieved error of such a component follows the internal tolerance
///   `rtol'` (about `1e-5` for `rtol = 1e-6`) rather than `rtol`;
/// * when nothing else limits the step, steps can become much longer than the
///   time scale of the forcing. The step-end values stay accurate, but the cubic
///   dense output cannot follow `g` between them (for `y' = -1e6 (y - cos t) -
///   sin t` the steps grow to about 5 s and the dense output is off by 0.6).
///   Limit `h_max` to the time scale of the input, e.g. its sample interval,
///   when states are needed between steps.
///
/// # Failures
///
/// A NaN/infinite right-hand side at a stage (or at the new state) is treated as
/// a Newton failure: the step is halved and retried. When a reduction would take
/// the step below `h_min` the solver stops with [`SolverError::NonFinite`] (if
/// the last failure was a non-finite value), [`SolverError::NewtonFailed`] (if
/// Newton did not converge), or [`SolverError::StepSizeTooSmall`] (if the error
/// test failed), each with the time of the step start and the step tried.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Radau5 {
    /// Tolerances and step limits.
    pub settings: SolverSettings,
}

impl Radau5 {
    /// Creates the solver after validating `settings` (as
    /// [`SolverSettings::validate`], and `rtol > 10 ε`).
    pub fn new(settings: SolverSettings) -> Result<Self, SolverError> {
        check_settings(&settings)?;
        Ok(Self { settings })
    }
}

fn check_settings(s: &SolverSettings) -> Result<(), SolverError> {
    s.validate()?;
    let min_rtol = 10.0 * f64::EPSILON;
    if s.rtol <= min_rtol {
        return Err(SolverError::InvalidSettings(format!(
            "rtol: {} must be > {min_rtol:e} (10 x machine epsilon) for radau5",
            s.rtol
        )));
    }
    Ok(())
}

fn first_non_finite(v: &[f64]) -> Option<usize> {
    v.iter().position(|x| !x.is_finite())
}

/// RMS norm of `v / scal`.
fn rms(v: &[f64], scal: &[f64]) -> f64 {
    let sum: f64 = v
        .iter()
        .zip(scal)
        .map(|(&vi, &si)| {
            let r = vi / si;
            r * r
        })
        .sum();
    (sum / v.len() as f64).sqrt()
}

/// Outcome of the simplified Newton iteration of one step.
enum Newton {
    /// Converged after `iterations` iterations.
    Converged { iterations: u32 },
    /// Converging too slowly: retry with the step multiplied by `factor`.
    Slow { factor: f64 },
    /// Diverged, or no convergence within [`NIT`] iterations.
    Failed,
    /// The right-hand side was NaN/infinite at a stage.
    NonFinite { component: usize },
}

/// Work arrays of one `solve` call or of one [`Radau5Integrator`].
#[derive(Clone)]
struct Work {
    n: usize,
    /// State at the current time `t`.
    y: Vec<f64>,
    /// `f(t, y)`.
    f0: Vec<f64>,
    /// Candidate state at `t + h`, then scratch.
    y_new: Vec<f64>,
    /// `f(t + h, y_new)`, then scratch.
    f_new: Vec<f64>,
    /// Error weights `atol' + rtol' |y|`.
    scal: Vec<f64>,
    /// Stage increments `Z_i`; inside an iteration also `F` and the Newton corrections.
    z1: Vec<f64>,
    z2: Vec<f64>,
    z3: Vec<f64>,
    /// Transformed increments `W = (T⁻¹ ⊗ I) Z`.
    w1: Vec<f64>,
    w2: Vec<f64>,
    w3: Vec<f64>,
    /// Divided differences of the collocation polynomial of the last accepted step.
    d1: Vec<f64>,
    d2: Vec<f64>,
    d3: Vec<f64>,
    /// Stage argument / error vector.
    tmp: Vec<f64>,
    /// `(e1 Z1 + e2 Z2 + e3 Z3) / (γ0 h)` of the error estimate.
    est: Vec<f64>,
    /// Dense-output state.
    y_dense: Vec<f64>,
    /// Jacobian, row-major.
    jac: Vec<f64>,
    /// LU factors of `γ̂/h I - J`.
    e1: Vec<f64>,
    /// LU factors of `(α̂ + iβ̂)/h I - J` (real and imaginary parts).
    e2r: Vec<f64>,
    e2i: Vec<f64>,
    piv1: Vec<usize>,
    piv2: Vec<usize>,
    /// Newton convergence factor `η` carried from step to step.
    faccon: f64,
    /// Newton contraction rate of the last iteration.
    theta: f64,
}

impl Work {
    fn new(n: usize) -> Self {
        let z = || vec![0.0; n];
        let zz = || vec![0.0; n * n];
        Self {
            n,
            y: z(),
            f0: z(),
            y_new: z(),
            f_new: z(),
            scal: z(),
            z1: z(),
            z2: z(),
            z3: z(),
            w1: z(),
            w2: z(),
            w3: z(),
            d1: z(),
            d2: z(),
            d3: z(),
            tmp: z(),
            est: z(),
            y_dense: z(),
            jac: zz(),
            e1: zz(),
            e2r: zz(),
            e2i: zz(),
            piv1: vec![0; n],
            piv2: vec![0; n],
            faccon: 1.0,
            theta: THET,
        }
    }

    fn set_scal(&mut self, atol: f64, rtol: f64) {
        for (s, y) in self.scal.iter_mut().zip(&self.y) {
            *s = atol + rtol * y.abs();
        }
    }

    /// Evaluates the Jacobian at `(t, y)` (`f0 = f(t, y)` must be current).
    fn jacobian(
        &mut self,
        sys: &mut dyn OdeSystem,
        t: f64,
        stats: &mut SolverStats,
    ) -> Result<(), SolverError> {
        let n = self.n;
        stats.jacobian_evals += 1;
        if !sys.jacobian(t, &self.y, &mut self.jac) {
            let sqrt_eps = f64::EPSILON.sqrt();
            for j in 0..n {
                let yj = self.y[j];
                let delta = sqrt_eps * yj.abs().max(1e-5);
                let mut bad = None;
                for sign in [1.0, -1.0] {
                    let yp = yj + sign * delta;
                    // The increment actually represented.
                    let d = yp - yj;
                    self.y[j] = yp;
                    sys.rhs(t, &self.y, &mut self.tmp);
                    stats.rhs_evals += 1;
                    self.y[j] = yj;
                    bad = first_non_finite(&self.tmp);
                    if bad.is_none() {
                        for i in 0..n {
                            self.jac[i * n + j] = (self.tmp[i] - self.f0[i]) / d;
                        }
                        break;
                    }
                }
                if let Some(component) = bad {
                    return Err(SolverError::NonFinite { t, component });
                }
            }
        }
        if let Some(k) = first_non_finite(&self.jac) {
            return Err(SolverError::NonFinite {
                t,
                component: k / n,
            });
        }
        Ok(())
    }

    /// Forms and factors `γ̂/h I - J` and `(α̂ + iβ̂)/h I - J`.
    fn factor(&mut self, h: f64) -> bool {
        let n = self.n;
        let (fac1, alphn, betan) = (GAMMA / h, ALPHA / h, BETA / h);
        for k in 0..n * n {
            self.e1[k] = -self.jac[k];
            self.e2r[k] = -self.jac[k];
            self.e2i[k] = 0.0;
        }
        for i in 0..n {
            self.e1[i * n + i] += fac1;
            self.e2r[i * n + i] += alphn;
            self.e2i[i * n + i] = betan;
        }
        lu_factor(&mut self.e1, n, &mut self.piv1).is_ok()
            && lu_factor_complex(&mut self.e2r, &mut self.e2i, n, &mut self.piv2).is_ok()
    }

    /// Starting values of the Newton iteration: zero on the first step, else the
    /// collocation polynomial of the previous step (of size `h / ratio`) extrapolated.
    fn start_values(&mut self, first: bool, ratio: f64) {
        if first {
            for v in [
                &mut self.z1,
                &mut self.z2,
                &mut self.z3,
                &mut self.w1,
                &mut self.w2,
                &mut self.w3,
            ] {
                v.fill(0.0);
            }
            return;
        }
        let (c1q, c2q, c3q) = (C1 * ratio, C2 * ratio, ratio);
        for i in 0..self.n {
            let (a1, a2, a3) = (self.d1[i], self.d2[i], self.d3[i]);
            let z1 = c1q * (a1 + (c1q - C2M1) * (a2 + (c1q - C1M1) * a3));
            let z2 = c2q * (a1 + (c2q - C2M1) * (a2 + (c2q - C1M1) * a3));
            let z3 = c3q * (a1 + (c3q - C2M1) * (a2 + (c3q - C1M1) * a3));
            self.z1[i] = z1;
            self.z2[i] = z2;
            self.z3[i] = z3;
            self.w1[i] = TI11 * z1 + TI12 * z2 + TI13 * z3;
            self.w2[i] = TI21 * z1 + TI22 * z2 + TI23 * z3;
            self.w3[i] = TI31 * z1 + TI32 * z2 + TI33 * z3;
        }
    }

    /// Simplified Newton iteration for the stages of a step of size `h` from
    /// `(t, y)` ending at `t_new`, starting from the current `z`, `w`.
    fn newton(
        &mut self,
        sys: &mut dyn OdeSystem,
        t: f64,
        h: f64,
        t_new: f64,
        fnewt: f64,
        stats: &mut SolverStats,
    ) -> Newton {
        let n = self.n;
        let (fac1, alphn, betan) = (GAMMA / h, ALPHA / h, BETA / h);
        self.faccon = self.faccon.max(UROUND).powf(0.8);
        self.theta = THET;
        let mut dyno_old = 1.0;
        let mut thq_old = 1.0;
        let mut newt = 0;
        loop {
            if newt >= NIT {
                return Newton::Failed;
            }
            // F(Z), overwriting Z.
            for (stage, c) in [(1, C1), (2, C2), (3, 1.0)] {
                let (z, ts) = match stage {
                    1 => (&mut self.z1, t + c * h),
                    2 => (&mut self.z2, t + c * h),
                    _ => (&mut self.z3, t_new),
                };
                for ((a, &y), &zi) in self.tmp.iter_mut().zip(&self.y).zip(z.iter()) {
                    *a = y + zi;
                }
                sys.rhs(ts, &self.tmp, z);
                if let Some(component) = first_non_finite(z) {
                    stats.rhs_evals += stage;
                    return Newton::NonFinite { component };
                }
            }
            stats.rhs_evals += 3;
            // Right-hand sides of the transformed linear systems.
            for i in 0..n {
                let (a1, a2, a3) = (self.z1[i], self.z2[i], self.z3[i]);
                let (w1, w2, w3) = (self.w1[i], self.w2[i], self.w3[i]);
                self.z1[i] = TI11 * a1 + TI12 * a2 + TI13 * a3 - fac1 * w1;
                self.z2[i] = TI21 * a1 + TI22 * a2 + TI23 * a3 - alphn * w2 + betan * w3;
                self.z3[i] = TI31 * a1 + TI32 * a2 + TI33 * a3 - alphn * w3 - betan * w2;
            }
            lu_solve(&self.e1, n, &self.piv1, &mut self.z1);
            lu_solve_complex(
                &self.e2r,
                &self.e2i,
                n,
                &self.piv2,
                &mut self.z2,
                &mut self.z3,
            );
            newt += 1;

            let mut sum = 0.0;
            for i in 0..n {
                let s = self.scal[i];
                let (a, b, c) = (self.z1[i] / s, self.z2[i] / s, self.z3[i] / s);
                sum += a * a + b * b + c * c;
            }
            let dyno = (sum / (3 * n) as f64).sqrt();
            if !dyno.is_finite() {
                return Newton::Failed;
            }
            if newt > 1 && newt < NIT {
                let thq = dyno / dyno_old;
                self.theta = if newt == 2 {
                    thq
                } else {
                    (thq * thq_old).sqrt()
                };
                thq_old = thq;
                if self.theta < 0.99 {
                    self.faccon = self.theta / (1.0 - self.theta);
                    let left = NIT - 1 - newt;
                    let dyth = self.faccon * dyno * self.theta.powi(left as i32) / fnewt;
                    if dyth >= 1.0 {
                        let qnewt = dyth.clamp(1e-4, 20.0);
                        let factor = 0.8 * qnewt.powf(-1.0 / (4.0 + left as f64));
                        return Newton::Slow { factor };
                    }
                } else {
                    return Newton::Failed;
                }
            }
            dyno_old = dyno.max(UROUND);
            for i in 0..n {
                let w1 = self.w1[i] + self.z1[i];
                let w2 = self.w2[i] + self.z2[i];
                let w3 = self.w3[i] + self.z3[i];
                self.w1[i] = w1;
                self.w2[i] = w2;
                self.w3[i] = w3;
                self.z1[i] = T11 * w1 + T12 * w2 + T13 * w3;
                self.z2[i] = T21 * w1 + T22 * w2 + T23 * w3;
                self.z3[i] = T31 * w1 + w2;
            }
            if self.faccon * dyno <= fnewt {
                return Newton::Converged { iterations: newt };
            }
        }
    }

    /// Error estimate of the step of size `h` from `(t, y)` just computed; with
    /// `refine`, a value `>= 1` is recomputed once with `f(t, y + err)`.
    /// May return NaN or infinity.
    fn error_estimate(
        &mut self,
        sys: &mut dyn OdeSystem,
        t: f64,
        h: f64,
        refine: bool,
        stats: &mut SolverStats,
    ) -> f64 {
        let n = self.n;
        let (hee1, hee2, hee3) = (DD1 / h, DD2 / h, DD3 / h);
        for i in 0..n {
            let e = hee1 * self.z1[i] + hee2 * self.z2[i] + hee3 * self.z3[i];
            self.est[i] = e;
            self.tmp[i] = e + self.f0[i];
        }
        lu_solve(&self.e1, n, &self.piv1, &mut self.tmp);
        let err = rms(&self.tmp, &self.scal).max(1e-10);
        if !(refine && err >= 1.0) {
            return err;
        }
        for i in 0..n {
            self.y_new[i] = self.y[i] + self.tmp[i];
        }
        sys.rhs(t, &self.y_new, &mut self.f_new);
        stats.rhs_evals += 1;
        for i in 0..n {
            self.tmp[i] = self.f_new[i] + self.est[i];
        }
        lu_solve(&self.e1, n, &self.piv1, &mut self.tmp);
        rms(&self.tmp, &self.scal).max(1e-10)
    }

    /// Divided differences of the collocation polynomial of the step just accepted.
    fn dense_coefficients(&mut self) {
        for i in 0..self.n {
            let (z1, z2, z3) = (self.z1[i], self.z2[i], self.z3[i]);
            let d1 = (z2 - z3) / C2M1;
            let ak = (z1 - z2) / C1MC2;
            let acont3 = (ak - z1 / C1) / C2;
            let d2 = (ak - d1) / C1M1;
            self.d1[i] = d1;
            self.d2[i] = d2;
            self.d3[i] = d2 - acont3;
        }
    }

    /// Writes the collocation polynomial at `s = (τ - t_new)/h ∈ [-1, 0]` of the
    /// last accepted step (ending in the state `y`) into `y_dense`.
    fn dense(&mut self, s: f64) {
        for i in 0..self.n {
            self.y_dense[i] =
                self.y[i] + s * (self.d1[i] + (s - C2M1) * (self.d2[i] + (s - C1M1) * self.d3[i]));
        }
    }
}

/// Starting step size (see the type's documentation). `f0` and `scal` must be
/// current; uses `tmp`, `f_new` and `y_dense` as scratch.
fn initial_step(
    sys: &mut dyn OdeSystem,
    w: &mut Work,
    t0: f64,
    span: f64,
    h_max: f64,
    stats: &mut SolverStats,
) -> f64 {
    let d0 = rms(&w.y, &w.scal);
    let d1 = rms(&w.f0, &w.scal);
    let mut h0 = if d0 <= 1e-5 || d1 <= 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(h_max).min(span);
    for i in 0..w.n {
        w.tmp[i] = w.y[i] + h0 * w.f0[i];
    }
    sys.rhs(t0 + h0, &w.tmp, &mut w.f_new);
    stats.rhs_evals += 1;
    for i in 0..w.n {
        w.y_dense[i] = w.f_new[i] - w.f0[i];
    }
    let d2 = rms(&w.y_dense, &w.scal) / h0;
    let h1 = if !d2.is_finite() {
        h0 * 1e-3
    } else {
        let d12 = d1.max(d2);
        if d12 <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d12).powf(0.25)
        }
    };
    (100.0 * h0).min(h1).min(h_max)
}

/// Internal tolerances of RADAU5 derived from the settings.
#[derive(Debug, Clone, Copy)]
struct Tolerances {
    /// `rtol' = 0.1 rtol^(2/3)`.
    rtol: f64,
    /// `atol' = rtol' · atol / rtol`.
    atol: f64,
    /// Newton tolerance `κ`.
    fnewt: f64,
    /// `0.9 (1 + 2 NIT)` of the step-size safety factor.
    cfac: f64,
}

impl Tolerances {
    fn new(s: &SolverSettings) -> Self {
        let rtol = 0.1 * s.rtol.powf(TOL_EXPONENT);
        let atol = rtol * (s.atol / s.rtol);
        let fnewt = (10.0 * UROUND / rtol).max(0.03_f64.min(rtol.sqrt()));
        let cfac = SAFE * f64::from(1 + 2 * NIT);
        Self {
            rtol,
            atol,
            fnewt,
            cfac,
        }
    }
}

/// Growth per call of the restart step of [`Radau5Integrator`] while the first
/// steps of the calls converge.
const RESTART_GROWTH: f64 = 4.0;

/// Relative difference of two step sizes below which [`Radau5Integrator::advance`]
/// reuses the LU factors of one for the other: the round-off in `t1 - t0` of
/// successive intervals of the same length must not force a factorisation.
const LU_REUSE_REL: f64 = 1e-8;

/// The state of a [`Radau5`] integration kept from one interval to the next, for
/// integrating over many short intervals (the communication steps of a
/// co-simulation) without starting afresh each time.
///
/// [`Radau5Integrator::advance`] integrates from `t0` to `t1` and carries over
/// to the next call everything a single [`Solver::solve`] over the whole span
/// would keep between two steps:
///
/// * the work arrays, allocated once for `n` states by
///   [`Radau5Integrator::new`]: nothing is allocated by `advance` (except for
///   the message of an error);
/// * the step size to try next (the initial step is estimated only on the first
///   call after creation or [`Radau5Integrator::reset`]), and the size of the
///   last accepted step with its collocation polynomial, which gives the
///   starting values of the first Newton iteration of the next call;
/// * the Jacobian and the LU factors of the last step with the step size they
///   were factored for. As in RADAU5 the Jacobian is re-evaluated after a step
///   whose Newton contraction rate exceeded `θ = 0.001`, and whenever the
///   simplified Newton iteration converges slowly or fails with a Jacobian that
///   was not evaluated at the current step's start; otherwise the old one (and,
///   for a step of the same size, the old factors) is used at the start of the
///   next call too;
/// * the Newton convergence factor and the memory of the predictive step-size
///   controller (step size and error of the last accepted step);
/// * a restart step for the first step of a call. Where the system changes at
///   the start of each call (inputs held over a communication step jump to new
///   values), the first step may need several Newton failures and step
///   reductions, call after call, for instance while a chamber pressure sits at
///   a valve's opening point. When the first step of a call had an
///   unexpected rejection (Newton failure, singular matrix, NaN), the next call
///   starts with the step size that then converged; while first steps converge,
///   that limit grows by a factor of 4 per call until it no longer limits the
///   carried step. (A first step rejected by the error test alone leaves it
///   unchanged but for that growth.)
///
/// Each call evaluates `f(t0, y)` afresh (the system may have changed between
/// calls, e.g. new inputs at a communication point) and recomputes the error
/// weights. The last step is shortened to end exactly at `t1`; the step carried
/// to the next call is the controller's proposal after it, except that a last
/// step that was cut much shorter than planned does not shrink it. The steps
/// never exceed [`SolverSettings::h_max`], which may be changed between calls
/// with [`Radau5Integrator::set_settings`]; [`SolverSettings::max_steps`] limits
/// the attempts of one call.
///
/// If `y` on entry is not the state the previous call ended with (the caller
/// set a new state), the first Newton iteration starts from zero instead of the
/// extrapolated polynomial. On an error `y` is left unchanged and the
/// integrator is reset.
///
/// With `advance` over many short intervals the result matches a single
/// [`Solver::solve`] over the same span to within the tolerance, not bit for
/// bit: the step sequences differ because every interval ends on a step end.
#[derive(Clone)]
pub struct Radau5Integrator {
    settings: SolverSettings,
    tol: Tolerances,
    w: Work,
    /// Step size to try next; NaN: to be chosen by the next call.
    h: f64,
    /// Size of the last accepted step.
    h_old: f64,
    /// No step accepted yet (the first-step rules apply).
    first: bool,
    /// `d1..d3` hold the collocation polynomial of the step that ended in `w.y`.
    dense_valid: bool,
    /// The Jacobian must be evaluated before the next step.
    need_jac: bool,
    /// Step size of the current LU factors (NaN: none).
    h_lu: f64,
    /// Step and error of the last accepted step (predictive controller).
    prev_accepted: Option<(f64, f64)>,
    /// Largest first step of the next call (infinite: no limit).
    h_restart: f64,
}

impl std::fmt::Debug for Radau5Integrator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Radau5Integrator")
            .field("settings", &self.settings)
            .field("n", &self.w.n)
            .field("h_next", &self.h)
            .field("h_lu", &self.h_lu)
            .finish_non_exhaustive()
    }
}

impl Radau5 {
    /// A reusable integrator state for systems of `n` states with these
    /// settings (see [`Radau5Integrator`]).
    pub fn integrator(&self, n: usize) -> Result<Radau5Integrator, SolverError> {
        Radau5Integrator::new(self.settings.clone(), n)
    }
}

impl Radau5Integrator {
    /// Validates `settings` (as [`Radau5::new`]) and allocates the work arrays
    /// for `n` states.
    pub fn new(settings: SolverSettings, n: usize) -> Result<Self, SolverError> {
        check_settings(&settings)?;
        Ok(Self::unchecked(settings, n))
    }

    fn unchecked(settings: SolverSettings, n: usize) -> Self {
        let tol = Tolerances::new(&settings);
        Self {
            settings,
            tol,
            w: Work::new(n),
            h: f64::NAN,
            h_old: f64::NAN,
            first: true,
            dense_valid: false,
            need_jac: true,
            h_lu: f64::NAN,
            prev_accepted: None,
            h_restart: f64::INFINITY,
        }
    }

    /// Number of states.
    pub fn dim(&self) -> usize {
        self.w.n
    }

    /// The settings in use.
    pub fn settings(&self) -> &SolverSettings {
        &self.settings
    }

    /// Replaces the settings (validated as by [`Radau5::new`]); the carried
    /// state is kept, the next step limited to the new `h_max`. Allocates nothing.
    pub fn set_settings(&mut self, settings: SolverSettings) -> Result<(), SolverError> {
        check_settings(&settings)?;
        self.tol = Tolerances::new(&settings);
        self.settings = settings;
        Ok(())
    }

    /// The step size the next call will try first (`None` after a reset: it
    /// will be estimated).
    pub fn next_step(&self) -> Option<f64> {
        self.h.is_finite().then_some(self.h)
    }

    /// Forgets everything carried over: the next call starts like a fresh
    /// [`Solver::solve`] (initial step estimate, new Jacobian, zero Newton
    /// starting values).
    pub fn reset(&mut self) {
        self.h = f64::NAN;
        self.h_old = f64::NAN;
        self.first = true;
        self.dense_valid = false;
        self.need_jac = true;
        self.h_lu = f64::NAN;
        self.prev_accepted = None;
        self.h_restart = f64::INFINITY;
        self.w.faccon = 1.0;
        self.w.theta = THET;
    }

    /// Integrates `sys` from `t0`, where the state is `y`, to `t1 >= t0`, and
    /// writes the state at `t1` into `y`, carrying the solver's state over from
    /// the previous call (see the type's documentation). Returns the work
    /// counters of this call.
    pub fn advance(
        &mut self,
        sys: &mut dyn OdeSystem,
        t0: f64,
        t1: f64,
        y: &mut [f64],
    ) -> Result<SolverStats, SolverError> {
        let n = self.w.n;
        if y.len() != n || sys.dim() != n {
            return Err(SolverError::InvalidInput(format!(
                "y has {} components and the system {}, the integrator was made for {n}",
                y.len(),
                sys.dim()
            )));
        }
        if !(t0.is_finite() && t1.is_finite() && t1 >= t0) {
            return Err(SolverError::InvalidInput(format!(
                "the interval [{t0}, {t1}] must be finite with t1 >= t0"
            )));
        }
        if let Some(i) = first_non_finite(y) {
            return Err(SolverError::InvalidInput(format!(
                "y[{i}] = {} is not finite",
                y[i]
            )));
        }
        let mut stats = SolverStats::default();
        if t1 == t0 || n == 0 {
            return Ok(stats);
        }
        if self.w.y.as_slice() != &y[..] {
            // Not where the last call ended: the polynomial is of no use.
            self.w.y.copy_from_slice(y);
            self.dense_valid = false;
        }
        let r = self
            .start(sys, t0, t1, &mut stats)
            .and_then(|()| self.run(sys, t0, t1, true, &mut stats, &mut |_, _, _| {}));
        match r {
            Ok(()) => {
                y.copy_from_slice(&self.w.y);
                Ok(stats)
            }
            Err(e) => {
                self.reset();
                Err(e)
            }
        }
    }

    /// Sets up a call from `(t0, w.y)`: error weights, `f0` and, when none is
    /// carried, the initial step size.
    fn start(
        &mut self,
        sys: &mut dyn OdeSystem,
        t0: f64,
        t_end: f64,
        stats: &mut SolverStats,
    ) -> Result<(), SolverError> {
        let s = &self.settings;
        let w = &mut self.w;
        w.set_scal(self.tol.atol, self.tol.rtol);
        sys.rhs(t0, &w.y, &mut w.f0);
        stats.rhs_evals += 1;
        if let Some(component) = first_non_finite(&w.f0) {
            return Err(SolverError::NonFinite { t: t0, component });
        }
        if self.h.is_finite() {
            self.h = self.h.min(s.h_max).min(self.h_restart).max(s.h_min);
        } else {
            self.h = match s.h_init {
                Some(h) => h.min(s.h_max),
                None => initial_step(sys, w, t0, t_end - t0, s.h_max, stats),
            }
            .max(s.h_min);
            self.h_old = self.h;
        }
        Ok(())
    }

    /// The step loop from `(t0, w.y)` (set up by [`Self::start`]) to `t_end`.
    /// `on_accept(w, t_new, h)` is called after every accepted step, with the
    /// new state in `w.y` and the dense coefficients of the step. With `carry`
    /// the LU factors are reused for step sizes equal to within round-off and
    /// the step to try next is computed after the last step too; the carried
    /// state is written back to `self` (it is not on an error).
    fn run(
        &mut self,
        sys: &mut dyn OdeSystem,
        t0: f64,
        t_end: f64,
        carry: bool,
        stats: &mut SolverStats,
        on_accept: &mut dyn FnMut(&mut Work, f64, f64),
    ) -> Result<(), SolverError> {
        let s = self.settings.clone();
        let Tolerances {
            rtol,
            atol,
            fnewt,
            cfac,
        } = self.tol;
        let lu_tol = if carry { LU_REUSE_REL } else { 0.0 };
        let w = &mut self.w;

        let mut t = t0;
        let mut h = self.h;
        // Size of the last accepted step (for the Newton starting values).
        let mut h_old = self.h_old;
        let mut first = self.first;
        let mut dense_valid = self.dense_valid;
        let mut reject = false;
        // The Jacobian was evaluated at the current (t, y).
        let mut jac_current = false;
        let mut need_jac = self.need_jac;
        // Step size of the current LU factors (NaN: none).
        let mut h_lu = self.h_lu;
        // Step and error of the previous accepted step (predictive controller).
        let mut prev_accepted = self.prev_accepted;
        let mut h_restart = self.h_restart;
        // No step accepted yet in this call / an unexpected rejection before.
        let mut first_in_call = true;
        let mut trouble_first = false;
        let mut attempts: u64 = 0;
        loop {
            if attempts >= s.max_steps {
                return Err(SolverError::TooManySteps {
                    t,
                    max_steps: s.max_steps,
                });
            }
            attempts += 1;

            let remaining = t_end - t;
            // A remaining span above `h_max` by the round-off of `t_end - t`
            // only is one step, not one of `h_max` and one of a few ulps.
            let last = remaining <= 1.01 * h
                && remaining <= s.h_max + 4.0 * UROUND * t_end.abs().max(t.abs());
            let (hs, t_new) = if last { (remaining, t_end) } else { (h, t + h) };
            if t_new <= t || 0.1 * hs <= t.abs() * UROUND {
                return Err(SolverError::StepSizeTooSmall {
                    t,
                    h: hs,
                    h_min: s.h_min,
                });
            }

            if need_jac {
                w.jacobian(sys, t, stats)?;
                need_jac = false;
                jac_current = true;
                h_lu = f64::NAN;
            }

            // A failed attempt: the step to retry with and, for a NaN/infinite
            // value, the offending component.
            let mut failure: Option<(f64, Option<usize>)> = None;
            let mut iterations = 0;
            // The factors fit `hs` (without `carry`: `h_lu == hs` exactly; never
            // for `h_lu = NaN`).
            let factors_fit = (hs - h_lu).abs() <= lu_tol * hs;
            if !factors_fit {
                stats.factorizations += 1;
                if w.factor(hs) {
                    h_lu = hs;
                } else {
                    h_lu = f64::NAN;
                    failure = Some((0.5 * hs, None));
                }
            }
            if failure.is_none() {
                w.start_values(!dense_valid, hs / h_old);
                // A failure with the Jacobian of the step's start (the
                // iteration's best chance) says the step spans a strong change of
                // slope: the retry is cut twice as far.
                let cut = if jac_current { FRESH_JACOBIAN_CUT } else { 1.0 };
                match w.newton(sys, t, hs, t_new, fnewt, stats) {
                    Newton::Converged { iterations: k } => iterations = k,
                    Newton::Slow { factor } => failure = Some((factor * cut * hs, None)),
                    Newton::Failed => failure = Some((0.5 * cut * hs, None)),
                    Newton::NonFinite { component } => failure = Some((0.5 * hs, Some(component))),
                }
            }

            let mut err = f64::NAN;
            if failure.is_none() {
                err = w.error_estimate(sys, t, hs, first || reject, stats);
                if !err.is_finite() {
                    err = f64::MAX;
                }
                if err < 1.0 {
                    for i in 0..w.n {
                        w.y_new[i] = w.y[i] + w.z3[i];
                    }
                    let mut bad = first_non_finite(&w.y_new);
                    if bad.is_none() && !last {
                        sys.rhs(t_new, &w.y_new, &mut w.f_new);
                        stats.rhs_evals += 1;
                        bad = first_non_finite(&w.f_new);
                    }
                    if bad.is_some() {
                        failure = Some((0.5 * hs, bad));
                    }
                }
            }

            if let Some((h_retry, bad)) = failure {
                // Unexpected rejection (Newton failure, singular matrix, NaN).
                stats.rejected += 1;
                trouble_first |= first_in_call;
                reject = true;
                if h_retry < s.h_min {
                    return Err(match bad {
                        Some(component) => SolverError::NonFinite { t, component },
                        None => SolverError::NewtonFailed { t, h: hs },
                    });
                }
                h = h_retry;
                if !jac_current {
                    need_jac = true;
                }
                continue;
            }

            let fac = SAFE.min(cfac / f64::from(iterations + 2 * NIT));
            let mut quot = (err.powf(0.25) / fac).clamp(FACR, FACL);
            let mut h_new = hs / quot;
            if err < 1.0 {
                // Accepted.
                first = false;
                stats.accepted += 1;
                if carry && first_in_call {
                    h_restart = if trouble_first {
                        hs
                    } else {
                        h_restart * RESTART_GROWTH
                    };
                }
                first_in_call = false;
                if let Some((h_acc, err_acc)) = prev_accepted {
                    let facgus =
                        ((h_acc / hs) * (err * err / err_acc).powf(0.25) / SAFE).clamp(FACR, FACL);
                    quot = quot.max(facgus);
                    h_new = hs / quot;
                }
                prev_accepted = Some((hs, err.max(1e-2)));

                // Commit the step, then report it.
                std::mem::swap(&mut w.y, &mut w.y_new);
                std::mem::swap(&mut w.f0, &mut w.f_new);
                w.dense_coefficients();
                dense_valid = true;
                on_accept(w, t_new, hs);
                t = t_new;
                h_old = hs;
                w.set_scal(atol, rtol);
                jac_current = false;
                if last && !carry {
                    break;
                }

                // A last step cut short of the planned `h` says little about
                // longer steps when its error allowed the largest growth.
                let clipped = last && hs < h;
                if clipped && err.powf(0.25) / fac < FACR {
                    h_new = h_new.max(h);
                }
                h_new = h_new.min(s.h_max);
                if reject {
                    h_new = h_new.min(if clipped { h } else { hs });
                }
                reject = false;
                let ratio = h_new / hs;
                let keep_step = !clipped
                    && w.theta <= THET
                    && (QUOT1..=QUOT2).contains(&ratio)
                    && (last || t_end - t > 1.01 * h_new);
                h = if keep_step { hs } else { h_new.max(s.h_min) };
                if w.theta > THET {
                    need_jac = true;
                }
                if last {
                    break;
                }
            } else {
                // Rejected by the error test.
                stats.rejected += 1;
                reject = true;
                h = if first { 0.1 * hs } else { h_new };
                if h < s.h_min {
                    return Err(SolverError::StepSizeTooSmall {
                        t,
                        h,
                        h_min: s.h_min,
                    });
                }
                if !jac_current {
                    need_jac = true;
                }
            }
        }
        self.h = h;
        self.h_old = h_old;
        self.first = first;
        self.dense_valid = dense_valid;
        self.need_jac = need_jac;
        self.h_lu = h_lu;
        self.prev_accepted = prev_accepted;
        self.h_restart = h_restart;
        Ok(())
    }
}

impl Solver for Radau5 {
    fn name(&self) -> &'static str {
        "radau5"
    }

    fn solve(
        &mut self,
        sys: &mut dyn OdeSystem,
        y0: &[f64],
        t_out: &[f64],
        observe: &mut dyn FnMut(usize, &[f64]),
    ) -> Result<SolverStats, SolverError> {
        check_solve_input(sys, y0, t_out)?;
        check_settings(&self.settings)?;
        let mut stats = SolverStats::default();
        let Some((t0, t_end, mut next)) = observe_initial(y0, t_out, observe) else {
            return Ok(stats);
        };

        let mut integ = Radau5Integrator::unchecked(self.settings.clone(), y0.len());
        integ.w.y.copy_from_slice(y0);
        integ.start(sys, t0, t_end, &mut stats)?;
        integ.run(sys, t0, t_end, false, &mut stats, &mut |w, t_new, hs| {
            // The output times the step covers.
            while next < t_out.len() && t_out[next] <= t_new {
                let to = t_out[next];
                if to == t_new {
                    observe(next, &w.y);
                } else {
                    w.dense((to - t_new) / hs);
                    observe(next, &w.y_dense);
                }
                next += 1;
            }
        })?;
        debug_assert_eq!(next, t_out.len());
        Ok(stats)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQ6_: f64 = SQ6;

    /// The Butcher matrix of Radau IIA (s = 3).
    fn butcher() -> [[f64; 3]; 3] {
        [
            [
                (88.0 - 7.0 * SQ6_) / 360.0,
                (296.0 - 169.0 * SQ6_) / 1800.0,
                (-2.0 + 3.0 * SQ6_) / 225.0,
            ],
            [
                (296.0 + 169.0 * SQ6_) / 1800.0,
                (88.0 + 7.0 * SQ6_) / 360.0,
                (-2.0 - 3.0 * SQ6_) / 225.0,
            ],
            [(16.0 - SQ6_) / 36.0, (16.0 + SQ6_) / 36.0, 1.0 / 9.0],
        ]
    }

    fn mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        let mut c = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
            }
        }
        c
    }

    #[test]
    fn transformation_constants_diagonalise_a() {
        let t = [[T11, T12, T13], [T21, T22, T23], [T31, 1.0, 0.0]];
        let ti = [[TI11, TI12, TI13], [TI21, TI22, TI23], [TI31, TI32, TI33]];
        // T T⁻¹ = I.
        let id = mul(&t, &ti);
        for (i, row) in id.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((v - e).abs() < 1e-14, "T T^-1 [{i}][{j}] = {v}");
            }
        }
        // T⁻¹ A⁻¹ T = Λ  <=>  A T Λ = T.
        let lambda = [[GAMMA, 0.0, 0.0], [0.0, ALPHA, -BETA], [0.0, BETA, ALPHA]];
        let atl = mul(&mul(&butcher(), &t), &lambda);
        for i in 0..3 {
            for j in 0..3 {
                assert!(
                    (atl[i][j] - t[i][j]).abs() < 1e-14,
                    "A T L [{i}][{j}] = {} vs {}",
                    atl[i][j],
                    t[i][j]
                );
            }
        }
        // Closed forms of the eigenvalues.
        let (c81, c9) = (81f64.cbrt(), 9f64.cbrt());
        assert!((GAMMA - 30.0 / (6.0 + c81 - c9)).abs() < 1e-14);
        let (ar, ai) = ((12.0 - c81 + c9) / 60.0, (c81 + c9) * 3f64.sqrt() / 60.0);
        let m = ar * ar + ai * ai;
        assert!((ALPHA - ar / m).abs() < 1e-14);
        assert!((BETA - ai / m).abs() < 1e-14);
    }

    #[test]
    fn nodes_are_the_row_sums_and_b_is_the_last_row() {
        let a = butcher();
        let c = [C1, C2, 1.0];
        for i in 0..3 {
            let sum: f64 = a[i].iter().sum();
            assert!((sum - c[i]).abs() < 1e-15);
        }
        // Quadrature order 5: Σ b_j c_j^(k-1) = 1/k for k = 1..5.
        for k in 1..=5 {
            let q: f64 = (0..3).map(|j| a[2][j] * c[j].powi(k - 1)).sum();
            assert!((q - 1.0 / k as f64).abs() < 1e-15, "k = {k}");
        }
    }

    #[test]
    fn dense_polynomial_interpolates_the_stages() {
        let mut w = Work::new(1);
        // y1 = y0 + z3 with y0 = 0.5 (y holds y1 after acceptance).
        w.z1[0] = 0.1;
        w.z2[0] = -0.3;
        w.z3[0] = 0.7;
        w.dense_coefficients();
        w.y[0] = 0.5 + 0.7;
        for (s, want) in [
            (-1.0, 0.5),
            (C1M1, 0.5 + 0.1),
            (C2M1, 0.5 - 0.3),
            (0.0, 1.2),
        ] {
            w.dense(s);
            assert!((w.y_dense[0] - want).abs() < 1e-14, "s = {s}");
        }
    }
}
