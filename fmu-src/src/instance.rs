//! One FMU instance: the FMI 2.0 Co-Simulation state machine over the physics, in safe Rust.
//!
//! Every FMI call goes through [`Instance::run`], which logs the call, checks the calling
//! sequence against the allowed-state mask of [`Func`], runs the body and turns a failure into
//! a logged message and an escalated state (fmi2Error → the Error state, fmi2Fatal → Fatal).
//! Setters are transactional: a batch with one bad value changes nothing.

use crate::physics::{self, DampOut, Derived, GasOut, Params};
use crate::state::{self, Snapshot};
use crate::variables::{self, Causality, Type, Variable, Vr};

/// fmi2Status, in the C enum's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// The states of the FMI 2.0 Co-Simulation state machine (StartAndEnd is "no instance";
/// stepInProgress never occurs because fmi2DoStep always runs synchronously).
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
}

impl Mode {
    pub const ALL: [Mode; 8] = [
        Mode::Instantiated,
        Mode::InitializationMode,
        Mode::StepComplete,
        Mode::StepFailed,
        Mode::StepCanceled,
        Mode::Terminated,
        Mode::Error,
        Mode::Fatal,
    ];
    fn bit(self) -> u16 {
        1 << (self as u16)
    }
    pub fn code(self) -> u8 {
        self as u8
    }
    pub fn from_code(c: u8) -> Option<Mode> {
        Mode::ALL.get(usize::from(c)).copied()
    }
}

const INST: u16 = 1 << Mode::Instantiated as u16;
const INIT: u16 = 1 << Mode::InitializationMode as u16;
const DONE: u16 = 1 << Mode::StepComplete as u16;
const FAIL: u16 = 1 << Mode::StepFailed as u16;
const CANC: u16 = 1 << Mode::StepCanceled as u16;
const TERM: u16 = 1 << Mode::Terminated as u16;
const ERR: u16 = 1 << Mode::Error as u16;
const FATAL: u16 = 1 << Mode::Fatal as u16;
const ANY_BUT_FATAL: u16 = INST | INIT | DONE | FAIL | CANC | TERM | ERR;
const GETTERS: u16 = INIT | DONE | FAIL | CANC | TERM | ERR;

/// The FMI functions that take an instance, with their allowed states (FMI 2.0, section 4.2.4).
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
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Func {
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
        }
    }

    /// The allowed-state mask.
    pub fn allowed(self) -> u16 {
        match self {
            Func::SetDebugLogging | Func::Reset => ANY_BUT_FATAL,
            Func::FreeInstance => ANY_BUT_FATAL | FATAL,
            Func::SetupExperiment | Func::EnterInitializationMode => INST,
            Func::ExitInitializationMode => INIT,
            Func::Terminate => DONE | FAIL | CANC,
            Func::GetReal
            | Func::GetInteger
            | Func::GetBoolean
            | Func::GetString
            | Func::GetDirectionalDerivative => GETTERS,
            Func::SetReal
            | Func::SetInteger
            | Func::SetBoolean
            | Func::SetString
            | Func::SetRealInputDerivatives => INST | INIT | DONE,
            Func::GetFMUstate
            | Func::SetFMUstate
            | Func::FreeFMUstate
            | Func::SerializedFMUstateSize
            | Func::SerializeFMUstate
            | Func::DeSerializeFMUstate => ANY_BUT_FATAL,
            Func::GetRealOutputDerivatives => DONE | FAIL | CANC | TERM | ERR,
            Func::DoStep => DONE,
            // Only while a step is in progress, which never happens here.
            Func::CancelStep => 0,
            Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus => DONE | FAIL | TERM,
        }
    }
}

/// Log categories (their bit in the enabled mask is their index in `variables::LOG_CATEGORIES`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    StatusWarning = 0,
    StatusError = 1,
    StatusFatal = 2,
    ValveEvents = 3,
    Calls = 4,
}

impl Category {
    pub fn name(self) -> &'static str {
        variables::LOG_CATEGORIES[self as usize].0
    }
    fn bit(self) -> u8 {
        1 << (self as u8)
    }
}

const STATUS_BITS: u8 = 0b00111;
const DEBUG_BITS: u8 = 0b11000;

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
    pub fn error(message: impl Into<String>) -> Failure {
        Failure {
            status: Status::Error,
            message: message.into(),
        }
    }
    pub fn discard(message: impl Into<String>) -> Failure {
        Failure {
            status: Status::Discard,
            message: message.into(),
        }
    }
}

type Res<T> = Result<T, Failure>;

/// The model's data: everything an FMU state holds. Plain data, no pointers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Model {
    pub params: Params,
    pub s_rel: f64,
    pub v_rel: f64,
    /// Input derivatives [1st, 2nd order] for interpolation over the next step.
    pub ds: [f64; 2],
    pub dv: [f64; 2],
    pub time: f64,
    pub stop_time: Option<f64>,
    pub energy: f64,
    /// The valve position last reported (for valve-event logging).
    pub valve: i32,
}

impl Default for Model {
    fn default() -> Self {
        Model {
            params: Params::default(),
            s_rel: 0.0,
            v_rel: 0.0,
            ds: [0.0; 2],
            dv: [0.0; 2],
            time: 0.0,
            stop_time: None,
            energy: 0.0,
            valve: 0,
        }
    }
}

/// The outputs for the current inputs.
#[derive(Debug, Clone, Copy)]
struct Outputs {
    gas: GasOut,
    damp: DampOut,
}

/// The outputs of the last validated inputs, keyed by the inputs' bit patterns: the outputs
/// are recomputed lazily, only when an input changes.
#[derive(Debug, Clone, Copy, Default)]
struct Cache {
    gas_at: Option<u64>,
    gas: GasOut,
    damp_at: Option<u64>,
    damp: DampOut,
}

