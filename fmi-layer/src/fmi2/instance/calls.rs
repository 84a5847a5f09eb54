//! The calling sequence and logging of [`Instance`]: the call wrapper ([`Instance::run`]: log
//! the call, check the state, run, escalate a failure), the log categories, and the lifecycle
//! functions (fmi2SetDebugLogging, fmi2SetupExperiment, initialization, fmi2Terminate,
//! fmi2Reset, fmi2FreeInstance).

use super::super::machine::{Func, Kind, Mode, Status};
use super::{debug_bits, log_categories, Category, Failure, Instance, Res};
use crate::model::Model;

impl<M: Model> Instance<M> {
    // ---- logging and the call wrapper --------------------------------------------------

    pub fn log(&self, status: Status, cat: Category, message: &str) {
        if self.log_mask & cat.bit::<M>() == 0 {
            return;
        }
        if let Some(l) = &self.logger {
            l.log(&self.name, status, cat.name::<M>(), message);
        }
    }

    /// Logs a failure of `func` and escalates the state: fmi2Error → Error, fmi2Fatal → Fatal.
    #[cold]
    #[inline(never)]
    pub fn fail(&mut self, func: Func, f: Failure) -> Status {
        let cat = match f.status {
            Status::Fatal => Category::StatusFatal,
            Status::Error => Category::StatusError,
            _ => Category::StatusWarning,
        };
        self.log(
            f.status,
            cat,
            &format!("{}: {}", func.name_in(self.std), f.message),
        );
        match f.status {
            Status::Fatal => self.set_mode(Mode::Fatal),
            Status::Error if self.mode != Mode::Fatal => self.set_mode(Mode::Error),
            _ => {}
        }
        f.status
    }

    #[cold]
    fn warn(&self, func: Func, message: &str) -> Status {
        self.log(
            Status::Warning,
            Category::StatusWarning,
            &format!("{}: {}", func.name_in(self.std), message),
        );
        Status::Warning
    }

    /// The one place where the calling sequence is enforced.
    #[inline]
    pub fn check_state(&self, func: Func) -> Res<()> {
        if func.allowed_in(self.std, self.kind) & self.mode.bit() != 0 {
            Ok(())
        } else {
            Err(self.state_error(func))
        }
    }

    #[cold]
    #[inline(never)]
    fn state_error(&self, func: Func) -> Failure {
        match func.interface() {
            Some(k) if k != self.kind => Failure::error(format!(
                "is a {} function, but this instance was instantiated for {}; use the {} interface",
                k.name(),
                self.kind.name(),
                self.kind.name()
            )),
            _ => Failure::error(format!(
                "not allowed in state {:?} (illegal call sequence)",
                self.mode
            )),
        }
    }

    #[inline(always)]
    fn log_call(&self, func: Func) {
        if self.log_mask & Category::Calls.bit::<M>() != 0 {
            self.log(Status::Ok, Category::Calls, func.name_in(self.std));
        }
    }

    #[inline]
    pub(crate) fn run<T>(
        &mut self,
        func: Func,
        body: impl FnOnce(&mut Self) -> Res<T>,
    ) -> Result<T, Status> {
        self.log_call(func);
        let r = self.check_state(func).and_then(|()| body(self));
        r.map_err(|f| self.fail(func, f))
    }

    #[inline]
    pub(crate) fn run_status(
        &mut self,
        func: Func,
        body: impl FnOnce(&mut Self) -> Res<Status>,
    ) -> Status {
        self.run(func, body).unwrap_or_else(|s| s)
    }

    /// Logs the model's events (discrete-state changes) since the last report.
    #[inline]
    pub(crate) fn report_events(&mut self) {
        if self.model.has_event() {
            if M::INFO.log_categories.is_empty()
                || self.log_mask & Category::Model(0).bit::<M>() == 0
            {
                // Not logged: only remember that the change was seen.
                self.model.acknowledge_events();
            } else {
                self.report_events_cold();
            }
        }
    }

    #[cold]
    #[inline(never)]
    fn report_events_cold(&mut self) {
        let cat = Category::Model(0);
        if !M::INFO.log_categories.is_empty()
            && self.log_mask & cat.bit::<M>() != 0
            && self.logger.is_some()
        {
            for m in self.model.describe_events(self.time) {
                self.log(Status::Ok, cat, &m);
            }
        }
        self.model.acknowledge_events();
    }

