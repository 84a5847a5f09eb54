//! Shared helpers of the importer tests: locating (and, if needed, building) the FMU,
//! and an independent evaluation of the paper's damper equations.
//!
//! The physics here is written out from `docs/interface.md` (paper eqs. (3)-(15) with
//! the decisions of `docs/model.md`); it does not use any code of the FMU crates.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// Value references, as listed in `docs/interface.md`.
pub mod vr {
    pub const S_REL: u32 = 1;
    pub const V_REL: u32 = 2;
    pub const F: u32 = 10;
    pub const F_GAS: u32 = 11;
    pub const F_DAMP: u32 = 12;
    pub const P12: u32 = 13;
    pub const P32: u32 = 14;
    pub const P30: u32 = 15;
    pub const BETA: u32 = 16;
    pub const VALVE: u32 = 17;
    pub const LOSS_POWER: u32 = 18;
    pub const ENERGY: u32 = 19;
    pub const RHO: u32 = 100;
    pub const CD1: u32 = 101;
    pub const CD2: u32 = 102;
    pub const A_P: u32 = 103;
    pub const A_R: u32 = 104;
    pub const A1: u32 = 105;
    pub const A2: u32 = 106;
    pub const GAMMA: u32 = 107;
    pub const V0: u32 = 108;
    pub const P0: u32 = 109;
    pub const N: u32 = 110;
    pub const RELIEF: u32 = 111;
    pub const RELIEF_SPLIT: u32 = 116;
    pub const NU: u32 = 112;
    pub const K: u32 = 113;
    pub const M: u32 = 114;
    pub const X_I: u32 = 115;
    pub const LAMBDA: u32 = 200;
    pub const ALPHA: u32 = 201;
    pub const P12_LIMIT: u32 = 202;

    /// The Real outputs, in the order of [`super::Outputs::reals`].
    pub const REAL_OUTPUTS: [u32; 9] = [F, F_GAS, F_DAMP, P12, P32, P30, BETA, LOSS_POWER, ENERGY];
}

/// The workspace root (the parent of this crate's manifest directory).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests crate has a parent directory")
        .to_path_buf()
}

/// Path of the FMU under test.
///
/// `HYDRAULIC_DAMPER_FMU=<path>` (absolute, or relative to the workspace root) tests an FMU
/// that already exists and builds nothing.
/// Otherwise it is `target/fmu/HydraulicDamper.fmu`, (re)built once per test binary with
/// `cargo run -p build-fmu --release -- --out target/fmu/HydraulicDamper.fmu` when it is missing
/// or older than any source of the crates it is built from. That nested cargo uses its own target
/// directory (`target/fmu-build`): the outer `cargo test` holds the lock of `target/` while the
/// tests run, so sharing it would deadlock.
pub fn fmu_path() -> &'static Path {
    static FMU: OnceLock<PathBuf> = OnceLock::new();
    FMU.get_or_init(|| {
        if let Some(p) = std::env::var_os("HYDRAULIC_DAMPER_FMU") {
            // relative to the workspace root (cargo runs tests in the crate's directory)
            let p = workspace_root().join(p);
            assert!(
                p.is_file(),
                "HYDRAULIC_DAMPER_FMU={} does not name a file",
                p.display()
            );
            return p;
        }
        let root = workspace_root();
        let fmu = root.join("target/fmu/HydraulicDamper.fmu");
        if is_up_to_date(&root, &fmu) {
            return fmu;
        }
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
        let status = Command::new(cargo)
            .current_dir(&root)
            .args(["run", "-p", "build-fmu", "--release", "--", "--out"])
            .arg(&fmu)
            .env("CARGO_TARGET_DIR", root.join("target/fmu-build"))
            .status()
            .expect("could not start `cargo run -p build-fmu --release`");
        assert!(
            status.success(),
            "`cargo run -p build-fmu --release` failed ({status}); \
             build the FMU first or set HYDRAULIC_DAMPER_FMU"
        );
        assert!(
            fmu.is_file(),
            "`cargo run -p build-fmu --release` succeeded but {} does not exist",
            fmu.display()
        );
        fmu
    })
}

