//! One FMU instance: the FMI 2.0 Co-Simulation and Model Exchange state machines over any model
//! core ([`Model`]), in safe Rust. Written once; each model and the FFI reuse it.
//!
//! Every FMI call goes through [`Instance::run`], which logs the call, checks the calling
//! sequence against the allowed-state masks of [`Func`](super::machine::Func) (the one place
//! where it is enforced), runs the body and turns a failure into a logged message and an escalated state
//! (fmi2Error → the Error state, fmi2Fatal → Fatal). Setters are transactional: a batch with one
//! bad value changes nothing. The hot paths (inputs, fmi2DoStep, outputs, Model Exchange stages)
//! are plain compares with cold, non-inlined failure paths and no allocation.
//!
//! This file holds the types, the construction and the accessors; the methods are split by
//! concern into `calls.rs` (the calling sequence and logging, the lifecycle), `variables.rs`
//! (variable access), `derivatives.rs`, `co_simulation.rs`, `model_exchange.rs` and
//! `fmu_state.rs`.

use super::machine::{Kind, Mode, Standard, Status};
use super::state::Snapshot;
use crate::model::Model;

mod calls;
mod co_simulation;
mod derivatives;
mod fmu_state;
mod model_exchange;
mod variables;

/// The layer's log categories before the model's own: their bit is their index.
pub const STATUS_CATEGORIES: &[(&str, &str)] = &[
    (
        "logStatusWarning",
        "Messages of calls that return fmi2Warning",
    ),
    ("logStatusError", "Messages of calls that return fmi2Error"),
    ("logStatusFatal", "Messages of calls that return fmi2Fatal"),
];
/// After the model's categories.
pub const CALL_CATEGORIES: &[(&str, &str)] = &[
    ("logCalls", "Every FMI function call"),
    (
        "logTunableChanges",
        "Each change of a tunable parameter after initialization",
    ),
    ("logAll", "All of the above"),
];

/// Every log category of model `M` (name, description), in the order of the XML.
pub fn log_categories<M: Model>() -> Vec<(&'static str, &'static str)> {
    STATUS_CATEGORIES
        .iter()
        .chain(M::INFO.log_categories)
        .chain(CALL_CATEGORIES)
        .copied()
        .collect()
}

/// A log category: a status category, the model's `i`-th, or the calls.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    StatusWarning,
    StatusError,
    StatusFatal,
    Model(u8),
    Calls,
    Tunables,
}

const STATUS_BITS: u32 = 0b111;

impl Category {
    fn bit<M: Model>(self) -> u32 {
        1 << self.index::<M>()
    }
    fn index<M: Model>(self) -> usize {
        match self {
            Category::StatusWarning => 0,
            Category::StatusError => 1,
            Category::StatusFatal => 2,
            Category::Model(i) => 3 + usize::from(i),
            Category::Calls => 3 + M::INFO.log_categories.len(),
            Category::Tunables => 4 + M::INFO.log_categories.len(),
        }
    }
    pub fn name<M: Model>(self) -> &'static str {
        let i = self.index::<M>();
        let n = M::INFO.log_categories.len();
        if i < 3 {
            STATUS_CATEGORIES[i].0
        } else if i < 3 + n {
            M::INFO.log_categories[i - 3].0
        } else {
            CALL_CATEGORIES[i - 3 - n].0
        }
    }
}

fn debug_bits<M: Model>() -> u32 {
    let n = M::INFO.log_categories.len() + CALL_CATEGORIES.len() - 1;
    ((1u32 << n) - 1) << 3
}

/// Where log messages go: the importer's logger callback (see `ffi`), or a test's collector.
pub trait Logger: Send {
    fn log(&self, instance_name: &str, status: Status, category: &str, message: &str);
}

/// Why a call failed: the status to return and a message (the function name is added).
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    pub status: Status,
    pub message: String,
}

impl Failure {
    #[cold]
    pub fn error(message: impl Into<String>) -> Failure {
        Failure {
            status: Status::Error,
            message: message.into(),
        }
    }
    #[cold]
    pub fn discard(message: impl Into<String>) -> Failure {
        Failure {
            status: Status::Discard,
            message: message.into(),
        }
    }
}

