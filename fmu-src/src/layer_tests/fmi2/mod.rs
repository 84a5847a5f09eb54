//! Unit tests of the FMI 2.0 layer (`fmi_layer::fmi2`) with the damper, by what they check.

mod calling_sequence;
mod co_simulation;
mod derivatives;
mod fmu_state;
mod instantiation;
mod logging;
mod model_exchange;
mod test_support;
mod tests;
mod variable_access;
