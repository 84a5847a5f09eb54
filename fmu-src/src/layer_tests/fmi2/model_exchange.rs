//! Model Exchange (section 3): event updates at the switch points, the continuous state energy,
//! fmi2CompletedIntegratorStep, fmi2SetTime, the hot paths of the stage calls, array lengths.
//!
//! Expected values are written out here from the FMI 2.0 standard and the paper's formulas,
//! never taken from the code under test (the layer's `machine.rs`, `state.rs`, `instance/`).

use super::test_support::{ready_kind, Collect, Instance};
use crate::model::damper::Damper;
use crate::variables::Vr;
use fmi_layer::fmi2::instance::Failure;
use fmi_layer::fmi2::machine::{Func, Kind, Status};
use fmi_layer::model::table::Start;
use fmi_layer::model::Model;

/// Model Exchange event updates at the switch points themselves (located exactly through the
/// event indicators, which are v_rel minus the switch point of the current valve position): a
/// closed valve opens at v_rel = v_open; an open one closes at v_rel = v_open*(1 - 1e-12), not
/// between; right after each update no indicator is 0 (docs: each then has the sign of the
/// new valve position). Both directions.
#[test]
fn me_event_updates_switch_exactly_at_the_switch_points() {
    let (mut i, _) = ready_kind(Kind::ModelExchange);
    let v = Vr::VRel as u32;
    let z = |i: &mut Instance| {
        let mut z = [0.0; 4];
        assert_eq!(i.get_event_indicators(&mut z), Status::Ok);
        [z[0], z[1]]
    };
    let valve = |i: &mut Instance| {
        let mut x = [9];
        assert_eq!(i.get_integer(&[Vr::Valve as u32], &mut x), Status::Ok);
        x[0]
    };
    // The value of v_rel (near `guess`) at which indicator `k` is exactly 0.
    let zero_at = |i: &mut Instance, k: usize, guess: f64| {
        let mut x = guess;
        for _ in 0..8 {
            assert_eq!(i.set_real(&[v], &[x]), Status::Ok);
            let zk = z(i)[k];
            if zk == 0.0 {
                return x;
            }
            x -= zk;
        }
        panic!("indicator {k} never exactly 0 near {guess}");
    };
    for (sign, k) in [(1.0, 0), (-1.0, 1)] {
        let open = sign as i32;
        assert_eq!(valve(&mut i), 0);
        let v_open = zero_at(&mut i, k, sign * 0.01);
        // Just below the opening point: stays closed.
        assert_eq!(i.set_real(&[v], &[v_open * (1.0 - 1e-14)]), Status::Ok);
        assert_eq!(i.new_discrete_states().map(|_| ()), Ok(()));
        assert_eq!(valve(&mut i), 0, "{sign}: below v_open");
        // At it: opens, and the indicator of the open valve is not 0.
        assert_eq!(i.set_real(&[v], &[v_open]), Status::Ok);
        assert!(i.new_discrete_states().is_ok());
        assert_eq!(valve(&mut i), open, "{sign}: at v_open");
        assert_ne!(z(&mut i)[k], 0.0);
        // Between the closing point and v_open: stays open.
        assert_eq!(i.set_real(&[v], &[v_open * (1.0 - 0.5e-12)]), Status::Ok);
        assert!(i.new_discrete_states().is_ok());
        assert_eq!(valve(&mut i), open, "{sign}: inside the hysteresis");
        let hold = zero_at(&mut i, k, v_open * (1.0 - 1e-12));
        assert!(
            ((v_open - hold) / v_open - 1e-12).abs() < 1e-15,
            "{hold} vs {v_open}"
        );
        assert!(i.new_discrete_states().is_ok());
        assert_eq!(valve(&mut i), 0, "{sign}: at the closing point");
        assert_ne!(z(&mut i)[k], 0.0);
        assert_eq!(i.set_real(&[v], &[0.0]), Status::Ok);
        assert!(i.new_discrete_states().is_ok());
    }
}

