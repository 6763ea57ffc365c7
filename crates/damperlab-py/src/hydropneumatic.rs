//! Constructor of the seed 003 hydropneumatic twin-accumulator unit.

use crate::model::DamperModel;
use crate::param::to_py;
use damperlab_core::models::{DamperCurve, Hydropneumatic, HydropneumaticParams, ResponseParabola};
use pyo3::prelude::*;
use std::sync::Arc;

/// One damper's `(flow m^3/s, pressure_drop_closed Pa, pressure_drop_open Pa)`.
type DamperTables = (Vec<f64>, Vec<f64>, Vec<f64>);

fn curves(name: &str, t: DamperTables) -> PyResult<(DamperCurve, DamperCurve)> {
    let (flow, closed, open) = t;
    let flow_path = format!("{name}.flow");
    let c = DamperCurve::new(
        &flow_path,
        &format!("{name}.pressure_drop_closed"),
        flow.clone(),
        closed,
    )
    .map_err(to_py)?;
    let o = DamperCurve::new(
        &flow_path,
        &format!("{name}.pressure_drop_open"),
        flow,
        open,
    )
    .map_err(to_py)?;
    Ok((c, o))
}

/// Seed 003 semi-active hydropneumatic spring-damper unit. SI units: areas m^2,
/// pressures Pa absolute, volumes m^3, temperatures K, times s, flows m^3/s.
/// `accumulator_i = (gas_volume at static_pressure, thermal_time_constant,
/// oil_volume)`; `damper_i = (flow, pressure_drop_closed, pressure_drop_open)`
/// (damper 2 defaults to damper 1); `valve_response = (pressure_drop,
/// response_time)` points of the parabola (all three valves); `valve_3_loss_factor`
/// Pa*s^2/m^6. Control channels (`model.control_channels`): 0 `valve_3` (the `u` of
/// `simulate`, the record's `current`), 1 `bypass_1` and 2 `bypass_2` (`controls` of
/// `simulate`), each open when > 0.5; `bypass_1_open`/`bypass_2_open` are the
/// defaults of channels 1 and 2 when a run does not give them.
#[pyfunction]
#[pyo3(signature = (piston_area, static_pressure, accumulator_1, accumulator_2, damper_1, valve_3_loss_factor, valve_response, damper_2=None, bypass_1_open=true, bypass_2_open=true, bulk_modulus=1.5e9, vapour_pressure=1e3, ambient_temperature=293.15, atmospheric_pressure=101325.0))]
#[allow(clippy::too_many_arguments)]
pub fn hydropneumatic(
    piston_area: f64,
    static_pressure: f64,
    accumulator_1: (f64, f64, f64),
    accumulator_2: (f64, f64, f64),
    damper_1: DamperTables,
    valve_3_loss_factor: f64,
    valve_response: (Vec<f64>, Vec<f64>),
    damper_2: Option<DamperTables>,
    bypass_1_open: bool,
    bypass_2_open: bool,
    bulk_modulus: f64,
    vapour_pressure: f64,
    ambient_temperature: f64,
    atmospheric_pressure: f64,
) -> PyResult<DamperModel> {
    let (c1, o1) = curves("damper_1", damper_1.clone())?;
    let (c2, o2) = match damper_2 {
        Some(t) => curves("damper_2", t)?,
        None => curves("damper_1", damper_1)?,
    };
    let response = ResponseParabola::fit(&valve_response.0, &valve_response.1).map_err(to_py)?;
    let p = HydropneumaticParams {
        piston_area,
        static_pressure,
        gas_volume: [accumulator_1.0, accumulator_2.0],
        ambient_temperature,
        thermal_time_constant: [accumulator_1.1, accumulator_2.1],
        bulk_modulus,
        oil_volume: [accumulator_1.2, accumulator_2.2],
        damper_closed: [c1, c2],
        damper_open: [o1, o2],
        bypass_open: [bypass_1_open, bypass_2_open],
        valve_3_loss: valve_3_loss_factor,
        response,
        vapour_pressure,
        atmospheric_pressure,
    };
    Ok(DamperModel {
        inner: Arc::new(Hydropneumatic::new(p).map_err(to_py)?),
    })
}
