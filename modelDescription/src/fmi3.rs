//! The FMI 3.0 modelDescription.xml, rendered from the same variable table as the FMI 2.0 one
//! (the same names, value references, units, descriptions, start values and min/max) with FMI 3.0
//! types: Float64 for Real, Int32 for Integer, Boolean. FMI 3.0 also lists the independent
//! variable `time` (value reference 0) and the event indicators as variables (the model's
//! `indicators`, local Float64).

use fmi_layer::fmi3::{self as f3, CS_CAPABILITIES, ME_CAPABILITIES, TIME_VR};
use fmi_layer::model::table::{format_real, Causality, ModelInfo, Start, Type, Variable};
use fmi_layer::model::Model;
use serde::Serialize;

use super::{initial_of, CategoryXml, DefaultExperiment, LogCategories, UnitDefinitions};

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct ModelDescription3 {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@instantiationToken")]
    token: String,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@version")]
    version: &'static str,
    #[serde(rename = "@generationTool")]
    generation_tool: &'static str,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'static str,
    #[serde(rename = "ModelExchange")]
    model_exchange: Interface,
    #[serde(rename = "CoSimulation")]
    co_simulation: Interface,
    #[serde(rename = "UnitDefinitions")]
    units: UnitDefinitions,
    #[serde(rename = "TypeDefinitions")]
    types: TypeDefinitions,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables3,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure3,
}

/// `<ModelExchange>` / `<CoSimulation>`: the capability flags as attributes.
struct Interface {
    model_identifier: &'static str,
    flags: &'static [(&'static str, bool)],
    max_output_derivative_order: Option<i32>,
}

impl Serialize for Interface {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("Interface", self.flags.len() + 2)?;
        st.serialize_field("@modelIdentifier", self.model_identifier)?;
        for (name, on) in self.flags {
            // serde needs 'static keys: the capability names are 'static.
            let key: &'static str = leak_attr(name);
            st.serialize_field(key, on)?;
        }
        if let Some(n) = self.max_output_derivative_order {
            st.serialize_field("@maxOutputDerivativeOrder", &n)?;
        }
        st.end()
    }
}

/// "@name" for an attribute (the names are a fixed, small set: leaked once per render).
fn leak_attr(name: &str) -> &'static str {
    Box::leak(format!("@{name}").into_boxed_str())
}

/// One `<Float64Type>` per unit, named after the unit: the variables refer to it with
/// `declaredType` (the Reference FMUs' style; the `fmi` crate's FMI 3.0 reader accepts units
/// only there).
#[derive(Serialize)]
struct TypeDefinitions {
    #[serde(rename = "Float64Type")]
    types: Vec<Float64Type>,
}

#[derive(Serialize)]
struct Float64Type {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@unit")]
    unit: &'static str,
}

#[derive(Serialize)]
struct ModelVariables3 {
    #[serde(rename = "$value")]
    variables: Vec<Var3>,
}

#[derive(Serialize)]
struct Common {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'static str>,
}

#[derive(Serialize)]
enum Var3 {
    Float64 {
        #[serde(flatten)]
        common: Common,
        #[serde(rename = "@declaredType", skip_serializing_if = "Option::is_none")]
        unit: Option<&'static str>,
        #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
        min: Option<String>,
        #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
        max: Option<String>,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<String>,
        #[serde(rename = "@derivative", skip_serializing_if = "Option::is_none")]
        derivative: Option<u32>,
    },
    Int32 {
        #[serde(flatten)]
        common: Common,
        #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
        min: Option<i32>,
        #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
        max: Option<i32>,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<i32>,
    },
    Boolean {
        #[serde(flatten)]
        common: Common,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<bool>,
    },
}

#[derive(Serialize)]
struct ModelStructure3 {
    #[serde(rename = "$value")]
    unknowns: Vec<Unknown3>,
}

#[derive(Serialize)]
struct Dep {
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    dependencies: Option<String>,
    #[serde(rename = "@dependenciesKind", skip_serializing_if = "Option::is_none")]
    dependencies_kind: Option<String>,
}

#[derive(Serialize)]
enum Unknown3 {
    Output(Dep),
    ContinuousStateDerivative(Dep),
    InitialUnknown(Dep),
    EventIndicator(Dep),
}

fn dep(vr: u32, deps: Option<&[u32]>) -> Dep {
    Dep {
        value_reference: vr,
        dependencies: deps.map(|d| {
            d.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(" ")
        }),
        dependencies_kind: deps.map(|d| vec!["dependent"; d.len()].join(" ")),
    }
}

