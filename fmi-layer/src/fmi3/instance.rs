//! The FMI 3.0 face of the generic instance: the few functions FMI 3.0 has and FMI 2.0 has not
//! (or has with other arguments), written over the same [`Instance`] as the FMI 2.0 layer. The
//! calling sequence is still checked in one place, [`Instance::check_state`], against the FMI
//! 3.0 masks of [`super::machine`] (an instance made with [`crate::fmi3::FMI3`] uses them), and
//! the physics, validation, setters, FMU states and logging are the FMI 2.0 layer's code.

use crate::fmi2::instance::{Failure, Instance};
use crate::fmi2::machine::{Func, Mode, Status};
use crate::model::table::{Causality, Indicator};
use crate::model::Model;

/// The capability flags of FMI 3.0 `<CoSimulation>` (each implemented; `hasEventMode` is
/// false: the discrete states change inside fmi3DoStep, which never asks for event handling).
pub const CS_CAPABILITIES: &[(&str, bool)] = &[
    ("needsExecutionTool", false),
    ("canBeInstantiatedOnlyOncePerProcess", false),
    ("canGetAndSetFMUState", true),
    ("canSerializeFMUState", true),
    ("providesDirectionalDerivatives", true),
    ("providesAdjointDerivatives", true),
    ("providesPerElementDependencies", false),
    ("providesIntermediateUpdate", false),
    ("providesEvaluateDiscreteStates", false),
    ("canHandleVariableCommunicationStepSize", true),
    ("canReturnEarlyAfterIntermediateUpdate", false),
    ("hasEventMode", false),
];

/// Why fmi3InstantiateCoSimulation refuses its arguments (`None`: it accepts them). Each reason
/// states the `<CoSimulation>` flag of [`CS_CAPABILITIES`] (as modelDescription.xml renders it)
/// that the request contradicts, and (event mode) how model `M`'s discrete states change instead
/// ([`Model::CS_DISCRETE_CHANGES`]).
pub fn co_simulation_refusal<M: Model>(
    event_mode_used: bool,
    n_required_intermediate: usize,
) -> Option<String> {
    if event_mode_used {
        Some(format!("eventModeUsed = true, but this FMU has no event mode in Co-Simulation (hasEventMode = false in modelDescription.xml): {}", M::CS_DISCRETE_CHANGES))
    } else if n_required_intermediate > 0 {
        Some(format!(
            "nRequiredIntermediateVariables = {n_required_intermediate}, but no variable has intermediateUpdate = true (providesIntermediateUpdate = false)"
        ))
    } else {
        None
    }
}

/// The capability flags of FMI 3.0 `<ModelExchange>`.
pub const ME_CAPABILITIES: &[(&str, bool)] = &[
    ("needsExecutionTool", false),
    ("canBeInstantiatedOnlyOncePerProcess", false),
    ("canGetAndSetFMUState", true),
    ("canSerializeFMUState", true),
    ("providesDirectionalDerivatives", true),
    ("providesAdjointDerivatives", true),
    ("providesPerElementDependencies", false),
    ("needsCompletedIntegratorStep", false),
    ("providesEvaluateDiscreteStates", false),
];

/// The instantiation token of model `M`'s FMI 3.0 FMU: like the FMI 2.0 GUID, a 128-bit
/// FNV-1a hash of the interface (variable table, event-indicator variables, capabilities).
pub fn instantiation_token<M: Model>() -> String {
    let mut extra = String::from("fmi3\n");
    for (name, on) in CS_CAPABILITIES {
        extra.push_str(&format!("cs.{name}={on}\n"));
    }
    for (name, on) in ME_CAPABILITIES {
        extra.push_str(&format!("me.{name}={on}\n"));
    }
    for z in M::INFO.indicators {
        extra.push_str(&format!(
            "z;{};{};{};{:?}\n",
            z.vr,
            z.name,
            z.unit.unwrap_or(""),
            z.depends_on
        ));
    }
    crate::model::table::guid_of(&crate::model::table::interface_text(M::INFO, &extra))
}

/// fmi3DependencyKind (the values of the C enum).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DependencyKind {
    Independent = 0,
    Constant = 1,
    Fixed = 2,
    Tunable = 3,
    Discrete = 4,
    Dependent = 5,
}

/// The value reference of the independent variable `time` (FMI 3.0 requires one); it is not
/// in the model's table, which starts at 1.
pub const TIME_VR: u32 = 0;

fn indicator<M: Model>(vr: u32) -> Option<(usize, &'static Indicator)> {
    M::INFO
        .indicators
        .iter()
        .enumerate()
        .find(|(_, z)| z.vr == vr)
}

impl<M: Model> Instance<M> {
    /// fmi3EnterInitializationMode: the experiment (FMI 2.0's fmi2SetupExperiment) and the
    /// change of state in one call; nothing changes on failure.
    pub fn enter_initialization_mode3(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        self.run_status(Func::EnterInitializationMode, |me| {
            me.apply_experiment(tolerance, start, stop)?;
            me.set_mode(Mode::InitializationMode);
            Ok(Status::Ok)
        })
    }

