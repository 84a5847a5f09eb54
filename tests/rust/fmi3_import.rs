//! Imports `HydraulicDamper-fmi3.fmu` with the `fmi` crate's FMI 3.0 importer: Co-Simulation
//! (instantiate → parameters → fmi3EnterInitializationMode → fmi3DoStep over a velocity sweep
//! through both valve openings) and Model Exchange (event iteration, continuous-time mode, the
//! state `energy` integrated by the importer), against the paper's equations evaluated
//! independently in `common/mod.rs`.

mod common;

use common::{assert_outputs, close, fmu_path, vr, Outputs, Params};
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation, Common, Fmi3Model, GetSet, ModelExchange};
use fmi::EventFlags;

const H: f64 = 1e-3;

fn load() -> Fmi3Import {
    let p = fmu_path();
    let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
    let p3 = p.with_file_name(format!("{stem}-fmi3.fmu"));
    fmi::import::from_path(&p3).expect("fmi crate could not load the FMI 3.0 FMU")
}

fn set_params<I: GetSet>(inst: &mut I, p: &Params) {
    let (vrs, vals): (Vec<u32>, Vec<f64>) = p.reals().into_iter().unzip();
    inst.set_float64(&vrs, &vals)
        .expect("fmi3SetFloat64 of the parameters failed");
    inst.set_int32(&[vr::N], &[p.n])
        .expect("fmi3SetInt32 n failed");
    inst.set_boolean(&[vr::RELIEF, vr::RELIEF_SPLIT], &[p.relief, p.relief_split])
        .expect("fmi3SetBoolean relief, reliefSplit failed");
}

fn outputs<I: GetSet>(inst: &mut I) -> Outputs {
    let mut reals = [0.0; 9];
    inst.get_float64(&vr::REAL_OUTPUTS, &mut reals)
        .expect("fmi3GetFloat64 failed");
    let mut valve = [0];
    inst.get_int32(&[vr::VALVE], &mut valve)
        .expect("fmi3GetInt32 failed");
    Outputs::from_reals(&reals, valve[0])
}

/// v(t) = a·(t − 0.5): through zero and both valve-opening velocities in 1 s; s(t) its integral.
fn input(t: f64, a: f64) -> (f64, f64) {
    (0.5 * a * (t - 0.5) * (t - 0.5) - 0.01, a * (t - 0.5))
}

#[test]
fn co_simulation_through_the_fmi_crate_matches_the_paper() {
    let import = load();
    let p = Params::default();
    let v_open = (p.p12_limit() / p.p12_raw(1.0)).sqrt();
    let a = 4.1 * v_open;
    let mut inst = import
        .instantiate_cs("damper3", false, true, false, false, &[])
        .expect("fmi3InstantiateCoSimulation failed");
    set_params(&mut inst, &p);
    inst.enter_initialization_mode(None, 0.0, None)
        .expect("fmi3EnterInitializationMode failed");
    inst.exit_initialization_mode()
        .expect("fmi3ExitInitializationMode failed");
    let (mut t, mut energy) = (0.0, 0.0);
    let mut valves = std::collections::BTreeSet::new();
    for _ in 0..1000 {
        let (s, v) = input(t, a);
        inst.set_float64(&[vr::S_REL, vr::V_REL], &[s, v])
            .expect("fmi3SetFloat64 of the inputs failed");
        let mut want = p.outputs(s, v);
        let got = outputs(&mut inst);
        want.energy = energy;
        assert_outputs(&format!("t = {t}"), &got, &want);
        let (mut ev, mut term, mut early, mut last) = (true, true, true, -1.0);
        inst.do_step(t, H, true, &mut ev, &mut term, &mut early, &mut last)
            .expect("fmi3DoStep failed");
        assert!(!ev && !term && !early);
        energy += want.loss_power * H;
        t += H;
        assert_eq!(last, t);
        valves.insert(got.valve);
    }
    assert_eq!(valves.into_iter().collect::<Vec<_>>(), vec![-1, 0, 1]);
    let got = outputs(&mut inst);
    assert!(close(got.energy, energy), "{} vs {energy}", got.energy);
    inst.terminate().expect("fmi3Terminate failed");
}

#[test]
fn model_exchange_through_the_fmi_crate_matches_the_paper() {
    let import = load();
    let p = Params::default();
    let v_open = (p.p12_limit() / p.p12_raw(1.0)).sqrt();
    let a = 4.1 * v_open;
    let mut inst = import
        .instantiate_me("damper3-me", false, true)
        .expect("fmi3InstantiateModelExchange failed");
    set_params(&mut inst, &p);
    inst.enter_initialization_mode(None, 0.0, None)
        .expect("fmi3EnterInitializationMode failed");
    let (s0, v0) = input(0.0, a);
    inst.set_float64(&[vr::S_REL, vr::V_REL], &[s0, v0])
        .unwrap();
    inst.exit_initialization_mode()
        .expect("fmi3ExitInitializationMode failed");
    let mut flags = EventFlags::default();
    inst.update_discrete_states(&mut flags)
        .expect("fmi3UpdateDiscreteStates failed");
    assert!(!flags.discrete_states_need_update && !flags.terminate_simulation);
    inst.enter_continuous_time_mode()
        .expect("fmi3EnterContinuousTimeMode failed");
    // The valves' two indicators, then the end stops' two (constant 1: stops off, D17).
    let mut z_prev = [0.0; 4];
    inst.get_event_indicators(&mut z_prev).unwrap();
    let (mut t, mut x) = (0.0, [0.0]);
    let mut events = 0;
    for _ in 0..1000 {
        // explicit Euler of der(energy) = lossPower, the valve frozen between events
        let mut dx = [0.0];
        inst.get_continuous_state_derivatives(&mut dx).unwrap();
        x[0] += H * dx[0];
        t += H;
        inst.set_time(t).unwrap();
        let (s, v) = input(t, a);
        inst.set_float64(&[vr::S_REL, vr::V_REL], &[s, v]).unwrap();
        inst.set_continuous_states(&x).unwrap();
        let mut z = [0.0; 4];
        inst.get_event_indicators(&mut z).unwrap();
        if z.iter().zip(&z_prev).any(|(a, b)| (a > &0.0) != (b > &0.0)) {
            inst.enter_event_mode().expect("fmi3EnterEventMode failed");
            inst.update_discrete_states(&mut flags).unwrap();
            inst.enter_continuous_time_mode().unwrap();
            events += 1;
        }
        z_prev = z;
        let mut want = p.outputs(s, v);
        want.energy = x[0];
        let got = outputs(&mut inst);
        assert_outputs(&format!("t = {t}"), &got, &want);
    }
    // v sweeps from −2.05 v_open to +2.05 v_open: the compression valve closes, the rebound
    // valve opens.
    assert_eq!(events, 2);
    inst.terminate().expect("fmi3Terminate failed");
}
