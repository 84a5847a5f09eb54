//! The hydraulic damper as a model core: parameters and their validation, inputs → outputs,
//! the dissipated energy as a continuous state, the relief valve as a discrete state with its
//! event indicators, directional derivatives. No FMI here (see `fmi_layer::fmi2`).

#[cfg(test)]
mod hot_path_tests;
pub mod physics;
pub mod variables;

use fmi_layer::model::table::{Causality, Variable};
use fmi_layer::model::{Model, MAX_INPUTS};
use physics::{DampOut, Derived, GasOut, Params};
use variables::Vr;

/// The outputs the hot path needs (f, energy, valve), for the current inputs and valve, or
/// none ([`Hot::NONE`], loss = NaN: after an input or parameter change). The cache marks itself
/// (valid outputs are finite) instead of being an `Option`, so that the input hot path stores
/// the parts it knows before the gas column's `pow` and the rest after it, without a tag; the
/// mark is the loss power, which is known before the `pow`, so that a later call's test of it
/// does not wait for the `pow`.
#[derive(Debug, Clone, Copy)]
struct Hot {
    /// f = f_gas + f_damp.
    f: f64,
    p30: f64,
    f_gas: f64,
    f_damp: f64,
    /// Seal friction (D16; 0 on the paper's path).
    f_fric: f64,
    /// End-stop force (D17; 0 on the paper's path).
    f_stop: f64,
    loss: f64,
}

impl Hot {
    /// No outputs cached.
    const NONE: Hot = Hot {
        f: 0.0,
        p30: 0.0,
        f_gas: 0.0,
        f_damp: 0.0,
        f_fric: 0.0,
        f_stop: 0.0,
        loss: f64::NAN,
    };

    /// The cached outputs, if any.
    #[inline(always)]
    fn get(&self) -> Option<&Hot> {
        if self.loss.is_nan() {
            None
        } else {
            Some(self)
        }
    }
}

/// Equal as the `Option<Hot>` it stands for: two empty caches are equal whatever their other
/// fields hold.
impl PartialEq for Hot {
    fn eq(&self, o: &Hot) -> bool {
        match (self.get(), o.get()) {
            (None, None) => true,
            (Some(a), Some(b)) => {
                (a.f, a.p30, a.f_gas, a.f_damp) == (b.f, b.p30, b.f_gas, b.f_damp)
                    && (a.f_fric, a.f_stop, a.loss) == (b.f_fric, b.f_stop, b.loss)
            }
            _ => false,
        }
    }
}

/// The damper's data: parameters, inputs (with their derivatives for Co-Simulation
/// interpolation), the continuous state `energy`, the discrete state `valve`, and caches.
/// Plain data: an FMU state is a copy of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Damper {
    pub params: Params,
    pub s_rel: f64,
    pub v_rel: f64,
    /// Input derivatives [1st, 2nd order] for interpolation over the next step. Set them with
    /// `Model::set_input_derivative` or `Damper::set_input_derivatives` (or decode a state):
    /// they keep `held` current.
    pub ds: [f64; 2],
    pub dv: [f64; 2],
    /// All four input derivatives are ±0 (held inputs): a function of `ds` and `dv`, kept by
    /// `set_input_derivative` and `decode`, so that a step tests one byte.
    held: bool,
    pub energy: f64,
    /// The valve position (+1 rebound relief open, −1 compression, 0 closed): a discrete state.
    pub valve: i32,
    /// The valve position last reported as an event.
    pub reported_valve: i32,
    /// The end-stop contact (+1 rebound stop, −1 bump stop, 0 free; D17): a discrete state like
    /// `valve`, following s_rel while `tracking`, else changing only at event updates.
    pub stop: i32,
    /// The contact last reported as an event.
    pub reported_stop: i32,
    /// `true`: the valve follows v_rel at once (Co-Simulation, initialization); `false`: it
    /// changes only at event updates (Model Exchange).
    pub tracking: bool,
    /// Derived from the parameters once they pass the checks; `None` after a parameter change.
    derived: Option<Derived>,
    /// The hot outputs of the current inputs; [`Hot::NONE`] after an input or parameter change.
    hot: Hot,
}

impl Default for Damper {
    fn default() -> Self {
        Damper {
            params: Params::DEFAULT,
            s_rel: 0.0,
            v_rel: 0.0,
            ds: [0.0; 2],
            dv: [0.0; 2],
            held: true,
            energy: 0.0,
            valve: 0,
            reported_valve: 0,
            stop: 0,
            reported_stop: 0,
            tracking: true,
            derived: None,
            hot: Hot::NONE,
        }
    }
}

/// Why inputs were refused (the message is made only on the cold path).
enum Refused {
    Gas,
    Damp,
    Stop,
}

fn real_param(p: &Params, vr: u32) -> Option<f64> {
    Some(match vr {
        x if x == Vr::Rho as u32 => p.rho,
        x if x == Vr::Cd1 as u32 => p.cd1,
        x if x == Vr::Cd2 as u32 => p.cd2,
        x if x == Vr::AP as u32 => p.a_p,
        x if x == Vr::AR as u32 => p.a_r,
        x if x == Vr::A1 as u32 => p.a1,
        x if x == Vr::A2 as u32 => p.a2,
        x if x == Vr::Gamma as u32 => p.gamma,
        x if x == Vr::V0 as u32 => p.v0,
        x if x == Vr::P0 as u32 => p.p0,
        x if x == Vr::Nu as u32 => p.nu,
        x if x == Vr::K as u32 => p.k,
        x if x == Vr::M as u32 => p.m,
        x if x == Vr::XI as u32 => p.x_i,
        x if x == Vr::PReliefRebound as u32 => p.p_relief_rebound,
        x if x == Vr::PReliefCompression as u32 => p.p_relief_compression,
        x if x == Vr::FReliefRebound as u32 => p.f_relief_rebound,
        x if x == Vr::FReliefCompression as u32 => p.f_relief_compression,
        x if x == Vr::A1ScaleRebound as u32 => p.a1_scale_rebound,
        x if x == Vr::A1ScaleCompression as u32 => p.a1_scale_compression,
        x if x == Vr::A2ScaleRebound as u32 => p.a2_scale_rebound,
        x if x == Vr::A2ScaleCompression as u32 => p.a2_scale_compression,
        x if x == Vr::ClsRebound as u32 => p.c_ls_rebound,
        x if x == Vr::ClsCompression as u32 => p.c_ls_compression,
        x if x == Vr::ChsRebound as u32 => p.c_hs_rebound,
        x if x == Vr::ChsCompression as u32 => p.c_hs_compression,
        x if x == Vr::FFriction as u32 => p.f_friction,
        x if x == Vr::VFriction as u32 => p.v_friction,
        x if x == Vr::SReboundStop as u32 => p.s_rebound_stop,
        x if x == Vr::SBumpStop as u32 => p.s_bump_stop,
        x if x == Vr::KStop as u32 => p.k_stop,
        x if x == Vr::K3Stop as u32 => p.k3_stop,
        _ => return None,
    })
}

