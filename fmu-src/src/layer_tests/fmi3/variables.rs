//! The variables FMI 3.0 adds over FMI 2.0: fmi3GetFloat64 of the independent variable `time`
//! and of the event indicators as variables, and the variable dependencies
//! (fmi3GetNumberOfVariableDependencies, fmi3GetVariableDependencies) against the paper's
//! equations.
//!
//! Expected values are written out here from the FMI 3.0 standard's text and the paper's
//! formulas, never taken from the code under test.

use super::test_support::{new3, paper_constants_of, start, Instance};
use crate::model::damper::variables::Vr;
use fmi_layer::fmi2::machine::{Kind, Mode, Status};

/// The same with the table's start values.
fn paper_constants() -> (f64, f64, f64, f64) {
    paper_constants_of(start)
}

/// f = f_gas + f_damp, eqs. (5)-(8), with the valve closed and the start values.
fn paper_force(s: f64, v: f64) -> f64 {
    let (_, alpha, c, _) = paper_constants();
    let (v0, ar, p0, gamma) = (
        start(Vr::V0),
        start(Vr::AR),
        start(Vr::P0),
        start(Vr::Gamma),
    );
    let vol = v0 + ar * s;
    let p30 = -((vol.powf(gamma) - v0.powf(gamma)) / vol.powf(gamma)) * p0;
    -p30 * ar + alpha * c * v * v.abs()
}

fn close(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() <= 1e-12 * want.abs(),
        "{what}: {got} vs {want}"
    );
}

/// FMI 3.0, 2.4.7.4, causality "independent": "For Co-Simulation the value of the independent
/// variable is lastSuccessfulTime return by the last call to fmi3DoStep", "For Model Exchange
/// the value is the last value set by fmi3SetTime", "The initial value of the independent
/// variable is the value of the argument startTime of fmi3EnterInitializationMode". This FMU's
/// independent variable `time` has value reference 0.
#[test]
fn get_float64_of_time_is_the_standards_independent_variable() {
    let time = |i: &mut Instance| {
        let mut t = [f64::NAN];
        assert_eq!(i.get_float64(&[0], &mut t), Status::Ok);
        t[0]
    };
    let (mut i, _) = new3(Kind::CoSimulation);
    assert_eq!(
        i.enter_initialization_mode3(None, 0.25, Some(2.0)),
        Status::Ok
    );
    assert_eq!(time(&mut i), 0.25);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.do_step3(0.25, 0.5), (Status::Ok, 0.75));
    assert_eq!(time(&mut i), 0.75);

    let (mut i, _) = new3(Kind::ModelExchange);
    assert_eq!(i.enter_initialization_mode3(None, 0.5, None), Status::Ok);
    assert_eq!(time(&mut i), 0.5);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(i.set_time(1.5), Status::Ok);
    assert_eq!(time(&mut i), 1.5);
}