fn var3(v: &Variable) -> Var3 {
    let common = Common {
        name: v.name,
        value_reference: v.vr,
        description: v.description,
        causality: v.causality.as_str(),
        variability: v.variability.as_str(),
        initial: initial_of(v),
    };
    // The declared ranges, as in the FMI 2.0 XML (the same helper).
    let (min, max) = crate::bounds(v.range);
    match v.ty {
        Type::Real => Var3::Float64 {
            common,
            unit: v.unit,
            min: min.map(format_real),
            max: max.map(format_real),
            start: match v.start {
                Some(Start::Real(x)) => Some(format_real(x)),
                _ => None,
            },
            derivative: v.derivative_of,
        },
        Type::Integer => Var3::Int32 {
            common,
            min: min.map(|x| x as i32),
            max: max.map(|x| x as i32),
            start: match v.start {
                Some(Start::Integer(i)) => Some(i),
                _ => None,
            },
        },
        Type::Boolean => Var3::Boolean {
            common,
            start: match v.start {
                Some(Start::Boolean(b)) => Some(b),
                _ => None,
            },
        },
    }
}

fn model_variables(info: &ModelInfo) -> Vec<Var3> {
    let mut vars = vec![Var3::Float64 {
        common: Common {
            name: "time",
            value_reference: TIME_VR,
            description: "Simulation time (the independent variable)",
            causality: "independent",
            variability: "continuous",
            initial: None,
        },
        unit: None,
        min: None,
        max: None,
        start: None,
        derivative: None,
    }];
    vars.extend(info.variables.iter().map(var3));
    vars.extend(info.indicators.iter().map(|z| Var3::Float64 {
        common: Common {
            name: z.name,
            value_reference: z.vr,
            description: z.description,
            causality: "local",
            variability: "continuous",
            initial: None,
        },
        unit: z.unit,
        min: None,
        max: None,
        start: None,
        derivative: None,
    }));
    vars
}

fn model_structure(info: &ModelInfo) -> Vec<Unknown3> {
    let mut u = Vec::new();
    for v in info
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
    {
        u.push(Unknown3::Output(dep(v.vr, Some(v.depends_on))));
    }
    for v in info.variables.iter().filter(|v| v.derivative_of.is_some()) {
        u.push(Unknown3::ContinuousStateDerivative(dep(
            v.vr,
            Some(v.depends_on),
        )));
    }
    // As in FMI 2.0: the calculated outputs (the state derivative among them) and calculated
    // parameters; dependencies left out ("all").
    for v in info
        .variables
        .iter()
        .filter(|v| initial_of(v) == Some("calculated"))
    {
        u.push(Unknown3::InitialUnknown(dep(v.vr, None)));
    }
    for z in info.indicators {
        u.push(Unknown3::EventIndicator(dep(z.vr, Some(z.depends_on))));
    }
    u
}

/// The FMI 3.0 modelDescription.xml text of model `M`, from its table (`M::INFO`).
pub fn render_xml3_for<M: Model>() -> Result<String, quick_xml::SeError> {
    let info = M::INFO;
    let (start, stop, step) = info.default_experiment;
    let md = ModelDescription3 {
        fmi_version: "3.0",
        model_name: info.model_identifier,
        token: f3::instantiation_token::<M>(),
        description: info.description,
        version: info.version,
        generation_tool: "HydraulicDamper build-fmu (Rust, serde + quick-xml)",
        naming: "flat",
        model_exchange: Interface {
            model_identifier: info.model_identifier,
            flags: ME_CAPABILITIES,
            max_output_derivative_order: None,
        },
        co_simulation: Interface {
            model_identifier: info.model_identifier,
            flags: CS_CAPABILITIES,
            max_output_derivative_order: Some(info.max_output_derivative_order),
        },
        types: TypeDefinitions {
            types: info
                .units
                .iter()
                .map(|u| Float64Type {
                    name: u.name,
                    unit: u.name,
                })
                .collect(),
        },
        units: super::unit_definitions(info),
        log_categories: LogCategories {
            categories: fmi_layer::fmi2::log_categories::<M>()
                .into_iter()
                .map(|(name, description)| CategoryXml {
                    name,
                    description: leak_text(description.replace("fmi2", "fmi3")),
                })
                .collect(),
        },
        default_experiment: DefaultExperiment {
            start: format_real(start),
            stop: format_real(stop),
            step: format_real(step),
        },
        model_variables: ModelVariables3 {
            variables: model_variables(info),
        },
        model_structure: ModelStructure3 {
            unknowns: model_structure(info),
        },
    };
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    md.serialize(ser)?;
    Ok(format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n"
    ))
}

