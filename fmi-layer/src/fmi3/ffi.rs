//! The FMI 3.0 C ABI: thin `extern "C"` entry points over the shared [`Instance`], for any
//! model. [`export_fmi3!`](crate::export_fmi3) writes every function of `fmi3Functions.h`;
//! each checks its pointers and array lengths, turns C arrays into slices and runs the instance
//! method inside `catch_unwind` (a panic becomes fmi3Fatal with its message logged). What FMI 3.0
//! shares with FMI 2.0 (the panic guard, argument checks, arrays, handles, text) is the C-ABI
//! core [`crate::ffi_core`]; this module holds FMI 3.0's signatures, names, its logger callback,
//! its array-length checks and status mapping. Signatures are checked against fmi-sys's
//! `fmi3*TYPE` at compile time. The functions of unsupported features (Scheduled Execution,
//! clocks, Binary, configuration mode, integer and float widths the model has no variables of)
//! return fmi3Error with a message naming the function.

#![allow(non_snake_case, non_upper_case_globals)]

use fmi_sys::fmi3::*;

use crate::ffi_core::{arg_error, c_text, guard, CLog};
use crate::fmi2::instance::{Instance, Logger};
use crate::fmi2::machine::{Func, Status};
use crate::model::Model;

/// Everything the exported functions use (glob-imported by the module [`export_fmi3!`] writes).
pub mod prelude {
    pub use super::super::instance::{co_simulation_refusal, instantiation_token, DependencyKind};
    pub use super::{me_count, st, values_count, with3, CLogger3, MeArray};
    pub use crate::ffi_core::*;
    pub use crate::fmi2::instance::{Failure, Instance, Logger};
    pub use crate::fmi2::machine::{Func, Kind, Standard, Status};
    pub use fmi_sys::fmi3::*;
    pub use std::ffi::c_char;
}

/// The importer's fmi3LogMessageCallback and its instance environment.
pub type CLogger3 =
    CLog<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;

impl Logger for CLogger3 {
    fn log(&self, _instance_name: &str, status: Status, category: &str, message: &str) {
        // FMI 3.0 messages are plain text (no format string); '#' is the standard's escape
        // character for value references, so a literal '#' is doubled.
        let (c, m) = (c_text(category), c_text(&message.replace('#', "##")));
        // SAFETY: a logger supplied by the importer, called with NUL-terminated strings that
        // live until it returns.
        unsafe { (self.logger)(self.env, status as fmi3Status, c.as_ptr(), m.as_ptr()) }
    }
}

/// A status as fmi3Status (the values are FMI 2.0's).
#[inline(always)]
pub fn st(s: u32) -> fmi3Status {
    s as fmi3Status
}

/// A call with a NULL instance, in FMI 3.0's words.
#[inline(always)]
fn no_instance3(func: Func) -> u32 {
    eprintln!(
        "FMU: {} called with a NULL instance",
        func.name_in(crate::fmi3::FMI3)
    );
    Status::Error as u32
}

