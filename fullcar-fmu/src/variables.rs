//! The full car's variable table: the single source of truth for value references, names,
//! units, starts, ranges and dependencies (the FMI layer dispatches on it, `modelDescription/`
//! renders the XML and the HTML documentation from it).
//!
//! Corners in the order FL, FR, RL, RR (front left, front right, rear left, rear right); every
//! per-corner variable has the corner as its name's suffix.

use crate::layer::model::table::{
    build_index, Causality, Indicator, ModelInfo, Range, Start, Type, Unit, Variability, Variable,
};

use crate::model::Params;

/// Value references. Stable: the SSP package and scripts depend on them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum Vr {
    FFl = 1,
    FFr = 2,
    FRl = 3,
    FRr = 4,
    XRoadFl = 5,
    XRoadFr = 6,
    XRoadRl = 7,
    XRoadRr = 8,
    SRelFl = 10,
    SRelFr = 11,
    SRelRl = 12,
    SRelRr = 13,
    VRelFl = 14,
    VRelFr = 15,
    VRelRl = 16,
    VRelRr = 17,
    FTyreDynFl = 18,
    FTyreDynFr = 19,
    FTyreDynRl = 20,
    FTyreDynRr = 21,
    FTyreFl = 22,
    FTyreFr = 23,
    FTyreRl = 24,
    FTyreRr = 25,
    ZrFl = 26,
    ZrFr = 27,
    ZrRl = 28,
    ZrRr = 29,
    AZSeat = 30,
    Z = 40,
    Theta = 41,
    Phi = 42,
    ZuFl = 43,
    ZuFr = 44,
    ZuRl = 45,
    ZuRr = 46,
    VZ = 47,
    WTheta = 48,
    WPhi = 49,
    VuFl = 50,
    VuFr = 51,
    VuRl = 52,
    VuRr = 53,
    DerZ = 60,
    DerTheta = 61,
    DerPhi = 62,
    DerZuFl = 63,
    DerZuFr = 64,
    DerZuRl = 65,
    DerZuRr = 66,
    AZ = 67,
    ATheta = 68,
    APhi = 69,
    AuFl = 70,
    AuFr = 71,
    AuRl = 72,
    AuRr = 73,
    MS = 100,
    IX = 101,
    IY = 102,
    A = 103,
    B = 104,
    TrackF = 105,
    TrackR = 106,
    MUf = 107,
    MUr = 108,
    KSf = 109,
    KSr = 110,
    KTf = 111,
    KTr = 112,
    KArbF = 113,
    KArbR = 114,
    SeatX = 115,
    SeatY = 116,
    G = 117,
    LiftOff = 118,
    Road = 119,
    RoadSide = 120,
    Speed = 121,
    BumpH = 122,
    BumpS0 = 123,
    PotholeDepth = 124,
    PotholeLength = 125,
    PotholeS0 = 126,
    FStaticFl = 200,
    FStaticFr = 201,
    FStaticRl = 202,
    FStaticRr = 203,
    HSub = 204,
}

/// The first value reference of each per-corner group (FL; FR, RL, RR follow).
pub const F0: u32 = Vr::FFl as u32;
pub const X_ROAD0: u32 = Vr::XRoadFl as u32;
pub const S_REL0: u32 = Vr::SRelFl as u32;
pub const V_REL0: u32 = Vr::VRelFl as u32;
pub const F_TYRE_DYN0: u32 = Vr::FTyreDynFl as u32;
pub const F_TYRE0: u32 = Vr::FTyreFl as u32;
pub const ZR0: u32 = Vr::ZrFl as u32;
/// The 14 states (positions z, theta, phi, z_u_FL..RR, then their rates) from this one on.
pub const STATE0: u32 = Vr::Z as u32;
/// The 14 state derivatives from this one on (in the order of the states).
pub const DER0: u32 = Vr::DerZ as u32;
pub const F_STATIC0: u32 = Vr::FStaticFl as u32;

/// The corners' names, in the order of the per-corner value references.
pub const CORNERS: [&str; 4] = ["FL", "FR", "RL", "RR"];

const D: Params = Params::DEFAULT;

