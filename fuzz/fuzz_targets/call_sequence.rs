//! Call-sequence fuzzer of the HydraulicDamper FMI 2.0 C ABI (`hydraulic_damper::ffi`).
//!
//! The input bytes are decoded into a sequence of FMI calls on up to two instances (see
//! `docs/robustness.md` for the byte format). Every call goes through the real `extern "C"`
//! entry points with C-style arguments: NULL strings, NULL arrays with n > 0, arbitrary value
//! references, NaN/inf/subnormal/huge values, arbitrary FMU-state handles (live ones also
//! passed the other way round from the standard: by value where it wants a pointer to the
//! importer's variable, as fmusim does, and a pointer where it wants the value) and byte blobs.
//! Only pointers the C contract allows are passed (NULL or valid: a live handle is the address
//! of the FMU's cell holding it), never dangling ones.
//!
//! Instances are Co-Simulation or Model Exchange (fmuType 1 or 0), and every function is called on
//! both kinds. After each call the harness checks, against its own model of the FMI 2.0 state
//! machines (Co-Simulation section 4.2.4, Model Exchange section 3.2.3) and by peeking at the
//! instance between calls:
//! - no panic at all (libfuzzer-sys aborts on any panic, caught or not) and never fmi2Fatal
//!   (in a build without `panic-probe` a Fatal can only come from a caught panic);
//! - a call not allowed in the current state returns fmi2Error and leaves the Error state;
//! - a call that fails (Error or Discard) changes none of the model data;
//! - an accepted set stores exactly the values given; Real values read with fmi2OK (outputs,
//!   derivatives, directional derivatives, parameters) are finite, never NaN;
//! - FMU-state handles are valid exactly while live; restoring a state restores the data and
//!   the state-machine state bit for bit; serialized blobs round-trip;
//! - every logger message is a valid string with a known category, status and instance name.
//!
//! What the FMI 3.0 target shares (the input decoder, snapshots, the checks every call gets, the
//! instance slots and the FMU-state functions) is in the harness library (`fuzz/src/`); this file
//! has the FMI 2.0 signatures, state machines and checks.

#![no_main]

use std::ffi::{c_char, c_uint, c_void, CStr, CString};
use std::ptr::{null, null_mut};

use fmi_sys::fmi2::*;
use hydraulic_damper_fuzz::fmu::{
    ffi, state, variables, Causality, Instance, Kind, Mode, Params, Type, Variability,
};
use hydraulic_damper_fuzz::fmu_state::{self, StateAbi, StateNames};
use hydraulic_damper_fuzz::input::{arr, arr_mut, run, set_time_arg, step_args, Input};
use hydraulic_damper_fuzz::oracle::{
    self, check_log_category, log_categories, observe, Snapshot, SIZE, S_ERROR, S_FATAL, S_OK,
    S_WARNING,
};
use hydraulic_damper_fuzz::slots::{self, Component, Core, Handle};
use libfuzzer_sys::fuzz_target;

fn guid() -> &'static str {
    static G: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    G.get_or_init(hydraulic_damper_fuzz::fmu::guid)
}

// ---- the logger -----------------------------------------------------------------------------

extern "C" {
    // c/logger.c: the variadic logger, which formats and calls fuzz_log_sink.
    fn fuzz_logger(
        env: fmi2ComponentEnvironment,
        instance_name: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    );
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// What the logger of one instance slot expects and has seen.
struct Env {
    /// The instance name passed to fmi2Instantiate (None for NULL).
    name: Option<Vec<u8>>,
    messages: u64,
}

#[no_mangle]
extern "C" fn fuzz_log_sink(
    env: *mut c_void,
    instance_name: *const c_char,
    status: c_uint,
    category: *const c_char,
    message: *const c_char,
) {
    assert!(!env.is_null(), "logger called with a NULL environment");
    // SAFETY: env is the Box<Env> of a slot, alive for the whole run.
    let env = unsafe { &mut *(env as *mut Env) };
    env.messages += 1;
    assert!(status <= 4, "logger status {status} out of range");
    assert!(!instance_name.is_null(), "logger instance name is NULL");
    assert!(!category.is_null(), "logger category is NULL");
    assert!(!message.is_null(), "logger message is NULL");
    // SAFETY: checked non-NULL; the FMU passes NUL-terminated strings.
    let (name, cat) = unsafe { (CStr::from_ptr(instance_name), CStr::from_ptr(category)) };
    check_log_category(cat);
    if let Some(expected) = &env.name {
        // Names are passed on as given, with a NUL... no: C strings cannot hold NUL; invalid
        // UTF-8 is replaced (to_string_lossy), so compare only valid UTF-8 names.
        if std::str::from_utf8(expected).is_ok() {
            assert_eq!(
                name.to_bytes(),
                &expected[..],
                "logger got a wrong instance name"
            );
        }
    }
}

// ---- the value references drawn (a byte below VRS.len() * 5 draws one of these) ------------

const VRS: &[u32] = &[
    1,
    2,
    3,
    10,
    11,
    12,
    13,
    14,
    15,
    16,
    17,
    18,
    19,
    100,
    101,
    102,
    103,
    104,
    105,
    106,
    107,
    108,
    109,
    110,
    111,
    112,
    113,
    114,
    115,
    200,
    201,
    202,
    0,
    3,
    9,
    20,
    99,
    116,
    199,
    203,
    0xDEAD,
    u32::MAX,
    0x8000_0001,
    117,
    120,
    121,
    122,
    123,
    124,
    125,
    126,
    127,
    128,
    210,
    211,
    212,
    // The outputs, parameters and switch of the optional terms (docs/model.md D16-D18).
    21,
    22,
    130,
    131,
    132,
    133,
    134,
    135,
    140,
    141,
    142,
    143,
    144,
];

// ---- the oracle: FMI 2.0 CS and ME state machines --------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum F {
    SetDebugLogging,
    SetupExperiment,
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    GetX,
    SetReal,
    /// fmi2SetInteger, fmi2SetBoolean, fmi2SetString.
    SetOther,
    FmuState,
    DirDer,
    // Co-Simulation
    SetInDer,
    GetOutDer,
    DoStep,
    CancelStep,
    GetStatusX,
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
    GetNominals,
}

impl F {
    /// `Some(kind)`: a function of that interface only (an error on an instance of the other).
    fn interface(self) -> Option<Kind> {
        use F::*;
        match self {
            SetInDer | GetOutDer | DoStep | CancelStep | GetStatusX => Some(Kind::CoSimulation),
            EnterEventMode
            | NewDiscreteStates
            | EnterContinuousTimeMode
            | CompletedIntegratorStep
            | SetTime
            | SetContinuousStates
            | GetEventIndicators
            | GetContinuousStates
            | GetDerivatives
            | GetNominals => Some(Kind::ModelExchange),
            _ => None,
        }
    }
}

