//! The damper-model interface.
//!
//! A model maps the imposed stroke `x(t)`, velocity `v(t)` and an optional control
//! input `u(t)` (valve current) to a force. It may have internal states `y`
//! (chamber pressures, friction bristle deflection, valve lift...) governed by
//! `dy/dt = f(input, y)`; the [`crate::engine`] integrates them with a solver.
//! Besides the force a model may report named internal outputs.

use crate::engine::SolverChoice;

/// Most control taps a model may read besides `u` (see [`DamperModel::control_taps`]).
pub const MAX_CONTROL_TAPS: usize = 8;

/// One control value a model reads: a control channel delayed by a dead time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlTap {
    /// Index into [`DamperModel::control_channels`].
    pub channel: usize,
    /// Dead time, s: the tap reads the channel at `t - delay`.
    pub delay: f64,
}

/// A control input channel of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlChannel {
    /// Name, as in records and FMU variables (e.g. `"current"`).
    pub name: String,
    /// Unit (e.g. `"A"`, `""` for a valve command).
    pub unit: String,
    /// The value when a record or host does not give the channel.
    pub default: f64,
    /// What it is, for docs and FMU descriptions.
    pub description: String,
}

impl ControlChannel {
    /// A channel with these fields.
    pub fn new(name: &str, unit: &str, default: f64, description: &str) -> Self {
        Self {
            name: name.to_string(),
            unit: unit.to_string(),
            default,
            description: description.to_string(),
        }
    }
}

/// The imposed motion and control at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ModelInput {
    /// Time, s.
    pub t: f64,
    /// Displacement, m, positive in extension.
    pub x: f64,
    /// Velocity, m/s, positive in extension.
    pub v: f64,
    /// Control input (valve current, A): channel 0 after
    /// [`DamperModel::control_delay`]; 0 for passive models.
    pub u: f64,
    /// The values of [`DamperModel::control_taps`], in their order (the rest 0).
    pub taps: [f64; MAX_CONTROL_TAPS],
}

/// A damper model built from validated parameters.
///
/// Models are immutable once built (`&self` everywhere): all evolving quantities
/// are in the state vector, so one model can be shared by threads and runs.
pub trait DamperModel: Send + Sync {
    /// The model's kind, as named in build sheets (e.g. `"linear"`).
    fn kind(&self) -> &'static str;

    /// Number of internal states.
    fn n_states(&self) -> usize {
        0
    }

    /// Names of the internal states (length [`DamperModel::n_states`]).
    fn state_names(&self) -> Vec<String> {
        Vec::new()
    }

    /// Names and units of the internal outputs reported besides the force.
    fn outputs(&self) -> Vec<(String, String)> {
        Vec::new()
    }

    /// Whether the model reads the control input `u`.
    fn uses_control(&self) -> bool {
        false
    }

    /// Dead time of the control input, s: the model sees `u(t - delay)` (the
    /// command before the first sample holds the first value).
    fn control_delay(&self) -> f64 {
        0.0
    }

    /// The control channels the model reads: channel 0 is `u`. By default one
    /// channel `current` (A, default 0) when [`DamperModel::uses_control`].
    fn control_channels(&self) -> Vec<ControlChannel> {
        if self.uses_control() {
            vec![ControlChannel::new(
                "current",
                "A",
                0.0,
                "valve current command",
            )]
        } else {
            Vec::new()
        }
    }

    /// Further control values the model reads, each a channel at its own dead
    /// time (at most [`MAX_CONTROL_TAPS`]); they arrive in [`ModelInput::taps`].
    /// A model with several dead times, or several channels, lists them here.
    fn control_taps(&self) -> Vec<ControlTap> {
        Vec::new()
    }

    /// Writes the initial state for the first input sample.
    fn initial_state(&self, _input: &ModelInput, _y: &mut [f64]) {}

    /// Writes `dy/dt` for the given input and state.
    fn derivatives(&self, _input: &ModelInput, _y: &[f64], _dydt: &mut [f64]) {}

    /// Writes the Jacobian `d(dy/dt)/dy` (row-major, `n_states²`) and returns
    /// `true`, or returns `false` (the default) to let an implicit solver build it
    /// by finite differences.
    fn jacobian(&self, _input: &ModelInput, _y: &[f64], _jac: &mut [f64]) -> bool {
        false
    }

    /// Returns the force, N (positive in tension), and writes the internal outputs
    /// (length `outputs().len()`).
    fn force(&self, input: &ModelInput, y: &[f64], outputs: &mut [f64]) -> f64;

    /// The solver a model of this kind runs on by default.
    fn default_solver(&self) -> SolverChoice {
        SolverChoice::Auto
    }
}

/// The Jacobian `d(dy/dt)/dy` of `model` at `input`, `y` by central
/// differences, with the step `1e-6·scale[j]` for state `j` (`scale`: the
/// states' typical magnitudes); row-major into `jac` (`n²`). For checking a
/// model's analytic [`DamperModel::jacobian`].
pub fn central_difference_jacobian(
    model: &dyn DamperModel,
    input: &ModelInput,
    y: &[f64],
    scale: &[f64],
    jac: &mut [f64],
) {
    let n = y.len();
    let (mut yp, mut ym) = (y.to_vec(), y.to_vec());
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    for j in 0..n {
        let h = 1e-6 * scale[j];
        yp[j] = y[j] + h;
        ym[j] = y[j] - h;
        model.derivatives(input, &yp, &mut fp);
        model.derivatives(input, &ym, &mut fm);
        for i in 0..n {
            jac[i * n + j] = (fp[i] - fm[i]) / (2.0 * h);
        }
        yp[j] = y[j];
        ym[j] = y[j];
    }
}

/// The model's control channels and taps, checked once for a run: the control
/// delay and every tap delay finite and `>= 0`, at most [`MAX_CONTROL_TAPS`]
/// taps, each on one of the model's channels. Shared by the engine, the vehicle
/// and the FMU.
pub fn checked_controls(
    model: &dyn DamperModel,
) -> Result<(Vec<ControlChannel>, Vec<ControlTap>), String> {
    let delay = model.control_delay();
    if !(delay.is_finite() && delay >= 0.0) {
        return Err(format!("control delay {delay} s must be finite and >= 0"));
    }
    let channels = model.control_channels();
    let taps = model.control_taps();
    if taps.len() > MAX_CONTROL_TAPS {
        return Err(format!(
            "the {} model reads {} control taps, at most {MAX_CONTROL_TAPS} are supported",
            model.kind(),
            taps.len()
        ));
    }
    for (j, tap) in taps.iter().enumerate() {
        if tap.channel >= channels.len() {
            return Err(format!(
                "control tap {j} reads channel {}, the {} model has {} channels",
                tap.channel,
                model.kind(),
                channels.len()
            ));
        }
        if !(tap.delay.is_finite() && tap.delay >= 0.0) {
            return Err(format!(
                "control tap {j} delay {} s must be finite and >= 0",
                tap.delay
            ));
        }
    }
    Ok((channels, taps))
}
