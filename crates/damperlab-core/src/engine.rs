//! Runs a damper model over a whole input record.
//!
//! [`simulate`] takes the sampled stroke `x`, velocity `v` and optional control
//! `u` at times `t` and returns the force (and the model's internal outputs) at
//! the same times. Stateless models are evaluated sample by sample. For models
//! with states, the engine integrates `dy/dt = f(input(t), y)` with the chosen
//! solver; between samples the input is reconstructed as a cubic Hermite
//! interpolant of `x` whose slopes are the sampled `v` (so `x` and `v` stay
//! consistent), with `v` and `u` interpolated linearly.

use crate::integrators::{
    DormandPrince, OdeSystem, Radau5, Rk4, Solver, SolverError, SolverSettings, SolverStats,
};
use crate::model::{checked_controls, ControlTap, DamperModel, ModelInput, MAX_CONTROL_TAPS};
use crate::table::hermite_basis;
use std::fmt;

/// The sampled input of a simulation.
#[derive(Debug, Clone, Copy)]
pub struct InputRecord<'a> {
    /// Sample times, s, strictly increasing.
    pub t: &'a [f64],
    /// Displacement, m.
    pub x: &'a [f64],
    /// Velocity, m/s.
    pub v: &'a [f64],
    /// Control input (valve current, A), if any: channel 0 of the model's
    /// [`DamperModel::control_channels`].
    pub u: Option<&'a [f64]>,
    /// Further control channels: channel `k >= 1` is `extra_controls[k - 1]`.
    /// A channel the record does not give holds the channel's default.
    pub extra_controls: &'a [&'a [f64]],
}

impl<'a> InputRecord<'a> {
    /// A record of motion and (optionally) channel-0 control.
    pub fn new(t: &'a [f64], x: &'a [f64], v: &'a [f64], u: Option<&'a [f64]>) -> Self {
        Self {
            t,
            x,
            v,
            u,
            extra_controls: &[],
        }
    }
}

/// Which solver integrates a stateful model.
#[derive(Debug, Clone, PartialEq)]
pub enum SolverChoice {
    /// The model's default ([`DamperModel::default_solver`]), else Dormand-Prince.
    Auto,
    /// Fixed-step RK4 with the given step, s.
    Rk4 { h: f64 },
    /// Adaptive Dormand-Prince 5(4).
    DormandPrince(SolverSettings),
    /// Adaptive implicit Radau IIA order 5, for stiff models. Its steps are capped
    /// at eight sample intervals, so the dense output never spans much more than
    /// the input's own resolution.
    Radau5(SolverSettings),
}

/// Largest Radau5 step, in sample intervals of the record.
const RADAU_MAX_SAMPLES_PER_STEP: f64 = 8.0;

impl SolverChoice {
    /// The solver for a run with these sample times. `Auto` must be resolved by
    /// the caller first (it depends on the model); it is refused here.
    pub fn build(&self, sample_times: &[f64]) -> Result<Box<dyn Solver>, SolverError> {
        Ok(match self {
            SolverChoice::Rk4 { h } => Box::new(Rk4::new(*h)?),
            SolverChoice::DormandPrince(settings) => {
                Box::new(DormandPrince::new(settings.clone())?)
            }
            SolverChoice::Radau5(settings) => {
                // Steps may span a few samples (the input is smooth between them) but
                // not many: the dense output must follow the input's own resolution.
                let mut settings = settings.clone();
                let dt_max = sample_times
                    .windows(2)
                    .map(|w| w[1] - w[0])
                    .fold(0.0, f64::max);
                if dt_max > 0.0 {
                    settings.h_max = settings.h_max.min(RADAU_MAX_SAMPLES_PER_STEP * dt_max);
                    settings.h_min = settings.h_min.min(settings.h_max);
                }
                Box::new(Radau5::new(settings)?)
            }
            SolverChoice::Auto => {
                return Err(SolverError::InvalidSettings(
                    "solver 'auto' must be resolved to a solver before the run".to_string(),
                ))
            }
        })
    }
}