/// The states in which the standard allows each function, written from the standard's tables
/// (FMI 2.0: Co-Simulation section 4.2.4, Model Exchange section 3.2.3), independently of the
/// FMU's own masks (fmi-layer/src/fmi2/machine.rs). A function of the other interface is never
/// allowed.
fn allowed(f: F, kind: Kind, m: Mode) -> bool {
    use Mode::*;
    if f.interface().is_some_and(|k| k != kind) {
        return false;
    }
    match kind {
        Kind::CoSimulation => match f {
            F::SetDebugLogging | F::Reset | F::FmuState => m != Fatal,
            F::SetupExperiment | F::EnterInit => m == Instantiated,
            F::ExitInit => m == InitializationMode,
            F::Terminate => matches!(m, StepComplete | StepFailed | StepCanceled),
            F::GetX | F::DirDer => matches!(
                m,
                InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated | Error
            ),
            F::SetReal | F::SetOther | F::SetInDer => {
                matches!(m, Instantiated | InitializationMode | StepComplete)
            }
            F::GetOutDer => matches!(
                m,
                StepComplete | StepFailed | StepCanceled | Terminated | Error
            ),
            F::DoStep => m == StepComplete,
            F::CancelStep => false, // stepInProgress never happens
            F::GetStatusX => matches!(m, StepComplete | StepFailed | Terminated),
            _ => false,
        },
        // Section 3.2.3: columns instantiated, Initialization Mode, Event Mode, Continuous-Time
        // Mode, terminated, error, fatal.
        Kind::ModelExchange => match f {
            F::SetDebugLogging | F::Reset | F::FmuState => m != Fatal,
            F::SetupExperiment | F::EnterInit => m == Instantiated,
            F::ExitInit => m == InitializationMode,
            F::Terminate => matches!(m, EventMode | ContinuousTimeMode),
            F::GetX | F::DirDer => matches!(
                m,
                InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error
            ),
            // In Continuous-Time Mode only continuous inputs (checked per variable below).
            F::SetReal => matches!(
                m,
                Instantiated | InitializationMode | EventMode | ContinuousTimeMode
            ),
            F::SetOther => matches!(m, Instantiated | InitializationMode | EventMode),
            F::EnterEventMode => matches!(m, EventMode | ContinuousTimeMode),
            F::NewDiscreteStates | F::EnterContinuousTimeMode => m == EventMode,
            F::CompletedIntegratorStep | F::SetContinuousStates => m == ContinuousTimeMode,
            F::SetTime => matches!(m, EventMode | ContinuousTimeMode),
            F::GetEventIndicators | F::GetContinuousStates => matches!(
                m,
                InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error
            ),
            F::GetDerivatives => {
                matches!(m, EventMode | ContinuousTimeMode | Terminated | Error)
            }
            F::GetNominals => matches!(
                m,
                Instantiated | EventMode | ContinuousTimeMode | Terminated | Error
            ),
            _ => false,
        },
    }
}

/// The position of the reported valve in [`key`].
const REPORTED_VALVE_AT: usize = 22 + 6;

/// The data a failed call must leave alone, as bits: the model's public fields, the time and
/// the stop time. The valve is included once it is a discrete state (not tracking, i.e. Model
/// Exchange after initialization); while it tracks v_rel it is a cache of the inputs.
fn key(i: &Instance) -> Vec<u64> {
    let m = i.model();
    let p = &m.params;
    let mut v: Vec<u64> = [
        p.rho,
        p.cd1,
        p.cd2,
        p.a_p,
        p.a_r,
        p.a1,
        p.a2,
        p.gamma,
        p.v0,
        p.p0,
        p.nu,
        p.k,
        p.m,
        p.x_i,
        m.s_rel,
        m.v_rel,
        m.ds[0],
        m.ds[1],
        m.dv[0],
        m.dv[1],
        m.energy,
        i.time(),
    ]
    .iter()
    .map(|x| x.to_bits())
    .collect();
    v.push(p.n as u32 as u64);
    v.push(u64::from(p.relief));
    v.push(u64::from(p.relief_split));
    v.push(i.stop_time().map_or(u64::MAX, f64::to_bits));
    v.push(u64::from(i.stop_time().is_some()));
    v.push(u64::from(m.tracking));
    debug_assert_eq!(v.len(), REPORTED_VALVE_AT);
    v.push(m.reported_valve as u32 as u64);
    if !m.tracking {
        v.push(m.valve as u32 as u64);
    }
    // After the valve (so that REPORTED_VALVE_AT stays): the parameters of the relief settings
    // (D15) and of the optional terms (D16-D18), the input u_orifice, and the end-stop contact
    // (a discrete state like the valve: in the key once it no longer tracks s_rel).
    v.extend(newer_reals(p).iter().map(|x| x.to_bits()));
    v.push(p.relief_setting as u32 as u64);
    v.push(u64::from(p.stops));
    v.push(m.reported_stop as u32 as u64);
    if !m.tracking {
        v.push(m.stop as u32 as u64);
    }
    v
}

/// The Real parameters of the relief settings (docs/model.md D15) and of the optional terms
/// (D16-D18), and the input u_orifice (D18), which it stores with the parameters.
fn newer_reals(p: &Params) -> [f64; 19] {
    [
        p.p_relief_rebound,
        p.p_relief_compression,
        p.f_relief_rebound,
        p.f_relief_compression,
        p.a1_scale_rebound,
        p.a1_scale_compression,
        p.a2_scale_rebound,
        p.a2_scale_compression,
        p.c_ls_rebound,
        p.c_ls_compression,
        p.c_hs_rebound,
        p.c_hs_compression,
        p.f_friction,
        p.v_friction,
        p.s_rebound_stop,
        p.s_bump_stop,
        p.k_stop,
        p.k3_stop,
        p.u_orifice,
    ]
}

fn model_finite(i: &Instance) -> bool {
    let m = i.model();
    let p = &m.params;
    let mode_independent = [
        m.s_rel,
        m.v_rel,
        m.ds[0],
        m.ds[1],
        m.dv[0],
        m.dv[1],
        i.time(),
        m.energy,
        i.stop_time().unwrap_or(0.0),
    ];
    let params = [
        p.rho, p.cd1, p.cd2, p.a_p, p.a_r, p.a1, p.a2, p.gamma, p.v0, p.p0, p.nu, p.k, p.m, p.x_i,
    ];
    // The relief settings (D15) and the optional terms (D16-D18).
    let newer = newer_reals(p);
    mode_independent
        .iter()
        .chain(&params)
        .chain(&newer)
        .all(|x| x.is_finite())
        && (-1..=1).contains(&m.valve)
        && (-1..=1).contains(&m.reported_valve)
        && (-1..=1).contains(&m.stop)
        && (-1..=1).contains(&m.reported_stop)
}

/// Bugs found by this fuzzer and reported (reproducers in fuzz/regressions/call_sequence/).
#[derive(Clone, Copy, Debug)]
enum KnownBug {
    /// fmi2GetRealOutputDerivatives returns inf or NaN with fmi2OK (products with huge input
    /// derivatives are not checked for overflow).
    OutputDerivative,
    /// fmi2DoStep returns fmi2OK with a non-finite time or input derivative in the model
    /// (t + h, ds[0] + ds[1]*h, dv[0] + dv[1]*h overflow); its FMU state then does not deserialize.
    StepOverflow,
    /// fmi2DeSerializeFMUstate accepts non-finite parameters in states of the Instantiated and
    /// InitializationMode states; fmi2SetFMUstate then puts NaN into the model.
    NonFiniteState,
    /// fmi2DeSerializeFMUstate accepts a state whose state-machine state is Fatal (which
    /// fmi2GetFMUstate can never produce); fmi2SetFMUstate of it makes the instance Fatal.
    FatalState,
    /// fmi2SerializeFMUstate writes a state that fmi2DeSerializeFMUstate refuses (a state got in
    /// the Error state entered from Instantiated, whose parameters were never cross-checked).
    UndeserializableState,
    /// fmi2SetReal's fast path for inputs in stepComplete checks only the last value of a
    /// value reference given twice: [s_rel, s_rel] = [NaN, 0.01] returns fmi2OK.
    OverwrittenBadInput,
    /// A failed fmi2GetReal acknowledges a valve event: the general path reports events after
    /// each variable computed on request (Instance::real_slow), before a later value reference
    /// of the same call fails, so the call returns fmi2Error but has logged "relief valve
    /// opened" and changed the reported valve position.
    FailedGetReportsEvent,
}

