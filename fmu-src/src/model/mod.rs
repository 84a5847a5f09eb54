//! The damper's model core: its physics with no FMI in it (the FMI layer, crate `fmi-layer`,
//! carries it through the [`fmi_layer::model::Model`] trait).

pub mod damper;
