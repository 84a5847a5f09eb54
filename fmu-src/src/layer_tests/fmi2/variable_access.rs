//! Variable access through the instance (section 2.1.7): getters and setters by value reference
//! and type, the checks of inputs and parameters (ranges and their open ends, NaN, the stated
//! allowed ranges, degenerate parameter sets at fmi2ExitInitializationMode), tunable parameters,
//! and outputs and calculated parameters against the paper's formulas.
//!
//! Expected values are written out here from the FMI 2.0 standard and the paper's formulas,
//! never taken from the code under test (the layer's `machine.rs`, `state.rs`, `instance/`).

use super::test_support::tunable;
use super::test_support::{new, ready_kind, Instance};
use crate::model::damper::Damper;
use crate::variables::Vr;
use fmi_layer::fmi2::machine::{Kind, Status};
use fmi_layer::model::table::{Causality, Start, Type};
use fmi_layer::model::Model;

/// fmi2GetReal/Integer/Boolean return the value last set (section 2.1.7), for every parameter of
/// the table, each set to a value of its own (so that one parameter read as another is seen).
#[test]
fn every_parameter_reads_back_the_value_it_was_set_to() {
    let (mut i, _) = new(Kind::CoSimulation);
    let params: Vec<_> = Damper::INFO
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .collect();
    let mut want = Vec::new();
    for (k, v) in params.iter().enumerate() {
        match (v.ty, v.start) {
            (Type::Real, Some(Start::Real(s))) => {
                let up = s * (1.0 + 0.01 * (k + 1) as f64);
                let x = if v.range.contains(up) {
                    up
                } else {
                    s * (1.0 - 0.01 * (k + 1) as f64)
                };
                assert!(v.range.contains(x), "{}", v.name);
                assert_eq!(i.set_real(&[v.vr], &[x]), Status::Ok, "{}", v.name);
                want.push((v, x));
            }
            (Type::Integer, Some(Start::Integer(s))) => {
                assert_eq!(i.set_integer(&[v.vr], &[s + 2]), Status::Ok);
                want.push((v, f64::from(s + 2)));
            }
            (Type::Boolean, Some(Start::Boolean(s))) => {
                assert_eq!(i.set_boolean(&[v.vr], &[!s]), Status::Ok);
                want.push((v, f64::from(u8::from(!s))));
            }
            _ => panic!("parameter {} without a start value", v.name),
        }
    }
    // Getters are allowed from initialization mode on (section 4.2.4).
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    for (v, x) in want {
        let got = match v.ty {
            Type::Real => {
                let mut o = [f64::NAN];
                assert_eq!(i.get_real(&[v.vr], &mut o), Status::Ok);
                o[0]
            }
            Type::Integer => {
                let mut o = [0];
                assert_eq!(i.get_integer(&[v.vr], &mut o), Status::Ok);
                f64::from(o[0])
            }
            Type::Boolean => {
                let mut o = [false];
                assert_eq!(i.get_boolean(&[v.vr], &mut o), Status::Ok);
                f64::from(u8::from(o[0]))
            }
        };
        assert_eq!(got, x, "{}", v.name);
    }
}

/// Bad values are refused on the input hot path too: a NaN followed by a valid value for the
/// same input in one call is still a NaN passed in (non-OK status, nothing set).
#[test]
fn a_nan_hidden_behind_a_repeated_reference_is_refused() {
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    let v = Vr::VRel as u32;
    assert_eq!(i.set_real(&[v, v], &[f64::NAN, 0.1]), Status::Error);
    assert!(log.last().contains("v_rel"), "{}", log.last());
    let (mut i, _) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.set_real(&[v, v], &[0.3, 0.1]), Status::Ok);
    let mut x = [0.0];
    assert_eq!(i.get_real(&[v], &mut x), Status::Ok);
    assert_eq!(x[0], 0.1, "the last value of a repeated reference counts");
}

