//! The FMI 3.0 state machines against tables written out from the standard's "Allowed Function
//! Calls" of each state (sections 2.3 and 3.2), independently of `machine.rs`, and a few calls
//! through the instance.

use crate::model::damper::Damper;
use fmi_layer::fmi2::instance::Instance;
use fmi_layer::fmi2::machine::{Func, Kind, Mode, Status};

/// I instantiated, N initialization mode, E event mode, C continuous-time mode, S step mode,
/// T terminated, R error (FMI 3.0: the error return leaves the FMU in Terminated, so R is T).
const ME_TABLE: &[(&str, &str)] = &[
    ("fmi3SetDebugLogging", "INECTR"),
    ("fmi3Reset", "INECTR"),
    ("fmi3GetFMUState", "INECTR"),
    ("fmi3SetFMUState", "INECTR"),
    ("fmi3FreeFMUState", "INECTR"),
    ("fmi3SerializedFMUStateSize", "INECTR"),
    ("fmi3SerializeFMUState", "INECTR"),
    ("fmi3DeserializeFMUState", "INECTR"),
    ("fmi3GetNumberOfVariableDependencies", "INECTR"),
    ("fmi3GetVariableDependencies", "INECTR"),
    ("fmi3EnterInitializationMode", "I"),
    ("fmi3ExitInitializationMode", "N"),
    ("fmi3Terminate", "EC"),
    ("fmi3GetFloat64", "NECTR"),
    ("fmi3GetInt32", "NECTR"),
    ("fmi3GetBoolean", "NECTR"),
    ("fmi3GetString", "NECTR"),
    ("fmi3GetFloat32", "NECTR"),
    ("fmi3SetFloat64", "INEC"),
    ("fmi3SetInt32", "INE"),
    ("fmi3SetBoolean", "INE"),
    ("fmi3SetString", "INE"),
    ("fmi3SetUInt8", "INE"),
    ("fmi3GetDirectionalDerivative", "NECTR"),
    ("fmi3GetAdjointDerivative", "NECTR"),
    ("fmi3EnterEventMode", "C"),
    ("fmi3UpdateDiscreteStates", "E"),
    ("fmi3EnterContinuousTimeMode", "E"),
    ("fmi3CompletedIntegratorStep", "C"),
    ("fmi3SetTime", "C"),
    ("fmi3SetContinuousStates", "C"),
    ("fmi3GetEventIndicators", "NECTR"),
    ("fmi3GetContinuousStates", "NECTR"),
    ("fmi3GetContinuousStateDerivatives", "NECTR"),
    ("fmi3GetNominalsOfContinuousStates", "NECTR"),
    ("fmi3GetNumberOfContinuousStates", "IE"),
    ("fmi3GetNumberOfEventIndicators", "IE"),
];

/// Co-Simulation without event mode.
const CS_TABLE: &[(&str, &str)] = &[
    ("fmi3SetDebugLogging", "INSTR"),
    ("fmi3Reset", "INSTR"),
    ("fmi3GetFMUState", "INSTR"),
    ("fmi3SetFMUState", "INSTR"),
    ("fmi3FreeFMUState", "INSTR"),
    ("fmi3SerializedFMUStateSize", "INSTR"),
    ("fmi3SerializeFMUState", "INSTR"),
    ("fmi3DeserializeFMUState", "INSTR"),
    ("fmi3GetNumberOfVariableDependencies", "INSTR"),
    ("fmi3GetVariableDependencies", "INSTR"),
    ("fmi3EnterInitializationMode", "I"),
    ("fmi3ExitInitializationMode", "N"),
    ("fmi3Terminate", "S"),
    ("fmi3GetFloat64", "NSTR"),
    ("fmi3GetInt32", "NSTR"),
    ("fmi3GetBoolean", "NSTR"),
    ("fmi3GetString", "NSTR"),
    ("fmi3GetFloat32", "NSTR"),
    ("fmi3SetFloat64", "INS"),
    ("fmi3SetInt32", "INS"),
    ("fmi3SetBoolean", "INS"),
    ("fmi3SetString", "INS"),
    ("fmi3SetUInt8", "INS"),
    ("fmi3GetDirectionalDerivative", "NSTR"),
    ("fmi3GetAdjointDerivative", "NSTR"),
    ("fmi3GetOutputDerivatives", "STR"),
    ("fmi3DoStep", "S"),
    ("fmi3EnterEventMode", ""),
    ("fmi3EnterStepMode", ""),
];

