//! Co-Simulation (section 4): fmi2DoStep's checks of the communication point, the step size and
//! stopTime, inputs following their derivatives over a step, output derivatives, held inputs and
//! the dissipated energy, the status functions.
//!
//! Expected values are written out here from the FMI 2.0 standard and the paper's formulas,
//! never taken from the code under test (the layer's `machine.rs`, `state.rs`, `instance/`).

use super::test_support::{new, ready_kind, Instance};
use crate::variables::Vr;
use fmi_layer::fmi2::machine::{Kind, Mode, Status};
use fmi_layer::fmi2::state::{self, Snapshot};

/// fmi2DoStep (section 4.2.2): currentCommunicationPoint must be the FMU's time (the end of the
/// previous step), the step size >= 0, the end within stopTime; lastSuccessfulTime is the end
/// of the last step.
#[test]
fn do_step_checks_the_communication_point_the_step_size_and_the_stop_time() {
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.do_step(0.0, 0.25), Status::Ok);
    assert_eq!(i.do_step(0.25, 0.25), Status::Ok);
    assert_eq!(i.last_successful_time(), Ok(0.5));
    assert_eq!(i.time(), 0.5);
    assert_eq!(i.do_step(0.75, 0.25), Status::Error);
    assert!(
        log.last().contains("currentCommunicationPoint"),
        "{}",
        log.last()
    );
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.do_step(0.0, -0.25), Status::Error);
    assert!(log.last().contains("step size >= 0"), "{}", log.last());
    assert_eq!(i.time(), 0.0);
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.do_step(0.0, f64::INFINITY), Status::Error);
    assert!(log.last().contains("must be finite"), "{}", log.last());
    // stopTime given to fmi2SetupExperiment.
    let (mut i, log) = new(Kind::CoSimulation);
    assert_eq!(i.setup_experiment(None, 0.0, Some(1.0)), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.5), Status::Ok);
    assert_eq!(i.do_step(0.5, 0.75), Status::Error);
    assert!(log.last().contains("stopTime"), "{}", log.last());
    assert_eq!(i.time(), 0.5, "a refused step does not advance the time");
}

/// fmi2SetRealInputDerivatives (section 4.2.1): over the next step the input follows
/// u(t) = u0 + u'*(t - t0) + u''/2*(t - t0)^2, so at the end of a step of h the input is that
/// polynomial's value and its first derivative u' + u''*h; with held inputs the dissipated
/// energy grows by lossPower*h.
#[test]
fn inputs_follow_their_derivatives_over_a_step() {
    let (mut i, _) = ready_kind(Kind::CoSimulation);
    let (s, v) = (Vr::SRel as u32, Vr::VRel as u32);
    let (s0, ds, dds, v0, dv, ddv, h) = (0.01, 0.3, -2.0, 0.2, 1.5, -4.0, 0.05);
    assert_eq!(i.set_real(&[s, v], &[s0, v0]), Status::Ok);
    assert_eq!(
        i.set_real_input_derivatives(&[s, s, v, v], &[1, 2, 1, 2], &[ds, dds, dv, ddv]),
        Status::Ok
    );
    assert_eq!(i.do_step(0.0, h), Status::Ok);
    let mut x = [0.0; 2];
    assert_eq!(i.get_real(&[s, v], &mut x), Status::Ok);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * b.abs().max(1.0);
    let (s1, v1) = (
        s0 + ds * h + 0.5 * dds * h * h,
        v0 + dv * h + 0.5 * ddv * h * h,
    );
    assert!(close(x[0], s1), "{} vs {s1}", x[0]);
    assert!(close(x[1], v1), "{} vs {v1}", x[1]);
    // A second step continues with the first derivatives u' + u''*h (the second stay).
    assert_eq!(i.do_step(h, h), Status::Ok);
    assert_eq!(i.get_real(&[s, v], &mut x), Status::Ok);
    let s2 = s1 + (ds + dds * h) * h + 0.5 * dds * h * h;
    let v2 = v1 + (dv + ddv * h) * h + 0.5 * ddv * h * h;
    assert!(close(x[0], s2), "{} vs {s2}", x[0]);
    assert!(close(x[1], v2), "{} vs {v2}", x[1]);
    // Held inputs (no derivatives): energy += lossPower*h exactly as the rectangle rule.
    let (mut i, _) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.set_real(&[s, v], &[0.0, 0.3]), Status::Ok);
    assert_eq!(i.set_real_input_derivatives(&[s], &[1], &[0.2]), Status::Ok);
    let mut p = [0.0; 2];
    assert_eq!(
        i.get_real(&[Vr::LossPower as u32, Vr::Energy as u32], &mut p),
        Status::Ok
    );
    assert_eq!(p[1], 0.0);
    // v_rel held, s_rel moving: the loss power depends on v_rel only, so energy = P*h.
    assert_eq!(i.do_step(0.0, h), Status::Ok);
    let mut e = [0.0];
    assert_eq!(i.get_real(&[Vr::Energy as u32], &mut e), Status::Ok);
    assert!(close(e[0], p[0] * h), "{} vs {}", e[0], p[0] * h);
    assert!(p[0] > 0.0);
    assert_eq!(i.get_real(&[s], &mut x[..1]), Status::Ok);
    assert!(close(x[0], 0.2 * h), "{}", x[0]);
}