/// The panic guard ([`guard`]) with FMI 3.0's answer to a NULL instance.
///
/// # Safety
/// As [`guard`]: `c` NULL or a live instance, no concurrent call on it.
#[inline(always)]
pub unsafe fn with3<M: Model>(
    c: fmi3Instance,
    func: Func,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> u32 {
    // (Checked here as well as in `guard`: the machine code of the FMI 3.0 entries stays as it
    // was before the core; the second check is dead code to the compiler.)
    if c.is_null() {
        return no_instance3(func);
    }
    // SAFETY: per the contract.
    unsafe { guard::<M>(c, func, no_instance3, body) }
}

/// FMI 3.0's array-length check of the getters and setters: `nValues` must equal
/// `nValueReferences` (every variable is a scalar). `None`: the lengths agree.
pub fn values_count<M: Model>(
    inst: &mut Instance<M>,
    func: Func,
    n_values: usize,
    n_value_references: usize,
) -> Option<Status> {
    (n_values != n_value_references).then(|| {
        arg_error(inst, func, format!(
            "nValues = {n_values} but nValueReferences = {n_value_references}: every variable is a scalar"
        ))
    })
}

/// What the Model Exchange arrays of FMI 3.0 hold: the continuous states (and their derivatives
/// and nominals) or the event indicators.
#[derive(Clone, Copy)]
pub enum MeArray {
    States,
    Indicators,
}

/// The length check of an FMI 3.0 Model Exchange array, in FMI 3.0's words: the argument
/// `nContinuousStates` / `nEventIndicators` and the elements of the FMI 3.0 `<ModelStructure>`
/// that count them (the shared instance's own check names FMI 2.0's `nx`, `ni`,
/// `numberOfEventIndicators` and `<Derivatives>`, which an FMI 3.0 modelDescription.xml does not
/// have). `None`: the length is right.
pub fn me_count<M: Model>(
    inst: &mut Instance<M>,
    func: Func,
    which: MeArray,
    n: usize,
) -> Option<Status> {
    let (arg, want, what, element) = match which {
        MeArray::States => (
            "nContinuousStates",
            M::INFO.states.len(),
            "continuous states",
            "ContinuousStateDerivative",
        ),
        MeArray::Indicators => (
            "nEventIndicators",
            M::INFO.event_indicators,
            "event indicators",
            "EventIndicator",
        ),
    };
    (n != want).then(|| {
        arg_error(inst, func, format!(
            "{arg} = {n}, but the model has {want} {what} (the <{element}> elements of the <ModelStructure> in modelDescription.xml)"
        ))
    })
}

#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_getter {
    ($name:ident, $func:expr, $ty:ty, |$i:ident, $vrs:ident, $out:ident| $body:expr) => {
        /// # Safety
        /// `instance` must be NULL or live; the arrays NULL or of the given lengths.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $ty,
            nValues: usize,
        ) -> fmi3Status {
            let f = $func;
            // SAFETY: per the contract.
            st(unsafe {
                with3::<M>(instance, f, |i| {
                    match values_count(i, f, nValues, nValueReferences) {
                        Some(refused) => refused,
                        None => vrs_values_mut(
                            i,
                            f,
                            (valueReferences, nValueReferences, "valueReferences[]"),
                            (values, nValues, "values[]"),
                            |$i, $vrs, $out| $body,
                        ),
                    }
                })
            })
        }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_setter {
    ($name:ident, $func:expr, $ty:ty, |$i:ident, $vrs:ident, $vals:ident| $body:expr) => {
        /// # Safety
        /// `instance` must be NULL or live; the arrays NULL or of the given lengths.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const $ty,
            nValues: usize,
        ) -> fmi3Status {
            let f = $func;
            // SAFETY: per the contract.
            st(unsafe {
                with3::<M>(instance, f, |i| {
                    match values_count(i, f, nValues, nValueReferences) {
                        Some(refused) => refused,
                        None => vrs_values(
                            i,
                            f,
                            (valueReferences, nValueReferences, "valueReferences[]"),
                            (values, nValues, "values[]"),
                            |$i, $vrs, $vals| $body,
                        ),
                    }
                })
            })
        }
    };
}

/// A getter and a setter of a type the model has no variables of.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_other_type {
    ($get:ident, $set:ident, $ty:ty, $tyname:literal) => {
        $crate::__fmi3_getter!(
            $get,
            Func::OtherType {
                name: stringify!($get),
                set: false
            },
            $ty,
            |i, vrs, _out| i.other_type(
                Func::OtherType {
                    name: stringify!($get),
                    set: false
                },
                $tyname,
                vrs
            )
        );
        $crate::__fmi3_setter!(
            $set,
            Func::OtherType {
                name: stringify!($set),
                set: true
            },
            $ty,
            |i, vrs, _vals| i.other_type(
                Func::OtherType {
                    name: stringify!($set),
                    set: true
                },
                $tyname,
                vrs
            )
        );
    };
}

/// An unsupported function: fmi3Error and a message naming it (NULL instance: fmi3Error).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_unsupported {
    ($name:ident, $why:literal, ($($arg:ident : $t:ty),*)) => {
        /// # Safety
        /// `instance` must be NULL or live. No other argument is read.
        #[no_mangle]
        pub unsafe extern "C" fn $name(instance: fmi3Instance, $($arg: $t),*) -> fmi3Status {
            $(let _ = $arg;)*
            let f = Func::Unsupported(stringify!($name));
            // SAFETY: per the contract.
            st(unsafe { with3::<M>(instance, f, |i| i.unsupported(stringify!($name), $why)) })
        }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_array_getter {
    ($name:ident, $func:expr, $arg:literal, $which:expr, |$i:ident, $out:ident| $body:expr) => {
        /// # Safety
        /// `instance` must be NULL or live; the array NULL or of the given length.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            instance: fmi3Instance,
            x: *mut fmi3Float64,
            n: usize,
        ) -> fmi3Status {
            // SAFETY: per the contract.
            st(unsafe {
                with3::<M>(instance, $func, |i| {
                    array_out(i, $func, (x, n, $arg), |$i, $out| {
                        match me_count($i, $func, $which, n) {
                            Some(refused) => refused,
                            None => $body,
                        }
                    })
                })
            })
        }
    };
}