/// FUZZ_KNOWN_BUGS=FatalState,StepOverflow (names of [`KnownBug`], or `all`) makes those known
/// bugs end an input quietly instead of being a crash, so that a run keeps looking for other
/// bugs while the known ones are not fixed yet (scripts/fuzz.sh sets it from the reproducers
/// that still fail).
fn known_bug(b: KnownBug) -> bool {
    static LIST: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    static SEEN: std::sync::Mutex<u8> = std::sync::Mutex::new(0);
    let list = LIST.get_or_init(|| std::env::var("FUZZ_KNOWN_BUGS").unwrap_or_default());
    let name = format!("{b:?}");
    let ignore = list == "all" || list.split(',').any(|x| x.trim() == name);
    if ignore {
        let mut seen = SEEN.lock().unwrap();
        let bit = 1u8 << (b as u8);
        if *seen & bit == 0 {
            *seen |= bit;
            eprintln!("call_sequence: known bug {name} hit (ignored: FUZZ_KNOWN_BUGS)");
        }
    }
    ignore
}

// ---- the harness ------------------------------------------------------------------------------

struct Harness {
    core: Core<Env>,
    /// The callbacks of each slot's instance (their environment is the slot's Env).
    callbacks: [Box<fmi2CallbackFunctions>; 2],
    /// Set when a known bug listed in FUZZ_KNOWN_BUGS was hit: the rest of the input is skipped.
    stop: bool,
}

impl Harness {
    fn new() -> Harness {
        let mut core = Core::new(
            || Env {
                name: None,
                messages: 0,
            },
            ffi::fmi2FreeInstance,
        );
        let mut callbacks = |s: usize| {
            Box::new(fmi2CallbackFunctions {
                logger: Some(fuzz_logger),
                allocateMemory: Some(calloc),
                freeMemory: Some(free),
                stepFinished: None,
                componentEnvironment: core.slots[s].env_ptr(),
            })
        };
        let callbacks = [callbacks(0), callbacks(1)];
        Harness {
            core,
            callbacks,
            stop: false,
        }
    }

    fn instantiate(&mut self, s: usize, inp: &mut Input) {
        self.core.free_instance(s);
        let guid = guid();
        let v = inp.u8();
        let name: Option<CString> = match v % 16 {
            0 => None,
            1 => Some(CString::new("").unwrap()),
            2 => Some(CString::new("%s%n%p%%").unwrap()),
            3 => Some(inp.text()),
            4 => Some(CString::new("x".repeat(3000)).unwrap()),
            _ => Some(CString::new(format!("damper{s}")).unwrap()),
        };
        let ty: fmi2Type = match (v >> 4) % 8 {
            0 => fmi2Type_fmi2ModelExchange,
            1 => 7,
            _ => fmi2Type_fmi2CoSimulation,
        };
        let g = inp.u8();
        let guid_c: Option<CString> = match g % 16 {
            0 => None,
            1 => Some(CString::new("").unwrap()),
            2 => Some(CString::new(&guid[..guid.len() - 1]).unwrap()),
            3 => Some(CString::new(format!("{guid}x")).unwrap()),
            4 => Some(CString::new(guid.to_uppercase()).unwrap()),
            5 => Some(inp.text()),
            _ => Some(CString::new(guid).unwrap()),
        };
        let res: Option<CString> = match (g >> 4) % 8 {
            0 => None,
            1 => Some(CString::new("file:///tmp/resources/").unwrap()),
            2 => Some(CString::new("file:///%zz%4").unwrap()),
            3 => Some(CString::new("http://example/").unwrap()),
            4 => Some(inp.text()),
            5 => Some(CString::new("file://localhost/tmp/%20x").unwrap()),
            _ => Some(CString::new("").unwrap()),
        };
        let cb = inp.u8();
        let slot = &mut self.core.slots[s];
        let callbacks = &mut self.callbacks[s];
        slot.env.name = name.as_ref().map(|n| n.as_bytes().to_vec());
        callbacks.logger = if cb % 8 == 1 { None } else { Some(fuzz_logger) };
        let functions: *const fmi2CallbackFunctions = if cb.is_multiple_of(8) && cb != 0 {
            null()
        } else {
            &**callbacks
        };
        let p = |x: &Option<CString>| x.as_ref().map_or(null(), |x| x.as_ptr());
        // SAFETY: strings NULL or NUL-terminated, functions NULL or valid.
        let c = unsafe {
            ffi::fmi2Instantiate(
                p(&name),
                ty,
                p(&guid_c),
                p(&res),
                functions,
                fmi2Boolean::from(cb & 0x10 != 0),
                fmi2Boolean::from(cb & 0x20 != 0),
            )
        };
        let valid = name.is_some()
            && (ty == fmi2Type_fmi2CoSimulation || ty == fmi2Type_fmi2ModelExchange)
            && guid_c.as_ref().map(|g| g.as_bytes()) == Some(guid.as_bytes())
            && !functions.is_null();
        assert_eq!(
            !c.is_null(),
            valid,
            "fmi2Instantiate: accepted/refused wrongly (name {name:?}, type {ty}, guid {guid_c:?})"
        );
        slot.c = c;
        slot.states.clear();
        if !c.is_null() {
            slot.kind = if ty == fmi2Type_fmi2ModelExchange {
                Kind::ModelExchange
            } else {
                Kind::CoSimulation
            };
            assert_eq!(slot.inst().mode(), Mode::Instantiated);
            assert_eq!(
                slot.inst().kind(),
                slot.kind,
                "fmi2Instantiate: wrong interface"
            );
        }
    }

    /// A valid instance with the logger (used when an op finds the slot empty), of `kind`.
    fn ensure(&mut self, s: usize, kind: Kind) {
        if self.core.slots[s].c.is_null() {
            let guid = CString::new(guid()).unwrap();
            let name = CString::new(format!("damper{s}")).unwrap();
            let slot = &mut self.core.slots[s];
            let callbacks = &mut self.callbacks[s];
            slot.env.name = Some(name.as_bytes().to_vec());
            callbacks.logger = Some(fuzz_logger);
            // SAFETY: valid arguments.
            slot.c = unsafe {
                ffi::fmi2Instantiate(
                    name.as_ptr(),
                    kind as fmi2Type,
                    guid.as_ptr(),
                    null(),
                    &**callbacks,
                    0,
                    0,
                )
            };
            assert!(!slot.c.is_null());
            slot.kind = kind;
            slot.states.clear();
        }
    }

    /// Runs one call of function class `f` on slot `s` and checks the generic invariants.
    /// `next_ok` is the state the call moves to when it succeeds (None: unchanged). Returns the
    /// status, the state before and the instance's data before (a snapshot).
    fn call(
        &mut self,
        s: usize,
        f: F,
        next_ok: Option<Mode>,
        body: impl FnOnce(fmi2Component) -> fmi2Status,
    ) -> (fmi2Status, Mode, Snapshot) {
        let kind = self.core.slots[s].kind;
        let o = observe(&self.core.slots[s], s, f, key, body);
        let (st, mode0, mode1) = (o.st, o.mode0, o.mode1);
        let i = self.core.slots[s].inst();
        assert!(
            st <= S_FATAL,
            "{f:?}: status {st} is not a valid fmi2Status here"
        );
        assert_ne!(
            st, S_FATAL,
            "{f:?}: fmi2Fatal in a build without panic-probe (a panic was caught)"
        );
        let ok_here = allowed(f, kind, mode0);
        oracle::check_refused("fmi2", f, kind, &o, ok_here);
        // Without panic-probe nothing may put an instance into the Fatal state.
        if mode1 == Mode::Fatal && mode0 != Mode::Fatal {
            if f == F::FmuState && known_bug(KnownBug::FatalState) {
                self.stop = true;
            } else {
                panic!("{f:?} (status {st}) put the instance into the Fatal state");
            }
        }
        // The hot-path byte is current; the instance is in a state of its interface.
        oracle::check_consistent(f, kind, i, &o);
        // The model never holds a non-finite number (everything is validated on the way in).
        if !model_finite(i) {
            let class = match f {
                F::DoStep => Some(KnownBug::StepOverflow),
                F::FmuState => Some(KnownBug::NonFiniteState),
                _ => None,
            };
            if class.is_some_and(known_bug) {
                self.stop = true;
            } else {
                panic!(
                    "{f:?} (status {st}) left a non-finite value in the model: {:?}",
                    o.snap1
                );
            }
        }
        oracle::check_valve_discrete(
            f,
            &o,
            matches!(f, F::NewDiscreteStates | F::FmuState | F::Reset),
        );
        if st == S_ERROR {
            let want = if mode0 == Mode::Fatal {
                Mode::Fatal
            } else {
                Mode::Error
            };
            assert_eq!(
                mode1, want,
                "{f:?}: fmi2Error in {mode0:?} must lead to {want:?}"
            );
            let (key0, key1) = (&o.key0, &o.key1);
            if key0 != key1
                && f == F::GetX
                && key0.len() == key1.len()
                && key0.iter().zip(key1).filter(|(a, b)| a != b).count() == 1
                && key0[REPORTED_VALVE_AT] != key1[REPORTED_VALVE_AT]
                && known_bug(KnownBug::FailedGetReportsEvent)
            {
                self.stop = true;
            } else {
                assert_eq!(key0, key1, "{f:?}: a failed call changed the model data");
            }
        } else {
            oracle::check_discard_or_success("fmi2", f, &o, ok_here, next_ok, f == F::FmuState);
        }
        (st, mode0, o.snap0)
    }