impl Cache {
    #[inline]
    fn gas_for(&mut self, p: &Params, s: f64) -> Result<&GasOut, String> {
        if self.gas_at != Some(s.to_bits()) {
            self.gas = gas_checked(p, s).ok_or_else(|| gas_error(p, s))?;
            self.gas_at = Some(s.to_bits());
        }
        Ok(&self.gas)
    }
    #[inline]
    fn damp_for(&mut self, p: &Params, d: &Derived, v: f64) -> Result<&DampOut, String> {
        if self.damp_at != Some(v.to_bits()) {
            self.damp = damp_checked(p, d, v).ok_or_else(|| damp_error(p, d, v))?;
            self.damp_at = Some(v.to_bits());
        }
        Ok(&self.damp)
    }
}

pub struct Instance {
    name: String,
    /// This build's GUID, computed once (it tags serialized FMU states).
    guid: String,
    logger: Option<Box<dyn Logger>>,
    log_mask: u8,
    mode: Mode,
    model: Model,
    resource_location: Option<String>,
    /// Lazily derived from the parameters; cleared when a parameter changes.
    derived: Option<Derived>,
    cache: Cache,
    /// FMU states owned by this instance; the handle given out is index + 1.
    states: Vec<Option<Snapshot>>,
}

fn real_of(v: &Variable, p: &Params) -> Option<f64> {
    Some(match v.vr {
        Vr::Rho => p.rho,
        Vr::Cd1 => p.cd1,
        Vr::Cd2 => p.cd2,
        Vr::AP => p.a_p,
        Vr::AR => p.a_r,
        Vr::A1 => p.a1,
        Vr::A2 => p.a2,
        Vr::Gamma => p.gamma,
        Vr::V0 => p.v0,
        Vr::P0 => p.p0,
        Vr::Nu => p.nu,
        Vr::K => p.k,
        Vr::M => p.m,
        Vr::XI => p.x_i,
        _ => return None,
    })
}

fn set_real_param(p: &mut Params, vr: Vr, x: f64) {
    match vr {
        Vr::Rho => p.rho = x,
        Vr::Cd1 => p.cd1 = x,
        Vr::Cd2 => p.cd2 = x,
        Vr::AP => p.a_p = x,
        Vr::AR => p.a_r = x,
        Vr::A1 => p.a1 = x,
        Vr::A2 => p.a2 = x,
        Vr::Gamma => p.gamma = x,
        Vr::V0 => p.v0 = x,
        Vr::P0 => p.p0 = x,
        Vr::Nu => p.nu = x,
        Vr::K => p.k = x,
        Vr::M => p.m = x,
        Vr::XI => p.x_i = x,
        _ => {}
    }
}

/// Checks a whole parameter set: each variable's range and the cross-checks, and that every
/// derived quantity is finite and positive. Returns the derived quantities.
pub fn check_params(p: &Params) -> Result<Derived, String> {
    check_param_ranges(p)?;
    check_cross(p)
}

/// Each parameter in its own allowed range.
pub fn check_param_ranges(p: &Params) -> Result<(), String> {
    for v in variables::VARIABLES {
        if v.causality != Causality::Parameter {
            continue;
        }
        let x = match v.ty {
            Type::Real => real_of(v, p),
            Type::Integer => Some(f64::from(p.n)),
            Type::Boolean => None,
        };
        if let Some(x) = x {
            if !v.range.contains(x) {
                return Err(format!(
                    "parameter {} = {} is outside its allowed range {}",
                    v.name,
                    x,
                    v.range.describe()
                ));
            }
        }
    }
    Ok(())
}

/// The checks that involve several parameters, and the derived values.
fn check_cross(p: &Params) -> Result<Derived, String> {
    if p.a_r >= p.a_p {
        return Err(format!(
            "parameter A_R = {} m2 must be smaller than A_P = {} m2 (the rod is inside the piston); allowed A_R in (0, A_P)",
            p.a_r, p.a_p
        ));
    }
    let d = Derived::new(p);
    let lambda_from = format!(
        "Cd1 = {}, Cd2 = {}, n = {}, a1 = {} m2, a2 = {} m2, A_R = {} m2, A_P = {} m2",
        p.cd1, p.cd2, p.n, p.a1, p.a2, p.a_r, p.a_p
    );
    let c_from = format!(
        "rho = {} kg/m3, n = {}, Cd1 = {}, A_P = {} m2, a1 = {} m2",
        p.rho, p.n, p.cd1, p.a_p, p.a1
    );
    let limit_from = format!(
        "nu = {}, k = {} N/m, X_i = {} m, alpha = {} m2",
        p.nu, p.k, p.x_i, d.alpha
    );
    let mk_from = format!("m = {} kg, k = {} N/m", p.m, p.k);
    let open_from = format!("{limit_from}, {c_from}");
    for (name, x, from) in [
        ("lambda", d.lambda, &lambda_from),
        ("alpha", d.alpha, &lambda_from),
        ("p12_limit", d.p12_limit, &limit_from),
        (
            "the orifice coefficient rho/(2 n^2 Cd1^2)*(A_P/a1)^2",
            d.c_p12,
            &c_from,
        ),
        ("2*sqrt(m*k)", d.two_sqrt_mk, &mk_from),
        (
            "the valve-opening velocity sqrt(p12_limit/c)",
            d.v_open,
            &open_from,
        ),
    ] {
        if !(x.is_finite() && x > 0.0) {
            return Err(format!(
                "the parameters {from} give {name} = {x}, which must be finite and > 0 (it under- or overflows); choose parameters of physical magnitude"
            ));
        }
    }
    Ok(d)
}

