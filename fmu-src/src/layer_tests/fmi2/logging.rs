//! Logging (section 2.1.5): fmi2Instantiate's loggingOn, fmi2SetDebugLogging with and without
//! categories, logCalls on the hot paths, and the valve events with their direction, velocity and
//! limit.
//!
//! Expected values are written out here from the FMI 2.0 standard and the paper's formulas,
//! never taken from the code under test (the layer's `machine.rs`, `state.rs`, `instance/`).

use super::test_support::tunable;
use super::test_support::{ready_kind, Collect, Instance};
use crate::variables::Vr;
use fmi_layer::fmi2::machine::{Kind, Status};

/// With the category logCalls on, every call is logged, the hot paths (inputs, fmi2DoStep,
/// outputs after initialization) included.
#[test]
fn log_calls_logs_the_hot_path_calls_too() {
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(
        i.set_debug_logging(true, &[Some("logCalls".into())]),
        Status::Ok
    );
    let calls = |log: &Collect| -> Vec<String> {
        log.0
            .lock()
            .unwrap()
            .iter()
            .filter(|(_, c, _)| c == "logCalls")
            .map(|(_, _, m)| m.clone())
            .collect()
    };
    let n0 = calls(&log).len();
    assert_eq!(
        i.set_real(&[Vr::SRel as u32, Vr::VRel as u32], &[0.01, 0.2]),
        Status::Ok
    );
    assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
    let mut f = [0.0];
    assert_eq!(i.get_real(&[Vr::F as u32], &mut f), Status::Ok);
    assert_eq!(
        calls(&log)[n0..],
        ["fmi2SetReal", "fmi2DoStep", "fmi2GetReal"].map(String::from)
    );
    // Also with logCalls as the only category on (the status categories switched off).
    let status = ["logStatusWarning", "logStatusError", "logStatusFatal"].map(|c| Some(c.into()));
    assert_eq!(i.set_debug_logging(false, &status), Status::Ok);
    let n1 = calls(&log).len();
    assert_eq!(i.set_real(&[Vr::VRel as u32], &[0.1]), Status::Ok);
    assert_eq!(i.do_step(0.01, 0.01), Status::Ok);
    assert_eq!(i.get_real(&[Vr::F as u32], &mut f), Status::Ok);
    assert_eq!(
        calls(&log)[n1..],
        ["fmi2SetReal", "fmi2DoStep", "fmi2GetReal"].map(String::from)
    );
}

/// With logValveEvents on, each opening and closing of a relief valve is logged with its
/// direction, the velocity and, on opening, p12 at the limit (eq. 15).
#[test]
fn valve_events_are_logged_with_direction_velocity_and_limit() {
    let log = Collect::default();
    let mut i = Instance::new(
        "t",
        Kind::CoSimulation,
        Some(Box::new(log.clone())),
        false,
        None,
    );
    assert_eq!(
        i.set_debug_logging(true, &[Some("logValveEvents".into())]),
        Status::Ok
    );
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let mut limit = [0.0];
    assert_eq!(i.get_real(&[Vr::P12Limit as u32], &mut limit), Status::Ok);
    let v = Vr::VRel as u32;
    let events = |log: &Collect| -> Vec<String> {
        log.0
            .lock()
            .unwrap()
            .iter()
            .filter(|(_, c, _)| c == "logValveEvents")
            .map(|(_, _, m)| m.clone())
            .collect()
    };
    assert_eq!(i.set_real(&[v], &[0.5]), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.25), Status::Ok);
    assert_eq!(i.set_real(&[v], &[-0.5]), Status::Ok);
    assert_eq!(i.set_real(&[v], &[0.0]), Status::Ok);
    let l = limit[0];
    assert_eq!(
        events(&log),
        [
            format!("t = 0 s: rebound relief valve opened (v_rel = 0.5 m/s, p12 = {l} Pa = limit {l} Pa)"),
            "t = 0.25 s: rebound relief valve closed (v_rel = -0.5 m/s)".to_string(),
            format!("t = 0.25 s: compression relief valve opened (v_rel = -0.5 m/s, p12 = {} Pa = limit {l} Pa)", -l),
            "t = 0.25 s: compression relief valve closed (v_rel = 0 m/s)".to_string(),
        ]
    );
}

/// The categories (and messages) logged by a session that exercises every debug category of
/// the FMU: calls (logCalls), a tunable parameter changed between steps (logTunableChanges) and
/// a relief valve opening (logValveEvents), in an initialized Co-Simulation instance.
fn debug_categories_logged(i: &mut Instance, log: &Collect) -> Vec<String> {
    let (sv, vv) = (Vr::SRel as u32, Vr::VRel as u32);
    // The valve closed (no message kept), then a change of the tunable parameter and an
    // opening of the rebound valve (far above its opening velocity of about 0.01 m/s).
    assert_eq!(i.set_real(&[sv, vv], &[0.01, 0.0]), Status::Ok);
    let t = tunable();
    let mut x = [0.0];
    assert_eq!(i.get_real(&[t.vr], &mut x), Status::Ok);
    let x = x[0] * 1.001;
    assert!(t.range.contains(x));
    let n0 = log.0.lock().unwrap().len();
    assert_eq!(i.set_real(&[t.vr], &[x]), Status::Ok);
    assert_eq!(i.set_real(&[sv, vv], &[0.01, 0.5]), Status::Ok);
    let now = i.time();
    assert_eq!(i.do_step(now, 0.01), Status::Ok);
    let mut cats: Vec<String> = log.0.lock().unwrap()[n0..]
        .iter()
        .map(|(_, c, _)| c.clone())
        .collect();
    cats.sort();
    cats.dedup();
    cats
}