fn real_param_mut(p: &mut Params, vr: u32) -> Option<&mut f64> {
    Some(match vr {
        x if x == Vr::Rho as u32 => &mut p.rho,
        x if x == Vr::Cd1 as u32 => &mut p.cd1,
        x if x == Vr::Cd2 as u32 => &mut p.cd2,
        x if x == Vr::AP as u32 => &mut p.a_p,
        x if x == Vr::AR as u32 => &mut p.a_r,
        x if x == Vr::A1 as u32 => &mut p.a1,
        x if x == Vr::A2 as u32 => &mut p.a2,
        x if x == Vr::Gamma as u32 => &mut p.gamma,
        x if x == Vr::V0 as u32 => &mut p.v0,
        x if x == Vr::P0 as u32 => &mut p.p0,
        x if x == Vr::Nu as u32 => &mut p.nu,
        x if x == Vr::K as u32 => &mut p.k,
        x if x == Vr::M as u32 => &mut p.m,
        x if x == Vr::XI as u32 => &mut p.x_i,
        x if x == Vr::PReliefRebound as u32 => &mut p.p_relief_rebound,
        x if x == Vr::PReliefCompression as u32 => &mut p.p_relief_compression,
        x if x == Vr::FReliefRebound as u32 => &mut p.f_relief_rebound,
        x if x == Vr::FReliefCompression as u32 => &mut p.f_relief_compression,
        x if x == Vr::A1ScaleRebound as u32 => &mut p.a1_scale_rebound,
        x if x == Vr::A1ScaleCompression as u32 => &mut p.a1_scale_compression,
        x if x == Vr::A2ScaleRebound as u32 => &mut p.a2_scale_rebound,
        x if x == Vr::A2ScaleCompression as u32 => &mut p.a2_scale_compression,
        x if x == Vr::ClsRebound as u32 => &mut p.c_ls_rebound,
        x if x == Vr::ClsCompression as u32 => &mut p.c_ls_compression,
        x if x == Vr::ChsRebound as u32 => &mut p.c_hs_rebound,
        x if x == Vr::ChsCompression as u32 => &mut p.c_hs_compression,
        x if x == Vr::FFriction as u32 => &mut p.f_friction,
        x if x == Vr::VFriction as u32 => &mut p.v_friction,
        x if x == Vr::SReboundStop as u32 => &mut p.s_rebound_stop,
        x if x == Vr::SBumpStop as u32 => &mut p.s_bump_stop,
        x if x == Vr::KStop as u32 => &mut p.k_stop,
        x if x == Vr::K3Stop as u32 => &mut p.k3_stop,
        _ => return None,
    })
}

/// The checks that involve several parameters, and the derived values (at the current control
/// input u_orifice, D18). The messages are made only on failure: a change of u_orifice runs
/// these checks again and allocates nothing when they pass.
pub fn check_cross(p: &Params) -> Result<Derived, String> {
    if p.a_r >= p.a_p {
        return Err(format!(
            "parameter A_R = {} m2 must be smaller than A_P = {} m2 (the rod is inside the piston); allowed A_R in (0, A_P)",
            p.a_r, p.a_p
        ));
    }
    let d = Derived::new(p);
    if !(d.two_sqrt_mk.is_finite() && d.two_sqrt_mk > 0.0) {
        return Err(format!(
            "the parameters m = {} kg, k = {} N/m give 2*sqrt(m*k) = {}, which must be finite and > 0 (it under- or overflows); choose parameters of physical magnitude",
            p.m, p.k, d.two_sqrt_mk
        ));
    }
    // The control input, named in the messages only when it is not the passive 1.
    let u_text = || {
        if p.u_orifice == 1.0 {
            String::new()
        } else {
            format!(", input u_orifice = {:?}", p.u_orifice)
        }
    };
    for (dir, name, a1s, a2s, p_set, f_set) in [
        (
            &d.dirs[physics::REBOUND],
            "rebound",
            p.a1_scale_rebound,
            p.a2_scale_rebound,
            p.p_relief_rebound,
            p.f_relief_rebound,
        ),
        (
            &d.dirs[physics::COMPRESSION],
            "compression",
            p.a1_scale_compression,
            p.a2_scale_compression,
            p.p_relief_compression,
            p.f_relief_compression,
        ),
    ] {
        let lambda_from = || {
            format!(
                "Cd1 = {}, Cd2 = {}, n = {}, a1 = {} m2, a2 = {} m2, a1_scale_{name} = {a1s:?}, a2_scale_{name} = {a2s:?}, A_R = {} m2, A_P = {} m2{}",
                p.cd1, p.cd2, p.n, p.a1, p.a2, p.a_r, p.a_p, u_text()
            )
        };
        let c_from = || {
            format!(
                "rho = {} kg/m3, n = {}, Cd1 = {}, A_P = {} m2, a1 = {} m2, a1_scale_{name} = {a1s:?}{}",
                p.rho, p.n, p.cd1, p.a_p, p.a1, u_text()
            )
        };
        let limit_from = || match p.relief_setting {
            physics::RELIEF_FROM_PRESSURE => {
                format!("reliefSetting = 2, p_relief_{name} = {p_set:?} Pa")
            }
            physics::RELIEF_FROM_FORCE => format!(
                "reliefSetting = 3, F_relief_{name} = {f_set:?} N, alpha_{name} = {} m2",
                dir.alpha
            ),
            _ => format!(
                "reliefSetting = 1, nu = {}, k = {} N/m, X_i = {} m, alpha_{name} = {} m2",
                p.nu, p.k, p.x_i, dir.alpha
            ),
        };
        let open_from = || format!("{}, {}", limit_from(), c_from());
        let checks: [(&str, f64, &dyn Fn() -> String); 5] = [
            ("lambda", dir.lambda, &lambda_from),
            ("alpha", dir.alpha, &lambda_from),
            ("the relief limit p12_limit", dir.p12_limit, &limit_from),
            (
                "the orifice coefficient rho/(2 n^2 Cd1^2)*(A_P/a1)^2",
                dir.c_p12,
                &c_from,
            ),
            (
                "the valve-opening velocity sqrt(p12_limit/c)",
                dir.v_open,
                &open_from,
            ),
        ];
        for (what, x, from) in checks {
            if !(x.is_finite() && x > 0.0) {
                return Err(format!(
                    "the parameters {} give {what} = {x} in {name}, which must be finite and > 0 (it under- or overflows); choose parameters of physical magnitude",
                    from()
                ));
            }
        }
        for (what, x) in [("q_open", dir.q_open), ("the relief force", dir.cap_open)] {
            if !x.is_finite() {
                return Err(format!(
                    "the parameters {}, {} give {what} = {x} in {name}, which must be finite; choose parameters of physical magnitude",
                    limit_from(),
                    lambda_from()
                ));
            }
        }
        for (what, x) in [
            ("the low-speed pressure coefficient c_ls/alpha", dir.b_ls),
            ("the open-valve linear coefficient", dir.lin_open),
        ] {
            if !x.is_finite() {
                return Err(format!(
                    "the parameters c_ls_{name} = {:?} N*s/m, c_hs_{name} = {:?} N*s/m, {} give {what} = {x} in {name}, which must be finite; choose parameters of physical magnitude",
                    dir.lin_closed,
                    dir.c_hs,
                    lambda_from()
                ));
            }
        }
        // D16: the blow-off slope must not exceed the closed-valve slope at the opening, else
        // min(|p12_raw|, ...) would keep the closed branch above v_open.
        let c_hs_max = dir.c_hs_max(p);
        if p.relief && dir.c_hs > c_hs_max {
            return Err(c_hs_error(p, dir, name, c_hs_max));
        }
    }
    let slope = p.f_friction / p.v_friction;
    if !slope.is_finite() {
        return Err(format!(
            "the parameters F_friction = {:?} N, v_friction = {:?} m/s give the friction slope F_friction/v_friction = {slope} N*s/m, which must be finite; choose parameters of physical magnitude",
            p.f_friction, p.v_friction
        ));
    }
    Ok(d)
}

