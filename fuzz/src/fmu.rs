//! Every item of the FMU's crates the two fuzz targets use, in one place: the targets and the
//! rest of the harness import them from here, never from `hydraulic_damper` or `fmi_layer`
//! directly (the damper's C ABI and table from the damper's crate; the FMU-state bytes, machine
//! states and table types from the generic layer).

/// The FMU-state bytes (frame, header size, encode/decode) shared by both standards.
pub use fmi_layer::fmi2::state;
/// The interface and the state-machine states of an instance, and the FMU's log categories.
pub use fmi_layer::fmi2::{log_categories, Kind, Mode};
/// The value reference of FMI 3.0's independent variable `time`.
pub use fmi_layer::fmi3::TIME_VR;
/// The variable table types and the model trait.
pub use fmi_layer::model::table::{Causality, ModelInfo, Type, Variability, Variable};
pub use fmi_layer::model::Model;
/// The FMI 3.0 C ABI of the damper (the `fmi3*` functions).
pub use hydraulic_damper::exports3;
/// The FMI 2.0 C ABI of the damper (the `fmi2*` functions).
pub use hydraulic_damper::ffi;
/// The damper's variable table (FMI 2.0 lookups by value reference) and its parameters.
pub use hydraulic_damper::physics::Params;
pub use hydraulic_damper::variables;
/// The model, its instance type, the FMI 2.0 GUID and the FMI 3.0 instantiation token.
pub use hydraulic_damper::{guid, instantiation_token, Damper, Instance};