pub(crate) type Res<T> = Result<T, Failure>;

/// The outputs of fmi2NewDiscreteStates (fmi2EventInfo).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventInfo {
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub nominals_of_continuous_states_changed: bool,
    pub values_of_continuous_states_changed: bool,
    pub next_event_time: Option<f64>,
}

/// The capability flags of <CoSimulation>, all of which the layer implements.
pub const CS_CAPABILITIES: &[(&str, bool)] = &[
    ("needsExecutionTool", false),
    ("canHandleVariableCommunicationStepSize", true),
    ("canInterpolateInputs", true),
    ("canRunAsynchronuously", false),
    ("canBeInstantiatedOnlyOncePerProcess", false),
    ("canNotUseMemoryManagementFunctions", true),
    ("canGetAndSetFMUstate", true),
    ("canSerializeFMUstate", true),
    ("providesDirectionalDerivative", true),
];

/// The capability flags of <ModelExchange>.
pub const ME_CAPABILITIES: &[(&str, bool)] = &[
    ("needsExecutionTool", false),
    ("completedIntegratorStepNotNeeded", true),
    ("canBeInstantiatedOnlyOncePerProcess", false),
    ("canNotUseMemoryManagementFunctions", true),
    ("canGetAndSetFMUstate", true),
    ("canSerializeFMUstate", true),
    ("providesDirectionalDerivative", true),
];

/// The GUID of model `M`'s FMI 2.0 FMU: a 128-bit FNV-1a hash of its interface (variable table,
/// capabilities of both interfaces), so it changes exactly when the interface changes.
pub fn guid<M: Model>() -> String {
    let mut extra = String::from("fmi2\n");
    for (name, on) in CS_CAPABILITIES {
        extra.push_str(&format!("cs.{name}={on}\n"));
    }
    for (name, on) in ME_CAPABILITIES {
        extra.push_str(&format!("me.{name}={on}\n"));
    }
    crate::model::table::guid_of(&crate::model::table::interface_text(M::INFO, &extra))
}

/// The modes in which the input fast path may run (parameters checked, inputs validated).
const FAST_MODES: u16 = (1 << Mode::StepComplete as u16)
    | (1 << Mode::EventMode as u16)
    | (1 << Mode::ContinuousTimeMode as u16);

/// The bits of `Instance::hot` (see `Instance::hot_bits`).
const HOT_IO: u8 = 1;
const HOT_STEP: u8 = 2;
const HOT_CT: u8 = 4;

/// A heap cell whose address is an FMU-state handle and which holds that address, so that an
/// importer that passes the handle where the standard wants a pointer to it (fmi2FreeFMUstate)
/// reads the same handle. 16-byte aligned, so handles look like any aligned pointer.
#[repr(C, align(16))]
#[derive(Debug)]
pub struct HandleCell(usize);

impl HandleCell {
    fn new() -> Box<HandleCell> {
        let mut b = Box::new(HandleCell(0));
        b.0 = b.address();
        b
    }
    /// The handle: the cell's address (its content may be overwritten by a misusing importer).
    fn address(&self) -> usize {
        self as *const HandleCell as usize
    }
}

pub struct Instance<M: Model> {
    name: String,
    /// The standard this instance serves (calling-sequence masks and function names).
    std: Standard,
    kind: Kind,
    /// This build's GUID (FMI 3.0: instantiation token), computed once (it tags serialized FMU
    /// states).
    guid: String,
    logger: Option<Box<dyn Logger>>,
    log_mask: u32,
    mode: Mode,
    time: f64,
    stop_time: Option<f64>,
    /// Which hot paths may serve a call (`HOT_*` bits): a function of `mode`, `log_mask`, `std`
    /// and `stop_time`, recomputed by [`Instance::refresh_hot`] whenever one of them changes
    /// (they change only through `set_mode`, `set_stop_time` and `set_debug_logging`), so that
    /// a hot path tests one byte.
    hot: u8,
    model: M,
    resource_location: Option<String>,
    /// FMU states owned by this instance, each with the cell whose address is its handle.
    states: Vec<Option<(Box<HandleCell>, Snapshot<M>)>>,
}

