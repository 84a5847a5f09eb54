//! The FMI 2.0 C ABI: thin `extern "C"` entry points over [`Instance`], for any model.
//!
//! [`export_fmi2!`](crate::export_fmi2) writes the 44 functions of `fmi2Functions.h` (25
//! common, 9 Co-Simulation, 10 Model Exchange) for one model type; each checks its pointers,
//! turns C arrays into slices, and runs the instance method inside `catch_unwind`, so that a
//! panic becomes fmi2Fatal with the panic message logged instead of unwinding into the importer.
//! What FMI 2.0 shares with FMI 3.0 (the panic guard, argument checks, arrays, handles, text)
//! is the C-ABI core [`crate::ffi_core`]; this module holds FMI 2.0's signatures, names, its
//! logger callback and the hot paths. Signatures are checked against fmi-sys's function-pointer
//! typedefs at compile time.

#![allow(non_snake_case, non_upper_case_globals)]

use fmi_sys::fmi2::*;

use super::instance::{Instance, Logger};
use super::machine::{Func, Status};
use crate::ffi_core::{c_text, guard, null_arg, slice, slice_mut, CLog};
use crate::model::{Model, MAX_INPUTS};

/// Everything the exported functions use (glob-imported by the module [`export_fmi2!`] writes).
pub mod prelude {
    pub use super::super::instance::{guid as crate_guid, EventInfo, Failure, Instance, Logger};
    pub use super::super::machine::{Func, Kind, Status};
    pub use super::super::uri;
    pub use super::{
        do_step_guarded, get_real_guarded, me_array_guarded, no_instance, set_real_guarded,
        set_some_reals_guarded, set_time_guarded, with_instance, CLogger, HOT_MAX_VALUES,
    };
    pub use crate::ffi_core::*;
    pub use fmi_sys::fmi2::*;
    pub use std::ffi::c_char;
}

/// The importer's FMI 2.0 logger callback (printf-like) and its environment pointer.
pub type CLogger = CLog<
    unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
>;

impl Logger for CLogger {
    fn log(&self, instance_name: &str, status: Status, category: &str, message: &str) {
        let (n, c, m) = (c_text(instance_name), c_text(category), c_text(message));
        // SAFETY: a logger supplied by the importer; the message goes through "%s", never as
        // the format itself, so a '%' in it is printed as is.
        unsafe {
            (self.logger)(
                self.env,
                n.as_ptr(),
                status as fmi2Status,
                c.as_ptr(),
                c"%s".as_ptr(),
                m.as_ptr(),
            )
        }
    }
}

/// A call with a NULL component, in FMI 2.0's words.
pub fn no_instance(func: Func) -> fmi2Status {
    eprintln!("FMU: {} called with a NULL component", func.name());
    Status::Error as fmi2Status
}

/// The panic guard ([`guard`]) with FMI 2.0's answer to a NULL component.
///
/// # Safety
/// `c` must be NULL or a component returned by `fmi2Instantiate` and not yet freed, and no other
/// call on the same component may run concurrently (the FMI standard's rule).
#[inline(always)]
pub unsafe fn with_instance<M: Model>(
    c: fmi2Component,
    func: Func,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe { guard::<M>(c, func, no_instance, body) }
}

/// Most values an exported hot path takes in one call (more go through the guarded path).
pub const HOT_MAX_VALUES: usize = 8;

/// The hot paths of fmi2GetReal, fmi2SetReal and fmi2DoStep run outside `catch_unwind`: each
/// instance method they call (`Instance::try_*_hot`) is allocation-free and panic-free (float
/// arithmetic, compares, `get`/`zip`, no indexing, no unwrap; see the no-panic check in
/// `scripts/test.sh`), and answers `false` with nothing changed for anything it does not
/// handle. Everything else, with its messages, runs in these guarded entries. They match their
/// arrays themselves instead of through the core's argument groups (`vrs_values`, `array_out`):
/// the same checks and messages, and it keeps their machine code as it was before the core.
///
/// # Safety
/// As the exported functions (`fmi2GetReal`).
#[inline(never)]
pub unsafe extern "C" fn get_real_guarded<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    let f = Func::GetReal;
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, f, |i| match (slice(vr, nvr), slice_mut(value, nvr)) {
            (Some(v), Some(o)) => i.get_real(v, o),
            (None, _) => null_arg(i, f, "vr[]", nvr),
            (_, None) => null_arg(i, f, "value[]", nvr),
        })
    }
}