/// The message for a blow-off slope above its bound (D16(d)). At u_orifice = 1 a parameter
/// error; at another u_orifice an input error with the values of u_orifice that the parameters
/// allow (D18): the bound depends on u through c, α and (p12)_o.
#[cold]
#[inline(never)]
fn c_hs_error(p: &Params, dir: &physics::Dir, name: &str, c_hs_max: f64) -> String {
    let form = if p.relief_split {
        "A_P*(2*c*v_open + c_ls/alpha), reliefSplit = true"
    } else {
        "alpha*(2*c*v_open + c_ls/alpha), reliefSplit = false"
    };
    if p.u_orifice == 1.0 {
        return format!(
            "parameter c_hs_{name} = {:?} N*s/m exceeds the slope of the closed-valve force at the valve opening, {form}: {c_hs_max} N*s/m (v_open = {} m/s; the valve would not relieve); allowed c_hs_{name} in [0, {c_hs_max}] for these parameters",
            dir.c_hs, dir.v_open
        );
    }
    let allowed = u_orifice_allowed(p, name == "compression");
    format!(
        "input u_orifice = {:?} makes parameter c_hs_{name} = {:?} N*s/m exceed the slope of the closed-valve force at the valve opening, {form}: {c_hs_max} N*s/m at this u_orifice (v_open = {} m/s; the valve would not relieve; docs/model.md D16, D18); allowed range of u_orifice for these parameters: {allowed}",
        p.u_orifice, dir.c_hs, dir.v_open
    )
}

/// The values of u_orifice in its declared range at which the blow-off slope of one direction
/// stays within its bound, as intervals (for the message of [`c_hs_error`]): a geometric scan
/// of the range, each edge refined by bisection.
#[cold]
fn u_orifice_allowed(p: &Params, compression: bool) -> String {
    let ok = |u: f64| {
        let q = Params { u_orifice: u, ..*p };
        let dir = Derived::new(&q).dirs[usize::from(compression)];
        dir.c_hs <= dir.c_hs_max(&q)
    };
    let (lo, hi) = (physics::U_ORIFICE_MIN, physics::U_ORIFICE_MAX);
    const N: usize = 400;
    let at = |i: usize| {
        if i == N {
            hi
        } else {
            lo * (hi / lo).powf(i as f64 / N as f64)
        }
    };
    let edge = |mut a: f64, mut b: f64| {
        // ok(a) != ok(b): the point between them where ok changes.
        let fa = ok(a);
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if ok(m) == fa {
                a = m;
            } else {
                b = m;
            }
        }
        if fa {
            a
        } else {
            b
        }
    };
    let mut out: Vec<String> = Vec::new();
    let mut start = if ok(lo) { Some(lo) } else { None };
    let mut prev = lo;
    let mut prev_ok = start.is_some();
    for i in 1..=N {
        let u = at(i);
        let now = ok(u);
        if now != prev_ok {
            let e = edge(prev, u);
            if now {
                start = Some(e);
            } else if let Some(a) = start.take() {
                out.push(format!("[{a}, {e}]"));
            }
        }
        prev = u;
        prev_ok = now;
    }
    if let Some(a) = start {
        out.push(format!("[{a}, {hi}]"));
    }
    if out.is_empty() {
        "none in its declared range [0.05, 2] (lower c_hs)".to_string()
    } else {
        out.join(" and ")
    }
}

/// The largest |v_rel| whose outputs stay finite (a conservative bound, for messages).
fn v_bound(p: &Params, d: &Derived) -> f64 {
    let big = f64::MAX / 4.0;
    let mut bound = f64::INFINITY;
    for dir in &d.dirs {
        let k = dir.alpha.max(dir.lambda).max(dir.q_open).max(1.0);
        let sq = (big / (dir.c_p12 * k)).sqrt();
        let cube = (big / (dir.c_p12 * k)).cbrt();
        let cap = dir.cap_open.max(dir.alpha * dir.p12_limit);
        let b = if p.relief && dir.q_open == 0.0 {
            // Eq. (11) as printed: above v_open the force is the constant cap, so only the loss
            // power cap·v bounds v.
            sq.min(cube.max(big / cap))
        } else if p.relief {
            // The split form (D7): above v_open the force still grows as q·c·v² (the foot
            // orifice, q = A_R·λ): the loss power q·c·v³ and p32 = λ·c·v² bound v.
            let loss = (big / (dir.c_p12 * dir.q_open)).cbrt();
            let p32 = (big / (dir.c_p12 * dir.lambda.max(1.0))).sqrt();
            loss.min(p32).min(big / cap)
        } else {
            sq.min(cube)
        };
        let lin = dir.lin_closed.max(dir.lin_open).max(dir.b_ls);
        let b = if lin > 0.0 {
            b.min(big / lin).min((big / lin).sqrt())
        } else {
            b
        };
        bound = bound.min(b);
    }
    bound
}

#[cold]
#[inline(never)]
fn gas_error(p: &Params, s: f64) -> String {
    let vol = physics::gas_volume(p, s);
    let s_min = -p.v0 / p.a_r;
    if s.is_finite() && vol > 0.0 {
        format!(
            "input s_rel = {s} m compresses the gas to V = {vol} m3 where its pressure overflows; allowed range s_rel > -V0/A_R = {s_min} m with a finite gas pressure"
        )
    } else {
        format!(
            "input s_rel = {s} m gives the gas volume V0 + A_R*s_rel = {vol} m3, which must be > 0; allowed range s_rel > -V0/A_R = {s_min} m"
        )
    }
}

#[cold]
#[inline(never)]
fn stop_error(p: &Params, s: f64) -> String {
    // |k·δ + k3·δ³| stays below f64::MAX/4 for |δ| below both bounds.
    let big = f64::MAX / 4.0;
    let bound = (big / p.k_stop.max(1.0)).min((big / p.k3_stop.max(1.0)).cbrt());
    format!(
        "input s_rel = {s} m makes the end-stop force k_stop*delta + k3_stop*delta^3 overflow (k_stop = {} N/m, k3_stop = {} N/m3); allowed range -s_bump_stop - {bound:e} m < s_rel < s_rebound_stop + {bound:e} m",
        p.k_stop, p.k3_stop
    )
}

#[cold]
#[inline(never)]
fn damp_error(p: &Params, d: &Derived, v: f64) -> String {
    format!(
        "input v_rel = {v} m/s makes the damping outputs overflow; allowed range |v_rel| < {:e} m/s",
        v_bound(p, d)
    )
}

/// Both finite: f·0 + l·0 is 0 for finite f and l and NaN otherwise (one comparison checks
/// both).
#[inline(always)]
fn both_finite(f: f64, l: f64) -> bool {
    f * 0.0 + l * 0.0 == 0.0
}

