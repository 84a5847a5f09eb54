//! Call-sequence fuzzer of the HydraulicDamper FMI 3.0 C ABI (`hydraulic_damper::exports3`).
//!
//! The FMI 3.0 counterpart of `call_sequence.rs`: the input bytes are decoded into a sequence of
//! `fmi3*` calls on up to two instances (Co-Simulation or Model Exchange) through the real
//! `extern "C"` entry points, with C-style arguments: NULL strings and arrays, array lengths
//! that disagree, arbitrary value references (drawn from the variable table, the event
//! indicators, `time`, and numbers the table does not have), NaN/inf/subnormal/huge values,
//! arbitrary FMU-state handles (live ones also passed the other way round from the standard: by
//! value where it wants a pointer to the importer's variable, as fmusim does, and a pointer
//! where it wants the value), corrupted and tampered serialized states. Only pointers the C
//! contract allows are passed (NULL or valid: a live handle is the address of the FMU's cell
//! holding it), never dangling ones. Byte format: an op byte
//! (op = b % 32, instance slot = (b >> 5) & 1, bit 6: an instance made on demand is Model
//! Exchange) followed by that op's argument bytes (see `make_seeds.py`).
//!
//! After each call the harness checks, against its own model of the FMI 3.0 state machines
//! (written from the standard's "Allowed Function Calls" of each state: common states, Model
//! Exchange, Co-Simulation without event mode), and by peeking at the instance between calls:
//! - no panic (libfuzzer-sys aborts on any), never fmi3Fatal, a status the function may return
//!   (fmi3Discard only from the functions that may discard, fmi3Warning only from
//!   fmi3SetDebugLogging);
//! - a call not allowed in the current state, or of the other interface, returns fmi3Error;
//!   fmi3Error leads to the Terminated-like error state (FMI 3.0: "the FMU enters Terminated");
//! - a call that fails changes none of the model data (parameters, inputs, states, time);
//! - an accepted set stores exactly the values given, only for variables the state allows and
//!   within the table's ranges; Float64 values read with fmi3OK are finite;
//! - fmi3DoStep's outputs are written truthfully (eventHandlingNeeded, terminateSimulation,
//!   earlyReturn false; lastSuccessfulTime the FMU's time after the call);
//! - the adjoint derivative is the transpose of the directional one (seedᵀ·J);
//! - FMU-state handles are valid exactly while live; restoring a state restores the data and
//!   the state-machine state bit for bit; serialized blobs round-trip, corrupt ones are refused;
//! - every log message has a known category, a valid status and escapes '#' as "##".
//!
//! What the FMI 2.0 target shares (the input decoder, snapshots, the checks every call gets, the
//! instance slots and the FMU-state functions) is in the harness library (`fuzz/src/`); this file
//! has the FMI 3.0 signatures, state machines and checks.

#![no_main]

use std::ffi::{c_char, CStr, CString};
use std::ptr::{null, null_mut};

use fmi_sys::fmi3::*;
use hydraulic_damper_fuzz::fmu::{
    exports3 as f3, state, Causality, Damper, Instance, Kind, Mode, Model, ModelInfo, Type,
    Variability, Variable, TIME_VR,
};
use hydraulic_damper_fuzz::fmu_state::{self, StateAbi, StateNames};
use hydraulic_damper_fuzz::input::{arr, arr_mut, run, set_time_arg, step_args, Input};
use hydraulic_damper_fuzz::oracle::{
    self, check_log_category, log_categories, observe, Snapshot, SIZE, S_DISCARD, S_ERROR, S_FATAL,
    S_OK, S_WARNING,
};
use hydraulic_damper_fuzz::slots::{self, Component, Core, Handle};
use libfuzzer_sys::fuzz_target;

const INFO: &ModelInfo = <Damper as Model>::INFO;

fn token() -> &'static str {
    static T: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    T.get_or_init(hydraulic_damper_fuzz::fmu::instantiation_token)
}

/// The value references the fuzzer draws from: every row of the variable table, the event
/// indicators, `time` (0), and numbers none of them has.
fn vr_pool() -> &'static [u32] {
    static P: std::sync::OnceLock<Vec<u32>> = std::sync::OnceLock::new();
    P.get_or_init(|| {
        let mut v: Vec<u32> = INFO.variables.iter().map(|x| x.vr).collect();
        v.extend(INFO.indicators.iter().map(|z| z.vr));
        v.push(TIME_VR);
        let max = v.iter().copied().max().unwrap_or(0);
        for bad in [
            max + 1,
            3,
            9,
            99,
            199,
            299,
            302,
            0xDEAD,
            u32::MAX,
            0x8000_0001,
        ] {
            if !v.contains(&bad) {
                v.push(bad);
            }
        }
        v
    })
}

fn table(vr: u32) -> Option<&'static Variable> {
    INFO.lookup(vr)
}

fn is_indicator(vr: u32) -> bool {
    INFO.indicators.iter().any(|z| z.vr == vr)
}

fn is_state(vr: u32) -> bool {
    INFO.states.iter().any(|(s, _)| *s == vr)
}

// ---- the logger -------------------------------------------------------------------------------

struct Env {
    messages: u64,
}

unsafe extern "C" fn log_message(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    assert!(
        !env.is_null(),
        "logMessage called with a NULL instanceEnvironment"
    );
    // SAFETY: env is the Box<Env> of a slot, alive for the whole run.
    let env = unsafe { &mut *(env as *mut Env) };
    env.messages += 1;
    assert!(status <= S_FATAL, "logMessage status {status} out of range");
    assert!(
        !category.is_null() && !message.is_null(),
        "NULL log strings"
    );
    // SAFETY: checked non-NULL; the FMU passes NUL-terminated strings.
    let (cat, msg) = unsafe { (CStr::from_ptr(category), CStr::from_ptr(message)) };
    check_log_category(cat);
    // FMI 3.0: '#' starts a value-reference reference; a literal '#' must be written "##".
    let bytes = msg.to_bytes();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'#' {
            let run = bytes[i..].iter().take_while(|&&b| b == b'#').count();
            assert!(
                run % 2 == 0,
                "log message with an unescaped '#': {:?}",
                msg.to_string_lossy()
            );
            i += run;
        } else {
            i += 1;
        }
    }
}

// ---- the oracle: the FMI 3.0 state machines ----------------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum F {
    SetDebugLogging,
    Reset,
    FmuState,
    VarDeps,
    EnterInit,
    ExitInit,
    Terminate,
    /// fmi3Get{VariableType} of any type.
    Get,
    SetFloat64,
    /// fmi3Set{VariableType} of the other types.
    SetOther,
    /// fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative.
    Derivative,
    // Co-Simulation
    GetOutDer,
    DoStep,
    // Model Exchange
    EnterEventMode,
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    /// fmi3GetEventIndicators, fmi3GetContinuousStates, fmi3GetContinuousStateDerivatives,
    /// fmi3GetNominalsOfContinuousStates.
    MeArray,
    /// fmi3GetNumberOfContinuousStates, fmi3GetNumberOfEventIndicators.
    NumberOf,
    /// Functions of unsupported features (clocks, Binary, configuration mode, ...) and
    /// fmi3EnterStepMode (Event Mode is never entered in Co-Simulation: eventModeUsed is refused).
    Unsupported,
}

