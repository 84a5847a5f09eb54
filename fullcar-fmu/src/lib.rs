//! FullCarBody: an FMI 2.0 Co-Simulation and Model Exchange FMU of the rig's full car
//! (`rig/quartercar/vehicle.py`, `FullCar`: 7 DOF, body heave, pitch and roll and four wheels)
//! with the four damper forces as inputs, on the generic FMI layer (no FMI code of its own: the
//! `fmi2*` functions come from the layer's `export_fmi2!`).
//!
//! - [`variables`]: the variable table (value references, units, ranges, dependencies);
//! - [`model`]: the full car as a model core of the layer;
//! - `exports`: this cdylib's `fmi2*` symbols (feature `export`, on by default).
//!
//! Coupled to four `HydraulicDamper.fmu` instances (per corner s_rel_*, v_rel_* → damper → f_*),
//! e.g. in the SSP package `ssp/FullCar.ssd` (docs/ssp.md).

#![deny(unsafe_code)]

/// The generic FMI layer: the only path into it (switch the dependency here).
pub use fmi_layer as layer;

pub mod model;
pub mod variables;

pub use model::{FullCar, Params};

#[cfg(feature = "export")]
layer::export_fmi2!(exports, crate::model::FullCar);

/// The GUID of the full car's FMI 2.0 FMU.
pub fn guid() -> String {
    layer::fmi2::guid::<FullCar>()
}