/// Writes every function of `fmi3Functions.h` for the model type `$model`, in a module
/// `$module`. The symbols do not collide with [`export_fmi2!`](crate::export_fmi2)'s, so one
/// cdylib can export both.
#[macro_export]
macro_rules! export_fmi3 {
    ($module:ident, $model:ty) => {
        #[allow(unsafe_code, non_snake_case, non_upper_case_globals, clippy::missing_safety_doc)]
        pub mod $module {
            use $crate::fmi3::ffi::prelude::*;
            use $crate::model::Model;
            type M = $model;

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// The common part of fmi3InstantiateModelExchange and fmi3InstantiateCoSimulation.
///
/// # Safety
/// The strings NULL or NUL-terminated.
#[allow(clippy::too_many_arguments)]
unsafe fn instantiate(
    func: &str,
    kind: Kind,
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    refuse_why: Option<String>,
) -> fmi3Instance {
    instantiate_guarded::<M>(func, || {
        let logger: Option<Box<dyn Logger>> = logMessage.map(|l| {
            Box::new(CLogger3 { logger: l, env: instanceEnvironment }) as Box<dyn Logger>
        });
        // SAFETY: strings per the caller's contract.
        let (name, token, res) =
            unsafe { (text(instanceName), text(instantiationToken), text(resourcePath)) };
        let refuse = |logger: &Option<Box<dyn Logger>>, msg: &str| {
            refuse_instance::<M>(logger, name.as_deref(), msg)
        };
        let Some(name) = name.clone().filter(|n| !n.trim().is_empty()) else {
            return refuse(&logger, &format!("{func}: instanceName is NULL or blank"));
        };
        if let Some(why) = &refuse_why {
            return refuse(&logger, &format!("{func}: {why}"));
        }
        let expected = instantiation_token::<M>();
        if let Some(msg) = token_mismatch(func, "instantiationToken", "", token.as_deref(), &expected) {
            return refuse(&logger, &msg);
        }
        let inst = Box::new($crate::fmi3::new_instance::<M>(
            &name,
            kind,
            logger,
            loggingOn,
            res,
        ));
        into_handle(inst)
    })
}

/// # Safety
/// Pointer arguments NULL or valid as the FMI 3.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    // SAFETY: per the contract.
    unsafe {
        instantiate(
            "fmi3InstantiateModelExchange",
            Kind::ModelExchange,
            instanceName,
            instantiationToken,
            resourcePath,
            loggingOn,
            instanceEnvironment,
            logMessage,
            None,
        )
    }
}

/// # Safety
/// Pointer arguments NULL or valid as the FMI 3.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    _earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let why = co_simulation_refusal::<M>(eventModeUsed, nRequiredIntermediateVariables);
    // SAFETY: per the contract.
    unsafe {
        instantiate(
            "fmi3InstantiateCoSimulation",
            Kind::CoSimulation,
            instanceName,
            instantiationToken,
            resourcePath,
            loggingOn,
            instanceEnvironment,
            logMessage,
            why,
        )
    }
}

/// Scheduled Execution is not supported: logs why and returns NULL.
///
/// # Safety
/// Pointer arguments NULL or valid as the FMI 3.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _clockUpdate: fmi3ClockUpdateCallback,
    _lockPreemption: fmi3LockPreemptionCallback,
    _unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    instantiate_guarded::<M>("fmi3InstantiateScheduledExecution", || {
        let msg = "fmi3InstantiateScheduledExecution: Scheduled Execution is not supported (no <ScheduledExecution> in modelDescription.xml)";
        let logger = logMessage.map(|l| Box::new(CLogger3 { logger: l, env: instanceEnvironment }) as Box<dyn Logger>);
        // SAFETY: per the contract.
        let name = unsafe { text(instanceName) }.unwrap_or_default();
        refuse_instance::<M>(&logger, Some(&name), msg)
    })
}

/// # Safety
/// `instance` must be NULL or live; it must not be used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    if instance.is_null() {
        // The standard: a NULL instance is ignored.
        return;
    }
    // SAFETY: made by fmi3Instantiate* and not freed yet (caller's contract).
    unsafe { free_instance::<M>(instance) }
}

/// # Safety
/// `instance` must be NULL or live; `categories` NULL or `nCategories` strings.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, Func::SetDebugLogging, |i| {
            set_debug_logging(i, Func::SetDebugLogging, loggingOn, categories, nCategories)
        })
    })
}

/// # Safety
/// `instance` must be NULL or live.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, Func::EnterInitializationMode, |i| {
            i.enter_initialization_mode3(
                toleranceDefined.then_some(tolerance),
                startTime,
                stopTimeDefined.then_some(stopTime),
            )
        })
    })
}

/// # Safety
/// `instance` must be NULL or live.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: per the contract.
    st(unsafe { with3::<M>(instance, Func::ExitInitializationMode, |i| i.exit_initialization_mode()) })
}

/// # Safety
/// `instance` must be NULL or live.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: per the contract.
    st(unsafe { with3::<M>(instance, Func::EnterEventMode, |i| i.enter_event_mode()) })
}

/// # Safety
/// `instance` must be NULL or live.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: per the contract.
    st(unsafe { with3::<M>(instance, Func::Terminate, |i| i.terminate()) })
}

