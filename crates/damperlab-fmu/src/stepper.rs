//! Integration of the model's states across one communication step, with every
//! work vector allocated once when the instance is set up (none per step).
//!
//! The model's own solver choice ([`DamperModel::default_solver`]) is honoured:
//! - `Rk4 { h }`: fixed sub-steps of at most `h` (the step is split evenly);
//! - `DormandPrince(settings)` (and `Auto`): the adaptive Dormand-Prince 5(4)
//!   pair with the model's tolerances; the step size found in one communication
//!   step carries over to the next, the last sub-step lands on the step end;
//! - `Radau5(settings)`: the core's Radau IIA integrator
//!   ([`Radau5Integrator`]), made once with its work arrays; it carries its
//!   step size, Jacobian and LU factors, Newton convergence factor and
//!   step-size controller memory from one communication step to the next, its
//!   steps are at most `min(h_max, H)` long and the last one lands on the step
//!   end. A reset forgets what it carries.
//!
//! Dormand-Prince coefficients: the core's `integrators::dopri5_tableau`.

use damperlab_core::integrators::dopri5_tableau::*;
use damperlab_core::integrators::{OdeSystem, Radau5Integrator, SolverSettings, SolverStats};
use damperlab_core::{DamperModel, SolverChoice};

enum Method {
    Rk4 {
        h: f64,
    },
    Dopri(SolverSettings),
    Radau {
        /// The model's settings (`h_max` before the limit to the step).
        base: SolverSettings,
        integ: Box<Radau5Integrator>,
    },
}

/// Advances a state vector over communication steps.
pub struct Stepper {
    method: Method,
    /// Dormand-Prince step size to try next (0 until the first step).
    h_next: f64,
    k: [Vec<f64>; 7],
    y_stage: Vec<f64>,
    y_new: Vec<f64>,
    /// Sub-steps taken in the last call (accepted + rejected).
    pub last_steps: u64,
    /// Work counters of the last call of the Radau5 integrator (`None` for the
    /// explicit methods).
    pub last_stats: Option<SolverStats>,
}

impl Stepper {
    /// A stepper for the model's default solver, sized for its states.
    pub fn new(model: &dyn DamperModel) -> Result<Self, String> {
        let n = model.n_states();
        let method = match model.default_solver() {
            SolverChoice::Rk4 { h } => {
                if !(h.is_finite() && h > 0.0) {
                    return Err(format!("the model's RK4 step {h} s must be finite and > 0"));
                }
                Method::Rk4 { h }
            }
            SolverChoice::Auto => Method::Dopri(SolverSettings::default()),
            SolverChoice::DormandPrince(s) => {
                s.validate().map_err(|e| e.to_string())?;
                Method::Dopri(s)
            }
            SolverChoice::Radau5(s) => {
                let integ = Radau5Integrator::new(s.clone(), n).map_err(|e| e.to_string())?;
                Method::Radau {
                    base: s,
                    integ: Box::new(integ),
                }
            }
        };
        let z = || vec![0.0; n];
        Ok(Self {
            method,
            h_next: 0.0,
            k: [z(), z(), z(), z(), z(), z(), z()],
            y_stage: z(),
            y_new: z(),
            last_steps: 0,
            last_stats: None,
        })
    }

