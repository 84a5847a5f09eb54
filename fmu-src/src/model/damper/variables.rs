//! The damper's variable table: the single source of truth for value references, names, units,
//! starts, ranges and dependencies. The FMI layer dispatches on it and `modelDescription/`
//! renders the XML and the HTML documentation from it.

use super::physics::Params;
use fmi_layer::model::table::{
    build_index, Causality, ModelInfo, Range, Start, Type, Unit, Variability, Variable,
};

/// Value references. Stable: other tools and scripts depend on them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum Vr {
    SRel = 1,
    VRel = 2,
    UOrifice = 3,
    F = 10,
    FGas = 11,
    FDamp = 12,
    P12 = 13,
    P32 = 14,
    P30 = 15,
    Beta = 16,
    Valve = 17,
    LossPower = 18,
    Energy = 19,
    FRod = 20,
    FFric = 21,
    FStop = 22,
    Rho = 100,
    Cd1 = 101,
    Cd2 = 102,
    AP = 103,
    AR = 104,
    A1 = 105,
    A2 = 106,
    Gamma = 107,
    V0 = 108,
    P0 = 109,
    N = 110,
    Relief = 111,
    ReliefSplit = 116,
    Nu = 112,
    K = 113,
    M = 114,
    XI = 115,
    ReliefSetting = 120,
    PReliefRebound = 121,
    PReliefCompression = 122,
    FReliefRebound = 123,
    FReliefCompression = 124,
    A1ScaleRebound = 125,
    A1ScaleCompression = 126,
    A2ScaleRebound = 127,
    A2ScaleCompression = 128,
    ClsRebound = 130,
    ClsCompression = 131,
    ChsRebound = 132,
    ChsCompression = 133,
    FFriction = 134,
    VFriction = 135,
    Stops = 140,
    SReboundStop = 141,
    SBumpStop = 142,
    KStop = 143,
    K3Stop = 144,
    Lambda = 200,
    Alpha = 201,
    P12Limit = 202,
    FPreload = 203,
    LambdaCompression = 210,
    AlphaCompression = 211,
    P12LimitCompression = 212,
}

const D: Params = Params::DEFAULT;

const fn input(
    vr: Vr,
    name: &'static str,
    unit: &'static str,
    description: &'static str,
) -> Variable {
    Variable {
        vr: vr as u32,
        name,
        causality: Causality::Input,
        variability: Variability::Continuous,
        ty: Type::Real,
        unit: Some(unit),
        start: Some(Start::Real(0.0)),
        range: Range::Finite,
        depends_on: &[],
        derivative_of: None,
        description,
    }
}

const fn output(
    vr: Vr,
    name: &'static str,
    unit: &'static str,
    depends_on: &'static [u32],
    description: &'static str,
) -> Variable {
    Variable {
        vr: vr as u32,
        name,
        causality: Causality::Output,
        variability: Variability::Continuous,
        ty: Type::Real,
        unit: Some(unit),
        start: None,
        range: Range::Finite,
        depends_on,
        derivative_of: None,
        description,
    }
}

const fn param(
    vr: Vr,
    name: &'static str,
    unit: &'static str,
    start: f64,
    range: Range,
    description: &'static str,
) -> Variable {
    Variable {
        vr: vr as u32,
        name,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        ty: Type::Real,
        unit: Some(unit),
        start: Some(Start::Real(start)),
        range,
        depends_on: &[],
        derivative_of: None,
        description,
    }
}

const fn calculated(
    vr: Vr,
    name: &'static str,
    unit: &'static str,
    description: &'static str,
) -> Variable {
    Variable {
        vr: vr as u32,
        name,
        causality: Causality::CalculatedParameter,
        variability: Variability::Fixed,
        ty: Type::Real,
        unit: Some(unit),
        start: None,
        range: Range::Finite,
        depends_on: &[],
        derivative_of: None,
        description,
    }
}

use Vr::*;
const S: u32 = SRel as u32;
const V: u32 = VRel as u32;
const U: u32 = UOrifice as u32;

