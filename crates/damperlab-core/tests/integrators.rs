//! Tests of the explicit solvers: order of convergence, tolerance, dense output,
//! bookkeeping and error handling.

use damperlab_core::integrators::*;

#[path = "common/ode.rs"]
mod ode;
use ode::{run, slope, sys};

/// Uniform pseudo-random numbers in [0, 1) (64-bit LCG, top 53 bits).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

/// `n` sorted pseudo-random times in (a, b), with `a` and `b` added at the ends.
fn random_times(a: f64, b: f64, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = Lcg(seed);
    let mut t: Vec<f64> = (0..n).map(|_| a + (b - a) * rng.next()).collect();
    t.sort_by(f64::total_cmp);
    t.insert(0, a);
    t.push(b);
    t
}

// Problem A: y' = -y + sin t, y(0) = 1, y = 3/2 e^{-t} + (sin t - cos t)/2.
fn forced_decay(_t: f64, y: &[f64], d: &mut [f64]) {
    d[0] = -y[0] + _t.sin();
}
fn forced_decay_exact(t: f64) -> f64 {
    1.5 * (-t).exp() + 0.5 * (t.sin() - t.cos())
}

// Problem B: y' = y cos t, y(0) = 1, y = exp(sin t).
fn exp_sin(t: f64, y: &[f64], d: &mut [f64]) {
    d[0] = y[0] * t.cos();
}
fn exp_sin_exact(t: f64) -> f64 {
    t.sin().exp()
}

// Problem C: harmonic oscillator x'' = -x, (x, v)(0) = (1, 0), x = cos t, v = -sin t.
fn oscillator(_t: f64, y: &[f64], d: &mut [f64]) {
    d[0] = y[1];
    d[1] = -y[0];
}

/// Settings that make Dormand-Prince take steps of exactly `h` (except the
/// clipped last one): the step starts at `h`, may not exceed it, and the
/// tolerances are so loose that no step is ever rejected.
fn fixed_step_settings(h: f64) -> SolverSettings {
    SolverSettings {
        rtol: 1e10,
        atol: 1e10,
        h_init: Some(h),
        h_max: h,
        h_min: 1e-14,
        max_steps: 1_000_000,
    }
}

fn tol_settings(rtol: f64, atol: f64) -> SolverSettings {
    SolverSettings {
        rtol,
        atol,
        ..SolverSettings::default()
    }
}

fn max_err_scalar(out: &[Vec<f64>], t: &[f64], exact: fn(f64) -> f64) -> f64 {
    out.iter()
        .zip(t)
        .map(|(y, &t)| (y[0] - exact(t)).abs())
        .fold(0.0, f64::max)
}

// ---------------------------------------------------------------------------
// RK4
// ---------------------------------------------------------------------------

#[test]
fn rk4_order_of_convergence() {
    let t_out = linspace(0.0, 5.0, 6);
    let mut log_h = Vec::new();
    let mut log_e = Vec::new();
    for k in 0..5 {
        let h = 0.2 / f64::powi(2.0, k);
        let mut solver = Rk4::new(h).unwrap();
        let (out, stats) = run(&mut solver, &mut sys(1, forced_decay), &[1.0], &t_out).unwrap();
        assert_eq!(stats.accepted, (5.0 / h).round() as u64);
        assert_eq!(stats.rhs_evals, 4 * stats.accepted);
        let err = max_err_scalar(&out, &t_out, forced_decay_exact);
        log_h.push(h.ln());
        log_e.push(err.ln());
    }
    let p = slope(&log_h, &log_e);
    println!("rk4 convergence slope = {p:.4}");
    assert!((3.8..=4.2).contains(&p), "rk4 slope {p}");
}