    fn step(&mut self, inp: &mut Input) {
        let (op, s, kind) = slots::op(inp);
        match op {
            0 => return self.instantiate(s, inp),
            1 => return self.core.free_instance(s),
            22 => return self.tamper(inp),
            29 => return self.null_component(inp),
            // Bit 6 of the op byte: the interface of an instance made on demand.
            _ => self.ensure(s, kind),
        }
        match op {
            2 => {
                let on = inp.u8();
                let n = inp.count();
                let names = oracle::debug_categories(inp, n, "%s%n", log_categories().len() - 1);
                let ptrs: Vec<fmi2String> = names
                    .iter()
                    .map(|x| x.as_ref().map_or(null(), |x| x.as_ptr()))
                    .collect();
                let null_arr = on & 0x80 != 0;
                self.call(s, F::SetDebugLogging, None, |c| unsafe {
                    ffi::fmi2SetDebugLogging(c, fmi2Boolean::from(on & 1), n, arr(&ptrs, null_arr))
                });
            }
            3 => {
                let flags = inp.u8();
                let (tol, start, stop) = (inp.f64(), inp.f64(), inp.f64());
                let (st, _, _) = self.call(s, F::SetupExperiment, None, |c| unsafe {
                    ffi::fmi2SetupExperiment(
                        c,
                        fmi2Boolean::from(flags & 1),
                        tol,
                        start,
                        fmi2Boolean::from(flags & 2 != 0),
                        stop,
                    )
                });
                if st == S_OK {
                    oracle::check_setup(self.core.slots[s].inst(), start, flags & 2 != 0);
                }
            }
            4 => {
                self.call(
                    s,
                    F::EnterInit,
                    Some(Mode::InitializationMode),
                    |c| unsafe { ffi::fmi2EnterInitializationMode(c) },
                );
            }
            5 => self.exit_init(s),
            6 => {
                self.call(s, F::Terminate, Some(Mode::Terminated), |c| unsafe {
                    ffi::fmi2Terminate(c)
                });
            }
            7 => {
                let (st, _, _) = self.call(s, F::Reset, Some(Mode::Instantiated), |c| unsafe {
                    ffi::fmi2Reset(c)
                });
                if st == S_OK {
                    oracle::check_reset("fmi2Reset", self.core.slots[s].inst(), guid());
                }
            }
            8 => self.get_real(s, inp),
            9 => {
                let (n, np) = (inp.count(), inp.u8());
                let vrs = inp.vrs(n);
                let mut out = vec![i32::MIN + 7; n];
                let (st, _, _) = self.call(s, F::GetX, None, |c| unsafe {
                    ffi::fmi2GetInteger(c, arr(&vrs, np == 1), n, arr_mut(&mut out, np == 2))
                });
                if (np == 1 || np == 2) && n > 0 {
                    assert_eq!(st, S_ERROR, "fmi2GetInteger with a NULL array");
                }
                if st == S_OK {
                    let m = *self.core.slots[s].inst().model();
                    for (&vr, &x) in vrs.iter().zip(&out) {
                        match vr {
                            110 => assert_eq!(x, m.params.n),
                            120 => assert_eq!(x, m.params.relief_setting),
                            17 => {
                                assert!((-1..=1).contains(&x), "valve = {x}");
                                assert_eq!(x, m.valve, "fmi2GetInteger(valve)");
                            }
                            _ => panic!("fmi2GetInteger OK for vr {vr}"),
                        }
                    }
                }
            }
            10 => {
                let (n, np) = (inp.count(), inp.u8());
                let vrs = inp.vrs(n);
                let mut out = vec![-5; n];
                let (st, _, _) = self.call(s, F::GetX, None, |c| unsafe {
                    ffi::fmi2GetBoolean(c, arr(&vrs, np == 1), n, arr_mut(&mut out, np == 2))
                });
                if (np == 1 || np == 2) && n > 0 {
                    assert_eq!(st, S_ERROR);
                }
                if st == S_OK {
                    let p = self.core.slots[s].inst().model().params;
                    for (&vr, &x) in vrs.iter().zip(&out) {
                        let want = match vr {
                            111 => p.relief,
                            116 => p.relief_split,
                            140 => p.stops,
                            _ => panic!("fmi2GetBoolean OK for vr {vr}"),
                        };
                        assert_eq!(x, fmi2Boolean::from(want), "Boolean vr {vr}");
                    }
                }
            }
            11 => {
                let (n, np) = (inp.count(), inp.u8());
                let vrs = inp.vrs(n);
                let mut out: Vec<fmi2String> = vec![null(); n];
                let (st, _, _) = self.call(s, F::GetX, None, |c| unsafe {
                    ffi::fmi2GetString(c, arr(&vrs, np == 1), n, arr_mut(&mut out, np == 2))
                });
                if n > 0 {
                    assert_eq!(st, S_ERROR, "there are no String variables");
                }
            }
            12 => self.set_real(s, inp),
            13 => {
                let (n, np) = (inp.count(), inp.u8());
                let vrs = inp.vrs(n);
                let vals: Vec<i32> = (0..n).map(|_| inp.i32()).collect();
                let (st, _, _) = self.call(s, F::SetOther, None, |c| unsafe {
                    ffi::fmi2SetInteger(c, arr(&vrs, np == 1), n, arr(&vals, np == 2))
                });
                if (np == 1 || np == 2) && n > 0 {
                    assert_eq!(st, S_ERROR);
                }
                if st == S_OK {
                    let p = self.core.slots[s].inst().model().params;
                    for (k, (&vr, &x)) in vrs.iter().zip(&vals).enumerate() {
                        if vrs[k + 1..].contains(&vr) {
                            continue; // the last value of a value reference counts
                        }
                        match vr {
                            110 => {
                                assert_eq!(p.n, x);
                                assert!(x >= 1, "n = {x} accepted");
                            }
                            120 => {
                                assert_eq!(p.relief_setting, x);
                                assert!((1..=3).contains(&x), "reliefSetting = {x} accepted");
                            }
                            _ => panic!("fmi2SetInteger OK for vr {vr}"),
                        }
                    }
                }
            }
            14 => {
                let (n, np) = (inp.count(), inp.u8());
                let vrs = inp.vrs(n);
                let vals: Vec<i32> = (0..n).map(|_| inp.i32()).collect();
                let (st, _, _) = self.call(s, F::SetOther, None, |c| unsafe {
                    ffi::fmi2SetBoolean(c, arr(&vrs, np == 1), n, arr(&vals, np == 2))
                });
                if (np == 1 || np == 2) && n > 0 {
                    assert_eq!(st, S_ERROR);
                }
                if st == S_OK {
                    let p = self.core.slots[s].inst().model().params;
                    for (k, (&vr, &x)) in vrs.iter().zip(&vals).enumerate() {
                        if vrs[k + 1..].contains(&vr) {
                            continue; // the last value of a value reference counts
                        }
                        let got = match vr {
                            111 => p.relief,
                            116 => p.relief_split,
                            140 => p.stops,
                            _ => panic!("fmi2SetBoolean OK for vr {vr}"),
                        };
                        assert_eq!(got, x != 0, "Boolean vr {vr} not stored as given");
                    }
                }
            }
            15 => {
                let (n, np) = (inp.count(), inp.u8());
                let vrs = inp.vrs(n);
                let strs: Vec<CString> = (0..n).map(|_| inp.text()).collect();
                let ptrs: Vec<fmi2String> = strs
                    .iter()
                    .enumerate()
                    .map(|(k, x)| {
                        if np & 0x10 != 0 && k == 0 {
                            null()
                        } else {
                            x.as_ptr()
                        }
                    })
                    .collect();
                let (st, _, _) = self.call(s, F::SetOther, None, |c| unsafe {
                    ffi::fmi2SetString(c, arr(&vrs, np == 1), n, arr(&ptrs, np == 2))
                });
                if n > 0 {
                    assert_eq!(st, S_ERROR, "there are no String variables");
                }
            }
            16 => fmu_state::get(self, s, inp),
            17 => fmu_state::set(self, s, inp),
            18 => fmu_state::free(self, s, inp),
            19 => fmu_state::size(self, s, inp),
            20 => fmu_state::serialize(self, s, inp),
            21 => fmu_state::deserialize(self, s, inp),
            23 => self.directional(s, inp),
            24 => {
                let (n, np) = (inp.count(), inp.u8());
                let vrs = inp.vrs(n);
                let ord: Vec<i32> = (0..n).map(|_| inp.i32()).collect();
                let vals: Vec<f64> = (0..n).map(|_| inp.f64()).collect();
                let (st, _, _) = self.call(s, F::SetInDer, None, |c| unsafe {
                    ffi::fmi2SetRealInputDerivatives(
                        c,
                        arr(&vrs, np == 1),
                        n,
                        arr(&ord, np == 2),
                        arr(&vals, np == 3),
                    )
                });
                if (1..=3).contains(&np) && n > 0 {
                    assert_eq!(st, S_ERROR);
                }
                if st == S_OK {
                    let m = *self.core.slots[s].inst().model();
                    for ((&vr, &o), &x) in vrs.iter().zip(&ord).zip(&vals) {
                        // u_orifice (vr 3) is held over a step (docs/model.md D18): only a
                        // derivative of 0 is accepted, and nothing is stored.
                        assert!(
                            vr == 1 || vr == 2 || (vr == 3 && x == 0.0),
                            "input derivative {x} accepted for vr {vr}"
                        );
                        assert!(o == 1 || o == 2, "order {o} accepted");
                        assert!(x.is_finite(), "non-finite derivative {x} accepted");
                    }
                    // The last occurrence of each (vr, order) is stored.
                    for (k, (&vr, &o)) in vrs.iter().zip(&ord).enumerate().rev() {
                        if vrs[k + 1..]
                            .iter()
                            .zip(&ord[k + 1..])
                            .any(|(&v2, &o2)| v2 == vr && o2 == o)
                            || vr == 3
                        {
                            continue;
                        }
                        let slot = if vr == 1 { m.ds } else { m.dv };
                        assert_eq!(slot[(o - 1) as usize].to_bits(), vals[k].to_bits());
                    }
                }
            }
            25 => {
                let (n, np) = (inp.count(), inp.u8());
                let vrs = inp.vrs(n);
                let ord: Vec<i32> = (0..n).map(|_| inp.i32()).collect();
                let mut out = vec![f64::NAN; n];
                let (st, _, _) = self.call(s, F::GetOutDer, None, |c| unsafe {
                    ffi::fmi2GetRealOutputDerivatives(
                        c,
                        arr(&vrs, np == 1),
                        n,
                        arr(&ord, np == 2),
                        arr_mut(&mut out, np == 3),
                    )
                });
                if (1..=3).contains(&np) && n > 0 {
                    assert_eq!(st, S_ERROR);
                }
                if st == S_OK {
                    for (&vr, &x) in vrs.iter().zip(&out) {
                        if !x.is_finite() && known_bug(KnownBug::OutputDerivative) {
                            self.stop = true;
                            return;
                        }
                        assert!(
                            x.is_finite(),
                            "fmi2GetRealOutputDerivatives: vr {vr} = {x} with fmi2OK"
                        );
                    }
                }
            }
            26 => {
                let time = self.core.slots[s].inst().time();
                let (sel, t, h) = step_args(inp, time);
                let (st, _, m0) = self.call(s, F::DoStep, None, |c| unsafe {
                    ffi::fmi2DoStep(c, t, h, fmi2Boolean::from(sel & 0x40 != 0))
                });
                if st == S_OK {
                    let i = self.core.slots[s].inst();
                    let m = *i.model();
                    assert!(m.energy.is_finite(), "energy {}", m.energy);
                    oracle::check_step("fmi2DoStep", i, t, h, m0.model.energy);
                }
            }
            27 => self.me_call(s, inp),
            28 => self.status_calls(s, inp),
            30 => {
                // Setup + enter + exit: reach stepComplete quickly.
                let start = inp.f64();
                let stop = inp.f64();
                let flags = inp.u8();
                let has_stop = flags & 1;
                self.call(s, F::SetupExperiment, None, |c| unsafe {
                    ffi::fmi2SetupExperiment(c, 0, 0.0, start, fmi2Boolean::from(has_stop), stop)
                });
                self.call(
                    s,
                    F::EnterInit,
                    Some(Mode::InitializationMode),
                    |c| unsafe { ffi::fmi2EnterInitializationMode(c) },
                );
                self.exit_init(s);
                // Model Exchange: the event iteration and Continuous-Time Mode (bit 1).
                if flags & 2 != 0 && self.core.slots[s].kind == Kind::ModelExchange {
                    self.new_discrete_states(s, false);
                    self.call(
                        s,
                        F::EnterContinuousTimeMode,
                        Some(Mode::ContinuousTimeMode),
                        |c| unsafe { ffi::fmi2EnterContinuousTimeMode(c) },
                    );
                }
            }
            31 => {
                // Both inputs at once.
                let vals = [inp.f64(), inp.f64()];
                self.set_real_checked(s, &[1, 2], &vals, 0);
            }
            _ => unreachable!(),
        }
    }

