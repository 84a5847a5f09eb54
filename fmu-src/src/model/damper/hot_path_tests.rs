//! The damper's input hot path (`Model::try_set_inputs`) and its output cache (`Hot`): what
//! the hot path declines so that the general path decides, and the cache's equality, which the
//! "nothing has changed" checks of the layer's tests rely on.

use super::physics::Params;
use super::{Damper, Hot};
use fmi_layer::model::Model;

fn ready(params: Params) -> Damper {
    let mut d = Damper {
        params,
        ..Damper::default()
    };
    d.check_parameters().expect("parameters");
    d
}

/// The hot path leaves a damping force above f64::MAX/2 to the general path (with the gas
/// force up to f64::MAX/8 that `hot_gas_volume_min` allows, f could otherwise overflow), even
/// where the loss power is finite; the general path still accepts it when f is finite. A damper
/// of absurd size (A_P = 1000 m², orifices of 5e-149 m²), no relief valves: f_damp =
/// α·c·v² with α = A_P + λ·A_R = 1500 m² and c = ρ/(2n²C_d1²)·(A_P/a1)², computed here.
#[test]
fn a_damping_force_above_half_the_largest_float_goes_to_the_general_path() {
    let d0 = Params::default();
    let a1 = 5e-149;
    let p = Params {
        relief: false,
        a_p: 1e3,
        a_r: 500.0,
        a1,
        a2: a1,
        ..d0
    };
    let alpha = 1e3 + (2.0f64 * a1 / a1).powi(2) * (500.0f64 / 1e3).powi(2) * 500.0;
    let c = d0.rho / (2.0 * 4.0 * d0.cd1 * d0.cd1) * (1e3 / a1) * (1e3 / a1);
    // f_damp = MAX/2 at v_half; 1.2·v_half gives 0.72·MAX, and a finite loss (v ≈ 1).
    let v_half = (f64::MAX / 2.0 / (alpha * c)).sqrt();
    assert!(v_half < 0.9 && alpha * c < f64::MAX, "{v_half}");
    let mut d = ready(p);
    assert!(
        d.try_set_inputs(&[0.0, 0.9 * v_half, 0.0, 0.0]),
        "below MAX/2: hot"
    );
    let f_low = d.hot.get().expect("cached").f_damp;
    assert!(
        (f_low / (0.81 * f64::MAX / 2.0) - 1.0).abs() < 1e-12,
        "{f_low:e}"
    );
    let before = d;
    assert!(
        !d.try_set_inputs(&[0.0, 1.2 * v_half, 0.0, 0.0]),
        "above MAX/2: declined"
    );
    assert!(d == before, "a declined call changes nothing");
    d.s_rel = 0.0;
    d.v_rel = 1.2 * v_half;
    d.check_inputs()
        .expect("the general path accepts a finite f");
    let h = d.hot.get().expect("cached");
    assert!(
        h.f.is_finite() && h.f_damp > f64::MAX / 2.0,
        "{:e}",
        h.f_damp
    );
}

/// Two caches compare as the `Option<Hot>` they stand for: empty ones are equal whatever their
/// other fields hold; a full one differs from an empty one and from one that differs in any
/// output.
#[test]
fn the_output_cache_compares_as_an_option() {
    let full = Hot {
        f: 1.0,
        p30: 2.0,
        f_gas: 3.0,
        f_damp: 4.0,
        f_fric: 5.0,
        f_stop: 6.0,
        loss: 7.0,
    };
    let stale = Hot {
        f: 9.0,
        ..Hot::NONE
    };
    assert!(Hot::NONE == stale);
    assert!(full == full);
    // Both ways round (the equality is written by hand).
    assert!(full != Hot::NONE);
    assert!(Hot::NONE != full);
    let changes: [fn(&mut Hot); 7] = [
        |h| h.f = -1.0,
        |h| h.p30 = -1.0,
        |h| h.f_gas = -1.0,
        |h| h.f_damp = -1.0,
        |h| h.f_fric = -1.0,
        |h| h.f_stop = -1.0,
        |h| h.loss = -1.0,
    ];
    for (k, change) in changes.iter().enumerate() {
        let mut other = full;
        change(&mut other);
        assert!(full != other, "field {k}");
    }
}
