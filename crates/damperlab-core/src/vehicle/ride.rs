//! Time integration of a vehicle on a road, with every damper model in the loop.
//!
//! The state vector is
//!
//! ```text
//! y = [ z (n DOFs) | z' (n) | damper states (sum of n_states) | W_in, W_damper, W_link, W_tyre ]
//! ```
//!
//! and its derivative comes from `M z'' = -sum_links a (k delta + c delta')
//! - sum_dampers a r (F - F0) + sum_tyres e_w F_t`, each damper model's
//! `dy/dt`, and the four work integrals (quadratures, J):
//!
//! - `W_in`: work of the road on the tyres, `int sum F_t q' dt` (the road pushes
//!   the tyre's contact point with force `F_t` at velocity `q'`);
//! - `W_damper`: work absorbed by the dampers, `int sum (F - F0) v dt`;
//! - `W_link`: dissipated in link dashpots, `int sum c delta'^2 dt`;
//! - `W_tyre`: dissipated in tyre damping, `int sum c_t (q' - z_w')^2 dt`.
//!
//! The stored energy is `E = 1/2 z'^T M z' + 1/2 sum k delta^2 + 1/2 sum k_t
//! (z_w - q)^2`, and the balance `W_in = W_damper + W_link + W_tyre + E(t) -
//! E(0)` holds up to the integration error ([`RideOutput::energy_residual`]).
//! `W_damper` includes any energy a damper model stores internally (gas
//! spring, series stiffness), as it is the work done on the damper.
//!
//! `F0` is each damper model's force at rest (`x = 0`, `v = 0`, its initial
//! state), reported as [`RideOutput::damper_static_force`]: the coordinates are
//! deviations from the static equilibrium, so a force at rest (a gas spring's
//! preload) is part of the static load, not of the motion.
//!
//! The road input comes from an [`Excitation`]: [`RoadInput`] drives each tyre
//! with its track of a [`Profile`] at distance `x0 + V t - offset` (so the rear
//! axle sees the front's road `wheelbase / V` later), with `q' = V dz/dx`;
//! [`HarmonicInput`] is a sinusoid (for frequency-response checks).

use super::network::{DamperKind, Vehicle};
use super::road::Profile;
use crate::engine::{EngineError, SolverChoice};
use crate::integrators::{OdeSystem, SolverError, SolverStats};
use crate::model::{DamperModel, ModelInput, MAX_CONTROL_TAPS};

/// Default RK4 step of [`SolverChoice::Auto`], s. On the 8-DOF truck with
/// four quadrant-model dampers on a class B road at 80 km/h, the RMS seat and
/// body accelerations with this step are within 5e-5 of those with a step
/// eight times smaller; a damper model with fast internal states (time
/// constant below about 1 ms) needs a smaller step.
pub const DEFAULT_STEP: f64 = 2e-3;

/// Road heights `q` (m) and rates `q'` (m/s) under each tyre at time `t`.
pub trait Excitation {
    /// Number of inputs (one per tyre).
    fn n_inputs(&self) -> usize;
    /// Writes `q` and `q'` (each of length [`Excitation::n_inputs`]).
    fn eval(&self, t: f64, q: &mut [f64], qdot: &mut [f64]);
}

/// A road profile under a vehicle at constant speed.
#[derive(Debug, Clone)]
pub struct RoadInput<'p> {
    profile: &'p Profile,
    /// Speed, m/s.
    pub speed: f64,
    /// Position of the front axle on the profile at t = 0, m.
    pub x0: f64,
    /// Distance travelled over which the road fades in, m (0: none).
    pub fade_in: f64,
    offsets: Vec<f64>,
    tracks: Vec<usize>,
}

impl<'p> RoadInput<'p> {
    /// The vehicle's tyres on `profile` at `speed` (m/s, >= 0), with the front
    /// axle at `x_first + wheelbase` at t = 0 so every wheel starts on the profile.
    pub fn new(
        profile: &'p Profile,
        vehicle: &Vehicle,
        speed: f64,
    ) -> Result<Self, crate::ParamError> {
        crate::param::non_negative("speed", speed, "m/s")?;
        Ok(Self {
            profile,
            speed,
            x0: profile.x()[0] + vehicle.wheelbase(),
            fade_in: 0.0,
            offsets: vehicle.tyres().iter().map(|t| t.offset).collect(),
            tracks: vehicle.tyres().iter().map(|t| t.track).collect(),
        })
    }