/// The model variables, in the order of modelDescription.xml (their 1-based index is their place here).
pub const VARIABLES: &[Variable] = &[
    input(SRel, "s_rel", "m", "Relative displacement z = x - x1 (sprung minus unsprung); extension > 0"),
    input(VRel, "v_rel", "m/s", "Relative velocity dz/dt; extension > 0"),
    Variable {
        start: Some(Start::Real(1.0)),
        range: Range::Between(super::physics::U_ORIFICE_MIN, super::physics::U_ORIFICE_MAX),
        ..input(UOrifice, "u_orifice", "1", "Control input of a semi-active damper (docs/model.md D18): scales the piston orifice area in both directions, a1*a1_scale_d*u_orifice; 1 = the passive damper (the start), < 1 damps harder, > 1 softer; in [0.05, 2]; held constant over a communication step (no input derivatives)")
    },
    output(F, "f", "N", &[S, V, U], "Total damper force f_D = f_gas + f_damp, eq. (6) (+ f_fric with seal friction, D16, + f_stop with end stops, D17), measured from static equilibrium (the static gas preload p0*A_R is not included, docs/model.md D11); acts as -f on the sprung mass, +f on the unsprung mass"),
    output(FGas, "f_gas", "N", &[S], "Gas-spring force f_a = -p30*A_R, eqs. (5), (7); 0 at s_rel = 0"),
    output(FDamp, "f_damp", "N", &[V, U], "Damping force f_d = alpha*p12, eq. (8), limited by the relief valves, eq. (11)"),
    output(P12, "p12", "Pa", &[V, U], "Pressure differential across the piston after relief limiting, eqs. (3), (11)"),
    output(P32, "p32", "Pa", &[V, U], "Pressure differential across the foot orifice, lambda*p12, eqs. (4), (10)"),
    output(P30, "p30", "Pa", &[S], "Gas-column pressure differential, eq. (5)"),
    output(Beta, "beta", "1", &[V, U], "Damping parameter f_damp/(2*sqrt(m*k)*v_rel), eqs. (12)-(14); 0 at v_rel = 0"),
    Variable {
        vr: Valve as u32,
        name: "valve",
        causality: Causality::Output,
        variability: Variability::Discrete,
        ty: Type::Integer,
        unit: None,
        start: None,
        range: Range::Finite,
        depends_on: &[V, U],
        derivative_of: None,
        description: "Relief valve: -1 compression relief open, 0 closed, +1 rebound relief open",
    },
    Variable {
        derivative_of: Some(Energy as u32),
        ..output(LossPower, "lossPower", "W", &[V, U], "Dissipated power (f_damp + f_fric)*v_rel; the time derivative of energy")
    },
    Variable {
        start: Some(Start::Real(0.0)),
        // The continuous state itself: an output that is a state depends on that state (FMI 2.0
        // and 3.0: the knowns of an output are the inputs, the continuous states and time).
        ..output(Energy, "energy", "J", &[Energy as u32], "Dissipated energy, the integral of lossPower over time (a continuous state in Model Exchange)")
    },
    output(FRod, "f_rod", "N", &[S, V, U], "Absolute rod force f - f_preload, the static gas preload included (in the sign convention of f: acts as -f_rod on the sprung mass)"),
    output(FFric, "f_fric", "N", &[V], "Seal friction F_friction*tanh(v_rel/v_friction), part of f and of lossPower (docs/model.md D16); 0 with F_friction = 0 (the default)"),
    output(FStop, "f_stop", "N", &[S], "End-stop force k_stop*delta + k3_stop*delta^3 on the rebound stop (delta = s_rel - s_rebound_stop > 0), -(k_stop*delta + k3_stop*delta^3) on the bump stop (delta = -s_rel - s_bump_stop > 0), part of f, not of lossPower (docs/model.md D17); 0 with stops = false (the default)"),
    param(Rho, "rho", "kg/m3", D.rho, Range::Positive, "Density of the hydraulic fluid (> 0; the declared min 0 is excluded)"),
    param(Cd1, "Cd1", "1", D.cd1, Range::UnitInterval, "Discharge coefficient of the piston orifices, in (0, 1] (the declared min 0 is excluded)"),
    param(Cd2, "Cd2", "1", D.cd2, Range::UnitInterval, "Discharge coefficient of the cylinder (foot) orifice, in (0, 1] (the declared min 0 is excluded)"),
    param(AP, "A_P", "m2", D.a_p, Range::Positive, "Piston area (> A_R > 0; the declared min 0 is excluded)"),
    param(AR, "A_R", "m2", D.a_r, Range::Positive, "Rod cross-section area (0 < A_R < A_P; the declared min 0 is excluded)"),
    param(A1, "a1", "m2", D.a1, Range::Positive, "Area of one piston orifice (> 0; the declared min 0 is excluded)"),
    param(A2, "a2", "m2", D.a2, Range::Positive, "Area of the cylinder (foot) orifice (> 0; the declared min 0 is excluded)"),
    param(Gamma, "gamma", "1", D.gamma, Range::AtLeast(1.0), "Polytropic exponent of the gas (>= 1)"),
    param(V0, "V0", "m3", D.v0, Range::Positive, "Gas volume at static equilibrium (> 0; the declared min 0 is excluded)"),
    param(P0, "p0", "Pa", D.p0, Range::Positive, "Gas pressure at static equilibrium (> 0; the declared min 0 is excluded)"),
    Variable {
        vr: N as u32,
        name: "n",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        ty: Type::Integer,
        unit: None,
        start: Some(Start::Integer(D.n)),
        range: Range::AtLeast(1.0),
        depends_on: &[],
        derivative_of: None,
        description: "Number of piston orifices (>= 1)",
    },
    Variable {
        vr: Relief as u32,
        name: "relief",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        ty: Type::Boolean,
        unit: None,
        start: Some(Start::Boolean(D.relief)),
        range: Range::Finite,
        depends_on: &[],
        derivative_of: None,
        description: "true: modified damper with pressure-relief valves, eq. (11); false: conventional damper",
    },
    Variable {
        vr: ReliefSplit as u32,
        name: "reliefSplit",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        ty: Type::Boolean,
        unit: None,
        start: Some(Start::Boolean(D.relief_split)),
        range: Range::Finite,
        depends_on: &[],
        derivative_of: None,
        description: "docs/model.md D7: true = the relief valves bypass the piston only (f_damp = A_P*p12 + A_R*p32 with p32 from the unlimited flow); false = the paper's eq. (11), which caps alpha*p12",
    },
    Variable {
        variability: Variability::Tunable,
        ..param(Nu, "nu", "1", D.nu, Range::Positive, "Pressure limiting factor of eq. (15) (> 0; the declared min 0 is excluded); tunable: may change between steps (Co-Simulation) and in event mode (Model Exchange)")
    },
    param(K, "k", "N/m", D.k, Range::Positive, "Stiffness in eqs. (12), (15): the SDOF/suspension spring k_s by default (docs/model.md D6) (> 0; the declared min 0 is excluded)"),
    param(M, "m", "kg", D.m, Range::Positive, "Mass in eq. (12): the SDOF/sprung mass m_s by default (docs/model.md D6) (> 0; the declared min 0 is excluded)"),
    Variable {
        variability: Variability::Tunable,
        ..param(XI, "X_i", "m", D.x_i, Range::Positive, "Excitation amplitude in eq. (15) (> 0; the declared min 0 is excluded); tunable like nu")
    },
    Variable {
        vr: ReliefSetting as u32,
        name: "reliefSetting",
        causality: Causality::Parameter,
        variability: Variability::Tunable,
        ty: Type::Integer,
        unit: None,
        start: Some(Start::Integer(D.relief_setting)),
        range: Range::Between(1.0, 3.0),
        depends_on: &[],
        derivative_of: None,
        description: "How the relief limits (p12)_o are set, per direction (docs/model.md D15): 1 = nu*k*X_i/alpha_d, eq. (15); 2 = the opening pressures p_relief_rebound/p_relief_compression; 3 = the opening forces F_relief_rebound/F_relief_compression; tunable like nu",
    },
    Variable {
        variability: Variability::Tunable,
        ..param(PReliefRebound, "p_relief_rebound", "Pa", D.p_relief_rebound, Range::Positive, "With reliefSetting = 2: opening pressure (p12)_o of the rebound relief valve (v_rel > 0), the pressure differential across the piston at which it opens (> 0; the declared min 0 is excluded); tunable")
    },
    Variable {
        variability: Variability::Tunable,
        ..param(PReliefCompression, "p_relief_compression", "Pa", D.p_relief_compression, Range::Positive, "With reliefSetting = 2: opening pressure (p12)_o of the compression relief valve (v_rel < 0), as a magnitude (> 0; the declared min 0 is excluded); tunable")
    },
    Variable {
        variability: Variability::Tunable,
        ..param(FReliefRebound, "F_relief_rebound", "N", D.f_relief_rebound, Range::Positive, "With reliefSetting = 3: damping force f_damp at which the rebound relief valve opens, alpha_rebound*(p12)_o (the whole f_damp is capped at it with reliefSplit = false; with reliefSplit = true f_damp keeps rising above it through the foot orifice) (> 0; the declared min 0 is excluded); tunable")
    },
    Variable {
        variability: Variability::Tunable,
        ..param(FReliefCompression, "F_relief_compression", "N", D.f_relief_compression, Range::Positive, "With reliefSetting = 3: magnitude of the damping force f_damp at which the compression relief valve opens, alpha_compression*(p12)_o (f_damp is then -F_relief_compression; capped or rising as for F_relief_rebound) (> 0; the declared min 0 is excluded); tunable")
    },
    param(A1ScaleRebound, "a1_scale_rebound", "1", D.a1_scale_rebound, Range::Positive, "Flow-area scale of the piston orifices in rebound (v_rel > 0): each passes the flow through a1*a1_scale_rebound, e.g. a check valve that opens more holes (> 0; the declared min 0 is excluded)"),
    param(A1ScaleCompression, "a1_scale_compression", "1", D.a1_scale_compression, Range::Positive, "Flow-area scale of the piston orifices in compression (v_rel < 0): area a1*a1_scale_compression (> 0; the declared min 0 is excluded)"),
    param(A2ScaleRebound, "a2_scale_rebound", "1", D.a2_scale_rebound, Range::Positive, "Flow-area scale of the foot orifice in rebound (v_rel > 0): area a2*a2_scale_rebound (> 0; the declared min 0 is excluded)"),
    param(A2ScaleCompression, "a2_scale_compression", "1", D.a2_scale_compression, Range::Positive, "Flow-area scale of the foot orifice in compression (v_rel < 0): area a2*a2_scale_compression (> 0; the declared min 0 is excluded)"),
    param(ClsRebound, "c_ls_rebound", "N.s/m", D.c_ls_rebound, Range::AtLeast(0.0), "Low-speed (laminar) damping in rebound (v_rel > 0): p12 before relief is c*v_rel*|v_rel| + (c_ls_rebound/alpha)*v_rel, so the slope of f_damp at v_rel -> 0+ is c_ls_rebound; moves the valve opening to the root of the quadratic (docs/model.md D16) (>= 0; 0 = off, the default)"),
    param(ClsCompression, "c_ls_compression", "N.s/m", D.c_ls_compression, Range::AtLeast(0.0), "Low-speed (laminar) damping in compression (v_rel < 0), as c_ls_rebound (>= 0; 0 = off, the default)"),
    param(ChsRebound, "c_hs_rebound", "N.s/m", D.c_hs_rebound, Range::AtLeast(0.0), "Blow-off slope in rebound: above the valve opening the relieved force rises with slope c_hs_rebound instead of staying flat (p12 = p12_limit + (c_hs/A_P)*(|v_rel| - v_open) with reliefSplit = true, (c_hs/alpha) with false; docs/model.md D16) (>= 0, at most the closed-valve slope at the opening; 0 = off, the default)"),
    param(ChsCompression, "c_hs_compression", "N.s/m", D.c_hs_compression, Range::AtLeast(0.0), "Blow-off slope in compression, as c_hs_rebound (>= 0, at most the closed-valve slope at the opening; 0 = off, the default)"),
    param(FFriction, "F_friction", "N", D.f_friction, Range::AtLeast(0.0), "Seal friction force: f_fric = F_friction*tanh(v_rel/v_friction), part of f and of lossPower (docs/model.md D16) (>= 0; 0 = off, the default)"),
    param(VFriction, "v_friction", "m/s", D.v_friction, Range::Positive, "Velocity scale of the seal friction's tanh (> 0; the declared min 0 is excluded)"),
    Variable {
        vr: Stops as u32,
        name: "stops",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        ty: Type::Boolean,
        unit: None,
        start: Some(Start::Boolean(D.stops)),
        range: Range::Finite,
        depends_on: &[],
        derivative_of: None,
        description: "End stops (docs/model.md D17): true adds f_stop where s_rel passes the free travel s_rebound_stop (extension) or s_bump_stop (compression) (contacts are state events in Model Exchange); false (the default): none",
    },
    param(SReboundStop, "s_rebound_stop", "m", D.s_rebound_stop, Range::Positive, "Free travel from static equilibrium to the rebound stop: contact at s_rel >= s_rebound_stop (> 0; the declared min 0 is excluded)"),
    param(SBumpStop, "s_bump_stop", "m", D.s_bump_stop, Range::Positive, "Free travel from static equilibrium to the bump stop: contact at s_rel <= -s_bump_stop (> 0; the declared min 0 is excluded)"),
    param(KStop, "k_stop", "N/m", D.k_stop, Range::AtLeast(0.0), "Linear stiffness of the end stops (>= 0)"),
    param(K3Stop, "k3_stop", "N/m3", D.k3_stop, Range::AtLeast(0.0), "Cubic stiffness of the end stops (>= 0)"),
    calculated(Lambda, "lambda", "1", "Ratio p32/p12 = (Cd1/Cd2)^2*(n*a1/a2)^2*(A_R/A_P)^2, eq. (10), in rebound (a1, a2 times their rebound scales); at u_orifice = 1, the passive orifice (docs/model.md D18)"),
    calculated(Alpha, "alpha", "m2", "Effective area A_P + lambda*A_R, eq. (9), in rebound; at u_orifice = 1, the passive orifice (docs/model.md D18)"),
    Variable {
        // Depends on the tunable nu, X_i, reliefSetting, p_relief_*, F_relief_*: changes with them
        // after initialization, so tunable (FMI 2.0 2.2.7: a fixed value never changes then).
        variability: Variability::Tunable,
        ..calculated(P12Limit, "p12_limit", "Pa", "Relief-valve limit (p12)_o of the rebound valve: nu*k*X_i/alpha, eq. (15), p_relief_rebound or F_relief_rebound/alpha, by reliefSetting; at u_orifice = 1, the passive orifice (docs/model.md D18)")
    },
    calculated(FPreload, "f_preload", "N", "Static gas preload p0*A_R: the force with which the gas pushes the rod out at static equilibrium (not in f; docs/model.md D11)"),
    calculated(LambdaCompression, "lambda_compression", "1", "lambda of eq. (10) in compression (a1, a2 times their compression scales); at u_orifice = 1, the passive orifice (docs/model.md D18)"),
    calculated(AlphaCompression, "alpha_compression", "m2", "Effective area A_P + lambda_compression*A_R, eq. (9), in compression; at u_orifice = 1, the passive orifice (docs/model.md D18)"),
    Variable {
        // Depends on the tunable nu, X_i, reliefSetting, p_relief_*, F_relief_*: changes with them
        // after initialization, so tunable (FMI 2.0 2.2.7: a fixed value never changes then).
        variability: Variability::Tunable,
        ..calculated(P12LimitCompression, "p12_limit_compression", "Pa", "Relief-valve limit (p12)_o of the compression valve (a magnitude): nu*k*X_i/alpha_compression, p_relief_compression or F_relief_compression/alpha_compression, by reliefSetting; at u_orifice = 1, the passive orifice (docs/model.md D18)")
    },
];