/// Tunable parameters (section 3.2.3, Model Exchange): settable in event mode, not in
/// continuous-time mode; fixed ones only before fmi2ExitInitializationMode; inputs whenever
/// fmi2SetReal is allowed.
#[test]
fn tunable_parameters_are_refused_in_continuous_time_mode() {
    let t = tunable();
    let x = match t.start {
        Some(Start::Real(s)) => s,
        _ => unreachable!(),
    };
    let (mut i, log) = ready_kind(Kind::ModelExchange);
    assert_eq!(i.set_real(&[t.vr], &[x]), Status::Ok, "event mode");
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(i.set_real(&[Vr::VRel as u32], &[0.1]), Status::Ok);
    assert_eq!(i.set_real(&[t.vr], &[x]), Status::Error);
    assert!(
        log.last().contains(t.name) && log.last().contains("tunable"),
        "{}",
        log.last()
    );
    // Outputs and calculated parameters can never be set.
    let (mut i, log) = new(Kind::CoSimulation);
    assert_eq!(i.set_real(&[Vr::F as u32], &[1.0]), Status::Error);
    assert!(log.last().contains("causality output"), "{}", log.last());
    let (mut i, log) = new(Kind::CoSimulation);
    assert_eq!(i.set_real(&[Vr::Alpha as u32], &[1.0]), Status::Error);
    assert!(
        log.last().contains("causality calculatedParameter"),
        "{}",
        log.last()
    );
}

fn refused_v_bound(relief: bool) -> (f64, f64) {
    // The largest accepted |v_rel|, by bisection on the exponent through fmi2SetReal.
    let accepted = |v: f64| {
        let (mut i, _) = new(Kind::CoSimulation);
        assert_eq!(i.set_boolean(&[Vr::Relief as u32], &[relief]), Status::Ok);
        assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        i.set_real(&[Vr::VRel as u32], &[v]) == Status::Ok
    };
    let (mut lo, mut hi) = (1.0f64, 1e300f64);
    assert!(accepted(lo) && !accepted(hi));
    while hi / lo > 1.0 + 1e-9 {
        let mid = lo.sqrt() * hi.sqrt();
        if accepted(mid) {
            lo = mid
        } else {
            hi = mid
        }
    }
    // The bound the message states, for a refused value.
    let (mut i, log) = new(Kind::CoSimulation);
    assert_eq!(i.set_boolean(&[Vr::Relief as u32], &[relief]), Status::Ok);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.set_real(&[Vr::VRel as u32], &[-hi * 2.0]), Status::Error);
    let msg = log.last();
    let b = msg
        .split("|v_rel| < ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|x| x.parse::<f64>().ok())
        .unwrap_or_else(|| panic!("no bound in {msg}"));
    assert!(msg.starts_with("fmi2SetReal: input v_rel = "), "{msg}");
    (lo, b)
}

/// A refused v_rel is reported with the allowed range (the project's rule for bad input): the
/// stated bound is conservative (every |v_rel| below it is accepted) and not far below the
/// largest accepted value, found here by bisection, with and without relief valves (measured
/// on 2026-12-15: 1/2 of it with relief, 1/11.6 without; asserted: at least 1/32).
#[test]
fn the_stated_velocity_bound_is_a_tight_conservative_limit() {
    for relief in [true, false] {
        let (largest, bound) = refused_v_bound(relief);
        eprintln!("relief {relief}: largest accepted {largest:e}, stated bound {bound:e}");
        assert!(bound <= largest, "relief {relief}: {bound:e} > {largest:e}");
        assert!(
            bound >= largest / 32.0,
            "relief {relief}: {bound:e} << {largest:e}"
        );
    }
}

/// The gas force of eqs. (5), (7) with the default parameters, written out again.
fn gas_force(s: f64) -> f64 {
    let (v0, ar, p0, gamma) = (1.9e-4, 3.1416e-4, 13.7e5, 1.4f64);
    let vol = v0 + ar * s;
    let p30 = -((vol.powf(gamma) - v0.powf(gamma)) / vol.powf(gamma)) * p0;
    -p30 * ar
}

/// An input set before initialization is what the outputs are computed from (no stale value),
/// in initialization mode.
#[test]
fn outputs_follow_each_new_input_in_initialization_mode() {
    let (mut i, _) = new(Kind::CoSimulation);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    for s in [0.01, 0.02, -0.03] {
        assert_eq!(i.set_real(&[Vr::SRel as u32], &[s]), Status::Ok);
        let mut f = [0.0];
        assert_eq!(i.get_real(&[Vr::FGas as u32], &mut f), Status::Ok);
        let want = gas_force(s);
        assert!(
            (f[0] - want).abs() <= 1e-12 * want.abs(),
            "{s}: {} vs {want}",
            f[0]
        );
    }
}