#[test]
fn rk4_lands_on_every_output_time() {
    // Output intervals that are not multiples of h, and a repeated time.
    let t_out = [0.0, 0.3, 0.3, 0.35, 1.0, 1.7];
    let h = 0.1;
    let mut times = Vec::new();
    let mut system = sys(1, |t: f64, y: &[f64], d: &mut [f64]| {
        times.push(t);
        exp_sin(t, y, d)
    });
    let mut solver = Rk4::new(h).unwrap();
    let (out, stats) = run(&mut solver, &mut system, &[1.0], &t_out).unwrap();
    // ceil(dt/h - 1e-9) substeps per interval: 3 + 0 + 1 + 7 + 7.
    assert_eq!(stats.accepted, 18);
    assert_eq!(stats.rhs_evals, 72);
    assert_eq!(out[1], out[2]);
    for &t in &t_out {
        assert!(
            times.contains(&t),
            "no evaluation exactly at output time {t}"
        );
    }
    assert!(times.iter().all(|&t| (0.0..=1.7).contains(&t)));
    for (y, &t) in out.iter().zip(&t_out) {
        assert!((y[0] - exp_sin_exact(t)).abs() < 1e-5, "t = {t}");
    }
}

#[test]
fn rk4_rejects_invalid_step() {
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(Rk4::new(h), Err(SolverError::InvalidSettings(_))));
    }
    let mut solver = Rk4 { h: -0.1 };
    let r = run(&mut solver, &mut sys(1, exp_sin), &[1.0], &[0.0, 1.0]);
    assert!(matches!(r, Err(SolverError::InvalidSettings(_))));
    assert_eq!(Rk4::new(0.1).unwrap().name(), "rk4");
}

