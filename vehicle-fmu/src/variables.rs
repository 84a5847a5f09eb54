//! The quarter car's variable table: the single source of truth for value references, names,
//! units, starts, ranges and dependencies (the FMI layer dispatches on it, `modelDescription/`
//! renders the XML and the HTML documentation from it).

use fmi_layer::model::table::{
    build_index, Causality, Indicator, ModelInfo, Range, Start, Type, Unit, Variability, Variable,
};

use crate::model::Params;

/// Value references. Stable: the SSP package and scripts depend on them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum Vr {
    F = 1,
    XI = 2,
    SRel = 10,
    VRel = 11,
    AS = 12,
    FTyreDyn = 13,
    FTyre = 14,
    XRoad = 15,
    XS = 20,
    VS = 21,
    XU = 22,
    VU = 23,
    DerXS = 24,
    DerXU = 25,
    AU = 26,
    MS = 100,
    MU = 101,
    KS = 102,
    KT = 103,
    G = 104,
    Road = 105,
    BumpH = 106,
    BumpU0 = 107,
    Speed = 108,
    SineX = 109,
    SineF = 110,
    FStatic = 200,
    HSub = 201,
}

const D: Params = Params::DEFAULT;

const fn var(
    vr: Vr,
    name: &'static str,
    causality: Causality,
    unit: &'static str,
    depends_on: &'static [u32],
    description: &'static str,
) -> Variable {
    Variable {
        vr: vr as u32,
        name,
        causality,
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

const fn output(
    vr: Vr,
    name: &'static str,
    unit: &'static str,
    depends_on: &'static [u32],
    description: &'static str,
) -> Variable {
    var(vr, name, Causality::Output, unit, depends_on, description)
}

/// A continuous state (an output with start 0: static equilibrium).
const fn state(
    vr: Vr,
    name: &'static str,
    unit: &'static str,
    description: &'static str,
) -> Variable {
    Variable {
        start: Some(Start::Real(0.0)),
        ..output(vr, name, unit, &[], description)
    }
}

const fn derivative(
    vr: Vr,
    of: Vr,
    name: &'static str,
    unit: &'static str,
    depends_on: &'static [u32],
    description: &'static str,
) -> Variable {
    Variable {
        derivative_of: Some(of as u32),
        ..output(vr, name, unit, depends_on, description)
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
        variability: Variability::Fixed,
        start: Some(Start::Real(start)),
        range,
        ..var(vr, name, Causality::Parameter, unit, &[], description)
    }
}

const fn calculated(
    vr: Vr,
    name: &'static str,
    unit: &'static str,
    description: &'static str,
) -> Variable {
    Variable {
        variability: Variability::Fixed,
        ..var(
            vr,
            name,
            Causality::CalculatedParameter,
            unit,
            &[],
            description,
        )
    }
}

use Vr::*;
const FI: u32 = F as u32;
const XII: u32 = XI as u32;
const S_XS: u32 = XS as u32;
const S_VS: u32 = VS as u32;
const S_XU: u32 = XU as u32;
const S_VU: u32 = VU as u32;

/// The model variables, in the order of modelDescription.xml. The state derivatives come in
/// the order of the states (x_s, v_s, x_u, v_u): `<Derivatives>` lists them in table order.
pub const VARIABLES: &[Variable] = &[
    Variable {
        start: Some(Start::Real(0.0)),
        ..var(F, "f", Causality::Input, "N", &[], "Damper force (the damper FMU's output f): acts as -f on the sprung mass and +f on the unsprung mass; f > 0 pulls the masses together (the damper's sign convention: extension s_rel > 0 gives f > 0 when damping)")
    },
    Variable {
        start: Some(Start::Real(0.0)),
        ..var(XI, "x_i", Causality::Input, "m", &[], "Road displacement under the tyre, added to the built-in road profile of parameter road (0 by default)")
    },
    output(SRel, "s_rel", "m", &[S_XS, S_XU], "Suspension travel z = x_s - x_u (sprung minus unsprung), the damper's input s_rel; extension > 0"),
    output(VRel, "v_rel", "m/s", &[S_VS, S_VU], "Suspension velocity dz/dt = v_s - v_u, the damper's input v_rel; extension > 0"),
    output(FTyreDyn, "F_tyre_dyn", "N", &[XII, S_XU], "Dynamic tyre load k_t*(x_road - x_u): the change of the wheel load from its static value (the road-holding signal; compression > 0)"),
    output(FTyre, "F_tyre", "N", &[XII, S_XU], "Absolute tyre load F_static + F_tyre_dyn; < 0 means the wheel would lift off (not modelled: the tyre is a linear spring that stays in contact, as in eq. (16))"),
    output(XRoad, "x_road", "m", &[XII], "Road displacement at the tyre: the built-in profile (parameter road) plus the input x_i"),
    state(XS, "x_s", "m", "Body (sprung-mass) displacement from static equilibrium, up > 0 (continuous state)"),
    state(VS, "v_s", "m/s", "Body (sprung-mass) velocity (continuous state)"),
    state(XU, "x_u", "m", "Wheel (unsprung-mass) displacement from static equilibrium, up > 0 (continuous state)"),
    state(VU, "v_u", "m/s", "Wheel (unsprung-mass) velocity (continuous state)"),
    derivative(DerXS, XS, "der(x_s)", "m/s", &[S_VS], "Time derivative of x_s (= v_s)"),
    derivative(AS, VS, "a_s", "m/s2", &[FI, S_XS, S_XU], "Body (sprung-mass) acceleration d2x_s/dt2 = (-k_s*z - f)/m_s, eq. (16) (the comfort signal)"),
    derivative(DerXU, XU, "der(x_u)", "m/s", &[S_VU], "Time derivative of x_u (= v_u)"),
    derivative(AU, VU, "a_u", "m/s2", &[FI, XII, S_XS, S_XU], "Wheel (unsprung-mass) acceleration (k_s*z + f - k_t*(x_u - x_road))/m_u, eq. (16)"),
    param(MS, "m_s", "kg", D.m_s, Range::Positive, "Sprung mass (a quarter of the body) (> 0; the declared min 0 is excluded)"),
    param(MU, "m_u", "kg", D.m_u, Range::Positive, "Unsprung mass (wheel, hub, brake, part of the suspension) (> 0; the declared min 0 is excluded)"),
    param(KS, "k_s", "N/m", D.k_s, Range::Positive, "Suspension spring stiffness (> 0; the declared min 0 is excluded)"),
    param(KT, "k_t", "N/m", D.k_t, Range::Positive, "Tyre stiffness (> 0; the declared min 0 is excluded)"),
    param(G, "g", "m/s2", D.g, Range::AtLeast(0.0), "Gravitational acceleration, for the static tyre load only (the motion is measured from static equilibrium)"),
    Variable {
        vr: Road as u32,
        name: "road",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        ty: Type::Integer,
        unit: None,
        start: Some(Start::Integer(D.road)),
        range: Range::Between(0.0, 2.0),
        depends_on: &[],
        derivative_of: None,
        description: "Built-in road profile added to the input x_i: 0 none, 1 the paper's half-round bump x = sqrt(bump_h^2 - u^2) for |u| < bump_h with u = bump_u0 + speed*t (eqs. (18)-(19)), 2 the sine sine_X*sin(2*pi*sine_f*t)",
    },
    param(BumpH, "bump_h", "m", D.bump_h, Range::Positive, "Radius (height) of the half-round bump, eq. (18) (> 0; the declared min 0 is excluded)"),
    param(BumpU0, "bump_u0", "m", D.bump_u0, Range::Finite, "Position of the tyre relative to the bump's centre at t = 0, eq. (19) (negative: before the bump)"),
    param(Speed, "speed", "m/s", D.speed, Range::Positive, "Vehicle speed over the bump, eq. (19) (> 0; the declared min 0 is excluded)"),
    param(SineX, "sine_X", "m", D.sine_x, Range::Finite, "Amplitude of the sine road (road = 2)"),
    param(SineF, "sine_f", "Hz", D.sine_f, Range::Positive, "Frequency of the sine road (road = 2) (> 0; the declared min 0 is excluded)"),
    calculated(FStatic, "F_static", "N", "Static tyre load (m_s + m_u)*g"),
    calculated(HSub, "h_sub", "s", "Largest internal step of the Co-Simulation integrator (classical RK4): 0.02/omega_max with omega_max^2 = max(2*k_s/m_s, (2*k_s + k_t)/m_u) >= the largest squared natural frequency (Gershgorin)"),
];

const MAX_VR: usize = Vr::HSub as usize;

/// Value reference → position in `VARIABLES`, built at compile time.
const INDEX: [u8; MAX_VR + 1] = build_index::<{ MAX_VR + 1 }>(VARIABLES);

pub const UNITS: &[Unit] = &[
    Unit {
        name: "Hz",
        kg: 0,
        m: 0,
        s: -1,
    },
    Unit {
        name: "N",
        kg: 1,
        m: 1,
        s: -2,
    },
    Unit {
        name: "N/m",
        kg: 1,
        m: 0,
        s: -2,
    },
    Unit {
        name: "kg",
        kg: 1,
        m: 0,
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
        name: "m/s2",
        kg: 0,
        m: 1,
        s: -2,
    },
    Unit {
        name: "s",
        kg: 0,
        m: 0,
        s: 1,
    },
];

pub const MODEL_IDENTIFIER: &str = "QuarterCarBody";
pub const MODEL_DESCRIPTION: &str =
    "Quarter-car body and wheel (paper eq. 16) with the damper force as an input: sprung mass on the suspension spring, unsprung mass on the tyre, built-in road profiles";
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Nominal values of the states (x_s, v_s, x_u, v_u): typical ride amplitudes.
pub const NOMINALS: &[(u32, f64)] = &[(S_XS, 0.01), (S_VS, 0.1), (S_XU, 0.01), (S_VU, 0.1)];

/// Everything static about the quarter-car model.
pub static INFO: ModelInfo = ModelInfo {
    model_identifier: MODEL_IDENTIFIER,
    description: MODEL_DESCRIPTION,
    version: VERSION,
    variables: VARIABLES,
    index: &INDEX,
    units: UNITS,
    log_categories: &[],
    default_experiment: (0.0, 3.0, 1e-4),
    states: NOMINALS,
    event_indicators: 0,
    indicators: &[] as &[Indicator],
    max_output_derivative_order: 0,
    max_input_derivative_order: 1,
};
