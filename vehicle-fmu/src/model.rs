//! The quarter car (paper eq. 16) as a model core of the generic FMI layer: the body (sprung
//! mass m_s) on the suspension spring k_s, the wheel (unsprung mass m_u) on the tyre k_t, the
//! damper force f an input:
//!
//! ```text
//! m_s x_s'' = -k_s z - f,        z = x_s - x_u
//! m_u x_u'' =  k_s z + f - k_t (x_u - x_road)
//! ```
//!
//! States (x_s, v_s, x_u, v_u), measured from static equilibrium. Model Exchange: the host
//! integrates them. Co-Simulation: `fmi2DoStep` integrates them with classical RK4 on equal
//! internal steps of at most `h_sub = 0.02/omega_max` (omega_max bounds the largest natural
//! frequency), the sub-intervals split at the bump's edges (where the road's slope is infinite),
//! with the inputs held (zero-order hold) or following their first derivatives
//! (`fmi2SetRealInputDerivatives`, order 1) over the step.

use fmi_layer::model::substeps::for_each_piece;
use fmi_layer::model::table::{ModelInfo, Variable};
use fmi_layer::model::{Model, MAX_INPUTS};

use crate::variables::{self, Vr};

/// The parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    pub m_s: f64,
    pub m_u: f64,
    pub k_s: f64,
    pub k_t: f64,
    pub g: f64,
    /// 0 none, 1 half-round bump, 2 sine.
    pub road: i32,
    pub bump_h: f64,
    pub bump_u0: f64,
    pub speed: f64,
    pub sine_x: f64,
    pub sine_f: f64,
}

impl Params {
    /// The paper's quarter car (m_s 240 kg, m_u 36 kg, k_s 16 kN/m, k_t 160 kN/m) and bump
    /// (eqs. 18-19: radius 0.1524 m, from u = -0.2524 m at 5 m/s); the sine of X_i = 1.86 mm at 1 Hz.
    pub const DEFAULT: Params = Params {
        m_s: 240.0,
        m_u: 36.0,
        k_s: 16000.0,
        k_t: 160000.0,
        g: 9.81,
        road: 0,
        bump_h: 0.1524,
        bump_u0: -0.2524,
        speed: 5.0,
        sine_x: 1.86e-3,
        sine_f: 1.0,
    };

    /// The largest internal RK4 step: 0.02/omega_max, omega_max^2 = max(2 k_s/m_s,
    /// (2 k_s + k_t)/m_u) (Gershgorin bound of M^-1 K). RK4's error per unit time is then
    /// ~(omega h)^4/120 ≈ 1e-9 per unit of omega*t.
    pub fn h_sub(&self) -> f64 {
        let w2 = (2.0 * self.k_s / self.m_s).max((2.0 * self.k_s + self.k_t) / self.m_u);
        0.02 / w2.sqrt()
    }

    pub fn f_static(&self) -> f64 {
        (self.m_s + self.m_u) * self.g
    }

    /// The built-in road profile at time t.
    pub fn road_at(&self, t: f64) -> f64 {
        match self.road {
            1 => {
                let u = self.bump_u0 + self.speed * t;
                if u.abs() < self.bump_h {
                    ((self.bump_h - u) * (self.bump_h + u)).sqrt()
                } else {
                    0.0
                }
            }
            2 => self.sine_x * (2.0 * std::f64::consts::PI * self.sine_f * t).sin(),
            _ => 0.0,
        }
    }

    /// The times where the built-in road has a kink (the bump's edges).
    fn kinks(&self) -> [f64; 2] {
        if self.road == 1 {
            [
                (-self.bump_h - self.bump_u0) / self.speed,
                (self.bump_h - self.bump_u0) / self.speed,
            ]
        } else {
            [f64::NAN; 2]
        }
    }

    /// dy/dt of y = (x_s, v_s, x_u, v_u) for the damper force f and the road x_road.
    #[inline]
    fn rhs(&self, y: &[f64; 4], f: f64, x_road: f64) -> [f64; 4] {
        let z = y[0] - y[2];
        [
            y[1],
            (-self.k_s * z - f) / self.m_s,
            y[3],
            (self.k_s * z + f - self.k_t * (y[2] - x_road)) / self.m_u,
        ]
    }
}