impl Damper {
    /// The damping force, its loss power and the valve position at v (the paper's damper): the
    /// valve follows v while `tracking` (its direction is then the sign of v, `force_in_dir`),
    /// else it stays where it is. `d` must be the derived values of `self.params`.
    #[inline(always)]
    fn damping_at(&self, d: &Derived, v: f64) -> (f64, f64, i32) {
        if self.tracking {
            let valve = physics::valve_at(d, v);
            let (f, l) = physics::force_in_dir(d, v < 0.0, v, valve);
            (f, l, valve)
        } else {
            let (f, l) = physics::force_in(&self.params, d, v, self.valve);
            (f, l, self.valve)
        }
    }

    /// The hot outputs and valve position at (s, v): validates the gas domain and that they are
    /// finite. `d` must be the derived values of `self.params`.
    #[inline(always)]
    fn hot_at(&self, d: &Derived, s: f64, v: f64) -> Result<(Hot, i32), Refused> {
        let p = &self.params;
        // `vol > 0` is false for NaN (and -inf) too; s = +inf (vol = +inf, a finite gas force)
        // is refused by `s < inf`.
        if !(physics::gas_volume(p, s) > 0.0 && s < f64::INFINITY) {
            return Err(Refused::Gas);
        }
        let (p30, f_gas) = physics::gas_force(p, s);
        let (f_damp, loss, valve) = self.damping_at(d, v);
        // f finite implies f_gas, f_damp (and so p30 = -f_gas/A_R) finite: inf + x is inf or
        // NaN. The loss power f_damp·v can overflow on its own; it is finite only if v is
        // (x·±inf and x·NaN are never finite), so v needs no check of its own.
        let f = f_gas + f_damp;
        if !both_finite(f, loss) {
            return Err(if f_gas.is_finite() {
                Refused::Damp
            } else {
                Refused::Gas
            });
        }
        Ok((
            Hot {
                f,
                p30,
                f_gas,
                f_damp,
                f_fric: 0.0,
                f_stop: 0.0,
                loss,
            },
            valve,
        ))
    }

    /// [`Damper::hot_at`] with the terms of D16 on (not the paper's damper): the general path,
    /// never on the FMI hot path (`try_set_inputs` declines, so the layer takes the slow path).
    #[cold]
    #[inline(never)]
    fn hot_extended(&self, d: &Derived, s: f64, v: f64) -> Result<(Hot, i32, i32), Refused> {
        let p = &self.params;
        if !(physics::gas_volume(p, s) > 0.0 && s < f64::INFINITY) {
            return Err(Refused::Gas);
        }
        let (p30, f_gas) = physics::gas_force(p, s);
        let (valve, stop) = if self.tracking {
            (physics::valve_at(d, v), physics::stop_at(p, s))
        } else {
            (self.valve, self.stop_now())
        };
        let (f_damp, f_fric, loss) = physics::force_extended(p, d, v, valve);
        let (f_stop, _) = physics::stop_force(p, s, stop);
        if !f_stop.is_finite() && f_gas.is_finite() {
            return Err(Refused::Stop);
        }
        let f = f_gas + f_damp + f_fric + f_stop;
        if !(both_finite(f, loss) && v.is_finite()) {
            return Err(if f_gas.is_finite() {
                Refused::Damp
            } else {
                Refused::Gas
            });
        }
        Ok((
            Hot {
                f,
                p30,
                f_gas,
                f_damp,
                f_fric,
                f_stop,
                loss,
            },
            valve,
            stop,
        ))
    }

    /// The end-stop contact in force now: the discrete state, 0 without stops.
    #[inline]
    fn stop_now(&self) -> i32 {
        if self.params.stops {
            self.stop
        } else {
            0
        }
    }

    /// The event indicators, in m/s. Velocity-scaled: each crosses zero where the relief valve
    /// of one direction opens or closes (v_rel = v_open,rebound or v_rel = -v_open,compression,
    /// each direction's own opening velocity); constant without relief valves. Each valve
    /// position reports the indicator of its own switch point: an open valve closes at
    /// v_open*(1 - HYSTERESIS), a closed one opens at v_open.
    ///
    /// Then the end stops' (D17), in m: s_rel − s_rebound_stop and s_rel + s_bump_stop, the
    /// contact's own switch point in the same way (a contact ends at s_*_stop·(1 − HYSTERESIS));
    /// constant 1 without end stops.
    #[inline]
    fn indicators(&self, d: &Derived) -> [f64; 4] {
        let v = self.v_rel;
        let at = |x0: f64, on: bool| {
            if on {
                x0 * (1.0 - HYSTERESIS)
            } else {
                x0
            }
        };
        let [z0, z1] = if self.params.relief {
            [
                v - at(d.dirs[physics::REBOUND].v_open, self.valve == 1),
                v + at(d.dirs[physics::COMPRESSION].v_open, self.valve == -1),
            ]
        } else {
            [1.0, 1.0]
        };
        let p = &self.params;
        let [z2, z3] = if p.stops {
            let s = self.s_rel;
            [
                s - at(p.s_rebound_stop, self.stop == 1),
                s + at(p.s_bump_stop, self.stop == -1),
            ]
        } else {
            [1.0, 1.0]
        };
        [z0, z1, z2, z3]
    }

    #[cold]
    fn refused(&self, d: &Derived, why: Refused, s: f64, v: f64) -> String {
        match why {
            Refused::Gas => gas_error(&self.params, s),
            Refused::Damp => damp_error(&self.params, d, v),
            Refused::Stop => stop_error(&self.params, s),
        }
    }

    fn derived(&mut self) -> Result<Derived, String> {
        if let Some(d) = self.derived {
            return Ok(d);
        }
        let d = check_cross(&self.params)?;
        self.derived = Some(d);
        Ok(d)
    }

    fn hot(&mut self) -> Result<Hot, String> {
        if let Some(&h) = self.hot.get() {
            return Ok(h);
        }
        self.check_inputs()?;
        self.hot
            .get()
            .copied()
            .ok_or_else(|| "internal: outputs not computed".to_string())
    }

    /// All outputs of the current inputs in the current valve position (computed on request).
    fn full(&mut self) -> Result<(GasOut, DampOut), String> {
        let d = self.derived()?;
        self.hot()?;
        let g = physics::gas(&self.params, self.s_rel);
        let o = physics::damping_in(&self.params, &d, self.v_rel, self.valve);
        Ok((g, o))
    }

    fn invalidate_inputs(&mut self) {
        self.hot = Hot::NONE;
    }

    fn invalidate_params(&mut self) {
        self.derived = None;
        self.hot = Hot::NONE;
    }

    /// fmi2DoStep with input derivatives, or an overflow to report (the cold path).
    #[cold]
    #[inline(never)]
    fn step_general(&mut self, h: f64) -> Result<(), String> {
        let hot = self.hot()?;
        if self.ds == [0.0; 2] && self.dv == [0.0; 2] {
            // Held inputs (zero-order hold): the outputs stay; energy advances.
            let e = self.energy + hot.loss * h;
            if !e.is_finite() {
                return Err(format!(
                    "the dissipated energy overflows over a step of {h} s"
                ));
            }
            self.energy = e;
            return Ok(());
        }
        let d = self.derived()?;
        let p = self.params;
        let de = if self.dv == [0.0; 2] {
            hot.loss * h
        } else {
            physics::dissipated_energy(&p, &d, self.v_rel, self.dv[0], self.dv[1], h)
        };
        let mut c = *self;
        c.energy += de;
        // With input derivatives the inputs follow their polynomials to the end of the step.
        c.s_rel += (c.ds[0] + 0.5 * c.ds[1] * h) * h;
        c.ds[0] += c.ds[1] * h;
        c.v_rel += (c.dv[0] + 0.5 * c.dv[1] * h) * h;
        c.dv[0] += c.dv[1] * h;
        if !c.energy.is_finite() {
            return Err(format!(
                "the dissipated energy overflows over a step of {h} s"
            ));
        }
        if !(c.ds.iter().chain(&c.dv).all(|x| x.is_finite())) {
            return Err(format!(
                "the input derivatives overflow when extrapolated over a step of {h} s"
            ));
        }
        c.hot = Hot::NONE;
        c.check_inputs().map_err(|e| format!("extrapolated {e}"))?;
        *self = c;
        Ok(())
    }

