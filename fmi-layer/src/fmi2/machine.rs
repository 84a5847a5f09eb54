//! The FMI 2.0 state machines of Co-Simulation (section 4.2.4 of the standard) and Model
//! Exchange (section 3.2.3) as data: one allowed-state mask per function and interface.

/// The tables of a further FMI standard that the shared instance consults: its function names
/// and its allowed-state masks (FMI 3.0 gives its own in `crate::fmi3`, which depends on this
/// module and not the reverse).
#[derive(Debug)]
pub struct Face {
    pub label: &'static str,
    pub name: fn(Func) -> &'static str,
    pub allowed: fn(Func, Kind) -> u16,
}

/// Which FMI standard an instance serves: the calling-sequence masks and the function names
/// differ, everything else is shared.
#[derive(Debug, Clone, Copy)]
pub enum Standard {
    Fmi2,
    Other(&'static Face),
}

impl PartialEq for Standard {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Standard::Fmi2, Standard::Fmi2) => true,
            (Standard::Other(a), Standard::Other(b)) => std::ptr::eq(*a, *b),
            _ => false,
        }
    }
}

impl Eq for Standard {}

/// fmi2Status (and fmi3Status: the same values), in the C enum's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// Which interface an instance was instantiated for (fmi2Type).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    ModelExchange = 0,
    CoSimulation = 1,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::ModelExchange => "Model Exchange",
            Kind::CoSimulation => "Co-Simulation",
        }
    }
}

/// The states of both state machines (StartAndEnd is "no instance"; stepInProgress never
/// occurs because fmi2DoStep always runs synchronously).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
    EventMode,
    ContinuousTimeMode,
}

impl Mode {
    pub const ALL: [Mode; 10] = [
        Mode::Instantiated,
        Mode::InitializationMode,
        Mode::StepComplete,
        Mode::StepFailed,
        Mode::StepCanceled,
        Mode::Terminated,
        Mode::Error,
        Mode::Fatal,
        Mode::EventMode,
        Mode::ContinuousTimeMode,
    ];
    #[inline]
    pub fn bit(self) -> u16 {
        1 << (self as u16)
    }
    pub fn code(self) -> u8 {
        self as u8
    }
    pub fn from_code(c: u8) -> Option<Mode> {
        Mode::ALL.get(usize::from(c)).copied()
    }
    /// The states an instance of `kind` can be in.
    pub fn belongs_to(self, kind: Kind) -> bool {
        match self {
            Mode::StepComplete | Mode::StepFailed | Mode::StepCanceled => {
                kind == Kind::CoSimulation
            }
            Mode::EventMode | Mode::ContinuousTimeMode => kind == Kind::ModelExchange,
            _ => true,
        }
    }
    /// After fmi2ExitInitializationMode (parameters fixed, inputs validated).
    pub fn initialized(self) -> bool {
        matches!(
            self,
            Mode::StepComplete
                | Mode::StepFailed
                | Mode::StepCanceled
                | Mode::Terminated
                | Mode::EventMode
                | Mode::ContinuousTimeMode
        )
    }
}

pub(crate) const INST: u16 = 1 << Mode::Instantiated as u16;
pub(crate) const INIT: u16 = 1 << Mode::InitializationMode as u16;
pub(crate) const DONE: u16 = 1 << Mode::StepComplete as u16;
pub(crate) const FAIL: u16 = 1 << Mode::StepFailed as u16;
pub(crate) const CANC: u16 = 1 << Mode::StepCanceled as u16;
pub(crate) const TERM: u16 = 1 << Mode::Terminated as u16;
pub(crate) const ERR: u16 = 1 << Mode::Error as u16;
pub(crate) const FATAL: u16 = 1 << Mode::Fatal as u16;
pub(crate) const EVENT: u16 = 1 << Mode::EventMode as u16;
pub(crate) const CONT: u16 = 1 << Mode::ContinuousTimeMode as u16;

/// The FMI functions that take an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    FreeInstance,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    // Co-Simulation
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
    // Model Exchange
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetEventIndicators,
    GetContinuousStates,
    GetDerivatives,
    GetNominalsOfContinuousStates,
    // FMI 3.0 only (see `crate::fmi3::machine`)
    GetAdjointDerivative,
    GetNumberOfVariableDependencies,
    GetVariableDependencies,
    GetNumberOfContinuousStates,
    GetNumberOfEventIndicators,
    EnterStepMode,
    /// A getter (`set == false`) or setter of an FMI 3.0 type the model has no variables of
    /// (fmi3GetFloat32, fmi3SetUInt8, ...): same states as fmi3GetFloat64 / fmi3SetInt32.
    OtherType {
        name: &'static str,
        set: bool,
    },
    /// An FMI 3.0 function of a feature this layer does not support (clocks, Scheduled
    /// Execution, configuration mode, Binary): never allowed.
    Unsupported(&'static str),
}