#[test]
fn rk4_non_finite_state_is_reported() {
    // The rhs turns NaN after t = 0.5.
    let mut system = sys(2, |t: f64, y: &[f64], d: &mut [f64]| {
        d[0] = -y[0];
        d[1] = if t > 0.5 { f64::NAN } else { y[0] };
    });
    let mut solver = Rk4::new(0.01).unwrap();
    match run(&mut solver, &mut system, &[1.0, 0.0], &[0.0, 1.0]) {
        Err(SolverError::NonFinite { t, component }) => {
            assert!((0.5..=0.52).contains(&t), "t = {t}");
            assert_eq!(component, 1);
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    // Blow-up: y' = y^2, y(0) = 1 has a pole at t = 1.
    let mut solver = Rk4::new(1e-3).unwrap();
    let r = run(
        &mut solver,
        &mut sys(1, |_t: f64, y: &[f64], d: &mut [f64]| d[0] = y[0] * y[0]),
        &[1.0],
        &[0.0, 2.0],
    );
    assert!(
        matches!(r, Err(SolverError::NonFinite { component: 0, .. })),
        "{r:?}"
    );
}

// ---------------------------------------------------------------------------
// Dormand-Prince: order and tolerance
// ---------------------------------------------------------------------------

/// Order check in fixed-step mode (see [`fixed_step_settings`]); steps are
/// powers of two so that every output time is a step end.
#[test]
fn dopri5_fixed_step_order_of_convergence() {
    let t_out = linspace(0.0, 4.0, 5);
    let mut log_h = Vec::new();
    let mut log_e = Vec::new();
    for k in 2..7 {
        let h = f64::powi(2.0, -k);
        let mut solver = DormandPrince::new(fixed_step_settings(h)).unwrap();
        let (out, stats) = run(&mut solver, &mut sys(1, exp_sin), &[1.0], &t_out).unwrap();
        assert_eq!(stats.rejected, 0);
        assert_eq!(stats.accepted, (4.0 / h) as u64);
        let err = max_err_scalar(&out, &t_out, exp_sin_exact);
        log_h.push(h.ln());
        log_e.push(err.ln());
    }
    let p = slope(&log_h, &log_e);
    println!("dopri5 fixed-step convergence slope = {p:.4}");
    assert!((4.5..=5.6).contains(&p), "dopri5 slope {p}");
}

/// Adaptive mode: error against the mean accepted step as the tolerance varies.
#[test]
fn dopri5_adaptive_error_vs_mean_step() {
    let t_end = 20.0 * std::f64::consts::PI;
    let t_out = [0.0, t_end];
    let mut log_h = Vec::new();
    let mut log_e = Vec::new();
    for rtol in [1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10] {
        let mut solver = DormandPrince::new(tol_settings(rtol, rtol)).unwrap();
        let (out, stats) = run(&mut solver, &mut sys(2, oscillator), &[1.0, 0.0], &t_out).unwrap();
        let y = &out[1];
        let err = (y[0] - t_end.cos()).hypot(y[1] + t_end.sin());
        log_h.push((t_end / stats.accepted as f64).ln());
        log_e.push(err.ln());
    }
    let p = slope(&log_h, &log_e);
    println!("dopri5 adaptive error vs mean step slope = {p:.4}");
    assert!((4.5..=5.6).contains(&p), "dopri5 adaptive slope {p}");
}

/// Global error at every output time within `10 rtol |y|`, for `y' = y cos t`
/// over one period of the forcing and for the harmonic oscillator over ten
/// periods (measured ratios error/rtol: 1.3-6.7 and 5.6-7.9).
#[test]
fn dopri5_meets_tolerance() {
    let two_pi = 2.0 * std::f64::consts::PI;
    let t_out = linspace(0.0, two_pi, 401);
    let t_osc = linspace(0.0, 10.0 * two_pi, 401);
    let mut prev = (f64::INFINITY, f64::INFINITY);
    for rtol in [1e-4, 1e-6, 1e-8, 1e-10] {
        let atol = rtol * 1e-3;

        // y' = y cos t: error relative to |y| at every output time.
        let mut solver = DormandPrince::new(tol_settings(rtol, atol)).unwrap();
        let (out, _) = run(&mut solver, &mut sys(1, exp_sin), &[1.0], &t_out).unwrap();
        let mut worst_a = 0.0_f64;
        for (y, &t) in out.iter().zip(&t_out) {
            let exact = exp_sin_exact(t);
            let rel = (y[0] - exact).abs() / exact.abs();
            worst_a = worst_a.max(rel);
            assert!(
                rel <= 10.0 * rtol,
                "exp(sin t): rtol {rtol}, t {t}, rel err {rel:e}"
            );
        }

        // Harmonic oscillator: error relative to |y| = 1.
        let mut solver = DormandPrince::new(tol_settings(rtol, atol)).unwrap();
        let (out, _) = run(&mut solver, &mut sys(2, oscillator), &[1.0, 0.0], &t_osc).unwrap();
        let mut worst_c = 0.0_f64;
        for (y, &t) in out.iter().zip(&t_osc) {
            let err = (y[0] - t.cos()).hypot(y[1] + t.sin());
            worst_c = worst_c.max(err);
            assert!(
                err <= 10.0 * rtol,
                "oscillator: rtol {rtol}, t {t}, err {err:e}"
            );
        }
        println!(
            "rtol {rtol:e}: max err/rtol exp(sin t) {:.2}, oscillator {:.2}",
            worst_a / rtol,
            worst_c / rtol
        );
        assert!(
            worst_a < prev.0 && worst_c < prev.1,
            "error must decrease with rtol"
        );
        prev = (worst_a, worst_c);
    }
}

// ---------------------------------------------------------------------------
// Dormand-Prince: dense output
// ---------------------------------------------------------------------------

/// Fixed-step mode: step ends are known (multiples of h), so the error of the
/// interpolant between steps can be compared with the error at step ends.
#[test]
fn dopri5_dense_output_fixed_steps() {
    let h = 0.125;
    let t_end = 20.0;
    let steps = linspace(0.0, t_end, 161); // every step end
    let dense = random_times(0.0, t_end, 1000, 7);
    let mut solver = DormandPrince::new(fixed_step_settings(h)).unwrap();
    let (out_s, _) = run(&mut solver, &mut sys(1, exp_sin), &[1.0], &steps).unwrap();
    let (out_d, stats) = run(&mut solver, &mut sys(1, exp_sin), &[1.0], &dense).unwrap();
    assert_eq!(stats.accepted, 160);
    let err_steps = max_err_scalar(&out_s, &steps, exp_sin_exact);
    let err_dense = max_err_scalar(&out_d, &dense, exp_sin_exact);
    println!("fixed h = {h}: max err at step ends {err_steps:.2e}, between steps {err_dense:.2e}");
    assert!(
        err_dense <= 10.0 * err_steps,
        "{err_dense:e} vs {err_steps:e}"
    );
}

/// Adaptive mode: the interpolated values at 1000 random times between steps are
/// as accurate as the solution at the step ends. The step ends are recovered
/// from the right-hand-side calls: after the two start-up evaluations every
/// attempted step makes six, the last one being the FSAL stage
/// `k7 = f(t_new, y_new)`; an attempt was accepted when the next attempt starts
/// beyond its `t_new`.
#[test]
fn dopri5_dense_output_adaptive() {
    let t_end = 20.0;
    let dense = random_times(0.0, t_end, 1000, 42);
    for rtol in [1e-5, 1e-8] {
        let settings = tol_settings(rtol, rtol * 1e-3);
        let mut calls: Vec<(f64, f64)> = Vec::new();
        let mut system = sys(1, |t: f64, y: &[f64], d: &mut [f64]| {
            calls.push((t, y[0]));
            exp_sin(t, y, d)
        });
        let mut solver = DormandPrince::new(settings).unwrap();
        let (out, stats) = run(&mut solver, &mut system, &[1.0], &dense).unwrap();
        let attempts = (stats.accepted + stats.rejected) as usize;
        assert_eq!(calls.len(), 2 + 6 * attempts);

        let mut err_steps = 0.0_f64;
        let mut ends = 0;
        for a in 0..attempts {
            let (t_new, y_new) = calls[2 + 6 * a + 5];
            assert_eq!(calls[2 + 6 * a + 4].0, t_new, "k6 and k7 are both at t_new");
            let accepted = a + 1 == attempts || calls[2 + 6 * (a + 1)].0 > t_new;
            if accepted {
                ends += 1;
                err_steps = err_steps.max((y_new - exp_sin_exact(t_new)).abs());
            }
        }
        assert_eq!(ends, stats.accepted);
        let err_dense = max_err_scalar(&out, &dense, exp_sin_exact);
        println!(
            "rtol {rtol:e}: {} steps, max err at step ends {err_steps:.2e}, \
             at 1000 times between steps {err_dense:.2e}",
            stats.accepted
        );
        assert!(
            err_dense <= 10.0 * err_steps,
            "{err_dense:e} vs {err_steps:e}"
        );

        // The output times do not change the steps.
        let mut solver = DormandPrince::new(tol_settings(rtol, rtol * 1e-3)).unwrap();
        let (out2, stats2) = run(&mut solver, &mut sys(1, exp_sin), &[1.0], &[0.0, t_end]).unwrap();
        assert_eq!(stats2, stats);
        assert_eq!(out2[1], out[1001]);
    }
}

// ---------------------------------------------------------------------------
// Dormand-Prince: bookkeeping
// ---------------------------------------------------------------------------

#[test]
fn dopri5_last_step_ends_exactly_at_last_output() {
    let t_end = 1.0 / 3.0 + 7.123;
    let mut max_t = f64::NEG_INFINITY;
    let mut system = sys(1, |t: f64, y: &[f64], d: &mut [f64]| {
        max_t = max_t.max(t);
        exp_sin(t, y, d)
    });
    let mut solver = DormandPrince::default();
    let (out, _) = run(&mut solver, &mut system, &[1.0], &[0.0, 2.5, t_end]).unwrap();
    assert_eq!(
        max_t, t_end,
        "rhs sampled beyond, or stopped short of, the end"
    );
    assert!((out[2][0] - exp_sin_exact(t_end)).abs() < 1e-5);
}

#[test]
fn dopri5_stats_and_limits() {
    let mut solver = DormandPrince::default();
    assert_eq!(solver.name(), "dopri5");
    let (_, stats) = run(
        &mut solver,
        &mut sys(2, oscillator),
        &[1.0, 0.0],
        &[0.0, 10.0],
    )
    .unwrap();
    assert!(stats.accepted > 0);
    // 1 initial evaluation, 1 for the starting-step estimate, 6 per attempted step.
    assert_eq!(stats.rhs_evals, 2 + 6 * (stats.accepted + stats.rejected));
    assert_eq!(stats.jacobian_evals, 0);

    // A given initial step skips the estimate.
    let mut solver = DormandPrince::new(SolverSettings {
        h_init: Some(1e-3),
        ..SolverSettings::default()
    })
    .unwrap();
    let (_, stats) = run(
        &mut solver,
        &mut sys(2, oscillator),
        &[1.0, 0.0],
        &[0.0, 10.0],
    )
    .unwrap();
    assert_eq!(stats.rhs_evals, 1 + 6 * (stats.accepted + stats.rejected));

    // h_max is respected.
    let mut solver = DormandPrince::new(SolverSettings {
        h_max: 0.01,
        ..SolverSettings::default()
    })
    .unwrap();
    let (_, stats) = run(
        &mut solver,
        &mut sys(2, oscillator),
        &[1.0, 0.0],
        &[0.0, 10.0],
    )
    .unwrap();
    assert!(stats.accepted >= 1000, "{stats:?}");

    // max_steps is enforced.
    let mut solver = DormandPrince::new(SolverSettings {
        max_steps: 5,
        ..SolverSettings::default()
    })
    .unwrap();
    let r = run(
        &mut solver,
        &mut sys(2, oscillator),
        &[1.0, 0.0],
        &[0.0, 100.0],
    );
    assert!(
        matches!(r, Err(SolverError::TooManySteps { max_steps: 5, .. })),
        "{r:?}"
    );
}

#[test]
fn zero_dimensional_system() {
    let t_out = [0.0, 0.5, 0.5, 2.0];
    let calls = std::cell::Cell::new(0);
    let mut system = sys(0, |_t: f64, _y: &[f64], _d: &mut [f64]| {
        calls.set(calls.get() + 1)
    });
    let solvers: [&mut dyn Solver; 2] =
        [&mut DormandPrince::default(), &mut Rk4::new(0.1).unwrap()];
    for solver in solvers {
        let (out, _) = run(solver, &mut system, &[], &t_out).unwrap();
        assert!(out.iter().all(|y| y.is_empty()));
    }
    assert_eq!(calls.get(), 0, "no rhs evaluation for an empty state");
}

#[test]
fn repeated_and_degenerate_output_times() {
    let t_out = [0.0, 0.0, 0.7, 0.7, 0.7, 1.5, 3.0, 3.0];
    let solvers: [&mut dyn Solver; 2] = [
        &mut DormandPrince::new(tol_settings(1e-9, 1e-12)).unwrap(),
        &mut Rk4::new(0.01).unwrap(),
    ];
    for solver in solvers {
        let (out, _) = run(solver, &mut sys(1, exp_sin), &[1.0], &t_out).unwrap();
        assert_eq!(out[0], vec![1.0]);
        assert_eq!(out[1], vec![1.0]);
        assert_eq!(out[2], out[3]);
        assert_eq!(out[3], out[4]);
        assert_eq!(out[6], out[7]);
        for (y, &t) in out.iter().zip(&t_out) {
            assert!(
                (y[0] - exp_sin_exact(t)).abs() < 1e-7,
                "{}: t {t}",
                solver.name()
            );
        }

        // A single output time, all-equal output times, no output time.
        let (out, stats) = run(solver, &mut sys(1, exp_sin), &[2.0], &[1.0]).unwrap();
        assert_eq!(out, vec![vec![2.0]]);
        assert_eq!(stats, SolverStats::default());
        let (out, _) = run(solver, &mut sys(1, exp_sin), &[2.0], &[1.0, 1.0, 1.0]).unwrap();
        assert_eq!(out, vec![vec![2.0]; 3]);
        let (out, _) = run(solver, &mut sys(1, exp_sin), &[2.0], &[]).unwrap();
        assert!(out.is_empty());
    }
}

// ---------------------------------------------------------------------------
// Error cases
// ---------------------------------------------------------------------------

#[test]
fn invalid_input_is_rejected() {
    let solvers: [&mut dyn Solver; 2] =
        [&mut DormandPrince::default(), &mut Rk4::new(0.1).unwrap()];
    for solver in solvers {
        let name = solver.name();
        let mut s = sys(1, exp_sin);
        let r = run(solver, &mut s, &[1.0], &[0.0, 1.0, 0.5]);
        assert!(
            matches!(r, Err(SolverError::InvalidInput(_))),
            "{name}: decreasing"
        );
        let r = run(solver, &mut s, &[1.0], &[0.0, f64::NAN]);
        assert!(
            matches!(r, Err(SolverError::InvalidInput(_))),
            "{name}: NaN time"
        );
        let r = run(solver, &mut s, &[1.0, 2.0], &[0.0, 1.0]);
        assert!(
            matches!(r, Err(SolverError::InvalidInput(_))),
            "{name}: y0 length"
        );
        let r = run(solver, &mut s, &[], &[0.0, 1.0]);
        assert!(
            matches!(r, Err(SolverError::InvalidInput(_))),
            "{name}: empty y0"
        );
        let r = run(solver, &mut s, &[f64::INFINITY], &[0.0, 1.0]);
        assert!(
            matches!(r, Err(SolverError::InvalidInput(_))),
            "{name}: y0 inf"
        );
    }
}

#[test]
fn invalid_settings_are_rejected() {
    let base = SolverSettings::default();
    let bad = [
        SolverSettings {
            rtol: 0.0,
            ..base.clone()
        },
        SolverSettings {
            rtol: f64::NAN,
            ..base.clone()
        },
        SolverSettings {
            atol: -1.0,
            ..base.clone()
        },
        SolverSettings {
            atol: f64::INFINITY,
            ..base.clone()
        },
        SolverSettings {
            h_init: Some(0.0),
            ..base.clone()
        },
        SolverSettings {
            h_init: Some(f64::NAN),
            ..base.clone()
        },
        SolverSettings {
            h_max: 0.0,
            ..base.clone()
        },
        SolverSettings {
            h_max: f64::NAN,
            ..base.clone()
        },
        SolverSettings {
            h_min: 0.0,
            ..base.clone()
        },
        SolverSettings {
            h_min: 1.0,
            h_max: 0.5,
            ..base.clone()
        },
        SolverSettings {
            max_steps: 0,
            ..base.clone()
        },
    ];
    for settings in bad {
        assert!(
            matches!(
                DormandPrince::new(settings.clone()),
                Err(SolverError::InvalidSettings(_))
            ),
            "{settings:?}"
        );
        // Settings changed after construction are checked by solve too.
        let mut solver = DormandPrince { settings };
        let r = run(&mut solver, &mut sys(1, exp_sin), &[1.0], &[0.0, 1.0]);
        assert!(matches!(r, Err(SolverError::InvalidSettings(_))));
    }
    assert!(DormandPrince::new(base).is_ok());
}

#[test]
fn dopri5_nan_rhs_is_non_finite() {
    // NaN from the start.
    let mut solver = DormandPrince::default();
    let r = run(
        &mut solver,
        &mut sys(2, |_t: f64, _y: &[f64], d: &mut [f64]| {
            d[0] = 0.0;
            d[1] = f64::NAN;
        }),
        &[1.0, 1.0],
        &[0.0, 1.0],
    );
    assert_eq!(
        r.unwrap_err(),
        SolverError::NonFinite {
            t: 0.0,
            component: 1
        }
    );

    // NaN after t = 0.5: found by step rejection, reported near t = 0.5.
    let mut system = sys(2, |t: f64, y: &[f64], d: &mut [f64]| {
        d[0] = -y[0];
        d[1] = if t > 0.5 { f64::NAN } else { y[0] };
    });
    let mut observed = 0;
    let r = solver.solve(
        &mut system,
        &[1.0, 0.0],
        &linspace(0.0, 1.0, 11),
        &mut |_, _| observed += 1,
    );
    match r {
        Err(SolverError::NonFinite { t, component }) => {
            assert!((t - 0.5).abs() < 1e-9, "t = {t}");
            assert_eq!(component, 1);
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    assert_eq!(
        observed, 5,
        "outputs before the failure (t < 0.5) are reported"
    );
}

#[test]
fn dopri5_blow_up_stops_cleanly() {
    // y' = y^2, y(0) = 1: y = 1/(1 - t) has a pole at t = 1.
    let mut solver = DormandPrince::default();
    let r = run(
        &mut solver,
        &mut sys(1, |_t: f64, y: &[f64], d: &mut [f64]| d[0] = y[0] * y[0]),
        &[1.0],
        &[0.0, 2.0],
    );
    match r {
        Err(SolverError::StepSizeTooSmall { t, .. }) | Err(SolverError::TooManySteps { t, .. }) => {
            assert!((t - 1.0).abs() < 1e-3, "stopped at t = {t}");
        }
        other => panic!("expected StepSizeTooSmall or TooManySteps, got {other:?}"),
    }
}
