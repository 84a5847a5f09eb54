//! The six FMU-state functions of both standards (get, set, free, serialized size, serialize,
//! deserialize) with their checks: handles are valid exactly while live, restoring a state
//! restores the data and the state-machine state bit for bit, serialized blobs round-trip and
//! corrupt ones are refused. The handles are also passed the other way round from the standard
//! (see [`Core::handle`]).

use std::ptr::null_mut;

use crate::fmu::{state, Damper, Mode};
use crate::input::{arr, arr_mut, Input};
use crate::oracle::{snap_bytes, snapshot, Snapshot, SIZE, S_ERROR, S_OK};
use crate::slots::{Component, Core, Handle};

/// The names of a standard's FMU-state functions, for the messages.
pub struct StateNames {
    pub get: &'static str,
    pub set: &'static str,
    pub free: &'static str,
    pub size: &'static str,
    pub serialize: &'static str,
    pub deserialize: &'static str,
}

/// What a target provides for the shared FMU-state ops: its run state, its C functions and
/// where its standard differs.
pub trait StateAbi {
    /// What the standard's logger keeps per slot.
    type Env;
    /// The standard's function names.
    const NAMES: StateNames;
    /// The status of fmiXFreeFMUState given a NULL pointer to the handle (FMI 2.0: OK, a no-op;
    /// FMI 3.0: Error).
    const FREE_NULL_POINTER: u32;
    fn core(&self) -> &Core<Self::Env>;
    fn core_mut(&mut self) -> &mut Core<Self::Env>;
    /// The GUID (FMI 2.0) or instantiation token (FMI 3.0) the states carry.
    fn token() -> &'static str;
    /// One call of an FMU-state function on slot `s` through the target's `call`, with all its
    /// generic checks; returns the status.
    fn state_call(&mut self, s: usize, body: impl FnOnce(Component) -> u32) -> u32;
    /// fmiXGetFMUState.
    ///
    /// # Safety
    /// `c` a live instance or NULL, `p` NULL or valid for a read and a write.
    unsafe fn get(c: Component, p: *mut Handle) -> u32;
    /// fmiXSetFMUState.
    ///
    /// # Safety
    /// `c` a live instance or NULL.
    unsafe fn set(c: Component, h: Handle) -> u32;
    /// fmiXFreeFMUState.
    ///
    /// # Safety
    /// `c` a live instance or NULL, `p` NULL or valid for a read and a write.
    unsafe fn free(c: Component, p: *mut Handle) -> u32;
    /// fmiXSerializedFMUStateSize.
    ///
    /// # Safety
    /// `c` a live instance or NULL, `n` NULL or valid for a write.
    unsafe fn size(c: Component, h: Handle, n: *mut usize) -> u32;
    /// fmiXSerializeFMUState.
    ///
    /// # Safety
    /// `c` a live instance or NULL, `buf` NULL or valid for `n` bytes.
    unsafe fn serialize(c: Component, h: Handle, buf: *mut u8, n: usize) -> u32;
    /// fmiXDe(S)serializeFMUState.
    ///
    /// # Safety
    /// `c` a live instance or NULL, `buf` NULL or valid for `n` bytes, `p` NULL or valid for a
    /// read and a write.
    unsafe fn deserialize(c: Component, buf: *const u8, n: usize, p: *mut Handle) -> u32;
    /// A serialized state did not deserialize: true if that is a known bug that ends the input
    /// (FMI 2.0's FUZZ_KNOWN_BUGS), false for a finding.
    fn known_undeserializable(&mut self) -> bool {
        false
    }
    /// The standard's own checks of a state its deserialization accepted (`bytes`: the input).
    fn check_deserialized(_snap: &Snapshot, _bytes: &[u8]) {}
}

/// The pointer to the handle variable `h` for get, free and deserialize: NULL, the handle
/// itself (by value, as fmusim passes it: the FMU's cell, which holds it), or its address.
fn handle_ptr(h: &mut Handle, null_ptr: bool, by_value: bool) -> *mut Handle {
    if null_ptr {
        null_mut()
    } else if by_value {
        *h as *mut Handle
    } else {
        h
    }
}

/// The handle for set, size and serialize: the handle, or (swapped) a pointer to the variable
/// holding it, which the FMU must refuse.
fn handle_value(var: &mut Handle, swap: bool) -> Handle {
    if swap {
        var as *mut Handle as Handle
    } else {
        *var
    }
}

/// Records a live handle and the snapshot it holds; beyond eight, frees the oldest.
pub fn remember<T: StateAbi>(t: &mut T, s: usize, h: usize, snap: Snapshot) {
    let slot = &mut t.core_mut().slots[s];
    slot.states.retain(|(x, _)| *x != h);
    slot.states.push((h, snap));
    if slot.states.len() > 8 {
        let (old, _) = slot.states.remove(0);
        let mut p = old as Handle;
        // SAFETY: live instance and state.
        let st = unsafe { T::free(slot.c, &mut p) };
        assert_eq!(st, S_OK);
    }
}