    /// Sets the front axle's position at t = 0, m.
    pub fn starting_at(mut self, x0: f64) -> Self {
        self.x0 = x0;
        self
    }

    /// Fades the road in over the first `length` m travelled (m, >= 0): every
    /// height is multiplied by `(1 - cos(pi s / length)) / 2` at distance
    /// travelled `s = V t`, which starts the vehicle at rest on a flat road
    /// without a step (the rear wheels then see a different weight than the
    /// front ones did at the same point, during the fade only).
    pub fn with_fade_in(mut self, length: f64) -> Result<Self, crate::ParamError> {
        self.fade_in = crate::param::non_negative("fade_in", length, "m")?;
        Ok(self)
    }

    /// Time the front axle takes to reach the end of the profile, s (infinite at rest).
    pub fn duration(&self) -> f64 {
        let end = *self.profile.x().last().unwrap_or(&0.0);
        if self.speed > 0.0 {
            ((end - self.x0) / self.speed).max(0.0)
        } else {
            f64::INFINITY
        }
    }
}

impl Excitation for RoadInput<'_> {
    fn n_inputs(&self) -> usize {
        self.offsets.len()
    }

    fn eval(&self, t: f64, q: &mut [f64], qdot: &mut [f64]) {
        let travelled = self.speed * t;
        let s = self.x0 + travelled;
        // Fade-in weight and its rate.
        let (w, wdot) = if self.fade_in > 0.0 && travelled < self.fade_in {
            if travelled <= 0.0 {
                (0.0, 0.0)
            } else {
                let a = std::f64::consts::PI / self.fade_in;
                let (sn, cs) = (a * travelled).sin_cos();
                (0.5 * (1.0 - cs), 0.5 * a * sn * self.speed)
            }
        } else {
            (1.0, 0.0)
        };
        for i in 0..self.offsets.len() {
            let (z, dz) = self
                .profile
                .height_slope(self.tracks[i], s - self.offsets[i]);
            q[i] = w * z;
            qdot[i] = w * self.speed * dz + wdot * z;
        }
    }
}

/// `q_i(t) = A_i sin(2 pi f (t - d_i))` under tyre `i`.
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicInput {
    /// Amplitude under each tyre, m.
    pub amplitude: Vec<f64>,
    /// Frequency, Hz.
    pub frequency: f64,
    /// Delay of each tyre, s.
    pub delay: Vec<f64>,
}

impl Excitation for HarmonicInput {
    fn n_inputs(&self) -> usize {
        self.amplitude.len()
    }

    fn eval(&self, t: f64, q: &mut [f64], qdot: &mut [f64]) {
        let w = std::f64::consts::TAU * self.frequency;
        for i in 0..self.amplitude.len() {
            let ph = w * (t - self.delay.get(i).copied().unwrap_or(0.0));
            q[i] = self.amplitude[i] * ph.sin();
            qdot[i] = self.amplitude[i] * w * ph.cos();
        }
    }
}

/// Cumulative work and stored energy at each output time, J.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EnergyTrace {
    /// Work of the road on the tyres.
    pub input: Vec<f64>,
    /// Work absorbed by the dampers.
    pub damper: Vec<f64>,
    /// Dissipated in link dashpots.
    pub link: Vec<f64>,
    /// Dissipated in tyre damping.
    pub tyre: Vec<f64>,
    /// Kinetic plus elastic energy.
    pub stored: Vec<f64>,
}

