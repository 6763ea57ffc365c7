//! Physical components shared by the damper models.

pub mod annular_gap;
pub mod bleed_disc;
pub mod bump_stop;
pub mod check_valve;
pub mod coulomb_friction;
pub mod coulomb_viscous;
pub mod flow_table;
pub mod gas_charge;
pub mod gas_spring;
pub mod lugre;
pub mod oil;
pub mod orifice;
pub mod shim_stack_beam;
pub mod valve_network;
pub mod valve_report_table;

pub use annular_gap::AnnularGap;
pub use bleed_disc::{BleedDisc, DiscOpening, HighSpeedDisc};
pub use bump_stop::{BumpStops, StopTable};
pub use check_valve::{CheckValve, CheckValveParams};
pub use coulomb_friction::CoulombFriction;
pub use coulomb_viscous::CoulombViscousFriction;
pub use flow_table::FlowTable;
pub use gas_charge::{PolytropicCharge, ThermalGas};
pub use gas_spring::GasSpring;
pub use lugre::{LuGre, LuGreParams};
pub use oil::{BulkModulus, CompressionLaw, FluidProperties, Oil, OilParams, VftViscosity};
pub use orifice::{LiftOpening, Orifice};
pub use shim_stack_beam::{ShimDisc, ShimStack, ShimStackParams, StackThickness};
pub use valve_network::{PartReport, ValveNetwork, ValvePart, ValveTopology};
pub use valve_report_table::ValveReportTable;
pub mod roark_plate;
pub mod shim_stack_force;
pub use roark_plate::{AnnularPlate, PlateResponse};
pub use shim_stack_force::{
    ForceMethodStack, ForceMethodStackParams, LiftTable, RigidBacking, ShimLayer, StackSolution,
};
