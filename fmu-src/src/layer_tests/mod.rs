//! Unit tests of the generic FMI layer (crate `fmi-layer`) with the damper as its model: the
//! FMI 2.0 layer (`fmi2/`: both state machines, transactional setters, FMU states, derivatives,
//! Model Exchange events) and the FMI 3.0 face (`fmi3/`). They live here because the layer holds
//! no model.

mod fmi2;
mod fmi3;
