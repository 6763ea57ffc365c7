//! The co-simulation slave behind both FMI versions: the model, its state, the
//! inputs of the current communication point, the FMI state machine and the step.
//!
//! Variables (value references, shared with `python/damperlab/fmu.py`):
//!
//! | vr | name | causality | unit |
//! |----|------|-----------|------|
//! | 0 | `time` | independent (FMI 3.0 only) | s |
//! | 1 | `force` | output | N |
//! | 2 | `displacement` | input | m |
//! | 3 | `velocity` | input | m/s |
//! | 4 | control channel 0 (`current` for valve-current models) | input (models that read a control) | its unit |
//! | 5 | `force_scale` | tunable parameter, default 1 | - |
//! | 6 | `oil_temperature` | fixed parameter (twin-tube, monotube), default the sheet's; the model is rebuilt for it when it is set | K |
//! | 10 + k - 1 | control channel `k >= 1` (e.g. a bypass valve command) | input | its unit |
//! | 100 + i | the model's i-th named output | output | its unit |
//!
//! Across a communication step `[t_k, t_k + H]` the inputs are the straight lines
//! `w(t) = w_k + w'_k (t - t_k)` through the values set at `t_k` with the input
//! derivatives `w'_k` (0 unless the importer set them, FMI 2.0 only), so the
//! inputs at the step end are `w_k + w'_k H`. Outputs are computed on demand from
//! the state and the current inputs (direct feedthrough):
//! `force = force_scale * F(x, v, u(t - T0), y)`. A model that reads control
//! channels at dead times ([`DamperModel::control_taps`]) gets them from a
//! command history per channel.

use crate::control_history::ControlHistory;
use crate::stepper::Stepper;
use damperlab_core::integrators::OdeSystem;
use damperlab_core::{checked_controls, ControlTap, DamperModel, ModelInput, MAX_CONTROL_TAPS};

pub const VR_TIME: u32 = 0;
pub const VR_FORCE: u32 = 1;
pub const VR_DISPLACEMENT: u32 = 2;
pub const VR_VELOCITY: u32 = 3;
pub const VR_CURRENT: u32 = 4;
pub const VR_FORCE_SCALE: u32 = 5;
/// The oil temperature, K: a fixed parameter of the models whose sheet has one.
pub const VR_OIL_TEMPERATURE: u32 = 6;
pub const VR_OUTPUT0: u32 = 100;
/// Value reference of control channel 1 (channel `k >= 1` is `VR_CONTROL1 + k - 1`).
pub const VR_CONTROL1: u32 = 10;
/// Most control channels of a model.
pub const MAX_CHANNELS: usize = 1 + MAX_CONTROL_TAPS;

/// Smallest step the control history is sized for, s (shorter steps on a model
/// with a dead time may overwrite the oldest command segment, with a warning).
const HISTORY_MIN_STEP: f64 = 1e-5;

/// The FMI states (the co-simulation subset shared by 2.0 and 3.0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Instantiated,
    Initialization,
    Stepping,
    Terminated,
    Error,
}

impl State {
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "Instantiated",
            State::Initialization => "Initialization Mode",
            State::Stepping => "Step Mode (initialized)",
            State::Terminated => "Terminated",
            State::Error => "Error",
        }
    }
}

/// Inputs at the last communication point and their time derivatives.
#[derive(Debug, Clone, Copy, Default)]
struct Inputs {
    x: f64,
    v: f64,
    dx: f64,
    dv: f64,
    /// Control channels and their derivatives.
    u: [f64; MAX_CHANNELS],
    du: [f64; MAX_CHANNELS],
}

/// Starting values, restored by a reset.
#[derive(Debug, Clone, Copy)]
struct Start {
    inputs: Inputs,
    force_scale: f64,
    /// Oil temperature, K (models with one).
    oil_temperature: Option<f64>,
}

/// One co-simulation instance.
pub struct Slave {
    model: Box<dyn DamperModel>,
    pub state: State,
    /// Number of control channels the model reads.
    n_channels: usize,
    controls: Controls,
    n_out: usize,
    t: f64,
    t_start: f64,
    inputs: Inputs,
    force_scale: f64,
    start: Start,
    y: Vec<f64>,
    out: Vec<f64>,
    stepper: Stepper,
    /// Whether the state vector holds the initial state for the current inputs.
    state_ready: bool,
    /// The build sheet, kept when the model has an oil temperature to rebuild it
    /// for, and the temperature the current model was built with, K.
    sheet: Option<String>,
    oil_temperature: Option<f64>,
}

