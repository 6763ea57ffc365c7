//! Tests of the stiff solver [`Radau5`]: order of convergence, tolerance, dense
//! output, stiff reference problems (Robertson, Van der Pol, Prothero-Robinson),
//! Jacobian handling, bookkeeping and error handling.

use damperlab_core::integrators::*;

#[path = "common/counting_allocator.rs"]
mod counting_allocator;
use counting_allocator::allocations;

#[path = "common/ode.rs"]
mod ode;
use ode::{run, slope, sys, Robertson, ROBERTSON_40};

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

/// `n` sorted pseudo-random times in (a, b) (64-bit LCG), with `a` and `b` added.
fn random_times(a: f64, b: f64, n: usize, seed: u64) -> Vec<f64> {
    let mut state = seed;
    let mut t: Vec<f64> = (0..n)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            a + (b - a) * ((state >> 11) as f64 / (1u64 << 53) as f64)
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t.insert(0, a);
    t.push(b);
    t
}

fn tol_settings(rtol: f64, atol: f64) -> SolverSettings {
    SolverSettings {
        rtol,
        atol,
        ..SolverSettings::default()
    }
}

/// Settings that make the solver take steps of exactly `h` (except the clipped
/// last one): the tolerances are so loose that no step is rejected.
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

fn radau(s: SolverSettings) -> Radau5 {
    Radau5::new(s).expect("valid settings")
}

// ---------------------------------------------------------------------------
// Smooth problems with known solutions
// ---------------------------------------------------------------------------

// A: y' = -y + sin t, y(0) = 1, y = 3/2 e^{-t} + (sin t - cos t)/2 (linear).
fn forced_decay(t: f64, y: &[f64], d: &mut [f64]) {
    d[0] = -y[0] + t.sin();
}
fn forced_decay_exact(t: f64) -> f64 {
    1.5 * (-t).exp() + 0.5 * (t.sin() - t.cos())
}

// B: damped oscillator with a manufactured forcing (linear, constant
// coefficients): x'' + x'/2 + x = g(t), exact x = sin 2t + cos t.
fn forced_oscillator(t: f64, y: &[f64], d: &mut [f64]) {
    let x = (2.0 * t).sin() + t.cos();
    let v = 2.0 * (2.0 * t).cos() - t.sin();
    let a = -4.0 * (2.0 * t).sin() - t.cos();
    let g = a + 0.5 * v + x;
    d[0] = y[1];
    d[1] = -y[0] - 0.5 * y[1] + g;
}
fn forced_oscillator_exact(t: f64) -> [f64; 2] {
    [(2.0 * t).sin() + t.cos(), 2.0 * (2.0 * t).cos() - t.sin()]
}

// C: y' = y cos t, y = exp(sin t) (nonlinear in t, linear in y).
fn exp_sin(t: f64, y: &[f64], d: &mut [f64]) {
    d[0] = y[0] * t.cos();
}
fn exp_sin_exact(t: f64) -> f64 {
    t.sin().exp()
}

// D: logistic y' = y (1 - y), y(0) = 0.1, y = 1 / (1 + 9 e^{-t}) (nonlinear).
fn logistic(_t: f64, y: &[f64], d: &mut [f64]) {
    d[0] = y[0] * (1.0 - y[0]);
}
fn logistic_exact(t: f64) -> f64 {
    1.0 / (1.0 + 9.0 * (-t).exp())
}

#[test]
fn name_and_default() {
    let s = radau(SolverSettings::default());
    assert_eq!(s.name(), "radau5");
    assert_eq!(s.settings, SolverSettings::default());
    assert_eq!(Radau5::default().name(), "radau5");
}

