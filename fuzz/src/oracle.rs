//! The harness's model of an instance, written independently of the FMU's own checks, and the
//! checks every call of either standard gets (the FMI 2.0 and FMI 3.0 statuses have the same
//! numbers: OK 0, Warning 1, Discard 2, Error 3, Fatal 4).

use std::ffi::{CStr, CString};
use std::fmt::Debug;

use crate::fmu::{log_categories as fmu_log_categories, state, Damper, Instance, Kind, Mode};
use crate::input::{trace, Input};
use crate::slots::{Component, Slot};

pub const S_OK: u32 = 0;
pub const S_WARNING: u32 = 1;
pub const S_DISCARD: u32 = 2;
pub const S_ERROR: u32 = 3;
pub const S_FATAL: u32 = 4;

/// An instance's whole state as the FMU-state functions store it.
pub type Snapshot = state::Snapshot<Damper>;
/// The size of a serialized FMU state.
pub const SIZE: usize = state::size::<Damper>();

/// The FMU's log categories (the layer's and the model's), as fmiXSetDebugLogging knows them.
pub fn log_categories() -> &'static [(&'static str, &'static str)] {
    static C: std::sync::OnceLock<Vec<(&'static str, &'static str)>> = std::sync::OnceLock::new();
    C.get_or_init(fmu_log_categories::<Damper>)
}

/// A log message's category is UTF-8 and one of the FMU's.
pub fn check_log_category(category: &CStr) {
    let cat = category.to_str().expect("category is UTF-8");
    assert!(
        log_categories().iter().any(|(n, _)| *n == cat),
        "unknown log category {cat:?}"
    );
}

/// The categories of one fmiXSetDebugLogging call: `n` names, each NULL, "logAll", a string
/// from the input, `odd` (a name with format characters), or one of the first `known` of the
/// FMU's categories.
pub fn debug_categories(
    inp: &mut Input,
    n: usize,
    odd: &str,
    known: usize,
) -> Vec<Option<CString>> {
    (0..n)
        .map(|_| match inp.u8() % 10 {
            0 => None,
            1 => Some(CString::new("logAll").unwrap()),
            2 => Some(inp.text()),
            3 => Some(CString::new(odd).unwrap()),
            k => Some(CString::new(log_categories()[usize::from(k) % known].0).unwrap()),
        })
        .collect()
}

/// The instance as the FMU-state functions would store it now.
pub fn snapshot(i: &Instance) -> Snapshot {
    Snapshot {
        kind: i.kind(),
        mode: i.mode(),
        time: i.time(),
        stop_time: i.stop_time(),
        model: *i.model(),
    }
}

/// The serialized bytes of a snapshot (`token`: the FMU's GUID or instantiation token).
pub fn snap_bytes(s: &Snapshot, token: &str) -> Vec<u8> {
    state::encode(s, token)
}

/// The checksum of the FMU-state bytes (FNV-1a, 64 bits), written independently of state.rs.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

/// The state an instance of `kind` is in after fmiXExitInitializationMode: stepComplete (CS)
/// or Event Mode (ME).
pub fn after_init(kind: Kind) -> Mode {
    match kind {
        Kind::CoSimulation => Mode::StepComplete,
        Kind::ModelExchange => Mode::EventMode,
    }
}

/// What one call did: its status and the instance before and after (`key`: the data a failed
/// call must leave alone, as the standard's harness defines it).
pub struct Observed<K> {
    pub st: u32,
    pub mode0: Mode,
    pub mode1: Mode,
    pub snap0: Snapshot,
    pub snap1: Snapshot,
    pub key0: K,
    pub key1: K,
}

/// Runs `body` on the instance of `slot` (slot number `s`, for the trace) and records what it did.
pub fn observe<E, K>(
    slot: &Slot<E>,
    s: usize,
    f: impl Debug,
    key: fn(&Instance) -> K,
    body: impl FnOnce(Component) -> u32,
) -> Observed<K> {
    let (snap0, key0) = {
        let i = slot.inst();
        (snapshot(i), key(i))
    };
    let st = body(slot.c);
    let (snap1, key1) = {
        let i = slot.inst();
        (snapshot(i), key(i))
    };
    if trace() {
        eprintln!(
            "  slot {s} ({:?}): {f:?} in {:?} -> status {st}, now {:?}",
            slot.kind, snap0.mode, snap1.mode
        );
    }
    Observed {
        st,
        mode0: snap0.mode,
        mode1: snap1.mode,
        snap0,
        snap1,
        key0,
        key1,
    }
}

/// A call the standard does not allow in the state it was made in is refused with Error
/// (`std`: "fmi2" or "fmi3", for the message).
pub fn check_refused<K>(std: &str, f: impl Debug, kind: Kind, o: &Observed<K>, allowed: bool) {
    if !allowed {
        assert_eq!(
            o.st, S_ERROR,
            "{f:?} on a {kind:?} instance in state {:?} must be refused with {std}Error",
            o.mode0
        );
    }
}

