//! Unit tests of the FMI 2.0 layer (`fmi_layer::fmi2`) with the damper.

mod state;
mod test_support;
mod tests;
mod tests_mutants;
