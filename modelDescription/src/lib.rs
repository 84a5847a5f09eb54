//! Renders `modelDescription.xml` (serde + quick-xml) and `documentation/index.html` from the
//! variable table of the FMU itself, so value references, names, units, starts and dependencies
//! cannot drift from what the binary does. Written over any [`Model`]'s table
//! ([`render_xml_for`], [`render_html_for`]): the damper (`hydraulic_damper::variables`,
//! [`render_xml`], [`render_html`]) and the quarter-car body (`quarter_car_body::variables`,
//! [`render_vehicle_xml`], [`render_vehicle_html`]).

use full_car_body::FullCar;
use hydraulic_damper::fmi2::{self, CS_CAPABILITIES as CAPABILITIES, ME_CAPABILITIES};
use hydraulic_damper::model::table::{
    format_real, Causality, ModelInfo, Range, Start, Type, Variable,
};
use hydraulic_damper::model::Model;
#[cfg(test)]
use hydraulic_damper::variables::{INFO, VARIABLES};
use hydraulic_damper::Damper;
use quarter_car_body::QuarterCar;

#[cfg(test)]
fn guid() -> String {
    fmi2::guid::<Damper>()
}
use serde::Serialize;

pub mod fmi3;
pub use fmi3::render_xml3;

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct ModelDescription {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@author")]
    author: &'static str,
    #[serde(rename = "@version")]
    version: &'static str,
    #[serde(rename = "@copyright")]
    copyright: &'static str,
    #[serde(rename = "@license")]
    license: &'static str,
    #[serde(rename = "@generationTool")]
    generation_tool: &'static str,
    #[serde(
        rename = "@generationDateAndTime",
        skip_serializing_if = "Option::is_none"
    )]
    generation_date_and_time: Option<String>,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'static str,
    #[serde(rename = "@numberOfEventIndicators")]
    event_indicators: usize,
    #[serde(rename = "ModelExchange")]
    model_exchange: ModelExchange,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation,
    #[serde(rename = "UnitDefinitions")]
    units: UnitDefinitions,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

#[derive(Serialize)]
struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@canInterpolateInputs")]
    interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: i32,
    #[serde(rename = "@canRunAsynchronuously")]
    asynchronous: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    no_memory_management: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    directional_derivative: bool,
}

#[derive(Serialize)]
struct ModelExchange {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@completedIntegratorStepNotNeeded")]
    completed_step_not_needed: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    no_memory_management: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    directional_derivative: bool,
}

#[derive(Serialize)]
struct UnitDefinitions {
    #[serde(rename = "Unit")]
    units: Vec<UnitXml>,
}

#[derive(Serialize)]
struct UnitXml {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "BaseUnit")]
    base: BaseUnit,
}

#[derive(Serialize)]
struct BaseUnit {
    #[serde(rename = "@kg", skip_serializing_if = "is_zero")]
    kg: i32,
    #[serde(rename = "@m", skip_serializing_if = "is_zero")]
    m: i32,
    #[serde(rename = "@s", skip_serializing_if = "is_zero")]
    s: i32,
}

fn is_zero(x: &i32) -> bool {
    *x == 0
}

#[derive(Serialize)]
struct LogCategories {
    #[serde(rename = "Category")]
    categories: Vec<CategoryXml>,
}

#[derive(Serialize)]
struct CategoryXml {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    description: &'static str,
}

#[derive(Serialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start: String,
    #[serde(rename = "@stopTime")]
    stop: String,
    #[serde(rename = "@stepSize")]
    step: String,
}

#[derive(Serialize)]
struct ModelVariables {
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariable>,
}

#[derive(Serialize)]
struct ScalarVariable {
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
    #[serde(rename = "$value")]
    ty: TypeXml,
}

#[derive(Serialize)]
enum TypeXml {
    Real {
        #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
        unit: Option<&'static str>,
        #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
        min: Option<String>,
        #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
        max: Option<String>,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<String>,
        #[serde(rename = "@derivative", skip_serializing_if = "Option::is_none")]
        derivative: Option<usize>,
    },
    Integer {
        #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
        min: Option<i32>,
        #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
        max: Option<i32>,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<i32>,
    },
    Boolean {
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<bool>,
    },
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Outputs")]
    outputs: Unknowns,
    #[serde(rename = "Derivatives")]
    derivatives: Unknowns,
    #[serde(rename = "InitialUnknowns")]
    initial_unknowns: Unknowns,
}

