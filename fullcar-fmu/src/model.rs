//! The rig's full car (`rig/quartercar/vehicle.py`, `FullCar` and `VehicleEquations`, docs/vehicle.md)
//! as a model core of the generic FMI layer, with the four damper forces as inputs.
//!
//! Coordinates: deviations from static equilibrium; x forward, y left, z up. Body heave `z` at
//! the centre of gravity, pitch `theta` (nose down > 0), roll `phi` (left side up > 0); a body
//! point (x, y) moves by `z - x theta + y phi`. Corners j = FL, FR, RL, RR at
//! (a, t_f/2), (a, -t_f/2), (-b, t_r/2), (-b, -t_r/2):
//!
//! ```text
//! s_j = z - x_j theta + y_j phi - z_u,j                 (the damper's s_rel, extension > 0)
//! F_j = -k_s,j s_j - f_j - k_arb,axle (s_j - s_opposite) (force on the body at corner j)
//! F_t,j = k_t,j (z_r,j - z_u,j), limited to >= -F_static,j with lift_off
//! m_s z'' = sum F_j,  I_y theta'' = -sum x_j F_j,  I_x phi'' = sum y_j F_j,
//! m_u,j z_u,j'' = -F_j + F_t,j
//! ```
//!
//! States (z, theta, phi, z_u FL..RR, then their rates). Model Exchange: the host integrates
//! them. Co-Simulation: `fmi2DoStep` integrates them with classical RK4 on equal internal steps
//! of at most `h_sub = 0.02/omega_max` (omega_max bounds the largest natural frequency), the
//! sub-intervals split (and graded) at the built-in road event's edges of each axle, with the
//! inputs held (zero-order hold) or following their first derivatives
//! (`fmi2SetRealInputDerivatives`, order 1) over the step. The wheel's lift-off is a kink of the
//! tyre force that is not located (no event indicator), as in the rig.

use crate::layer::model::substeps::for_each_piece;
use crate::layer::model::table::{ModelInfo, Variable};
use crate::layer::model::{Model, MAX_INPUTS};

use crate::variables::{self, Vr};

/// The number of states: 3 body + 4 wheel positions, then their rates.
pub const NQ: usize = 7;
pub const NS: usize = 2 * NQ;

/// The parameters (the rig's `FullCar` fields, its defaults; plus gravity and the built-in road).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    pub m_s: f64,
    pub i_x: f64,
    pub i_y: f64,
    pub a: f64,
    pub b: f64,
    pub track_f: f64,
    pub track_r: f64,
    pub m_uf: f64,
    pub m_ur: f64,
    pub k_sf: f64,
    pub k_sr: f64,
    pub k_tf: f64,
    pub k_tr: f64,
    pub k_arb_f: f64,
    pub k_arb_r: f64,
    pub seat_x: f64,
    pub seat_y: f64,
    pub g: f64,
    pub lift_off: bool,
    /// 0 none (the inputs alone), 1 half-round bump, 2 pothole.
    pub road: i32,
    /// 0 both tracks, 1 left, 2 right.
    pub road_side: i32,
    pub speed: f64,
    pub bump_h: f64,
    pub bump_s0: f64,
    pub pothole_depth: f64,
    pub pothole_length: f64,
    pub pothole_s0: f64,
}

/// The corner geometry and rates derived from the parameters (FL, FR, RL, RR).
#[derive(Debug, Clone, Copy)]
pub struct Corners {
    pub x: [f64; 4],
    pub y: [f64; 4],
    pub m_u: [f64; 4],
    pub k_s: [f64; 4],
    pub k_t: [f64; 4],
    pub k_arb: [f64; 4],
    pub f_static: [f64; 4],
    /// Distance behind the front axle (0 front, the wheelbase rear).
    pub delay: [f64; 4],
    /// On the left track.
    pub left: [bool; 4],
}

/// The other corner of the same axle.
pub const OPPOSITE: [usize; 4] = [1, 0, 3, 2];

/// The real parameters in the order of their value references (MS..), for state bytes.
const N_REAL_PARAMS: usize = 24;

impl Params {
    /// The rig's `FullCar()` defaults (a mid-size saloon, docs/vehicle.md); no built-in road;
    /// the built-in events as the rig's (`HalfRoundBump()`, `Pothole()`); 10 m/s.
    pub const DEFAULT: Params = Params {
        m_s: 1400.0,
        i_x: 500.0,
        i_y: 2520.0,
        a: 1.20,
        b: 1.50,
        track_f: 1.55,
        track_r: 1.55,
        m_uf: 45.0,
        m_ur: 40.0,
        k_sf: 25000.0,
        k_sr: 27000.0,
        k_tf: 200000.0,
        k_tr: 200000.0,
        k_arb_f: 0.0,
        k_arb_r: 0.0,
        seat_x: 0.10,
        seat_y: 0.37,
        g: 9.81,
        lift_off: true,
        road: 0,
        road_side: 0,
        speed: 10.0,
        bump_h: 0.1524,
        bump_s0: 0.2524,
        pothole_depth: 0.05,
        pothole_length: 0.6,
        pothole_s0: 5.0,
    };