/// Every function of the shared layer an FMI 3.0 instance can be asked for.
fn all() -> Vec<Func> {
    let mut v: Vec<Func> = Func::ALL.to_vec();
    v.extend([
        Func::GetAdjointDerivative,
        Func::GetNumberOfVariableDependencies,
        Func::GetVariableDependencies,
        Func::GetNumberOfContinuousStates,
        Func::GetNumberOfEventIndicators,
        Func::EnterStepMode,
        Func::OtherType {
            name: "fmi3GetFloat32",
            set: false,
        },
        Func::OtherType {
            name: "fmi3SetUInt8",
            set: true,
        },
        Func::Unsupported("fmi3GetClock"),
    ]);
    v
}

fn letter(m: Mode) -> char {
    match m {
        Mode::Instantiated => 'I',
        Mode::InitializationMode => 'N',
        Mode::EventMode => 'E',
        Mode::ContinuousTimeMode => 'C',
        Mode::StepComplete => 'S',
        Mode::Terminated => 'T',
        Mode::Error => 'R',
        _ => 'X',
    }
}

#[test]
fn fmi3_allowed_state_tables_match_the_standard_function_by_function_and_state_by_state() {
    for (kind, table) in [
        (Kind::ModelExchange, ME_TABLE),
        (Kind::CoSimulation, CS_TABLE),
    ] {
        for f in all() {
            if f == Func::FreeInstance {
                continue;
            }
            let name = f.name_in(fmi_layer::fmi3::FMI3);
            let row = table.iter().find(|(n, _)| *n == name);
            for m in Mode::ALL {
                if !m.belongs_to(kind)
                    || matches!(m, Mode::Fatal | Mode::StepFailed | Mode::StepCanceled)
                {
                    continue;
                }
                let want = row.is_some_and(|(_, states)| states.contains(letter(m)));
                let got = f.allowed_in(fmi_layer::fmi3::FMI3, kind) & m.bit() != 0;
                assert_eq!(got, want, "{name} in {m:?} of a {} instance", kind.name());
            }
        }
    }
}

#[test]
fn an_fmi3_instance_names_fmi3_functions_and_escalates_errors() {
    let mut i: Instance<Damper> =
        fmi_layer::fmi3::new_instance("t", Kind::CoSimulation, None, false, None);
    assert_eq!(
        i.enter_initialization_mode3(None, 0.0, Some(1.0)),
        Status::Ok
    );
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.mode(), Mode::StepComplete);
    assert_eq!(i.do_step3(0.0, 0.5), (Status::Ok, 0.5));
    // beyond the stop time given to fmi3EnterInitializationMode
    assert_eq!(i.do_step3(0.5, 0.75), (Status::Error, 0.5));
    assert_eq!(i.mode(), Mode::Error);
    let mut out = [0.0];
    assert_eq!(i.get_float64(&[10], &mut out), Status::Ok);
    assert_eq!(i.terminate(), Status::Error);
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.mode(), Mode::Instantiated);
    // the FMI 2.0 functions without an FMI 3.0 counterpart are never allowed
    assert_eq!(
        i.set_real_input_derivatives(&[2], &[1], &[1.0]),
        Status::Error
    );
    // a bad experiment leaves the instance in Instantiated... after the error, Terminated-like
    assert_eq!(
        i.enter_initialization_mode3(None, f64::NAN, None),
        Status::Error
    );
}