    /// fmi3GetFloat64: the table's Real variables, and the event indicators as variables.
    #[inline]
    pub fn get_float64(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        if !vrs
            .iter()
            .any(|&vr| vr == TIME_VR || indicator::<M>(vr).is_some())
        {
            return self.get_real(vrs, out);
        }
        self.run_status(Func::GetReal, |me| {
            let mut vals = Vec::with_capacity(vrs.len());
            let mut z = vec![0.0; M::INFO.event_indicators];
            let mut have_z = false;
            for &vr in vrs {
                match indicator::<M>(vr) {
                    Some((i, _)) => {
                        if !have_z {
                            me.model_mut()
                                .get_event_indicators(&mut z)
                                .map_err(Failure::error)?;
                            have_z = true;
                        }
                        vals.push(z[i]);
                    }
                    None if vr == TIME_VR => vals.push(me.time()),
                    None => vals.push(me.real_slow(vr)?),
                }
            }
            out.copy_from_slice(&vals);
            me.report_events();
            Ok(Status::Ok)
        })
    }

    /// fmi3SetFloat64: the event indicators are local variables and cannot be set.
    #[inline]
    pub fn set_float64(&mut self, vrs: &[u32], vals: &[f64]) -> Status {
        if vrs.contains(&TIME_VR) {
            return self.run_status(Func::SetReal, |_| {
                Err(Failure::error(format!(
                    "time (value reference {TIME_VR}) is the independent variable and cannot be set"
                )))
            });
        }
        if let Some((_, z)) = vrs.iter().find_map(|&vr| indicator::<M>(vr)) {
            let name = z.name;
            let vr = z.vr;
            return self.run_status(Func::SetReal, |_| {
                Err(Failure::error(format!(
                    "{name} (value reference {vr}) is a local variable (an event indicator) and cannot be set"
                )))
            });
        }
        self.set_real(vrs, vals)
    }

    /// A getter or setter of a type the model has no variables of: fmi3OK for no value
    /// references (nothing to do), fmi3Error naming the function otherwise.
    pub fn other_type(&mut self, func: Func, type_name: &str, vrs: &[u32]) -> Status {
        self.run_status(func, |_| match vrs.first() {
            None => Ok(Status::Ok),
            Some(vr) => Err(Failure::error(format!(
                "value reference {vr}: the model has no {type_name} variables (Float64, Int32 and Boolean only)"
            ))),
        })
    }

    /// A function of an FMI 3.0 feature this FMU does not support: fmi3Error with a message
    /// naming the function and why.
    #[cold]
    pub fn unsupported(&mut self, name: &'static str, why: &str) -> Status {
        self.fail(Func::Unsupported(name), Failure::error(why.to_string()))
    }

    /// The dependencies of an output, a state derivative or an event indicator: the inputs
    /// (and, for nothing here, states) it depends on directly, all of kind `dependent`.
    fn dependencies_of(vr: u32) -> Result<&'static [u32], Failure> {
        if let Some((_, z)) = indicator::<M>(vr) {
            return Ok(z.depends_on);
        }
        match M::INFO.lookup(vr) {
            Some(v) if v.causality == Causality::Output || v.derivative_of.is_some() => {
                Ok(v.depends_on)
            }
            Some(v) => Err(Failure::error(format!(
                "{} (value reference {vr}) is a {}; dependencies are defined for outputs, state derivatives and event indicators",
                v.name,
                v.causality.as_str()
            ))),
            None => Err(Failure::error(format!("unknown value reference {vr}"))),
        }
    }

    pub fn number_of_dependencies(&mut self, vr: u32) -> Result<usize, Status> {
        self.run(Func::GetNumberOfVariableDependencies, |_| {
            Self::dependencies_of(vr).map(|d| d.len())
        })
    }

    /// (independent value reference, kind) of each dependency; `n` must be their number.
    pub fn dependencies(
        &mut self,
        vr: u32,
        n: usize,
    ) -> Result<Vec<(u32, DependencyKind)>, Status> {
        self.run(Func::GetVariableDependencies, |_| {
            let d = Self::dependencies_of(vr)?;
            if d.len() != n {
                return Err(Failure::error(format!(
                    "nDependencies = {n}, but value reference {vr} has {} (fmi3GetNumberOfVariableDependencies)",
                    d.len()
                )));
            }
            Ok(d.iter().map(|&i| (i, DependencyKind::Dependent)).collect())
        })
    }

    /// fmi3GetAdjointDerivative: sensitivity_j = Σ_i seed_i ∂unknown_i/∂known_j.
    pub fn get_adjoint_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        self.run_status(Func::GetAdjointDerivative, |me| {
            Self::check_seeds(unknowns, seed)?;
            let jac = me.partials(unknowns, knowns)?;
            Self::contract(&jac, knowns, seed, true, out)?;
            Ok(Status::Ok)
        })
    }

    /// fmi3GetNumberOfContinuousStates / fmi3GetNumberOfEventIndicators.
    pub fn number_of(&mut self, func: Func) -> Result<usize, Status> {
        self.run(func, |_| {
            Ok(match func {
                Func::GetNumberOfEventIndicators => M::INFO.event_indicators,
                _ => M::INFO.states.len(),
            })
        })
    }

    /// fmi3DoStep: the step, and lastSuccessfulTime (the FMU's time after the call, also on
    /// failure). eventHandlingNeeded, terminateSimulation and earlyReturn are always false:
    /// no event mode, the FMU never asks to stop and never returns early.
    #[inline]
    pub fn do_step3(&mut self, t: f64, h: f64) -> (Status, f64) {
        let s = self.do_step(t, h);
        (s, self.time())
    }
}
