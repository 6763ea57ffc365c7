//! The seed 003 hydropneumatic unit: gas laws, spring rates, the flow-split
//! constraint, the displacement check and the valve switching schedule of all
//! three valves (valve 3 on channel 0, bypass valves 1 and 2 on channels 1 and 2).
#![allow(clippy::needless_range_loop)]

use damperlab_core::engine::{simulate, InputRecord, SimulationOutput, SolverChoice};
use damperlab_core::integrators::SolverSettings;
use damperlab_core::models::{DamperCurve, Hydropneumatic, HydropneumaticParams, ResponseParabola};
use damperlab_core::{ControlTap, DamperModel};

const AREA: f64 = 1.934e-3;
const PS: f64 = 4.0e6;
const GAMMA: f64 = 1.4;

fn curve(name: &str, scale: f64) -> DamperCurve {
    let q = vec![-2e-3, -1e-3, -0.3e-3, 0.0, 0.3e-3, 1e-3, 2e-3];
    let dp = [-5e6, -3e6, -1.4e6, 0.0, 1.4e6, 3e6, 5e6]
        .iter()
        .map(|p| p * scale)
        .collect();
    DamperCurve::new("damper_1.flow", name, q, dp).unwrap()
}

fn params(response: &[f64]) -> HydropneumaticParams {
    HydropneumaticParams {
        piston_area: AREA,
        static_pressure: PS,
        gas_volume: [0.1e-3, 0.4e-3],
        ambient_temperature: 293.15,
        thermal_time_constant: [4.8, 4.8],
        bulk_modulus: 1.5e9,
        oil_volume: [0.3e-3, 0.3e-3],
        damper_closed: [curve("damper_closed", 1.0), curve("damper_closed", 1.0)],
        damper_open: [curve("damper_open", 0.25), curve("damper_open", 0.25)],
        bypass_open: [true, true],
        valve_3_loss: 5e11,
        response: ResponseParabola::fit(&[0.5e6, 1e6, 2e6, 3e6, 4e6], response).unwrap(),
        vapour_pressure: 1e3,
        atmospheric_pressure: 101325.0,
    }
}

fn unit() -> Hydropneumatic {
    Hydropneumatic::new(params(&[0.060, 0.050, 0.040, 0.035, 0.034])).unwrap()
}

fn out(m: &Hydropneumatic, o: &SimulationOutput, name: &str) -> Vec<f64> {
    let i = m.outputs().iter().position(|(n, _)| n == name).unwrap();
    o.outputs[i].clone()
}

fn run(m: &Hydropneumatic, t: &[f64], x: &[f64], v: &[f64], u: &[f64]) -> SimulationOutput {
    run_channels(m, t, x, v, u, &[])
}

/// A run with the bypass valve channels `extra` (channel 1, then 2).
fn run_channels(
    m: &Hydropneumatic,
    t: &[f64],
    x: &[f64],
    v: &[f64],
    u: &[f64],
    extra: &[&[f64]],
) -> SimulationOutput {
    let settings = SolverSettings {
        rtol: 1e-8,
        atol: 1e-12,
        ..SolverSettings::default()
    };
    simulate(
        m,
        &InputRecord {
            t,
            x,
            v,
            u: Some(u),
            extra_controls: extra,
        },
        &SolverChoice::DormandPrince(settings),
        None,
    )
    .unwrap()
}

/// A constant-speed move from `x0` to `x1` in `duration`, sampled at `fs`.
fn ramp(x0: f64, x1: f64, duration: f64, fs: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = (duration * fs).round() as usize + 1;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let x = t.iter().map(|&t| x0 + (x1 - x0) * t / duration).collect();
    let v = vec![(x1 - x0) / duration; n];
    (t, x, v)
}

#[test]
fn slow_compression_is_isothermal() {
    let m = unit();
    let (t, x, v) = ramp(0.0, -0.02, 2000.0, 1.0);
    let o = run(&m, &t, &x, &v, &vec![0.0; t.len()]);
    let (p1, v1) = (out(&m, &o, "pressure_1"), out(&m, &o, "gas_volume_1"));
    let n = t.len() - 1;
    let pv0 = p1[0] * v1[0];
    let ratio = p1[n] * v1[n] / pv0;
    assert!((ratio - 1.0).abs() < 0.01, "pV ratio {ratio}");
    // The force: -(P - P_atm) A with P from pV = const (damping negligible).
    let f_iso = -(pv0 / v1[n] - 101325.0) * AREA;
    assert!(
        (o.force[n] / f_iso - 1.0).abs() < 0.01,
        "{} vs {f_iso}",
        o.force[n]
    );
    assert!(
        v1[n] < v1[0] && o.force[n] < o.force[0],
        "compression must raise the load"
    );
}