    fn get_real(&mut self, s: usize, inp: &mut Input) {
        let (n, np) = (inp.count(), inp.u8());
        let vrs = inp.vrs(n);
        let mut out = vec![-7.25e100; n];
        let (st, _, _) = self.call(s, F::GetX, None, |c| unsafe {
            ffi::fmi2GetReal(c, arr(&vrs, np == 1), n, arr_mut(&mut out, np == 2))
        });
        if (np == 1 || np == 2) && n > 0 {
            assert_eq!(st, S_ERROR);
        }
        if st == S_OK {
            let m = *self.core.slots[s].inst().model();
            for (&vr, &x) in vrs.iter().zip(&out) {
                let v = variables::lookup(vr).expect("fmi2GetReal OK for an unknown vr");
                assert_eq!(
                    v.ty,
                    Type::Real,
                    "fmi2GetReal OK for vr {vr} of type {:?}",
                    v.ty
                );
                assert!(x.is_finite(), "fmi2GetReal: {} = {x} with fmi2OK", v.name);
                if v.causality == Causality::Input {
                    let want = match vr {
                        1 => m.s_rel,
                        3 => m.params.u_orifice,
                        _ => m.v_rel,
                    };
                    assert_eq!(x.to_bits(), want.to_bits(), "input {} read back", v.name);
                }
                if vr == 19 {
                    assert_eq!(x.to_bits(), m.energy.to_bits());
                }
            }
        }
    }