    /// The value of output `vr` from the hot outputs `h` of the current inputs (`None`: not
    /// one of the cached outputs).
    #[inline(always)]
    fn cached_in(&self, h: &Hot, vr: u32) -> Option<f64> {
        match vr {
            x if x == Vr::F as u32 => Some(h.f),
            x if x == Vr::FRod as u32 => Some(h.f - self.params.p0 * self.params.a_r),
            x if x == Vr::FGas as u32 => Some(h.f_gas),
            x if x == Vr::FDamp as u32 => Some(h.f_damp),
            x if x == Vr::P30 as u32 => Some(h.p30),
            x if x == Vr::LossPower as u32 => Some(h.loss),
            x if x == Vr::Energy as u32 => Some(self.energy),
            x if x == Vr::FFric as u32 => Some(h.f_fric),
            x if x == Vr::FStop as u32 => Some(h.f_stop),
            _ => None,
        }
    }

    /// Sets all four input derivatives ([1st, 2nd order] of s_rel and of v_rel).
    pub fn set_input_derivatives(&mut self, ds: [f64; 2], dv: [f64; 2]) {
        self.ds = ds;
        self.dv = dv;
        self.held = self.derivatives_zero();
    }

    /// [`Damper::cached_in`] for the outputs other than f, marked cold: the output hot path
    /// then tests f with one compare instead of a jump table over all of them.
    #[cold]
    #[inline(always)]
    fn cached_other(&self, h: &Hot, vr: u32) -> Option<f64> {
        self.cached_in(h, vr)
    }

    /// All four input derivatives are ±0 (what `held` caches).
    fn derivatives_zero(&self) -> bool {
        let bits = self.ds[0].to_bits() | self.ds[1].to_bits();
        (bits | self.dv[0].to_bits() | self.dv[1].to_bits()) << 1 == 0
    }

    /// Checks every stored Real is finite and the valve is −1, 0 or 1 (for decoded states).
    fn check_plain(&self) -> Result<(), String> {
        let reals = [
            self.s_rel,
            self.v_rel,
            self.ds[0],
            self.ds[1],
            self.dv[0],
            self.dv[1],
            self.energy,
        ];
        if !reals.iter().all(|x| x.is_finite()) {
            return Err(format!(
                "the state holds non-finite model data (s_rel, v_rel, derivatives, energy) = {reals:?}"
            ));
        }
        let u = self.params.u_orifice;
        if !(physics::U_ORIFICE_MIN..=physics::U_ORIFICE_MAX).contains(&u) {
            return Err(format!(
                "the state holds the input u_orifice = {u}; allowed range [{}, {}]",
                physics::U_ORIFICE_MIN,
                physics::U_ORIFICE_MAX
            ));
        }
        for x in [self.valve, self.reported_valve] {
            if !(-1..=1).contains(&x) {
                return Err(format!(
                    "the state holds the valve position {x}; allowed -1, 0, 1"
                ));
            }
        }
        for x in [self.stop, self.reported_stop] {
            if !(-1..=1).contains(&x) || (x != 0 && !self.params.stops) {
                return Err(format!(
                    "the state holds the end-stop contact {x} with stops = {}; allowed -1, 0, 1 with stops, 0 without",
                    self.params.stops
                ));
            }
        }
        Ok(())
    }
}

fn is(v: &Variable, vr: Vr) -> bool {
    v.vr == vr as u32
}

fn value_error(name: &str, x: f64) -> Result<f64, String> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!(
            "output {name} overflows for the current inputs; use inputs of physical magnitude"
        ))
    }
}

/// The relative width of the valve's switching hysteresis in Model Exchange (an open valve closes
/// at v_open·(1 − HYSTERESIS)): far below any solver tolerance, far above rounding.
pub const HYSTERESIS: f64 = 1e-12;

/// The Reals of the state: 14 parameters, 7 model values (s_rel, v_rel, ds, dv, energy), then
/// (appended in format 3 of the damper's bytes) the 8 per-direction parameters.
const STATE_REALS: usize = 14 + 7 + 8 + STATE_EXT_REALS + STATE_STOP_REALS + STATE_U_REALS;
/// Where the 8 per-direction Reals start (after the flags, valves and tracking byte).
const STATE_DIR_AT: usize = (14 + 7) * 8 + 4 + 1 + 4 + 4 + 1;
/// The Reals of D16 (format 4): c_ls and c_hs per direction, F_friction, v_friction, appended
/// after the relief selector.
const STATE_EXT_REALS: usize = 6;
const STATE_EXT_AT: usize = STATE_DIR_AT + 8 * 8 + 4;
/// The end stops of D17 (format 5), after the Reals of D16: the contact and the reported contact
/// (i32 each), the `stops` flag (a byte), then s_rebound_stop, s_bump_stop, k_stop, k3_stop.
const STATE_STOP_REALS: usize = 4;
const STATE_STOP_AT: usize = STATE_EXT_AT + 8 * STATE_EXT_REALS;
/// The control input u_orifice of D18 (format 6), after the end stops.
const STATE_U_REALS: usize = 1;
const STATE_U_AT: usize = STATE_STOP_AT + 9 + 8 * STATE_STOP_REALS;

impl Model for Damper {
    const INFO: &'static fmi_layer::model::table::ModelInfo = &variables::INFO;
    const INPUTS: &'static [u32] = &[Vr::SRel as u32, Vr::VRel as u32];
    const STATE_BYTES: usize = STATE_REALS * 8 + 4 + 1 + 4 + 4 + 1 + 4 + 4 + 4 + 1;
    const CS_DISCRETE_CHANGES: &'static str = "the valve switches inside fmi3DoStep";

    fn start() -> Self {
        Damper::default()
    }

    fn get_real(&mut self, v: &Variable) -> Result<f64, String> {
        match v.causality {
            Causality::Input => Ok(if is(v, Vr::SRel) {
                self.s_rel
            } else if is(v, Vr::UOrifice) {
                self.params.u_orifice
            } else {
                self.v_rel
            }),
            Causality::Parameter => Ok(real_param(&self.params, v.vr).unwrap_or(0.0)),
            Causality::CalculatedParameter => {
                let d = self.derived()?;
                // At u_orifice = 1, the passive orifice (D18): a calculated parameter does not
                // change with an input. u_orifice = 1 is the checked set itself.
                let d = if self.params.u_orifice == 1.0 {
                    d
                } else {
                    Derived::new(&Params {
                        u_orifice: 1.0,
                        ..self.params
                    })
                };
                Ok(match v.vr {
                    x if x == Vr::Lambda as u32 => d.lambda,
                    x if x == Vr::Alpha as u32 => d.alpha,
                    x if x == Vr::FPreload as u32 => self.params.p0 * self.params.a_r,
                    x if x == Vr::LambdaCompression as u32 => d.dirs[physics::COMPRESSION].lambda,
                    x if x == Vr::AlphaCompression as u32 => d.dirs[physics::COMPRESSION].alpha,
                    x if x == Vr::P12LimitCompression as u32 => {
                        d.dirs[physics::COMPRESSION].p12_limit
                    }
                    _ => d.p12_limit,
                })
            }
            Causality::Output => {
                if is(v, Vr::Energy) {
                    return Ok(self.energy);
                }
                let h = self.hot()?;
                // The hot outputs as the hot path reads them, else the full outputs.
                let x = match self.cached_in(&h, v.vr) {
                    Some(x) => x,
                    None => {
                        let (_, o) = self.full()?;
                        match v.vr {
                            x if x == Vr::P12 as u32 => o.p12,
                            x if x == Vr::P32 as u32 => o.p32,
                            _ => o.beta,
                        }
                    }
                };
                value_error(v.name, x)
            }
        }
    }

