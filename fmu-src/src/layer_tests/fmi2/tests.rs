//! Unit tests of the FMI 2.0 layer over the damper: both state machines, transactional setters,
//! FMU states, derivatives, Model Exchange events. Expected values are written out from the
//! paper's formulas here, not taken from the physics module.

use super::test_support::{new, ready_kind, Collect, Instance};
use crate::physics::{Derived, Params};
use crate::variables::Vr;
use fmi_layer::fmi2::machine::{Func, Kind, Mode, Status};

fn ready() -> (Instance, Collect) {
    ready_kind(Kind::CoSimulation)
}

/// An initialized instance with eq. (11) as printed (`reliefSplit = false`; the default is the
/// split form of docs/model.md D7).
fn ready_eq11_kind(kind: Kind) -> (Instance, Collect) {
    let (mut i, log) = new(kind);
    assert_eq!(
        i.set_boolean(&[Vr::ReliefSplit as u32], &[false]),
        Status::Ok
    );
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    (i, log)
}

fn ready_eq11() -> (Instance, Collect) {
    ready_eq11_kind(Kind::CoSimulation)
}

/// The split form's damping force with a relief valve open (docs/model.md D7), written out:
/// A_P·(p12)_o·sgn(v) + A_R·λ·c·v|v| with λ = 4·(A_R/A_P)² for the defaults (n = 2, a1 = a2).
fn split_open_damping(v: f64) -> f64 {
    let (ap, ar) = (2.513e-3, 3.1416e-4);
    let (_, c, limit, _) = paper();
    let lambda = 4.0 * (ar / ap) * (ar / ap);
    ap * limit * v.signum() + ar * lambda * c * v * v.abs()
}

fn get(i: &mut Instance, vr: Vr) -> f64 {
    let mut x = [f64::NAN];
    assert_eq!(i.get_real(&[vr as u32], &mut x), Status::Ok);
    x[0]
}

fn valve(i: &mut Instance) -> i32 {
    let mut x = [99];
    assert_eq!(i.get_integer(&[Vr::Valve as u32], &mut x), Status::Ok);
    x[0]
}

/// The paper's formulas with the default parameters, written out again: (alpha, c, limit,
/// v_open) of eqs. (3), (9), (10), (15), and the gas force of eqs. (5), (7).
fn paper() -> (f64, f64, f64, f64) {
    let (rho, cd1, ap, ar, a1, n) = (797.18, 0.7, 2.513e-3, 3.1416e-4, 3.1416e-6, 2.0);
    let lambda = (n * a1 / a1) * (n * a1 / a1) * (ar / ap) * (ar / ap);
    let alpha = ap + lambda * ar;
    let limit = 16000.0 * 1.86e-3 / alpha;
    let c = rho / (2.0 * n * n * cd1 * cd1) * (ap / a1) * (ap / a1);
    (alpha, c, limit, (limit / c).sqrt())
}

fn gas_force(s: f64) -> f64 {
    let (v0, ar, p0, gamma) = (1.9e-4, 3.1416e-4, 13.7e5, 1.4f64);
    let vol = v0 + ar * s;
    let p30 = -((vol.powf(gamma) - v0.powf(gamma)) / vol.powf(gamma)) * p0;
    -p30 * ar
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}
#[test]
fn outputs_are_direct_feedthrough() {
    let (alpha, c, limit, v_open) = paper();
    // Closed valve: f = f_gas + alpha c v|v|; open: f = f_gas + alpha limit sgn(v) (eq. 11 as
    // printed), f_gas + A_P limit sgn(v) + A_R lambda c v|v| (the split form, the default).
    for split in [true, false] {
        let (mut i, _) = if split { ready() } else { ready_eq11() };
        for (s, v) in [(0.01, 0.005), (-0.02, -0.003), (0.01, 0.05), (0.0, -0.2)] {
            assert_eq!(i.set_real(&[1, 2], &[s, v]), Status::Ok);
            let damp = if v.abs() < v_open {
                alpha * c * v * v.abs()
            } else if split {
                split_open_damping(v)
            } else {
                alpha * limit * v.signum()
            };
            let f = get(&mut i, Vr::F);
            assert!(rel(f, gas_force(s) + damp) < 1e-12, "{split} {s} {v}: {f}");
        }
    }
}

#[test]
fn a_rejected_value_changes_nothing_and_reset_recovers() {
    let (mut i, log) = ready();
    assert_eq!(i.set_real(&[1, 2], &[0.01, 0.02]), Status::Ok);
    let f = get(&mut i, Vr::F);
    assert_eq!(i.set_real(&[2, 1], &[0.5, -10.0]), Status::Error);
    assert_eq!(i.mode(), Mode::Error);
    let msgs = log.0.lock().unwrap().clone();
    let last = &msgs.last().unwrap().2;
    assert!(
        last.contains("fmi2SetReal") && last.contains("s_rel") && last.contains("allowed range"),
        "{last}"
    );
    assert_eq!(i.model().v_rel, 0.02, "the batch is all or nothing");
    assert_eq!(get(&mut i, Vr::F), f);
    assert_eq!(
        i.do_step(0.0, 0.1),
        Status::Error,
        "only the calls the standard allows after fmi2Error"
    );
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.mode(), Mode::Instantiated);
}

