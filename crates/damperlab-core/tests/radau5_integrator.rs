//! Tests of [`Radau5Integrator`]: integration over many short intervals with the
//! solver state carried from one call to the next (the co-simulation use):
//! accuracy against `solve` and reference values on stiff problems, reuse of the
//! Jacobian and LU factors, re-evaluation when the system changes, reset, error
//! handling, and no heap allocation in `advance`.

use damperlab_core::integrators::*;

#[path = "common/counting_allocator.rs"]
mod counting_allocator;
use counting_allocator::allocations;
#[path = "common/ode.rs"]
mod ode;
use ode::{Robertson, ROBERTSON_40};

fn settings(rtol: f64, atol: f64) -> SolverSettings {
    SolverSettings {
        rtol,
        atol,
        ..SolverSettings::default()
    }
}

/// Van der Pol, μ = 1000, `y1' = y2, y2' = μ (1 - y1²) y2 - y1` (finite-difference
/// Jacobian).
struct VanDerPol;

const MU: f64 = 1000.0;

impl OdeSystem for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = MU * (1.0 - y[0] * y[0]) * y[1] - y[0];
    }
}

/// Linear, stiff, with a known solution `y = (cos t, sin t)`:
/// `y1' = -1e4 (y1 - cos t) - sin t`, `y2' = -(y2 - sin t) + cos t`.
struct StiffLinear;

impl OdeSystem for StiffLinear {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = -1e4 * (y[0] - t.cos()) - t.sin();
        d[1] = -(y[1] - t.sin()) + t.cos();
    }
    fn jacobian(&mut self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        j.copy_from_slice(&[-1e4, 0.0, 0.0, -1.0]);
        true
    }
}

/// `y' = -k (y - 1)`, a relaxation whose rate `k` the caller changes between
/// intervals (as new inputs do at a communication point).
struct Relax {
    k: f64,
}

impl OdeSystem for Relax {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = -self.k * (y[0] - 1.0);
    }
    fn jacobian(&mut self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        j[0] = -self.k;
        true
    }
}

/// `y1` at the times `t` by one `solve` over the whole span.
fn solve_at(sys: &mut dyn OdeSystem, s: SolverSettings, y0: &[f64], t: &[f64]) -> Vec<Vec<f64>> {
    let mut out = Vec::with_capacity(t.len());
    Radau5::new(s)
        .unwrap()
        .solve(sys, y0, t, &mut |_, y| out.push(y.to_vec()))
        .unwrap();
    out
}

/// Times where `y1` crosses zero downwards, linearly interpolated.
fn down_crossings(t: &[f64], y1: &[f64]) -> Vec<f64> {
    (1..t.len())
        .filter(|&i| y1[i - 1] > 0.0 && y1[i] <= 0.0)
        .map(|i| {
            let (a, b) = (y1[i - 1], y1[i]);
            t[i - 1] + (t[i] - t[i - 1]) * a / (a - b)
        })
        .collect()
}

/// Robertson over 400 intervals of 0.1 s to t = 40, carried over: the values at
/// t = 40 meet the reference to the tolerance (as one `solve` does), mass is
/// conserved, and the whole run costs about what one `solve` costs, far less
/// than starting afresh in every interval.
#[test]
fn robertson_over_short_intervals_meets_the_reference() {
    let s = settings(1e-8, 1e-12);
    let mut integ = Radau5::new(s.clone()).unwrap().integrator(3).unwrap();
    let mut y = [1.0, 0.0, 0.0];
    let mut total = SolverStats::default();
    let mut drift: f64 = 0.0;
    for k in 0..400 {
        let (t0, t1) = (k as f64 * 0.1, (k + 1) as f64 * 0.1);
        let st = integ
            .advance(&mut Robertson::new(true), t0, t1, &mut y)
            .unwrap();
        total.add(&st);
        drift = drift.max((y.iter().sum::<f64>() - 1.0).abs());
    }
    let whole = solve_at(
        &mut Robertson::new(true),
        s.clone(),
        &[1.0, 0.0, 0.0],
        &[0.0, 40.0],
    );
    for c in 0..3 {
        let rel = (y[c] - ROBERTSON_40[c]).abs() / ROBERTSON_40[c];
        let rel_solve = (whole[1][c] - ROBERTSON_40[c]).abs() / ROBERTSON_40[c];
        eprintln!(
            "y{}: advance rel. error {rel:.1e}, solve {rel_solve:.1e}",
            c + 1
        );
        assert!(rel < 2e-6, "y{}: rel. error {rel:e}", c + 1);
    }
    assert!(drift < 1e-8, "mass drift {drift:e}");

    // Starting afresh in every interval (a new `solve` each time).
    let mut fresh = SolverStats::default();
    let mut yf = [1.0, 0.0, 0.0];
    let mut solver = Radau5::new(s).unwrap();
    for k in 0..400 {
        let (t0, t1) = (k as f64 * 0.1, (k + 1) as f64 * 0.1);
        let mut end = yf;
        fresh.add(
            &solver
                .solve(&mut Robertson::new(true), &yf, &[t0, t1], &mut |i, v| {
                    if i == 1 {
                        end.copy_from_slice(v)
                    }
                })
                .unwrap(),
        );
        yf = end;
    }
    eprintln!("carried: {total:?}\nfresh:   {fresh:?}");
    // Every interval ends on a step end, so at least 400 steps; the fresh runs
    // re-estimate the first step and rebuild the Jacobian every time.
    assert!(total.accepted >= 400);
    assert!(
        total.rhs_evals * 2 < fresh.rhs_evals,
        "carried {} rhs, fresh {}",
        total.rhs_evals,
        fresh.rhs_evals
    );
    assert!(total.jacobian_evals * 2 < fresh.jacobian_evals);
}