impl<M: Model> Instance<M> {
    pub fn new(
        name: &str,
        kind: Kind,
        logger: Option<Box<dyn Logger>>,
        logging_on: bool,
        resource_location: Option<String>,
    ) -> Instance<M> {
        Self::with_guid(
            name,
            kind,
            logger,
            logging_on,
            resource_location,
            guid::<M>(),
        )
    }

    /// An FMI 2.0 instance with the GUID already computed (fmi2Instantiate has it).
    pub fn with_guid(
        name: &str,
        kind: Kind,
        logger: Option<Box<dyn Logger>>,
        logging_on: bool,
        resource_location: Option<String>,
        guid: String,
    ) -> Instance<M> {
        Self::with_guid_in(
            Standard::Fmi2,
            name,
            kind,
            logger,
            logging_on,
            resource_location,
            guid,
        )
    }

    /// An instance of standard `std` (FMI 3.0: `crate::fmi3::new_instance`) whose GUID or
    /// instantiation token is `guid`.
    pub fn with_guid_in(
        std: Standard,
        name: &str,
        kind: Kind,
        logger: Option<Box<dyn Logger>>,
        logging_on: bool,
        resource_location: Option<String>,
        guid: String,
    ) -> Instance<M> {
        let mut i = Instance {
            name: name.to_string(),
            std,
            kind,
            guid,
            logger,
            log_mask: if logging_on {
                STATUS_BITS | debug_bits::<M>()
            } else {
                STATUS_BITS
            },
            mode: Mode::Instantiated,
            time: 0.0,
            stop_time: None,
            hot: 0,
            model: M::start(),
            resource_location,
            states: Vec::new(),
        };
        i.model.set_discrete_tracking(true);
        i.refresh_hot();
        i
    }

    pub fn mode(&self) -> Mode {
        self.mode
    }
    pub fn kind(&self) -> Kind {
        self.kind
    }
    pub fn standard(&self) -> Standard {
        self.std
    }
    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn guid(&self) -> &str {
        &self.guid
    }
    pub fn resource_location(&self) -> Option<&str> {
        self.resource_location.as_deref()
    }
    pub fn model(&self) -> &M {
        &self.model
    }
    /// The model, for the FMI 3.0 face's own functions (`crate::fmi3::instance`).
    pub(crate) fn model_mut(&mut self) -> &mut M {
        &mut self.model
    }
    pub(crate) fn set_mode(&mut self, m: Mode) {
        self.mode = m;
        self.refresh_hot();
    }
    fn set_stop_time(&mut self, stop: Option<f64>) {
        self.stop_time = stop;
        self.refresh_hot();
    }

    /// The `hot` byte of the current mode, log mask, standard and stop time. Neither calls nor
    /// events logged (a hot path makes no messages: an event is only acknowledged), and:
    /// - `HOT_IO`: a state after initialization in which both standards allow setting
    ///   continuous inputs and getting outputs (`FAST_MODES`; anything else takes the general
    ///   path, which checks the calling sequence of the instance's standard);
    /// - `HOT_STEP`: FMI 2.0 Co-Simulation between steps, without a stop time (FMI 3.0 steps
    ///   through its own entry point);
    /// - `HOT_CT`: Model Exchange's continuous-time mode.
    fn hot_bits(&self) -> u8 {
        if self.log_mask & Self::hot_log_mask() != 0 {
            return 0;
        }
        let mut h = 0;
        if self.mode.bit() & FAST_MODES != 0 {
            h |= HOT_IO;
        }
        if self.mode == Mode::StepComplete && self.std == Standard::Fmi2 && self.stop_time.is_none()
        {
            h |= HOT_STEP;
        }
        if self.mode == Mode::ContinuousTimeMode {
            h |= HOT_CT;
        }
        h
    }
    fn refresh_hot(&mut self) {
        self.hot = self.hot_bits();
    }
    /// `true` when the `hot` byte is that of the current state (for tests and the fuzzer: it
    /// must hold after every call).
    pub fn hot_is_current(&self) -> bool {
        self.hot == self.hot_bits()
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn stop_time(&self) -> Option<f64> {
        self.stop_time
    }
}
