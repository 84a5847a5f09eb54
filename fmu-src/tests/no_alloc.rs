//! No heap allocation on the step path: a Co-Simulation step (fmi2SetReal of the inputs,
//! fmi2DoStep, fmi2GetReal of f) and a Model Exchange integrator stage (fmi2SetTime, fmi2SetReal,
//! fmi2GetDerivatives, fmi2GetEventIndicators, fmi2GetReal), through the exported C functions,
//! across both valve regimes. A counting global allocator (the only `unsafe` here: the
//! allocator interface requires it) counts every allocation of this test process.

#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::CString;
use std::sync::atomic::{AtomicUsize, Ordering};

use fmi_layer::fmi_sys::fmi2::*;
use hydraulic_damper::ffi;

struct Counting;

static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Only allocations of the test's own thread count (the harness's threads allocate too).
    static COUNTING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn count() {
    if COUNTING.with(|c| c.get()) {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: forwards to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        // SAFETY: the caller's contract is passed on.
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: the caller's contract is passed on.
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        // SAFETY: the caller's contract is passed on.
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

unsafe extern "C" fn noop_logger(
    _env: fmi2ComponentEnvironment,
    _name: fmi2String,
    _status: fmi2Status,
    _category: fmi2String,
    _message: fmi2String,
) {
}

fn instantiate(kind: fmi2Type, cb: &fmi2CallbackFunctions) -> fmi2Component {
    let name = CString::new("no-alloc").unwrap();
    let guid = CString::new(hydraulic_damper::guid()).unwrap();
    let res = CString::new("").unwrap();
    // SAFETY: valid strings and callbacks that outlive the instance.
    let c =
        unsafe { ffi::fmi2Instantiate(name.as_ptr(), kind, guid.as_ptr(), res.as_ptr(), cb, 0, 0) };
    assert!(!c.is_null());
    // SAFETY: a live component.
    unsafe {
        assert_eq!(ffi::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(ffi::fmi2EnterInitializationMode(c), 0);
        assert_eq!(ffi::fmi2ExitInitializationMode(c), 0);
    }
    c
}

#[test]
fn the_step_path_does_not_allocate() {
    // The logger type is variadic in C; the fixed arguments are passed the same way.
    // SAFETY: see above; the callee never reads variadic arguments.
    let logger: fmi2CallbackLogger = Some(unsafe {
        std::mem::transmute::<
            unsafe extern "C" fn(
                fmi2ComponentEnvironment,
                fmi2String,
                fmi2Status,
                fmi2String,
                fmi2String,
            ),
            unsafe extern "C" fn(
                fmi2ComponentEnvironment,
                fmi2String,
                fmi2Status,
                fmi2String,
                fmi2String,
                ...
            ),
        >(noop_logger)
    });
    let cb = fmi2CallbackFunctions {
        logger,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let cs = instantiate(fmi2Type_fmi2CoSimulation, &cb);
    let me = instantiate(fmi2Type_fmi2ModelExchange, &cb);
    let mut info = fmi2EventInfo {
        newDiscreteStatesNeeded: 0,
        terminateSimulation: 0,
        nominalsOfContinuousStatesChanged: 0,
        valuesOfContinuousStatesChanged: 0,
        nextEventTimeDefined: 0,
        nextEventTime: 0.0,
    };
    // SAFETY: a live component and valid pointers.
    unsafe {
        assert_eq!(ffi::fmi2NewDiscreteStates(me, &mut info), 0);
        assert_eq!(ffi::fmi2EnterContinuousTimeMode(me), 0);
    }
    let vrs = [1u32, 2];
    let f_vr = [10u32];
    let h = 1e-4;
    COUNTING.with(|c| c.set(true));
    let before = ALLOCS.load(Ordering::SeqCst);
    let mut sum = 0.0;
    for i in 0..20_000 {
        // Velocities from -0.05 to 0.05 m/s: both valve regimes, valve changes every few steps.
        let x = f64::from(i % 200) / 100.0 - 1.0;
        let u = [0.02 * x, 0.05 * x];
        let (mut f, mut dx, mut z) = ([0.0], [0.0], [0.0; 4]);
        // SAFETY: live components, arrays of the lengths given.
        unsafe {
            assert_eq!(ffi::fmi2SetReal(cs, vrs.as_ptr(), 2, u.as_ptr()), 0);
            assert_eq!(ffi::fmi2DoStep(cs, f64::from(i) * h, h, 1), 0);
            assert_eq!(ffi::fmi2GetReal(cs, f_vr.as_ptr(), 1, f.as_mut_ptr()), 0);
            sum += f[0];
            assert_eq!(ffi::fmi2SetTime(me, f64::from(i) * h), 0);
            assert_eq!(ffi::fmi2SetReal(me, vrs.as_ptr(), 2, u.as_ptr()), 0);
            assert_eq!(ffi::fmi2GetDerivatives(me, dx.as_mut_ptr(), 1), 0);
            assert_eq!(ffi::fmi2GetEventIndicators(me, z.as_mut_ptr(), 4), 0);
            assert_eq!(ffi::fmi2GetReal(me, f_vr.as_ptr(), 1, f.as_mut_ptr()), 0);
            if i % 50 == 0 {
                // An event iteration now and then (valve updates).
                assert_eq!(ffi::fmi2EnterEventMode(me), 0);
                assert_eq!(ffi::fmi2NewDiscreteStates(me, &mut info), 0);
                assert_eq!(ffi::fmi2EnterContinuousTimeMode(me), 0);
            }
        }
        sum += f[0] + dx[0] + z[0];
    }
    let after = ALLOCS.load(Ordering::SeqCst);
    assert!(sum.is_finite());
    assert_eq!(after - before, 0, "allocations on the step path");
    // The counter works: a call that formats a message allocates.
    // SAFETY: live component; an unknown value reference is refused with a message.
    unsafe {
        let bad = [999u32];
        let mut f = [0.0];
        let before = ALLOCS.load(Ordering::SeqCst);
        assert_eq!(ffi::fmi2GetReal(cs, bad.as_ptr(), 1, f.as_mut_ptr()), 3);
        assert!(ALLOCS.load(Ordering::SeqCst) > before);
        ffi::fmi2FreeInstance(cs);
        ffi::fmi2FreeInstance(me);
    }
}