/// fmi2GetRealOutputDerivatives (section 4.2.1): the first time derivative of each output along
/// the inputs' derivatives equals the central difference of the output along that trajectory;
/// the derivative of energy is lossPower.
#[test]
fn output_derivatives_equal_the_time_derivative_along_the_inputs() {
    let (s, v) = (Vr::SRel as u32, Vr::VRel as u32);
    for (s0, v0, ds, dv) in [
        (0.02f64, 0.004f64, 0.3f64, -0.2f64),
        (-0.01, -0.3, -0.5, 2.0),
    ] {
        let (mut i, _) = ready_kind(Kind::CoSimulation);
        let outs = [Vr::F, Vr::FGas, Vr::FDamp, Vr::P12, Vr::P30, Vr::LossPower].map(|x| x as u32);
        let at = |i: &mut Instance, t: f64| {
            assert_eq!(i.set_real(&[s, v], &[s0 + ds * t, v0 + dv * t]), Status::Ok);
            let mut y = [0.0; 6];
            assert_eq!(i.get_real(&outs, &mut y), Status::Ok);
            y
        };
        let tau = 1e-7;
        let (p, m) = (at(&mut i, tau), at(&mut i, -tau));
        at(&mut i, 0.0);
        assert_eq!(
            i.set_real_input_derivatives(&[s, v], &[1, 1], &[ds, dv]),
            Status::Ok
        );
        let mut d = [0.0; 6];
        assert_eq!(
            i.get_real_output_derivatives(&outs, &[1; 6], &mut d),
            Status::Ok
        );
        for j in 0..6 {
            let fd = (p[j] - m[j]) / (2.0 * tau);
            assert!(
                (d[j] - fd).abs() <= 1e-5 * fd.abs().max(1e-6),
                "output {}: {} vs {fd}",
                outs[j],
                d[j]
            );
        }
        let mut e = [0.0];
        assert_eq!(
            i.get_real_output_derivatives(&[Vr::Energy as u32], &[1], &mut e),
            Status::Ok
        );
        let mut loss = [0.0];
        assert_eq!(i.get_real(&[Vr::LossPower as u32], &mut loss), Status::Ok);
        assert_eq!(e[0], loss[0]);
    }
}

/// A step whose dissipated energy would overflow is refused (fmi2Error with the message), and
/// the energy stays as it was: restored from a state with energy near f64::MAX.
#[test]
fn a_step_whose_energy_overflows_is_refused() {
    let (mut i, log) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.set_real(&[Vr::VRel as u32], &[0.3]), Status::Ok);
    let mut model = *i.model();
    model.energy = 1.75e308;
    let snap = Snapshot {
        kind: Kind::CoSimulation,
        mode: Mode::StepComplete,
        time: 0.0,
        stop_time: None,
        model,
    };
    let bytes = state::encode(&snap, i.guid());
    let h = i.deserialize(&bytes, None).expect("a valid state");
    assert_eq!(i.set_fmu_state(h), Status::Ok);
    let mut p = [0.0];
    assert_eq!(i.get_real(&[Vr::LossPower as u32], &mut p), Status::Ok);
    assert!(p[0] > 1.0);
    // lossPower*h of about 1e307 J: the sum overflows.
    assert_eq!(i.do_step(0.0, 1e307 / p[0]), Status::Error);
    assert!(log.last().contains("energy overflows"), "{}", log.last());
    assert_eq!(i.model().energy, 1.75e308);
}