/// Model Exchange continuous states: energy is set and read back, a non-finite value is
/// refused, its derivative is lossPower.
#[test]
fn me_energy_state_is_set_checked_and_differentiated() {
    let (mut i, _) = ready_kind(Kind::ModelExchange);
    assert_eq!(i.set_real(&[Vr::VRel as u32], &[0.2]), Status::Ok);
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(i.set_continuous_states(&[2.5]), Status::Ok);
    let mut x = [0.0];
    assert_eq!(i.get_continuous_states(&mut x), Status::Ok);
    assert_eq!(x[0], 2.5);
    let mut e = [0.0];
    assert_eq!(i.get_real(&[Vr::Energy as u32], &mut e), Status::Ok);
    assert_eq!(e[0], 2.5);
    let mut dx = [0.0];
    assert_eq!(i.get_derivatives(&mut dx), Status::Ok);
    let mut loss = [0.0];
    assert_eq!(i.get_real(&[Vr::LossPower as u32], &mut loss), Status::Ok);
    assert_eq!(dx[0], loss[0]);
    assert!(loss[0] > 0.0);
    assert_eq!(i.set_continuous_states(&[f64::NAN]), Status::Error);
}

/// A table start value as f64.
fn start_of(vr: Vr) -> f64 {
    match Damper::INFO.lookup(vr as u32).unwrap().start {
        Some(Start::Real(x)) => x,
        Some(Start::Integer(n)) => f64::from(n),
        _ => unreachable!("{vr:?}"),
    }
}

/// (alpha, c, v_open) of the default parameters, from the paper: lambda and alpha of eqs. (9),
/// (10), c of eq. (3), the relief limit p12_limit = nu*k*xi/alpha of eq. (15), and the valve
/// opening velocity sqrt(p12_limit/c), where the closed-valve pressure c*v^2 reaches the limit.
fn closed_valve_constants() -> (f64, f64, f64) {
    let (cd1, cd2, n) = (start_of(Vr::Cd1), start_of(Vr::Cd2), start_of(Vr::N));
    let (a1, a2) = (start_of(Vr::A1), start_of(Vr::A2));
    let (ap, ar) = (start_of(Vr::AP), start_of(Vr::AR));
    let lambda = (cd1 / cd2).powi(2) * (n * a1 / a2).powi(2) * (ar / ap).powi(2);
    let alpha = ap + lambda * ar;
    let c = start_of(Vr::Rho) / (2.0 * n * n * cd1 * cd1) * (ap / a1).powi(2);
    let limit = start_of(Vr::Nu) * start_of(Vr::K) * start_of(Vr::XI) / alpha;
    (alpha, c, (limit / c).sqrt())
}

/// fmi2CompletedIntegratorStep (section 3.2.2): only in continuous-time mode; this FMU has no
/// step events (enterEventMode = fmi2False) and never asks to terminate.
#[test]
fn completed_integrator_step_answers_false_false_in_continuous_time_mode_only() {
    let (mut i, log) = ready_kind(Kind::ModelExchange);
    assert_eq!(
        i.completed_integrator_step(),
        Err(Status::Error),
        "event mode"
    );
    assert!(
        log.last()
            .starts_with("fmi2CompletedIntegratorStep: not allowed"),
        "{}",
        log.last()
    );
    let (mut i, _) = ready_kind(Kind::ModelExchange);
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(i.completed_integrator_step(), Ok((false, false)));
}

/// An initialized Model Exchange instance in continuous-time mode with a closed valve:
/// s_rel = 0.003 m, v_rel = 0.7 v_open.
fn me_in_continuous_time(logging: bool) -> (Instance, Collect, f64) {
    let (mut i, log) = ready_kind(Kind::ModelExchange);
    if logging {
        assert_eq!(
            i.set_debug_logging(true, &[Some("logCalls".into())]),
            Status::Ok
        );
    }
    assert!(i.new_discrete_states().is_ok());
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    let v = 0.7 * closed_valve_constants().2;
    assert_eq!(
        i.set_real(&[Vr::SRel as u32, Vr::VRel as u32], &[0.003, v]),
        Status::Ok
    );
    (i, log, v)
}

