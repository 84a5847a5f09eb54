//! What an instance is made with: fmi2Instantiate's name and resource location,
//! fmi2SetupExperiment's checks, the GUID (the FNV-1a-128 fingerprint of the interface), the
//! percent-decoding of resource URIs (RFC 3986).
//!
//! Expected values are written out here from the FMI 2.0 standard and the paper's formulas,
//! never taken from the code under test (the layer's `machine.rs`, `state.rs`, `instance/`).

use super::test_support::{new, Instance};
use crate::model::damper::Damper;
use fmi_layer::fmi2::instance::{guid, CS_CAPABILITIES, ME_CAPABILITIES};
use fmi_layer::fmi2::machine::{Kind, Status};
use fmi_layer::model::Model;

/// RFC 3986 (2.1): percent-encodings are case-insensitive in their hex digits; importers send
/// both cases.
#[test]
fn percent_decoding_accepts_lower_and_upper_case_hex() {
    use fmi_layer::fmi2::uri::{file_uri_to_path, percent_decode};
    assert_eq!(
        file_uri_to_path("file:///tmp/%c3%a9%2f%7e").as_deref(),
        Some("/tmp/é/~")
    );
    assert_eq!(percent_decode("%C3%A9%2F%7E").as_deref(), Some("é/~"));
    assert_eq!(percent_decode("%fa%FB").as_deref(), None, "not UTF-8");
    assert_eq!(percent_decode("%41%62%7a").as_deref(), Some("Abz"));
    assert_eq!(percent_decode("%g1"), None);
}

/// The instance keeps what fmi2Instantiate (instanceName, fmuResourceLocation) and
/// fmi2SetupExperiment (startTime, stopTime if stopTimeDefined) gave it (sections 2.1.5, 2.1.6).
#[test]
fn the_instance_keeps_its_name_resource_location_and_experiment() {
    let mut i = Instance::new(
        "front left damper",
        Kind::CoSimulation,
        None,
        false,
        Some("file:///opt/fmu/resources/".into()),
    );
    assert_eq!(i.name(), "front left damper");
    assert_eq!(i.resource_location(), Some("file:///opt/fmu/resources/"));
    assert_eq!(i.stop_time(), None);
    assert_eq!(i.setup_experiment(Some(1e-6), 0.25, Some(2.5)), Status::Ok);
    assert_eq!((i.time(), i.stop_time()), (0.25, Some(2.5)));
    let i = Instance::new("x", Kind::ModelExchange, None, false, None);
    assert_eq!(i.resource_location(), None);
}

/// fmi2SetupExperiment (section 2.1.6): tolerance is a relative tolerance (finite, > 0);
/// stopTime ends the experiment that starts at startTime (finite, >= startTime). A bad
/// argument is fmi2Error with the argument named; startTime = stopTime is allowed.
#[test]
fn setup_experiment_checks_tolerance_and_stop_time() {
    for (tol, start, stop, ok, name) in [
        (Some(1e-6), 0.0, Some(1.0), true, ""),
        (Some(1e-300), 0.0, Some(0.0), true, ""),
        (Some(0.0), 0.0, None, false, "tolerance"),
        (Some(-1e-6), 0.0, None, false, "tolerance"),
        (Some(f64::NAN), 0.0, None, false, "tolerance"),
        (Some(f64::INFINITY), 0.0, None, false, "tolerance"),
        (None, 1.0, Some(0.5), false, "stopTime"),
        (None, 1.0, Some(f64::INFINITY), false, "stopTime"),
        (None, f64::NAN, None, false, "startTime"),
    ] {
        let (mut i, log) = new(Kind::CoSimulation);
        let want = if ok { Status::Ok } else { Status::Error };
        assert_eq!(
            i.setup_experiment(tol, start, stop),
            want,
            "{tol:?} {start} {stop:?}"
        );
        if !ok {
            assert!(
                log.last().starts_with("fmi2SetupExperiment: ") && log.last().contains(name),
                "{}",
                log.last()
            );
        }
    }
}

/// FNV-1a, 128 bits (offset basis and prime of the published FNV parameters).
fn fnv1a_128(bytes: &[u8]) -> u128 {
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for &b in bytes {
        h ^= u128::from(b);
        h = h.wrapping_mul((1u128 << 88) + 0x13b);
    }
    h
}

/// The GUID (section 2.2.1, attribute guid: a fingerprint of the XML's content, the same in the
/// XML and the binary) is the FNV-1a-128 hash of the variable table's interface text and the
/// capability flags of both interfaces, written as a GUID {8-4-4-4-12} in lower-case hex; each
/// instance carries it.
#[test]
fn the_guid_is_the_fnv1a_128_fingerprint_of_the_interface() {
    assert_eq!(fnv1a_128(b""), 0x6c62272e07bb014262b821756295c58d);
    assert_eq!(fnv1a_128(b"a"), 0xd228cb696f1a8caf78912b704e4a8964);
    let mut extra = String::from("fmi2\n");
    for (pre, caps) in [("cs", CS_CAPABILITIES), ("me", ME_CAPABILITIES)] {
        for (name, on) in caps {
            extra += &format!("{pre}.{name}={on}\n");
        }
    }
    let text = fmi_layer::model::table::interface_text(Damper::INFO, &extra);
    let h = format!("{:032x}", fnv1a_128(text.as_bytes()));
    let want = format!(
        "{{{}-{}-{}-{}-{}}}",
        &h[..8],
        &h[8..12],
        &h[12..16],
        &h[16..20],
        &h[20..]
    );
    assert_eq!(guid::<Damper>(), want);
    let (i, _) = new(Kind::ModelExchange);
    assert_eq!(i.guid(), want);
}
