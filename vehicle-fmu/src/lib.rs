//! QuarterCarBody: an FMI 2.0 Co-Simulation and Model Exchange FMU of a quarter-car body and
//! wheel (the paper's eq. 16) with the damper force as an input, the second model on the
//! generic FMI layer, the crate `fmi-layer` (no FMI code of its own: the 44 `fmi2*` functions
//! come from [`fmi_layer::export_fmi2!`]; it does not depend on the damper's crate).
//!
//! - [`variables`]: the variable table (value references, units, ranges, dependencies);
//! - [`model`]: the quarter car as a [`fmi_layer::model::Model`];
//! - [`exports`]: this cdylib's `fmi2*` symbols (feature `export`, on by default).
//!
//! Coupled to `HydraulicDamper.fmu` (s_rel, v_rel → damper → f), e.g. in the SSP package
//! `ssp/QuarterCar.ssd` (docs/ssp.md).

#![deny(unsafe_code)]

pub mod model;
pub mod variables;

pub use model::{Params, QuarterCar};

#[cfg(feature = "export")]
fmi_layer::export_fmi2!(exports, crate::model::QuarterCar);

/// The GUID of the vehicle's FMI 2.0 FMU.
pub fn guid() -> String {
    fmi_layer::fmi2::guid::<QuarterCar>()
}