    fn reals(&self) -> [f64; N_REAL_PARAMS] {
        [
            self.m_s,
            self.i_x,
            self.i_y,
            self.a,
            self.b,
            self.track_f,
            self.track_r,
            self.m_uf,
            self.m_ur,
            self.k_sf,
            self.k_sr,
            self.k_tf,
            self.k_tr,
            self.k_arb_f,
            self.k_arb_r,
            self.seat_x,
            self.seat_y,
            self.g,
            self.speed,
            self.bump_h,
            self.bump_s0,
            self.pothole_depth,
            self.pothole_length,
            self.pothole_s0,
        ]
    }

    pub fn corners(&self) -> Corners {
        let l = self.a + self.b;
        let (tf, tr) = (0.5 * self.track_f, 0.5 * self.track_r);
        let mcf = self.m_s * self.b / l / 2.0;
        let mcr = self.m_s * self.a / l / 2.0;
        Corners {
            x: [self.a, self.a, -self.b, -self.b],
            y: [tf, -tf, tr, -tr],
            m_u: [self.m_uf, self.m_uf, self.m_ur, self.m_ur],
            k_s: [self.k_sf, self.k_sf, self.k_sr, self.k_sr],
            k_t: [self.k_tf, self.k_tf, self.k_tr, self.k_tr],
            k_arb: [self.k_arb_f, self.k_arb_f, self.k_arb_r, self.k_arb_r],
            f_static: [
                (mcf + self.m_uf) * self.g,
                (mcf + self.m_uf) * self.g,
                (mcr + self.m_ur) * self.g,
                (mcr + self.m_ur) * self.g,
            ],
            delay: [0.0, 0.0, l, l],
            left: [true, false, true, false],
        }
    }

    /// The largest internal RK4 step: 0.02/omega_max, omega_max^2 the largest row sum of
    /// |M^-1 K| (Gershgorin bound of the undamped system with the tyres in contact).
    pub fn h_sub(&self) -> f64 {
        let c = self.corners();
        let mut k = [[0.0f64; NQ]; NQ];
        let w = |j: usize| {
            let mut v = [0.0; NQ];
            v[0] = 1.0;
            v[1] = -c.x[j];
            v[2] = c.y[j];
            v[3 + j] = -1.0;
            v
        };
        let mut add = |v: &[f64; NQ], s: f64| {
            for (r, row) in k.iter_mut().enumerate() {
                for (q, e) in row.iter_mut().enumerate() {
                    *e += s * v[r] * v[q];
                }
            }
        };
        for j in 0..4 {
            add(&w(j), c.k_s[j]);
        }
        for (l, r) in [(0, 1), (2, 3)] {
            let (wl, wr) = (w(l), w(r));
            let mut d = [0.0; NQ];
            for i in 0..NQ {
                d[i] = wl[i] - wr[i];
            }
            add(&d, c.k_arb[l]);
        }
        let mass = [
            self.m_s, self.i_y, self.i_x, c.m_u[0], c.m_u[1], c.m_u[2], c.m_u[3],
        ];
        let mut w2: f64 = 0.0;
        for (i, row) in k.iter().enumerate() {
            let tyre = if i >= 3 { c.k_t[i - 3] } else { 0.0 };
            let sum: f64 = row.iter().map(|x| x.abs()).sum::<f64>() + tyre;
            w2 = w2.max(sum / mass[i]);
        }
        0.02 / w2.sqrt()
    }

    /// The built-in road height of a track at distance `s` past the front axle's start.
    fn event_at(&self, s: f64) -> f64 {
        match self.road {
            1 => {
                let u = s - self.bump_s0;
                if -self.bump_h < u && u < self.bump_h {
                    ((self.bump_h - u) * (self.bump_h + u)).sqrt()
                } else {
                    0.0
                }
            }
            2 => {
                let u = (s - self.pothole_s0) / self.pothole_length;
                if u > 0.0 && u < 1.0 {
                    -0.5 * self.pothole_depth * (1.0 - (2.0 * std::f64::consts::PI * u).cos())
                } else {
                    0.0
                }
            }
            _ => 0.0,
        }
    }

    /// Is the built-in event on the track of corner j?
    fn on_track(&self, left: bool) -> bool {
        match self.road_side {
            1 => left,
            2 => !left,
            _ => true,
        }
    }

    /// The built-in road at the four tyres at time t.
    pub fn road_at(&self, c: &Corners, t: f64) -> [f64; 4] {
        let mut z = [0.0; 4];
        if self.road == 0 {
            return z;
        }
        for (j, zj) in z.iter_mut().enumerate() {
            if self.on_track(c.left[j]) {
                *zj = self.event_at(self.speed * t - c.delay[j]);
            }
        }
        z
    }