#[test]
fn fmi2_and_fmi3_states_do_not_mix() {
    let mut a: Instance<Damper> =
        fmi_layer::fmi3::new_instance("a", Kind::CoSimulation, None, false, None);
    let mut b: Instance<Damper> = Instance::new("b", Kind::CoSimulation, None, false, None);
    let h = b.get_fmu_state(None).unwrap();
    let n = b.serialized_size(h).unwrap();
    let mut bytes = vec![0u8; n];
    assert_eq!(b.serialize(h, &mut bytes), Status::Ok);
    assert_eq!(a.deserialize(&bytes, None), Err(Status::Error));
    let h = a.get_fmu_state(None).unwrap();
    assert_eq!(a.serialize(h, &mut bytes), Status::Ok);
    assert!(a.deserialize(&bytes, None).is_ok());
}

#[test]
fn fmi3_refuses_serialized_states_in_fmi2_only_states() {
    // Found by the FMI 3.0 fuzzer (fuzz/regressions/call_sequence3/
    // deserialized_fmi2_only_step_state): a blob claiming StepFailed or StepCanceled, states
    // FMI 3.0 does not have, was accepted and would have put the instance into them.
    let mut a: Instance<Damper> =
        fmi_layer::fmi3::new_instance("a", Kind::CoSimulation, None, false, None);
    for mode in [Mode::StepFailed, Mode::StepCanceled, Mode::StepComplete] {
        let snap = fmi_layer::fmi2::state::Snapshot {
            kind: Kind::CoSimulation,
            mode,
            time: 0.0,
            stop_time: None,
            model: Damper::default(),
        };
        let bytes = fmi_layer::fmi2::state::encode(
            &snap,
            &fmi_layer::fmi3::instantiation_token::<Damper>(),
        );
        let r = a.deserialize(&bytes, None);
        assert_eq!(r.is_ok(), mode == Mode::StepComplete, "{mode:?}");
    }
    // The FMI 2.0 layer still takes them (fmi2GetFMUstate can hold StepFailed/StepCanceled).
    let mut b: Instance<Damper> = Instance::new("b", Kind::CoSimulation, None, false, None);
    let snap = fmi_layer::fmi2::state::Snapshot {
        kind: Kind::CoSimulation,
        mode: Mode::StepFailed,
        time: 0.0,
        stop_time: None,
        model: Damper::default(),
    };
    let bytes = fmi_layer::fmi2::state::encode(&snap, &fmi_layer::fmi2::guid::<Damper>());
    assert!(b.deserialize(&bytes, None).is_ok());
}

/// Collects the messages of an instance (the FMI 2.0 layer's test logger is private to it).
#[derive(Clone, Default)]
struct Collect(std::sync::Arc<std::sync::Mutex<Vec<String>>>);

impl fmi_layer::fmi2::instance::Logger for Collect {
    fn log(&self, _name: &str, _status: Status, _category: &str, message: &str) {
        self.0.lock().unwrap().push(message.into());
    }
}

/// Each `<CoSimulation>` / `<ModelExchange>` flag a message names is stated with the value of the
/// table modelDescription.xml is rendered from (the `modelDescription` crate writes every entry
/// of [`CS_CAPABILITIES`] / [`ME_CAPABILITIES`] as an attribute; tests/python/
/// test_messages_match_xml.py checks the messages against the rendered XML itself).
fn assert_flags_as_rendered(message: &str, flags: &[(&str, bool)]) -> usize {
    let mut named = 0;
    for (name, on) in flags {
        if message.contains(name) {
            named += 1;
            assert!(
                message.contains(&format!("{name} = {on}")),
                "{message:?} names {name} but not as {name} = {on}"
            );
            assert!(
                !message.contains(&format!("{name} is absent")),
                "{message:?}: {name} is written"
            );
        }
    }
    named
}