/// The states in which FMI 3.0 allows each function (section 2.3 for the common states, 3.2 for
/// Model Exchange, 4.2 for Co-Simulation without event mode), written out here independently of
/// the FMU's masks (fmi-layer/src/fmi3/machine.rs). The error state is Terminated ("if any function
/// called in FMU State Setable returns fmi3Error, the FMU enters state Terminated").
fn allowed(f: F, kind: Kind, m: Mode) -> bool {
    use Mode::*;
    let m = if m == Error { Terminated } else { m };
    if m == Fatal {
        return false;
    }
    let me = kind == Kind::ModelExchange;
    let cs = !me;
    match f {
        // Super state FMU State Setable: every state.
        F::SetDebugLogging | F::Reset | F::FmuState | F::VarDeps => true,
        F::EnterInit => m == Instantiated,
        F::ExitInit => m == InitializationMode,
        // Super state Initialized.
        F::Terminate => matches!(m, StepComplete | EventMode | ContinuousTimeMode),
        F::Get | F::Derivative => !matches!(m, Instantiated),
        F::SetFloat64 => {
            matches!(
                m,
                Instantiated | InitializationMode | EventMode | StepComplete
            ) || (me && m == ContinuousTimeMode)
        }
        F::SetOther => matches!(
            m,
            Instantiated | InitializationMode | EventMode | StepComplete
        ),
        F::GetOutDer => cs && matches!(m, StepComplete | Terminated),
        F::DoStep => cs && m == StepComplete,
        F::EnterEventMode | F::CompletedIntegratorStep | F::SetTime | F::SetContinuousStates => {
            me && m == ContinuousTimeMode
        }
        F::UpdateDiscreteStates | F::EnterContinuousTimeMode => me && m == EventMode,
        F::MeArray => me && !matches!(m, Instantiated),
        F::NumberOf => me && matches!(m, Instantiated | EventMode),
        F::Unsupported => false,
    }
}

/// Whether FMI 3.0 allows `fmi3Set{VariableType}` of `v` in state `m` (per variable).
fn settable(v: &Variable, kind: Kind, m: Mode) -> bool {
    use Mode::*;
    let state = is_state(v.vr);
    match v.causality {
        Causality::Input => match m {
            Instantiated | InitializationMode | EventMode | StepComplete => true,
            ContinuousTimeMode => v.variability == Variability::Continuous,
            _ => false,
        },
        Causality::Parameter => match m {
            Instantiated | InitializationMode => true,
            EventMode | StepComplete => v.variability == Variability::Tunable,
            _ => false,
        },
        // Continuous states: Instantiated/Initialization (initial exact/approx) and
        // Continuous-Time Mode of Model Exchange.
        _ if state => {
            matches!(m, Instantiated | InitializationMode)
                || (kind == Kind::ModelExchange && m == ContinuousTimeMode)
        }
        _ => false,
    }
}

/// The data a failed call must leave alone: the model's state bytes (parameters, inputs, input
/// derivatives, continuous states, discrete states), the time and the stop time. While the valve
/// tracks v_rel (Co-Simulation, initialization) it is a cache of the inputs and left out.
fn key(i: &Instance) -> Vec<u8> {
    let mut m = *i.model();
    if m.tracking {
        m.valve = 0;
    }
    let mut b = Vec::new();
    m.encode(&mut b);
    b.extend_from_slice(&i.time().to_bits().to_le_bytes());
    b.extend_from_slice(&i.stop_time().map_or(u64::MAX, f64::to_bits).to_le_bytes());
    b
}

/// Every Real the model holds is finite (read through the table: parameters, inputs, outputs,
/// the continuous states).
fn model_finite(i: &Instance) -> Result<(), String> {
    let mut m = *i.model();
    for v in INFO.variables.iter().filter(|v| v.ty == Type::Real) {
        if matches!(v.causality, Causality::Parameter | Causality::Input) {
            let x = m.get_real(v).unwrap_or(0.0);
            if !x.is_finite() {
                return Err(format!("{} = {x}", v.name));
            }
        }
    }
    let mut x = vec![0.0; INFO.states.len()];
    m.get_states(&mut x);
    if let Some(x) = x.iter().find(|x| !x.is_finite()) {
        return Err(format!("continuous state {x}"));
    }
    if !i.time().is_finite() || !i.stop_time().unwrap_or(0.0).is_finite() {
        return Err(format!("time {} stop {:?}", i.time(), i.stop_time()));
    }
    Ok(())
}

/// A buffer for an fmi3Boolean output: a sentinel (7) that must be overwritten by 0 or 1.
struct OutBool(u8);
impl OutBool {
    fn new() -> OutBool {
        OutBool(7)
    }
    fn ptr(&mut self) -> *mut fmi3Boolean {
        &mut self.0 as *mut u8 as *mut fmi3Boolean
    }
    fn get(&self, what: &str) -> bool {
        assert!(
            self.0 <= 1,
            "{what} written as {} (not an fmi3Boolean)",
            self.0
        );
        self.0 == 1
    }
}

// ---- the harness --------------------------------------------------------------------------------

struct Harness {
    core: Core<Env>,
}

impl Harness {
    fn new() -> Harness {
        Harness {
            core: Core::new(|| Env { messages: 0 }, f3::fmi3FreeInstance),
        }
    }

    fn instantiate(&mut self, s: usize, inp: &mut Input) {
        self.core.free_instance(s);
        let v = inp.u8();
        let name: Option<CString> = match v % 16 {
            0 => None,
            1 => Some(CString::new("").unwrap()),
            2 => Some(CString::new(" \t ").unwrap()),
            3 => Some(inp.text()),
            4 => Some(CString::new("x".repeat(3000)).unwrap()),
            5 => Some(CString::new("#1# %s ##").unwrap()),
            _ => Some(CString::new(format!("damper{s}")).unwrap()),
        };
        let which = (v >> 4) % 8; // 0, 1: ME; 2: Scheduled Execution; else CS
        let g = inp.u8();
        let tok = token();
        let tok_c: Option<CString> = match g % 16 {
            0 => None,
            1 => Some(CString::new("").unwrap()),
            2 => Some(CString::new(&tok[..tok.len() - 1]).unwrap()),
            3 => Some(CString::new(format!("{tok}x")).unwrap()),
            4 => Some(CString::new(tok.to_lowercase()).unwrap()),
            5 => Some(inp.text()),
            6 => Some(CString::new(hydraulic_damper_fuzz::fmu::guid()).unwrap()),
            _ => Some(CString::new(tok).unwrap()),
        };
        let res: Option<CString> = match (g >> 4) % 8 {
            0 => None,
            1 => Some(CString::new("file:///tmp/resources/").unwrap()),
            2 => Some(CString::new("file:///%zz%4").unwrap()),
            3 => Some(inp.text()),
            _ => Some(CString::new("").unwrap()),
        };
        let cb = inp.u8();
        let logger: fmi3LogMessageCallback = if cb % 16 == 1 {
            None
        } else {
            Some(log_message)
        };
        let event_mode = cb & 0x20 != 0 && cb & 0x40 != 0;
        let n_req = if cb & 0x80 != 0 && cb & 0x10 != 0 {
            2
        } else {
            0
        };
        let req = [1u32, 10];
        let p = |x: &Option<CString>| x.as_ref().map_or(null(), |x| x.as_ptr());
        let env = self.core.slots[s].env_ptr();
        // SAFETY: strings NULL or NUL-terminated, arrays of the given lengths.
        let c = unsafe {
            match which {
                0 | 1 => f3::fmi3InstantiateModelExchange(
                    p(&name),
                    p(&tok_c),
                    p(&res),
                    cb & 1 != 0,
                    cb & 2 != 0,
                    env,
                    logger,
                ),
                2 => f3::fmi3InstantiateScheduledExecution(
                    p(&name),
                    p(&tok_c),
                    p(&res),
                    false,
                    cb & 2 != 0,
                    env,
                    logger,
                    None,
                    None,
                    None,
                ),
                _ => f3::fmi3InstantiateCoSimulation(
                    p(&name),
                    p(&tok_c),
                    p(&res),
                    cb & 1 != 0,
                    cb & 2 != 0,
                    event_mode,
                    cb & 4 != 0,
                    req.as_ptr(),
                    n_req,
                    env,
                    logger,
                    None,
                ),
            }
        };
        let name_ok = name
            .as_ref()
            .is_some_and(|n| !String::from_utf8_lossy(n.as_bytes()).trim().is_empty());
        let valid = name_ok
            && tok_c.as_ref().map(|t| t.as_bytes()) == Some(tok.as_bytes())
            && match which {
                0 | 1 => true,
                2 => false,
                _ => !event_mode && n_req == 0,
            };
        assert_eq!(
            !c.is_null(),
            valid,
            "fmi3Instantiate({which}): accepted/refused wrongly (name {name:?}, token {tok_c:?}, eventModeUsed {event_mode}, nRequired {n_req})"
        );
        let slot = &mut self.core.slots[s];
        slot.c = c;
        slot.states.clear();
        if !c.is_null() {
            slot.kind = if which <= 1 {
                Kind::ModelExchange
            } else {
                Kind::CoSimulation
            };
            assert_eq!(slot.inst().mode(), Mode::Instantiated);
            assert_eq!(slot.inst().kind(), slot.kind);
        }
    }

