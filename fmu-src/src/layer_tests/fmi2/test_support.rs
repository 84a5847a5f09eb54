//! Fixtures shared by the FMI 2.0 layer's unit tests (`tests.rs` and the files by concern): a logger
//! that collects the messages, and damper instances in their first states.

use crate::model::damper::Damper;
use fmi_layer::fmi2::instance::{Instance as Inst, Logger};
use fmi_layer::fmi2::machine::{Kind, Status};
use fmi_layer::model::table::{Type, Variability};
use fmi_layer::model::Model;
use std::sync::{Arc, Mutex};

pub type Instance = Inst<Damper>;

/// The messages logged so far: (status, category, message).
#[derive(Clone, Default)]
pub struct Collect(pub Arc<Mutex<Vec<(Status, String, String)>>>);

impl Logger for Collect {
    fn log(&self, _name: &str, status: Status, category: &str, message: &str) {
        self.0
            .lock()
            .unwrap()
            .push((status, category.into(), message.into()));
    }
}

impl Collect {
    /// The last message ("" if none).
    pub fn last(&self) -> String {
        self.0
            .lock()
            .unwrap()
            .last()
            .map(|m| m.2.clone())
            .unwrap_or_default()
    }
}

/// A fresh instance (logging off) and its logger.
pub fn new(kind: Kind) -> (Instance, Collect) {
    let log = Collect::default();
    let i = Instance::new("t", kind, Some(Box::new(log.clone())), false, None);
    (i, log)
}

/// An instance after initialization with the default parameters (Co-Simulation: StepComplete;
/// Model Exchange: event mode).
pub fn ready_kind(kind: Kind) -> (Instance, Collect) {
    let (mut i, log) = new(kind);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    (i, log)
}

pub fn tunable() -> &'static fmi_layer::model::table::Variable {
    Damper::INFO
        .variables
        .iter()
        .find(|v| v.variability == Variability::Tunable && v.ty == Type::Real)
        .expect("the damper has tunable Real parameters")
}
