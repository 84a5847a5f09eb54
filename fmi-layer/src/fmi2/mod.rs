//! The FMI 2.0 layer, written once over any [`Model`](crate::model::Model):
//! [`machine`] (the Co-Simulation and Model Exchange state machines as data) ←
//! [`state`] (FMU states as plain, portable bytes) ← [`instance`] (dispatch from the variable
//! table, validation, status escalation, logging) ← [`ffi`] (the C ABI over the C-ABI core
//! [`crate::ffi_core`]; with it, the only `unsafe`).
//!
//! Its unit tests need a model, so they live in a model crate of the workspace
//! (`fmu-src/src/layer_tests/fmi2/`).

#[allow(unsafe_code)]
pub mod ffi;
pub mod instance;
pub mod machine;
pub mod state;
pub mod uri;

pub use instance::{guid, log_categories, Instance, CS_CAPABILITIES, ME_CAPABILITIES};
pub use machine::{Func, Kind, Mode, Status};
