//! A stopped phase is explained by relation id, in units, with the relations that fight: the
//! stacking topology with `seat` asking for a 3 cm gap stalls because `over` (the bottom
//! centre on the top centre, gap 0) and `stack` (the planes coincident) hold the block where
//! `seat` wants it 30 mm higher.

use std::path::Path;

use semantics::catalog::Catalog;
use semantics::validate::validate_str;
use sim::session::{RunOptions, run};

#[test]
fn a_stall_names_the_relations_that_fight() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let catalog = Catalog::load(
        &root.join("sim/scenes/stacking.catalog.json"),
        &robots::shipped("panda").expect("the shipped Panda"),
    )
    .unwrap();
    let xml = sim::scene_xml("stacking").unwrap();
    let text = std::fs::read_to_string(root.join("tests/fixtures/stacking_seat_gap.topology.json"))
        .unwrap();
    let typed = validate_str(&text, &catalog).unwrap().typed.unwrap();
    let options = RunOptions {
        video: false,
        ..Default::default()
    };
    let report = run(&typed, &catalog, &xml, &options, None).unwrap();
    assert!(!report.success);
    let stall = report.stall.as_ref().expect("the run stopped in a phase");
    assert_eq!((stall.phase.as_str(), stall.reason), ("seat", "stall"));
    let unmet: Vec<&str> = stall.unmet.iter().map(|u| u.relation.as_str()).collect();
    assert!(
        unmet.contains(&"seat") && unmet.contains(&"over"),
        "{unmet:?}"
    );
    let seat = stall.unmet.iter().find(|u| u.relation == "seat").unwrap();
    assert_eq!(seat.clauses[0].unit, "mm");
    assert!(!seat.clauses[0].holds);
    let fight = stall
        .opposed
        .iter()
        .find(|o| {
            o.relations.contains(&"over".to_string()) && o.relations.contains(&"seat".to_string())
        })
        .unwrap_or_else(|| panic!("`over` and `seat` should oppose: {:?}", stall.opposed));
    assert!(fight.cosine < -0.9, "{fight:?}");
    let line = stall.line();
    assert!(line.starts_with("phase `seat` stalled at "), "{line}");
    assert!(
        line.contains("`over` and `seat` pull against each other (cos -1.00)"),
        "{line}"
    );
    assert_eq!(report.verdict.reasons[0], line);
}