    /// Name of the method, for log messages.
    pub fn name(&self) -> &'static str {
        match self.method {
            Method::Rk4 { .. } => "rk4",
            Method::Dopri(_) => "dopri5",
            Method::Radau { .. } => "radau5",
        }
    }

    /// Forgets the carried step size (after a reset), and for Radau5 the
    /// Jacobian, LU factors and controller memory too.
    pub fn reset(&mut self) {
        self.h_next = 0.0;
        self.last_steps = 0;
        self.last_stats = None;
        if let Method::Radau { integ, .. } = &mut self.method {
            integ.reset();
        }
    }

    /// Integrates `y` from `t0` to `t1 > t0` in place.
    pub fn advance(
        &mut self,
        sys: &mut dyn OdeSystem,
        t0: f64,
        t1: f64,
        y: &mut [f64],
    ) -> Result<(), String> {
        self.last_steps = 0;
        self.last_stats = None;
        if y.is_empty() || t1 <= t0 {
            return Ok(());
        }
        match &mut self.method {
            Method::Rk4 { h } => {
                let n_sub = ((t1 - t0) / *h).ceil().max(1.0);
                let hs = (t1 - t0) / n_sub;
                let n_sub = n_sub as u64;
                for i in 0..n_sub {
                    let t = t0 + i as f64 * hs;
                    self.rk4_step(sys, t, hs, y);
                }
                self.last_steps = n_sub;
                check_finite(y, t1)
            }
            Method::Dopri(s) => {
                let s = s.clone_light();
                self.dopri(sys, t0, t1, y, &s)
            }
            Method::Radau { base, integ } => {
                // Steps no longer than the communication step (SolverSettings
                // holds no heap data: the copy allocates nothing).
                let h_max = base.h_max.min(t1 - t0);
                let h_min = base.h_min.min(h_max);
                let current = integ.settings();
                if current.h_max != h_max || current.h_min != h_min {
                    let mut settings = base.clone();
                    settings.h_max = h_max;
                    settings.h_min = h_min;
                    integ.set_settings(settings).map_err(|e| e.to_string())?;
                }
                let stats = integ.advance(sys, t0, t1, y).map_err(|e| e.to_string())?;
                self.last_steps = stats.accepted + stats.rejected;
                self.last_stats = Some(stats);
                check_finite(y, t1)
            }
        }
    }

    fn rk4_step(&mut self, sys: &mut dyn OdeSystem, t: f64, h: f64, y: &mut [f64]) {
        let [k1, k2, k3, k4, ..] = &mut self.k;
        let tmp = &mut self.y_stage;
        sys.rhs(t, y, k1);
        for i in 0..y.len() {
            tmp[i] = y[i] + 0.5 * h * k1[i];
        }
        sys.rhs(t + 0.5 * h, tmp, k2);
        for i in 0..y.len() {
            tmp[i] = y[i] + 0.5 * h * k2[i];
        }
        sys.rhs(t + 0.5 * h, tmp, k3);
        for i in 0..y.len() {
            tmp[i] = y[i] + h * k3[i];
        }
        sys.rhs(t + h, tmp, k4);
        for i in 0..y.len() {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }

    fn dopri(
        &mut self,
        sys: &mut dyn OdeSystem,
        t0: f64,
        t1: f64,
        y: &mut [f64],
        s: &Tolerances,
    ) -> Result<(), String> {
        let n = y.len();
        let span = t1 - t0;
        let mut h = if self.h_next > 0.0 {
            self.h_next
        } else {
            s.h_init.unwrap_or(span)
        }
        .min(s.h_max)
        .max(s.h_min);
        let mut t = t0;
        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
        let ys = &mut self.y_stage;
        let yn = &mut self.y_new;
        sys.rhs(t, y, k1);
        let mut steps: u64 = 0;
        while t < t1 {
            if steps >= s.max_steps {
                return Err(format!(
                    "at t = {t:.9} s the solver exceeded {} sub-steps in one communication step",
                    s.max_steps
                ));
            }
            steps += 1;
            let remaining = t1 - t;
            let last = remaining <= 1.01 * h;
            let hs = if last { remaining } else { h };
            for i in 0..n {
                ys[i] = y[i] + hs * A21 * k1[i];
            }
            sys.rhs(t + C2 * hs, ys, k2);
            for i in 0..n {
                ys[i] = y[i] + hs * (A31 * k1[i] + A32 * k2[i]);
            }
            sys.rhs(t + C3 * hs, ys, k3);
            for i in 0..n {
                ys[i] = y[i] + hs * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
            }
            sys.rhs(t + C4 * hs, ys, k4);
            for i in 0..n {
                ys[i] = y[i] + hs * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
            }
            sys.rhs(t + C5 * hs, ys, k5);
            for i in 0..n {
                ys[i] = y[i]
                    + hs * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
            }
            let t_new = if last { t1 } else { t + hs };
            sys.rhs(t_new, ys, k6);
            for i in 0..n {
                yn[i] = y[i]
                    + hs * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
            }
            sys.rhs(t_new, yn, k7);
            let mut err = 0.0;
            for i in 0..n {
                let e = hs
                    * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
                let sc = s.atol + s.rtol * y[i].abs().max(yn[i].abs());
                err += (e / sc) * (e / sc);
            }
            let err = (err / n as f64).sqrt();
            if !err.is_finite() {
                if hs <= s.h_min {
                    return Err(format!("at t = {t:.9} s the state became NaN or infinite"));
                }
                h = (0.25 * hs).max(s.h_min);
                continue;
            }
            let fac = (0.9 * err.max(1e-10).powf(-0.2)).clamp(0.2, 5.0);
            if err <= 1.0 {
                t = t_new;
                y.copy_from_slice(yn);
                k1.copy_from_slice(k7);
                // The clipped last step must not shrink the carried step size.
                let base = if last { h.max(hs) } else { hs };
                h = (base * fac).min(s.h_max).max(s.h_min);
            } else {
                if hs <= s.h_min {
                    return Err(format!(
                        "at t = {t:.9} s the step size fell below h_min = {:.3e} s",
                        s.h_min
                    ));
                }
                h = (hs * fac.min(1.0)).max(s.h_min);
            }
        }
        self.h_next = h;
        self.last_steps = steps;
        check_finite(y, t1)
    }
}

