//! The damper's physics (see docs/model.md): pure formulas, no FMI, no `unsafe`.
//!
//! Sign convention (docs/model.md D4): `z = s_rel = x − x1` (sprung minus unsprung), `z > 0` is
//! extension (rebound). The damper force `f = f_gas + f_damp` acts on the sprung mass as `−f`
//! and on the unsprung mass as `+f`.

/// The model's parameters (paper values as defaults, docs/model.md D6 and D8 applied).
#[derive(Debug, Clone, Copy, PartialEq)]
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
    /// docs/model.md D7's physically split form (the default): the relief valves bypass the piston only,
    /// so the foot orifice keeps p32 = λ·p12 of eq. (3) while p12 is capped (false: eq. 11 as printed).
    pub relief_split: bool,
    pub nu: f64,
    pub k: f64,
    pub m: f64,
    pub x_i: f64,
    /// How the relief limit (p12)_o is set, per direction (docs/model.md D15):
    /// [`RELIEF_FROM_EQ15`] ν·k·X_i/α (eq. 15), [`RELIEF_FROM_PRESSURE`] the opening pressures
    /// `p_relief_*`, [`RELIEF_FROM_FORCE`] the opening forces `f_relief_*` (divided by α).
    pub relief_setting: i32,
    /// Opening pressure (p12)_o of the rebound (ż > 0) / compression (ż < 0) relief valve, Pa.
    pub p_relief_rebound: f64,
    pub p_relief_compression: f64,
    /// Damping force f_damp = α·(p12)_o at which the rebound / compression relief valve opens, N
    /// (a magnitude; the compression force is negative).
    pub f_relief_rebound: f64,
    pub f_relief_compression: f64,
    /// Flow-area scales of the piston orifices (a1) and of the foot orifice (a2) in rebound and
    /// compression: the orifice areas of direction d are a1·a1_scale_d and a2·a2_scale_d.
    pub a1_scale_rebound: f64,
    pub a1_scale_compression: f64,
    pub a2_scale_rebound: f64,
    pub a2_scale_compression: f64,
    /// Low-speed (laminar) damping per direction, N·s/m (docs/model.md D16): the raw piston
    /// pressure is c_d·ż|ż| + (c_ls,d/α_d)·ż, so that ∂f_damp/∂ż at ż → 0± is c_ls,d. 0: off.
    pub c_ls_rebound: f64,
    pub c_ls_compression: f64,
    /// Blow-off slope per direction, N·s/m (D16): above v_open,d the capped part of the force
    /// rises with this slope instead of staying flat. 0: off.
    pub c_hs_rebound: f64,
    pub c_hs_compression: f64,
    /// Seal friction f_fric = F_friction·tanh(ż/v_friction), N and m/s (D16). F_friction = 0: off.
    pub f_friction: f64,
    pub v_friction: f64,
    /// End stops (docs/model.md D17): with δ = s_rel − s_rebound_stop > 0 the rebound stop adds
    /// f_stop = k_stop·δ + k3_stop·δ³, with δ = −s_rel − s_bump_stop > 0 the bump stop adds
    /// −(k_stop·δ + k3_stop·δ³). false: off.
    pub stops: bool,
    /// Free travel from static equilibrium to the rebound / bump stop, m (> 0).
    pub s_rebound_stop: f64,
    pub s_bump_stop: f64,
    /// Linear and cubic stiffness of the stops, N/m and N/m³.
    pub k_stop: f64,
    pub k3_stop: f64,
    /// The control input `u_orifice` (docs/model.md D18): a factor on the piston orifice area in
    /// both directions, a1·a1_scale_d·u. An input, not a parameter, but kept here because the
    /// per-direction constants of [`Derived`] depend on it (they are rebuilt when it changes).
    /// 1: the passive damper (the start value).
    pub u_orifice: f64,
}

/// The declared range of `u_orifice`, [U_ORIFICE_MIN, U_ORIFICE_MAX] (D18).
pub const U_ORIFICE_MIN: f64 = 0.05;
pub const U_ORIFICE_MAX: f64 = 2.0;

/// `relief_setting`: (p12)_o = ν·k·X_i/α per direction, eq. (15) (the default).
pub const RELIEF_FROM_EQ15: i32 = 1;
/// `relief_setting`: (p12)_o = `p_relief_rebound` / `p_relief_compression`.
pub const RELIEF_FROM_PRESSURE: i32 = 2;
/// `relief_setting`: (p12)_o = `f_relief_rebound`/α / `f_relief_compression`/α.
pub const RELIEF_FROM_FORCE: i32 = 3;

/// The paper's relief limit (p12)_o = ν·k·X_i/α = 29.76 N / 2.5326e-3 m² (eq. 15 with the
/// defaults, 11750.61 Pa) to 6 digits: the start value of the direct pressure settings.
pub const PAPER_P12_LIMIT: f64 = 11750.6;
/// The paper's relief force ν·k·X_i = 1·16000·1.86e-3 N: the start value of the force settings.
pub const PAPER_RELIEF_FORCE: f64 = 29.76;

impl Params {
    /// The paper's values; n = 2, ν = 1 (docs/model.md D8); k = k_s, m = m_s (docs/model.md D6); relief on, in
    /// the split form: the relief valves bypass the piston only (docs/model.md D7).
    pub const DEFAULT: Params = Params {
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
        relief_setting: RELIEF_FROM_EQ15,
        p_relief_rebound: PAPER_P12_LIMIT,
        p_relief_compression: PAPER_P12_LIMIT,
        f_relief_rebound: PAPER_RELIEF_FORCE,
        f_relief_compression: PAPER_RELIEF_FORCE,
        a1_scale_rebound: 1.0,
        a1_scale_compression: 1.0,
        a2_scale_rebound: 1.0,
        a2_scale_compression: 1.0,
        c_ls_rebound: 0.0,
        c_ls_compression: 0.0,
        c_hs_rebound: 0.0,
        c_hs_compression: 0.0,
        f_friction: 0.0,
        v_friction: 0.01,
        stops: false,
        s_rebound_stop: 0.1,
        s_bump_stop: 0.1,
        k_stop: 1.0e5,
        k3_stop: 1.0e7,
        u_orifice: 1.0,
    };

    /// No term beyond the paper's (and D15's) is on: the FMU computes exactly the paper's
    /// damper, on the original code path (bit for bit, docs/model.md D16).
    pub fn plain(&self) -> bool {
        self.c_ls_rebound == 0.0
            && self.c_ls_compression == 0.0
            && self.c_hs_rebound == 0.0
            && self.c_hs_compression == 0.0
            && self.f_friction == 0.0
            && !self.stops
    }
}

impl Default for Params {
    fn default() -> Self {
        Params::DEFAULT
    }
}

/// The constants of one direction of motion (rebound ż > 0 or compression ż < 0), derived once
/// per parameter set so that the hot path only selects a direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dir {
    /// λ = p32/p12, eq. (10), with this direction's orifice areas.
    pub lambda: f64,
    /// α = A_P + λ·A_R, eq. (9).
    pub alpha: f64,
    /// The relief limit (p12)_o of this direction's valve (eq. 15 or a direct setting, D15).
    pub p12_limit: f64,
    /// p12 = c·ż|ż| before relief, eq. (3): c = ρ/(2n²C_d1²)·(A_P/a1_d)².
    pub c_p12: f64,
    /// |ż| at which |p12| reaches the limit: √(p12_limit/c).
    pub v_open: f64,
    /// The open branch of the force `q·c·ż|ż| + C·sgn(ż)`: (q, C) = (0, α·(p12)_o) in the
    /// paper's form, (A_R·λ, A_P·(p12)_o) in the split form (D7).
    pub q_open: f64,
    pub cap_open: f64,
    /// The low-speed term of the raw piston pressure: p12_raw = c·ż|ż| + b_ls·ż, b_ls = c_ls/α
    /// (0 when off).
    pub b_ls: f64,
    /// The linear coefficients of the force `q·c·ż|ż| + lin·ż + C·sgn(ż)`: closed c_ls, open
    /// q_open·b_ls + c_hs (D16; both 0 when off). With c_hs the open cap C is
    /// cap_open = (A_P or α)·(p12)_o − c_hs·v_open.
    pub lin_closed: f64,
    pub lin_open: f64,
    /// The blow-off slope c_hs and its pressure slope c_hs/A_P (split form) or c_hs/α (eq. 11).
    pub c_hs: f64,
    pub dp12_open: f64,
}

/// Quantities that depend on the parameters only, derived once per parameter set.
///
/// `lambda`, `alpha`, `p12_limit`, `c_p12` and `v_open` are the rebound direction's
/// (`dirs[REBOUND]`), which equal the compression direction's (`dirs[COMPRESSION]`) when the
/// parameters are symmetric (the defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Derived {
    /// λ = p32/p12, eq. (10) (rebound).
    pub lambda: f64,
    /// α = A_P + λ·A_R, eq. (9) (rebound).
    pub alpha: f64,
    /// (p12)_o, eq. (15) or the direct setting (rebound).
    pub p12_limit: f64,
    /// p12 = c·ż|ż| before relief, eq. (3) (rebound).
    pub c_p12: f64,
    /// 2·√(m·k), the critical-damping factor of eq. (12).
    pub two_sqrt_mk: f64,
    /// |ż| at which the rebound valve opens: √(p12_limit/c).
    pub v_open: f64,
    /// [rebound, compression].
    pub dirs: [Dir; 2],
    /// [`Params::plain`]: none of the terms of D16 is on (the paper's code path).
    pub plain: bool,
    /// [`hot_gas_volume_min`]: the smallest gas volume the FMU's input hot path takes.
    pub hot_gas_volume_min: f64,
    /// Where the valves open as the valve follows ż ([`valve_at`]): [v_open,rebound,
    /// -v_open,compression], or [+inf, -inf] without relief valves.
    pub opens_at: [f64; 2],
}

/// Index of the rebound direction (ż > 0) in [`Derived::dirs`].
pub const REBOUND: usize = 0;
/// Index of the compression direction (ż < 0) in [`Derived::dirs`].
pub const COMPRESSION: usize = 1;

impl Dir {
    #[allow(clippy::too_many_arguments)]
    fn new(
        p: &Params,
        a1_scale: f64,
        a2_scale: f64,
        p_set: f64,
        f_set: f64,
        c_ls: f64,
        c_hs: f64,
    ) -> Dir {
        let n = f64::from(p.n);
        // a1·1.0 and a2·1.0 are a1 and a2 exactly: the symmetric defaults are bit-identical
        // to the formulas without scales; so is the control input u_orifice = 1 (D18).
        let (a1, a2) = (p.a1 * a1_scale * p.u_orifice, p.a2 * a2_scale);
        let lambda = (p.cd1 / p.cd2).powi(2) * (n * a1 / a2).powi(2) * (p.a_r / p.a_p).powi(2);
        let alpha = p.a_p + lambda * p.a_r;
        let p12_limit = match p.relief_setting {
            RELIEF_FROM_PRESSURE => p_set,
            RELIEF_FROM_FORCE => f_set / alpha,
            _ => p.nu * p.k * p.x_i / alpha,
        };
        let c_p12 = p.rho / (2.0 * n * n * p.cd1 * p.cd1) * (p.a_p / a1).powi(2);
        let (q_open, cap_open) = if p.relief_split {
            (p.a_r * lambda, p.a_p * p12_limit)
        } else {
            (0.0, alpha * p12_limit)
        };
        let b_ls = c_ls / alpha;
        // |p12_raw| = c·v² + b·v = (p12)_o at v > 0: the positive root of the quadratic,
        // 2·p_o/(b + √(b² + 4c·p_o)) (no cancellation); √(p_o/c) without the low-speed term
        // (the paper's, the same bits as before).
        let v_open = if c_ls == 0.0 {
            (p12_limit / c_p12).sqrt()
        } else {
            2.0 * p12_limit / (b_ls + (b_ls * b_ls + 4.0 * c_p12 * p12_limit).sqrt())
        };
        let area = if p.relief_split { p.a_p } else { alpha };
        let (cap_open, dp12_open) = if c_hs == 0.0 {
            (cap_open, 0.0)
        } else {
            (cap_open - c_hs * v_open, c_hs / area)
        };
        Dir {
            lambda,
            alpha,
            p12_limit,
            c_p12,
            v_open,
            q_open,
            cap_open,
            b_ls,
            lin_closed: c_ls,
            lin_open: q_open * b_ls + c_hs,
            c_hs,
            dp12_open,
        }
    }