/// After any call: the hot paths' byte follows the mode, the log mask and the stop time, and
/// the instance is in a state of its own interface (a Model Exchange instance is never in a
/// Co-Simulation state and vice versa).
pub fn check_consistent<K>(f: impl Debug, kind: Kind, i: &Instance, o: &Observed<K>) {
    let st = o.st;
    assert!(
        i.hot_is_current(),
        "{f:?} (status {st}) left the hot-path byte stale"
    );
    assert!(
        o.mode1.belongs_to(kind),
        "{f:?}: a {kind:?} instance is in state {:?}",
        o.mode1
    );
}

/// Once the valve and the end-stop contact (D17) are discrete states (not tracking v_rel and
/// s_rel, i.e. Model Exchange after initialization) they change only at an event update, or
/// when a state is restored or the instance reset (`may_change`: the call is one of those).
pub fn check_valve_discrete<K>(f: impl Debug, o: &Observed<K>, may_change: bool) {
    if !o.snap0.model.tracking && !o.snap1.model.tracking && !may_change {
        assert_eq!(
            o.snap0.model.valve, o.snap1.model.valve,
            "{f:?} (status {}) changed the discrete state valve outside an event update",
            o.st
        );
        assert_eq!(
            o.snap0.model.stop, o.snap1.model.stop,
            "{f:?} (status {}) changed the discrete state stop (end-stop contact) outside an event update",
            o.st
        );
    }
}

/// A call that returns Discard changes neither the state nor the data; one that succeeds was
/// allowed and moves to `next_ok` (None: stays, except the FMU-state functions
/// (`state_fn`), which may restore another state).
pub fn check_discard_or_success<K: PartialEq + Debug>(
    std: &str,
    f: impl Debug,
    o: &Observed<K>,
    allowed: bool,
    next_ok: Option<Mode>,
    state_fn: bool,
) {
    let (mode0, mode1) = (o.mode0, o.mode1);
    if o.st == S_DISCARD {
        assert_eq!(mode1, mode0, "{f:?}: {std}Discard changed the state");
        assert_eq!(o.key0, o.key1, "{f:?}: {std}Discard changed data");
    } else {
        assert!(allowed);
        if let Some(m) = next_ok {
            assert_eq!(mode1, m, "{f:?}: wrong state after success from {mode0:?}");
        } else if !state_fn {
            assert_eq!(mode1, mode0, "{f:?}: success changed the state");
        }
    }
}

/// After a successful setup (fmi2SetupExperiment, fmi3EnterInitializationMode): the time is the
/// start time, which is finite, and the stop time is defined exactly when it was given.
pub fn check_setup(i: &Instance, start: f64, has_stop: bool) {
    assert_eq!(i.time().to_bits(), start.to_bits());
    assert!(start.is_finite());
    assert_eq!(i.stop_time().is_some(), has_stop);
}

/// After a successful fmiXReset: the instance holds the start values, bit for bit.
pub fn check_reset(name: &str, i: &Instance, token: &str) {
    let start = Snapshot {
        kind: i.kind(),
        mode: Mode::Instantiated,
        time: 0.0,
        stop_time: None,
        model: Damper::default(),
    };
    assert_eq!(
        snap_bytes(&snapshot(i), token),
        snap_bytes(&start, token),
        "{name}: not the start values"
    );
}

/// After a successful step from `t` by `h`: the arguments were finite (h ≥ 0), the time is
/// t + h and the dissipated energy did not decrease (from `e0`).
pub fn check_step(name: &str, i: &Instance, t: f64, h: f64, e0: f64) {
    assert!(h >= 0.0 && h.is_finite() && t.is_finite());
    assert_eq!(i.time().to_bits(), (t + h).to_bits(), "time after {name}");
    let e1 = i.model().energy;
    assert!(
        e1 >= e0,
        "dissipated energy decreased: {e0} -> {e1} over a step of {h} s"
    );
}

/// After a successful fmiXSetTime(t): t was finite and is the time now.
pub fn check_set_time(name: &str, i: &Instance, t: f64) {
    assert!(t.is_finite(), "{name}({t}) accepted");
    assert_eq!(i.time().to_bits(), t.to_bits());
}

/// After a successful event update (fmi2NewDiscreteStates, fmi3UpdateDiscreteStates) the
/// discrete states (the valve, the end-stop contact) have been reported (no event pending).
pub fn check_event_reported(i: &Instance) {
    let m = i.model();
    assert_eq!(
        m.valve, m.reported_valve,
        "an event update left an event unreported"
    );
    assert_eq!(
        m.stop, m.reported_stop,
        "an event update left an end-stop contact event unreported"
    );
}

/// Reals returned with OK (`what`: the function, for the message) are finite.
pub fn check_finite(what: &str, vrs: &[u32], out: &[f64], std: &str) {
    for (&vr, &x) in vrs.iter().zip(out) {
        assert!(x.is_finite(), "{what}: vr {vr} = {x} with {std}OK");
    }
}