const MAX_VR: usize = Vr::P12LimitCompression as usize;

/// Value reference → position in `VARIABLES`, built at compile time.
const INDEX: [u8; MAX_VR + 1] = build_index::<{ MAX_VR + 1 }>(VARIABLES);

/// The table row of a value reference.
pub fn lookup(vr: u32) -> Option<&'static Variable> {
    INFO.lookup(vr)
}

/// 1-based index of a variable in ModelVariables.
pub fn index_of(vr: Vr) -> usize {
    INFO.index_of(vr as u32)
}

pub const UNITS: &[Unit] = &[
    Unit {
        name: "1",
        kg: 0,
        m: 0,
        s: 0,
    },
    Unit {
        name: "J",
        kg: 1,
        m: 2,
        s: -2,
    },
    Unit {
        name: "N",
        kg: 1,
        m: 1,
        s: -2,
    },
    Unit {
        name: "N.s/m",
        kg: 1,
        m: 0,
        s: -1,
    },
    Unit {
        name: "N/m",
        kg: 1,
        m: 0,
        s: -2,
    },
    Unit {
        name: "N/m3",
        kg: 1,
        m: -2,
        s: -2,
    },
    Unit {
        name: "Pa",
        kg: 1,
        m: -1,
        s: -2,
    },
    Unit {
        name: "W",
        kg: 1,
        m: 2,
        s: -3,
    },
    Unit {
        name: "kg",
        kg: 1,
        m: 0,
        s: 0,
    },
    Unit {
        name: "kg/m3",
        kg: 1,
        m: -3,
        s: 0,
    },
    Unit {
        name: "m",
        kg: 0,
        m: 1,
        s: 0,
    },
    Unit {
        name: "m/s",
        kg: 0,
        m: 1,
        s: -1,
    },
    Unit {
        name: "m2",
        kg: 0,
        m: 2,
        s: 0,
    },
    Unit {
        name: "m3",
        kg: 0,
        m: 3,
        s: 0,
    },
];