/// The FMU exists and is newer than every file it is built from.
fn is_up_to_date(root: &Path, fmu: &Path) -> bool {
    fn newest(path: &Path) -> std::time::SystemTime {
        let Ok(meta) = std::fs::metadata(path) else {
            return std::time::SystemTime::UNIX_EPOCH;
        };
        let own = meta.modified().unwrap_or(std::time::SystemTime::UNIX_EPOCH);
        if !meta.is_dir() {
            return own;
        }
        std::fs::read_dir(path)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| newest(&e.path()))
            .fold(own, std::cmp::max)
    }
    let Ok(built) = std::fs::metadata(fmu).and_then(|m| m.modified()) else {
        return false;
    };
    [
        "fmi-layer",
        "fmu-src",
        "modelDescription",
        "build-fmu",
        "Cargo.toml",
        "Cargo.lock",
    ]
    .iter()
    .map(|p| newest(&root.join(p)))
    .all(|t| t <= built)
}

/// Parameters of the damper; the defaults are those of `docs/interface.md`.
#[derive(Clone, Copy, Debug)]
pub struct Params {
    pub rho: f64,
    pub cd1: f64,
    pub cd2: f64,
    pub a_p: f64,
    pub a_r: f64,
    pub a1: f64,
    pub a2: f64,
    pub gamma: f64,
    pub v0: f64,
    pub p0: f64,
    pub n: i32,
    pub relief: bool,
    /// docs/model.md D7: true (the default) = the relief valves bypass the piston only; false = eq. (11) as printed.
    pub relief_split: bool,
    pub nu: f64,
    pub k: f64,
    pub m: f64,
    pub x_i: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            rho: 797.18,
            cd1: 0.7,
            cd2: 0.7,
            a_p: 2.513e-3,
            a_r: 3.1416e-4,
            a1: 3.1416e-6,
            a2: 3.1416e-6,
            gamma: 1.4,
            v0: 1.9e-4,
            p0: 13.7e5,
            n: 2,
            relief: true,
            relief_split: true,
            nu: 1.0,
            k: 16000.0,
            m: 240.0,
            x_i: 1.86e-3,
        }
    }
}

impl Params {
    /// The Real parameters with their value references.
    pub fn reals(&self) -> [(u32, f64); 14] {
        [
            (vr::RHO, self.rho),
            (vr::CD1, self.cd1),
            (vr::CD2, self.cd2),
            (vr::A_P, self.a_p),
            (vr::A_R, self.a_r),
            (vr::A1, self.a1),
            (vr::A2, self.a2),
            (vr::GAMMA, self.gamma),
            (vr::V0, self.v0),
            (vr::P0, self.p0),
            (vr::NU, self.nu),
            (vr::K, self.k),
            (vr::M, self.m),
            (vr::X_I, self.x_i),
        ]
    }

    /// lambda = (Cd1/Cd2)² (n·a1/a2)² (A_R/A_P)², eq. (10).
    pub fn lambda(&self) -> f64 {
        let n = f64::from(self.n);
        (self.cd1 / self.cd2).powi(2)
            * (n * self.a1 / self.a2).powi(2)
            * (self.a_r / self.a_p).powi(2)
    }

    /// alpha = A_P + lambda·A_R, eq. (9).
    pub fn alpha(&self) -> f64 {
        self.a_p + self.lambda() * self.a_r
    }

    /// (p12)_o = nu·k·X_i/alpha, eq. (15).
    pub fn p12_limit(&self) -> f64 {
        self.nu * self.k * self.x_i / self.alpha()
    }

    /// p12 before relief limiting, eq. (3) with D1: rho/(2 n² Cd1²)(A_P/a1)² ż|ż|.
    pub fn p12_raw(&self, v: f64) -> f64 {
        let n = f64::from(self.n);
        self.rho / (2.0 * n * n * self.cd1 * self.cd1) * (self.a_p / self.a1).powi(2) * v * v.abs()
    }