    /// The largest blow-off slope c_hs for which the open branch stays below the closed one
    /// above v_open (min() of D16 is then the open branch): the slope of the closed-valve
    /// piston force (A_P or α)·∂p12_raw/∂ż at v_open.
    pub fn c_hs_max(&self, p: &Params) -> f64 {
        let area = if p.relief_split { p.a_p } else { self.alpha };
        area * (2.0 * self.c_p12 * self.v_open + self.b_ls)
    }

    /// The branch of eq. (11) as `q·c·ż|ż| + C·sgn(ż)`: returns (q, C). Closed valve: (α, 0).
    #[inline(always)]
    fn branch(&self, open: bool) -> (f64, f64) {
        if open {
            (self.q_open, self.cap_open)
        } else {
            (self.alpha, 0.0)
        }
    }
}

impl Derived {
    pub fn new(p: &Params) -> Derived {
        let reb = Dir::new(
            p,
            p.a1_scale_rebound,
            p.a2_scale_rebound,
            p.p_relief_rebound,
            p.f_relief_rebound,
            p.c_ls_rebound,
            p.c_hs_rebound,
        );
        let comp = Dir::new(
            p,
            p.a1_scale_compression,
            p.a2_scale_compression,
            p.p_relief_compression,
            p.f_relief_compression,
            p.c_ls_compression,
            p.c_hs_compression,
        );
        Derived {
            lambda: reb.lambda,
            alpha: reb.alpha,
            p12_limit: reb.p12_limit,
            c_p12: reb.c_p12,
            two_sqrt_mk: 2.0 * (p.m * p.k).sqrt(),
            v_open: reb.v_open,
            dirs: [reb, comp],
            plain: p.plain(),
            hot_gas_volume_min: hot_gas_volume_min(p),
            opens_at: if p.relief {
                [reb.v_open, -comp.v_open]
            } else {
                [f64::INFINITY, f64::NEG_INFINITY]
            },
        }
    }

    /// The direction whose constants apply at velocity `v` in valve position `valve`: an open
    /// valve's own direction (so that the open branch stays smooth in ż between Model Exchange
    /// events), else the sign of `v` (rebound at `v = 0`, where every force term is 0).
    #[inline(always)]
    pub fn dir(&self, v: f64, valve: i32) -> &Dir {
        let comp = valve < 0 || (valve == 0 && v < 0.0);
        &self.dirs[usize::from(comp)]
    }
}

/// The part of the outputs that depends on the velocity ż only, with its ż-derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DampOut {
    pub p12: f64,
    pub p32: f64,
    pub f_damp: f64,
    pub beta: f64,
    pub valve: i32,
    pub loss_power: f64,
    pub dp12_dv: f64,
    pub dp32_dv: f64,
    pub df_damp_dv: f64,
    pub dbeta_dv: f64,
    pub dloss_dv: f64,
    /// Seal friction (D16; 0 when off) and its ż-derivative: part of the loss power.
    pub f_fric: f64,
    pub df_fric_dv: f64,
}

/// The part of the outputs that depends on the displacement z only.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GasOut {
    pub p30: f64,
    pub f_gas: f64,
    /// ∂(p30)/∂z.
    pub dp30_ds: f64,
}

fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Is a relief valve open at velocity `v`? The valve of a direction opens when |p12| of eq. (3)
/// reaches its limit, i.e. at ż ≥ v_open (rebound) or ż ≤ −v_open (compression), each with its
/// own v_open = √((p12)_o/c) (written in velocity so that it agrees exactly with the sign of the
/// Model Exchange event indicators ż − v_open,rebound and ż + v_open,compression).
#[inline]
pub fn valve_open(p: &Params, d: &Derived, v: f64) -> bool {
    p.relief && (v >= d.dirs[REBOUND].v_open || v <= -d.dirs[COMPRESSION].v_open)
}

/// The force whose power is dissipated, f_damp + f_fric, inside one piece of
/// [`dissipated_energy`] (valve position `valve`, no sign change of `v`).
fn damping_force(p: &Params, d: &Derived, v: f64, valve: i32) -> f64 {
    let dir = d.dir(v, valve);
    let (q, cap) = dir.branch(valve != 0);
    let f = q * dir.c_p12 * v * v.abs() + cap * sgn(v);
    if d.plain {
        f
    } else {
        let lin = if valve != 0 {
            dir.lin_open
        } else {
            dir.lin_closed
        };
        f + lin * v + friction(p, v).0
    }
}

/// Seal friction f_fric = F_friction·tanh(ż/v_friction) and its ż-derivative (D16).
pub fn friction(p: &Params, v: f64) -> (f64, f64) {
    if p.f_friction == 0.0 {
        return (0.0, 0.0);
    }
    let t = (v / p.v_friction).tanh();
    (
        p.f_friction * t,
        p.f_friction / p.v_friction * (1.0 - t * t),
    )
}

/// The end-stop contact at displacement `s` (D17): +1 on the rebound stop (s ≥ s_rebound_stop),
/// −1 on the bump stop (s ≤ −s_bump_stop), 0 free or without stops. Both free travels are > 0,
/// so at most one contact holds.
pub fn stop_at(p: &Params, s: f64) -> i32 {
    if !p.stops {
        return 0;
    }
    i32::from(s >= p.s_rebound_stop) - i32::from(s <= -p.s_bump_stop)
}

/// The end-stop force f_stop and ∂f_stop/∂s in contact position `stop` (D17): the formula of that
/// contact, so that it is smooth in s between Model Exchange events (0 free or without stops).
pub fn stop_force(p: &Params, s: f64, stop: i32) -> (f64, f64) {
    let (delta, sign) = match (p.stops, stop) {
        (true, 1) => (s - p.s_rebound_stop, 1.0),
        (true, -1) => (-s - p.s_bump_stop, -1.0),
        _ => return (0.0, 0.0),
    };
    (
        sign * (p.k_stop * delta + p.k3_stop * delta * delta * delta),
        p.k_stop + 3.0 * p.k3_stop * delta * delta,
    )
}

/// The valve position at velocity `v`: +1 rebound relief open, −1 compression, 0 closed; that
/// is `sgn(v)` where [`valve_open`], else 0. Written without branches (the hot path of the FMU:
/// inputs that cross the opening velocities at random would mispredict every branch). Both
/// opening velocities are > 0, so at most one of the two compares holds, and it has the sign
/// of `v`. `d` must be the derived values of the parameters: whether the damper has relief
/// valves is in it ([`Derived::opens_at`]).
#[inline]
pub fn valve_at(d: &Derived, v: f64) -> i32 {
    // v >= v_open,rebound and v <= -v_open,compression, each +-inf without relief valves
    // (`Derived::opens_at`), so that no finite v opens one.
    let [rebound, compression] = d.opens_at;
    i32::from(v >= rebound) - i32::from(v <= compression)
}

/// `a` if `cond`, else `b`, without a branch (a bit mask).
#[inline(always)]
fn select(cond: bool, a: f64, b: f64) -> f64 {
    let m = 0u64.wrapping_sub(u64::from(cond));
    f64::from_bits((a.to_bits() & m) | (b.to_bits() & !m))
}

/// Orifice damping with the relief valves, eqs. (3), (4), (8), (10)–(12), and its derivatives
/// in ż (closed forms, so that they stay finite for any finite ż), the valve following ż.
pub fn damping(p: &Params, d: &Derived, v: f64) -> DampOut {
    damping_in(p, d, v, valve_at(d, v))
}

/// The damping force and loss power in a given valve position: the hot path of the FMU (the
/// same operations as [`damping_in`], so the values are bit-identical). The per-direction
/// constants are precomputed in `d`; only the direction is selected here.
#[inline]
pub fn force_in(_p: &Params, d: &Derived, v: f64, valve: i32) -> (f64, f64) {
    // d.dir(v, valve), without branches (see `valve_at`).
    force_in_dir(d, (valve < 0) | ((valve == 0) & (v < 0.0)), v, valve)
}

/// [`force_in`] with its direction given: `compression` must be `d.dir(v, valve)`'s (with the
/// valve following `v`, as [`valve_at`] gives it, that is `v < 0`). `valve` is −1, 0 or 1.
#[inline(always)]
pub fn force_in_dir(d: &Derived, compression: bool, v: f64, valve: i32) -> (f64, f64) {
    let dir = &d.dirs[usize::from(compression)];
    // dir.branch(open), without branches.
    let q = select(valve != 0, dir.q_open, dir.alpha);
    // The cap is 0 with the valve closed: cap_open·0 = 0 (cap_open is finite), as 0·0; open,
    // `valve` is sgn(v) of the open direction.
    let f_damp = q * (dir.c_p12 * v * v.abs()) + dir.cap_open * f64::from(valve);
    (f_damp, f_damp * v)
}

/// Orifice damping in a given valve position `valve` (the discrete state of Model Exchange,
/// which changes only at events): the formula of that branch of eq. (11) with its sign, so that
/// it is smooth in ż between events. With `valve = valve_at(v)` this is [`damping`].
pub fn damping_in(p: &Params, d: &Derived, v: f64, valve: i32) -> DampOut {
    if !d.plain {
        return damping_in_extended(p, d, v, valve);
    }
    let dir = d.dir(v, valve);
    let raw = dir.c_p12 * v * v.abs();
    let draw = 2.0 * dir.c_p12 * v.abs();
    let open = valve != 0;
    let sv = f64::from(valve.signum());
    let (p12, dp12_dv) = if open {
        (dir.p12_limit * sv, 0.0)
    } else {
        (raw, draw)
    };
    let (p32, dp32_dv) = if open && p.relief_split {
        (dir.lambda * raw, dir.lambda * draw)
    } else {
        (dir.lambda * p12, dir.lambda * dp12_dv)
    };
    let (q, cap) = dir.branch(open);
    let f_damp = q * raw + cap * sv;
    let df_damp_dv = q * draw;
    let k = d.two_sqrt_mk;
    // β = f_d/(K·ż) = q·c·|ż|/K + C·s/(K·ż), s the valve's sign.
    let (beta, dbeta_dv) = if v == 0.0 {
        (0.0, 0.0)
    } else {
        (
            f_damp / (k * v),
            q * dir.c_p12 * sgn(v) / k - (cap * sv / v) / v / k,
        )
    };
    DampOut {
        p12,
        p32,
        f_damp,
        beta,
        valve,
        loss_power: f_damp * v,
        dp12_dv,
        dp32_dv,
        df_damp_dv,
        dbeta_dv,
        dloss_dv: f_damp + v * df_damp_dv,
        f_fric: 0.0,
        df_fric_dv: 0.0,
    }
}

