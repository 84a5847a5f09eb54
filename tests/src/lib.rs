//! Importer tests of the HydraulicDamper FMU.
//!
//! This crate has no library code of its own; its integration tests live in
//! `tests/rust/` and load `target/fmu/HydraulicDamper.fmu` through independent
//! FMI importers (the `fmi` crate, and `fmi-sim` via `scripts/fmi-sim-check.sh`).
