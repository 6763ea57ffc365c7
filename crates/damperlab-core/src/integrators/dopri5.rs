//! Adaptive explicit Runge-Kutta method of Dormand & Prince, order 5(4), with
//! dense output: see [`DormandPrince`].

use super::{
    check_solve_input, observe_initial, OdeSystem, Solver, SolverError, SolverSettings, SolverStats,
};

use super::dopri5_tableau::*;

// Step-size control.
const SAFETY: f64 = 0.9;
/// Smallest ratio `h_new / h`.
const FAC_MIN: f64 = 0.2;
/// Largest ratio `h_new / h`.
const FAC_MAX: f64 = 10.0;
/// PI-controller exponent on the previous error.
const BETA: f64 = 0.04;
/// Exponent on the current error: `1/5 - 0.75 β`.
const EXPO1: f64 = 0.2 - BETA * 0.75;

/// Adaptive Dormand-Prince 5(4) solver with FSAL, PI step-size control and
/// fourth-order dense output.
///
/// The work counters (accepted/rejected steps, right-hand-side evaluations) of a
/// run are returned by [`Solver::solve`] as [`SolverStats`].
///
/// A fixed-step mode, useful for convergence studies, is obtained with
/// `h_init = Some(h)`, `h_max = h` and tolerances so loose that no step is
/// ever rejected (e.g. `rtol = atol = 1e10`).
///
/// # Method
///
/// The seven-stage Butcher tableau of J. R. Dormand and P. J. Prince, "A family of
/// embedded Runge-Kutta formulae", *J. Comput. Appl. Math.* 6 (1980) 19-26, as
/// given in E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential
/// Equations I* (2nd ed., Springer 1993), section II.5, table 5.2:
///
/// ```text
///   0    |
///   1/5  | 1/5
///   3/10 | 3/40        9/40
///   4/5  | 44/45      -56/15       32/9
///   8/9  | 19372/6561 -25360/2187  64448/6561 -212/729
///   1    | 9017/3168  -355/33      46732/5247  49/176  -5103/18656
///   1    | 35/384      0           500/1113    125/192 -2187/6784   11/84
///  ------+---------------------------------------------------------------------
///   y1   | 35/384      0           500/1113    125/192 -2187/6784   11/84    0
///   ŷ1   | 5179/57600  0           7571/16695  393/640 -92097/339200 187/2100 1/40
/// ```
///
/// The step is advanced with the fifth-order solution `y1` (local extrapolation);
/// the last row of `A` equals `b`, so `k7 = f(t + h, y1)` is the first stage of the
/// next step (FSAL: six right-hand-side evaluations per step). The error estimate
/// is `err_i = h Σ_j e_j k_j,i` with `e = b - b̂`
/// `= (71/57600, 0, -71/16695, 71/1920, -17253/339200, 22/525, -1/40)` and is
/// measured in the norm (Hairer I, eq. II.4.11)
///
/// ```text
/// ‖err‖ = sqrt( (1/n) Σ_i ( err_i / (atol + rtol · max(|y0_i|, |y1_i|)) )² ).
/// ```
///
/// # Step-size control
///
/// A step is accepted when `‖err‖ <= 1`. The new step follows the PI controller of
/// E. Hairer, G. Wanner, *Solving Ordinary Differential Equations II*, section IV.2
/// (K. Gustafsson's "Lund stabilisation", as in Hairer's `dopri5` code):
///
/// ```text
/// h_new = h · clamp( 0.9 · ‖err‖^(-α) · ‖err_old‖^β , 0.2, 10 ),  α = 1/5 - 0.75 β,  β = 0.04,
/// ```
///
/// where `‖err_old‖` is the error norm of the previous accepted step (at least
/// `1e-4`). After a rejected step the step is not allowed to grow; a rejected step
/// is retried with `h · max(0.2, 0.9 ‖err‖^(-α))`. The step never exceeds `h_max`;
/// when a rejection drives it below `h_min` the solver stops with
/// [`SolverError::StepSizeTooSmall`]. A step that produces NaN or infinite values is
/// rejected and retried with `h / 5`; if that cannot be resolved above `h_min`
/// the solver stops with [`SolverError::NonFinite`].
///
/// A given `h_init` is used as the first step (limited to `[h_min, h_max]`).
/// When `h_init` is `None` the first step is chosen by the algorithm of Hairer I,
/// section II.4 ("Starting step size", the `hinit` routine of `dopri5`): with
/// `d0 = ‖y0‖`, `d1 = ‖f(t0, y0)‖`, `h0 = 0.01 d0/d1` (or `1e-6` when either is tiny),
/// one explicit Euler step gives `d2 = ‖f(t0+h0, y0+h0 f0) - f0‖ / h0`, and
/// `h = min(100 h0, (0.01 / max(d1, d2))^(1/5), h_max)`.
///
/// # Dense output
///
/// Output times inside an accepted step `[t, t + h]` are filled by the fourth-order
/// continuous extension of Hairer I, section II.6 (Shampine's dense output for
/// DOPRI5, the `contd5` function of `dopri5`). With `θ = (s - t)/h`, `θ' = 1 - θ`:
///
/// ```text
/// r1 = y0,  r2 = y1 - y0,  r3 = h k1 - r2,  r4 = r2 - h k7 - r3,
/// r5 = h (d1 k1 + d3 k3 + d4 k4 + d5 k5 + d6 k6 + d7 k7),
/// y(s) ≈ r1 + θ (r2 + θ' (r3 + θ (r4 + θ' r5))),
/// ```
///
/// with `d1 = -12715105075/11282082432`, `d3 = 87487479700/32700410799`,
/// `d4 = -10690763975/1880347072`, `d5 = 701980252875/199316789632`,
/// `d6 = -1453857185/822651844`, `d7 = 69997945/29380423`.
///
/// Steps do not stop at output times; only the last step is clipped to end exactly
/// at the last output time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DormandPrince {
    /// Tolerances and step limits.
    pub settings: SolverSettings,
}