/// # Safety
/// As the exported functions (`fmi2SetReal`).
#[inline(never)]
pub unsafe extern "C" fn set_real_guarded<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    let f = Func::SetReal;
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, f, |i| match (slice(vr, nvr), slice(value, nvr)) {
            (Some(v), Some(x)) => i.set_real(v, x),
            (None, _) => null_arg(i, f, "vr[]", nvr),
            (_, None) => null_arg(i, f, "value[]", nvr),
        })
    }
}

/// fmi2SetReal after its hot path declined: the hot path of a call that names some of the
/// inputs or names them in another order ([`Instance::try_set_some_inputs_hot`]), then the
/// guarded general path. Out of line, so that `fmi2SetReal` ends in a jump here and keeps none
/// of its arguments across the model's work.
///
/// # Safety
/// As the exported functions (`fmi2SetReal`).
#[inline(never)]
pub unsafe extern "C" fn set_some_reals_guarded<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    if !c.is_null() && !vr.is_null() && !value.is_null() && nvr <= MAX_INPUTS {
        // SAFETY: non-NULL, `nvr` elements, no concurrent call on `c` (the caller's contract).
        let (i, v, x) = unsafe {
            (
                &mut *(c as *mut Instance<M>),
                std::slice::from_raw_parts(vr, nvr),
                std::slice::from_raw_parts(value, nvr),
            )
        };
        if i.try_set_some_inputs_hot(v, x) {
            return fmi2Status_fmi2OK;
        }
    }
    // SAFETY: per the contract.
    unsafe { set_real_guarded::<M>(c, vr, nvr, value) }
}

/// # Safety
/// As the exported functions (`fmi2DoStep`).
#[inline(never)]
pub unsafe extern "C" fn do_step_guarded<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe { with_instance::<M>(c, Func::DoStep, |i| i.do_step(t, h)) }
}

/// # Safety
/// As the exported functions (`fmi2SetTime`).
#[inline(never)]
pub unsafe extern "C" fn set_time_guarded<M: Model>(c: fmi2Component, t: fmi2Real) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe { with_instance::<M>(c, Func::SetTime, |i| i.set_time(t)) }
}

/// The guarded entry of the Model Exchange array getters (fmi2GetDerivatives,
/// fmi2GetEventIndicators, ...).
///
/// # Safety
/// As the exported functions; `x` NULL or `n` elements.
#[inline(never)]
pub unsafe fn me_array_guarded<M: Model>(
    c: fmi2Component,
    x: *mut fmi2Real,
    n: usize,
    func: Func,
    arg: &str,
    body: impl FnOnce(&mut Instance<M>, &mut [f64]) -> Status,
) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, func, |i| match slice_mut(x, n) {
            Some(out) => body(i, out),
            None => null_arg(i, func, arg, n),
        })
    }
}

