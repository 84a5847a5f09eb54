//! FMU states of [`Instance`] (section 2.1.8): the store of live states and their handles,
//! fmi2GetFMUstate/SetFMUstate/FreeFMUstate, serialization and its checks.

use super::super::machine::{Func, Standard, Status};
use super::super::state::{self, Snapshot};
use super::{Failure, HandleCell, Instance, Res};
use crate::model::Model;

impl<M: Model> Instance<M> {
    fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            kind: self.kind,
            mode: self.mode,
            time: self.time,
            stop_time: self.stop_time,
            model: self.model,
        }
    }

    fn position(&self, handle: usize) -> Option<usize> {
        self.states
            .iter()
            .position(|s| s.as_ref().is_some_and(|(cell, _)| cell.address() == handle))
    }

    fn slot(&self, handle: usize) -> Res<&Snapshot<M>> {
        self.position(handle)
            .and_then(|i| self.states[i].as_ref())
            .map(|(_, snap)| snap)
            .ok_or_else(|| {
                Failure::error(format!(
                    "FMU state {handle:#x} is not a live state of this instance (freed, or from another instance)"
                ))
            })
    }

    /// Is `handle` a live FMU state of this instance?
    pub fn is_live_state(&self, handle: usize) -> bool {
        handle != 0 && self.position(handle).is_some()
    }

    fn store(&mut self, existing: Option<usize>, snap: Snapshot<M>) -> Res<usize> {
        match existing {
            Some(h) => {
                self.slot(h)?;
                if let Some(i) = self.position(h) {
                    if let Some((_, s)) = self.states[i].as_mut() {
                        *s = snap;
                    }
                }
                Ok(h)
            }
            None => {
                let cell = HandleCell::new();
                let h = cell.address();
                match self.states.iter().position(|s| s.is_none()) {
                    Some(i) => self.states[i] = Some((cell, snap)),
                    None => self.states.push(Some((cell, snap))),
                }
                Ok(h)
            }
        }
    }

    /// fmi2GetFMUstate: a new state (handle `None`) or an update of a live one.
    pub fn get_fmu_state(&mut self, existing: Option<usize>) -> Result<usize, Status> {
        self.run(Func::GetFMUstate, |me| {
            let snap = me.snapshot();
            me.store(existing, snap)
        })
    }

    pub fn set_fmu_state(&mut self, handle: usize) -> Status {
        self.run_status(Func::SetFMUstate, |me| {
            let snap = *me.slot(handle)?;
            me.model = snap.model;
            me.time = snap.time;
            me.set_stop_time(snap.stop_time);
            me.set_mode(snap.mode);
            Ok(Status::Ok)
        })
    }

    pub fn free_fmu_state(&mut self, handle: usize) -> Status {
        self.run_status(Func::FreeFMUstate, |me| {
            me.slot(handle)?;
            if let Some(i) = me.position(handle) {
                me.states[i] = None;
            }
            Ok(Status::Ok)
        })
    }

    pub fn serialized_size(&mut self, handle: usize) -> Result<usize, Status> {
        self.run(Func::SerializedFMUstateSize, |me| {
            me.slot(handle)?;
            Ok(state::size::<M>())
        })
    }

    pub fn serialize(&mut self, handle: usize, out: &mut [u8]) -> Status {
        self.run_status(Func::SerializeFMUstate, |me| {
            let bytes = state::encode(me.slot(handle)?, &me.guid);
            if out.len() < bytes.len() {
                return Err(Failure::error(format!(
                    "buffer of {} bytes is too small: the serialized state takes {} bytes ({})",
                    out.len(),
                    bytes.len(),
                    Func::SerializedFMUstateSize.name_in(me.std)
                )));
            }
            out[..bytes.len()].copy_from_slice(&bytes);
            Ok(Status::Ok)
        })
    }

    /// Decodes a blob and checks it as the setters would have: the interface, every parameter in
    /// its range, and after initialization the whole parameter set and the inputs.
    pub fn decode_state(&self, bytes: &[u8]) -> Result<Snapshot<M>, String> {
        let mut snap = state::decode::<M>(bytes, &self.guid)?;
        if snap.kind != self.kind {
            return Err(format!(
                "serialized state is of a {} instance; this instance is {}",
                snap.kind.name(),
                self.kind.name()
            ));
        }
        // Only states this standard has (every one of them allows freeing the instance): FMI
        // 3.0 has no StepFailed or StepCanceled.
        if Func::FreeInstance.allowed_in(self.std, self.kind) & snap.mode.bit() == 0 {
            return Err(format!(
                "serialized state is in the state {:?}, which {} {} instances do not have",
                snap.mode,
                match self.std {
                    Standard::Fmi2 => "FMI 2.0",
                    Standard::Other(face) => face.label,
                },
                self.kind.name()
            ));
        }
        let mut m = snap.model;
        Self::check_param_ranges(&mut m).map_err(|e| format!("serialized state: {e}"))?;
        // Before and during initialization, and in the Error state (reachable from there), only
        // the per-parameter ranges hold; after initialization the whole set and the inputs do.
        if snap.mode.initialized() {
            m.check_parameters()
                .map_err(|e| format!("serialized state: {e}"))?;
            m.check_inputs()
                .map_err(|e| format!("serialized state: {e}"))?;
        }
        snap.model = m;
        Ok(snap)
    }

    pub fn deserialize(&mut self, bytes: &[u8], existing: Option<usize>) -> Result<usize, Status> {
        self.run(Func::DeSerializeFMUstate, |me| {
            let snap = me.decode_state(bytes).map_err(Failure::error)?;
            me.store(existing, snap)
        })
    }

    /// Number of live FMU states (for tests and leak checks).
    pub fn live_states(&self) -> usize {
        self.states.iter().filter(|s| s.is_some()).count()
    }
}
