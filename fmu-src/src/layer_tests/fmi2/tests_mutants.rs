//! Tests written to kill the mutants that `scripts/mutants.sh` found surviving in the FMI 2.0
//! layer (docs/mutants.md): the function names and interfaces of the standard, the states of
//! each interface, the FMU-state framing. Expected values are written out from the FMI 2.0
//! standard here, independently of `machine.rs` and `state.rs`.

use super::test_support::{new, ready_kind, Collect, Instance};
use crate::model::damper::Damper;
use fmi_layer::fmi2::machine::{Func, Kind, Mode, Standard, Status};
use fmi_layer::fmi2::state::{self, Snapshot};

// ---- names and interfaces (fmi2FunctionTypes.h, sections 2.1, 3.2, 4.2) ----------------------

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

// ---- the states of each interface (sections 3.2.3 and 4.2.4) -------------------------------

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

/// A serialized FMU state must hold a state of its own interface: a Co-Simulation blob claiming
/// event mode (or a Model Exchange blob claiming stepComplete) is refused although its checksum
/// is right, and every state of the interface but Fatal is restored.
#[test]
fn a_state_blob_holds_only_states_of_its_interface() {
    const G: &str = "{01234567-89ab-cdef-0123-456789abcdef}";
    for kind in [Kind::CoSimulation, Kind::ModelExchange] {
        for mode in Mode::ALL {
            let s = Snapshot {
                kind,
                mode,
                time: 0.5,
                stop_time: None,
                model: Damper::default(),
            };
            let r = state::decode::<Damper>(&state::encode(&s, G), G);
            let of_kind = match kind {
                Kind::CoSimulation => !matches!(mode, Mode::EventMode | Mode::ContinuousTimeMode),
                Kind::ModelExchange => !matches!(
                    mode,
                    Mode::StepComplete | Mode::StepFailed | Mode::StepCanceled
                ),
            };
            if of_kind && mode != Mode::Fatal {
                assert_eq!(r.unwrap(), s);
            } else {
                let e = r.unwrap_err();
                assert!(e.contains("state"), "{kind:?} {mode:?}: {e}");
            }
        }
    }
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

// ---- FMI 3.0 names and masks (fmi3FunctionTypes.h) -------------------------------------------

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

// ---- the serialized FMU state (the layout documented in state.rs) ----------------------------

/// FNV-1a, 64 bit, written out from its definition (offset basis 14695981039346656037, prime
/// 1099511628211); checked below against the published test vectors.
fn fnv1a_64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 14695981039346656037;
    for &b in bytes {
        h = (h ^ b as u64).wrapping_mul(1099511628211);
    }
    h
}

/// A serialized state is a stable file format (a state saved by one build or process is
/// restored by another): magic, format version 2, the GUID padded with blanks to 38 bytes,
/// interface, state code, time, stop flag and stop time, the model's bytes, and the FNV-1a-64
/// checksum of everything before, all little-endian.
#[test]
fn a_serialized_state_has_the_documented_layout() {
    assert_eq!(fnv1a_64(b""), 0xcbf29ce484222325);
    assert_eq!(fnv1a_64(b"a"), 0xaf63dc4c8601ec8c);
    assert_eq!(fnv1a_64(b"foobar"), 0x85944171f73967e8);
    let guid = "{0123}";
    let mut model = Damper::default();
    model.energy = 3.5;
    let s = Snapshot {
        kind: Kind::ModelExchange,
        mode: Mode::ContinuousTimeMode,
        time: 1.25,
        stop_time: Some(2.5),
        model,
    };
    let b = state::encode(&s, guid);
    let n = b.len();
    assert_eq!(n, state::size::<Damper>());
    assert_eq!(state::HEADER, 8 + 4 + 38 + 1 + 1 + 8 + 1 + 8);
    assert_eq!(&b[..8], b"RSFMI2S\0");
    assert_eq!(&b[8..12], &2u32.to_le_bytes());
    let mut g = [b' '; 38];
    g[..guid.len()].copy_from_slice(guid.as_bytes());
    assert_eq!(&b[12..50], &g);
    assert_eq!(b[50], 0, "Model Exchange is fmi2ModelExchange = 0");
    assert_eq!(b[51], Mode::ContinuousTimeMode.code());
    assert_eq!(&b[52..60], &1.25f64.to_le_bytes());
    assert_eq!(b[60], 1);
    assert_eq!(&b[61..69], &2.5f64.to_le_bytes());
    let mut own = Vec::new();
    use fmi_layer::model::Model;
    model.encode(&mut own);
    assert_eq!(&b[69..n - 8], &own[..]);
    assert_eq!(&b[n - 8..], &fnv1a_64(&b[..n - 8]).to_le_bytes());
    // No stop time: flag 0, and the field is 0.
    let b = state::encode(
        &Snapshot {
            stop_time: None,
            kind: Kind::CoSimulation,
            ..s
        },
        guid,
    );
    assert_eq!(b[50], 1, "Co-Simulation is fmi2CoSimulation = 1");
    assert_eq!(b[60], 0);
    assert_eq!(&b[61..69], &0f64.to_le_bytes());
}

/// Re-seals a blob after an edit (so that the checks behind the checksum are reached).
fn reseal(b: &mut [u8]) {
    let n = b.len();
    let sum = fnv1a_64(&b[..n - 8]);
    b[n - 8..].copy_from_slice(&sum.to_le_bytes());
}

/// Each field is checked even when the checksum is right: a blob of another format version,
/// another interface code, a state code out of range, a stop flag other than 0/1, a
/// non-finite time or stop time is refused with a message saying which.
#[test]
fn a_sealed_blob_with_a_bad_field_is_refused_for_that_field() {
    let guid = "{0123}";
    let s = Snapshot {
        kind: Kind::CoSimulation,
        mode: Mode::StepComplete,
        time: 1.0,
        stop_time: Some(2.0),
        model: Damper::default(),
    };
    let good = state::encode(&s, guid);
    type Edit<'a> = (&'a dyn Fn(&mut Vec<u8>), &'a str);
    let cases: &[Edit] = &[
        (
            &|b| b[8..12].copy_from_slice(&3u32.to_le_bytes()),
            "format version 3",
        ),
        (
            &|b| b[8..12].copy_from_slice(&1u32.to_le_bytes()),
            "format version 1",
        ),
        (&|b| b[50] = 2, "interface code 2"),
        (&|b| b[51] = 10, "state code 10"),
        (&|b| b[60] = 2, "flag"),
        (
            &|b| b[52..60].copy_from_slice(&f64::NAN.to_le_bytes()),
            "non-finite time",
        ),
        (
            &|b| b[52..60].copy_from_slice(&f64::INFINITY.to_le_bytes()),
            "non-finite time",
        ),
        (
            &|b| b[61..69].copy_from_slice(&f64::NEG_INFINITY.to_le_bytes()),
            "non-finite time",
        ),
        (&|b| b[12] = b'X', "GUID"),
    ];
    for (edit, want) in cases {
        let mut b = good.clone();
        edit(&mut b);
        reseal(&mut b);
        let e = state::decode::<Damper>(&b, guid).unwrap_err();
        assert!(e.contains(want), "{want}: {e}");
    }
    // A blob without a stop time restores to None, whatever the stop-time field holds.
    let mut b = good.clone();
    b[60] = 0;
    reseal(&mut b);
    assert_eq!(state::decode::<Damper>(&b, guid).unwrap().stop_time, None);
    assert_eq!(
        state::decode::<Damper>(&good, guid).unwrap().stop_time,
        Some(2.0)
    );
    // Fatal is no state to restore.
    let mut b = good.clone();
    b[51] = Mode::Fatal.code();
    reseal(&mut b);
    assert!(state::decode::<Damper>(&b, guid)
        .unwrap_err()
        .contains("Fatal"));
}

// ---- the damper through the instance (model/damper/mod.rs) -----------------------------------

use fmi_layer::model::table::{Causality, Start, Type};
use fmi_layer::model::Model;

/// fmi2GetReal/Integer/Boolean return the value last set (section 2.1.7), for every parameter of
/// the table, each set to a value of its own (so that one parameter read as another is seen).
#[test]
fn every_parameter_reads_back_the_value_it_was_set_to() {
    let (mut i, _) = new(Kind::CoSimulation);
    let params: Vec<_> = Damper::INFO
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .collect();
    let mut want = Vec::new();
    for (k, v) in params.iter().enumerate() {
        match (v.ty, v.start) {
            (Type::Real, Some(Start::Real(s))) => {
                let up = s * (1.0 + 0.01 * (k + 1) as f64);
                let x = if v.range.contains(up) {
                    up
                } else {
                    s * (1.0 - 0.01 * (k + 1) as f64)
                };
                assert!(v.range.contains(x), "{}", v.name);
                assert_eq!(i.set_real(&[v.vr], &[x]), Status::Ok, "{}", v.name);
                want.push((v, x));
            }
            (Type::Integer, Some(Start::Integer(s))) => {
                assert_eq!(i.set_integer(&[v.vr], &[s + 2]), Status::Ok);
                want.push((v, f64::from(s + 2)));
            }
            (Type::Boolean, Some(Start::Boolean(s))) => {
                assert_eq!(i.set_boolean(&[v.vr], &[!s]), Status::Ok);
                want.push((v, f64::from(u8::from(!s))));
            }
            _ => panic!("parameter {} without a start value", v.name),
        }
    }
    // Getters are allowed from initialization mode on (section 4.2.4).
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    for (v, x) in want {
        let got = match v.ty {
            Type::Real => {
                let mut o = [f64::NAN];
                assert_eq!(i.get_real(&[v.vr], &mut o), Status::Ok);
                o[0]
            }
            Type::Integer => {
                let mut o = [0];
                assert_eq!(i.get_integer(&[v.vr], &mut o), Status::Ok);
                f64::from(o[0])
            }
            Type::Boolean => {
                let mut o = [false];
                assert_eq!(i.get_boolean(&[v.vr], &mut o), Status::Ok);
                f64::from(u8::from(o[0]))
            }
        };
        assert_eq!(got, x, "{}", v.name);
    }
}

// ---- the instance's calling-sequence checks and hot paths (fmi2/instance.rs) -----------------