/// Fixed steps h = 0.5 ... 1/32 over [0, 10]: the global error of Radau IIA(3)
/// falls like h^5. On linear constant-coefficient problems one simplified Newton
/// iteration solves the stage equations exactly, so the measured error is the
/// method's own (measured slopes: 4.99 on A and B). One Jacobian and one LU pair
/// serve the whole run.
#[test]
fn fixed_step_order_is_five() {
    let t_end = 10.0;
    let mut log_h = Vec::new();
    let mut log_ea = Vec::new();
    let mut log_eb = Vec::new();
    for k in 0..5 {
        let h = 0.5 / f64::powi(2.0, k);
        let n_steps = (t_end / h).round() as u64;

        let mut solver = radau(fixed_step_settings(h));
        let (out, stats) = run(
            &mut solver,
            &mut sys(1, forced_decay),
            &[1.0],
            &[0.0, t_end],
        )
        .unwrap();
        assert_eq!(stats.accepted, n_steps, "h = {h}");
        assert_eq!(stats.rejected, 0);
        assert_eq!(stats.jacobian_evals, 1, "the Jacobian is reused");
        assert_eq!(stats.factorizations, 1, "the LU factors are reused");
        log_ea.push((out[1][0] - forced_decay_exact(t_end)).abs().ln());

        let (out, stats) = run(
            &mut solver,
            &mut sys(2, forced_oscillator),
            &forced_oscillator_exact(0.0),
            &[0.0, t_end],
        )
        .unwrap();
        assert_eq!(stats.accepted, n_steps);
        let exact = forced_oscillator_exact(t_end);
        let err = (out[1][0] - exact[0])
            .abs()
            .max((out[1][1] - exact[1]).abs());
        log_eb.push(err.ln());
        log_h.push(h.ln());
    }
    let pa = slope(&log_h, &log_ea);
    let pb = slope(&log_h, &log_eb);
    eprintln!("fixed-step order: forced decay {pa:.3}, forced oscillator {pb:.3}");
    assert!((4.3..=5.8).contains(&pa), "slope {pa}");
    assert!((4.3..=5.8).contains(&pb), "slope {pb}");
}