/// Inconsistent or degenerate parameter sets are refused at fmi2ExitInitializationMode with a
/// message naming the quantity: a rod as wide as the piston (A_R < A_P is required), a derived
/// value that overflows (lambda with a tiny foot orifice a2) or underflows to 0 (2*sqrt(m*k)).
#[test]
fn degenerate_parameter_sets_are_refused_at_exit_initialization() {
    let ap = match Damper::INFO.lookup(Vr::AP as u32).unwrap().start {
        Some(Start::Real(x)) => x,
        _ => unreachable!(),
    };
    let cases: [(&[(Vr, f64)], &str); 3] = [
        (&[(Vr::AR, ap)], "must be smaller than A_P"),
        (&[(Vr::A2, 1e-300)], "lambda = inf"),
        (&[(Vr::M, 5e-324), (Vr::K, 1e-10)], "2*sqrt(m*k) = 0"),
    ];
    for (set, want) in cases {
        let (mut i, log) = new(Kind::CoSimulation);
        for &(vr, x) in set {
            assert_eq!(i.set_real(&[vr as u32], &[x]), Status::Ok, "{vr:?}");
        }
        assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Error, "{want}");
        let last = log.last();
        assert!(
            last.starts_with("fmi2ExitInitializationMode: ") && last.contains(want),
            "{want}: {last}"
        );
    }
}