#[test]
fn fast_compression_is_adiabatic_and_relaxes_with_the_time_constant() {
    let m = unit();
    let fs = 2000.0;
    let (mut t, mut x, mut v) = ramp(0.0, -0.02, 0.1, fs);
    let n_fast = t.len();
    // Then hold for 20 s.
    for i in 1..=(20.0 * fs) as usize {
        t.push(0.1 + i as f64 / fs);
        x.push(-0.02);
        v.push(0.0);
    }
    let o = run(&m, &t, &x, &v, &vec![0.0; t.len()]);
    let (p1, v1) = (out(&m, &o, "pressure_1"), out(&m, &o, "gas_volume_1"));
    let c0 = p1[0] * v1[0].powf(GAMMA);
    for i in 0..n_fast {
        let r = p1[i] * v1[i].powf(GAMMA) / c0;
        assert!((r - 1.0).abs() < 0.01, "pV^gamma ratio {r} at {} s", t[i]);
    }
    // Hold: P - P_inf ~ exp(-t/tau), P_inf the isotherm at the held volume.
    let i0 = n_fast;
    let p_inf = p1[0] * v1[0] / v1[t.len() - 1];
    let (mut sx, mut sy, mut sxx, mut sxy, mut k) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in i0..t.len() {
        let tt = t[i] - t[i0];
        if tt > 10.0 {
            break;
        }
        let y = (p1[i] - p_inf).ln();
        sx += tt;
        sy += y;
        sxx += tt * tt;
        sxy += tt * y;
        k += 1.0;
    }
    let slope = (k * sxy - sx * sy) / (k * sxx - sx * sx);
    let tau = -1.0 / slope;
    eprintln!("relaxation time constant {tau} s");
    assert!(
        (tau / 4.8 - 1.0).abs() < 0.02,
        "relaxation time constant {tau} s"
    );
    assert!(
        p1[i0] > 1.2 * p_inf,
        "the fast compression must heat the gas"
    );
}

/// Isothermal small-stroke rate from a slow stroke of +-1 mm about static.
fn measured_rate(m: &Hydropneumatic, valve_3: f64) -> (f64, SimulationOutput) {
    let (t, x, v) = ramp(0.001, -0.001, 200.0, 5.0);
    let o = run(m, &t, &x, &v, &vec![valve_3; t.len()]);
    let n = t.len() as f64;
    let (mx, mf) = (x.iter().sum::<f64>() / n, o.force.iter().sum::<f64>() / n);
    let mut sxy = 0.0;
    let mut sxx = 0.0;
    for i in 0..t.len() {
        sxy += (x[i] - mx) * (o.force[i] - mf);
        sxx += (x[i] - mx) * (x[i] - mx);
    }
    (sxy / sxx, o)
}

#[test]
fn spring_rates_closed_and_open() {
    let m = unit();
    let c = [0.3e-3 / 1.5e9, 0.3e-3 / 1.5e9];
    let (k_closed, o) = measured_rate(&m, 0.0);
    let mid = o.force.len() / 2;
    let (p, v1) = (
        out(&m, &o, "pressure_1")[mid],
        out(&m, &o, "gas_volume_1")[mid],
    );
    let analytic = p * AREA * AREA / (v1 + c[0] * p);
    assert!(
        (k_closed / analytic - 1.0).abs() < 0.01,
        "closed {k_closed} vs {analytic} N/m"
    );
    let (k_open, o) = measured_rate(&m, 1.0);
    let (p, v1, v2) = (
        out(&m, &o, "pressure_1")[mid],
        out(&m, &o, "gas_volume_1")[mid],
        out(&m, &o, "gas_volume_2")[mid],
    );
    let analytic = p * AREA * AREA / (v1 + v2 + (c[0] + c[1]) * p);
    assert!(
        (k_open / analytic - 1.0).abs() < 0.01,
        "open {k_open} vs {analytic} N/m"
    );
    eprintln!("rates: closed {k_closed} N/m, open {k_open} N/m (analytic open {analytic})");
    assert!(k_closed > 4.0 * k_open, "closed {k_closed}, open {k_open}");
}

