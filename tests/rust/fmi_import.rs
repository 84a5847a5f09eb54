//! Imports `HydraulicDamper.fmu` with the `fmi` crate (rust-fmi's importer) as an FMI 2.0
//! Co-Simulation slave and checks its outputs against the paper's equations, evaluated
//! independently in `common/mod.rs`.

mod common;

use common::{assert_outputs, close, fmu_path, vr, Outputs, Params};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::schema::Causality;
use fmi::traits::{FmiImport, FmiStatus};

/// Communication step size of the tests.
const H: f64 = 1e-3;

/// One co-simulation instance, initialized and ready to step.
struct Sim {
    // Declared first so that it is dropped (fmi2FreeInstance) before the unpacked FMU is.
    inst: InstanceCS,
    _import: Fmi2Import,
    params: Params,
    time: f64,
    /// Energy dissipated so far, summed up by the test from the paper's lossPower.
    energy: f64,
}

fn load() -> Fmi2Import {
    fmi::import::from_path(fmu_path()).expect("fmi crate could not load the FMU")
}

fn instantiate(import: &Fmi2Import, name: &str, p: &Params) -> InstanceCS {
    let mut inst = import
        .instantiate_cs(name, false, true)
        .expect("fmi2Instantiate (co-simulation) failed");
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
    Common::exit_initialization_mode(&mut inst).expect("fmi2ExitInitializationMode failed");
    inst
}

impl Sim {
    fn new(params: Params) -> Sim {
        let import = load();
        let inst = instantiate(&import, "damper", &params);
        Sim {
            inst,
            _import: import,
            params,
            time: 0.0,
            energy: 0.0,
        }
    }

    fn set_inputs(&mut self, s: f64, v: f64) {
        Common::set_real(&mut self.inst, &[vr::S_REL, vr::V_REL], &[s, v])
            .expect("fmi2SetReal of the inputs failed");
    }

    fn outputs(&mut self) -> Outputs {
        let mut reals = [0.0; 9];
        Common::get_real(&mut self.inst, &vr::REAL_OUTPUTS, &mut reals)
            .expect("fmi2GetReal of the outputs failed");
        let mut valve = [0];
        Common::get_integer(&mut self.inst, &[vr::VALVE], &mut valve)
            .expect("fmi2GetInteger valve failed");
        Outputs::from_reals(&reals, valve[0])
    }

    fn step(&mut self) {
        self.inst
            .do_step(self.time, H, true)
            .expect("fmi2DoStep failed");
        self.time += H;
    }

    /// Sets the inputs, checks the direct-feedthrough outputs at the current communication
    /// point, steps with the inputs held and checks the outputs (and the energy) again.
    fn check_step(&mut self, case: &str, s: f64, v: f64) {
        self.set_inputs(s, v);
        let mut want = self.params.outputs(s, v);
        want.energy = self.energy;
        let got = self.outputs();
        assert_outputs(
            &format!("{case}, before doStep at t={}", self.time),
            &got,
            &want,
        );

        self.step();
        self.energy += want.loss_power * H;
        want.energy = self.energy;
        let got = self.outputs();
        assert_outputs(
            &format!("{case}, after doStep to t={}", self.time),
            &got,
            &want,
        );
    }

    fn terminate(mut self) {
        Common::terminate(&mut self.inst).expect("fmi2Terminate failed");
    }
}

/// (s_rel, v_rel) pairs whose raw p12 stays below the relief limit of the default parameters.
const CLOSED: [(f64, f64); 6] = [
    (0.0, 0.0),
    (0.02, 0.005),
    (-0.03, -0.008),
    (0.1, 0.001),
    (-0.2, -0.009),
    (0.05, 0.0),
];

/// (s_rel, v_rel) pairs whose raw p12 exceeds the relief limit of the default parameters.
const OPEN: [(f64, f64); 5] = [
    (0.05, 0.2),
    (-0.05, -0.2),
    (0.0, 1.0),
    (0.01, -0.5),
    (-0.1, 0.05),
];