#[derive(Serialize)]
struct Unknowns {
    #[serde(rename = "Unknown")]
    unknowns: Vec<Unknown>,
}

#[derive(Serialize)]
struct Unknown {
    #[serde(rename = "@index")]
    index: usize,
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    dependencies: Option<String>,
    #[serde(rename = "@dependenciesKind", skip_serializing_if = "Option::is_none")]
    dependencies_kind: Option<String>,
}

/// The FMI `min`/`max` attributes of a range. FMI bounds are inclusive; where the range excludes
/// its end (`Positive`: > 0, `UnitInterval`: (0, 1]) the bound is still declared, and the
/// variable's description says that the end itself is excluded (checked by a test below).
pub fn bounds(r: Range) -> (Option<f64>, Option<f64>) {
    match r {
        Range::Finite => (None, None),
        Range::Positive => (Some(0.0), None),
        Range::UnitInterval => (Some(0.0), Some(1.0)),
        Range::AtLeast(m) => (Some(m), None),
        Range::Between(lo, hi) => (Some(lo), Some(hi)),
    }
}

/// Does the range exclude its declared `min`?
pub fn min_is_exclusive(r: Range) -> bool {
    matches!(r, Range::Positive | Range::UnitInterval)
}

/// `author` of modelDescription.xml.
pub const AUTHOR: &str = "The HydraulicDamper developers";
/// `copyright` of modelDescription.xml.
pub const COPYRIGHT: &str = "Copyright (c) 2026 The HydraulicDamper developers";
/// `license` of modelDescription.xml: the workspace's license (Cargo.toml).
pub const LICENSE: &str = env!("CARGO_PKG_LICENSE");
/// The paper the model implements (docs/model.md).
pub const PAPER_TITLE: &str =
    "Analysis of a Modified Passive Hydraulic Damper with Variable Damping Characteristics";
/// docs/model.md, rendered into documentation/index.html.
pub const MODEL_MD: &str = include_str!("../../docs/model.md");

/// Where the generation time comes from (reproducible builds: never the wall clock).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GenerationTime {
    /// `SOURCE_DATE_EPOCH` (seconds since 1970, UTC) was set.
    SourceDateEpoch(i64),
    /// The committer date of `HEAD` (`git log -1 --format=%ct`).
    GitCommit(i64),
    /// Neither: `generationDateAndTime` is left out, with the reason.
    Unknown(String),
}

/// The generation time of this build: `SOURCE_DATE_EPOCH` if set, else the commit date of the
/// checkout that holds this crate, else unknown (the attribute is optional in FMI 2.0).
pub fn generation_time() -> GenerationTime {
    generation_time_from(
        std::env::var("SOURCE_DATE_EPOCH").ok().as_deref(),
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")),
    )
}

/// [`generation_time`] for a given `SOURCE_DATE_EPOCH` value and checkout directory.
pub fn generation_time_from(
    source_date_epoch: Option<&str>,
    checkout: &std::path::Path,
) -> GenerationTime {
    if let Some(s) = source_date_epoch {
        return match s.trim().parse::<i64>() {
            Ok(t) => GenerationTime::SourceDateEpoch(t),
            Err(_) => GenerationTime::Unknown(format!("SOURCE_DATE_EPOCH={s:?} is not an integer")),
        };
    }
    let out = std::process::Command::new("git")
        .arg("-C")
        .arg(checkout)
        .args(["log", "-1", "--format=%ct"])
        .output();
    match out {
        Ok(o) if o.status.success() => {
            let text = String::from_utf8_lossy(&o.stdout);
            match text.trim().parse::<i64>() {
                Ok(t) => GenerationTime::GitCommit(t),
                Err(_) => GenerationTime::Unknown(format!("git log printed {:?}", text.trim())),
            }
        }
        Ok(o) => GenerationTime::Unknown(format!(
            "not a git checkout ({})",
            String::from_utf8_lossy(&o.stderr).trim()
        )),
        Err(e) => GenerationTime::Unknown(format!("cannot run git: {e}")),
    }
}

