//! FMU-state handles survive an importer that passes the handle by value where the standard
//! wants a pointer to it (seen in the Reference FMUs' importer fmusim: fmi2FreeFMUstate crashed
//! with small-integer handles, fmi3FreeFMUState wrote through the cell it had just freed), in
//! FMI 2.0 and FMI 3.0 alike, without weakening the handle validation.
//!
//! Every FMU-state function of both standards is called in its normal use and with the handle
//! confused with a pointer to it: get into an existing state, deserialize into an existing state
//! and free given the handle itself instead of a pointer to the importer's variable; set,
//! serialize and its size (which take the handle itself) given a pointer to the variable
//! instead. Each call's status is checked, and the serialized bytes of every other state before
//! and after it. Run the test binary under valgrind (`valgrind --error-exitcode=1`) to check
//! that no call reads or writes memory it must not.

#![allow(unsafe_code)]

use std::ffi::{c_void, CString};
use std::ptr::null_mut;

use fmi_layer::fmi_sys::fmi2::*;
use hydraulic_damper::{exports3 as f3, ffi as f2};

type C = *mut c_void;
type H = *mut c_void;

const OK: u32 = 0;
const ERROR: u32 = 3;

/// One standard's FMU-state functions and the few others the test needs, with one signature.
struct Std {
    name: &'static str,
    /// A new Co-Simulation instance, and what must outlive it (FMI 2.0: the callback struct).
    new: fn() -> (C, Keep),
    /// Makes the instance initialized (Co-Simulation: step mode) from Instantiated, starting at
    /// the given time: the statuses of entering and leaving initialization mode.
    initialize: unsafe fn(C, f64) -> (u32, u32),
    get: unsafe extern "C" fn(C, *mut H) -> u32,
    set: unsafe extern "C" fn(C, H) -> u32,
    free: unsafe extern "C" fn(C, *mut H) -> u32,
    size: unsafe extern "C" fn(C, H, *mut usize) -> u32,
    serialize: unsafe fn(C, H, *mut u8, usize) -> u32,
    deserialize: unsafe fn(C, *const u8, usize, *mut H) -> u32,
    reset: unsafe extern "C" fn(C) -> u32,
    free_instance: unsafe extern "C" fn(C),
}

/// The FMI 2.0 callback struct, kept until the instance is freed (the standard lets the FMU keep
/// the pointer).
type Keep = Option<Box<fmi2CallbackFunctions>>;

fn new2() -> (C, Keep) {
    let name = CString::new("handles").unwrap();
    let guid = CString::new(hydraulic_damper::guid()).unwrap();
    let res = CString::new("").unwrap();
    let cb = Box::new(fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    });
    // SAFETY: valid strings; callbacks that outlive the instance (the caller keeps them until
    // fmi2FreeInstance).
    let c = unsafe {
        f2::fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            res.as_ptr(),
            &*cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    (c, Some(cb))
}

fn new3() -> (C, Keep) {
    let name = CString::new("handles").unwrap();
    let token = CString::new(hydraulic_damper::instantiation_token()).unwrap();
    // SAFETY: valid strings; no callbacks.
    let c = unsafe {
        f3::fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            null_mut(),
            None,
            None,
        )
    };
    assert!(!c.is_null());
    (c, None)
}

const FMI2: Std = Std {
    name: "FMI 2.0",
    new: new2,
    initialize: |c, t0| unsafe {
        assert_eq!(f2::fmi2SetupExperiment(c, 0, 0.0, t0, 0, 0.0), OK);
        (
            f2::fmi2EnterInitializationMode(c),
            f2::fmi2ExitInitializationMode(c),
        )
    },
    get: f2::fmi2GetFMUstate,
    set: f2::fmi2SetFMUstate,
    free: f2::fmi2FreeFMUstate,
    size: f2::fmi2SerializedFMUstateSize,
    serialize: |c, h, b, n| unsafe { f2::fmi2SerializeFMUstate(c, h, b as *mut fmi2Byte, n) },
    deserialize: |c, b, n, h| unsafe { f2::fmi2DeSerializeFMUstate(c, b as *const fmi2Byte, n, h) },
    reset: f2::fmi2Reset,
    free_instance: f2::fmi2FreeInstance,
};