#[test]
fn model_description_matches_interface() {
    let import = load();
    let md = import.model_description();
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.model_name, "HydraulicDamper");
    let cs = md
        .co_simulation
        .as_ref()
        .expect("no <CoSimulation> element");
    assert_eq!(cs.model_identifier, "HydraulicDamper");

    let expected: [(u32, &str, Causality); 31] = [
        (1, "s_rel", Causality::Input),
        (2, "v_rel", Causality::Input),
        (10, "f", Causality::Output),
        (11, "f_gas", Causality::Output),
        (12, "f_damp", Causality::Output),
        (13, "p12", Causality::Output),
        (14, "p32", Causality::Output),
        (15, "p30", Causality::Output),
        (16, "beta", Causality::Output),
        (17, "valve", Causality::Output),
        (18, "lossPower", Causality::Output),
        (19, "energy", Causality::Output),
        (100, "rho", Causality::Parameter),
        (101, "Cd1", Causality::Parameter),
        (102, "Cd2", Causality::Parameter),
        (103, "A_P", Causality::Parameter),
        (104, "A_R", Causality::Parameter),
        (105, "a1", Causality::Parameter),
        (106, "a2", Causality::Parameter),
        (107, "gamma", Causality::Parameter),
        (108, "V0", Causality::Parameter),
        (109, "p0", Causality::Parameter),
        (110, "n", Causality::Parameter),
        (111, "relief", Causality::Parameter),
        (112, "nu", Causality::Parameter),
        (113, "k", Causality::Parameter),
        (114, "m", Causality::Parameter),
        (115, "X_i", Causality::Parameter),
        (200, "lambda", Causality::CalculatedParameter),
        (201, "alpha", Causality::CalculatedParameter),
        (202, "p12_limit", Causality::CalculatedParameter),
    ];
    for (vr, name, causality) in expected {
        let var = md
            .model_variable_by_name(name)
            .unwrap_or_else(|_| panic!("modelDescription has no variable {name}"));
        assert_eq!(var.value_reference, vr, "value reference of {name}");
        assert_eq!(var.causality, causality, "causality of {name}");
    }
}

#[test]
fn closed_valve_regime_matches_paper() {
    let p = Params::default();
    let mut sim = Sim::new(p);
    for (s, v) in CLOSED {
        assert!(
            p.p12_raw(v).abs() < p.p12_limit(),
            "test data: ({s}, {v}) is not closed"
        );
        sim.check_step("relief on, valve closed", s, v);
    }
    sim.terminate();
}

#[test]
fn relief_regime_matches_paper() {
    let p = Params::default();
    let mut sim = Sim::new(p);
    for (s, v) in OPEN {
        assert!(
            p.p12_raw(v).abs() > p.p12_limit(),
            "test data: ({s}, {v}) is not open"
        );
        sim.check_step("relief on, valve open", s, v);
        let o = sim.outputs();
        assert_eq!(
            o.valve,
            if v > 0.0 { 1 } else { -1 },
            "valve sign for v={v}"
        );
        assert!(close(o.p12.abs(), p.p12_limit()), "|p12| must be the limit");
    }
    // and back into the closed regime, alternating
    for ((s0, v0), (s1, v1)) in CLOSED.iter().zip(OPEN.iter()) {
        sim.check_step("relief on, closing", *s0, *v0);
        sim.check_step("relief on, opening", *s1, *v1);
    }
    sim.terminate();
}

#[test]
fn conventional_damper_has_no_limit() {
    let p = Params {
        relief: false,
        ..Params::default()
    };
    let mut sim = Sim::new(p);
    for (s, v) in OPEN.iter().chain(CLOSED.iter()) {
        sim.check_step("relief off", *s, *v);
        let o = sim.outputs();
        assert_eq!(o.valve, 0, "valve must stay closed without relief");
        assert!(
            close(o.p12, p.p12_raw(*v)),
            "p12 must not be limited without relief"
        );
    }
    sim.terminate();
}