const DEBUG_CATEGORIES: [&str; 3] = ["logCalls", "logTunableChanges", "logValveEvents"];

/// fmi2Instantiate (section 2.1.5): loggingOn = fmi2True enables debug logging, i.e. every
/// debug category of the XML (logValveEvents, logCalls, logTunableChanges); fmi2False disables
/// it. fmi2SetDebugLogging with nCategories = 0 applies loggingOn to all of them. (Messages of
/// calls that fail are logged in both cases: the status categories, the FMU's choice.)
#[test]
fn logging_on_enables_every_debug_category_and_n_categories_zero_all_of_them() {
    for logging_on in [true, false] {
        let log = Collect::default();
        let mut i = Instance::new(
            "t",
            Kind::CoSimulation,
            Some(Box::new(log.clone())),
            logging_on,
            None,
        );
        assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        let got = debug_categories_logged(&mut i, &log);
        let want: &[&str] = if logging_on { &DEBUG_CATEGORIES } else { &[] };
        assert_eq!(got, want, "loggingOn = {logging_on}");
        // nCategories = 0: the opposite for all categories.
        assert_eq!(i.set_debug_logging(!logging_on, &[]), Status::Ok);
        let got = debug_categories_logged(&mut i, &log);
        let want: &[&str] = if logging_on { &[] } else { &DEBUG_CATEGORIES };
        assert_eq!(got, want, "fmi2SetDebugLogging({}, 0)", !logging_on);
    }
}

/// fmi2SetDebugLogging (section 2.1.5) with categories: loggingOn switches exactly the listed
/// categories on or off; logAll (the XML: "All of the above") every one, the status categories
/// included: with logAll off not even a failing call is logged.
#[test]
fn set_debug_logging_switches_the_listed_categories_and_log_all() {
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    let all = [Some("logAll".to_string())];
    assert_eq!(i.set_debug_logging(true, &all), Status::Ok);
    assert_eq!(debug_categories_logged(&mut i, &log), DEBUG_CATEGORIES);
    // Each debug category off on its own: only the other two remain.
    for off in DEBUG_CATEGORIES {
        assert_eq!(i.set_debug_logging(true, &all), Status::Ok);
        assert_eq!(i.set_debug_logging(false, &[Some(off.into())]), Status::Ok);
        let want: Vec<&str> = DEBUG_CATEGORIES.into_iter().filter(|c| *c != off).collect();
        assert_eq!(debug_categories_logged(&mut i, &log), want, "{off} off");
    }
    // logAll off: nothing at all, not the message of a failing call either.
    assert_eq!(i.set_debug_logging(false, &all), Status::Ok);
    assert!(debug_categories_logged(&mut i, &log).is_empty());
    let n = log.0.lock().unwrap().len();
    let mut x = [0];
    assert_eq!(i.get_integer(&[Vr::F as u32], &mut x), Status::Error);
    assert_eq!(log.0.lock().unwrap().len(), n, "logged with logAll off");
    // The status categories on their own again: the failure is logged under its status.
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.set_debug_logging(false, &all), Status::Ok);
    assert_eq!(
        i.set_debug_logging(true, &[Some("logStatusError".into())]),
        Status::Ok
    );
    assert_eq!(i.get_integer(&[Vr::F as u32], &mut x), Status::Error);
    let last = log.0.lock().unwrap().last().cloned().unwrap();
    assert_eq!(last.1, "logStatusError");
}

/// The hot paths skip the call wrapper only when nothing they cannot log is switched on: with
/// exactly logCalls and logValveEvents on (and the status categories off) every call is still
/// logged (logCalls: "Every FMI function call").
#[test]
fn calls_are_logged_with_only_the_call_and_event_categories_on() {
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(
        i.set_debug_logging(false, &[Some("logAll".into())]),
        Status::Ok
    );
    let on = [Some("logCalls".into()), Some("logValveEvents".into())];
    assert_eq!(i.set_debug_logging(true, &on), Status::Ok);
    let n0 = log.0.lock().unwrap().len();
    assert_eq!(
        i.set_real(&[Vr::SRel as u32, Vr::VRel as u32], &[0.01, 0.001]),
        Status::Ok
    );
    assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
    let mut f = [0.0];
    assert_eq!(i.get_real(&[Vr::F as u32], &mut f), Status::Ok);
    let calls: Vec<String> = log.0.lock().unwrap()[n0..]
        .iter()
        .filter(|(_, c, _)| c == "logCalls")
        .map(|(_, _, m)| m.clone())
        .collect();
    assert_eq!(calls, ["fmi2SetReal", "fmi2DoStep", "fmi2GetReal"]);
    // fmi2FreeInstance is a call too.
    i.free();
    assert_eq!(log.last(), "fmi2FreeInstance");
}

/// Each debug category switched on alone (every other category off, the status categories
/// too) gets its messages: fmi2SetDebugLogging enables exactly the categories listed.
#[test]
fn each_debug_category_alone_gets_its_messages() {
    for only in DEBUG_CATEGORIES {
        let (mut i, log) = ready_kind(Kind::CoSimulation);
        assert_eq!(
            i.set_debug_logging(false, &[Some("logAll".into())]),
            Status::Ok
        );
        assert_eq!(i.set_debug_logging(true, &[Some(only.into())]), Status::Ok);
        assert_eq!(
            debug_categories_logged(&mut i, &log),
            [only],
            "{only} alone"
        );
    }
}