/// Van der Pol μ = 1000 over [0, 3000] (about 1.9 periods, two relaxation
/// jumps) in 3000 intervals of 1 s: the carried integration matches one `solve`
/// over the span (and a tight reference) in the jump times and in the state
/// at every interval end away from the jumps.
#[test]
fn van_der_pol_over_short_intervals_matches_solve() {
    let n = 3000;
    let t: Vec<f64> = (0..=n).map(|k| k as f64).collect();
    let y0 = [2.0, 0.0];
    let s = settings(1e-6, 1e-6);

    let mut integ = Radau5Integrator::new(s.clone(), 2).unwrap();
    let mut y = y0;
    let mut carried = vec![y0.to_vec()];
    let mut total = SolverStats::default();
    for k in 0..n {
        total.add(
            &integ
                .advance(&mut VanDerPol, t[k], t[k + 1], &mut y)
                .unwrap(),
        );
        carried.push(y.to_vec());
    }
    let whole = solve_at(&mut VanDerPol, s, &y0, &t);
    let reference = solve_at(&mut VanDerPol, settings(1e-11, 1e-11), &y0, &t);

    let y1 = |v: &[Vec<f64>]| v.iter().map(|y| y[0]).collect::<Vec<_>>();
    let (c_adv, c_sol, c_ref) = (
        down_crossings(&t, &y1(&carried)),
        down_crossings(&t, &y1(&whole)),
        down_crossings(&t, &y1(&reference)),
    );
    eprintln!("down-crossings: advance {c_adv:?}, solve {c_sol:?}, reference {c_ref:?}");
    assert_eq!(c_adv.len(), 2);
    assert_eq!(c_adv.len(), c_ref.len());
    for i in 0..c_ref.len() {
        // The jump times agree to a fraction of a second in a period of ~1614 s.
        assert!((c_adv[i] - c_ref[i]).abs() < 0.2, "crossing {i}");
        assert!((c_adv[i] - c_sol[i]).abs() < 0.2, "crossing {i}");
    }
    // Away from the jumps y1 varies slowly: compare state by state.
    let mut max_dev: f64 = 0.0;
    for k in 0..=n {
        if c_ref.iter().any(|&tc| (t[k] - tc).abs() < 20.0) {
            continue;
        }
        let dev = (carried[k][0] - reference[k][0]).abs();
        let dev_solve = (whole[k][0] - reference[k][0]).abs();
        max_dev = max_dev.max(dev);
        assert!(dev < 1e-3, "t = {}: advance off by {dev:e}", t[k]);
        assert!(dev < 20.0 * dev_solve.max(1e-5), "t = {}", t[k]);
    }
    eprintln!("VdP: max |y1 - ref| away from the jumps {max_dev:.2e}; {total:?}");
}

/// On a linear problem with a constant Jacobian the simplified Newton iteration
/// converges at once: one Jacobian for the whole run, and (the step being capped
/// at the interval, 1 ms, the factors of one step size) a handful of
/// factorisations, although the interval ends differ in round-off.
#[test]
fn jacobian_and_factors_carry_over_between_calls() {
    let h = 1e-3;
    let mut s = settings(1e-6, 1e-9);
    s.h_max = h;
    let mut integ = Radau5Integrator::new(s, 2).unwrap();
    let mut y = [1.0, 0.0];
    let mut total = SolverStats::default();
    let mut t = 0.0;
    let mut max_err: f64 = 0.0;
    for _ in 0..1000 {
        let t1 = t + h;
        let st = integ.advance(&mut StiffLinear, t, t1, &mut y).unwrap();
        assert_eq!(st.accepted, 1, "one step per interval: {st:?}");
        assert_eq!(st.rejected, 0);
        total.add(&st);
        max_err = max_err
            .max((y[0] - t1.cos()).abs())
            .max((y[1] - t1.sin()).abs());
        t = t1;
    }
    eprintln!("{total:?}, max error {max_err:.2e}");
    assert_eq!(total.jacobian_evals, 1);
    assert!(total.factorizations <= 5, "{total:?}");
    assert!(max_err < 1e-6, "max error {max_err:e}");
    let next = integ.next_step().unwrap();
    assert!((next - h).abs() < 1e-12, "next step {next}");
}

