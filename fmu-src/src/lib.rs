//! HydraulicDamper: an FMI 2.0 Co-Simulation FMU of the passive hydraulic damper with
//! pressure-relief valves (see `shared/paper.md` and `README.md`).
//!
//! Layers: [`physics`] (pure formulas) ← [`instance`] (state machine, validation, FMU state)
//! ← `ffi` (the C ABI, the only module with `unsafe`). [`variables`] is the variable table that
//! both the instance and the `modelDescription` crate use.

#![deny(unsafe_code)]

/// The C ABI (also callable from Rust, for the fuzzer and the benchmarks).
#[allow(unsafe_code)]
pub mod ffi;
pub mod instance;
pub mod physics;
pub mod state;
pub mod uri;
pub mod variables;

/// The value reference that makes fmi2GetReal panic, to test the FFI panic guard.
#[cfg(feature = "panic-probe")]
pub const PANIC_PROBE_VR: u32 = 0xDEAD;