    /// Expected outputs for inputs z = `s`, ż = `v` (energy is left at 0: see [`Outputs::energy`]).
    pub fn outputs(&self, s: f64, v: f64) -> Outputs {
        let raw = self.p12_raw(v);
        let limit = self.p12_limit();
        let (p12, valve) = if self.relief && raw.abs() >= limit {
            let sgn = if v > 0.0 { 1.0 } else { -1.0 };
            (limit * sgn, sgn as i32)
        } else {
            (raw, 0)
        };
        // The split form (D7): with a valve open the foot orifice keeps p32 of eq. (4) with the
        // unlimited flow; eq. (11) as printed caps it with p12. Either way f_damp is eq. (2)'s
        // damping part A_P·p12 + A_R·p32 (= alpha·p12 unless split and open).
        let p32 = if valve != 0 && self.relief_split {
            self.lambda() * raw
        } else {
            self.lambda() * p12
        };
        let f_damp = self.a_p * p12 + self.a_r * p32;
        let vol = self.v0 + self.a_r * s;
        assert!(vol > 0.0, "test input outside the domain of eq. (5)");
        let p30 =
            -(vol.powf(self.gamma) - self.v0.powf(self.gamma)) / vol.powf(self.gamma) * self.p0;
        let f_gas = -p30 * self.a_r;
        let beta = if v == 0.0 {
            0.0
        } else {
            f_damp / (2.0 * (self.m * self.k).sqrt() * v)
        };
        Outputs {
            f: f_gas + f_damp,
            f_gas,
            f_damp,
            p12,
            p32,
            p30,
            beta,
            valve,
            loss_power: f_damp * v,
            energy: 0.0,
        }
    }
}

/// The FMU's outputs (vr 10..19).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs {
    pub f: f64,
    pub f_gas: f64,
    pub f_damp: f64,
    pub p12: f64,
    pub p32: f64,
    pub p30: f64,
    pub beta: f64,
    pub valve: i32,
    pub loss_power: f64,
    /// Dissipated energy so far; [`Params::outputs`] cannot know it, the tests sum it up.
    pub energy: f64,
}

impl Outputs {
    pub fn from_reals(r: &[f64; 9], valve: i32) -> Self {
        Outputs {
            f: r[0],
            f_gas: r[1],
            f_damp: r[2],
            p12: r[3],
            p32: r[4],
            p30: r[5],
            beta: r[6],
            valve,
            loss_power: r[7],
            energy: r[8],
        }
    }

    pub fn reals(&self) -> [(&'static str, f64); 9] {
        [
            ("f", self.f),
            ("f_gas", self.f_gas),
            ("f_damp", self.f_damp),
            ("p12", self.p12),
            ("p32", self.p32),
            ("p30", self.p30),
            ("beta", self.beta),
            ("lossPower", self.loss_power),
            ("energy", self.energy),
        ]
    }
}

/// Relative tolerance of all comparisons.
pub const RTOL: f64 = 1e-9;

/// `got` equals `want` to [`RTOL`] relative; exact zeros must come out as (signed) zeros,
/// up to 1e-12 in SI units, far below any resolution that matters for forces or pressures.
pub fn close(got: f64, want: f64) -> bool {
    let d = (got - want).abs();
    d <= RTOL * got.abs().max(want.abs()) || d <= 1e-12
}

/// Asserts that every output matches, naming the case and the output that does not.
pub fn assert_outputs(case: &str, got: &Outputs, want: &Outputs) {
    assert_eq!(
        got.valve, want.valve,
        "{case}: valve: got {got:?}, want {want:?}"
    );
    for ((name, g), (_, w)) in got.reals().iter().zip(want.reals().iter()) {
        assert!(
            close(*g, *w),
            "{case}: {name} = {g:e}, expected {w:e} (rel. error {:e})",
            ((g - w) / w).abs()
        );
    }
}
