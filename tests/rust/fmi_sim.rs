//! Runs `scripts/fmi-sim-check.sh`: simulates the FMU with `fmi-sim` (rust-fmi's
//! command-line master) on a sampled input and compares its CSV with fmpy's result; then the
//! FMI 3.0 FMU next to it (`HydraulicDamper-fmi3.fmu`) in fmi-sim's FMI 3.0 mode, Co-Simulation
//! against fmpy and against the FMI 2.0 run, and Model Exchange of both FMUs against each other.
//!
//! Ignored by default because the script may first have to build `fmi-sim` from crates.io
//! (several minutes). Run it with
//! `cargo test -p hydraulic-damper-tests --test fmi_sim -- --ignored`.

mod common;

use std::process::Command;

#[test]
#[ignore = "builds fmi-sim from crates.io if absent (slow); run with --ignored"]
fn fmi_sim_agrees_with_fmpy() {
    let root = common::workspace_root();
    let fmu = common::fmu_path();
    let status = Command::new("bash")
        .arg(root.join("scripts/fmi-sim-check.sh"))
        .arg(fmu)
        .current_dir(&root)
        .status()
        .expect("could not start scripts/fmi-sim-check.sh");
    assert!(
        status.success(),
        "scripts/fmi-sim-check.sh failed ({status})"
    );
}