/// Result of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOutput {
    /// Force at each sample, N.
    pub force: Vec<f64>,
    /// Internal outputs, one vector per name in [`DamperModel::outputs`].
    pub outputs: Vec<Vec<f64>>,
    /// State after the last sample (to continue a run).
    pub final_state: Vec<f64>,
    /// Solver work (all zero for stateless models).
    pub stats: SolverStats,
    /// The solver used (`"none"` for stateless models).
    pub solver: &'static str,
}

/// Why a simulation could not run.
#[derive(Debug, Clone, PartialEq)]
pub enum EngineError {
    /// The input record is malformed.
    Input(String),
    /// The solver stopped.
    Solver(SolverError),
}

impl fmt::Display for EngineError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EngineError::Input(m) => write!(f, "invalid input record: {m}"),
            EngineError::Solver(e) => write!(f, "solver failed: {e}"),
        }
    }
}

impl std::error::Error for EngineError {}

impl From<SolverError> for EngineError {
    fn from(e: SolverError) -> Self {
        EngineError::Solver(e)
    }
}

fn check_record(rec: &InputRecord<'_>) -> Result<(), EngineError> {
    let n = rec.t.len();
    if rec.x.len() != n || rec.v.len() != n || rec.u.is_some_and(|u| u.len() != n) {
        return Err(EngineError::Input(format!(
            "channels differ in length: time {}, displacement {}, velocity {}{}",
            n,
            rec.x.len(),
            rec.v.len(),
            rec.u
                .map(|u| format!(", control {}", u.len()))
                .unwrap_or_default()
        )));
    }
    for (k, ch) in rec.extra_controls.iter().enumerate() {
        if ch.len() != n {
            return Err(EngineError::Input(format!(
                "control channel {} has {} samples, time has {n}",
                k + 1,
                ch.len()
            )));
        }
        if let Some(i) = ch.iter().position(|v| !v.is_finite()) {
            return Err(EngineError::Input(format!(
                "control channel {}[{i}] = {} is not finite",
                k + 1,
                ch[i]
            )));
        }
    }
    let channels: [(&str, Option<&[f64]>); 4] = [
        ("time", Some(rec.t)),
        ("displacement", Some(rec.x)),
        ("velocity", Some(rec.v)),
        ("control", rec.u),
    ];
    for (name, ch) in channels {
        if let Some(ch) = ch {
            if let Some(i) = ch.iter().position(|v| !v.is_finite()) {
                return Err(EngineError::Input(format!(
                    "{name}[{i}] = {} is not finite",
                    ch[i]
                )));
            }
        }
    }
    for i in 1..n {
        if rec.t[i] <= rec.t[i - 1] {
            return Err(EngineError::Input(format!(
                "time must be strictly increasing: time[{}] = {} s, time[{i}] = {} s",
                i - 1,
                rec.t[i - 1],
                rec.t[i]
            )));
        }
    }
    Ok(())
}

/// Linear interpolation of `y(t)` on the record's times, holding the end values,
/// with a cursor for sequential queries.
#[inline]
fn interp_cursor(tt: &[f64], y: &[f64], t: f64, cursor: &mut usize) -> f64 {
    let n = tt.len();
    if n == 1 || t <= tt[0] {
        return y[0];
    }
    if t >= tt[n - 1] {
        return y[n - 1];
    }
    let mut k = (*cursor).min(n - 2);
    if !(tt[k] <= t && t <= tt[k + 1]) {
        k = tt.partition_point(|&s| s <= t).clamp(1, n - 1) - 1;
    }
    *cursor = k;
    let s = (t - tt[k]) / (tt[k + 1] - tt[k]);
    y[k] + s * (y[k + 1] - y[k])
}

/// What a model reads of the control channels, checked against the model.
#[derive(Debug, Clone)]
struct ControlPlan {
    /// Control dead time of channel 0, s.
    delay: f64,
    /// Default of channel 0 (when the record has no control).
    default_u: f64,
    taps: Vec<ControlTap>,
    /// Default of each tap's channel.
    tap_defaults: Vec<f64>,
    /// Number of the model's control channels.
    n_channels: usize,
}