/// The quarter car's data: parameters, inputs (with their first derivatives for interpolation
/// over the next step), the four continuous states and the time. Plain data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuarterCar {
    pub params: Params,
    /// (x_s, v_s, x_u, v_u)
    pub y: [f64; 4],
    pub f: f64,
    pub x_i: f64,
    /// d f/dt and d x_i/dt over the next step (fmi2SetRealInputDerivatives, order 1).
    pub df: f64,
    pub dxi: f64,
    pub t: f64,
}

impl Default for QuarterCar {
    fn default() -> Self {
        QuarterCar {
            params: Params::DEFAULT,
            y: [0.0; 4],
            f: 0.0,
            x_i: 0.0,
            df: 0.0,
            dxi: 0.0,
            t: 0.0,
        }
    }
}

/// The largest number of internal steps one fmi2DoStep may take (a step of ~1e5 s with the
/// default parameters); longer steps are refused with a message.
const MAX_SUBSTEPS: f64 = 1e9;

fn is(v: &Variable, vr: Vr) -> bool {
    v.vr == vr as u32
}

fn real_param_mut(p: &mut Params, vr: u32) -> Option<&mut f64> {
    Some(match vr {
        x if x == Vr::MS as u32 => &mut p.m_s,
        x if x == Vr::MU as u32 => &mut p.m_u,
        x if x == Vr::KS as u32 => &mut p.k_s,
        x if x == Vr::KT as u32 => &mut p.k_t,
        x if x == Vr::G as u32 => &mut p.g,
        x if x == Vr::BumpH as u32 => &mut p.bump_h,
        x if x == Vr::BumpU0 as u32 => &mut p.bump_u0,
        x if x == Vr::Speed as u32 => &mut p.speed,
        x if x == Vr::SineX as u32 => &mut p.sine_x,
        x if x == Vr::SineF as u32 => &mut p.sine_f,
        _ => return None,
    })
}

/// The linear form of an output or state derivative: coefficients of the states
/// (x_s, v_s, x_u, v_u), of the input f and of the road x_road (so of the input x_i).
fn linear(p: &Params, vr: u32) -> ([f64; 4], f64, f64) {
    let (ms, mu, ks, kt) = (p.m_s, p.m_u, p.k_s, p.k_t);
    match vr {
        x if x == Vr::SRel as u32 => ([1.0, 0.0, -1.0, 0.0], 0.0, 0.0),
        x if x == Vr::VRel as u32 => ([0.0, 1.0, 0.0, -1.0], 0.0, 0.0),
        x if x == Vr::AS as u32 => ([-ks / ms, 0.0, ks / ms, 0.0], -1.0 / ms, 0.0),
        x if x == Vr::AU as u32 => ([ks / mu, 0.0, -(ks + kt) / mu, 0.0], 1.0 / mu, kt / mu),
        x if x == Vr::FTyreDyn as u32 || x == Vr::FTyre as u32 => ([0.0, 0.0, -kt, 0.0], 0.0, kt),
        x if x == Vr::XRoad as u32 => ([0.0; 4], 0.0, 1.0),
        x if x == Vr::XS as u32 => ([1.0, 0.0, 0.0, 0.0], 0.0, 0.0),
        x if x == Vr::VS as u32 || x == Vr::DerXS as u32 => ([0.0, 1.0, 0.0, 0.0], 0.0, 0.0),
        x if x == Vr::XU as u32 => ([0.0, 0.0, 1.0, 0.0], 0.0, 0.0),
        x if x == Vr::VU as u32 || x == Vr::DerXU as u32 => ([0.0, 0.0, 0.0, 1.0], 0.0, 0.0),
        _ => ([0.0; 4], 0.0, 0.0),
    }
}

impl QuarterCar {
    fn x_road(&self) -> f64 {
        self.params.road_at(self.t) + self.x_i
    }