/// The largest |v_rel| whose outputs stay finite (a conservative bound, for messages).
fn v_bound(p: &Params, d: &Derived) -> f64 {
    let big = f64::MAX / 4.0;
    let k = d.alpha.max(d.lambda).max(1.0);
    let sq = (big / (d.c_p12 * k)).sqrt();
    if p.relief {
        sq.min(big / (d.alpha * d.p12_limit))
    } else {
        sq.min((big / (d.c_p12 * d.alpha)).cbrt())
    }
}

/// The gas outputs for `s`, or `None` when `s` is outside the domain of eq. (5) or they overflow.
#[inline]
fn gas_checked(p: &Params, s: f64) -> Option<GasOut> {
    let vol = physics::gas_volume(p, s);
    // `vol > 0` is false for NaN too.
    if !(s.is_finite() && vol > 0.0) {
        return None;
    }
    let g = physics::gas(p, s);
    // x·0 is 0 for finite x and NaN otherwise: one comparison checks them all.
    ((g.p30 + g.f_gas + g.dp30_ds) * 0.0 == 0.0).then_some(g)
}

/// The inputs' validity for a parameter set that passed [`check_params`].
pub fn check_inputs(p: &Params, d: &Derived, s: f64, v: f64) -> Result<(), String> {
    gas_checked(p, s).ok_or_else(|| gas_error(p, s))?;
    damp_checked(p, d, v).ok_or_else(|| damp_error(p, d, v))?;
    Ok(())
}

/// Why `s` was refused (the cold path).
#[cold]
fn gas_error(p: &Params, s: f64) -> String {
    let vol = physics::gas_volume(p, s);
    let s_min = -p.v0 / p.a_r;
    if s.is_finite() && vol > 0.0 {
        format!(
            "input s_rel = {s} m compresses the gas to V = {vol} m3 where its pressure overflows; allowed range s_rel > -V0/A_R = {s_min} m with a finite gas pressure"
        )
    } else {
        format!(
            "input s_rel = {s} m gives the gas volume V0 + A_R*s_rel = {vol} m3, which must be > 0; allowed range s_rel > -V0/A_R = {s_min} m"
        )
    }
}

/// The damping outputs for `v`, or `None` when they overflow.
#[inline]
fn damp_checked(p: &Params, d: &Derived, v: f64) -> Option<DampOut> {
    let o = physics::damping(p, d, v);
    let z = (v + o.p12 + o.p32 + o.f_damp + o.beta + o.loss_power + o.dp12_dv + o.dp32_dv) * 0.0
        + (o.df_damp_dv + o.dbeta_dv + o.dloss_dv) * 0.0;
    (z == 0.0).then_some(o)
}

#[cold]
fn damp_error(p: &Params, d: &Derived, v: f64) -> String {
    format!(
        "input v_rel = {v} m/s makes the damping outputs overflow; allowed range |v_rel| < {:e} m/s",
        v_bound(p, d)
    )
}

impl Instance {
    pub fn new(
        name: &str,
        logger: Option<Box<dyn Logger>>,
        logging_on: bool,
        resource_location: Option<String>,
    ) -> Instance {
        Instance {
            name: name.to_string(),
            guid: variables::guid(),
            logger,
            log_mask: if logging_on {
                STATUS_BITS | DEBUG_BITS
            } else {
                STATUS_BITS
            },
            mode: Mode::Instantiated,
            model: Model::default(),
            resource_location,
            derived: None,
            cache: Cache::default(),
            states: Vec::new(),
        }
    }

    pub fn mode(&self) -> Mode {
        self.mode
    }
    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn resource_location(&self) -> Option<&str> {
        self.resource_location.as_deref()
    }
    pub fn model(&self) -> &Model {
        &self.model
    }

    // ---- logging and the call wrapper --------------------------------------------------

    pub fn log(&self, status: Status, cat: Category, message: &str) {
        if self.log_mask & cat.bit() == 0 {
            return;
        }
        if let Some(l) = &self.logger {
            l.log(&self.name, status, cat.name(), message);
        }
    }

    /// Logs a failure of `func` and escalates the state: fmi2Error → Error, fmi2Fatal → Fatal.
    pub fn fail(&mut self, func: Func, f: Failure) -> Status {
        let cat = match f.status {
            Status::Fatal => Category::StatusFatal,
            Status::Error => Category::StatusError,
            _ => Category::StatusWarning,
        };
        self.log(f.status, cat, &format!("{}: {}", func.name(), f.message));
        match f.status {
            Status::Fatal => self.mode = Mode::Fatal,
            Status::Error if self.mode != Mode::Fatal => self.mode = Mode::Error,
            _ => {}
        }
        f.status
    }

    fn warn(&self, func: Func, message: &str) -> Status {
        self.log(
            Status::Warning,
            Category::StatusWarning,
            &format!("{}: {}", func.name(), message),
        );
        Status::Warning
    }

    /// The one place where the calling sequence is enforced.
    pub fn check_state(&self, func: Func) -> Res<()> {
        if func.allowed() & self.mode.bit() != 0 {
            Ok(())
        } else {
            Err(Failure::error(format!(
                "not allowed in state {:?} (illegal call sequence)",
                self.mode
            )))
        }
    }

    fn run<T>(&mut self, func: Func, body: impl FnOnce(&mut Self) -> Res<T>) -> Result<T, Status> {
        self.log(Status::Ok, Category::Calls, func.name());
        let r = self.check_state(func).and_then(|()| body(self));
        r.map_err(|f| self.fail(func, f))
    }

    fn run_status(&mut self, func: Func, body: impl FnOnce(&mut Self) -> Res<Status>) -> Status {
        self.run(func, body).unwrap_or_else(|s| s)
    }