use fmi_layer::fmi2::instance::{Category, Failure};
use fmi_layer::model::table::Variability;

fn tunable() -> &'static fmi_layer::model::table::Variable {
    Damper::INFO
        .variables
        .iter()
        .find(|v| v.variability == Variability::Tunable && v.ty == Type::Real)
        .expect("the damper has tunable Real parameters")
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

use crate::variables::Vr;

/// With the category logCalls on, every call is logged, the hot paths (inputs, fmi2DoStep,
/// outputs after initialization) included.
#[test]
fn log_calls_logs_the_hot_path_calls_too() {
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(
        i.set_debug_logging(true, &[Some("logCalls".into())]),
        Status::Ok
    );
    let calls = |log: &Collect| -> Vec<String> {
        log.0
            .lock()
            .unwrap()
            .iter()
            .filter(|(_, c, _)| c == "logCalls")
            .map(|(_, _, m)| m.clone())
            .collect()
    };
    let n0 = calls(&log).len();
    assert_eq!(
        i.set_real(&[Vr::SRel as u32, Vr::VRel as u32], &[0.01, 0.2]),
        Status::Ok
    );
    assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
    let mut f = [0.0];
    assert_eq!(i.get_real(&[Vr::F as u32], &mut f), Status::Ok);
    assert_eq!(
        calls(&log)[n0..],
        ["fmi2SetReal", "fmi2DoStep", "fmi2GetReal"].map(String::from)
    );
    // Also with logCalls as the only category on (the status categories switched off).
    let status = ["logStatusWarning", "logStatusError", "logStatusFatal"].map(|c| Some(c.into()));
    assert_eq!(i.set_debug_logging(false, &status), Status::Ok);
    let n1 = calls(&log).len();
    assert_eq!(i.set_real(&[Vr::VRel as u32], &[0.1]), Status::Ok);
    assert_eq!(i.do_step(0.01, 0.01), Status::Ok);
    assert_eq!(i.get_real(&[Vr::F as u32], &mut f), Status::Ok);
    assert_eq!(
        calls(&log)[n1..],
        ["fmi2SetReal", "fmi2DoStep", "fmi2GetReal"].map(String::from)
    );
}

/// Bad values are refused on the input hot path too: a NaN followed by a valid value for the
/// same input in one call is still a NaN passed in (non-OK status, nothing set).
#[test]
fn a_nan_hidden_behind_a_repeated_reference_is_refused() {
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    let v = Vr::VRel as u32;
    assert_eq!(i.set_real(&[v, v], &[f64::NAN, 0.1]), Status::Error);
    assert!(log.last().contains("v_rel"), "{}", log.last());
    let (mut i, _) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.set_real(&[v, v], &[0.3, 0.1]), Status::Ok);
    let mut x = [0.0];
    assert_eq!(i.get_real(&[v], &mut x), Status::Ok);
    assert_eq!(x[0], 0.1, "the last value of a repeated reference counts");
}

/// fmi2DoStep (section 4.2.2): currentCommunicationPoint must be the FMU's time (the end of the
/// previous step), the step size >= 0, the end within stopTime; lastSuccessfulTime is the end
/// of the last step.
#[test]
fn do_step_checks_the_communication_point_the_step_size_and_the_stop_time() {
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.do_step(0.0, 0.25), Status::Ok);
    assert_eq!(i.do_step(0.25, 0.25), Status::Ok);
    assert_eq!(i.last_successful_time(), Ok(0.5));
    assert_eq!(i.time(), 0.5);
    assert_eq!(i.do_step(0.75, 0.25), Status::Error);
    assert!(
        log.last().contains("currentCommunicationPoint"),
        "{}",
        log.last()
    );
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.do_step(0.0, -0.25), Status::Error);
    assert!(log.last().contains("step size >= 0"), "{}", log.last());
    assert_eq!(i.time(), 0.0);
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.do_step(0.0, f64::INFINITY), Status::Error);
    assert!(log.last().contains("must be finite"), "{}", log.last());
    // stopTime given to fmi2SetupExperiment.
    let (mut i, log) = new(Kind::CoSimulation);
    assert_eq!(i.setup_experiment(None, 0.0, Some(1.0)), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.5), Status::Ok);
    assert_eq!(i.do_step(0.5, 0.75), Status::Error);
    assert!(log.last().contains("stopTime"), "{}", log.last());
    assert_eq!(i.time(), 0.5, "a refused step does not advance the time");
}

/// Tunable parameters (section 3.2.3, Model Exchange): settable in event mode, not in
/// continuous-time mode; fixed ones only before fmi2ExitInitializationMode; inputs whenever
/// fmi2SetReal is allowed.
#[test]
fn tunable_parameters_are_refused_in_continuous_time_mode() {
    let t = tunable();
    let x = match t.start {
        Some(Start::Real(s)) => s,
        _ => unreachable!(),
    };
    let (mut i, log) = ready_kind(Kind::ModelExchange);
    assert_eq!(i.set_real(&[t.vr], &[x]), Status::Ok, "event mode");
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(i.set_real(&[Vr::VRel as u32], &[0.1]), Status::Ok);
    assert_eq!(i.set_real(&[t.vr], &[x]), Status::Error);
    assert!(
        log.last().contains(t.name) && log.last().contains("tunable"),
        "{}",
        log.last()
    );
    // Outputs and calculated parameters can never be set.
    let (mut i, log) = new(Kind::CoSimulation);
    assert_eq!(i.set_real(&[Vr::F as u32], &[1.0]), Status::Error);
    assert!(log.last().contains("causality output"), "{}", log.last());
    let (mut i, log) = new(Kind::CoSimulation);
    assert_eq!(i.set_real(&[Vr::Alpha as u32], &[1.0]), Status::Error);
    assert!(
        log.last().contains("causality calculatedParameter"),
        "{}",
        log.last()
    );
}

fn refused_v_bound(relief: bool) -> (f64, f64) {
    // The largest accepted |v_rel|, by bisection on the exponent through fmi2SetReal.
    let accepted = |v: f64| {
        let (mut i, _) = new(Kind::CoSimulation);
        assert_eq!(i.set_boolean(&[Vr::Relief as u32], &[relief]), Status::Ok);
        assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        i.set_real(&[Vr::VRel as u32], &[v]) == Status::Ok
    };
    let (mut lo, mut hi) = (1.0f64, 1e300f64);
    assert!(accepted(lo) && !accepted(hi));
    while hi / lo > 1.0 + 1e-9 {
        let mid = lo.sqrt() * hi.sqrt();
        if accepted(mid) {
            lo = mid
        } else {
            hi = mid
        }
    }
    // The bound the message states, for a refused value.
    let (mut i, log) = new(Kind::CoSimulation);
    assert_eq!(i.set_boolean(&[Vr::Relief as u32], &[relief]), Status::Ok);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.set_real(&[Vr::VRel as u32], &[-hi * 2.0]), Status::Error);
    let msg = log.last();
    let b = msg
        .split("|v_rel| < ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|x| x.parse::<f64>().ok())
        .unwrap_or_else(|| panic!("no bound in {msg}"));
    assert!(msg.starts_with("fmi2SetReal: input v_rel = "), "{msg}");
    (lo, b)
}

/// A refused v_rel is reported with the allowed range (the project's rule for bad input): the
/// stated bound is conservative (every |v_rel| below it is accepted) and not far below the
/// largest accepted value, found here by bisection, with and without relief valves (measured
/// on 2026-12-15: 1/2 of it with relief, 1/11.6 without; asserted: at least 1/32).
#[test]
fn the_stated_velocity_bound_is_a_tight_conservative_limit() {
    for relief in [true, false] {
        let (largest, bound) = refused_v_bound(relief);
        eprintln!("relief {relief}: largest accepted {largest:e}, stated bound {bound:e}");
        assert!(bound <= largest, "relief {relief}: {bound:e} > {largest:e}");
        assert!(
            bound >= largest / 32.0,
            "relief {relief}: {bound:e} << {largest:e}"
        );
    }
}

/// The gas force of eqs. (5), (7) with the default parameters, written out again.
fn gas_force(s: f64) -> f64 {
    let (v0, ar, p0, gamma) = (1.9e-4, 3.1416e-4, 13.7e5, 1.4f64);
    let vol = v0 + ar * s;
    let p30 = -((vol.powf(gamma) - v0.powf(gamma)) / vol.powf(gamma)) * p0;
    -p30 * ar
}

/// An input set before initialization is what the outputs are computed from (no stale value),
/// in initialization mode.
#[test]
fn outputs_follow_each_new_input_in_initialization_mode() {
    let (mut i, _) = new(Kind::CoSimulation);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    for s in [0.01, 0.02, -0.03] {
        assert_eq!(i.set_real(&[Vr::SRel as u32], &[s]), Status::Ok);
        let mut f = [0.0];
        assert_eq!(i.get_real(&[Vr::FGas as u32], &mut f), Status::Ok);
        let want = gas_force(s);
        assert!(
            (f[0] - want).abs() <= 1e-12 * want.abs(),
            "{s}: {} vs {want}",
            f[0]
        );
    }
}