#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_getter {
    ($name:ident, $func:expr, $ty:ty, |$i:ident, $vrs:ident, $out:ident| $body:expr) => {
        /// # Safety
        /// `c` must be NULL or a live component; `vr` and `value` NULL or `nvr` elements.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $ty,
        ) -> fmi2Status {
            // SAFETY: per the contract.
            unsafe {
                with_instance::<M>(c, $func, |i| {
                    vrs_values_mut(
                        i,
                        $func,
                        (vr, nvr, "vr[]"),
                        (value, nvr, "value[]"),
                        |$i, $vrs, $out| $body,
                    )
                })
            }
        }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_setter {
    ($name:ident, $func:expr, $ty:ty, |$i:ident, $vrs:ident, $vals:ident| $body:expr) => {
        /// # Safety
        /// `c` must be NULL or a live component; `vr` and `value` NULL or `nvr` elements.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $ty,
        ) -> fmi2Status {
            // SAFETY: per the contract.
            unsafe {
                with_instance::<M>(c, $func, |i| {
                    vrs_values(
                        i,
                        $func,
                        (vr, nvr, "vr[]"),
                        (value, nvr, "value[]"),
                        |$i, $vrs, $vals| $body,
                    )
                })
            }
        }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_me_array_getter {
    ($name:ident, $func:expr, $arg:literal, |$i:ident, $out:ident| $body:expr) => {
        /// # Safety
        /// `c` must be NULL or a live component; the array NULL or of the given length.
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: fmi2Component, x: *mut fmi2Real, n: usize) -> fmi2Status {
            // SAFETY: per the contract.
            unsafe {
                with_instance::<M>(c, $func, |i| {
                    array_out(i, $func, (x, n, $arg), |$i, $out| $body)
                })
            }
        }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_me_array_getter_hot {
    ($name:ident, $func:expr, $arg:literal, $hot:ident, |$i:ident, $out:ident| $body:expr) => {
        /// # Safety
        /// `c` must be NULL or a live component; the array NULL or of the given length.
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: fmi2Component, x: *mut fmi2Real, n: usize) -> fmi2Status {
            // The hot path (see `get_real_guarded`), then the guarded general path.
            if !c.is_null() && !x.is_null() && n <= HOT_MAX_VALUES {
                // SAFETY: non-NULL, `n` elements, no concurrent call on `c` (the contract).
                let (i, o) = unsafe {
                    (
                        &mut *(c as *mut Instance<M>),
                        std::slice::from_raw_parts_mut(x, n),
                    )
                };
                if i.$hot(o) {
                    return fmi2Status_fmi2OK;
                }
            }
            // SAFETY: per the contract.
            unsafe { me_array_guarded::<M>(c, x, n, $func, $arg, |$i, $out| $body) }
        }
    };
}

/// Writes the 44 exported `fmi2*` functions for the model type `$model` (a path to a type that
/// implements [`Model`](crate::model::Model), e.g. `crate::model::MyModel`), in a module
/// `$module`. One cdylib exports one model. The macro names this crate only by `$crate` paths:
/// the model crate needs `fmi-layer` as its only dependency.
#[macro_export]
macro_rules! export_fmi2 {
    ($module:ident, $model:ty) => {
        #[allow(unsafe_code, non_snake_case, non_upper_case_globals, clippy::missing_safety_doc)]
        pub mod $module {
            use $crate::fmi2::ffi::prelude::*;
            use $crate::model::Model;
            type M = $model;

// ---- functions that take no instance ------------------------------------------------------

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// Pointer arguments must be NULL or valid as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    instantiate_guarded::<M>("fmi2Instantiate", || {
        if functions.is_null() {
            eprintln!("{}: fmi2Instantiate called with NULL callback functions", <M as Model>::INFO.model_identifier);
            return std::ptr::null_mut();
        }
        // SAFETY: non-NULL, and valid per the caller's contract.
        let f = unsafe { &*functions };
        let logger: Option<Box<dyn Logger>> = f.logger.map(|l| {
            Box::new(CLogger {
                logger: l,
                env: f.componentEnvironment,
            }) as Box<dyn Logger>
        });
        // SAFETY: strings per the caller's contract.
        let (name, guid, res) =
            unsafe { (text(instanceName), text(fmuGUID), text(fmuResourceLocation)) };
        let refuse = |logger: &Option<Box<dyn Logger>>, msg: &str| {
            refuse_instance::<M>(logger, name.as_deref(), msg)
        };
        let Some(name) = name.clone() else {
            return refuse(&logger, "fmi2Instantiate: instanceName is NULL");
        };
        let kind = match fmuType {
            x if x == fmi2Type_fmi2ModelExchange => Kind::ModelExchange,
            x if x == fmi2Type_fmi2CoSimulation => Kind::CoSimulation,
            _ => {
                return refuse(
                    &logger,
                    &format!(
                        "fmi2Instantiate: fmuType = {fmuType} is not supported; allowed fmi2ModelExchange = 0 and fmi2CoSimulation = 1"
                    ),
                )
            }
        };
        let expected = crate_guid::<M>();
        let f = "fmi2Instantiate";
        if let Some(msg) = token_mismatch(f, "fmuGUID", "GUID ", guid.as_deref(), &expected) {
            return refuse(&logger, &msg);
        }
        let resources = res.as_deref().and_then(uri::file_uri_to_path);
        let inst = Box::new(Instance::<M>::with_guid(&name, kind, logger, loggingOn != 0, resources, expected));
        into_handle(inst)
    })
}

/// # Safety
/// `c` must be NULL or a live component; it must not be used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        no_instance(Func::FreeInstance);
        return;
    }
    // SAFETY: made by fmi2Instantiate and not freed yet (caller's contract).
    unsafe { free_instance::<M>(c) }
}