/// Held inputs (no input derivatives, zero-order hold): each step adds lossPower*h to energy.
#[test]
fn held_inputs_add_loss_power_times_the_step_to_energy() {
    let (mut i, _) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.set_real(&[Vr::VRel as u32], &[0.3]), Status::Ok);
    let mut p = [0.0];
    assert_eq!(i.get_real(&[Vr::LossPower as u32], &mut p), Status::Ok);
    assert!(p[0] > 0.0);
    let mut e = [0.0];
    for (k, h) in [0.01, 0.02, 0.005].into_iter().enumerate() {
        let before = e[0];
        assert_eq!(i.do_step(i.time(), h), Status::Ok, "step {k}");
        assert_eq!(i.get_real(&[Vr::Energy as u32], &mut e), Status::Ok);
        let want = before + p[0] * h;
        assert!((e[0] - want).abs() <= 1e-15 * want, "{} vs {want}", e[0]);
    }
}

/// fmi2GetBooleanStatus(fmi2Terminated) and fmi2GetRealStatus(fmi2LastSuccessfulTime)
/// (section 4.2.3): allowed in stepComplete, stepFailed and terminated only (section 4.2.4);
/// this slave never asks to terminate (fmi2Terminated = fmi2False).
#[test]
fn status_functions_answer_after_a_step_and_are_refused_before_initialization() {
    let (mut i, _) = ready_kind(Kind::CoSimulation);
    assert_eq!(i.do_step(0.0, 0.125), Status::Ok);
    assert_eq!(i.terminated_status(), Ok(false));
    assert_eq!(i.last_successful_time(), Ok(0.125));
    assert_eq!(i.terminate(), Status::Ok);
    assert_eq!(i.terminated_status(), Ok(false));
    for mode in ["instantiated", "initialization"] {
        let (mut i, log) = new(Kind::CoSimulation);
        if mode == "initialization" {
            assert_eq!(i.enter_initialization_mode(), Status::Ok);
        }
        assert_eq!(i.terminated_status(), Err(Status::Error), "{mode}");
        assert!(
            log.last().starts_with("fmi2GetBooleanStatus: not allowed"),
            "{}",
            log.last()
        );
    }
}

/// fmi2DoStep (section 4.2.2) by the general path: a communication point that differs from the
/// FMU's time only by an importer's rounding (1e-10 relative) is accepted and the step ends at
/// currentCommunicationPoint + communicationStepSize; a step may end exactly at stopTime. A
/// refused step names its actual reason: the stop time (not the communication point) for a
/// point within the rounding allowance, the overflow of the time, the stop time when only the
/// product t*h would overflow.
#[test]
fn do_step_allows_rounding_of_the_communication_point_and_names_the_reason_of_a_refusal() {
    let ready_at = |start: f64, stop: Option<f64>| {
        let (mut i, log) = new(Kind::CoSimulation);
        assert_eq!(i.setup_experiment(None, start, stop), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        (i, log)
    };
    let (mut i, _) = ready_at(1000.0, None);
    let t = 1000.0 + 1e-7;
    assert_eq!(i.do_step(t, 0.5), Status::Ok);
    assert_eq!(i.time(), t + 0.5);
    let (mut i, log) = ready_at(1000.0, None);
    assert_eq!(i.do_step(1000.0 + 1e-3, 0.5), Status::Error);
    assert!(
        log.last().contains("currentCommunicationPoint"),
        "{}",
        log.last()
    );
    // Ending exactly at stopTime.
    let (mut i, _) = ready_at(0.0, Some(1.0));
    assert_eq!(i.do_step(0.0, 0.5), Status::Ok);
    assert_eq!(i.do_step(0.5, 0.5), Status::Ok);
    assert_eq!(i.time(), 1.0);
    // Refused for the stop time, from a point within the allowance (also at its edge).
    for (start, t, h, stop) in [
        (1000.0, 1000.0 + 1e-7, 1.0, 1000.5),
        // |t - time| = 1e-9 exactly: the edge of the allowance 1e-9*max(|t|, |time|, 1).
        (0.0, 1e-9, 1.0, 0.5),
        (1e200, 1e200, 1e200, 1.5e200),
    ] {
        let (mut i, log) = ready_at(start, Some(stop));
        assert_eq!(i.do_step(t, h), Status::Error);
        assert!(
            log.last().contains("beyond stopTime"),
            "{start} {t}: {}",
            log.last()
        );
    }
    let (mut i, log) = ready_at(1e308, None);
    assert_eq!(i.do_step(1e308, 1e308), Status::Error);
    assert!(log.last().contains("overflows the time"), "{}", log.last());
    assert_eq!(i.time(), 1e308);
}