/// How the model reads its control channels: channel 0 at a dead time, and taps.
struct Controls {
    /// Dead time of channel 0 (`u`), s.
    delay: f64,
    taps: Vec<ControlTap>,
    /// Longest dead time read from each channel, s (0: none).
    max_delay: [f64; MAX_CHANNELS],
    /// Command history of each channel (capacity 2 where no dead time is read).
    history: Vec<ControlHistory>,
}

impl Controls {
    fn of(model: &dyn DamperModel) -> Result<(Self, usize), String> {
        let (channels, taps) = checked_controls(model)?;
        let n_channels = channels.len();
        if n_channels > MAX_CHANNELS {
            return Err(format!(
                "the model has {n_channels} control channels, at most {MAX_CHANNELS} are supported"
            ));
        }
        let delay = model.control_delay();
        let mut max_delay = [0.0; MAX_CHANNELS];
        max_delay[0] = delay;
        for tap in &taps {
            max_delay[tap.channel] = max_delay[tap.channel].max(tap.delay);
        }
        let history = max_delay
            .iter()
            .map(|&d| {
                ControlHistory::new(if d > 0.0 {
                    ((d / HISTORY_MIN_STEP).ceil() as usize).min(1_000_000) + 64
                } else {
                    2
                })
            })
            .collect();
        Ok((
            Self {
                delay,
                taps,
                max_delay,
                history,
            },
            n_channels,
        ))
    }

    /// Channel `c` at `t - delay` (`t0`: start of the step, `w` its inputs).
    #[inline]
    fn channel_at(&self, c: usize, delay: f64, t0: f64, w: &Inputs, t: f64) -> f64 {
        if delay == 0.0 {
            w.u[c] + w.du[c] * (t - t0)
        } else {
            self.history[c].at(t - delay, w.u[c])
        }
    }

    fn clear(&mut self) {
        self.history.iter_mut().for_each(ControlHistory::clear);
    }

    /// Records the command segments of the step starting at `t0`.
    fn push(&mut self, t0: f64, w: &Inputs) {
        for (c, h) in self.history.iter_mut().enumerate() {
            let d = self.max_delay[c];
            if d > 0.0 {
                h.push(t0, w.u[c], w.du[c], t0 - d);
            }
        }
    }

    fn overflowed(&mut self) -> bool {
        let mut any = false;
        for h in &mut self.history {
            any |= std::mem::take(&mut h.overflowed);
        }
        any
    }
}

/// The model's equations with the inputs of one communication step.
struct StepSystem<'a> {
    model: &'a dyn DamperModel,
    t0: f64,
    inputs: Inputs,
    controls: &'a Controls,
}

#[inline]
fn input_at(t0: f64, w: &Inputs, controls: &Controls, t: f64) -> ModelInput {
    let s = t - t0;
    let mut taps = [0.0; MAX_CONTROL_TAPS];
    for (v, tap) in taps.iter_mut().zip(&controls.taps) {
        *v = controls.channel_at(tap.channel, tap.delay, t0, w, t);
    }
    ModelInput {
        t,
        x: w.x + w.dx * s,
        v: w.v + w.dv * s,
        u: controls.channel_at(0, controls.delay, t0, w, t),
        taps,
    }
}

impl OdeSystem for StepSystem<'_> {
    fn dim(&self) -> usize {
        self.model.n_states()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let input = input_at(self.t0, &self.inputs, self.controls, t);
        self.model.derivatives(&input, y, dydt);
    }

    fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut [f64]) -> bool {
        let input = input_at(self.t0, &self.inputs, self.controls, t);
        self.model.jacobian(&input, y, jac)
    }
}

impl Slave {
    /// Sets up an instance for the model: every buffer is allocated here.
    pub fn new(model: Box<dyn DamperModel>) -> Result<Self, String> {
        let (controls, n_channels) = Controls::of(model.as_ref())?;
        let stepper = Stepper::new(model.as_ref())?;
        let n = model.n_states();
        let n_out = model.outputs().len();
        let mut inputs = Inputs::default();
        for (u, ch) in inputs.u.iter_mut().zip(model.control_channels()) {
            *u = ch.default;
        }
        let start = Start {
            inputs,
            force_scale: 1.0,
            oil_temperature: None,
        };
        Ok(Self {
            n_channels,
            controls,
            model,
            state: State::Instantiated,
            n_out,
            t: 0.0,
            t_start: 0.0,
            inputs: start.inputs,
            force_scale: start.force_scale,
            start,
            y: vec![0.0; n],
            out: vec![0.0; n_out],
            stepper,
            state_ready: false,
            sheet: None,
            oil_temperature: None,
        })
    }