/// FMI 3.0 lists the event indicators by the value reference of a variable
/// (<ModelStructure><EventIndicator valueReference=...>), readable with fmi3GetFloat64 like any
/// Float64 (here 300 and 301). Their values: the rebound valve opens at v_rel = v_open, the
/// compression valve at v_rel = -v_open, with v_open = sqrt((p12)_o/c) (|p12| of eq. (3) at the
/// limit of eq. (15)); so z = (v_rel - v_open, v_rel + v_open) with both valves closed. Read
/// alone, together, and mixed with time, an input and an output in one call, in any order.
#[test]
fn get_float64_reads_the_event_indicators_as_variables() {
    let (_, _, c, limit) = paper_constants();
    let v_open = (limit / c).sqrt();
    let (s, v) = (0.01, 0.3 * v_open);
    let z = [v - v_open, v + v_open];
    for kind in [Kind::ModelExchange, Kind::CoSimulation] {
        let (mut i, _) = new3(kind);
        assert_eq!(i.enter_initialization_mode3(None, 0.125, None), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        if kind == Kind::ModelExchange {
            assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
        }
        assert_eq!(i.set_float64(&[1, 2], &[s, v]), Status::Ok);
        for (vrs, want) in [
            (vec![300], vec![z[0]]),
            (vec![301], vec![z[1]]),
            (vec![301, 300], vec![z[1], z[0]]),
            (
                vec![Vr::F as u32, 300, 0, 2, 301, 1],
                vec![paper_force(s, v), z[0], 0.125, v, z[1], s],
            ),
            (vec![Vr::F as u32, 1], vec![paper_force(s, v), s]),
        ] {
            let mut out = vec![f64::NAN; vrs.len()];
            assert_eq!(i.get_float64(&vrs, &mut out), Status::Ok, "{vrs:?}");
            for ((vr, got), want) in vrs.iter().zip(out).zip(want) {
                close(
                    got,
                    want,
                    &format!("{kind:?} value reference {vr} in {vrs:?}"),
                );
            }
        }
    }
}

/// The direct dependencies of each output, state derivative and event indicator on the inputs
/// s_rel (1) and v_rel (2), from the paper: f = f_gas(s_rel) + f_damp(v_rel) (6); f_gas and p30
/// from the gas column (5), (7); f_damp, p12, p32 from the orifices (3), (4), (8) and the
/// valves (11), beta (12), lossPower = f_damp*v_rel, the valve position and both event
/// indicators from v_rel alone; f_rod = f - p0*A_R. The control input u_orifice (3, docs/model.md
/// D18) scales the piston orifice area a1: whatever depends on the orifices (eqs. 3, 4, 8-11,
/// and the valves' indicators through v_open) depends on it too. `energy`, the continuous
/// state itself, depends on no input but on that state (the knowns of an output are the
/// inputs, the continuous states and time).
const DEPENDENCIES: &[(u32, &[u32])] = &[
    (Vr::Energy as u32, &[Vr::Energy as u32]),
    (Vr::F as u32, &[1, 2, 3]),
    (Vr::FGas as u32, &[1]),
    (Vr::FDamp as u32, &[2, 3]),
    (Vr::P12 as u32, &[2, 3]),
    (Vr::P32 as u32, &[2, 3]),
    (Vr::P30 as u32, &[1]),
    (Vr::Beta as u32, &[2, 3]),
    (Vr::Valve as u32, &[2, 3]),
    (Vr::LossPower as u32, &[2, 3]),
    (Vr::FRod as u32, &[1, 2, 3]),
    (300, &[2, 3]),
    (301, &[2, 3]),
];

/// FMI 3.0, 2.2.10: fmi3GetNumberOfVariableDependencies gives the number of dependencies of a
/// dependent variable, fmi3GetVariableDependencies their independents and kinds, with
/// nDependencies the number given by the former. The FMU declares them for the unknowns of
/// <ModelStructure> (outputs, state derivatives, event indicators); the kind of each is
/// "dependent" (no particular structure: the forces are quadratic in v_rel and a power law in
/// s_rel). Inputs, parameters, calculated parameters, time and unknown value references have
/// none to give: fmi3Error. A wrong nDependencies is fmi3Error too.
#[test]
fn variable_dependencies_follow_the_papers_equations() {
    for kind in [Kind::ModelExchange, Kind::CoSimulation] {
        let (mut i, log) = new3(kind);
        for &(vr, deps) in DEPENDENCIES {
            assert_eq!(i.number_of_dependencies(vr), Ok(deps.len()), "{vr}");
            let want: Vec<_> = deps
                .iter()
                .map(|&d| (d, fmi_layer::fmi3::DependencyKind::Dependent))
                .collect();
            assert_eq!(i.dependencies(vr, deps.len()), Ok(want), "{vr}");
            assert_eq!(
                i.dependencies(vr, deps.len() + 1),
                Err(Status::Error),
                "{vr}"
            );
            assert!(log.last().contains("nDependencies"), "{}", log.last());
        }
        for vr in [
            1,
            2,
            3,
            Vr::Rho as u32,
            Vr::Relief as u32,
            Vr::Alpha as u32,
            0,
            9999,
        ] {
            assert_eq!(i.number_of_dependencies(vr), Err(Status::Error), "{vr}");
            assert_eq!(i.dependencies(vr, 0), Err(Status::Error), "{vr}");
        }
        // Both functions stay allowed after an fmi3Error (section 2.3.1: in every state).
        assert_eq!(i.mode(), Mode::Error);
        assert_eq!(i.number_of_dependencies(Vr::F as u32), Ok(3));
    }
}