/// [`damping_in`] with the terms of D16 (low-speed damping, blow-off slope, seal friction):
///
/// - closed: p12 = c·ż|ż| + b·ż (b = c_ls/α), p32 = λ·p12, f_damp = α·p12;
/// - open, split form: p12 = s·((p12)_o + (c_hs/A_P)·(s·ż − v_open)), p32 = λ·(c·ż|ż| + b·ż),
///   f_damp = A_P·p12 + A_R·p32;
/// - open, eq. (11): p12 = s·((p12)_o + (c_hs/α)·(s·ż − v_open)), p32 = λ·p12, f_damp = α·p12;
///
/// s the valve's sign; f_fric = F_friction·tanh(ż/v_friction) is in the loss power.
#[cold]
#[inline(never)]
fn damping_in_extended(p: &Params, d: &Derived, v: f64, valve: i32) -> DampOut {
    let dir = d.dir(v, valve);
    let raw = dir.c_p12 * v * v.abs() + dir.b_ls * v;
    let draw = 2.0 * dir.c_p12 * v.abs() + dir.b_ls;
    let open = valve != 0;
    let sv = f64::from(valve.signum());
    let (p12, dp12_dv) = if open {
        (
            sv * dir.p12_limit + dir.dp12_open * (v - sv * dir.v_open),
            dir.dp12_open,
        )
    } else {
        (raw, draw)
    };
    let (p32, dp32_dv) = if open && p.relief_split {
        (dir.lambda * raw, dir.lambda * draw)
    } else {
        (dir.lambda * p12, dir.lambda * dp12_dv)
    };
    let (q, cap) = dir.branch(open);
    let lin = if open { dir.lin_open } else { dir.lin_closed };
    let quad = dir.c_p12 * v * v.abs();
    let f_damp = q * quad + lin * v + cap * sv;
    let df_damp_dv = 2.0 * q * dir.c_p12 * v.abs() + lin;
    let k = d.two_sqrt_mk;
    // β = f_d/(K·ż) = q·c·|ż|/K + lin/K + C·s/(K·ż); at ż = 0 (valve closed) its limit lin/K.
    let (beta, dbeta_dv) = if v == 0.0 {
        (if open { 0.0 } else { lin / k }, 0.0)
    } else {
        (
            f_damp / (k * v),
            q * dir.c_p12 * sgn(v) / k - (cap * sv / v) / v / k,
        )
    };
    let (f_fric, df_fric_dv) = friction(p, v);
    let f_loss = f_damp + f_fric;
    DampOut {
        p12,
        p32,
        f_damp,
        beta,
        valve,
        loss_power: f_loss * v,
        dp12_dv,
        dp32_dv,
        df_damp_dv,
        dbeta_dv,
        dloss_dv: f_loss + v * (df_damp_dv + df_fric_dv),
        f_fric,
        df_fric_dv,
    }
}

/// f_damp, f_fric and the loss power (f_damp + f_fric)·ż in valve position `valve` with the
/// terms of D16 (the general path; [`force_in`] is the paper's hot path).
pub fn force_extended(p: &Params, d: &Derived, v: f64, valve: i32) -> (f64, f64, f64) {
    let o = damping_in(p, d, v, valve);
    (o.f_damp, o.f_fric, o.loss_power)
}

/// The u_orifice-derivatives (D18) of p12, p32 and f_damp at velocity `v` in valve position
/// `valve` (the valve held, as the other directional derivatives): u scales the piston orifice
/// area, so c ∝ u⁻², λ ∝ u², α = A_P + λ·A_R, b = c_ls/α, (p12)_o = ν·k·X_i/α or F_relief/α
/// (∝ 1/α) or p_relief (constant), and v_open from c·v² + b·v = (p12)_o:
/// dv_open = (d(p12)_o − dc·v_open² − db·v_open)/(2c·v_open + b).
/// Returns (∂p12/∂u, ∂p32/∂u, ∂f_damp/∂u); β, lossPower and f follow from ∂f_damp/∂u.
pub fn damping_du(p: &Params, d: &Derived, v: f64, valve: i32) -> (f64, f64, f64) {
    let dir = d.dir(v, valve);
    let u = p.u_orifice;
    let dc = -2.0 * dir.c_p12 / u;
    let dlambda = 2.0 * dir.lambda / u;
    let dalpha = dlambda * p.a_r;
    let db = -dir.b_ls / dir.alpha * dalpha;
    let dlimit = if p.relief_setting == RELIEF_FROM_PRESSURE {
        0.0
    } else {
        -dir.p12_limit / dir.alpha * dalpha
    };
    let raw = dir.c_p12 * v * v.abs() + dir.b_ls * v;
    let draw = dc * v * v.abs() + db * v;
    if valve == 0 {
        let dp32 = dlambda * raw + dir.lambda * draw;
        return (draw, dp32, dalpha * raw + dir.alpha * draw);
    }
    let s = f64::from(valve.signum());
    let vo = dir.v_open;
    let dvo = (dlimit - dc * vo * vo - db * vo) / (2.0 * dir.c_p12 * vo + dir.b_ls);
    if p.relief_split {
        // p12 = s·(p12)_o + (c_hs/A_P)·(ż − s·v_open), p32 = λ·p12_raw, f_d = A_P·p12 + A_R·p32.
        let dp12 = s * dlimit - dir.dp12_open * s * dvo;
        let dp32 = dlambda * raw + dir.lambda * draw;
        (dp12, dp32, p.a_p * dp12 + p.a_r * dp32)
    } else {
        // f_d = s·α·(p12)_o + c_hs·(ż − s·v_open), p12 = f_d/α, p32 = λ·p12.
        let f = s * dir.alpha * dir.p12_limit + dir.c_hs * (v - s * vo);
        let df = s * (dalpha * dir.p12_limit + dir.alpha * dlimit) - dir.c_hs * s * dvo;
        let p12 = f / dir.alpha;
        let dp12 = df / dir.alpha - f * dalpha / (dir.alpha * dir.alpha);
        (dp12, dlambda * p12 + dir.lambda * dp12, df)
    }
}

/// The gas volume V0 + A_R·z of eq. (5).
pub fn gas_volume(p: &Params, s: f64) -> f64 {
    p.v0 + p.a_r * s
}

/// The gas column, eqs. (5) and (7). Defined only for V0 + A_R·z > 0 (docs/model.md D5).
pub fn gas(p: &Params, s: f64) -> GasOut {
    let vol = gas_volume(p, s);
    let ratio = (p.v0 / vol).powf(p.gamma);
    let (p30, f_gas) = gas_from_ratio(p, ratio);
    GasOut {
        p30,
        f_gas,
        dp30_ds: -p.p0 * p.gamma * ratio * p.a_r / vol,
    }
}

/// p30 and f_gas only: the hot path of the FMU (the same operations as [`gas`]).
#[inline]
pub fn gas_force(p: &Params, s: f64) -> (f64, f64) {
    gas_force_at_volume(p, gas_volume(p, s))
}

/// [`gas_force`] from the gas volume `vol` = [`gas_volume`]`(p, s)`.
#[inline(always)]
pub fn gas_force_at_volume(p: &Params, vol: f64) -> (f64, f64) {
    let ratio = (p.v0 / vol).powf(p.gamma);
    gas_from_ratio(p, ratio)
}

/// The smallest gas volume V = V0 + A_R·z that the FMU's input hot path takes, so that it can
/// decide before the gas column's `pow` that the outputs will be finite: for V at or above it,
/// |p30| and |f_gas| stay below f64::MAX/8, so f = f_gas + f_damp is finite whenever
/// |f_damp| <= f64::MAX/2. The bound: with r = f64::MAX/(16·max(p0, p0·A_R, 1)),
/// V >= 2·V0/r^(1/γ) gives V0/V <= r^(1/γ)/2, so (V0/V)^γ <= r/2^γ <= r/2 (γ >= 1, its declared
/// range), and |(1 - ratio)·p0|, |(1 - ratio)·p0·A_R| <= p0·max(1, A_R)·(1 + r/2) < f64::MAX/8,
/// with room for the rounding of every step. Smaller volumes (and p0·max(1, A_R) above
/// f64::MAX/64, where the bound is +inf) take the general path, which checks the outputs
/// themselves: the same inputs are accepted and refused, with the same bits.
pub fn hot_gas_volume_min(p: &Params) -> f64 {
    let scale = p.p0.max(p.p0 * p.a_r).max(1.0);
    // Outside the declared ranges (γ < 1, NaN) the bound does not hold: nothing is taken.
    if p.gamma.is_nan() || p.gamma < 1.0 || scale.is_nan() || scale > f64::MAX / 64.0 {
        return f64::INFINITY;
    }
    let r = f64::MAX / (16.0 * scale);
    let vol = 2.0 * p.v0 / r.powf(1.0 / p.gamma);
    if vol.is_nan() {
        f64::INFINITY
    } else {
        vol.max(f64::MIN_POSITIVE)
    }
}

#[inline]
fn gas_from_ratio(p: &Params, ratio: f64) -> (f64, f64) {
    // p30 = -(1 - ratio)·p0 (eq. 5) and f_gas = -p30·A_R (eq. 7), with t = (1 - ratio)·p0:
    // p30 = 0 - t (not -t: 0 - 0 is +0.0, so p30 is +0.0 at rest, not -0.0) and f_gas = t·A_R
    // (-(-t) = t exactly). The same bits as the formulas as written, one negation fewer.
    let t = (1.0 - ratio) * p.p0;
    (0.0 - t, t * p.a_r)
}

impl GasOut {
    pub fn df_gas_ds(&self, p: &Params) -> f64 {
        -self.dp30_ds * p.a_r
    }
}

/// The points in (0, h) where the polynomial input velocity `v(τ) = v0 + v1·τ + v2·τ²/2`
/// crosses 0, +v_open_rebound or −v_open_compression: the kinks of the loss power, sorted.
pub fn velocity_kinks(
    v0: f64,
    v1: f64,
    v2: f64,
    v_open_rebound: f64,
    v_open_compression: f64,
    h: f64,
) -> Vec<f64> {
    let mut out = Vec::new();
    for target in [0.0, v_open_rebound, -v_open_compression] {
        // a·τ² + b·τ + c = 0
        let (a, b, c) = (0.5 * v2, v1, v0 - target);
        if a == 0.0 {
            if b != 0.0 {
                out.push(-c / b);
            }
        } else {
            let disc = b * b - 4.0 * a * c;
            if disc >= 0.0 {
                let q = -0.5 * (b + sgn_nonzero(b) * disc.sqrt());
                if q != 0.0 {
                    out.push(c / q);
                }
                out.push(q / a);
            }
        }
    }
    out.retain(|t| t.is_finite() && *t > 0.0 && *t < h);
    out.sort_by(f64::total_cmp);
    out
}

fn sgn_nonzero(x: f64) -> f64 {
    if x < 0.0 {
        -1.0
    } else {
        1.0
    }
}

