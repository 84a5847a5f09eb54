//! Model Exchange of [`Instance`] (section 3): event mode and continuous-time mode, fmi2SetTime,
//! the continuous states, derivatives and event indicators with their hot paths.

use super::super::machine::{Func, Mode, Status};
use super::{EventInfo, Failure, Instance, Res, HOT_CT};
use crate::model::Model;

impl<M: Model> Instance<M> {
    pub fn enter_event_mode(&mut self) -> Status {
        self.run_status(Func::EnterEventMode, |me| {
            me.set_mode(Mode::EventMode);
            Ok(Status::Ok)
        })
    }

    /// The event update: the discrete states take the values the inputs imply.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, Status> {
        self.run(Func::NewDiscreteStates, |me| {
            let mut c = me.model;
            c.update_discrete();
            c.check_inputs().map_err(Failure::error)?;
            me.model = c;
            me.report_events();
            Ok(EventInfo::default())
        })
    }

    pub fn enter_continuous_time_mode(&mut self) -> Status {
        self.run_status(Func::EnterContinuousTimeMode, |me| {
            me.set_mode(Mode::ContinuousTimeMode);
            Ok(Status::Ok)
        })
    }

    /// fmi2CompletedIntegratorStep: (enterEventMode, terminateSimulation); the FMU has no step
    /// events and never asks to terminate.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), Status> {
        self.run(Func::CompletedIntegratorStep, |_| Ok((false, false)))
    }

    /// The hot path of fmi2SetTime: continuous-time mode, no call logging, a finite time.
    /// `false` sends the call to the general path; nothing has changed then. Allocation-free
    /// and panic-free (the C entry point calls it outside its panic guard).
    #[inline(always)]
    pub fn try_set_time_hot(&mut self, t: f64) -> bool {
        if self.hot & HOT_CT != 0 && t.is_finite() {
            self.time = t;
            self.model.set_time(t);
            return true;
        }
        false
    }

    /// The hot paths of fmi2GetDerivatives and fmi2GetEventIndicators: continuous-time mode, no
    /// call logging, the model's array length, values the model has cached. `false` sends the
    /// call to the general path. Allocation-free and panic-free.
    #[inline(always)]
    pub fn try_get_derivatives_hot(&mut self, dx: &mut [f64]) -> bool {
        self.hot & HOT_CT != 0
            && dx.len() == M::INFO.states.len()
            && self.model.try_get_derivatives(dx)
    }

    /// See [`Instance::try_get_derivatives_hot`].
    #[inline(always)]
    pub fn try_get_event_indicators_hot(&mut self, z: &mut [f64]) -> bool {
        self.hot & HOT_CT != 0
            && z.len() == M::INFO.event_indicators
            && self.model.try_get_event_indicators(z)
    }

    #[inline]
    pub fn set_time(&mut self, t: f64) -> Status {
        self.run_status(Func::SetTime, |me| {
            if !t.is_finite() {
                return Err(Failure::error(format!("time = {t} must be finite")));
            }
            me.time = t;
            me.model.set_time(t);
            Ok(Status::Ok)
        })
    }

    #[cold]
    fn count_error(what: &str, n: usize, want: usize) -> Failure {
        let of = if what == "ni" {
            "event indicators (numberOfEventIndicators in modelDescription.xml)"
        } else {
            "continuous states (the <Derivatives> of modelDescription.xml)"
        };
        Failure::error(format!("{what} = {n}, but the model has {want} {of}"))
    }

    fn check_nx(n: usize) -> Res<()> {
        let want = M::INFO.states.len();
        if n == want {
            Ok(())
        } else {
            Err(Self::count_error("nx", n, want))
        }
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        self.run_status(Func::SetContinuousStates, |me| {
            Self::check_nx(x.len())?;
            let mut c = me.model;
            c.set_states(x).map_err(Failure::error)?;
            me.model = c;
            Ok(Status::Ok)
        })
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Status {
        self.run_status(Func::GetContinuousStates, |me| {
            Self::check_nx(x.len())?;
            me.model.get_states(x);
            Ok(Status::Ok)
        })
    }

    pub fn get_nominals(&mut self, x: &mut [f64]) -> Status {
        self.run_status(Func::GetNominalsOfContinuousStates, |_| {
            Self::check_nx(x.len())?;
            for (o, (_, nominal)) in x.iter_mut().zip(M::INFO.states) {
                *o = *nominal;
            }
            Ok(Status::Ok)
        })
    }

    #[inline]
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Status {
        self.run_status(Func::GetDerivatives, |me| {
            Self::check_nx(dx.len())?;
            me.model.get_derivatives(dx).map_err(Failure::error)?;
            Ok(Status::Ok)
        })
    }

    #[inline]
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Status {
        self.run_status(Func::GetEventIndicators, |me| {
            let want = M::INFO.event_indicators;
            if z.len() != want {
                return Err(Self::count_error("ni", z.len(), want));
            }
            me.model.get_event_indicators(z).map_err(Failure::error)?;
            Ok(Status::Ok)
        })
    }
}