/// fmiXGetFMUState: a new state (NULL handle), an update of a handle (live or not), or a NULL
/// pointer.
pub fn get<T: StateAbi>(t: &mut T, s: usize, inp: &mut Input) {
    let name = T::NAMES.get;
    let b = inp.u8();
    let null_ptr = b.is_multiple_of(8);
    // 0: NULL pointer; 1..=4: a new state; 5..=7: update a handle (live or not).
    let (mut h, by_value) = if b % 8 >= 5 {
        t.core().handle(s, inp)
    } else {
        (null_mut(), false)
    };
    let hv = h as usize;
    let live = t.core().slots[s].live(hv);
    let p = handle_ptr(&mut h, null_ptr, by_value);
    let st = t.state_call(s, |c| unsafe { T::get(c, p) });
    if null_ptr {
        assert_eq!(st, S_ERROR);
        return;
    }
    // (A Fatal instance refuses everything; FMI 3.0's harness never lets one become Fatal.)
    if t.core().slots[s].inst().mode() != Mode::Fatal {
        assert_eq!(st == S_OK, hv == 0 || live, "{name}({hv:#x}) status {st}");
    }
    if st == S_OK {
        let nh = h as usize;
        assert!(nh != 0 && nh.is_multiple_of(16), "handle {nh:#x}");
        if hv != 0 {
            assert_eq!(nh, hv, "an updated state keeps its handle");
        } else {
            assert!(!t.core().slots[s].live(nh), "a new state got a live handle");
        }
        let snap = snapshot(t.core().slots[s].inst());
        remember(t, s, nh, snap);
    }
}

/// fmiXSetFMUState: succeeds exactly for a live handle and restores its snapshot bit for bit.
pub fn set<T: StateAbi>(t: &mut T, s: usize, inp: &mut Input) {
    let name = T::NAMES.set;
    let (mut var, swap) = t.core().handle(s, inp);
    // The confusion: a pointer to the variable instead of the handle (refused).
    let h = handle_value(&mut var, swap);
    let hv = h as usize;
    let slot = &t.core().slots[s];
    let live = slot.live(hv);
    let expect = slot.snapshot_of(hv);
    let mode0 = slot.inst().mode();
    let st = t.state_call(s, |c| unsafe { T::set(c, h) });
    if mode0 != Mode::Fatal {
        assert_eq!(
            st == S_OK,
            live,
            "{name}({hv:#x}): live = {live}, status {st}"
        );
    }
    if st == S_OK {
        let now = snapshot(t.core().slots[s].inst());
        let e = expect.expect("live");
        assert_eq!(
            snap_bytes(&now, T::token()),
            snap_bytes(&e, T::token()),
            "{name}: not restored exactly"
        );
    }
}

/// fmiXFreeFMUState: of a NULL state a no-op; of a live handle OK, which clears the importer's
/// variable (unless passed by value); of any other handle refused.
pub fn free<T: StateAbi>(t: &mut T, s: usize, inp: &mut Input) {
    let name = T::NAMES.free;
    let (mut h, by_value) = t.core().handle(s, inp);
    let null_ptr = inp.u8().is_multiple_of(8);
    let hv = h as usize;
    let live = t.core().slots[s].live(hv);
    let p = handle_ptr(&mut h, null_ptr, by_value);
    let st = t.state_call(s, |c| unsafe { T::free(c, p) });
    if null_ptr {
        assert_eq!(st, T::FREE_NULL_POINTER, "{name}(NULL pointer)");
    } else if hv == 0 {
        assert_eq!(st, S_OK, "{name} of a NULL state is a no-op");
    } else {
        assert_eq!(
            st == S_OK,
            live,
            "{name}({hv:#x}): live = {live}, status {st}"
        );
        if st == S_OK {
            if by_value {
                assert_eq!(h as usize, hv, "the importer's copy is not written");
            } else {
                assert!(h.is_null(), "{name} must set the handle to NULL");
            }
            t.core_mut().slots[s].states.retain(|(x, _)| *x != hv);
        }
    }
}

/// fmiXSerializedFMUStateSize: the size of a live state, nothing written otherwise.
pub fn size<T: StateAbi>(t: &mut T, s: usize, inp: &mut Input) {
    let name = T::NAMES.size;
    let (mut var, swap) = t.core().handle(s, inp);
    let h = handle_value(&mut var, swap);
    let null_ptr = inp.u8().is_multiple_of(8);
    let live = t.core().slots[s].live(h as usize);
    let mut size = 12345usize;
    let st = t.state_call(s, |c| unsafe {
        T::size(c, h, if null_ptr { null_mut() } else { &mut size })
    });
    assert_eq!(st == S_OK, live && !null_ptr, "{name} status {st}");
    if st == S_OK {
        assert_eq!(size, SIZE);
    } else {
        assert_eq!(size, 12345, "a refused {name} wrote the size");
    }
}

