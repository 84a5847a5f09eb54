//! The C-ABI core: what the FMI 2.0 and FMI 3.0 entry points share, written once.
//!
//! [`export_fmi2!`](crate::export_fmi2) (`fmi2/ffi.rs`) and [`export_fmi3!`](crate::export_fmi3)
//! (`fmi3/ffi.rs`) keep only their own signatures, function names, argument names and status
//! mapping; both call this module for
//! - the panic guard ([`guard`]: the instance behind the handle, `catch_unwind`, a panic becomes
//!   a Fatal status with its message logged),
//! - argument checks ([`null_arg`], [`arg_error`]) and array conversions ([`slice`],
//!   [`slice_mut`], and the argument groups [`vrs_values`], [`vrs_values_mut`], [`array_in`],
//!   [`array_out`], [`derivative_arrays`], [`output_derivative_arrays`], [`write_out`],
//!   [`completed_integrator_step`]),
//! - instance and FMU-state handles ([`free_instance`], [`to_handle`], [`from_handle`],
//!   [`HandleArg`] and the FMU-state entries),
//! - instantiation's guard and refusals ([`instantiate_guarded`], [`refuse_instance`]),
//! - text conversion ([`text`], [`c_text`], [`panic_text`]) and the logger callback's
//!   environment ([`CLog`]).
//!
//! The handles of both standards are `void*` and their statuses `unsigned int` with the same
//! values, so one function serves both. Everything the hot paths use is `#[inline(always)]`.
//! With the two FFI modules, the only code with `unsafe`.

use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::fmi2::instance::{Failure, Instance, Logger};
use crate::fmi2::machine::{Func, Status};
use crate::model::Model;

// ---- text -----------------------------------------------------------------------------------

/// A message as a C string (an inner NUL written as `\0`).
pub fn c_text(s: &str) -> CString {
    CString::new(s.replace('\0', "\\0")).unwrap_or_default()
}

/// The message of a caught panic.
pub fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// A C string argument: `None` for NULL.
///
/// # Safety
/// `s` must be NULL or a NUL-terminated string.
pub unsafe fn text(s: *const c_char) -> Option<String> {
    if s.is_null() {
        None
    } else {
        // SAFETY: see the function's contract.
        Some(unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned())
    }
}

// ---- the logger callback --------------------------------------------------------------------

/// The importer's logger callback `F` (each standard's own signature) and its environment
/// pointer; each standard implements [`Logger`] for its `CLog`.
pub struct CLog<F> {
    pub logger: F,
    pub env: *mut c_void,
}

// SAFETY: the environment pointer is only handed back to the importer's own callback; the FMI
// standard lets an instance be used from any thread as long as calls are not concurrent.
unsafe impl<F: Send> Send for CLog<F> {}

// ---- the panic guard ------------------------------------------------------------------------

/// Runs `body` on the instance behind `c`, catching panics: a panic is logged as
/// "internal error (panic): …" and answered Fatal. A NULL `c` is answered by `on_null` (each
/// standard names it in its own words).
///
/// # Safety
/// `c` must be NULL or an instance this layer created for `M` and not yet freed, and no other
/// call on the same instance may run concurrently (the FMI standards' rule).
#[inline(always)]
pub unsafe fn guard<M: Model>(
    c: *mut c_void,
    func: Func,
    on_null: impl FnOnce(Func) -> u32,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> u32 {
    if c.is_null() {
        return on_null(func);
    }
    // SAFETY: see the function's contract.
    let inst = unsafe { &mut *(c as *mut Instance<M>) };
    match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
        Ok(s) => s as u32,
        Err(p) => {
            let message = format!("internal error (panic): {}", panic_text(p.as_ref()));
            let _ = catch_unwind(AssertUnwindSafe(|| {
                inst.fail(
                    func,
                    Failure {
                        status: Status::Fatal,
                        message,
                    },
                )
            }));
            Status::Fatal as u32
        }
    }
}

// ---- instances ------------------------------------------------------------------------------

/// The guard of fmi2Instantiate and fmi3Instantiate*: a panic in `body` is printed as
/// "MODEL: FUNC: internal error (panic): …" and answered with NULL.
#[inline(always)]
pub fn instantiate_guarded<M: Model>(
    func: &str,
    body: impl FnOnce() -> *mut c_void,
) -> *mut c_void {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or_else(|p| {
        eprintln!(
            "{}: {func}: internal error (panic): {}",
            M::INFO.model_identifier,
            panic_text(p.as_ref())
        );
        std::ptr::null_mut()
    })
}