// ---- lifecycle ------------------------------------------------------------------------------

/// # Safety
/// `c` must be NULL or a live component; `categories` NULL or `nCategories` strings.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, Func::SetDebugLogging, |i| {
            set_debug_logging(i, Func::SetDebugLogging, loggingOn != 0, categories, nCategories)
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, Func::SetupExperiment, |i| {
            i.setup_experiment(
                (toleranceDefined != 0).then_some(tolerance),
                startTime,
                (stopTimeDefined != 0).then_some(stopTime),
            )
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, Func::EnterInitializationMode, |i| {
            i.enter_initialization_mode()
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, Func::ExitInitializationMode, |i| {
            i.exit_initialization_mode()
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe { with_instance::<M>(c, Func::Terminate, |i| i.terminate()) }
}

/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe { with_instance::<M>(c, Func::Reset, |i| i.reset()) }
}

// ---- getters and setters --------------------------------------------------------------------


/// # Safety
/// `c` must be NULL or a live component; `vr` and `value` NULL or `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // The hot path (see `get_real_guarded`), then the guarded general path.
    if !c.is_null() && !vr.is_null() && !value.is_null() && nvr <= HOT_MAX_VALUES {
        // SAFETY: non-NULL, `nvr` elements, no concurrent call on `c` (the caller's contract).
        let (i, v, o) = unsafe {
            (
                &mut *(c as *mut Instance<M>),
                std::slice::from_raw_parts(vr, nvr),
                std::slice::from_raw_parts_mut(value, nvr),
            )
        };
        if i.try_get_real_hot(v, o) {
            return fmi2Status_fmi2OK;
        }
    }
    // SAFETY: per the contract.
    unsafe { get_real_guarded::<M>(c, vr, nvr, value) }
}
$crate::__fmi2_getter!(
    fmi2GetInteger,
    Func::GetInteger,
    fmi2Integer,
    |i, vrs, out| i.get_integer(vrs, out)
);
$crate::__fmi2_getter!(
    fmi2GetBoolean,
    Func::GetBoolean,
    fmi2Boolean,
    |i, vrs, out| {
        let mut b = vec![false; vrs.len()];
        let s = i.get_boolean(vrs, &mut b);
        if s == Status::Ok {
            for (o, x) in out.iter_mut().zip(b) {
                *o = fmi2Boolean::from(x);
            }
        }
        s
    }
);
$crate::__fmi2_getter!(
    fmi2GetString,
    Func::GetString,
    fmi2String,
    |i, vrs, _out| i.get_string(vrs)
);


/// # Safety
/// `c` must be NULL or a live component; `vr` and `value` NULL or `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // The hot path (see `get_real_guarded`): every input in the table's order. Otherwise a jump
    // to the hot path of some inputs, then the guarded general path (`set_some_reals_guarded`).
    let every = <M as $crate::model::Model>::INPUTS.len();
    if !c.is_null() && !vr.is_null() && !value.is_null() && nvr == every {
        // SAFETY: non-NULL, `nvr` elements, no concurrent call on `c` (the caller's contract).
        let (i, v, x) = unsafe {
            (
                &mut *(c as *mut Instance<M>),
                std::slice::from_raw_parts(vr, nvr),
                std::slice::from_raw_parts(value, nvr),
            )
        };
        if i.try_set_real_hot(v, x) {
            return fmi2Status_fmi2OK;
        }
    }
    // SAFETY: per the contract.
    unsafe { set_some_reals_guarded::<M>(c, vr, nvr, value) }
}
$crate::__fmi2_setter!(
    fmi2SetInteger,
    Func::SetInteger,
    fmi2Integer,
    |i, vrs, vals| i.set_integer(vrs, vals)
);
$crate::__fmi2_setter!(
    fmi2SetBoolean,
    Func::SetBoolean,
    fmi2Boolean,
    |i, vrs, vals| {
        let b: Vec<bool> = vals.iter().map(|&x| x != 0).collect();
        i.set_boolean(vrs, &b)
    }
);
$crate::__fmi2_setter!(
    fmi2SetString,
    Func::SetString,
    fmi2String,
    |i, vrs, _vals| i.set_string(vrs)
);

