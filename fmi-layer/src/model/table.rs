//! The shape of a model's variable table: the rows every model core declares and that the FMI
//! layer dispatches on and `modelDescription/` renders. No FMI calls here, only data.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    /// A parameter that may change between steps / in event mode.
    Tunable,
    Discrete,
    Continuous,
}

impl Variability {
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    Real,
    Integer,
    Boolean,
}

impl Type {
    pub fn as_str(self) -> &'static str {
        match self {
            Type::Real => "Real",
            Type::Integer => "Integer",
            Type::Boolean => "Boolean",
        }
    }
}

/// The allowed range of a settable variable, checked when it is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// Any finite value.
    Finite,
    /// (0, ∞)
    Positive,
    /// (0, 1]
    UnitInterval,
    /// [min, ∞)
    AtLeast(f64),
    /// [min, max] (both inclusive, e.g. the values of an Integer selector)
    Between(f64, f64),
}

impl Range {
    pub fn contains(self, x: f64) -> bool {
        x.is_finite()
            && match self {
                Range::Finite => true,
                Range::Positive => x > 0.0,
                Range::UnitInterval => x > 0.0 && x <= 1.0,
                Range::AtLeast(m) => x >= m,
                Range::Between(lo, hi) => x >= lo && x <= hi,
            }
    }
    pub fn describe(self) -> String {
        match self {
            Range::Finite => "a finite number".into(),
            Range::Positive => "(0, inf)".into(),
            Range::UnitInterval => "(0, 1]".into(),
            Range::AtLeast(m) => format!("[{m}, inf)"),
            Range::Between(lo, hi) => format!("[{lo}, {hi}]"),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// One row of the table.
#[derive(Debug, Clone, Copy)]
pub struct Variable {
    pub vr: u32,
    pub name: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub ty: Type,
    pub unit: Option<&'static str>,
    pub start: Option<Start>,
    pub range: Range,
    /// Inputs this output depends on directly (ModelStructure/Outputs).
    pub depends_on: &'static [u32],
    /// For the derivative of a continuous state: the state's value reference.
    pub derivative_of: Option<u32>,
    pub description: &'static str,
}

impl Variable {
    pub fn vr(&self) -> u32 {
        self.vr
    }
}

/// A unit and its SI base-unit exponents (kg, m, s).
#[derive(Debug, Clone, Copy)]
pub struct Unit {
    pub name: &'static str,
    pub kg: i32,
    pub m: i32,
    pub s: i32,
}

/// An event indicator as a variable: FMI 3.0 lists event indicators by the value reference of
/// a (local, continuous, Float64) variable; FMI 2.0 only counts them. Value references must not
/// collide with the variable table's.
#[derive(Debug, Clone, Copy)]
pub struct Indicator {
    pub vr: u32,
    pub name: &'static str,
    pub unit: Option<&'static str>,
    /// The variables it depends on (inputs, parameters are implied).
    pub depends_on: &'static [u32],
    pub description: &'static str,
}

/// Everything static about a model: what the FMI layer and `modelDescription/` need.
#[derive(Debug)]
pub struct ModelInfo {
    pub model_identifier: &'static str,
    pub description: &'static str,
    pub version: &'static str,
    pub variables: &'static [Variable],
    /// Value reference → position in `variables` (u8::MAX: none).
    pub index: &'static [u8],
    pub units: &'static [Unit],
    /// The model's own log categories (name, description), after the layer's status categories.
    pub log_categories: &'static [(&'static str, &'static str)],
    /// DefaultExperiment: start, stop, step.
    pub default_experiment: (f64, f64, f64),
    /// Continuous states (value references, in state-vector order) and their nominal values.
    pub states: &'static [(u32, f64)],
    pub event_indicators: usize,
    /// The event indicators as variables, in the order of `get_event_indicators` (length
    /// `event_indicators`); used by the FMI 3.0 face.
    pub indicators: &'static [Indicator],
    /// Highest order of output derivatives (Co-Simulation) and of input derivatives accepted.
    pub max_output_derivative_order: i32,
    pub max_input_derivative_order: i32,
}

impl ModelInfo {
    /// The table row of a value reference.
    #[inline]
    pub fn lookup(&self, vr: u32) -> Option<&'static Variable> {
        let i = *self.index.get(usize::try_from(vr).ok()?)?;
        self.variables.get(usize::from(i))
    }

    /// 1-based index of a variable in ModelVariables (0: none).
    pub fn index_of(&self, vr: u32) -> usize {
        self.variables
            .iter()
            .position(|v| v.vr == vr)
            .map(|i| i + 1)
            .unwrap_or(0)
    }
}

/// Builds the value-reference index of a table at compile time.
pub const fn build_index<const N: usize>(vars: &[Variable]) -> [u8; N] {
    let mut t = [u8::MAX; N];
    let mut i = 0;
    while i < vars.len() {
        t[vars[i].vr as usize] = i as u8;
        i += 1;
    }
    t
}

/// Shortest round-trip text of a Real (as written into the XML).
pub fn format_real(x: f64) -> String {
    format!("{x:?}")
}

pub fn fmt_start(s: &Start) -> String {
    match s {
        Start::Real(x) => format_real(*x),
        Start::Integer(i) => i.to_string(),
        Start::Boolean(b) => b.to_string(),
    }
}

/// A canonical text of the interface (`extra`: capabilities and anything else an importer
/// binds to).
pub fn interface_text(info: &ModelInfo, extra: &str) -> String {
    let mut t = format!(
        "{};{};maxOrder={};states={:?};events={}\n{extra}",
        info.model_identifier,
        info.version,
        info.max_output_derivative_order,
        info.states,
        info.event_indicators
    );
    for v in info.variables {
        let deps: Vec<String> = v.depends_on.iter().map(|d| d.to_string()).collect();
        t.push_str(&format!(
            "{};{};{};{};{};{};{};{};{:?}\n",
            v.vr,
            v.name,
            v.causality.as_str(),
            v.variability.as_str(),
            v.ty.as_str(),
            v.unit.unwrap_or(""),
            v.start.as_ref().map(fmt_start).unwrap_or_default(),
            deps.join(" "),
            v.derivative_of
        ));
    }
    t
}

/// A GUID-shaped 128-bit FNV-1a hash of a text.
pub fn guid_of(text: &str) -> String {
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for b in text.bytes() {
        h ^= u128::from(b);
        h = h.wrapping_mul(0x0000000001000000000000000000013B);
    }
    let hex = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

/// The attribute texts against the FMI standards' spelling, the GUID hash against the FNV
/// specification's published test vectors.
#[cfg(test)]
mod tests {
    use super::*;

    /// `guid_of` is FNV-1a with 128 bits (offset basis 0x6c62272e07bb014262b821756295c58d,
    /// prime 2^88 + 0x13b) printed as a GUID: the FNV specification's published test vectors
    /// for "", "a" and "foobar" (draft-eastlake-fnv, its test program; the same values in many
    /// independent implementations).
    #[test]
    fn guid_of_is_fnv1a_128_per_its_published_test_vectors() {
        for (text, hex) in [
            ("", "6c62272e07bb014262b821756295c58d"),
            ("a", "d228cb696f1a8caf78912b704e4a8964"),
            ("foobar", "343e1662793c64bf6f0d3597ba446f18"),
        ] {
            let want = format!(
                "{{{}-{}-{}-{}-{}}}",
                &hex[0..8],
                &hex[8..12],
                &hex[12..16],
                &hex[16..20],
                &hex[20..32]
            );
            assert_eq!(guid_of(text), want, "{text:?}");
        }
    }

    /// The attribute values of modelDescription.xml, spelled as the FMI 2.0 schema
    /// (fmi2ScalarVariable.xsd: causality, variability; the type elements Real, Integer,
    /// Boolean) spells them.
    #[test]
    fn the_attribute_texts_are_the_schemas() {
        for (c, s) in [
            (Causality::Parameter, "parameter"),
            (Causality::CalculatedParameter, "calculatedParameter"),
            (Causality::Input, "input"),
            (Causality::Output, "output"),
        ] {
            assert_eq!(c.as_str(), s);
        }
        for (v, s) in [
            (Variability::Fixed, "fixed"),
            (Variability::Tunable, "tunable"),
            (Variability::Discrete, "discrete"),
            (Variability::Continuous, "continuous"),
        ] {
            assert_eq!(v.as_str(), s);
        }
        for (t, s) in [
            (Type::Real, "Real"),
            (Type::Integer, "Integer"),
            (Type::Boolean, "Boolean"),
        ] {
            assert_eq!(t.as_str(), s);
        }
    }

    /// The ranges as documented: (0, 1] excludes 0 and everything above 1; [lo, hi] includes
    /// both ends; none contains a non-finite value.
    #[test]
    fn the_ranges_contain_what_their_intervals_do() {
        let cases = [
            (
                Range::Finite,
                &[(-1e308, true), (0.0, true), (f64::INFINITY, false)][..],
            ),
            (
                Range::Positive,
                &[(0.0, false), (-1.0, false), (5e-324, true), (1e308, true)][..],
            ),
            (
                Range::UnitInterval,
                &[
                    (0.0, false),
                    (5e-324, true),
                    (0.5, true),
                    (1.0, true),
                    (1.0 + f64::EPSILON, false),
                    (2.0, false),
                    (-0.5, false),
                ][..],
            ),
            (
                Range::AtLeast(1.0),
                &[(1.0, true), (1.0 - f64::EPSILON, false), (1e300, true)][..],
            ),
            (
                Range::Between(1.0, 3.0),
                &[
                    (1.0, true),
                    (3.0, true),
                    (0.5, false),
                    (3.5, false),
                    (2.0, true),
                ][..],
            ),
        ];
        for (r, xs) in cases {
            for &(x, want) in xs {
                assert_eq!(r.contains(x), want, "{r:?} contains {x:e}");
            }
            assert!(!r.contains(f64::NAN), "{r:?}");
            assert!(!r.contains(f64::NEG_INFINITY), "{r:?}");
        }
    }

    /// FMI 2.0 (2.2.7, 2.2.8): ModelStructure refers to a variable by its index in the list of
    /// ModelVariables, counted from 1; a value reference not in the table has none (0 here).
    #[test]
    fn index_of_is_the_one_based_position_in_model_variables() {
        const VARS: &[Variable] = &[
            var(7, Causality::Input),
            var(3, Causality::Output),
            var(12, Causality::Parameter),
        ];
        const INDEX: [u8; 13] = build_index::<13>(VARS);
        let info = ModelInfo {
            model_identifier: "m",
            description: "",
            version: "1",
            variables: VARS,
            index: &INDEX,
            units: &[],
            log_categories: &[],
            default_experiment: (0.0, 1.0, 0.1),
            states: &[],
            event_indicators: 0,
            indicators: &[],
            max_output_derivative_order: 0,
            max_input_derivative_order: 0,
        };
        for (vr, index) in [(7, 1), (3, 2), (12, 3), (0, 0), (4, 0), (99, 0)] {
            assert_eq!(info.index_of(vr), index, "value reference {vr}");
        }
        assert_eq!(info.lookup(12).map(|v| v.vr), Some(12));
        assert!(info.lookup(4).is_none() && info.lookup(99).is_none());
    }

    const fn var(vr: u32, causality: Causality) -> Variable {
        Variable {
            vr,
            name: "x",
            causality,
            variability: Variability::Continuous,
            ty: Type::Real,
            unit: None,
            start: None,
            range: Range::Finite,
            depends_on: &[],
            derivative_of: None,
            description: "",
        }
    }

    /// The Reals of the XML are xs:double texts that read back to the same f64 (shortest
    /// round trip: 0.1 is written "0.1", not 0.1000000000000000055...); Integer starts are
    /// decimal, Boolean starts "true"/"false" (xs:boolean).
    #[test]
    fn starts_and_reals_are_written_as_xml_schema_texts() {
        for (x, text) in [
            (0.1, "0.1"),
            (-2.5, "-2.5"),
            (1e-300, "1e-300"),
            (2.513e-3, "0.002513"),
            (0.0, "0.0"),
        ] {
            assert_eq!(format_real(x), text);
        }
        for x in [
            797.18,
            13.7e5,
            5e-324,
            f64::MAX,
            -f64::MIN_POSITIVE,
            1.0 / 3.0,
        ] {
            let t = format_real(x);
            assert_eq!(t.parse::<f64>(), Ok(x), "{t}");
        }
        assert_eq!(fmt_start(&Start::Real(0.25)), "0.25");
        assert_eq!(fmt_start(&Start::Integer(-3)), "-3");
        assert_eq!(fmt_start(&Start::Boolean(true)), "true");
        assert_eq!(fmt_start(&Start::Boolean(false)), "false");
    }
}