/// Result of [`simulate`]. Per-element traces are indexed `[element][sample]`.
#[derive(Debug, Clone, PartialEq)]
pub struct RideOutput {
    /// Output times, s.
    pub t: Vec<f64>,
    /// DOF displacements (m or rad).
    pub displacement: Vec<Vec<f64>>,
    /// DOF velocities.
    pub velocity: Vec<Vec<f64>>,
    /// DOF accelerations (m/s^2 or rad/s^2).
    pub acceleration: Vec<Vec<f64>>,
    /// Damper stroke (m, extension positive), at the damper (motion ratio applied).
    pub damper_x: Vec<Vec<f64>>,
    /// Damper velocity, m/s.
    pub damper_v: Vec<Vec<f64>>,
    /// Damper force minus its force at rest, N (tension positive).
    pub damper_force: Vec<Vec<f64>>,
    /// Each damper's force at rest, N (subtracted; 0 for linear dampers).
    pub damper_static_force: Vec<f64>,
    /// Road height under each tyre, m.
    pub tyre_q: Vec<Vec<f64>>,
    /// Dynamic tyre force on the wheel, N (upwards positive; the static load is not included).
    pub tyre_force: Vec<Vec<f64>>,
    /// Energy bookkeeping.
    pub energy: EnergyTrace,
    /// State after the last output (vehicle, damper states, work integrals).
    pub final_state: Vec<f64>,
    /// Solver work.
    pub stats: SolverStats,
    /// Solver used.
    pub solver: &'static str,
}

impl RideOutput {
    /// `(W_in - W_dissipated - (E_end - E_0)) / max(W_in, W_dissipated)` at the last
    /// output (0 when nothing happened).
    pub fn energy_residual(&self) -> f64 {
        let e = &self.energy;
        let Some(last) = e.input.len().checked_sub(1) else {
            return 0.0;
        };
        let diss = e.damper[last] + e.link[last] + e.tyre[last];
        let resid = e.input[last] - diss - (e.stored[last] - e.stored[0]);
        let scale = e.input[last].abs().max(diss.abs());
        if scale > 0.0 {
            resid / scale
        } else {
            0.0
        }
    }
}

/// A lever as its non-zero entries.
type Sparse = Vec<(usize, f64)>;

fn sparse(a: &[f64]) -> Sparse {
    a.iter()
        .enumerate()
        .filter(|(_, &v)| v != 0.0)
        .map(|(i, &v)| (i, v))
        .collect()
}

#[inline]
fn dot(a: &Sparse, z: &[f64]) -> f64 {
    a.iter().map(|&(i, v)| v * z[i]).sum()
}

struct PlantDamper<'v> {
    lever: Sparse,
    /// `None`: linear with coefficient `c`.
    model: Option<&'v dyn DamperModel>,
    c: f64,
    ratio: f64,
    control: Option<&'v super::network::Control>,
    delay: f64,
    /// The model's control taps: `(delay, signal, default)`, the signal of the
    /// tap's channel (channel 0: `control`) or `None` when the vehicle does not
    /// give the channel (it then holds its default).
    taps: Vec<(f64, Option<&'v super::network::Control>, f64)>,
    f0: f64,
    offset: usize,
    n_states: usize,
    /// Stiffness and dashpot of links that share this damper's lever (merged
    /// so the lever's products are computed once).
    k_par: f64,
    c_par: f64,
}

/// The vehicle's equations, read-only; scratch buffers are passed in.
impl PlantDamper<'_> {
    /// The model input at time `t`, stroke `x`, velocity `v`.
    #[inline]
    fn input(&self, t: f64, x: f64, v: f64) -> ModelInput {
        let mut taps = [0.0; MAX_CONTROL_TAPS];
        for (slot, &(dt, signal, default)) in taps.iter_mut().zip(&self.taps) {
            *slot = signal.map_or(default, |c| c.at(t - dt));
        }
        ModelInput {
            t,
            x,
            v,
            u: self.control.map_or(0.0, |c| c.at(t - self.delay)),
            taps,
        }
    }
}

struct Plant<'v> {
    n: usize,
    inv_mass: Vec<f64>,
    links: Vec<(Sparse, f64, f64)>,
    dampers: Vec<PlantDamper<'v>>,
    tyres: Vec<(usize, f64, f64)>,
    /// Index of the first work integral.
    work: usize,
    dim: usize,
    n_out_max: usize,
}

/// Per-evaluation values, kept for the observer.
struct Scratch {
    q: Vec<f64>,
    qdot: Vec<f64>,
    gen: Vec<f64>,
    dx: Vec<f64>,
    dv: Vec<f64>,
    df: Vec<f64>,
    ft: Vec<f64>,
    outs: Vec<f64>,
}