/// When the system changes between calls so much that the kept Jacobian no
/// longer serves the Newton iteration (a rate 10 -> 1e5), it is re-evaluated, and
/// the result stays exact to the tolerance; while the system stays the same
/// the old Jacobian is kept.
#[test]
fn jacobian_is_recomputed_when_convergence_is_poor() {
    let h = 1e-3;
    let mut integ = Radau5Integrator::new(settings(1e-8, 1e-10), 1).unwrap();
    let mut sys = Relax { k: 10.0 };
    let mut y = [0.0];
    let mut t = 0.0;
    let mut yex: f64 = 0.0;
    for i in 0..40 {
        if i == 20 {
            sys.k = 1e5;
        }
        let st = integ.advance(&mut sys, t, t + h, &mut y).unwrap();
        yex = 1.0 + (yex - 1.0) * (-sys.k * h).exp();
        t += h;
        if i == 0 || i == 20 {
            assert!(st.jacobian_evals >= 1, "call {i}: {st:?}");
        } else if i < 20 {
            assert_eq!(st.jacobian_evals, 0, "call {i}: {st:?}");
        }
        assert!(
            (y[0] - yex).abs() < 1e-6,
            "call {i}: y = {}, exact {yex}",
            y[0]
        );
    }
    assert!((y[0] - 1.0).abs() < 1e-9);
}

/// `reset` forgets everything carried: the run after it repeats, bit for bit,
/// the run of a new integrator, and the step size is estimated again.
#[test]
fn reset_restarts_like_a_new_integrator() {
    let s = settings(1e-6, 1e-6);
    let run = |integ: &mut Radau5Integrator| {
        let mut y = [2.0, 0.0];
        let mut out = Vec::new();
        let mut jac = Vec::new();
        for k in 0..50 {
            let st = integ
                .advance(&mut VanDerPol, k as f64 * 0.5, (k + 1) as f64 * 0.5, &mut y)
                .unwrap();
            out.push(y);
            jac.push(st.jacobian_evals);
        }
        (out, jac)
    };
    let mut a = Radau5Integrator::new(s.clone(), 2).unwrap();
    assert_eq!(a.next_step(), None);
    let (first, jac_first) = run(&mut a);
    assert!(a.next_step().is_some());
    a.reset();
    assert_eq!(a.next_step(), None);
    let (again, jac_again) = run(&mut a);
    let (fresh, _) = run(&mut Radau5Integrator::new(s, 2).unwrap());
    assert_eq!(first, again);
    assert_eq!(first, fresh);
    assert_eq!(jac_first, jac_again);
    assert!(jac_again[0] >= 1);
}

/// A state set by the caller between calls is taken as the new start.
#[test]
fn a_new_state_between_calls_is_taken() {
    let mut integ = Radau5Integrator::new(settings(1e-8, 1e-10), 1).unwrap();
    let mut sys = Relax { k: 50.0 };
    let mut y = [0.0];
    integ.advance(&mut sys, 0.0, 0.01, &mut y).unwrap();
    y[0] = 3.0;
    integ.advance(&mut sys, 0.01, 0.02, &mut y).unwrap();
    let exact = 1.0 + 2.0 * (-50.0_f64 * 0.01).exp();
    assert!((y[0] - exact).abs() < 1e-7, "{} vs {exact}", y[0]);
}

/// `set_settings` changes `h_max` between calls; steps never exceed it.
#[test]
fn h_max_limits_the_steps_of_a_call() {
    let mut integ = Radau5Integrator::new(settings(1e-6, 1e-9), 2).unwrap();
    let mut y = [1.0, 0.0];
    let st = integ.advance(&mut StiffLinear, 0.0, 0.1, &mut y).unwrap();
    assert!(st.accepted < 50, "{st:?}");
    let mut s = integ.settings().clone();
    s.h_max = 1e-3;
    integ.set_settings(s).unwrap();
    let st = integ.advance(&mut StiffLinear, 0.1, 0.2, &mut y).unwrap();
    assert!(st.accepted >= 100, "{st:?}");
    assert!((y[0] - 0.2_f64.cos()).abs() < 1e-6 && (y[1] - 0.2_f64.sin()).abs() < 1e-6);
    let mut bad = integ.settings().clone();
    bad.rtol = 0.0;
    assert!(matches!(
        integ.set_settings(bad),
        Err(SolverError::InvalidSettings(_))
    ));
}

