//! `simulate`: one call runs a model over a whole record, in Rust, with the GIL released.

use crate::model::DamperModel;
use crate::param::SimulationError;
use damperlab_core::integrators::SolverSettings;
use damperlab_core::{InputRecord, SimulationOutput, SolverChoice};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The solver named by the Python arguments. `rk4_default_step` is the RK4 step
/// when `step` is not given (None: RK4 needs `step`).
pub(crate) fn solver_choice(
    solver: &str,
    rtol: f64,
    atol: f64,
    step: Option<f64>,
    max_steps: Option<u64>,
    rk4_default_step: Option<f64>,
) -> PyResult<SolverChoice> {
    let defaults = SolverSettings::default();
    let max_steps = max_steps.unwrap_or(defaults.max_steps);
    match solver {
        "auto" if max_steps == defaults.max_steps => Ok(SolverChoice::Auto),
        "auto" => Ok(SolverChoice::DormandPrince(SolverSettings {
            rtol,
            atol,
            max_steps,
            ..defaults
        })),
        "rk4" => match step.or(rk4_default_step) {
            Some(h) => Ok(SolverChoice::Rk4 { h }),
            None => Err(SimulationError::new_err("solver 'rk4' needs step (s)")),
        },
        "dopri5" => Ok(SolverChoice::DormandPrince(SolverSettings {
            rtol,
            atol,
            h_max: step.unwrap_or(f64::INFINITY),
            max_steps,
            ..defaults
        })),
        "radau5" => Ok(SolverChoice::Radau5(SolverSettings {
            rtol,
            atol,
            h_max: step.unwrap_or(f64::INFINITY),
            max_steps,
            ..defaults
        })),
        other => Err(SimulationError::new_err(format!(
            "solver: '{other}' must be one of 'auto', 'rk4', 'dopri5', 'radau5'"
        ))),
    }
}

/// The model's own solver (`"auto"`) with the tolerances that were given.
fn auto_with_tolerances(
    model: &dyn damperlab_core::DamperModel,
    rtol: Option<f64>,
    atol: Option<f64>,
    max_steps: Option<u64>,
) -> SolverChoice {
    let with = |mut s: SolverSettings| {
        s.rtol = rtol.unwrap_or(s.rtol);
        s.atol = atol.unwrap_or(s.atol);
        s.max_steps = max_steps.unwrap_or(s.max_steps);
        s
    };
    match model.default_solver() {
        SolverChoice::Radau5(s) => SolverChoice::Radau5(with(s)),
        SolverChoice::DormandPrince(s) => SolverChoice::DormandPrince(with(s)),
        SolverChoice::Auto => SolverChoice::DormandPrince(with(SolverSettings::default())),
        fixed @ SolverChoice::Rk4 { .. } => fixed,
    }
}

/// Runs `model` over the sampled record (t in s, x in m, v in m/s, u in A).
/// `rtol`/`atol` default to the model's own (solver `"auto"`) or 1e-6/1e-9.
/// `controls` gives the model's further control channels (1, 2, ... of
/// `model.control_channels`), each as long as `t`; missing ones hold their
/// default.
///
/// `start`/`stop` restrict the run (and its outputs) to samples `start..stop`
/// while the whole record stays readable (for control dead times).
/// Returns a dict: `force` (ndarray, N), `outputs` ({name: ndarray}),
/// `final_state` (ndarray), `solver` (str) and `stats` (dict of counters).
#[pyfunction]
#[pyo3(signature = (model, t, x, v, u=None, solver="auto", rtol=None, atol=None, step=None, initial_state=None, start=0, stop=None, max_steps=None, controls=None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    model: &DamperModel,
    t: PyReadonlyArray1<'py, f64>,
    x: PyReadonlyArray1<'py, f64>,
    v: PyReadonlyArray1<'py, f64>,
    u: Option<PyReadonlyArray1<'py, f64>>,
    solver: &str,
    rtol: Option<f64>,
    atol: Option<f64>,
    step: Option<f64>,
    initial_state: Option<Vec<f64>>,
    start: usize,
    stop: Option<usize>,
    max_steps: Option<u64>,
    controls: Option<Vec<PyReadonlyArray1<'py, f64>>>,
) -> PyResult<Bound<'py, PyDict>> {
    let choice = match (solver, rtol, atol) {
        ("auto", Some(_), _) | ("auto", _, Some(_)) => {
            auto_with_tolerances(model.inner.as_ref(), rtol, atol, max_steps)
        }
        _ => solver_choice(
            solver,
            rtol.unwrap_or(1e-6),
            atol.unwrap_or(1e-9),
            step,
            max_steps,
            None,
        )?,
    };
    let t = t.as_slice()?;
    let x = x.as_slice()?;
    let v = v.as_slice()?;
    let u = match &u {
        Some(a) => Some(a.as_slice()?),
        None => None,
    };
    let controls = controls.unwrap_or_default();
    let extra: Vec<&[f64]> = controls
        .iter()
        .map(|a| a.as_slice())
        .collect::<Result<_, _>>()?;
    let m = model.inner.clone();
    let rec = InputRecord {
        t,
        x,
        v,
        u,
        extra_controls: &extra,
    };
    let stop = stop.unwrap_or(t.len());
    let result: Result<SimulationOutput, String> = py.detach(|| {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            damperlab_core::simulate_range(
                m.as_ref(),
                &rec,
                start,
                stop,
                &choice,
                initial_state.as_deref(),
            )
        }))
        .map_err(|_| {
            "internal error: the core panicked (please report this with the input)".to_string()
        })?
        .map_err(|e| e.to_string())
    });
    let out = result.map_err(SimulationError::new_err)?;
    let dict = PyDict::new(py);
    dict.set_item("force", PyArray1::from_vec(py, out.force))?;
    let outputs = PyDict::new(py);
    for ((name, _unit), values) in model.inner.outputs().into_iter().zip(out.outputs) {
        outputs.set_item(name, PyArray1::from_vec(py, values))?;
    }
    dict.set_item("outputs", outputs)?;
    dict.set_item("final_state", PyArray1::from_vec(py, out.final_state))?;
    dict.set_item("solver", out.solver)?;
    let stats = PyDict::new(py);
    stats.set_item("accepted", out.stats.accepted)?;
    stats.set_item("rejected", out.stats.rejected)?;
    stats.set_item("rhs_evals", out.stats.rhs_evals)?;
    stats.set_item("jacobian_evals", out.stats.jacobian_evals)?;
    stats.set_item("factorizations", out.stats.factorizations)?;
    dict.set_item("stats", stats)?;
    Ok(dict)
}
