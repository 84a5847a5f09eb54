//! The generic FMI layer: FMI 2.0 and FMI 3.0 Co-Simulation and Model Exchange written once over
//! any model core. It holds no model; a model crate implements [`model::Model`] for its core,
//! declares its variable table with the types of [`model::table`], and writes its C ABI with
//! [`export_fmi2!`] and [`export_fmi3!`] (they refer to this crate by `$crate` paths, so the model
//! crate needs only this crate as dependency).
//!
//! Layers, each importing only the ones before it:
//! - [`model`]: what the layer needs from a model core — the [`model::Model`] trait and the
//!   variable-table types ([`model::table`]), no FMI in them;
//! - [`fmi2`]: the FMI 2.0 layer (state machines, instance, FMU state, the C ABI as the
//!   [`export_fmi2!`] macro);
//! - [`fmi3`]: the FMI 3.0 face over the same generic instance (its own state machines and
//!   names; the C ABI as the [`export_fmi3!`] macro);
//! - [`ffi_core`]: the C-ABI core both export macros call (the panic guard, argument checks,
//!   arrays, instance and FMU-state handles, text). With the two `ffi` modules, the only `unsafe`.

#![deny(unsafe_code)]

#[allow(unsafe_code)]
pub mod ffi_core;
pub mod fmi2;
pub mod fmi3;
pub mod model;

/// The C types of the FMI 2.0 and 3.0 headers (for a model crate's tests and benchmarks; the
/// export macros reach them through `fmi2::ffi::prelude` and `fmi3::ffi::prelude`).
pub use fmi_sys;

/// The value reference that makes fmi2GetReal panic, to test the FFI panic guard (feature
/// `panic-probe`, never in a released FMU).
#[cfg(feature = "panic-probe")]
pub const PANIC_PROBE_VR: u32 = 0xDEAD;