/// # Safety
/// `instance` must be NULL or live.
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: per the contract.
    st(unsafe { with3::<M>(instance, Func::Reset, |i| i.reset()) })
}

// ---- variables ------------------------------------------------------------------------------

$crate::__fmi3_getter!(fmi3GetFloat64, Func::GetReal, fmi3Float64, |i, vrs, out| i.get_float64(vrs, out));
$crate::__fmi3_setter!(fmi3SetFloat64, Func::SetReal, fmi3Float64, |i, vrs, vals| i.set_float64(vrs, vals));
$crate::__fmi3_getter!(fmi3GetInt32, Func::GetInteger, fmi3Int32, |i, vrs, out| i.get_integer(vrs, out));
$crate::__fmi3_setter!(fmi3SetInt32, Func::SetInteger, fmi3Int32, |i, vrs, vals| i.set_integer(vrs, vals));
$crate::__fmi3_getter!(fmi3GetBoolean, Func::GetBoolean, fmi3Boolean, |i, vrs, out| i.get_boolean(vrs, out));
$crate::__fmi3_setter!(fmi3SetBoolean, Func::SetBoolean, fmi3Boolean, |i, vrs, vals| i.set_boolean(vrs, vals));
$crate::__fmi3_getter!(fmi3GetString, Func::GetString, fmi3String, |i, vrs, _out| i.get_string(vrs));
$crate::__fmi3_setter!(fmi3SetString, Func::SetString, fmi3String, |i, vrs, _vals| i.set_string(vrs));

$crate::__fmi3_other_type!(fmi3GetFloat32, fmi3SetFloat32, fmi3Float32, "Float32");
$crate::__fmi3_other_type!(fmi3GetInt8, fmi3SetInt8, fmi3Int8, "Int8");
$crate::__fmi3_other_type!(fmi3GetUInt8, fmi3SetUInt8, fmi3UInt8, "UInt8");
$crate::__fmi3_other_type!(fmi3GetInt16, fmi3SetInt16, fmi3Int16, "Int16");
$crate::__fmi3_other_type!(fmi3GetUInt16, fmi3SetUInt16, fmi3UInt16, "UInt16");
$crate::__fmi3_other_type!(fmi3GetUInt32, fmi3SetUInt32, fmi3UInt32, "UInt32");
$crate::__fmi3_other_type!(fmi3GetInt64, fmi3SetInt64, fmi3Int64, "Int64");
$crate::__fmi3_other_type!(fmi3GetUInt64, fmi3SetUInt64, fmi3UInt64, "UInt64");

$crate::__fmi3_unsupported!(fmi3GetBinary, "Binary variables are not supported (the model has none)",
    (_vr: *const fmi3ValueReference, _nvr: usize, _sizes: *mut usize, _values: *mut fmi3Binary, _n: usize));
$crate::__fmi3_unsupported!(fmi3SetBinary, "Binary variables are not supported (the model has none)",
    (_vr: *const fmi3ValueReference, _nvr: usize, _sizes: *const usize, _values: *const fmi3Binary, _n: usize));
$crate::__fmi3_unsupported!(fmi3GetClock, "clocks are not supported (the model has none)",
    (_vr: *const fmi3ValueReference, _nvr: usize, _values: *mut fmi3Clock));
$crate::__fmi3_unsupported!(fmi3SetClock, "clocks are not supported (the model has none)",
    (_vr: *const fmi3ValueReference, _nvr: usize, _values: *const fmi3Clock));
$crate::__fmi3_unsupported!(fmi3GetIntervalDecimal, "clocks are not supported (the model has none)",
    (_vr: *const fmi3ValueReference, _nvr: usize, _i: *mut fmi3Float64, _q: *mut fmi3IntervalQualifier));
$crate::__fmi3_unsupported!(fmi3GetIntervalFraction, "clocks are not supported (the model has none)",
    (_vr: *const fmi3ValueReference, _nvr: usize, _c: *mut fmi3UInt64, _r: *mut fmi3UInt64, _q: *mut fmi3IntervalQualifier));
$crate::__fmi3_unsupported!(fmi3GetShiftDecimal, "clocks are not supported (the model has none)",
    (_vr: *const fmi3ValueReference, _nvr: usize, _s: *mut fmi3Float64));
$crate::__fmi3_unsupported!(fmi3GetShiftFraction, "clocks are not supported (the model has none)",
    (_vr: *const fmi3ValueReference, _nvr: usize, _c: *mut fmi3UInt64, _r: *mut fmi3UInt64));
$crate::__fmi3_unsupported!(fmi3SetIntervalDecimal, "clocks are not supported (the model has none)",
    (_vr: *const fmi3ValueReference, _nvr: usize, _i: *const fmi3Float64));