impl ControlPlan {
    fn of(model: &dyn DamperModel) -> Result<Self, EngineError> {
        let (channels, taps) = checked_controls(model).map_err(EngineError::Input)?;
        Ok(Self {
            delay: model.control_delay(),
            default_u: channels.first().map_or(0.0, |c| c.default),
            tap_defaults: taps.iter().map(|t| channels[t.channel].default).collect(),
            taps,
            n_channels: channels.len(),
        })
    }
}

/// Reads the record at sample instants and between them.
struct Sampler<'r> {
    rec: InputRecord<'r>,
    plan: ControlPlan,
    cursor: usize,
    cursor_u: usize,
    cursor_taps: [usize; MAX_CONTROL_TAPS],
}

impl<'r> Sampler<'r> {
    fn new(rec: InputRecord<'r>, plan: ControlPlan) -> Self {
        Self {
            rec,
            plan,
            cursor: 0,
            cursor_u: 0,
            cursor_taps: [0; MAX_CONTROL_TAPS],
        }
    }

    #[inline]
    fn control(&mut self, t: f64) -> f64 {
        match self.rec.u {
            None => self.plan.default_u,
            Some(u) => interp_cursor(self.rec.t, u, t - self.plan.delay, &mut self.cursor_u),
        }
    }

    /// The control taps at time `t`.
    #[inline]
    fn taps(&mut self, t: f64) -> [f64; MAX_CONTROL_TAPS] {
        let mut out = [0.0; MAX_CONTROL_TAPS];
        for (j, tap) in self.plan.taps.iter().enumerate() {
            let data = if tap.channel == 0 {
                self.rec.u
            } else {
                self.rec.extra_controls.get(tap.channel - 1).copied()
            };
            out[j] = match data {
                None => self.plan.tap_defaults[j],
                Some(u) => interp_cursor(self.rec.t, u, t - tap.delay, &mut self.cursor_taps[j]),
            };
        }
        out
    }

    /// The input at sample `i`.
    #[inline]
    fn sample(&mut self, i: usize) -> ModelInput {
        let t = self.rec.t[i];
        let u = if self.plan.delay == 0.0 {
            self.rec.u.map_or(self.plan.default_u, |u| u[i])
        } else {
            self.control(t)
        };
        ModelInput {
            t,
            x: self.rec.x[i],
            v: self.rec.v[i],
            u,
            taps: self.taps(t),
        }
    }

    /// The input at any time: `x` cubic Hermite with the sampled `v` as slopes,
    /// `v` and `u` linear.
    fn at(&mut self, t: f64) -> ModelInput {
        let tt = self.rec.t;
        let n = tt.len();
        if n == 1 {
            return self.sample(0);
        }
        let mut k = self.cursor.min(n - 2);
        if !(tt[k] <= t && t <= tt[k + 1]) {
            k = tt.partition_point(|&s| s <= t).clamp(1, n - 1) - 1;
        }
        self.cursor = k;
        let (t0, t1) = (tt[k], tt[k + 1]);
        let h = t1 - t0;
        let s = ((t - t0) / h).clamp(0.0, 1.0);
        let (x0, x1, v0, v1) = (
            self.rec.x[k],
            self.rec.x[k + 1],
            self.rec.v[k],
            self.rec.v[k + 1],
        );
        let [h00, h10, h01, h11] = hermite_basis(s);
        let x = h00 * x0 + h10 * h * v0 + h01 * x1 + h11 * h * v1;
        let v = v0 + s * (v1 - v0);
        let u = if self.plan.delay == 0.0 {
            self.rec
                .u
                .map_or(self.plan.default_u, |u| u[k] + s * (u[k + 1] - u[k]))
        } else {
            self.control(t)
        };
        ModelInput {
            t,
            x,
            v,
            u,
            taps: self.taps(t),
        }
    }
}

/// The model's state equations with the input interpolated between samples.
struct Driven<'m, 'r> {
    model: &'m dyn DamperModel,
    sampler: Sampler<'r>,
}

impl OdeSystem for Driven<'_, '_> {
    fn dim(&self) -> usize {
        self.model.n_states()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let input = self.sampler.at(t);
        self.model.derivatives(&input, y, dydt);
    }

    fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut [f64]) -> bool {
        let input = self.sampler.at(t);
        self.model.jacobian(&input, y, jac)
    }
}