    // ---- derived values and outputs -------------------------------------------------------

    fn derived(&mut self) -> Res<Derived> {
        if let Some(d) = self.derived {
            return Ok(d);
        }
        let d = check_params(&self.model.params).map_err(Failure::error)?;
        self.derived = Some(d);
        Ok(d)
    }

    /// Makes `self.cache` hold the outputs of the current inputs (validating them), and logs a
    /// valve change. Cheap when the inputs did not change.
    #[inline]
    fn ensure_outputs(&mut self) -> Res<()> {
        let Some(d) = self.derived.as_ref() else {
            self.derived()?;
            return self.ensure_outputs();
        };
        let p = &self.model.params;
        self.cache
            .gas_for(p, self.model.s_rel)
            .map_err(Failure::error)?;
        let valve = self
            .cache
            .damp_for(p, d, self.model.v_rel)
            .map_err(Failure::error)?
            .valve;
        if valve != self.model.valve {
            self.valve_changed(valve);
        }
        Ok(())
    }

    #[inline(never)]
    fn valve_changed(&mut self, valve: i32) {
        if let Some(d) = self.derived {
            self.log_valve(self.model.valve, valve, self.cache.damp.p12, &d);
        }
        self.model.valve = valve;
    }

    fn log_valve(&self, old: i32, new: i32, p12: f64, d: &Derived) {
        if self.log_mask & Category::ValveEvents.bit() == 0 || self.logger.is_none() {
            return;
        }
        let which = |x: i32| if x > 0 { "rebound" } else { "compression" };
        let t = self.model.time;
        let v = self.model.v_rel;
        if old != 0 {
            self.log(
                Status::Ok,
                Category::ValveEvents,
                &format!(
                    "t = {t} s: {} relief valve closed (v_rel = {v} m/s)",
                    which(old)
                ),
            );
        }
        if new != 0 {
            self.log(
                Status::Ok,
                Category::ValveEvents,
                &format!(
                    "t = {t} s: {} relief valve opened (v_rel = {v} m/s, p12 = {p12} Pa = limit {} Pa)",
                    which(new),
                    d.p12_limit
                ),
            );
        }
    }

    fn real_value(&mut self, v: &Variable) -> Res<f64> {
        Ok(match v.causality {
            Causality::Input => match v.vr {
                Vr::SRel => self.model.s_rel,
                _ => self.model.v_rel,
            },
            Causality::Parameter => real_of(v, &self.model.params).unwrap_or(0.0),
            Causality::CalculatedParameter => {
                let d = self.derived()?;
                match v.vr {
                    Vr::Lambda => d.lambda,
                    Vr::Alpha => d.alpha,
                    _ => d.p12_limit,
                }
            }
            Causality::Output => {
                if v.vr == Vr::Energy {
                    return Ok(self.model.energy);
                }
                self.ensure_outputs()?;
                let (g, o) = (&self.cache.gas, &self.cache.damp);
                match v.vr {
                    Vr::F => g.f_gas + o.f_damp,
                    Vr::FGas => g.f_gas,
                    Vr::FDamp => o.f_damp,
                    Vr::P12 => o.p12,
                    Vr::P32 => o.p32,
                    Vr::P30 => g.p30,
                    Vr::Beta => o.beta,
                    _ => o.loss_power,
                }
            }
        })
    }

    /// ∂(unknown)/∂(s_rel) and ∂(unknown)/∂(v_rel) of a Real output.
    fn partials(&mut self, v: &Variable) -> Res<(f64, f64)> {
        self.ensure_outputs()?;
        let o = Outputs {
            gas: self.cache.gas,
            damp: self.cache.damp,
        };
        let p = self.model.params;
        Ok(match v.vr {
            Vr::F => (o.gas.df_gas_ds(&p), o.damp.df_damp_dv),
            Vr::FGas => (o.gas.df_gas_ds(&p), 0.0),
            Vr::FDamp => (0.0, o.damp.df_damp_dv),
            Vr::P12 => (0.0, o.damp.dp12_dv),
            Vr::P32 => (0.0, o.damp.dp32_dv),
            Vr::P30 => (o.gas.dp30_ds, 0.0),
            Vr::Beta => (0.0, o.damp.dbeta_dv),
            Vr::LossPower => (0.0, o.damp.dloss_dv),
            _ => (0.0, 0.0),
        })
    }

    // ---- lifecycle ------------------------------------------------------------------------

    pub fn set_debug_logging(&mut self, on: bool, categories: &[Option<String>]) -> Status {
        self.run_status(Func::SetDebugLogging, |me| {
            let mut status = Status::Ok;
            let mut set = |mask: u8| {
                if on {
                    me.log_mask |= mask
                } else {
                    me.log_mask &= !mask
                }
            };
            if categories.is_empty() {
                set(DEBUG_BITS);
                return Ok(status);
            }
            let mut unknown = Vec::new();
            for c in categories {
                match c.as_deref() {
                    Some("logAll") => set(STATUS_BITS | DEBUG_BITS),
                    Some(name) => match variables::LOG_CATEGORIES
                        .iter()
                        .position(|(n, _)| *n == name)
                    {
                        Some(i) => set(1 << i),
                        None => unknown.push(name.to_string()),
                    },
                    None => unknown.push("NULL".into()),
                }
            }
            if !unknown.is_empty() {
                let known: Vec<&str> = variables::LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                status = me.warn(
                    Func::SetDebugLogging,
                    &format!(
                        "unknown log categories {unknown:?} ignored; allowed: {}",
                        known.join(", ")
                    ),
                );
            }
            Ok(status)
        })
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        self.run_status(Func::SetupExperiment, |me| {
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
            me.model.time = start;
            me.model.stop_time = stop;
            Ok(Status::Ok)
        })
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        self.run_status(Func::EnterInitializationMode, |me| {
            me.mode = Mode::InitializationMode;
            Ok(Status::Ok)
        })
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        self.run_status(Func::ExitInitializationMode, |me| {
            me.derived()?;
            me.ensure_outputs()?;
            me.mode = Mode::StepComplete;
            Ok(Status::Ok)
        })
    }

