//! damperlab-fmu: any damperlab damper as an FMU, FMI 2.0 and FMI 3.0 co-simulation.
//!
//! A C-ABI shared library (`libdamperlab_fmu.so`) over `damperlab-core`, without
//! Python. The FMU it belongs to carries the damper's build sheet as
//! `resources/damper.toml`; instantiation reads it ([`sheet`]), checks the token
//! against it ([`token`]) and builds the model. Each instance is an independent
//! heap object (no global mutable state), so instances on different threads do
//! not interfere. Every entry point catches panics.
//!
//! - [`fmi2`]: the 34 functions of the FMI 2.0 co-simulation API;
//! - [`fmi3`]: the FMI 3.0 API (co-simulation; the model-exchange and
//!   scheduled-execution functions are exported and return `fmi3Error`);
//! - [`cosim`]: the slave both share (variables, state machine, step);
//! - [`stepper`]: allocation-free integration inside a communication step;
//! - [`glibc_compat`]: the glibc floor 2.28 of the shared library.

pub mod control_history;
pub mod cosim;
pub mod fmi2;
pub mod fmi3;
pub mod glibc_compat;
pub mod instance;
pub mod sheet;
pub mod sheet_adjustable;
pub mod sheet_bouc_wen;
pub mod sheet_hydropneumatic;
pub mod sheet_monotube;
pub mod sheet_twin_tube;
pub mod stepper;
pub mod token;