    // ---- lifecycle ------------------------------------------------------------------------

    pub fn set_debug_logging(&mut self, on: bool, categories: &[Option<String>]) -> Status {
        let status = self.run_status(Func::SetDebugLogging, |me| {
            let mut status = Status::Ok;
            let all = log_categories::<M>();
            let every = (1u32 << (all.len() - 1)) - 1;
            let mut set = |mask: u32| {
                if on {
                    me.log_mask |= mask
                } else {
                    me.log_mask &= !mask
                }
            };
            if categories.is_empty() {
                set(debug_bits::<M>());
                return Ok(status);
            }
            let mut unknown = Vec::new();
            for c in categories {
                match c.as_deref() {
                    Some("logAll") => set(every),
                    Some(name) => match all[..all.len() - 1].iter().position(|(n, _)| *n == name) {
                        Some(i) => set(1 << i),
                        None => unknown.push(name.to_string()),
                    },
                    None => unknown.push("NULL".into()),
                }
            }
            if !unknown.is_empty() {
                let known: Vec<&str> = all.iter().map(|(n, _)| *n).collect();
                status = me.warn(
                    Func::SetDebugLogging,
                    &format!(
                        "unknown log categories {unknown:?} ignored; allowed: {}",
                        known.join(", ")
                    ),
                );
            }
            Ok(status)
        });
        // The log mask may have changed: the hot paths serve no call that is to be logged.
        self.refresh_hot();
        status
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        self.run_status(Func::SetupExperiment, |me| {
            me.apply_experiment(tolerance, start, stop)?;
            Ok(Status::Ok)
        })
    }

    /// Checks and stores the experiment (fmi2SetupExperiment; FMI 3.0: the arguments of
    /// fmi3EnterInitializationMode).
    pub(crate) fn apply_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Res<()> {
        {
            let me = self;
            if !start.is_finite() {
                return Err(Failure::error(format!(
                    "startTime = {start} must be finite"
                )));
            }
            if let Some(stop) = stop {
                if !(stop.is_finite() && stop >= start) {
                    return Err(Failure::error(format!(
                        "stopTime = {stop} must be finite and >= startTime = {start}"
                    )));
                }
            }
            if let Some(t) = tolerance {
                if !(t.is_finite() && t > 0.0) {
                    return Err(Failure::error(format!(
                        "tolerance = {t} must be finite and > 0"
                    )));
                }
            }
            me.time = start;
            me.model.set_time(start);
            me.set_stop_time(stop);
            Ok(())
        }
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        self.run_status(Func::EnterInitializationMode, |me| {
            me.set_mode(Mode::InitializationMode);
            Ok(Status::Ok)
        })
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        self.run_status(Func::ExitInitializationMode, |me| {
            let mut c = me.model;
            c.set_discrete_tracking(true);
            c.check_parameters().map_err(Failure::error)?;
            c.check_inputs().map_err(Failure::error)?;
            if me.kind == Kind::ModelExchange {
                // From here on the discrete states change only at event updates.
                c.set_discrete_tracking(false);
                c.check_inputs().map_err(Failure::error)?;
            }
            me.model = c;
            me.report_events();
            me.set_mode(match me.kind {
                Kind::CoSimulation => Mode::StepComplete,
                Kind::ModelExchange => Mode::EventMode,
            });
            Ok(Status::Ok)
        })
    }

    pub fn terminate(&mut self) -> Status {
        self.run_status(Func::Terminate, |me| {
            me.set_mode(Mode::Terminated);
            Ok(Status::Ok)
        })
    }

    pub fn reset(&mut self) -> Status {
        self.run_status(Func::Reset, |me| {
            me.model = M::start();
            me.model.set_discrete_tracking(true);
            me.time = 0.0;
            me.set_stop_time(None);
            me.set_mode(Mode::Instantiated);
            Ok(Status::Ok)
        })
    }

    /// Called by fmi2FreeInstance / fmi3FreeInstance before the instance is dropped (logs the
    /// call).
    pub fn free(&mut self) {
        self.log_call(Func::FreeInstance);
    }
}
