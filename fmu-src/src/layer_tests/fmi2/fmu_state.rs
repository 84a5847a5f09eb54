//! FMU states (section 2.1.8; `fmi_layer::fmi2::state` and the instance's store): the layout of
//! the serialized bytes (a stable format), exact round trips, every corrupt, foreign or
//! out-of-range blob refused with a message saying why, the serialization buffer and the count
//! of live states.
//!
//! Expected values are written out here from the FMI 2.0 standard and the paper's formulas,
//! never taken from the code under test (the layer's `machine.rs`, `state.rs`, `instance/`).

use super::test_support::{new, ready_kind};
use crate::model::damper::Damper;
use crate::variables::Vr;
use fmi_layer::fmi2::machine::{Kind, Mode, Status};
use fmi_layer::fmi2::state::{self, decode, encode, size, Snapshot};
use fmi_layer::model::Model;

/// A serialized FMU state must hold a state of its own interface: a Co-Simulation blob claiming
/// event mode (or a Model Exchange blob claiming stepComplete) is refused although its checksum
/// is right, and every state of the interface but Fatal is restored.
#[test]
fn a_state_blob_holds_only_states_of_its_interface() {
    const G: &str = "{01234567-89ab-cdef-0123-456789abcdef}";
    for kind in [Kind::CoSimulation, Kind::ModelExchange] {
        for mode in Mode::ALL {
            let s = Snapshot {
                kind,
                mode,
                time: 0.5,
                stop_time: None,
                model: Damper::default(),
            };
            let r = state::decode::<Damper>(&state::encode(&s, G), G);
            let of_kind = match kind {
                Kind::CoSimulation => !matches!(mode, Mode::EventMode | Mode::ContinuousTimeMode),
                Kind::ModelExchange => !matches!(
                    mode,
                    Mode::StepComplete | Mode::StepFailed | Mode::StepCanceled
                ),
            };
            if of_kind && mode != Mode::Fatal {
                assert_eq!(r.unwrap(), s);
            } else {
                let e = r.unwrap_err();
                assert!(e.contains("state"), "{kind:?} {mode:?}: {e}");
            }
        }
    }
}

/// FNV-1a, 64 bit, written out from its definition (offset basis 14695981039346656037, prime
/// 1099511628211); checked below against the published test vectors.
fn fnv1a_64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 14695981039346656037;
    for &b in bytes {
        h = (h ^ b as u64).wrapping_mul(1099511628211);
    }
    h
}

/// A serialized state is a stable file format (a state saved by one build or process is
/// restored by another): magic, format version 2, the GUID padded with blanks to 38 bytes,
/// interface, state code, time, stop flag and stop time, the model's bytes, and the FNV-1a-64
/// checksum of everything before, all little-endian.
#[test]
fn a_serialized_state_has_the_documented_layout() {
    assert_eq!(fnv1a_64(b""), 0xcbf29ce484222325);
    assert_eq!(fnv1a_64(b"a"), 0xaf63dc4c8601ec8c);
    assert_eq!(fnv1a_64(b"foobar"), 0x85944171f73967e8);
    let guid = "{0123}";
    let mut model = Damper::default();
    model.energy = 3.5;
    let s = Snapshot {
        kind: Kind::ModelExchange,
        mode: Mode::ContinuousTimeMode,
        time: 1.25,
        stop_time: Some(2.5),
        model,
    };
    let b = state::encode(&s, guid);
    let n = b.len();
    assert_eq!(n, state::size::<Damper>());
    assert_eq!(state::HEADER, 8 + 4 + 38 + 1 + 1 + 8 + 1 + 8);
    assert_eq!(&b[..8], b"RSFMI2S\0");
    assert_eq!(&b[8..12], &2u32.to_le_bytes());
    let mut g = [b' '; 38];
    g[..guid.len()].copy_from_slice(guid.as_bytes());
    assert_eq!(&b[12..50], &g);
    assert_eq!(b[50], 0, "Model Exchange is fmi2ModelExchange = 0");
    assert_eq!(b[51], Mode::ContinuousTimeMode.code());
    assert_eq!(&b[52..60], &1.25f64.to_le_bytes());
    assert_eq!(b[60], 1);
    assert_eq!(&b[61..69], &2.5f64.to_le_bytes());
    let mut own = Vec::new();
    use fmi_layer::model::Model;
    model.encode(&mut own);
    assert_eq!(&b[69..n - 8], &own[..]);
    assert_eq!(&b[n - 8..], &fnv1a_64(&b[..n - 8]).to_le_bytes());
    // No stop time: flag 0, and the field is 0.
    let b = state::encode(
        &Snapshot {
            stop_time: None,
            kind: Kind::CoSimulation,
            ..s
        },
        guid,
    );
    assert_eq!(b[50], 1, "Co-Simulation is fmi2CoSimulation = 1");
    assert_eq!(b[60], 0);
    assert_eq!(&b[61..69], &0f64.to_le_bytes());
}