/// Dissipated energy ∫ f_d(v(τ))·v(τ) dτ over [0, h] for the polynomial velocity
/// `v(τ) = v0 + v1·τ + v2·τ²/2`, exact up to rounding: the interval is split at the kinks and each
/// piece (a polynomial of degree ≤ 6) is integrated by 4-point Gauss–Legendre.
pub fn dissipated_energy(p: &Params, d: &Derived, v0: f64, v1: f64, v2: f64, h: f64) -> f64 {
    if v1 == 0.0 && v2 == 0.0 {
        return damping(p, d, v0).loss_power * h;
    }
    const X: [f64; 4] = [
        -0.861_136_311_594_052_6,
        -0.339_981_043_584_856_3,
        0.339_981_043_584_856_3,
        0.861_136_311_594_052_6,
    ];
    const W: [f64; 4] = [
        0.347_854_845_137_453_85,
        0.652_145_154_862_546_1,
        0.652_145_154_862_546_1,
        0.347_854_845_137_453_85,
    ];
    let mut edges = vec![0.0];
    edges.extend(velocity_kinks(
        v0,
        v1,
        v2,
        d.dirs[REBOUND].v_open,
        d.dirs[COMPRESSION].v_open,
        h,
    ));
    edges.push(h);
    let mut total = 0.0;
    for w in edges.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        // The branch (valve open or closed) is the one at the middle of the piece.
        let v_mid = v0 + v1 * mid + 0.5 * v2 * mid * mid;
        // The piece does not cross 0, so its direction is that of its middle too.
        let valve = valve_at(d, v_mid);
        if p.f_friction == 0.0 {
            for (x, wt) in X.iter().zip(W) {
                let t = mid + half * x;
                let v = v0 + v1 * t + 0.5 * v2 * t * t;
                total += wt * half * damping_force(p, d, v, valve) * v;
            }
        } else {
            // The friction's tanh is not a polynomial: composite Gauss–Legendre on
            // FRICTION_PIECES equal sub-pieces (D16).
            let sub = (b - a) / FRICTION_PIECES as f64;
            for i in 0..FRICTION_PIECES {
                let (m, hh) = (a + sub * (i as f64 + 0.5), 0.5 * sub);
                for (x, wt) in X.iter().zip(W) {
                    let t = m + hh * x;
                    let v = v0 + v1 * t + 0.5 * v2 * t * t;
                    total += wt * hh * damping_force(p, d, v, valve) * v;
                }
            }
        }
    }
    total
}

/// The sub-pieces per piece of [`dissipated_energy`] with seal friction on.
const FRICTION_PIECES: usize = 64;

#[cfg(test)]
mod tests {
    use super::*;

    /// `hot_gas_volume_min`'s claim: at every gas volume at or above it, p30 and f_gas stay
    /// below f64::MAX/8 (so the hot path may decide before the `pow`), for parameter sets at
    /// the ends of their declared ranges; and it is not far above the smallest volume whose
    /// pressure is finite (within a factor of 2^(1 + 4/γ) of where (V0/V)^γ reaches
    /// f64::MAX/p0, here 1e-3 of V0 or less for the defaults).
    #[test]
    fn the_hot_path_gas_volume_bound_keeps_the_gas_force_far_from_overflow() {
        let d = Params::default();
        let sets = [
            d,
            Params { gamma: 100.0, ..d },
            Params {
                gamma: 1.0,
                p0: 1e-300,
                ..d
            },
            Params { p0: 1e300, ..d },
            Params {
                a_r: 1e3,
                a_p: 2e3,
                p0: 1e290,
                ..d
            },
            Params { v0: 1e-300, ..d },
            Params {
                v0: 1e300,
                gamma: 5.0,
                ..d
            },
            Params {
                p0: f64::MAX / 128.0,
                ..d
            },
        ];
        for p in sets {
            let vol_min = hot_gas_volume_min(&p);
            assert!(vol_min > 0.0 && vol_min.is_finite(), "{p:?}: {vol_min:e}");
            let s_min = (vol_min - p.v0) / p.a_r;
            let mut s = s_min;
            for _ in 0..200 {
                s = s.next_down();
            }
            let mut taken = 0;
            for _ in 0..400 {
                s = s.next_up();
                if gas_volume(&p, s) >= vol_min {
                    taken += 1;
                    let (p30, f_gas) = gas_force(&p, s);
                    assert!(p30.abs() < f64::MAX / 8.0, "{p:?} s = {s:e}: p30 = {p30:e}");
                    assert!(f_gas.abs() < f64::MAX / 8.0, "{p:?} s = {s:e}: {f_gas:e}");
                }
            }
            assert!(taken > 0, "{p:?}");
            // Larger volumes: up to +f64::MAX in s.
            for s in [s_min * 0.5, 0.0, 1.0, 1e300, f64::MAX] {
                let (p30, f_gas) = gas_force(&p, s);
                assert!(p30.abs() < f64::MAX / 8.0, "{p:?} s = {s:e}: p30 = {p30:e}");
                assert!(f_gas.abs() < f64::MAX / 8.0, "{p:?} s = {s:e}: {f_gas:e}");
            }
        }
        // p0·max(1, A_R) above f64::MAX/64: the bound would not hold (at large volumes f_gas is
        // p0·A_R already), nothing is taken.
        for p0 in [f64::MAX / 32.0, 1e308] {
            assert_eq!(
                hot_gas_volume_min(&Params { p0, ..d }),
                f64::INFINITY,
                "{p0:e}"
            );
        }
        // Not needlessly far above the smallest volume with a finite pressure (the defaults).
        let vol_finite = d.v0 / (f64::MAX / d.p0).powf(1.0 / d.gamma);
        assert!(hot_gas_volume_min(&d) <= vol_finite * 2f64.powf(1.0 + 4.0 / d.gamma) * 1.01);
        assert!(hot_gas_volume_min(&d) <= 1e-3 * d.v0);
        // Outside the declared range of gamma nothing is taken.
        assert_eq!(
            hot_gas_volume_min(&Params { gamma: 0.5, ..d }),
            f64::INFINITY
        );
        assert_eq!(
            hot_gas_volume_min(&Params {
                gamma: f64::NAN,
                ..d
            }),
            f64::INFINITY
        );
    }

