//! The Python handle of a built damper model.

use damperlab_core::DamperModel as CoreModel;
use pyo3::prelude::*;
use std::sync::Arc;

/// A damper model built from validated parameters. Create it with
/// `linear()`, `lookup()` or `quadrant()`; run it with `simulate()`.
#[pyclass(frozen, module = "damperlab._core")]
pub struct DamperModel {
    pub inner: Arc<dyn CoreModel>,
}

#[pymethods]
impl DamperModel {
    /// The model kind as named in build sheets.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }

    /// Number of internal states.
    #[getter]
    fn n_states(&self) -> usize {
        self.inner.n_states()
    }

    /// Names of the internal states.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.inner.state_names()
    }

    /// Internal outputs as (name, unit) pairs.
    #[getter]
    fn outputs(&self) -> Vec<(String, String)> {
        self.inner.outputs()
    }

    /// Whether the model reads the control input (valve current).
    #[getter]
    fn uses_control(&self) -> bool {
        self.inner.uses_control()
    }

    /// The control channels as (name, unit, default, description) tuples;
    /// channel 0 is `u` of `simulate`, the others its `controls`.
    #[getter]
    fn control_channels(&self) -> Vec<(String, String, f64, String)> {
        self.inner
            .control_channels()
            .into_iter()
            .map(|c| (c.name, c.unit, c.default, c.description))
            .collect()
    }

    fn __repr__(&self) -> String {
        format!(
            "DamperModel(kind='{}', n_states={})",
            self.inner.kind(),
            self.inner.n_states()
        )
    }
}
