//! The engine with each model: analytic limits and bad input.
#![allow(clippy::needless_range_loop)]

use damperlab_core::engine::{simulate, simulate_range, EngineError, InputRecord, SolverChoice};
use damperlab_core::integrators::SolverSettings;
use damperlab_core::models::*;
use damperlab_core::table::{Extrapolation, Interpolation};
use std::f64::consts::PI;

fn sine(a: f64, f: f64, periods: f64, fs: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = (periods * fs / f) as usize + 1;
    let w = 2.0 * PI * f;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let x = t.iter().map(|&t| a * (w * t).sin()).collect();
    let v = t.iter().map(|&t| a * w * (w * t).cos()).collect();
    (t, x, v)
}

#[test]
fn linear_force_is_c_times_v() {
    let (t, x, v) = sine(0.04, 2.0, 2.0, 1000.0);
    let m = LinearDamper::new(LinearParams::new(2500.0, 1000.0).unwrap());
    let out = simulate(
        &m,
        &InputRecord::new(&t, &x, &v, None),
        &SolverChoice::Auto,
        None,
    )
    .unwrap();
    assert_eq!(out.solver, "none");
    for (f, v) in out.force.iter().zip(&v) {
        let c = if *v >= 0.0 { 2500.0 } else { 1000.0 };
        assert_eq!(*f, c * v);
    }
}

#[test]
fn maxwell_steady_state_matches_complex_stiffness() {
    let (c, k, a, f) = (2000.0, 2.0e5, 0.01, 5.0);
    let (t, x, v) = sine(a, f, 6.0, 4000.0);
    let m = LinearDamper::new(LinearParams::new(c, c).unwrap())
        .with_series_stiffness(k)
        .unwrap();
    let settings = SolverSettings {
        rtol: 1e-10,
        atol: 1e-13,
        ..SolverSettings::default()
    };
    let out = simulate(
        &m,
        &InputRecord::new(&t, &x, &v, None),
        &SolverChoice::DormandPrince(settings),
        None,
    )
    .unwrap();
    let w = 2.0 * PI * f;
    // K* = i w c k / (k + i w c) = (w² c² k + i w c k²) / (k² + w² c²)
    let den = k * k + w * w * c * c;
    let (kr, ki) = (w * w * c * c * k / den, w * c * k * k / den);
    let mut max_err: f64 = 0.0;
    for i in 0..t.len() {
        if t[i] > 0.6 {
            let expected = a * (kr * (w * t[i]).sin() + ki * (w * t[i]).cos());
            max_err = max_err.max((out.force[i] - expected).abs());
        }
    }
    assert!(
        max_err < 1e-5 * a * (kr * kr + ki * ki).sqrt(),
        "max error {max_err}"
    );
}

#[test]
fn range_runs_continue_each_other() {
    let (t, x, v) = sine(0.01, 5.0, 2.0, 2000.0);
    let m = LinearDamper::new(LinearParams::new(1500.0, 1500.0).unwrap())
        .with_series_stiffness(3e5)
        .unwrap();
    let rec = InputRecord::new(&t, &x, &v, None);
    let s = SolverChoice::Rk4 { h: 1e-4 };
    let whole = simulate(&m, &rec, &s, None).unwrap();
    let a = simulate_range(&m, &rec, 0, 301, &s, None).unwrap();
    let b = simulate_range(&m, &rec, 300, t.len(), &s, Some(&a.final_state)).unwrap();
    assert_eq!(&whole.force[..301], &a.force[..]);
    assert_eq!(&whole.force[300..], &b.force[..]);
}