/// fmiXSerializeFMUState into buffers of several sizes: OK exactly for a live state and a
/// buffer that fits; writes the snapshot's bytes and nothing past them; the bytes deserialize.
/// The blob is kept for deserialization.
pub fn serialize<T: StateAbi>(t: &mut T, s: usize, inp: &mut Input) {
    let name = T::NAMES.serialize;
    let (mut var, swap) = t.core().handle(s, inp);
    let h = handle_value(&mut var, swap);
    let hv = h as usize;
    let live = t.core().slots[s].live(hv);
    let z = inp.u8();
    let n = match z % 8 {
        0 => 0,
        1 => SIZE - 1,
        2 => SIZE + 7,
        3 => usize::from(inp.u8()),
        _ => SIZE,
    };
    let null_buf = z & 0x80 != 0;
    let mut buf = vec![0x5Au8; n];
    let st = t.state_call(s, |c| unsafe {
        T::serialize(c, h, arr_mut(&mut buf, null_buf), n)
    });
    let fits = n >= SIZE && !null_buf;
    assert_eq!(st == S_OK, live && fits, "{name} status {st}");
    if st == S_OK {
        let e = t.core().slots[s].snapshot_of(hv).unwrap();
        assert_eq!(
            &buf[..SIZE],
            &snap_bytes(&e, T::token())[..],
            "serialized bytes"
        );
        assert!(
            buf[SIZE..].iter().all(|&b| b == 0x5A),
            "wrote past the state"
        );
        if let Err(e) = t.core().slots[s].inst().decode_state(&buf[..SIZE]) {
            if t.known_undeserializable() {
                return;
            }
            panic!("{name} wrote a state that does not deserialize: {e}");
        }
        buf.truncate(SIZE);
        t.core_mut().keep_blob(buf);
    }
}

/// fmiXDe(S)serializeFMUState of random bytes, zeros or a stored blob (one byte flipped, or
/// tampered with), into a new state or a handle: OK exactly when the FMU's decoder accepts the
/// bytes and the handle is NULL or live; an accepted state is of the instance's interface, in a
/// state of it other than Fatal, with finite data, and re-encodes to the same bytes.
pub fn deserialize<T: StateAbi>(t: &mut T, s: usize, inp: &mut Input) {
    let name = T::NAMES.deserialize;
    let b = inp.u8();
    let blobs = &t.core().blobs;
    let mut bytes: Vec<u8> = match b % 4 {
        0 => {
            let n = usize::from(inp.u8());
            (0..n).map(|_| inp.u8()).collect()
        }
        1 => vec![0; SIZE],
        _ if !blobs.is_empty() => blobs[usize::from(inp.u8()) % blobs.len()].clone(),
        _ => vec![],
    };
    if b & 0x10 != 0 && !bytes.is_empty() {
        // Flip one byte (the checksum must catch it).
        let at = usize::from(inp.u8()) % bytes.len();
        bytes[at] ^= inp.u8() | 1;
    }
    let null_buf = b & 0x20 != 0;
    let null_ptr = b & 0x40 != 0;
    let (mut h, by_value) = if b & 0x80 != 0 {
        t.core().handle(s, inp)
    } else {
        (null_mut(), false)
    };
    let hv = h as usize;
    let live = t.core().slots[s].live(hv);
    let n = bytes.len();
    let p = handle_ptr(&mut h, null_ptr, by_value);
    let st = t.state_call(s, |c| unsafe {
        T::deserialize(c, arr(&bytes, null_buf), n, p)
    });
    // What the FMU's deserialization accepts: the frame (state::decode) and the instance's
    // checks of the values (Instance::decode_state).
    let slot = &t.core().slots[s];
    let decoded = slot
        .inst()
        .decode_state(if null_buf { &[] } else { &bytes });
    if null_ptr || (null_buf && n > 0) {
        assert_eq!(st, S_ERROR);
    } else if slot.inst().mode() != Mode::Fatal {
        let ok = decoded.is_ok() && (hv == 0 || live);
        assert_eq!(st == S_OK, ok, "{name} status {st} (decode {decoded:?})");
    }
    if st == S_OK {
        let snap = decoded.unwrap();
        // Independently of the FMU's decoder: a state it accepts is of this instance's
        // interface, in a state of that interface other than Fatal, with finite data.
        assert_eq!(
            snap.kind, slot.kind,
            "deserialized a state of the other interface"
        );
        assert!(snap.mode.belongs_to(snap.kind) && snap.mode != Mode::Fatal);
        assert!(snap.time.is_finite() && snap.stop_time.unwrap_or(0.0).is_finite());
        T::check_deserialized(&snap, &bytes);
        let nh = h as usize;
        assert!(nh != 0 && nh.is_multiple_of(16));
        if hv != 0 {
            assert_eq!(nh, hv);
        }
        // A state that decodes re-encodes to bytes that decode to the same state (unused
        // bytes, such as the stop time without its flag, may differ).
        let again = snap_bytes(&snap, T::token());
        let back = state::decode::<Damper>(&again, T::token()).expect("a re-encoded state decodes");
        assert_eq!(
            snap_bytes(&back, T::token()),
            again,
            "decode/encode round trip"
        );
        remember(t, s, nh, snap);
    }
}