/// Re-seals a blob after an edit (so that the checks behind the checksum are reached).
fn reseal(b: &mut [u8]) {
    let n = b.len();
    let sum = fnv1a_64(&b[..n - 8]);
    b[n - 8..].copy_from_slice(&sum.to_le_bytes());
}

/// Each field is checked even when the checksum is right: a blob of another format version,
/// another interface code, a state code out of range, a stop flag other than 0/1, a
/// non-finite time or stop time is refused with a message saying which.
#[test]
fn a_sealed_blob_with_a_bad_field_is_refused_for_that_field() {
    let guid = "{0123}";
    let s = Snapshot {
        kind: Kind::CoSimulation,
        mode: Mode::StepComplete,
        time: 1.0,
        stop_time: Some(2.0),
        model: Damper::default(),
    };
    let good = state::encode(&s, guid);
    type Edit<'a> = (&'a dyn Fn(&mut Vec<u8>), &'a str);
    let cases: &[Edit] = &[
        (
            &|b| b[8..12].copy_from_slice(&3u32.to_le_bytes()),
            "format version 3",
        ),
        (
            &|b| b[8..12].copy_from_slice(&1u32.to_le_bytes()),
            "format version 1",
        ),
        (&|b| b[50] = 2, "interface code 2"),
        (&|b| b[51] = 10, "state code 10"),
        (&|b| b[60] = 2, "flag"),
        (
            &|b| b[52..60].copy_from_slice(&f64::NAN.to_le_bytes()),
            "non-finite time",
        ),
        (
            &|b| b[52..60].copy_from_slice(&f64::INFINITY.to_le_bytes()),
            "non-finite time",
        ),
        (
            &|b| b[61..69].copy_from_slice(&f64::NEG_INFINITY.to_le_bytes()),
            "non-finite time",
        ),
        (&|b| b[12] = b'X', "GUID"),
    ];
    for (edit, want) in cases {
        let mut b = good.clone();
        edit(&mut b);
        reseal(&mut b);
        let e = state::decode::<Damper>(&b, guid).unwrap_err();
        assert!(e.contains(want), "{want}: {e}");
    }
    // A blob without a stop time restores to None, whatever the stop-time field holds.
    let mut b = good.clone();
    b[60] = 0;
    reseal(&mut b);
    assert_eq!(state::decode::<Damper>(&b, guid).unwrap().stop_time, None);
    assert_eq!(
        state::decode::<Damper>(&good, guid).unwrap().stop_time,
        Some(2.0)
    );
    // Fatal is no state to restore.
    let mut b = good.clone();
    b[51] = Mode::Fatal.code();
    reseal(&mut b);
    assert!(state::decode::<Damper>(&b, guid)
        .unwrap_err()
        .contains("Fatal"));
}