/// Seconds since 1970-01-01T00:00:00Z as an `xs:dateTime` in UTC, `YYYY-MM-DDThh:mm:ssZ`.
pub fn format_utc(t: i64) -> String {
    let (days, secs) = (t.div_euclid(86_400), t.rem_euclid(86_400));
    // Civil date from days since the epoch (H. Hinnant's algorithm, proleptic Gregorian).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        secs / 3600,
        secs % 3600 / 60,
        secs % 60
    )
}

/// `generationDateAndTime`, or None (with a warning on stderr) when the time is unknown.
fn generation_date_and_time() -> Option<String> {
    match generation_time() {
        GenerationTime::SourceDateEpoch(t) | GenerationTime::GitCommit(t) => Some(format_utc(t)),
        GenerationTime::Unknown(why) => {
            eprintln!(
                "model-description: generationDateAndTime left out: {why}; set SOURCE_DATE_EPOCH"
            );
            None
        }
    }
}

fn capability(name: &str) -> bool {
    CAPABILITIES.iter().any(|(n, on)| *n == name && *on)
}

fn me_capability(name: &str) -> bool {
    ME_CAPABILITIES.iter().any(|(n, on)| *n == name && *on)
}

/// `initial` of a variable: parameters exact; outputs with a start value (continuous states)
/// exact, other outputs and calculated parameters calculated; inputs none.
fn initial_of(v: &Variable) -> Option<&'static str> {
    match v.causality {
        Causality::Output if v.start.is_some() => Some("exact"),
        Causality::CalculatedParameter | Causality::Output => Some("calculated"),
        Causality::Parameter => Some("exact"),
        Causality::Input => None,
    }
}

fn scalar(info: &ModelInfo, v: &Variable) -> ScalarVariable {
    let initial = initial_of(v);
    let (min, max) = bounds(v.range);
    let ty = match v.ty {
        Type::Real => TypeXml::Real {
            unit: v.unit,
            min: min.map(format_real),
            max: max.map(format_real),
            start: match v.start {
                Some(Start::Real(x)) => Some(format_real(x)),
                _ => None,
            },
            derivative: v.derivative_of.map(|s| info.index_of(s)),
        },
        Type::Integer => TypeXml::Integer {
            // Integer ranges are whole numbers (n >= 1); the cast is exact.
            min: min.map(|x| x as i32),
            max: max.map(|x| x as i32),
            start: match v.start {
                Some(Start::Integer(i)) => Some(i),
                _ => None,
            },
        },
        Type::Boolean => TypeXml::Boolean {
            start: match v.start {
                Some(Start::Boolean(b)) => Some(b),
                _ => None,
            },
        },
    };
    ScalarVariable {
        name: v.name,
        value_reference: v.vr(),
        description: v.description,
        causality: v.causality.as_str(),
        variability: v.variability.as_str(),
        initial,
        ty,
    }
}

/// The Unknown of `v` with its direct dependencies on the inputs (and, for a model with
/// several continuous states, the states) (all "dependent").
fn with_dependencies(info: &ModelInfo, v: &Variable) -> Unknown {
    let deps: Vec<String> = v
        .depends_on
        .iter()
        .map(|d| info.index_of(*d).to_string())
        .collect();
    Unknown {
        index: info.index_of(v.vr),
        dependencies_kind: Some(vec!["dependent"; deps.len()].join(" ")),
        dependencies: Some(deps.join(" ")),
    }
}

/// UnitDefinitions: every unit of the table with its SI base-unit exponents (both standards).
fn unit_definitions(info: &ModelInfo) -> UnitDefinitions {
    UnitDefinitions {
        units: info
            .units
            .iter()
            .map(|u| UnitXml {
                name: u.name,
                base: BaseUnit {
                    kg: u.kg,
                    m: u.m,
                    s: u.s,
                },
            })
            .collect(),
    }
}

