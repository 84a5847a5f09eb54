//! Issue 6: the cost of one co-simulation step through the C ABI against the bare force formula.
//!
//! * `bare_force`: `physics::damping` + `physics::gas` for changing inputs, `Derived` precomputed.
//! * `fmi_step`: `fmi2SetReal(s_rel, v_rel)`, `fmi2DoStep`, `fmi2GetReal(f)` on an instance made
//!   by `ffi::fmi2Instantiate` (no-op logger, logging off), in this process.
//!
//! Both cycle through the same table of 4096 input pairs that cover both valve regimes, so that
//! the FMU's per-input caches always miss. After criterion's runs the bench prints the ratio of
//! the two medians, read back from criterion's estimates, against the goal of 1.5.
//!
//! For instruction counts (valgrind): `step-<hash> --callgrind-loop bare|fmi N` runs N iterations
//! of one variant without criterion, e.g.
//! `valgrind --tool=callgrind --toggle-collect='step::run_*' target/release/deps/step-* --callgrind-loop fmi 100000`.

use std::ffi::{c_char, CString};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::Criterion;
use fmi_layer::fmi_sys::fmi2::*;
use hydraulic_damper::ffi;
use hydraulic_damper::physics::{self, Derived, Params};

/// The goal of issue 6: one FMI step costs at most this many bare force evaluations.
const GOAL: f64 = 1.5;
const N_INPUTS: usize = 4096;
const H: f64 = 1e-4;

/// Inputs spanning both regimes: |v_rel| up to 0.05 m/s (the valve opens near 0.0095 m/s with the
/// default parameters), s_rel within ±0.05 m. A small LCG keeps the sequence deterministic.
fn inputs() -> Vec<(f64, f64)> {
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        x = x
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..N_INPUTS)
        .map(|_| (0.05 * next(), 0.05 * next()))
        .collect()
}

/// A logger that does nothing. The C type is variadic; a Rust function cannot be defined
/// variadic on stable, so a fixed-argument one is cast to it: the fixed arguments are passed the
/// same way on the supported ABIs, and the callee never reads the variadic part.
unsafe extern "C" fn noop_logger(
    _env: fmi2ComponentEnvironment,
    _name: fmi2String,
    _status: fmi2Status,
    _category: fmi2String,
    _message: fmi2String,
) {
}

struct Fmu {
    c: fmi2Component,
    t: f64,
    _callbacks: Box<fmi2CallbackFunctions>,
}