    fn value(&self, vr: u32) -> f64 {
        let p = &self.params;
        let y = &self.y;
        let xr = self.x_road();
        let d = p.rhs(y, self.f, xr);
        match vr {
            x if x == Vr::SRel as u32 => y[0] - y[2],
            x if x == Vr::VRel as u32 => y[1] - y[3],
            x if x == Vr::AS as u32 => d[1],
            x if x == Vr::AU as u32 => d[3],
            x if x == Vr::FTyreDyn as u32 => p.k_t * (xr - y[2]),
            x if x == Vr::FTyre as u32 => p.f_static() + p.k_t * (xr - y[2]),
            x if x == Vr::XRoad as u32 => xr,
            x if x == Vr::XS as u32 => y[0],
            x if x == Vr::VS as u32 || x == Vr::DerXS as u32 => y[1],
            x if x == Vr::XU as u32 => y[2],
            _ => y[3],
        }
    }

    fn check_plain(&self) -> Result<(), String> {
        let reals = [
            self.y[0], self.y[1], self.y[2], self.y[3], self.f, self.x_i, self.df, self.dxi, self.t,
        ];
        if reals.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(format!(
                "the state holds non-finite model data (x_s, v_s, x_u, v_u, f, x_i, df, dx_i, t) = {reals:?}"
            ))
        }
    }

    /// RK4 over [a, b] in `n` equal steps, the inputs following their derivatives from `t0`.
    fn rk4(&self, y: &mut [f64; 4], a: f64, b: f64, n: u64, t0: f64) {
        let p = &self.params;
        let h = (b - a) / n as f64;
        let inputs = |t: f64| {
            let tau = t - t0;
            (
                self.f + self.df * tau,
                p.road_at(t) + self.x_i + self.dxi * tau,
            )
        };
        let axpy = |y: &[f64; 4], k: &[f64; 4], s: f64| {
            [
                y[0] + s * k[0],
                y[1] + s * k[1],
                y[2] + s * k[2],
                y[3] + s * k[3],
            ]
        };
        for i in 0..n {
            let t = a + h * i as f64;
            let (f1, r1) = inputs(t);
            let (f2, r2) = inputs(t + 0.5 * h);
            let (f4, r4) = inputs(t + h);
            let k1 = p.rhs(y, f1, r1);
            let k2 = p.rhs(&axpy(y, &k1, 0.5 * h), f2, r2);
            let k3 = p.rhs(&axpy(y, &k2, 0.5 * h), f2, r2);
            let k4 = p.rhs(&axpy(y, &k3, h), f4, r4);
            for j in 0..4 {
                y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
    }
}

const STATE_REALS: usize = 10 + 9;

impl Model for QuarterCar {
    const INFO: &'static ModelInfo = &variables::INFO;
    const INPUTS: &'static [u32] = &[Vr::F as u32, Vr::XI as u32];
    const STATE_BYTES: usize = STATE_REALS * 8 + 4;

    fn start() -> Self {
        QuarterCar::default()
    }

    fn get_real(&mut self, v: &Variable) -> Result<f64, String> {
        let mut p = self.params;
        let x = if is(v, Vr::F) {
            self.f
        } else if is(v, Vr::XI) {
            self.x_i
        } else if is(v, Vr::FStatic) {
            p.f_static()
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

    fn get_integer(&mut self, _v: &Variable) -> Result<i32, String> {
        Ok(self.params.road)
    }

    fn get_boolean(&mut self, v: &Variable) -> Result<bool, String> {
        Err(format!("{} is not a Boolean variable", v.name))
    }

    fn set_real(&mut self, v: &Variable, x: f64) {
        if is(v, Vr::F) {
            self.f = x;
        } else if is(v, Vr::XI) {
            self.x_i = x;
        } else if let Some(slot) = real_param_mut(&mut self.params, v.vr) {
            *slot = x;
        }
    }

    fn set_integer(&mut self, _v: &Variable, x: i32) {
        self.params.road = x;
    }

    fn set_boolean(&mut self, _v: &Variable, _x: bool) {}

    fn check_parameters(&mut self) -> Result<(), String> {
        let p = &self.params;
        let h = p.h_sub();
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "the parameters m_s = {} kg, m_u = {} kg, k_s = {} N/m, k_t = {} N/m give the internal step h_sub = {h} s, which must be finite and > 0 (the natural frequencies under- or overflow); choose parameters of physical magnitude",
                p.m_s, p.m_u, p.k_s, p.k_t
            ));
        }
        if !p.f_static().is_finite() {
            return Err(format!(
                "the static tyre load (m_s + m_u)*g = ({} + {})*{} overflows",
                p.m_s, p.m_u, p.g
            ));
        }
        Ok(())
    }

    fn check_inputs(&mut self) -> Result<(), String> {
        Ok(())
    }

    #[inline]
    fn inputs(&self) -> [f64; MAX_INPUTS] {
        [self.f, self.x_i, 0.0, 0.0]
    }

    #[inline]
    fn try_set_inputs(&mut self, x: &[f64; MAX_INPUTS]) -> bool {
        if !(x[0].is_finite() && x[1].is_finite()) {
            return false;
        }
        self.f = x[0];
        self.x_i = x[1];
        true
    }

    fn set_time(&mut self, t: f64) {
        self.t = t;
    }

    fn set_input_derivative(&mut self, v: &Variable, _order: i32, x: f64) -> Result<(), String> {
        if is(v, Vr::F) {
            self.df = x;
        } else {
            self.dxi = x;
        }
        Ok(())
    }

    fn step(&mut self, h: f64) -> Result<(), String> {
        let (t0, t1) = (self.t, self.t + h);
        let hs = self.params.h_sub();
        if h / hs > MAX_SUBSTEPS {
            return Err(format!(
                "a step of {h} s needs more than {MAX_SUBSTEPS:e} internal steps of h_sub = {hs} s; use shorter communication steps"
            ));
        }
        // Pieces split at the road's kinks, graded towards them (the layer's substeps).
        let kinks = self.params.kinks();
        let mut y = self.y;
        for_each_piece(t0, t1, hs, &kinks, |a, b, steps| {
            self.rk4(&mut y, a, b, steps, t0)
        })?;
        let (f, x_i) = (self.f + self.df * h, self.x_i + self.dxi * h);
        if !(y.iter().all(|x| x.is_finite()) && f.is_finite() && x_i.is_finite()) {
            return Err(format!(
                "the states overflow over the step of {h} s from t = {t0} s (states {y:?}, f = {f} N, x_i = {x_i} m); use inputs of physical magnitude"
            ));
        }
        self.y = y;
        self.f = f;
        self.x_i = x_i;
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
        let (cy, cf, cr) = linear(&self.params, unknown.vr);
        Ok(match known.vr {
            x if x == Vr::F as u32 => cf,
            x if x == Vr::XI as u32 => cr,
            x if x == Vr::XS as u32 => cy[0],
            x if x == Vr::VS as u32 => cy[1],
            x if x == Vr::XU as u32 => cy[2],
            x if x == Vr::VU as u32 => cy[3],
            _ => 0.0,
        })
    }

    fn get_states(&self, x: &mut [f64]) {
        for (o, v) in x.iter_mut().zip(self.y) {
            *o = v;
        }
    }

    fn set_states(&mut self, x: &[f64]) -> Result<(), String> {
        const NAMES: [&str; 4] = ["x_s", "v_s", "x_u", "v_u"];
        for (i, v) in x.iter().enumerate().take(4) {
            if !v.is_finite() {
                return Err(format!(
                    "continuous state {} = {v} must be finite",
                    NAMES[i]
                ));
            }
        }
        for (s, v) in self.y.iter_mut().zip(x) {
            *s = *v;
        }
        Ok(())
    }

    fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), String> {
        let d = self.params.rhs(&self.y, self.f, self.x_road());
        if !d.iter().all(|x| x.is_finite()) {
            return Err(format!(
                "the state derivatives {d:?} overflow for the states {:?}; use values of physical magnitude",
                self.y
            ));
        }
        for (o, v) in dx.iter_mut().zip(d) {
            *o = v;
        }
        Ok(())
    }

    fn get_event_indicators(&mut self, _z: &mut [f64]) -> Result<(), String> {
        Ok(())
    }

    fn encode(&self, out: &mut Vec<u8>) {
        let p = &self.params;
        for x in [
            p.m_s, p.m_u, p.k_s, p.k_t, p.g, p.bump_h, p.bump_u0, p.speed, p.sine_x, p.sine_f,
            self.y[0], self.y[1], self.y[2], self.y[3], self.f, self.x_i, self.df, self.dxi,
            self.t,
        ] {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out.extend_from_slice(&p.road.to_le_bytes());
    }

    fn decode(b: &[u8]) -> Result<Self, String> {
        if b.len() != Self::STATE_BYTES {
            return Err(format!(
                "the quarter car's part of the state has {} bytes, not {}",
                b.len(),
                Self::STATE_BYTES
            ));
        }
        let f = |i: usize| {
            let mut a = [0u8; 8];
            a.copy_from_slice(&b[8 * i..8 * i + 8]);
            f64::from_le_bytes(a)
        };
        let mut r = [0u8; 4];
        r.copy_from_slice(&b[STATE_REALS * 8..]);
        let q = QuarterCar {
            params: Params {
                m_s: f(0),
                m_u: f(1),
                k_s: f(2),
                k_t: f(3),
                g: f(4),
                road: i32::from_le_bytes(r),
                bump_h: f(5),
                bump_u0: f(6),
                speed: f(7),
                sine_x: f(8),
                sine_f: f(9),
            },
            y: [f(10), f(11), f(12), f(13)],
            f: f(14),
            x_i: f(15),
            df: f(16),
            dxi: f(17),
            t: f(18),
        };
        q.check_plain()?;
        Ok(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lookup(vr: Vr) -> &'static Variable {
        variables::INFO.lookup(vr as u32).unwrap()
    }

    #[test]
    fn partials_match_finite_differences() {
        let mut q = QuarterCar {
            y: [0.01, -0.2, 0.003, 0.4],
            f: 120.0,
            x_i: 0.002,
            ..QuarterCar::default()
        };
        let knowns = [Vr::F, Vr::XI, Vr::XS, Vr::VS, Vr::XU, Vr::VU];
        for v in variables::VARIABLES {
            if v.causality != fmi_layer::model::table::Causality::Output {
                continue;
            }
            for k in knowns {
                let kv = lookup(k);
                let base = q.get_real(v).unwrap();
                let mut c = q;
                let e = 1e-6;
                match k {
                    Vr::F => c.f += e,
                    Vr::XI => c.x_i += e,
                    Vr::XS => c.y[0] += e,
                    Vr::VS => c.y[1] += e,
                    Vr::XU => c.y[2] += e,
                    _ => c.y[3] += e,
                }
                let fd = (c.get_real(v).unwrap() - base) / e;
                let an = q.partial(v, kv).unwrap();
                assert!(
                    (fd - an).abs() <= 1e-6 * an.abs().max(1.0),
                    "d{}/d{}: {fd} vs {an}",
                    v.name,
                    kv.name
                );
            }
        }
    }

    #[test]
    fn state_bytes_round_trip() {
        let q = QuarterCar {
            y: [1.0, 2.0, 3.0, 4.0],
            t: 0.5,
            params: Params {
                road: 2,
                ..Params::DEFAULT
            },
            ..QuarterCar::default()
        };
        let mut b = Vec::new();
        q.encode(&mut b);
        assert_eq!(b.len(), QuarterCar::STATE_BYTES);
        assert_eq!(QuarterCar::decode(&b).unwrap(), q);
        assert!(QuarterCar::decode(&b[1..]).is_err());
    }

    #[test]
    fn free_oscillation_keeps_the_energy() {
        // Undamped (f = 0), no road: kinetic + potential energy is conserved by the exact
        // solution; RK4 at h_sub loses ~1e-7 of it over 1 s.
        let mut q = QuarterCar {
            y: [0.01, 0.0, 0.0, 0.0],
            ..QuarterCar::default()
        };
        let p = q.params;
        let energy = |y: &[f64; 4]| {
            0.5 * p.m_s * y[1] * y[1]
                + 0.5 * p.m_u * y[3] * y[3]
                + 0.5 * p.k_s * (y[0] - y[2]).powi(2)
                + 0.5 * p.k_t * y[2] * y[2]
        };
        let e0 = energy(&q.y);
        for _ in 0..100 {
            q.step(0.01).unwrap();
        }
        let e1 = energy(&q.y);
        assert!((e1 - e0).abs() < 1e-6 * e0, "{e0} -> {e1}");
        assert!((q.t - 1.0).abs() < 1e-12);
    }
}
