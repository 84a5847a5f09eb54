//! The FMI 3.0 state machines of Co-Simulation (without event mode: `hasEventMode = "false"`)
//! and Model Exchange as data: one allowed-state mask per function and interface, from the
//! "Allowed Function Calls" of each state in the standard (common states, section 2.3;
//! Model Exchange, section 3.2; Co-Simulation, section 4.2).
//!
//! The states are the FMI 2.0 layer's [`Mode`](crate::fmi2::Mode)s under their FMI 3.0 names:
//! StepComplete is Step Mode. FMI 3.0 has no separate Error state: a function that returns
//! fmi3Error leaves the FMU in Terminated (only getters for debugging, FMU-state functions,
//! fmi3Reset and fmi3FreeInstance); the layer's `Error` state is given exactly the calls of
//! Terminated, so it behaves as that state. StepFailed and StepCanceled never occur in FMI 3.0.
//! Configuration/Reconfiguration Mode, Clock Activation Mode, Intermediate Update Mode and Step
//! Discarded are not reachable: the model has no structural parameters and no clocks, and
//! fmi3DoStep never discards.

use crate::fmi2::machine::{Func, Kind, CONT, DONE, ERR, EVENT, FATAL, INIT, INST, TERM};

/// The FMI 3.0 name of a function of the shared layer.
pub fn name(f: Func) -> &'static str {
    use Func::*;
    match f {
        SetDebugLogging => "fmi3SetDebugLogging",
        EnterInitializationMode => "fmi3EnterInitializationMode",
        ExitInitializationMode => "fmi3ExitInitializationMode",
        Terminate => "fmi3Terminate",
        Reset => "fmi3Reset",
        FreeInstance => "fmi3FreeInstance",
        GetReal => "fmi3GetFloat64",
        GetInteger => "fmi3GetInt32",
        GetBoolean => "fmi3GetBoolean",
        GetString => "fmi3GetString",
        SetReal => "fmi3SetFloat64",
        SetInteger => "fmi3SetInt32",
        SetBoolean => "fmi3SetBoolean",
        SetString => "fmi3SetString",
        GetFMUstate => "fmi3GetFMUState",
        SetFMUstate => "fmi3SetFMUState",
        FreeFMUstate => "fmi3FreeFMUState",
        SerializedFMUstateSize => "fmi3SerializedFMUStateSize",
        SerializeFMUstate => "fmi3SerializeFMUState",
        DeSerializeFMUstate => "fmi3DeserializeFMUState",
        GetDirectionalDerivative => "fmi3GetDirectionalDerivative",
        GetAdjointDerivative => "fmi3GetAdjointDerivative",
        GetRealOutputDerivatives => "fmi3GetOutputDerivatives",
        DoStep => "fmi3DoStep",
        EnterStepMode => "fmi3EnterStepMode",
        EnterEventMode => "fmi3EnterEventMode",
        NewDiscreteStates => "fmi3UpdateDiscreteStates",
        EnterContinuousTimeMode => "fmi3EnterContinuousTimeMode",
        CompletedIntegratorStep => "fmi3CompletedIntegratorStep",
        SetTime => "fmi3SetTime",
        SetContinuousStates => "fmi3SetContinuousStates",
        GetEventIndicators => "fmi3GetEventIndicators",
        GetContinuousStates => "fmi3GetContinuousStates",
        GetDerivatives => "fmi3GetContinuousStateDerivatives",
        GetNominalsOfContinuousStates => "fmi3GetNominalsOfContinuousStates",
        GetNumberOfVariableDependencies => "fmi3GetNumberOfVariableDependencies",
        GetVariableDependencies => "fmi3GetVariableDependencies",
        GetNumberOfContinuousStates => "fmi3GetNumberOfContinuousStates",
        GetNumberOfEventIndicators => "fmi3GetNumberOfEventIndicators",
        OtherType { name, .. } | Unsupported(name) => name,
        // FMI 2.0 functions with no FMI 3.0 counterpart (never allowed in FMI 3.0); FMI 3.0
        // passes the experiment to fmi3EnterInitializationMode.
        SetupExperiment => "fmi2SetupExperiment (not in FMI 3.0)",
        SetRealInputDerivatives => "fmi2SetRealInputDerivatives (not in FMI 3.0)",
        CancelStep => "fmi2CancelStep (not in FMI 3.0)",
        GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
            "fmi2Get*Status (not in FMI 3.0)"
        }
    }
}