    // Independent values: the paper's formulas written out again with the default parameters.
    fn paper() -> (f64, f64, f64, f64) {
        let (rho, cd1, cd2, ap, ar, a1, a2, n) = (
            797.18, 0.7, 0.7, 2.513e-3, 3.1416e-4, 3.1416e-6, 3.1416e-6, 2.0,
        );
        let lambda =
            (cd1 / cd2) * (cd1 / cd2) * (n * a1 / a2) * (n * a1 / a2) * (ar / ap) * (ar / ap);
        let alpha = ap + lambda * ar;
        let limit = 1.0 * 16000.0 * 1.86e-3 / alpha;
        let c = rho / (2.0 * n * n * cd1 * cd1) * (ap / a1) * (ap / a1);
        (lambda, alpha, limit, c)
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    #[test]
    fn derived_values_match_eqs_9_10_15() {
        let d = Derived::new(&Params::default());
        let (lambda, alpha, limit, c) = paper();
        assert!(rel(d.lambda, lambda) < 1e-12);
        assert!(rel(d.alpha, alpha) < 1e-12);
        assert!(rel(d.p12_limit, limit) < 1e-12);
        assert!(rel(d.c_p12, c) < 1e-12);
        // Hand check: λ = 4·(0.125)² = 0.0625 exactly for the paper's areas ratio 0.125.
        assert!(rel(d.lambda, 4.0 * (3.1416e-4 / 2.513e-3f64).powi(2)) < 1e-12);
    }

    #[test]
    fn closed_valve_regime_is_quadratic_orifice_flow() {
        let p = Params::default();
        let d = Derived::new(&p);
        let (lambda, alpha, limit, c) = paper();
        for v in [-0.009f64, 0.003, 0.009] {
            let o = damping(&p, &d, v);
            let p12 = c * v * v.abs();
            assert!(p12.abs() < limit, "v = {v} should be below the threshold");
            assert_eq!(o.valve, 0);
            assert!(rel(o.p12, p12) < 1e-12);
            assert!(rel(o.p32, lambda * p12) < 1e-12);
            assert!(rel(o.f_damp, alpha * p12) < 1e-12);
            // eq. (13): β = α/(2√(mk))·c·|ż|
            let beta = alpha / (2.0 * (240.0f64 * 16000.0).sqrt()) * c * v.abs();
            assert!(rel(o.beta, beta) < 1e-12);
            assert!(rel(o.loss_power, alpha * p12 * v) < 1e-12);
        }
    }

    #[test]
    fn relief_regime_caps_the_force_eq_11_and_beta_falls_as_one_over_v_eq_14() {
        // eq. (11) as printed (docs/model.md D7; the default is the split form)
        let p = Params {
            relief_split: false,
            ..Params::default()
        };
        let d = Derived::new(&p);
        let (_, alpha, limit, _) = paper();
        for v in [-1.0f64, -0.2, 0.2, 1.0] {
            let o = damping(&p, &d, v);
            assert_eq!(o.valve, v.signum() as i32);
            assert!(rel(o.p12, limit * v.signum()) < 1e-12);
            assert!(rel(o.f_damp, alpha * limit * v.signum()) < 1e-12);
            // eq. (4) with the capped p12 of eq. (11): p32 = λ·(p12)_o·sgn(ż), flat in ż
            let (lambda, ..) = paper();
            assert!(rel(o.p32, lambda * limit * v.signum()) < 1e-12);
            assert_eq!(o.dp32_dv, 0.0);
            let beta = alpha * limit / (2.0 * (240.0f64 * 16000.0).sqrt() * v.abs());
            assert!(rel(o.beta, beta) < 1e-12);
            assert_eq!(o.dp12_dv, 0.0);
        }
    }

    #[test]
    fn valve_opens_exactly_at_the_threshold() {
        let p = Params::default();
        let d = Derived::new(&p);
        let (_, _, limit, c) = paper();
        let v_open = (limit / c).sqrt();
        assert!(rel(d.v_open, v_open) < 1e-12);
        let below = damping(&p, &d, v_open * (1.0 - 1e-9));
        let above = damping(&p, &d, v_open * (1.0 + 1e-9));
        assert_eq!(below.valve, 0);
        assert_eq!(above.valve, 1);
        // The force is continuous across the threshold.
        assert!(rel(below.f_damp, above.f_damp) < 1e-8);
        let conventional = Params { relief: false, ..p };
        let dc = Derived::new(&conventional);
        assert_eq!(damping(&conventional, &dc, 10.0 * v_open).valve, 0);
        assert_eq!(damping(&conventional, &dc, -10.0 * v_open).valve, 0);
    }

    /// Parameters chosen so that c = 1 Pa·s²/m² and (p12)_o = 4 Pa exactly (binary fractions):
    /// |p12| of eq. (3) equals the limit exactly at |ż| = 2 m/s.
    fn exact_threshold_params() -> Params {
        Params {
            rho: 2.0,
            cd1: 1.0,
            cd2: 1.0,
            a_p: 0.5,
            a_r: 0.25,
            a1: 0.5,
            a2: 0.5,
            n: 1,
            nu: 1.0,
            k: 2.25,
            x_i: 1.0,
            ..Params::default()
        }
    }

    #[test]
    fn valve_opens_when_p12_equals_the_limit_exactly() {
        let p = exact_threshold_params();
        let d = Derived::new(&p);
        // c = ρ/(2n²C_d1²)·(A_P/a1)² = 1, λ = (A_R/A_P)² = 1/4, α = 1/2 + 1/16 = 9/16,
        // (p12)_o = ν·k·X_i/α = 2.25·16/9 = 4: all exact in binary.
        assert_eq!(d.c_p12, 1.0);
        assert_eq!(d.lambda, 0.25);
        assert_eq!(d.alpha, 0.5625);
        assert_eq!(d.p12_limit, 4.0);
        assert_eq!(d.v_open, 2.0);
        for v in [2.0f64, -2.0] {
            // |p12| = c·ż² = 4 = (p12)_o: "reaches the limit" opens the valve (≥, eq. 11)
            assert!(valve_open(&p, &d, v));
            let o = damping(&p, &d, v);
            assert_eq!(o.valve, v.signum() as i32);
            assert_eq!(o.p12, 4.0 * v.signum());
            assert_eq!(
                o.dp12_dv, 0.0,
                "the open branch's derivative at the threshold"
            );
            // just below: closed, the quadratic branch
            let below = v * (1.0 - f64::EPSILON);
            assert!(!valve_open(&p, &d, below));
            let c = damping(&p, &d, below);
            assert_eq!(c.valve, 0);
            assert_eq!(c.dp12_dv, 2.0 * below.abs());
        }
    }

    #[test]
    fn split_relief_caps_only_the_piston_term_decision_d7() {
        let p = Params {
            relief_split: true,
            ..Params::default()
        };
        let d = Derived::new(&p);
        let (lambda, _, limit, c) = paper();
        for v in [-0.4f64, 0.05, 0.3] {
            let o = damping(&p, &d, v);
            // eq. (2) without the gas term: A_P·p12 (capped) + A_R·p32 (foot orifice, eq. 4).
            let p32 = lambda * c * v * v.abs();
            let f = 2.513e-3 * limit * v.signum() + 3.1416e-4 * p32;
            assert_eq!(o.valve, v.signum() as i32);
            assert!(rel(o.p12, limit * v.signum()) < 1e-12);
            assert!(rel(o.p32, p32) < 1e-12);
            assert!(rel(o.f_damp, f) < 1e-12, "{} vs {f}", o.f_damp);
            let h = 1e-7 * v.abs();
            let (a, b) = (damping(&p, &d, v - h), damping(&p, &d, v + h));
            for (an, num) in [
                (o.df_damp_dv, (b.f_damp - a.f_damp) / (2.0 * h)),
                (o.dp32_dv, (b.p32 - a.p32) / (2.0 * h)),
                (o.dbeta_dv, (b.beta - a.beta) / (2.0 * h)),
                (o.dloss_dv, (b.loss_power - a.loss_power) / (2.0 * h)),
            ] {
                assert!(
                    (an - num).abs() <= 1e-5 * num.abs().max(1e-3),
                    "{an} vs {num}"
                );
            }
        }
        // Below the threshold both forms are the conventional damper.
        let closed = damping(&p, &d, 0.005);
        let paper_form = damping(
            &Params {
                relief_split: false,
                ..p
            },
            &d,
            0.005,
        );
        assert_eq!(closed.f_damp, paper_form.f_damp);
        // Energy over a ramp through the open band, against the closed-form integral.
        let (v0, a, h) = (0.2, -4.0, 0.1); // from 0.2 down to -0.2 m/s
        let e = dissipated_energy(&p, &d, v0, a, 0.0, h);
        let vo = d.v_open;
        let cap = 2.513e-3 * d.p12_limit;
        let foot = 3.1416e-4 * d.lambda * d.c_p12;
        let outside =
            2.0 * (cap * (0.04 - vo * vo) / 2.0 + foot * (0.2f64.powi(4) - vo.powi(4)) / 4.0);
        let inside = 2.0 * d.alpha * d.c_p12 * vo.powi(4) / 4.0;
        assert!(
            rel(e, (outside + inside) / 4.0) < 1e-12,
            "{e} vs {}",
            (outside + inside) / 4.0
        );
    }

    #[test]
    fn tiny_velocities_give_finite_outputs_and_derivatives() {
        let p = Params::default();
        let d = Derived::new(&p);
        for v in [5e-324, -1e-300, 1e-170, 1e-150] {
            let o = damping(&p, &d, v);
            for x in [
                o.p12,
                o.f_damp,
                o.beta,
                o.loss_power,
                o.dbeta_dv,
                o.dloss_dv,
            ] {
                assert!(x.is_finite(), "v = {v}: {o:?}");
            }
            let slope = d.alpha * d.c_p12 / d.two_sqrt_mk;
            assert!((o.dbeta_dv - slope * v.signum()).abs() <= 1e-12 * slope);
        }
    }

    #[test]
    fn gas_spring_matches_eq_5_and_is_restoring() {
        let p = Params::default();
        for s in [-0.1f64, -0.01, 0.0, 0.02, 0.3] {
            let vol: f64 = 1.9e-4 + 3.1416e-4 * s;
            let p30 = -((vol.powf(1.4) - 1.9e-4f64.powf(1.4)) / vol.powf(1.4)) * 13.7e5;
            let g = gas(&p, s);
            assert!((g.p30 - p30).abs() <= 1e-9 * p30.abs().max(1.0));
            assert!((g.f_gas + p30 * 3.1416e-4).abs() <= 1e-9 * (p30 * 3.1416e-4).abs().max(1e-3));
            assert!(g.f_gas * s >= 0.0, "the gas force opposes the displacement");
        }
        assert_eq!(gas(&p, 0.0).f_gas, 0.0);
    }

    #[test]
    fn outputs_at_rest_are_positive_zeros() {
        // A displayed "-0" confuses users: at s_rel = 0, v_rel = 0 every output is +0.0.
        let p = Params::default();
        let d = Derived::new(&p);
        let g = gas(&p, 0.0);
        let o = damping(&p, &d, 0.0);
        for (name, x) in [
            ("p30", g.p30),
            ("f_gas", g.f_gas),
            ("f", g.f_gas + o.f_damp),
            ("p12", o.p12),
            ("p32", o.p32),
            ("f_damp", o.f_damp),
            ("beta", o.beta),
            ("lossPower", o.loss_power),
        ] {
            assert_eq!(x.to_bits(), 0.0f64.to_bits(), "{name} = {x:?} at rest");
        }
    }

    #[test]
    fn derivatives_match_central_differences() {
        let p = Params::default();
        let d = Derived::new(&p);
        for v in [-0.5f64, -0.02, 0.01, 0.05, 0.8] {
            let h = 1e-7 * v.abs();
            let (a, b, o) = (
                damping(&p, &d, v - h),
                damping(&p, &d, v + h),
                damping(&p, &d, v),
            );
            let fd = (b.f_damp - a.f_damp) / (2.0 * h);
            assert!((o.df_damp_dv - fd).abs() <= 1e-5 * fd.abs().max(1.0));
            let fb = (b.beta - a.beta) / (2.0 * h);
            assert!((o.dbeta_dv - fb).abs() <= 1e-5 * fb.abs().max(1e-3));
            let fl = (b.loss_power - a.loss_power) / (2.0 * h);
            assert!((o.dloss_dv - fl).abs() <= 1e-5 * fl.abs().max(1.0));
            let fp = (b.p12 - a.p12) / (2.0 * h);
            assert!((o.dp12_dv - fp).abs() <= 1e-5 * fp.abs().max(1.0));
            let f3 = (b.p32 - a.p32) / (2.0 * h);
            assert!((o.dp32_dv - f3).abs() <= 1e-5 * f3.abs().max(1.0));
        }
        for s in [-0.2, 0.0, 0.1] {
            let h = 1e-6;
            let fd = (gas(&p, s + h).f_gas - gas(&p, s - h).f_gas) / (2.0 * h);
            assert!((gas(&p, s).df_gas_ds(&p) - fd).abs() <= 1e-6 * fd.abs());
        }
    }

    #[test]
    fn energy_of_a_linear_velocity_ramp_is_exact() {
        // Conventional: ∫0^h α·c·|v|³ dτ for v = a·τ is α·c·a³·h⁴/4.
        let p = Params {
            relief: false,
            ..Params::default()
        };
        let d = Derived::new(&p);
        let (a, h) = (2.0, 0.1);
        let e = dissipated_energy(&p, &d, 0.0, a, 0.0, h);
        let exact = d.alpha * d.c_p12 * a.powi(3) * h.powi(4) / 4.0;
        assert!(rel(e, exact) < 1e-12, "{e} vs {exact}");
        // Modified, eq. (11) as printed, ramp from −1 to +1 m/s: closed below v_open, capped above.
        let p = Params {
            relief_split: false,
            ..Params::default()
        };
        let d = Derived::new(&p);
        let (v0, a, h) = (-1.0, 20.0, 0.1);
        let e = dissipated_energy(&p, &d, v0, a, 0.0, h);
        let vo = d.v_open;
        let fcap = d.alpha * d.p12_limit;
        // |v| from v_open to 1 on both sides: ∫ fcap·|v| dv / a; inside: ∫ α c |v|³ dv / a.
        let outside = 2.0 * fcap * (1.0 - vo * vo) / 2.0 / a;
        let inside = 2.0 * d.alpha * d.c_p12 * vo.powi(4) / 4.0 / a;
        assert!(
            rel(e, outside + inside) < 1e-12,
            "{e} vs {}",
            outside + inside
        );
    }

    /// The roots in (0, h) of v0 + v1·τ + v2·τ²/2 = target, by bisection on a fine grid of sign
    /// changes (independent of the closed form in `velocity_kinks`; simple roots only).
    fn bisected_roots(v0: f64, v1: f64, v2: f64, target: f64, h: f64) -> Vec<f64> {
        let g = |t: f64| v0 + v1 * t + 0.5 * v2 * t * t - target;
        let n = 200_000;
        let mut out = Vec::new();
        for i in 0..n {
            let (mut a, mut b) = (h * i as f64 / n as f64, h * (i + 1) as f64 / n as f64);
            if g(a) == 0.0 && a > 0.0 {
                out.push(a);
                continue;
            }
            if (g(a) < 0.0) == (g(b) < 0.0) {
                continue;
            }
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if (g(m) < 0.0) == (g(a) < 0.0) {
                    a = m;
                } else {
                    b = m;
                }
            }
            out.push(0.5 * (a + b));
        }
        out
    }

    #[test]
    fn velocity_kinks_are_the_roots_of_the_quadratic_input_velocity() {
        // (v0, v1, v2, v_open, h): quadratic through all three levels, a parabola with v1 = 0,
        // a ramp, and two cases with |v1| >> |v0·v2| where a cancelling root formula loses digits.
        let cases = [
            (0.3, -2.0, -10.0, 0.05, 0.5),
            (0.2, 0.0, -8.0, 0.05, 0.5),
            (0.2, -4.0, 0.0, 0.05, 0.1),
            (1e-3, -1e4, 2.0, 5e-4, 1.0),
            (-1e-3, 1e4, -2.0, 5e-4, 1.0),
        ];
        for (v0, v1, v2, vo, h) in cases {
            let got = velocity_kinks(v0, v1, v2, vo, vo, h);
            let mut want: Vec<f64> = [0.0, vo, -vo]
                .iter()
                .flat_map(|&target| bisected_roots(v0, v1, v2, target, h))
                .collect();
            want.sort_by(f64::total_cmp);
            assert_eq!(got.len(), want.len(), "{v0} {v1} {v2}: {got:?} vs {want:?}");
            for (g, w) in got.iter().zip(&want) {
                assert!(rel(*g, *w) < 1e-12, "{v0} {v1} {v2}: {got:?} vs {want:?}");
            }
        }
        // no crossing in (0, h): nothing
        assert!(velocity_kinks(0.5, 0.1, 0.0, 0.05, 0.05, 1.0).is_empty());
        assert!(velocity_kinks(0.5, 0.0, 0.0, 0.05, 0.05, 1.0).is_empty());
    }

    /// f_d(v)·v from the paper, written out again (eqs. 3, 8, 9, 11; errata 7's split form).
    fn paper_loss_power(split: bool, v: f64) -> f64 {
        let (lambda, alpha, limit, c) = paper();
        let raw = c * v * v.abs();
        let fd = if raw.abs() < limit {
            alpha * raw
        } else if split {
            2.513e-3 * limit * v.signum() + 3.1416e-4 * lambda * raw
        } else {
            alpha * limit * v.signum()
        };
        fd * v
    }

