//! The two instance slots of a run, the FMU-state handles live in each, and the serialized
//! states (blobs) kept for deserialization.

use std::ffi::c_void;
use std::ptr::null_mut;

use crate::fmu::{Instance, Kind};
use crate::input::{trace, Input};
use crate::oracle::{fnv1a64, Snapshot, SIZE};

/// An instance handle of either standard (fmi2Component, fmi3Instance).
pub type Component = *mut c_void;
/// An FMU-state handle of either standard (fmi2FMUstate, fmi3FMUState).
pub type Handle = *mut c_void;

/// The serialized states kept at the most.
const BLOBS: usize = 6;

/// One instance slot: the instance (or NULL), what its logger expects (`E`, the standard's),
/// its interface and its live FMU-state handles with the snapshot each holds.
pub struct Slot<E> {
    pub c: Component,
    pub env: Box<E>,
    /// The interface of the live instance.
    pub kind: Kind,
    /// Live FMU-state handles of this instance with the snapshot each holds.
    pub states: Vec<(usize, Snapshot)>,
}

impl<E> Slot<E> {
    pub fn new(env: E) -> Slot<E> {
        Slot {
            c: null_mut(),
            env: Box::new(env),
            kind: Kind::CoSimulation,
            states: Vec::new(),
        }
    }
    pub fn inst(&self) -> &Instance {
        assert!(!self.c.is_null());
        // SAFETY: a live fmi2Component or fmi3Instance is a Box<Instance<Damper>> (fmi2Instantiate
        // in fmi2/ffi.rs, fmi3Instantiate* in fmi3/ffi.rs); no call on it is in progress while
        // the harness looks.
        unsafe { &*(self.c as *const Instance) }
    }
    pub fn live(&self, h: usize) -> bool {
        h != 0 && self.states.iter().any(|(x, _)| *x == h)
    }
    pub fn snapshot_of(&self, h: usize) -> Option<Snapshot> {
        self.states.iter().find(|(x, _)| *x == h).map(|(_, s)| *s)
    }
    /// The logger's environment pointer: the slot's `E`, alive for the whole run.
    pub fn env_ptr(&mut self) -> *mut c_void {
        &mut *self.env as *mut E as *mut c_void
    }
}

/// The standard's fmiXFreeInstance.
pub type FreeInstance = unsafe extern "C" fn(Component);

/// What a run keeps besides the standard's own: the two slots and the stored blobs. Dropping
/// it frees the instances.
pub struct Core<E> {
    pub slots: [Slot<E>; 2],
    pub blobs: Vec<Vec<u8>>,
    free_instance: FreeInstance,
}

impl<E> Core<E> {
    /// Two empty slots with the logger environments `env()`; `free_instance` frees an instance.
    pub fn new(env: impl Fn() -> E, free_instance: FreeInstance) -> Core<E> {
        Core {
            slots: [Slot::new(env()), Slot::new(env())],
            blobs: Vec::new(),
            free_instance,
        }
    }

    /// Frees the instance of slot `s` (if any) and forgets its FMU states.
    pub fn free_instance(&mut self, s: usize) {
        let slot = &mut self.slots[s];
        if !slot.c.is_null() {
            // SAFETY: live instance, not used afterwards.
            unsafe { (self.free_instance)(slot.c) };
            slot.c = null_mut();
            slot.states.clear();
        }
    }

    /// A handle, and whether to pass it the other way round from the standard (bit 7 of the
    /// handle byte): the handle itself instead of a pointer to the variable holding it to
    /// fmiXGetFMUState, fmiXFreeFMUState and fmiXDe(S)serializeFMUState, as the Reference FMUs'
    /// fmusim does; a pointer to that variable instead of the handle to fmiXSetFMUState,
    /// fmiXSerializeFMUState and fmiXSerializedFMUStateSize. Only for a live handle of either
    /// instance, which is the address of the FMU's own cell holding that handle (valid memory;
    /// any other number is no pointer).
    pub fn handle(&self, s: usize, inp: &mut Input) -> (Handle, bool) {
        let b = inp.u8();
        let st = &self.slots[s].states;
        let other = &self.slots[1 - s].states;
        let h = match b % 8 {
            0 => 0,
            1 => 16 * usize::from(inp.u8() % 8),
            2 => usize::from(inp.u8()),
            3 if !other.is_empty() => other[usize::from(inp.u8()) % other.len()].0,
            4 => inp.u32() as usize,
            _ if !st.is_empty() => st[usize::from(inp.u8()) % st.len()].0,
            _ => 16,
        };
        let live_anywhere = self.slots.iter().any(|x| x.live(h));
        (h as Handle, b & 0x80 != 0 && live_anywhere)
    }

    /// Keeps a serialized state (the oldest goes beyond six).
    pub fn keep_blob(&mut self, b: Vec<u8>) {
        if self.blobs.len() >= BLOBS {
            self.blobs.remove(0);
        }
        self.blobs.push(b);
    }

    /// A copy of one stored blob (drawn by the input), to tamper with; None if there is none.
    pub fn blob_to_tamper(&self, inp: &mut Input) -> Option<Vec<u8>> {
        if self.blobs.is_empty() {
            return None;
        }
        let k = usize::from(inp.u8()) % self.blobs.len();
        Some(self.blobs[k].clone())
    }

    /// Keeps a tampered blob with its checksum fixed, so that the fuzzer gets past the checksum
    /// into the value checks of deserialization.
    pub fn keep_tampered(&mut self, mut b: Vec<u8>) {
        let body = SIZE - 8;
        let sum = fnv1a64(&b[..body]);
        b[body..].copy_from_slice(&sum.to_le_bytes());
        self.keep_blob(b);
    }
}

impl<E> Drop for Core<E> {
    fn drop(&mut self) {
        for s in 0..2 {
            self.free_instance(s);
        }
    }
}

/// The op byte: the op (b % 32), the instance slot ((b >> 5) & 1) and the interface of an
/// instance made on demand for it (bit 6: Model Exchange).
pub fn op(inp: &mut Input) -> (u8, usize, Kind) {
    let b = inp.u8();
    let op = b % 32;
    let s = usize::from((b >> 5) & 1);
    if trace() {
        eprintln!("op {op} on slot {s} (input offset {})", inp.pos - 1);
    }
    let kind = if b & 0x40 != 0 {
        Kind::ModelExchange
    } else {
        Kind::CoSimulation
    };
    (op, s, kind)
}
