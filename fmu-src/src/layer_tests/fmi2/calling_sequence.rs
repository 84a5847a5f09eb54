//! The calling sequence of the FMI 2.0 layer (with the damper): every function's name and
//! interface (fmi2FunctionTypes.h, sections 2.1, 3.2, 4.2), the states of each interface's state
//! machine (sections 3.2.3, 4.2.4), the messages of refused calls, fmi2Fatal as a final state,
//! and the FMI 3.0 names and masks of the shared layer (fmi3FunctionTypes.h).
//!
//! Expected values are written out here from the FMI 2.0 standard and the paper's formulas,
//! never taken from the code under test (the layer's `machine.rs`, `state.rs`, `instance/`).

use super::test_support::{new, Collect, Instance};
use crate::variables::Vr;
use fmi_layer::fmi2::instance::{Category, Failure};
use fmi_layer::fmi2::machine::{Func, Kind, Mode, Standard, Status};

/// Every FMI 2.0 function that takes an instance, by the section that defines it: common
/// (2.1), Model Exchange only (3.2), Co-Simulation only (4.2).
const COMMON: &[&str] = &[
    "fmi2SetDebugLogging",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2FreeInstance",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
];

const ME_ONLY: &[&str] = &[
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

const CS_ONLY: &[&str] = &[
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

#[test]
fn every_function_has_its_own_fmi2_name_and_the_interface_of_its_section() {
    let mut seen = Vec::new();
    for f in Func::ALL {
        let name = f.name();
        assert_eq!(f.name_in(Standard::Fmi2), name);
        assert!(!seen.contains(&name), "{name} names two functions");
        seen.push(name);
        let want = if ME_ONLY.contains(&name) {
            Some(Kind::ModelExchange)
        } else if CS_ONLY.contains(&name) {
            Some(Kind::CoSimulation)
        } else {
            assert!(COMMON.contains(&name), "{f:?} has the name {name}");
            None
        };
        assert_eq!(f.interface(), want, "interface of {name}");
    }
    assert_eq!(seen.len(), COMMON.len() + ME_ONLY.len() + CS_ONLY.len());
    // FMI 3.0's own functions belong to the interface of their section of FMI 3.0
    // (fmi3EnterStepMode: Co-Simulation 4.2; the counts: Model Exchange 3.2), the others to both.
    for (f, want) in [
        (Func::EnterStepMode, Some(Kind::CoSimulation)),
        (Func::GetNumberOfContinuousStates, Some(Kind::ModelExchange)),
        (Func::GetNumberOfEventIndicators, Some(Kind::ModelExchange)),
        (Func::GetAdjointDerivative, None),
        (Func::GetNumberOfVariableDependencies, None),
        (Func::GetVariableDependencies, None),
    ] {
        assert_eq!(f.interface(), want, "{f:?}");
        assert!(
            !f.name().starts_with("fmi2"),
            "{f:?} is not an FMI 2.0 function"
        );
        // ... and FMI 2.0 never allows them.
        for kind in [Kind::CoSimulation, Kind::ModelExchange] {
            assert_eq!(f.allowed(kind), 0, "{f:?} in FMI 2.0 {}", kind.name());
        }
    }
}

#[test]
fn the_interface_names_are_the_standards() {
    assert_eq!(Kind::CoSimulation.name(), "Co-Simulation");
    assert_eq!(Kind::ModelExchange.name(), "Model Exchange");
}

#[test]
fn standards_are_equal_only_to_themselves() {
    static OTHER: fmi_layer::fmi2::machine::Face = fmi_layer::fmi2::machine::Face {
        label: "other",
        name: |_| "x",
        allowed: |_, _| 0,
    };
    let fmi3 = fmi_layer::fmi3::FMI3;
    assert_eq!(Standard::Fmi2, Standard::Fmi2);
    assert_eq!(fmi3, fmi3);
    assert_ne!(Standard::Fmi2, fmi3);
    assert_ne!(fmi3, Standard::Fmi2);
    assert_ne!(fmi3, Standard::Other(&OTHER));
}

#[test]
fn each_interface_has_the_states_of_its_state_machine() {
    use Mode::*;
    // Section 4.2.4 (Co-Simulation) and 3.2.3 (Model Exchange), without StartAndEnd.
    let cs = [
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
        Fatal,
    ];
    let me = [
        Instantiated,
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
        Terminated,
        Error,
        Fatal,
    ];
    // After fmi2ExitInitializationMode and before an error: the states of the super state
    // "initialized" plus Terminated.
    let initialized = [
        StepComplete,
        StepFailed,
        StepCanceled,
        Terminated,
        EventMode,
        ContinuousTimeMode,
    ];
    for m in Mode::ALL {
        assert_eq!(
            m.belongs_to(Kind::CoSimulation),
            cs.contains(&m),
            "{m:?} in CS"
        );
        assert_eq!(
            m.belongs_to(Kind::ModelExchange),
            me.contains(&m),
            "{m:?} in ME"
        );
        assert_eq!(m.initialized(), initialized.contains(&m), "{m:?}");
        assert_eq!(Mode::from_code(m.code()), Some(m));
    }
    // The codes are the modes' positions, and nothing else decodes.
    for (i, m) in Mode::ALL.iter().enumerate() {
        assert_eq!(usize::from(m.code()), i);
        assert_eq!(m.bit(), 1 << i);
    }
    assert_eq!(Mode::from_code(Mode::ALL.len() as u8), None);
    assert_eq!(Mode::from_code(255), None);
}

/// The message of a call refused for its state names the function and the state; a call of
/// the other interface's function says which interface it belongs to (section 2.1.5: the
/// calling sequence).
#[test]
fn a_refused_call_names_the_function_the_state_or_the_interface() {
    let (mut cs, log) = new(Kind::CoSimulation);
    assert_eq!(cs.do_step(0.0, 0.1), Status::Error);
    let last = log.last();
    assert!(
        last.starts_with("fmi2DoStep: ")
            && last.contains("Instantiated")
            && last.contains("illegal call sequence"),
        "{last}"
    );
    let (mut cs, log) = new(Kind::CoSimulation);
    assert_eq!(cs.enter_event_mode(), Status::Error);
    let last = log.last();
    assert!(
        last.starts_with("fmi2EnterEventMode: ")
            && last.contains("is a Model Exchange function")
            && last.contains("instantiated for Co-Simulation"),
        "{last}"
    );
    let (mut me, log) = new(Kind::ModelExchange);
    assert_eq!(me.cancel_step(), Status::Error);
    let last = log.last();
    assert!(
        last.starts_with("fmi2CancelStep: ")
            && last.contains("is a Co-Simulation function")
            && last.contains("instantiated for Model Exchange"),
        "{last}"
    );
}

/// fmi2FreeInstance may be called in every state, Fatal included (sections 3.2.3 and 4.2.4:
/// "fmi2FreeInstance" leaves every state for StartAndEnd).
#[test]
fn free_instance_is_allowed_in_every_state_of_both_interfaces() {
    for kind in [Kind::CoSimulation, Kind::ModelExchange] {
        for m in Mode::ALL.into_iter().filter(|m| m.belongs_to(kind)) {
            assert_ne!(
                Func::FreeInstance.allowed(kind) & m.bit(),
                0,
                "fmi2FreeInstance in {m:?} of a {} instance",
                kind.name()
            );
        }
    }
}

/// The FMI 3.0 functions that take an instance and that the shared layer serves (the
/// fmi3Get/Set of the types without variables are `Func::OtherType`, the rest `Unsupported`).
const FMI3_NAMES: &[&str] = &[
    "fmi3SetDebugLogging",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3FreeInstance",
    "fmi3GetFloat64",
    "fmi3GetInt32",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3SetFloat64",
    "fmi3SetInt32",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3EnterStepMode",
    "fmi3EnterEventMode",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetNumberOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
];

#[test]
fn every_function_has_its_own_fmi3_name() {
    let fmi3 = fmi_layer::fmi3::FMI3;
    let mut funcs: Vec<Func> = Func::ALL.to_vec();
    funcs.extend([
        Func::GetAdjointDerivative,
        Func::GetNumberOfVariableDependencies,
        Func::GetVariableDependencies,
        Func::GetNumberOfContinuousStates,
        Func::GetNumberOfEventIndicators,
        Func::EnterStepMode,
    ]);
    let mut seen = Vec::new();
    for f in funcs {
        let name = f.name_in(fmi3);
        if FMI3_NAMES.contains(&name) {
            assert!(!seen.contains(&name), "{name} names two functions");
            seen.push(name);
        } else {
            // An FMI 2.0 function without an FMI 3.0 counterpart: named as such, never allowed.
            assert!(
                name.starts_with("fmi2") && name.contains("not in FMI 3.0"),
                "{f:?} is named {name:?} in FMI 3.0"
            );
            for kind in [Kind::CoSimulation, Kind::ModelExchange] {
                assert_eq!(f.allowed_in(fmi3, kind), 0, "{name}");
            }
        }
    }
    assert_eq!(seen.len(), FMI3_NAMES.len(), "unnamed: {:?}", {
        let mut v = FMI3_NAMES.to_vec();
        v.retain(|n| !seen.contains(n));
        v
    });
    // The types without variables and the unsupported functions keep the names they are
    // called by.
    let other = Func::OtherType {
        name: "fmi3GetUInt16",
        set: false,
    };
    assert_eq!(other.name_in(fmi3), "fmi3GetUInt16");
    assert_eq!(
        Func::Unsupported("fmi3GetClock").name_in(fmi3),
        "fmi3GetClock"
    );
    // fmi3FreeInstance: every state, Fatal included.
    for kind in [Kind::CoSimulation, Kind::ModelExchange] {
        for m in Mode::ALL.into_iter().filter(|m| m.belongs_to(kind)) {
            if matches!(m, Mode::StepFailed | Mode::StepCanceled) {
                continue;
            }
            assert_ne!(
                Func::FreeInstance.allowed_in(fmi3, kind) & m.bit(),
                0,
                "{m:?}"
            );
        }
    }
}

/// fmi2Fatal (section 2.1.3): "the model computations are irreparably corrupted for all
/// FMU instances"; only fmi2FreeInstance may follow. A later refused call returns fmi2Error but
/// leaves the instance in Fatal; the messages go to the category of their status.
#[test]
fn fatal_is_final_and_each_status_logs_under_its_own_category() {
    let log = Collect::default();
    let mut i = Instance::new(
        "t",
        Kind::CoSimulation,
        Some(Box::new(log.clone())),
        true,
        None,
    );
    assert_eq!(
        i.fail(Func::GetReal, Failure::error("an error")),
        Status::Error
    );
    assert_eq!(i.mode(), Mode::Error);
    assert_eq!(
        i.fail(Func::GetReal, Failure::discard("a discard")),
        Status::Discard
    );
    assert_eq!(i.mode(), Mode::Error, "fmi2Discard changes no state");
    assert_eq!(
        i.fail(
            Func::GetReal,
            Failure {
                status: Status::Fatal,
                message: "a fatal".into()
            }
        ),
        Status::Fatal
    );
    assert_eq!(i.mode(), Mode::Fatal);
    assert_eq!(i.reset(), Status::Error);
    assert_eq!(
        i.mode(),
        Mode::Fatal,
        "an error after fmi2Fatal leaves Fatal"
    );
    let mut x = [0.0];
    assert_eq!(i.get_real(&[Vr::F as u32], &mut x), Status::Error);
    assert_eq!(i.mode(), Mode::Fatal);
    let cats: Vec<(Status, String, String)> = log.0.lock().unwrap().clone();
    let cat_of = |msg: &str| {
        cats.iter()
            .find(|(_, _, m)| m.contains(msg))
            .map(|(s, c, _)| (*s, c.clone()))
            .unwrap()
    };
    assert_eq!(cat_of("an error"), (Status::Error, "logStatusError".into()));
    assert_eq!(cat_of("a fatal"), (Status::Fatal, "logStatusFatal".into()));
    assert_eq!(
        cat_of("a discard"),
        (Status::Discard, "logStatusWarning".into())
    );
    assert!(cats.iter().any(|(_, _, m)| m == "fmi2GetReal: a fatal"));
    let _ = Category::Calls;
}