/// The hot paths of fmi2SetTime, fmi2GetDerivatives and fmi2GetEventIndicators (called by the
/// C functions before the general path): in continuous-time mode without call logging they
/// serve the call with the paper's values (der(energy) = lossPower = alpha*c*v^3 with the valve
/// closed, eqs. (3), (8), (13); the indicators v - v_open and v + v_open of the relief valves);
/// otherwise they decline and change nothing: with logCalls on (the call must be logged), after
/// fmi2Fatal (no call but fmi2FreeInstance is allowed, section 2.1.3), for a wrong array length,
/// for a non-finite time.
#[test]
fn model_exchange_hot_paths_serve_continuous_time_mode_and_decline_otherwise() {
    let (alpha, c, v_open) = closed_valve_constants();
    let (mut i, _, v) = me_in_continuous_time(false);
    assert!(i.try_set_time_hot(0.5));
    assert_eq!(i.time(), 0.5);
    assert!(!i.try_set_time_hot(f64::NAN));
    assert!(!i.try_set_time_hot(f64::INFINITY));
    assert_eq!(i.time(), 0.5);
    let mut dx = [f64::NAN];
    assert!(i.try_get_derivatives_hot(&mut dx));
    let want = alpha * c * v * v * v;
    assert!((dx[0] - want).abs() <= 1e-12 * want, "{} vs {want}", dx[0]);
    let mut z = [f64::NAN; 4];
    assert!(i.try_get_event_indicators_hot(&mut z));
    // The valves' two, then the end stops' two (constant 1 without stops).
    for (got, want) in z.into_iter().zip([v - v_open, v + v_open, 1.0, 1.0]) {
        assert!((got - want).abs() <= 1e-12 * want.abs(), "{z:?}");
    }
    // Wrong lengths: declined, nothing written.
    let mut dx2 = [f64::NAN; 2];
    assert!(!i.try_get_derivatives_hot(&mut dx2));
    let mut z3 = [f64::NAN; 5];
    assert!(!i.try_get_event_indicators_hot(&mut z3));
    let mut z1 = [f64::NAN; 3];
    assert!(!i.try_get_event_indicators_hot(&mut z1));
    assert!(dx2.iter().chain(&z3).chain(&z1).all(|x| x.is_nan()));
    // logCalls on, and after fmi2Fatal: declined, nothing changed.
    let (mut logged, _, _) = me_in_continuous_time(true);
    let (mut fatal, _, _) = me_in_continuous_time(false);
    let fatal_failure = Failure {
        status: Status::Fatal,
        message: "x".into(),
    };
    assert_eq!(fatal.fail(Func::GetReal, fatal_failure), Status::Fatal);
    for (what, i) in [("logCalls", &mut logged), ("Fatal", &mut fatal)] {
        assert!(!i.try_set_time_hot(0.5), "{what}");
        assert_eq!(i.time(), 0.0, "{what}");
        let mut dx = [f64::NAN];
        assert!(!i.try_get_derivatives_hot(&mut dx), "{what}");
        let mut z = [f64::NAN; 4];
        assert!(!i.try_get_event_indicators_hot(&mut z), "{what}");
        assert!(dx.iter().chain(&z).all(|x| x.is_nan()), "{what}");
    }
}

/// fmi2SetTime (section 3.2.1) by the general path: a finite time is set (and the outputs then
/// belong to it), a non-finite one is fmi2Error.
#[test]
fn set_time_sets_a_finite_time_and_refuses_a_non_finite_one() {
    let (mut i, _) = ready_kind(Kind::ModelExchange);
    assert_eq!(i.set_time(0.75), Status::Ok);
    assert_eq!(i.time(), 0.75);
    let (mut i, log) = ready_kind(Kind::ModelExchange);
    assert_eq!(i.set_time(f64::NAN), Status::Error);
    assert!(
        log.last().contains("time = NaN must be finite"),
        "{}",
        log.last()
    );
    assert_eq!(i.time(), 0.0);
}

/// Array lengths of the Model Exchange functions (section 3.2.2): nx is the number of
/// continuous states, ni the number of event indicators of the XML; the message says which.
#[test]
fn a_wrong_array_length_names_the_states_or_the_indicators() {
    let (mut i, log) = ready_kind(Kind::ModelExchange);
    assert_eq!(i.get_derivatives(&mut [0.0; 2]), Status::Error);
    assert!(
        log.last()
            .contains("nx = 2, but the model has 1 continuous states"),
        "{}",
        log.last()
    );
    let (mut i, log) = ready_kind(Kind::ModelExchange);
    assert_eq!(i.get_event_indicators(&mut [0.0; 3]), Status::Error);
    assert!(
        log.last()
            .contains("ni = 3, but the model has 4 event indicators"),
        "{}",
        log.last()
    );
}