fn model_structure(info: &ModelInfo) -> ModelStructure {
    let outputs = info
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| with_dependencies(info, v))
        .collect();
    // The state derivatives (Model Exchange): der(energy) = lossPower, depending on v_rel.
    let derivatives = info
        .variables
        .iter()
        .filter(|v| v.derivative_of.is_some())
        .map(|v| with_dependencies(info, v))
        .collect();
    // Calculated outputs (the state derivative among them) and calculated parameters, in
    // index order; they depend on the parameters and (outputs) the inputs, so the dependencies
    // attribute is left out ("all"). The state `energy` has initial = exact and is not one.
    let initial_unknowns = info
        .variables
        .iter()
        .filter(|v| initial_of(v) == Some("calculated"))
        .map(|v| Unknown {
            index: info.index_of(v.vr),
            dependencies: None,
            dependencies_kind: None,
        })
        .collect();
    ModelStructure {
        outputs: Unknowns { unknowns: outputs },
        derivatives: Unknowns {
            unknowns: derivatives,
        },
        initial_unknowns: Unknowns {
            unknowns: initial_unknowns,
        },
    }
}

/// The damper's modelDescription.xml text.
pub fn render_xml() -> Result<String, quick_xml::SeError> {
    render_xml_for::<Damper>()
}

/// The quarter-car body's modelDescription.xml text.
pub fn render_vehicle_xml() -> Result<String, quick_xml::SeError> {
    render_xml_for::<QuarterCar>()
}

/// The full-car body's modelDescription.xml text.
pub fn render_fullcar_xml() -> Result<String, quick_xml::SeError> {
    render_xml_for::<FullCar>()
}

/// The modelDescription.xml text of model `M`, from its table (`M::INFO`).
pub fn render_xml_for<M: Model>() -> Result<String, quick_xml::SeError> {
    let info = M::INFO;
    let (start, stop, step) = info.default_experiment;
    let id = info.model_identifier;
    let md = ModelDescription {
        fmi_version: "2.0",
        model_name: id,
        guid: fmi2::guid::<M>(),
        description: info.description,
        author: AUTHOR,
        version: info.version,
        copyright: COPYRIGHT,
        license: LICENSE,
        generation_tool: "HydraulicDamper build-fmu (Rust, serde + quick-xml)",
        generation_date_and_time: generation_date_and_time(),
        naming: "flat",
        event_indicators: info.event_indicators,
        model_exchange: ModelExchange {
            model_identifier: id,
            needs_execution_tool: me_capability("needsExecutionTool"),
            completed_step_not_needed: me_capability("completedIntegratorStepNotNeeded"),
            once_per_process: me_capability("canBeInstantiatedOnlyOncePerProcess"),
            no_memory_management: me_capability("canNotUseMemoryManagementFunctions"),
            get_set_state: me_capability("canGetAndSetFMUstate"),
            serialize_state: me_capability("canSerializeFMUstate"),
            directional_derivative: me_capability("providesDirectionalDerivative"),
        },
        co_simulation: CoSimulation {
            model_identifier: id,
            needs_execution_tool: capability("needsExecutionTool"),
            variable_step: capability("canHandleVariableCommunicationStepSize"),
            interpolate_inputs: capability("canInterpolateInputs"),
            max_output_derivative_order: info.max_output_derivative_order,
            asynchronous: capability("canRunAsynchronuously"),
            once_per_process: capability("canBeInstantiatedOnlyOncePerProcess"),
            no_memory_management: capability("canNotUseMemoryManagementFunctions"),
            get_set_state: capability("canGetAndSetFMUstate"),
            serialize_state: capability("canSerializeFMUstate"),
            directional_derivative: capability("providesDirectionalDerivative"),
        },
        units: unit_definitions(info),
        log_categories: LogCategories {
            categories: fmi2::log_categories::<M>()
                .into_iter()
                .map(|(name, description)| CategoryXml { name, description })
                .collect(),
        },
        default_experiment: DefaultExperiment {
            start: format_real(start),
            stop: format_real(stop),
            step: format_real(step),
        },
        model_variables: ModelVariables {
            variables: info.variables.iter().map(|v| scalar(info, v)).collect(),
        },
        model_structure: model_structure(info),
    };
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    md.serialize(ser)?;
    Ok(format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n"
    ))
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The damper's variable table as Markdown rows (used by the HTML page and checked against
/// docs/interface-tables.md).
pub fn variable_rows() -> Vec<[String; 8]> {
    variable_rows_of(Damper::INFO)
}

