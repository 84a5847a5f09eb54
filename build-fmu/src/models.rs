//! The models build-fmu packages, handed to the generic renderers of the `modelDescription`
//! crate (which names no model): each model's modelDescription.xml (FMI 2.0, and FMI 3.0 for the
//! damper) and its documentation/index.html with the texts that describe that model.

use full_car_body::FullCar;
use hydraulic_damper::Damper;
use model_description::{fmi3::render_xml3_for, render_html_for, render_xml_for};
use quarter_car_body::QuarterCar;

/// docs/model.md, rendered into the damper's documentation/index.html.
pub const MODEL_MD: &str = include_str!("../../docs/model.md");

/// docs/vehicle-fmu.md, rendered into the quarter-car body's documentation/index.html.
pub const VEHICLE_MD: &str = include_str!("../../docs/vehicle-fmu.md");

/// The damper's FMI 2.0 modelDescription.xml text.
pub fn render_xml() -> Result<String, String> {
    render_xml_for::<Damper>().map_err(|e| e.to_string())
}

/// The damper's FMI 3.0 modelDescription.xml text.
pub fn render_xml3() -> Result<String, String> {
    render_xml3_for::<Damper>().map_err(|e| e.to_string())
}

/// The quarter-car body's modelDescription.xml text.
pub fn render_vehicle_xml() -> Result<String, String> {
    render_xml_for::<QuarterCar>().map_err(|e| e.to_string())
}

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

/// The full-car body's modelDescription.xml text.
pub fn render_fullcar_xml() -> Result<String, String> {
    render_xml_for::<FullCar>().map_err(|e| e.to_string())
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

/// The damper's documentation/index.html: the model documentation (docs/model.md: the paper, the equations,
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

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::PAPER_TITLE;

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
    fn fullcar_html_has_its_own_identifier_and_every_corner() {
        let html = render_fullcar_html();
        assert!(html.contains("<h1>FullCarBody "));
        for c in ["FL", "FR", "RL", "RR"] {
            assert!(html.contains(&format!("s_rel_{c}")), "s_rel_{c}");
        }
        assert!(!html.contains("relief valve"));
    }

    #[test]
    fn vehicle_html_has_its_own_identifier_and_no_damper_text() {
        let html = render_vehicle_html();
        assert!(html.contains("<h1>QuarterCarBody "));
        assert!(html.contains("<title>QuarterCarBody</title>"));
        assert!(!html.contains("relief valve"));
    }
}