impl<'v> Plant<'v> {
    fn new(vehicle: &'v Vehicle, t0: f64) -> Self {
        let n = vehicle.n_dof();
        let mut offset = 2 * n;
        let mut n_out_max = 0;
        let dampers = vehicle
            .dampers()
            .iter()
            .map(|d| {
                let lever = sparse(&d.lever);
                match &d.kind {
                    DamperKind::Linear { c } => PlantDamper {
                        lever,
                        model: None,
                        c: *c,
                        ratio: 1.0,
                        control: None,
                        delay: 0.0,
                        taps: Vec::new(),
                        f0: 0.0,
                        offset,
                        n_states: 0,
                        k_par: 0.0,
                        c_par: 0.0,
                    },
                    DamperKind::Model {
                        model,
                        ratio,
                        control,
                        extra_controls,
                    } => {
                        let m: &dyn DamperModel = model.as_ref();
                        let ns = m.n_states();
                        let delay = m.control_delay().max(0.0);
                        let channels = m.control_channels();
                        let taps = m
                            .control_taps()
                            .iter()
                            .map(|tap| {
                                let default = channels.get(tap.channel).map_or(0.0, |c| c.default);
                                let signal = match tap.channel {
                                    0 => Some(control),
                                    k => extra_controls.get(k - 1),
                                };
                                (tap.delay.max(0.0), signal, default)
                            })
                            .collect();
                        let mut pd = PlantDamper {
                            lever,
                            model: Some(m),
                            c: 0.0,
                            ratio: *ratio,
                            control: Some(control),
                            delay,
                            taps,
                            f0: 0.0,
                            offset,
                            n_states: ns,
                            k_par: 0.0,
                            c_par: 0.0,
                        };
                        let input = pd.input(t0, 0.0, 0.0);
                        let mut y0 = vec![0.0; ns];
                        m.initial_state(&input, &mut y0);
                        let mut outs = vec![0.0; m.outputs().len()];
                        n_out_max = n_out_max.max(outs.len());
                        let f0 = m.force(&input, &y0, &mut outs);
                        pd.f0 = if f0.is_finite() { f0 } else { 0.0 };
                        offset += ns;
                        pd
                    }
                }
            })
            .collect::<Vec<_>>();
        let mut dampers = dampers;
        let mut links = Vec::new();
        for l in vehicle.links() {
            let lever = sparse(&l.lever);
            match dampers.iter_mut().find(|d| d.lever == lever) {
                Some(d) => {
                    d.k_par += l.k;
                    d.c_par += l.c;
                }
                None => links.push((lever, l.k, l.c)),
            }
        }
        Self {
            n,
            inv_mass: vehicle.dofs().iter().map(|d| 1.0 / d.inertia).collect(),
            links,
            dampers,
            tyres: vehicle.tyres().iter().map(|t| (t.dof, t.k, t.c)).collect(),
            work: offset,
            dim: offset + 4,
            n_out_max,
        }
    }

    fn scratch(&self) -> Scratch {
        let nd = self.dampers.len();
        let nt = self.tyres.len();
        Scratch {
            q: vec![0.0; nt],
            qdot: vec![0.0; nt],
            gen: vec![0.0; self.n],
            dx: vec![0.0; nd],
            dv: vec![0.0; nd],
            df: vec![0.0; nd],
            ft: vec![0.0; nt],
            outs: vec![0.0; self.n_out_max],
        }
    }

    fn initial_state(&self, t0: f64) -> Vec<f64> {
        let mut y = vec![0.0; self.dim];
        for d in &self.dampers {
            if let Some(m) = d.model {
                let input = d.input(t0, 0.0, 0.0);
                m.initial_state(&input, &mut y[d.offset..d.offset + d.n_states]);
            }
        }
        y
    }

