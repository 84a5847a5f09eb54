//! Tests written to kill the mutants that `scripts/mutants.sh` found surviving in the FMI 3.0
//! face (`fmi3/instance.rs`) and at the force check of the damper's hot path
//! (`model/damper/mod.rs`, `hot_at`, through the FMI 3.0 setters) (docs/mutants.md). The
//! expected values are written out here from the FMI 3.0 standard's text and the paper's
//! formulas, never taken from the code under test.

use crate::model::damper::variables::Vr;
use crate::model::damper::Damper;
use fmi_layer::fmi2::instance::{Instance as Inst, Logger};
use fmi_layer::fmi2::machine::{Func, Kind, Mode, Status};
use fmi_layer::model::table::Start;
use fmi_layer::model::Model;
use std::sync::{Arc, Mutex};

type Instance = Inst<Damper>;

#[derive(Clone, Default)]
struct Collect(Arc<Mutex<Vec<String>>>);

impl Logger for Collect {
    fn log(&self, _name: &str, _status: Status, _category: &str, message: &str) {
        self.0.lock().unwrap().push(message.into());
    }
}

impl Collect {
    fn last(&self) -> String {
        self.0.lock().unwrap().last().cloned().unwrap_or_default()
    }
}

fn new3(kind: Kind) -> (Instance, Collect) {
    let log = Collect::default();
    let i = fmi_layer::fmi3::new_instance("t", kind, Some(Box::new(log.clone())), false, None);
    (i, log)
}

/// The table's start value of a Real or Integer parameter (the experiment's parameters).
fn start(vr: Vr) -> f64 {
    match Damper::INFO.lookup(vr as u32).unwrap().start {
        Some(Start::Real(x)) => x,
        Some(Start::Integer(n)) => f64::from(n),
        _ => unreachable!("{vr:?} has no numeric start"),
    }
}

/// The constants of eqs. (3), (10), (15) for the parameters `par` gives: (lambda, alpha, c,
/// p12_limit).
fn paper_constants_of(par: impl Fn(Vr) -> f64) -> (f64, f64, f64, f64) {
    let (cd1, cd2, n) = (par(Vr::Cd1), par(Vr::Cd2), par(Vr::N));
    let (a1, a2, ap, ar) = (par(Vr::A1), par(Vr::A2), par(Vr::AP), par(Vr::AR));
    // eq. (10): lambda = p32/p12, alpha = A_P + lambda*A_R
    let lambda = (cd1 / cd2).powi(2) * (n * a1 / a2).powi(2) * (ar / ap).powi(2);
    let alpha = ap + lambda * ar;
    // eq. (3): p12 = c*v|v| with c = rho/(2 n^2 Cd1^2) (A_P/a1)^2
    let c = par(Vr::Rho) / (2.0 * n * n * cd1 * cd1) * (ap / a1).powi(2);
    // eq. (15): (p12)_o = nu*k*X_i/alpha
    let limit = par(Vr::Nu) * par(Vr::K) * par(Vr::XI) / alpha;
    (lambda, alpha, c, limit)
}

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

// ---- the instantiation token and the counts (FMI 3.0, sections 2.3.1, 3.2.4) -----------------

/// `fmi3Instantiate*` receive the `instantiationToken` of modelDescription.xml, which the FMU
/// uses to check that the XML belongs to the binary (FMI 3.0, 2.3.1). This FMU documents it as
/// a GUID-shaped 128-bit FNV-1a hash of its interface (`instantiation_token`), so it has the
/// form {8-4-4-4-12 lower-case hex digits}, and the FMI 3.0 interface (capabilities, event
/// indicators as variables) is another than the FMI 2.0 one, so it is not the FMI 2.0 GUID.
#[test]
fn the_instantiation_token_is_a_guid_of_its_own() {
    let token = fmi_layer::fmi3::instantiation_token::<Damper>();
    let inner = token
        .strip_prefix('{')
        .and_then(|t| t.strip_suffix('}'))
        .unwrap_or_else(|| panic!("{token} is not in braces"));
    let groups: Vec<&str> = inner.split('-').collect();
    assert_eq!(
        groups.iter().map(|g| g.len()).collect::<Vec<_>>(),
        [8, 4, 4, 4, 12],
        "{token}"
    );
    assert!(
        groups.iter().all(|g| g
            .bytes()
            .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))),
        "{token}"
    );
    assert_ne!(token, fmi_layer::fmi2::guid::<Damper>());
    // The instance made for FMI 3.0 carries it (it seals the serialized FMU states).
    let (i, _) = new3(Kind::CoSimulation);
    assert_eq!(i.guid(), token);
}

/// fmi3GetNumberOfEventIndicators and fmi3GetNumberOfContinuousStates (FMI 3.0, 3.2.4, allowed
/// in Instantiated among others): the damper has one event indicator per relief valve (the
/// rebound and the compression valve each open at their own velocity, eq. (11)) and one per end
/// stop (docs/model.md D17; constant 1 without stops), and one
/// continuous state, the dissipated energy (the integral of lossPower = f_damp*v_rel); the
/// forces are algebraic in the inputs.
#[test]
fn the_numbers_of_event_indicators_and_states_are_the_models() {
    let (mut i, _) = new3(Kind::ModelExchange);
    assert_eq!(i.number_of(Func::GetNumberOfEventIndicators), Ok(4));
    assert_eq!(i.number_of(Func::GetNumberOfContinuousStates), Ok(1));
}

// ---- fmi3GetFloat64 of time and of the event indicators ---------------------------------------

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

// ---- fmi3GetNumberOfVariableDependencies / fmi3GetVariableDependencies ------------------------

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

