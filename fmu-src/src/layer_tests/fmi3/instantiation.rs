//! What an FMI 3.0 instance is made with and counts (FMI 3.0, sections 2.3.1, 3.2.4): the
//! instantiation token (a GUID-shaped fingerprint of its own) and the numbers of event indicators
//! and continuous states.
//!
//! Expected values are written out here from the FMI 3.0 standard's text and the paper's
//! formulas, never taken from the code under test.

use super::test_support::new3;
use crate::model::damper::Damper;
use fmi_layer::fmi2::machine::{Func, Kind};

/// `fmi3Instantiate*` receive the `instantiationToken` of modelDescription.xml, which the FMU
/// uses to check that the XML belongs to the binary (FMI 3.0, 2.3.1). This FMU documents it as
/// a GUID-shaped 128-bit FNV-1a hash of its interface (`instantiation_token`), so it has the
/// form {8-4-4-4-12 lower-case hex digits}, and the FMI 3.0 interface (capabilities, event
/// indicators as variables) is another than the FMI 2.0 one, so it is not the FMI 2.0 GUID.
#[test]
fn the_instantiation_token_is_a_guid_of_its_own() {
    let token = fmi_layer::fmi3::instantiation_token::<Damper>();
    let inner = token
        .strip_prefix('{')
        .and_then(|t| t.strip_suffix('}'))
        .unwrap_or_else(|| panic!("{token} is not in braces"));
    let groups: Vec<&str> = inner.split('-').collect();
    assert_eq!(
        groups.iter().map(|g| g.len()).collect::<Vec<_>>(),
        [8, 4, 4, 4, 12],
        "{token}"
    );
    assert!(
        groups.iter().all(|g| g
            .bytes()
            .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))),
        "{token}"
    );
    assert_ne!(token, fmi_layer::fmi2::guid::<Damper>());
    // The instance made for FMI 3.0 carries it (it seals the serialized FMU states).
    let (i, _) = new3(Kind::CoSimulation);
    assert_eq!(i.guid(), token);
}

/// fmi3GetNumberOfEventIndicators and fmi3GetNumberOfContinuousStates (FMI 3.0, 3.2.4, allowed
/// in Instantiated among others): the damper has one event indicator per relief valve (the
/// rebound and the compression valve each open at their own velocity, eq. (11)) and one per end
/// stop (docs/model.md D17; constant 1 without stops), and one
/// continuous state, the dissipated energy (the integral of lossPower = f_damp*v_rel); the
/// forces are algebraic in the inputs.
#[test]
fn the_numbers_of_event_indicators_and_states_are_the_models() {
    let (mut i, _) = new3(Kind::ModelExchange);
    assert_eq!(i.number_of(Func::GetNumberOfEventIndicators), Ok(4));
    assert_eq!(i.number_of(Func::GetNumberOfContinuousStates), Ok(1));
}
