//! Unit tests of the FMI 3.0 face (`fmi_layer::fmi3`) with the damper.

mod tests;
mod tests_mutants;