/// Runs `model` over the whole record. `initial_state` continues an earlier run;
/// by default the model's [`DamperModel::initial_state`] for the first sample is used.
pub fn simulate(
    model: &dyn DamperModel,
    rec: &InputRecord<'_>,
    solver: &SolverChoice,
    initial_state: Option<&[f64]>,
) -> Result<SimulationOutput, EngineError> {
    simulate_range(model, rec, 0, rec.t.len(), solver, initial_state)
}

/// Runs `model` over samples `start..stop` of the record, which stays readable
/// before `start` (a model with a control dead time reads the command's history).
/// The outputs have `stop - start` samples.
pub fn simulate_range(
    model: &dyn DamperModel,
    rec: &InputRecord<'_>,
    start: usize,
    stop: usize,
    solver: &SolverChoice,
    initial_state: Option<&[f64]>,
) -> Result<SimulationOutput, EngineError> {
    check_record(rec)?;
    if start > stop || stop > rec.t.len() {
        return Err(EngineError::Input(format!(
            "sample range {start}..{stop} is outside the record's {} samples",
            rec.t.len()
        )));
    }
    let plan = ControlPlan::of(model)?;
    if rec.extra_controls.len() > plan.n_channels.saturating_sub(1) {
        return Err(EngineError::Input(format!(
            "the record gives {} further control channels, the {} model reads {}",
            rec.extra_controls.len(),
            model.kind(),
            plan.n_channels.saturating_sub(1)
        )));
    }
    let n = stop - start;
    let n_out = model.outputs().len();
    let n_states = model.n_states();
    let mut force = vec![0.0; n];
    let mut outputs = vec![vec![0.0; n]; n_out];
    let mut buf = vec![0.0; n_out];
    let mut y = vec![0.0; n_states];
    let mut sampler = Sampler::new(*rec, plan.clone());
    if let Some(y0) = initial_state {
        if y0.len() != n_states {
            return Err(EngineError::Input(format!(
                "initial state has {} values, the {} model has {n_states} states",
                y0.len(),
                model.kind()
            )));
        }
        if let Some(i) = y0.iter().position(|v| !v.is_finite()) {
            return Err(EngineError::Input(format!(
                "initial state [{i}] = {} is not finite",
                y0[i]
            )));
        }
        y.copy_from_slice(y0);
    } else if n > 0 {
        model.initial_state(&sampler.sample(start), &mut y);
    }
    if n == 0 {
        return Ok(SimulationOutput {
            force,
            outputs,
            final_state: y,
            stats: SolverStats::default(),
            solver: "none",
        });
    }

    if n_states == 0 {
        for i in 0..n {
            force[i] = model.force(&sampler.sample(start + i), &[], &mut buf);
            for (o, &b) in outputs.iter_mut().zip(&buf) {
                o[i] = b;
            }
        }
        return Ok(SimulationOutput {
            force,
            outputs,
            final_state: y,
            stats: SolverStats::default(),
            solver: "none",
        });
    }

    let choice = match solver {
        SolverChoice::Auto => match model.default_solver() {
            SolverChoice::Auto => SolverChoice::DormandPrince(SolverSettings::default()),
            other => other,
        },
        other => other.clone(),
    };
    let mut solver_box = choice.build(&rec.t[start..stop])?;
    let mut sys = Driven {
        model,
        sampler: Sampler::new(*rec, plan),
    };
    let mut final_state = y.clone();
    let mut observe = |i: usize, yi: &[f64]| {
        force[i] = model.force(&sampler.sample(start + i), yi, &mut buf);
        for (o, &b) in outputs.iter_mut().zip(&buf) {
            o[i] = b;
        }
        if i == n - 1 {
            final_state.copy_from_slice(yi);
        }
    };
    let stats = solver_box.solve(&mut sys, &y, &rec.t[start..stop], &mut observe)?;
    if let Some(i) = final_state.iter().position(|v| !v.is_finite()) {
        return Err(EngineError::Solver(SolverError::NonFinite {
            t: rec.t[stop - 1],
            component: i,
        }));
    }
    let name = solver_box.name();
    Ok(SimulationOutput {
        force,
        outputs,
        final_state,
        stats,
        solver: name,
    })
}