/// At the step points (here: the end of the run, which is always one) the
/// global error follows the requested tolerance on nonlinear problems
/// (RADAU5's tolerance transformation `rtol' = 0.1 rtol^(2/3)`).
#[test]
fn meets_tolerance_at_step_points() {
    type Problem = (&'static str, fn(f64, &[f64], &mut [f64]), fn(f64) -> f64);
    let problems: [Problem; 2] = [
        ("exp(sin t)", exp_sin, exp_sin_exact),
        ("logistic", logistic, logistic_exact),
    ];
    for (name, f, exact) in problems {
        let mut worst: f64 = 0.0;
        for k in 0..=8 {
            let rtol = 10f64.powf(-4.0 - 0.5 * k as f64);
            let mut solver = radau(tol_settings(rtol, rtol));
            for t_end in [2.5, 5.0, 7.5, 10.0] {
                let (out, _) =
                    run(&mut solver, &mut sys(1, f), &[exact(0.0)], &[0.0, t_end]).unwrap();
                let e = (out[1][0] - exact(t_end)).abs() / (1.0 + exact(t_end).abs());
                worst = worst.max(e / rtol);
            }
        }
        eprintln!("{name}: max (error / rtol) at step points over rtol 1e-4..1e-8: {worst:.2}");
        assert!(worst <= 3.0, "{name}: error / rtol = {worst}");
    }
}

/// The dense output is the collocation polynomial: exact at the step ends,
/// O(h^4) in between (stage order 3). Fixed-step runs with many output times
/// inside each step show the slope (measured 3.99).
#[test]
fn dense_output_order_and_step_end_values() {
    let t_end = 10.0;
    let mut log_h = Vec::new();
    let mut log_e = Vec::new();
    for k in 0..4 {
        let h = 0.5 / f64::powi(2.0, k);
        let t_out = random_times(0.0, t_end, 400, 7 + k as u64);
        let mut solver = radau(fixed_step_settings(h));
        let (out, _) = run(&mut solver, &mut sys(1, forced_decay), &[1.0], &t_out).unwrap();
        let err = out
            .iter()
            .zip(&t_out)
            .map(|(y, &t)| (y[0] - forced_decay_exact(t)).abs())
            .fold(0.0, f64::max);
        log_h.push(h.ln());
        log_e.push(err.ln());

        // Output times that fall on step ends report the step solution itself:
        // the same numbers as a run that ends there.
        let grid: Vec<f64> = (0..=8).map(|i| i as f64 * h).collect();
        let (on_grid, _) = run(&mut solver, &mut sys(1, forced_decay), &[1.0], &grid).unwrap();
        let (direct, _) = run(
            &mut solver,
            &mut sys(1, forced_decay),
            &[1.0],
            &[0.0, 8.0 * h],
        )
        .unwrap();
        assert!(
            (on_grid[8][0] - direct[1][0]).abs() <= 1e-15,
            "h = {h}: {} vs {}",
            on_grid[8][0],
            direct[1][0]
        );
    }
    let p = slope(&log_h, &log_e);
    eprintln!("dense-output order (max error between steps): {p:.3}");
    assert!((3.5..=4.6).contains(&p), "dense output slope {p}");
}

/// Adaptive run with many output times: the dense output is accurate between
/// steps, and asking for output does not change the steps taken.
#[test]
fn dense_output_accuracy_adaptive() {
    let rtol = 1e-6;
    let t_out = random_times(0.0, 10.0, 2000, 42);
    let mut solver = radau(tol_settings(rtol, rtol));
    let (out, stats) = run(&mut solver, &mut sys(1, exp_sin), &[1.0], &t_out).unwrap();
    let err = out
        .iter()
        .zip(&t_out)
        .map(|(y, &t)| (y[0] - exp_sin_exact(t)).abs() / exp_sin_exact(t))
        .fold(0.0, f64::max);
    eprintln!(
        "dense output, rtol 1e-6: max rel. error {err:.2e} over 2002 times, {} steps",
        stats.accepted
    );
    // Between steps the polynomial is one order lower than the step values
    // (measured: 5.2 rtol here, against 1.6 rtol at the step points).
    assert!(err <= 10.0 * rtol, "dense output error {err:e}");
    assert!(stats.accepted < 2000 / 10, "many outputs per step");

    let (coarse, coarse_stats) =
        run(&mut solver, &mut sys(1, exp_sin), &[1.0], &[0.0, 10.0]).unwrap();
    assert_eq!(
        coarse_stats, stats,
        "outputs must not change the step sequence"
    );
    assert_eq!(coarse[1][0], out.last().unwrap()[0]);
}

// ---------------------------------------------------------------------------
// Robertson's chemical kinetics
// ---------------------------------------------------------------------------

/// Reference values: Hairer & Wanner's at t = 40 (`ROBERTSON_40`, common/ode.rs); both rows agree to ~1e-12
/// with scipy's LSODA, BDF and Radau at rtol = 1e-13, atol = 1e-20, which give
/// the t = 4e5 row.
const ROBERTSON_4E5: [f64; 3] = [
    4.938274521029553e-3,
    1.9849940879744575e-8,
    0.995061705629034,
];

#[test]
fn robertson_reference_values_and_mass_conservation() {
    let mut solver = radau(tol_settings(1e-8, 1e-12));
    // Log-spaced outputs from 1e-6 to 4e5 to check conservation everywhere;
    // t = 40 is one of them (reached by dense output).
    let mut t_out = vec![0.0];
    t_out.extend((0..=115).map(|i| 1e-6 * 10f64.powf(i as f64 * 0.1)));
    t_out.push(40.0);
    t_out.push(4e5);
    t_out.sort_by(f64::total_cmp);
    let i40 = t_out.iter().position(|&t| t == 40.0).unwrap();
    let mut rob = Robertson::new(false);
    let (out, stats) = run(&mut solver, &mut rob, &[1.0, 0.0, 0.0], &t_out).unwrap();

    for (t, reference, y) in [
        (40.0, ROBERTSON_40, &out[i40]),
        (4e5, ROBERTSON_4E5, out.last().unwrap()),
    ] {
        for c in 0..3 {
            let rel = (y[c] - reference[c]).abs() / reference[c];
            eprintln!(
                "Robertson t = {t:e}: y{} = {:.15e} (ref {:.15e}, rel. error {rel:.1e})",
                c + 1,
                y[c],
                reference[c]
            );
            assert!(rel < 1e-6, "t = {t}, y{}: rel. error {rel:e}", c + 1);
        }
    }
    let drift = out
        .iter()
        .map(|y| (y.iter().sum::<f64>() - 1.0).abs())
        .fold(0.0, f64::max);
    eprintln!("Robertson: {stats:?}, max |y1+y2+y3-1| = {drift:.1e}");
    assert!(drift <= 1e-8, "mass drift {drift:e}");
    assert!(stats.accepted < 1000, "{stats:?}");
    assert_eq!(stats.rhs_evals, rob.rhs_calls, "every rhs call is counted");
}

/// Work arrays are allocated once per `solve` call: the number of allocations
/// does not grow with the number of steps (nor with the number of outputs).
#[test]
fn no_allocation_in_the_step_loop() {
    let mut solver = radau(tol_settings(1e-8, 1e-12));
    let mut count = |t_out: &[f64]| {
        let before = allocations();
        let stats = solver
            .solve(
                &mut Robertson::new(false),
                &[1.0, 0.0, 0.0],
                t_out,
                &mut |_, _| {},
            )
            .unwrap();
        (allocations() - before, stats.accepted + stats.rejected)
    };
    let (short_allocs, short_steps) = count(&[0.0, 1e-3]);
    let many_outputs = linspace(0.0, 4e5, 5000);
    let (long_allocs, long_steps) = count(&many_outputs);
    eprintln!(
        "allocations: {short_allocs} for {short_steps} steps, {long_allocs} for {long_steps} steps"
    );
    assert!(long_steps > 10 * short_steps);
    assert_eq!(short_allocs, long_allocs);
}

#[test]
fn analytic_jacobian_is_used_and_matches_finite_differences() {
    let t_out = [0.0, 40.0, 4e5];
    let mut solver = radau(tol_settings(1e-8, 1e-12));
    let mut analytic = Robertson::new(true);
    let (out_a, stats_a) = run(&mut solver, &mut analytic, &[1.0, 0.0, 0.0], &t_out).unwrap();
    let mut fd = Robertson::new(false);
    let (out_f, stats_f) = run(&mut solver, &mut fd, &[1.0, 0.0, 0.0], &t_out).unwrap();
    eprintln!("analytic Jacobian: {stats_a:?}\nfinite differences: {stats_f:?}");

    assert!(stats_a.jacobian_evals > 0);
    assert_eq!(
        analytic.jac_calls, stats_a.jacobian_evals,
        "every update uses jacobian()"
    );
    assert_eq!(analytic.rhs_calls, stats_a.rhs_evals);
    assert_eq!(fd.jac_calls, 0);
    assert_eq!(
        fd.rhs_calls, stats_f.rhs_evals,
        "finite-difference calls are counted"
    );
    // Finite differences cost 3 extra rhs calls per Jacobian update.
    assert!(stats_f.rhs_evals >= stats_a.rhs_evals + 2 * stats_f.jacobian_evals);
    for (a, f) in out_a.iter().zip(&out_f) {
        for c in 0..3 {
            let scale = a[c].abs().max(1e-12);
            assert!(
                (a[c] - f[c]).abs() / scale < 1e-6,
                "component {c}: analytic {} vs finite differences {}",
                a[c],
                f[c]
            );
        }
    }
}

// ---------------------------------------------------------------------------
// Van der Pol relaxation oscillation, μ = 1000
// ---------------------------------------------------------------------------

const MU: f64 = 1000.0;

/// x'' - μ (1 - x²) x' + x = 0 as y1' = y2, y2' = μ (1 - y1²) y2 - y1.
fn van_der_pol(_t: f64, y: &[f64], d: &mut [f64]) {
    d[0] = y[1];
    d[1] = MU * (1.0 - y[0] * y[0]) * y[1] - y[0];
}

/// Times where y1 crosses zero downwards, linearly interpolated on the output grid.
fn down_crossings(t: &[f64], out: &[Vec<f64>]) -> Vec<f64> {
    (1..out.len())
        .filter(|&i| out[i - 1][0] > 0.0 && out[i][0] <= 0.0)
        .map(|i| {
            let (a, b) = (out[i - 1][0], out[i][0]);
            t[i - 1] + (t[i] - t[i - 1]) * a / (a - b)
        })
        .collect()
}

#[test]
fn van_der_pol_relaxation_oscillation() {
    let t_end = 3000.0; // about 1.86 periods
    let y0 = [2.0, 0.0];
    let t_out = linspace(0.0, t_end, 60_001); // every 0.05 s
    let mut solver = radau(tol_settings(1e-6, 1e-6));
    let (out, stats) = run(&mut solver, &mut sys(2, van_der_pol), &y0, &t_out).unwrap();

    // Reference: a very tight run of the same solver, itself checked against
    // scipy's LSODA (rtol = atol = 1e-12): y(3000) = (-1.5106069357275176, 0.0011783800027608347).
    let mut tight = radau(tol_settings(1e-11, 1e-11));
    let (reference, tight_stats) =
        run(&mut tight, &mut sys(2, van_der_pol), &y0, &[0.0, t_end]).unwrap();
    let reference = &reference[1];
    let lsoda = [-1.5106069357275176, 0.0011783800027608347];
    for c in 0..2 {
        assert!(
            (reference[c] - lsoda[c]).abs() <= 1e-7 * lsoda[c].abs(),
            "tight run {reference:?} vs LSODA {lsoda:?}"
        );
    }
    let y = out.last().unwrap();
    let rel = (0..2)
        .map(|c| (y[c] - reference[c]).abs() / reference[c].abs())
        .fold(0.0, f64::max);

    // Period of the relaxation oscillation: (3 - 2 ln 2) μ to leading order;
    // with the next term of Dorodnitsyn's expansion, + 3 a μ^(-1/3), a = 2.338107
    // (first zero of Ai(-x)).
    let crossings = down_crossings(&t_out, &out);
    assert_eq!(
        crossings.len(),
        2,
        "two downward zero crossings in [0, 3000]: {crossings:?}"
    );
    let period = crossings[1] - crossings[0];
    let leading = (3.0 - 2.0 * 2f64.ln()) * MU;
    let two_term = leading + 3.0 * 2.338107410459767 * MU.powf(-1.0 / 3.0);
    eprintln!(
        "Van der Pol mu = 1000, rtol 1e-6: y(3000) = {y:?} (ref {reference:?}, rel. error {rel:.1e}); \
         period {period:.3} (asymptotic {leading:.3} / {two_term:.3}); {stats:?}; tight run {tight_stats:?}"
    );
    assert!(rel < 1e-4, "y(3000) rel. error {rel:e}");
    assert!((period - leading).abs() / leading < 1e-3, "period {period}");
    assert!(
        (period - two_term).abs() / two_term < 1e-4,
        "period {period}"
    );
    assert!(stats.accepted < 2000, "{stats:?}");
}

/// On the same stiff problem the explicit Dormand-Prince solver is limited by
/// stability (|λ| ≈ 3μ on the slow branch), Radau5 only by accuracy.
#[test]
fn van_der_pol_radau5_needs_far_fewer_evaluations_than_dormand_prince() {
    let t_out = [0.0, 100.0];
    let y0 = [2.0, 0.0];
    let settings = tol_settings(1e-6, 1e-6);
    let mut r = radau(settings.clone());
    let (out_r, stats_r) = run(&mut r, &mut sys(2, van_der_pol), &y0, &t_out).unwrap();
    let mut d = DormandPrince::new(settings).unwrap();
    let (out_d, stats_d) = run(&mut d, &mut sys(2, van_der_pol), &y0, &t_out).unwrap();
    let ratio = stats_d.rhs_evals as f64 / stats_r.rhs_evals as f64;
    eprintln!(
        "Van der Pol on [0, 100]: radau5 {stats_r:?}\n  dopri5 {stats_d:?}\n  rhs-evaluation ratio {ratio:.0}"
    );
    assert!((out_r[1][0] - out_d[1][0]).abs() < 1e-5);
    assert!(ratio >= 20.0, "ratio {ratio}");
}

// ---------------------------------------------------------------------------
// Prothero-Robinson: y' = λ (y - cos t) - sin t, λ = -1e6, exact y = cos t
// ---------------------------------------------------------------------------

fn prothero_robinson(t: f64, y: &[f64], d: &mut [f64]) {
    d[0] = -1e6 * (y[0] - t.cos()) - t.sin();
}

/// L-stability: steps far beyond 1/|λ|, and an initial transient (y0 = 2,
/// y = cos t + e^{λt}) is damped out at once rather than carried along.
#[test]
fn linear_stiff_problem_is_solved_with_few_steps() {
    for y0 in [1.0, 2.0] {
        let mut solver = radau(tol_settings(1e-6, 1e-6));
        let (out, stats) = run(
            &mut solver,
            &mut sys(1, prothero_robinson),
            &[y0],
            &[0.0, 10.0],
        )
        .unwrap();
        let err = (out[1][0] - 10f64.cos()).abs();
        eprintln!("Prothero-Robinson y0 = {y0}: error at t = 10 {err:.1e}, {stats:?}");
        assert!(err < 1e-5, "error {err:e}");
        assert!(stats.accepted < 60, "{stats:?}");
        assert_eq!(stats.jacobian_evals, 1, "linear problem: one Jacobian");

        // With the step limited to the time scale of the forcing, the dense
        // output between steps is accurate too.
        let t_out = linspace(0.0, 10.0, 1001);
        let mut limited = radau(SolverSettings {
            h_max: 0.1,
            ..tol_settings(1e-6, 1e-6)
        });
        let (out, stats) =
            run(&mut limited, &mut sys(1, prothero_robinson), &[y0], &t_out).unwrap();
        let dense_err = out
            .iter()
            .zip(&t_out)
            .skip(1)
            .map(|(y, &t)| (y[0] - t.cos()).abs())
            .fold(0.0, f64::max);
        eprintln!("  with h_max = 0.1: max dense error {dense_err:.1e}, {stats:?}");
        assert!(dense_err < 1e-6, "dense error {dense_err:e}");
    }
}

// ---------------------------------------------------------------------------
// Bookkeeping, trivial inputs
// ---------------------------------------------------------------------------

#[test]
fn zero_dimensional_system_and_trivial_output_lists() {
    let mut solver = radau(SolverSettings::default());
    let mut empty = sys(0, |_t: f64, _y: &[f64], _d: &mut [f64]| {});
    let (out, stats) = run(&mut solver, &mut empty, &[], &[0.0, 1.0, 2.0]).unwrap();
    assert_eq!(out, vec![Vec::<f64>::new(); 3]);
    assert_eq!(stats, SolverStats::default());

    // No output times: nothing to do.
    let (out, stats) = run(&mut solver, &mut sys(1, forced_decay), &[1.0], &[]).unwrap();
    assert!(out.is_empty());
    assert_eq!(stats, SolverStats::default());

    // Only the initial time, possibly repeated.
    let (out, stats) = run(
        &mut solver,
        &mut sys(1, forced_decay),
        &[1.0],
        &[3.0, 3.0, 3.0],
    )
    .unwrap();
    assert_eq!(out, vec![vec![1.0]; 3]);
    assert_eq!(stats.accepted, 0);

    // Repeated output times inside the interval.
    let t_out = [0.0, 0.0, 1.0, 1.0, 2.0, 2.0];
    let (out, _) = run(&mut solver, &mut sys(1, forced_decay), &[1.0], &t_out).unwrap();
    assert_eq!(out[0], out[1]);
    assert_eq!(out[2], out[3]);
    assert_eq!(out[4], out[5]);
    assert!((out[5][0] - forced_decay_exact(2.0)).abs() < 1e-5);
}

// ---------------------------------------------------------------------------
// Failure modes
// ---------------------------------------------------------------------------

#[test]
fn nan_rhs_is_an_error_not_a_panic() {
    let mut solver = radau(SolverSettings::default());

    // NaN from the start.
    let mut always_nan = sys(2, |_t: f64, _y: &[f64], d: &mut [f64]| {
        d[0] = 0.0;
        d[1] = f64::NAN;
    });
    let err = run(&mut solver, &mut always_nan, &[1.0, 1.0], &[0.0, 1.0]).unwrap_err();
    assert_eq!(
        err,
        SolverError::NonFinite {
            t: 0.0,
            component: 1
        }
    );

    // NaN beyond t = 0.5: the solver creeps up to it, then stops there.
    let mut late_nan = sys(1, |t: f64, y: &[f64], d: &mut [f64]| {
        d[0] = if t > 0.5 { f64::NAN } else { -y[0] };
    });
    match run(&mut solver, &mut late_nan, &[1.0], &[0.0, 1.0]) {
        Err(SolverError::NonFinite { t, component: 0 }) => {
            assert!((0.5 - 1e-9..=0.5).contains(&t), "t = {t}")
        }
        other => panic!("expected NonFinite near t = 0.5, got {other:?}"),
    }

    // Finite-time blow-up: y' = y², y = 1/(1 - t). An implicit method may
    // step a little past the pole before it gives up.
    let mut blow_up = sys(1, |_t: f64, y: &[f64], d: &mut [f64]| d[0] = y[0] * y[0]);
    let err = run(&mut solver, &mut blow_up, &[1.0], &[0.0, 2.0]).unwrap_err();
    let t = match err {
        SolverError::NonFinite { t, .. }
        | SolverError::StepSizeTooSmall { t, .. }
        | SolverError::NewtonFailed { t, .. }
        | SolverError::TooManySteps { t, .. } => t,
        other => panic!("unexpected error {other:?}"),
    };
    eprintln!("blow-up: {err}");
    assert!(t > 0.99 && t < 1.01, "stopped at t = {t}");
}

/// A system whose analytic Jacobian is NaN.
struct BadJacobian;

impl OdeSystem for BadJacobian {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = -y[0];
        d[1] = -y[1];
    }
    fn jacobian(&mut self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        j.copy_from_slice(&[-1.0, 0.0, 0.0, f64::NAN]);
        true
    }
}