$crate::__fmi3_unsupported!(fmi3SetIntervalFraction, "clocks are not supported (the model has none)",
    (_vr: *const fmi3ValueReference, _nvr: usize, _c: *const fmi3UInt64, _r: *const fmi3UInt64));
$crate::__fmi3_unsupported!(fmi3SetShiftDecimal, "clocks are not supported (the model has none)",
    (_vr: *const fmi3ValueReference, _nvr: usize, _s: *const fmi3Float64));
$crate::__fmi3_unsupported!(fmi3SetShiftFraction, "clocks are not supported (the model has none)",
    (_vr: *const fmi3ValueReference, _nvr: usize, _c: *const fmi3UInt64, _r: *const fmi3UInt64));
$crate::__fmi3_unsupported!(fmi3EvaluateDiscreteStates, "not supported (providesEvaluateDiscreteStates = false)", ());
$crate::__fmi3_unsupported!(fmi3EnterConfigurationMode, "configuration mode is not supported (the model has no structural parameters)", ());
$crate::__fmi3_unsupported!(fmi3ExitConfigurationMode, "configuration mode is not supported (the model has no structural parameters)", ());
$crate::__fmi3_unsupported!(fmi3ActivateModelPartition, "Scheduled Execution is not supported",
    (_clockReference: fmi3ValueReference, _activationTime: fmi3Float64));

// ---- variable dependencies ------------------------------------------------------------------

/// # Safety
/// `instance` must be NULL or live; `nDependencies` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    valueReference: fmi3ValueReference,
    nDependencies: *mut usize,
) -> fmi3Status {
    let f = Func::GetNumberOfVariableDependencies;
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, f, |i| {
            write_out(i, f, nDependencies, "nDependencies", |i| i.number_of_dependencies(valueReference))
        })
    })
}

/// # Safety
/// `instance` must be NULL or live; the arrays NULL or `nDependencies` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut usize,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut usize,
    dependencyKinds: *mut fmi3DependencyKind,
    nDependencies: usize,
) -> fmi3Status {
    let f = Func::GetVariableDependencies;
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, f, |i| {
            let n = nDependencies;
            match (
                slice_mut(elementIndicesOfDependent, n),
                slice_mut(independents, n),
                slice_mut(elementIndicesOfIndependents, n),
                slice_mut(dependencyKinds, n),
            ) {
                (Some(ed), Some(ind), Some(ei), Some(kinds)) => match i.dependencies(dependent, n) {
                    Ok(d) => {
                        for (j, (vr, kind)) in d.into_iter().enumerate() {
                            // Scalars: element index 0 means "the whole variable".
                            ed[j] = 0;
                            ind[j] = vr;
                            ei[j] = 0;
                            kinds[j] = kind as fmi3DependencyKind;
                        }
                        Status::Ok
                    }
                    Err(s) => s,
                },
                (None, ..) => null_arg(i, f, "elementIndicesOfDependent[]", n),
                (_, None, ..) => null_arg(i, f, "independents[]", n),
                (_, _, None, _) => null_arg(i, f, "elementIndicesOfIndependents[]", n),
                _ => null_arg(i, f, "dependencyKinds[]", n),
            }
        })
    })
}

// ---- FMU state ------------------------------------------------------------------------------

/// # Safety
/// `instance` must be NULL or live; `FMUState` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    let f = Func::GetFMUstate;
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, f, |i| get_fmu_state_into(i, f, "FMUState", FMUState))
    })
}

/// # Safety
/// `instance` must be NULL or live.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
    // SAFETY: per the contract.
    st(unsafe { with3::<M>(instance, Func::SetFMUstate, |i| i.set_fmu_state(from_handle(FMUState))) })
}

/// # Safety
/// `instance` must be NULL or live; `FMUState` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    let f = Func::FreeFMUstate;
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, f, |i| {
            // The handle itself instead of a pointer to it is accepted (see `HandleArg`): its
            // cell is freed and never written.
            let at = HandleArg::of(i, FMUState);
            if let HandleArg::Null = at {
                return null_arg(i, f, "FMUState", 1);
            }
            match at.handle() {
                Some(h) => free_fmu_state_at(i, at, h),
                // The standard: freeing a NULL state does nothing.
                None => Status::Ok,
            }
        })
    })
}

/// # Safety
/// `instance` must be NULL or live; `size` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    let f = Func::SerializedFMUstateSize;
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, f, |i| {
            serialized_size_into(i, f, FMUState, size)
        })
    })
}

/// # Safety
/// `instance` must be NULL or live; `serializedState` NULL or `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    let f = Func::SerializeFMUstate;
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, f, |i| serialize_fmu_state_into(i, f, FMUState, serializedState, size))
    })
}

/// # Safety
/// `instance` must be NULL or live; `serializedState` NULL or `size` bytes; `FMUState` NULL or
/// writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    let f = Func::DeSerializeFMUstate;
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, f, |i| {
            deserialize_fmu_state_into(i, f, "FMUState", serializedState, size, FMUState)
        })
    })
}

