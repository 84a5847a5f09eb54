//! FMU states as plain data, and their serialized form: a fixed little-endian layout with a
//! magic, a format version, the FMU's GUID and a checksum, so that a state serialized in one
//! process restores in another and a corrupt or foreign blob is rejected.

use crate::instance::{check_inputs, check_param_ranges, check_params, Mode, Model};
use crate::physics::Params;

/// What an FMU state holds: the state-machine state and the model data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Snapshot {
    pub mode: Mode,
    pub model: Model,
}

const MAGIC: &[u8; 8] = b"HDSTATE\0";
const FORMAT_VERSION: u32 = 1;
const GUID_LEN: usize = 38;
/// magic, version, guid, mode, 14 Real parameters, n, relief, 10 Reals of model data, stop flag,
/// valve, checksum.
pub const SIZE: usize = 8 + 4 + GUID_LEN + 1 + 14 * 8 + 4 + 1 + 10 * 8 + 1 + 4 + 8;

fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

fn reals(p: &Params) -> [f64; 14] {
    [
        p.rho, p.cd1, p.cd2, p.a_p, p.a_r, p.a1, p.a2, p.gamma, p.v0, p.p0, p.nu, p.k, p.m, p.x_i,
    ]
}

/// The blob of a state of the FMU with this `guid` (the caller's cached `variables::guid()`).
pub fn encode(s: &Snapshot, guid: &str) -> Vec<u8> {
    let m = &s.model;
    let mut b = Vec::with_capacity(SIZE);
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    b.extend_from_slice(guid.as_bytes());
    b.push(s.mode.code());
    for x in reals(&m.params) {
        b.extend_from_slice(&x.to_le_bytes());
    }
    b.extend_from_slice(&m.params.n.to_le_bytes());
    b.push(u8::from(m.params.relief) | (u8::from(m.params.relief_split) << 1));
    for x in [
        m.s_rel,
        m.v_rel,
        m.ds[0],
        m.ds[1],
        m.dv[0],
        m.dv[1],
        m.time,
        m.stop_time.unwrap_or(0.0),
        m.energy,
        0.0,
    ] {
        b.extend_from_slice(&x.to_le_bytes());
    }
    b.push(u8::from(m.stop_time.is_some()));
    b.extend_from_slice(&m.valve.to_le_bytes());
    let sum = fnv1a64(&b);
    b.extend_from_slice(&sum.to_le_bytes());
    debug_assert_eq!(b.len(), SIZE);
    b
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        out.copy_from_slice(&self.b[self.at..self.at + N]);
        self.at += N;
        out
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take())
    }
}

/// The state in a blob, which must come from an FMU with this `guid`.
pub fn decode(b: &[u8], guid: &str) -> Result<Snapshot, String> {
    if b.len() != SIZE {
        return Err(format!(
            "serialized state has {} bytes; a HydraulicDamper state has exactly {SIZE}",
            b.len()
        ));
    }
    if &b[..8] != MAGIC {
        return Err("serialized state does not start with the HydraulicDamper magic: not a state of this FMU".into());
    }
    let sum = u64::from_le_bytes(b[SIZE - 8..].try_into().unwrap_or([0; 8]));
    if fnv1a64(&b[..SIZE - 8]) != sum {
        return Err("serialized state fails its checksum: the bytes are corrupt".into());
    }
    let mut r = Reader { b, at: 8 };
    let version = u32::from_le_bytes(r.take());
    if version != FORMAT_VERSION {
        return Err(format!(
            "serialized state has format version {version}; this FMU reads version {FORMAT_VERSION}"
        ));
    }
    let theirs: [u8; GUID_LEN] = r.take();
    if guid.as_bytes() != theirs {
        return Err(format!(
            "serialized state belongs to an FMU with GUID {}, not {guid}",
            String::from_utf8_lossy(&theirs)
        ));
    }
    let [code] = r.take();
    let mode = Mode::from_code(code)
        .ok_or_else(|| format!("serialized state has an unknown state code {code}"))?;
    let x: Vec<f64> = (0..14).map(|_| r.f64()).collect();
    let n = i32::from_le_bytes(r.take());
    let [relief] = r.take();
    let params = Params {
        rho: x[0],
        cd1: x[1],
        cd2: x[2],
        a_p: x[3],
        a_r: x[4],
        a1: x[5],
        a2: x[6],
        gamma: x[7],
        v0: x[8],
        p0: x[9],
        n,
        relief: relief & 1 != 0,
        relief_split: relief & 2 != 0,
        nu: x[10],
        k: x[11],
        m: x[12],
        x_i: x[13],
    };
    let y: Vec<f64> = (0..10).map(|_| r.f64()).collect();
    let [has_stop] = r.take();
    let valve = i32::from_le_bytes(r.take());
    if relief > 3 || has_stop > 1 || !(-1..=1).contains(&valve) {
        return Err("serialized state has flag fields out of range".into());
    }
    if let Some(bad) = y.iter().find(|v| !v.is_finite()) {
        return Err(format!("serialized state holds a non-finite value {bad}"));
    }
    // Each parameter is in its range in every state (setters enforce it); the cross-checks of
    // fmi2ExitInitializationMode hold only after initialization.
    check_param_ranges(&params).map_err(|e| format!("serialized state: {e}"))?;
    if mode == Mode::Fatal {
        return Err("serialized state claims the Fatal state, which no FMU state can hold".into());
    }
    // Before and during initialization, and in the Error state (reachable from there), only
    // the per-parameter ranges hold; after initialization the whole set and the inputs do.
    if !matches!(
        mode,
        Mode::Instantiated | Mode::InitializationMode | Mode::Error
    ) {
        let d = check_params(&params).map_err(|e| format!("serialized state: {e}"))?;
        check_inputs(&params, &d, y[0], y[1]).map_err(|e| format!("serialized state: {e}"))?;
    }
    let model = Model {
        params,
        s_rel: y[0],
        v_rel: y[1],
        ds: [y[2], y[3]],
        dv: [y[4], y[5]],
        time: y[6],
        stop_time: if has_stop == 1 { Some(y[7]) } else { None },
        energy: y[8],
        valve,
    };
    Ok(Snapshot { mode, model })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables;

    fn sample() -> Snapshot {
        Snapshot {
            mode: Mode::StepComplete,
            model: Model {
                s_rel: 0.01,
                v_rel: -0.3,
                ds: [1.0, 2.0],
                dv: [3.0, -4.0],
                time: 1.25,
                stop_time: Some(2.0),
                energy: 12.5,
                valve: -1,
                ..Model::default()
            },
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let s = sample();
        let b = encode(&s, &variables::guid());
        assert_eq!(b.len(), SIZE);
        assert_eq!(decode(&b, &variables::guid()).unwrap(), s);
    }

    #[test]
    fn corrupt_short_and_foreign_blobs_are_rejected() {
        let b = encode(&sample(), &variables::guid());
        for i in 0..b.len() {
            let mut c = b.clone();
            c[i] ^= 0x10;
            assert!(
                decode(&c, &variables::guid()).is_err(),
                "a flipped byte {i} was accepted"
            );
        }
        assert!(decode(&b[..SIZE - 1], &variables::guid()).is_err());
        assert!(decode(&[], &variables::guid()).is_err());
        assert!(decode(&vec![0u8; SIZE], &variables::guid()).is_err());
        // A state of another build (another interface, so another GUID) is refused.
        let other = "{00000000-0000-0000-0000-000000000000}";
        assert!(decode(&b, other)
            .unwrap_err()
            .contains("belongs to an FMU with GUID"));
    }
}
