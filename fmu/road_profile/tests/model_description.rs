//! Keeps `modelDescription/RoadProfile.xml` equal to what the variable table generates.

use std::path::Path;

#[test]
fn model_description_is_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../modelDescription");
    fmi_export::generated::ensure_model_description_current::<road_profile::RoadProfile>(&dir);
}