    /// Keeps the build sheet `text` of a model built at oil temperature
    /// `oil_temperature` (K; `None` for the kinds without one, see
    /// [`crate::sheet::OIL_TEMPERATURE_KINDS`]), so that it can be rebuilt for the
    /// parameter `oil_temperature`.
    pub fn with_sheet(mut self, text: &str, oil_temperature: Option<f64>) -> Self {
        if oil_temperature.is_some() {
            self.sheet = Some(text.to_string());
            self.oil_temperature = oil_temperature;
            self.start.oil_temperature = oil_temperature;
        }
        self
    }

    /// Rebuilds the model from the sheet at oil temperature `t`, K (new work
    /// arrays: only outside the step, in the instantiated and initialization
    /// modes and at a reset). Inputs, parameters, time and state machine stay.
    fn rebuild_at(&mut self, t: f64) -> Result<(), String> {
        if self.oil_temperature == Some(t) {
            return Ok(());
        }
        let sheet = self
            .sheet
            .as_deref()
            .ok_or("this FMU's model has no oil temperature")?;
        let built = crate::sheet::build_with_oil_temperature(sheet, t)
            .map_err(|e| format!("oil_temperature = {t} K: {e}"))?;
        // The model's parts as a new instance makes them.
        let fresh = Slave::new(built.model)?;
        self.model = fresh.model;
        self.controls = fresh.controls;
        self.n_channels = fresh.n_channels;
        self.stepper = fresh.stepper;
        self.n_out = fresh.n_out;
        self.y = fresh.y;
        self.out = fresh.out;
        self.oil_temperature = Some(t);
        self.state_ready = false;
        Ok(())
    }

