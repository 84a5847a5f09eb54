//! Instances of `HydraulicDamper.fmu` on several threads at once (issue 4, capability 5).
//!
//! 16 instances on 8 threads, each driven through the same input sequence, must give outputs
//! bit-identical to one instance run alone. The `fmi` crate's instance holds a raw component
//! pointer and is not `Send`, so every thread instantiates its own two instances from the one
//! shared import (the FMI standard allows instances of one FMU to be used concurrently as long as
//! each instance is called by one thread at a time) and interleaves their steps.

mod common;

use std::sync::Barrier;

use common::{close, fmu_path, vr, Params};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};

const THREADS: usize = 8;
const PER_THREAD: usize = 2;
const STEPS: usize = 3000;
const H: f64 = 1e-3;

/// The outputs read after each step, as bits: the 9 Real outputs and the valve.
type Trace = Vec<[u64; 10]>;

/// Crosses both valve regimes and moves the gas spring.
fn input(k: usize) -> (f64, f64) {
    let k = k as f64;
    (
        0.03 * (0.7 * k).sin() - 0.01,
        0.04 * (1.3 * k + 0.2).sin() + 0.002 * (0.31 * k).cos(),
    )
}

fn start(import: &Fmi2Import, name: &str) -> InstanceCS {
    let mut inst = import
        .instantiate_cs(name, false, false)
        .expect("fmi2Instantiate (co-simulation) failed");
    Common::setup_experiment(&mut inst, None, 0.0, None).expect("fmi2SetupExperiment failed");
    Common::enter_initialization_mode(&mut inst).expect("fmi2EnterInitializationMode failed");
    Common::exit_initialization_mode(&mut inst).expect("fmi2ExitInitializationMode failed");
    inst
}

fn step(inst: &mut InstanceCS, k: usize, trace: &mut Trace) {
    let (s, v) = input(k);
    Common::set_real(inst, &[vr::S_REL, vr::V_REL], &[s, v]).expect("fmi2SetReal failed");
    inst.do_step(k as f64 * H, H, true)
        .expect("fmi2DoStep failed");
    let mut reals = [0.0; 9];
    Common::get_real(inst, &vr::REAL_OUTPUTS, &mut reals).expect("fmi2GetReal failed");
    let mut valve = [0];
    Common::get_integer(inst, &[vr::VALVE], &mut valve).expect("fmi2GetInteger failed");
    let mut row = [0u64; 10];
    for (r, x) in row.iter_mut().zip(reals) {
        *r = x.to_bits();
    }
    row[9] = valve[0] as u32 as u64;
    trace.push(row);
}

/// Runs `n` instances interleaved on the current thread.
fn run(import: &Fmi2Import, tag: &str, n: usize, barrier: Option<&Barrier>) -> Vec<Trace> {
    let mut insts: Vec<InstanceCS> = (0..n)
        .map(|i| start(import, &format!("{tag}-{i}")))
        .collect();
    if let Some(b) = barrier {
        b.wait();
    }
    let mut traces = vec![Trace::with_capacity(STEPS); n];
    for k in 0..STEPS {
        for (inst, trace) in insts.iter_mut().zip(traces.iter_mut()) {
            step(inst, k, trace);
        }
    }
    traces
}

#[test]
fn sixteen_instances_on_eight_threads_match_the_serial_run_bit_for_bit() {
    let import: Fmi2Import =
        fmi::import::from_path(fmu_path()).expect("fmi crate could not load the FMU");

    let serial = run(&import, "serial", 1, None).pop().expect("one trace");

    // Sanity of the reference run against the paper's equations (common/mod.rs).
    let p = Params::default();
    for k in [0, 1, 17, 500, STEPS - 1] {
        let (s, v) = input(k);
        let want = p.outputs(s, v);
        let f = f64::from_bits(serial[k][0]);
        assert!(close(f, want.f), "step {k}: f = {f}, paper {}", want.f);
    }
    let valves: std::collections::BTreeSet<u64> = serial.iter().map(|r| r[9]).collect();
    assert!(
        valves.len() == 3,
        "the input should visit all three valve positions, saw {valves:?}"
    );

    let barrier = Barrier::new(THREADS);
    let parallel: Vec<Vec<Trace>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..THREADS)
            .map(|t| {
                let (import, barrier) = (&import, &barrier);
                scope.spawn(move || run(import, &format!("thread{t}"), PER_THREAD, Some(barrier)))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a worker thread panicked"))
            .collect()
    });

    assert_eq!(parallel.len(), THREADS);
    for (t, traces) in parallel.iter().enumerate() {
        assert_eq!(traces.len(), PER_THREAD);
        for (i, trace) in traces.iter().enumerate() {
            assert_eq!(trace.len(), STEPS);
            if let Some(k) = (0..STEPS).find(|&k| trace[k] != serial[k]) {
                panic!(
                    "thread {t}, instance {i}: step {k} differs from the serial run: {:?} vs {:?}",
                    trace[k].map(f64::from_bits),
                    serial[k].map(f64::from_bits)
                );
            }
        }
    }
}