/// An instantiation refused: `msg` to the importer's logger (as an Error of the instance
/// `name`), or to stderr without one; the NULL instance to return.
pub fn refuse_instance<M: Model>(
    logger: &Option<Box<dyn Logger>>,
    name: Option<&str>,
    msg: &str,
) -> *mut c_void {
    match logger {
        Some(l) => l.log(name.unwrap_or(""), Status::Error, "logStatusError", msg),
        None => eprintln!("{}: {msg}", M::INFO.model_identifier),
    }
    std::ptr::null_mut()
}

/// The instantiation token's check (FMI 2.0 calls it the GUID): `None` when the importer's
/// `given` is the binary's `expected`, else the refusal naming the argument `arg` and `what` the
/// binary holds.
pub fn token_mismatch(
    func: &str,
    arg: &str,
    what: &str,
    given: Option<&str>,
    expected: &str,
) -> Option<String> {
    (given != Some(expected)).then(|| {
        format!(
            "{func}: {arg} {:?} does not match this binary's {what}{expected}: the modelDescription.xml and the binary are from different builds",
            given.unwrap_or("NULL")
        )
    })
}

/// A new instance as the handle the importer holds.
pub fn into_handle<M: Model>(inst: Box<Instance<M>>) -> *mut c_void {
    Box::into_raw(inst) as *mut c_void
}

/// fmi2FreeInstance and fmi3FreeInstance after their own handling of a NULL instance: frees it,
/// panics caught.
///
/// # Safety
/// `c` non-NULL, made by [`into_handle`] for `M`, not freed yet; not used afterwards.
pub unsafe fn free_instance<M: Model>(c: *mut c_void) {
    // SAFETY: per the contract (created by Box::into_raw in `into_handle`).
    let inst = unsafe { Box::from_raw(c as *mut Instance<M>) };
    let _ = catch_unwind(AssertUnwindSafe(move || {
        let mut inst = inst;
        inst.free();
        drop(inst);
    }));
}

/// fmi2SetDebugLogging and fmi3SetDebugLogging: the categories as text.
///
/// # Safety
/// `categories` NULL or `n` strings, each NULL or NUL-terminated.
pub unsafe fn set_debug_logging<M: Model>(
    i: &mut Instance<M>,
    func: Func,
    on: bool,
    categories: *const *const c_char,
    n: usize,
) -> Status {
    // SAFETY: per the contract.
    match unsafe { slice(categories, n) } {
        Some(cats) => {
            // SAFETY: per the contract.
            let names: Vec<Option<String>> = cats.iter().map(|&s| unsafe { text(s) }).collect();
            i.set_debug_logging(on, &names)
        }
        None => null_arg(i, func, "categories[]", n),
    }
}

// ---- argument checks and arrays -------------------------------------------------------------

/// A bad argument: the state check first (a call in a wrong state gets that message), then an
/// Error with `msg`.
pub fn arg_error<M: Model>(inst: &mut Instance<M>, func: Func, msg: String) -> Status {
    if let Err(f) = inst.check_state(func) {
        return inst.fail(func, f);
    }
    inst.fail(func, Failure::error(msg))
}

/// A NULL (or impossibly long) array or pointer argument `what` of length `n`.
/// (The state check first, as [`arg_error`].)
pub fn null_arg<M: Model>(inst: &mut Instance<M>, func: Func, what: &str, n: usize) -> Status {
    if let Err(f) = inst.check_state(func) {
        return inst.fail(func, f);
    }
    let why = if n > isize::MAX as usize / 8 {
        format!("argument {what} has an impossible length {n}")
    } else {
        format!("argument {what} is NULL (length {n})")
    };
    inst.fail(func, Failure::error(why))
}

/// A C array as a slice: `Some(&[])` for n = 0, `None` for NULL with n > 0 or an impossible n.
///
/// # Safety
/// When non-NULL, `p` must point to `n` valid elements.
#[inline(always)]
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if p.is_null() || n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return None;
    }
    // SAFETY: see the function's contract.
    Some(unsafe { std::slice::from_raw_parts(p, n) })
}

/// # Safety
/// As [`slice`], and the memory must be writable and not aliased.
#[inline(always)]
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    if p.is_null() || n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return None;
    }
    // SAFETY: see the function's contract.
    Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// An array argument: its pointer, its length and its name in the standard (for the message).
pub type Arg<'n, P> = (P, usize, &'n str);