    /// The model's kind.
    pub fn kind(&self) -> &'static str {
        self.model.kind()
    }

    /// The solver used inside a step.
    pub fn solver_name(&self) -> &'static str {
        self.stepper.name()
    }

    /// Current time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Back to the state after instantiation (start values restored).
    pub fn reset(&mut self) {
        self.state = State::Instantiated;
        self.t = 0.0;
        self.t_start = 0.0;
        self.inputs = self.start.inputs;
        self.force_scale = self.start.force_scale;
        if let Some(t) = self.start.oil_temperature {
            // Built with it once already: the rebuild cannot fail.
            let _ = self.rebuild_at(t);
        }
        self.y.iter_mut().for_each(|v| *v = 0.0);
        self.stepper.reset();
        self.controls.clear();
        self.state_ready = false;
    }

    /// Sets the start time (FMI 2.0 `SetupExperiment`, FMI 3.0 `EnterInitializationMode`).
    pub fn set_start_time(&mut self, t: f64) -> Result<(), String> {
        if !t.is_finite() {
            return Err(format!("start time {t} s must be finite"));
        }
        self.t = t;
        self.t_start = t;
        Ok(())
    }

    /// The control channel a value reference names, if any.
    fn channel(&self, vr: u32) -> Option<usize> {
        let c = match vr {
            VR_CURRENT => 0,
            _ if (VR_CONTROL1..VR_OUTPUT0).contains(&vr) => (vr - VR_CONTROL1) as usize + 1,
            _ => return None,
        };
        (c < self.n_channels).then_some(c)
    }

    /// Whether a value reference names a variable of this FMU.
    fn known(&self, vr: u32) -> bool {
        matches!(
            vr,
            VR_TIME | VR_FORCE | VR_DISPLACEMENT | VR_VELOCITY | VR_FORCE_SCALE
        ) || (vr == VR_OIL_TEMPERATURE && self.oil_temperature.is_some())
            || self.channel(vr).is_some()
            || (vr >= VR_OUTPUT0 && ((vr - VR_OUTPUT0) as usize) < self.n_out)
    }

    fn ensure_initial_state(&mut self) {
        if !self.state_ready {
            let input = input_at(self.t, &self.inputs, &self.controls, self.t);
            self.model.initial_state(&input, &mut self.y);
            self.state_ready = true;
        }
    }

    /// Leaves initialization: the initial state follows from the inputs set so far.
    pub fn initialize(&mut self) {
        self.state_ready = false;
        self.ensure_initial_state();
    }

    /// Reads one variable.
    pub fn get(&mut self, vr: u32) -> Result<f64, String> {
        if let Some(c) = self.channel(vr) {
            return Ok(self.inputs.u[c]);
        }
        match vr {
            VR_TIME => Ok(self.t),
            VR_DISPLACEMENT => Ok(self.inputs.x),
            VR_VELOCITY => Ok(self.inputs.v),
            VR_FORCE_SCALE => Ok(self.force_scale),
            VR_OIL_TEMPERATURE if self.oil_temperature.is_some() => {
                Ok(self.oil_temperature.unwrap_or(f64::NAN))
            }
            VR_FORCE => {
                self.ensure_initial_state();
                Ok(self.force_scale * self.evaluate())
            }
            _ if self.known(vr) => {
                self.ensure_initial_state();
                self.evaluate();
                Ok(self.out[(vr - VR_OUTPUT0) as usize])
            }
            _ => Err(format!(
                "value reference {vr} is not a Real/Float64 variable of this FMU"
            )),
        }
    }

    fn evaluate(&mut self) -> f64 {
        let input = input_at(self.t, &self.inputs, &self.controls, self.t);
        self.model.force(&input, &self.y, &mut self.out)
    }

    /// Writes one variable (inputs and the tunable parameter).
    pub fn set(&mut self, vr: u32, value: f64) -> Result<(), String> {
        if !value.is_finite() {
            return Err(format!(
                "value {value} for value reference {vr} must be finite"
            ));
        }
        if vr == VR_OIL_TEMPERATURE && self.oil_temperature.is_some() {
            if !matches!(self.state, State::Instantiated | State::Initialization) {
                return Err(format!(
                    "oil_temperature (value reference {vr}) is a fixed parameter: set it \
                     before leaving initialization mode"
                ));
            }
            self.rebuild_at(value)?;
            if self.state == State::Instantiated {
                self.start.oil_temperature = Some(value);
            }
            return Ok(());
        }
        let channel = self.channel(vr);
        let slot = match (vr, channel) {
            (_, Some(c)) => &mut self.inputs.u[c],
            (VR_DISPLACEMENT, _) => &mut self.inputs.x,
            (VR_VELOCITY, _) => &mut self.inputs.v,
            (VR_FORCE_SCALE, _) => &mut self.force_scale,
            _ if self.known(vr) => {
                return Err(format!(
                    "value reference {vr} is an output or the time: it cannot be set"
                ))
            }
            _ => {
                return Err(format!(
                    "value reference {vr} is not a variable of this FMU"
                ))
            }
        };
        *slot = value;
        if self.state == State::Instantiated {
            // Start values: restored by a reset.
            self.start.inputs = self.inputs;
            self.start.force_scale = self.force_scale;
        }
        if matches!(self.state, State::Instantiated | State::Initialization) {
            self.state_ready = false;
        }
        Ok(())
    }

    /// Sets the first time derivative of an input, 1/s times its unit.
    pub fn set_input_derivative(&mut self, vr: u32, order: i32, value: f64) -> Result<(), String> {
        if order != 1 {
            return Err(format!(
                "input derivative of order {order} for value reference {vr}: only order 1 is supported"
            ));
        }
        if !value.is_finite() {
            return Err(format!(
                "input derivative {value} for value reference {vr} must be finite"
            ));
        }
        match (vr, self.channel(vr)) {
            (_, Some(c)) => self.inputs.du[c] = value,
            (VR_DISPLACEMENT, _) => self.inputs.dx = value,
            (VR_VELOCITY, _) => self.inputs.dv = value,
            _ => return Err(format!("value reference {vr} is not an input of this FMU")),
        }
        Ok(())
    }

    /// One communication step from `t` (must equal the current time) of length `h`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "communication step size {h} s must be finite and > 0"
            ));
        }
        let tol = 1e-9 * (1.0 + self.t.abs());
        if !t.is_finite() || (t - self.t).abs() > tol {
            return Err(format!(
                "currentCommunicationPoint {t} s is not the FMU's current time {} s",
                self.t
            ));
        }
        self.ensure_initial_state();
        let t0 = self.t;
        let t1 = t0 + h;
        self.controls.push(t0, &self.inputs);
        let mut sys = StepSystem {
            model: self.model.as_ref(),
            t0,
            inputs: self.inputs,
            controls: &self.controls,
        };
        self.stepper.advance(&mut sys, t0, t1, &mut self.y)?;
        let w = &mut self.inputs;
        w.x += w.dx * h;
        w.v += w.dv * h;
        for (u, du) in w.u.iter_mut().zip(&w.du) {
            *u += du * h;
        }
        self.t = t1;
        Ok(())
    }

    /// Whether the command history overflowed (reported once by the caller).
    pub fn history_overflowed(&mut self) -> bool {
        self.controls.overflowed()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sheet::build_from_text;

    const SEMI: &str = "schema = 1\n[damper]\nname = 'a'\nmodel = 'semi_active_linear'\n\
        c_min = 600.0\nc_max = 4500.0\ncurrent_max = 1.6\ndead_time = 0.006\ntime_constant = 0.01\n";

    #[test]
    fn current_step_follows_dead_time_and_lag() {
        let m = build_from_text(SEMI).unwrap().model;
        let mut s = Slave::new(m).unwrap();
        s.set(VR_VELOCITY, 1.0).unwrap();
        s.initialize();
        assert_eq!(s.get(VR_FORCE).unwrap(), 600.0);
        let h = 1e-3;
        for k in 0..50 {
            if k == 10 {
                s.set(VR_CURRENT, 1.6).unwrap();
            }
            s.do_step(k as f64 * h, h).unwrap();
        }
        // Command step at 10 ms; at 50 ms: i_e = 1.6 (1 - exp(-(t - 10 ms - T0) / Tz))
        let ie = 1.6 * (1.0 - (-(0.050_f64 - 0.010 - 0.006) / 0.01).exp());
        let f = 600.0 + 3900.0 * ie / 1.6;
        let got = s.get(VR_FORCE).unwrap();
        assert!((got - f).abs() < 1e-3, "{got} vs {f}");
        assert!((s.get(VR_OUTPUT0).unwrap() - ie).abs() < 1e-6);
    }

    #[test]
    fn oil_temperature_rebuilds_the_model_before_stepping_only() {
        let text = include_str!("../../../examples/dampers/twin_tube_compact_rear.toml");
        let slave = || {
            let built = build_from_text(text).unwrap();
            assert_eq!(built.oil_temperature, Some(313.15));
            Slave::new(built.model)
                .unwrap()
                .with_sheet(text, built.oil_temperature)
        };
        // The force after 20 ms at 0.3 m/s (the valves' flow established).
        let force_at = |s: &mut Slave| {
            s.set(VR_VELOCITY, 0.3).unwrap();
            s.initialize();
            let state = s.state;
            s.state = State::Stepping;
            for k in 0..20 {
                s.do_step(k as f64 * 1e-3, 1e-3).unwrap();
            }
            let f = s.get(VR_FORCE).unwrap();
            s.reset();
            s.state = state;
            f
        };
        let mut warm = slave();
        assert_eq!(warm.get(VR_OIL_TEMPERATURE).unwrap(), 313.15);
        let f_40 = force_at(&mut slave());
        warm.set(VR_OIL_TEMPERATURE, 353.15).unwrap();
        let f_80 = force_at(&mut warm);
        // The same as a sheet written at 80 C.
        let hot = text.replace("temperature = 313.15", "temperature = 353.15");
        let mut other = Slave::new(build_from_text(&hot).unwrap().model).unwrap();
        assert_eq!(force_at(&mut other), f_80);
        // Thinner oil: the valves' laminar parts pass more at the same drop, the
        // force drops (by 1 %: at 0.3 m/s the flow is mostly turbulent).
        assert!(f_80 < 0.995 * f_40, "{f_80} vs {f_40}");
        // Fixed: refused once stepping, with the value kept.
        warm.state = State::Stepping;
        let e = warm.set(VR_OIL_TEMPERATURE, 293.15).unwrap_err();
        assert!(e.contains("fixed parameter"), "{e}");
        assert_eq!(warm.get(VR_OIL_TEMPERATURE).unwrap(), 353.15);
        // A bad value names the key path and leaves the model as it was.
        let mut cold = slave();
        let e = cold.set(VR_OIL_TEMPERATURE, -5.0).unwrap_err();
        assert!(e.contains("damper.oil.temperature"), "{e}");
        assert_eq!(cold.get(VR_OIL_TEMPERATURE).unwrap(), 313.15);
        // A reset goes back to the start value.
        warm.reset();
        assert_eq!(warm.get(VR_OIL_TEMPERATURE).unwrap(), 353.15);
        // Models without an oil temperature do not have the variable.
        let built = build_from_text(SEMI).unwrap();
        assert_eq!(built.oil_temperature, None);
        let mut semi = Slave::new(built.model)
            .unwrap()
            .with_sheet(SEMI, built.oil_temperature);
        assert!(semi.get(VR_OIL_TEMPERATURE).is_err());
    }

    #[test]
    fn refuses_unknown_and_wrong_time() {
        let m = build_from_text(SEMI).unwrap().model;
        let mut s = Slave::new(m).unwrap();
        assert!(s.get(99).is_err());
        assert!(s.set(VR_FORCE, 1.0).is_err());
        assert!(s.set(VR_VELOCITY, f64::NAN).is_err());
        assert!(s.do_step(1.0, 1e-3).is_err());
        assert!(s.do_step(0.0, -1e-3).is_err());
    }

    #[test]
    fn unequal_dead_times_match_the_engine() {
        // Seed 001 damper A pattern: 4 ms soft-to-hard, 2 ms hard-to-soft dead times,
        // read by the model as four control taps of the command history.
        let text = include_str!("../../../examples/dampers/semi_active/cdc_adjustable.toml");
        let m = build_from_text(text).unwrap().model;
        assert_eq!(m.control_taps().len(), 4);
        let mut s = Slave::new(m).unwrap();
        let h = 1e-3;
        let n = 200;
        let t: Vec<f64> = (0..=n).map(|k| k as f64 * h).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|&t| 0.3 * (2.0 * std::f64::consts::PI * 3.0 * t).cos())
            .collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&t| {
                0.3 / (2.0 * std::f64::consts::PI * 3.0)
                    * (2.0 * std::f64::consts::PI * 3.0 * t).sin()
            })
            .collect();
        let u: Vec<f64> = t
            .iter()
            .map(|&t| if (0.05..0.12).contains(&t) { 1.6 } else { 0.3 })
            .collect();
        s.set(VR_DISPLACEMENT, x[0]).unwrap();
        s.set(VR_VELOCITY, v[0]).unwrap();
        s.set(VR_CURRENT, u[0]).unwrap();
        s.initialize();
        // As fmi2ExitInitializationMode: inputs set from now on are step inputs.
        s.state = State::Stepping;
        let mut fmu = vec![s.get(VR_FORCE).unwrap()];
        for k in 0..n {
            s.do_step(t[k], h).unwrap();
            s.set(VR_DISPLACEMENT, x[k + 1]).unwrap();
            s.set(VR_VELOCITY, v[k + 1]).unwrap();
            s.set(VR_CURRENT, u[k + 1]).unwrap();
            fmu.push(s.get(VR_FORCE).unwrap());
        }
        let m = build_from_text(text).unwrap().model;
        // The FMU holds each input over a step with a zero derivative: the same
        // as the engine on a zero-order-hold record sampled finely.
        let fine = 20;
        let tf: Vec<f64> = (0..=n * fine).map(|k| k as f64 * h / fine as f64).collect();
        let hold = |a: &[f64], tq: f64| a[((tq / h + 1e-9).floor() as usize).min(n)];
        let xf: Vec<f64> = tf.iter().map(|&tq| hold(&x, tq)).collect();
        let vf: Vec<f64> = tf.iter().map(|&tq| hold(&v, tq)).collect();
        let uf: Vec<f64> = tf.iter().map(|&tq| hold(&u, tq)).collect();
        let rec = damperlab_core::InputRecord::new(&tf, &xf, &vf, Some(&uf));
        let out = damperlab_core::simulate(
            m.as_ref(),
            &rec,
            &damperlab_core::SolverChoice::Rk4 { h: h / fine as f64 },
            None,
        )
        .unwrap();
        let scale = out.force.iter().fold(0.0_f64, |a, f| a.max(f.abs()));
        let worst = fmu
            .iter()
            .enumerate()
            .map(|(k, f)| (f - out.force[k * fine]).abs())
            .fold(0.0_f64, f64::max);
        assert!(worst < 0.02 * scale, "{worst} of {scale}");
    }
}
