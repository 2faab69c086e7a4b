//! A catalog's `placement` block: its clearance is read with its unit, and one without a
//! length unit, or negative, is refused at `/placement/clearance`.

use semantics::catalog::{Catalog, CatalogError};

fn stacking_with(clearance: &str) -> Result<Catalog, CatalogError> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../sim/scenes/stacking.catalog.json"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    json["placement"]["clearance"] = serde_json::from_str(clearance).unwrap();
    Catalog::parse(
        "stacking.catalog.json",
        &json.to_string(),
        &robots::shipped("panda").expect("the shipped Panda"),
    )
}

#[test]
fn the_clearance_is_a_length_with_its_unit() {
    let catalog = stacking_with(r#"{"value": 10, "unit": "cm"}"#).unwrap();
    let placement = catalog.placement.unwrap();
    assert!((placement.clearance_si() - 0.10).abs() < 1e-12);
    let mut undeclared = placement;
    undeclared.clearance = None;
    assert_eq!(undeclared.clearance_si(), 0.0);
}

#[test]
fn a_clearance_that_is_not_a_length_is_refused_where_it_is() {
    for bad in [
        r#"{"value": 10, "unit": "deg"}"#,
        r#"{"value": -1, "unit": "cm"}"#,
    ] {
        match stacking_with(bad) {
            Err(CatalogError::Invalid { diagnostics, .. }) => {
                assert!(
                    diagnostics
                        .iter()
                        .any(|d| d.pointer == "/placement/clearance" && d.code == "wrong-unit"),
                    "{bad}: {diagnostics:?}"
                );
            }
            other => panic!("{bad}: {other:?}"),
        }
    }
}
