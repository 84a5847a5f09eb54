//! Co-Simulation of [`Instance`] (section 4): input and output derivatives, fmi2DoStep and its
//! hot path, the status functions.

use super::super::machine::{Func, Status};
use super::{Failure, Instance, HOT_STEP};
use crate::model::table::{Causality, Type};
use crate::model::Model;

impl<M: Model> Instance<M> {
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        vals: &[f64],
    ) -> Status {
        self.run_status(Func::SetRealInputDerivatives, |me| {
            let mut c = me.model;
            let max = M::INFO.max_input_derivative_order;
            for ((&vr, &order), &x) in vrs.iter().zip(orders).zip(vals) {
                let v = Self::variable(vr, Type::Real)?;
                if v.causality != Causality::Input {
                    return Err(Failure::error(format!(
                        "{} is not an input; derivatives can be set only for the inputs",
                        v.name
                    )));
                }
                if !(1..=max).contains(&order) {
                    return Err(Failure::error(format!(
                        "order {order} of the derivative of {} is outside the allowed range [1, {max}]",
                        v.name
                    )));
                }
                if !x.is_finite() {
                    return Err(Failure::error(format!(
                        "derivative of order {order} of {} = {x} must be finite",
                        v.name
                    )));
                }
                c.set_input_derivative(v, order, x)
                    .map_err(Failure::error)?;
            }
            me.model = c;
            Ok(Status::Ok)
        })
    }

    pub fn get_real_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        out: &mut [f64],
    ) -> Status {
        self.run_status(Func::GetRealOutputDerivatives, |me| {
            let mut vals = Vec::with_capacity(vrs.len());
            let max = M::INFO.max_output_derivative_order;
            let mut m = me.model;
            for (&vr, &order) in vrs.iter().zip(orders) {
                let v = Self::variable(vr, Type::Real)?;
                if v.causality != Causality::Output {
                    return Err(Failure::error(format!(
                        "{} is not an output; derivatives are available for the Real outputs only",
                        v.name
                    )));
                }
                if !(1..=max).contains(&order) {
                    return Err(Failure::error(format!(
                        "order {order} of the derivative of {} is outside the allowed range [1, {max}]",
                        v.name
                    )));
                }
                vals.push(m.output_derivative(v, order).map_err(Failure::error)?);
            }
            out.copy_from_slice(&vals);
            Ok(Status::Ok)
        })
    }

    /// The hot path of fmi2DoStep: FMI 2.0 Co-Simulation between steps, no call logging, the
    /// importer's time equal to the FMU's, no stop time, and a model that steps without work to
    /// report (held inputs). `false` sends the call to the general path, which makes the
    /// messages; nothing has changed then. Allocation-free and panic-free: the C entry point
    /// calls it outside its panic guard.
    #[inline(always)]
    pub fn try_do_step_hot(&mut self, t: f64, h: f64) -> bool {
        // FMI 2.0 Co-Simulation between steps, no stop time (`HOT_STEP`, see `hot_bits`).
        if self.hot & HOT_STEP == 0 {
            return false;
        }
        let end = t + h;
        // t equal to the FMU's (finite) time, h >= 0 (not NaN): end >= t, so `end < inf` is
        // `end.is_finite()` here.
        if t == self.time && h >= 0.0 && end < f64::INFINITY && self.model.try_step_held(h) {
            self.time = end;
            // Events are not logged here: only acknowledged.
            self.model.acknowledge_events();
            return true;
        }
        false
    }

    /// fmi2DoStep: the hot path, or the general path.
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        if self.try_do_step_hot(t, h) {
            return Status::Ok;
        }
        self.do_step_general(t, h)
    }

    #[inline(never)]
    fn do_step_general(&mut self, t: f64, h: f64) -> Status {
        self.run_status(Func::DoStep, |me| {
            let time = me.time;
            let tol = 1e-9 * t.abs().max(time.abs()).max(1.0);
            let end = t + h;
            let ok = t.is_finite()
                && h >= 0.0
                && end.is_finite()
                && (t - time).abs() <= tol
                && me.stop_time.is_none_or(|s| end <= s + tol);
            if !ok {
                return Err(me.step_error(t, h));
            }
            me.model.step(h).map_err(Failure::error)?;
            me.time = end;
            me.report_events();
            Ok(Status::Ok)
        })
    }

    #[cold]
    #[inline(never)]
    fn step_error(&self, t: f64, h: f64) -> Failure {
        let time = self.time;
        if !(t.is_finite() && h.is_finite() && h >= 0.0) {
            return Failure::error(format!(
                "currentCommunicationPoint = {t} and communicationStepSize = {h} must be finite, the step size >= 0"
            ));
        }
        let tol = 1e-9 * t.abs().max(time.abs()).max(1.0);
        if (t - time).abs() > tol {
            return Failure::error(format!(
                "currentCommunicationPoint = {t} s but the FMU is at t = {time} s"
            ));
        }
        if !(t + h).is_finite() {
            return Failure::error(format!(
                "the step from t = {t} s by {h} s overflows the time"
            ));
        }
        let stop = self.stop_time.unwrap_or(f64::INFINITY);
        Failure::error(format!(
            "the step would end at t = {} s, beyond stopTime = {stop} s",
            t + h
        ))
    }

    pub fn cancel_step(&mut self) -> Status {
        self.run_status(Func::CancelStep, |_| Ok(Status::Ok))
    }

    /// fmi2GetStatus(fmi2DoStepStatus) and fmi2GetStringStatus(fmi2PendingStatus) only make
    /// sense after fmi2Pending, which this FMU never returns: fmi2Discard, as the standard says
    /// for status information that is not available.
    pub fn get_status_unavailable(&mut self, func: Func, kind: &str) -> Status {
        self.run_status(func, |me| {
            let f = Failure::discard(format!(
                "status kind {kind} is not available: fmi2DoStep runs synchronously and never returns fmi2Pending"
            ));
            Ok(me.fail(func, f))
        })
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&mut self) -> Result<f64, Status> {
        self.run(Func::GetRealStatus, |me| Ok(me.time))
    }

    /// fmi2GetBooleanStatus(fmi2Terminated): the slave never asks to terminate.
    pub fn terminated_status(&mut self) -> Result<bool, Status> {
        self.run(Func::GetBooleanStatus, |_| Ok(false))
    }

    /// A status call with a kind outside the enum.
    pub fn bad_status_kind(&mut self, func: Func, kind: i64) -> Status {
        self.run_status(func, |_| {
            Err(Failure::error(format!(
                "unknown or unsupported status kind {kind} for this function"
            )))
        })
    }
}