/// A multi-sine stroke with valve 3 switched open and closed several times.
fn switching_run(m: &Hydropneumatic) -> (Vec<f64>, Vec<f64>, Vec<f64>, SimulationOutput) {
    let fs = 1000.0;
    let n = (6.0 * fs) as usize + 1;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let comps = [(0.03, 0.7, 0.0), (0.01, 2.3, 1.0), (0.004, 5.1, 2.0)];
    let x: Vec<f64> = t
        .iter()
        .map(|&t| {
            comps
                .iter()
                .map(|(a, f, ph)| a * ((2.0 * std::f64::consts::PI * f * t + ph).sin() - ph.sin()))
                .sum()
        })
        .collect();
    let v: Vec<f64> = t
        .iter()
        .map(|&t| {
            comps
                .iter()
                .map(|(a, f, ph)| {
                    a * 2.0
                        * std::f64::consts::PI
                        * f
                        * (2.0 * std::f64::consts::PI * f * t + ph).cos()
                })
                .sum()
        })
        .collect();
    let u: Vec<f64> = t
        .iter()
        .map(|&t| {
            if (0.5..2.0).contains(&t) || (3.0..4.5).contains(&t) {
                1.0
            } else {
                0.0
            }
        })
        .collect();
    let o = run(m, &t, &x, &v, &u);
    (t, x, u, o)
}

#[test]
fn constraint_holds_and_flows_add_up_while_valve_3_is_open() {
    let m = unit();
    let (_t, _x, _u, o) = switching_run(&m);
    let (f3, res) = (
        out(&m, &o, "valve_fraction_3"),
        out(&m, &o, "constraint_residual"),
    );
    let (q1, q2, q) = (
        out(&m, &o, "flow_1"),
        out(&m, &o, "flow_2"),
        out(&m, &o, "flow_strut"),
    );
    let (p2, p3) = (out(&m, &o, "pressure_2"), out(&m, &o, "pressure_3"));
    let mut open = 0;
    for i in 0..f3.len() {
        assert!((q1[i] + q2[i] - q[i]).abs() <= 1e-12 * q[i].abs().max(1e-9));
        if f3[i] > 0.0 {
            open += 1;
            assert!(res[i].abs() <= 1e-3, "constraint residual {} Pa", res[i]);
        } else {
            assert_eq!(q2[i], 0.0);
        }
        assert!(p2[i] >= 1e3 && p3[i] >= 1e3);
    }
    assert!(open > 2500, "valve 3 was open at {open} samples");
    assert!(f3.iter().any(|&f| f > 0.1 && f < 0.9), "no switching seen");
}

#[test]
fn integrating_the_flows_returns_the_displacement() {
    let m = unit();
    let (_t, x, _u, o) = switching_run(&m);
    let xf = out(&m, &o, "displacement_from_flows");
    let amp = x.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    for i in 0..x.len() {
        assert!(
            (xf[i] - x[i]).abs() < 1e-4 * amp,
            "x {} vs flows {} at sample {i}",
            x[i],
            xf[i]
        );
    }
}

/// Checks a valve's open fraction `f` (sampled at `fs` on `t`) against the
/// response-time schedule `tr` of a command that opens at `t_on` and closes at
/// `t_off`: 0.05, 0.95 and 1 of the way at 0.5, 1 and 1.5 `tr` after each switch
/// (to 3 % of the model's own curve, which the fraction follows to 1e-5).
fn assert_switching(
    m: &Hydropneumatic,
    t: &[f64],
    f: &[f64],
    fs: f64,
    tr: f64,
    t_on: f64,
    t_off: f64,
) {
    for (dt, way) in [(0.5, 0.05), (1.0, 0.95), (1.5, 1.0)] {
        let i = ((t_on + dt * tr) * fs).round() as usize;
        let expect = m.open_fraction((t[i] - t_on) / tr);
        assert!(
            (f[i] - expect).abs() < 1e-5,
            "open {dt} t_r: {} vs {expect}",
            f[i]
        );
        assert!((expect - way).abs() < 0.03);
        let i = ((t_off + dt * tr) * fs).round() as usize;
        let expect = m.open_fraction(1.5 - (t[i] - t_off) / tr);
        assert!(
            (f[i] - expect).abs() < 1e-5,
            "close {dt} t_r: {} vs {expect}",
            f[i]
        );
        assert!((expect - (1.0 - way)).abs() < 0.03);
    }
}