impl Func {
    pub const ALL: [Func; 41] = [
        Func::SetDebugLogging,
        Func::SetupExperiment,
        Func::EnterInitializationMode,
        Func::ExitInitializationMode,
        Func::Terminate,
        Func::Reset,
        Func::FreeInstance,
        Func::GetReal,
        Func::GetInteger,
        Func::GetBoolean,
        Func::GetString,
        Func::SetReal,
        Func::SetInteger,
        Func::SetBoolean,
        Func::SetString,
        Func::GetFMUstate,
        Func::SetFMUstate,
        Func::FreeFMUstate,
        Func::SerializedFMUstateSize,
        Func::SerializeFMUstate,
        Func::DeSerializeFMUstate,
        Func::GetDirectionalDerivative,
        Func::SetRealInputDerivatives,
        Func::GetRealOutputDerivatives,
        Func::DoStep,
        Func::CancelStep,
        Func::GetStatus,
        Func::GetRealStatus,
        Func::GetIntegerStatus,
        Func::GetBooleanStatus,
        Func::GetStringStatus,
        Func::EnterEventMode,
        Func::NewDiscreteStates,
        Func::EnterContinuousTimeMode,
        Func::CompletedIntegratorStep,
        Func::SetTime,
        Func::SetContinuousStates,
        Func::GetEventIndicators,
        Func::GetContinuousStates,
        Func::GetDerivatives,
        Func::GetNominalsOfContinuousStates,
    ];