/// fmi2SetRealInputDerivatives (section 4.2.1): over the next step the input follows
/// u(t) = u0 + u'*(t - t0) + u''/2*(t - t0)^2, so at the end of a step of h the input is that
/// polynomial's value and its first derivative u' + u''*h; with held inputs the dissipated
/// energy grows by lossPower*h.
#[test]
fn inputs_follow_their_derivatives_over_a_step() {
    let (mut i, _) = ready_kind(Kind::CoSimulation);
    let (s, v) = (Vr::SRel as u32, Vr::VRel as u32);
    let (s0, ds, dds, v0, dv, ddv, h) = (0.01, 0.3, -2.0, 0.2, 1.5, -4.0, 0.05);
    assert_eq!(i.set_real(&[s, v], &[s0, v0]), Status::Ok);
    assert_eq!(
        i.set_real_input_derivatives(&[s, s, v, v], &[1, 2, 1, 2], &[ds, dds, dv, ddv]),
        Status::Ok
    );
    assert_eq!(i.do_step(0.0, h), Status::Ok);
    let mut x = [0.0; 2];
    assert_eq!(i.get_real(&[s, v], &mut x), Status::Ok);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * b.abs().max(1.0);
    let (s1, v1) = (
        s0 + ds * h + 0.5 * dds * h * h,
        v0 + dv * h + 0.5 * ddv * h * h,
    );
    assert!(close(x[0], s1), "{} vs {s1}", x[0]);
    assert!(close(x[1], v1), "{} vs {v1}", x[1]);
    // A second step continues with the first derivatives u' + u''*h (the second stay).
    assert_eq!(i.do_step(h, h), Status::Ok);
    assert_eq!(i.get_real(&[s, v], &mut x), Status::Ok);
    let s2 = s1 + (ds + dds * h) * h + 0.5 * dds * h * h;
    let v2 = v1 + (dv + ddv * h) * h + 0.5 * ddv * h * h;
    assert!(close(x[0], s2), "{} vs {s2}", x[0]);
    assert!(close(x[1], v2), "{} vs {v2}", x[1]);
    // Held inputs (no derivatives): energy += lossPower*h exactly as the rectangle rule.
    let (mut i, _) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.set_real(&[s, v], &[0.0, 0.3]), Status::Ok);
    assert_eq!(i.set_real_input_derivatives(&[s], &[1], &[0.2]), Status::Ok);
    let mut p = [0.0; 2];
    assert_eq!(
        i.get_real(&[Vr::LossPower as u32, Vr::Energy as u32], &mut p),
        Status::Ok
    );
    assert_eq!(p[1], 0.0);
    // v_rel held, s_rel moving: the loss power depends on v_rel only, so energy = P*h.
    assert_eq!(i.do_step(0.0, h), Status::Ok);
    let mut e = [0.0];
    assert_eq!(i.get_real(&[Vr::Energy as u32], &mut e), Status::Ok);
    assert!(close(e[0], p[0] * h), "{} vs {}", e[0], p[0] * h);
    assert!(p[0] > 0.0);
    assert_eq!(i.get_real(&[s], &mut x[..1]), Status::Ok);
    assert!(close(x[0], 0.2 * h), "{}", x[0]);
}

/// A deserialized FMU state must hold finite model data and a valve position of -1, 0 or 1,
/// even with a correct checksum.
#[test]
fn a_state_with_non_finite_model_data_or_a_bad_valve_is_refused() {
    const G: &str = "{01234567-89ab-cdef-0123-456789abcdef}";
    let snap = |m: Damper| Snapshot {
        kind: Kind::CoSimulation,
        mode: Mode::StepComplete,
        time: 0.0,
        stop_time: None,
        model: m,
    };
    let edits: [fn(&mut Damper); 6] = [
        |d| d.s_rel = f64::NAN,
        |d| d.v_rel = f64::INFINITY,
        |d| d.dv[1] = f64::NAN,
        |d| d.energy = f64::NEG_INFINITY,
        |d| d.valve = 2,
        |d| d.reported_valve = -2,
    ];
    for (k, e) in edits.iter().enumerate() {
        let mut d = Damper::default();
        e(&mut d);
        let r = state::decode::<Damper>(&state::encode(&snap(d), G), G);
        assert!(r.is_err(), "edit {k} accepted");
    }
    assert!(state::decode::<Damper>(&state::encode(&snap(Damper::default()), G), G).is_ok());
}

/// Inconsistent or degenerate parameter sets are refused at fmi2ExitInitializationMode with a
/// message naming the quantity: a rod as wide as the piston (A_R < A_P is required), a derived
/// value that overflows (lambda with a tiny foot orifice a2) or underflows to 0 (2*sqrt(m*k)).
#[test]
fn degenerate_parameter_sets_are_refused_at_exit_initialization() {
    let ap = match Damper::INFO.lookup(Vr::AP as u32).unwrap().start {
        Some(Start::Real(x)) => x,
        _ => unreachable!(),
    };
    let cases: [(&[(Vr, f64)], &str); 3] = [
        (&[(Vr::AR, ap)], "must be smaller than A_P"),
        (&[(Vr::A2, 1e-300)], "lambda = inf"),
        (&[(Vr::M, 5e-324), (Vr::K, 1e-10)], "2*sqrt(m*k) = 0"),
    ];
    for (set, want) in cases {
        let (mut i, log) = new(Kind::CoSimulation);
        for &(vr, x) in set {
            assert_eq!(i.set_real(&[vr as u32], &[x]), Status::Ok, "{vr:?}");
        }
        assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Error, "{want}");
        let last = log.last();
        assert!(
            last.starts_with("fmi2ExitInitializationMode: ") && last.contains(want),
            "{want}: {last}"
        );
    }
}

/// A compression beyond the gas volume is refused with the allowed range s_rel > -V0/A_R (the
/// value computed here from the table's start values); so is one whose gas pressure overflows
/// (gamma = 100 near that limit), with its own message.
#[test]
fn a_refused_displacement_states_the_gas_volume_limit() {
    let start = |vr: Vr| match Damper::INFO.lookup(vr as u32).unwrap().start {
        Some(Start::Real(x)) => x,
        _ => unreachable!(),
    };
    let s_min = -start(Vr::V0) / start(Vr::AR);
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(
        i.set_real(&[Vr::SRel as u32], &[1.5 * s_min]),
        Status::Error
    );
    let last = log.last();
    let stated: f64 = last
        .split("s_rel > -V0/A_R = ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|x| x.parse().ok())
        .unwrap_or_else(|| panic!("{last}"));
    assert!((stated - s_min).abs() <= 1e-15 * s_min.abs(), "{last}");
    assert!(last.contains("must be > 0"), "{last}");
    let (mut i, log) = new(Kind::CoSimulation);
    assert_eq!(i.set_real(&[Vr::Gamma as u32], &[100.0]), Status::Ok);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(
        i.set_real(&[Vr::SRel as u32], &[s_min * (1.0 - 1e-6)]),
        Status::Error
    );
    let last = log.last();
    assert!(
        last.contains("pressure overflows") && last.contains(&format!("{s_min}")),
        "{last}"
    );
}

/// The calculated parameters against eqs. (9), (10), (15) and the preload p0*A_R, from the
/// table's start values.
#[test]
fn calculated_parameters_follow_the_papers_formulas() {
    let start = |vr: Vr| match Damper::INFO.lookup(vr as u32).unwrap().start {
        Some(Start::Real(x)) => x,
        Some(Start::Integer(n)) => f64::from(n),
        _ => unreachable!(),
    };
    let (cd1, cd2, n) = (start(Vr::Cd1), start(Vr::Cd2), start(Vr::N));
    let (a1, a2, ap, ar) = (start(Vr::A1), start(Vr::A2), start(Vr::AP), start(Vr::AR));
    let lambda = (cd1 / cd2).powi(2) * (n * a1 / a2).powi(2) * (ar / ap).powi(2);
    let alpha = ap + lambda * ar;
    let limit = start(Vr::Nu) * start(Vr::K) * start(Vr::XI) / alpha;
    let preload = start(Vr::P0) * ar;
    let (mut i, _) = new(Kind::CoSimulation);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    let vrs = [Vr::Lambda, Vr::Alpha, Vr::P12Limit, Vr::FPreload].map(|v| v as u32);
    let mut x = [0.0; 4];
    assert_eq!(i.get_real(&vrs, &mut x), Status::Ok);
    for (got, want) in x.into_iter().zip([lambda, alpha, limit, preload]) {
        assert!((got - want).abs() <= 1e-14 * want.abs(), "{got} vs {want}");
    }
}

/// Each output read on its own right after a new input (nothing cached) equals the paper's
/// formula: eqs. (3), (8) with the valve closed (|v_rel| below the opening velocity), (5), (7),
/// f = f_gas + f_damp (6), f_rod = f - p0*A_R, lossPower = f_damp*v_rel, beta (12).
#[test]
fn each_output_read_alone_after_a_new_input_equals_the_formula() {
    let start = |vr: Vr| match Damper::INFO.lookup(vr as u32).unwrap().start {
        Some(Start::Real(x)) => x,
        Some(Start::Integer(n)) => f64::from(n),
        _ => unreachable!(),
    };
    let (cd1, cd2, n) = (start(Vr::Cd1), start(Vr::Cd2), start(Vr::N));
    let (a1, a2, ap, ar) = (start(Vr::A1), start(Vr::A2), start(Vr::AP), start(Vr::AR));
    let lambda = (cd1 / cd2).powi(2) * (n * a1 / a2).powi(2) * (ar / ap).powi(2);
    let alpha = ap + lambda * ar;
    let c = start(Vr::Rho) / (2.0 * n * n * cd1 * cd1) * (ap / a1).powi(2);
    // Below the valve-opening velocity sqrt(p12_limit/c) of about 0.0095 m/s.
    let (s, v) = (0.02, -0.005);
    assert!(v * v * c < start(Vr::Nu) * start(Vr::K) * start(Vr::XI) / alpha);
    let f_gas = gas_force(s);
    let f_damp = alpha * c * v * v.abs();
    let f = f_gas + f_damp;
    let want = [
        (Vr::F, f),
        (Vr::FRod, f - start(Vr::P0) * ar),
        (Vr::FGas, f_gas),
        (Vr::FDamp, f_damp),
        (Vr::P30, -f_gas / ar),
        (Vr::LossPower, f_damp * v),
        (Vr::P12, c * v * v.abs()),
        (Vr::P32, lambda * c * v * v.abs()),
        // eq. (12): f_damp / (2*sqrt(m*k)*v_rel)
        (
            Vr::Beta,
            f_damp / (2.0 * (start(Vr::M) * start(Vr::K)).sqrt() * v),
        ),
    ];
    for (kind, exit) in [
        (Kind::CoSimulation, false),
        (Kind::CoSimulation, true),
        (Kind::ModelExchange, true),
    ] {
        let (mut i, _) = new(kind);
        assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        if exit {
            assert_eq!(i.exit_initialization_mode(), Status::Ok);
        }
        for (vr, w) in want {
            // A new input each time: the output is computed afresh.
            assert_eq!(i.set_real(&[1, 2], &[s + 0.01, v]), Status::Ok);
            assert_eq!(i.set_real(&[1, 2], &[s, v]), Status::Ok);
            let mut x = [f64::NAN];
            assert_eq!(i.get_real(&[vr as u32], &mut x), Status::Ok);
            assert!(
                (x[0] - w).abs() <= 1e-12 * w.abs(),
                "{vr:?}: {} vs {w}",
                x[0]
            );
        }
    }
}

/// A serialized state restores every flag combination of the Boolean parameters and the
/// instance's discrete tracking (through the FMI functions, into another instance).
#[test]
fn serialized_states_restore_every_boolean_combination() {
    for (relief, split) in [(false, false), (true, false), (false, true), (true, true)] {
        for kind in [Kind::CoSimulation, Kind::ModelExchange] {
            let (mut a, _) = new(kind);
            let b_vrs = [Vr::Relief as u32, Vr::ReliefSplit as u32];
            assert_eq!(a.set_boolean(&b_vrs, &[relief, split]), Status::Ok);
            assert_eq!(a.setup_experiment(None, 0.0, None), Status::Ok);
            assert_eq!(a.enter_initialization_mode(), Status::Ok);
            assert_eq!(a.exit_initialization_mode(), Status::Ok);
            let h = a.get_fmu_state(None).unwrap();
            let mut bytes = vec![0u8; a.serialized_size(h).unwrap()];
            assert_eq!(a.serialize(h, &mut bytes), Status::Ok);
            let (mut b, _) = new(kind);
            let h = b.deserialize(&bytes, None).expect("a valid state");
            assert_eq!(b.set_fmu_state(h), Status::Ok);
            let mut x = [false; 2];
            assert_eq!(b.get_boolean(&b_vrs, &mut x), Status::Ok);
            assert_eq!(x, [relief, split]);
            assert_eq!(b.model(), a.model(), "{kind:?} {relief} {split}");
        }
    }
}

/// With logValveEvents on, each opening and closing of a relief valve is logged with its
/// direction, the velocity and, on opening, p12 at the limit (eq. 15).
#[test]
fn valve_events_are_logged_with_direction_velocity_and_limit() {
    let log = Collect::default();
    let mut i = Instance::new(
        "t",
        Kind::CoSimulation,
        Some(Box::new(log.clone())),
        false,
        None,
    );
    assert_eq!(
        i.set_debug_logging(true, &[Some("logValveEvents".into())]),
        Status::Ok
    );
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let mut limit = [0.0];
    assert_eq!(i.get_real(&[Vr::P12Limit as u32], &mut limit), Status::Ok);
    let v = Vr::VRel as u32;
    let events = |log: &Collect| -> Vec<String> {
        log.0
            .lock()
            .unwrap()
            .iter()
            .filter(|(_, c, _)| c == "logValveEvents")
            .map(|(_, _, m)| m.clone())
            .collect()
    };
    assert_eq!(i.set_real(&[v], &[0.5]), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.25), Status::Ok);
    assert_eq!(i.set_real(&[v], &[-0.5]), Status::Ok);
    assert_eq!(i.set_real(&[v], &[0.0]), Status::Ok);
    let l = limit[0];
    assert_eq!(
        events(&log),
        [
            format!("t = 0 s: rebound relief valve opened (v_rel = 0.5 m/s, p12 = {l} Pa = limit {l} Pa)"),
            "t = 0.25 s: rebound relief valve closed (v_rel = -0.5 m/s)".to_string(),
            format!("t = 0.25 s: compression relief valve opened (v_rel = -0.5 m/s, p12 = {} Pa = limit {l} Pa)", -l),
            "t = 0.25 s: compression relief valve closed (v_rel = 0 m/s)".to_string(),
        ]
    );
}