#[test]
fn valve_fraction_follows_the_switching_schedule() {
    // Constant response time 50 ms.
    let m = Hydropneumatic::new(params(&[0.05; 5])).unwrap();
    let fs = 2000.0;
    let n = (0.6 * fs) as usize + 1;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let x = vec![0.0; n];
    let v = vec![0.0; n];
    // Open at sample 200 (0.1 s), close at sample 800 (0.4 s); the linearly
    // interpolated command crosses 0.5 half a sample before.
    let u: Vec<f64> = (0..n)
        .map(|i| if (200..800).contains(&i) { 1.0 } else { 0.0 })
        .collect();
    let o = run(&m, &t, &x, &v, &u);
    let f3 = out(&m, &o, "valve_fraction_3");
    let (t_on, t_off, tr) = (0.1 - 0.5 / fs, 0.4 - 0.5 / fs, 0.05);
    assert_switching(&m, &t, &f3, fs, tr, t_on, t_off);
}

#[test]
fn bad_parameters_are_named() {
    let mut p = params(&[0.05; 5]);
    p.gas_volume[1] = -1.0;
    let e = Hydropneumatic::new(p).unwrap_err();
    assert_eq!(e.path, "accumulator_2.gas_volume");
    let mut p = params(&[0.05; 5]);
    p.vapour_pressure = 5e6;
    assert_eq!(
        Hydropneumatic::new(p).unwrap_err().path,
        "oil.vapour_pressure"
    );
}

#[test]
fn without_oil_compliance_the_pressure_relaxes_exactly_with_tau() {
    let mut p = params(&[0.060, 0.050, 0.040, 0.035, 0.034]);
    p.oil_volume = [0.0, 0.0];
    let m = Hydropneumatic::new(p).unwrap();
    let fs = 1000.0;
    let (mut t, mut x, mut v) = ramp(0.0, -0.02, 0.05, fs);
    let i0 = t.len() - 1;
    for i in 1..=(10.0 * fs) as usize {
        t.push(0.05 + i as f64 / fs);
        x.push(-0.02);
        v.push(0.0);
    }
    let o = run(&m, &t, &x, &v, &vec![0.0; t.len()]);
    let (p1, v1) = (out(&m, &o, "pressure_1"), out(&m, &o, "gas_volume_1"));
    // At constant volume P follows T: P - P_inf = (P_0 - P_inf) exp(-t/tau). (The
    // stop is within the sample after the ramp: the hold starts one sample later.)
    let i0 = i0 + 1;
    assert!((v1[i0] / v1[t.len() - 1] - 1.0).abs() < 1e-5);
    let p_inf = p1[0] * v1[0] / v1[i0];
    for i in (i0..t.len()).step_by(500) {
        let expect = p_inf + (p1[i0] - p_inf) * (-(t[i] - t[i0]) / 4.8).exp();
        assert!(
            (p1[i] - expect).abs() < 1e-4 * p_inf,
            "{} vs {expect} Pa at {} s",
            p1[i],
            t[i]
        );
    }
}

#[test]
fn violent_strokes_with_high_damping_and_switching_stay_finite() {
    let mut p = params(&[0.060, 0.050, 0.040, 0.035, 0.034]);
    p.bypass_open = [false, false];
    let m = Hydropneumatic::new(p).unwrap();
    let fs = 2000.0;
    let n = (3.0 * fs) as usize + 1;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let w = 2.0 * std::f64::consts::PI * 5.0;
    let x: Vec<f64> = t.iter().map(|&t| 0.04 * (w * t).sin()).collect();
    let v: Vec<f64> = t.iter().map(|&t| 0.04 * w * (w * t).cos()).collect();
    let u: Vec<f64> = t.iter().map(|&t| ((t / 0.37) as i64 % 2) as f64).collect();
    let o = run(&m, &t, &x, &v, &u);
    let p2 = out(&m, &o, "pressure_2");
    assert!(o.force.iter().all(|f| f.is_finite()));
    // High-speed rebound with high damping: P2 clipped at the vapour pressure.
    let p_min = p2.iter().cloned().fold(f64::INFINITY, f64::min);
    assert_eq!(p_min, 1e3);
    let f_max = o.force.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!((f_max - (101325.0 - 1e3) * AREA).abs() < 1e-9, "{f_max}");
}

