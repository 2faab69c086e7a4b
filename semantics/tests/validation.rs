//! The seven task-family topologies validate against their catalogs, and every case of the
//! invalid corpus is refused with its expected code at its expected JSON pointer.

use std::path::{Path, PathBuf};

use semantics::catalog::Catalog;
use semantics::validate::validate;
use serde_json::Value;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A scene's catalog with the Panda's hand; the corpus's `no_gripper` scene gets a Panda whose
/// hand has no gripper, since what the hand can do is the robot's.
fn catalog(scene: &str) -> Catalog {
    let in_scenes = repo().join(format!("sim/scenes/{scene}.catalog.json"));
    let path = if in_scenes.exists() {
        in_scenes
    } else {
        repo().join(format!("semantics/tests/corpus/{scene}.catalog.json"))
    };
    let mut robot = robots::shipped("panda").expect("the shipped Panda");
    if scene == "no_gripper" {
        robot.hand.entity["capabilities"] = serde_json::json!([]);
    }
    Catalog::load(&path, &robot).unwrap_or_else(|e| panic!("{e}"))
}

const FAMILIES: [&str; 7] = [
    "stacking",
    "nut_insertion",
    "surface_wiping",
    "cutting",
    "circular_orbit",
    "door_articulation",
    "transfer",
];

#[test]
fn task_family_topologies_validate() {
    for scene in FAMILIES {
        let text = std::fs::read_to_string(repo().join(format!("examples/{scene}.topology.json")))
            .unwrap();
        let v = semantics::validate::validate_str(&text, &catalog(scene)).unwrap();
        assert!(
            v.is_valid() && v.diagnostics.is_empty(),
            "{scene}: {:#?}",
            v.diagnostics
        );
    }
    // The experiments' variants: E3's N0 and the ablation's stacking transport.
    for (scene, file) in [
        ("nut_insertion", "nut_insertion_n0"),
        ("stacking", "stacking_transport"),
    ] {
        let text =
            std::fs::read_to_string(repo().join(format!("examples/{file}.topology.json"))).unwrap();
        let v = semantics::validate::validate_str(&text, &catalog(scene)).unwrap();
        assert!(
            v.is_valid() && v.diagnostics.is_empty(),
            "{file}: {:#?}",
            v.diagnostics
        );
    }
}

#[test]
fn the_issue_example_validates() {
    let example = serde_json::json!({"entities": [{"id": "red", "ref": "red_block"}, {"id": "yellow", "ref": "yellow_block"},
                  {"id": "hand", "ref": "hand"}, {"id": "table", "ref": "table"}],
     "relations": [
       {"id": "open", "type": "GRIPPER_COMMAND", "mode": {"command": "open"}},
       {"id": "reach", "type": "REACH_AFFORDANCE", "subject": {"entity": "hand", "feature": "grasp"},
        "reference": {"entity": "red", "feature": "grasp"}},
       {"id": "close", "type": "GRIPPER_COMMAND", "mode": {"command": "close"}},
       {"id": "hold", "type": "MAINTAIN_RELATIVE_POSE", "subject": {"entity": "red"}, "reference": {"entity": "hand"}},
       {"id": "lift", "type": "CLEAR_SUPPORT", "subject": {"entity": "red", "feature": "bottom_center"},
        "reference": {"entity": "table", "feature": "top"}},
       {"id": "stack", "type": "ALIGN_AFFORDANCES", "subject": {"entity": "red", "feature": "bottom"},
        "reference": {"entity": "yellow", "feature": "top"}, "mode": {"alignment": "plane_coincidence"}},
       {"id": "seat", "type": "ESTABLISH_CONTACT", "subject": {"entity": "red", "feature": "bottom_center"},
        "reference": {"entity": "yellow", "feature": "top"}},
       {"id": "release", "type": "GRIPPER_COMMAND", "mode": {"command": "open"}}],
     "phases": [{"name": "approach", "active": ["open", "reach"]}, {"name": "grasp", "active": ["close"]},
                {"name": "lift", "active": ["hold", "lift"]}, {"name": "carry", "active": ["hold", "stack"]},
                {"name": "seat", "active": ["hold", "stack", "seat"]}, {"name": "release", "active": ["release"]}]});
    let v = validate(&example, &catalog("stacking"));
    assert!(v.is_valid(), "{:#?}", v.diagnostics);
    let typed = v.typed.unwrap();
    assert_eq!(typed.phases.len(), 6);
    assert_eq!(typed.phases[4].1, vec![3, 5, 6]);
}

#[test]
fn every_invalid_case_has_its_code_and_pointer() {
    let text = std::fs::read_to_string(repo().join("semantics/tests/corpus/invalid.json")).unwrap();
    let cases: Vec<Value> = serde_json::from_str(&text).unwrap();
    assert!(cases.len() >= 40, "the corpus has {} cases", cases.len());
    let mut failures = Vec::new();
    for case in &cases {
        let name = case["name"].as_str().unwrap();
        let (code, pointer) = (
            case["expect"]["code"].as_str().unwrap(),
            case["expect"]["pointer"].as_str().unwrap(),
        );
        let v = validate(&case["topology"], &catalog(case["scene"].as_str().unwrap()));
        let hit = v
            .diagnostics
            .iter()
            .any(|d| d.code == code && d.pointer == pointer);
        if v.is_valid() || !hit {
            failures.push(format!(
                "{name}: expected {code} at {pointer:?}, got {:?}",
                v.diagnostics
                    .iter()
                    .map(|d| (d.code, d.pointer.as_str()))
                    .collect::<Vec<_>>()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn diagnostics_are_reported_all_at_once() {
    let mut t: Value = serde_json::from_str(
        &std::fs::read_to_string(repo().join("examples/stacking.topology.json")).unwrap(),
    )
    .unwrap();
    t["relations"][1]["reference"]["feature"] = "grsp".into();
    t["relations"][5]["mode"]["alignment"] = "coplanar".into();
    t["phases"][3]["active"][1] = "stak".into();
    let v = validate(&t, &catalog("stacking"));
    let codes: Vec<&str> = v.diagnostics.iter().map(|d| d.code).collect();
    assert!(
        codes.contains(&"unknown-feature")
            && codes.contains(&"unknown-mode")
            && codes.contains(&"unknown-relation"),
        "{codes:?}"
    );
    let feature = v
        .diagnostics
        .iter()
        .find(|d| d.code == "unknown-feature")
        .unwrap();
    assert_eq!(feature.hint.as_deref(), Some("did you mean `grasp`?"));
}

#[test]
fn relations_never_activated_are_warnings() {
    let mut t: Value = serde_json::from_str(
        &std::fs::read_to_string(repo().join("examples/stacking.topology.json")).unwrap(),
    )
    .unwrap();
    t["phases"][4]["active"] = serde_json::json!(["hold", "stack", "over"]);
    let v = validate(&t, &catalog("stacking"));
    assert!(v.is_valid());
    assert_eq!(v.diagnostics.len(), 1);
    assert_eq!(
        (v.diagnostics[0].code, v.diagnostics[0].pointer.as_str()),
        ("never-active", "/relations/8")
    );
}