/// fmi2GetDirectionalDerivative of every Real output with respect to each input equals the
/// central difference of the outputs read through fmi2GetReal, with the valve closed and open;
/// in Model Exchange the state energy is a known too (d energy/d energy = 1, the rest 0).
#[test]
fn directional_derivatives_of_every_output_equal_central_differences() {
    let outputs: Vec<u32> = Damper::INFO
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == Type::Real)
        .map(|v| v.vr)
        .collect();
    let (sv, vv) = (Vr::SRel as u32, Vr::VRel as u32);
    for (s, v) in [(0.02f64, 0.005f64), (-0.01, -0.3), (0.01, 0.4)] {
        let (mut i, _) = ready_kind(Kind::CoSimulation);
        let at = |i: &mut Instance, s: f64, v: f64| {
            assert_eq!(i.set_real(&[sv, vv], &[s, v]), Status::Ok);
            let mut y = vec![0.0; outputs.len()];
            assert_eq!(i.get_real(&outputs, &mut y), Status::Ok);
            y
        };
        for (k, known) in [sv, vv].into_iter().enumerate() {
            let h = 1e-6 * if k == 0 { s.abs() } else { v.abs() };
            let (p, m) = if k == 0 {
                (at(&mut i, s + h, v), at(&mut i, s - h, v))
            } else {
                (at(&mut i, s, v + h), at(&mut i, s, v - h))
            };
            at(&mut i, s, v);
            let mut d = vec![0.0; outputs.len()];
            assert_eq!(
                i.get_directional_derivative(&outputs, &[known], &[1.0], &mut d),
                Status::Ok
            );
            for (j, &vr) in outputs.iter().enumerate() {
                let fd = (p[j] - m[j]) / (2.0 * h);
                let scale = fd.abs().max(d[j].abs()).max(1e-9);
                assert!(
                    (d[j] - fd).abs() <= 1e-5 * scale,
                    "d{vr}/d{known} at ({s}, {v}): {} vs {fd}",
                    d[j]
                );
            }
        }
    }
    let (mut i, _) = ready_kind(Kind::ModelExchange);
    let e = Vr::Energy as u32;
    let mut d = vec![0.0; outputs.len()];
    assert_eq!(
        i.get_directional_derivative(&outputs, &[e], &[1.0], &mut d),
        Status::Ok
    );
    for (j, &vr) in outputs.iter().enumerate() {
        assert_eq!(d[j], if vr == e { 1.0 } else { 0.0 }, "d{vr}/d energy");
    }
}

/// The valve output (an Integer) read right after a new v_rel in initialization mode follows
/// eq. (11)'s switch: +1 above the opening velocity sqrt(p12_limit/c), -1 below its negative,
/// 0 between; n reads back as set.
#[test]
fn the_valve_read_alone_follows_the_input() {
    let (mut i, _) = new(Kind::CoSimulation);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    for (v, want) in [(0.3, 1), (0.001, 0), (-0.3, -1), (0.0, 0), (0.3, 1)] {
        assert_eq!(i.set_real(&[Vr::VRel as u32], &[v]), Status::Ok);
        let mut x = [99];
        assert_eq!(i.get_integer(&[Vr::Valve as u32], &mut x), Status::Ok);
        assert_eq!(x[0], want, "v_rel = {v}");
    }
}

/// Setting one input leaves the other as it was (fmi2SetReal changes only the variables it is
/// given), in both interfaces after initialization.
#[test]
fn setting_one_input_keeps_the_other() {
    for kind in [Kind::CoSimulation, Kind::ModelExchange] {
        let (mut i, _) = ready_kind(kind);
        let (s, v) = (Vr::SRel as u32, Vr::VRel as u32);
        assert_eq!(i.set_real(&[s], &[0.02]), Status::Ok);
        assert_eq!(i.set_real(&[v], &[-0.004]), Status::Ok);
        let mut x = [0.0; 2];
        assert_eq!(i.get_real(&[s, v], &mut x), Status::Ok);
        assert_eq!(x, [0.02, -0.004]);
        let mut f = [0.0];
        assert_eq!(i.get_real(&[Vr::FGas as u32], &mut f), Status::Ok);
        assert!((f[0] - gas_force(0.02)).abs() <= 1e-12 * f[0].abs());
    }
}

/// Model Exchange event updates at the switch points themselves (located exactly through the
/// event indicators, which are v_rel minus the switch point of the current valve position): a
/// closed valve opens at v_rel = v_open; an open one closes at v_rel = v_open*(1 - 1e-12), not
/// between; right after each update no indicator is 0 (docs: each then has the sign of the
/// new valve position). Both directions.
#[test]
fn me_event_updates_switch_exactly_at_the_switch_points() {
    let (mut i, _) = ready_kind(Kind::ModelExchange);
    let v = Vr::VRel as u32;
    let z = |i: &mut Instance| {
        let mut z = [0.0; 4];
        assert_eq!(i.get_event_indicators(&mut z), Status::Ok);
        [z[0], z[1]]
    };
    let valve = |i: &mut Instance| {
        let mut x = [9];
        assert_eq!(i.get_integer(&[Vr::Valve as u32], &mut x), Status::Ok);
        x[0]
    };
    // The value of v_rel (near `guess`) at which indicator `k` is exactly 0.
    let zero_at = |i: &mut Instance, k: usize, guess: f64| {
        let mut x = guess;
        for _ in 0..8 {
            assert_eq!(i.set_real(&[v], &[x]), Status::Ok);
            let zk = z(i)[k];
            if zk == 0.0 {
                return x;
            }
            x -= zk;
        }
        panic!("indicator {k} never exactly 0 near {guess}");
    };
    for (sign, k) in [(1.0, 0), (-1.0, 1)] {
        let open = sign as i32;
        assert_eq!(valve(&mut i), 0);
        let v_open = zero_at(&mut i, k, sign * 0.01);
        // Just below the opening point: stays closed.
        assert_eq!(i.set_real(&[v], &[v_open * (1.0 - 1e-14)]), Status::Ok);
        assert_eq!(i.new_discrete_states().map(|_| ()), Ok(()));
        assert_eq!(valve(&mut i), 0, "{sign}: below v_open");
        // At it: opens, and the indicator of the open valve is not 0.
        assert_eq!(i.set_real(&[v], &[v_open]), Status::Ok);
        assert!(i.new_discrete_states().is_ok());
        assert_eq!(valve(&mut i), open, "{sign}: at v_open");
        assert_ne!(z(&mut i)[k], 0.0);
        // Between the closing point and v_open: stays open.
        assert_eq!(i.set_real(&[v], &[v_open * (1.0 - 0.5e-12)]), Status::Ok);
        assert!(i.new_discrete_states().is_ok());
        assert_eq!(valve(&mut i), open, "{sign}: inside the hysteresis");
        let hold = zero_at(&mut i, k, v_open * (1.0 - 1e-12));
        assert!(
            ((v_open - hold) / v_open - 1e-12).abs() < 1e-15,
            "{hold} vs {v_open}"
        );
        assert!(i.new_discrete_states().is_ok());
        assert_eq!(valve(&mut i), 0, "{sign}: at the closing point");
        assert_ne!(z(&mut i)[k], 0.0);
        assert_eq!(i.set_real(&[v], &[0.0]), Status::Ok);
        assert!(i.new_discrete_states().is_ok());
    }
}