    fn ensure(&mut self, s: usize, kind: Kind) {
        if self.core.slots[s].c.is_null() {
            let tok = CString::new(token()).unwrap();
            let name = CString::new(format!("damper{s}")).unwrap();
            let env = self.core.slots[s].env_ptr();
            // SAFETY: valid arguments.
            let c = unsafe {
                match kind {
                    Kind::ModelExchange => f3::fmi3InstantiateModelExchange(
                        name.as_ptr(),
                        tok.as_ptr(),
                        null(),
                        false,
                        false,
                        env,
                        Some(log_message),
                    ),
                    Kind::CoSimulation => f3::fmi3InstantiateCoSimulation(
                        name.as_ptr(),
                        tok.as_ptr(),
                        null(),
                        false,
                        false,
                        false,
                        false,
                        null(),
                        0,
                        env,
                        Some(log_message),
                        None,
                    ),
                }
            };
            assert!(!c.is_null());
            let slot = &mut self.core.slots[s];
            slot.c = c;
            slot.kind = kind;
            slot.states.clear();
        }
    }

    /// One call of class `f` on slot `s` with the generic checks; `next_ok`: the state after
    /// success (None: unchanged). Returns the status, the state before and the data before.
    fn call(
        &mut self,
        s: usize,
        f: F,
        next_ok: Option<Mode>,
        body: impl FnOnce(fmi3Instance) -> fmi3Status,
    ) -> (fmi3Status, Mode, Snapshot) {
        let kind = self.core.slots[s].kind;
        let o = observe(&self.core.slots[s], s, f, key, body);
        let (st, mode0, mode1) = (o.st, o.mode0, o.mode1);
        let i = self.core.slots[s].inst();
        assert!(st < S_FATAL, "{f:?}: status {st} (fmi3Fatal or invalid)");
        if st == S_WARNING {
            assert_eq!(f, F::SetDebugLogging, "{f:?} returned fmi3Warning");
        }
        if st == S_DISCARD {
            assert!(
                matches!(f, F::DoStep | F::SetContinuousStates | F::MeArray),
                "{f:?} returned fmi3Discard"
            );
        }
        let ok_here = allowed(f, kind, mode0);
        oracle::check_refused("fmi3", f, kind, &o, ok_here);
        assert_ne!(
            mode1,
            Mode::Fatal,
            "{f:?} (status {st}) made the instance Fatal"
        );
        // The hot-path byte is current; the instance is in a state of its interface.
        oracle::check_consistent(f, kind, i, &o);
        assert!(
            !matches!(mode1, Mode::StepFailed | Mode::StepCanceled),
            "{f:?}: FMI 3.0 has no state {mode1:?}"
        );
        if let Err(e) = model_finite(i) {
            panic!("{f:?} (status {st}) left a non-finite value in the model: {e}");
        }
        oracle::check_valve_discrete(
            f,
            &o,
            matches!(f, F::UpdateDiscreteStates | F::FmuState | F::Reset),
        );
        if st == S_ERROR {
            assert_eq!(
                mode1,
                Mode::Error,
                "{f:?}: fmi3Error must lead to the error state"
            );
            assert_eq!(
                o.key0, o.key1,
                "{f:?}: a failed call changed the model data"
            );
        } else {
            oracle::check_discard_or_success("fmi3", f, &o, ok_here, next_ok, f == F::FmuState);
        }
        (st, mode0, o.snap0)
    }

    fn step(&mut self, inp: &mut Input) {
        let (op, s, kind) = slots::op(inp);
        match op {
            0 => return self.instantiate(s, inp),
            1 => return self.core.free_instance(s),
            20 => return self.tamper(inp),
            27 => return self.null_instance(inp),
            // Bit 6 of the op byte: the interface of an instance made on demand.
            _ => self.ensure(s, kind),
        }
        match op {
            2 => self.set_debug_logging(s, inp),
            3 => {
                let flags = inp.u8();
                let (tol, start, stop) = (inp.f64(), inp.f64(), inp.f64());
                let (st, _, _) = self.call(
                    s,
                    F::EnterInit,
                    Some(Mode::InitializationMode),
                    |c| unsafe {
                        f3::fmi3EnterInitializationMode(
                            c,
                            flags & 1 != 0,
                            tol,
                            start,
                            flags & 2 != 0,
                            stop,
                        )
                    },
                );
                if st == S_OK {
                    oracle::check_setup(self.core.slots[s].inst(), start, flags & 2 != 0);
                    if flags & 2 != 0 {
                        assert!(
                            stop.is_finite() && stop >= start,
                            "stop time {stop} accepted"
                        );
                    }
                }
            }
            4 => self.exit_init(s),
            5 => {
                self.call(s, F::Terminate, Some(Mode::Terminated), |c| unsafe {
                    f3::fmi3Terminate(c)
                });
            }
            6 => {
                let (st, _, _) = self.call(s, F::Reset, Some(Mode::Instantiated), |c| unsafe {
                    f3::fmi3Reset(c)
                });
                if st == S_OK {
                    oracle::check_reset("fmi3Reset", self.core.slots[s].inst(), token());
                }
            }
            7 => self.get_float64(s, inp),
            8 => self.set_float64(s, inp),
            9 => self.get_int_bool(s, inp, false),
            10 => self.set_int_bool(s, inp, false),
            11 => self.get_int_bool(s, inp, true),
            12 => self.set_int_bool(s, inp, true),
            13 => self.other_types(s, inp),
            14 => fmu_state::get(self, s, inp),
            15 => fmu_state::set(self, s, inp),
            16 => fmu_state::free(self, s, inp),
            17 => fmu_state::size(self, s, inp),
            18 => fmu_state::serialize(self, s, inp),
            19 => fmu_state::deserialize(self, s, inp),
            21 => self.directional(s, inp),
            22 => self.adjoint(s, inp),
            23 => self.do_step(s, inp),
            24 => self.output_derivatives(s, inp),
            25 => self.me_call(s, inp),
            26 => self.dependencies(s, inp),
            28 => {
                // Enter + exit initialization: Step Mode (CS) or Event Mode (ME) quickly.
                let start = inp.f64();
                let stop = inp.f64();
                let flags = inp.u8();
                self.call(
                    s,
                    F::EnterInit,
                    Some(Mode::InitializationMode),
                    |c| unsafe {
                        f3::fmi3EnterInitializationMode(c, false, 0.0, start, flags & 1 != 0, stop)
                    },
                );
                self.exit_init(s);
                if flags & 2 != 0 && self.core.slots[s].kind == Kind::ModelExchange {
                    self.update_discrete_states(s, 0);
                    self.call(
                        s,
                        F::EnterContinuousTimeMode,
                        Some(Mode::ContinuousTimeMode),
                        |c| unsafe { f3::fmi3EnterContinuousTimeMode(c) },
                    );
                }
            }
            29 => {
                let vals = [inp.f64(), inp.f64()];
                let vrs: Vec<u32> = INFO
                    .variables
                    .iter()
                    .filter(|v| v.causality == Causality::Input && v.ty == Type::Real)
                    .map(|v| v.vr)
                    .take(2)
                    .collect();
                self.set_float64_checked(s, &vrs, &vals[..vrs.len()], 0);
            }
            30 => {
                // Every Float64 output, state derivative and event indicator at once.
                let mut vrs: Vec<u32> = INFO
                    .variables
                    .iter()
                    .filter(|v| v.ty == Type::Real && v.causality == Causality::Output)
                    .map(|v| v.vr)
                    .collect();
                vrs.extend(INFO.indicators.iter().map(|z| z.vr));
                self.get_float64_checked(s, &vrs, 0, 0);
            }
            31 => {
                // The unsupported functions: always fmi3Error.
                self.unsupported(s, inp);
            }
            _ => unreachable!(),
        }
    }