/// A compression beyond the gas volume is refused with the allowed range s_rel > -V0/A_R (the
/// value computed here from the table's start values); so is one whose gas pressure overflows
/// (gamma = 100 near that limit), with its own message.
#[test]
fn a_refused_displacement_states_the_gas_volume_limit() {
    let start = |vr: Vr| match Damper::INFO.lookup(vr as u32).unwrap().start {
        Some(Start::Real(x)) => x,
        _ => unreachable!(),
    };
    let s_min = -start(Vr::V0) / start(Vr::AR);
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(
        i.set_real(&[Vr::SRel as u32], &[1.5 * s_min]),
        Status::Error
    );
    let last = log.last();
    let stated: f64 = last
        .split("s_rel > -V0/A_R = ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|x| x.parse().ok())
        .unwrap_or_else(|| panic!("{last}"));
    assert!((stated - s_min).abs() <= 1e-15 * s_min.abs(), "{last}");
    assert!(last.contains("must be > 0"), "{last}");
    let (mut i, log) = new(Kind::CoSimulation);
    assert_eq!(i.set_real(&[Vr::Gamma as u32], &[100.0]), Status::Ok);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(
        i.set_real(&[Vr::SRel as u32], &[s_min * (1.0 - 1e-6)]),
        Status::Error
    );
    let last = log.last();
    assert!(
        last.contains("pressure overflows") && last.contains(&format!("{s_min}")),
        "{last}"
    );
}

/// The calculated parameters against eqs. (9), (10), (15) and the preload p0*A_R, from the
/// table's start values.
#[test]
fn calculated_parameters_follow_the_papers_formulas() {
    let start = |vr: Vr| match Damper::INFO.lookup(vr as u32).unwrap().start {
        Some(Start::Real(x)) => x,
        Some(Start::Integer(n)) => f64::from(n),
        _ => unreachable!(),
    };
    let (cd1, cd2, n) = (start(Vr::Cd1), start(Vr::Cd2), start(Vr::N));
    let (a1, a2, ap, ar) = (start(Vr::A1), start(Vr::A2), start(Vr::AP), start(Vr::AR));
    let lambda = (cd1 / cd2).powi(2) * (n * a1 / a2).powi(2) * (ar / ap).powi(2);
    let alpha = ap + lambda * ar;
    let limit = start(Vr::Nu) * start(Vr::K) * start(Vr::XI) / alpha;
    let preload = start(Vr::P0) * ar;
    let (mut i, _) = new(Kind::CoSimulation);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    let vrs = [Vr::Lambda, Vr::Alpha, Vr::P12Limit, Vr::FPreload].map(|v| v as u32);
    let mut x = [0.0; 4];
    assert_eq!(i.get_real(&vrs, &mut x), Status::Ok);
    for (got, want) in x.into_iter().zip([lambda, alpha, limit, preload]) {
        assert!((got - want).abs() <= 1e-14 * want.abs(), "{got} vs {want}");
    }
}

/// Each output read on its own right after a new input (nothing cached) equals the paper's
/// formula: eqs. (3), (8) with the valve closed (|v_rel| below the opening velocity), (5), (7),
/// f = f_gas + f_damp (6), f_rod = f - p0*A_R, lossPower = f_damp*v_rel, beta (12).
#[test]
fn each_output_read_alone_after_a_new_input_equals_the_formula() {
    let start = |vr: Vr| match Damper::INFO.lookup(vr as u32).unwrap().start {
        Some(Start::Real(x)) => x,
        Some(Start::Integer(n)) => f64::from(n),
        _ => unreachable!(),
    };
    let (cd1, cd2, n) = (start(Vr::Cd1), start(Vr::Cd2), start(Vr::N));
    let (a1, a2, ap, ar) = (start(Vr::A1), start(Vr::A2), start(Vr::AP), start(Vr::AR));
    let lambda = (cd1 / cd2).powi(2) * (n * a1 / a2).powi(2) * (ar / ap).powi(2);
    let alpha = ap + lambda * ar;
    let c = start(Vr::Rho) / (2.0 * n * n * cd1 * cd1) * (ap / a1).powi(2);
    // Below the valve-opening velocity sqrt(p12_limit/c) of about 0.0095 m/s.
    let (s, v) = (0.02, -0.005);
    assert!(v * v * c < start(Vr::Nu) * start(Vr::K) * start(Vr::XI) / alpha);
    let f_gas = gas_force(s);
    let f_damp = alpha * c * v * v.abs();
    let f = f_gas + f_damp;
    let want = [
        (Vr::F, f),
        (Vr::FRod, f - start(Vr::P0) * ar),
        (Vr::FGas, f_gas),
        (Vr::FDamp, f_damp),
        (Vr::P30, -f_gas / ar),
        (Vr::LossPower, f_damp * v),
        (Vr::P12, c * v * v.abs()),
        (Vr::P32, lambda * c * v * v.abs()),
        // eq. (12): f_damp / (2*sqrt(m*k)*v_rel)
        (
            Vr::Beta,
            f_damp / (2.0 * (start(Vr::M) * start(Vr::K)).sqrt() * v),
        ),
    ];
    for (kind, exit) in [
        (Kind::CoSimulation, false),
        (Kind::CoSimulation, true),
        (Kind::ModelExchange, true),
    ] {
        let (mut i, _) = new(kind);
        assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        if exit {
            assert_eq!(i.exit_initialization_mode(), Status::Ok);
        }
        for (vr, w) in want {
            // A new input each time: the output is computed afresh.
            assert_eq!(i.set_real(&[1, 2], &[s + 0.01, v]), Status::Ok);
            assert_eq!(i.set_real(&[1, 2], &[s, v]), Status::Ok);
            let mut x = [f64::NAN];
            assert_eq!(i.get_real(&[vr as u32], &mut x), Status::Ok);
            assert!(
                (x[0] - w).abs() <= 1e-12 * w.abs(),
                "{vr:?}: {} vs {w}",
                x[0]
            );
        }
    }
}

/// The valve output (an Integer) read right after a new v_rel in initialization mode follows
/// eq. (11)'s switch: +1 above the opening velocity sqrt(p12_limit/c), -1 below its negative,
/// 0 between; n reads back as set.
#[test]
fn the_valve_read_alone_follows_the_input() {
    let (mut i, _) = new(Kind::CoSimulation);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    for (v, want) in [(0.3, 1), (0.001, 0), (-0.3, -1), (0.0, 0), (0.3, 1)] {
        assert_eq!(i.set_real(&[Vr::VRel as u32], &[v]), Status::Ok);
        let mut x = [99];
        assert_eq!(i.get_integer(&[Vr::Valve as u32], &mut x), Status::Ok);
        assert_eq!(x[0], want, "v_rel = {v}");
    }
}

/// Setting one input leaves the other as it was (fmi2SetReal changes only the variables it is
/// given), in both interfaces after initialization.
#[test]
fn setting_one_input_keeps_the_other() {
    for kind in [Kind::CoSimulation, Kind::ModelExchange] {
        let (mut i, _) = ready_kind(kind);
        let (s, v) = (Vr::SRel as u32, Vr::VRel as u32);
        assert_eq!(i.set_real(&[s], &[0.02]), Status::Ok);
        assert_eq!(i.set_real(&[v], &[-0.004]), Status::Ok);
        let mut x = [0.0; 2];
        assert_eq!(i.get_real(&[s, v], &mut x), Status::Ok);
        assert_eq!(x, [0.02, -0.004]);
        let mut f = [0.0];
        assert_eq!(i.get_real(&[Vr::FGas as u32], &mut f), Status::Ok);
        assert!((f[0] - gas_force(0.02)).abs() <= 1e-12 * f[0].abs());
    }
}

/// Without relief valves (relief = false) the valve never opens, at any velocity, in either
/// interface.
#[test]
fn without_relief_the_valve_stays_closed() {
    for kind in [Kind::CoSimulation, Kind::ModelExchange] {
        let (mut i, _) = new(kind);
        assert_eq!(i.set_boolean(&[Vr::Relief as u32], &[false]), Status::Ok);
        assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        for v in [0.5, -0.5, 3.0] {
            assert_eq!(i.set_real(&[Vr::VRel as u32], &[v]), Status::Ok);
            if kind == Kind::ModelExchange {
                assert!(i.new_discrete_states().is_ok());
            }
            let mut x = [9];
            assert_eq!(i.get_integer(&[Vr::Valve as u32], &mut x), Status::Ok);
            assert_eq!(x[0], 0, "{kind:?} v_rel = {v}");
        }
    }
}

/// The same with a gas volume that allows s_rel = -1 m (V0/A_R > 1 m): setting v_rel alone
/// keeps s_rel.
#[test]
fn setting_one_input_keeps_the_other_with_a_large_gas_volume() {
    let (mut i, _) = new(Kind::CoSimulation);
    assert_eq!(i.set_real(&[Vr::V0 as u32], &[1e-3]), Status::Ok);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let (s, v) = (Vr::SRel as u32, Vr::VRel as u32);
    assert_eq!(i.set_real(&[s], &[0.02]), Status::Ok);
    assert_eq!(i.set_real(&[v], &[-0.004]), Status::Ok);
    let mut x = [0.0; 2];
    assert_eq!(i.get_real(&[s, v], &mut x), Status::Ok);
    assert_eq!(x, [0.02, -0.004]);
}

/// The declared ranges exclude their open ends: a positive parameter (rho) and a discharge
/// coefficient in (0, 1] refuse 0 (fmi2Error, nothing set); Cd1 = 1 is allowed.
#[test]
fn open_range_ends_are_refused() {
    for (vr, x, ok) in [
        (Vr::Rho, 0.0, false),
        (Vr::Cd1, 0.0, false),
        (Vr::Cd1, 1.0, true),
    ] {
        let (mut i, log) = new(Kind::CoSimulation);
        let want = if ok { Status::Ok } else { Status::Error };
        assert_eq!(i.set_real(&[vr as u32], &[x]), want, "{vr:?} = {x}");
        if !ok {
            assert!(
                log.last().contains("outside its allowed range"),
                "{}",
                log.last()
            );
        }
    }
}

/// Section 2.1.7: each getter and setter is for the variables of its type; a value reference
/// of another type is fmi2Error, with the variable and both types named.
#[test]
fn a_value_reference_of_another_type_is_refused() {
    type Call = fn(&mut Instance) -> Status;
    let cases: [(Call, &str); 6] = [
        (
            |i| i.get_integer(&[Vr::F as u32], &mut [0]),
            "is a Real variable, not Integer",
        ),
        (
            |i| i.get_boolean(&[Vr::Valve as u32], &mut [false]),
            "is a Integer variable, not Boolean",
        ),
        (
            |i| i.get_real(&[Vr::Relief as u32], &mut [0.0]),
            "is a Boolean variable, not Real",
        ),
        (
            |i| i.set_integer(&[Vr::Rho as u32], &[1]),
            "is a Real variable, not Integer",
        ),
        (
            |i| i.set_boolean(&[Vr::N as u32], &[true]),
            "is a Integer variable, not Boolean",
        ),
        (
            |i| i.set_real(&[Vr::Relief as u32], &[1.0]),
            "is a Boolean variable, not Real",
        ),
    ];
    for (call, want) in cases {
        let (mut i, log) = new(Kind::CoSimulation);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(call(&mut i), Status::Error, "{want}");
        assert!(log.last().contains(want), "{}", log.last());
    }
}

/// The input hot path decides before the gas column's `pow` (a gas volume at or above
/// `hot_gas_volume_min`, damping outputs far from overflow) and leaves everything else to the
/// general path: at the edges of the allowed inputs (the gas volume near 0, a pressure that
/// overflows with gamma = 100 or with a huge p0, velocities near overflow) both paths give the
/// same status, the same model state and the same outputs, bit for bit. The general path is
/// the one an instance with call logging on takes.
#[test]
fn the_input_hot_path_and_the_general_path_agree_at_the_edges_of_the_inputs() {
    let start = |vr: Vr| match Damper::INFO.lookup(vr as u32).unwrap().start {
        Some(Start::Real(x)) => x,
        _ => unreachable!(),
    };
    let s_min = -start(Vr::V0) / start(Vr::AR);
    let mut near = vec![
        s_min,
        0.5 * s_min,
        0.0,
        1e300,
        f64::MAX,
        f64::INFINITY,
        f64::NAN,
    ];
    for k in 1..=17 {
        near.push(s_min * (1.0 - 10f64.powi(-k)));
    }
    let mut x = s_min;
    for _ in 0..40 {
        x = x.next_up();
        near.push(x);
    }
    let vs = [
        0.0,
        -0.3,
        1.0,
        1e100,
        -1e150,
        1e154,
        1e160,
        1e300,
        f64::INFINITY,
        f64::NAN,
    ];
    let sets: [&[(Vr, f64)]; 4] = [
        &[],
        &[(Vr::Gamma, 100.0)],
        &[(Vr::P0, 1e305)],
        &[(Vr::Gamma, 1.0), (Vr::P0, 1e-300)],
    ];
    let outputs = [Vr::F, Vr::P30, Vr::FGas, Vr::FDamp, Vr::LossPower].map(|v| v as u32);
    let mut hot_taken = 0;
    let mut oks = 0;
    for set in sets {
        let ready = |logged: bool| {
            let (mut i, log) = new(Kind::CoSimulation);
            for &(vr, x) in set {
                assert_eq!(i.set_real(&[vr as u32], &[x]), Status::Ok, "{vr:?}");
            }
            if logged {
                let calls = [Some("logCalls".to_string())];
                assert_eq!(i.set_debug_logging(true, &calls), Status::Ok);
            }
            assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
            assert_eq!(i.enter_initialization_mode(), Status::Ok);
            assert_eq!(i.exit_initialization_mode(), Status::Ok);
            (i, log)
        };
        for &s in &near {
            for &v in &vs {
                // Fresh instances: a refused input (fmi2Error) ends what an instance may do.
                let ((mut hot, _), (mut general, _)) = (ready(false), ready(true));
                let (s0, v0) = (0.01, 0.2);
                let inputs = [Vr::SRel as u32, Vr::VRel as u32];
                assert_eq!(hot.set_real(&inputs, &[s0, v0]), Status::Ok);
                assert_eq!(general.set_real(&inputs, &[s0, v0]), Status::Ok);
                let before = *hot.model();
                // The hot path itself, then (declined) the same call's general path.
                let a = if hot.try_set_real_hot(&inputs, &[s, v]) {
                    hot_taken += usize::from(v != 0.0);
                    Status::Ok
                } else {
                    hot.set_real(&inputs, &[s, v])
                };
                let b = general.set_real(&inputs, &[s, v]);
                assert_eq!(a, b, "{set:?} s = {s:e}, v = {v:e}");
                assert!(
                    *hot.model() == *general.model(),
                    "{set:?} s = {s:e}, v = {v:e}"
                );
                if a == Status::Ok {
                    oks += 1;
                    assert!(*hot.model() != before);
                    let (mut fa, mut fb) = ([0.0; 5], [0.0; 5]);
                    assert_eq!(hot.get_real(&outputs, &mut fa), Status::Ok);
                    assert_eq!(general.get_real(&outputs, &mut fb), Status::Ok);
                    assert_eq!(
                        fa.map(f64::to_bits),
                        fb.map(f64::to_bits),
                        "s = {s:e}, v = {v:e}"
                    );
                    assert!(fa.iter().all(|x| x.is_finite()), "{fa:?}");
                }
            }
        }
    }
    // The hot path itself took most of the accepted calls, with moving pistons too.
    assert!(
        hot_taken > 100,
        "{hot_taken} with v_rel != 0 on the hot path, {oks} ok"
    );
}