#[test]
fn non_finite_jacobian_is_an_error() {
    let mut solver = radau(SolverSettings::default());
    let err = run(&mut solver, &mut BadJacobian, &[1.0, 1.0], &[0.5, 1.0]).unwrap_err();
    assert_eq!(
        err,
        SolverError::NonFinite {
            t: 0.5,
            component: 1
        }
    );
}

/// y' = -1e6 y with a Jacobian of the wrong sign: the simplified Newton
/// iteration diverges unless h << 1e-6, so with h_min = 1e-4 it fails.
struct WrongJacobian;

impl OdeSystem for WrongJacobian {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = -1e6 * y[0];
    }
    fn jacobian(&mut self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        j[0] = 1e6;
        true
    }
}

#[test]
fn newton_failure_below_h_min_is_reported() {
    let mut solver = radau(SolverSettings {
        h_init: Some(1e-2),
        h_min: 1e-4,
        ..SolverSettings::default()
    });
    let err = run(&mut solver, &mut WrongJacobian, &[1.0], &[0.0, 1.0]).unwrap_err();
    match err {
        SolverError::NewtonFailed { t, h } => {
            assert_eq!(t, 0.0);
            assert!((1e-4..2e-4).contains(&h), "last step {h}");
        }
        other => panic!("expected NewtonFailed, got {other:?}"),
    }
    assert!(err.to_string().contains("Newton"));
}