    /// The times of the built-in event's edges at the front and the rear axle (NaN: none).
    fn kinks(&self) -> [f64; 4] {
        let (e0, e1) = match self.road {
            1 => (self.bump_s0 - self.bump_h, self.bump_s0 + self.bump_h),
            2 => (self.pothole_s0, self.pothole_s0 + self.pothole_length),
            _ => return [f64::NAN; 4],
        };
        let l = self.a + self.b;
        [
            e0 / self.speed,
            e1 / self.speed,
            (e0 + l) / self.speed,
            (e1 + l) / self.speed,
        ]
    }
}

/// Everything the equations give at one point.
#[derive(Debug, Clone, Copy)]
pub struct Eval {
    pub s: [f64; 4],
    pub v: [f64; 4],
    /// Dynamic tyre loads (after the lift-off limit).
    pub ft: [f64; 4],
    pub zr: [f64; 4],
    pub dy: [f64; NS],
    pub a_seat: f64,
}

/// The equations at states `y`, damper forces `f`, road heights `zr`. `tyre`: `None` the
/// tyre law (with lift-off if set); `Some(g)` the linear tyre `g_j k_t,j (z_r,j - z_u,j)` (the
/// linearisation for the partial derivatives: g_j = 0 for a wheel off the ground).
pub fn equations(
    p: &Params,
    c: &Corners,
    y: &[f64; NS],
    f: &[f64; 4],
    zr: &[f64; 4],
    tyre: Option<[f64; 4]>,
) -> Eval {
    let mut s = [0.0; 4];
    let mut v = [0.0; 4];
    let mut ft = [0.0; 4];
    for j in 0..4 {
        s[j] = y[0] - c.x[j] * y[1] + c.y[j] * y[2] - y[3 + j];
        v[j] = y[NQ] - c.x[j] * y[NQ + 1] + c.y[j] * y[NQ + 2] - y[NQ + 3 + j];
        let lin = c.k_t[j] * (zr[j] - y[3 + j]);
        ft[j] = match tyre {
            Some(g) => g[j] * lin,
            None if p.lift_off && lin < -c.f_static[j] => -c.f_static[j],
            None => lin,
        };
    }
    let mut dy = [0.0; NS];
    dy[..NQ].copy_from_slice(&y[NQ..]);
    let (mut fz, mut mth, mut mph) = (0.0, 0.0, 0.0);
    for j in 0..4 {
        let o = OPPOSITE[j];
        let force = -c.k_s[j] * s[j] - f[j] - c.k_arb[j] * (s[j] - s[o]);
        fz += force;
        mth -= c.x[j] * force;
        mph += c.y[j] * force;
        dy[NQ + 3 + j] = (-force + ft[j]) / c.m_u[j];
    }
    dy[NQ] = fz / p.m_s;
    dy[NQ + 1] = mth / p.i_y;
    dy[NQ + 2] = mph / p.i_x;
    let a_seat = dy[NQ] - p.seat_x * dy[NQ + 1] + p.seat_y * dy[NQ + 2];
    Eval {
        s,
        v,
        ft,
        zr: *zr,
        dy,
        a_seat,
    }
}

/// The full car's data: parameters, inputs (with their first derivatives for interpolation
/// over the next step), the 14 continuous states and the time. Plain data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullCar {
    pub params: Params,
    pub y: [f64; NS],
    /// Damper forces f_FL..RR.
    pub f: [f64; 4],
    /// Road inputs x_road_FL..RR.
    pub xr: [f64; 4],
    /// Their first derivatives over the next step (fmi2SetRealInputDerivatives, order 1).
    pub df: [f64; 4],
    pub dxr: [f64; 4],
    pub t: f64,
}

impl Default for FullCar {
    fn default() -> Self {
        FullCar {
            params: Params::DEFAULT,
            y: [0.0; NS],
            f: [0.0; 4],
            xr: [0.0; 4],
            df: [0.0; 4],
            dxr: [0.0; 4],
            t: 0.0,
        }
    }
}

/// The largest number of internal steps one fmi2DoStep may take; longer steps are refused.
const MAX_SUBSTEPS: f64 = 1e9;

fn is(v: &Variable, vr: Vr) -> bool {
    v.vr == vr as u32
}

