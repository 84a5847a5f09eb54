//! The FMI 3.0 face of the generic FMI layer (Co-Simulation and Model Exchange): the state
//! machines as data ([`machine`]), the functions FMI 3.0 adds over the shared instance
//! ([`instance`]), and the C ABI as the [`export_fmi3!`](crate::export_fmi3) macro ([`ffi`], over
//! the C-ABI core [`crate::ffi_core`] it shares with FMI 2.0; with it,
//! the only `unsafe`). The model core, the validation, the FMU-state bytes and the variable
//! table are the ones the FMI 2.0 layer uses: an instance is `fmi2::Instance<M>` made with
//! [`FMI3`] as its standard ([`new_instance`]). This module depends on `fmi2`, never the reverse.
//!
//! Its unit tests need a model, so they live in a model crate of the workspace
//! (`fmu-src/src/layer_tests/fmi3/`).

#[allow(unsafe_code)]
pub mod ffi;
pub mod instance;
pub mod machine;

pub use instance::{
    instantiation_token, DependencyKind, CS_CAPABILITIES, ME_CAPABILITIES, TIME_VR,
};

use crate::fmi2::instance::{Instance, Logger};
use crate::fmi2::machine::{Face, Kind, Standard};
use crate::model::Model;

/// FMI 3.0's function names and allowed-state masks, for the shared instance.
pub static FMI3_FACE: Face = Face {
    label: "FMI 3.0",
    name: machine::name,
    allowed: machine::allowed,
};

/// The standard of an FMI 3.0 instance.
pub const FMI3: Standard = Standard::Other(&FMI3_FACE);

/// A new FMI 3.0 instance of model `M` (its GUID is the FMI 3.0 instantiation token).
pub fn new_instance<M: Model>(
    name: &str,
    kind: Kind,
    logger: Option<Box<dyn Logger>>,
    logging_on: bool,
    resource_location: Option<String>,
) -> Instance<M> {
    Instance::with_guid_in(
        FMI3,
        name,
        kind,
        logger,
        logging_on,
        resource_location,
        instantiation_token::<M>(),
    )
}