#[test]
fn a_fast_rebound_cavitates_and_the_cavity_delays_the_pressure_rise() {
    let mut p = params(&[0.060, 0.050, 0.040, 0.035, 0.034]);
    p.bypass_open = [false, false];
    let m = Hydropneumatic::new(p).unwrap();
    // Triangle-like: rebound at 1 m/s for 30 ms, then compression at 1 m/s.
    let fs = 10000.0;
    let (mut t, mut x, mut v) = ramp(0.0, 0.03, 0.03, fs);
    let n_up = t.len();
    for i in 1..=300 {
        t.push(0.03 + i as f64 / fs);
        x.push(0.03 - i as f64 / fs);
        v.push(-1.0);
    }
    v[0] = 1.0;
    let o = run(&m, &t, &x, &v, &vec![0.0; t.len()]);
    let (p2, vc, xf) = (
        out(&m, &o, "pressure_2"),
        out(&m, &o, "cavity_volume"),
        out(&m, &o, "displacement_from_flows"),
    );
    let vc_max = vc.iter().cloned().fold(0.0, f64::max);
    assert!(vc_max > 1e-6, "no cavity: {vc_max} m^3");
    assert_eq!(p2[n_up - 1], 1e3);
    // Compressing, the strut stays at the vapour pressure until the cavity is gone.
    let collapse = (n_up..t.len())
        .find(|&i| vc[i] <= 0.0)
        .expect("cavity never collapsed");
    assert!(collapse > n_up + 5);
    for i in n_up + 1..collapse - 1 {
        assert_eq!(p2[i], 1e3, "at {} s", t[i]);
    }
    assert!(p2[collapse + 2] > 1e6);
    // The flows and the cavity integrate the speed input (trapezoids: the engine
    // interpolates v linearly, and v jumps at the reversal).
    let mut integral = 0.0;
    for i in 1..t.len() {
        integral += 0.5 * (v[i] + v[i - 1]) * (t[i] - t[i - 1]);
        assert!(
            (xf[i] - integral).abs() < 1e-6,
            "integral {integral} vs flows {}",
            xf[i]
        );
    }
}

#[test]
fn the_valve_commands_are_three_channels_with_the_bypass_defaults() {
    let mut p = params(&[0.05; 5]);
    p.bypass_open = [true, false];
    let m = Hydropneumatic::new(p).unwrap();
    let ch = m.control_channels();
    let names: Vec<&str> = ch.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["valve_3", "bypass_1", "bypass_2"]);
    assert_eq!(
        ch.iter().map(|c| c.default).collect::<Vec<_>>(),
        [0.0, 1.0, 0.0]
    );
    assert_eq!(
        m.control_taps(),
        [
            ControlTap {
                channel: 1,
                delay: 0.0
            },
            ControlTap {
                channel: 2,
                delay: 0.0
            }
        ]
    );
    assert_eq!(m.n_states(), 8);
    assert_eq!(
        m.state_names()[6..],
        ["valve_1_progress", "valve_2_progress"]
    );
    // Without the channels the defaults hold: f_1 = 1, f_2 = 0 throughout; with them
    // the initial progress follows the first command.
    let (t, x, v) = ramp(0.0, -0.01, 0.2, 1000.0);
    let u = vec![0.0; t.len()];
    let o = run(&m, &t, &x, &v, &u);
    assert!(out(&m, &o, "valve_fraction_1").iter().all(|&f| f == 1.0));
    assert!(out(&m, &o, "valve_fraction_2").iter().all(|&f| f == 0.0));
    let (zeros, ones) = (vec![0.0; t.len()], vec![1.0; t.len()]);
    let o2 = run_channels(&m, &t, &x, &v, &u, &[&zeros, &ones]);
    assert!(out(&m, &o2, "valve_fraction_1").iter().all(|&f| f == 0.0));
    assert!(out(&m, &o2, "valve_fraction_2").iter().all(|&f| f == 1.0));
    // Bypass 1 closed: more damping in compression (valve 3 closed: q_1 = q).
    let n = t.len() - 1;
    assert!(
        o2.force[n] < o.force[n] - 50.0,
        "{} vs {}",
        o2.force[n],
        o.force[n]
    );
}