// ---- derivatives ----------------------------------------------------------------------------

/// # Safety
/// `instance` must be NULL or live; arrays NULL or of the given lengths.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    let f = Func::GetDirectionalDerivative;
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, f, |i| {
            if nSeed != nKnowns || nSensitivity != nUnknowns {
                return arg_error(i, f, format!(
                    "nSeed = {nSeed} must equal nKnowns = {nKnowns} and nSensitivity = {nSensitivity} nUnknowns = {nUnknowns} (scalar variables)"
                ));
            }
            derivative_arrays(i, f, (unknowns, nUnknowns, "unknowns[]"), (knowns, nKnowns, "knowns[]"),
                (seed, nSeed, "seed[]"), (sensitivity, nSensitivity, "sensitivity[]"),
                |i, u, k, s, out| i.get_directional_derivative(u, k, s, out))
        })
    })
}

/// # Safety
/// `instance` must be NULL or live; arrays NULL or of the given lengths.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    let f = Func::GetAdjointDerivative;
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, f, |i| {
            if nSeed != nUnknowns || nSensitivity != nKnowns {
                return arg_error(i, f, format!(
                    "nSeed = {nSeed} must equal nUnknowns = {nUnknowns} and nSensitivity = {nSensitivity} nKnowns = {nKnowns} (scalar variables)"
                ));
            }
            derivative_arrays(i, f, (unknowns, nUnknowns, "unknowns[]"), (knowns, nKnowns, "knowns[]"),
                (seed, nSeed, "seed[]"), (sensitivity, nSensitivity, "sensitivity[]"),
                |i, u, k, s, out| i.get_adjoint_derivative(u, k, s, out))
        })
    })
}

// ---- Model Exchange -------------------------------------------------------------------------

/// # Safety
/// `instance` must be NULL or live; every output pointer NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    let f = Func::NewDiscreteStates;
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, f, |i| {
            for (p, what) in [
                (discreteStatesNeedUpdate, "discreteStatesNeedUpdate"),
                (terminateSimulation, "terminateSimulation"),
                (nominalsOfContinuousStatesChanged, "nominalsOfContinuousStatesChanged"),
                (valuesOfContinuousStatesChanged, "valuesOfContinuousStatesChanged"),
                (nextEventTimeDefined, "nextEventTimeDefined"),
            ] {
                if p.is_null() {
                    return null_arg(i, f, what, 1);
                }
            }
            if nextEventTime.is_null() {
                return null_arg(i, f, "nextEventTime", 1);
            }
            match i.new_discrete_states() {
                Ok(e) => {
                    *discreteStatesNeedUpdate = e.new_discrete_states_needed;
                    *terminateSimulation = e.terminate_simulation;
                    *nominalsOfContinuousStatesChanged = e.nominals_of_continuous_states_changed;
                    *valuesOfContinuousStatesChanged = e.values_of_continuous_states_changed;
                    *nextEventTimeDefined = e.next_event_time.is_some();
                    *nextEventTime = e.next_event_time.unwrap_or(0.0);
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    })
}

/// # Safety
/// `instance` must be NULL or live.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: per the contract.
    st(unsafe { with3::<M>(instance, Func::EnterContinuousTimeMode, |i| i.enter_continuous_time_mode()) })
}

/// # Safety
/// `instance` must be NULL or live; the flags NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: fmi3Instance,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    let f = Func::CompletedIntegratorStep;
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, f, |i| {
            completed_integrator_step(i, f, enterEventMode, terminateSimulation)
        })
    })
}

/// # Safety
/// `instance` must be NULL or live.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    // SAFETY: per the contract.
    st(unsafe { with3::<M>(instance, Func::SetTime, |i| i.set_time(time)) })
}

/// # Safety
/// `instance` must be NULL or live; `continuousStates` NULL or `nContinuousStates` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    let f = Func::SetContinuousStates;
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, f, |i| {
            array_in(i, f, (continuousStates, nContinuousStates, "continuousStates[]"), |i, x| {
                match me_count(i, f, MeArray::States, nContinuousStates) {
                    Some(refused) => refused,
                    None => i.set_continuous_states(x),
                }
            })
        })
    })
}

$crate::__fmi3_array_getter!(fmi3GetContinuousStateDerivatives, Func::GetDerivatives, "derivatives[]",
    MeArray::States, |i, out| i.get_derivatives(out));
$crate::__fmi3_array_getter!(fmi3GetEventIndicators, Func::GetEventIndicators, "eventIndicators[]",
    MeArray::Indicators, |i, out| i.get_event_indicators(out));
$crate::__fmi3_array_getter!(fmi3GetContinuousStates, Func::GetContinuousStates, "continuousStates[]",
    MeArray::States, |i, out| i.get_continuous_states(out));