/// Without relief valves (relief = false) the valve never opens, at any velocity, in either
/// interface.
#[test]
fn without_relief_the_valve_stays_closed() {
    for kind in [Kind::CoSimulation, Kind::ModelExchange] {
        let (mut i, _) = new(kind);
        assert_eq!(i.set_boolean(&[Vr::Relief as u32], &[false]), Status::Ok);
        assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        for v in [0.5, -0.5, 3.0] {
            assert_eq!(i.set_real(&[Vr::VRel as u32], &[v]), Status::Ok);
            if kind == Kind::ModelExchange {
                assert!(i.new_discrete_states().is_ok());
            }
            let mut x = [9];
            assert_eq!(i.get_integer(&[Vr::Valve as u32], &mut x), Status::Ok);
            assert_eq!(x[0], 0, "{kind:?} v_rel = {v}");
        }
    }
}

/// fmi2GetRealOutputDerivatives (section 4.2.1): the first time derivative of each output along
/// the inputs' derivatives equals the central difference of the output along that trajectory;
/// the derivative of energy is lossPower.
#[test]
fn output_derivatives_equal_the_time_derivative_along_the_inputs() {
    let (s, v) = (Vr::SRel as u32, Vr::VRel as u32);
    for (s0, v0, ds, dv) in [
        (0.02f64, 0.004f64, 0.3f64, -0.2f64),
        (-0.01, -0.3, -0.5, 2.0),
    ] {
        let (mut i, _) = ready_kind(Kind::CoSimulation);
        let outs = [Vr::F, Vr::FGas, Vr::FDamp, Vr::P12, Vr::P30, Vr::LossPower].map(|x| x as u32);
        let at = |i: &mut Instance, t: f64| {
            assert_eq!(i.set_real(&[s, v], &[s0 + ds * t, v0 + dv * t]), Status::Ok);
            let mut y = [0.0; 6];
            assert_eq!(i.get_real(&outs, &mut y), Status::Ok);
            y
        };
        let tau = 1e-7;
        let (p, m) = (at(&mut i, tau), at(&mut i, -tau));
        at(&mut i, 0.0);
        assert_eq!(
            i.set_real_input_derivatives(&[s, v], &[1, 1], &[ds, dv]),
            Status::Ok
        );
        let mut d = [0.0; 6];
        assert_eq!(
            i.get_real_output_derivatives(&outs, &[1; 6], &mut d),
            Status::Ok
        );
        for j in 0..6 {
            let fd = (p[j] - m[j]) / (2.0 * tau);
            assert!(
                (d[j] - fd).abs() <= 1e-5 * fd.abs().max(1e-6),
                "output {}: {} vs {fd}",
                outs[j],
                d[j]
            );
        }
        let mut e = [0.0];
        assert_eq!(
            i.get_real_output_derivatives(&[Vr::Energy as u32], &[1], &mut e),
            Status::Ok
        );
        let mut loss = [0.0];
        assert_eq!(i.get_real(&[Vr::LossPower as u32], &mut loss), Status::Ok);
        assert_eq!(e[0], loss[0]);
    }
}

/// Model Exchange continuous states: energy is set and read back, a non-finite value is
/// refused, its derivative is lossPower.
#[test]
fn me_energy_state_is_set_checked_and_differentiated() {
    let (mut i, _) = ready_kind(Kind::ModelExchange);
    assert_eq!(i.set_real(&[Vr::VRel as u32], &[0.2]), Status::Ok);
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(i.set_continuous_states(&[2.5]), Status::Ok);
    let mut x = [0.0];
    assert_eq!(i.get_continuous_states(&mut x), Status::Ok);
    assert_eq!(x[0], 2.5);
    let mut e = [0.0];
    assert_eq!(i.get_real(&[Vr::Energy as u32], &mut e), Status::Ok);
    assert_eq!(e[0], 2.5);
    let mut dx = [0.0];
    assert_eq!(i.get_derivatives(&mut dx), Status::Ok);
    let mut loss = [0.0];
    assert_eq!(i.get_real(&[Vr::LossPower as u32], &mut loss), Status::Ok);
    assert_eq!(dx[0], loss[0]);
    assert!(loss[0] > 0.0);
    assert_eq!(i.set_continuous_states(&[f64::NAN]), Status::Error);
}

/// The model's part of a state refuses flag bytes out of range (the Boolean parameters and the
/// tracking flag), located by encoding models that differ in one flag only.
#[test]
fn the_damper_part_of_a_state_refuses_flags_out_of_range() {
    let enc = |d: &Damper| {
        let mut b = Vec::new();
        d.encode(&mut b);
        b
    };
    let base = Damper::default();
    let mut relief = base;
    relief.params.relief = !base.params.relief;
    let mut tracking = base;
    tracking.tracking = !base.tracking;
    for other in [relief, tracking] {
        let (a, b) = (enc(&base), enc(&other));
        let diff: Vec<usize> = (0..a.len()).filter(|&k| a[k] != b[k]).collect();
        assert_eq!(diff.len(), 1, "one flag byte");
        assert!(Damper::decode(&a).is_ok() && Damper::decode(&b).is_ok());
        for bad in [4u8, 0x80, 0xff] {
            let mut c = a.clone();
            c[diff[0]] = bad;
            assert!(Damper::decode(&c).is_err(), "flag byte {bad:#x} accepted");
        }
    }
}

/// A step whose dissipated energy would overflow is refused (fmi2Error with the message), and
/// the energy stays as it was: restored from a state with energy near f64::MAX.
#[test]
fn a_step_whose_energy_overflows_is_refused() {
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.set_real(&[Vr::VRel as u32], &[0.3]), Status::Ok);
    let mut model = *i.model();
    model.energy = 1.75e308;
    let snap = Snapshot {
        kind: Kind::CoSimulation,
        mode: Mode::StepComplete,
        time: 0.0,
        stop_time: None,
        model,
    };
    let bytes = state::encode(&snap, i.guid());
    let h = i.deserialize(&bytes, None).expect("a valid state");
    assert_eq!(i.set_fmu_state(h), Status::Ok);
    let mut p = [0.0];
    assert_eq!(i.get_real(&[Vr::LossPower as u32], &mut p), Status::Ok);
    assert!(p[0] > 1.0);
    // lossPower*h of about 1e307 J: the sum overflows.
    assert_eq!(i.do_step(0.0, 1e307 / p[0]), Status::Error);
    assert!(log.last().contains("energy overflows"), "{}", log.last());
    assert_eq!(i.model().energy, 1.75e308);
}

/// The same with a gas volume that allows s_rel = -1 m (V0/A_R > 1 m): setting v_rel alone
/// keeps s_rel.
#[test]
fn setting_one_input_keeps_the_other_with_a_large_gas_volume() {
    let (mut i, _) = new(Kind::CoSimulation);
    assert_eq!(i.set_real(&[Vr::V0 as u32], &[1e-3]), Status::Ok);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let (s, v) = (Vr::SRel as u32, Vr::VRel as u32);
    assert_eq!(i.set_real(&[s], &[0.02]), Status::Ok);
    assert_eq!(i.set_real(&[v], &[-0.004]), Status::Ok);
    let mut x = [0.0; 2];
    assert_eq!(i.get_real(&[s, v], &mut x), Status::Ok);
    assert_eq!(x, [0.02, -0.004]);
}

/// Held inputs (no input derivatives, zero-order hold): each step adds lossPower*h to energy.
#[test]
fn held_inputs_add_loss_power_times_the_step_to_energy() {
    let (mut i, _) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.set_real(&[Vr::VRel as u32], &[0.3]), Status::Ok);
    let mut p = [0.0];
    assert_eq!(i.get_real(&[Vr::LossPower as u32], &mut p), Status::Ok);
    assert!(p[0] > 0.0);
    let mut e = [0.0];
    for (k, h) in [0.01, 0.02, 0.005].into_iter().enumerate() {
        let before = e[0];
        assert_eq!(i.do_step(i.time(), h), Status::Ok, "step {k}");
        assert_eq!(i.get_real(&[Vr::Energy as u32], &mut e), Status::Ok);
        let want = before + p[0] * h;
        assert!((e[0] - want).abs() <= 1e-15 * want, "{} vs {want}", e[0]);
    }
}

/// RFC 3986 (2.1): percent-encodings are case-insensitive in their hex digits; importers send
/// both cases.
#[test]
fn percent_decoding_accepts_lower_and_upper_case_hex() {
    use fmi_layer::fmi2::uri::{file_uri_to_path, percent_decode};
    assert_eq!(
        file_uri_to_path("file:///tmp/%c3%a9%2f%7e").as_deref(),
        Some("/tmp/é/~")
    );
    assert_eq!(percent_decode("%C3%A9%2F%7E").as_deref(), Some("é/~"));
    assert_eq!(percent_decode("%fa%FB").as_deref(), None, "not UTF-8");
    assert_eq!(percent_decode("%41%62%7a").as_deref(), Some("Abz"));
    assert_eq!(percent_decode("%g1"), None);
}

/// The declared ranges exclude their open ends: a positive parameter (rho) and a discharge
/// coefficient in (0, 1] refuse 0 (fmi2Error, nothing set); Cd1 = 1 is allowed.
#[test]
fn open_range_ends_are_refused() {
    for (vr, x, ok) in [
        (Vr::Rho, 0.0, false),
        (Vr::Cd1, 0.0, false),
        (Vr::Cd1, 1.0, true),
    ] {
        let (mut i, log) = new(Kind::CoSimulation);
        let want = if ok { Status::Ok } else { Status::Error };
        assert_eq!(i.set_real(&[vr as u32], &[x]), want, "{vr:?} = {x}");
        if !ok {
            assert!(
                log.last().contains("outside its allowed range"),
                "{}",
                log.last()
            );
        }
    }
}