/// The damper's own log categories (the FMI layer adds the status, call and "all" categories).
pub const MODEL_LOG_CATEGORIES: &[(&str, &str)] = &[(
    "logValveEvents",
    "Each opening and closing of a relief valve",
)];

pub const MODEL_IDENTIFIER: &str = "HydraulicDamper";
pub const MODEL_DESCRIPTION: &str =
    "Passive hydraulic damper with pressure-relief valves (variable damping): orifice damping, gas spring, relief limiting";
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
/// DefaultExperiment: start, stop, step.
pub const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 1.0, 1e-3);
/// Highest order of fmi2GetRealOutputDerivatives / fmi2SetRealInputDerivatives.
pub const MAX_DERIVATIVE_ORDER: i32 = 1;
/// Highest order of input derivatives accepted for interpolation.
pub const MAX_INPUT_DERIVATIVE_ORDER: i32 = 2;

/// Nominal value of the continuous state `energy` (J).
pub const ENERGY_NOMINAL: f64 = 10.0;

/// The four event indicators as variables (FMI 3.0 references them by value reference; FMI 2.0
/// does not list them): the two relief valves, the two end stops (D17). Value references 300 to
/// 303 are outside the table.
pub const INDICATORS: &[fmi_layer::model::table::Indicator] = &[
    fmi_layer::model::table::Indicator {
        vr: 300,
        name: "z_reboundValve",
        unit: Some("m/s"),
        depends_on: &[Vr::VRel as u32, Vr::UOrifice as u32],
        description: "Event indicator v_rel - v_open: crosses zero where the rebound relief valve opens or closes (constant 1 without relief valves)",
    },
    fmi_layer::model::table::Indicator {
        vr: 301,
        name: "z_compressionValve",
        unit: Some("m/s"),
        depends_on: &[Vr::VRel as u32, Vr::UOrifice as u32],
        description: "Event indicator v_rel + v_open: crosses zero where the compression relief valve opens or closes (constant 1 without relief valves)",
    },
    fmi_layer::model::table::Indicator {
        vr: 302,
        name: "z_reboundStop",
        unit: Some("m"),
        depends_on: &[Vr::SRel as u32],
        description: "Event indicator s_rel - s_rebound_stop: crosses zero where the rebound stop contact begins or ends (constant 1 without end stops, docs/model.md D17)",
    },
    fmi_layer::model::table::Indicator {
        vr: 303,
        name: "z_bumpStop",
        unit: Some("m"),
        depends_on: &[Vr::SRel as u32],
        description: "Event indicator s_rel + s_bump_stop: crosses zero where the bump stop contact begins or ends (constant 1 without end stops, docs/model.md D17)",
    },
];