    /// The name of the function in standard `std`.
    #[inline]
    pub fn name_in(self, std: Standard) -> &'static str {
        match std {
            Standard::Fmi2 => self.name(),
            Standard::Other(face) => (face.name)(self),
        }
    }

    /// The allowed-state mask of this function for an instance of `kind` of standard `std`.
    #[inline(always)]
    pub fn allowed_in(self, std: Standard, kind: Kind) -> u16 {
        match std {
            Standard::Fmi2 => self.allowed(kind),
            Standard::Other(face) => (face.allowed)(self, kind),
        }
    }

    /// The FMI 2.0 name (FMI 3.0-only functions: their FMI 3.0 name).
    pub fn name(self) -> &'static str {
        match self {
            Func::SetDebugLogging => "fmi2SetDebugLogging",
            Func::SetupExperiment => "fmi2SetupExperiment",
            Func::EnterInitializationMode => "fmi2EnterInitializationMode",
            Func::ExitInitializationMode => "fmi2ExitInitializationMode",
            Func::Terminate => "fmi2Terminate",
            Func::Reset => "fmi2Reset",
            Func::FreeInstance => "fmi2FreeInstance",
            Func::GetReal => "fmi2GetReal",
            Func::GetInteger => "fmi2GetInteger",
            Func::GetBoolean => "fmi2GetBoolean",
            Func::GetString => "fmi2GetString",
            Func::SetReal => "fmi2SetReal",
            Func::SetInteger => "fmi2SetInteger",
            Func::SetBoolean => "fmi2SetBoolean",
            Func::SetString => "fmi2SetString",
            Func::GetFMUstate => "fmi2GetFMUstate",
            Func::SetFMUstate => "fmi2SetFMUstate",
            Func::FreeFMUstate => "fmi2FreeFMUstate",
            Func::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            Func::SerializeFMUstate => "fmi2SerializeFMUstate",
            Func::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            Func::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Func::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Func::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Func::DoStep => "fmi2DoStep",
            Func::CancelStep => "fmi2CancelStep",
            Func::GetStatus => "fmi2GetStatus",
            Func::GetRealStatus => "fmi2GetRealStatus",
            Func::GetIntegerStatus => "fmi2GetIntegerStatus",
            Func::GetBooleanStatus => "fmi2GetBooleanStatus",
            Func::GetStringStatus => "fmi2GetStringStatus",
            Func::EnterEventMode => "fmi2EnterEventMode",
            Func::NewDiscreteStates => "fmi2NewDiscreteStates",
            Func::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
            Func::CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
            Func::SetTime => "fmi2SetTime",
            Func::SetContinuousStates => "fmi2SetContinuousStates",
            Func::GetEventIndicators => "fmi2GetEventIndicators",
            Func::GetContinuousStates => "fmi2GetContinuousStates",
            Func::GetDerivatives => "fmi2GetDerivatives",
            Func::GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates",
            // Functions of later standards only: never called through FMI 2.0.
            _ => "(a function that FMI 2.0 does not have)",
        }
    }

    /// The interface a function belongs to (`None`: common to both).
    pub fn interface(self) -> Option<Kind> {
        use Func::*;
        match self {
            SetRealInputDerivatives
            | GetRealOutputDerivatives
            | DoStep
            | CancelStep
            | GetStatus
            | GetRealStatus
            | GetIntegerStatus
            | GetBooleanStatus
            | GetStringStatus
            | EnterStepMode => Some(Kind::CoSimulation),
            EnterEventMode
            | NewDiscreteStates
            | EnterContinuousTimeMode
            | CompletedIntegratorStep
            | SetTime
            | SetContinuousStates
            | GetEventIndicators
            | GetContinuousStates
            | GetDerivatives
            | GetNominalsOfContinuousStates
            | GetNumberOfContinuousStates
            | GetNumberOfEventIndicators => Some(Kind::ModelExchange),
            _ => None,
        }
    }

    /// The allowed-state mask of this function for an instance of `kind`.
    #[inline(always)]
    pub fn allowed(self, kind: Kind) -> u16 {
        match kind {
            Kind::CoSimulation => self.allowed_cs(),
            Kind::ModelExchange => self.allowed_me(),
        }
    }

    /// FMI 2.0 Co-Simulation, section 4.2.4.
    #[inline(always)]
    fn allowed_cs(self) -> u16 {
        const ANY_BUT_FATAL: u16 = INST | INIT | DONE | FAIL | CANC | TERM | ERR;
        const GETTERS: u16 = INIT | DONE | FAIL | CANC | TERM | ERR;
        use Func::*;
        match self {
            SetDebugLogging | Reset => ANY_BUT_FATAL,
            FreeInstance => ANY_BUT_FATAL | FATAL,
            SetupExperiment | EnterInitializationMode => INST,
            ExitInitializationMode => INIT,
            Terminate => DONE | FAIL | CANC,
            GetReal | GetInteger | GetBoolean | GetString | GetDirectionalDerivative => GETTERS,
            SetReal | SetInteger | SetBoolean | SetString | SetRealInputDerivatives => {
                INST | INIT | DONE
            }
            GetFMUstate
            | SetFMUstate
            | FreeFMUstate
            | SerializedFMUstateSize
            | SerializeFMUstate
            | DeSerializeFMUstate => ANY_BUT_FATAL,
            GetRealOutputDerivatives => DONE | FAIL | CANC | TERM | ERR,
            DoStep => DONE,
            // Only while a step is in progress, which never happens here.
            CancelStep => 0,
            GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
                DONE | FAIL | TERM
            }
            _ => 0,
        }
    }

    /// FMI 2.0 Model Exchange, section 3.2.3.
    #[inline(always)]
    fn allowed_me(self) -> u16 {
        const ANY_BUT_FATAL: u16 = INST | INIT | EVENT | CONT | TERM | ERR;
        const GETTERS: u16 = INIT | EVENT | CONT | TERM | ERR;
        use Func::*;
        match self {
            SetDebugLogging | Reset => ANY_BUT_FATAL,
            FreeInstance => ANY_BUT_FATAL | FATAL,
            SetupExperiment | EnterInitializationMode => INST,
            ExitInitializationMode => INIT,
            Terminate => EVENT | CONT,
            GetReal | GetInteger | GetBoolean | GetString | GetDirectionalDerivative => GETTERS,
            // Continuous-time mode: continuous inputs only (checked per variable).
            SetReal => INST | INIT | EVENT | CONT,
            SetInteger | SetBoolean | SetString => INST | INIT | EVENT,
            GetFMUstate
            | SetFMUstate
            | FreeFMUstate
            | SerializedFMUstateSize
            | SerializeFMUstate
            | DeSerializeFMUstate => ANY_BUT_FATAL,
            EnterEventMode => EVENT | CONT,
            NewDiscreteStates | EnterContinuousTimeMode => EVENT,
            CompletedIntegratorStep | SetContinuousStates => CONT,
            SetTime => EVENT | CONT,
            GetEventIndicators | GetContinuousStates => GETTERS,
            // Not in initialization mode (the standard's table; the states are not yet final).
            GetDerivatives => EVENT | CONT | TERM | ERR,
            GetNominalsOfContinuousStates => INST | EVENT | CONT | TERM | ERR,
            _ => 0,
        }
    }
}