/// The variable table of a model as Markdown rows.
pub fn variable_rows_of(info: &ModelInfo) -> Vec<[String; 8]> {
    info.variables
        .iter()
        .map(|v| {
            let start = match v.start {
                Some(Start::Real(x)) => format_real(x),
                Some(Start::Integer(i)) => i.to_string(),
                Some(Start::Boolean(b)) => b.to_string(),
                None => String::new(),
            };
            [
                v.vr().to_string(),
                v.name.to_string(),
                v.causality.as_str().to_string(),
                v.variability.as_str().to_string(),
                v.ty.as_str().to_string(),
                v.unit.unwrap_or("").to_string(),
                start,
                v.description.to_string(),
            ]
        })
        .collect()
}

/// The damper's interface table in Markdown, as docs/interface-tables.md shows it.
pub fn interface_table_markdown() -> String {
    interface_table_markdown_of(Damper::INFO)
}

/// The interface table of a model in Markdown.
pub fn interface_table_markdown_of(info: &ModelInfo) -> String {
    let mut t = String::from(
        "| vr | name | causality | variability | type | unit | start | description |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in variable_rows_of(info) {
        t.push_str(&format!("| {} |\n", r.join(" | ")));
    }
    t
}

/// docs/model.md as HTML (CommonMark with tables, pulldown-cmark).
pub fn model_html() -> String {
    markdown_html(MODEL_MD)
}

/// Markdown as HTML (CommonMark with tables, pulldown-cmark).
pub fn markdown_html(md: &str) -> String {
    let opts = pulldown_cmark::Options::ENABLE_TABLES;
    let mut out = String::new();
    pulldown_cmark::html::push_html(&mut out, pulldown_cmark::Parser::new_ext(md, opts));
    out
}

/// docs/vehicle-fmu.md, rendered into the quarter-car body's documentation/index.html.
pub const VEHICLE_MD: &str = include_str!("../../docs/vehicle-fmu.md");

/// The quarter-car body's documentation/index.html (docs/vehicle-fmu.md, the variable table, the
/// capabilities).
pub fn render_vehicle_html() -> String {
    render_html_for::<QuarterCar>(
        "In Model Exchange the four continuous states are x_s, v_s, x_u, v_u (no event \
indicators); in Co-Simulation fmi2DoStep integrates them with classical RK4 on internal steps of at \
most h_sub, split at the bump's edges.",
        "Outputs s_rel, v_rel depend on the states only (no direct feedthrough to the damper); a_s, \
a_u and the tyre loads are direct feedthrough of the inputs f and x_i.",
        VEHICLE_MD,
    )
}

/// The full-car body's documentation/index.html (docs/vehicle-fmu.md, the variable table, the
/// capabilities).
pub fn render_fullcar_html() -> String {
    render_html_for::<FullCar>(
        "In Model Exchange the 14 continuous states are z, theta, phi, z_u_FL..RR and their rates \
v_z, w_theta, w_phi, v_u_FL..RR (no event indicators; the wheels' lift-off is a kink of the tyre force \
that is not located); in Co-Simulation fmi2DoStep integrates them with classical RK4 on internal steps \
of at most h_sub, split at the built-in road event's edges of each axle.",
        "Outputs s_rel_*, v_rel_* depend on the states only (no direct feedthrough to the dampers); \
the accelerations are direct feedthrough of the damper forces f_*, the wheels' accelerations and the \
tyre loads of the road inputs x_road_*.",
        VEHICLE_MD,
    )
}

/// documentation/index.html: the model documentation (docs/model.md: the paper, the equations,
/// the decisions, the sign convention), the variable table and the capabilities.
pub fn render_html() -> String {
    render_html_for::<Damper>(
        "In Model Exchange <code>energy</code> is the continuous state (der(energy) = lossPower) and the
valve a discrete state with two event indicators, v_rel - v_open and v_rel + v_open.",
        "Outputs are direct feedthrough: after fmi2SetReal of the inputs, fmi2GetReal returns the outputs
for those inputs at the same communication point.",
        MODEL_MD,
    )
}