/// The allowed-state mask of `f` for an FMI 3.0 instance of `kind`.
#[inline]
pub fn allowed(f: Func, kind: Kind) -> u16 {
    match kind {
        Kind::CoSimulation => allowed_cs(f),
        Kind::ModelExchange => allowed_me(f),
    }
}

/// Co-Simulation without event mode: Instantiated → InitializationMode → StepMode →
/// Terminated.
fn allowed_cs(f: Func) -> u16 {
    // The super state "FMU State Setable": every state but Fatal.
    const SETABLE: u16 = INST | INIT | DONE | TERM | ERR;
    // Getting values: Initialization Mode, Step Mode, Terminated (and Error, which is
    // Terminated here).
    const GETTERS: u16 = INIT | DONE | TERM | ERR;
    use Func::*;
    match f {
        SetDebugLogging
        | Reset
        | GetFMUstate
        | SetFMUstate
        | FreeFMUstate
        | SerializedFMUstateSize
        | SerializeFMUstate
        | DeSerializeFMUstate
        | GetNumberOfVariableDependencies
        | GetVariableDependencies => SETABLE,
        FreeInstance => SETABLE | FATAL,
        EnterInitializationMode => INST,
        ExitInitializationMode => INIT,
        // The super state Initialized: Step Mode.
        Terminate => DONE,
        GetReal | GetInteger | GetBoolean | GetString | OtherType { set: false, .. } => GETTERS,
        GetDirectionalDerivative | GetAdjointDerivative => GETTERS,
        // Instantiated and Initialization Mode: parameters and inputs; Step Mode: inputs and
        // tunable parameters (checked per variable).
        SetReal | SetInteger | SetBoolean | SetString | OtherType { set: true, .. } => {
            INST | INIT | DONE
        }
        GetRealOutputDerivatives => DONE | TERM | ERR,
        DoStep => DONE,
        // Event Mode is never entered (hasEventMode = "false", eventModeUsed refused).
        EnterEventMode | EnterStepMode => 0,
        _ => 0,
    }
}

/// Model Exchange: Instantiated → InitializationMode → EventMode ⇄ ContinuousTimeMode →
/// Terminated.
fn allowed_me(f: Func) -> u16 {
    const SETABLE: u16 = INST | INIT | EVENT | CONT | TERM | ERR;
    const GETTERS: u16 = INIT | EVENT | CONT | TERM | ERR;
    use Func::*;
    match f {
        SetDebugLogging
        | Reset
        | GetFMUstate
        | SetFMUstate
        | FreeFMUstate
        | SerializedFMUstateSize
        | SerializeFMUstate
        | DeSerializeFMUstate
        | GetNumberOfVariableDependencies
        | GetVariableDependencies => SETABLE,
        FreeInstance => SETABLE | FATAL,
        EnterInitializationMode => INST,
        ExitInitializationMode => INIT,
        // The super state Initialized: Event Mode and Continuous-Time Mode.
        Terminate => EVENT | CONT,
        GetReal | GetInteger | GetBoolean | GetString | OtherType { set: false, .. } => GETTERS,
        GetDirectionalDerivative | GetAdjointDerivative => GETTERS,
        // Continuous-Time Mode: continuous inputs only (checked per variable).
        SetReal => INST | INIT | EVENT | CONT,
        SetInteger | SetBoolean | SetString | OtherType { set: true, .. } => INST | INIT | EVENT,
        EnterEventMode | SetTime | SetContinuousStates | CompletedIntegratorStep => CONT,
        NewDiscreteStates | EnterContinuousTimeMode => EVENT,
        GetEventIndicators | GetContinuousStates | GetDerivatives => GETTERS,
        // Initialization Mode, the super state Initialized, Terminated.
        GetNominalsOfContinuousStates => GETTERS,
        // Instantiated and Event Mode only.
        GetNumberOfContinuousStates | GetNumberOfEventIndicators => INST | EVENT,
        _ => 0,
    }
}