// ---- model/damper/mod.rs: an input whose force f = f_gas + f_damp is not finite is refused ----

/// Parameters within their declared ranges that make both force terms of eq. (6) of the order
/// of f64::MAX at |v_rel| < 1 m/s (so that the loss power f_damp*v_rel stays finite): the gas
/// force near its volume limit with gamma = 100 (eqs. (5), (7)); the damping force with a
/// piston of A_P = 2 m2 and a rod of A_R = 1 m2 (so that the gas pressure p30 = -f_gas/A_R
/// stays finite too) and a fluid density rho chosen so that alpha*c = 1.5e308 (eqs. (3), (8),
/// (10)); the relief valves off. Returns the instance after initialization and, from the
/// paper's formulas, (s_rel, f_gas(s_rel), alpha*c) with f_gas(s_rel) = -1.2e308.
fn extreme(kind: Kind) -> (Instance, Collect, f64, f64, f64) {
    let (ap, ar, gamma) = (2.0, 1.0, 100.0);
    // alpha and c/rho do not depend on rho: c = rho*c1 with c1 = c(rho = 1).
    let with = |rho: f64| {
        move |vr: Vr| match vr {
            Vr::AP => ap,
            Vr::AR => ar,
            Vr::Rho => rho,
            _ => start(vr),
        }
    };
    let (_, alpha, c1, _) = paper_constants_of(with(1.0));
    let rho = 1.5e308 / (alpha * c1);
    let (_, alpha, c, _) = paper_constants_of(with(rho));
    let alpha_c = alpha * c;
    assert!((alpha_c / 1.5e308 - 1.0).abs() < 1e-12, "{alpha_c}");
    let (mut i, log) = new3(kind);
    assert_eq!(i.set_boolean(&[Vr::Relief as u32], &[false]), Status::Ok);
    assert_eq!(
        i.set_float64(
            &[
                Vr::Rho as u32,
                Vr::Gamma as u32,
                Vr::AP as u32,
                Vr::AR as u32
            ],
            &[rho, gamma, ap, ar]
        ),
        Status::Ok
    );
    assert_eq!(i.enter_initialization_mode3(None, 0.0, None), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok, "{}", log.last());
    if kind == Kind::ModelExchange {
        assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    }
    let (v0, p0) = (start(Vr::V0), start(Vr::P0));
    // f_gas = -p30*A_R = (1 - (V0/V)^gamma)*p0*A_R, eqs. (5), (7): the volume for -1.2e308.
    let ratio = 1.2e308 / (p0 * ar) + 1.0;
    let vol = v0 / ratio.powf(1.0 / gamma);
    let s = (vol - v0) / ar;
    let f_gas = (1.0 - (v0 / (v0 + ar * s)).powf(gamma)) * p0 * ar;
    assert!((f_gas / -1.2e308 - 1.0).abs() < 1e-9, "{f_gas}");
    (i, log, s, f_gas, alpha_c)
}

/// The rule (README, bad input): an input whose force f = f_gas + f_damp, eq. (6), is not
/// finite is refused by the setter (fmi3Error naming v_rel and its allowed range); an input
/// whose f is finite is accepted, and f is the sum, even where each term is near f64::MAX.
/// Three inputs, with f_gas = -1.2e308 (compression near the gas volume limit):
/// - f_damp = +0.7e308 (v_rel > 0): f = -0.5e308 is finite: accepted, although the difference
///   and the product of the two terms overflow;
/// - f_damp = -0.7e308 (v_rel < 0): f overflows to -inf: refused, although the difference of
///   the two terms is finite;
/// - f_damp = +1.0e308 (v_rel > 0): f = -0.2e308: accepted.
#[test]
fn an_input_is_refused_exactly_when_its_total_force_overflows() {
    for kind in [Kind::CoSimulation, Kind::ModelExchange] {
        for target in [0.7e308f64, -0.7e308, 1.0e308] {
            let (mut i, log, s, f_gas, alpha_c) = extreme(kind);
            let v = target.signum() * (target.abs() / alpha_c).sqrt();
            // f_damp = alpha*c*v|v|, eq. (8) with the valve closed (no relief valves).
            let f_damp = alpha_c * v * v.abs();
            assert!(v.abs() < 1.0 && (f_damp * v).is_finite(), "{v}");
            let f = f_gas + f_damp;
            let got = i.set_float64(&[1, 2], &[s, v]);
            if f.is_finite() {
                assert_eq!(
                    got,
                    Status::Ok,
                    "{kind:?}: f_damp {f_damp:e}: {}",
                    log.last()
                );
                let mut out = [f64::NAN; 3];
                let vrs = [Vr::F, Vr::FGas, Vr::FDamp].map(|x| x as u32);
                assert_eq!(i.get_float64(&vrs, &mut out), Status::Ok);
                // Each term within 1e-9 of the formula (gamma = 100 multiplies the rounding
                // of V by 100), the sum within the two terms' absolute errors.
                let tol = 1e-9 * f_gas.abs();
                assert!((out[1] - f_gas).abs() <= tol, "f_gas {} vs {f_gas}", out[1]);
                assert!(
                    (out[2] - f_damp).abs() <= tol,
                    "f_damp {} vs {f_damp}",
                    out[2]
                );
                assert!((out[0] - f).abs() <= 2.0 * tol, "f {} vs {f}", out[0]);
            } else {
                assert_eq!(got, Status::Error, "{kind:?}: f_damp {f_damp:e}");
                let msg = log.last();
                assert!(
                    msg.contains("v_rel") && msg.contains("allowed range"),
                    "{msg}"
                );
            }
        }
    }
}
