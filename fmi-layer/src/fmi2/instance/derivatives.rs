//! Directional derivatives of [`Instance`] (section 2.1.9): the partial derivatives of the
//! unknowns with respect to the knowns, contracted with the seed vector.

use super::super::machine::{Func, Kind, Status};
use super::{Failure, Instance, Res};
use crate::model::table::{Causality, Type, Variable};
use crate::model::Model;

impl<M: Model> Instance<M> {
    /// The partial derivatives ∂unknown_i/∂known_j (row-major, `unknowns.len()` rows), after
    /// checking that the knowns are inputs (Model Exchange: or continuous states) and the
    /// unknowns Real outputs or state derivatives. Shared by the directional (FMI 2.0 and 3.0)
    /// and adjoint (FMI 3.0) derivatives.
    pub(crate) fn partials(&mut self, unknowns: &[u32], knowns: &[u32]) -> Res<Vec<f64>> {
        let me = self;
        let mut kv: Vec<&'static Variable> = Vec::with_capacity(knowns.len());
        for &vr in knowns {
            let v = Self::variable(vr, Type::Real)?;
            let is_state = M::INFO.states.iter().any(|(s, _)| *s == v.vr);
            let allowed =
                v.causality == Causality::Input || (is_state && me.kind == Kind::ModelExchange);
            if !allowed {
                return Err(Failure::error(format!(
                    "known {} is not an input{}; the knowns must be inputs{}",
                    v.name,
                    if me.kind == Kind::ModelExchange {
                        " or a continuous state"
                    } else {
                        ""
                    },
                    if me.kind == Kind::ModelExchange {
                        " or continuous states"
                    } else {
                        ""
                    }
                )));
            }
            kv.push(v);
        }
        let mut jac = Vec::with_capacity(unknowns.len() * knowns.len());
        let mut m = me.model;
        for &vr in unknowns {
            let v = Self::variable(vr, Type::Real)?;
            if v.causality != Causality::Output && v.derivative_of.is_none() {
                return Err(Failure::error(format!(
                    "unknown {} is not an output; the unknowns must be Real outputs or state derivatives",
                    v.name
                )));
            }
            for k in &kv {
                jac.push(m.partial(v, k).map_err(Failure::error)?);
            }
        }
        Ok(jac)
    }

    /// Checks that seeds are finite.
    pub(crate) fn check_seeds(vrs: &[u32], seeds: &[f64]) -> Res<()> {
        for (&vr, &x) in vrs.iter().zip(seeds) {
            if !x.is_finite() {
                let name = M::INFO.lookup(vr).map(|v| v.name).unwrap_or("?");
                return Err(Failure::error(format!(
                    "seed for {name} (value reference {vr}) = {x} must be finite"
                )));
            }
        }
        Ok(())
    }

    /// Σ_j jac[i][j]·seed[j] into `out`, refusing overflow (nothing is written on failure).
    /// Public for the layer's unit tests, which run in a model crate.
    pub fn contract(
        jac: &[f64],
        rows: &[u32],
        seed: &[f64],
        transpose: bool,
        out: &mut [f64],
    ) -> Res<()> {
        let (nr, nc) = if transpose {
            (out.len(), seed.len())
        } else {
            (rows.len(), seed.len())
        };
        let mut vals = Vec::with_capacity(nr);
        for i in 0..nr {
            let mut x = 0.0;
            for (j, s) in seed.iter().enumerate().take(nc) {
                let p = if transpose {
                    jac[j * nr + i]
                } else {
                    jac[i * nc + j]
                };
                x = if j == 0 { p * s } else { x + p * s };
            }
            if !x.is_finite() {
                return Err(Failure::error(format!(
                    "the derivative (row {i}) overflows for the seeds given"
                )));
            }
            vals.push(x);
        }
        out.copy_from_slice(&vals);
        Ok(())
    }

    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dknown: &[f64],
        out: &mut [f64],
    ) -> Status {
        self.run_status(Func::GetDirectionalDerivative, |me| {
            Self::check_seeds(knowns, dknown)?;
            let jac = me.partials(unknowns, knowns)?;
            Self::contract(&jac, unknowns, dknown, false, out)?;
            Ok(Status::Ok)
        })
    }
}
