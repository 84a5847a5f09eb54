//! Directional derivatives (section 2.1.9): of every output against central differences, the
//! contraction of the Jacobian with the seed vector (and FMI 3.0's adjoint), which variables may
//! be knowns.
//!
//! Expected values are written out here from the FMI 2.0 standard and the paper's formulas,
//! never taken from the code under test (the layer's `machine.rs`, `state.rs`, `instance/`).

use super::test_support::{ready_kind, Instance};
use crate::model::damper::Damper;
use crate::variables::Vr;
use fmi_layer::fmi2::machine::{Kind, Status};
use fmi_layer::model::table::{Causality, Type};
use fmi_layer::model::Model;

/// fmi2GetDirectionalDerivative of every Real output with respect to each input equals the
/// central difference of the outputs read through fmi2GetReal, with the valve closed and open;
/// in Model Exchange the state energy is a known too (d energy/d energy = 1, the rest 0).
#[test]
fn directional_derivatives_of_every_output_equal_central_differences() {
    let outputs: Vec<u32> = Damper::INFO
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == Type::Real)
        .map(|v| v.vr)
        .collect();
    let (sv, vv) = (Vr::SRel as u32, Vr::VRel as u32);
    for (s, v) in [(0.02f64, 0.005f64), (-0.01, -0.3), (0.01, 0.4)] {
        let (mut i, _) = ready_kind(Kind::CoSimulation);
        let at = |i: &mut Instance, s: f64, v: f64| {
            assert_eq!(i.set_real(&[sv, vv], &[s, v]), Status::Ok);
            let mut y = vec![0.0; outputs.len()];
            assert_eq!(i.get_real(&outputs, &mut y), Status::Ok);
            y
        };
        for (k, known) in [sv, vv].into_iter().enumerate() {
            let h = 1e-6 * if k == 0 { s.abs() } else { v.abs() };
            let (p, m) = if k == 0 {
                (at(&mut i, s + h, v), at(&mut i, s - h, v))
            } else {
                (at(&mut i, s, v + h), at(&mut i, s, v - h))
            };
            at(&mut i, s, v);
            let mut d = vec![0.0; outputs.len()];
            assert_eq!(
                i.get_directional_derivative(&outputs, &[known], &[1.0], &mut d),
                Status::Ok
            );
            for (j, &vr) in outputs.iter().enumerate() {
                let fd = (p[j] - m[j]) / (2.0 * h);
                let scale = fd.abs().max(d[j].abs()).max(1e-9);
                assert!(
                    (d[j] - fd).abs() <= 1e-5 * scale,
                    "d{vr}/d{known} at ({s}, {v}): {} vs {fd}",
                    d[j]
                );
            }
        }
    }
    let (mut i, _) = ready_kind(Kind::ModelExchange);
    let e = Vr::Energy as u32;
    let mut d = vec![0.0; outputs.len()];
    assert_eq!(
        i.get_directional_derivative(&outputs, &[e], &[1.0], &mut d),
        Status::Ok
    );
    for (j, &vr) in outputs.iter().enumerate() {
        assert_eq!(d[j], if vr == e { 1.0 } else { 0.0 }, "d{vr}/d energy");
    }
}

/// fmi2GetDirectionalDerivative (section 2.1.9): dv_unknown = J * dv_known, the Jacobian of the
/// unknowns with respect to the knowns times the seed vector, here with two knowns and seeds
/// other than 1, against the central difference of the outputs along the seed direction.
#[test]
fn a_directional_derivative_contracts_the_jacobian_with_the_seed_vector() {
    let outs = [Vr::F, Vr::FGas, Vr::FDamp, Vr::LossPower].map(|v| v as u32);
    let (sv, vv) = (Vr::SRel as u32, Vr::VRel as u32);
    let (s, v, ds, dv) = (0.02, 0.004, 2.0, -3.0);
    let (mut i, _) = ready_kind(Kind::CoSimulation);
    let at = |i: &mut Instance, e: f64| {
        assert_eq!(i.set_real(&[sv, vv], &[s + e * ds, v + e * dv]), Status::Ok);
        let mut y = [0.0; 4];
        assert_eq!(i.get_real(&outs, &mut y), Status::Ok);
        y
    };
    let e = 1e-8;
    let (p, m) = (at(&mut i, e), at(&mut i, -e));
    at(&mut i, 0.0);
    let mut d = [f64::NAN; 4];
    assert_eq!(
        i.get_directional_derivative(&outs, &[sv, vv], &[ds, dv], &mut d),
        Status::Ok
    );
    for j in 0..4 {
        let fd = (p[j] - m[j]) / (2.0 * e);
        assert!(
            (d[j] - fd).abs() <= 1e-5 * fd.abs(),
            "output {}: {} vs {fd}",
            outs[j],
            d[j]
        );
    }
}

/// The contraction of a Jacobian (row-major, unknowns x knowns) with a seed: J*seed for the
/// directional derivative, seed^T*J for FMI 3.0's adjoint derivative (fmi3GetAdjointDerivative:
/// sensitivity_j = sum_i seed_i dunknown_i/dknown_j), on a matrix written out here; an overflow
/// is refused and writes nothing.
#[test]
fn the_jacobian_contraction_is_j_times_seed_or_seed_times_j() {
    // J = [[1, 2, 3], [4, 5, 6]]: 2 unknowns (value references 10, 11), 3 knowns.
    let jac = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
    let mut out = [0.0; 2];
    Instance::contract(&jac, &[10, 11], &[1.0, 10.0, 100.0], false, &mut out).unwrap();
    assert_eq!(out, [321.0, 654.0]);
    let mut out = [0.0; 3];
    Instance::contract(&jac, &[1, 2, 3], &[10.0, 100.0], true, &mut out).unwrap();
    assert_eq!(out, [410.0, 520.0, 630.0]);
    let mut out = [7.0; 2];
    let big = [f64::MAX, f64::MAX, 1.0, 1.0, 1.0, 1.0];
    assert!(Instance::contract(&big, &[10, 11], &[1.0, 1.0, 1.0], false, &mut out).is_err());
    assert_eq!(out, [7.0; 2]);
}

/// Section 2.1.9: the knowns are inputs (Co-Simulation), inputs or continuous states (Model
/// Exchange): an output as known is refused in Model Exchange, the state energy in
/// Co-Simulation.
#[test]
fn the_knowns_of_a_derivative_are_inputs_or_model_exchange_states() {
    let f = Vr::F as u32;
    for (kind, known) in [
        (Kind::ModelExchange, Vr::F),
        (Kind::ModelExchange, Vr::Rho),
        (Kind::CoSimulation, Vr::Energy),
    ] {
        let (mut i, log) = ready_kind(kind);
        let mut d = [f64::NAN];
        assert_eq!(
            i.get_directional_derivative(&[f], &[known as u32], &[1.0], &mut d),
            Status::Error,
            "{kind:?} {known:?}"
        );
        let name = Damper::INFO.lookup(known as u32).unwrap().name;
        assert!(
            log.last()
                .contains(&format!("known {name} is not an input")),
            "{}",
            log.last()
        );
    }
}