impl DormandPrince {
    /// Creates the solver after validating `settings`.
    pub fn new(settings: SolverSettings) -> Result<Self, SolverError> {
        settings.validate()?;
        Ok(Self { settings })
    }
}

/// Work vectors of one `solve` call.
struct Work {
    y: Vec<f64>,
    y_new: Vec<f64>,
    y_stage: Vec<f64>,
    y_dense: Vec<f64>,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    k5: Vec<f64>,
    k6: Vec<f64>,
    k7: Vec<f64>,
}

impl Work {
    fn new(y0: &[f64]) -> Self {
        let n = y0.len();
        let z = || vec![0.0; n];
        Self {
            y: y0.to_vec(),
            y_new: z(),
            y_stage: z(),
            y_dense: z(),
            k1: z(),
            k2: z(),
            k3: z(),
            k4: z(),
            k5: z(),
            k6: z(),
            k7: z(),
        }
    }

    /// Evaluates stages 2..7 of a step of size `h` from `(t, y)` (with `k1 = f(t, y)`
    /// already known) and writes the fifth-order solution into `y_new`
    /// (`k7 = f(t_new, y_new)`). Returns the error norm.
    fn step(
        &mut self,
        sys: &mut dyn OdeSystem,
        t: f64,
        h: f64,
        t_new: f64,
        s: &SolverSettings,
    ) -> f64 {
        let n = self.y.len();
        let y = &self.y;
        let ys = &mut self.y_stage;
        let (k1, k2, k3, k4, k5, k6) = (
            &self.k1,
            &mut self.k2,
            &mut self.k3,
            &mut self.k4,
            &mut self.k5,
            &mut self.k6,
        );

        for i in 0..n {
            ys[i] = y[i] + h * A21 * k1[i];
        }
        sys.rhs(t + C2 * h, ys, k2);
        for i in 0..n {
            ys[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        sys.rhs(t + C3 * h, ys, k3);
        for i in 0..n {
            ys[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        sys.rhs(t + C4 * h, ys, k4);
        for i in 0..n {
            ys[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        sys.rhs(t + C5 * h, ys, k5);
        for i in 0..n {
            ys[i] =
                y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        // c6 = 1: use `t_new` so that the last step never samples beyond the end.
        sys.rhs(t_new, ys, k6);
        let y_new = &mut self.y_new;
        for i in 0..n {
            y_new[i] =
                y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        sys.rhs(t_new, y_new, &mut self.k7);
        let k7 = &self.k7;

        let mut sum = 0.0;
        for i in 0..n {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sk = s.atol + s.rtol * y[i].abs().max(y_new[i].abs());
            let r = e / sk;
            sum += r * r;
        }
        (sum / n as f64).sqrt()
    }

    /// First component of `y_new` or `k7` that is not finite.
    fn non_finite(&self) -> Option<usize> {
        self.y_new
            .iter()
            .position(|v| !v.is_finite())
            .or_else(|| self.k7.iter().position(|v| !v.is_finite()))
    }

    /// Writes the dense-output state at `theta = (s - t)/h` of the step just
    /// computed (from `y` to `y_new`) into `y_dense`.
    fn dense(&mut self, h: f64, theta: f64) {
        let theta1 = 1.0 - theta;
        for i in 0..self.y.len() {
            let y0 = self.y[i];
            let ydiff = self.y_new[i] - y0;
            let bspl = h * self.k1[i] - ydiff;
            let r4 = ydiff - h * self.k7[i] - bspl;
            let r5 = h
                * (D1 * self.k1[i]
                    + D3 * self.k3[i]
                    + D4 * self.k4[i]
                    + D5 * self.k5[i]
                    + D6 * self.k6[i]
                    + D7 * self.k7[i]);
            self.y_dense[i] = y0 + theta * (ydiff + theta1 * (bspl + theta * (r4 + theta1 * r5)));
        }
    }
}

/// RMS norm of `v / (atol + rtol |y|)`.
fn scaled_rms(v: &[f64], y: &[f64], s: &SolverSettings) -> f64 {
    let sum: f64 = v
        .iter()
        .zip(y)
        .map(|(&vi, &yi)| {
            let r = vi / (s.atol + s.rtol * yi.abs());
            r * r
        })
        .sum();
    (sum / v.len() as f64).sqrt()
}

/// Starting step size (Hairer I, section II.4; `hinit` of `dopri5`). Uses `y_stage`
/// and `k2` as scratch; `k1` must hold `f(t0, y0)`. Costs one rhs evaluation.
fn initial_step(
    sys: &mut dyn OdeSystem,
    w: &mut Work,
    t0: f64,
    span: f64,
    s: &SolverSettings,
    stats: &mut SolverStats,
) -> f64 {
    let d0 = scaled_rms(&w.y, &w.y, s);
    let d1 = scaled_rms(&w.k1, &w.y, s);
    let mut h0 = if d0 <= 1e-5 || d1 <= 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(s.h_max).min(span);
    for i in 0..w.y.len() {
        w.y_stage[i] = w.y[i] + h0 * w.k1[i];
    }
    sys.rhs(t0 + h0, &w.y_stage, &mut w.k2);
    stats.rhs_evals += 1;
    for i in 0..w.y.len() {
        // Reuse y_dense as scratch for f1 - f0.
        w.y_dense[i] = w.k2[i] - w.k1[i];
    }
    let d2 = scaled_rms(&w.y_dense, &w.y, s) / h0;
    let h1 = if !d2.is_finite() {
        // The trial point is already in trouble: start small and let the
        // step control sort it out.
        h0 * 1e-3
    } else {
        let d12 = d1.max(d2);
        if d12 <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d12).powf(0.2)
        }
    };
    (100.0 * h0).min(h1).min(s.h_max)
}

impl Solver for DormandPrince {
    fn name(&self) -> &'static str {
        "dopri5"
    }

    fn solve(
        &mut self,
        sys: &mut dyn OdeSystem,
        y0: &[f64],
        t_out: &[f64],
        observe: &mut dyn FnMut(usize, &[f64]),
    ) -> Result<SolverStats, SolverError> {
        check_solve_input(sys, y0, t_out)?;
        let s = &self.settings;
        s.validate()?;
        let mut stats = SolverStats::default();
        let Some((t0, t_end, mut next)) = observe_initial(y0, t_out, observe) else {
            return Ok(stats);
        };

        let mut w = Work::new(y0);
        sys.rhs(t0, &w.y, &mut w.k1);
        stats.rhs_evals += 1;
        if let Some(component) = w.k1.iter().position(|v| !v.is_finite()) {
            return Err(SolverError::NonFinite { t: t0, component });
        }

        let mut h = match s.h_init {
            Some(h) => h.min(s.h_max),
            None => initial_step(sys, &mut w, t0, t_end - t0, s, &mut stats),
        }
        .max(s.h_min);

        let mut t = t0;
        let mut err_old = 1e-4_f64;
        let mut rejected_last = false;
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
            let last = remaining <= 1.01 * h && remaining <= s.h_max;
            let (hs, t_new) = if last { (remaining, t_end) } else { (h, t + h) };
            if t_new <= t {
                return Err(SolverError::StepSizeTooSmall {
                    t,
                    h: hs,
                    h_min: s.h_min,
                });
            }

            let err = w.step(sys, t, hs, t_new, s);
            stats.rhs_evals += 6;

            let bad = w.non_finite();
            if bad.is_some() || !err.is_finite() {
                // Overflow or NaN: retry with a much smaller step.
                stats.rejected += 1;
                rejected_last = true;
                h = hs * FAC_MIN;
                if h < s.h_min {
                    return Err(match bad {
                        Some(component) => SolverError::NonFinite {
                            t: t_new,
                            component,
                        },
                        None => SolverError::StepSizeTooSmall {
                            t,
                            h,
                            h_min: s.h_min,
                        },
                    });
                }
                continue;
            }

            let fac11 = err.powf(EXPO1);
            if err <= 1.0 {
                // Accepted.
                stats.accepted += 1;
                let fac = (fac11 / err_old.powf(BETA) / SAFETY).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
                let mut h_new = (hs / fac).min(s.h_max);
                if rejected_last {
                    h_new = h_new.min(hs);
                }
                err_old = err.max(1e-4);
                rejected_last = false;

                while next < t_out.len() && t_out[next] <= t_new {
                    let to = t_out[next];
                    if to == t_new {
                        observe(next, &w.y_new);
                    } else {
                        w.dense(hs, (to - t) / hs);
                        observe(next, &w.y_dense);
                    }
                    next += 1;
                }

                std::mem::swap(&mut w.y, &mut w.y_new);
                std::mem::swap(&mut w.k1, &mut w.k7);
                t = t_new;
                if last {
                    break;
                }
                h = h_new;
            } else {
                // Rejected.
                stats.rejected += 1;
                rejected_last = true;
                h = hs / (1.0 / FAC_MIN).min(fac11 / SAFETY);
                if h < s.h_min {
                    return Err(SolverError::StepSizeTooSmall {
                        t,
                        h,
                        h_min: s.h_min,
                    });
                }
            }
        }
        debug_assert_eq!(next, t_out.len());
        Ok(stats)
    }
}