$crate::__fmi3_array_getter!(fmi3GetNominalsOfContinuousStates, Func::GetNominalsOfContinuousStates, "nominals[]",
    MeArray::States, |i, out| i.get_nominals(out));

/// # Safety
/// `instance` must be NULL or live; `n` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(instance: fmi3Instance, n: *mut usize) -> fmi3Status {
    let f = Func::GetNumberOfEventIndicators;
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, f, |i| {
            write_out(i, f, n, "nEventIndicators", |i| i.number_of(f))
        })
    })
}

/// # Safety
/// `instance` must be NULL or live; `n` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(instance: fmi3Instance, n: *mut usize) -> fmi3Status {
    let f = Func::GetNumberOfContinuousStates;
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, f, |i| {
            write_out(i, f, n, "nContinuousStates", |i| i.number_of(f))
        })
    })
}

// ---- Co-Simulation --------------------------------------------------------------------------

/// # Safety
/// `instance` must be NULL or live.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: per the contract. Event mode is never entered, so the state check refuses it.
    st(unsafe {
        with3::<M>(instance, Func::EnterStepMode, |i| match i.check_state(Func::EnterStepMode) {
            Ok(()) => Status::Ok,
            Err(e) => i.fail(Func::EnterStepMode, e),
        })
    })
}

/// # Safety
/// `instance` must be NULL or live; arrays NULL or of the given lengths.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    let f = Func::GetRealOutputDerivatives;
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, f, |i| {
            if let Some(refused) = values_count(i, f, nValues, nValueReferences) {
                return refused;
            }
            output_derivative_arrays(i, f, (valueReferences, nValueReferences, "valueReferences[]"),
                (orders, "orders[]"), (values, nValues, "values[]"),
                |i, v, o, x| i.get_real_output_derivatives(v, o, x))
        })
    })
}

/// # Safety
/// `instance` must be NULL or live; the output pointers NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    let f = Func::DoStep;
    // SAFETY: per the contract.
    st(unsafe {
        with3::<M>(instance, f, |i| {
            for (p, what) in [
                (eventHandlingNeeded, "eventHandlingNeeded"),
                (terminateSimulation, "terminateSimulation"),
                (earlyReturn, "earlyReturn"),
            ] {
                if p.is_null() {
                    return null_arg(i, f, what, 1);
                }
            }
            if lastSuccessfulTime.is_null() {
                return null_arg(i, f, "lastSuccessfulTime", 1);
            }
            let (s, t) = i.do_step3(currentCommunicationPoint, communicationStepSize);
            *eventHandlingNeeded = false;
            *terminateSimulation = false;
            *earlyReturn = false;
            *lastSuccessfulTime = t;
            s
        })
    })
}

// ---- compile-time signature checks against fmi-sys ------------------------------------------