    fn get_integer(&mut self, v: &Variable) -> Result<i32, String> {
        if is(v, Vr::N) {
            return Ok(self.params.n);
        }
        if is(v, Vr::ReliefSetting) {
            return Ok(self.params.relief_setting);
        }
        self.hot()?;
        Ok(self.valve)
    }

    fn get_boolean(&mut self, v: &Variable) -> Result<bool, String> {
        Ok(if is(v, Vr::ReliefSplit) {
            self.params.relief_split
        } else if is(v, Vr::Stops) {
            self.params.stops
        } else {
            self.params.relief
        })
    }

    fn set_real(&mut self, v: &Variable, x: f64) {
        if is(v, Vr::SRel) {
            self.s_rel = x;
            self.invalidate_inputs();
        } else if is(v, Vr::VRel) {
            self.v_rel = x;
            self.invalidate_inputs();
        } else if is(v, Vr::UOrifice) {
            // D18: the per-direction constants depend on u_orifice; they are rebuilt (and the
            // parameter set checked again at this u) only when it changes.
            if x.to_bits() != self.params.u_orifice.to_bits() {
                self.params.u_orifice = x;
                self.invalidate_params();
            }
        } else if let Some(slot) = real_param_mut(&mut self.params, v.vr) {
            *slot = x;
            self.invalidate_params();
        }
    }

    fn set_integer(&mut self, v: &Variable, x: i32) {
        if is(v, Vr::ReliefSetting) {
            self.params.relief_setting = x;
        } else {
            self.params.n = x;
        }
        self.invalidate_params();
    }

    fn set_boolean(&mut self, v: &Variable, x: bool) {
        if is(v, Vr::ReliefSplit) {
            self.params.relief_split = x;
        } else if is(v, Vr::Stops) {
            self.params.stops = x;
            if !x {
                // No contact without stops (the discrete state stays consistent).
                self.stop = 0;
                self.reported_stop = 0;
            }
        } else {
            self.params.relief = x;
        }
        self.invalidate_params();
    }

    fn check_parameters(&mut self) -> Result<(), String> {
        self.derived().map(|_| ())
    }

    fn check_inputs(&mut self) -> Result<(), String> {
        let d = self.derived()?;
        let (s, v) = (self.s_rel, self.v_rel);
        let at = if d.plain {
            self.hot_at(&d, s, v).map(|(h, valve)| (h, valve, 0))
        } else {
            self.hot_extended(&d, s, v)
        };
        match at {
            Ok((h, valve, stop)) => {
                self.hot = h;
                self.valve = valve;
                self.stop = stop;
                Ok(())
            }
            Err(why) => Err(self.refused(&d, why, s, v)),
        }
    }

    #[inline]
    fn input_index(vr: u32) -> Option<usize> {
        match vr {
            1 => Some(0),
            2 => Some(1),
            _ => None,
        }
    }

    #[inline]
    fn inputs(&self) -> [f64; MAX_INPUTS] {
        [self.s_rel, self.v_rel, 0.0, 0.0]
    }

    #[inline]
    fn try_set_inputs(&mut self, x: &[f64; MAX_INPUTS]) -> bool {
        let Some(d) = self.derived.as_ref() else {
            return false;
        };
        // The terms of D16 take the general path (the layer's slow path calls check_inputs).
        if !d.plain {
            return false;
        }
        let p = &self.params;
        let (s, v) = (x[0], x[1]);
        // Everything is decided before the gas column's `pow`, so that the inputs are stored
        // before it and nothing has to be kept across the call: a gas volume at or above
        // `hot_gas_volume_min` (so |f_gas| < f64::MAX/8; `>=` is false for NaN, s = +inf is
        // refused by `s < inf`) and damping outputs with |f_damp| <= f64::MAX/2 and a finite
        // loss power (false for a NaN or infinite v) make a finite f. Anything else goes to
        // the general path (`check_inputs`), which checks the outputs themselves: the same
        // inputs are accepted and refused there, with the same bits.
        let vol = physics::gas_volume(p, s);
        if !(vol >= d.hot_gas_volume_min && s < f64::INFINITY) {
            return false;
        }
        let (f_damp, loss, valve) = self.damping_at(d, v);
        if !(f_damp.abs() <= f64::MAX / 2.0 && loss.abs() < f64::INFINITY) {
            return false;
        }
        // Stored before the call (nothing is kept across it); the hot path makes no messages,
        // so the valve's change is only acknowledged (as `acknowledge_events`). Without end
        // stops (D17; `plain` implies none) `stop` and `reported_stop` are 0: setting
        // `stops = false` clears them, and a decoded state is refused otherwise (`check_plain`).
        self.s_rel = s;
        self.v_rel = v;
        self.valve = valve;
        self.reported_valve = valve;
        self.hot.f_damp = f_damp;
        self.hot.loss = loss;
        self.hot.f_fric = 0.0;
        self.hot.f_stop = 0.0;
        let (p30, f_gas) = physics::gas_force_at_volume(&self.params, vol);
        self.hot.f = f_gas + f_damp;
        self.hot.p30 = p30;
        self.hot.f_gas = f_gas;
        true
    }

    #[inline]
    fn cached_real(&self, vr: u32) -> Option<f64> {
        let h = self.hot.get()?;
        if vr == Vr::F as u32 {
            return Some(h.f);
        }
        self.cached_other(h, vr)
    }

    fn set_discrete_tracking(&mut self, on: bool) {
        if self.tracking != on {
            self.tracking = on;
            self.hot = Hot::NONE;
        }
    }