    fn set_debug_logging(&mut self, s: usize, inp: &mut Input) {
        let on = inp.u8();
        let n = inp.count();
        let names = oracle::debug_categories(inp, n, "#%s", log_categories().len());
        let ptrs: Vec<fmi3String> = names
            .iter()
            .map(|x| x.as_ref().map_or(null(), |x| x.as_ptr()))
            .collect();
        let null_arr = on & 0x80 != 0;
        let (st, _, _) = self.call(s, F::SetDebugLogging, None, |c| unsafe {
            f3::fmi3SetDebugLogging(c, on & 1 != 0, n, arr(&ptrs, null_arr))
        });
        if null_arr && n > 0 {
            assert_eq!(st, S_ERROR, "fmi3SetDebugLogging with a NULL categories[]");
        }
    }

    fn exit_init(&mut self, s: usize) {
        let next = oracle::after_init(self.core.slots[s].kind);
        self.call(s, F::ExitInit, Some(next), |c| unsafe {
            f3::fmi3ExitInitializationMode(c)
        });
    }

    fn n_values(inp: &mut Input, n: usize) -> usize {
        match inp.u8() % 16 {
            0 => n + 1,
            1 => n.saturating_sub(1),
            _ => n,
        }
    }

    fn get_float64(&mut self, s: usize, inp: &mut Input) {
        let (n, np) = (inp.count(), inp.u8());
        let vrs = inp.vrs(n);
        let nv = Self::n_values(inp, n);
        self.get_float64_checked(s, &vrs, np, nv.wrapping_sub(n));
    }

    fn get_float64_checked(&mut self, s: usize, vrs: &[u32], np: u8, dn: usize) {
        let n = vrs.len();
        let nv = n.wrapping_add(dn);
        let mut out = vec![-7.25e100; nv.max(n)];
        let (st, _, _) = self.call(s, F::Get, None, |c| unsafe {
            f3::fmi3GetFloat64(c, arr(vrs, np == 1), n, arr_mut(&mut out, np == 2), nv)
        });
        if nv != n || ((np == 1 || np == 2) && n > 0) {
            assert_eq!(
                st, S_ERROR,
                "fmi3GetFloat64 (n {n}, nValues {nv}, null {np})"
            );
        }
        if st == S_OK {
            let i = self.core.slots[s].inst();
            let mut m = *i.model();
            for (&vr, &x) in vrs.iter().zip(&out) {
                assert!(x.is_finite(), "fmi3GetFloat64: vr {vr} = {x} with fmi3OK");
                if vr == TIME_VR {
                    assert_eq!(x.to_bits(), i.time().to_bits(), "time");
                    continue;
                }
                if is_indicator(vr) {
                    continue;
                }
                let v = table(vr).expect("fmi3GetFloat64 OK for an unknown value reference");
                assert_eq!(
                    v.ty,
                    Type::Real,
                    "fmi3GetFloat64 OK for {} ({:?})",
                    v.name,
                    v.ty
                );
                if matches!(v.causality, Causality::Input | Causality::Parameter) {
                    let want = m.get_real(v).unwrap();
                    assert_eq!(x.to_bits(), want.to_bits(), "{} read back", v.name);
                }
            }
        }
    }

    fn set_float64(&mut self, s: usize, inp: &mut Input) {
        let (n, np) = (inp.count(), inp.u8());
        let vrs = inp.vrs(n);
        let vals: Vec<f64> = (0..n).map(|_| inp.f64()).collect();
        self.set_float64_checked(s, &vrs, &vals, np);
    }

    fn set_float64_checked(&mut self, s: usize, vrs: &[u32], vals: &[f64], np: u8) {
        let n = vrs.len();
        let nv = if np == 3 { n + 1 } else { n };
        let mut v2 = vals.to_vec();
        v2.resize(nv, 0.0);
        let kind = self.core.slots[s].kind;
        let (st, mode0, _) = self.call(s, F::SetFloat64, None, |c| unsafe {
            f3::fmi3SetFloat64(c, arr(vrs, np == 1), n, arr(&v2, np == 2), nv)
        });
        if nv != n || ((np == 1 || np == 2) && n > 0) {
            assert_eq!(
                st, S_ERROR,
                "fmi3SetFloat64 (n {n}, nValues {nv}, null {np})"
            );
        }
        if st == S_OK {
            let mut m = *self.core.slots[s].inst().model();
            for (k, (&vr, &x)) in vrs.iter().zip(vals).enumerate() {
                let v =
                    table(vr).expect("fmi3SetFloat64 OK for a value reference not in the table");
                assert_eq!(v.ty, Type::Real);
                assert!(
                    settable(v, kind, mode0),
                    "fmi3SetFloat64 accepted {} ({:?}, {:?}) in {mode0:?}",
                    v.name,
                    v.causality,
                    v.variability
                );
                assert!(
                    v.range.contains(x),
                    "fmi3SetFloat64 accepted {} = {x}",
                    v.name
                );
                if vrs[k + 1..].contains(&vr) {
                    continue;
                }
                if is_state(vr) {
                    let mut xs = vec![0.0; INFO.states.len()];
                    m.get_states(&mut xs);
                    let at = INFO.states.iter().position(|(q, _)| *q == vr).unwrap();
                    assert_eq!(xs[at].to_bits(), x.to_bits(), "{} not stored", v.name);
                } else {
                    let got = m.get_real(v).unwrap();
                    assert_eq!(got.to_bits(), x.to_bits(), "{} not stored as given", v.name);
                }
            }
        }
    }

    fn get_int_bool(&mut self, s: usize, inp: &mut Input, boolean: bool) {
        let (n, np) = (inp.count(), inp.u8());
        let vrs = inp.vrs(n);
        let nv = Self::n_values(inp, n);
        let mut ints = vec![i32::MIN + 7; nv.max(n)];
        let mut bools = vec![7u8; nv.max(n)];
        let (st, _, _) = self.call(s, F::Get, None, |c| unsafe {
            if boolean {
                f3::fmi3GetBoolean(
                    c,
                    arr(&vrs, np == 1),
                    n,
                    arr_mut(&mut bools, np == 2) as *mut fmi3Boolean,
                    nv,
                )
            } else {
                f3::fmi3GetInt32(c, arr(&vrs, np == 1), n, arr_mut(&mut ints, np == 2), nv)
            }
        });
        if nv != n || ((np == 1 || np == 2) && n > 0) {
            assert_eq!(st, S_ERROR);
        }
        if st == S_OK {
            let mut m = *self.core.slots[s].inst().model();
            for (k, &vr) in vrs.iter().enumerate() {
                let v = table(vr).expect("fmi3GetInt32/Boolean OK for an unknown value reference");
                if boolean {
                    assert_eq!(v.ty, Type::Boolean, "fmi3GetBoolean OK for {}", v.name);
                    assert!(bools[k] <= 1, "fmi3GetBoolean wrote {}", bools[k]);
                    assert_eq!(bools[k] == 1, m.get_boolean(v).unwrap(), "{}", v.name);
                } else {
                    assert_eq!(v.ty, Type::Integer, "fmi3GetInt32 OK for {}", v.name);
                    assert_eq!(ints[k], m.get_integer(v).unwrap(), "{}", v.name);
                }
            }
        }
    }