impl Fmu {
    fn new() -> Fmu {
        type Variadic = unsafe extern "C" fn(
            fmi2ComponentEnvironment,
            fmi2String,
            fmi2Status,
            fmi2String,
            fmi2String,
            ...
        );
        // SAFETY: see `noop_logger`.
        let logger: Variadic = unsafe {
            std::mem::transmute::<
                unsafe extern "C" fn(
                    fmi2ComponentEnvironment,
                    fmi2String,
                    fmi2Status,
                    fmi2String,
                    fmi2String,
                ),
                Variadic,
            >(noop_logger)
        };
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(logger),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        });
        let name = CString::new("bench").unwrap();
        let guid = CString::new(hydraulic_damper::guid()).unwrap();
        // SAFETY: valid NUL-terminated strings and callbacks that outlive the instance.
        let c = unsafe {
            ffi::fmi2Instantiate(
                name.as_ptr(),
                fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                std::ptr::null::<c_char>(),
                &*callbacks,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate failed");
        // SAFETY: a live component.
        unsafe {
            assert_eq!(ffi::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!(ffi::fmi2EnterInitializationMode(c), 0);
            assert_eq!(ffi::fmi2ExitInitializationMode(c), 0);
        }
        Fmu {
            c,
            t: 0.0,
            _callbacks: callbacks,
        }
    }

    /// One co-simulation step: set both inputs, step, read the force.
    #[inline(never)]
    fn step(&mut self, s: f64, v: f64) -> f64 {
        let vrs_in: [fmi2ValueReference; 2] = [1, 2];
        let vals = [s, v];
        let vr_f: [fmi2ValueReference; 1] = [10];
        let mut f = [0.0];
        // SAFETY: a live component and arrays of the lengths given.
        unsafe {
            let st = ffi::fmi2SetReal(self.c, vrs_in.as_ptr(), 2, vals.as_ptr());
            debug_assert_eq!(st, 0);
            let st = ffi::fmi2DoStep(self.c, self.t, H, 1);
            debug_assert_eq!(st, 0);
            let st = ffi::fmi2GetReal(self.c, vr_f.as_ptr(), 1, f.as_mut_ptr());
            debug_assert_eq!(st, 0);
        }
        self.t += H;
        f[0]
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: the component is live and not used afterwards.
        unsafe { ffi::fmi2FreeInstance(self.c) }
    }
}

#[inline(never)]
fn bare(p: &Params, d: &Derived, s: f64, v: f64) -> f64 {
    physics::damping(p, d, v).f_damp + physics::gas(p, s).f_gas
}

#[inline(never)]
fn run_bare(n: usize, xs: &[(f64, f64)]) -> f64 {
    let p = Params::default();
    let d = Derived::new(&p);
    let mut acc = 0.0;
    for i in 0..n {
        let (s, v) = xs[i % xs.len()];
        acc += bare(black_box(&p), black_box(&d), black_box(s), black_box(v));
    }
    acc
}

#[inline(never)]
fn run_fmi(n: usize, xs: &[(f64, f64)]) -> f64 {
    let mut fmu = Fmu::new();
    let mut acc = 0.0;
    for i in 0..n {
        let (s, v) = xs[i % xs.len()];
        acc += fmu.step(black_box(s), black_box(v));
    }
    acc
}

fn bench(c: &mut Criterion, xs: &[(f64, f64)]) {
    let mut g = c.benchmark_group("step");
    let p = Params::default();
    let d = Derived::new(&p);
    let mut i = 0usize;
    g.bench_function("bare_force", |b| {
        b.iter(|| {
            i = (i + 1) % xs.len();
            let (s, v) = xs[i];
            bare(black_box(&p), black_box(&d), black_box(s), black_box(v))
        })
    });
    let mut fmu = Fmu::new();
    let mut j = 0usize;
    g.bench_function("fmi_step", |b| {
        b.iter(|| {
            j = (j + 1) % xs.len();
            let (s, v) = xs[j];
            fmu.step(black_box(s), black_box(v))
        })
    });
    g.finish();
}

/// criterion's output folder: `$CRITERION_HOME`, else `<target>/criterion`, where the bench binary
/// lives in `<target>/release/deps/`.
fn criterion_dir() -> Option<PathBuf> {
    if let Some(h) = std::env::var_os("CRITERION_HOME") {
        return Some(PathBuf::from(h));
    }
    let exe = std::env::current_exe().ok()?;
    Some(exe.parent()?.parent()?.parent()?.join("criterion"))
}

/// The median point estimate (ns) of one benchmark, from criterion's `estimates.json`.
fn median_ns(id: &str) -> Option<f64> {
    let path = criterion_dir()?
        .join("step")
        .join(id)
        .join("new/estimates.json");
    let text = std::fs::read_to_string(path).ok()?;
    let at = text.find("\"median\"")?;
    let rest = &text[at..];
    let pe = rest.find("\"point_estimate\":")? + "\"point_estimate\":".len();
    let num: String = rest[pe..]
        .chars()
        .skip_while(|c| c.is_whitespace())
        .take_while(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '-' | '+'))
        .collect();
    num.parse().ok()
}

fn main() {
    let xs = inputs();
    let args: Vec<String> = std::env::args().collect();
    if let Some(k) = args.iter().position(|a| a == "--callgrind-loop") {
        let which = args.get(k + 1).map(String::as_str).unwrap_or("fmi");
        let n: usize = args
            .get(k + 2)
            .and_then(|x| x.parse().ok())
            .unwrap_or(100_000);
        let acc = match which {
            "bare" => run_bare(n, &xs),
            _ => run_fmi(n, &xs),
        };
        println!("{which} x {n}: checksum {acc}");
        return;
    }
    let mut c = Criterion::default()
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1))
        .configure_from_args();
    bench(&mut c, &xs);
    c.final_summary();
    match (median_ns("bare_force"), median_ns("fmi_step")) {
        (Some(b), Some(f)) => {
            let r = f / b;
            println!("BENCH bare_force median_ns {b:.2}");
            println!("BENCH fmi_step median_ns {f:.2}");
            println!(
                "BENCH ratio fmi_step/bare_force {r:.2} goal <= {GOAL} {}",
                if r <= GOAL { "met" } else { "NOT met" }
            );
        }
        _ => println!(
            "BENCH ratio unavailable (criterion estimates not found; run without a filter)"
        ),
    }
}
