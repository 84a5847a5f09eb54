//! The byte-stream decoder both targets read their inputs with (the byte format is in
//! `docs/robustness.md` and `make_seeds.py`), and the loop that runs one input.

use std::ffi::CString;
use std::ptr::{null, null_mut};

/// The Real values drawn by one byte: the corner cases (signed zeros, subnormals, the extremes,
/// NaN and the infinities) and the damper's typical magnitudes.
pub const REALS: &[f64] = &[
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    1e-3,
    -1e-3,
    0.01,
    0.05,
    -0.05,
    0.3,
    -0.3,
    2.0,
    10.0,
    -10.0,
    1e3,
    1e6,
    1e20,
    1e154,
    1e300,
    -1e300,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324,
    -5e-324,
    1e-310,
    f64::NAN,
    -f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    -0.6,
    -0.6047,
    -0.60479,
    0.7,
    797.18,
    1.4,
    16000.0,
    240.0,
    1.86e-3,
    2.513e-3,
    3.1416e-4,
    3.1416e-6,
    1.9e-4,
    13.7e5,
    1.5,
    0.001,
    1e-9,
    100.0,
    -100.0,
];

/// The fuzzer's input, read byte by byte; past its end every byte reads as 0.
pub struct Input<'a> {
    data: &'a [u8],
    /// The position of the next byte.
    pub pos: usize,
    /// The value references drawn by one byte.
    vrs: &'a [u32],
    /// A value-reference byte below this draws from `vrs` (modulo its length); one at or above
    /// it is followed by four bytes of an arbitrary value reference.
    vr_draws: usize,
}

impl<'a> Input<'a> {
    /// An input over `data` whose value references are drawn from `vrs` for a byte below
    /// `vr_draws`.
    pub fn new(data: &'a [u8], vrs: &'a [u32], vr_draws: usize) -> Input<'a> {
        Input {
            data,
            pos: 0,
            vrs,
            vr_draws,
        }
    }
    pub fn more(&self) -> bool {
        self.pos < self.data.len()
    }
    pub fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }
    pub fn bytes<const N: usize>(&mut self) -> [u8; N] {
        let mut b = [0u8; N];
        for x in &mut b {
            *x = self.u8();
        }
        b
    }
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.bytes())
    }
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.bytes())
    }
    pub fn i32(&mut self) -> i32 {
        match self.u8() {
            0 => 0,
            1 => 1,
            2 => 2,
            3 => -1,
            4 => i32::MAX,
            5 => i32::MIN,
            6 => 3,
            7 => 10,
            _ => i32::from_le_bytes(self.bytes()),
        }
    }
    pub fn f64(&mut self) -> f64 {
        let s = usize::from(self.u8());
        if s < REALS.len() {
            REALS[s]
        } else if s < 0xF0 {
            // Small numbers of both signs and a spread of magnitudes.
            let m = f64::from(self.u8() as i8);
            m * 10f64.powi(i32::from(self.u8() as i8 % 16))
        } else {
            f64::from_bits(u64::from_le_bytes(self.bytes()))
        }
    }
    pub fn vr(&mut self) -> u32 {
        let s = usize::from(self.u8());
        if s < self.vr_draws {
            self.vrs[s % self.vrs.len()]
        } else {
            self.u32()
        }
    }
    /// `n` value references.
    pub fn vrs(&mut self, n: usize) -> Vec<u32> {
        (0..n).map(|_| self.vr()).collect()
    }
    /// 0..=4 elements.
    pub fn count(&mut self) -> usize {
        usize::from(self.u8() % 5)
    }
    /// A string of up to 24 bytes from the input (stops at NUL).
    pub fn text(&mut self) -> CString {
        let n = usize::from(self.u8() % 25);
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            let b = self.u8();
            if b == 0 {
                break;
            }
            v.push(b);
        }
        CString::new(v).unwrap()
    }
}

/// Runs one input: `step` decodes and runs one op at a time, at most 256, until the input ends
/// or `step` returns false (a known bug was hit: the rest of the input is skipped).
pub fn run(data: &[u8], vrs: &[u32], vr_draws: usize, mut step: impl FnMut(&mut Input) -> bool) {
    let mut inp = Input::new(data, vrs, vr_draws);
    let mut ops = 0;
    while inp.more() && ops < 256 {
        let go_on = step(&mut inp);
        ops += 1;
        if !go_on {
            break;
        }
    }
}

/// A pointer for an array: usually to the data, sometimes NULL (also with n > 0).
pub fn arr<T>(v: &[T], null_it: bool) -> *const T {
    if null_it {
        null()
    } else {
        v.as_ptr()
    }
}

/// A mutable pointer for an array: to the data, or NULL.
pub fn arr_mut<T>(v: &mut [T], null_it: bool) -> *mut T {
    if null_it {
        null_mut()
    } else {
        v.as_mut_ptr()
    }
}

/// The arguments of a step (fmi2DoStep, fmi3DoStep) from `time`: the selector byte, the
/// communication point (usually `time`, for a selector divisible by 4 a drawn one) and the step
/// size.
pub fn step_args(inp: &mut Input, time: f64) -> (u8, f64, f64) {
    let sel = inp.u8();
    let t = if sel.is_multiple_of(4) {
        inp.f64()
    } else {
        time
    };
    let h = inp.f64();
    (sel, t, h)
}

/// The time for fmiXSetTime from the selector `sel` and the time `now`: a drawn time, `now` plus
/// a drawn step, or now + 1 ms.
pub fn set_time_arg(inp: &mut Input, sel: u8, now: f64) -> f64 {
    match sel & 0x30 {
        0x00 => inp.f64(),
        0x10 => now + inp.f64(),
        _ => now + 1e-3,
    }
}

/// FUZZ_TRACE=1 prints each decoded op and call (for reading a reproducer).
pub fn trace() -> bool {
    static T: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *T.get_or_init(|| std::env::var_os("FUZZ_TRACE").is_some())
}