/// The settings the Dormand-Prince loop reads (copied per call: no allocation).
struct Tolerances {
    rtol: f64,
    atol: f64,
    h_init: Option<f64>,
    h_max: f64,
    h_min: f64,
    max_steps: u64,
}

trait CloneLight {
    fn clone_light(&self) -> Tolerances;
}

impl CloneLight for SolverSettings {
    fn clone_light(&self) -> Tolerances {
        Tolerances {
            rtol: self.rtol,
            atol: self.atol,
            h_init: self.h_init,
            h_max: self.h_max,
            h_min: self.h_min,
            max_steps: self.max_steps.min(10_000_000),
        }
    }
}

fn check_finite(y: &[f64], t: f64) -> Result<(), String> {
    match y.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(format!(
            "at t = {t:.9} s state component {i} became NaN or infinite"
        )),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Decay;
    impl OdeSystem for Decay {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = -50.0 * y[0];
        }
    }

    #[test]
    fn dopri_matches_exponential_over_many_steps() {
        let model = damperlab_core::models::SemiActiveLinear::new(
            damperlab_core::models::SemiActiveLinearParams::new(1.0, 2.0, 1.0, 0.0, 0.01).unwrap(),
        );
        let mut st = Stepper::new(&model).unwrap();
        let mut y = [1.0];
        for i in 0..100 {
            let t = i as f64 * 1e-3;
            st.advance(&mut Decay, t, t + 1e-3, &mut y).unwrap();
        }
        let exact = (-50.0_f64 * 0.1).exp();
        assert!((y[0] - exact).abs() < 1e-7, "{} vs {exact}", y[0]);
    }

    const TWIN_TUBE: &str = include_str!("../../../examples/dampers/twin_tube_compact_rear.toml");

    /// A model under a stroke held constant across each communication step (the
    /// FMU's inputs without derivatives).
    struct Held<'a> {
        model: &'a dyn damperlab_core::DamperModel,
        x: f64,
        v: f64,
    }

    impl Held<'_> {
        fn input(&self, t: f64) -> damperlab_core::ModelInput {
            damperlab_core::ModelInput {
                t,
                x: self.x,
                v: self.v,
                ..Default::default()
            }
        }
    }

    impl OdeSystem for Held<'_> {
        fn dim(&self) -> usize {
            self.model.n_states()
        }
        fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) {
            self.model.derivatives(&self.input(t), y, d);
        }
        fn jacobian(&mut self, t: f64, y: &[f64], j: &mut [f64]) -> bool {
            self.model.jacobian(&self.input(t), y, j)
        }
    }

    /// Runs `steps` communication steps of 1 ms of a 1.5 Hz, 40 mm sine and
    /// returns the state after each.
    fn run_sine(
        model: &dyn damperlab_core::DamperModel,
        steps: usize,
        mut step: impl FnMut(&mut Held<'_>, f64, f64, &mut [f64]),
    ) -> Vec<Vec<f64>> {
        let w = 2.0 * std::f64::consts::PI * 1.5;
        let mut y = vec![0.0; model.n_states()];
        model.initial_state(&damperlab_core::ModelInput::default(), &mut y);
        let mut out = Vec::with_capacity(steps);
        let mut t = 0.0;
        for k in 0..steps {
            let tk = k as f64 * 1e-3;
            let mut sys = Held {
                model,
                x: 0.04 * (w * tk).sin(),
                v: 0.04 * w * (w * tk).cos(),
            };
            let t1 = t + 1e-3;
            step(&mut sys, t, t1, &mut y);
            out.push(y.clone());
            t = t1;
        }
        out
    }

    /// The twin tube on Radau5 with the integrator carried across 400 steps of
    /// 1 ms (through two velocity reversals and the valve openings): its forces
    /// match those of a reference integrated afresh in every step to rtol =
    /// 1e-10 to within 0.05 N of about 1 kN.
    #[test]
    fn radau_matches_a_tight_reference_over_many_steps() {
        let model = crate::sheet::build_from_text(TWIN_TUBE).unwrap().model;
        let m = model.as_ref();
        let mut st = Stepper::new(m).unwrap();
        assert_eq!(st.name(), "radau5");
        let mut steps = 0;
        let carried = run_sine(m, 400, |sys, t0, t1, y| {
            st.advance(sys, t0, t1, y).unwrap();
            let stats = st.last_stats.unwrap();
            assert_eq!(st.last_steps, stats.accepted + stats.rejected);
            steps += stats.accepted;
        });
        assert!(steps >= 400);
        let reference = run_sine(m, 400, |sys, t0, t1, y| {
            let mut solver = damperlab_core::integrators::Radau5::new(SolverSettings {
                rtol: 1e-10,
                atol: 1e-12,
                h_max: t1 - t0,
                ..SolverSettings::default()
            })
            .unwrap();
            let mut end = y.to_vec();
            use damperlab_core::integrators::Solver;
            solver
                .solve(sys, y, &[t0, t1], &mut |i, v| {
                    if i == 1 {
                        end.copy_from_slice(v)
                    }
                })
                .unwrap();
            y.copy_from_slice(&end);
        });
        let w = 2.0 * std::f64::consts::PI * 1.5;
        let (mut max_df, mut max_f) = (0.0_f64, 0.0_f64);
        let mut outputs = vec![0.0; m.outputs().len()];
        for k in 0..400 {
            let t1 = (k + 1) as f64 * 1e-3;
            let tk = k as f64 * 1e-3;
            let input = damperlab_core::ModelInput {
                t: t1,
                x: 0.04 * (w * tk).sin(),
                v: 0.04 * w * (w * tk).cos(),
                ..Default::default()
            };
            let f = m.force(&input, &carried[k], &mut outputs);
            let f_ref = m.force(&input, &reference[k], &mut outputs);
            max_df = max_df.max((f - f_ref).abs());
            max_f = max_f.max(f_ref.abs());
        }
        eprintln!("max |F - F_ref| = {max_df:.2e} N of max |F| = {max_f:.0} N");
        assert!(max_f > 300.0, "the stroke must load the damper: {max_f} N");
        assert!(max_df < 0.05, "max |F - F_ref| = {max_df} N");
    }

    /// After `reset` the stepper repeats, bit for bit, what a new one does.
    #[test]
    fn radau_reset_repeats_a_new_stepper() {
        let model = crate::sheet::build_from_text(TWIN_TUBE).unwrap().model;
        let m = model.as_ref();
        let mut st = Stepper::new(m).unwrap();
        let first = run_sine(m, 120, |sys, t0, t1, y| st.advance(sys, t0, t1, y).unwrap());
        st.reset();
        assert_eq!((st.last_steps, st.last_stats), (0, None));
        let again = run_sine(m, 120, |sys, t0, t1, y| st.advance(sys, t0, t1, y).unwrap());
        let mut fresh_stepper = Stepper::new(m).unwrap();
        let fresh = run_sine(m, 120, |sys, t0, t1, y| {
            fresh_stepper.advance(sys, t0, t1, y).unwrap()
        });
        assert_eq!(first, again);
        assert_eq!(first, fresh);
    }

    /// The steps are limited to the communication step, which may change from
    /// one call to the next; the carried step follows it.
    #[test]
    fn radau_steps_are_limited_to_the_communication_step() {
        let model = crate::sheet::build_from_text(TWIN_TUBE).unwrap().model;
        let m = model.as_ref();
        let mut st = Stepper::new(m).unwrap();
        let mut y = vec![0.0; m.n_states()];
        m.initial_state(&damperlab_core::ModelInput::default(), &mut y);
        let mut sys = Held {
            model: m,
            x: 0.0,
            v: 0.05,
        };
        let limits = |st: &Stepper| match &st.method {
            Method::Radau { integ, .. } => (integ.settings().h_max, integ.next_step().unwrap()),
            _ => unreachable!(),
        };
        let mut t = 0.0;
        // At constant velocity the pressures settle and the step grows to H.
        for _ in 0..20 {
            st.advance(&mut sys, t, t + 0.1, &mut y).unwrap();
            t += 0.1;
        }
        let (h_max, next) = limits(&st);
        assert!((h_max - 0.1).abs() < 1e-12, "h_max {h_max}");
        assert!(next <= h_max && next > 0.05, "next step {next}");
        assert_eq!(st.last_stats.unwrap().accepted, 1);
        for _ in 0..5 {
            st.advance(&mut sys, t, t + 1e-4, &mut y).unwrap();
            t += 1e-4;
            let (h_max, next) = limits(&st);
            assert!(
                (h_max - 1e-4).abs() < 1e-15 && next <= h_max,
                "{h_max} {next}"
            );
        }
        assert!(y.iter().all(|v| v.is_finite()));
    }
}