// ---- the rest of fmi2/instance.rs (its full mutation run, docs/mutants.md) ------------------

use fmi_layer::fmi2::instance::{guid, CS_CAPABILITIES, ME_CAPABILITIES};

/// A table start value as f64.
fn start_of(vr: Vr) -> f64 {
    match Damper::INFO.lookup(vr as u32).unwrap().start {
        Some(Start::Real(x)) => x,
        Some(Start::Integer(n)) => f64::from(n),
        _ => unreachable!("{vr:?}"),
    }
}

/// (alpha, c, v_open) of the default parameters, from the paper: lambda and alpha of eqs. (9),
/// (10), c of eq. (3), the relief limit p12_limit = nu*k*xi/alpha of eq. (15), and the valve
/// opening velocity sqrt(p12_limit/c), where the closed-valve pressure c*v^2 reaches the limit.
fn closed_valve_constants() -> (f64, f64, f64) {
    let (cd1, cd2, n) = (start_of(Vr::Cd1), start_of(Vr::Cd2), start_of(Vr::N));
    let (a1, a2) = (start_of(Vr::A1), start_of(Vr::A2));
    let (ap, ar) = (start_of(Vr::AP), start_of(Vr::AR));
    let lambda = (cd1 / cd2).powi(2) * (n * a1 / a2).powi(2) * (ar / ap).powi(2);
    let alpha = ap + lambda * ar;
    let c = start_of(Vr::Rho) / (2.0 * n * n * cd1 * cd1) * (ap / a1).powi(2);
    let limit = start_of(Vr::Nu) * start_of(Vr::K) * start_of(Vr::XI) / alpha;
    (alpha, c, (limit / c).sqrt())
}

/// The categories (and messages) logged by a session that exercises every debug category of
/// the FMU: calls (logCalls), a tunable parameter changed between steps (logTunableChanges) and
/// a relief valve opening (logValveEvents), in an initialized Co-Simulation instance.
fn debug_categories_logged(i: &mut Instance, log: &Collect) -> Vec<String> {
    let (sv, vv) = (Vr::SRel as u32, Vr::VRel as u32);
    // The valve closed (no message kept), then a change of the tunable parameter and an
    // opening of the rebound valve (far above its opening velocity of about 0.01 m/s).
    assert_eq!(i.set_real(&[sv, vv], &[0.01, 0.0]), Status::Ok);
    let t = tunable();
    let mut x = [0.0];
    assert_eq!(i.get_real(&[t.vr], &mut x), Status::Ok);
    let x = x[0] * 1.001;
    assert!(t.range.contains(x));
    let n0 = log.0.lock().unwrap().len();
    assert_eq!(i.set_real(&[t.vr], &[x]), Status::Ok);
    assert_eq!(i.set_real(&[sv, vv], &[0.01, 0.5]), Status::Ok);
    let now = i.time();
    assert_eq!(i.do_step(now, 0.01), Status::Ok);
    let mut cats: Vec<String> = log.0.lock().unwrap()[n0..]
        .iter()
        .map(|(_, c, _)| c.clone())
        .collect();
    cats.sort();
    cats.dedup();
    cats
}

const DEBUG_CATEGORIES: [&str; 3] = ["logCalls", "logTunableChanges", "logValveEvents"];

/// fmi2Instantiate (section 2.1.5): loggingOn = fmi2True enables debug logging, i.e. every
/// debug category of the XML (logValveEvents, logCalls, logTunableChanges); fmi2False disables
/// it. fmi2SetDebugLogging with nCategories = 0 applies loggingOn to all of them. (Messages of
/// calls that fail are logged in both cases: the status categories, the FMU's choice.)
#[test]
fn logging_on_enables_every_debug_category_and_n_categories_zero_all_of_them() {
    for logging_on in [true, false] {
        let log = Collect::default();
        let mut i = Instance::new(
            "t",
            Kind::CoSimulation,
            Some(Box::new(log.clone())),
            logging_on,
            None,
        );
        assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        let got = debug_categories_logged(&mut i, &log);
        let want: &[&str] = if logging_on { &DEBUG_CATEGORIES } else { &[] };
        assert_eq!(got, want, "loggingOn = {logging_on}");
        // nCategories = 0: the opposite for all categories.
        assert_eq!(i.set_debug_logging(!logging_on, &[]), Status::Ok);
        let got = debug_categories_logged(&mut i, &log);
        let want: &[&str] = if logging_on { &[] } else { &DEBUG_CATEGORIES };
        assert_eq!(got, want, "fmi2SetDebugLogging({}, 0)", !logging_on);
    }
}

/// fmi2SetDebugLogging (section 2.1.5) with categories: loggingOn switches exactly the listed
/// categories on or off; logAll (the XML: "All of the above") every one, the status categories
/// included: with logAll off not even a failing call is logged.
#[test]
fn set_debug_logging_switches_the_listed_categories_and_log_all() {
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    let all = [Some("logAll".to_string())];
    assert_eq!(i.set_debug_logging(true, &all), Status::Ok);
    assert_eq!(debug_categories_logged(&mut i, &log), DEBUG_CATEGORIES);
    // Each debug category off on its own: only the other two remain.
    for off in DEBUG_CATEGORIES {
        assert_eq!(i.set_debug_logging(true, &all), Status::Ok);
        assert_eq!(i.set_debug_logging(false, &[Some(off.into())]), Status::Ok);
        let want: Vec<&str> = DEBUG_CATEGORIES.into_iter().filter(|c| *c != off).collect();
        assert_eq!(debug_categories_logged(&mut i, &log), want, "{off} off");
    }
    // logAll off: nothing at all, not the message of a failing call either.
    assert_eq!(i.set_debug_logging(false, &all), Status::Ok);
    assert!(debug_categories_logged(&mut i, &log).is_empty());
    let n = log.0.lock().unwrap().len();
    let mut x = [0];
    assert_eq!(i.get_integer(&[Vr::F as u32], &mut x), Status::Error);
    assert_eq!(log.0.lock().unwrap().len(), n, "logged with logAll off");
    // The status categories on their own again: the failure is logged under its status.
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.set_debug_logging(false, &all), Status::Ok);
    assert_eq!(
        i.set_debug_logging(true, &[Some("logStatusError".into())]),
        Status::Ok
    );
    assert_eq!(i.get_integer(&[Vr::F as u32], &mut x), Status::Error);
    let last = log.0.lock().unwrap().last().cloned().unwrap();
    assert_eq!(last.1, "logStatusError");
}

/// The hot paths skip the call wrapper only when nothing they cannot log is switched on: with
/// exactly logCalls and logValveEvents on (and the status categories off) every call is still
/// logged (logCalls: "Every FMI function call").
#[test]
fn calls_are_logged_with_only_the_call_and_event_categories_on() {
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(
        i.set_debug_logging(false, &[Some("logAll".into())]),
        Status::Ok
    );
    let on = [Some("logCalls".into()), Some("logValveEvents".into())];
    assert_eq!(i.set_debug_logging(true, &on), Status::Ok);
    let n0 = log.0.lock().unwrap().len();
    assert_eq!(
        i.set_real(&[Vr::SRel as u32, Vr::VRel as u32], &[0.01, 0.001]),
        Status::Ok
    );
    assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
    let mut f = [0.0];
    assert_eq!(i.get_real(&[Vr::F as u32], &mut f), Status::Ok);
    let calls: Vec<String> = log.0.lock().unwrap()[n0..]
        .iter()
        .filter(|(_, c, _)| c == "logCalls")
        .map(|(_, _, m)| m.clone())
        .collect();
    assert_eq!(calls, ["fmi2SetReal", "fmi2DoStep", "fmi2GetReal"]);
    // fmi2FreeInstance is a call too.
    i.free();
    assert_eq!(log.last(), "fmi2FreeInstance");
}

/// The instance keeps what fmi2Instantiate (instanceName, fmuResourceLocation) and
/// fmi2SetupExperiment (startTime, stopTime if stopTimeDefined) gave it (sections 2.1.5, 2.1.6).
#[test]
fn the_instance_keeps_its_name_resource_location_and_experiment() {
    let mut i = Instance::new(
        "front left damper",
        Kind::CoSimulation,
        None,
        false,
        Some("file:///opt/fmu/resources/".into()),
    );
    assert_eq!(i.name(), "front left damper");
    assert_eq!(i.resource_location(), Some("file:///opt/fmu/resources/"));
    assert_eq!(i.stop_time(), None);
    assert_eq!(i.setup_experiment(Some(1e-6), 0.25, Some(2.5)), Status::Ok);
    assert_eq!((i.time(), i.stop_time()), (0.25, Some(2.5)));
    let i = Instance::new("x", Kind::ModelExchange, None, false, None);
    assert_eq!(i.resource_location(), None);
}

/// fmi2SetupExperiment (section 2.1.6): tolerance is a relative tolerance (finite, > 0);
/// stopTime ends the experiment that starts at startTime (finite, >= startTime). A bad
/// argument is fmi2Error with the argument named; startTime = stopTime is allowed.
#[test]
fn setup_experiment_checks_tolerance_and_stop_time() {
    for (tol, start, stop, ok, name) in [
        (Some(1e-6), 0.0, Some(1.0), true, ""),
        (Some(1e-300), 0.0, Some(0.0), true, ""),
        (Some(0.0), 0.0, None, false, "tolerance"),
        (Some(-1e-6), 0.0, None, false, "tolerance"),
        (Some(f64::NAN), 0.0, None, false, "tolerance"),
        (Some(f64::INFINITY), 0.0, None, false, "tolerance"),
        (None, 1.0, Some(0.5), false, "stopTime"),
        (None, 1.0, Some(f64::INFINITY), false, "stopTime"),
        (None, f64::NAN, None, false, "startTime"),
    ] {
        let (mut i, log) = new(Kind::CoSimulation);
        let want = if ok { Status::Ok } else { Status::Error };
        assert_eq!(
            i.setup_experiment(tol, start, stop),
            want,
            "{tol:?} {start} {stop:?}"
        );
        if !ok {
            assert!(
                log.last().starts_with("fmi2SetupExperiment: ") && log.last().contains(name),
                "{}",
                log.last()
            );
        }
    }
}