#[test]
fn non_default_parameters_are_honoured() {
    let p = Params {
        rho: 850.0,
        cd1: 0.65,
        cd2: 0.6,
        a_p: 2.0e-3,
        a_r: 2.8e-4,
        a1: 2.5e-6,
        a2: 4.0e-6,
        gamma: 1.3,
        v0: 2.2e-4,
        p0: 12.0e5,
        n: 4,
        relief: true,
        relief_split: false, // eq. (11) as printed
        nu: 1.3,
        k: 20000.0,
        m: 300.0,
        x_i: 2.5e-3,
    };
    let mut sim = Sim::new(p);

    let mut calc = [0.0; 3];
    Common::get_real(
        &mut sim.inst,
        &[vr::LAMBDA, vr::ALPHA, vr::P12_LIMIT],
        &mut calc,
    )
    .expect("fmi2GetReal of the calculated parameters failed");
    for ((name, got), want) in ["lambda", "alpha", "p12_limit"].iter().zip(calc).zip([
        p.lambda(),
        p.alpha(),
        p.p12_limit(),
    ]) {
        assert!(close(got, want), "{name} = {got:e}, expected {want:e}");
    }

    let mut seen_open = false;
    let mut seen_closed = false;
    for (s, v) in [
        (0.0, 0.004),
        (0.03, -0.006),
        (-0.1, 0.3),
        (0.2, -0.7),
        (0.0, 0.0),
    ] {
        let open = p.p12_raw(v).abs() >= p.p12_limit();
        seen_open |= open;
        seen_closed |= !open;
        sim.check_step("non-default parameters", s, v);
    }
    assert!(
        seen_open && seen_closed,
        "test data must cover both regimes"
    );
    sim.terminate();
}

#[test]
fn defaults_apply_when_nothing_is_set() {
    let import = load();
    let mut inst = import
        .instantiate_cs("defaults", false, true)
        .expect("fmi2Instantiate failed");
    Common::setup_experiment(&mut inst, None, 0.0, None).expect("fmi2SetupExperiment failed");
    Common::enter_initialization_mode(&mut inst).expect("fmi2EnterInitializationMode failed");
    Common::exit_initialization_mode(&mut inst).expect("fmi2ExitInitializationMode failed");
    let mut sim = Sim {
        inst,
        _import: import,
        params: Params::default(),
        time: 0.0,
        energy: 0.0,
    };
    sim.check_step("defaults, closed", 0.01, 0.003);
    sim.check_step("defaults, open", -0.01, -0.3);
    sim.terminate();
}

#[test]
fn reset_restores_defaults_and_zero_energy() {
    let mut sim = Sim::new(Params {
        n: 4,
        relief: false,
        rho: 900.0,
        ..Params::default()
    });
    sim.check_step("before reset", 0.02, 0.4);
    assert!(sim.outputs().energy > 0.0);

    Common::reset(&mut sim.inst).expect("fmi2Reset failed");
    Common::setup_experiment(&mut sim.inst, None, 0.0, None).expect("fmi2SetupExperiment failed");
    Common::enter_initialization_mode(&mut sim.inst).expect("fmi2EnterInitializationMode failed");
    Common::exit_initialization_mode(&mut sim.inst).expect("fmi2ExitInitializationMode failed");
    // after fmi2Reset all variables have their start values again
    sim.time = 0.0;
    sim.energy = 0.0;
    sim.params = Params::default();
    sim.check_step("after reset", -0.02, -0.4);
    sim.check_step("after reset", 0.01, 0.002);
    sim.terminate();
}

fn bits(o: &Outputs) -> ([u64; 9], i32) {
    let mut b = [0; 9];
    for (slot, (_, x)) in b.iter_mut().zip(o.reals()) {
        *slot = x.to_bits();
    }
    (b, o.valve)
}

