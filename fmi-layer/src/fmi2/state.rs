//! FMU states as plain data, and their serialized form: a fixed little-endian layout with a
//! magic, a format version, the FMU's GUID, the interface, the state-machine state, the time,
//! the model's own bytes ([`Model::encode`]) and a checksum, so that a state serialized in one
//! process restores in another and a corrupt or foreign blob is rejected.
//!
//! This module only frames and checks bytes; whether a decoded model is valid (parameter ranges,
//! inputs in the domain) is checked by the instance, which owns those rules.

use super::machine::{Kind, Mode};
use crate::model::Model;

/// What an FMU state holds: the state-machine state, the time and the model data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Snapshot<M: Model> {
    pub kind: Kind,
    pub mode: Mode,
    pub time: f64,
    pub stop_time: Option<f64>,
    pub model: M,
}

const MAGIC: &[u8; 8] = b"RSFMI2S\0";
const FORMAT_VERSION: u32 = 2;
const GUID_LEN: usize = 38;
/// Bytes before the model's part: magic, version, guid, kind, mode, time, stop flag, stop time.
pub const HEADER: usize = 8 + 4 + GUID_LEN + 1 + 1 + 8 + 1 + 8;

/// The size of a serialized state of model `M`.
pub const fn size<M: Model>() -> usize {
    HEADER + M::STATE_BYTES + 8
}

fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

/// The blob of a state of the FMU with this `guid`.
pub fn encode<M: Model>(s: &Snapshot<M>, guid: &str) -> Vec<u8> {
    let mut b = Vec::with_capacity(size::<M>());
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    let mut g = [b' '; GUID_LEN];
    for (o, c) in g.iter_mut().zip(guid.bytes()) {
        *o = c;
    }
    b.extend_from_slice(&g);
    b.push(s.kind as u8);
    b.push(s.mode.code());
    b.extend_from_slice(&s.time.to_le_bytes());
    b.push(u8::from(s.stop_time.is_some()));
    b.extend_from_slice(&s.stop_time.unwrap_or(0.0).to_le_bytes());
    s.model.encode(&mut b);
    let sum = fnv1a64(&b);
    b.extend_from_slice(&sum.to_le_bytes());
    debug_assert_eq!(b.len(), size::<M>());
    b
}

fn f64_at(b: &[u8], at: usize) -> f64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[at..at + 8]);
    f64::from_le_bytes(a)
}

/// The state in a blob, which must come from an FMU with this `guid`.
pub fn decode<M: Model>(b: &[u8], guid: &str) -> Result<Snapshot<M>, String> {
    let n = size::<M>();
    if b.len() != n {
        return Err(format!(
            "serialized state has {} bytes; a {} state has exactly {n}",
            b.len(),
            M::INFO.model_identifier
        ));
    }
    if &b[..8] != MAGIC {
        return Err(format!(
            "serialized state does not start with the magic of this FMU's states: not a state of {}",
            M::INFO.model_identifier
        ));
    }
    let sum = u64::from_le_bytes(b[n - 8..].try_into().unwrap_or([0; 8]));
    if fnv1a64(&b[..n - 8]) != sum {
        return Err("serialized state fails its checksum: the bytes are corrupt".into());
    }
    let version = u32::from_le_bytes(b[8..12].try_into().unwrap_or([0; 4]));
    if version != FORMAT_VERSION {
        return Err(format!(
            "serialized state has format version {version}; this FMU reads version {FORMAT_VERSION}"
        ));
    }
    let theirs = &b[12..12 + GUID_LEN];
    let mut ours = [b' '; GUID_LEN];
    for (o, c) in ours.iter_mut().zip(guid.bytes()) {
        *o = c;
    }
    if theirs != ours {
        return Err(format!(
            "serialized state belongs to an FMU with GUID {}, not {guid}",
            String::from_utf8_lossy(theirs)
        ));
    }
    let at = 12 + GUID_LEN;
    let kind = match b[at] {
        0 => Kind::ModelExchange,
        1 => Kind::CoSimulation,
        k => {
            return Err(format!(
                "serialized state has an unknown interface code {k}"
            ))
        }
    };
    let code = b[at + 1];
    let mode = Mode::from_code(code)
        .filter(|m| m.belongs_to(kind))
        .ok_or_else(|| {
            format!(
                "serialized state has the state code {code}, which is no state of a {} instance",
                kind.name()
            )
        })?;
    if mode == Mode::Fatal {
        return Err("serialized state claims the Fatal state, which no FMU state can hold".into());
    }
    let time = f64_at(b, at + 2);
    let has_stop = b[at + 10];
    let stop = f64_at(b, at + 11);
    if has_stop > 1 {
        return Err("serialized state has flag fields out of range".into());
    }
    if !(time.is_finite() && stop.is_finite()) {
        return Err(format!(
            "serialized state holds a non-finite time {time} or stop time {stop}"
        ));
    }
    let model = M::decode(&b[HEADER..n - 8]).map_err(|e| format!("serialized state: {e}"))?;
    Ok(Snapshot {
        kind,
        mode,
        time,
        stop_time: (has_stop == 1).then_some(stop),
        model,
    })
}