/// A constant compression speed with valve 3 closed and bypass valve 1 commanded
/// closed at sample `i_close` and open again at sample `i_open`: the times at which
/// the linearly interpolated command crosses 0.5.
fn bypass_switching_run(
    m: &Hydropneumatic,
    duration: f64,
    fs: f64,
    i_close: usize,
    i_open: usize,
) -> (Vec<f64>, Vec<f64>, SimulationOutput, f64, f64) {
    let (t, x, v) = ramp(0.0, -0.03, duration, fs);
    let u = vec![0.0; t.len()];
    let b1: Vec<f64> = (0..t.len())
        .map(|i| {
            if (i_close..i_open).contains(&i) {
                0.0
            } else {
                1.0
            }
        })
        .collect();
    let b2 = vec![1.0; t.len()];
    let o = run_channels(m, &t, &x, &v, &u, &[&b1, &b2]);
    let (t_close, t_open) = ((i_close as f64 - 0.5) / fs, (i_open as f64 - 0.5) / fs);
    (t, v, o, t_close, t_open)
}

#[test]
fn a_bypass_valve_switches_by_its_channel_on_the_response_time_schedule() {
    // Constant response time 50 ms (all points equal): the schedule in time is exact.
    let m = Hydropneumatic::new(params(&[0.05; 5])).unwrap();
    let fs = 2000.0;
    let (t, v, o, t_close, t_open) = bypass_switching_run(&m, 0.6, fs, 200, 800);
    let tr = 0.05;
    let f1 = out(&m, &o, "valve_fraction_1");
    let trs = out(&m, &o, "valve_1_response_time");
    assert!(trs.iter().all(|&x| (x - tr).abs() < 1e-12));
    assert_switching(&m, &t, &f1, fs, tr, t_open, t_close);
    // The damper drop is the blend f P_do + (1 - f) P_dc of the tables at q_1 = q
    // (valve 3 closed), at every sample, so the force follows the valve.
    let (p1, p2) = (out(&m, &o, "pressure_1"), out(&m, &o, "pressure_2"));
    let (open, closed) = (curve("o", 0.25), curve("c", 1.0));
    let q = AREA * v[0];
    for i in 0..t.len() {
        let expect = f1[i] * open.drop(q) + (1.0 - f1[i]) * closed.drop(q);
        assert!(
            (p1[i] - p2[i] - expect).abs() < 1e-6 * expect.abs(),
            "drop {} vs {expect} at {} s",
            p1[i] - p2[i],
            t[i]
        );
    }
    // Against the run without the channels (bypass valves at their default, open):
    // the gas is the same (valve 3 closed, q_1 = q), the force differs by the damping
    // A (1 - f_1) (P_dc - P_do)(q), which the high damping adds in compression.
    let x: Vec<f64> = t.iter().map(|&t| -0.03 * t / 0.6).collect();
    let open_run = run(&m, &t, &x, &v, &vec![0.0; t.len()]);
    let jump = AREA * (closed.drop(q) - open.drop(q));
    assert!(jump < -500.0, "{jump} N");
    for i in 0..t.len() {
        let expect = (1.0 - f1[i]) * jump;
        let got = o.force[i] - open_run.force[i];
        assert!(
            (got - expect).abs() < 1e-4 * jump.abs(),
            "{got} vs {expect} N at {} s",
            t[i]
        );
    }
    // Bypass valve 2 stays open and carries no flow.
    assert!(out(&m, &o, "valve_fraction_2").iter().all(|&f| f == 1.0));
}

