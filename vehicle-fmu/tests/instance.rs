//! The quarter car through the generic FMI 2.0 instance of `fmi_layer::fmi2` (no FFI):
//! the calling sequence, FMU states, the Model Exchange time hook and directional derivatives
//! work for a second model as for the damper.

use fmi_layer::fmi2::{Instance, Kind, Status};
use quarter_car_body::QuarterCar;

const F: u32 = 1;
const A_S: u32 = 12;
const A_U: u32 = 26;
const X_S: u32 = 20;
const ROAD: u32 = 105;

fn initialized(kind: Kind, road: i32) -> Instance<QuarterCar> {
    let mut i = Instance::<QuarterCar>::new("qc", kind, None, false, None);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.set_integer(&[ROAD], &[road]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    i
}

fn x_s(i: &mut Instance<QuarterCar>) -> f64 {
    let mut out = [0.0];
    assert_eq!(i.get_real(&[X_S], &mut out), Status::Ok);
    out[0]
}

#[test]
fn fmu_state_rollback_and_serialization_are_bit_identical() {
    let mut i = initialized(Kind::CoSimulation, 1);
    let h = 1e-3;
    let mut t = 0.0;
    for _ in 0..40 {
        assert_eq!(i.set_real(&[F], &[50.0]), Status::Ok);
        assert_eq!(i.do_step(t, h), Status::Ok);
        t += h;
    }
    let s = i.get_fmu_state(None).unwrap();
    let n = i.serialized_size(s).unwrap();
    let mut bytes = vec![0u8; n];
    assert_eq!(i.serialize(s, &mut bytes), Status::Ok);
    let run = |i: &mut Instance<QuarterCar>, t0: f64| {
        let mut t = t0;
        for _ in 0..30 {
            assert_eq!(i.do_step(t, h), Status::Ok);
            t += h;
        }
        x_s(i)
    };
    let first = run(&mut i, t);
    assert!(first > 0.0, "the body rises on the bump");
    assert_eq!(i.set_fmu_state(s), Status::Ok);
    assert_eq!(run(&mut i, t).to_bits(), first.to_bits());
    let mut j = Instance::<QuarterCar>::new("other", Kind::CoSimulation, None, false, None);
    let s2 = j.deserialize(&bytes, None).unwrap();
    assert_eq!(j.set_fmu_state(s2), Status::Ok);
    assert_eq!(run(&mut j, t).to_bits(), first.to_bits());
}

#[test]
fn model_exchange_sees_the_time_of_fmi2_set_time() {
    // At rest on the bump at t = 0.05 s (u = -0.0024 m): only the tyre force acts,
    // der(v_u) = k_t*sqrt(h^2 - u^2)/m_u.
    let mut i = initialized(Kind::ModelExchange, 1);
    assert!(i.new_discrete_states().is_ok());
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(i.set_time(0.05), Status::Ok);
    let mut dx = [0.0; 4];
    assert_eq!(i.get_derivatives(&mut dx), Status::Ok);
    let u: f64 = -0.2524 + 5.0 * 0.05;
    let want = 160000.0 * (0.1524f64 * 0.1524 - u * u).sqrt() / 36.0;
    assert!((dx[3] - want).abs() < 1e-9 * want, "{} vs {want}", dx[3]);
    assert_eq!(&dx[..3], &[0.0, 0.0, 0.0]);
    // the wrong number of states is refused
    assert_eq!(i.get_derivatives(&mut [0.0; 3]), Status::Error);
}

#[test]
fn directional_derivatives_are_the_coefficients_of_eq_16() {
    let mut i = initialized(Kind::ModelExchange, 0);
    let mut out = [0.0; 2];
    assert_eq!(
        i.get_directional_derivative(&[A_S, A_U], &[F], &[1.0], &mut out),
        Status::Ok
    );
    assert_eq!(out, [-1.0 / 240.0, 1.0 / 36.0]);
    let mut out = [0.0; 1];
    assert_eq!(
        i.get_directional_derivative(&[A_U], &[22], &[1.0], &mut out),
        Status::Ok
    );
    assert_eq!(out[0], -(16000.0 + 160000.0) / 36.0);
}