/// Everything static about the damper model.
pub static INFO: ModelInfo = ModelInfo {
    model_identifier: MODEL_IDENTIFIER,
    description: MODEL_DESCRIPTION,
    version: VERSION,
    variables: VARIABLES,
    index: &INDEX,
    units: UNITS,
    log_categories: MODEL_LOG_CATEGORIES,
    default_experiment: DEFAULT_EXPERIMENT,
    states: &[(Vr::Energy as u32, ENERGY_NOMINAL)],
    event_indicators: 4,
    indicators: INDICATORS,
    max_output_derivative_order: MAX_DERIVATIVE_ORDER,
    max_input_derivative_order: MAX_INPUT_DERIVATIVE_ORDER,
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_are_unique_and_match_the_enum() {
        for (i, a) in VARIABLES.iter().enumerate() {
            for b in &VARIABLES[i + 1..] {
                assert_ne!(a.vr(), b.vr(), "{} and {}", a.name, b.name);
                assert_ne!(a.name, b.name);
            }
            assert_eq!(lookup(a.vr()).map(|v| v.name), Some(a.name));
        }
    }

    #[test]
    fn event_indicator_variables_match_the_count_and_do_not_collide() {
        assert_eq!(INFO.indicators.len(), INFO.event_indicators);
        for z in INFO.indicators {
            assert!(lookup(z.vr).is_none(), "{} collides with the table", z.name);
            assert!(VARIABLES.iter().all(|v| v.name != z.name));
        }
    }

    #[test]
    fn every_unit_used_is_defined() {
        for v in VARIABLES {
            if let Some(u) = v.unit {
                assert!(
                    UNITS.iter().any(|d| d.name == u),
                    "{} uses undefined unit {u}",
                    v.name
                );
            }
        }
    }
}