const fn var(
    vr: u32,
    name: &'static str,
    causality: Causality,
    unit: &'static str,
    depends_on: &'static [u32],
    description: &'static str,
) -> Variable {
    Variable {
        vr,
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

const fn input(
    vr: Vr,
    name: &'static str,
    unit: &'static str,
    description: &'static str,
) -> Variable {
    Variable {
        start: Some(Start::Real(0.0)),
        ..var(vr as u32, name, Causality::Input, unit, &[], description)
    }
}

const fn output(
    vr: Vr,
    name: &'static str,
    unit: &'static str,
    depends_on: &'static [u32],
    description: &'static str,
) -> Variable {
    var(
        vr as u32,
        name,
        Causality::Output,
        unit,
        depends_on,
        description,
    )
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
        ..var(
            vr as u32,
            name,
            Causality::Parameter,
            unit,
            &[],
            description,
        )
    }
}

const fn integer(
    vr: Vr,
    name: &'static str,
    start: i32,
    max: f64,
    description: &'static str,
) -> Variable {
    Variable {
        vr: vr as u32,
        name,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        ty: Type::Integer,
        unit: None,
        start: Some(Start::Integer(start)),
        range: Range::Between(0.0, max),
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
        variability: Variability::Fixed,
        ..var(
            vr as u32,
            name,
            Causality::CalculatedParameter,
            unit,
            &[],
            description,
        )
    }
}

use Vr::*;

// Dependency lists (ModelStructure): states and inputs an output depends on directly.
const Q_BODY: [u32; 3] = [Z as u32, Theta as u32, Phi as u32];
const W_BODY: [u32; 3] = [VZ as u32, WTheta as u32, WPhi as u32];
const fn corner_pos(j: u32) -> [u32; 4] {
    [Q_BODY[0], Q_BODY[1], Q_BODY[2], ZuFl as u32 + j]
}
const fn corner_vel(j: u32) -> [u32; 4] {
    [W_BODY[0], W_BODY[1], W_BODY[2], VuFl as u32 + j]
}
const S_FL: [u32; 4] = corner_pos(0);
const S_FR: [u32; 4] = corner_pos(1);
const S_RL: [u32; 4] = corner_pos(2);
const S_RR: [u32; 4] = corner_pos(3);
const V_FL: [u32; 4] = corner_vel(0);
const V_FR: [u32; 4] = corner_vel(1);
const V_RL: [u32; 4] = corner_vel(2);
const V_RR: [u32; 4] = corner_vel(3);
const fn tyre(j: u32) -> [u32; 2] {
    [XRoadFl as u32 + j, ZuFl as u32 + j]
}
const T_FL: [u32; 2] = tyre(0);
const T_FR: [u32; 2] = tyre(1);
const T_RL: [u32; 2] = tyre(2);
const T_RR: [u32; 2] = tyre(3);
const fn road(j: u32) -> [u32; 1] {
    [XRoadFl as u32 + j]
}
const R_FL: [u32; 1] = road(0);
const R_FR: [u32; 1] = road(1);
const R_RL: [u32; 1] = road(2);
const R_RR: [u32; 1] = road(3);
/// Body accelerations: every damper force and every position (the travels of all corners).
const BODY_ACC: [u32; 11] = [
    FFl as u32,
    FFr as u32,
    FRl as u32,
    FRr as u32,
    Z as u32,
    Theta as u32,
    Phi as u32,
    ZuFl as u32,
    ZuFr as u32,
    ZuRl as u32,
    ZuRr as u32,
];
/// Wheel j's acceleration: its damper force and road, the body, its own wheel and the other
/// wheel of its axle (the anti-roll bar).
const fn wheel_acc(j: u32) -> [u32; 7] {
    let o = j ^ 1;
    [
        FFl as u32 + j,
        XRoadFl as u32 + j,
        Z as u32,
        Theta as u32,
        Phi as u32,
        ZuFl as u32 + j,
        ZuFl as u32 + o,
    ]
}
const AU_FL: [u32; 7] = wheel_acc(0);
const AU_FR: [u32; 7] = wheel_acc(1);
const AU_RL: [u32; 7] = wheel_acc(2);
const AU_RR: [u32; 7] = wheel_acc(3);

/// The model variables, in the order of modelDescription.xml. The state derivatives come in
/// the order of the states: `<Derivatives>` lists them in table order.
pub const VARIABLES: &[Variable] = &[
    input(FFl, "f_FL", "N", "Damper force of the front-left corner (its damper FMU's output f): acts as -f on the body at the corner and +f on the wheel; f > 0 pulls body and wheel together (the damper's convention: extension s_rel > 0 gives f > 0 when damping)"),
    input(FFr, "f_FR", "N", "Damper force of the front-right corner (as f_FL)"),
    input(FRl, "f_RL", "N", "Damper force of the rear-left corner (as f_FL)"),
    input(FRr, "f_RR", "N", "Damper force of the rear-right corner (as f_FL)"),
    input(XRoadFl, "x_road_FL", "m", "Road height under the front-left tyre, added to the built-in road (parameter road; with road = 0 the road is these inputs alone, e.g. an ISO 8608 profile fed by the importer)"),
    input(XRoadFr, "x_road_FR", "m", "Road height under the front-right tyre (as x_road_FL)"),
    input(XRoadRl, "x_road_RL", "m", "Road height under the rear-left tyre (as x_road_FL; the importer applies the wheelbase delay)"),
    input(XRoadRr, "x_road_RR", "m", "Road height under the rear-right tyre (as x_road_RL)"),
    output(SRelFl, "s_rel_FL", "m", &S_FL, "Suspension travel of the front-left corner s = z - x*theta + y*phi - z_u (body point minus wheel), its damper's input s_rel; extension > 0"),
    output(SRelFr, "s_rel_FR", "m", &S_FR, "Suspension travel of the front-right corner (as s_rel_FL)"),
    output(SRelRl, "s_rel_RL", "m", &S_RL, "Suspension travel of the rear-left corner (as s_rel_FL)"),
    output(SRelRr, "s_rel_RR", "m", &S_RR, "Suspension travel of the rear-right corner (as s_rel_FL)"),
    output(VRelFl, "v_rel_FL", "m/s", &V_FL, "Suspension velocity ds/dt of the front-left corner, its damper's input v_rel; extension > 0"),
    output(VRelFr, "v_rel_FR", "m/s", &V_FR, "Suspension velocity of the front-right corner (as v_rel_FL)"),
    output(VRelRl, "v_rel_RL", "m/s", &V_RL, "Suspension velocity of the rear-left corner (as v_rel_FL)"),
    output(VRelRr, "v_rel_RR", "m/s", &V_RR, "Suspension velocity of the rear-right corner (as v_rel_FL)"),
    output(FTyreDynFl, "F_tyre_dyn_FL", "N", &T_FL, "Dynamic tyre load of the front-left wheel k_t*(z_r - z_u), limited to >= -F_static with lift_off (the tyre cannot pull); compression > 0"),
    output(FTyreDynFr, "F_tyre_dyn_FR", "N", &T_FR, "Dynamic tyre load of the front-right wheel (as F_tyre_dyn_FL)"),
    output(FTyreDynRl, "F_tyre_dyn_RL", "N", &T_RL, "Dynamic tyre load of the rear-left wheel (as F_tyre_dyn_FL)"),
    output(FTyreDynRr, "F_tyre_dyn_RR", "N", &T_RR, "Dynamic tyre load of the rear-right wheel (as F_tyre_dyn_FL)"),
    output(FTyreFl, "F_tyre_FL", "N", &T_FL, "Absolute tyre load of the front-left wheel F_static_FL + F_tyre_dyn_FL (0: the wheel is off the ground, with lift_off)"),
    output(FTyreFr, "F_tyre_FR", "N", &T_FR, "Absolute tyre load of the front-right wheel (as F_tyre_FL)"),
    output(FTyreRl, "F_tyre_RL", "N", &T_RL, "Absolute tyre load of the rear-left wheel (as F_tyre_FL)"),
    output(FTyreRr, "F_tyre_RR", "N", &T_RR, "Absolute tyre load of the rear-right wheel (as F_tyre_FL)"),
    output(ZrFl, "z_r_FL", "m", &R_FL, "Road height at the front-left tyre: the built-in road (parameter road) plus the input x_road_FL"),
    output(ZrFr, "z_r_FR", "m", &R_FR, "Road height at the front-right tyre (as z_r_FL)"),
    output(ZrRl, "z_r_RL", "m", &R_RL, "Road height at the rear-left tyre (as z_r_FL; the built-in road reaches it a wheelbase a + b later)"),
    output(ZrRr, "z_r_RR", "m", &R_RR, "Road height at the rear-right tyre (as z_r_RL)"),
    output(AZSeat, "a_z_seat", "m/s2", &BODY_ACC, "Vertical acceleration of the body at the driver's seat (seat_x, seat_y): a_z - seat_x*a_theta + seat_y*a_phi (the comfort signal)"),
    state(Z, "z", "m", "Body heave at the centre of gravity, from static equilibrium, up > 0 (continuous state)"),
    state(Theta, "theta", "rad", "Body pitch angle, nose down > 0 (small angles; continuous state)"),
    state(Phi, "phi", "rad", "Body roll angle, left side up > 0 (small angles; continuous state)"),
    state(ZuFl, "z_u_FL", "m", "Front-left wheel displacement from static equilibrium, up > 0 (continuous state)"),
    state(ZuFr, "z_u_FR", "m", "Front-right wheel displacement (as z_u_FL)"),
    state(ZuRl, "z_u_RL", "m", "Rear-left wheel displacement (as z_u_FL)"),
    state(ZuRr, "z_u_RR", "m", "Rear-right wheel displacement (as z_u_FL)"),
    state(VZ, "v_z", "m/s", "Body heave velocity (continuous state)"),
    state(WTheta, "w_theta", "rad/s", "Body pitch rate (continuous state)"),
    state(WPhi, "w_phi", "rad/s", "Body roll rate (continuous state)"),
    state(VuFl, "v_u_FL", "m/s", "Front-left wheel velocity (continuous state)"),
    state(VuFr, "v_u_FR", "m/s", "Front-right wheel velocity (continuous state)"),
    state(VuRl, "v_u_RL", "m/s", "Rear-left wheel velocity (continuous state)"),
    state(VuRr, "v_u_RR", "m/s", "Rear-right wheel velocity (continuous state)"),
    derivative(DerZ, Z, "der(z)", "m/s", &[VZ as u32], "Time derivative of z (= v_z)"),
    derivative(DerTheta, Theta, "der(theta)", "rad/s", &[WTheta as u32], "Time derivative of theta (= w_theta)"),
    derivative(DerPhi, Phi, "der(phi)", "rad/s", &[WPhi as u32], "Time derivative of phi (= w_phi)"),
    derivative(DerZuFl, ZuFl, "der(z_u_FL)", "m/s", &[VuFl as u32], "Time derivative of z_u_FL (= v_u_FL)"),
    derivative(DerZuFr, ZuFr, "der(z_u_FR)", "m/s", &[VuFr as u32], "Time derivative of z_u_FR (= v_u_FR)"),
    derivative(DerZuRl, ZuRl, "der(z_u_RL)", "m/s", &[VuRl as u32], "Time derivative of z_u_RL (= v_u_RL)"),
    derivative(DerZuRr, ZuRr, "der(z_u_RR)", "m/s", &[VuRr as u32], "Time derivative of z_u_RR (= v_u_RR)"),
    derivative(AZ, VZ, "a_z", "m/s2", &BODY_ACC, "Body heave acceleration at the centre of gravity m_s*a_z = sum of the corner forces F_j = -k_s*s_j - f_j - k_arb*(s_j - s_opposite)"),
    derivative(ATheta, WTheta, "a_theta", "rad/s2", &BODY_ACC, "Body pitch acceleration I_y*a_theta = -sum x_j*F_j (x_j the corner's position forward of the CG)"),
    derivative(APhi, WPhi, "a_phi", "rad/s2", &BODY_ACC, "Body roll acceleration I_x*a_phi = sum y_j*F_j (y_j the corner's position left of the centre line)"),
    derivative(AuFl, VuFl, "a_u_FL", "m/s2", &AU_FL, "Front-left wheel acceleration m_u*a_u = -F_j + F_tyre_dyn_j"),
    derivative(AuFr, VuFr, "a_u_FR", "m/s2", &AU_FR, "Front-right wheel acceleration (as a_u_FL)"),
    derivative(AuRl, VuRl, "a_u_RL", "m/s2", &AU_RL, "Rear-left wheel acceleration (as a_u_FL)"),
    derivative(AuRr, VuRr, "a_u_RR", "m/s2", &AU_RR, "Rear-right wheel acceleration (as a_u_FL)"),
    param(MS, "m_s", "kg", D.m_s, Range::Positive, "Sprung mass (the body) (> 0; the declared min 0 is excluded)"),
    param(IX, "I_x", "kg.m2", D.i_x, Range::Positive, "Roll inertia of the body about its centre of gravity (> 0; the declared min 0 is excluded)"),
    param(IY, "I_y", "kg.m2", D.i_y, Range::Positive, "Pitch inertia of the body about its centre of gravity (> 0; the declared min 0 is excluded)"),
    param(A, "a", "m", D.a, Range::Positive, "Centre of gravity to the front axle (> 0: the CG between the axles)"),
    param(B, "b", "m", D.b, Range::Positive, "Centre of gravity to the rear axle (> 0: the CG between the axles)"),
    param(TrackF, "track_f", "m", D.track_f, Range::Positive, "Front track width (> 0)"),
    param(TrackR, "track_r", "m", D.track_r, Range::Positive, "Rear track width (> 0)"),
    param(MUf, "m_uf", "kg", D.m_uf, Range::Positive, "Unsprung mass per front corner (> 0)"),
    param(MUr, "m_ur", "kg", D.m_ur, Range::Positive, "Unsprung mass per rear corner (> 0)"),
    param(KSf, "k_sf", "N/m", D.k_sf, Range::Positive, "Front suspension spring rate at the wheel (> 0)"),
    param(KSr, "k_sr", "N/m", D.k_sr, Range::Positive, "Rear suspension spring rate at the wheel (> 0)"),
    param(KTf, "k_tf", "N/m", D.k_tf, Range::Positive, "Front tyre vertical stiffness (> 0)"),
    param(KTr, "k_tr", "N/m", D.k_tr, Range::Positive, "Rear tyre vertical stiffness (> 0)"),
    param(KArbF, "k_arb_f", "N/m", D.k_arb_f, Range::AtLeast(0.0), "Front anti-roll bar rate, per m of left-right travel difference (0: none)"),
    param(KArbR, "k_arb_r", "N/m", D.k_arb_r, Range::AtLeast(0.0), "Rear anti-roll bar rate (0: none)"),
    param(SeatX, "seat_x", "m", D.seat_x, Range::Finite, "Driver's seat forward of the centre of gravity, for a_z_seat (over the body: -b <= seat_x <= a)"),
    param(SeatY, "seat_y", "m", D.seat_y, Range::Finite, "Driver's seat left of the centre line, for a_z_seat (over the body: |seat_y| <= track_f/2)"),
    param(G, "g", "m/s2", D.g, Range::AtLeast(0.0), "Gravitational acceleration, for the static tyre loads only (the motion is measured from static equilibrium)"),
    Variable {
        vr: LiftOff as u32,
        name: "lift_off",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        ty: Type::Boolean,
        unit: None,
        start: Some(Start::Boolean(D.lift_off)),
        range: Range::Finite,
        depends_on: &[],
        derivative_of: None,
        description: "true: the tyre cannot pull (the dynamic tyre load is limited to >= -F_static, the wheel lifts off); false: a linear tyre spring that stays in contact",
    },
    integer(Road, "road", D.road, 2.0, "Built-in road, added to the inputs x_road_*: 0 none (the road is the inputs alone), 1 the half-round bump z = sqrt(bump_h^2 - u^2) for |u| < bump_h, 2 the pothole -pothole_depth*(1 - cos(2*pi*u/pothole_length))/2 for 0 < u < pothole_length; u the tyre's distance past the event's start (bump: its centre bump_s0; pothole: pothole_s0) along its track, the front axle at distance speed*t, the rear axle a wheelbase a + b behind"),
    integer(RoadSide, "road_side", D.road_side, 2.0, "Track of the built-in road event: 0 both, 1 the left track (FL, RL), 2 the right track (FR, RR); the other track is flat"),
    param(Speed, "speed", "m/s", D.speed, Range::Positive, "Vehicle speed over the built-in road (> 0; the declared min 0 is excluded)"),
    param(BumpH, "bump_h", "m", D.bump_h, Range::Positive, "Radius (height) of the half-round bump (road = 1) (> 0)"),
    param(BumpS0, "bump_s0", "m", D.bump_s0, Range::Finite, "Distance of the bump's centre ahead of the front axle at t = 0 (road = 1)"),
    param(PotholeDepth, "pothole_depth", "m", D.pothole_depth, Range::Finite, "Depth of the pothole (road = 2; > 0 a hole)"),
    param(PotholeLength, "pothole_length", "m", D.pothole_length, Range::Positive, "Length of the pothole (road = 2) (> 0)"),
    param(PotholeS0, "pothole_s0", "m", D.pothole_s0, Range::Finite, "Distance of the pothole's start ahead of the front axle at t = 0 (road = 2)"),
    calculated(FStaticFl, "F_static_FL", "N", "Static tyre load of the front-left wheel (m_s*b/(a + b)/2 + m_uf)*g"),
    calculated(FStaticFr, "F_static_FR", "N", "Static tyre load of the front-right wheel (as F_static_FL)"),
    calculated(FStaticRl, "F_static_RL", "N", "Static tyre load of the rear-left wheel (m_s*a/(a + b)/2 + m_ur)*g"),
    calculated(FStaticRr, "F_static_RR", "N", "Static tyre load of the rear-right wheel (as F_static_RL)"),
    calculated(HSub, "h_sub", "s", "Largest internal step of the Co-Simulation integrator (classical RK4): 0.02/omega_max with omega_max^2 the largest row sum of |M^-1 K| (Gershgorin bound of the squared natural frequencies; tyres in contact)"),
];

const MAX_VR: usize = Vr::HSub as usize;

/// Value reference → position in `VARIABLES`, built at compile time.
const INDEX: [u8; MAX_VR + 1] = build_index::<{ MAX_VR + 1 }>(VARIABLES);

const fn unit(name: &'static str, kg: i32, m: i32, s: i32) -> Unit {
    Unit { name, kg, m, s }
}

pub const UNITS: &[Unit] = &[
    unit("N", 1, 1, -2),
    unit("N/m", 1, 0, -2),
    unit("kg", 1, 0, 0),
    unit("kg.m2", 1, 2, 0),
    unit("m", 0, 1, 0),
    unit("m/s", 0, 1, -1),
    unit("m/s2", 0, 1, -2),
    unit("rad", 0, 0, 0),
    unit("rad/s", 0, 0, -1),
    unit("rad/s2", 0, 0, -2),
    unit("s", 0, 0, 1),
];

pub const MODEL_IDENTIFIER: &str = "FullCarBody";
pub const MODEL_DESCRIPTION: &str =
    "Full car (7 DOF: body heave, pitch and roll, four wheels) of the rig with the four damper forces as inputs: the body on four suspension springs and optional anti-roll bars, the wheels on tyres with lift-off, built-in road events or road inputs";
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Nominal values of the states: typical ride amplitudes.
pub const NOMINALS: &[(u32, f64)] = &[
    (Z as u32, 0.01),
    (Theta as u32, 0.01),
    (Phi as u32, 0.01),
    (ZuFl as u32, 0.01),
    (ZuFr as u32, 0.01),
    (ZuRl as u32, 0.01),
    (ZuRr as u32, 0.01),
    (VZ as u32, 0.1),
    (WTheta as u32, 0.1),
    (WPhi as u32, 0.1),
    (VuFl as u32, 0.1),
    (VuFr as u32, 0.1),
    (VuRl as u32, 0.1),
    (VuRr as u32, 0.1),
];

/// Everything static about the full-car model.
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
