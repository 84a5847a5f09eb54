//! Unit tests of the FMI 3.0 face (`fmi_layer::fmi3`) with the damper: `tests.rs` (the state
//! tables, names, refusals, array lengths, FMU states across standards) and, by what they check,
//! `instantiation.rs`, `variables.rs`, `input_checks.rs`.

mod input_checks;
mod instantiation;
mod test_support;
mod tests;
mod variables;