    /// ∫ loss power dτ over [0, h] by composite Simpson on a fine grid (independent of the
    /// kink splitting and Gauss-Legendre of `dissipated_energy`).
    fn simpson_energy(split: bool, v0: f64, v1: f64, v2: f64, h: f64) -> f64 {
        let n = 400_000;
        let dt = h / n as f64;
        let f = |i: usize| {
            let t = dt * i as f64;
            paper_loss_power(split, v0 + v1 * t + 0.5 * v2 * t * t)
        };
        let mut s = f(0) + f(n);
        for i in 1..n {
            s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i);
        }
        s * dt / 3.0
    }

    #[test]
    fn energy_of_constant_and_quadratic_velocities_matches_quadrature() {
        for split in [false, true] {
            let p = Params {
                relief_split: split,
                ..Params::default()
            };
            let d = Derived::new(&p);
            // a constant velocity, closed and open
            for v in [0.004, -0.3] {
                let e = dissipated_energy(&p, &d, v, 0.0, 0.0, 0.01);
                assert!(rel(e, paper_loss_power(split, v) * 0.01) < 1e-12, "{e}");
            }
            // quadratic profiles crossing the valve thresholds and zero, and one with v1 = 0
            for (v0, v1, v2, h) in [
                (0.3, -2.0, -10.0, 0.3),
                (0.2, 0.0, -8.0, 0.3),
                (-0.05, 0.1, 6.0, 0.2),
            ] {
                let e = dissipated_energy(&p, &d, v0, v1, v2, h);
                let want = simpson_energy(split, v0, v1, v2, h);
                assert!(
                    rel(e, want) < 1e-9,
                    "split {split}, ({v0}, {v1}, {v2}, {h}): {e} vs {want}"
                );
            }
        }
    }

    // ---- per-direction relief settings and orifice damping (docs/model.md D15) ----------------

    /// An asymmetric damper: every per-direction parameter differs between the directions.
    fn asymmetric(setting: i32, split: bool) -> Params {
        Params {
            relief_setting: setting,
            relief_split: split,
            p_relief_rebound: 30000.0,
            p_relief_compression: 8000.0,
            f_relief_rebound: 90.0,
            f_relief_compression: 25.0,
            a1_scale_rebound: 0.8,
            a1_scale_compression: 1.7,
            a2_scale_rebound: 2.5,
            a2_scale_compression: 0.9,
            ..Params::default()
        }
    }

    /// (f_damp, p12, p32, valve) at ż = v from the paper's equations written out again: eq. (3)
    /// and (4) with the orifice areas of the direction of motion, eq. (2) for the force (no α),
    /// λ as the ratio of the two orifice coefficients, the limit of eq. (15) or the direct
    /// setting, and eq. (11) (capped p12 and, in the paper's form, p32 = λ·p12; in the split
    /// form p32 of eq. 4).
    fn reference(p: &Params, v: f64) -> (f64, f64, f64, i32) {
        let rebound = v > 0.0;
        let (s1, s2) = if rebound {
            (p.a1_scale_rebound, p.a2_scale_rebound)
        } else {
            (p.a1_scale_compression, p.a2_scale_compression)
        };
        let (a1, a2, n) = (p.a1 * s1, p.a2 * s2, f64::from(p.n));
        let c = p.rho / (2.0 * n * n * p.cd1 * p.cd1) * (p.a_p / a1) * (p.a_p / a1);
        let c_foot = p.rho / (2.0 * p.cd2 * p.cd2) * (p.a_r / a2) * (p.a_r / a2);
        let alpha = p.a_p + c_foot / c * p.a_r;
        let limit = match (p.relief_setting, rebound) {
            (1, _) => p.nu * p.k * p.x_i / alpha,
            (2, true) => p.p_relief_rebound,
            (2, false) => p.p_relief_compression,
            (3, true) => p.f_relief_rebound / alpha,
            _ => p.f_relief_compression / alpha,
        };
        let (raw, foot) = (c * v * v.abs(), c_foot * v * v.abs());
        let s = v.signum();
        if !p.relief || raw.abs() < limit {
            (p.a_p * raw + p.a_r * foot, raw, foot, 0)
        } else if p.relief_split {
            (p.a_p * limit * s + p.a_r * foot, limit * s, foot, s as i32)
        } else {
            let p32 = c_foot / c * limit * s;
            (p.a_p * limit * s + p.a_r * p32, limit * s, p32, s as i32)
        }
    }

    const ASYM_V: [f64; 12] = [
        -1.0, -0.5, -0.12, -0.03, -0.011, -0.004, 0.002, 0.006, 0.015, 0.05, 0.4, 1.0,
    ];

    #[test]
    fn per_direction_settings_match_the_equations_written_out() {
        for setting in [1, 2, 3] {
            for split in [false, true] {
                let p = asymmetric(setting, split);
                let d = Derived::new(&p);
                let mut opened = [false; 2];
                for v in ASYM_V {
                    let (f, p12, p32, valve) = reference(&p, v);
                    let o = damping(&p, &d, v);
                    let what = format!("setting {setting}, split {split}, v = {v}");
                    assert_eq!(o.valve, valve, "{what}");
                    assert!(rel(o.f_damp, f) < 1e-12, "{what}: {} vs {f}", o.f_damp);
                    assert!(rel(o.p12, p12) < 1e-12, "{what}: {} vs {p12}", o.p12);
                    assert!(rel(o.p32, p32) < 1e-12, "{what}: {} vs {p32}", o.p32);
                    let beta = f / (2.0 * (p.m * p.k).sqrt() * v);
                    assert!(rel(o.beta, beta) < 1e-12, "{what}");
                    // the hot path gives the same bits
                    let (fh, lh) = force_in(&p, &d, v, o.valve);
                    assert_eq!(
                        (fh.to_bits(), lh.to_bits()),
                        (o.f_damp.to_bits(), (o.f_damp * v).to_bits())
                    );
                    if valve != 0 {
                        opened[usize::from(valve < 0)] = true;
                    }
                }
                assert_eq!(
                    opened,
                    [true, true],
                    "both valves open somewhere in the sweep"
                );
            }
        }
    }

    #[test]
    fn per_direction_derived_values_and_opening_velocities() {
        let p = asymmetric(2, true);
        let d = Derived::new(&p);
        let (rho, cd, ap, ar, a1, a2, n) =
            (797.18, 0.7, 2.513e-3, 3.1416e-4, 3.1416e-6, 3.1416e-6, 2.0);
        for (dir, s1, s2, lim) in [
            (&d.dirs[REBOUND], 0.8, 2.5, 30000.0),
            (&d.dirs[COMPRESSION], 1.7, 0.9, 8000.0),
        ] {
            // eq. (10) with the scaled areas: (n·a1·s1/(a2·s2))²·(A_R/A_P)² (C_d1 = C_d2)
            let lambda = (n * a1 * s1 / (a2 * s2) * ar / ap) * (n * a1 * s1 / (a2 * s2) * ar / ap);
            let c = rho / (2.0 * n * n * cd * cd) * (ap / (a1 * s1)) * (ap / (a1 * s1));
            assert!(rel(dir.lambda, lambda) < 1e-12);
            assert!(rel(dir.alpha, ap + lambda * ar) < 1e-12);
            assert!(rel(dir.c_p12, c) < 1e-12);
            assert_eq!(dir.p12_limit, lim, "the direct setting is the limit itself");
            assert!(rel(dir.v_open, (lim / c).sqrt()) < 1e-12);
        }
        // the flat fields are the rebound direction's
        assert_eq!(
            (d.lambda, d.alpha, d.p12_limit, d.c_p12, d.v_open),
            (
                d.dirs[REBOUND].lambda,
                d.dirs[REBOUND].alpha,
                d.dirs[REBOUND].p12_limit,
                d.dirs[REBOUND].c_p12,
                d.dirs[REBOUND].v_open
            )
        );
        // each valve opens exactly at its own velocity, the other direction stays closed there
        let (vr, vc) = (d.dirs[REBOUND].v_open, d.dirs[COMPRESSION].v_open);
        assert!(vr != vc);
        assert_eq!(valve_at(&d, vr), 1);
        assert_eq!(valve_at(&d, vr * (1.0 - 1e-12)), 0);
        assert_eq!(valve_at(&d, -vc), -1);
        assert_eq!(valve_at(&d, -vc * (1.0 - 1e-12)), 0);
        let (lo, hi) = (vr.min(vc), vr.max(vc));
        let mid = 0.5 * (lo + hi);
        // between the two opening velocities exactly one direction's valve is open
        assert_eq!(
            (valve_at(&d, mid) != 0) as i32 + (valve_at(&d, -mid) != 0) as i32,
            1
        );
        // force setting: the valve opens where the damping force reaches F_relief (both forms)
        for split in [false, true] {
            let p = asymmetric(3, split);
            let d = Derived::new(&p);
            let at_r = damping_in(&p, &d, d.dirs[REBOUND].v_open, 0).f_damp;
            let at_c = damping_in(&p, &d, -d.dirs[COMPRESSION].v_open, 0).f_damp;
            assert!(rel(at_r, 90.0) < 1e-12, "{at_r}");
            assert!(rel(at_c, -25.0) < 1e-12, "{at_c}");
            let open_r = damping_in(&p, &d, d.dirs[REBOUND].v_open, 1).f_damp;
            assert!(
                rel(open_r, 90.0) < 1e-12,
                "continuous at the opening: {open_r}"
            );
        }
    }

    #[test]
    fn symmetric_settings_reproduce_eq_15_and_the_defaults() {
        let p = Params::default();
        let d = Derived::new(&p);
        assert_eq!(
            d.dirs[REBOUND], d.dirs[COMPRESSION],
            "the defaults are symmetric"
        );
        // the force setting ν·k·X_i (= 29.76 N) gives the limit of eq. (15) to rounding
        let f = Params {
            relief_setting: RELIEF_FROM_FORCE,
            f_relief_rebound: 1.0 * 16000.0 * 1.86e-3,
            f_relief_compression: 1.0 * 16000.0 * 1.86e-3,
            ..p
        };
        let df = Derived::new(&f);
        for i in [REBOUND, COMPRESSION] {
            assert!(rel(df.dirs[i].p12_limit, d.p12_limit) < 1e-15);
        }
        // the start values of the direct settings are the paper's: 11750.6 Pa and 29.76 N
        let (_, alpha, limit, _) = paper();
        assert!(rel(PAPER_P12_LIMIT, limit) < 1e-5);
        assert!(rel(PAPER_RELIEF_FORCE, alpha * limit) < 1e-12);
        // a setting the user does not select has no effect
        let other = Params {
            p_relief_rebound: 1.0,
            f_relief_compression: 1e6,
            ..p
        };
        assert_eq!(Derived::new(&other), d);
    }

    #[test]
    fn asymmetric_derivatives_match_central_differences() {
        for setting in [1, 2, 3] {
            for split in [false, true] {
                let p = asymmetric(setting, split);
                let d = Derived::new(&p);
                for v in ASYM_V {
                    let h = 1e-7 * v.abs();
                    let (a, b, o) = (
                        damping(&p, &d, v - h),
                        damping(&p, &d, v + h),
                        damping(&p, &d, v),
                    );
                    assert_eq!(
                        (a.valve, b.valve),
                        (o.valve, o.valve),
                        "v = {v} near a threshold"
                    );
                    for (an, num, scale) in [
                        (o.df_damp_dv, (b.f_damp - a.f_damp) / (2.0 * h), 1.0),
                        (o.dp12_dv, (b.p12 - a.p12) / (2.0 * h), 1.0),
                        (o.dp32_dv, (b.p32 - a.p32) / (2.0 * h), 1.0),
                        (o.dbeta_dv, (b.beta - a.beta) / (2.0 * h), 1e-3),
                        (o.dloss_dv, (b.loss_power - a.loss_power) / (2.0 * h), 1.0),
                    ] {
                        assert!(
                            (an - num).abs() <= 1e-5 * num.abs().max(scale),
                            "setting {setting}, split {split}, v = {v}: {an} vs {num}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn an_open_valve_keeps_its_direction_between_events() {
        // Model Exchange: with the rebound valve open (valve = +1) the force follows the rebound
        // open branch even where a trial point has crossed below its opening velocity.
        let p = asymmetric(2, true);
        let d = Derived::new(&p);
        let v = 0.5 * d.dirs[REBOUND].v_open;
        let o = damping_in(&p, &d, v, 1);
        let (c, lam) = (d.dirs[REBOUND].c_p12, d.dirs[REBOUND].lambda);
        let want = p.a_p * 30000.0 + p.a_r * lam * c * v * v;
        assert!(rel(o.f_damp, want) < 1e-12);
        // closed at v < 0: the compression orifices
        let o = damping_in(&p, &d, -v, 0);
        let cc = d.dirs[COMPRESSION].c_p12;
        assert!(rel(o.f_damp, -d.dirs[COMPRESSION].alpha * cc * v * v) < 1e-12);
    }

    #[test]
    fn asymmetric_energy_matches_quadrature_and_kinks_use_each_opening_velocity() {
        for split in [false, true] {
            let p = asymmetric(2, split);
            let d = Derived::new(&p);
            let (vr, vc) = (d.dirs[REBOUND].v_open, d.dirs[COMPRESSION].v_open);
            // a ramp from -0.1 to +0.1 m/s crosses -vc, 0 and +vr
            let (v0, a, h) = (-0.1, 2.0, 0.1);
            let k = velocity_kinks(v0, a, 0.0, vr, vc, h);
            let want = [(0.1 - vc) / a, 0.1 / a, (0.1 + vr) / a];
            assert_eq!(k.len(), 3);
            for (g, w) in k.iter().zip(want) {
                assert!(rel(*g, w) < 1e-12, "{k:?} vs {want:?}");
            }
            for (v0, v1, v2, h) in [(-0.1, 2.0, 0.0, 0.1), (0.3, -2.0, -10.0, 0.3)] {
                let e = dissipated_energy(&p, &d, v0, v1, v2, h);
                let n = 400_000;
                let dt = h / n as f64;
                let f = |i: usize| {
                    let t = dt * i as f64;
                    let v = v0 + v1 * t + 0.5 * v2 * t * t;
                    reference(&p, v).0 * v
                };
                let mut sum = f(0) + f(n);
                for i in 1..n {
                    sum += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i);
                }
                let want = sum * dt / 3.0;
                assert!(rel(e, want) < 1e-9, "split {split}: {e} vs {want}");
            }
        }
    }

    // ---- low-speed damping, blow-off slope, seal friction (docs/model.md D16) ------------------

    /// An asymmetric damper with the terms of D16 on (and asymmetric relief settings).
    fn extended(split: bool) -> Params {
        Params {
            c_ls_rebound: 900.0,
            c_ls_compression: 300.0,
            c_hs_rebound: 450.0,
            c_hs_compression: 120.0,
            f_friction: 12.0,
            v_friction: 0.02,
            ..asymmetric(2, split)
        }
    }

    /// The opening velocity of one direction by bisection on |p12_raw(v)| = (p12)_o, with
    /// p12_raw = c·v² + (c_ls/α)·v (the definition; not the code's closed form).
    fn bisect_open(c: f64, b: f64, limit: f64) -> f64 {
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        while c * hi * hi + b * hi < limit {
            hi *= 2.0;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if c * mid * mid + b * mid < limit {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// (f_damp, p12, p32, f_fric, valve) written out again from the formulas: eqs. (3),
    /// (4) per direction, p12_raw = c·ż|ż| + (c_ls/α)·ż, p32 = λ·p12_raw; above the opening the
    /// piston pressure sgn·min(|p12_raw|, (p12)_o + (c_hs/A_P)(|ż| − v_o)) (split form) or the
    /// force α·sgn·min(|p12_raw|, (p12)_o + (c_hs/α)(|ż| − v_o)) (eq. 11).
    fn reference_ext(p: &Params, v: f64) -> (f64, f64, f64, f64, i32) {
        let rebound = v > 0.0;
        let (s1, s2, lim, cls, chs) = if rebound {
            (
                p.a1_scale_rebound,
                p.a2_scale_rebound,
                p.p_relief_rebound,
                p.c_ls_rebound,
                p.c_hs_rebound,
            )
        } else {
            (
                p.a1_scale_compression,
                p.a2_scale_compression,
                p.p_relief_compression,
                p.c_ls_compression,
                p.c_hs_compression,
            )
        };
        assert_eq!(p.relief_setting, 2);
        let (a1, a2, n) = (p.a1 * s1, p.a2 * s2, f64::from(p.n));
        let c = p.rho / (2.0 * n * n * p.cd1 * p.cd1) * (p.a_p / a1) * (p.a_p / a1);
        let c_foot = p.rho / (2.0 * p.cd2 * p.cd2) * (p.a_r / a2) * (p.a_r / a2);
        let lam = c_foot / c;
        let alpha = p.a_p + lam * p.a_r;
        let raw = c * v * v.abs() + cls / alpha * v;
        let vo = bisect_open(c, cls / alpha, lim);
        let s = v.signum();
        let fric = p.f_friction * (v / p.v_friction).tanh();
        if raw.abs() < lim {
            return (alpha * raw, raw, lam * raw, fric, 0);
        }
        if p.relief_split {
            let p12 = s * raw.abs().min(lim + chs / p.a_p * (v.abs() - vo));
            (
                p.a_p * p12 + p.a_r * lam * raw,
                p12,
                lam * raw,
                fric,
                s as i32,
            )
        } else {
            let f = alpha * s * raw.abs().min(lim + chs / alpha * (v.abs() - vo));
            (f, f / alpha, lam * f / alpha, fric, s as i32)
        }
    }

    #[test]
    fn extended_terms_match_the_formulas_written_out() {
        for split in [false, true] {
            let p = extended(split);
            let d = Derived::new(&p);
            assert!(!d.plain);
            let mut opened = [false; 2];
            for v in ASYM_V.iter().chain(&[-0.002, 0.0005, 2.0, -2.0]) {
                let v = *v;
                let (f, p12, p32, fric, valve) = reference_ext(&p, v);
                let o = damping(&p, &d, v);
                let what = format!("split {split}, v = {v}");
                assert_eq!(o.valve, valve, "{what}");
                assert!(rel(o.f_damp, f) < 1e-9, "{what}: {} vs {f}", o.f_damp);
                assert!(rel(o.p12, p12) < 1e-9, "{what}: {} vs {p12}", o.p12);
                assert!(rel(o.p32, p32) < 1e-9, "{what}: {} vs {p32}", o.p32);
                assert!(rel(o.f_fric, fric) < 1e-12, "{what}");
                assert!(rel(o.loss_power, (f + fric) * v) < 1e-9, "{what}");
                let (fe, ff, le) = force_extended(&p, &d, v, o.valve);
                assert_eq!((fe, ff, le), (o.f_damp, o.f_fric, o.loss_power));
                if valve != 0 {
                    opened[usize::from(valve < 0)] = true;
                }
            }
            assert_eq!(opened, [true, true]);
        }
    }

    #[test]
    fn opening_velocity_is_the_root_of_the_quadratic() {
        for split in [false, true] {
            let p = extended(split);
            let d = Derived::new(&p);
            for (dir, cls, lim) in [
                (&d.dirs[REBOUND], 900.0, 30000.0),
                (&d.dirs[COMPRESSION], 300.0, 8000.0),
            ] {
                let want = bisect_open(dir.c_p12, cls / dir.alpha, lim);
                assert!(rel(dir.v_open, want) < 1e-12, "{} vs {want}", dir.v_open);
                // below the plain opening velocity: the laminar term opens the valve earlier
                assert!(dir.v_open < (lim / dir.c_p12).sqrt());
            }
            // the valve opens exactly there, and the force is continuous across it
            let vr = d.dirs[REBOUND].v_open;
            assert_eq!(valve_at(&d, vr * (1.0 - 1e-12)), 0);
            assert_eq!(valve_at(&d, vr), 1);
            let (a, b) = (damping_in(&p, &d, vr, 0), damping_in(&p, &d, vr, 1));
            assert!(rel(a.f_damp, b.f_damp) < 1e-12, "{} {}", a.f_damp, b.f_damp);
            assert!(rel(a.p12, b.p12) < 1e-12);
        }
    }

    #[test]
    fn slope_at_rest_is_c_ls_and_above_the_opening_c_hs() {
        for split in [false, true] {
            let p = Params {
                f_friction: 0.0,
                ..extended(split)
            };
            let d = Derived::new(&p);
            let h = 1e-9;
            // ∂f_damp/∂ż at ż → 0±: the one-sided difference quotients and the analytic value
            let up = damping(&p, &d, h).f_damp / h;
            let down = damping(&p, &d, -h).f_damp / -h;
            assert!(rel(up, 900.0) < 1e-6, "{up}");
            assert!(rel(down, 300.0) < 1e-6, "{down}");
            assert_eq!(damping(&p, &d, 0.0).df_damp_dv, 900.0);
            // β at rest is its limit c_ls/(2√(mk))
            let k = 2.0 * (p.m * p.k).sqrt();
            assert!(rel(damping(&p, &d, 0.0).beta, 900.0 / k) < 1e-15);
            // above the opening: the piston part rises with c_hs (split: f_damp − A_R·p32; eq. 11:
            // all of f_damp)
            for (v, chs) in [(0.3, 450.0), (-0.3, 120.0)] {
                let (a, b) = (damping(&p, &d, v - 1e-4), damping(&p, &d, v + 1e-4));
                assert!(a.valve != 0 && a.valve == b.valve);
                let piece = |o: &DampOut| {
                    if split {
                        o.f_damp - p.a_r * o.p32
                    } else {
                        o.f_damp
                    }
                };
                let slope = (piece(&b) - piece(&a)) / 2e-4;
                assert!(rel(slope, chs) < 1e-9, "split {split}, v = {v}: {slope}");
            }
        }
    }

    #[test]
    fn c_hs_max_is_the_closed_branch_slope_at_the_opening() {
        for split in [false, true] {
            let p = extended(split);
            let d = Derived::new(&p);
            for (i, s) in [(REBOUND, 1.0), (COMPRESSION, -1.0)] {
                let dir = &d.dirs[i];
                let vo = dir.v_open;
                // the slope of the piston force (A_P·p12 split, α·p12 eq. 11) just below v_open,
                // by a central difference on the closed branch
                let h = 1e-7 * vo;
                let area = if split { p.a_p } else { dir.alpha };
                let at = |v: f64| area * damping_in(&p, &d, s * v, 0).p12 * s;
                let num = (at(vo + h) - at(vo - h)) / (2.0 * h);
                assert!(
                    rel(dir.c_hs_max(&p), num) < 1e-6,
                    "{} vs {num}",
                    dir.c_hs_max(&p)
                );
            }
        }
    }

    #[test]
    fn friction_is_a_tanh_and_in_the_loss_power() {
        let p = Params {
            f_friction: 40.0,
            v_friction: 0.005,
            ..Params::default()
        };
        let d = Derived::new(&p);
        assert!(!d.plain);
        let base = Derived::new(&Params::default());
        for v in [-0.5, -0.004, 0.0, 0.001, 0.02, 1.0] {
            let o = damping(&p, &d, v);
            let plain = damping(&Params::default(), &base, v);
            assert!(rel(o.f_fric, 40.0 * (v / 0.005f64).tanh()) < 1e-14 || v == 0.0);
            assert_eq!(o.f_damp, plain.f_damp, "friction leaves f_damp as it was");
            assert!(rel(o.loss_power, (plain.f_damp + o.f_fric) * v) < 1e-14 || v == 0.0);
            let sech2 = 1.0 / (v / 0.005f64).cosh().powi(2);
            // 1 − tanh² to rounding of the slope at rest F/v_f (not relative: far in the
            // saturation it is 0 where sech² is 1e-87)
            assert!((o.df_fric_dv - 40.0 / 0.005 * sech2).abs() < 1e-12 * 8000.0);
        }
        // f_fric(0) = 0, slope F/v_f there
        assert_eq!(damping(&p, &d, 0.0).f_fric, 0.0);
        assert_eq!(damping(&p, &d, 0.0).df_fric_dv, 8000.0);
    }

    #[test]
    fn extended_derivatives_match_central_differences() {
        for split in [false, true] {
            let p = extended(split);
            let d = Derived::new(&p);
            for v in ASYM_V {
                let h = 1e-7 * v.abs();
                let (a, b, o) = (
                    damping(&p, &d, v - h),
                    damping(&p, &d, v + h),
                    damping(&p, &d, v),
                );
                assert_eq!((a.valve, b.valve), (o.valve, o.valve), "v = {v}");
                for (an, num, scale) in [
                    (o.df_damp_dv, (b.f_damp - a.f_damp) / (2.0 * h), 1.0),
                    (o.dp12_dv, (b.p12 - a.p12) / (2.0 * h), 1.0),
                    (o.dp32_dv, (b.p32 - a.p32) / (2.0 * h), 1.0),
                    (o.df_fric_dv, (b.f_fric - a.f_fric) / (2.0 * h), 1.0),
                    (o.dbeta_dv, (b.beta - a.beta) / (2.0 * h), 1e-3),
                    (o.dloss_dv, (b.loss_power - a.loss_power) / (2.0 * h), 1.0),
                ] {
                    assert!(
                        (an - num).abs() <= 1e-5 * num.abs().max(scale),
                        "split {split}, v = {v}: {an} vs {num}"
                    );
                }
            }
        }
    }

    #[test]
    fn extended_energy_matches_quadrature() {
        for split in [false, true] {
            let p = extended(split);
            let d = Derived::new(&p);
            for (v0, v1, v2, h) in [(-0.1, 2.0, 0.0, 0.1), (0.3, -2.0, -10.0, 0.3)] {
                let e = dissipated_energy(&p, &d, v0, v1, v2, h);
                let n = 400_000;
                let dt = h / n as f64;
                let f = |i: usize| {
                    let t = dt * i as f64;
                    let v = v0 + v1 * t + 0.5 * v2 * t * t;
                    let (fd, _, _, fr, _) = reference_ext(&p, v);
                    (fd + fr) * v
                };
                let mut sum = f(0) + f(n);
                for i in 1..n {
                    sum += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i);
                }
                let want = sum * dt / 3.0;
                assert!(rel(e, want) < 1e-8, "split {split}: {e} vs {want}");
            }
        }
    }

    #[test]
    fn the_defaults_are_plain_and_each_term_switches_the_path() {
        assert!(Derived::new(&Params::default()).plain);
        for q in [
            Params {
                c_ls_rebound: 1.0,
                ..Params::default()
            },
            Params {
                c_ls_compression: 1.0,
                ..Params::default()
            },
            Params {
                c_hs_rebound: 1.0,
                ..Params::default()
            },
            Params {
                c_hs_compression: 1.0,
                ..Params::default()
            },
            Params {
                f_friction: 1.0,
                ..Params::default()
            },
        ] {
            assert!(!Derived::new(&q).plain);
        }
        // v_friction alone changes nothing
        let vf = Params {
            v_friction: 0.5,
            ..Params::default()
        };
        assert!(Derived::new(&vf).plain);
        assert_eq!(
            Derived::new(&vf).dirs,
            Derived::new(&Params::default()).dirs
        );
    }

    // ---- end stops (D17) ---------------------------------------------------------------------

    fn with_stops() -> Params {
        Params {
            stops: true,
            s_rebound_stop: 0.07,
            s_bump_stop: 0.05,
            k_stop: 2.0e5,
            k3_stop: 3.0e8,
            ..Params::DEFAULT
        }
    }

    #[test]
    fn stop_forces_match_the_formulas_written_out() {
        let p = with_stops();
        // (s, contact, force) by hand: δ = s − 0.07 in rebound, δ = −s − 0.05 in bump.
        for (s, want_stop, want) in [
            (0.0, 0, 0.0),
            (0.069, 0, 0.0),
            (-0.049, 0, 0.0),
            (0.07, 1, 0.0),
            (0.08, 1, 2.0e5 * 0.01 + 3.0e8 * 1e-6),
            (0.1, 1, 2.0e5 * 0.03 + 3.0e8 * 2.7e-5),
            (-0.05, -1, 0.0),
            (-0.06, -1, -(2.0e5 * 0.01 + 3.0e8 * 1e-6)),
            (-0.09, -1, -(2.0e5 * 0.04 + 3.0e8 * 6.4e-5)),
        ] {
            let stop = stop_at(&p, s);
            assert_eq!(stop, want_stop, "s = {s}");
            let (f, _) = stop_force(&p, s, stop);
            assert!(
                (f - want).abs() <= 1e-12 * want.abs().max(1.0),
                "s = {s}: {f} vs {want}"
            );
        }
        // Off: no contact and no force anywhere, whatever the discrete state says.
        let off = Params { stops: false, ..p };
        for s in [-0.3, -0.06, 0.0, 0.08, 0.5] {
            assert_eq!(stop_at(&off, s), 0);
            assert_eq!(stop_force(&off, s, 1), (0.0, 0.0));
            assert_eq!(stop_force(&off, s, -1), (0.0, 0.0));
        }
        assert!(Params::DEFAULT.plain() && !p.plain());
    }

    #[test]
    fn stop_derivatives_match_central_differences_and_branches_extend() {
        let p = with_stops();
        for (s, stop) in [
            (0.08, 1),
            (0.2, 1),
            (0.065, 1),
            (-0.06, -1),
            (-0.3, -1),
            (-0.04, -1),
        ] {
            let h = 1e-7;
            let num = (stop_force(&p, s + h, stop).0 - stop_force(&p, s - h, stop).0) / (2.0 * h);
            let (_, an) = stop_force(&p, s, stop);
            assert!((an - num).abs() <= 1e-6 * an, "s = {s}: {an} vs {num}");
            // k_stop + 3·k3_stop·δ², written out.
            let d = if stop > 0 { s - 0.07 } else { -s - 0.05 };
            let want = 2.0e5 + 9.0e8 * d * d;
            assert!((an - want).abs() <= 1e-12 * want);
        }
        // Continuous at the contacts, with the slope k_stop there.
        for (s, stop) in [(0.07, 1), (-0.05, -1)] {
            assert_eq!(stop_force(&p, s, stop).0.abs(), 0.0);
            assert_eq!(stop_force(&p, s, stop).1, 2.0e5);
        }
    }

    // ---- the control input u_orifice (docs/model.md D18) ----------------------------------------

    #[test]
    fn u_orifice_is_a_factor_on_the_piston_orifice_area() {
        // The oracle: the formulas written out (reference_ext) with the hardware area a1·u
        // and u = 1; the code: u_orifice = u on the same parameters.
        for split in [false, true] {
            for u in [0.3, 0.5, 0.8, 1.6, 2.0] {
                let p = Params {
                    u_orifice: u,
                    ..extended(split)
                };
                let d = Derived::new(&p);
                for dir in &d.dirs {
                    assert!(dir.c_hs <= dir.c_hs_max(&p), "split {split}, u = {u}");
                }
                let hw = Params {
                    a1: p.a1 * u,
                    u_orifice: 1.0,
                    ..p
                };
                for v in ASYM_V.iter().chain(&[2.0, -2.0]) {
                    let v = *v;
                    let (f, p12, p32, _, valve) = reference_ext(&hw, v);
                    let o = damping(&p, &d, v);
                    let what = format!("split {split}, u = {u}, v = {v}");
                    assert_eq!(o.valve, valve, "{what}");
                    assert!(rel(o.f_damp, f) < 1e-9, "{what}: {} vs {f}", o.f_damp);
                    assert!(rel(o.p12, p12) < 1e-9, "{what}");
                    assert!(rel(o.p32, p32) < 1e-9, "{what}");
                }
            }
        }
        // c ∝ u⁻², λ ∝ u² (eqs. 3, 10 with the area a1·u), on the paper's defaults.
        let d1 = Derived::new(&Params::DEFAULT);
        let d = Derived::new(&Params {
            u_orifice: 0.5,
            ..Params::DEFAULT
        });
        assert!(rel(d.c_p12, 4.0 * d1.c_p12) < 1e-15);
        assert!(rel(d.lambda, 0.25 * d1.lambda) < 1e-15);
        assert!(d.plain, "u_orifice alone keeps the paper's code path");
        // With symmetric scales u_orifice = u and a1_scale_* = u give the same bits.
        let scaled = Derived::new(&Params {
            a1_scale_rebound: 0.5,
            a1_scale_compression: 0.5,
            ..Params::DEFAULT
        });
        assert_eq!(d, scaled);
        // u_orifice = 1 is the passive damper bit for bit.
        assert_eq!(
            Derived::new(&Params {
                u_orifice: 1.0,
                ..Params::DEFAULT
            }),
            d1
        );
    }

    #[test]
    fn u_orifice_derivatives_match_central_differences() {
        for setting in [RELIEF_FROM_EQ15, RELIEF_FROM_PRESSURE, RELIEF_FROM_FORCE] {
            for split in [false, true] {
                for ext in [false, true] {
                    let base = if ext {
                        extended(split)
                    } else {
                        asymmetric(setting, split)
                    };
                    let p = Params {
                        relief_setting: setting,
                        u_orifice: 0.7,
                        ..base
                    };
                    let d = Derived::new(&p);
                    let h = 1e-6;
                    let at = |u: f64| {
                        let q = Params { u_orifice: u, ..p };
                        (q, Derived::new(&q))
                    };
                    let ((pa, da), (pb, db)) = (at(0.7 - h), at(0.7 + h));
                    for v in ASYM_V {
                        let valve = valve_at(&d, v);
                        let (a, b) = (
                            damping_in(&pa, &da, v, valve),
                            damping_in(&pb, &db, v, valve),
                        );
                        let (dp12, dp32, df) = damping_du(&p, &d, v, valve);
                        let what = format!(
                            "setting {setting}, split {split}, ext {ext}, v = {v}, valve {valve}"
                        );
                        // Relative 1e-6, and the rounding of the difference quotient
                        // (p32 = c_foot·ż|ż| does not depend on u in the closed branch).
                        for (an, xa, xb) in [
                            (df, a.f_damp, b.f_damp),
                            (dp12, a.p12, b.p12),
                            (dp32, a.p32, b.p32),
                        ] {
                            let num = (xb - xa) / (2.0 * h);
                            let noise = 1e-12 * (xa.abs() + xb.abs()) / h;
                            assert!(
                                (an - num).abs() <= 1e-6 * num.abs() + noise,
                                "{what}: {an} vs {num}"
                            );
                        }
                    }
                }
            }
        }
    }
}
