//! Variable access of [`Instance`]: the getters and setters by value reference and type
//! (section 2.1.7), their checks against the variable table, the transactional commit, and the
//! hot paths of fmi2GetReal and fmi2SetReal.

use super::super::machine::{Func, Mode, Status};
use super::{Category, Failure, Instance, Res, HOT_IO};
use crate::model::table::{Causality, Type, Variability, Variable};
use crate::model::{Model, MAX_INPUTS};

impl<M: Model> Instance<M> {
    #[inline]
    pub(crate) fn variable(vr: u32, ty: Type) -> Res<&'static Variable> {
        match M::INFO.lookup(vr) {
            Some(v) if v.ty == ty => Ok(v),
            other => Err(Self::variable_error(vr, ty, other)),
        }
    }

    #[cold]
    #[inline(never)]
    fn variable_error(vr: u32, ty: Type, v: Option<&Variable>) -> Failure {
        match v {
            None => Failure::error(format!("unknown value reference {vr}")),
            Some(v) => Failure::error(format!(
                "value reference {vr} ({}) is a {} variable, not {}",
                v.name,
                v.ty.as_str(),
                ty.as_str()
            )),
        }
    }

    /// The log categories a hot path cannot serve (it makes no messages): the calls, and the
    /// model's events (its first category) if it has categories.
    #[inline(always)]
    pub(super) fn hot_log_mask() -> u32 {
        let events = if M::INFO.log_categories.is_empty() {
            0
        } else {
            Category::Model(0).bit::<M>()
        };
        Category::Calls.bit::<M>() | events
    }

    /// Neither calls nor events logged, and a state after initialization: the hot paths of
    /// the inputs and outputs may skip the general wrapper (`HOT_IO`, see `hot_bits`).
    #[inline(always)]
    fn fast(&self) -> bool {
        self.hot & HOT_IO != 0
    }

    /// The hot path of fmi2GetReal: the model's cached outputs, no call logging, after
    /// initialization. `false` sends the call to the general path (inputs, parameters, outputs
    /// computed on request, errors with their messages). Allocation-free and panic-free: the C
    /// entry point calls it outside its panic guard.
    #[inline(always)]
    pub fn try_get_real_hot(&mut self, vrs: &[u32], out: &mut [f64]) -> bool {
        if !self.fast() {
            return false;
        }
        for (o, &vr) in out.iter_mut().zip(vrs) {
            match self.model.cached_real(vr) {
                Some(x) => *o = x,
                None => return false,
            }
        }
        true
    }

    /// fmi2GetReal: the hot path, or the general path.
    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        if vrs.len() <= out.len() && self.try_get_real_hot(vrs, out) {
            return Status::Ok;
        }
        self.get_real_general(vrs, out)
    }

    #[inline(never)]
    fn get_real_general(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        self.run_status(Func::GetReal, |me| {
            #[cfg(feature = "panic-probe")]
            if vrs.first() == Some(&crate::PANIC_PROBE_VR) {
                panic!("deliberate panic probe (feature panic-probe)");
            }
            // On a copy: a call that fails part-way changes nothing (no discrete-state event reported).
            let mut c = me.model;
            for (o, &vr) in out.iter_mut().zip(vrs) {
                *o = match c.cached_real(vr) {
                    Some(x) => x,
                    None => {
                        let v = Self::variable(vr, Type::Real)?;
                        c.get_real(v).map_err(Failure::error)?
                    }
                };
            }
            me.model = c;
            me.report_events();
            Ok(Status::Ok)
        })
    }

    /// One Real by the general path (no event report: the caller reports once at the end).
    #[inline(never)]
    pub(crate) fn real_slow(&mut self, vr: u32) -> Res<f64> {
        let v = Self::variable(vr, Type::Real)?;
        self.model.get_real(v).map_err(Failure::error)
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.run_status(Func::GetInteger, |me| {
            for (o, &vr) in out.iter_mut().zip(vrs) {
                let v = Self::variable(vr, Type::Integer)?;
                *o = me.model.get_integer(v).map_err(Failure::error)?;
            }
            me.report_events();
            Ok(Status::Ok)
        })
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Status {
        self.run_status(Func::GetBoolean, |me| {
            for (o, &vr) in out.iter_mut().zip(vrs) {
                let v = Self::variable(vr, Type::Boolean)?;
                *o = me.model.get_boolean(v).map_err(Failure::error)?;
            }
            Ok(Status::Ok)
        })
    }

    /// There are no String variables: any value reference is an error; none is OK.
    pub fn get_string(&mut self, vrs: &[u32]) -> Status {
        self.run_status(Func::GetString, |_| match vrs.first() {
            Some(vr) => Err(Failure::error(format!(
                "value reference {vr}: the model has no String variables"
            ))),
            None => Ok(Status::Ok),
        })
    }

    pub fn set_string(&mut self, vrs: &[u32]) -> Status {
        self.run_status(Func::SetString, |_| match vrs.first() {
            Some(vr) => Err(Failure::error(format!(
                "value reference {vr}: the model has no String variables"
            ))),
            None => Ok(Status::Ok),
        })
    }

    /// May `v` be set now? Inputs: whenever the function is allowed; fixed parameters: only
    /// before fmi2ExitInitializationMode; tunable parameters also between steps (Co-Simulation)
    /// and in event mode (Model Exchange); outputs and calculated parameters: never.
    pub(crate) fn check_settable(&self, v: &Variable) -> Res<()> {
        let before_init = matches!(self.mode, Mode::Instantiated | Mode::InitializationMode);
        match (v.causality, v.variability) {
            (Causality::Input, _) => Ok(()),
            (Causality::Parameter, _) if before_init => Ok(()),
            (Causality::Parameter, Variability::Tunable)
                if matches!(self.mode, Mode::StepComplete | Mode::EventMode) =>
            {
                Ok(())
            }
            (Causality::Parameter, Variability::Tunable) => Err(Failure::error(format!(
                "parameter {} is tunable: it can be set in the Instantiated and InitializationMode states, between steps (Co-Simulation) and in event mode (Model Exchange), not in state {:?}",
                v.name, self.mode
            ))),
            (Causality::Parameter, _) => Err(Failure::error(format!(
                "parameter {} is fixed: it can be set only in the Instantiated and InitializationMode states (now {:?})",
                v.name, self.mode
            ))),
            _ => Err(Failure::error(format!(
                "variable {} has causality {} and cannot be set",
                v.name,
                v.causality.as_str()
            ))),
        }
    }

    #[cold]
    fn range_error(v: &Variable, x: f64) -> Failure {
        Failure::error(format!(
            "{} {} = {} is outside its allowed range {}{}",
            v.causality.as_str(),
            v.name,
            x,
            v.range.describe(),
            v.unit.map(|u| format!(" (unit {u})")).unwrap_or_default()
        ))
    }

    /// Applies a candidate model after validating it; nothing changes on failure.
    fn commit(&mut self, mut c: M) -> Res<Status> {
        if self.mode.initialized() {
            c.check_parameters().map_err(Failure::error)?;
            c.check_inputs().map_err(Failure::error)?;
            if self.log_mask & Category::Tunables.bit::<M>() != 0 {
                self.log_tunable_changes(&c);
            }
        }
        self.model = c;
        self.report_events();
        Ok(Status::Ok)
    }

    /// Logs each tunable parameter whose value differs between the model and `c`.
    #[cold]
    fn log_tunable_changes(&self, c: &M) {
        let (mut old, mut new) = (self.model, *c);
        for v in M::INFO.variables {
            if v.causality != Causality::Parameter || v.variability != Variability::Tunable {
                continue;
            }
            let (a, b) = match v.ty {
                Type::Real => (old.get_real(v), new.get_real(v)),
                Type::Integer => (
                    old.get_integer(v).map(f64::from),
                    new.get_integer(v).map(f64::from),
                ),
                Type::Boolean => (
                    old.get_boolean(v).map(|x| f64::from(u8::from(x))),
                    new.get_boolean(v).map(|x| f64::from(u8::from(x))),
                ),
            };
            if let (Ok(a), Ok(b)) = (a, b) {
                if a.to_bits() != b.to_bits() {
                    self.log(
                        Status::Ok,
                        Category::Tunables,
                        &format!(
                            "t = {} s: tunable parameter {} changed from {a} to {b}{}",
                            self.time,
                            v.name,
                            v.unit.map(|u| format!(" {u}")).unwrap_or_default()
                        ),
                    );
                }
            }
        }
    }

    /// The hot path of fmi2SetReal: every continuous input in the table's order (the usual
    /// call), no call logging, after initialization. Allocation-free and panic-free: the C entry
    /// point calls it outside its panic guard. `false` (nothing has changed) sends the call on to
    /// [`Instance::try_set_some_inputs_hot`] and then to the general path, which takes it as it
    /// was made and makes the messages.
    #[inline(always)]
    pub fn try_set_real_hot(&mut self, vrs: &[u32], vals: &[f64]) -> bool {
        if !self.fast() || vrs != M::INPUTS {
            return false;
        }
        // The model validates the values (finite, in its domain) in `try_set_inputs`, and
        // acknowledges a change of its discrete states there (events are not logged here).
        let mut x = [0.0; MAX_INPUTS];
        for (slot, &v) in x.iter_mut().zip(vals) {
            *slot = v;
        }
        self.model.try_set_inputs(&x)
    }

    /// The hot path of an fmi2SetReal that names some of the inputs, or names them in another
    /// order: the other inputs keep their values. As [`Instance::try_set_real_hot`] otherwise.
    #[inline(always)]
    pub fn try_set_some_inputs_hot(&mut self, vrs: &[u32], vals: &[f64]) -> bool {
        if !self.fast() || vrs.len() > MAX_INPUTS {
            return false;
        }
        let mut x = self.model.inputs();
        for (&vr, &v) in vrs.iter().zip(vals) {
            // Each value: a repeated reference must not hide a NaN behind a later valid value.
            if !v.is_finite() {
                return false;
            }
            match M::input_index(vr).and_then(|i| x.get_mut(i)) {
                Some(slot) => *slot = v,
                None => return false,
            }
        }
        self.model.try_set_inputs(&x)
    }

    /// fmi2SetReal: the hot paths, or the general path.
    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], vals: &[f64]) -> Status {
        if vrs.len() <= vals.len()
            && (self.try_set_real_hot(vrs, vals) || self.try_set_some_inputs_hot(vrs, vals))
        {
            return Status::Ok;
        }
        self.set_real_general(vrs, vals)
    }

    #[inline(never)]
    fn set_real_general(&mut self, vrs: &[u32], vals: &[f64]) -> Status {
        self.run_status(Func::SetReal, |me| {
            let mut c = me.model;
            for (&vr, &x) in vrs.iter().zip(vals) {
                let v = Self::variable(vr, Type::Real)?;
                me.check_settable(v)?;
                if !v.range.contains(x) {
                    return Err(Self::range_error(v, x));
                }
                c.set_real(v, x);
            }
            me.commit(c)
        })
    }

    pub fn set_integer(&mut self, vrs: &[u32], vals: &[i32]) -> Status {
        self.run_status(Func::SetInteger, |me| {
            let mut c = me.model;
            for (&vr, &x) in vrs.iter().zip(vals) {
                let v = Self::variable(vr, Type::Integer)?;
                me.check_settable(v)?;
                if !v.range.contains(f64::from(x)) {
                    return Err(Failure::error(format!(
                        "parameter {} = {} is outside its allowed range {}",
                        v.name,
                        x,
                        v.range.describe()
                    )));
                }
                c.set_integer(v, x);
            }
            me.commit(c)
        })
    }

    pub fn set_boolean(&mut self, vrs: &[u32], vals: &[bool]) -> Status {
        self.run_status(Func::SetBoolean, |me| {
            let mut c = me.model;
            for (&vr, &x) in vrs.iter().zip(vals) {
                let v = Self::variable(vr, Type::Boolean)?;
                me.check_settable(v)?;
                c.set_boolean(v, x);
            }
            me.commit(c)
        })
    }

    /// Every parameter of a model in its table range (as the setters enforce).
    pub(super) fn check_param_ranges(m: &mut M) -> Result<(), String> {
        for v in M::INFO.variables {
            if v.causality != Causality::Parameter {
                continue;
            }
            let x = match v.ty {
                Type::Real => m.get_real(v)?,
                Type::Integer => f64::from(m.get_integer(v)?),
                Type::Boolean => continue,
            };
            if !v.range.contains(x) {
                return Err(format!(
                    "parameter {} = {} is outside its allowed range {}",
                    v.name,
                    x,
                    v.range.describe()
                ));
            }
        }
        Ok(())
    }
}