    fn stored_energy(&self, y: &[f64], s: &Scratch) -> f64 {
        let n = self.n;
        let (z, zd) = (&y[..n], &y[n..2 * n]);
        let mut e: f64 = zd
            .iter()
            .zip(&self.inv_mass)
            .map(|(v, im)| 0.5 * v * v / im)
            .sum();
        for (a, k, _) in &self.links {
            let d = dot(a, z);
            e += 0.5 * k * d * d;
        }
        for d in &self.dampers {
            if d.k_par != 0.0 {
                let x = dot(&d.lever, z);
                e += 0.5 * d.k_par * x * x;
            }
        }
        for (j, &(w, k, _)) in self.tyres.iter().enumerate() {
            let d = z[w] - s.q[j];
            e += 0.5 * k * d * d;
        }
        e
    }

    fn eval(&self, ex: &dyn Excitation, s: &mut Scratch, t: f64, y: &[f64], dydt: &mut [f64]) {
        let n = self.n;
        let (z, zd) = (&y[..n], &y[n..2 * n]);
        ex.eval(t, &mut s.q, &mut s.qdot);
        s.gen.iter_mut().for_each(|g| *g = 0.0);
        let mut p_link = 0.0;
        let mut p_damper = 0.0;
        for (a, k, c) in &self.links {
            let d = dot(a, z);
            let dd = dot(a, zd);
            let f = k * d + c * dd;
            for &(i, v) in a {
                s.gen[i] -= v * f;
            }
            p_link += c * dd * dd;
        }
        for (j, d) in self.dampers.iter().enumerate() {
            let delta = dot(&d.lever, z);
            let ddelta = dot(&d.lever, zd);
            let (x, v) = (d.ratio * delta, d.ratio * ddelta);
            let f = match d.model {
                None => d.c * v,
                Some(m) => {
                    let input = d.input(t, x, v);
                    let ys = &y[d.offset..d.offset + d.n_states];
                    if d.n_states > 0 {
                        m.derivatives(&input, ys, &mut dydt[d.offset..d.offset + d.n_states]);
                    }
                    m.force(&input, ys, &mut s.outs) - d.f0
                }
            };
            let total = d.ratio * f + d.k_par * delta + d.c_par * ddelta;
            for &(i, a) in &d.lever {
                s.gen[i] -= a * total;
            }
            p_link += d.c_par * ddelta * ddelta;
            s.dx[j] = x;
            s.dv[j] = v;
            s.df[j] = f;
            p_damper += f * v;
        }
        let (mut p_in, mut p_tyre) = (0.0, 0.0);
        for (j, &(w, k, c)) in self.tyres.iter().enumerate() {
            let rel_v = s.qdot[j] - zd[w];
            let f = k * (s.q[j] - z[w]) + c * rel_v;
            s.gen[w] += f;
            s.ft[j] = f;
            p_in += f * s.qdot[j];
            p_tyre += c * rel_v * rel_v;
        }
        for i in 0..n {
            dydt[i] = zd[i];
            dydt[n + i] = s.gen[i] * self.inv_mass[i];
        }
        dydt[self.work] = p_in;
        dydt[self.work + 1] = p_damper;
        dydt[self.work + 2] = p_link;
        dydt[self.work + 3] = p_tyre;
    }
}

struct System<'a, 'v> {
    plant: &'a Plant<'v>,
    ex: &'a dyn Excitation,
    scratch: Scratch,
}

impl OdeSystem for System<'_, '_> {
    fn dim(&self) -> usize {
        self.plant.dim
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self.plant.eval(self.ex, &mut self.scratch, t, y, dydt);
    }
}

/// Integrates the vehicle from rest at static equilibrium at `t[0]` and reports
/// every output time `t` (finite, strictly increasing). [`SolverChoice::Auto`] is
/// fixed-step RK4 with [`DEFAULT_STEP`] (a road input is only piecewise smooth,
/// which suits a fixed step better than an adaptive one).
pub fn simulate(
    vehicle: &Vehicle,
    excitation: &dyn Excitation,
    t: &[f64],
    solver: &SolverChoice,
) -> Result<RideOutput, EngineError> {
    simulate_from(vehicle, excitation, t, solver, None)
}