    fn update_discrete(&mut self) {
        if let Some(d) = self.derived {
            // A closed valve opens at |v_rel| >= v_open; an open one closes only at
            // |v_rel| <= v_open*(1 - HYSTERESIS), so that right after an update no event
            // indicator is 0 and each has the sign of the new valve position (an importer that
            // locates a crossing exactly on z = 0 then sees the next crossing; see
            // get_event_indicators).
            // Each direction with its own opening velocity.
            let (v, open) = (self.v_rel, self.params.relief);
            let (vr, vc) = (
                d.dirs[physics::REBOUND].v_open,
                d.dirs[physics::COMPRESSION].v_open,
            );
            let reb = if self.valve == 1 {
                v > vr * (1.0 - HYSTERESIS)
            } else {
                v >= vr
            };
            let comp = if self.valve == -1 {
                v < -(vc * (1.0 - HYSTERESIS))
            } else {
                v <= -vc
            };
            let valve = match (open, reb, comp) {
                (false, _, _) => 0,
                (true, true, _) => 1,
                (true, false, true) => -1,
                _ => 0,
            };
            if valve != self.valve {
                self.valve = valve;
                self.hot = Hot::NONE;
            }
            // The end stops (D17), in the same way: a contact begins at s_rel >= s_rebound_stop
            // (s_rel <= -s_bump_stop) and ends only at s_rebound_stop*(1 - HYSTERESIS).
            let p = &self.params;
            let stop = if p.stops {
                let s = self.s_rel;
                let reb = if self.stop == 1 {
                    s > p.s_rebound_stop * (1.0 - HYSTERESIS)
                } else {
                    s >= p.s_rebound_stop
                };
                let bump = if self.stop == -1 {
                    s < -(p.s_bump_stop * (1.0 - HYSTERESIS))
                } else {
                    s <= -p.s_bump_stop
                };
                i32::from(reb) - i32::from(bump)
            } else {
                0
            };
            if stop != self.stop {
                self.stop = stop;
                self.hot = Hot::NONE;
            }
        }
    }

    #[inline]
    fn has_event(&self) -> bool {
        self.valve != self.reported_valve || self.stop != self.reported_stop
    }

    fn describe_events(&self, time: f64) -> Vec<String> {
        let which = |x: i32| if x > 0 { "rebound" } else { "compression" };
        let (old, new, v) = (self.reported_valve, self.valve, self.v_rel);
        let mut out = Vec::new();
        if old != 0 {
            out.push(format!(
                "t = {time} s: {} relief valve closed (v_rel = {v} m/s)",
                which(old)
            ));
        }
        if new != 0 {
            let dir = if new > 0 {
                physics::REBOUND
            } else {
                physics::COMPRESSION
            };
            let limit = self
                .derived
                .map(|d| d.dirs[dir].p12_limit)
                .unwrap_or(f64::NAN);
            let p12 = limit * f64::from(new);
            out.push(format!(
                "t = {time} s: {} relief valve opened (v_rel = {v} m/s, p12 = {p12} Pa = limit {limit} Pa)",
                which(new)
            ));
        }
        let (old, new, s) = (self.reported_stop, self.stop, self.s_rel);
        if old != new {
            let p = &self.params;
            let stop = |x: i32| {
                if x > 0 {
                    format!("rebound stop (s_rebound_stop = {} m)", p.s_rebound_stop)
                } else {
                    format!("bump stop (s_bump_stop = {} m)", p.s_bump_stop)
                }
            };
            if old != 0 {
                out.push(format!(
                    "t = {time} s: {} contact ended (s_rel = {s} m)",
                    stop(old)
                ));
            }
            if new != 0 {
                out.push(format!(
                    "t = {time} s: {} contact began (s_rel = {s} m)",
                    stop(new)
                ));
            }
        }
        out
    }

    fn acknowledge_events(&mut self) {
        self.reported_valve = self.valve;
        self.reported_stop = self.stop;
    }

    fn set_input_derivative(&mut self, v: &Variable, order: i32, x: f64) -> Result<(), String> {
        if is(v, Vr::UOrifice) {
            // D18: u_orifice is held constant over a communication step (zero-order hold); a
            // derivative of 0 says just that, any other is refused.
            if x == 0.0 {
                return Ok(());
            }
            return Err(format!(
                "derivative of order {order} of input u_orifice, {x} 1/s^{order}, is not supported: u_orifice is held constant over a communication step (docs/model.md D18); allowed value 0 (set the new u_orifice at the next communication point)"
            ));
        }
        let slot = if is(v, Vr::SRel) {
            &mut self.ds
        } else {
            &mut self.dv
        };
        slot[(order - 1) as usize] = x;
        self.held = self.derivatives_zero();
        Ok(())
    }

    #[inline]
    fn step(&mut self, h: f64) -> Result<(), String> {
        if self.try_step_held(h) {
            return Ok(());
        }
        self.step_general(h)
    }

    #[inline]
    fn try_step_held(&mut self, h: f64) -> bool {
        if let Some(hot) = self.hot.get() {
            // No input derivatives (all four ±0).
            if self.held {
                // Held inputs (zero-order hold): the outputs stay; energy advances.
                let e = self.energy + hot.loss * h;
                if e.is_finite() {
                    self.energy = e;
                    return true;
                }
            }
        }
        false
    }

    #[inline]
    fn try_get_derivatives(&self, dx: &mut [f64]) -> bool {
        // der(energy) = lossPower of the cached outputs.
        match (self.hot.get(), dx.first_mut()) {
            (Some(h), Some(d)) => {
                *d = h.loss;
                true
            }
            _ => false,
        }
    }

    fn output_derivative(&mut self, v: &Variable, _order: i32) -> Result<f64, String> {
        let x = if is(v, Vr::Energy) {
            self.hot()?.loss
        } else {
            let (s, vv) = (&variables::VARIABLES[0], &variables::VARIABLES[1]);
            let (ps, pv) = (self.partial(v, s)?, self.partial(v, vv)?);
            ps * self.ds[0] + pv * self.dv[0]
        };
        if x.is_finite() {
            Ok(x)
        } else {
            Err(format!(
                "the derivative of {} overflows for the input derivatives set (ds_rel/dt = {}, dv_rel/dt = {}); use smaller input derivatives",
                v.name, self.ds[0], self.dv[0]
            ))
        }
    }

    fn partial(&mut self, unknown: &Variable, known: &Variable) -> Result<f64, String> {
        if is(known, Vr::Energy) {
            return Ok(if is(unknown, Vr::Energy) { 1.0 } else { 0.0 });
        }
        let (g, o) = self.full()?;
        let p = self.params;
        if is(known, Vr::UOrifice) {
            // D18: the chain rule through c, λ, α, (p12)_o and v_open (the valve held).
            let d = self.derived()?;
            let v = self.v_rel;
            let (dp12, dp32, dfd) = physics::damping_du(&p, &d, v, self.valve);
            return Ok(match unknown.vr {
                x if x == Vr::F as u32 || x == Vr::FRod as u32 || x == Vr::FDamp as u32 => dfd,
                x if x == Vr::P12 as u32 => dp12,
                x if x == Vr::P32 as u32 => dp32,
                x if x == Vr::Beta as u32 && v != 0.0 => dfd / (d.two_sqrt_mk * v),
                x if x == Vr::LossPower as u32 => dfd * v,
                _ => 0.0,
            });
        }
        // The end-stop force in the current contact (D17; 0 without stops).
        let (_, dstop) = physics::stop_force(&p, self.s_rel, self.stop_now());
        let (ps, pv) = match unknown.vr {
            x if x == Vr::F as u32 || x == Vr::FRod as u32 => {
                (g.df_gas_ds(&p) + dstop, o.df_damp_dv + o.df_fric_dv)
            }
            x if x == Vr::FStop as u32 => (dstop, 0.0),
            x if x == Vr::FFric as u32 => (0.0, o.df_fric_dv),
            x if x == Vr::FGas as u32 => (g.df_gas_ds(&p), 0.0),
            x if x == Vr::FDamp as u32 => (0.0, o.df_damp_dv),
            x if x == Vr::P12 as u32 => (0.0, o.dp12_dv),
            x if x == Vr::P32 as u32 => (0.0, o.dp32_dv),
            x if x == Vr::P30 as u32 => (g.dp30_ds, 0.0),
            x if x == Vr::Beta as u32 => (0.0, o.dbeta_dv),
            x if x == Vr::LossPower as u32 => (0.0, o.dloss_dv),
            _ => (0.0, 0.0),
        };
        Ok(if is(known, Vr::SRel) { ps } else { pv })
    }