/// Section 2.1.7: each getter and setter is for the variables of its type; a value reference
/// of another type is fmi2Error, with the variable and both types named.
#[test]
fn a_value_reference_of_another_type_is_refused() {
    type Call = fn(&mut Instance) -> Status;
    let cases: [(Call, &str); 6] = [
        (
            |i| i.get_integer(&[Vr::F as u32], &mut [0]),
            "is a Real variable, not Integer",
        ),
        (
            |i| i.get_boolean(&[Vr::Valve as u32], &mut [false]),
            "is a Integer variable, not Boolean",
        ),
        (
            |i| i.get_real(&[Vr::Relief as u32], &mut [0.0]),
            "is a Boolean variable, not Real",
        ),
        (
            |i| i.set_integer(&[Vr::Rho as u32], &[1]),
            "is a Real variable, not Integer",
        ),
        (
            |i| i.set_boolean(&[Vr::N as u32], &[true]),
            "is a Integer variable, not Boolean",
        ),
        (
            |i| i.set_real(&[Vr::Relief as u32], &[1.0]),
            "is a Boolean variable, not Real",
        ),
    ];
    for (call, want) in cases {
        let (mut i, log) = new(Kind::CoSimulation);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(call(&mut i), Status::Error, "{want}");
        assert!(log.last().contains(want), "{}", log.last());
    }
}

/// fmi2GetDirectionalDerivative (section 2.1.9): dv_unknown = J * dv_known, the Jacobian of the
/// unknowns with respect to the knowns times the seed vector, here with two knowns and seeds
/// other than 1, against the central difference of the outputs along the seed direction.
#[test]
fn a_directional_derivative_contracts_the_jacobian_with_the_seed_vector() {
    let outs = [Vr::F, Vr::FGas, Vr::FDamp, Vr::LossPower].map(|v| v as u32);
    let (sv, vv) = (Vr::SRel as u32, Vr::VRel as u32);
    let (s, v, ds, dv) = (0.02, 0.004, 2.0, -3.0);
    let (mut i, _) = ready_kind(Kind::CoSimulation);
    let at = |i: &mut Instance, e: f64| {
        assert_eq!(i.set_real(&[sv, vv], &[s + e * ds, v + e * dv]), Status::Ok);
        let mut y = [0.0; 4];
        assert_eq!(i.get_real(&outs, &mut y), Status::Ok);
        y
    };
    let e = 1e-8;
    let (p, m) = (at(&mut i, e), at(&mut i, -e));
    at(&mut i, 0.0);
    let mut d = [f64::NAN; 4];
    assert_eq!(
        i.get_directional_derivative(&outs, &[sv, vv], &[ds, dv], &mut d),
        Status::Ok
    );
    for j in 0..4 {
        let fd = (p[j] - m[j]) / (2.0 * e);
        assert!(
            (d[j] - fd).abs() <= 1e-5 * fd.abs(),
            "output {}: {} vs {fd}",
            outs[j],
            d[j]
        );
    }
}

/// The contraction of a Jacobian (row-major, unknowns x knowns) with a seed: J*seed for the
/// directional derivative, seed^T*J for FMI 3.0's adjoint derivative (fmi3GetAdjointDerivative:
/// sensitivity_j = sum_i seed_i dunknown_i/dknown_j), on a matrix written out here; an overflow
/// is refused and writes nothing.
#[test]
fn the_jacobian_contraction_is_j_times_seed_or_seed_times_j() {
    // J = [[1, 2, 3], [4, 5, 6]]: 2 unknowns (value references 10, 11), 3 knowns.
    let jac = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
    let mut out = [0.0; 2];
    Instance::contract(&jac, &[10, 11], &[1.0, 10.0, 100.0], false, &mut out).unwrap();
    assert_eq!(out, [321.0, 654.0]);
    let mut out = [0.0; 3];
    Instance::contract(&jac, &[1, 2, 3], &[10.0, 100.0], true, &mut out).unwrap();
    assert_eq!(out, [410.0, 520.0, 630.0]);
    let mut out = [7.0; 2];
    let big = [f64::MAX, f64::MAX, 1.0, 1.0, 1.0, 1.0];
    assert!(Instance::contract(&big, &[10, 11], &[1.0, 1.0, 1.0], false, &mut out).is_err());
    assert_eq!(out, [7.0; 2]);
}

/// Section 2.1.9: the knowns are inputs (Co-Simulation), inputs or continuous states (Model
/// Exchange): an output as known is refused in Model Exchange, the state energy in
/// Co-Simulation.
#[test]
fn the_knowns_of_a_derivative_are_inputs_or_model_exchange_states() {
    let f = Vr::F as u32;
    for (kind, known) in [
        (Kind::ModelExchange, Vr::F),
        (Kind::ModelExchange, Vr::Rho),
        (Kind::CoSimulation, Vr::Energy),
    ] {
        let (mut i, log) = ready_kind(kind);
        let mut d = [f64::NAN];
        assert_eq!(
            i.get_directional_derivative(&[f], &[known as u32], &[1.0], &mut d),
            Status::Error,
            "{kind:?} {known:?}"
        );
        let name = Damper::INFO.lookup(known as u32).unwrap().name;
        assert!(
            log.last()
                .contains(&format!("known {name} is not an input")),
            "{}",
            log.last()
        );
    }
}

/// A deserialized state is checked as the setters would have checked its values: a parameter
/// outside its declared range is refused (fmi2Error, message naming it), here in a state taken
/// before initialization, where no other check applies.
#[test]
fn a_state_with_a_parameter_out_of_range_is_refused() {
    let snap = |model: Damper| Snapshot {
        kind: Kind::CoSimulation,
        mode: Mode::Instantiated,
        time: 0.0,
        stop_time: None,
        model,
    };
    type Edit = (fn(&mut Damper), Vr, &'static str);
    let edits: [Edit; 2] = [
        (|d| d.params.rho = -1.0, Vr::Rho, "-1"),
        (|d| d.params.cd1 = 1.5, Vr::Cd1, "1.5"),
    ];
    for (edit, vr, x) in edits {
        let (mut i, log) = new(Kind::CoSimulation);
        let mut d = Damper::default();
        edit(&mut d);
        let bytes = state::encode(&snap(d), i.guid());
        assert_eq!(i.deserialize(&bytes, None), Err(Status::Error), "{vr:?}");
        let name = Damper::INFO.lookup(vr as u32).unwrap().name;
        assert!(
            log.last().contains(&format!(
                "parameter {name} = {x} is outside its allowed range"
            )),
            "{}",
            log.last()
        );
        assert_eq!(i.live_states(), 0);
    }
    // The unedited default is accepted.
    let (mut i, _) = new(Kind::CoSimulation);
    let bytes = state::encode(&snap(Damper::default()), i.guid());
    assert!(i.deserialize(&bytes, None).is_ok());
    assert_eq!(i.live_states(), 1);
}

/// fmi2GetBooleanStatus(fmi2Terminated) and fmi2GetRealStatus(fmi2LastSuccessfulTime)
/// (section 4.2.3): allowed in stepComplete, stepFailed and terminated only (section 4.2.4);
/// this slave never asks to terminate (fmi2Terminated = fmi2False).
#[test]
fn status_functions_answer_after_a_step_and_are_refused_before_initialization() {
    let (mut i, _) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.do_step(0.0, 0.125), Status::Ok);
    assert_eq!(i.terminated_status(), Ok(false));
    assert_eq!(i.last_successful_time(), Ok(0.125));
    assert_eq!(i.terminate(), Status::Ok);
    assert_eq!(i.terminated_status(), Ok(false));
    for mode in ["instantiated", "initialization"] {
        let (mut i, log) = new(Kind::CoSimulation);
        if mode == "initialization" {
            assert_eq!(i.enter_initialization_mode(), Status::Ok);
        }
        assert_eq!(i.terminated_status(), Err(Status::Error), "{mode}");
        assert!(
            log.last().starts_with("fmi2GetBooleanStatus: not allowed"),
            "{}",
            log.last()
        );
    }
}

/// fmi2CompletedIntegratorStep (section 3.2.2): only in continuous-time mode; this FMU has no
/// step events (enterEventMode = fmi2False) and never asks to terminate.
#[test]
fn completed_integrator_step_answers_false_false_in_continuous_time_mode_only() {
    let (mut i, log) = ready_kind(Kind::ModelExchange);
    assert_eq!(
        i.completed_integrator_step(),
        Err(Status::Error),
        "event mode"
    );
    assert!(
        log.last()
            .starts_with("fmi2CompletedIntegratorStep: not allowed"),
        "{}",
        log.last()
    );
    let (mut i, _) = ready_kind(Kind::ModelExchange);
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(i.completed_integrator_step(), Ok((false, false)));
}

/// An initialized Model Exchange instance in continuous-time mode with a closed valve:
/// s_rel = 0.003 m, v_rel = 0.7 v_open.
fn me_in_continuous_time(logging: bool) -> (Instance, Collect, f64) {
    let (mut i, log) = ready_kind(Kind::ModelExchange);
    if logging {
        assert_eq!(
            i.set_debug_logging(true, &[Some("logCalls".into())]),
            Status::Ok
        );
    }
    assert!(i.new_discrete_states().is_ok());
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    let v = 0.7 * closed_valve_constants().2;
    assert_eq!(
        i.set_real(&[Vr::SRel as u32, Vr::VRel as u32], &[0.003, v]),
        Status::Ok
    );
    (i, log, v)
}