    fn set_int_bool(&mut self, s: usize, inp: &mut Input, boolean: bool) {
        let (n, np) = (inp.count(), inp.u8());
        let vrs = inp.vrs(n);
        let ints: Vec<i32> = (0..n).map(|_| inp.i32()).collect();
        let bools: Vec<bool> = ints.iter().map(|&x| x & 1 != 0).collect();
        let nv = Self::n_values(inp, n);
        let (mut i2, mut b2) = (ints.clone(), bools.clone());
        i2.resize(nv.max(n), 0);
        b2.resize(nv.max(n), false);
        let kind = self.core.slots[s].kind;
        let (st, mode0, _) = self.call(s, F::SetOther, None, |c| unsafe {
            if boolean {
                f3::fmi3SetBoolean(c, arr(&vrs, np == 1), n, arr(&b2, np == 2), nv)
            } else {
                f3::fmi3SetInt32(c, arr(&vrs, np == 1), n, arr(&i2, np == 2), nv)
            }
        });
        if nv != n || ((np == 1 || np == 2) && n > 0) {
            assert_eq!(st, S_ERROR);
        }
        if st == S_OK {
            let mut m = *self.core.slots[s].inst().model();
            for (k, &vr) in vrs.iter().enumerate() {
                let v = table(vr).expect("fmi3SetInt32/Boolean OK for an unknown value reference");
                let want_ty = if boolean {
                    Type::Boolean
                } else {
                    Type::Integer
                };
                assert_eq!(
                    v.ty, want_ty,
                    "set of {} accepted with the wrong type",
                    v.name
                );
                assert!(settable(v, kind, mode0), "{} set in {mode0:?}", v.name);
                if vrs[k + 1..].contains(&vr) {
                    continue;
                }
                if boolean {
                    assert_eq!(m.get_boolean(v).unwrap(), bools[k], "{} not stored", v.name);
                } else {
                    assert!(
                        v.range.contains(f64::from(ints[k])),
                        "{} = {} accepted",
                        v.name,
                        ints[k]
                    );
                    assert_eq!(m.get_integer(v).unwrap(), ints[k], "{} not stored", v.name);
                }
            }
        }
    }

    /// fmi3Get/SetString and the types the model has no variables of: fmi3Error for any value
    /// reference, fmi3OK (where the state allows) for none.
    fn other_types(&mut self, s: usize, inp: &mut Input) {
        let sel = inp.u8();
        let n = usize::from(inp.u8() % 3);
        let vrs = inp.vrs(n);
        let set = sel & 0x80 != 0;
        let f = if set { F::SetOther } else { F::Get };
        let mut buf = [0u8; 64];
        let strs: Vec<CString> = (0..n).map(|_| inp.text()).collect();
        let sp: Vec<fmi3String> = strs.iter().map(|x| x.as_ptr()).collect();
        let mut sout: Vec<fmi3String> = vec![null(); n];
        let (st, _, _) = self.call(s, f, None, |c| unsafe {
            let p = buf.as_mut_ptr();
            let v = vrs.as_ptr();
            macro_rules! g {
                ($fn:ident, $t:ty) => {
                    f3::$fn(c, v, n, p as *mut $t, n)
                };
            }
            macro_rules! st {
                ($fn:ident, $t:ty) => {
                    f3::$fn(c, v, n, p as *const $t, n)
                };
            }
            match (sel % 10, set) {
                (0, false) => f3::fmi3GetString(c, v, n, sout.as_mut_ptr(), n),
                (0, true) => f3::fmi3SetString(c, v, n, sp.as_ptr(), n),
                (1, false) => g!(fmi3GetFloat32, f32),
                (1, true) => st!(fmi3SetFloat32, f32),
                (2, false) => g!(fmi3GetInt8, i8),
                (2, true) => st!(fmi3SetInt8, i8),
                (3, false) => g!(fmi3GetUInt8, u8),
                (3, true) => st!(fmi3SetUInt8, u8),
                (4, false) => g!(fmi3GetInt16, i16),
                (4, true) => st!(fmi3SetInt16, i16),
                (5, false) => g!(fmi3GetUInt16, u16),
                (5, true) => st!(fmi3SetUInt16, u16),
                (6, false) => g!(fmi3GetUInt32, u32),
                (6, true) => st!(fmi3SetUInt32, u32),
                (7, false) => g!(fmi3GetInt64, i64),
                (7, true) => st!(fmi3SetInt64, i64),
                (8, false) => g!(fmi3GetUInt64, u64),
                (8, true) => st!(fmi3SetUInt64, u64),
                (_, false) => g!(fmi3GetUInt64, u64),
                (_, true) => st!(fmi3SetInt64, i64),
            }
        });
        if n > 0 {
            assert_eq!(
                st, S_ERROR,
                "a type the model has no variables of (sel {sel})"
            );
        }
    }

    fn unsupported(&mut self, s: usize, inp: &mut Input) {
        let k = inp.u8() % 17;
        let vr = [inp.vr()];
        let mut d = [0.0f64; 2];
        let mut u = [0u64; 2];
        let mut q = [0 as fmi3IntervalQualifier; 2];
        let mut sizes = [0usize; 2];
        let mut bins: [fmi3Binary; 1] = [null()];
        let mut clocks = [false; 1];
        self.call(s, F::Unsupported, None, |c| unsafe {
            let v = vr.as_ptr();
            match k {
                0 => f3::fmi3GetBinary(c, v, 1, sizes.as_mut_ptr(), bins.as_mut_ptr(), 1),
                1 => f3::fmi3SetBinary(c, v, 1, sizes.as_ptr(), bins.as_ptr(), 1),
                2 => f3::fmi3GetClock(c, v, 1, clocks.as_mut_ptr()),
                3 => f3::fmi3SetClock(c, v, 1, clocks.as_ptr()),
                4 => f3::fmi3GetIntervalDecimal(c, v, 1, d.as_mut_ptr(), q.as_mut_ptr()),
                5 => f3::fmi3GetIntervalFraction(
                    c,
                    v,
                    1,
                    u.as_mut_ptr(),
                    u.as_mut_ptr().add(1),
                    q.as_mut_ptr(),
                ),
                6 => f3::fmi3GetShiftDecimal(c, v, 1, d.as_mut_ptr()),
                7 => f3::fmi3GetShiftFraction(c, v, 1, u.as_mut_ptr(), u.as_mut_ptr().add(1)),
                8 => f3::fmi3SetIntervalDecimal(c, v, 1, d.as_ptr()),
                9 => f3::fmi3SetIntervalFraction(c, v, 1, u.as_ptr(), u.as_ptr().add(1)),
                10 => f3::fmi3SetShiftDecimal(c, v, 1, d.as_ptr()),
                11 => f3::fmi3SetShiftFraction(c, v, 1, u.as_ptr(), u.as_ptr().add(1)),
                12 => f3::fmi3EvaluateDiscreteStates(c),
                13 => f3::fmi3EnterConfigurationMode(c),
                14 => f3::fmi3ExitConfigurationMode(c),
                15 => f3::fmi3ActivateModelPartition(c, vr[0], 0.0),
                _ => f3::fmi3EnterStepMode(c),
            }
        });
    }

