//! The force check of the damper's input setters through the FMI 3.0 face (model/damper/mod.rs,
//! `hot_at`): an input is refused exactly when the total force f = f_gas + f_damp of eq. (6) is
//! not finite, even with each term near f64::MAX.
//!
//! Expected values are written out here from the FMI 3.0 standard's text and the paper's
//! formulas, never taken from the code under test.

use super::test_support::{new3, paper_constants_of, start, Collect, Instance};
use crate::model::damper::variables::Vr;
use fmi_layer::fmi2::machine::{Kind, Status};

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