fn leak_text(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

/// The interface table of a model in FMI 3.0 terms (docs/interface-tables.md): the variables of
/// the FMI 3.0 modelDescription.xml grouped by element, causality and variability (from the same
/// table as the XML; `docs_interface_tables_show_the_fmi3_interface_table` checks that
/// docs/interface-tables.md holds the damper's).
pub fn interface_table3_markdown_of(info: &ModelInfo) -> String {
    let mut rows: Vec<(String, &'static str, Vec<String>)> = vec![(
        "`<Float64>` independent, continuous".into(),
        "— (the time argument of the FMI 2.0 functions)",
        vec![format!("{TIME_VR} time (s)")],
    )];
    for v in info.variables {
        let (elem, fmi2) = match v.ty {
            Type::Real => ("Float64", "Real"),
            Type::Integer => ("Int32", "Integer"),
            Type::Boolean => ("Boolean", "Boolean"),
        };
        let kind = format!(
            "`<{elem}>` {}, {}",
            v.causality.as_str(),
            v.variability.as_str()
        );
        let (min, max) = crate::bounds(v.range);
        let mut item = format!("{} {}", v.vr, v.name);
        let mut extra = Vec::new();
        if let Some(u) = v.unit {
            extra.push(u.to_string());
        }
        match (min, max) {
            (Some(a), Some(b)) => extra.push(format!("[{a}, {b}]")),
            (Some(a), None) => extra.push(format!("min {a}")),
            _ => {}
        }
        if !extra.is_empty() {
            item.push_str(&format!(" ({})", extra.join(", ")));
        }
        match rows.iter_mut().find(|(k, _, _)| *k == kind) {
            Some((_, _, items)) => items.push(item),
            None => rows.push((kind, fmi2, vec![item])),
        }
    }
    rows.push((
        "`<Float64>` local, continuous (the `<EventIndicator>`s)".into(),
        "— (FMI 2.0 only counts event indicators)",
        info.indicators
            .iter()
            .map(|z| format!("{} {} ({})", z.vr, z.name, z.unit.unwrap_or("1")))
            .collect(),
    ));
    let mut out = String::from(
        "| FMI 3.0 variables | value reference, name (unit, declared range) | FMI 2.0 type |\n|---|---|---|\n",
    );
    for (kind, fmi2, items) in rows {
        out.push_str(&format!("| {kind} | {} | {fmi2} |\n", items.join(", ")));
    }
    out
}

#[cfg(test)]
mod tests {
    //! The FMI 3.0 renderer over the damper (a dev-dependency; the library names no model).
    use super::*;
    use hydraulic_damper::variables::{INFO, VARIABLES};
    use hydraulic_damper::Damper;

    fn render_xml3() -> Result<String, quick_xml::SeError> {
        render_xml3_for::<Damper>()
    }

    fn interface_table3_markdown() -> String {
        interface_table3_markdown_of(&INFO)
    }

    #[test]
    fn fmi3_xml_has_every_variable_with_its_value_reference_and_fmi3_type() {
        let xml = render_xml3().unwrap();
        assert!(xml.contains("fmiVersion=\"3.0\""));
        for v in VARIABLES {
            let ty = match v.ty {
                Type::Real => "Float64",
                Type::Integer => "Int32",
                Type::Boolean => "Boolean",
            };
            let needle = format!("<{ty} name=\"{}\" valueReference=\"{}\"", v.name, v.vr);
            assert!(xml.contains(&needle), "{needle} missing");
        }
        for z in INFO.indicators {
            assert!(xml.contains(&format!("<EventIndicator valueReference=\"{}\"", z.vr)));
        }
        assert!(xml.contains(&format!(
            "instantiationToken=\"{}\"",
            f3::instantiation_token::<Damper>()
        )));
    }

    #[test]
    fn docs_interface_tables_show_the_fmi3_interface_table() {
        let doc = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../docs/interface-tables.md"
        ))
        .unwrap();
        let table = interface_table3_markdown();
        assert!(
            doc.contains(&table),
            "docs/interface-tables.md's FMI 3.0 interface table is out of date; it must contain:\n{table}"
        );
    }

    #[test]
    fn fmi3_xml_declares_the_ranges_of_the_fmi2_xml() {
        // The same min/max as FMI 2.0 (one source: the table's ranges), read back per variable.
        let xml = render_xml3().unwrap();
        for v in VARIABLES {
            let at = xml
                .find(&format!(" name=\"{}\" valueReference=\"{}\"", v.name, v.vr))
                .unwrap();
            let elem = &xml[at..at + xml[at..].find("/>").unwrap()];
            let (min, max) = crate::bounds(v.range);
            let fmt = |x: f64| match v.ty {
                Type::Integer => format!("{}", x as i32),
                _ => format_real(x),
            };
            for (attr, want) in [("min", min), ("max", max)] {
                let got = elem
                    .split(&format!(" {attr}=\""))
                    .nth(1)
                    .map(|r| r[..r.find('"').unwrap()].to_string());
                assert_eq!(got, want.map(fmt), "{attr} of {}", v.name);
            }
        }
    }

    #[test]
    fn the_fmi3_token_differs_from_the_fmi2_guid() {
        assert_ne!(
            f3::instantiation_token::<Damper>(),
            fmi_layer::fmi2::guid::<Damper>()
        );
    }
}