/// documentation/index.html of model `M`: two paragraphs of HTML (`states`: its states and
/// events, `outputs`: how its outputs depend on its inputs), the variable table, the
/// capabilities and the Markdown document `doc`.
pub fn render_html_for<M: Model>(states: &str, outputs: &str, doc: &str) -> String {
    let info = M::INFO;
    let mut rows = String::new();
    for r in variable_rows_of(info) {
        rows.push_str("<tr>");
        for cell in r {
            rows.push_str(&format!("<td>{}</td>", html_escape(&cell)));
        }
        rows.push_str("</tr>\n");
    }
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{id}</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto}}table{{border-collapse:collapse}}td,th{{border:1px solid #aaa;padding:2px 6px}}code{{background:#eee}}pre{{background:#f4f4f4;padding:0.5em}}</style>
</head><body>
<h1>{id} {version}</h1>
<p>{desc}. FMI 2.0 Co-Simulation and Model Exchange FMU (one binary), GUID <code>{guid}</code>.
{states}</p>
<p>Reference paper: <cite>{paper}</cite>. Author: {author}. {copyright}. License: {license}.</p>
<p>{outputs}</p>
<h2>Variables</h2>
<p>Declared <code>min</code>/<code>max</code> are inclusive in FMI; where a parameter must be strictly
greater than its <code>min</code>, its description says so.</p>
<table><tr><th>vr</th><th>name</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>start</th><th>description</th></tr>
{rows}</table>
<h2>Capabilities</h2>
<p>{caps}; maxOutputDerivativeOrder = {order}.</p>
<hr>
{model}
</body></html>
"#,
        id = info.model_identifier,
        version = info.version,
        desc = html_escape(info.description),
        guid = fmi2::guid::<M>(),
        paper = html_escape(PAPER_TITLE),
        author = html_escape(AUTHOR),
        copyright = html_escape(COPYRIGHT),
        license = html_escape(LICENSE),
        rows = rows,
        caps = CAPABILITIES
            .iter()
            .map(|(n, on)| format!("{n} = {on}"))
            .collect::<Vec<_>>()
            .join(", "),
        order = info.max_output_derivative_order,
        model = markdown_html(doc),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn xml_has_every_variable_with_its_value_reference() {
        let xml = render_xml().unwrap();
        for v in VARIABLES {
            let needle = format!("name=\"{}\" valueReference=\"{}\"", v.name, v.vr());
            assert!(xml.contains(&needle), "missing {needle}");
        }
        assert!(xml.contains(&format!("guid=\"{}\"", guid())));
        assert!(xml.contains("modelIdentifier=\"HydraulicDamper\""));
    }

    #[test]
    fn docs_interface_tables_show_the_current_interface_table() {
        let doc = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../docs/interface-tables.md"
        ))
        .unwrap();
        let table = interface_table_markdown();
        assert!(
            doc.contains(&table),
            "docs/interface-tables.md's FMI 2.0 interface table is out of date; it must contain:\n{table}"
        );
    }

    #[test]
    fn min_and_max_equal_the_ranges() {
        let xml = render_xml().unwrap();
        for v in VARIABLES {
            let start = xml
                .find(&format!("name=\"{}\" valueReference", v.name))
                .unwrap();
            let end = start + xml[start..].find("</ScalarVariable>").unwrap();
            let element = &xml[start..end];
            let (min, max) = bounds(v.range);
            let text = |x: f64| match v.ty {
                Type::Integer => format!("{}", x as i64),
                _ => format_real(x),
            };
            for (attr, want) in [("min", min), ("max", max)] {
                let found = element
                    .split(&format!(" {attr}=\""))
                    .nth(1)
                    .map(|r| r.split('"').next().unwrap().to_string());
                assert_eq!(found, want.map(text), "{} {attr}", v.name);
            }
            // Every parameter that has a range has a bound, and every exclusive bound is
            // explained in the description.
            if v.causality == Causality::Parameter && v.ty != Type::Boolean {
                assert!(min.is_some(), "{} has no min", v.name);
            }
            if min_is_exclusive(v.range) {
                assert!(
                    v.description.contains("excluded"),
                    "{}: the description must say that min = {} is excluded",
                    v.name,
                    min.unwrap()
                );
            }
        }
        // Spot checks written out by hand.
        let cd1 = &xml[xml.find("name=\"Cd1\"").unwrap()..];
        let cd1 = &cd1[..cd1.find("</ScalarVariable>").unwrap()];
        assert!(
            cd1.contains(" min=\"0.0\"") && cd1.contains(" max=\"1.0\""),
            "{cd1}"
        );
        let gamma = &xml[xml.find("name=\"gamma\"").unwrap()..];
        let gamma = &gamma[..gamma.find("</ScalarVariable>").unwrap()];
        assert!(
            gamma.contains(" min=\"1.0\"") && !gamma.contains(" max="),
            "{gamma}"
        );
        let n = &xml[xml.find("name=\"n\"").unwrap()..];
        let n = &n[..n.find("</ScalarVariable>").unwrap()];
        assert!(n.contains("<Integer min=\"1\""), "{n}");
    }

    #[test]
    fn generation_metadata_is_present_and_reproducible() {
        let xml = render_xml().unwrap();
        for attr in [
            "author",
            "version",
            "copyright",
            "license",
            "generationTool",
        ] {
            assert!(xml.contains(&format!(" {attr}=\"")), "no {attr}");
        }
        assert!(xml.contains(" license=\"MIT\""));
        // Rendering twice gives the same text: no wall clock in it.
        assert_eq!(xml, render_xml().unwrap());
        match generation_time() {
            GenerationTime::SourceDateEpoch(t) | GenerationTime::GitCommit(t) => {
                assert!(xml.contains(&format!(" generationDateAndTime=\"{}\"", format_utc(t))));
            }
            GenerationTime::Unknown(_) => assert!(!xml.contains("generationDateAndTime")),
        }
    }

    #[test]
    fn generation_time_sources() {
        assert_eq!(
            generation_time_from(Some("1000000000"), Path::new(".")),
            GenerationTime::SourceDateEpoch(1_000_000_000)
        );
        assert!(matches!(
            generation_time_from(Some("yesterday"), Path::new(".")),
            GenerationTime::Unknown(_)
        ));
        // A directory that is no git checkout: unknown, and the attribute is left out.
        let dir = std::env::temp_dir().join(format!("md-no-git-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let outside = std::process::Command::new("git")
            .arg("-C")
            .arg(&dir)
            .args(["rev-parse", "--git-dir"])
            .output()
            .map(|o| !o.status.success())
            .unwrap_or(true);
        if outside {
            assert!(matches!(
                generation_time_from(None, &dir),
                GenerationTime::Unknown(_)
            ));
        }
        std::fs::remove_dir_all(&dir).unwrap();
        // In this checkout: the committer date of HEAD, as git prints it in ISO form.
        let here = Path::new(env!("CARGO_MANIFEST_DIR"));
        if let GenerationTime::GitCommit(t) = generation_time_from(None, here) {
            let iso = std::process::Command::new("git")
                .arg("-C")
                .arg(here)
                .args(["log", "-1", "--date=iso-strict-local", "--format=%cd"])
                .env("TZ", "UTC")
                .output()
                .unwrap();
            let iso = String::from_utf8(iso.stdout).unwrap();
            // 2026-12-15T14:47:35+00:00 -> 2026-12-15T14:47:35Z
            assert_eq!(format_utc(t), iso.trim().replace("+00:00", "Z"));
        }
    }

    #[test]
    fn utc_formatting_matches_known_dates() {
        // Independent values: `date -u -d @T +%Y-%m-%dT%H:%M:%SZ`.
        assert_eq!(format_utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(format_utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(format_utc(1_798_761_599), "2026-12-31T23:59:59Z");
        assert_eq!(format_utc(4_107_542_400), "2100-03-01T00:00:00Z");
        assert_eq!(format_utc(-1), "1969-12-31T23:59:59Z");
    }

    #[test]
    fn html_includes_the_model_documentation_and_the_paper_title() {
        let html = render_html();
        assert!(html.contains(PAPER_TITLE));
        assert!(html.contains("<h1>The damper model</h1>"));
        assert!(html.contains("D14"));
        assert!(html.contains("<table>"), "the markdown tables are rendered");
        assert!(!html.contains("shared/paper"));
    }

    #[test]
    fn every_calculated_output_is_an_initial_unknown() {
        let ms = model_structure(&INFO);
        for u in &ms.outputs.unknowns {
            let v = &VARIABLES[u.index - 1];
            if initial_of(v) != Some("calculated") {
                assert!(
                    v.start.is_some(),
                    "{} has no start but is not calculated",
                    v.name
                );
                continue;
            }
            assert!(ms
                .initial_unknowns
                .unknowns
                .iter()
                .any(|i| i.index == u.index));
        }
    }

    #[test]
    fn vehicle_xml_has_its_variables_states_in_order_and_its_own_identifier() {
        use quarter_car_body::variables as qv;
        let xml = render_vehicle_xml().unwrap();
        assert!(xml.contains("modelIdentifier=\"QuarterCarBody\""));
        assert!(xml.contains(&format!("guid=\"{}\"", quarter_car_body::guid())));
        for v in qv::VARIABLES {
            let needle = format!("name=\"{}\" valueReference=\"{}\"", v.name, v.vr());
            assert!(xml.contains(&needle), "missing {needle}");
        }
        // <Derivatives> in the order of the states, each naming its state.
        let info = &qv::INFO;
        let ms = model_structure(info);
        let states: Vec<u32> = ms
            .derivatives
            .unknowns
            .iter()
            .map(|u| info.variables[u.index - 1].derivative_of.unwrap())
            .collect();
        let want: Vec<u32> = info.states.iter().map(|(vr, _)| *vr).collect();
        assert_eq!(states, want);
        assert!(xml.contains("numberOfEventIndicators=\"0\""));
        assert!(xml.contains("maxOutputDerivativeOrder=\"0\""));
        // the road's declared range
        assert!(xml.contains("min=\"0\" max=\"2\" start=\"0\""));
        let html = render_vehicle_html();
        assert!(html.contains("<h1>QuarterCarBody "));
        assert!(html.contains("<title>QuarterCarBody</title>"));
        assert!(!html.contains("relief valve"));
    }

    #[test]
    fn fullcar_xml_has_its_variables_states_in_order_and_its_own_identifier() {
        use full_car_body::variables as fv;
        let xml = render_fullcar_xml().unwrap();
        assert!(xml.contains("modelIdentifier=\"FullCarBody\""));
        assert!(xml.contains(&format!("guid=\"{}\"", full_car_body::guid())));
        for v in fv::VARIABLES {
            let needle = format!("name=\"{}\" valueReference=\"{}\"", v.name, v.vr());
            assert!(xml.contains(&needle), "missing {needle}");
            if let Some(u) = v.unit {
                assert!(fv::UNITS.iter().any(|d| d.name == u), "{} uses {u}", v.name);
            }
        }
        let info = &fv::INFO;
        let ms = model_structure(info);
        let states: Vec<u32> = ms
            .derivatives
            .unknowns
            .iter()
            .map(|u| info.variables[u.index - 1].derivative_of.unwrap())
            .collect();
        let want: Vec<u32> = info.states.iter().map(|(vr, _)| *vr).collect();
        assert_eq!(states, want);
        assert_eq!(states.len(), 14);
        assert!(xml.contains("numberOfEventIndicators=\"0\""));
        let html = render_fullcar_html();
        assert!(html.contains("<h1>FullCarBody "));
        assert!(html.contains("s_rel_RR"));
    }

    #[test]
    fn every_vehicle_unit_is_defined() {
        use quarter_car_body::variables as qv;
        for v in qv::VARIABLES {
            if let Some(u) = v.unit {
                assert!(qv::UNITS.iter().any(|d| d.name == u), "{} uses {u}", v.name);
            }
        }
    }
}
