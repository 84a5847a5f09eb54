//! Fixtures of the FMI 3.0 unit tests by what they check (`instantiation.rs`, `variables.rs`,
//! `input_checks.rs`): FMI 3.0 instances of the damper with a logger that collects the messages,
//! the table's start values, and the paper's constants of eqs. (3), (10), (15).

use crate::model::damper::variables::Vr;
use crate::model::damper::Damper;
use fmi_layer::fmi2::instance::{Instance as Inst, Logger};
use fmi_layer::fmi2::machine::{Kind, Status};
use fmi_layer::model::table::Start;
use fmi_layer::model::Model;
use std::sync::{Arc, Mutex};

pub type Instance = Inst<Damper>;

#[derive(Clone, Default)]
pub struct Collect(pub Arc<Mutex<Vec<String>>>);

impl Logger for Collect {
    fn log(&self, _name: &str, _status: Status, _category: &str, message: &str) {
        self.0.lock().unwrap().push(message.into());
    }
}

impl Collect {
    pub fn last(&self) -> String {
        self.0.lock().unwrap().last().cloned().unwrap_or_default()
    }
}

pub fn new3(kind: Kind) -> (Instance, Collect) {
    let log = Collect::default();
    let i = fmi_layer::fmi3::new_instance("t", kind, Some(Box::new(log.clone())), false, None);
    (i, log)
}

/// The table's start value of a Real or Integer parameter (the experiment's parameters).
pub fn start(vr: Vr) -> f64 {
    match Damper::INFO.lookup(vr as u32).unwrap().start {
        Some(Start::Real(x)) => x,
        Some(Start::Integer(n)) => f64::from(n),
        _ => unreachable!("{vr:?} has no numeric start"),
    }
}

/// The constants of eqs. (3), (10), (15) for the parameters `par` gives: (lambda, alpha, c,
/// p12_limit).
pub fn paper_constants_of(par: impl Fn(Vr) -> f64) -> (f64, f64, f64, f64) {
    let (cd1, cd2, n) = (par(Vr::Cd1), par(Vr::Cd2), par(Vr::N));
    let (a1, a2, ap, ar) = (par(Vr::A1), par(Vr::A2), par(Vr::AP), par(Vr::AR));
    // eq. (10): lambda = p32/p12, alpha = A_P + lambda*A_R
    let lambda = (cd1 / cd2).powi(2) * (n * a1 / a2).powi(2) * (ar / ap).powi(2);
    let alpha = ap + lambda * ar;
    // eq. (3): p12 = c*v|v| with c = rho/(2 n^2 Cd1^2) (A_P/a1)^2
    let c = par(Vr::Rho) / (2.0 * n * n * cd1 * cd1) * (ap / a1).powi(2);
    // eq. (15): (p12)_o = nu*k*X_i/alpha
    let limit = par(Vr::Nu) * par(Vr::K) * par(Vr::XI) / alpha;
    (lambda, alpha, c, limit)
}