#[test]
fn lookup_and_quadrant_through_the_engine() {
    let p = LookupParams::new(
        &[0.0, 0.1, 1.0],
        &[0.0, 400.0, 1500.0],
        &[0.0, -0.1, -1.0],
        &[0.0, -200.0, -700.0],
        Interpolation::Linear,
        Extrapolation::Linear,
    )
    .unwrap();
    let m = LookupDamper::new(p).unwrap();
    let t = [0.0, 1.0, 2.0, 3.0];
    let v = [0.1, 0.55, -1.0, 2.0];
    let x = [0.0; 4];
    let out = simulate(
        &m,
        &InputRecord::new(&t, &x, &v, None),
        &SolverChoice::Auto,
        None,
    )
    .unwrap();
    for (f, e) in out
        .force
        .iter()
        .zip([400.0, 950.0, -700.0, 2722.222222222222])
    {
        assert!((f - e).abs() < 1e-9, "{f} != {e}");
    }

    let g = QuadrantGroup {
        c1: 100.0,
        c2: 0.0,
        c3: 0.0,
        c4: 1.0,
    };
    let q = QuadrantDamper::new(QuadrantParams::new([g; 4]).unwrap());
    let out = simulate(
        &q,
        &InputRecord::new(&t, &x, &v, None),
        &SolverChoice::Auto,
        None,
    )
    .unwrap();
    for (f, e) in out.force.iter().zip([10.0, 55.0, -100.0, 200.0]) {
        assert!((f - e).abs() < 1e-12, "{f} != {e}");
    }
    assert_eq!(out.outputs[0], vec![2.0, 2.0, 3.0, 2.0]);
}

#[test]
fn control_dead_time_shifts_the_command() {
    let m =
        SemiActiveLinear::new(SemiActiveLinearParams::new(100.0, 1100.0, 1.0, 0.01, 1e-4).unwrap());
    let fs = 10_000.0;
    let t: Vec<f64> = (0..1000).map(|i| i as f64 / fs).collect();
    let v = vec![1.0; t.len()];
    let x = t.clone();
    let u: Vec<f64> = t
        .iter()
        .map(|&t| if t >= 0.02 { 1.0 } else { 0.0 })
        .collect();
    let settings = SolverSettings {
        rtol: 1e-9,
        atol: 1e-12,
        ..SolverSettings::default()
    };
    let out = simulate(
        &m,
        &InputRecord::new(&t, &x, &v, Some(&u)),
        &SolverChoice::DormandPrince(settings),
        None,
    )
    .unwrap();
    // Before t = 0.03 s (20 ms + 10 ms dead time) the damper is soft.
    for i in 0..t.len() {
        if t[i] < 0.0299 {
            assert!((out.force[i] - 100.0).abs() < 1e-6, "t = {}", t[i]);
        }
        if t[i] > 0.032 {
            assert!((out.force[i] - 1100.0).abs() < 1e-3, "t = {}", t[i]);
        }
    }
}

#[test]
fn bad_records_are_refused() {
    let m = LinearDamper::new(LinearParams::new(1.0, 1.0).unwrap());
    let t = [0.0, 1.0, 1.0];
    let z = [0.0; 3];
    let e = simulate(
        &m,
        &InputRecord::new(&t, &z, &z, None),
        &SolverChoice::Auto,
        None,
    )
    .unwrap_err();
    assert!(
        matches!(e, EngineError::Input(ref s) if s.contains("strictly increasing")),
        "{e}"
    );
    let e = simulate(
        &m,
        &InputRecord::new(&t[..2], &z, &z, None),
        &SolverChoice::Auto,
        None,
    )
    .unwrap_err();
    assert!(e.to_string().contains("differ in length"));
    let e = simulate_range(
        &m,
        &InputRecord::new(&t[..1], &z[..1], &z[..1], None),
        0,
        5,
        &SolverChoice::Auto,
        None,
    )
    .unwrap_err();
    assert!(e.to_string().contains("outside the record"));
    // An empty record is not an error: it gives an empty result.
    let out = simulate(
        &m,
        &InputRecord::new(&[], &[], &[], None),
        &SolverChoice::Auto,
        None,
    )
    .unwrap();
    assert!(out.force.is_empty());
}

/// A model that reports its control taps: channel 0 at 3 ms and 0 ms, channel 2
/// at 1 ms, channel 1 undelayed (force = the first tap).
struct TapProbe {
    taps: Vec<damperlab_core::ControlTap>,
    stateful: bool,
}