// ---- FMU state ------------------------------------------------------------------------------

/// # Safety
/// `c` must be NULL or a live component; `FMUstate` NULL or valid for reading and writing.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, Func::GetFMUstate, |i| {
            get_fmu_state_into(i, Func::GetFMUstate, "FMUstate", FMUstate)
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, Func::SetFMUstate, |i| {
            i.set_fmu_state(from_handle(FMUstate))
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component; `FMUstate` NULL or valid for reading and writing.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, Func::FreeFMUstate, |i| {
            // The handle itself instead of a pointer to it is accepted (see `HandleArg`).
            let at = HandleArg::of(i, FMUstate);
            match at.handle() {
                Some(h) => free_fmu_state_at(i, at, h),
                // Nothing to free (the standard ignores a NULL state).
                None => match i.check_state(Func::FreeFMUstate) {
                    Ok(()) => Status::Ok,
                    Err(f) => i.fail(Func::FreeFMUstate, f),
                },
            }
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component; `size` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, Func::SerializedFMUstateSize, |i| {
            serialized_size_into(i, Func::SerializedFMUstateSize, FMUstate, size)
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component; `serializedState` NULL or `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, Func::SerializeFMUstate, |i| {
            serialize_fmu_state_into(i, Func::SerializeFMUstate, FMUstate, serializedState as *mut u8, size)
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component; `serializedState` NULL or `size` readable bytes;
/// `FMUstate` NULL or valid for reading and writing.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, Func::DeSerializeFMUstate, |i| {
            deserialize_fmu_state_into(
                i,
                Func::DeSerializeFMUstate,
                "FMUstate",
                serializedState as *const u8,
                size,
                FMUstate,
            )
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component; arrays NULL or of the given lengths.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    let f = Func::GetDirectionalDerivative;
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, f, |i| {
            derivative_arrays(
                i,
                f,
                (vUnknown_ref, nUnknown, "vUnknown_ref[]"),
                (vKnown_ref, nKnown, "vKnown_ref[]"),
                (dvKnown, nKnown, "dvKnown[]"),
                (dvUnknown, nUnknown, "dvUnknown[]"),
                |i, u, k, dk, out| i.get_directional_derivative(u, k, dk, out),
            )
        })
    }
}

// ---- co-simulation ----------------------------------------------------------------------------

/// # Safety
/// `c` must be NULL or a live component; arrays NULL or `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let f = Func::SetRealInputDerivatives;
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, f, |i| {
            match (slice(vr, nvr), slice(order, nvr), slice(value, nvr)) {
                (Some(v), Some(o), Some(x)) => i.set_real_input_derivatives(v, o, x),
                (None, ..) => null_arg(i, f, "vr[]", nvr),
                (_, None, _) => null_arg(i, f, "order[]", nvr),
                _ => null_arg(i, f, "value[]", nvr),
            }
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component; arrays NULL or `nvr` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    let f = Func::GetRealOutputDerivatives;
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, f, |i| {
            output_derivative_arrays(i, f, (vr, nvr, "vr[]"), (order, "order[]"), (value, nvr, "value[]"),
                |i, v, o, x| i.get_real_output_derivatives(v, o, x))
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    let (t, h) = (currentCommunicationPoint, communicationStepSize);
    // The hot path (see `get_real_guarded`), then the guarded general path.
    if !c.is_null() {
        // SAFETY: a live component, no concurrent call on it (the caller's contract).
        let i = unsafe { &mut *(c as *mut Instance<M>) };
        if i.try_do_step_hot(t, h) {
            return fmi2Status_fmi2OK;
        }
    }
    // SAFETY: per the contract.
    unsafe { do_step_guarded::<M>(c, t, h) }
}

/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe { with_instance::<M>(c, Func::CancelStep, |i| i.cancel_step()) }
}

/// # Safety
/// `c` must be NULL or a live component; `value` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    let f = Func::GetStatus;
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, f, |i| {
            if value.is_null() {
                return null_arg(i, f, "value", 1);
            }
            match s {
                fmi2StatusKind_fmi2DoStepStatus => i.get_status_unavailable(f, "fmi2DoStepStatus"),
                other => i.bad_status_kind(f, i64::from(other)),
            }
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component; `value` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    let f = Func::GetRealStatus;
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, f, |i| {
            match s {
                fmi2StatusKind_fmi2LastSuccessfulTime => {
                    write_out(i, f, value, "value", |i| i.last_successful_time())
                }
                other => {
                    if value.is_null() {
                        return null_arg(i, f, "value", 1);
                    }
                    i.bad_status_kind(f, i64::from(other))
                }
            }
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component; `value` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    let f = Func::GetIntegerStatus;
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, f, |i| {
            if value.is_null() {
                return null_arg(i, f, "value", 1);
            }
            // FMI 2.0 defines no Integer status kind.
            i.get_status_unavailable(f, &format!("{s} (no Integer status is defined)"))
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component; `value` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    let f = Func::GetBooleanStatus;
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, f, |i| {
            match s {
                fmi2StatusKind_fmi2Terminated => write_out(i, f, value, "value", |i| {
                    i.terminated_status().map(fmi2Boolean::from)
                }),
                other => {
                    if value.is_null() {
                        return null_arg(i, f, "value", 1);
                    }
                    i.bad_status_kind(f, i64::from(other))
                }
            }
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component; `value` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    let f = Func::GetStringStatus;
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, f, |i| {
            if value.is_null() {
                return null_arg(i, f, "value", 1);
            }
            match s {
                fmi2StatusKind_fmi2PendingStatus => {
                    i.get_status_unavailable(f, "fmi2PendingStatus")
                }
                other => i.bad_status_kind(f, i64::from(other)),
            }
        })
    }
}


// ---- model exchange ---------------------------------------------------------------------------

/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe { with_instance::<M>(c, Func::EnterEventMode, |i| i.enter_event_mode()) }
}

/// # Safety
/// `c` must be NULL or a live component; `eventInfo` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: fmi2Component,
    eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    let f = Func::NewDiscreteStates;
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, f, |i| {
            if eventInfo.is_null() {
                return null_arg(i, f, "eventInfo", 1);
            }
            match i.new_discrete_states() {
                Ok(e) => {
                    let out = &mut *eventInfo;
                    out.newDiscreteStatesNeeded = fmi2Boolean::from(e.new_discrete_states_needed);
                    out.terminateSimulation = fmi2Boolean::from(e.terminate_simulation);
                    out.nominalsOfContinuousStatesChanged =
                        fmi2Boolean::from(e.nominals_of_continuous_states_changed);
                    out.valuesOfContinuousStatesChanged =
                        fmi2Boolean::from(e.values_of_continuous_states_changed);
                    out.nextEventTimeDefined = fmi2Boolean::from(e.next_event_time.is_some());
                    out.nextEventTime = e.next_event_time.unwrap_or(0.0);
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, Func::EnterContinuousTimeMode, |i| {
            i.enter_continuous_time_mode()
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component; the flags NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    let f = Func::CompletedIntegratorStep;
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, f, |i| {
            completed_integrator_step(i, f, enterEventMode, terminateSimulation)
        })
    }
}

/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    // The hot path (see `get_real_guarded`), then the guarded general path.
    if !c.is_null() {
        // SAFETY: a live component, no concurrent call on it (the caller's contract).
        let i = unsafe { &mut *(c as *mut Instance<M>) };
        if i.try_set_time_hot(time) {
            return fmi2Status_fmi2OK;
        }
    }
    // SAFETY: per the contract.
    unsafe { set_time_guarded::<M>(c, time) }
}

/// # Safety
/// `c` must be NULL or a live component; `x` NULL or `nx` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    let f = Func::SetContinuousStates;
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M>(c, f, |i| array_in(i, f, (x, nx, "x[]"), |i, x| i.set_continuous_states(x)))
    }
}


$crate::__fmi2_me_array_getter_hot!(
    fmi2GetDerivatives,
    Func::GetDerivatives,
    "derivatives[]",
    try_get_derivatives_hot,
    |i, out| i.get_derivatives(out)
);
$crate::__fmi2_me_array_getter_hot!(
    fmi2GetEventIndicators,
    Func::GetEventIndicators,
    "eventIndicators[]",
    try_get_event_indicators_hot,
    |i, out| i.get_event_indicators(out)
);
$crate::__fmi2_me_array_getter!(
    fmi2GetContinuousStates,
    Func::GetContinuousStates,
    "x[]",
    |i, out| i.get_continuous_states(out)
);
$crate::__fmi2_me_array_getter!(
    fmi2GetNominalsOfContinuousStates,
    Func::GetNominalsOfContinuousStates,
    "x_nominal[]",
    |i, out| i.get_nominals(out)
);

// ---- compile-time signature checks against fmi-sys ------------------------------------------

const _: fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
const _: fmi2GetVersionTYPE = Some(fmi2GetVersion);
const _: fmi2SetDebugLoggingTYPE = Some(fmi2SetDebugLogging);
const _: fmi2InstantiateTYPE = Some(fmi2Instantiate);
const _: fmi2FreeInstanceTYPE = Some(fmi2FreeInstance);
const _: fmi2SetupExperimentTYPE = Some(fmi2SetupExperiment);
const _: fmi2EnterInitializationModeTYPE = Some(fmi2EnterInitializationMode);
const _: fmi2ExitInitializationModeTYPE = Some(fmi2ExitInitializationMode);
const _: fmi2TerminateTYPE = Some(fmi2Terminate);
const _: fmi2ResetTYPE = Some(fmi2Reset);
const _: fmi2GetRealTYPE = Some(fmi2GetReal);
const _: fmi2GetIntegerTYPE = Some(fmi2GetInteger);
const _: fmi2GetBooleanTYPE = Some(fmi2GetBoolean);
const _: fmi2GetStringTYPE = Some(fmi2GetString);
const _: fmi2SetRealTYPE = Some(fmi2SetReal);
const _: fmi2SetIntegerTYPE = Some(fmi2SetInteger);
const _: fmi2SetBooleanTYPE = Some(fmi2SetBoolean);
const _: fmi2SetStringTYPE = Some(fmi2SetString);
const _: fmi2GetFMUstateTYPE = Some(fmi2GetFMUstate);
const _: fmi2SetFMUstateTYPE = Some(fmi2SetFMUstate);
const _: fmi2FreeFMUstateTYPE = Some(fmi2FreeFMUstate);
const _: fmi2SerializedFMUstateSizeTYPE = Some(fmi2SerializedFMUstateSize);
const _: fmi2SerializeFMUstateTYPE = Some(fmi2SerializeFMUstate);
const _: fmi2DeSerializeFMUstateTYPE = Some(fmi2DeSerializeFMUstate);
const _: fmi2GetDirectionalDerivativeTYPE = Some(fmi2GetDirectionalDerivative);
const _: fmi2SetRealInputDerivativesTYPE = Some(fmi2SetRealInputDerivatives);
const _: fmi2GetRealOutputDerivativesTYPE = Some(fmi2GetRealOutputDerivatives);
const _: fmi2DoStepTYPE = Some(fmi2DoStep);
const _: fmi2CancelStepTYPE = Some(fmi2CancelStep);
const _: fmi2GetStatusTYPE = Some(fmi2GetStatus);
const _: fmi2GetRealStatusTYPE = Some(fmi2GetRealStatus);
const _: fmi2GetIntegerStatusTYPE = Some(fmi2GetIntegerStatus);
const _: fmi2GetBooleanStatusTYPE = Some(fmi2GetBooleanStatus);
const _: fmi2GetStringStatusTYPE = Some(fmi2GetStringStatus);
const _: fmi2EnterEventModeTYPE = Some(fmi2EnterEventMode);
const _: fmi2NewDiscreteStatesTYPE = Some(fmi2NewDiscreteStates);
const _: fmi2EnterContinuousTimeModeTYPE = Some(fmi2EnterContinuousTimeMode);
const _: fmi2CompletedIntegratorStepTYPE = Some(fmi2CompletedIntegratorStep);
const _: fmi2SetTimeTYPE = Some(fmi2SetTime);
const _: fmi2SetContinuousStatesTYPE = Some(fmi2SetContinuousStates);
const _: fmi2GetDerivativesTYPE = Some(fmi2GetDerivatives);
const _: fmi2GetEventIndicatorsTYPE = Some(fmi2GetEventIndicators);
const _: fmi2GetContinuousStatesTYPE = Some(fmi2GetContinuousStates);
const _: fmi2GetNominalsOfContinuousStatesTYPE = Some(fmi2GetNominalsOfContinuousStates);

        }
    };
}
