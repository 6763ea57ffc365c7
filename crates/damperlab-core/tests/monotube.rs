//! The monotube damper of seed 004 (Eq. 1-11).

use damperlab_core::components::annular_gap::AnnularGap;
use damperlab_core::components::oil::{BulkModulus, Oil, OilParams};
use damperlab_core::components::shim_stack_force::{
    load_radius_from_port_area, ForceMethodStack, ForceMethodStackParams, ShimLayer,
};
use damperlab_core::engine::{simulate, InputRecord, SolverChoice};
use damperlab_core::model::{central_difference_jacobian, DamperModel, ModelInput};
use damperlab_core::models::monotube::{
    needle_area, Monotube, MonotubeParams, MonotubeValve, Needle, ValveLift,
};
use std::f64::consts::PI;

fn valve(radii_mm: &[f64], port_area: f64, preload: f64) -> MonotubeValve {
    let shims: Vec<ShimLayer> = radii_mm
        .iter()
        .map(|&a| ShimLayer {
            outer_radius: a * 1e-3,
            thickness: 0.3e-3,
        })
        .collect();
    let r0 = load_radius_from_port_area(shims[0].outer_radius, port_area).unwrap();
    let stack = ForceMethodStack::new(ForceMethodStackParams {
        clamp_radius: 0.0084,
        load_radius: r0,
        preload,
        youngs_modulus: 210e9,
        poisson_ratio: 0.28,
        shims,
        backing: None,
    })
    .unwrap();
    MonotubeValve {
        lift: ValveLift::ForceMethod(stack.lift_table(1e7, 64).unwrap()),
        port_area,
        discharge_coefficient: 0.6,
    }
}

fn params(clicks: f64) -> MonotubeParams {
    let oil = Oil::new(&OilParams {
        bulk_modulus: BulkModulus::Constant(1.5e9),
        ..OilParams::default()
    })
    .unwrap();
    MonotubeParams {
        piston_diameter: 0.045,
        rod_diameter: 0.020,
        gas_chamber_diameter: 0.045,
        rebound_length: 0.105,
        compression_length: 0.105,
        gas_length: 0.050,
        gas_pressure: 1.5e6,
        gas_adiabatic_index: 1.4,
        atmospheric_pressure: 101_325.0,
        oil,
        oil_temperature: 293.0,
        rebound_valve: valve(&[17.0, 17.0, 17.0, 15.0, 12.5], 102.4e-6, 0.1e-3),
        compression_valve: valve(&[19.0, 19.0, 19.0, 15.0, 13.0], 325.5e-6, 0.05e-3),
        bleed_area: 4e-6,
        bleed_discharge_coefficient: 0.7,
        needle: Some(Needle {
            diameter: 0.002,
            clicks,
            max_clicks: 30.0,
            cd_compression: 0.65,
            cd_rebound: 0.48,
        }),
        band_gap: Some(AnnularGap::new(20e-6, 0.008, 0.045, 0.0).unwrap()),
        piston_friction: 30.0,
        floating_piston_mass: 0.05,
        floating_piston_friction: 30.0,
        friction_smoothing_velocity: 5e-3,
    }
}

#[test]
fn needle_area_follows_eq_8() {
    let full = PI / 4.0 * 0.002f64.powi(2);
    for (clicks, frac) in [(0.0, 0.0), (15.0, 0.4375), (30.0, 0.75)] {
        assert!((needle_area(0.002, clicks, 30.0) - frac * full).abs() < 1e-18);
        let m = Monotube::new(params(clicks)).unwrap();
        assert!((m.needle_area() - frac * full).abs() < 1e-18);
    }
    let mut p = params(31.0);
    p.needle.as_mut().unwrap().clicks = 31.0;
    assert_eq!(Monotube::new(p).unwrap_err().path, "monotube.needle.clicks");
}

#[test]
fn at_rest_the_force_is_the_gas_force_and_the_oil_is_kept() {
    let m = Monotube::new(params(30.0)).unwrap();
    let (_, a_rod, _) = m.areas();
    for x in [0.0, -0.05, 0.04] {
        let y = m.equilibrium_state(x);
        assert!((m.oil_content_of(x, &y) / m.oil_content() - 1.0).abs() < 1e-12);
        let mut out = vec![0.0; m.outputs().len()];
        let input = ModelInput {
            t: 0.0,
            x,
            v: 0.0,
            u: 0.0,
            ..Default::default()
        };
        let f = m.force(&input, &y, &mut out);
        assert!((f + a_rod * (y[0] - 101_325.0)).abs() < 1e-6 * f.abs());
        let mut d = [0.0; 4];
        m.derivatives(&input, &y, &mut d);
        assert!(
            d[0].abs() < 1e-3 && d[1].abs() < 1e-3 && d[3].abs() < 1e-6,
            "{d:?}"
        );
    }
    // Compressing the damper compresses the gas.
    assert!(m.equilibrium_state(-0.05)[0] > m.equilibrium_state(0.0)[0]);
}