const FMI3: Std = Std {
    name: "FMI 3.0",
    new: new3,
    initialize: |c, t0| unsafe {
        (
            f3::fmi3EnterInitializationMode(c, false, 0.0, t0, false, 0.0),
            f3::fmi3ExitInitializationMode(c),
        )
    },
    get: f3::fmi3GetFMUState,
    set: f3::fmi3SetFMUState,
    free: f3::fmi3FreeFMUState,
    size: f3::fmi3SerializedFMUStateSize,
    serialize: |c, h, b, n| unsafe { f3::fmi3SerializeFMUState(c, h, b, n) },
    deserialize: |c, b, n, h| unsafe { f3::fmi3DeserializeFMUState(c, b, n, h) },
    reset: f3::fmi3Reset,
    free_instance: f3::fmi3FreeInstance,
};

/// The serialized bytes of the live state `h` (through the standard's own functions).
unsafe fn bytes(s: &Std, c: C, h: H) -> Vec<u8> {
    let mut n = 0usize;
    // SAFETY: a live instance, a writable size.
    unsafe {
        assert_eq!((s.size)(c, h, &mut n), OK, "{}: size of {h:?}", s.name);
        let mut out = vec![0u8; n];
        assert_eq!(
            (s.serialize)(c, h, out.as_mut_ptr(), n),
            OK,
            "{}: serialize {h:?}",
            s.name
        );
        out
    }
}

/// Three new states of `c` that differ (Instantiated; initialized at the start times 0.25 and
/// 0.5), their bytes, and the instance left in the Instantiated state.
unsafe fn three(s: &Std, c: C) -> ([H; 3], [Vec<u8>; 3]) {
    // SAFETY: a live instance; pointers to local variables.
    unsafe {
        let mut hs: [H; 3] = [null_mut(); 3];
        for (k, h) in hs.iter_mut().enumerate() {
            assert_eq!((s.reset)(c), OK);
            if k > 0 {
                let t0 = 0.25 * k as f64;
                assert_eq!((s.initialize)(c, t0), (OK, OK), "{}: initialize", s.name);
            }
            assert_eq!((s.get)(c, h), OK, "{}: get a new state", s.name);
        }
        assert_eq!((s.reset)(c), OK);
        for h in hs {
            assert!(!h.is_null());
            assert_eq!(h as usize % 16, 0, "handles are aligned like pointers");
        }
        let all = hs.map(|h| bytes(s, c, h));
        assert!(
            all[0] != all[1] && all[1] != all[2] && all[0] != all[2],
            "{}: the states differ",
            s.name
        );
        (hs, all)
    }
}

/// The states `keep` of `c` still have the bytes `want` (and are live: serializing them works).
unsafe fn untouched(s: &Std, c: C, keep: &[(H, &Vec<u8>)], what: &str) {
    for (h, want) in keep {
        // SAFETY: a live instance and state.
        let now = unsafe { bytes(s, c, *h) };
        assert_eq!(&now, *want, "{}: {what} changed the state {h:?}", s.name);
    }
}

/// Frees the states normally (through a pointer to a variable, which is then NULL).
unsafe fn free_all(s: &Std, c: C, hs: &[H]) {
    for &h in hs {
        let mut v = h;
        // SAFETY: a live instance; a pointer to a local variable.
        assert_eq!(unsafe { (s.free)(c, &mut v) }, OK, "{}: free {h:?}", s.name);
        assert!(
            v.is_null(),
            "{}: the normal free clears the variable",
            s.name
        );
    }
}

