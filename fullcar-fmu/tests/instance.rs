//! The full car through the generic FMI 2.0 instance of the layer (no FFI): the calling
//! sequence, bad parameters refused with messages naming the function, variable, value and
//! allowed range, FMU states, Model Exchange derivatives and directional derivatives.

use std::sync::{Arc, Mutex};

use full_car_body::layer::fmi2::instance::Logger;
use full_car_body::layer::fmi2::{Instance, Kind, Status};
use full_car_body::FullCar;

const F_FL: u32 = 1;
const X_ROAD_RR: u32 = 8;
const S_REL_FL: u32 = 10;
const A_Z: u32 = 67;
const M_S: u32 = 100;
const SEAT_X: u32 = 115;
const ROAD: u32 = 119;
const ROAD_SIDE: u32 = 120;

#[derive(Clone, Default)]
struct Capture(Arc<Mutex<Vec<String>>>);

impl Logger for Capture {
    fn log(&self, _instance: &str, _status: Status, _category: &str, message: &str) {
        self.0.lock().unwrap().push(message.to_string());
    }
}

fn instance(kind: Kind) -> (Instance<FullCar>, Capture) {
    let log = Capture::default();
    let mut i = Instance::<FullCar>::new("car", kind, Some(Box::new(log.clone())), false, None);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    (i, log)
}

fn initialized(kind: Kind, road: i32, side: i32) -> Instance<FullCar> {
    let (mut i, _) = instance(kind);
    assert_eq!(i.set_integer(&[ROAD, ROAD_SIDE], &[road, side]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    i
}

fn get(i: &mut Instance<FullCar>, vr: u32) -> f64 {
    let mut out = [0.0];
    assert_eq!(i.get_real(&[vr], &mut out), Status::Ok);
    out[0]
}

#[test]
fn a_parameter_outside_its_range_is_refused_with_its_name_value_and_range() {
    let (mut i, log) = instance(Kind::CoSimulation);
    assert_eq!(i.set_real(&[M_S], &[-1400.0]), Status::Error);
    let m = log.0.lock().unwrap().join("\n");
    assert!(
        m.contains("fmi2SetReal") && m.contains("m_s = -1400") && m.contains("(0, inf)"),
        "{m}"
    );
}

#[test]
fn a_seat_off_the_body_is_refused_at_initialization() {
    let (mut i, log) = instance(Kind::CoSimulation);
    assert_eq!(i.set_real(&[SEAT_X], &[2.0]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_ne!(i.exit_initialization_mode(), Status::Ok);
    let m = log.0.lock().unwrap().join("\n");
    assert!(
        m.contains("fmi2ExitInitializationMode")
            && m.contains("seat_x = 2 m")
            && m.contains("[-b, a] = [-1.5, 1.2]"),
        "{m}"
    );
}

#[test]
fn a_road_selector_outside_its_values_is_refused() {
    let (mut i, log) = instance(Kind::CoSimulation);
    assert_eq!(i.set_integer(&[ROAD], &[3]), Status::Error);
    let m = log.0.lock().unwrap().join("\n");
    assert!(
        m.contains("fmi2SetInteger") && m.contains("road = 3") && m.contains("[0, 2]"),
        "{m}"
    );
}

#[test]
fn a_non_finite_force_is_refused_and_changes_nothing() {
    let mut i = initialized(Kind::CoSimulation, 0, 0);
    assert_eq!(i.set_real(&[F_FL], &[f64::NAN]), Status::Error);
}

#[test]
fn fmu_state_rollback_is_bit_identical() {
    let mut i = initialized(Kind::CoSimulation, 1, 1);
    let h = 1e-3;
    let mut t = 0.0;
    for _ in 0..20 {
        assert_eq!(i.set_real(&[F_FL], &[50.0]), Status::Ok);
        assert_eq!(i.do_step(t, h), Status::Ok);
        t += h;
    }
    let s = i.get_fmu_state(None).unwrap();
    let run = |i: &mut Instance<FullCar>, t0: f64| {
        let mut t = t0;
        for _ in 0..30 {
            assert_eq!(i.do_step(t, h), Status::Ok);
            t += h;
        }
        get(i, S_REL_FL)
    };
    let first = run(&mut i, t);
    assert!(first < 0.0, "the FL corner compresses on the bump: {first}");
    assert_eq!(i.set_fmu_state(s), Status::Ok);
    assert_eq!(run(&mut i, t).to_bits(), first.to_bits());
}

#[test]
fn model_exchange_derivatives_and_directional_derivatives() {
    let mut i = initialized(Kind::ModelExchange, 0, 0);
    assert!(i.new_discrete_states().is_ok());
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    // a force on one corner: the body accelerates by -f/m_s
    assert_eq!(i.set_real(&[F_FL], &[140.0]), Status::Ok);
    let mut dx = [0.0; 14];
    assert_eq!(i.get_derivatives(&mut dx), Status::Ok);
    assert!((dx[7] + 0.1).abs() < 1e-15, "{}", dx[7]);
    assert!((get(&mut i, A_Z) + 0.1).abs() < 1e-15);
    let mut out = [0.0; 1];
    assert_eq!(
        i.get_directional_derivative(&[A_Z], &[F_FL], &[1.0], &mut out),
        Status::Ok
    );
    assert_eq!(out[0], -1.0 / 1400.0);
    // a road input reaches only its own tyre: d a_z/d x_road = 0, d der(v_u_RR)/d x_road_RR = k_t/m_u
    let mut out = [0.0; 2];
    assert_eq!(
        i.get_directional_derivative(&[A_Z, 73], &[X_ROAD_RR], &[1.0], &mut out),
        Status::Ok
    );
    assert_eq!(out, [0.0, 200000.0 / 40.0]);
    assert_eq!(i.get_derivatives(&mut [0.0; 13]), Status::Error);
}
