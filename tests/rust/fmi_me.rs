//! Imports `HydraulicDamper.fmu` with the `fmi` crate as an FMI 2.0 **Model Exchange** model:
//! instantiate → parameters → initialization → event iteration → continuous-time mode, then an
//! explicit integration of the continuous state `energy` by the importer while the input
//! velocity sweeps through the valve-opening velocity, with the valve events found from the
//! FMU's event indicators. Checked against the paper's equations evaluated independently in
//! `common/mod.rs`.

mod common;

use common::{assert_outputs, fmu_path, vr, Outputs, Params};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{Common, InstanceME, ModelExchange};
use fmi::EventFlags;

fn instantiate(import: &Fmi2Import, p: &Params, s0: f64, v0: f64) -> InstanceME {
    let mut inst = import
        .instantiate_me("damper-me", false, false)
        .expect("fmi2Instantiate (model exchange) failed");
    let (vrs, vals): (Vec<u32>, Vec<f64>) = p.reals().into_iter().unzip();
    Common::set_real(&mut inst, &vrs, &vals).expect("fmi2SetReal of the parameters failed");
    Common::set_integer(&mut inst, &[vr::N], &[p.n]).expect("fmi2SetInteger n failed");
    Common::set_boolean(
        &mut inst,
        &[vr::RELIEF, vr::RELIEF_SPLIT],
        &[i32::from(p.relief), i32::from(p.relief_split)],
    )
    .expect("fmi2SetBoolean relief, reliefSplit failed");
    Common::setup_experiment(&mut inst, None, 0.0, None).expect("fmi2SetupExperiment failed");
    Common::enter_initialization_mode(&mut inst).expect("fmi2EnterInitializationMode failed");
    // The inputs at the start time, so that initialization sets the valve consistently.
    Common::set_real(&mut inst, &[vr::S_REL, vr::V_REL], &[s0, v0]).unwrap();
    Common::exit_initialization_mode(&mut inst).expect("fmi2ExitInitializationMode failed");
    let mut flags = EventFlags::default();
    inst.new_discrete_states(&mut flags)
        .expect("fmi2NewDiscreteStates failed");
    assert!(!flags.discrete_states_need_update && !flags.terminate_simulation);
    inst.enter_continuous_time_mode()
        .expect("fmi2EnterContinuousTimeMode failed");
    inst
}

fn outputs(inst: &mut InstanceME) -> Outputs {
    let mut reals = [0.0; 9];
    Common::get_real(inst, &vr::REAL_OUTPUTS, &mut reals).expect("fmi2GetReal failed");
    let mut valve = [0];
    Common::get_integer(inst, &[vr::VALVE], &mut valve).expect("fmi2GetInteger failed");
    Outputs::from_reals(&reals, valve[0])
}

/// v(t) = a·(t − 0.5) s: through zero and both valve-opening velocities in 1 s; s(t) its integral.
fn input(t: f64, a: f64) -> (f64, f64) {
    (0.5 * a * (t - 0.5) * (t - 0.5) - 0.01, a * (t - 0.5))
}

#[test]
fn model_exchange_events_states_and_outputs_match_the_paper() {
    let import: Fmi2Import =
        fmi::import::from_path(fmu_path()).expect("fmi crate could not load the FMU");
    let p = Params::default();
    let v_open = (p.p12_limit() / p.p12_raw(1.0)).sqrt();
    // |v| reaches 2.05 v_open at both ends; the crossings t = 0.5 ∓ 1/4.1 are not on the grid.
    let a = 4.1 * v_open;
    let (s0, v0) = input(0.0, a);
    let mut inst = instantiate(&import, &p, s0, v0);
    let mut nx = [0.0];
    inst.get_continuous_states(&mut nx).unwrap();
    assert_eq!(nx, [0.0], "energy starts at 0 J");
    let (n, h) = (4_000usize, 1.0 / 4_000.0);
    let (mut energy, mut events, mut want_energy) = (0.0, Vec::new(), 0.0);
    // The valves' two indicators, then the end stops' two (constant 1: stops off, D17).
    let mut z_old = [0.0f64; 4];
    for k in 0..=n {
        let t = k as f64 * h;
        let (s, v) = input(t, a);
        inst.set_time(t).unwrap();
        Common::set_real(&mut inst, &[vr::S_REL, vr::V_REL], &[s, v]).unwrap();
        inst.set_continuous_states(&[energy]).unwrap();
        let mut z = [0.0f64; 4];
        inst.get_event_indicators(&mut z).unwrap();
        assert_eq!(z[2..], [1.0, 1.0]);
        if k > 0 && (z[0].signum() != z_old[0].signum() || z[1].signum() != z_old[1].signum()) {
            // A state event in (t − h, t]: event mode, update the valve, back.
            inst.enter_event_mode().unwrap();
            let mut flags = EventFlags::default();
            inst.new_discrete_states(&mut flags).unwrap();
            assert!(!flags.discrete_states_need_update);
            inst.enter_continuous_time_mode().unwrap();
            events.push(t);
        }
        z_old = z;
        // After the event iteration the outputs are the paper's for these inputs.
        let mut want = p.outputs(s, v);
        want.energy = energy;
        assert_outputs(&format!("t = {t}"), &outputs(&mut inst), &want);
        let mut dx = [0.0];
        inst.get_derivatives(&mut dx).unwrap();
        assert!((dx[0] - want.loss_power).abs() <= 1e-9 * want.loss_power.abs().max(1e-12));
        // The importer integrates the state (explicit Euler) and the test the paper's loss power.
        energy += h * dx[0];
        want_energy += h * want.loss_power;
    }
    // Valve events where |v| = v_open (the compression valve closes, the rebound valve opens),
    // found at the first sample after each crossing.
    let expect = [0.5 - 1.0 / 4.1, 0.5 + 1.0 / 4.1];
    assert_eq!(events.len(), expect.len(), "events at {events:?}");
    for (got, want) in events.iter().zip(expect) {
        assert!(
            (got - want).abs() <= h,
            "event at {got}, crossing at {want}"
        );
    }
    assert!((energy - want_energy).abs() <= 1e-12 * want_energy);
    let mut nominal = [0.0];
    inst.get_nominals_of_continuous_states(&mut nominal)
        .unwrap();
    assert!(nominal[0] > 0.0);
}
