//! damperlab-core: the physics and numerics of automotive dampers.
//!
//! - [`components`]: physical parts shared by models (gas spring, friction);
//! - [`model`]: the [`model::DamperModel`] trait every damper model implements;
//! - [`models`]: the models (linear, lookup table, 4-quadrant piecewise);
//! - [`table`]: 1D tables with linear or monotone-cubic interpolation;
//! - [`integrators`]: the solver interface and the explicit solvers;
//! - [`engine`]: runs a model over a whole input record;
//! - [`param`]: validated parameters and the error that names the offending key.
//!
//! Sign convention: displacement and velocity are positive in extension (rebound),
//! force is positive in tension, so rebound force is positive and compression
//! force negative. Everything is in SI units.

pub mod components;
pub mod engine;
pub mod integrators;
pub mod model;
pub mod models;
pub mod node_index;
pub mod param;
pub mod table;
pub mod vehicle;

pub use engine::{simulate, simulate_range, InputRecord, SimulationOutput, SolverChoice};
pub use model::{
    checked_controls, ControlChannel, ControlTap, DamperModel, ModelInput, MAX_CONTROL_TAPS,
};
pub use param::ParamError;

/// Version of the core crate.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