/// Steps through a fixed input sequence and returns the outputs after each step.
fn run_sequence(sim: &mut Sim) -> Vec<Outputs> {
    let seq = [(0.01, 0.3), (0.02, -0.004), (-0.05, -0.8), (0.0, 0.0)];
    seq.iter()
        .map(|&(s, v)| {
            sim.set_inputs(s, v);
            sim.step();
            sim.outputs()
        })
        .collect()
}

#[test]
fn fmu_state_round_trip_is_bit_identical() {
    let import = load();
    let cs = import.model_description().co_simulation.as_ref().unwrap();
    assert_eq!(
        cs.can_get_and_set_fmu_state,
        Some(true),
        "interface promises canGetAndSetFMUstate"
    );
    assert_eq!(
        cs.can_serialize_fmu_state,
        Some(true),
        "interface promises canSerializeFMUstate"
    );
    drop(import);

    let mut sim = Sim::new(Params::default());
    sim.check_step("history before the snapshot", 0.03, 0.5);
    sim.set_inputs(-0.02, -0.006);
    let at_snapshot = sim.outputs();
    let t_snapshot = sim.time;
    let state = sim.inst.get_fmu_state().expect("fmi2GetFMUstate failed");
    let serialized = sim
        .inst
        .serialize_fmu_state(&state)
        .expect("fmi2SerializeFMUstate failed");

    let first = run_sequence(&mut sim);

    // restore in the same instance
    sim.inst
        .set_fmu_state(&state)
        .ok()
        .expect("fmi2SetFMUstate failed");
    assert_eq!(
        bits(&sim.outputs()),
        bits(&at_snapshot),
        "outputs right after fmi2SetFMUstate must be those at the snapshot"
    );
    sim.time = t_snapshot;
    let second = run_sequence(&mut sim);

    // restore from the serialized bytes
    let restored = sim
        .inst
        .deserialize_fmu_state(&serialized)
        .expect("fmi2DeSerializeFMUstate failed");
    sim.inst
        .set_fmu_state(&restored)
        .ok()
        .expect("fmi2SetFMUstate (deserialized) failed");
    assert_eq!(bits(&sim.outputs()), bits(&at_snapshot));
    sim.time = t_snapshot;
    let third = run_sequence(&mut sim);

    // and in a fresh instance of another import
    let mut other = Sim::new(Params::default());
    let restored = other
        .inst
        .deserialize_fmu_state(&serialized)
        .expect("fmi2DeSerializeFMUstate in a new instance failed");
    other
        .inst
        .set_fmu_state(&restored)
        .ok()
        .expect("fmi2SetFMUstate in a new instance failed");
    assert_eq!(bits(&other.outputs()), bits(&at_snapshot));
    other.time = t_snapshot;
    let fourth = run_sequence(&mut other);

    for (i, (((a, b), c), d)) in first
        .iter()
        .zip(&second)
        .zip(&third)
        .zip(&fourth)
        .enumerate()
    {
        assert_eq!(bits(a), bits(b), "step {i}: after fmi2SetFMUstate");
        assert_eq!(bits(a), bits(c), "step {i}: after deserialization");
        assert_eq!(bits(a), bits(d), "step {i}: deserialized in a new instance");
    }
    // the energy of the replayed runs continued from the snapshot, not from zero
    assert!(first.last().unwrap().energy > at_snapshot.energy);
    assert!(at_snapshot.energy > 0.0);

    sim.terminate();
    other.terminate();
}

#[test]
fn variable_step_sizes_accumulate_energy() {
    let p = Params::default();
    let mut sim = Sim::new(p);
    let steps = [
        (1e-3, 0.01, 0.2),
        (2.5e-3, -0.02, -0.004),
        (1e-4, 0.0, 0.7),
        (0.01, 0.03, -0.3),
        (3.3e-3, -0.01, 0.008),
    ];
    for (h, s, v) in steps {
        sim.set_inputs(s, v);
        let mut want = p.outputs(s, v);
        sim.inst
            .do_step(sim.time, h, true)
            .expect("fmi2DoStep failed");
        sim.time += h;
        sim.energy += want.loss_power * h;
        want.energy = sim.energy;
        assert_outputs(&format!("step of {h} s"), &sim.outputs(), &want);
    }
    sim.terminate();
}