    /// Rewrites a field of a stored blob and fixes its checksum, to get past the checksum into
    /// the value checks (the frame of fmi2/state.rs: 50 kind, 51 mode, 52 time, 60 stop flag,
    /// 61 stop time, then the model's bytes; offsets into the model part are drawn, not fixed).
    fn tamper(&mut self, inp: &mut Input) {
        let Some(mut b) = self.core.blob_to_tamper(inp) else {
            return;
        };
        let body = SIZE - 8;
        const H: usize = state::HEADER;
        let model_len = body - H;
        match inp.u8() % 6 {
            0 => b[51] = inp.u8() % 11,
            1 => {
                let at = H + 8 * (usize::from(inp.u8()) % (model_len / 8));
                b[at..at + 8].copy_from_slice(&inp.f64().to_le_bytes());
            }
            2 => {
                let at = H + usize::from(inp.u16()) % model_len;
                b[at] = match inp.u8() % 4 {
                    0 => 0,
                    1 => 1,
                    2 => 0xFF,
                    _ => inp.u8(),
                };
            }
            3 => b[50] = inp.u8() % 3,
            4 => {
                b[52..60].copy_from_slice(&inp.f64().to_le_bytes());
                b[60] = inp.u8() % 3;
                b[61..69].copy_from_slice(&inp.f64().to_le_bytes());
            }
            _ => {
                let at = H + usize::from(inp.u16()) % (model_len - 3);
                b[at..at + 4].copy_from_slice(&inp.i32().to_le_bytes());
            }
        }
        self.core.keep_tampered(b);
    }

    fn directional(&mut self, s: usize, inp: &mut Input) {
        let (nu, nk, np) = (inp.count(), inp.count(), inp.u8());
        let unk = inp.vrs(nu);
        let kn = inp.vrs(nk);
        let seed: Vec<f64> = (0..nk).map(|_| inp.f64()).collect();
        let bad_n = np == 5;
        let mut out = vec![f64::NAN; nu + 1];
        let (st, _, _) = self.call(s, F::Derivative, None, |c| unsafe {
            f3::fmi3GetDirectionalDerivative(
                c,
                arr(&unk, np == 1),
                nu,
                arr(&kn, np == 2),
                nk,
                arr(&seed, np == 3),
                nk,
                arr_mut(&mut out, np == 4),
                if bad_n { nu + 1 } else { nu },
            )
        });
        if bad_n || (np == 1 || np == 4) && nu > 0 || (np == 2 || np == 3) && nk > 0 {
            assert_eq!(st, S_ERROR);
        }
        if st == S_OK {
            oracle::check_finite("fmi3GetDirectionalDerivative", &unk, &out, "fmi3");
        }
    }

    /// fmi3GetAdjointDerivative, and when it succeeds, the same numbers from the directional
    /// derivative: sensitivity_j = Σ_i seed_i ∂unknown_i/∂known_j.
    fn adjoint(&mut self, s: usize, inp: &mut Input) {
        let (nu, nk, np) = (inp.count(), inp.count(), inp.u8());
        let unk = inp.vrs(nu);
        let kn = inp.vrs(nk);
        let seed: Vec<f64> = (0..nu).map(|_| inp.f64()).collect();
        let bad_n = np == 5;
        let mut out = vec![f64::NAN; nk + 1];
        let (st, _, _) = self.call(s, F::Derivative, None, |c| unsafe {
            f3::fmi3GetAdjointDerivative(
                c,
                arr(&unk, np == 1),
                nu,
                arr(&kn, np == 2),
                nk,
                arr(&seed, np == 3),
                if bad_n { nu + 1 } else { nu },
                arr_mut(&mut out, np == 4),
                nk,
            )
        });
        if bad_n || (np == 1 || np == 3) && nu > 0 || (np == 2 || np == 4) && nk > 0 {
            assert_eq!(st, S_ERROR);
        }
        if st != S_OK {
            return;
        }
        for (j, &kvr) in kn.iter().enumerate() {
            let x = out[j];
            assert!(
                x.is_finite(),
                "fmi3GetAdjointDerivative: known {kvr} = {x} with fmi3OK"
            );
            // Column j of the Jacobian through the directional derivative (seed 1).
            let mut col = vec![f64::NAN; nu];
            let (st2, _, _) = self.call(s, F::Derivative, None, |c| unsafe {
                f3::fmi3GetDirectionalDerivative(
                    c,
                    unk.as_ptr(),
                    nu,
                    [kvr].as_ptr(),
                    1,
                    [1.0].as_ptr(),
                    1,
                    col.as_mut_ptr(),
                    nu,
                )
            });
            assert_eq!(
                st2, S_OK,
                "directional derivative refused where the adjoint one was not"
            );
            let want: f64 = seed.iter().zip(&col).map(|(a, b)| a * b).sum();
            let scale: f64 = seed.iter().zip(&col).map(|(a, b)| (a * b).abs()).sum();
            if want.is_finite() && scale.is_finite() {
                assert!(
                    (x - want).abs() <= 1e-12 * scale + 1e-300,
                    "adjoint {x} != seedᵀ·J {want} (known {kvr}, unknowns {unk:?}, seed {seed:?})"
                );
            }
        }
    }

    fn do_step(&mut self, s: usize, inp: &mut Input) {
        let time = self.core.slots[s].inst().time();
        let (sel, t, h) = step_args(inp, time);
        let which_null = (sel >> 4) % 8; // 1..=4: one output pointer NULL
        let (mut ev, mut term, mut early) = (OutBool::new(), OutBool::new(), OutBool::new());
        let mut last = f64::NAN;
        let (st, _, m0) = self.call(s, F::DoStep, None, |c| unsafe {
            f3::fmi3DoStep(
                c,
                t,
                h,
                sel & 2 != 0,
                if which_null == 1 {
                    null_mut()
                } else {
                    ev.ptr()
                },
                if which_null == 2 {
                    null_mut()
                } else {
                    term.ptr()
                },
                if which_null == 3 {
                    null_mut()
                } else {
                    early.ptr()
                },
                if which_null == 4 {
                    null_mut()
                } else {
                    &mut last
                },
            )
        });
        if (1..=4).contains(&which_null) {
            assert_eq!(st, S_ERROR, "fmi3DoStep with a NULL output pointer");
            return;
        }
        let now = self.core.slots[s].inst().time();
        if st == S_OK {
            oracle::check_step(
                "fmi3DoStep",
                self.core.slots[s].inst(),
                t,
                h,
                m0.model.energy,
            );
            assert_eq!(
                last.to_bits(),
                now.to_bits(),
                "lastSuccessfulTime after success"
            );
            assert!(
                !ev.get("eventHandlingNeeded"),
                "eventHandlingNeeded without event mode"
            );
            assert!(!term.get("terminateSimulation"));
            assert!(
                !early.get("earlyReturn"),
                "earlyReturn that was not allowed"
            );
        } else if st == S_ERROR {
            // Whether refused or failed: the FMU's time is unchanged and reported as such.
            assert_eq!(now.to_bits(), time.to_bits());
            assert_eq!(
                last.to_bits(),
                time.to_bits(),
                "lastSuccessfulTime after a failure"
            );
            for (b, what) in [
                (&ev, "eventHandlingNeeded"),
                (&term, "terminateSimulation"),
                (&early, "earlyReturn"),
            ] {
                let _ = b.get(what);
            }
        }
    }

    fn output_derivatives(&mut self, s: usize, inp: &mut Input) {
        let (n, np) = (inp.count(), inp.u8());
        let vrs = inp.vrs(n);
        let ord: Vec<i32> = (0..n).map(|_| inp.i32()).collect();
        let nv = Self::n_values(inp, n);
        let mut out = vec![f64::NAN; nv.max(n)];
        let (st, _, _) = self.call(s, F::GetOutDer, None, |c| unsafe {
            f3::fmi3GetOutputDerivatives(
                c,
                arr(&vrs, np == 1),
                n,
                arr(&ord, np == 2),
                arr_mut(&mut out, np == 3),
                nv,
            )
        });
        if nv != n || ((1..=3).contains(&np) && n > 0) {
            assert_eq!(st, S_ERROR);
        }
        if st == S_OK {
            for ((&vr, &o), &x) in vrs.iter().zip(&ord).zip(&out) {
                let v = table(vr).expect("output derivative of an unknown value reference");
                assert_eq!(
                    v.causality,
                    Causality::Output,
                    "output derivative of {}",
                    v.name
                );
                assert!(
                    (1..=INFO.max_output_derivative_order).contains(&o),
                    "order {o}"
                );
                assert!(x.is_finite(), "fmi3GetOutputDerivatives: {} = {x}", v.name);
            }
        }
    }