#[test]
fn co_simulation_refusals_state_the_flags_as_the_model_description_renders_them() {
    use fmi_layer::fmi3::instance::co_simulation_refusal;
    use fmi_layer::fmi3::CS_CAPABILITIES;
    assert_eq!(co_simulation_refusal::<Damper>(false, 0), None);
    let event = co_simulation_refusal::<Damper>(true, 0).unwrap();
    assert!(event.starts_with("eventModeUsed = true"));
    assert_eq!(
        assert_flags_as_rendered(&event, CS_CAPABILITIES),
        1,
        "{event}"
    );
    let required = co_simulation_refusal::<Damper>(false, 2).unwrap();
    assert!(required.starts_with("nRequiredIntermediateVariables = 2"));
    assert_eq!(
        assert_flags_as_rendered(&required, CS_CAPABILITIES),
        1,
        "{required}"
    );
}

#[test]
fn fmi3_array_lengths_are_refused_in_fmi3_words() {
    use fmi_layer::fmi3::ffi::{me_count, MeArray};
    use fmi_layer::model::Model;
    let log = Collect::default();
    let mut i: Instance<Damper> = fmi_layer::fmi3::new_instance(
        "t",
        Kind::ModelExchange,
        Some(Box::new(log.clone())),
        false,
        None,
    );
    let nz = <Damper as Model>::INFO.event_indicators;
    let nx = <Damper as Model>::INFO.states.len();
    assert_eq!(
        me_count(&mut i, Func::GetEventIndicators, MeArray::Indicators, nz),
        None
    );
    assert_eq!(
        me_count(&mut i, Func::GetContinuousStates, MeArray::States, nx),
        None
    );
    // In Instantiated these functions are not allowed: the state check speaks first.
    assert_eq!(
        me_count(
            &mut i,
            Func::GetEventIndicators,
            MeArray::Indicators,
            nz + 1
        ),
        Some(Status::Error)
    );
    let m = log.0.lock().unwrap().last().unwrap().clone();
    assert!(!m.contains("nEventIndicators"), "{m}");
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.enter_initialization_mode3(None, 0.0, None), Status::Ok);
    for (func, which, n, arg, elem) in [
        (
            Func::GetEventIndicators,
            MeArray::Indicators,
            nz + 1,
            "nEventIndicators",
            "<EventIndicator>",
        ),
        (
            Func::GetContinuousStates,
            MeArray::States,
            nx + 1,
            "nContinuousStates",
            "<ContinuousStateDerivative>",
        ),
    ] {
        assert_eq!(me_count(&mut i, func, which, n), Some(Status::Error));
        let m = log.0.lock().unwrap().last().unwrap().clone();
        assert!(m.contains(&format!("{arg} = {n}")), "{m}");
        assert!(m.contains(elem), "{m}");
        // FMI 2.0's names, which an FMI 3.0 modelDescription.xml does not have.
        for fmi2 in ["numberOfEventIndicators", "<Derivatives>", "nx =", "ni ="] {
            assert!(!m.contains(fmi2), "{m}");
        }
        assert_eq!(i.reset(), Status::Ok);
        assert_eq!(i.enter_initialization_mode3(None, 0.0, None), Status::Ok);
    }
}

#[test]
fn a_too_small_serialization_buffer_names_the_size_function_of_the_instances_standard() {
    for (fmi3, want, other) in [
        (
            true,
            "(fmi3SerializedFMUStateSize)",
            "fmi2SerializedFMUstateSize",
        ),
        (
            false,
            "(fmi2SerializedFMUstateSize)",
            "fmi3SerializedFMUStateSize",
        ),
    ] {
        let log = Collect::default();
        let cb: Option<Box<dyn fmi_layer::fmi2::instance::Logger>> = Some(Box::new(log.clone()));
        let mut i: Instance<Damper> = if fmi3 {
            fmi_layer::fmi3::new_instance("t", Kind::CoSimulation, cb, false, None)
        } else {
            Instance::new("t", Kind::CoSimulation, cb, false, None)
        };
        let h = i.get_fmu_state(None).unwrap();
        let n = i.serialized_size(h).unwrap();
        let mut small = vec![0u8; n - 1];
        assert_eq!(i.serialize(h, &mut small), Status::Error);
        let m = log.0.lock().unwrap().last().unwrap().clone();
        assert!(m.contains("too small") && m.contains(want), "{m}");
        assert!(!m.contains(other), "{m}");
    }
}
