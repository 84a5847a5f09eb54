//! HydraulicDamper: FMI 2.0 and FMI 3.0 Co-Simulation and Model Exchange FMUs of the passive hydraulic
//! damper with pressure-relief valves (see `docs/model.md` and `README.md`), on the generic FMI
//! layer of the crate `fmi-layer` (the `Model` trait, the table types, the FMI 2.0 and 3.0 layers
//! and their export macros).
//!
//! - [`model`]: the damper's model core with no FMI in it ([`model::damper`]: physics, variable
//!   table, the model as a [`fmi_layer::model::Model`]);
//! - [`exports`], [`exports3`]: this cdylib's 44 `fmi2*` and 75 `fmi3*` symbols, for the damper
//!   ([`fmi_layer::export_fmi2!`], [`fmi_layer::export_fmi3!`]);
//! - the unit tests of the generic layer with the damper as its model (`src/layer_tests/`).

#![deny(unsafe_code)]

pub mod model;

#[cfg(test)]
mod layer_tests;

/// The damper's physics.
pub use model::damper::physics;
/// The damper's variable table (re-exported: build-fmu hands it to the `modelDescription` crate).
pub use model::damper::variables;

/// The model this library exports.
pub type Damper = model::damper::Damper;
/// An FMI 2.0 instance of the damper.
pub type Instance = fmi_layer::fmi2::Instance<Damper>;

#[cfg(feature = "export")]
fmi_layer::export_fmi2!(exports, crate::model::damper::Damper);
#[cfg(feature = "export")]
fmi_layer::export_fmi3!(exports3, crate::model::damper::Damper);
/// The exported C functions, callable from Rust (for the fuzzer and the benchmarks).
#[cfg(feature = "export")]
pub use exports as ffi;

/// The GUID of the damper's FMI 2.0 FMU.
pub fn guid() -> String {
    fmi_layer::fmi2::guid::<Damper>()
}

/// The instantiation token of the damper's FMI 3.0 FMU.
pub fn instantiation_token() -> String {
    fmi_layer::fmi3::instantiation_token::<Damper>()
}