    fn update_discrete_states(&mut self, s: usize, which_null: u8) {
        let mut flags = [
            OutBool::new(),
            OutBool::new(),
            OutBool::new(),
            OutBool::new(),
            OutBool::new(),
        ];
        let mut next = f64::NAN;
        let p: Vec<*mut fmi3Boolean> = flags
            .iter_mut()
            .enumerate()
            .map(|(k, b)| {
                if usize::from(which_null) == k + 1 {
                    null_mut()
                } else {
                    b.ptr()
                }
            })
            .collect();
        let (st, _, _) = self.call(s, F::UpdateDiscreteStates, None, |c| unsafe {
            f3::fmi3UpdateDiscreteStates(
                c,
                p[0],
                p[1],
                p[2],
                p[3],
                p[4],
                if which_null == 6 {
                    null_mut()
                } else {
                    &mut next
                },
            )
        });
        if (1..=6).contains(&which_null) {
            assert_eq!(st, S_ERROR, "fmi3UpdateDiscreteStates with a NULL output");
            return;
        }
        if st == S_OK {
            let names = [
                "discreteStatesNeedUpdate",
                "terminateSimulation",
                "nominalsOfContinuousStatesChanged",
                "valuesOfContinuousStatesChanged",
                "nextEventTimeDefined",
            ];
            let v: Vec<bool> = flags.iter().zip(names).map(|(b, n)| b.get(n)).collect();
            assert!(!v[0], "an event iteration that does not converge");
            assert!(!v[1], "the FMU asked to terminate");
            if v[4] {
                assert!(next.is_finite());
            }
            oracle::check_event_reported(self.core.slots[s].inst());
        }
    }

    fn me_call(&mut self, s: usize, inp: &mut Input) {
        let sel = inp.u8();
        let null_ptr = sel & 0x80 != 0;
        let n = usize::from(inp.u8() % 4);
        let nx = INFO.states.len();
        let nz = INFO.event_indicators;
        match sel % 12 {
            0 => {
                self.call(s, F::EnterEventMode, Some(Mode::EventMode), |c| unsafe {
                    f3::fmi3EnterEventMode(c)
                });
            }
            1 => self.update_discrete_states(s, (sel >> 4) % 8),
            2 => {
                self.call(
                    s,
                    F::EnterContinuousTimeMode,
                    Some(Mode::ContinuousTimeMode),
                    |c| unsafe { f3::fmi3EnterContinuousTimeMode(c) },
                );
            }
            3 => {
                let (mut e, mut t) = (OutBool::new(), OutBool::new());
                let which = sel & 0x60;
                let (st, _, _) = self.call(s, F::CompletedIntegratorStep, None, |c| unsafe {
                    f3::fmi3CompletedIntegratorStep(
                        c,
                        sel & 0x10 != 0,
                        if which == 0x20 { null_mut() } else { e.ptr() },
                        if which == 0x40 { null_mut() } else { t.ptr() },
                    )
                });
                if which == 0x20 || which == 0x40 {
                    assert_eq!(st, S_ERROR, "fmi3CompletedIntegratorStep with a NULL flag");
                }
                if st == S_OK {
                    let _ = e.get("enterEventMode");
                    assert!(!t.get("terminateSimulation"));
                }
            }
            4 => {
                let now = self.core.slots[s].inst().time();
                let t = set_time_arg(inp, sel, now);
                let (st, _, _) =
                    self.call(s, F::SetTime, None, |c| unsafe { f3::fmi3SetTime(c, t) });
                if st == S_OK {
                    oracle::check_set_time("fmi3SetTime", self.core.slots[s].inst(), t);
                }
            }
            5 => {
                let x: Vec<f64> = (0..n).map(|_| inp.f64()).collect();
                let (st, _, _) = self.call(s, F::SetContinuousStates, None, |c| unsafe {
                    f3::fmi3SetContinuousStates(c, arr(&x, null_ptr), n)
                });
                if n != nx || null_ptr {
                    assert_eq!(
                        st, S_ERROR,
                        "fmi3SetContinuousStates(n {n}, NULL {null_ptr})"
                    );
                }
                if st == S_OK {
                    let mut got = vec![0.0; nx];
                    self.core.slots[s].inst().model().get_states(&mut got);
                    for (a, b) in x.iter().zip(&got) {
                        assert!(a.is_finite(), "fmi3SetContinuousStates accepted {a}");
                        assert_eq!(a.to_bits(), b.to_bits(), "state not set as given");
                    }
                }
            }
            k @ 6..=9 => {
                let want = if k == 6 { nz } else { nx };
                let mut out = vec![-7.25e100; n];
                let (st, _, _) = self.call(s, F::MeArray, None, |c| unsafe {
                    let p = arr_mut(&mut out, null_ptr);
                    match k {
                        6 => f3::fmi3GetEventIndicators(c, p, n),
                        7 => f3::fmi3GetContinuousStates(c, p, n),
                        8 => f3::fmi3GetContinuousStateDerivatives(c, p, n),
                        _ => f3::fmi3GetNominalsOfContinuousStates(c, p, n),
                    }
                });
                if n != want || (null_ptr && n > 0) {
                    assert_eq!(
                        st, S_ERROR,
                        "ME array function {k} (n {n}, NULL {null_ptr})"
                    );
                }
                if st == S_OK {
                    assert!(out.iter().all(|x| x.is_finite()), "ME array {k}: {out:?}");
                    match k {
                        6 => {
                            // The indicators as Float64 variables (FMI 3.0) are the same numbers.
                            let vrs: Vec<u32> = INFO.indicators.iter().map(|z| z.vr).collect();
                            let mut z = vec![f64::NAN; vrs.len()];
                            let (st2, _, _) = self.call(s, F::Get, None, |c| unsafe {
                                f3::fmi3GetFloat64(
                                    c,
                                    vrs.as_ptr(),
                                    vrs.len(),
                                    z.as_mut_ptr(),
                                    vrs.len(),
                                )
                            });
                            assert_eq!(st2, S_OK);
                            for (a, b) in out.iter().zip(&z) {
                                assert_eq!(a.to_bits(), b.to_bits(), "indicator array vs variable");
                            }
                        }
                        7 => {
                            let mut x = vec![0.0; nx];
                            self.core.slots[s].inst().model().get_states(&mut x);
                            assert_eq!(out, x, "fmi3GetContinuousStates");
                        }
                        8 => {
                            // The derivatives are the table's derivative variables.
                            for (j, (svr, _)) in INFO.states.iter().enumerate() {
                                let dvr = INFO
                                    .variables
                                    .iter()
                                    .find(|v| v.derivative_of == Some(*svr))
                                    .expect("a derivative variable")
                                    .vr;
                                let mut d = [f64::NAN];
                                let (st2, _, _) = self.call(s, F::Get, None, |c| unsafe {
                                    f3::fmi3GetFloat64(c, [dvr].as_ptr(), 1, d.as_mut_ptr(), 1)
                                });
                                if st2 == S_OK {
                                    assert_eq!(
                                        d[0].to_bits(),
                                        out[j].to_bits(),
                                        "der != its variable"
                                    );
                                }
                            }
                        }
                        _ => assert!(out.iter().all(|&x| x > 0.0), "nominals {out:?}"),
                    }
                }
            }
            k @ 10..=11 => {
                let mut x = 12345usize;
                let (st, _, _) = self.call(s, F::NumberOf, None, |c| unsafe {
                    let p = if null_ptr {
                        null_mut()
                    } else {
                        &mut x as *mut usize
                    };
                    if k == 10 {
                        f3::fmi3GetNumberOfContinuousStates(c, p)
                    } else {
                        f3::fmi3GetNumberOfEventIndicators(c, p)
                    }
                });
                if null_ptr {
                    assert_eq!(st, S_ERROR);
                }
                if st == S_OK {
                    assert_eq!(x, if k == 10 { nx } else { nz });
                }
            }
            _ => unreachable!(),
        }
    }

