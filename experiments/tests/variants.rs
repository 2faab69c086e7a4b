//! Variants of the example topologies that the examples themselves never run: the traversal's
//! own target or length changed, beyond half a turn and in both directions. Each must succeed
//! by the verdict, and the verdict must judge what the topology asked: its coverage measure
//! takes the extent and the direction from the traversal relation, not from the scene's marked
//! path, and says so.

use std::path::Path;

use semantics::catalog::Catalog;
use semantics::validate::validate_str;
use serde_json::{Value, json};
use sim::session::{RunOptions, run};

/// Runs `scene`'s example with relation `relation`'s constraint `name` set to `value` `unit`.
fn variant(
    scene: &str,
    relation: &str,
    name: &str,
    value: f64,
    unit: &str,
    seed: u64,
) -> sim::report::Report {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let catalog = Catalog::load(
        &root.join(format!("sim/scenes/{scene}.catalog.json")),
        &robots::shipped("panda").expect("the shipped Panda"),
    )
    .unwrap();
    let xml = sim::scene_xml(scene).unwrap();
    let text =
        std::fs::read_to_string(root.join(format!("examples/{scene}.topology.json"))).unwrap();
    let mut topology: Value = serde_json::from_str(&text).unwrap();
    let r = topology["relations"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|r| r["id"] == relation)
        .unwrap_or_else(|| panic!("{scene} has relation `{relation}`"));
    r["constraints"][name] = json!({ "value": value, "unit": unit });
    let typed = validate_str(&topology.to_string(), &catalog)
        .unwrap()
        .typed
        .unwrap_or_else(|| panic!("{scene} with {name} = {value} {unit} validates"));
    let options = RunOptions {
        seed,
        video: false,
        ..Default::default()
    };
    let report = run(&typed, &catalog, &xml, &options, None).unwrap();
    let what = format!("{scene} with `{relation}`.{name} = {value} {unit}, seed {seed}");
    assert!(report.success, "{what}: {:#?}", report.verdict.reasons);
    // The coverage of the traversed path is judged over what the relation asked, and says so.
    let coverage = report
        .measures
        .iter()
        .find(|m| m.measure.starts_with("share of"))
        .unwrap_or_else(|| panic!("{what}: the scene declares a coverage measure"));
    let basis = coverage.basis.as_deref().unwrap_or_default();
    assert!(
        coverage.holds && basis.contains(&format!("as `{relation}` asks")),
        "{what}: {}",
        coverage.line()
    );
    // The traversal itself was verified on the true state when its phase ended: the progress
    // coordinate, unwrapped, at the asked target.
    let check = report
        .verified
        .iter()
        .find(|c| c.relation == relation)
        .unwrap_or_else(|| panic!("{what}: `{relation}` is verified"));
    assert!(check.holds, "{what}: {}", check.line());
    report
}

#[test]
fn orbits_past_half_a_turn_go_the_way_and_the_distance_asked() {
    for (seed, target) in [(0, -300.0), (1, -200.0), (2, 45.0), (0, 250.0)] {
        variant("circular_orbit", "orbit", "target", target, "deg", seed);
    }
}

#[test]
fn cuts_and_wipes_of_other_lengths_and_directions_are_judged_on_what_they_ask() {
    variant("cutting", "cut", "distance", 7.0, "cm", 0);
    variant("surface_wiping", "wipe", "distance", 10.0, "cm", 1);
    variant("surface_wiping", "wipe", "distance", -10.0, "cm", 2);
}