/// The value references and values of a setter as slices, or the NULL message.
///
/// # Safety
/// Each pointer NULL or valid for its length.
#[inline(always)]
pub unsafe fn vrs_values<M: Model, T>(
    i: &mut Instance<M>,
    func: Func,
    (vr, nvr, vr_arg): Arg<*const u32>,
    (values, n, values_arg): Arg<*const T>,
    body: impl FnOnce(&mut Instance<M>, &[u32], &[T]) -> Status,
) -> Status {
    // SAFETY: per the contract.
    match unsafe { (slice(vr, nvr), slice(values, n)) } {
        (Some(v), Some(x)) => body(i, v, x),
        (None, _) => null_arg(i, func, vr_arg, nvr),
        (_, None) => null_arg(i, func, values_arg, n),
    }
}

/// The value references and the output values of a getter as slices, or the NULL message.
///
/// # Safety
/// Each pointer NULL or valid for its length; `values` writable.
#[inline(always)]
pub unsafe fn vrs_values_mut<M: Model, T>(
    i: &mut Instance<M>,
    func: Func,
    (vr, nvr, vr_arg): Arg<*const u32>,
    (values, n, values_arg): Arg<*mut T>,
    body: impl FnOnce(&mut Instance<M>, &[u32], &mut [T]) -> Status,
) -> Status {
    // SAFETY: per the contract.
    match unsafe { (slice(vr, nvr), slice_mut(values, n)) } {
        (Some(v), Some(o)) => body(i, v, o),
        (None, _) => null_arg(i, func, vr_arg, nvr),
        (_, None) => null_arg(i, func, values_arg, n),
    }
}

/// One input array as a slice, or the NULL message.
///
/// # Safety
/// `x` NULL or valid for its length.
#[inline(always)]
pub unsafe fn array_in<M: Model, T>(
    i: &mut Instance<M>,
    func: Func,
    (x, n, arg): Arg<*const T>,
    body: impl FnOnce(&mut Instance<M>, &[T]) -> Status,
) -> Status {
    // SAFETY: per the contract.
    match unsafe { slice(x, n) } {
        Some(x) => body(i, x),
        None => null_arg(i, func, arg, n),
    }
}

/// One output array as a slice, or the NULL message.
///
/// # Safety
/// `x` NULL or writable for its length.
#[inline(always)]
pub unsafe fn array_out<M: Model, T>(
    i: &mut Instance<M>,
    func: Func,
    (x, n, arg): Arg<*mut T>,
    body: impl FnOnce(&mut Instance<M>, &mut [T]) -> Status,
) -> Status {
    // SAFETY: per the contract.
    match unsafe { slice_mut(x, n) } {
        Some(out) => body(i, out),
        None => null_arg(i, func, arg, n),
    }
}

/// The four arrays of the directional (and adjoint) derivative: unknowns, knowns, seed and the
/// result, or the NULL message of the first one missing.
///
/// # Safety
/// Each pointer NULL or valid for its length; `out` writable.
#[inline(always)]
pub unsafe fn derivative_arrays<M: Model>(
    i: &mut Instance<M>,
    func: Func,
    (u, nu, u_arg): Arg<*const u32>,
    (k, nk, k_arg): Arg<*const u32>,
    (s, ns, s_arg): Arg<*const f64>,
    (out, nout, out_arg): Arg<*mut f64>,
    body: impl FnOnce(&mut Instance<M>, &[u32], &[u32], &[f64], &mut [f64]) -> Status,
) -> Status {
    // SAFETY: per the contract.
    match unsafe {
        (
            slice(u, nu),
            slice(k, nk),
            slice(s, ns),
            slice_mut(out, nout),
        )
    } {
        (Some(u), Some(k), Some(s), Some(out)) => body(i, u, k, s, out),
        (None, ..) => null_arg(i, func, u_arg, nu),
        (_, None, ..) => null_arg(i, func, k_arg, nk),
        (_, _, None, _) => null_arg(i, func, s_arg, ns),
        _ => null_arg(i, func, out_arg, nout),
    }
}