/// A deserialized FMU state must hold finite model data and a valve position of -1, 0 or 1,
/// even with a correct checksum.
#[test]
fn a_state_with_non_finite_model_data_or_a_bad_valve_is_refused() {
    const G: &str = "{01234567-89ab-cdef-0123-456789abcdef}";
    let snap = |m: Damper| Snapshot {
        kind: Kind::CoSimulation,
        mode: Mode::StepComplete,
        time: 0.0,
        stop_time: None,
        model: m,
    };
    let edits: [fn(&mut Damper); 6] = [
        |d| d.s_rel = f64::NAN,
        |d| d.v_rel = f64::INFINITY,
        |d| d.dv[1] = f64::NAN,
        |d| d.energy = f64::NEG_INFINITY,
        |d| d.valve = 2,
        |d| d.reported_valve = -2,
    ];
    for (k, e) in edits.iter().enumerate() {
        let mut d = Damper::default();
        e(&mut d);
        let r = state::decode::<Damper>(&state::encode(&snap(d), G), G);
        assert!(r.is_err(), "edit {k} accepted");
    }
    assert!(state::decode::<Damper>(&state::encode(&snap(Damper::default()), G), G).is_ok());
}

/// A serialized state restores every flag combination of the Boolean parameters and the
/// instance's discrete tracking (through the FMI functions, into another instance).
#[test]
fn serialized_states_restore_every_boolean_combination() {
    for (relief, split) in [(false, false), (true, false), (false, true), (true, true)] {
        for kind in [Kind::CoSimulation, Kind::ModelExchange] {
            let (mut a, _) = new(kind);
            let b_vrs = [Vr::Relief as u32, Vr::ReliefSplit as u32];
            assert_eq!(a.set_boolean(&b_vrs, &[relief, split]), Status::Ok);
            assert_eq!(a.setup_experiment(None, 0.0, None), Status::Ok);
            assert_eq!(a.enter_initialization_mode(), Status::Ok);
            assert_eq!(a.exit_initialization_mode(), Status::Ok);
            let h = a.get_fmu_state(None).unwrap();
            let mut bytes = vec![0u8; a.serialized_size(h).unwrap()];
            assert_eq!(a.serialize(h, &mut bytes), Status::Ok);
            let (mut b, _) = new(kind);
            let h = b.deserialize(&bytes, None).expect("a valid state");
            assert_eq!(b.set_fmu_state(h), Status::Ok);
            let mut x = [false; 2];
            assert_eq!(b.get_boolean(&b_vrs, &mut x), Status::Ok);
            assert_eq!(x, [relief, split]);
            assert_eq!(b.model(), a.model(), "{kind:?} {relief} {split}");
        }
    }
}

/// The model's part of a state refuses flag bytes out of range (the Boolean parameters and the
/// tracking flag), located by encoding models that differ in one flag only.
#[test]
fn the_damper_part_of_a_state_refuses_flags_out_of_range() {
    let enc = |d: &Damper| {
        let mut b = Vec::new();
        d.encode(&mut b);
        b
    };
    let base = Damper::default();
    let mut relief = base;
    relief.params.relief = !base.params.relief;
    let mut tracking = base;
    tracking.tracking = !base.tracking;
    for other in [relief, tracking] {
        let (a, b) = (enc(&base), enc(&other));
        let diff: Vec<usize> = (0..a.len()).filter(|&k| a[k] != b[k]).collect();
        assert_eq!(diff.len(), 1, "one flag byte");
        assert!(Damper::decode(&a).is_ok() && Damper::decode(&b).is_ok());
        for bad in [4u8, 0x80, 0xff] {
            let mut c = a.clone();
            c[diff[0]] = bad;
            assert!(Damper::decode(&c).is_err(), "flag byte {bad:#x} accepted");
        }
    }
}