/// As [`simulate`], continuing from `initial_state` (a [`RideOutput::final_state`])
/// when given.
pub fn simulate_from(
    vehicle: &Vehicle,
    excitation: &dyn Excitation,
    t: &[f64],
    solver: &SolverChoice,
    initial_state: Option<&[f64]>,
) -> Result<RideOutput, EngineError> {
    if excitation.n_inputs() != vehicle.tyres().len() {
        return Err(EngineError::Input(format!(
            "the excitation has {} inputs, the vehicle {} tyres",
            excitation.n_inputs(),
            vehicle.tyres().len()
        )));
    }
    if t.is_empty() {
        return Err(EngineError::Input("no output times".to_string()));
    }
    if let Some(i) = t.iter().position(|v| !v.is_finite()) {
        return Err(EngineError::Input(format!(
            "time[{i}] = {} is not finite",
            t[i]
        )));
    }
    if let Some(i) = (1..t.len()).find(|&i| t[i] <= t[i - 1]) {
        return Err(EngineError::Input(format!(
            "time must be strictly increasing: time[{}] = {} s, time[{i}] = {} s",
            i - 1,
            t[i - 1],
            t[i]
        )));
    }
    let plant = Plant::new(vehicle, t[0]);
    let y0 = match initial_state {
        Some(y) if y.len() != plant.dim => {
            return Err(EngineError::Input(format!(
                "initial state has {} values, the vehicle with its dampers has {}",
                y.len(),
                plant.dim
            )))
        }
        Some(y) => y.to_vec(),
        None => plant.initial_state(t[0]),
    };
    let mut solver_box = match solver {
        SolverChoice::Auto => SolverChoice::Rk4 { h: DEFAULT_STEP },
        other => other.clone(),
    }
    .build(t)?;
    let n = vehicle.n_dof();
    let (nd, nt, ns) = (vehicle.dampers().len(), vehicle.tyres().len(), t.len());
    let col = |k: usize| vec![vec![0.0; ns]; k];
    let mut out = RideOutput {
        t: t.to_vec(),
        displacement: col(n),
        velocity: col(n),
        acceleration: col(n),
        damper_x: col(nd),
        damper_v: col(nd),
        damper_force: col(nd),
        damper_static_force: plant.dampers.iter().map(|d| d.f0).collect(),
        tyre_q: col(nt),
        tyre_force: col(nt),
        energy: EnergyTrace {
            input: vec![0.0; ns],
            damper: vec![0.0; ns],
            link: vec![0.0; ns],
            tyre: vec![0.0; ns],
            stored: vec![0.0; ns],
        },
        final_state: y0.clone(),
        stats: SolverStats::default(),
        solver: solver_box.name(),
    };
    let mut obs_scratch = plant.scratch();
    let mut dydt = vec![0.0; plant.dim];
    let mut non_finite: Option<(f64, usize)> = None;
    let stats = {
        let o = &mut out;
        let mut observe = |i: usize, y: &[f64]| {
            plant.eval(excitation, &mut obs_scratch, t[i], y, &mut dydt);
            let s = &obs_scratch;
            for k in 0..n {
                o.displacement[k][i] = y[k];
                o.velocity[k][i] = y[n + k];
                o.acceleration[k][i] = dydt[n + k];
            }
            for j in 0..nd {
                o.damper_x[j][i] = s.dx[j];
                o.damper_v[j][i] = s.dv[j];
                o.damper_force[j][i] = s.df[j];
            }
            for j in 0..nt {
                o.tyre_q[j][i] = s.q[j];
                o.tyre_force[j][i] = s.ft[j];
            }
            let w = plant.work;
            o.energy.input[i] = y[w];
            o.energy.damper[i] = y[w + 1];
            o.energy.link[i] = y[w + 2];
            o.energy.tyre[i] = y[w + 3];
            o.energy.stored[i] = plant.stored_energy(y, s);
            if non_finite.is_none() {
                if let Some(c) = dydt.iter().position(|v| !v.is_finite()) {
                    non_finite = Some((t[i], c));
                }
            }
            if i == ns - 1 {
                o.final_state.copy_from_slice(y);
            }
        };
        let mut sys = System {
            plant: &plant,
            ex: excitation,
            scratch: plant.scratch(),
        };
        solver_box.solve(&mut sys, &y0, t, &mut observe)?
    };
    out.stats = stats;
    if let Some((tt, component)) = non_finite {
        return Err(EngineError::Solver(SolverError::NonFinite {
            t: tt,
            component,
        }));
    }
    Ok(out)
}
