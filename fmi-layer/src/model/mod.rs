//! What the FMI layer needs from a model core: the [`Model`] trait and the variable-table types
//! ([`table`]).
//!
//! A model core (in its own crate) is plain data (parameters, inputs, continuous and discrete
//! states, caches) that implements [`Model`]. The FMI layer (`crate::fmi2`, `crate::fmi3`)
//! carries any such model: it owns the calling sequence, value-reference dispatch from the
//! table, status escalation, logging and FMU states, and asks the model only for physics.

pub mod substeps;
pub mod table;

use table::{ModelInfo, Variable};

/// The largest number of continuous Real inputs a model may have on the input fast path.
pub const MAX_INPUTS: usize = 4;

/// What the FMI layer needs from a model core. Errors are plain messages; the layer adds the
/// function name, logs them and escalates the status.
///
/// Contract: the layer has already checked that a value reference exists, has the right type,
/// may be set in the current state and is within its table range before calling a setter; the
/// setters only store. A model value that the layer copies and discards must leave no trace, so
/// every method works on `self` only (no interior mutability, no pointers).
pub trait Model: Copy + core::fmt::Debug + Send + 'static {
    /// The static description (variable table, units, states, event indicators).
    const INFO: &'static ModelInfo;
    /// The continuous Real inputs, in order (at most [`MAX_INPUTS`]).
    const INPUTS: &'static [u32];
    /// The size of the model's part of a serialized FMU state.
    const STATE_BYTES: usize;
    /// How the discrete states change in Co-Simulation, where the layer has no event mode: the
    /// end of FMI 3.0's refusal of `eventModeUsed = true` (name the model's own discrete states).
    const CS_DISCRETE_CHANGES: &'static str = "the discrete states change inside fmi3DoStep";

    /// The model with every variable at its start value.
    fn start() -> Self;

    // ---- variable access -------------------------------------------------------------------

    /// The value of a Real variable; outputs and calculated parameters are computed here (and
    /// may fail, e.g. on an inconsistent parameter set before initialization).
    fn get_real(&mut self, v: &Variable) -> Result<f64, String>;
    fn get_integer(&mut self, v: &Variable) -> Result<i32, String>;
    fn get_boolean(&mut self, v: &Variable) -> Result<bool, String>;
    fn set_real(&mut self, v: &Variable, x: f64);
    fn set_integer(&mut self, v: &Variable, x: i32);
    fn set_boolean(&mut self, v: &Variable, x: bool);

    /// The whole parameter set is consistent (the checks that involve several parameters).
    fn check_parameters(&mut self) -> Result<(), String>;
    /// The inputs and states are in the model's domain for the current parameters (which passed
    /// [`Model::check_parameters`]).
    fn check_inputs(&mut self) -> Result<(), String>;

    // ---- the input fast path -----------------------------------------------------------------

    /// The position of a value reference in [`Model::INPUTS`].
    #[inline]
    fn input_index(vr: u32) -> Option<usize> {
        Self::INPUTS.iter().position(|&i| i == vr)
    }
    /// The current values of [`Model::INPUTS`] (unused slots 0).
    fn inputs(&self) -> [f64; MAX_INPUTS];
    /// Sets all of [`Model::INPUTS`] at once if they are valid (finite and in the model's
    /// domain; the layer does not check them on this path) for the current (checked)
    /// parameters and returns `true`, with any change of a discrete state acknowledged (as
    /// [`Model::acknowledge_events`]: this path logs no events); `false` leaves the model
    /// unchanged and the layer takes the slow path with the call's own arguments, which reports
    /// why. No allocation. Deciding before any expensive call (the damper's `pow`) keeps the
    /// entry point from holding its arguments across it.
    fn try_set_inputs(&mut self, x: &[f64; MAX_INPUTS]) -> bool;

    /// The value of a Real output on the hot path, if it is cached for the current inputs
    /// (`None`, the default: the layer takes the general path). No allocation, no validation
    /// needed.
    #[inline]
    fn cached_real(&self, _vr: u32) -> Option<f64> {
        None
    }

    // ---- discrete states (the defaults: a model without any) -----------------------------------

    /// `true`: the discrete states follow the inputs at once (Co-Simulation, initialization);
    /// `false`: they are frozen between event updates (Model Exchange).
    fn set_discrete_tracking(&mut self, _on: bool) {}
    /// The event update of the discrete states from the current inputs (fmi2NewDiscreteStates).
    fn update_discrete(&mut self) {}
    /// Has a discrete state changed since the last [`Model::acknowledge_events`]?
    fn has_event(&self) -> bool {
        false
    }
    /// A message per change since the last acknowledgement (cold: only when logged).
    fn describe_events(&self, _time: f64) -> Vec<String> {
        Vec::new()
    }
    fn acknowledge_events(&mut self) {}

    /// The independent variable: called with the start time (fmi2SetupExperiment) and with
    /// every fmi2SetTime (Model Exchange); a model whose equations depend on time itself (a
    /// built-in excitation) keeps it and advances it in [`Model::step`]. The default ignores it.
    /// Must not allocate or panic (the FMI layer calls it on its hot path).
    #[inline(always)]
    fn set_time(&mut self, _t: f64) {}

    // ---- Co-Simulation ---------------------------------------------------------------------------

    /// Stores the derivative of `order` (1..=max_input_derivative_order) of input `v`, or
    /// refuses it (an input the model holds constant over a step): the message names the
    /// variable, the value and what is allowed; the layer adds the function.
    fn set_input_derivative(&mut self, v: &Variable, order: i32, x: f64) -> Result<(), String>;
    /// Advances the continuous states over `h` with the inputs held or following their derivatives.
    fn step(&mut self, h: f64) -> Result<(), String>;
    /// The cheap case of [`Model::step`], for the FMI layer's hot path: steps and returns `true`
    /// when that needs no work beyond a few operations (typically held inputs); returns `false`
    /// with nothing changed otherwise (then the layer calls `step`). Must not allocate or panic.
    fn try_step_held(&mut self, _h: f64) -> bool {
        false
    }
    /// The cheap case of [`Model::get_derivatives`] for the FMI layer's hot path (Model
    /// Exchange stages): writes the derivatives (`dx` has one slot per state) from cached values
    /// and returns `true`, or returns `false` (then the layer calls `get_derivatives`). Must not
    /// allocate or panic.
    fn try_get_derivatives(&self, _dx: &mut [f64]) -> bool {
        false
    }
    /// The cheap case of [`Model::get_event_indicators`], as [`Model::try_get_derivatives`].
    fn try_get_event_indicators(&self, _z: &mut [f64]) -> bool {
        false
    }
    /// The derivative of `order` of output `v` (Co-Simulation output derivatives).
    fn output_derivative(&mut self, v: &Variable, order: i32) -> Result<f64, String>;
    /// ∂(unknown)/∂(known): `unknown` an output or state derivative, `known` an input or state.
    fn partial(&mut self, unknown: &Variable, known: &Variable) -> Result<f64, String>;

    // ---- Model Exchange ----------------------------------------------------------------------------

    fn get_states(&self, x: &mut [f64]);
    fn set_states(&mut self, x: &[f64]) -> Result<(), String>;
    fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), String>;
    fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<(), String>;

    // ---- FMU state -------------------------------------------------------------------------------

    /// Appends exactly [`Model::STATE_BYTES`] bytes.
    fn encode(&self, out: &mut Vec<u8>);
    /// The model from [`Model::encode`]'s bytes (plain data; the layer checks ranges and domains).
    fn decode(b: &[u8]) -> Result<Self, String>;
}