    fn get_states(&self, x: &mut [f64]) {
        if let Some(e) = x.first_mut() {
            *e = self.energy;
        }
    }

    fn set_states(&mut self, x: &[f64]) -> Result<(), String> {
        match x.first() {
            Some(&e) if e.is_finite() => {
                self.energy = e;
                Ok(())
            }
            Some(&e) => Err(format!("continuous state energy = {e} J must be finite")),
            None => Ok(()),
        }
    }

    fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), String> {
        let loss = self.hot()?.loss;
        if let Some(d) = dx.first_mut() {
            *d = loss;
        }
        Ok(())
    }

    fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<(), String> {
        let d = self.derived()?;
        for (o, x) in z.iter_mut().zip(self.indicators(&d)) {
            *o = x;
        }
        Ok(())
    }

    #[inline]
    fn try_get_event_indicators(&self, z: &mut [f64]) -> bool {
        let Some(d) = self.derived.as_ref() else {
            return false;
        };
        for (o, x) in z.iter_mut().zip(self.indicators(d)) {
            *o = x;
        }
        true
    }

    fn encode(&self, out: &mut Vec<u8>) {
        let p = &self.params;
        for x in [
            p.rho,
            p.cd1,
            p.cd2,
            p.a_p,
            p.a_r,
            p.a1,
            p.a2,
            p.gamma,
            p.v0,
            p.p0,
            p.nu,
            p.k,
            p.m,
            p.x_i,
            self.s_rel,
            self.v_rel,
            self.ds[0],
            self.ds[1],
            self.dv[0],
            self.dv[1],
            self.energy,
        ] {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out.extend_from_slice(&p.n.to_le_bytes());
        out.push(u8::from(p.relief) | (u8::from(p.relief_split) << 1));
        out.extend_from_slice(&self.valve.to_le_bytes());
        out.extend_from_slice(&self.reported_valve.to_le_bytes());
        out.push(u8::from(self.tracking));
        for x in [
            p.p_relief_rebound,
            p.p_relief_compression,
            p.f_relief_rebound,
            p.f_relief_compression,
            p.a1_scale_rebound,
            p.a1_scale_compression,
            p.a2_scale_rebound,
            p.a2_scale_compression,
        ] {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out.extend_from_slice(&p.relief_setting.to_le_bytes());
        // Format 4: the parameters of D16, appended.
        for x in [
            p.c_ls_rebound,
            p.c_ls_compression,
            p.c_hs_rebound,
            p.c_hs_compression,
            p.f_friction,
            p.v_friction,
        ] {
            out.extend_from_slice(&x.to_le_bytes());
        }
        // Format 5: the end stops of D17, appended: the contact, the reported contact, the
        // `stops` flag, the four parameters.
        out.extend_from_slice(&self.stop.to_le_bytes());
        out.extend_from_slice(&self.reported_stop.to_le_bytes());
        out.push(u8::from(p.stops));
        for x in [p.s_rebound_stop, p.s_bump_stop, p.k_stop, p.k3_stop] {
            out.extend_from_slice(&x.to_le_bytes());
        }
        // Format 6: the control input u_orifice of D18, appended.
        out.extend_from_slice(&p.u_orifice.to_le_bytes());
    }

    fn decode(b: &[u8]) -> Result<Self, String> {
        if b.len() != Self::STATE_BYTES {
            return Err(format!(
                "the damper's part of the state has {} bytes, not {}",
                b.len(),
                Self::STATE_BYTES
            ));
        }
        let f = |i: usize| {
            let mut a = [0u8; 8];
            a.copy_from_slice(&b[8 * i..8 * i + 8]);
            f64::from_le_bytes(a)
        };
        let i32_at = |at: usize| {
            let mut a = [0u8; 4];
            a.copy_from_slice(&b[at..at + 4]);
            i32::from_le_bytes(a)
        };
        let at = (14 + 7) * 8;
        // The per-direction Reals, appended after the tracking byte.
        let g = |i: usize| {
            let mut a = [0u8; 8];
            a.copy_from_slice(&b[STATE_DIR_AT + 8 * i..STATE_DIR_AT + 8 * i + 8]);
            f64::from_le_bytes(a)
        };
        // The parameters of D16, after the relief selector.
        let e = |i: usize| {
            let at = STATE_EXT_AT + 8 * i;
            let mut a = [0u8; 8];
            a.copy_from_slice(&b[at..at + 8]);
            f64::from_le_bytes(a)
        };
        // The end stops of D17, after the parameters of D16.
        let st = |i: usize| {
            let at = STATE_STOP_AT + 9 + 8 * i;
            let mut a = [0u8; 8];
            a.copy_from_slice(&b[at..at + 8]);
            f64::from_le_bytes(a)
        };
        let flags = b[at + 4];
        let tracking = b[at + 13];
        let stops = b[STATE_STOP_AT + 8];
        if flags > 3 || tracking > 1 || stops > 1 {
            return Err(format!(
                "the state holds invalid flags {flags:#x}, {tracking:#x}, {stops:#x}"
            ));
        }
        let params = Params {
            rho: f(0),
            cd1: f(1),
            cd2: f(2),
            a_p: f(3),
            a_r: f(4),
            a1: f(5),
            a2: f(6),
            gamma: f(7),
            v0: f(8),
            p0: f(9),
            n: i32_at(at),
            relief: flags & 1 != 0,
            relief_split: flags & 2 != 0,
            nu: f(10),
            k: f(11),
            m: f(12),
            x_i: f(13),
            relief_setting: i32_at(STATE_DIR_AT + 64),
            p_relief_rebound: g(0),
            p_relief_compression: g(1),
            f_relief_rebound: g(2),
            f_relief_compression: g(3),
            a1_scale_rebound: g(4),
            a1_scale_compression: g(5),
            a2_scale_rebound: g(6),
            a2_scale_compression: g(7),
            c_ls_rebound: e(0),
            c_ls_compression: e(1),
            c_hs_rebound: e(2),
            c_hs_compression: e(3),
            f_friction: e(4),
            v_friction: e(5),
            stops: stops == 1,
            s_rebound_stop: st(0),
            s_bump_stop: st(1),
            k_stop: st(2),
            k3_stop: st(3),
            u_orifice: {
                let mut a = [0u8; 8];
                a.copy_from_slice(&b[STATE_U_AT..STATE_U_AT + 8]);
                f64::from_le_bytes(a)
            },
        };
        let d = Damper {
            params,
            s_rel: f(14),
            v_rel: f(15),
            ds: [f(16), f(17)],
            dv: [f(18), f(19)],
            held: false,
            energy: f(20),
            valve: i32_at(at + 5),
            reported_valve: i32_at(at + 9),
            stop: i32_at(STATE_STOP_AT),
            reported_stop: i32_at(STATE_STOP_AT + 4),
            tracking: tracking == 1,
            derived: None,
            hot: Hot::NONE,
        };
        d.check_plain()?;
        let mut d = d;
        d.held = d.derivatives_zero();
        Ok(d)
    }
}