const _: fmi3GetVersionTYPE = Some(fmi3GetVersion);
const _: fmi3SetDebugLoggingTYPE = Some(fmi3SetDebugLogging);
const _: fmi3InstantiateModelExchangeTYPE = Some(fmi3InstantiateModelExchange);
const _: fmi3InstantiateCoSimulationTYPE = Some(fmi3InstantiateCoSimulation);
const _: fmi3InstantiateScheduledExecutionTYPE = Some(fmi3InstantiateScheduledExecution);
const _: fmi3FreeInstanceTYPE = Some(fmi3FreeInstance);
const _: fmi3EnterInitializationModeTYPE = Some(fmi3EnterInitializationMode);
const _: fmi3ExitInitializationModeTYPE = Some(fmi3ExitInitializationMode);
const _: fmi3EnterEventModeTYPE = Some(fmi3EnterEventMode);
const _: fmi3TerminateTYPE = Some(fmi3Terminate);
const _: fmi3ResetTYPE = Some(fmi3Reset);
const _: fmi3GetFloat32TYPE = Some(fmi3GetFloat32);
const _: fmi3GetFloat64TYPE = Some(fmi3GetFloat64);
const _: fmi3GetInt8TYPE = Some(fmi3GetInt8);
const _: fmi3GetUInt8TYPE = Some(fmi3GetUInt8);
const _: fmi3GetInt16TYPE = Some(fmi3GetInt16);
const _: fmi3GetUInt16TYPE = Some(fmi3GetUInt16);
const _: fmi3GetInt32TYPE = Some(fmi3GetInt32);
const _: fmi3GetUInt32TYPE = Some(fmi3GetUInt32);
const _: fmi3GetInt64TYPE = Some(fmi3GetInt64);
const _: fmi3GetUInt64TYPE = Some(fmi3GetUInt64);
const _: fmi3GetBooleanTYPE = Some(fmi3GetBoolean);
const _: fmi3GetStringTYPE = Some(fmi3GetString);
const _: fmi3GetBinaryTYPE = Some(fmi3GetBinary);
const _: fmi3GetClockTYPE = Some(fmi3GetClock);
const _: fmi3SetFloat32TYPE = Some(fmi3SetFloat32);
const _: fmi3SetFloat64TYPE = Some(fmi3SetFloat64);
const _: fmi3SetInt8TYPE = Some(fmi3SetInt8);
const _: fmi3SetUInt8TYPE = Some(fmi3SetUInt8);
const _: fmi3SetInt16TYPE = Some(fmi3SetInt16);
const _: fmi3SetUInt16TYPE = Some(fmi3SetUInt16);
const _: fmi3SetInt32TYPE = Some(fmi3SetInt32);
const _: fmi3SetUInt32TYPE = Some(fmi3SetUInt32);
const _: fmi3SetInt64TYPE = Some(fmi3SetInt64);
const _: fmi3SetUInt64TYPE = Some(fmi3SetUInt64);
const _: fmi3SetBooleanTYPE = Some(fmi3SetBoolean);
const _: fmi3SetStringTYPE = Some(fmi3SetString);
const _: fmi3SetBinaryTYPE = Some(fmi3SetBinary);
const _: fmi3SetClockTYPE = Some(fmi3SetClock);
const _: fmi3GetNumberOfVariableDependenciesTYPE = Some(fmi3GetNumberOfVariableDependencies);
const _: fmi3GetVariableDependenciesTYPE = Some(fmi3GetVariableDependencies);
const _: fmi3GetFMUStateTYPE = Some(fmi3GetFMUState);
const _: fmi3SetFMUStateTYPE = Some(fmi3SetFMUState);
const _: fmi3FreeFMUStateTYPE = Some(fmi3FreeFMUState);
const _: fmi3SerializedFMUStateSizeTYPE = Some(fmi3SerializedFMUStateSize);
const _: fmi3SerializeFMUStateTYPE = Some(fmi3SerializeFMUState);
const _: fmi3DeserializeFMUStateTYPE = Some(fmi3DeserializeFMUState);
const _: fmi3GetDirectionalDerivativeTYPE = Some(fmi3GetDirectionalDerivative);
const _: fmi3GetAdjointDerivativeTYPE = Some(fmi3GetAdjointDerivative);
const _: fmi3EnterConfigurationModeTYPE = Some(fmi3EnterConfigurationMode);
const _: fmi3ExitConfigurationModeTYPE = Some(fmi3ExitConfigurationMode);
const _: fmi3GetIntervalDecimalTYPE = Some(fmi3GetIntervalDecimal);
const _: fmi3GetIntervalFractionTYPE = Some(fmi3GetIntervalFraction);
const _: fmi3GetShiftDecimalTYPE = Some(fmi3GetShiftDecimal);
const _: fmi3GetShiftFractionTYPE = Some(fmi3GetShiftFraction);
const _: fmi3SetIntervalDecimalTYPE = Some(fmi3SetIntervalDecimal);
const _: fmi3SetIntervalFractionTYPE = Some(fmi3SetIntervalFraction);
const _: fmi3SetShiftDecimalTYPE = Some(fmi3SetShiftDecimal);
const _: fmi3SetShiftFractionTYPE = Some(fmi3SetShiftFraction);
const _: fmi3EvaluateDiscreteStatesTYPE = Some(fmi3EvaluateDiscreteStates);
const _: fmi3UpdateDiscreteStatesTYPE = Some(fmi3UpdateDiscreteStates);
const _: fmi3EnterContinuousTimeModeTYPE = Some(fmi3EnterContinuousTimeMode);
const _: fmi3CompletedIntegratorStepTYPE = Some(fmi3CompletedIntegratorStep);
const _: fmi3SetTimeTYPE = Some(fmi3SetTime);
const _: fmi3SetContinuousStatesTYPE = Some(fmi3SetContinuousStates);
const _: fmi3GetContinuousStateDerivativesTYPE = Some(fmi3GetContinuousStateDerivatives);
const _: fmi3GetEventIndicatorsTYPE = Some(fmi3GetEventIndicators);
const _: fmi3GetContinuousStatesTYPE = Some(fmi3GetContinuousStates);
const _: fmi3GetNominalsOfContinuousStatesTYPE = Some(fmi3GetNominalsOfContinuousStates);
const _: fmi3GetNumberOfEventIndicatorsTYPE = Some(fmi3GetNumberOfEventIndicators);
const _: fmi3GetNumberOfContinuousStatesTYPE = Some(fmi3GetNumberOfContinuousStates);
const _: fmi3EnterStepModeTYPE = Some(fmi3EnterStepMode);
const _: fmi3GetOutputDerivativesTYPE = Some(fmi3GetOutputDerivatives);
const _: fmi3DoStepTYPE = Some(fmi3DoStep);
const _: fmi3ActivateModelPartitionTYPE = Some(fmi3ActivateModelPartition);

        }
    };
}