#[test]
fn a_bypass_valve_response_time_is_the_parabola_of_its_damper_drop() {
    let m = unit();
    // 0.3 m/s: damper drops of 0.5-2.3 MPa, within the measured response points.
    let fs = 10000.0;
    let (t, _v, o, t_close, t_open) = bypass_switching_run(&m, 0.1, fs, 100, 900);
    let (p1, p2) = (out(&m, &o, "pressure_1"), out(&m, &o, "pressure_2"));
    let (f1, tr1) = (
        out(&m, &o, "valve_fraction_1"),
        out(&m, &o, "valve_1_response_time"),
    );
    let r = m.params().response;
    for i in 0..t.len() {
        assert!((tr1[i] - r.eval(p1[i] - p2[i])).abs() < 1e-12);
    }
    // The drop changes as the valve closes, so does t_r: sigma = integral of 1/t_r.
    let (lo, hi) = tr1
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(hi - lo > 5e-3, "t_r {lo}..{hi} s");
    let mut sigma = 1.5;
    let mut closed_at = None;
    for i in 1..t.len() {
        let (a, b) = (t[i - 1].max(t_close), t[i]);
        if b > a && t[i] < t_open {
            // Trapezoid of 1/t_r (linear in the sample interval).
            let w = (b - a) / (t[i] - t[i - 1]);
            let r0 = 1.0 / tr1[i - 1] + (1.0 - w) * (1.0 / tr1[i] - 1.0 / tr1[i - 1]);
            sigma -= 0.5 * (r0 + 1.0 / tr1[i]) * (b - a);
            let expect = m.open_fraction(sigma.max(0.0));
            assert!(
                (f1[i] - expect).abs() < 2e-3,
                "{} vs {expect} at {} s",
                f1[i],
                t[i]
            );
            if sigma <= 0.0 && closed_at.is_none() {
                closed_at = Some(t[i]);
            }
        }
    }
    let closed_at = closed_at.expect("bypass valve 1 never closed");
    eprintln!(
        "bypass valve 1 closed {} s after the command",
        closed_at - t_close
    );
    assert!(closed_at < t_open - 2e-3, "closed at {closed_at} s");
    assert_eq!(f1[899], 0.0);
}

#[test]
fn constraint_holds_and_flows_add_up_while_all_three_valves_switch() {
    let m = unit();
    let fs = 1000.0;
    let n = (6.0 * fs) as usize + 1;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let w = 2.0 * std::f64::consts::PI;
    let x: Vec<f64> = t
        .iter()
        .map(|&t| 0.02 * (0.9 * w * t).sin() + 0.005 * (3.7 * w * t).sin())
        .collect();
    let v: Vec<f64> = t
        .iter()
        .map(|&t| 0.02 * 0.9 * w * (0.9 * w * t).cos() + 0.005 * 3.7 * w * (3.7 * w * t).cos())
        .collect();
    let square = |period: f64, phase: f64| -> Vec<f64> {
        t.iter()
            .map(|&t| (((t + phase) / period) as i64 % 2) as f64)
            .collect()
    };
    // Bypass 2 switches 20 ms after valve 3, so both switch together.
    let (u, b1, b2) = (square(1.1, 0.0), square(0.43, 0.1), square(1.1, 0.02));
    let o = run_channels(&m, &t, &x, &v, &u, &[&b1, &b2]);
    let (f1, f2, f3, res) = (
        out(&m, &o, "valve_fraction_1"),
        out(&m, &o, "valve_fraction_2"),
        out(&m, &o, "valve_fraction_3"),
        out(&m, &o, "constraint_residual"),
    );
    let (q1, q2, q) = (
        out(&m, &o, "flow_1"),
        out(&m, &o, "flow_2"),
        out(&m, &o, "flow_strut"),
    );
    let xf = out(&m, &o, "displacement_from_flows");
    let mid = |f: &[f64]| f.iter().filter(|&&x| x > 0.05 && x < 0.95).count();
    assert!(mid(&f1) > 100 && mid(&f2) > 100 && mid(&f3) > 50);
    let mut all_switching = 0;
    for i in 0..n {
        assert!((q1[i] + q2[i] - q[i]).abs() <= 1e-12 * q[i].abs().max(1e-9));
        if f3[i] > 0.0 {
            assert!(res[i].abs() <= 1e-3, "constraint residual {} Pa", res[i]);
        } else {
            assert_eq!(q2[i], 0.0);
        }
        assert!(
            (xf[i] - x[i]).abs() < 1e-4 * 0.025,
            "x {} vs flows {}",
            x[i],
            xf[i]
        );
        if [f2[i], f3[i]].iter().all(|&f| f > 0.0 && f < 1.0) {
            all_switching += 1;
        }
    }
    assert!(all_switching > 20, "valves 2 and 3 never switched together");
}