/// A deserialized state is checked as the setters would have checked its values: a parameter
/// outside its declared range is refused (fmi2Error, message naming it), here in a state taken
/// before initialization, where no other check applies.
#[test]
fn a_state_with_a_parameter_out_of_range_is_refused() {
    let snap = |model: Damper| Snapshot {
        kind: Kind::CoSimulation,
        mode: Mode::Instantiated,
        time: 0.0,
        stop_time: None,
        model,
    };
    type Edit = (fn(&mut Damper), Vr, &'static str);
    let edits: [Edit; 2] = [
        (|d| d.params.rho = -1.0, Vr::Rho, "-1"),
        (|d| d.params.cd1 = 1.5, Vr::Cd1, "1.5"),
    ];
    for (edit, vr, x) in edits {
        let (mut i, log) = new(Kind::CoSimulation);
        let mut d = Damper::default();
        edit(&mut d);
        let bytes = state::encode(&snap(d), i.guid());
        assert_eq!(i.deserialize(&bytes, None), Err(Status::Error), "{vr:?}");
        let name = Damper::INFO.lookup(vr as u32).unwrap().name;
        assert!(
            log.last().contains(&format!(
                "parameter {name} = {x} is outside its allowed range"
            )),
            "{}",
            log.last()
        );
        assert_eq!(i.live_states(), 0);
    }
    // The unedited default is accepted.
    let (mut i, _) = new(Kind::CoSimulation);
    let bytes = state::encode(&snap(Damper::default()), i.guid());
    assert!(i.deserialize(&bytes, None).is_ok());
    assert_eq!(i.live_states(), 1);
}

/// fmi2SerializeFMUstate (section 2.1.8) writes fmi2SerializedFMUstateSize bytes into the
/// importer's buffer: a larger buffer gets the same bytes (the rest untouched), a smaller one
/// is fmi2Error. The number of live states follows fmi2GetFMUstate and fmi2FreeFMUstate.
#[test]
fn serialization_fills_a_large_enough_buffer_and_live_states_are_counted() {
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.live_states(), 0);
    let a = i.get_fmu_state(None).unwrap();
    let b = i.get_fmu_state(None).unwrap();
    assert_ne!(a, b);
    assert_eq!(i.live_states(), 2);
    let n = i.serialized_size(a).unwrap();
    let mut exact = vec![0u8; n];
    assert_eq!(i.serialize(a, &mut exact), Status::Ok);
    let mut large = vec![0xAAu8; n + 16];
    assert_eq!(i.serialize(a, &mut large), Status::Ok);
    assert_eq!(large[..n], exact[..]);
    assert!(large[n..].iter().all(|&x| x == 0xAA));
    let mut small = vec![0u8; n - 1];
    assert_eq!(i.serialize(a, &mut small), Status::Error);
    assert!(log.last().contains("too small"), "{}", log.last());
    let (mut i, _) = ready_kind(Kind::CoSimulation);
    let a = i.get_fmu_state(None).unwrap();
    let b = i.get_fmu_state(None).unwrap();
    assert_eq!(i.free_fmu_state(a), Status::Ok);
    assert_eq!(i.live_states(), 1);
    assert_eq!(i.free_fmu_state(b), Status::Ok);
    assert_eq!(i.live_states(), 0);
}

#[test]
fn the_sample_has_input_derivatives() {
    let m = sample().model;
    assert_eq!((m.ds, m.dv), ([1.0, 2.0], [3.0, -4.0]));
}

fn sample() -> Snapshot<Damper> {
    let mut model = Damper::default();
    model.s_rel = 0.01;
    model.v_rel = -0.3;
    model.set_input_derivatives([1.0, 2.0], [3.0, -4.0]);
    model.energy = 12.5;
    model.valve = -1;
    Snapshot {
        kind: Kind::CoSimulation,
        mode: Mode::StepComplete,
        time: 1.25,
        stop_time: Some(2.0),
        model,
    }
}

const G: &str = "{01234567-89ab-cdef-0123-456789abcdef}";

#[test]
fn round_trip_is_exact() {
    let s = sample();
    let b = encode(&s, G);
    assert_eq!(b.len(), size::<Damper>());
    assert_eq!(decode::<Damper>(&b, G).unwrap(), s);
}

#[test]
fn corrupt_short_and_foreign_blobs_are_rejected() {
    let b = encode(&sample(), G);
    for i in 0..b.len() {
        let mut c = b.clone();
        c[i] ^= 0x10;
        assert!(
            decode::<Damper>(&c, G).is_err(),
            "a flipped byte {i} was accepted"
        );
    }
    let n = size::<Damper>();
    assert!(decode::<Damper>(&b[..n - 1], G).is_err());
    assert!(decode::<Damper>(&[], G).is_err());
    assert!(decode::<Damper>(&vec![0u8; n], G).is_err());
    // A state of another build (another interface, so another GUID) is refused.
    let other = "{00000000-0000-0000-0000-000000000000}";
    assert!(decode::<Damper>(&b, other)
        .unwrap_err()
        .contains("belongs to an FMU with GUID"));
}