impl damperlab_core::DamperModel for TapProbe {
    fn kind(&self) -> &'static str {
        "tap_probe"
    }
    fn n_states(&self) -> usize {
        usize::from(self.stateful)
    }
    fn uses_control(&self) -> bool {
        true
    }
    fn control_channels(&self) -> Vec<damperlab_core::ControlChannel> {
        ["a", "b", "c"]
            .iter()
            .enumerate()
            .map(|(i, n)| damperlab_core::ControlChannel::new(n, "", 10.0 * i as f64, n))
            .collect()
    }
    fn control_taps(&self) -> Vec<damperlab_core::ControlTap> {
        self.taps.clone()
    }
    fn outputs(&self) -> Vec<(String, String)> {
        (0..self.taps.len())
            .map(|j| (format!("tap{j}"), String::new()))
            .collect()
    }
    fn derivatives(&self, _i: &damperlab_core::ModelInput, _y: &[f64], dydt: &mut [f64]) {
        dydt.iter_mut().for_each(|d| *d = 0.0);
    }
    fn force(&self, input: &damperlab_core::ModelInput, _y: &[f64], out: &mut [f64]) -> f64 {
        out.copy_from_slice(&input.taps[..out.len()]);
        input.taps[0]
    }
}

#[test]
fn control_taps_read_each_channel_at_its_dead_time() {
    use damperlab_core::ControlTap;
    let taps = vec![
        ControlTap {
            channel: 0,
            delay: 0.003,
        },
        ControlTap {
            channel: 0,
            delay: 0.0,
        },
        ControlTap {
            channel: 2,
            delay: 0.001,
        },
        ControlTap {
            channel: 1,
            delay: 0.0,
        },
    ];
    let n = 101;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-4).collect();
    let z = vec![0.0; n];
    let u0: Vec<f64> = t.iter().map(|&t| 2.0 * t).collect();
    let u2: Vec<f64> = t.iter().map(|&t| -t).collect();
    for stateful in [false, true] {
        let m = TapProbe {
            taps: taps.clone(),
            stateful,
        };
        // Channel 1 missing: its default (10); channel 2 given.
        let extra: [&[f64]; 2] = [&[], &u2];
        let rec = InputRecord {
            t: &t,
            x: &z,
            v: &z,
            u: Some(&u0),
            extra_controls: &extra[..],
        };
        // A given channel must have the record's length.
        assert!(simulate(&m, &rec, &SolverChoice::Auto, None).is_err());
        let full_default = vec![10.0; n];
        let extra: [&[f64]; 2] = [&full_default, &u2];
        let rec = InputRecord {
            extra_controls: &extra[..],
            ..rec
        };
        let out = simulate(&m, &rec, &SolverChoice::Auto, None).unwrap();
        for i in 0..n {
            let ti = t[i];
            let held = |tq: f64| tq.max(0.0);
            assert!((out.outputs[0][i] - 2.0 * held(ti - 0.003)).abs() < 1e-12);
            assert!((out.outputs[1][i] - 2.0 * ti).abs() < 1e-12);
            assert!((out.outputs[2][i] + held(ti - 0.001)).abs() < 1e-12);
            assert_eq!(out.outputs[3][i], 10.0);
        }
        // Without channels 1 and 2 they hold their defaults (10, 20).
        let rec = InputRecord::new(&t, &z, &z, Some(&u0));
        let out = simulate(&m, &rec, &SolverChoice::Auto, None).unwrap();
        assert!(out.outputs[2].iter().all(|&v| v == 20.0));
        assert!(out.outputs[3].iter().all(|&v| v == 10.0));
    }
    // More channels than the model reads are refused.
    let extra: [&[f64]; 3] = [&u2, &u2, &u2];
    let rec = InputRecord {
        extra_controls: &extra[..],
        ..InputRecord::new(&t, &z, &z, Some(&u0))
    };
    let m = TapProbe {
        taps: taps.clone(),
        stateful: false,
    };
    let e = simulate(&m, &rec, &SolverChoice::Auto, None).unwrap_err();
    assert!(e.to_string().contains("3 further control channels"), "{e}");
    // A tap on a channel the model does not have is refused.
    let m = TapProbe {
        taps: vec![ControlTap {
            channel: 3,
            delay: 0.0,
        }],
        stateful: false,
    };
    let rec = InputRecord::new(&t, &z, &z, Some(&u0));
    let e = simulate(&m, &rec, &SolverChoice::Auto, None).unwrap_err();
    assert!(e.to_string().contains("channel 3"), "{e}");
}