    fn set_real(&mut self, s: usize, inp: &mut Input) {
        let (n, np) = (inp.count(), inp.u8());
        let vrs = inp.vrs(n);
        let vals: Vec<f64> = (0..n).map(|_| inp.f64()).collect();
        self.set_real_checked(s, &vrs, &vals, np);
    }

    fn set_real_checked(&mut self, s: usize, vrs: &[u32], vals: &[f64], np: u8) {
        let n = vrs.len();
        let (st, mode0, _) = self.call(s, F::SetReal, None, |c| unsafe {
            ffi::fmi2SetReal(c, arr(vrs, np == 1), n, arr(vals, np == 2))
        });
        if (np == 1 || np == 2) && n > 0 {
            assert_eq!(st, S_ERROR);
        }
        if st == S_OK {
            let m = *self.core.slots[s].inst().model();
            for (k, (&vr, &x)) in vrs.iter().zip(vals).enumerate() {
                let v = variables::lookup(vr).expect("fmi2SetReal OK for an unknown vr");
                assert_eq!(v.ty, Type::Real);
                if !x.is_finite() && known_bug(KnownBug::OverwrittenBadInput) {
                    self.stop = true;
                    return;
                }
                assert!(x.is_finite(), "fmi2SetReal accepted {} = {x}", v.name);
                // Settable: inputs (in Continuous-Time Mode only continuous ones), parameters
                // before initialization, tunable parameters between steps and in Event Mode.
                let settable = match v.causality {
                    Causality::Input => {
                        mode0 != Mode::ContinuousTimeMode
                            || v.variability == Variability::Continuous
                    }
                    Causality::Parameter => {
                        matches!(mode0, Mode::Instantiated | Mode::InitializationMode)
                            || (v.variability == Variability::Tunable
                                && matches!(mode0, Mode::StepComplete | Mode::EventMode))
                    }
                    _ => false,
                };
                assert!(
                    settable,
                    "fmi2SetReal accepted {} ({:?}, {:?}) in {mode0:?}",
                    v.name, v.causality, v.variability
                );
                if vrs[k + 1..].contains(&vr) {
                    continue;
                }
                // Read the stored value back through the FMU state bytes (field order of state.rs).
                let got = match vr {
                    1 => m.s_rel,
                    2 => m.v_rel,
                    100 => m.params.rho,
                    101 => m.params.cd1,
                    102 => m.params.cd2,
                    103 => m.params.a_p,
                    104 => m.params.a_r,
                    105 => m.params.a1,
                    106 => m.params.a2,
                    107 => m.params.gamma,
                    108 => m.params.v0,
                    109 => m.params.p0,
                    112 => m.params.nu,
                    113 => m.params.k,
                    114 => m.params.m,
                    115 => m.params.x_i,
                    121 => m.params.p_relief_rebound,
                    122 => m.params.p_relief_compression,
                    123 => m.params.f_relief_rebound,
                    124 => m.params.f_relief_compression,
                    125 => m.params.a1_scale_rebound,
                    126 => m.params.a1_scale_compression,
                    127 => m.params.a2_scale_rebound,
                    128 => m.params.a2_scale_compression,
                    // the optional terms of D16-D18, by name (their value references follow the table)
                    _ => match v.name {
                        "u_orifice" => m.params.u_orifice,
                        "c_ls_rebound" => m.params.c_ls_rebound,
                        "c_ls_compression" => m.params.c_ls_compression,
                        "c_hs_rebound" => m.params.c_hs_rebound,
                        "c_hs_compression" => m.params.c_hs_compression,
                        "F_friction" => m.params.f_friction,
                        "v_friction" => m.params.v_friction,
                        "s_rebound_stop" => m.params.s_rebound_stop,
                        "s_bump_stop" => m.params.s_bump_stop,
                        "k_stop" => m.params.k_stop,
                        "k3_stop" => m.params.k3_stop,
                        _ => panic!("fmi2SetReal OK for vr {vr}"),
                    },
                };
                assert_eq!(got.to_bits(), x.to_bits(), "{} not stored as given", v.name);
            }
        }
    }

    /// Rewrites one field of a stored blob and fixes its checksum, so that the fuzzer gets past
    /// the checksum into the value checks of deSerialize.
    fn tamper(&mut self, inp: &mut Input) {
        let Some(mut b) = self.core.blob_to_tamper(inp) else {
            return;
        };
        let body = SIZE - 8;
        let sel = inp.u8();
        // Format version 2 (fmi2/state.rs, Damper::encode): 0 magic, 8 version, 12 guid,
        // 50 kind, 51 mode, 52 time, 60 stop flag, 61 stop time, HEADER = 69: 14 parameter
        // reals, 7 model reals (s_rel, v_rel, ds, dv, energy), n, flags (relief | split << 1),
        // valve, reported valve, tracking, 8 per-direction parameter reals, reliefSetting,
        // 6 reals of docs/model.md D16, the end stops of D17 (contact, reported contact, the
        // `stops` flag, 4 reals), the control input u_orifice of D18; then the checksum.
        const H: usize = state::HEADER;
        const MODEL: usize = H + 14 * 8;
        const N: usize = MODEL + 7 * 8;
        const FLAGS: usize = N + 4;
        const VALVE: usize = FLAGS + 1;
        const REPORTED: usize = VALVE + 4;
        const TRACKING: usize = REPORTED + 4;
        const DIR: usize = TRACKING + 1;
        const SETTING: usize = DIR + 8 * 8;
        const EXT: usize = SETTING + 4;
        const STOPS: usize = EXT + 6 * 8;
        const U: usize = STOPS + 4 + 4 + 1 + 4 * 8;
        const _: () = assert!(U + 8 + 8 == SIZE);
        match sel % 8 {
            0 => b[51] = inp.u8() % 11,
            // Bit 7: a real of the optional terms (D16-D18), the `stops` flag or the contact.
            1 if sel & 0x80 != 0 => match usize::from(inp.u8()) % 13 {
                k @ 0..=5 => {
                    b[EXT + 8 * k..EXT + 8 * k + 8].copy_from_slice(&inp.f64().to_le_bytes())
                }
                k @ 6..=9 => {
                    let at = STOPS + 9 + 8 * (k - 6);
                    b[at..at + 8].copy_from_slice(&inp.f64().to_le_bytes());
                }
                10 => b[U..U + 8].copy_from_slice(&inp.f64().to_le_bytes()),
                11 => b[STOPS + 8] = inp.u8() % 3,
                _ => {
                    let at = if inp.u8() & 1 == 0 { STOPS } else { STOPS + 4 };
                    b[at..at + 4].copy_from_slice(&inp.i32().to_le_bytes());
                }
            },
            1 => {
                let k = usize::from(inp.u8()) % 23;
                if k == 22 {
                    b[SETTING..SETTING + 4].copy_from_slice(&inp.i32().to_le_bytes());
                } else {
                    let at = if k < 14 {
                        H + 8 * k
                    } else {
                        DIR + 8 * (k - 14)
                    };
                    b[at..at + 8].copy_from_slice(&inp.f64().to_le_bytes());
                }
            }
            2 => b[N..N + 4].copy_from_slice(&inp.i32().to_le_bytes()),
            3 => {
                let at = MODEL + 8 * (usize::from(inp.u8()) % 7);
                b[at..at + 8].copy_from_slice(&inp.f64().to_le_bytes());
            }
            4 => {
                b[FLAGS] = inp.u8() % 5;
                b[TRACKING] = inp.u8() % 3;
                let at = if inp.u8() & 1 == 0 { VALVE } else { REPORTED };
                b[at..at + 4].copy_from_slice(&inp.i32().to_le_bytes());
            }
            5 => {
                let at = usize::from(inp.u8()) % body;
                b[at] = inp.u8();
            }
            // The interface (a CS state into an ME instance and vice versa, or an unknown one).
            6 => b[50] = inp.u8() % 3,
            _ => {
                b[52..60].copy_from_slice(&inp.f64().to_le_bytes());
                b[60] = inp.u8() % 3;
                b[61..69].copy_from_slice(&inp.f64().to_le_bytes());
            }
        }
        self.core.keep_tampered(b);
    }