#[test]
fn out_of_domain_input_is_refused_and_fmu_state_recovers() {
    let p = Params::default();
    let mut sim = Sim::new(p);
    sim.check_step("before the error", 0.02, 0.3);
    sim.set_inputs(0.02, 0.3);
    let before = sim.outputs();
    let state = sim.inst.get_fmu_state().expect("fmi2GetFMUstate failed");

    // eq. (5) needs a positive gas volume V0 + A_R·z
    let z_bad = -1.01 * p.v0 / p.a_r;
    assert!(
        Common::set_real(&mut sim.inst, &[vr::S_REL], &[z_bad]).is_err(),
        "s_rel = {z_bad} m (gas volume {} m3) must be refused",
        p.v0 + p.a_r * z_bad
    );

    // FMI 2.0 §2.1.8: after fmi2Error a formerly stored state can be restored
    sim.inst
        .set_fmu_state(&state)
        .ok()
        .expect("fmi2SetFMUstate after an error failed");
    assert_eq!(bits(&sim.outputs()), bits(&before));
    // z just inside the domain is accepted and follows eq. (5)
    let z_edge = -0.99 * p.v0 / p.a_r;
    sim.check_step("after restoring", z_edge, -0.002);
    sim.check_step("after restoring", 0.0, 0.0);
    sim.terminate();
}

#[test]
fn directional_derivatives_match_paper() {
    let p = Params::default();
    let mut sim = Sim::new(p);
    let md = sim._import.model_description();
    assert_eq!(
        md.co_simulation
            .as_ref()
            .unwrap()
            .provides_directional_derivative,
        Some(true)
    );
    // d p12_raw / d v = rho/(2 n² Cd1²)(A_P/a1)² · 2|v|
    let n = f64::from(p.n);
    let c = p.rho / (2.0 * n * n * p.cd1 * p.cd1) * (p.a_p / p.a1).powi(2);
    for (s, v) in CLOSED.iter().chain(OPEN.iter()) {
        sim.set_inputs(*s, *v);
        let open = p.p12_raw(*v).abs() >= p.p12_limit();
        let dp12_dv = if open { 0.0 } else { 2.0 * c * v.abs() };
        // split form (the default, docs/model.md D7), valve open: d(A_R·λ·c·v|v|)/dv is left
        let dfdamp_dv = if open && p.relief_split {
            2.0 * p.a_r * p.lambda() * c * v.abs()
        } else {
            p.alpha() * dp12_dv
        };
        // f_gas = p0·A_R·(1 − (V0/V)^γ), V = V0 + A_R·z
        let vol = p.v0 + p.a_r * s;
        let dfgas_ds =
            p.p0 * p.a_r * p.gamma * p.v0.powf(p.gamma) * vol.powf(-p.gamma - 1.0) * p.a_r;
        // the fmi crate wants as many knowns as unknowns: query the outputs two at a time
        for (unknowns, ds, dv) in [
            ([vr::F, vr::F_GAS], [dfgas_ds, dfgas_ds], [dfdamp_dv, 0.0]),
            ([vr::F_DAMP, vr::P12], [0.0, 0.0], [dfdamp_dv, dp12_dv]),
        ] {
            for (seed, want) in [([1.0, 0.0], ds), ([0.0, 1.0], dv)] {
                let mut got = [0.0; 2];
                Common::get_directional_derivative(
                    &sim.inst,
                    &unknowns,
                    &[vr::S_REL, vr::V_REL],
                    &seed,
                    &mut got,
                )
                .expect("fmi2GetDirectionalDerivative failed");
                for (u, (g, w)) in unknowns.iter().zip(got.iter().zip(want)) {
                    assert!(
                        close(*g, w),
                        "({s}, {v}), seed {seed:?}: d(vr {u}) = {g:e}, expected {w:e}"
                    );
                }
            }
        }
    }
    sim.terminate();
}