/// fmi2GetFMUstate / fmi3GetFMUState into an existing state: normal use, then the handle passed
/// by value (a pointer to the FMU's cell, which holds the handle).
fn get_into_existing(s: &Std) {
    let (c, _keep) = (s.new)();
    // SAFETY: a live instance; pointers to local variables or, for the misuse, the handle the FMU
    // gave out (the address of the FMU's cell holding that handle).
    unsafe {
        let ([a, b, d], [ba, _, bd]) = three(s, c);
        // Normal use: the instance is in the state of `a`; get it into `b`.
        let mut v = b;
        assert_eq!((s.get)(c, &mut v), OK, "{}: get into b", s.name);
        assert_eq!(v, b, "{}: an updated state keeps its handle", s.name);
        assert_eq!(bytes(s, c, b), ba, "{}: b now holds a's data", s.name);
        untouched(s, c, &[(a, &ba), (d, &bd)], "get into b");
        // By value: make the instance differ (the state of `d`), get it into `b` by value.
        assert_eq!((s.set)(c, d), OK);
        assert_eq!(
            (s.get)(c, b as *mut H),
            OK,
            "{}: get into b by value",
            s.name
        );
        assert_eq!(bytes(s, c, b), bd, "{}: b now holds d's data", s.name);
        untouched(s, c, &[(a, &ba), (d, &bd)], "get into b by value");
        assert_eq!((s.set)(c, b), OK, "{}: b is still live", s.name);
        // A state of another instance passed by value is refused (the cell is read, not freed).
        let (other, _keep_other) = (s.new)();
        let mut o: H = null_mut();
        assert_eq!((s.get)(other, &mut o), OK);
        let bo = bytes(s, other, o);
        assert_eq!(
            (s.get)(c, o as *mut H),
            ERROR,
            "{}: another instance's state",
            s.name
        );
        assert_eq!((s.reset)(c), OK);
        assert_eq!(
            bytes(s, other, o),
            bo,
            "{}: the other instance's state",
            s.name
        );
        untouched(s, c, &[(a, &ba), (b, &bd), (d, &bd)], "a refused get");
        free_all(s, other, &[o]);
        (s.free_instance)(other);
        free_all(s, c, &[a, b, d]);
        (s.free_instance)(c);
    }
}

/// fmi2DeSerializeFMUstate / fmi3DeserializeFMUState into an existing state.
fn deserialize_into_existing(s: &Std) {
    let (c, _keep) = (s.new)();
    // SAFETY: as in `get_into_existing`.
    unsafe {
        let ([a, b, d], [ba, bb, bd]) = three(s, c);
        // Normal use: a's bytes into b.
        let mut v = b;
        assert_eq!((s.deserialize)(c, ba.as_ptr(), ba.len(), &mut v), OK);
        assert_eq!(v, b, "{}: a deserialized state keeps its handle", s.name);
        assert_eq!(bytes(s, c, b), ba);
        untouched(s, c, &[(a, &ba), (d, &bd)], "deserialize into b");
        // By value: the first bytes of b back into b, given the handle itself.
        assert_eq!(
            (s.deserialize)(c, bb.as_ptr(), bb.len(), b as *mut H),
            OK,
            "{}: deserialize into b by value",
            s.name
        );
        assert_eq!(
            bytes(s, c, b),
            bb,
            "{}: b holds its first bytes again",
            s.name
        );
        untouched(s, c, &[(a, &ba), (d, &bd)], "deserialize into b by value");
        // Refused bytes, by value: b unchanged.
        let mut bad = bd.clone();
        bad[0] ^= 0xFF;
        assert_eq!(
            (s.deserialize)(c, bad.as_ptr(), bad.len(), b as *mut H),
            ERROR
        );
        assert_eq!((s.reset)(c), OK);
        untouched(
            s,
            c,
            &[(a, &ba), (b, &bb), (d, &bd)],
            "a refused deserialize",
        );
        // A new state from bytes (a variable holding NULL).
        let mut n: H = null_mut();
        assert_eq!((s.deserialize)(c, bd.as_ptr(), bd.len(), &mut n), OK);
        assert!(
            ![null_mut(), a, b, d].contains(&n),
            "{}: a new handle",
            s.name
        );
        assert_eq!(bytes(s, c, n), bd);
        free_all(s, c, &[a, b, d, n]);
        (s.free_instance)(c);
    }
}