#[test]
fn parameters_are_checked_when_set_and_at_exit_initialization() {
    let log = Collect::default();
    let mut i = Instance::new(
        "t",
        Kind::CoSimulation,
        Some(Box::new(log.clone())),
        false,
        None,
    );
    assert_eq!(i.set_real(&[Vr::Cd1 as u32], &[1.5]), Status::Error);
    assert!(log.last().contains("(0, 1]"));
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.set_real(&[Vr::AR as u32], &[0.01]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Error);
    assert!(log.last().contains("A_R"));
}

#[test]
fn state_round_trip_is_bit_identical() {
    let (mut i, _) = ready();
    assert_eq!(i.set_real(&[1, 2], &[0.01, 0.3]), Status::Ok);
    let h = i.get_fmu_state(None).unwrap();
    assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
    let e1 = get(&mut i, Vr::Energy);
    assert_eq!(i.set_fmu_state(h), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
    assert_eq!(get(&mut i, Vr::Energy).to_bits(), e1.to_bits());
    assert_eq!(i.free_fmu_state(h), Status::Ok);
    assert_eq!(i.set_fmu_state(h), Status::Error);
}

#[test]
fn directional_derivatives_vanish_in_v_rel_while_the_valve_limits() {
    // In the split form (the default) only the foot orifice's term is left:
    // d(A_R lambda c v|v|)/dv = 2 A_R lambda c |v| with lambda = 4 (A_R/A_P)^2.
    let (mut i, _) = ready();
    let mut out = [f64::NAN; 2];
    assert_eq!(i.set_real(&[1, 2], &[0.0, 0.5]), Status::Ok);
    let st =
        i.get_directional_derivative(&[Vr::F as u32, Vr::FDamp as u32], &[2], &[1.0], &mut out);
    assert_eq!(st, Status::Ok);
    let (_, c, _, _) = paper();
    let (ap, ar) = (2.513e-3, 3.1416e-4);
    let foot = 2.0 * ar * 4.0 * (ar / ap) * (ar / ap) * c * 0.5;
    assert!(
        rel(out[0], foot) < 1e-12 && rel(out[1], foot) < 1e-12,
        "{out:?}"
    );
    // Eq. (11) as printed: the force is flat in v_rel while a valve is open.
    let (mut i, _) = ready_eq11();
    assert_eq!(i.set_real(&[1, 2], &[0.0, 0.5]), Status::Ok);
    let st =
        i.get_directional_derivative(&[Vr::F as u32, Vr::FDamp as u32], &[2], &[1.0], &mut out);
    assert_eq!(st, Status::Ok);
    assert_eq!(out, [0.0, 0.0]);
    // Closed valve: d(alpha c v|v|)/dv = 2 alpha c |v|, written out from eq. (3), (8).
    let d = Derived::new(&Params::default());
    assert_eq!(i.set_real(&[2], &[-0.004]), Status::Ok);
    assert_eq!(
        i.get_directional_derivative(&[Vr::FDamp as u32], &[2], &[1.0], &mut out[..1]),
        Status::Ok
    );
    let exact = 2.0 * d.alpha * d.c_p12 * 0.004;
    assert!((out[0] - exact).abs() <= 1e-12 * exact);
}

#[test]
fn interpolated_inputs_integrate_energy_and_follow_their_polynomial() {
    let (mut i, _) = ready();
    let p = Params {
        relief: false,
        ..Params::default()
    };
    let d = Derived::new(&p);
    assert_eq!(
        i.set_boolean(&[Vr::Relief as u32], &[false]),
        Status::Error,
        "fixed after init"
    );
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.set_boolean(&[Vr::Relief as u32], &[false]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    // v(t) = a t from 0: energy = alpha c a^3 h^4 / 4.
    let (a, h) = (3.0, 0.05);
    assert_eq!(i.set_real_input_derivatives(&[2], &[1], &[a]), Status::Ok);
    assert_eq!(i.do_step(0.0, h), Status::Ok);
    let e = get(&mut i, Vr::Energy);
    let exact = d.alpha * d.c_p12 * a.powi(3) * h.powi(4) / 4.0;
    assert!((e - exact).abs() <= 1e-12 * exact, "{e} vs {exact}");
    assert!((get(&mut i, Vr::VRel) - a * h).abs() < 1e-15);
    // d(energy)/dt = lossPower; df_damp/dt = 2 alpha c |v| a.
    let mut der = [f64::NAN; 2];
    let st =
        i.get_real_output_derivatives(&[Vr::Energy as u32, Vr::FDamp as u32], &[1, 1], &mut der);
    assert_eq!(st, Status::Ok);
    let v = a * h;
    assert!((der[0] - d.alpha * d.c_p12 * v.powi(3)).abs() <= 1e-12 * der[0].abs());
    assert!((der[1] - 2.0 * d.alpha * d.c_p12 * v * a).abs() <= 1e-12 * der[1].abs());
}

#[test]
fn instances_are_independent() {
    let (mut a, _) = ready();
    let (mut b, _) = ready();
    assert_eq!(a.set_real(&[2], &[0.3]), Status::Ok);
    assert_eq!(a.do_step(0.0, 0.1), Status::Ok);
    assert_eq!(get(&mut b, Vr::Energy), 0.0);
    assert_eq!(get(&mut b, Vr::F), 0.0);
}

// ---- Model Exchange -------------------------------------------------------------------------

fn me_continuous() -> (Instance, Collect) {
    me_continuous_from(ready_kind(Kind::ModelExchange))
}

fn me_continuous_from((mut i, log): (Instance, Collect)) -> (Instance, Collect) {
    assert_eq!(
        i.mode(),
        Mode::EventMode,
        "ME leaves initialization in event mode"
    );
    assert!(i.new_discrete_states().is_ok());
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    (i, log)
}

/// The two relief-valve indicators (the end stops' two, constant 1 without stops, after them).
fn indicators(i: &mut Instance) -> [f64; 2] {
    let mut z = [f64::NAN; 4];
    assert_eq!(i.get_event_indicators(&mut z), Status::Ok);
    assert_eq!(z[2..], [1.0, 1.0], "no end stops");
    [z[0], z[1]]
}

#[test]
fn me_valve_changes_only_at_event_updates_and_indicators_cross_at_v_open() {
    // eq. (11) as printed, whose relief branch is the constant alpha*limit
    let (mut i, _) = me_continuous_from(ready_eq11_kind(Kind::ModelExchange));
    let (alpha, c, limit, v_open) = paper();
    assert_eq!(i.set_real(&[2], &[0.5 * v_open]), Status::Ok);
    let z = indicators(&mut i);
    assert!(z[0] < 0.0 && z[1] > 0.0, "{z:?}");
    assert!(rel(z[0], -0.5 * v_open) < 1e-12 && rel(z[1], 1.5 * v_open) < 1e-12);
    // Past the opening velocity in continuous-time mode: the valve (a discrete state) stays
    // closed and the force keeps the closed-valve formula, smooth for the integrator.
    let v = 2.0 * v_open;
    assert_eq!(i.set_real(&[2], &[v]), Status::Ok);
    assert!(
        indicators(&mut i)[0] > 0.0,
        "the rebound indicator has crossed zero"
    );
    assert_eq!(valve(&mut i), 0);
    assert!(rel(get(&mut i, Vr::FDamp), alpha * c * v * v) < 1e-12);
    // The event update opens it; then the force is the relief branch of eq. (11).
    assert_eq!(i.enter_event_mode(), Status::Ok);
    let info = i.new_discrete_states().unwrap();
    assert!(!info.new_discrete_states_needed && !info.terminate_simulation);
    assert_eq!(valve(&mut i), 1);
    assert!(rel(get(&mut i, Vr::FDamp), alpha * limit) < 1e-12);
    // Back below v_open in continuous time: still open (relief formula) until the next event.
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(i.set_real(&[2], &[0.9 * v_open]), Status::Ok);
    assert_eq!(valve(&mut i), 1);
    assert!(rel(get(&mut i, Vr::FDamp), alpha * limit) < 1e-12);
    assert_eq!(i.enter_event_mode(), Status::Ok);
    assert!(i.new_discrete_states().is_ok());
    assert_eq!(valve(&mut i), 0);
    // Compression side.
    assert_eq!(i.set_real(&[2], &[-3.0 * v_open]), Status::Ok);
    assert!(indicators(&mut i)[1] < 0.0);
    assert!(i.new_discrete_states().is_ok());
    assert_eq!(valve(&mut i), -1);
    assert!(rel(get(&mut i, Vr::FDamp), -alpha * limit) < 1e-12);
}

#[test]
fn me_energy_is_a_state_with_loss_power_as_derivative() {
    let (mut i, _) = me_continuous();
    let (alpha, c, _, v_open) = paper();
    let v = 0.7 * v_open;
    assert_eq!(i.set_real(&[1, 2], &[0.003, v]), Status::Ok);
    let mut x = [f64::NAN];
    assert_eq!(i.get_continuous_states(&mut x), Status::Ok);
    assert_eq!(x, [0.0]);
    assert_eq!(i.set_continuous_states(&[3.5]), Status::Ok);
    assert_eq!(get(&mut i, Vr::Energy), 3.5);
    let mut dx = [f64::NAN];
    assert_eq!(i.get_derivatives(&mut dx), Status::Ok);
    assert!(rel(dx[0], alpha * c * v * v * v) < 1e-12);
    let mut n = [f64::NAN];
    assert_eq!(i.get_nominals(&mut n), Status::Ok);
    assert!(n[0] > 0.0);
    // Directional derivatives of the state derivative: d(lossPower)/dv = 3 alpha c v^2,
    // d/d(energy) = 0; d(energy)/d(energy) = 1.
    let mut out = [f64::NAN; 2];
    let st = i.get_directional_derivative(
        &[Vr::LossPower as u32, Vr::Energy as u32],
        &[Vr::VRel as u32],
        &[1.0],
        &mut out,
    );
    assert_eq!(st, Status::Ok);
    assert!(rel(out[0], 3.0 * alpha * c * v * v) < 1e-12, "{out:?}");
    assert_eq!(out[1], 0.0);
    let st = i.get_directional_derivative(
        &[Vr::LossPower as u32, Vr::Energy as u32],
        &[Vr::Energy as u32],
        &[1.0],
        &mut out,
    );
    assert_eq!(st, Status::Ok);
    assert_eq!(out, [0.0, 1.0]);
    // Wrong array sizes and non-finite states are refused and change nothing.
    assert_eq!(i.set_continuous_states(&[f64::NAN]), Status::Error);
    assert_eq!(i.mode(), Mode::Error);
    assert_eq!(get(&mut i, Vr::Energy), 3.5);
}

#[test]
fn me_array_lengths_are_checked() {
    let (mut i, log) = me_continuous();
    let mut z = [0.0; 3];
    assert_eq!(i.get_event_indicators(&mut z), Status::Error);
    let last = log.last();
    assert!(
        last.contains("fmi2GetEventIndicators") && last.contains("ni = 3"),
        "{last}"
    );
}

#[test]
fn functions_of_the_other_interface_are_refused_with_a_message() {
    let (mut me, log) = ready_kind(Kind::ModelExchange);
    assert_eq!(me.do_step(0.0, 0.1), Status::Error);
    let last = log.last();
    assert!(
        last.contains("fmi2DoStep") && last.contains("Co-Simulation function"),
        "{last}"
    );
    let (mut cs, log) = ready();
    assert_eq!(cs.set_time(0.5), Status::Error);
    let last = log.last();
    assert!(
        last.contains("fmi2SetTime") && last.contains("Model Exchange function"),
        "{last}"
    );
}

#[test]
fn fixed_parameters_are_refused_after_initialization_of_model_exchange() {
    let (mut i, log) = ready_kind(Kind::ModelExchange);
    assert_eq!(i.set_real(&[Vr::Rho as u32], &[900.0]), Status::Error);
    let last = log.last();
    assert!(last.contains("rho") && last.contains("fixed"), "{last}");
}

// ---- the allowed-state tables, written out from the standard ---------------------------------

/// FMI 2.0 Model Exchange (section 3.2.3): per function, the states in which it may be called
/// (I instantiated, N initialization mode, E event mode, C continuous-time mode, T terminated,
/// R error). Written from the standard's table, independently of `machine.rs`.
const ME_TABLE: &[(&str, &str)] = &[
    ("fmi2SetDebugLogging", "INECTR"),
    ("fmi2SetupExperiment", "I"),
    ("fmi2EnterInitializationMode", "I"),
    ("fmi2ExitInitializationMode", "N"),
    ("fmi2Terminate", "EC"),
    ("fmi2Reset", "INECTR"),
    ("fmi2GetReal", "NECTR"),
    ("fmi2GetInteger", "NECTR"),
    ("fmi2GetBoolean", "NECTR"),
    ("fmi2GetString", "NECTR"),
    ("fmi2SetReal", "INEC"),
    ("fmi2SetInteger", "INE"),
    ("fmi2SetBoolean", "INE"),
    ("fmi2SetString", "INE"),
    ("fmi2GetFMUstate", "INECTR"),
    ("fmi2SetFMUstate", "INECTR"),
    ("fmi2FreeFMUstate", "INECTR"),
    ("fmi2SerializedFMUstateSize", "INECTR"),
    ("fmi2SerializeFMUstate", "INECTR"),
    ("fmi2DeSerializeFMUstate", "INECTR"),
    ("fmi2GetDirectionalDerivative", "NECTR"),
    ("fmi2EnterEventMode", "EC"),
    ("fmi2NewDiscreteStates", "E"),
    ("fmi2EnterContinuousTimeMode", "E"),
    ("fmi2CompletedIntegratorStep", "C"),
    ("fmi2SetTime", "EC"),
    ("fmi2SetContinuousStates", "C"),
    ("fmi2GetEventIndicators", "NECTR"),
    ("fmi2GetContinuousStates", "NECTR"),
    ("fmi2GetDerivatives", "ECTR"),
    ("fmi2GetNominalsOfContinuousStates", "IECTR"),
];

/// FMI 2.0 Co-Simulation (section 4.2.4): I instantiated, N initialization mode, S stepComplete,
/// F stepFailed, K stepCanceled, T terminated, R error.
const CS_TABLE: &[(&str, &str)] = &[
    ("fmi2SetDebugLogging", "INSFKTR"),
    ("fmi2SetupExperiment", "I"),
    ("fmi2EnterInitializationMode", "I"),
    ("fmi2ExitInitializationMode", "N"),
    ("fmi2Terminate", "SFK"),
    ("fmi2Reset", "INSFKTR"),
    ("fmi2GetReal", "NSFKTR"),
    ("fmi2GetInteger", "NSFKTR"),
    ("fmi2GetBoolean", "NSFKTR"),
    ("fmi2GetString", "NSFKTR"),
    ("fmi2SetReal", "INS"),
    ("fmi2SetInteger", "INS"),
    ("fmi2SetBoolean", "INS"),
    ("fmi2SetString", "INS"),
    ("fmi2GetFMUstate", "INSFKTR"),
    ("fmi2SetFMUstate", "INSFKTR"),
    ("fmi2FreeFMUstate", "INSFKTR"),
    ("fmi2SerializedFMUstateSize", "INSFKTR"),
    ("fmi2SerializeFMUstate", "INSFKTR"),
    ("fmi2DeSerializeFMUstate", "INSFKTR"),
    ("fmi2GetDirectionalDerivative", "NSFKTR"),
    ("fmi2SetRealInputDerivatives", "INS"),
    ("fmi2GetRealOutputDerivatives", "SFKTR"),
    ("fmi2DoStep", "S"),
    ("fmi2CancelStep", ""),
    ("fmi2GetStatus", "SFT"),
    ("fmi2GetRealStatus", "SFT"),
    ("fmi2GetIntegerStatus", "SFT"),
    ("fmi2GetBooleanStatus", "SFT"),
    ("fmi2GetStringStatus", "SFT"),
];

fn letter(m: Mode) -> char {
    match m {
        Mode::Instantiated => 'I',
        Mode::InitializationMode => 'N',
        Mode::EventMode => 'E',
        Mode::ContinuousTimeMode => 'C',
        Mode::StepComplete => 'S',
        Mode::StepFailed => 'F',
        Mode::StepCanceled => 'K',
        Mode::Terminated => 'T',
        Mode::Error => 'R',
        Mode::Fatal => 'X',
    }
}

#[test]
fn allowed_state_tables_match_the_standard_function_by_function_and_state_by_state() {
    for (kind, table) in [
        (Kind::ModelExchange, ME_TABLE),
        (Kind::CoSimulation, CS_TABLE),
    ] {
        for f in Func::ALL {
            if f == Func::FreeInstance {
                continue;
            }
            let row = table.iter().find(|(n, _)| *n == f.name());
            for m in Mode::ALL {
                if !m.belongs_to(kind) || m == Mode::Fatal {
                    continue;
                }
                let want = row.is_some_and(|(_, states)| states.contains(letter(m)));
                let got = f.allowed(kind) & m.bit() != 0;
                assert_eq!(
                    got,
                    want,
                    "{} in {m:?} of a {} instance",
                    f.name(),
                    kind.name()
                );
            }
            if row.is_none() {
                assert_eq!(
                    f.allowed(kind),
                    0,
                    "{} is not a {} function",
                    f.name(),
                    kind.name()
                );
            }
        }
    }
}

/// The same table, through the instance: a function called in a state it is not allowed in gets
/// fmi2Error, the message, and the Error state; a CS instance in stepComplete refuses setters
/// after fmi2Terminate (the mutation the audit found uncaught).
#[test]
fn a_call_in_a_wrong_state_is_refused_through_the_instance() {
    let (mut i, log) = ready();
    assert_eq!(i.terminate(), Status::Ok);
    assert_eq!(i.set_real(&[2], &[0.1]), Status::Error);
    let last = log.last();
    assert!(
        last.contains("fmi2SetReal") && last.contains("Terminated"),
        "{last}"
    );
    let (mut i, _) = me_continuous();
    assert_eq!(i.set_integer(&[Vr::N as u32], &[3]), Status::Error);
    assert_eq!(i.mode(), Mode::Error);
}

// ---- tunable parameters --------------------------------------------------------------------

#[test]
fn tunable_relief_settings_change_between_steps_and_in_event_mode_and_are_logged() {
    // eq. (11) as printed: the whole relief force scales with nu*X_i
    let (mut i, log) = ready_eq11();
    let (alpha, _, limit, v_open) = paper();
    assert_eq!(
        i.set_debug_logging(true, &[Some("logTunableChanges".into())]),
        Status::Ok
    );
    assert_eq!(i.set_real(&[2], &[3.0 * v_open]), Status::Ok);
    assert!(rel(get(&mut i, Vr::FDamp), alpha * limit) < 1e-12);
    assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
    // ν = 0.5 between steps: the relief force halves at once (eq. 15).
    assert_eq!(i.set_real(&[Vr::Nu as u32], &[0.5]), Status::Ok);
    assert!(rel(get(&mut i, Vr::FDamp), 0.5 * alpha * limit) < 1e-12);
    assert!(rel(get(&mut i, Vr::P12Limit), 0.5 * limit) < 1e-12);
    let msgs = log.0.lock().unwrap().clone();
    assert!(
        msgs.iter()
            .any(|(_, c, m)| c == "logTunableChanges" && m.contains("nu changed from 1 to 0.5")),
        "{msgs:?}"
    );
    // Part of the FMU state: a state taken now restores ν = 0.5.
    let h = i.get_fmu_state(None).unwrap();
    assert_eq!(i.set_real(&[Vr::XI as u32], &[2.0 * 1.86e-3]), Status::Ok);
    assert!(
        rel(get(&mut i, Vr::FDamp), alpha * limit) < 1e-12,
        "0.5 * 2 = 1"
    );
    assert_eq!(i.set_fmu_state(h), Status::Ok);
    assert!(rel(get(&mut i, Vr::FDamp), 0.5 * alpha * limit) < 1e-12);
    // A bad value is refused and changes nothing; fixed parameters stay fixed.
    assert_eq!(i.set_real(&[Vr::Nu as u32], &[-1.0]), Status::Error);
    assert_eq!(i.reset(), Status::Ok);
    let (mut i, _) = ready();
    assert_eq!(i.set_real(&[Vr::Rho as u32], &[900.0]), Status::Error);
    // Model Exchange: in event mode yes, in continuous-time mode no.
    let (mut me, _) = ready_kind(Kind::ModelExchange);
    assert_eq!(me.set_real(&[Vr::Nu as u32], &[0.7]), Status::Ok);
    assert!(me.new_discrete_states().is_ok());
    assert_eq!(me.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(me.set_real(&[Vr::Nu as u32], &[0.8]), Status::Error);
}

#[test]
fn the_rod_force_includes_the_static_gas_preload() {
    let (mut i, _) = ready();
    // p0·A_R = 13.7e5 Pa · 3.1416e-4 m² = 430.3992 N.
    assert!(rel(get(&mut i, Vr::FPreload), 430.3992) < 1e-12);
    assert_eq!(i.set_real(&[1, 2], &[0.02, -0.004]), Status::Ok);
    let (alpha, c, _, _) = paper();
    let f = gas_force(0.02) + alpha * c * -0.004 * 0.004;
    assert!(rel(get(&mut i, Vr::F), f) < 1e-12);
    assert!(rel(get(&mut i, Vr::FRod), f - 430.3992) < 1e-12);
    let mut d = [f64::NAN; 2];
    let st = i.get_directional_derivative(&[Vr::FRod as u32, Vr::F as u32], &[1], &[1.0], &mut d);
    assert_eq!(st, Status::Ok);
    assert_eq!(d[0], d[1], "the preload is a constant");
}

/// The input hot path refuses s_rel = +inf: the gas volume is then +inf and the gas force
/// finite (V0/inf = 0), so only the explicit check can refuse it; -inf and NaN too. Nothing
/// changes.
#[test]
fn the_input_hot_path_refuses_a_non_finite_displacement() {
    let (mut i, _) = ready();
    assert_eq!(i.set_real(&[1, 2], &[0.01, 0.02]), Status::Ok);
    let f0 = get(&mut i, Vr::F);
    for s in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
        for (vrs, vals) in [(&[1u32, 2][..], &[s, 0.02][..]), (&[1u32][..], &[s][..])] {
            assert_eq!(i.set_real(vrs, vals), Status::Error, "s_rel = {s} accepted");
            // The instance is in the Error state now: reset and set up again.
            assert_eq!(i.mode(), Mode::Error);
            let (fresh, _) = ready();
            i = fresh;
            assert_eq!(i.set_real(&[1, 2], &[0.01, 0.02]), Status::Ok);
            assert_eq!(get(&mut i, Vr::F).to_bits(), f0.to_bits());
        }
    }
}

/// The Co-Simulation hot path (the valve following v_rel) uses the compression constants for
/// v_rel < 0 and the rebound ones for v_rel > 0: with a1_scale_compression = 0.5 the piston
/// orifice area in compression is a1/2, so c and lambda of eqs. (3), (9) change (written out
/// here), with the valve closed (|v_rel| below both opening velocities).
#[test]
fn the_co_simulation_hot_path_takes_each_directions_constants() {
    let (mut i, _) = new(Kind::CoSimulation);
    assert_eq!(
        i.set_real(&[Vr::A1ScaleCompression as u32], &[0.5]),
        Status::Ok
    );
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let (rho, cd1, ap, ar, a1, n): (f64, f64, f64, f64, f64, f64) =
        (797.18, 0.7, 2.513e-3, 3.1416e-4, 3.1416e-6, 2.0);
    let consts = |a1d: f64| {
        let lambda = (n * a1d / a1).powi(2) * (ar / ap).powi(2);
        let c = rho / (2.0 * n * n * cd1 * cd1) * (ap / a1d).powi(2);
        (ap + lambda * ar, c)
    };
    for (v, a1d) in [(0.004, a1), (-0.004, 0.5 * a1)] {
        assert_eq!(i.set_real(&[1, 2], &[0.0, v]), Status::Ok);
        assert_eq!(valve(&mut i), 0, "v = {v}: the valve must be closed");
        let (alpha, c) = consts(a1d);
        let want = alpha * c * v * v.abs();
        let got = get(&mut i, Vr::FDamp);
        assert!(rel(got, want) < 1e-12, "v = {v}: f_damp {got} vs {want}");
    }
}

/// A step with input derivatives extrapolates the inputs even when two derivatives have the
/// same bits (the held-inputs test must see every derivative, not a combination that can
/// cancel): s(h) = s + (ds1 + ds2·h/2)·h, v likewise.
#[test]
fn a_step_extrapolates_inputs_whose_derivatives_have_equal_bits() {
    let h = 0.01;
    for (ds, dv) in [
        ([1.0, 1.0], [0.0, 0.0]),
        ([1.0, 0.0], [1.0, 0.0]),
        ([1.0, 0.0], [0.0, 1.0]),
        ([0.0, 0.0], [1.0, 1.0]),
    ] {
        let (mut i, _) = ready();
        assert_eq!(i.set_real(&[1, 2], &[0.01, 0.02]), Status::Ok);
        for (vr, d) in [(1u32, ds), (2u32, dv)] {
            for (k, x) in d.iter().enumerate() {
                if *x != 0.0 {
                    let order = k as i32 + 1;
                    assert_eq!(
                        i.set_real_input_derivatives(&[vr], &[order], &[*x]),
                        Status::Ok
                    );
                }
            }
        }
        assert_eq!(i.do_step(0.0, h), Status::Ok);
        let s = 0.01 + (ds[0] + 0.5 * ds[1] * h) * h;
        let v = 0.02 + (dv[0] + 0.5 * dv[1] * h) * h;
        assert!((get(&mut i, Vr::SRel) - s).abs() < 1e-15, "{ds:?} {dv:?}");
        assert!((get(&mut i, Vr::VRel) - v).abs() < 1e-15, "{ds:?} {dv:?}");
    }
    // The smallest derivative there is (bits 1, 4.9e-324 m/s) over one second from s = 0:
    // s = 4.9e-324 m exactly; a held-inputs test that missed it would leave s = 0.
    let tiny = f64::from_bits(1);
    let (mut i, _) = ready();
    assert_eq!(i.set_real(&[1, 2], &[0.0, 0.0]), Status::Ok);
    assert_eq!(
        i.set_real_input_derivatives(&[1], &[1], &[tiny]),
        Status::Ok
    );
    assert_eq!(i.do_step(0.0, 1.0), Status::Ok);
    assert_eq!(get(&mut i, Vr::SRel).to_bits(), tiny.to_bits());
}

/// The hot-path byte is current after every call of a life cycle of both interfaces (the
/// fuzzer checks the same after each of its calls).
#[test]
fn the_hot_path_byte_follows_every_state_change() {
    for kind in [Kind::CoSimulation, Kind::ModelExchange] {
        let (mut i, _) = new(kind);
        assert!(i.hot_is_current());
        assert_eq!(i.setup_experiment(None, 0.0, Some(1.0)), Status::Ok);
        assert!(i.hot_is_current());
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        assert!(i.hot_is_current());
        assert_eq!(
            i.set_debug_logging(true, &[Some("logCalls".into())]),
            Status::Ok
        );
        assert!(i.hot_is_current());
        assert_eq!(i.set_debug_logging(false, &[]), Status::Ok);
        assert!(i.hot_is_current());
        if kind == Kind::ModelExchange {
            assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
            assert!(i.hot_is_current());
        }
        assert_eq!(i.set_real(&[1], &[f64::NAN]), Status::Error);
        assert!(i.hot_is_current());
        assert_eq!(i.reset(), Status::Ok);
        assert!(i.hot_is_current());
    }
}

/// The calculated parameters of each direction (eqs. 9, 10 and D15's opening pressures),
/// written out, with asymmetric settings so that no direction can stand in for the other:
/// a1_scale_compression = 0.5, reliefSetting = 2 with p_relief 2.0e4 Pa (rebound) and 9.0e3 Pa
/// (compression).
#[test]
fn each_directions_calculated_parameters_are_its_own() {
    let (mut i, _) = new(Kind::CoSimulation);
    assert_eq!(
        i.set_real(
            &[
                Vr::A1ScaleCompression as u32,
                Vr::PReliefRebound as u32,
                Vr::PReliefCompression as u32
            ],
            &[0.5, 2.0e4, 9.0e3]
        ),
        Status::Ok
    );
    assert_eq!(i.set_integer(&[Vr::ReliefSetting as u32], &[2]), Status::Ok);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let (ap, ar, n): (f64, f64, f64) = (2.513e-3, 3.1416e-4, 2.0);
    let lambda = |scale: f64| (n * scale).powi(2) * (ar / ap).powi(2);
    let (lr, lc) = (lambda(1.0), lambda(0.5));
    for (vr, want) in [
        (Vr::Lambda, lr),
        (Vr::Alpha, ap + lr * ar),
        (Vr::P12Limit, 2.0e4),
        (Vr::LambdaCompression, lc),
        (Vr::AlphaCompression, ap + lc * ar),
        (Vr::P12LimitCompression, 9.0e3),
    ] {
        let got = get(&mut i, vr);
        assert!(rel(got, want) < 1e-12, "{vr:?}: {got} vs {want}");
    }
}

// ---- the control input u_orifice (docs/model.md D18) --------------------------------------------

#[test]
fn u_orifice_scales_the_orifice_area_through_the_layer() {
    // Closed valve at u: f_damp = alpha_u c_u v|v| with c_u = c/u^2, lambda_u = lambda u^2,
    // written out from eqs. (3), (9), (10) with the area a1 u.
    let (mut i, _) = ready();
    let (_, c, _, _) = paper();
    let (ap, ar) = (2.513e-3, 3.1416e-4);
    let u: f64 = 0.5;
    assert_eq!(get(&mut i, Vr::UOrifice), 1.0, "start value");
    assert_eq!(i.set_real(&[1, 2, 3], &[0.0, -0.004, u]), Status::Ok);
    let lambda = 4.0 * (ar / ap) * (ar / ap) * u * u;
    let exact = (ap + lambda * ar) * c / (u * u) * -0.004 * 0.004;
    assert!(rel(get(&mut i, Vr::FDamp), exact) < 1e-12);
    // The calculated parameters stay those of the passive orifice (u = 1).
    let d = Derived::new(&Params::default());
    assert_eq!(get(&mut i, Vr::Lambda).to_bits(), d.lambda.to_bits());
    // d f_damp/du against a central difference through the layer.
    let mut out = [f64::NAN];
    assert_eq!(
        i.get_directional_derivative(&[Vr::FDamp as u32], &[3], &[1.0], &mut out),
        Status::Ok
    );
    let h = 1e-6;
    let mut at = |x: f64| {
        assert_eq!(i.set_real(&[3], &[x]), Status::Ok);
        get(&mut i, Vr::FDamp)
    };
    let num = (at(u + h) - at(u - h)) / (2.0 * h);
    assert!(rel(out[0], num) < 1e-6, "{} vs {num}", out[0]);
}

#[test]
fn u_orifice_is_checked_refuses_derivatives_and_is_in_the_fmu_state() {
    let (mut i, log) = ready();
    assert_eq!(i.set_real(&[3], &[3.0]), Status::Error);
    let m = log.last();
    assert!(
        m.contains("u_orifice = 3") && m.contains("[0.05, 2]") && m.contains("fmi2SetReal"),
        "{m}"
    );
    let (mut i, log) = ready();
    assert_eq!(i.set_real(&[3], &[0.8]), Status::Ok);
    // A zero derivative says "held"; any other is refused with the variable and the value.
    assert_eq!(i.set_real_input_derivatives(&[3], &[1], &[0.0]), Status::Ok);
    assert_eq!(
        i.set_real_input_derivatives(&[3], &[1], &[0.5]),
        Status::Error
    );
    let m = log.last();
    assert!(
        m.contains("u_orifice") && m.contains("0.5") && m.contains("allowed value 0"),
        "{m}"
    );
    // The zero derivative is not stored as one of v_rel: a step keeps the outputs (held).
    let (mut i, _) = ready();
    assert_eq!(i.set_real(&[1, 2, 3], &[0.01, 0.3, 0.8]), Status::Ok);
    assert_eq!(i.set_real_input_derivatives(&[3], &[1], &[0.0]), Status::Ok);
    let f = get(&mut i, Vr::F);
    let h = i.get_fmu_state(None).unwrap();
    assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
    assert_eq!(get(&mut i, Vr::F).to_bits(), f.to_bits());
    assert_eq!(get(&mut i, Vr::VRel), 0.3);
    let e1 = get(&mut i, Vr::Energy);
    assert_eq!(i.set_real(&[3], &[1.0]), Status::Ok);
    assert_eq!(i.set_fmu_state(h), Status::Ok);
    assert_eq!(get(&mut i, Vr::UOrifice), 0.8, "u_orifice restored");
    assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
    assert_eq!(get(&mut i, Vr::Energy).to_bits(), e1.to_bits());
}

#[test]
fn a_blow_off_slope_above_its_bound_at_u_orifice_is_an_input_error() {
    // Without c_ls the bound is A_P*sqrt(4*c*p_o) (split form); c*p_o falls with u (c ~ 1/u^2,
    // p_o ~ 1/alpha), so 0.7 of the bound at u = 1 is allowed there and refused at u = 2.
    let (mut i, log) = new(Kind::CoSimulation);
    let d = Derived::new(&Params::default());
    let bound1 = 2.513e-3 * 2.0 * (d.c_p12 * d.p12_limit).sqrt();
    let c_hs = 0.7 * bound1;
    assert_eq!(i.set_real(&[Vr::ChsRebound as u32], &[c_hs]), Status::Ok);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.set_real(&[3], &[2.0]), Status::Error);
    let m = log.last();
    assert!(
        m.contains("input u_orifice = 2.0")
            && m.contains("c_hs_rebound")
            && m.contains("allowed range of u_orifice"),
        "{m}"
    );
    // Nothing changed: u_orifice is still 1.
    assert_eq!(get(&mut i, Vr::UOrifice), 1.0);
    // Where the bound is higher (u < 1) the same slope is accepted.
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.set_real(&[Vr::ChsRebound as u32], &[c_hs]), Status::Ok);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.set_real(&[3], &[0.9]), Status::Ok);
}