#[test]
fn invalid_input_and_failures() {
    let mut integ = Radau5Integrator::new(settings(1e-6, 1e-9), 2).unwrap();
    assert!(matches!(
        Radau5Integrator::new(settings(0.0, 1e-9), 2),
        Err(SolverError::InvalidSettings(_))
    ));
    let mut y3 = [0.0; 3];
    assert!(matches!(
        integ.advance(&mut StiffLinear, 0.0, 1.0, &mut y3),
        Err(SolverError::InvalidInput(_))
    ));
    let mut y = [1.0, 0.0];
    assert!(matches!(
        integ.advance(&mut StiffLinear, 1.0, 0.5, &mut y),
        Err(SolverError::InvalidInput(_))
    ));
    assert!(matches!(
        integ.advance(&mut StiffLinear, 0.0, f64::NAN, &mut y),
        Err(SolverError::InvalidInput(_))
    ));
    let mut ynan = [f64::NAN, 0.0];
    assert!(matches!(
        integ.advance(&mut StiffLinear, 0.0, 1.0, &mut ynan),
        Err(SolverError::InvalidInput(_))
    ));
    // An empty interval leaves the state alone.
    let st = integ.advance(&mut StiffLinear, 0.5, 0.5, &mut y).unwrap();
    assert_eq!((st, y), (SolverStats::default(), [1.0, 0.0]));

    // A right-hand side that turns NaN: an error naming the time, the state at
    // t0 left as it was, and the integrator reset.
    struct Blows;
    impl OdeSystem for Blows {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = if t > 0.25 { f64::NAN } else { -y[0] };
            d[1] = 0.0;
        }
    }
    integ.advance(&mut StiffLinear, 0.0, 0.1, &mut y).unwrap();
    assert!(integ.next_step().is_some());
    let before = y;
    let err = integ.advance(&mut Blows, 0.1, 1.0, &mut y).unwrap_err();
    match err {
        SolverError::NonFinite { t, component } => {
            assert_eq!(component, 0);
            assert!((0.1..=0.25).contains(&t), "t = {t}");
        }
        e => panic!("unexpected {e:?}"),
    }
    assert_eq!(y, before);
    assert_eq!(integ.next_step(), None);
}

/// `advance` allocates nothing: not on the first call, not on later ones, not
/// with rejected steps and Jacobian updates (Van der Pol's jumps), nor when
/// the settings change.
#[test]
fn advance_does_not_allocate() {
    let mut integ = Radau5Integrator::new(settings(1e-6, 1e-6), 2).unwrap();
    let mut rob = Radau5Integrator::new(settings(1e-8, 1e-12), 3).unwrap();
    let mut y = [2.0, 0.0];
    let mut yr = [1.0, 0.0, 0.0];
    let mut s2 = integ.settings().clone();
    s2.h_max = 0.5;
    let mut total = SolverStats::default();
    let before = allocations();
    for k in 0..2000 {
        let (t0, t1) = (k as f64, (k + 1) as f64);
        total.add(&integ.advance(&mut VanDerPol, t0, t1, &mut y).unwrap());
        total.add(
            &rob.advance(&mut Robertson::new(true), t0 * 0.01, t1 * 0.01, &mut yr)
                .unwrap(),
        );
        if k == 1000 {
            integ.set_settings(s2.clone()).unwrap();
            rob.reset();
        }
    }
    let allocated = allocations() - before;
    eprintln!("{total:?}: {allocated} allocations");
    assert!(
        total.rejected > 0 && total.jacobian_evals > 100,
        "{total:?}"
    );
    assert_eq!(allocated, 0);
}

/// Intervals whose length `(t + h) - t` exceeds `h_max = h` by round-off take one
/// step each, not a step of `h_max` and one of a few ulps (which would stop
/// the solver with `StepSizeTooSmall`).
#[test]
fn round_off_in_the_interval_length_is_not_a_step() {
    let h = 1e-3;
    let mut s = settings(1e-6, 1e-9);
    s.h_max = h;
    let mut integ = Radau5Integrator::new(s, 2).unwrap();
    let mut t: f64 = 0.5;
    let mut y = [t.cos(), t.sin()];
    let mut longer = 0;
    for _ in 0..2000 {
        let t1 = t + h;
        if t1 - t > h {
            longer += 1;
        }
        let st = integ.advance(&mut StiffLinear, t, t1, &mut y).unwrap();
        assert_eq!((st.accepted, st.rejected), (1, 0), "t = {t}: {st:?}");
        t = t1;
    }
    assert!(longer > 100, "{longer} intervals longer than h_max");
    assert!((y[0] - t.cos()).abs() < 1e-6 && (y[1] - t.sin()).abs() < 1e-6);
}