    fn dependencies(&mut self, s: usize, inp: &mut Input) {
        let vr = inp.vr();
        let sel = inp.u8();
        let mut n = 777usize;
        let null_n = sel & 0x80 != 0;
        let (st, _, _) = self.call(s, F::VarDeps, None, |c| unsafe {
            f3::fmi3GetNumberOfVariableDependencies(c, vr, if null_n { null_mut() } else { &mut n })
        });
        if null_n {
            assert_eq!(st, S_ERROR);
            return;
        }
        // Dependencies exist for outputs, state derivatives and event indicators.
        let deps: Option<&[u32]> = INFO
            .indicators
            .iter()
            .find(|z| z.vr == vr)
            .map(|z| z.depends_on)
            .or_else(|| {
                table(vr)
                    .filter(|v| v.causality == Causality::Output || v.derivative_of.is_some())
                    .map(|v| v.depends_on)
            });
        if st == S_OK {
            let d = deps.expect("dependencies of a variable that has none defined");
            assert_eq!(n, d.len(), "fmi3GetNumberOfVariableDependencies({vr})");
        } else {
            return;
        }
        let m = match sel % 4 {
            0 => n + 1,
            1 => n.saturating_sub(1),
            _ => n,
        };
        let which_null = (sel >> 2) % 8;
        let mut ed = vec![99usize; m];
        let mut ind = vec![u32::MAX; m];
        let mut ei = vec![99usize; m];
        let mut kinds = vec![99 as fmi3DependencyKind; m];
        let (st, _, _) = self.call(s, F::VarDeps, None, |c| unsafe {
            f3::fmi3GetVariableDependencies(
                c,
                vr,
                arr_mut(&mut ed, which_null == 1),
                arr_mut(&mut ind, which_null == 2),
                arr_mut(&mut ei, which_null == 3),
                arr_mut(&mut kinds, which_null == 4),
                m,
            )
        });
        if m != n || ((1..=4).contains(&which_null) && m > 0) {
            assert_eq!(
                st, S_ERROR,
                "fmi3GetVariableDependencies(n {m} of {n}, null {which_null})"
            );
        }
        if st == S_OK {
            let d = deps.unwrap();
            assert_eq!(&ind[..], d, "independents of {vr}");
            assert!(
                ed.iter().chain(&ei).all(|&x| x == 0),
                "element indices of scalars"
            );
            assert!(kinds.iter().all(|&k| k <= 5), "dependency kinds {kinds:?}");
        }
    }

    /// Every instance function with a NULL instance: fmi3Error (fmi3FreeInstance: ignored).
    fn null_instance(&mut self, inp: &mut Input) {
        let k = inp.u8() % 16;
        let c: fmi3Instance = null_mut();
        let mut x = [0.0f64; 1];
        let vr = [1u32];
        let mut h: fmi3FMUState = null_mut();
        let (mut b1, mut b2, mut b3, mut b4, mut b5) = (false, false, false, false, false);
        // SAFETY: NULL instance, valid or NULL other pointers.
        let st = unsafe {
            match k {
                0 => f3::fmi3SetDebugLogging(c, true, 0, null()),
                1 => f3::fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
                2 => f3::fmi3ExitInitializationMode(c),
                3 => f3::fmi3Terminate(c),
                4 => f3::fmi3Reset(c),
                5 => f3::fmi3GetFloat64(c, vr.as_ptr(), 1, x.as_mut_ptr(), 1),
                6 => f3::fmi3SetFloat64(c, vr.as_ptr(), 1, x.as_ptr(), 1),
                7 => f3::fmi3GetFMUState(c, &mut h),
                8 => f3::fmi3DoStep(
                    c,
                    0.0,
                    0.1,
                    false,
                    &mut b1,
                    &mut b2,
                    &mut b3,
                    x.as_mut_ptr(),
                ),
                9 => f3::fmi3EnterEventMode(c),
                10 => f3::fmi3SetTime(c, 0.0),
                11 => f3::fmi3GetContinuousStateDerivatives(c, x.as_mut_ptr(), 1),
                12 => f3::fmi3UpdateDiscreteStates(
                    c,
                    &mut b1,
                    &mut b2,
                    &mut b3,
                    &mut b4,
                    &mut b5,
                    x.as_mut_ptr(),
                ),
                13 => f3::fmi3GetClock(c, vr.as_ptr(), 1, &mut b1),
                14 => {
                    f3::fmi3FreeInstance(c);
                    S_ERROR
                }
                _ => {
                    let v: *const c_char = f3::fmi3GetVersion();
                    assert_eq!(CStr::from_ptr(v).to_bytes(), b"3.0");
                    S_ERROR
                }
            }
        };
        assert_eq!(st, S_ERROR, "a NULL instance must give fmi3Error");
    }
}

impl StateAbi for Harness {
    type Env = Env;
    const NAMES: StateNames = StateNames {
        get: "fmi3GetFMUState",
        set: "fmi3SetFMUState",
        free: "fmi3FreeFMUState",
        size: "fmi3SerializedFMUStateSize",
        serialize: "fmi3SerializeFMUState",
        deserialize: "fmi3DeserializeFMUState",
    };
    const FREE_NULL_POINTER: u32 = S_ERROR;
    fn core(&self) -> &Core<Env> {
        &self.core
    }
    fn core_mut(&mut self) -> &mut Core<Env> {
        &mut self.core
    }
    fn token() -> &'static str {
        token()
    }
    fn state_call(&mut self, s: usize, body: impl FnOnce(Component) -> u32) -> u32 {
        self.call(s, F::FmuState, None, body).0
    }
    unsafe fn get(c: Component, p: *mut Handle) -> u32 {
        f3::fmi3GetFMUState(c, p)
    }
    unsafe fn set(c: Component, h: Handle) -> u32 {
        f3::fmi3SetFMUState(c, h)
    }
    unsafe fn free(c: Component, p: *mut Handle) -> u32 {
        f3::fmi3FreeFMUState(c, p)
    }
    unsafe fn size(c: Component, h: Handle, n: *mut usize) -> u32 {
        f3::fmi3SerializedFMUStateSize(c, h, n)
    }
    unsafe fn serialize(c: Component, h: Handle, buf: *mut u8, n: usize) -> u32 {
        f3::fmi3SerializeFMUState(c, h, buf, n)
    }
    unsafe fn deserialize(c: Component, buf: *const u8, n: usize, p: *mut Handle) -> u32 {
        f3::fmi3DeserializeFMUState(c, buf, n, p)
    }
    /// A state FMI 3.0 accepts is in a state FMI 3.0 has, and comes from an FMI 3.0 FMU (the
    /// token, not the FMI 2.0 GUID).
    fn check_deserialized(snap: &Snapshot, bytes: &[u8]) {
        assert!(!matches!(snap.mode, Mode::StepFailed | Mode::StepCanceled));
        assert!(
            state::decode::<Damper>(bytes, &hydraulic_damper_fuzz::fmu::guid()).is_err(),
            "an FMI 3.0 state that also decodes as an FMI 2.0 one"
        );
    }
}

fuzz_target!(|data: &[u8]| {
    let mut h = Harness::new();
    run(data, vr_pool(), 250, |inp| {
        h.step(inp);
        true
    });
});