#[test]
fn a_sine_run_keeps_the_oil_and_dissipates_the_loop_area() {
    let m = Monotube::new(params(15.0)).unwrap();
    let (f, a) = (3.0, 0.015);
    let w = 2.0 * PI * f;
    let n = 2400;
    let t: Vec<f64> = (0..=n).map(|i| i as f64 * 2.0 / f / n as f64).collect();
    let x: Vec<f64> = t.iter().map(|&t| a * (w * t).sin()).collect();
    let v: Vec<f64> = t.iter().map(|&t| a * w * (w * t).cos()).collect();
    let out = simulate(
        &m,
        &InputRecord::new(&t, &x, &v, None),
        &SolverChoice::Auto,
        None,
    )
    .unwrap();
    let names: Vec<String> = m.outputs().into_iter().map(|(n, _)| n).collect();
    let k = |s: &str| names.iter().position(|n| n == s).unwrap();
    let (koil, kp) = (k("oil_volume"), k("power_dissipated"));
    // One series per output name.
    let (oil, power) = (&out.outputs[koil], &out.outputs[kp]);
    assert_eq!(oil.len(), t.len());
    for w_i in oil {
        assert!((w_i / m.oil_content() - 1.0).abs() < 1e-6);
    }
    let (mut loop_area, mut diss) = (0.0, 0.0);
    for i in n / 2..n {
        loop_area += 0.5 * (out.force[i] + out.force[i + 1]) * (x[i + 1] - x[i]);
        diss += 0.5 * (power[i] + power[i + 1]) * (t[i + 1] - t[i]);
    }
    assert!(loop_area > 10.0);
    assert!(
        (diss / loop_area - 1.0).abs() < 0.02,
        "{diss} vs {loop_area}"
    );
}

#[test]
fn jacobian_matches_finite_differences() {
    let m = Monotube::new(params(15.0)).unwrap();
    let rest = m.equilibrium_state(0.01);
    // Rebound and compression flow, the floating piston moving, near rest.
    let cases = [
        (0.01, 0.3, [rest[0] + 8e5, rest[1] - 1e5, rest[2], 0.02]),
        (
            0.01,
            -0.5,
            [rest[0] - 2e5, rest[1] + 6e5, rest[2] + 1e-3, -0.05],
        ),
        (
            -0.02,
            0.05,
            [rest[0] + 3e4, rest[1] + 1e3, rest[2] - 2e-3, 1e-3],
        ),
        (0.0, 0.0, rest),
    ];
    for (x, v, y) in cases {
        let input = ModelInput {
            t: 0.0,
            x,
            v,
            u: 0.0,
            taps: Default::default(),
        };
        let mut jac = [0.0; 16];
        assert!(m.jacobian(&input, &y, &mut jac));
        // Typical magnitudes of the states: entries compare as J_ij·ys_j, to
        // 1e-3 of the row's largest (a wrong term is off by its whole size; the
        // flow slope is a difference over 1e-6 of the drop, the reference one
        // over 1 Pa (`central_difference_jacobian` with the steps 1e-6·ys), and the lift tables are piecewise linear).
        let ys = [1e6, 1e6, 1e-2, 1e-1];
        let row_max: Vec<f64> = (0..4)
            .map(|i| {
                (0..4)
                    .map(|j| (jac[i * 4 + j] * ys[j]).abs())
                    .fold(0.0, f64::max)
            })
            .collect();
        let mut fd = [0.0; 16];
        central_difference_jacobian(&m, &input, &y, &ys, &mut fd);
        for j in 0..4 {
            for i in 0..4 {
                let (an, fd) = (jac[i * 4 + j], fd[i * 4 + j]);
                assert!(
                    ((an - fd) * ys[j]).abs() <= 1e-3 * row_max[i].max(1e-12),
                    "x = {x}, v = {v}, d f{i} / d y{j}: analytic {an:e}, differences {fd:e}"
                );
            }
        }
    }
}