    /// fmi2ExitInitializationMode: to stepComplete (CS) or Event Mode (ME).
    fn exit_init(&mut self, s: usize) {
        let next = oracle::after_init(self.core.slots[s].kind);
        self.call(s, F::ExitInit, Some(next), |c| unsafe {
            ffi::fmi2ExitInitializationMode(c)
        });
    }

    fn new_discrete_states(&mut self, s: usize, null_ptr: bool) {
        let mut ei = fmi2EventInfo {
            newDiscreteStatesNeeded: 7,
            terminateSimulation: 7,
            nominalsOfContinuousStatesChanged: 7,
            valuesOfContinuousStatesChanged: 7,
            nextEventTimeDefined: 7,
            nextEventTime: f64::NAN,
        };
        let (st, _, _) = self.call(s, F::NewDiscreteStates, None, |c| unsafe {
            ffi::fmi2NewDiscreteStates(c, if null_ptr { null_mut() } else { &mut ei })
        });
        if null_ptr {
            assert_eq!(st, S_ERROR, "fmi2NewDiscreteStates(NULL)");
        }
        if st == S_OK {
            // The damper has no time events and converges in one iteration; the flags are
            // written as fmi2Boolean 0/1, and no time is left undefined garbage.
            for (what, x) in [
                ("newDiscreteStatesNeeded", ei.newDiscreteStatesNeeded),
                ("terminateSimulation", ei.terminateSimulation),
                (
                    "nominalsOfContinuousStatesChanged",
                    ei.nominalsOfContinuousStatesChanged,
                ),
                (
                    "valuesOfContinuousStatesChanged",
                    ei.valuesOfContinuousStatesChanged,
                ),
                ("nextEventTimeDefined", ei.nextEventTimeDefined),
            ] {
                assert!(x == 0 || x == 1, "fmi2NewDiscreteStates: {what} = {x}");
            }
            assert_eq!(ei.terminateSimulation, 0);
            assert_eq!(
                ei.newDiscreteStatesNeeded, 0,
                "an event iteration that does not converge"
            );
            if ei.nextEventTimeDefined == 1 {
                assert!(ei.nextEventTime.is_finite());
            }
            // After the update the discrete state has been reported (no event pending).
            oracle::check_event_reported(self.core.slots[s].inst());
        }
    }

    /// The Model Exchange functions (and fmi2CancelStep), on any instance.
    fn me_call(&mut self, s: usize, inp: &mut Input) {
        let sel = inp.u8();
        let null_ptr = sel & 0x80 != 0;
        // Array lengths around the model's (1 state; 4 event indicators: the two valves and,
        // docs/model.md D17, the two end stops): 0-3, plus 4 with bit 7 of the length byte.
        let nb = inp.u8();
        let n = usize::from(nb % 4) + if nb & 0x80 != 0 { 4 } else { 0 };
        match sel % 11 {
            0 => {
                self.call(s, F::EnterEventMode, Some(Mode::EventMode), |c| unsafe {
                    ffi::fmi2EnterEventMode(c)
                });
            }
            1 => self.new_discrete_states(s, null_ptr),
            2 => {
                self.call(
                    s,
                    F::EnterContinuousTimeMode,
                    Some(Mode::ContinuousTimeMode),
                    |c| unsafe { ffi::fmi2EnterContinuousTimeMode(c) },
                );
            }
            3 => {
                let (mut e, mut t) = (7, 7);
                let which = sel & 0x60;
                let (st, _, _) = self.call(s, F::CompletedIntegratorStep, None, |c| unsafe {
                    ffi::fmi2CompletedIntegratorStep(
                        c,
                        fmi2Boolean::from(sel & 0x10 != 0),
                        if which == 0x20 { null_mut() } else { &mut e },
                        if which == 0x40 { null_mut() } else { &mut t },
                    )
                });
                if which == 0x20 || which == 0x40 {
                    assert_eq!(st, S_ERROR, "fmi2CompletedIntegratorStep with a NULL flag");
                }
                if st == S_OK {
                    assert!(e == 0 || e == 1, "enterEventMode = {e}");
                    assert_eq!(t, 0, "terminateSimulation = {t}");
                }
            }
            4 => {
                let now = self.core.slots[s].inst().time();
                let t = set_time_arg(inp, sel, now);
                let (st, _, _) =
                    self.call(s, F::SetTime, None, |c| unsafe { ffi::fmi2SetTime(c, t) });
                if st == S_OK {
                    oracle::check_set_time("fmi2SetTime", self.core.slots[s].inst(), t);
                }
            }
            5 => {
                let x: Vec<f64> = (0..n).map(|_| inp.f64()).collect();
                let (st, _, _) = self.call(s, F::SetContinuousStates, None, |c| unsafe {
                    ffi::fmi2SetContinuousStates(c, arr(&x, null_ptr), n)
                });
                if n != 1 || null_ptr {
                    assert_eq!(
                        st, S_ERROR,
                        "fmi2SetContinuousStates(nx = {n}, NULL {null_ptr})"
                    );
                }
                if st == S_OK {
                    assert!(
                        x[0].is_finite(),
                        "fmi2SetContinuousStates accepted {}",
                        x[0]
                    );
                    let e = self.core.slots[s].inst().model().energy;
                    assert_eq!(e.to_bits(), x[0].to_bits(), "energy not set as given");
                }
            }
            k @ 6..=9 => {
                let (f, want) = match k {
                    6 => (F::GetEventIndicators, 4),
                    7 => (F::GetContinuousStates, 1),
                    8 => (F::GetDerivatives, 1),
                    _ => (F::GetNominals, 1),
                };
                let mut out = vec![-7.25e100; n];
                let (st, _, _) = self.call(s, f, None, |c| unsafe {
                    let p = arr_mut(&mut out, null_ptr);
                    match k {
                        6 => ffi::fmi2GetEventIndicators(c, p, n),
                        7 => ffi::fmi2GetContinuousStates(c, p, n),
                        8 => ffi::fmi2GetDerivatives(c, p, n),
                        _ => ffi::fmi2GetNominalsOfContinuousStates(c, p, n),
                    }
                });
                if n != want || (null_ptr && n > 0) {
                    assert_eq!(st, S_ERROR, "{f:?}(n = {n}, NULL {null_ptr}): status {st}");
                }
                if st == S_OK {
                    for &x in &out {
                        assert!(x.is_finite(), "{f:?}: {x} with fmi2OK");
                    }
                    let m = *self.core.slots[s].inst().model();
                    match k {
                        7 => assert_eq!(out[0].to_bits(), m.energy.to_bits(), "x = energy"),
                        8 => {
                            // der(energy) = lossPower: the same value through fmi2GetReal.
                            let mut p = [f64::NAN];
                            let (st2, _, _) = self.call(s, F::GetX, None, |c| unsafe {
                                ffi::fmi2GetReal(c, [18u32].as_ptr(), 1, p.as_mut_ptr())
                            });
                            if st2 == S_OK {
                                assert_eq!(
                                    p[0].to_bits(),
                                    out[0].to_bits(),
                                    "der(energy) != lossPower"
                                );
                            }
                        }
                        9 => assert!(out[0] > 0.0, "nominal {} must be > 0", out[0]),
                        _ => {
                            // Without relief valves the valve indicators are constant and nonzero;
                            // without end stops the stop indicators are 1 (D17).
                            if !m.params.relief {
                                assert!(out[..2].iter().all(|&z| z != 0.0));
                            }
                            if !m.params.stops {
                                assert!(
                                    out[2..].iter().all(|&z| z == 1.0),
                                    "end-stop indicators without end stops: {out:?}"
                                );
                            }
                        }
                    }
                }
            }
            _ => {
                let (st, _, _) = self.call(s, F::CancelStep, None, |c| unsafe {
                    ffi::fmi2CancelStep(c)
                });
                assert_eq!(st, S_ERROR);
            }
        }
    }