fn real_param_mut(p: &mut Params, vr: u32) -> Option<&mut f64> {
    use Vr::*;
    Some(match vr {
        x if x == MS as u32 => &mut p.m_s,
        x if x == IX as u32 => &mut p.i_x,
        x if x == IY as u32 => &mut p.i_y,
        x if x == A as u32 => &mut p.a,
        x if x == B as u32 => &mut p.b,
        x if x == TrackF as u32 => &mut p.track_f,
        x if x == TrackR as u32 => &mut p.track_r,
        x if x == MUf as u32 => &mut p.m_uf,
        x if x == MUr as u32 => &mut p.m_ur,
        x if x == KSf as u32 => &mut p.k_sf,
        x if x == KSr as u32 => &mut p.k_sr,
        x if x == KTf as u32 => &mut p.k_tf,
        x if x == KTr as u32 => &mut p.k_tr,
        x if x == KArbF as u32 => &mut p.k_arb_f,
        x if x == KArbR as u32 => &mut p.k_arb_r,
        x if x == SeatX as u32 => &mut p.seat_x,
        x if x == SeatY as u32 => &mut p.seat_y,
        x if x == G as u32 => &mut p.g,
        x if x == Speed as u32 => &mut p.speed,
        x if x == BumpH as u32 => &mut p.bump_h,
        x if x == BumpS0 as u32 => &mut p.bump_s0,
        x if x == PotholeDepth as u32 => &mut p.pothole_depth,
        x if x == PotholeLength as u32 => &mut p.pothole_length,
        x if x == PotholeS0 as u32 => &mut p.pothole_s0,
        _ => return None,
    })
}

/// The corner index of a per-corner value reference in the group starting at `first`.
fn corner(vr: u32, first: u32) -> Option<usize> {
    (vr >= first && vr < first + 4).then(|| (vr - first) as usize)
}

/// The value of an output, state or state derivative from an evaluation.
fn pick(p: &Params, c: &Corners, y: &[f64; NS], e: &Eval, vr: u32) -> f64 {
    use variables::*;
    if let Some(j) = corner(vr, S_REL0) {
        e.s[j]
    } else if let Some(j) = corner(vr, V_REL0) {
        e.v[j]
    } else if let Some(j) = corner(vr, F_TYRE_DYN0) {
        e.ft[j]
    } else if let Some(j) = corner(vr, F_TYRE0) {
        c.f_static[j] + e.ft[j]
    } else if let Some(j) = corner(vr, ZR0) {
        e.zr[j]
    } else if vr == Vr::AZSeat as u32 {
        e.a_seat
    } else if (STATE0..STATE0 + NS as u32).contains(&vr) {
        y[(vr - STATE0) as usize]
    } else if (DER0..DER0 + NS as u32).contains(&vr) {
        e.dy[(vr - DER0) as usize]
    } else {
        let _ = p;
        f64::NAN
    }
}

impl FullCar {
    fn zr(&self, c: &Corners) -> [f64; 4] {
        let b = self.params.road_at(c, self.t);
        [
            b[0] + self.xr[0],
            b[1] + self.xr[1],
            b[2] + self.xr[2],
            b[3] + self.xr[3],
        ]
    }

    fn eval(&self) -> (Corners, Eval) {
        let c = self.params.corners();
        let zr = self.zr(&c);
        let e = equations(&self.params, &c, &self.y, &self.f, &zr, None);
        (c, e)
    }

    fn value(&self, vr: u32) -> f64 {
        let (c, e) = self.eval();
        pick(&self.params, &c, &self.y, &e, vr)
    }