    pub fn terminate(&mut self) -> Status {
        self.run_status(Func::Terminate, |me| {
            me.mode = Mode::Terminated;
            Ok(Status::Ok)
        })
    }

    pub fn reset(&mut self) -> Status {
        self.run_status(Func::Reset, |me| {
            me.model = Model::default();
            me.clear_caches();
            me.mode = Mode::Instantiated;
            Ok(Status::Ok)
        })
    }

    /// Called by fmi2FreeInstance before the instance is dropped (logs the call).
    pub fn free(&mut self) {
        self.log(Status::Ok, Category::Calls, Func::FreeInstance.name());
    }

    fn clear_caches(&mut self) {
        self.derived = None;
        self.cache = Cache::default();
    }

    // ---- getters and setters --------------------------------------------------------------

    fn variable(vr: u32, ty: Type) -> Res<&'static Variable> {
        let v = variables::lookup(vr)
            .ok_or_else(|| Failure::error(format!("unknown value reference {vr}")))?;
        if v.ty != ty {
            return Err(Failure::error(format!(
                "value reference {vr} ({}) is a {} variable, not {}",
                v.name,
                v.ty.as_str(),
                ty.as_str()
            )));
        }
        Ok(v)
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        self.run_status(Func::GetReal, |me| {
            #[cfg(feature = "panic-probe")]
            if vrs.first() == Some(&crate::PANIC_PROBE_VR) {
                panic!("deliberate panic probe (feature panic-probe)");
            }
            for (o, &vr) in out.iter_mut().zip(vrs) {
                let v = Self::variable(vr, Type::Real)?;
                *o = me.real_value(v)?;
            }
            Ok(Status::Ok)
        })
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.run_status(Func::GetInteger, |me| {
            let mut vals = Vec::with_capacity(vrs.len());
            for &vr in vrs {
                let v = Self::variable(vr, Type::Integer)?;
                vals.push(match v.vr {
                    Vr::N => me.model.params.n,
                    _ => {
                        me.ensure_outputs()?;
                        me.cache.damp.valve
                    }
                });
            }
            out.copy_from_slice(&vals);
            Ok(Status::Ok)
        })
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Status {
        self.run_status(Func::GetBoolean, |me| {
            for (o, &vr) in out.iter_mut().zip(vrs) {
                let v = Self::variable(vr, Type::Boolean)?;
                let p = &me.model.params;
                *o = if v.vr == Vr::ReliefSplit {
                    p.relief_split
                } else {
                    p.relief
                };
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

    /// May `v` be set now? Inputs: before and after initialization; parameters: only before
    /// fmi2ExitInitializationMode; outputs and calculated parameters: never.
    fn check_settable(&self, v: &Variable) -> Res<()> {
        match v.causality {
            Causality::Input => Ok(()),
            Causality::Parameter if matches!(self.mode, Mode::Instantiated | Mode::InitializationMode) => Ok(()),
            Causality::Parameter => Err(Failure::error(format!(
                "parameter {} is fixed: it can be set only in the Instantiated and InitializationMode states (now {:?})",
                v.name, self.mode
            ))),
            Causality::Output | Causality::CalculatedParameter => Err(Failure::error(format!(
                "variable {} has causality {} and cannot be set",
                v.name,
                v.causality.as_str()
            ))),
        }
    }

    /// Applies a candidate model after validating it; nothing changes on failure.
    fn commit(&mut self, candidate: Model) -> Res<Status> {
        let params_changed = candidate.params != self.model.params;
        if self.mode == Mode::StepComplete {
            // Parameters are fixed here, so the derived values stay valid.
            self.derived()?;
            if let Some(d) = &self.derived {
                let p = &candidate.params;
                self.cache
                    .gas_for(p, candidate.s_rel)
                    .map_err(Failure::error)?;
                self.cache
                    .damp_for(p, d, candidate.v_rel)
                    .map_err(Failure::error)?;
            }
        }
        self.model = candidate;
        if params_changed {
            self.clear_caches();
        }
        Ok(Status::Ok)
    }

    /// The hot path of fmi2SetReal: inputs only, after initialization. `None` sends the call to
    /// the general path (other variables or states, or a value to reject with its message).
    fn set_inputs_fast(&mut self, vrs: &[u32], vals: &[f64]) -> Option<()> {
        if self.mode != Mode::StepComplete || vrs.len() > 2 {
            return None;
        }
        let (mut s, mut v) = (self.model.s_rel, self.model.v_rel);
        for (&vr, &x) in vrs.iter().zip(vals) {
            if !x.is_finite() {
                return None;
            }
            match vr {
                1 => s = x,
                2 => v = x,
                _ => return None,
            }
        }
        let d = self.derived.as_ref()?;
        let p = &self.model.params;
        self.cache.gas_for(p, s).ok()?;
        self.cache.damp_for(p, d, v).ok()?;
        self.model.s_rel = s;
        self.model.v_rel = v;
        Some(())
    }

    pub fn set_real(&mut self, vrs: &[u32], vals: &[f64]) -> Status {
        self.run_status(Func::SetReal, |me| {
            if me.set_inputs_fast(vrs, vals).is_some() {
                return Ok(Status::Ok);
            }
            let mut c = me.model;
            for (&vr, &x) in vrs.iter().zip(vals) {
                let v = Self::variable(vr, Type::Real)?;
                me.check_settable(v)?;
                if !v.range.contains(x) {
                    return Err(Failure::error(format!(
                        "{} {} = {} is outside its allowed range {}{}",
                        v.causality.as_str(),
                        v.name,
                        x,
                        v.range.describe(),
                        v.unit.map(|u| format!(" {u}")).unwrap_or_default()
                    )));
                }
                match v.vr {
                    Vr::SRel => c.s_rel = x,
                    Vr::VRel => c.v_rel = x,
                    other => set_real_param(&mut c.params, other, x),
                }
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
                c.params.n = x;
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
                if v.vr == Vr::ReliefSplit {
                    c.params.relief_split = x;
                } else {
                    c.params.relief = x;
                }
            }
            me.commit(c)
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
            for ((&vr, &order), &x) in vrs.iter().zip(orders).zip(vals) {
                let v = Self::variable(vr, Type::Real)?;
                if v.causality != Causality::Input {
                    return Err(Failure::error(format!(
                        "{} is not an input; derivatives can be set only for s_rel and v_rel",
                        v.name
                    )));
                }
                if !(1..=variables::MAX_INPUT_DERIVATIVE_ORDER).contains(&order) {
                    return Err(Failure::error(format!(
                        "order {order} of the derivative of {} is outside the allowed range [1, {}]",
                        v.name,
                        variables::MAX_INPUT_DERIVATIVE_ORDER
                    )));
                }
                if !x.is_finite() {
                    return Err(Failure::error(format!(
                        "derivative of order {order} of {} = {x} must be finite",
                        v.name
                    )));
                }
                let slot = if v.vr == Vr::SRel { &mut c.ds } else { &mut c.dv };
                slot[(order - 1) as usize] = x;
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
            for (&vr, &order) in vrs.iter().zip(orders) {
                let v = Self::variable(vr, Type::Real)?;
                if v.causality != Causality::Output {
                    return Err(Failure::error(format!(
                        "{} is not an output; derivatives are available for the Real outputs only",
                        v.name
                    )));
                }
                if !(1..=variables::MAX_DERIVATIVE_ORDER).contains(&order) {
                    return Err(Failure::error(format!(
                        "order {order} of the derivative of {} is outside the allowed range [1, {}]",
                        v.name,
                        variables::MAX_DERIVATIVE_ORDER
                    )));
                }
                let x = if v.vr == Vr::Energy {
                    me.ensure_outputs()?;
                    me.cache.damp.loss_power
                } else {
                    let (ds, dv) = me.partials(v)?;
                    ds * me.model.ds[0] + dv * me.model.dv[0]
                };
                if !x.is_finite() {
                    return Err(Failure::error(format!(
                        "the derivative of {} overflows for the input derivatives set (ds_rel/dt = {}, dv_rel/dt = {}); use smaller input derivatives",
                        v.name, me.model.ds[0], me.model.dv[0]
                    )));
                }
                vals.push(x);
            }
            out.copy_from_slice(&vals);
            Ok(Status::Ok)
        })
    }

    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dknown: &[f64],
        out: &mut [f64],
    ) -> Status {
        self.run_status(Func::GetDirectionalDerivative, |me| {
            let (mut ds, mut dv) = (0.0, 0.0);
            for (&vr, &x) in knowns.iter().zip(dknown) {
                let v = Self::variable(vr, Type::Real)?;
                if !x.is_finite() {
                    return Err(Failure::error(format!(
                        "seed dvKnown for {} = {x} must be finite",
                        v.name
                    )));
                }
                match v.vr {
                    Vr::SRel => ds += x,
                    Vr::VRel => dv += x,
                    _ => {
                        return Err(Failure::error(format!(
                            "known {} is not an input; the knowns must be s_rel or v_rel",
                            v.name
                        )))
                    }
                }
            }
            let mut vals = Vec::with_capacity(unknowns.len());
            for &vr in unknowns {
                let v = Self::variable(vr, Type::Real)?;
                if v.causality != Causality::Output {
                    return Err(Failure::error(format!(
                        "unknown {} is not an output; the unknowns must be Real outputs",
                        v.name
                    )));
                }
                let (ps, pv) = me.partials(v)?;
                let x = ps * ds + pv * dv;
                if !x.is_finite() {
                    return Err(Failure::error(format!(
                        "the directional derivative of {} overflows for the seeds given",
                        v.name
                    )));
                }
                vals.push(x);
            }
            out.copy_from_slice(&vals);
            Ok(Status::Ok)
        })
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        self.run_status(Func::DoStep, |me| {
            let (time, stop_time) = (me.model.time, me.model.stop_time);
            if !(t.is_finite() && h.is_finite() && h >= 0.0) {
                return Err(Failure::error(format!(
                    "currentCommunicationPoint = {t} and communicationStepSize = {h} must be finite, the step size >= 0"
                )));
            }
            let tol = 1e-9 * t.abs().max(time.abs()).max(1.0);
            if (t - time).abs() > tol {
                return Err(Failure::error(format!(
                    "currentCommunicationPoint = {t} s but the FMU is at t = {time} s"
                )));
            }
            if !(t + h).is_finite() {
                return Err(Failure::error(format!(
                    "the step from t = {t} s by {h} s overflows the time"
                )));
            }
            if let Some(stop) = stop_time {
                if t + h > stop + tol {
                    return Err(Failure::error(format!(
                        "the step would end at t = {} s, beyond stopTime = {stop} s",
                        t + h
                    )));
                }
            }
            if me.model.ds == [0.0; 2] && me.model.dv == [0.0; 2] {
                // Held inputs (zero-order hold): the outputs stay; energy and time advance.
                me.ensure_outputs()?;
                let e = me.model.energy + me.cache.damp.loss_power * h;
                if !e.is_finite() {
                    return Err(Failure::error(format!(
                        "the dissipated energy overflows over a step of {h} s"
                    )));
                }
                me.model.energy = e;
                me.model.time = t + h;
                return Ok(Status::Ok);
            }
            let m = me.model;
            let d = me.derived()?;
            let p = m.params;
            me.ensure_outputs()?;
            let de = if m.dv == [0.0; 2] {
                me.cache.damp.loss_power * h
            } else {
                physics::dissipated_energy(&p, &d, m.v_rel, m.dv[0], m.dv[1], h)
            };
            let mut c = me.model;
            c.energy += de;
            c.time = t + h;
            // With input derivatives the inputs follow their polynomials to the end of the step.
            c.s_rel += (c.ds[0] + 0.5 * c.ds[1] * h) * h;
            c.ds[0] += c.ds[1] * h;
            c.v_rel += (c.dv[0] + 0.5 * c.dv[1] * h) * h;
            c.dv[0] += c.dv[1] * h;
            if !c.energy.is_finite() {
                return Err(Failure::error(format!(
                    "the dissipated energy overflows over a step of {h} s"
                )));
            }
            if !(c.ds.iter().chain(&c.dv).all(|x| x.is_finite())) {
                return Err(Failure::error(format!(
                    "the input derivatives overflow when extrapolated over a step of {h} s"
                )));
            }
            let extrapolated = |e: String| Failure::error(format!("extrapolated {e}"));
            me.cache.gas_for(&p, c.s_rel).map_err(extrapolated)?;
            me.cache.damp_for(&p, &d, c.v_rel).map_err(extrapolated)?;
            me.model = c;
            me.ensure_outputs()?;
            Ok(Status::Ok)
        })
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
        self.run(Func::GetRealStatus, |me| Ok(me.model.time))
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

    // ---- FMU state --------------------------------------------------------------------------

    fn snapshot(&self) -> Snapshot {
        Snapshot {
            mode: self.mode,
            model: self.model,
        }
    }

    fn slot(&self, handle: usize) -> Res<&Snapshot> {
        handle
            .checked_sub(1)
            .and_then(|i| self.states.get(i))
            .and_then(|s| s.as_ref())
            .ok_or_else(|| {
                Failure::error(format!(
                    "FMU state {handle:#x} is not a live state of this instance (freed, or from another instance)"
                ))
            })
    }

    fn store(&mut self, existing: Option<usize>, snap: Snapshot) -> Res<usize> {
        match existing {
            Some(h) => {
                self.slot(h)?;
                self.states[h - 1] = Some(snap);
                Ok(h)
            }
            None => {
                if let Some(i) = self.states.iter().position(|s| s.is_none()) {
                    self.states[i] = Some(snap);
                    Ok(i + 1)
                } else {
                    self.states.push(Some(snap));
                    Ok(self.states.len())
                }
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
            me.mode = snap.mode;
            me.clear_caches();
            Ok(Status::Ok)
        })
    }

    pub fn free_fmu_state(&mut self, handle: usize) -> Status {
        self.run_status(Func::FreeFMUstate, |me| {
            me.slot(handle)?;
            me.states[handle - 1] = None;
            Ok(Status::Ok)
        })
    }

    pub fn serialized_size(&mut self, handle: usize) -> Result<usize, Status> {
        self.run(Func::SerializedFMUstateSize, |me| {
            me.slot(handle)?;
            Ok(state::SIZE)
        })
    }

    pub fn serialize(&mut self, handle: usize, out: &mut [u8]) -> Status {
        self.run_status(Func::SerializeFMUstate, |me| {
            let bytes = state::encode(me.slot(handle)?, &me.guid);
            if out.len() < bytes.len() {
                return Err(Failure::error(format!(
                    "buffer of {} bytes is too small: the serialized state takes {} bytes (fmi2SerializedFMUstateSize)",
                    out.len(),
                    bytes.len()
                )));
            }
            out[..bytes.len()].copy_from_slice(&bytes);
            Ok(Status::Ok)
        })
    }

    pub fn deserialize(&mut self, bytes: &[u8], existing: Option<usize>) -> Result<usize, Status> {
        self.run(Func::DeSerializeFMUstate, |me| {
            let snap = state::decode(bytes, &me.guid).map_err(Failure::error)?;
            me.store(existing, snap)
        })
    }

    /// Number of live FMU states (for tests and leak checks).
    pub fn live_states(&self) -> usize {
        self.states.iter().filter(|s| s.is_some()).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};

    #[derive(Clone, Default)]
    struct Collect(Arc<Mutex<Vec<(Status, String, String)>>>);

    impl Logger for Collect {
        fn log(&self, _name: &str, status: Status, category: &str, message: &str) {
            self.0
                .lock()
                .unwrap()
                .push((status, category.into(), message.into()));
        }
    }

    fn ready() -> (Instance, Collect) {
        let log = Collect::default();
        let mut i = Instance::new("t", Some(Box::new(log.clone())), false, None);
        assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        (i, log)
    }

    fn get(i: &mut Instance, vr: Vr) -> f64 {
        let mut x = [f64::NAN];
        assert_eq!(i.get_real(&[vr as u32], &mut x), Status::Ok);
        x[0]
    }

    #[test]
    fn outputs_are_direct_feedthrough() {
        let (mut i, _) = ready();
        let p = Params::default();
        let d = Derived::new(&p);
        assert_eq!(i.set_real(&[1, 2], &[0.01, 0.05]), Status::Ok);
        let expected = physics::gas(&p, 0.01).f_gas + physics::damping(&p, &d, 0.05).f_damp;
        assert_eq!(get(&mut i, Vr::F), expected);
    }

    #[test]
    fn a_rejected_value_changes_nothing_and_reset_recovers() {
        let (mut i, log) = ready();
        assert_eq!(i.set_real(&[1, 2], &[0.01, 0.02]), Status::Ok);
        let f = get(&mut i, Vr::F);
        assert_eq!(i.set_real(&[2, 1], &[0.5, -10.0]), Status::Error);
        assert_eq!(i.mode(), Mode::Error);
        let msgs = log.0.lock().unwrap().clone();
        let last = &msgs.last().unwrap().2;
        assert!(
            last.contains("fmi2SetReal")
                && last.contains("s_rel")
                && last.contains("allowed range"),
            "{last}"
        );
        assert_eq!(i.model().v_rel, 0.02, "the batch is all or nothing");
        assert_eq!(get(&mut i, Vr::F), f);
        assert_eq!(
            i.do_step(0.0, 0.1),
            Status::Error,
            "only the calls the standard allows after fmi2Error"
        );
        assert_eq!(i.reset(), Status::Ok);
        assert_eq!(i.mode(), Mode::Instantiated);
    }

    #[test]
    fn parameters_are_checked_when_set_and_at_exit_initialization() {
        let log = Collect::default();
        let mut i = Instance::new("t", Some(Box::new(log.clone())), false, None);
        assert_eq!(i.set_real(&[Vr::Cd1 as u32], &[1.5]), Status::Error);
        assert!(log.0.lock().unwrap().last().unwrap().2.contains("(0, 1]"));
        assert_eq!(i.reset(), Status::Ok);
        assert_eq!(i.set_real(&[Vr::AR as u32], &[0.01]), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Error);
        assert!(log.0.lock().unwrap().last().unwrap().2.contains("A_R"));
    }

    #[test]
    fn state_round_trip_is_bit_identical() {
        let (mut i, _) = ready();
        assert_eq!(i.set_real(&[1, 2], &[0.01, 0.3]), Status::Ok);
        let h = i.get_fmu_state(None).unwrap();
        assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
        let e1 = get(&mut i, Vr::Energy);
        assert_eq!(i.set_fmu_state(h), Status::Ok);
        assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
        assert_eq!(get(&mut i, Vr::Energy).to_bits(), e1.to_bits());
        assert_eq!(i.free_fmu_state(h), Status::Ok);
        assert_eq!(i.set_fmu_state(h), Status::Error);
    }

    #[test]
    fn directional_derivatives_vanish_in_v_rel_while_the_valve_limits() {
        let (mut i, _) = ready();
        let mut out = [f64::NAN; 2];
        assert_eq!(i.set_real(&[1, 2], &[0.0, 0.5]), Status::Ok);
        let st =
            i.get_directional_derivative(&[Vr::F as u32, Vr::FDamp as u32], &[2], &[1.0], &mut out);
        assert_eq!(st, Status::Ok);
        assert_eq!(out, [0.0, 0.0]);
        // Closed valve: d(alpha c v|v|)/dv = 2 alpha c |v|, written out from eq. (3), (8).
        let d = Derived::new(&Params::default());
        assert_eq!(i.set_real(&[2], &[-0.004]), Status::Ok);
        assert_eq!(
            i.get_directional_derivative(&[Vr::FDamp as u32], &[2], &[1.0], &mut out[..1]),
            Status::Ok
        );
        let exact = 2.0 * d.alpha * d.c_p12 * 0.004;
        assert!((out[0] - exact).abs() <= 1e-12 * exact);
    }

    #[test]
    fn interpolated_inputs_integrate_energy_and_follow_their_polynomial() {
        let (mut i, _) = ready();
        let p = Params {
            relief: false,
            ..Params::default()
        };
        let d = Derived::new(&p);
        assert_eq!(
            i.set_boolean(&[Vr::Relief as u32], &[false]),
            Status::Error,
            "fixed after init"
        );
        assert_eq!(i.reset(), Status::Ok);
        assert_eq!(i.set_boolean(&[Vr::Relief as u32], &[false]), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        // v(t) = a t from 0: energy = alpha c a^3 h^4 / 4.
        let (a, h) = (3.0, 0.05);
        assert_eq!(i.set_real_input_derivatives(&[2], &[1], &[a]), Status::Ok);
        assert_eq!(i.do_step(0.0, h), Status::Ok);
        let e = get(&mut i, Vr::Energy);
        let exact = d.alpha * d.c_p12 * a.powi(3) * h.powi(4) / 4.0;
        assert!((e - exact).abs() <= 1e-12 * exact, "{e} vs {exact}");
        assert!((get(&mut i, Vr::VRel) - a * h).abs() < 1e-15);
        // d(energy)/dt = lossPower; df_damp/dt = 2 alpha c |v| a.
        let mut der = [f64::NAN; 2];
        let st = i.get_real_output_derivatives(
            &[Vr::Energy as u32, Vr::FDamp as u32],
            &[1, 1],
            &mut der,
        );
        assert_eq!(st, Status::Ok);
        let v = a * h;
        assert!((der[0] - d.alpha * d.c_p12 * v.powi(3)).abs() <= 1e-12 * der[0].abs());
        assert!((der[1] - 2.0 * d.alpha * d.c_p12 * v * a).abs() <= 1e-12 * der[1].abs());
    }

    #[test]
    fn instances_are_independent() {
        let (mut a, _) = ready();
        let (mut b, _) = ready();
        assert_eq!(a.set_real(&[2], &[0.3]), Status::Ok);
        assert_eq!(a.do_step(0.0, 0.1), Status::Ok);
        assert_eq!(get(&mut b, Vr::Energy), 0.0);
        assert_eq!(get(&mut b, Vr::F), 0.0);
    }
}