    fn directional(&mut self, s: usize, inp: &mut Input) {
        let (nu, nk, np) = (inp.count(), inp.count(), inp.u8());
        let unk = inp.vrs(nu);
        let kn = inp.vrs(nk);
        let dk: Vec<f64> = (0..nk).map(|_| inp.f64()).collect();
        let mut out = vec![f64::NAN; nu];
        let (st, _, _) = self.call(s, F::DirDer, None, |c| unsafe {
            ffi::fmi2GetDirectionalDerivative(
                c,
                arr(&unk, np == 1),
                nu,
                arr(&kn, np == 2),
                nk,
                arr(&dk, np == 3),
                arr_mut(&mut out, np == 4),
            )
        });
        if (np == 1 || np == 4) && nu > 0 || (np == 2 || np == 3) && nk > 0 {
            assert_eq!(st, S_ERROR);
        }
        if st == S_OK {
            oracle::check_finite("fmi2GetDirectionalDerivative", &unk, &out, "fmi2");
        }
    }

    fn status_calls(&mut self, s: usize, inp: &mut Input) {
        let b = inp.u8();
        let kind: fmi2StatusKind = match inp.u8() % 6 {
            k @ 0..=3 => fmi2StatusKind::from(k),
            4 => 4,
            _ => inp.u32(),
        };
        let null_ptr = b & 0x80 != 0;
        let time = self.core.slots[s].inst().time();
        let (st, _, _) = match b % 5 {
            0 => {
                let mut v: fmi2Status = 99;
                self.call(s, F::GetStatusX, None, |c| unsafe {
                    ffi::fmi2GetStatus(c, kind, if null_ptr { null_mut() } else { &mut v })
                })
            }
            1 => {
                let mut v = f64::NAN;
                let r = self.call(s, F::GetStatusX, None, |c| unsafe {
                    ffi::fmi2GetRealStatus(c, kind, if null_ptr { null_mut() } else { &mut v })
                });
                if r.0 == S_OK {
                    assert_eq!(kind, fmi2StatusKind_fmi2LastSuccessfulTime);
                    assert_eq!(v.to_bits(), time.to_bits());
                }
                r
            }
            2 => {
                let mut v = 99;
                self.call(s, F::GetStatusX, None, |c| unsafe {
                    ffi::fmi2GetIntegerStatus(c, kind, if null_ptr { null_mut() } else { &mut v })
                })
            }
            3 => {
                let mut v = 99;
                let r = self.call(s, F::GetStatusX, None, |c| unsafe {
                    ffi::fmi2GetBooleanStatus(c, kind, if null_ptr { null_mut() } else { &mut v })
                });
                if r.0 == S_OK {
                    assert_eq!(v, 0);
                }
                r
            }
            _ => {
                let mut v: fmi2String = null();
                self.call(s, F::GetStatusX, None, |c| unsafe {
                    ffi::fmi2GetStringStatus(c, kind, if null_ptr { null_mut() } else { &mut v })
                })
            }
        };
        if null_ptr {
            assert_eq!(st, S_ERROR);
        }
        assert!(st != S_WARNING);
    }

    /// Every instance function with a NULL component: fmi2Error, no crash.
    fn null_component(&mut self, inp: &mut Input) {
        let k = inp.u8() % 18;
        let c: fmi2Component = null_mut();
        let mut x = [0.0f64; 1];
        let vr = [1u32];
        let mut h: fmi2FMUstate = null_mut();
        // SAFETY: NULL component, valid or NULL other pointers.
        let st = unsafe {
            match k {
                0 => ffi::fmi2SetDebugLogging(c, 1, 0, null()),
                1 => ffi::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
                2 => ffi::fmi2EnterInitializationMode(c),
                3 => ffi::fmi2ExitInitializationMode(c),
                4 => ffi::fmi2Terminate(c),
                5 => ffi::fmi2Reset(c),
                6 => ffi::fmi2GetReal(c, vr.as_ptr(), 1, x.as_mut_ptr()),
                7 => ffi::fmi2SetReal(c, vr.as_ptr(), 1, x.as_ptr()),
                8 => ffi::fmi2GetFMUstate(c, &mut h),
                9 => ffi::fmi2DoStep(c, 0.0, 0.1, 0),
                12 => ffi::fmi2EnterEventMode(c),
                13 => ffi::fmi2SetTime(c, 0.0),
                14 => ffi::fmi2GetDerivatives(c, x.as_mut_ptr(), 1),
                15 => ffi::fmi2GetEventIndicators(c, x.as_mut_ptr(), 1),
                16 => ffi::fmi2SetContinuousStates(c, x.as_ptr(), 1),
                17 => {
                    let mut ei = fmi2EventInfo {
                        newDiscreteStatesNeeded: 0,
                        terminateSimulation: 0,
                        nominalsOfContinuousStatesChanged: 0,
                        valuesOfContinuousStatesChanged: 0,
                        nextEventTimeDefined: 0,
                        nextEventTime: 0.0,
                    };
                    ffi::fmi2NewDiscreteStates(c, &mut ei)
                }
                10 => {
                    ffi::fmi2FreeInstance(c);
                    S_ERROR
                }
                _ => {
                    assert_eq!(CStr::from_ptr(ffi::fmi2GetVersion()).to_bytes(), b"2.0");
                    assert_eq!(
                        CStr::from_ptr(ffi::fmi2GetTypesPlatform()).to_bytes(),
                        b"default"
                    );
                    S_ERROR
                }
            }
        };
        assert_eq!(st, S_ERROR, "NULL component must give fmi2Error");
    }
}

impl StateAbi for Harness {
    type Env = Env;
    const NAMES: StateNames = StateNames {
        get: "fmi2GetFMUstate",
        set: "fmi2SetFMUstate",
        free: "fmi2FreeFMUstate",
        size: "fmi2SerializedFMUstateSize",
        serialize: "fmi2SerializeFMUstate",
        deserialize: "fmi2DeSerializeFMUstate",
    };
    const FREE_NULL_POINTER: u32 = S_OK;
    fn core(&self) -> &Core<Env> {
        &self.core
    }
    fn core_mut(&mut self) -> &mut Core<Env> {
        &mut self.core
    }
    fn token() -> &'static str {
        guid()
    }
    fn state_call(&mut self, s: usize, body: impl FnOnce(Component) -> u32) -> u32 {
        self.call(s, F::FmuState, None, body).0
    }
    unsafe fn get(c: Component, p: *mut Handle) -> u32 {
        ffi::fmi2GetFMUstate(c, p)
    }
    unsafe fn set(c: Component, h: Handle) -> u32 {
        ffi::fmi2SetFMUstate(c, h)
    }
    unsafe fn free(c: Component, p: *mut Handle) -> u32 {
        ffi::fmi2FreeFMUstate(c, p)
    }
    unsafe fn size(c: Component, h: Handle, n: *mut usize) -> u32 {
        ffi::fmi2SerializedFMUstateSize(c, h, n)
    }
    unsafe fn serialize(c: Component, h: Handle, buf: *mut u8, n: usize) -> u32 {
        ffi::fmi2SerializeFMUstate(c, h, buf as *mut fmi2Byte, n)
    }
    unsafe fn deserialize(c: Component, buf: *const u8, n: usize, p: *mut Handle) -> u32 {
        ffi::fmi2DeSerializeFMUstate(c, buf as *const fmi2Byte, n, p)
    }
    fn known_undeserializable(&mut self) -> bool {
        if known_bug(KnownBug::UndeserializableState) {
            self.stop = true;
            return true;
        }
        false
    }
}

fuzz_target!(|data: &[u8]| {
    let mut h = Harness::new();
    run(data, VRS, VRS.len() * 5, |inp| {
        h.step(inp);
        !h.stop
    });
});