/// The arrays of fmi2GetRealOutputDerivatives and fmi3GetOutputDerivatives: value references,
/// orders (as many) and values, or the NULL message of the first one missing.
///
/// # Safety
/// Each pointer NULL or valid for its length; `values` writable.
#[inline(always)]
pub unsafe fn output_derivative_arrays<M: Model>(
    i: &mut Instance<M>,
    func: Func,
    (vr, nvr, vr_arg): Arg<*const u32>,
    (order, order_arg): (*const i32, &str),
    (values, n, values_arg): Arg<*mut f64>,
    body: impl FnOnce(&mut Instance<M>, &[u32], &[i32], &mut [f64]) -> Status,
) -> Status {
    // SAFETY: per the contract.
    match unsafe { (slice(vr, nvr), slice(order, nvr), slice_mut(values, n)) } {
        (Some(v), Some(o), Some(x)) => body(i, v, o, x),
        (None, ..) => null_arg(i, func, vr_arg, nvr),
        (_, None, _) => null_arg(i, func, order_arg, nvr),
        _ => null_arg(i, func, values_arg, n),
    }
}

/// An output pointer `what`: the NULL message, or `get`'s value written through it.
///
/// # Safety
/// `p` NULL or writable.
pub unsafe fn write_out<M: Model, T>(
    i: &mut Instance<M>,
    func: Func,
    p: *mut T,
    what: &str,
    get: impl FnOnce(&mut Instance<M>) -> Result<T, Status>,
) -> Status {
    if p.is_null() {
        return null_arg(i, func, what, 1);
    }
    match get(i) {
        Ok(x) => {
            // SAFETY: non-NULL and writable per the contract.
            unsafe { *p = x };
            Status::Ok
        }
        Err(s) => s,
    }
}

/// fmi2CompletedIntegratorStep and fmi3CompletedIntegratorStep: the two flags, as the
/// standard's Boolean `B`.
///
/// # Safety
/// Each pointer NULL or writable.
pub unsafe fn completed_integrator_step<M: Model, B: From<bool>>(
    i: &mut Instance<M>,
    func: Func,
    enter_event_mode: *mut B,
    terminate_simulation: *mut B,
) -> Status {
    if enter_event_mode.is_null() {
        return null_arg(i, func, "enterEventMode", 1);
    }
    if terminate_simulation.is_null() {
        return null_arg(i, func, "terminateSimulation", 1);
    }
    match i.completed_integrator_step() {
        Ok((e, t)) => {
            // SAFETY: non-NULL and writable per the contract.
            unsafe {
                *enter_event_mode = B::from(e);
                *terminate_simulation = B::from(t);
            }
            Status::Ok
        }
        Err(s) => s,
    }
}

// ---- FMU-state handles ----------------------------------------------------------------------

// FMU-state handles: the address of a heap cell of the instance that holds that same address
// (see `Instance::get_fmu_state`). The FFI never dereferences a handle; the instance only
// compares it with its live cells.

pub fn to_handle(h: usize) -> *mut c_void {
    h as *mut c_void
}

pub fn from_handle(p: *mut c_void) -> usize {
    p as usize
}

/// The FMU-state argument of the functions that read and write the importer's handle variable:
/// fmi2GetFMUstate, fmi2FreeFMUstate, fmi2DeSerializeFMUstate and their FMI 3.0 namesakes
/// (fmi3GetFMUState, fmi3FreeFMUState, fmi3DeserializeFMUState; the handle types of both
/// standards are `void*`). The standards pass a pointer to the importer's variable; some
/// importers (the Reference FMUs' fmusim) pass the handle itself, which is the address of the
/// instance's cell holding that same handle. That misuse is recognised before anything is
/// dereferenced, and nothing is then read or written through it (the cell already holds the
/// handle, and a freed cell is never written), so both standards survive it alike.
#[derive(Clone, Copy)]
pub enum HandleArg {
    /// A NULL pointer.
    Null,
    /// The handle itself instead of a pointer to it: a live state of the instance.
    ByValue(usize),
    /// A pointer to the importer's variable (the standard's use).
    Var(*mut *mut c_void),
}

impl HandleArg {
    /// Classifies `p` (only compares it with the live states of `inst`, never dereferences it).
    pub fn of<M: Model>(inst: &Instance<M>, p: *mut *mut c_void) -> HandleArg {
        if p.is_null() {
            HandleArg::Null
        } else if inst.is_live_state(p as usize) {
            HandleArg::ByValue(p as usize)
        } else {
            HandleArg::Var(p)
        }
    }

    /// The handle the importer gives: `None` for a NULL pointer or a variable holding NULL.
    ///
    /// # Safety
    /// For [`HandleArg::Var`], the pointer must be valid for reading.
    pub unsafe fn handle(self) -> Option<usize> {
        match self {
            HandleArg::Null => None,
            HandleArg::ByValue(h) => Some(h),
            // SAFETY: per the contract.
            HandleArg::Var(p) => {
                let h = unsafe { *p };
                (!h.is_null()).then(|| from_handle(h))
            }
        }
    }