    fn check_plain(&self) -> Result<(), String> {
        let all = self
            .y
            .iter()
            .chain(&self.f)
            .chain(&self.xr)
            .chain(&self.df)
            .chain(&self.dxr)
            .chain(std::iter::once(&self.t));
        if all.clone().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(format!(
                "the state holds non-finite model data (states, f_*, x_road_*, their derivatives, t) = {:?}",
                all.collect::<Vec<_>>()
            ))
        }
    }

    /// RK4 over [a, b] in `n` equal steps, the inputs following their derivatives from `t0`.
    fn rk4(&self, c: &Corners, y: &mut [f64; NS], a: f64, b: f64, n: u64, t0: f64) {
        let p = &self.params;
        let h = (b - a) / n as f64;
        let inputs = |t: f64| {
            let tau = t - t0;
            let road = p.road_at(c, t);
            let mut f = [0.0; 4];
            let mut zr = [0.0; 4];
            for j in 0..4 {
                f[j] = self.f[j] + self.df[j] * tau;
                zr[j] = road[j] + self.xr[j] + self.dxr[j] * tau;
            }
            (f, zr)
        };
        let rhs = |y: &[f64; NS], f: &[f64; 4], zr: &[f64; 4]| equations(p, c, y, f, zr, None).dy;
        let axpy = |y: &[f64; NS], k: &[f64; NS], s: f64| {
            let mut o = *y;
            for (oi, ki) in o.iter_mut().zip(k) {
                *oi += s * ki;
            }
            o
        };
        for i in 0..n {
            let t = a + h * i as f64;
            let (f1, r1) = inputs(t);
            let (f2, r2) = inputs(t + 0.5 * h);
            let (f4, r4) = inputs(t + h);
            let k1 = rhs(y, &f1, &r1);
            let k2 = rhs(&axpy(y, &k1, 0.5 * h), &f2, &r2);
            let k3 = rhs(&axpy(y, &k2, 0.5 * h), &f2, &r2);
            let k4 = rhs(&axpy(y, &k3, h), &f4, &r4);
            for j in 0..NS {
                y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
    }

    /// The partial derivatives of every output and state derivative with respect to one known
    /// (an input or a state): the linearisation at the current point (a lifted-off wheel's
    /// tyre contributes nothing).
    fn column(&self, known: u32) -> Option<(Corners, Eval, Eval)> {
        use variables::*;
        let p = &self.params;
        let c = p.corners();
        let zr_now = self.zr(&c);
        let mut g = [1.0; 4];
        for j in 0..4 {
            let lin = c.k_t[j] * (zr_now[j] - self.y[3 + j]);
            if p.lift_off && lin < -c.f_static[j] {
                g[j] = 0.0;
            }
        }
        let (mut y, mut f, mut zr) = ([0.0; NS], [0.0; 4], [0.0; 4]);
        if let Some(j) = corner(known, F0) {
            f[j] = 1.0;
        } else if let Some(j) = corner(known, X_ROAD0) {
            zr[j] = 1.0;
        } else if (STATE0..STATE0 + NS as u32).contains(&known) {
            y[(known - STATE0) as usize] = 1.0;
        } else {
            return None;
        }
        let one = equations(p, &c, &y, &f, &zr, Some(g));
        let zero = equations(p, &c, &[0.0; NS], &[0.0; 4], &[0.0; 4], Some(g));
        Some((c, one, zero))
    }
}

const STATE_REALS: usize = N_REAL_PARAMS + NS + 16 + 1;

impl Model for FullCar {
    const INFO: &'static ModelInfo = &variables::INFO;
    /// The damper forces (the input fast path takes at most MAX_INPUTS; the road inputs go
    /// through the layer's general path).
    const INPUTS: &'static [u32] = &[
        Vr::FFl as u32,
        Vr::FFr as u32,
        Vr::FRl as u32,
        Vr::FRr as u32,
    ];
    const STATE_BYTES: usize = STATE_REALS * 8 + 3 * 4;

    fn start() -> Self {
        FullCar::default()
    }

    fn get_real(&mut self, v: &Variable) -> Result<f64, String> {
        use variables::*;
        let mut p = self.params;
        let x = if let Some(j) = corner(v.vr, F0) {
            self.f[j]
        } else if let Some(j) = corner(v.vr, X_ROAD0) {
            self.xr[j]
        } else if let Some(j) = corner(v.vr, F_STATIC0) {
            p.corners().f_static[j]
        } else if is(v, Vr::HSub) {
            p.h_sub()
        } else if let Some(x) = real_param_mut(&mut p, v.vr) {
            *x
        } else {
            self.value(v.vr)
        };
        if x.is_finite() {
            Ok(x)
        } else {
            Err(format!(
                "{} = {x} is not finite for the current parameters, inputs and states; use values of physical magnitude",
                v.name
            ))
        }
    }

    fn get_integer(&mut self, v: &Variable) -> Result<i32, String> {
        Ok(if is(v, Vr::RoadSide) {
            self.params.road_side
        } else {
            self.params.road
        })
    }

    fn get_boolean(&mut self, _v: &Variable) -> Result<bool, String> {
        Ok(self.params.lift_off)
    }

    fn set_real(&mut self, v: &Variable, x: f64) {
        use variables::*;
        if let Some(j) = corner(v.vr, F0) {
            self.f[j] = x;
        } else if let Some(j) = corner(v.vr, X_ROAD0) {
            self.xr[j] = x;
        } else if let Some(slot) = real_param_mut(&mut self.params, v.vr) {
            *slot = x;
        }
    }

    fn set_integer(&mut self, v: &Variable, x: i32) {
        if is(v, Vr::RoadSide) {
            self.params.road_side = x;
        } else {
            self.params.road = x;
        }
    }

    fn set_boolean(&mut self, _v: &Variable, x: bool) {
        self.params.lift_off = x;
    }

    fn check_parameters(&mut self) -> Result<(), String> {
        let p = &self.params;
        if !(p.seat_x >= -p.b && p.seat_x <= p.a) {
            return Err(format!(
                "parameter seat_x = {} m is outside its allowed range [-b, a] = [{}, {}] m (the driver's seat over the body)",
                p.seat_x, -p.b, p.a
            ));
        }
        let half = 0.5 * p.track_f;
        if p.seat_y.abs() > half {
            return Err(format!(
                "parameter seat_y = {} m is outside its allowed range [-track_f/2, track_f/2] = [{}, {half}] m (the driver's seat over the body)",
                p.seat_y, -half
            ));
        }
        let h = p.h_sub();
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "the parameters (m_s = {} kg, I_x = {}, I_y = {} kg.m2, m_uf = {}, m_ur = {} kg, k_sf = {}, k_sr = {}, k_tf = {}, k_tr = {}, k_arb_f = {}, k_arb_r = {} N/m, a = {}, b = {}, track_f = {}, track_r = {} m) give the internal step h_sub = {h} s, which must be finite and > 0 (the natural frequencies under- or overflow); choose parameters of physical magnitude",
                p.m_s, p.i_x, p.i_y, p.m_uf, p.m_ur, p.k_sf, p.k_sr, p.k_tf, p.k_tr, p.k_arb_f, p.k_arb_r, p.a, p.b, p.track_f, p.track_r
            ));
        }
        let c = p.corners();
        if !c.f_static.iter().all(|x| x.is_finite()) {
            return Err(format!(
                "the static tyre loads {:?} N overflow (m_s = {} kg, g = {} m/s2)",
                c.f_static, p.m_s, p.g
            ));
        }
        Ok(())
    }

    fn check_inputs(&mut self) -> Result<(), String> {
        Ok(())
    }

    #[inline]
    fn inputs(&self) -> [f64; MAX_INPUTS] {
        let mut x = [0.0; MAX_INPUTS];
        x[..4].copy_from_slice(&self.f);
        x
    }

    #[inline]
    fn try_set_inputs(&mut self, x: &[f64; MAX_INPUTS]) -> bool {
        if !x[..4].iter().all(|v| v.is_finite()) {
            return false;
        }
        self.f.copy_from_slice(&x[..4]);
        true
    }

    fn set_time(&mut self, t: f64) {
        self.t = t;
    }

    fn set_input_derivative(&mut self, v: &Variable, _order: i32, x: f64) -> Result<(), String> {
        use variables::*;
        if let Some(j) = corner(v.vr, F0) {
            self.df[j] = x;
        } else if let Some(j) = corner(v.vr, X_ROAD0) {
            self.dxr[j] = x;
        }
        Ok(())
    }

    fn step(&mut self, h: f64) -> Result<(), String> {
        let (t0, t1) = (self.t, self.t + h);
        let p = self.params;
        let hs = p.h_sub();
        if h / hs > MAX_SUBSTEPS {
            return Err(format!(
                "a step of {h} s needs more than {MAX_SUBSTEPS:e} internal steps of h_sub = {hs} s; use shorter communication steps"
            ));
        }
        let c = p.corners();
        let kinks = p.kinks();
        // Pieces split at the road's kinks, graded towards them (the layer's substeps; a kink a few
        // ulps off a communication point grades that end: the host's time may be a sum of steps).
        let mut y = self.y;
        for_each_piece(t0, t1, hs, &kinks, |a, b, steps| {
            self.rk4(&c, &mut y, a, b, steps, t0)
        })?;
        let mut f = self.f;
        let mut xr = self.xr;
        for j in 0..4 {
            f[j] += self.df[j] * h;
            xr[j] += self.dxr[j] * h;
        }
        if !(y.iter().chain(&f).chain(&xr).all(|x| x.is_finite())) {
            return Err(format!(
                "the states overflow over the step of {h} s from t = {t0} s (states {y:?}, f = {f:?} N, x_road = {xr:?} m); use inputs of physical magnitude"
            ));
        }
        self.y = y;
        self.f = f;
        self.xr = xr;
        self.t = t1;
        Ok(())
    }

    fn output_derivative(&mut self, v: &Variable, _order: i32) -> Result<f64, String> {
        Err(format!(
            "output derivatives are not provided (maxOutputDerivativeOrder = 0), asked for {}",
            v.name
        ))
    }

    fn partial(&mut self, unknown: &Variable, known: &Variable) -> Result<f64, String> {
        let Some((c, one, zero)) = self.column(known.vr) else {
            return Ok(0.0);
        };
        let unit = {
            let mut y = [0.0; NS];
            if (variables::STATE0..variables::STATE0 + NS as u32).contains(&known.vr) {
                y[(known.vr - variables::STATE0) as usize] = 1.0;
            }
            y
        };
        let a = pick(&self.params, &c, &unit, &one, unknown.vr);
        let b = pick(&self.params, &c, &[0.0; NS], &zero, unknown.vr);
        Ok(a - b)
    }

    fn get_states(&self, x: &mut [f64]) {
        for (o, v) in x.iter_mut().zip(self.y) {
            *o = v;
        }
    }

    fn set_states(&mut self, x: &[f64]) -> Result<(), String> {
        for (i, v) in x.iter().enumerate().take(NS) {
            if !v.is_finite() {
                return Err(format!(
                    "continuous state {} = {v} must be finite",
                    variables::VARIABLES
                        .iter()
                        .find(|w| w.vr == variables::STATE0 + i as u32)
                        .map_or("?", |w| w.name)
                ));
            }
        }
        for (s, v) in self.y.iter_mut().zip(x) {
            *s = *v;
        }
        Ok(())
    }

    fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), String> {
        let (_, e) = self.eval();
        if !e.dy.iter().all(|x| x.is_finite()) {
            return Err(format!(
                "the state derivatives {:?} overflow for the states {:?}; use values of physical magnitude",
                e.dy, self.y
            ));
        }
        for (o, v) in dx.iter_mut().zip(e.dy) {
            *o = v;
        }
        Ok(())
    }

    fn get_event_indicators(&mut self, _z: &mut [f64]) -> Result<(), String> {
        Ok(())
    }

    fn encode(&self, out: &mut Vec<u8>) {
        let p = &self.params;
        for x in p
            .reals()
            .iter()
            .chain(&self.y)
            .chain(&self.f)
            .chain(&self.xr)
            .chain(&self.df)
            .chain(&self.dxr)
            .chain(std::iter::once(&self.t))
        {
            out.extend_from_slice(&x.to_le_bytes());
        }
        for i in [i32::from(p.lift_off), p.road, p.road_side] {
            out.extend_from_slice(&i.to_le_bytes());
        }
    }

    fn decode(b: &[u8]) -> Result<Self, String> {
        if b.len() != Self::STATE_BYTES {
            return Err(format!(
                "the full car's part of the state has {} bytes, not {}",
                b.len(),
                Self::STATE_BYTES
            ));
        }
        let f = |i: usize| {
            let mut a = [0u8; 8];
            a.copy_from_slice(&b[8 * i..8 * i + 8]);
            f64::from_le_bytes(a)
        };
        let int = |i: usize| {
            let mut a = [0u8; 4];
            let o = STATE_REALS * 8 + 4 * i;
            a.copy_from_slice(&b[o..o + 4]);
            i32::from_le_bytes(a)
        };
        let lift = int(0);
        if lift != 0 && lift != 1 {
            return Err(format!(
                "the full car's state holds lift_off = {lift}, not 0 or 1"
            ));
        }
        let params = Params {
            m_s: f(0),
            i_x: f(1),
            i_y: f(2),
            a: f(3),
            b: f(4),
            track_f: f(5),
            track_r: f(6),
            m_uf: f(7),
            m_ur: f(8),
            k_sf: f(9),
            k_sr: f(10),
            k_tf: f(11),
            k_tr: f(12),
            k_arb_f: f(13),
            k_arb_r: f(14),
            seat_x: f(15),
            seat_y: f(16),
            g: f(17),
            speed: f(18),
            bump_h: f(19),
            bump_s0: f(20),
            pothole_depth: f(21),
            pothole_length: f(22),
            pothole_s0: f(23),
            lift_off: lift == 1,
            road: int(1),
            road_side: int(2),
        };
        let o = N_REAL_PARAMS;
        let arr4 = |k: usize| [f(k), f(k + 1), f(k + 2), f(k + 3)];
        let mut y = [0.0; NS];
        for (i, s) in y.iter_mut().enumerate() {
            *s = f(o + i);
        }
        let q = FullCar {
            params,
            y,
            f: arr4(o + NS),
            xr: arr4(o + NS + 4),
            df: arr4(o + NS + 8),
            dxr: arr4(o + NS + 12),
            t: f(o + NS + 16),
        };
        q.check_plain()?;
        Ok(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layer::model::table::Causality;

    fn lookup(vr: u32) -> &'static Variable {
        variables::INFO.lookup(vr).unwrap()
    }

    fn knowns() -> Vec<u32> {
        let mut k: Vec<u32> = (0..4).map(|j| variables::F0 + j).collect();
        k.extend((0..4).map(|j| variables::X_ROAD0 + j));
        k.extend((0..NS as u32).map(|i| variables::STATE0 + i));
        k
    }

    fn perturbed(q: &FullCar, known: u32, e: f64) -> FullCar {
        let mut c = *q;
        if let Some(j) = corner(known, variables::F0) {
            c.f[j] += e;
        } else if let Some(j) = corner(known, variables::X_ROAD0) {
            c.xr[j] += e;
        } else {
            c.y[(known - variables::STATE0) as usize] += e;
        }
        c
    }

    fn sample(lift: bool) -> FullCar {
        let mut y = [0.0; NS];
        for (i, s) in y.iter_mut().enumerate() {
            *s = 0.003 * ((i as f64) * 1.7).sin();
        }
        // the FL wheel far above the road: off the ground with lift-off
        if lift {
            y[3] = 0.2;
        }
        FullCar {
            y,
            f: [120.0, -80.0, 40.0, 10.0],
            xr: [0.002, -0.001, 0.0005, 0.003],
            params: Params {
                k_arb_f: 8000.0,
                k_arb_r: 3000.0,
                ..Params::DEFAULT
            },
            ..FullCar::default()
        }
    }

    #[test]
    fn partials_match_finite_differences() {
        for lift in [false, true] {
            let mut q = sample(lift);
            for v in variables::VARIABLES {
                if v.causality != Causality::Output {
                    continue;
                }
                for k in knowns() {
                    let kv = lookup(k);
                    let base = q.get_real(v).unwrap();
                    let e = 1e-7;
                    let fd = (perturbed(&q, k, e).get_real(v).unwrap() - base) / e;
                    let an = q.partial(v, kv).unwrap();
                    assert!(
                        (fd - an).abs() <= 1e-5 * an.abs().max(1.0),
                        "d{}/d{} (lift {lift}): {fd} vs {an}",
                        v.name,
                        kv.name
                    );
                }
            }
        }
    }

    #[test]
    fn dependencies_cover_every_nonzero_partial() {
        // ModelStructure: an output's nonzero partial with respect to an input or a state is
        // declared in its depends_on (the XML's dependencies).
        let mut q = sample(false);
        for v in variables::VARIABLES {
            if v.causality != Causality::Output || v.depends_on.is_empty() {
                continue;
            }
            for k in knowns() {
                let an = q.partial(v, lookup(k)).unwrap();
                if an != 0.0 {
                    assert!(
                        v.depends_on.contains(&k),
                        "{} depends on {} ({an}) but does not declare it",
                        v.name,
                        lookup(k).name
                    );
                }
            }
        }
    }

    #[test]
    fn state_bytes_round_trip() {
        let q = FullCar {
            t: 0.5,
            params: Params {
                road: 2,
                road_side: 1,
                lift_off: false,
                ..Params::DEFAULT
            },
            ..sample(true)
        };
        let mut b = Vec::new();
        q.encode(&mut b);
        assert_eq!(b.len(), FullCar::STATE_BYTES);
        assert_eq!(FullCar::decode(&b).unwrap(), q);
        assert!(FullCar::decode(&b[1..]).is_err());
    }

    #[test]
    fn free_oscillation_keeps_the_energy() {
        // Undamped (f = 0), no road, tyres in contact (small motion), anti-roll bars on: the
        // energy is conserved by the exact solution; RK4 at h_sub loses ~1e-7 of it over 1 s.
        let mut q = FullCar {
            params: Params {
                k_arb_f: 8000.0,
                k_arb_r: 3000.0,
                ..Params::DEFAULT
            },
            ..FullCar::default()
        };
        q.y[0] = 0.01;
        q.y[1] = 0.004;
        q.y[2] = -0.006;
        q.y[5] = 0.002;
        let p = q.params;
        let c = p.corners();
        let energy = |y: &[f64; NS]| {
            let e = equations(&p, &c, y, &[0.0; 4], &[0.0; 4], None);
            let mut en = 0.5 * p.m_s * y[NQ].powi(2)
                + 0.5 * p.i_y * y[NQ + 1].powi(2)
                + 0.5 * p.i_x * y[NQ + 2].powi(2);
            for j in 0..4 {
                en += 0.5 * c.m_u[j] * y[NQ + 3 + j].powi(2)
                    + 0.5 * c.k_s[j] * e.s[j].powi(2)
                    + 0.5 * c.k_t[j] * y[3 + j].powi(2);
            }
            en += 0.5 * c.k_arb[0] * (e.s[0] - e.s[1]).powi(2)
                + 0.5 * c.k_arb[2] * (e.s[2] - e.s[3]).powi(2);
            en
        };
        let e0 = energy(&q.y);
        for _ in 0..100 {
            q.step(0.01).unwrap();
        }
        let e1 = energy(&q.y);
        assert!((e1 - e0).abs() < 1e-6 * e0, "{e0} -> {e1}");
        assert!((q.t - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_kink_a_few_ulps_off_a_communication_point_is_still_graded() {
        // The bump's front edge at t = (s0 - h)/V; a host's time that sums steps misses it by
        // ulps. The step from either time gives the same motion.
        let p = Params {
            road: 1,
            ..Params::DEFAULT
        };
        let k = p.kinks()[0];
        let run = |t0: f64| {
            let mut q = FullCar {
                params: p,
                t: t0,
                ..FullCar::default()
            };
            for _ in 0..20 {
                q.step(1e-3).unwrap();
            }
            q.y
        };
        let (a, b) = (run(k), run(k + 4.0 * f64::EPSILON * k));
        let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-9 * scale, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn the_rear_axle_meets_the_event_a_wheelbase_later_on_its_side_only() {
        let p = Params {
            road: 1,
            road_side: 2,
            ..Params::DEFAULT
        };
        let c = p.corners();
        let l = p.a + p.b;
        let t_front = p.bump_s0 / p.speed;
        let z = p.road_at(&c, t_front);
        assert_eq!(z, [0.0, p.bump_h, 0.0, 0.0]);
        let z = p.road_at(&c, t_front + l / p.speed);
        assert_eq!(z[..3], [0.0, 0.0, 0.0]);
        assert!((z[3] - p.bump_h).abs() < 1e-6, "{z:?}");
    }
}
