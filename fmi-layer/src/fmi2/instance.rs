//! One FMU instance: the FMI 2.0 Co-Simulation and Model Exchange state machines over any model
//! core ([`Model`]), in safe Rust. Written once; each model and the FFI reuse it.
//!
//! Every FMI call goes through [`Instance::run`], which logs the call, checks the calling
//! sequence against the allowed-state masks of [`Func`] (the one place where it is enforced),
//! runs the body and turns a failure into a logged message and an escalated state
//! (fmi2Error → the Error state, fmi2Fatal → Fatal). Setters are transactional: a batch with one
//! bad value changes nothing. The hot paths (inputs, fmi2DoStep, outputs, Model Exchange stages)
//! are plain compares with cold, non-inlined failure paths and no allocation.

use super::machine::{Func, Kind, Mode, Standard, Status};
use super::state::{self, Snapshot};
use crate::model::table::{Causality, Type, Variability, Variable};
use crate::model::{Model, MAX_INPUTS};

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

/// What the input hot path did ([`Instance::try_set_real_hot`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HotSet {
    /// The inputs are set.
    Done,
    /// Not a call for the hot path (its state, variables or values): nothing has changed; the
    /// general path takes the call as it was made.
    Declined,
    /// The model refused the inputs (outside its domain, or outputs that overflow): nothing
    /// has changed. `x` holds every input of `Model::INPUTS` as the call would have left them
    /// (the values it names, the current values of the others), so that the general path
    /// called with `Model::INPUTS` and `x` ends in the same state with the same message as
    /// with the call's own arguments, and the C entry point need not keep those arguments
    /// across the model's work.
    Refused([f64; MAX_INPUTS]),
}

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

    // ---- logging and the call wrapper --------------------------------------------------

    pub fn log(&self, status: Status, cat: Category, message: &str) {
        if self.log_mask & cat.bit::<M>() == 0 {
            return;
        }
        if let Some(l) = &self.logger {
            l.log(&self.name, status, cat.name::<M>(), message);
        }
    }

    /// Logs a failure of `func` and escalates the state: fmi2Error → Error, fmi2Fatal → Fatal.
    #[cold]
    #[inline(never)]
    pub fn fail(&mut self, func: Func, f: Failure) -> Status {
        let cat = match f.status {
            Status::Fatal => Category::StatusFatal,
            Status::Error => Category::StatusError,
            _ => Category::StatusWarning,
        };
        self.log(
            f.status,
            cat,
            &format!("{}: {}", func.name_in(self.std), f.message),
        );
        match f.status {
            Status::Fatal => self.set_mode(Mode::Fatal),
            Status::Error if self.mode != Mode::Fatal => self.set_mode(Mode::Error),
            _ => {}
        }
        f.status
    }

    #[cold]
    fn warn(&self, func: Func, message: &str) -> Status {
        self.log(
            Status::Warning,
            Category::StatusWarning,
            &format!("{}: {}", func.name_in(self.std), message),
        );
        Status::Warning
    }

    /// The one place where the calling sequence is enforced.
    #[inline]
    pub fn check_state(&self, func: Func) -> Res<()> {
        if func.allowed_in(self.std, self.kind) & self.mode.bit() != 0 {
            Ok(())
        } else {
            Err(self.state_error(func))
        }
    }

    #[cold]
    #[inline(never)]
    fn state_error(&self, func: Func) -> Failure {
        match func.interface() {
            Some(k) if k != self.kind => Failure::error(format!(
                "is a {} function, but this instance was instantiated for {}; use the {} interface",
                k.name(),
                self.kind.name(),
                self.kind.name()
            )),
            _ => Failure::error(format!(
                "not allowed in state {:?} (illegal call sequence)",
                self.mode
            )),
        }
    }

    #[inline(always)]
    fn log_call(&self, func: Func) {
        if self.log_mask & Category::Calls.bit::<M>() != 0 {
            self.log(Status::Ok, Category::Calls, func.name_in(self.std));
        }
    }

    #[inline]
    pub(crate) fn run<T>(
        &mut self,
        func: Func,
        body: impl FnOnce(&mut Self) -> Res<T>,
    ) -> Result<T, Status> {
        self.log_call(func);
        let r = self.check_state(func).and_then(|()| body(self));
        r.map_err(|f| self.fail(func, f))
    }

    #[inline]
    pub(crate) fn run_status(
        &mut self,
        func: Func,
        body: impl FnOnce(&mut Self) -> Res<Status>,
    ) -> Status {
        self.run(func, body).unwrap_or_else(|s| s)
    }

    /// Logs the model's events (discrete-state changes) since the last report.
    #[inline]
    pub(crate) fn report_events(&mut self) {
        if self.model.has_event() {
            if M::INFO.log_categories.is_empty()
                || self.log_mask & Category::Model(0).bit::<M>() == 0
            {
                // Not logged: only remember that the change was seen.
                self.model.acknowledge_events();
            } else {
                self.report_events_cold();
            }
        }
    }

    #[cold]
    #[inline(never)]
    fn report_events_cold(&mut self) {
        let cat = Category::Model(0);
        if !M::INFO.log_categories.is_empty()
            && self.log_mask & cat.bit::<M>() != 0
            && self.logger.is_some()
        {
            for m in self.model.describe_events(self.time) {
                self.log(Status::Ok, cat, &m);
            }
        }
        self.model.acknowledge_events();
    }

    // ---- lifecycle ------------------------------------------------------------------------

    pub fn set_debug_logging(&mut self, on: bool, categories: &[Option<String>]) -> Status {
        let status = self.run_status(Func::SetDebugLogging, |me| {
            let mut status = Status::Ok;
            let all = log_categories::<M>();
            let every = (1u32 << (all.len() - 1)) - 1;
            let mut set = |mask: u32| {
                if on {
                    me.log_mask |= mask
                } else {
                    me.log_mask &= !mask
                }
            };
            if categories.is_empty() {
                set(debug_bits::<M>());
                return Ok(status);
            }
            let mut unknown = Vec::new();
            for c in categories {
                match c.as_deref() {
                    Some("logAll") => set(every),
                    Some(name) => match all[..all.len() - 1].iter().position(|(n, _)| *n == name) {
                        Some(i) => set(1 << i),
                        None => unknown.push(name.to_string()),
                    },
                    None => unknown.push("NULL".into()),
                }
            }
            if !unknown.is_empty() {
                let known: Vec<&str> = all.iter().map(|(n, _)| *n).collect();
                status = me.warn(
                    Func::SetDebugLogging,
                    &format!(
                        "unknown log categories {unknown:?} ignored; allowed: {}",
                        known.join(", ")
                    ),
                );
            }
            Ok(status)
        });
        // The log mask may have changed: the hot paths serve no call that is to be logged.
        self.refresh_hot();
        status
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        self.run_status(Func::SetupExperiment, |me| {
            me.apply_experiment(tolerance, start, stop)?;
            Ok(Status::Ok)
        })
    }

    /// Checks and stores the experiment (fmi2SetupExperiment; FMI 3.0: the arguments of
    /// fmi3EnterInitializationMode).
    pub(crate) fn apply_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Res<()> {
        {
            let me = self;
            if !start.is_finite() {
                return Err(Failure::error(format!(
                    "startTime = {start} must be finite"
                )));
            }
            if let Some(stop) = stop {
                if !(stop.is_finite() && stop >= start) {
                    return Err(Failure::error(format!(
                        "stopTime = {stop} must be finite and >= startTime = {start}"
                    )));
                }
            }
            if let Some(t) = tolerance {
                if !(t.is_finite() && t > 0.0) {
                    return Err(Failure::error(format!(
                        "tolerance = {t} must be finite and > 0"
                    )));
                }
            }
            me.time = start;
            me.model.set_time(start);
            me.set_stop_time(stop);
            Ok(())
        }
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        self.run_status(Func::EnterInitializationMode, |me| {
            me.set_mode(Mode::InitializationMode);
            Ok(Status::Ok)
        })
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        self.run_status(Func::ExitInitializationMode, |me| {
            let mut c = me.model;
            c.set_discrete_tracking(true);
            c.check_parameters().map_err(Failure::error)?;
            c.check_inputs().map_err(Failure::error)?;
            if me.kind == Kind::ModelExchange {
                // From here on the discrete states change only at event updates.
                c.set_discrete_tracking(false);
                c.check_inputs().map_err(Failure::error)?;
            }
            me.model = c;
            me.report_events();
            me.set_mode(match me.kind {
                Kind::CoSimulation => Mode::StepComplete,
                Kind::ModelExchange => Mode::EventMode,
            });
            Ok(Status::Ok)
        })
    }

    pub fn terminate(&mut self) -> Status {
        self.run_status(Func::Terminate, |me| {
            me.set_mode(Mode::Terminated);
            Ok(Status::Ok)
        })
    }

    pub fn reset(&mut self) -> Status {
        self.run_status(Func::Reset, |me| {
            me.model = M::start();
            me.model.set_discrete_tracking(true);
            me.time = 0.0;
            me.set_stop_time(None);
            me.set_mode(Mode::Instantiated);
            Ok(Status::Ok)
        })
    }

    /// Called by fmi2FreeInstance / fmi3FreeInstance before the instance is dropped (logs the
    /// call).
    pub fn free(&mut self) {
        self.log_call(Func::FreeInstance);
    }

    // ---- getters and setters --------------------------------------------------------------

    #[inline]
    pub(crate) fn variable(vr: u32, ty: Type) -> Res<&'static Variable> {
        match M::INFO.lookup(vr) {
            Some(v) if v.ty == ty => Ok(v),
            other => Err(Self::variable_error(vr, ty, other)),
        }
    }

    #[cold]
    #[inline(never)]
    fn variable_error(vr: u32, ty: Type, v: Option<&Variable>) -> Failure {
        match v {
            None => Failure::error(format!("unknown value reference {vr}")),
            Some(v) => Failure::error(format!(
                "value reference {vr} ({}) is a {} variable, not {}",
                v.name,
                v.ty.as_str(),
                ty.as_str()
            )),
        }
    }

    /// The log categories a hot path cannot serve (it makes no messages): the calls, and the
    /// model's events (its first category) if it has categories.
    #[inline(always)]
    fn hot_log_mask() -> u32 {
        let events = if M::INFO.log_categories.is_empty() {
            0
        } else {
            Category::Model(0).bit::<M>()
        };
        Category::Calls.bit::<M>() | events
    }

    /// Neither calls nor events logged, and a state after initialization: the hot paths of
    /// the inputs and outputs may skip the general wrapper (`HOT_IO`, see `hot_bits`).
    #[inline(always)]
    fn fast(&self) -> bool {
        self.hot & HOT_IO != 0
    }

    /// The hot path of fmi2GetReal: the model's cached outputs, no call logging, after
    /// initialization. `false` sends the call to the general path (inputs, parameters, outputs
    /// computed on request, errors with their messages). Allocation-free and panic-free: the C
    /// entry point calls it outside its panic guard.
    #[inline(always)]
    pub fn try_get_real_hot(&mut self, vrs: &[u32], out: &mut [f64]) -> bool {
        if !self.fast() {
            return false;
        }
        for (o, &vr) in out.iter_mut().zip(vrs) {
            match self.model.cached_real(vr) {
                Some(x) => *o = x,
                None => return false,
            }
        }
        true
    }

    /// fmi2GetReal: the hot path, or the general path.
    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        if vrs.len() <= out.len() && self.try_get_real_hot(vrs, out) {
            return Status::Ok;
        }
        self.get_real_general(vrs, out)
    }

    #[inline(never)]
    fn get_real_general(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        self.run_status(Func::GetReal, |me| {
            #[cfg(feature = "panic-probe")]
            if vrs.first() == Some(&crate::PANIC_PROBE_VR) {
                panic!("deliberate panic probe (feature panic-probe)");
            }
            // On a copy: a call that fails part-way changes nothing (no discrete-state event reported).
            let mut c = me.model;
            for (o, &vr) in out.iter_mut().zip(vrs) {
                *o = match c.cached_real(vr) {
                    Some(x) => x,
                    None => {
                        let v = Self::variable(vr, Type::Real)?;
                        c.get_real(v).map_err(Failure::error)?
                    }
                };
            }
            me.model = c;
            me.report_events();
            Ok(Status::Ok)
        })
    }

    /// One Real by the general path (no event report: the caller reports once at the end).
    #[inline(never)]
    pub(crate) fn real_slow(&mut self, vr: u32) -> Res<f64> {
        let v = Self::variable(vr, Type::Real)?;
        self.model.get_real(v).map_err(Failure::error)
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.run_status(Func::GetInteger, |me| {
            for (o, &vr) in out.iter_mut().zip(vrs) {
                let v = Self::variable(vr, Type::Integer)?;
                *o = me.model.get_integer(v).map_err(Failure::error)?;
            }
            me.report_events();
            Ok(Status::Ok)
        })
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Status {
        self.run_status(Func::GetBoolean, |me| {
            for (o, &vr) in out.iter_mut().zip(vrs) {
                let v = Self::variable(vr, Type::Boolean)?;
                *o = me.model.get_boolean(v).map_err(Failure::error)?;
            }
            Ok(Status::Ok)
        })
    }

    /// There are no String variables: any value reference is an error; none is OK.
    pub fn get_string(&mut self, vrs: &[u32]) -> Status {
        self.run_status(Func::GetString, |_| match vrs.first() {
            Some(vr) => Err(Failure::error(format!(
                "value reference {vr}: the model has no String variables"
            ))),
            None => Ok(Status::Ok),
        })
    }

    pub fn set_string(&mut self, vrs: &[u32]) -> Status {
        self.run_status(Func::SetString, |_| match vrs.first() {
            Some(vr) => Err(Failure::error(format!(
                "value reference {vr}: the model has no String variables"
            ))),
            None => Ok(Status::Ok),
        })
    }

    /// May `v` be set now? Inputs: whenever the function is allowed; fixed parameters: only
    /// before fmi2ExitInitializationMode; tunable parameters also between steps (Co-Simulation)
    /// and in event mode (Model Exchange); outputs and calculated parameters: never.
    pub(crate) fn check_settable(&self, v: &Variable) -> Res<()> {
        let before_init = matches!(self.mode, Mode::Instantiated | Mode::InitializationMode);
        match (v.causality, v.variability) {
            (Causality::Input, _) => Ok(()),
            (Causality::Parameter, _) if before_init => Ok(()),
            (Causality::Parameter, Variability::Tunable)
                if matches!(self.mode, Mode::StepComplete | Mode::EventMode) =>
            {
                Ok(())
            }
            (Causality::Parameter, Variability::Tunable) => Err(Failure::error(format!(
                "parameter {} is tunable: it can be set in the Instantiated and InitializationMode states, between steps (Co-Simulation) and in event mode (Model Exchange), not in state {:?}",
                v.name, self.mode
            ))),
            (Causality::Parameter, _) => Err(Failure::error(format!(
                "parameter {} is fixed: it can be set only in the Instantiated and InitializationMode states (now {:?})",
                v.name, self.mode
            ))),
            _ => Err(Failure::error(format!(
                "variable {} has causality {} and cannot be set",
                v.name,
                v.causality.as_str()
            ))),
        }
    }

    #[cold]
    fn range_error(v: &Variable, x: f64) -> Failure {
        Failure::error(format!(
            "{} {} = {} is outside its allowed range {}{}",
            v.causality.as_str(),
            v.name,
            x,
            v.range.describe(),
            v.unit.map(|u| format!(" (unit {u})")).unwrap_or_default()
        ))
    }

    /// Applies a candidate model after validating it; nothing changes on failure.
    fn commit(&mut self, mut c: M) -> Res<Status> {
        if self.mode.initialized() {
            c.check_parameters().map_err(Failure::error)?;
            c.check_inputs().map_err(Failure::error)?;
            if self.log_mask & Category::Tunables.bit::<M>() != 0 {
                self.log_tunable_changes(&c);
            }
        }
        self.model = c;
        self.report_events();
        Ok(Status::Ok)
    }

    /// Logs each tunable parameter whose value differs between the model and `c`.
    #[cold]
    fn log_tunable_changes(&self, c: &M) {
        let (mut old, mut new) = (self.model, *c);
        for v in M::INFO.variables {
            if v.causality != Causality::Parameter || v.variability != Variability::Tunable {
                continue;
            }
            let (a, b) = match v.ty {
                Type::Real => (old.get_real(v), new.get_real(v)),
                Type::Integer => (
                    old.get_integer(v).map(f64::from),
                    new.get_integer(v).map(f64::from),
                ),
                Type::Boolean => (
                    old.get_boolean(v).map(|x| f64::from(u8::from(x))),
                    new.get_boolean(v).map(|x| f64::from(u8::from(x))),
                ),
            };
            if let (Ok(a), Ok(b)) = (a, b) {
                if a.to_bits() != b.to_bits() {
                    self.log(
                        Status::Ok,
                        Category::Tunables,
                        &format!(
                            "t = {} s: tunable parameter {} changed from {a} to {b}{}",
                            self.time,
                            v.name,
                            v.unit.map(|u| format!(" {u}")).unwrap_or_default()
                        ),
                    );
                }
            }
        }
    }

    /// The hot path of fmi2SetReal: continuous inputs only, no call logging, after
    /// initialization. Allocation-free and panic-free: the C entry point calls it outside its
    /// panic guard. Nothing has changed unless it answers [`HotSet::Done`].
    #[inline(always)]
    pub fn try_set_real_hot(&mut self, vrs: &[u32], vals: &[f64]) -> HotSet {
        if !self.fast() || vrs.len() > MAX_INPUTS {
            return HotSet::Declined;
        }
        // The model validates the values (finite, in its domain) in `try_set_inputs`.
        let mut x = [0.0; MAX_INPUTS];
        if vrs == M::INPUTS {
            // Every input in the table's order (the usual call): no mapping.
            for (slot, &v) in x.iter_mut().zip(vals) {
                *slot = v;
            }
        } else {
            x = self.model.inputs();
            for (&vr, &v) in vrs.iter().zip(vals) {
                // Each value: a repeated reference must not hide a NaN behind a later valid
                // value.
                if !v.is_finite() {
                    return HotSet::Declined;
                }
                match M::input_index(vr).and_then(|i| x.get_mut(i)) {
                    Some(slot) => *slot = v,
                    None => return HotSet::Declined,
                }
            }
        }
        if !self.model.try_set_inputs(&x) {
            return HotSet::Refused(x);
        }
        // Events are not logged here (`fast`): only acknowledged.
        self.model.acknowledge_events();
        HotSet::Done
    }

    /// fmi2SetReal: the hot path, or the general path.
    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], vals: &[f64]) -> Status {
        if vrs.len() <= vals.len() {
            match self.try_set_real_hot(vrs, vals) {
                HotSet::Done => return Status::Ok,
                HotSet::Refused(x) => return self.set_real_general(M::INPUTS, &x),
                HotSet::Declined => {}
            }
        }
        self.set_real_general(vrs, vals)
    }

    #[inline(never)]
    fn set_real_general(&mut self, vrs: &[u32], vals: &[f64]) -> Status {
        self.run_status(Func::SetReal, |me| {
            let mut c = me.model;
            for (&vr, &x) in vrs.iter().zip(vals) {
                let v = Self::variable(vr, Type::Real)?;
                me.check_settable(v)?;
                if !v.range.contains(x) {
                    return Err(Self::range_error(v, x));
                }
                c.set_real(v, x);
            }
            me.commit(c)
        })
    }

    pub fn set_integer(&mut self, vrs: &[u32], vals: &[i32]) -> Status {
        self.run_status(Func::SetInteger, |me| {
            let mut c = me.model;
            for (&vr, &x) in vrs.iter().zip(vals) {
                let v = Self::variable(vr, Type::Integer)?;
                me.check_settable(v)?;
                if !v.range.contains(f64::from(x)) {
                    return Err(Failure::error(format!(
                        "parameter {} = {} is outside its allowed range {}",
                        v.name,
                        x,
                        v.range.describe()
                    )));
                }
                c.set_integer(v, x);
            }
            me.commit(c)
        })
    }

    pub fn set_boolean(&mut self, vrs: &[u32], vals: &[bool]) -> Status {
        self.run_status(Func::SetBoolean, |me| {
            let mut c = me.model;
            for (&vr, &x) in vrs.iter().zip(vals) {
                let v = Self::variable(vr, Type::Boolean)?;
                me.check_settable(v)?;
                c.set_boolean(v, x);
            }
            me.commit(c)
        })
    }

    /// Every parameter of a model in its table range (as the setters enforce).
    fn check_param_ranges(m: &mut M) -> Result<(), String> {
        for v in M::INFO.variables {
            if v.causality != Causality::Parameter {
                continue;
            }
            let x = match v.ty {
                Type::Real => m.get_real(v)?,
                Type::Integer => f64::from(m.get_integer(v)?),
                Type::Boolean => continue,
            };
            if !v.range.contains(x) {
                return Err(format!(
                    "parameter {} = {} is outside its allowed range {}",
                    v.name,
                    x,
                    v.range.describe()
                ));
            }
        }
        Ok(())
    }

    // ---- derivatives ----------------------------------------------------------------------

    /// The partial derivatives ∂unknown_i/∂known_j (row-major, `unknowns.len()` rows), after
    /// checking that the knowns are inputs (Model Exchange: or continuous states) and the
    /// unknowns Real outputs or state derivatives. Shared by the directional (FMI 2.0 and 3.0)
    /// and adjoint (FMI 3.0) derivatives.
    pub(crate) fn partials(&mut self, unknowns: &[u32], knowns: &[u32]) -> Res<Vec<f64>> {
        let me = self;
        let mut kv: Vec<&'static Variable> = Vec::with_capacity(knowns.len());
        for &vr in knowns {
            let v = Self::variable(vr, Type::Real)?;
            let is_state = M::INFO.states.iter().any(|(s, _)| *s == v.vr);
            let allowed =
                v.causality == Causality::Input || (is_state && me.kind == Kind::ModelExchange);
            if !allowed {
                return Err(Failure::error(format!(
                    "known {} is not an input{}; the knowns must be inputs{}",
                    v.name,
                    if me.kind == Kind::ModelExchange {
                        " or a continuous state"
                    } else {
                        ""
                    },
                    if me.kind == Kind::ModelExchange {
                        " or continuous states"
                    } else {
                        ""
                    }
                )));
            }
            kv.push(v);
        }
        let mut jac = Vec::with_capacity(unknowns.len() * knowns.len());
        let mut m = me.model;
        for &vr in unknowns {
            let v = Self::variable(vr, Type::Real)?;
            if v.causality != Causality::Output && v.derivative_of.is_none() {
                return Err(Failure::error(format!(
                    "unknown {} is not an output; the unknowns must be Real outputs or state derivatives",
                    v.name
                )));
            }
            for k in &kv {
                jac.push(m.partial(v, k).map_err(Failure::error)?);
            }
        }
        Ok(jac)
    }

    /// Checks that seeds are finite.
    pub(crate) fn check_seeds(vrs: &[u32], seeds: &[f64]) -> Res<()> {
        for (&vr, &x) in vrs.iter().zip(seeds) {
            if !x.is_finite() {
                let name = M::INFO.lookup(vr).map(|v| v.name).unwrap_or("?");
                return Err(Failure::error(format!(
                    "seed for {name} (value reference {vr}) = {x} must be finite"
                )));
            }
        }
        Ok(())
    }

    /// Σ_j jac[i][j]·seed[j] into `out`, refusing overflow (nothing is written on failure).
    /// Public for the layer's unit tests, which run in a model crate.
    pub fn contract(
        jac: &[f64],
        rows: &[u32],
        seed: &[f64],
        transpose: bool,
        out: &mut [f64],
    ) -> Res<()> {
        let (nr, nc) = if transpose {
            (out.len(), seed.len())
        } else {
            (rows.len(), seed.len())
        };
        let mut vals = Vec::with_capacity(nr);
        for i in 0..nr {
            let mut x = 0.0;
            for (j, s) in seed.iter().enumerate().take(nc) {
                let p = if transpose {
                    jac[j * nr + i]
                } else {
                    jac[i * nc + j]
                };
                x = if j == 0 { p * s } else { x + p * s };
            }
            if !x.is_finite() {
                return Err(Failure::error(format!(
                    "the derivative (row {i}) overflows for the seeds given"
                )));
            }
            vals.push(x);
        }
        out.copy_from_slice(&vals);
        Ok(())
    }

    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dknown: &[f64],
        out: &mut [f64],
    ) -> Status {
        self.run_status(Func::GetDirectionalDerivative, |me| {
            Self::check_seeds(knowns, dknown)?;
            let jac = me.partials(unknowns, knowns)?;
            Self::contract(&jac, unknowns, dknown, false, out)?;
            Ok(Status::Ok)
        })
    }

    // ---- co-simulation --------------------------------------------------------------------

    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        vals: &[f64],
    ) -> Status {
        self.run_status(Func::SetRealInputDerivatives, |me| {
            let mut c = me.model;
            let max = M::INFO.max_input_derivative_order;
            for ((&vr, &order), &x) in vrs.iter().zip(orders).zip(vals) {
                let v = Self::variable(vr, Type::Real)?;
                if v.causality != Causality::Input {
                    return Err(Failure::error(format!(
                        "{} is not an input; derivatives can be set only for the inputs",
                        v.name
                    )));
                }
                if !(1..=max).contains(&order) {
                    return Err(Failure::error(format!(
                        "order {order} of the derivative of {} is outside the allowed range [1, {max}]",
                        v.name
                    )));
                }
                if !x.is_finite() {
                    return Err(Failure::error(format!(
                        "derivative of order {order} of {} = {x} must be finite",
                        v.name
                    )));
                }
                c.set_input_derivative(v, order, x)
                    .map_err(Failure::error)?;
            }
            me.model = c;
            Ok(Status::Ok)
        })
    }

    pub fn get_real_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        out: &mut [f64],
    ) -> Status {
        self.run_status(Func::GetRealOutputDerivatives, |me| {
            let mut vals = Vec::with_capacity(vrs.len());
            let max = M::INFO.max_output_derivative_order;
            let mut m = me.model;
            for (&vr, &order) in vrs.iter().zip(orders) {
                let v = Self::variable(vr, Type::Real)?;
                if v.causality != Causality::Output {
                    return Err(Failure::error(format!(
                        "{} is not an output; derivatives are available for the Real outputs only",
                        v.name
                    )));
                }
                if !(1..=max).contains(&order) {
                    return Err(Failure::error(format!(
                        "order {order} of the derivative of {} is outside the allowed range [1, {max}]",
                        v.name
                    )));
                }
                vals.push(m.output_derivative(v, order).map_err(Failure::error)?);
            }
            out.copy_from_slice(&vals);
            Ok(Status::Ok)
        })
    }

    /// The hot path of fmi2DoStep: FMI 2.0 Co-Simulation between steps, no call logging, the
    /// importer's time equal to the FMU's, no stop time, and a model that steps without work to
    /// report (held inputs). `false` sends the call to the general path, which makes the
    /// messages; nothing has changed then. Allocation-free and panic-free: the C entry point
    /// calls it outside its panic guard.
    #[inline(always)]
    pub fn try_do_step_hot(&mut self, t: f64, h: f64) -> bool {
        // FMI 2.0 Co-Simulation between steps, no stop time (`HOT_STEP`, see `hot_bits`).
        if self.hot & HOT_STEP == 0 {
            return false;
        }
        let end = t + h;
        // t equal to the FMU's (finite) time, h >= 0 (not NaN): end >= t, so `end < inf` is
        // `end.is_finite()` here.
        if t == self.time && h >= 0.0 && end < f64::INFINITY && self.model.try_step_held(h) {
            self.time = end;
            // Events are not logged here: only acknowledged.
            self.model.acknowledge_events();
            return true;
        }
        false
    }

    /// fmi2DoStep: the hot path, or the general path.
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        if self.try_do_step_hot(t, h) {
            return Status::Ok;
        }
        self.do_step_general(t, h)
    }

    #[inline(never)]
    fn do_step_general(&mut self, t: f64, h: f64) -> Status {
        self.run_status(Func::DoStep, |me| {
            let time = me.time;
            let tol = 1e-9 * t.abs().max(time.abs()).max(1.0);
            let end = t + h;
            let ok = t.is_finite()
                && h >= 0.0
                && end.is_finite()
                && (t - time).abs() <= tol
                && me.stop_time.is_none_or(|s| end <= s + tol);
            if !ok {
                return Err(me.step_error(t, h));
            }
            me.model.step(h).map_err(Failure::error)?;
            me.time = end;
            me.report_events();
            Ok(Status::Ok)
        })
    }

    #[cold]
    #[inline(never)]
    fn step_error(&self, t: f64, h: f64) -> Failure {
        let time = self.time;
        if !(t.is_finite() && h.is_finite() && h >= 0.0) {
            return Failure::error(format!(
                "currentCommunicationPoint = {t} and communicationStepSize = {h} must be finite, the step size >= 0"
            ));
        }
        let tol = 1e-9 * t.abs().max(time.abs()).max(1.0);
        if (t - time).abs() > tol {
            return Failure::error(format!(
                "currentCommunicationPoint = {t} s but the FMU is at t = {time} s"
            ));
        }
        if !(t + h).is_finite() {
            return Failure::error(format!(
                "the step from t = {t} s by {h} s overflows the time"
            ));
        }
        let stop = self.stop_time.unwrap_or(f64::INFINITY);
        Failure::error(format!(
            "the step would end at t = {} s, beyond stopTime = {stop} s",
            t + h
        ))
    }

    pub fn cancel_step(&mut self) -> Status {
        self.run_status(Func::CancelStep, |_| Ok(Status::Ok))
    }

    /// fmi2GetStatus(fmi2DoStepStatus) and fmi2GetStringStatus(fmi2PendingStatus) only make
    /// sense after fmi2Pending, which this FMU never returns: fmi2Discard, as the standard says
    /// for status information that is not available.
    pub fn get_status_unavailable(&mut self, func: Func, kind: &str) -> Status {
        self.run_status(func, |me| {
            let f = Failure::discard(format!(
                "status kind {kind} is not available: fmi2DoStep runs synchronously and never returns fmi2Pending"
            ));
            Ok(me.fail(func, f))
        })
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&mut self) -> Result<f64, Status> {
        self.run(Func::GetRealStatus, |me| Ok(me.time))
    }

    /// fmi2GetBooleanStatus(fmi2Terminated): the slave never asks to terminate.
    pub fn terminated_status(&mut self) -> Result<bool, Status> {
        self.run(Func::GetBooleanStatus, |_| Ok(false))
    }

    /// A status call with a kind outside the enum.
    pub fn bad_status_kind(&mut self, func: Func, kind: i64) -> Status {
        self.run_status(func, |_| {
            Err(Failure::error(format!(
                "unknown or unsupported status kind {kind} for this function"
            )))
        })
    }

    // ---- model exchange -------------------------------------------------------------------

    pub fn enter_event_mode(&mut self) -> Status {
        self.run_status(Func::EnterEventMode, |me| {
            me.set_mode(Mode::EventMode);
            Ok(Status::Ok)
        })
    }

    /// The event update: the discrete states take the values the inputs imply.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, Status> {
        self.run(Func::NewDiscreteStates, |me| {
            let mut c = me.model;
            c.update_discrete();
            c.check_inputs().map_err(Failure::error)?;
            me.model = c;
            me.report_events();
            Ok(EventInfo::default())
        })
    }

    pub fn enter_continuous_time_mode(&mut self) -> Status {
        self.run_status(Func::EnterContinuousTimeMode, |me| {
            me.set_mode(Mode::ContinuousTimeMode);
            Ok(Status::Ok)
        })
    }

    /// fmi2CompletedIntegratorStep: (enterEventMode, terminateSimulation); the FMU has no step
    /// events and never asks to terminate.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), Status> {
        self.run(Func::CompletedIntegratorStep, |_| Ok((false, false)))
    }

    /// The hot path of fmi2SetTime: continuous-time mode, no call logging, a finite time.
    /// `false` sends the call to the general path; nothing has changed then. Allocation-free
    /// and panic-free (the C entry point calls it outside its panic guard).
    #[inline(always)]
    pub fn try_set_time_hot(&mut self, t: f64) -> bool {
        if self.hot & HOT_CT != 0 && t.is_finite() {
            self.time = t;
            self.model.set_time(t);
            return true;
        }
        false
    }

    /// The hot paths of fmi2GetDerivatives and fmi2GetEventIndicators: continuous-time mode, no
    /// call logging, the model's array length, values the model has cached. `false` sends the
    /// call to the general path. Allocation-free and panic-free.
    #[inline(always)]
    pub fn try_get_derivatives_hot(&mut self, dx: &mut [f64]) -> bool {
        self.hot & HOT_CT != 0
            && dx.len() == M::INFO.states.len()
            && self.model.try_get_derivatives(dx)
    }

    /// See [`Instance::try_get_derivatives_hot`].
    #[inline(always)]
    pub fn try_get_event_indicators_hot(&mut self, z: &mut [f64]) -> bool {
        self.hot & HOT_CT != 0
            && z.len() == M::INFO.event_indicators
            && self.model.try_get_event_indicators(z)
    }

    #[inline]
    pub fn set_time(&mut self, t: f64) -> Status {
        self.run_status(Func::SetTime, |me| {
            if !t.is_finite() {
                return Err(Failure::error(format!("time = {t} must be finite")));
            }
            me.time = t;
            me.model.set_time(t);
            Ok(Status::Ok)
        })
    }

    #[cold]
    fn count_error(what: &str, n: usize, want: usize) -> Failure {
        let of = if what == "ni" {
            "event indicators (numberOfEventIndicators in modelDescription.xml)"
        } else {
            "continuous states (the <Derivatives> of modelDescription.xml)"
        };
        Failure::error(format!("{what} = {n}, but the model has {want} {of}"))
    }

    fn check_nx(n: usize) -> Res<()> {
        let want = M::INFO.states.len();
        if n == want {
            Ok(())
        } else {
            Err(Self::count_error("nx", n, want))
        }
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        self.run_status(Func::SetContinuousStates, |me| {
            Self::check_nx(x.len())?;
            let mut c = me.model;
            c.set_states(x).map_err(Failure::error)?;
            me.model = c;
            Ok(Status::Ok)
        })
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Status {
        self.run_status(Func::GetContinuousStates, |me| {
            Self::check_nx(x.len())?;
            me.model.get_states(x);
            Ok(Status::Ok)
        })
    }

    pub fn get_nominals(&mut self, x: &mut [f64]) -> Status {
        self.run_status(Func::GetNominalsOfContinuousStates, |_| {
            Self::check_nx(x.len())?;
            for (o, (_, nominal)) in x.iter_mut().zip(M::INFO.states) {
                *o = *nominal;
            }
            Ok(Status::Ok)
        })
    }

    #[inline]
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Status {
        self.run_status(Func::GetDerivatives, |me| {
            Self::check_nx(dx.len())?;
            me.model.get_derivatives(dx).map_err(Failure::error)?;
            Ok(Status::Ok)
        })
    }

    #[inline]
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Status {
        self.run_status(Func::GetEventIndicators, |me| {
            let want = M::INFO.event_indicators;
            if z.len() != want {
                return Err(Self::count_error("ni", z.len(), want));
            }
            me.model.get_event_indicators(z).map_err(Failure::error)?;
            Ok(Status::Ok)
        })
    }

    // ---- FMU state --------------------------------------------------------------------------

    fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            kind: self.kind,
            mode: self.mode,
            time: self.time,
            stop_time: self.stop_time,
            model: self.model,
        }
    }

    fn position(&self, handle: usize) -> Option<usize> {
        self.states
            .iter()
            .position(|s| s.as_ref().is_some_and(|(cell, _)| cell.address() == handle))
    }

    fn slot(&self, handle: usize) -> Res<&Snapshot<M>> {
        self.position(handle)
            .and_then(|i| self.states[i].as_ref())
            .map(|(_, snap)| snap)
            .ok_or_else(|| {
                Failure::error(format!(
                    "FMU state {handle:#x} is not a live state of this instance (freed, or from another instance)"
                ))
            })
    }

    /// Is `handle` a live FMU state of this instance?
    pub fn is_live_state(&self, handle: usize) -> bool {
        handle != 0 && self.position(handle).is_some()
    }

    fn store(&mut self, existing: Option<usize>, snap: Snapshot<M>) -> Res<usize> {
        match existing {
            Some(h) => {
                self.slot(h)?;
                if let Some(i) = self.position(h) {
                    if let Some((_, s)) = self.states[i].as_mut() {
                        *s = snap;
                    }
                }
                Ok(h)
            }
            None => {
                let cell = HandleCell::new();
                let h = cell.address();
                match self.states.iter().position(|s| s.is_none()) {
                    Some(i) => self.states[i] = Some((cell, snap)),
                    None => self.states.push(Some((cell, snap))),
                }
                Ok(h)
            }
        }
    }

    /// fmi2GetFMUstate: a new state (handle `None`) or an update of a live one.
    pub fn get_fmu_state(&mut self, existing: Option<usize>) -> Result<usize, Status> {
        self.run(Func::GetFMUstate, |me| {
            let snap = me.snapshot();
            me.store(existing, snap)
        })
    }

    pub fn set_fmu_state(&mut self, handle: usize) -> Status {
        self.run_status(Func::SetFMUstate, |me| {
            let snap = *me.slot(handle)?;
            me.model = snap.model;
            me.time = snap.time;
            me.set_stop_time(snap.stop_time);
            me.set_mode(snap.mode);
            Ok(Status::Ok)
        })
    }

    pub fn free_fmu_state(&mut self, handle: usize) -> Status {
        self.run_status(Func::FreeFMUstate, |me| {
            me.slot(handle)?;
            if let Some(i) = me.position(handle) {
                me.states[i] = None;
            }
            Ok(Status::Ok)
        })
    }

    pub fn serialized_size(&mut self, handle: usize) -> Result<usize, Status> {
        self.run(Func::SerializedFMUstateSize, |me| {
            me.slot(handle)?;
            Ok(state::size::<M>())
        })
    }

    pub fn serialize(&mut self, handle: usize, out: &mut [u8]) -> Status {
        self.run_status(Func::SerializeFMUstate, |me| {
            let bytes = state::encode(me.slot(handle)?, &me.guid);
            if out.len() < bytes.len() {
                return Err(Failure::error(format!(
                    "buffer of {} bytes is too small: the serialized state takes {} bytes ({})",
                    out.len(),
                    bytes.len(),
                    Func::SerializedFMUstateSize.name_in(me.std)
                )));
            }
            out[..bytes.len()].copy_from_slice(&bytes);
            Ok(Status::Ok)
        })
    }

    /// Decodes a blob and checks it as the setters would have: the interface, every parameter in
    /// its range, and after initialization the whole parameter set and the inputs.
    pub fn decode_state(&self, bytes: &[u8]) -> Result<Snapshot<M>, String> {
        let mut snap = state::decode::<M>(bytes, &self.guid)?;
        if snap.kind != self.kind {
            return Err(format!(
                "serialized state is of a {} instance; this instance is {}",
                snap.kind.name(),
                self.kind.name()
            ));
        }
        // Only states this standard has (every one of them allows freeing the instance): FMI
        // 3.0 has no StepFailed or StepCanceled.
        if Func::FreeInstance.allowed_in(self.std, self.kind) & snap.mode.bit() == 0 {
            return Err(format!(
                "serialized state is in the state {:?}, which {} {} instances do not have",
                snap.mode,
                match self.std {
                    Standard::Fmi2 => "FMI 2.0",
                    Standard::Other(face) => face.label,
                },
                self.kind.name()
            ));
        }
        let mut m = snap.model;
        Self::check_param_ranges(&mut m).map_err(|e| format!("serialized state: {e}"))?;
        // Before and during initialization, and in the Error state (reachable from there), only
        // the per-parameter ranges hold; after initialization the whole set and the inputs do.
        if snap.mode.initialized() {
            m.check_parameters()
                .map_err(|e| format!("serialized state: {e}"))?;
            m.check_inputs()
                .map_err(|e| format!("serialized state: {e}"))?;
        }
        snap.model = m;
        Ok(snap)
    }

    pub fn deserialize(&mut self, bytes: &[u8], existing: Option<usize>) -> Result<usize, Status> {
        self.run(Func::DeSerializeFMUstate, |me| {
            let snap = me.decode_state(bytes).map_err(Failure::error)?;
            me.store(existing, snap)
        })
    }

    /// Number of live FMU states (for tests and leak checks).
    pub fn live_states(&self) -> usize {
        self.states.iter().filter(|s| s.is_some()).count()
    }
}