    /// Gives `h` to the importer: stored in its variable. Given by value, the handle is `h`
    /// itself (an existing state keeps its handle), which its cell already holds.
    ///
    /// # Safety
    /// For [`HandleArg::Var`], the pointer must be valid for writing.
    pub unsafe fn put(self, h: usize) {
        if let HandleArg::Var(p) = self {
            // SAFETY: per the contract.
            unsafe { *p = to_handle(h) }
        }
    }
}

/// fmi2GetFMUstate and fmi3GetFMUState: a new state (the variable holds NULL) or an update of
/// the existing one; `arg` is the argument's name in the standard (for the NULL message).
///
/// # Safety
/// `p` NULL, valid for reading and writing, or a live handle of `i` (see [`HandleArg`]).
pub unsafe fn get_fmu_state_into<M: Model>(
    i: &mut Instance<M>,
    func: Func,
    arg: &str,
    p: *mut *mut c_void,
) -> Status {
    let at = HandleArg::of(i, p);
    if let HandleArg::Null = at {
        return null_arg(i, func, arg, 1);
    }
    // SAFETY: per the contract.
    match i.get_fmu_state(unsafe { at.handle() }) {
        Ok(h) => {
            // SAFETY: per the contract.
            unsafe { at.put(h) };
            Status::Ok
        }
        Err(s) => s,
    }
}

/// fmi2DeSerializeFMUstate and fmi3DeserializeFMUState: `size` bytes into a new state or the
/// existing one; `arg` as in [`get_fmu_state_into`].
///
/// # Safety
/// `bytes` NULL or `size` readable bytes; `p` as in [`get_fmu_state_into`].
pub unsafe fn deserialize_fmu_state_into<M: Model>(
    i: &mut Instance<M>,
    func: Func,
    arg: &str,
    bytes: *const u8,
    size: usize,
    p: *mut *mut c_void,
) -> Status {
    let at = HandleArg::of(i, p);
    if let HandleArg::Null = at {
        return null_arg(i, func, arg, 1);
    }
    // SAFETY: per the contract.
    let Some(bytes) = (unsafe { slice(bytes, size) }) else {
        return null_arg(i, func, "serializedState[]", size);
    };
    // SAFETY: per the contract.
    match i.deserialize(bytes, unsafe { at.handle() }) {
        Ok(h) => {
            // SAFETY: per the contract.
            unsafe { at.put(h) };
            Status::Ok
        }
        Err(s) => s,
    }
}

/// fmi2FreeFMUstate and fmi3FreeFMUState after their own handling of a NULL argument: frees the
/// state `h` that `at` gives, then, on success, sets the importer's variable to NULL. A handle
/// given by value is not written through: its cell is gone (before this was shared, FMI 3.0
/// wrote NULL into the cell it had just freed).
///
/// # Safety
/// `at` from [`HandleArg::of`] with a pointer valid as in [`get_fmu_state_into`].
pub unsafe fn free_fmu_state_at<M: Model>(i: &mut Instance<M>, at: HandleArg, h: usize) -> Status {
    let s = i.free_fmu_state(h);
    if s == Status::Ok {
        if let HandleArg::Var(p) = at {
            // SAFETY: per the contract; `p` is the importer's variable, not the freed cell.
            unsafe { *p = std::ptr::null_mut() }
        }
    }
    s
}

/// fmi2SerializedFMUstateSize and fmi3SerializedFMUStateSize.
///
/// # Safety
/// `size` NULL or writable.
pub unsafe fn serialized_size_into<M: Model>(
    i: &mut Instance<M>,
    func: Func,
    state: *mut c_void,
    size: *mut usize,
) -> Status {
    // SAFETY: per the contract.
    unsafe {
        write_out(i, func, size, "size", |i| {
            i.serialized_size(from_handle(state))
        })
    }
}

/// fmi2SerializeFMUstate and fmi3SerializeFMUState: the state's bytes into `size` bytes.
///
/// # Safety
/// `bytes` NULL or `size` writable bytes.
pub unsafe fn serialize_fmu_state_into<M: Model>(
    i: &mut Instance<M>,
    func: Func,
    state: *mut c_void,
    bytes: *mut u8,
    size: usize,
) -> Status {
    // SAFETY: per the contract.
    unsafe {
        array_out(i, func, (bytes, size, "serializedState[]"), |i, out| {
            i.serialize(from_handle(state), out)
        })
    }
}