/// fmi2FreeFMUstate / fmi3FreeFMUState: by value (the fmusim misuse), then normal use.
fn free(s: &Std) {
    let (c, _keep) = (s.new)();
    // SAFETY: as in `get_into_existing`; a handle passed by value is freed once only.
    unsafe {
        let ([a, b, d], [ba, _, bd]) = three(s, c);
        // The misuse: the handle itself instead of a pointer to it. Before the fix the FMI 3.0
        // function wrote NULL through the cell it had just freed (valgrind: invalid write).
        assert_eq!((s.free)(c, b as *mut H), OK, "{}: free b by value", s.name);
        assert_eq!(
            (s.set)(c, b),
            ERROR,
            "{}: a freed handle is refused",
            s.name
        );
        assert_eq!((s.reset)(c), OK);
        untouched(s, c, &[(a, &ba), (d, &bd)], "free b by value");
        assert_eq!((s.set)(c, a), OK, "{}: a is still live", s.name);
        // The standard's use clears the caller's variable; a NULL state is no error.
        let mut v = a;
        assert_eq!((s.free)(c, &mut v), OK);
        assert!(
            v.is_null(),
            "{}: the normal free clears the variable",
            s.name
        );
        assert_eq!((s.free)(c, &mut v), OK, "{}: freeing a NULL state", s.name);
        untouched(s, c, &[(d, &bd)], "free a");
        // Handles the FMU never gave out are refused, never dereferenced.
        let mut bogus = 0x1000usize as H;
        assert_eq!((s.free)(c, &mut bogus), ERROR, "{}: a bogus handle", s.name);
        assert_eq!(
            bogus as usize, 0x1000,
            "a refused free leaves the variable alone"
        );
        assert_eq!((s.reset)(c), OK);
        untouched(s, c, &[(d, &bd)], "a refused free");
        free_all(s, c, &[d]);
        (s.free_instance)(c);
    }
}

/// fmi2SetFMUstate / fmi3SetFMUState, the serialized size and serialization take the handle
/// itself: normal use, and a pointer to the importer's variable instead (refused, never
/// dereferenced: the variable is not a state of the instance).
fn set_size_serialize(s: &Std) {
    let (c, _keep) = (s.new)();
    // SAFETY: a live instance; pointers to local variables and buffers.
    unsafe {
        let ([a, b, d], [ba, bb, bd]) = three(s, c);
        let all = [(a, &ba), (b, &bb), (d, &bd)];
        assert_eq!((s.set)(c, b), OK);
        let mut n = 0usize;
        assert_eq!((s.size)(c, b, &mut n), OK);
        assert_eq!(n, bb.len());
        let mut out = vec![0u8; n];
        assert_eq!((s.serialize)(c, b, out.as_mut_ptr(), n), OK);
        assert_eq!(out, bb);
        untouched(s, c, &all, "set, size and serialize of b");
        let mut v = b;
        let p = &mut v as *mut H as H;
        assert_eq!((s.set)(c, p), ERROR, "{}: set of &handle", s.name);
        assert_eq!((s.reset)(c), OK);
        let mut n = 12345usize;
        assert_eq!((s.size)(c, p, &mut n), ERROR, "{}: size of &handle", s.name);
        assert_eq!(n, 12345, "{}: a refused size writes nothing", s.name);
        assert_eq!((s.reset)(c), OK);
        let mut out = vec![0x5Au8; bb.len()];
        assert_eq!(
            (s.serialize)(c, p, out.as_mut_ptr(), out.len()),
            ERROR,
            "{}: serialize of &handle",
            s.name
        );
        assert!(
            out.iter().all(|&x| x == 0x5A),
            "{}: a refused serialize writes nothing",
            s.name
        );
        assert_eq!((s.reset)(c), OK);
        assert_eq!(v, b, "{}: the variable is left alone", s.name);
        untouched(s, c, &all, "calls given &handle");
        free_all(s, c, &[a, b, d]);
        (s.free_instance)(c);
    }
}

#[test]
fn fmi2_get_into_an_existing_state_by_value() {
    get_into_existing(&FMI2);
}

#[test]
fn fmi3_get_into_an_existing_state_by_value() {
    get_into_existing(&FMI3);
}

#[test]
fn fmi2_deserialize_into_an_existing_state_by_value() {
    deserialize_into_existing(&FMI2);
}

#[test]
fn fmi3_deserialize_into_an_existing_state_by_value() {
    deserialize_into_existing(&FMI3);
}

#[test]
fn fmi2_a_handle_passed_by_value_to_free_is_accepted_and_frees_that_state() {
    free(&FMI2);
}

#[test]
fn fmi3_a_handle_passed_by_value_to_free_is_accepted_and_frees_that_state() {
    free(&FMI3);
}

#[test]
fn fmi2_set_size_and_serialize_refuse_a_pointer_to_the_handle() {
    set_size_serialize(&FMI2);
}

#[test]
fn fmi3_set_size_and_serialize_refuse_a_pointer_to_the_handle() {
    set_size_serialize(&FMI3);
}