/// The hot paths of fmi2SetTime, fmi2GetDerivatives and fmi2GetEventIndicators (called by the
/// C functions before the general path): in continuous-time mode without call logging they
/// serve the call with the paper's values (der(energy) = lossPower = alpha*c*v^3 with the valve
/// closed, eqs. (3), (8), (13); the indicators v - v_open and v + v_open of the relief valves);
/// otherwise they decline and change nothing: with logCalls on (the call must be logged), after
/// fmi2Fatal (no call but fmi2FreeInstance is allowed, section 2.1.3), for a wrong array length,
/// for a non-finite time.
#[test]
fn model_exchange_hot_paths_serve_continuous_time_mode_and_decline_otherwise() {
    let (alpha, c, v_open) = closed_valve_constants();
    let (mut i, _, v) = me_in_continuous_time(false);
    assert!(i.try_set_time_hot(0.5));
    assert_eq!(i.time(), 0.5);
    assert!(!i.try_set_time_hot(f64::NAN));
    assert!(!i.try_set_time_hot(f64::INFINITY));
    assert_eq!(i.time(), 0.5);
    let mut dx = [f64::NAN];
    assert!(i.try_get_derivatives_hot(&mut dx));
    let want = alpha * c * v * v * v;
    assert!((dx[0] - want).abs() <= 1e-12 * want, "{} vs {want}", dx[0]);
    let mut z = [f64::NAN; 4];
    assert!(i.try_get_event_indicators_hot(&mut z));
    // The valves' two, then the end stops' two (constant 1 without stops).
    for (got, want) in z.into_iter().zip([v - v_open, v + v_open, 1.0, 1.0]) {
        assert!((got - want).abs() <= 1e-12 * want.abs(), "{z:?}");
    }
    // Wrong lengths: declined, nothing written.
    let mut dx2 = [f64::NAN; 2];
    assert!(!i.try_get_derivatives_hot(&mut dx2));
    let mut z3 = [f64::NAN; 5];
    assert!(!i.try_get_event_indicators_hot(&mut z3));
    let mut z1 = [f64::NAN; 3];
    assert!(!i.try_get_event_indicators_hot(&mut z1));
    assert!(dx2.iter().chain(&z3).chain(&z1).all(|x| x.is_nan()));
    // logCalls on, and after fmi2Fatal: declined, nothing changed.
    let (mut logged, _, _) = me_in_continuous_time(true);
    let (mut fatal, _, _) = me_in_continuous_time(false);
    let fatal_failure = Failure {
        status: Status::Fatal,
        message: "x".into(),
    };
    assert_eq!(fatal.fail(Func::GetReal, fatal_failure), Status::Fatal);
    for (what, i) in [("logCalls", &mut logged), ("Fatal", &mut fatal)] {
        assert!(!i.try_set_time_hot(0.5), "{what}");
        assert_eq!(i.time(), 0.0, "{what}");
        let mut dx = [f64::NAN];
        assert!(!i.try_get_derivatives_hot(&mut dx), "{what}");
        let mut z = [f64::NAN; 4];
        assert!(!i.try_get_event_indicators_hot(&mut z), "{what}");
        assert!(dx.iter().chain(&z).all(|x| x.is_nan()), "{what}");
    }
}

/// fmi2SetTime (section 3.2.1) by the general path: a finite time is set (and the outputs then
/// belong to it), a non-finite one is fmi2Error.
#[test]
fn set_time_sets_a_finite_time_and_refuses_a_non_finite_one() {
    let (mut i, _) = ready_kind(Kind::ModelExchange);
    assert_eq!(i.set_time(0.75), Status::Ok);
    assert_eq!(i.time(), 0.75);
    let (mut i, log) = ready_kind(Kind::ModelExchange);
    assert_eq!(i.set_time(f64::NAN), Status::Error);
    assert!(
        log.last().contains("time = NaN must be finite"),
        "{}",
        log.last()
    );
    assert_eq!(i.time(), 0.0);
}

/// Array lengths of the Model Exchange functions (section 3.2.2): nx is the number of
/// continuous states, ni the number of event indicators of the XML; the message says which.
#[test]
fn a_wrong_array_length_names_the_states_or_the_indicators() {
    let (mut i, log) = ready_kind(Kind::ModelExchange);
    assert_eq!(i.get_derivatives(&mut [0.0; 2]), Status::Error);
    assert!(
        log.last()
            .contains("nx = 2, but the model has 1 continuous states"),
        "{}",
        log.last()
    );
    let (mut i, log) = ready_kind(Kind::ModelExchange);
    assert_eq!(i.get_event_indicators(&mut [0.0; 3]), Status::Error);
    assert!(
        log.last()
            .contains("ni = 3, but the model has 4 event indicators"),
        "{}",
        log.last()
    );
}

/// fmi2SerializeFMUstate (section 2.1.8) writes fmi2SerializedFMUstateSize bytes into the
/// importer's buffer: a larger buffer gets the same bytes (the rest untouched), a smaller one
/// is fmi2Error. The number of live states follows fmi2GetFMUstate and fmi2FreeFMUstate.
#[test]
fn serialization_fills_a_large_enough_buffer_and_live_states_are_counted() {
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.live_states(), 0);
    let a = i.get_fmu_state(None).unwrap();
    let b = i.get_fmu_state(None).unwrap();
    assert_ne!(a, b);
    assert_eq!(i.live_states(), 2);
    let n = i.serialized_size(a).unwrap();
    let mut exact = vec![0u8; n];
    assert_eq!(i.serialize(a, &mut exact), Status::Ok);
    let mut large = vec![0xAAu8; n + 16];
    assert_eq!(i.serialize(a, &mut large), Status::Ok);
    assert_eq!(large[..n], exact[..]);
    assert!(large[n..].iter().all(|&x| x == 0xAA));
    let mut small = vec![0u8; n - 1];
    assert_eq!(i.serialize(a, &mut small), Status::Error);
    assert!(log.last().contains("too small"), "{}", log.last());
    let (mut i, _) = ready_kind(Kind::CoSimulation);
    let a = i.get_fmu_state(None).unwrap();
    let b = i.get_fmu_state(None).unwrap();
    assert_eq!(i.free_fmu_state(a), Status::Ok);
    assert_eq!(i.live_states(), 1);
    assert_eq!(i.free_fmu_state(b), Status::Ok);
    assert_eq!(i.live_states(), 0);
}

/// fmi2DoStep (section 4.2.2) by the general path: a communication point that differs from the
/// FMU's time only by an importer's rounding (1e-10 relative) is accepted and the step ends at
/// currentCommunicationPoint + communicationStepSize; a step may end exactly at stopTime. A
/// refused step names its actual reason: the stop time (not the communication point) for a
/// point within the rounding allowance, the overflow of the time, the stop time when only the
/// product t*h would overflow.
#[test]
fn do_step_allows_rounding_of_the_communication_point_and_names_the_reason_of_a_refusal() {
    let ready_at = |start: f64, stop: Option<f64>| {
        let (mut i, log) = new(Kind::CoSimulation);
        assert_eq!(i.setup_experiment(None, start, stop), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        (i, log)
    };
    let (mut i, _) = ready_at(1000.0, None);
    let t = 1000.0 + 1e-7;
    assert_eq!(i.do_step(t, 0.5), Status::Ok);
    assert_eq!(i.time(), t + 0.5);
    let (mut i, log) = ready_at(1000.0, None);
    assert_eq!(i.do_step(1000.0 + 1e-3, 0.5), Status::Error);
    assert!(
        log.last().contains("currentCommunicationPoint"),
        "{}",
        log.last()
    );
    // Ending exactly at stopTime.
    let (mut i, _) = ready_at(0.0, Some(1.0));
    assert_eq!(i.do_step(0.0, 0.5), Status::Ok);
    assert_eq!(i.do_step(0.5, 0.5), Status::Ok);
    assert_eq!(i.time(), 1.0);
    // Refused for the stop time, from a point within the allowance (also at its edge).
    for (start, t, h, stop) in [
        (1000.0, 1000.0 + 1e-7, 1.0, 1000.5),
        // |t - time| = 1e-9 exactly: the edge of the allowance 1e-9*max(|t|, |time|, 1).
        (0.0, 1e-9, 1.0, 0.5),
        (1e200, 1e200, 1e200, 1.5e200),
    ] {
        let (mut i, log) = ready_at(start, Some(stop));
        assert_eq!(i.do_step(t, h), Status::Error);
        assert!(
            log.last().contains("beyond stopTime"),
            "{start} {t}: {}",
            log.last()
        );
    }
    let (mut i, log) = ready_at(1e308, None);
    assert_eq!(i.do_step(1e308, 1e308), Status::Error);
    assert!(log.last().contains("overflows the time"), "{}", log.last());
    assert_eq!(i.time(), 1e308);
}

/// FNV-1a, 128 bits (offset basis and prime of the published FNV parameters).
fn fnv1a_128(bytes: &[u8]) -> u128 {
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for &b in bytes {
        h ^= u128::from(b);
        h = h.wrapping_mul((1u128 << 88) + 0x13b);
    }
    h
}

/// The GUID (section 2.2.1, attribute guid: a fingerprint of the XML's content, the same in the
/// XML and the binary) is the FNV-1a-128 hash of the variable table's interface text and the
/// capability flags of both interfaces, written as a GUID {8-4-4-4-12} in lower-case hex; each
/// instance carries it.
#[test]
fn the_guid_is_the_fnv1a_128_fingerprint_of_the_interface() {
    assert_eq!(fnv1a_128(b""), 0x6c62272e07bb014262b821756295c58d);
    assert_eq!(fnv1a_128(b"a"), 0xd228cb696f1a8caf78912b704e4a8964);
    let mut extra = String::from("fmi2\n");
    for (pre, caps) in [("cs", CS_CAPABILITIES), ("me", ME_CAPABILITIES)] {
        for (name, on) in caps {
            extra += &format!("{pre}.{name}={on}\n");
        }
    }
    let text = fmi_layer::model::table::interface_text(Damper::INFO, &extra);
    let h = format!("{:032x}", fnv1a_128(text.as_bytes()));
    let want = format!(
        "{{{}-{}-{}-{}-{}}}",
        &h[..8],
        &h[8..12],
        &h[12..16],
        &h[16..20],
        &h[20..]
    );
    assert_eq!(guid::<Damper>(), want);
    let (i, _) = new(Kind::ModelExchange);
    assert_eq!(i.guid(), want);
}

/// Each debug category switched on alone (every other category off, the status categories
/// too) gets its messages: fmi2SetDebugLogging enables exactly the categories listed.
#[test]
fn each_debug_category_alone_gets_its_messages() {
    for only in DEBUG_CATEGORIES {
        let (mut i, log) = ready_kind(Kind::CoSimulation);
        assert_eq!(
            i.set_debug_logging(false, &[Some("logAll".into())]),
            Status::Ok
        );
        assert_eq!(i.set_debug_logging(true, &[Some(only.into())]), Status::Ok);
        assert_eq!(
            debug_categories_logged(&mut i, &log),
            [only],
            "{only} alone"
        );
    }
}