#[test]
fn step_size_too_small_and_too_many_steps() {
    // sin(100 t) at rtol 1e-10 needs steps far below h_min = 0.05.
    let mut solver = radau(SolverSettings {
        rtol: 1e-10,
        atol: 1e-10,
        h_init: Some(0.05),
        h_min: 0.05,
        ..SolverSettings::default()
    });
    let mut fast = sys(1, |t: f64, _y: &[f64], d: &mut [f64]| {
        d[0] = 100.0 * (100.0 * t).cos()
    });
    let err = run(&mut solver, &mut fast, &[0.0], &[0.0, 1.0]).unwrap_err();
    match err {
        SolverError::StepSizeTooSmall { t, h, h_min } => {
            assert_eq!(t, 0.0);
            assert!(h < h_min && h_min == 0.05, "h = {h}");
        }
        other => panic!("expected StepSizeTooSmall, got {other:?}"),
    }

    let mut solver = radau(SolverSettings {
        max_steps: 5,
        ..tol_settings(1e-8, 1e-12)
    });
    let err = run(
        &mut solver,
        &mut Robertson::new(false),
        &[1.0, 0.0, 0.0],
        &[0.0, 40.0],
    )
    .unwrap_err();
    match err {
        SolverError::TooManySteps { t, max_steps: 5 } => assert!(t > 0.0 && t < 40.0),
        other => panic!("expected TooManySteps, got {other:?}"),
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
            rtol: 1e-16,
            ..base.clone()
        }, // below 10 ε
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
            h_max: f64::NAN,
            ..base.clone()
        },
        SolverSettings {
            h_max: 1e-3,
            h_min: 1e-2,
            ..base.clone()
        },
        SolverSettings {
            h_min: 0.0,
            ..base.clone()
        },
        SolverSettings {
            max_steps: 0,
            ..base.clone()
        },
    ];
    for s in bad {
        let what = format!("{s:?}");
        assert!(
            matches!(Radau5::new(s.clone()), Err(SolverError::InvalidSettings(_))),
            "accepted {what}"
        );
        // Settings changed after construction are checked by `solve` too.
        let mut solver = Radau5 { settings: s };
        let err = run(&mut solver, &mut sys(1, forced_decay), &[1.0], &[0.0, 1.0]).unwrap_err();
        assert!(
            matches!(err, SolverError::InvalidSettings(_)),
            "{what}: {err:?}"
        );
    }
    let msg = Radau5::new(SolverSettings {
        rtol: 1e-16,
        ..base
    })
    .unwrap_err()
    .to_string();
    assert!(msg.contains("rtol") && msg.contains("radau5"), "{msg}");
}

#[test]
fn invalid_input_is_rejected() {
    let mut solver = radau(SolverSettings::default());
    let mut f = sys(1, forced_decay);
    for (y0, t_out) in [
        (vec![1.0, 2.0], vec![0.0, 1.0]),
        (vec![f64::NAN], vec![0.0, 1.0]),
        (vec![1.0], vec![1.0, 0.0]),
        (vec![1.0], vec![0.0, f64::INFINITY]),
    ] {
        let err = solver
            .solve(&mut f, &y0, &t_out, &mut |_, _| {})
            .unwrap_err();
        assert!(
            matches!(err, SolverError::InvalidInput(_)),
            "{y0:?} {t_out:?}: {err:?}"
        );
    }
}
