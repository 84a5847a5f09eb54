//! Unit tests of the FMU-state bytes (`fmi_layer::fmi2::state`) with the damper as the model.

use crate::model::damper::Damper;
use fmi_layer::fmi2::machine::{Kind, Mode};
use fmi_layer::fmi2::state::{decode, encode, size, Snapshot};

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
