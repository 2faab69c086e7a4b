//! The E1 suite against the scenes, and the scorer on hand-built responses of every class.

use planner::client::CallError;
use planner::e1::score::{ErrorClass, score_item, score_log};
use planner::e1::suite::{Item, Suite};
use planner::e1::summary::summarize;
use planner::log::CallRecord;
use planner::prompt::Condition;
use semantics::catalog::Catalog;
use serde_json::{Value, json};

fn catalog(scene: &str) -> Catalog {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../sim/scenes/{scene}.catalog.json"));
    Catalog::load(&path, &robots::shipped("panda").expect("the shipped Panda")).unwrap()
}

fn record(
    item: &Item,
    condition: Condition,
    response: Option<String>,
    error: Option<CallError>,
    latency: f64,
) -> CallRecord {
    CallRecord {
        key: planner::e1::key(item, condition),
        request_hash: String::new(),
        time: 0.0,
        model: "hand-built".into(),
        endpoint: "test".into(),
        template: "v1".into(),
        messages: Vec::new(),
        schema: true,
        response,
        latency,
        attempts: 1,
        structured: true,
        error,
    }
}

fn reply(item: &Item, condition: Condition, value: &Value) -> CallRecord {
    record(item, condition, Some(value.to_string()), None, 2.0)
}

/// An edit of a correct response.
type Edit = Box<dyn Fn(&mut Value)>;

/// The primary error class of a response.
fn primary(
    suite: &Suite,
    id: &str,
    condition: Condition,
    edit: impl Fn(&mut Value),
) -> Option<ErrorClass> {
    let item = suite.item(id).unwrap();
    let mut v = item.oracle_topology(suite, condition);
    edit(&mut v);
    let s = score_item(
        suite,
        item,
        condition,
        Some(&reply(item, condition, &v)),
        180.0,
    );
    s.primary()
}

#[test]
fn suite_has_sixty_items_in_the_papers_categories() {
    let suite = Suite::shipped().unwrap();
    assert_eq!(suite.items.len(), 60);
    assert_eq!(suite.categories.len(), 11);
    for c in &suite.categories {
        let n = suite.items.iter().filter(|i| &i.category == c).count();
        assert_eq!(n, if c == "line_parallelism" { 10 } else { 5 }, "{c}");
    }
}

#[test]
fn the_suites_scene_descriptions_match_the_catalogs() {
    let suite = Suite::shipped().unwrap();
    for (scene, entities) in &suite.scenes {
        let names: std::collections::BTreeSet<String> =
            catalog(scene).entities.keys().cloned().collect();
        assert_eq!(&names, entities, "{scene}");
    }
}

#[test]
fn every_oracle_is_a_valid_topology_in_its_scene_under_both_conditions() {
    let suite = Suite::shipped().unwrap();
    for item in &suite.items {
        let catalog = catalog(&item.scene);
        for condition in Condition::BOTH {
            let text = item.oracle_topology(&suite, condition).to_string();
            let checked = planner::plan::check(&text, condition, &catalog);
            assert!(
                checked.typed.is_some(),
                "{} {condition:?}: {:#?}",
                item.id,
                checked.diagnostics
            );
            // Oracles are fragments: a relation of one may have no operand the robot moves
            // (a warning, not an error), and nothing else is said of them.
            assert!(
                checked
                    .diagnostics
                    .iter()
                    .all(|d| d.code == semantics::carry::NOTHING_MOVES),
                "{}: {:?}",
                item.id,
                checked.diagnostics
            );
        }
    }
}

#[test]
fn the_oracle_scores_exact_and_ids_do_not_matter() {
    let suite = Suite::shipped().unwrap();
    let mut records = Vec::new();
    for item in &suite.items {
        for condition in Condition::BOTH {
            let mut v = item.oracle_topology(&suite, condition);
            // Rename every id and add an unused entity: ids are the model's choice, and oracle
            // entities are a required subset.
            let text = v
                .to_string()
                .replace("\"r0\"", "\"first\"")
                .replace("\"phase_0\"", "\"begin\"");
            v = serde_json::from_str(&text).unwrap();
            v["entities"]
                .as_array_mut()
                .unwrap()
                .push(json!({"id": "spare", "ref": "hand"}));
            records.push(reply(item, condition, &v));
        }
    }
    let scores = score_log(&suite, &records, 180.0);
    for s in &scores {
        assert!(
            !s.critical(),
            "{} {:?}: {:?}",
            s.item,
            s.condition,
            s.findings
        );
    }
    let summary = summarize(&scores);
    assert_eq!(summary.schema_valid["R"], 60);
    assert_eq!(summary.shared_exact["G"], 60);
    assert_eq!(summary.geometric_exact, 60);
    assert_eq!(summary.critical["R"] + summary.critical["G"], 0);
}

#[test]
fn missing_responses_stay_in_the_denominator() {
    let suite = Suite::shipped().unwrap();
    let item = &suite.items[0];
    let timeout = record(
        item,
        Condition::G,
        None,
        Some(CallError::Timeout { seconds: 180.0 }),
        180.0,
    );
    let late = record(
        item,
        Condition::R,
        Some(item.oracle_topology(&suite, Condition::R).to_string()),
        None,
        181.0,
    );
    let scores = score_log(&suite, &[timeout, late], 180.0);
    assert_eq!(scores.len(), 120);
    assert!(
        scores
            .iter()
            .all(|s| s.primary() == Some(ErrorClass::MissingResponse))
    );
    let summary = summarize(&scores);
    assert_eq!(summary.critical["R"], 60);
    assert_eq!(summary.schema_valid["G"], 0);
}

#[test]
fn invalid_responses() {
    let suite = Suite::shipped().unwrap();
    let item = suite.item("lp-01").unwrap();
    for text in ["I cannot do that.", "{\"entities\": [", ""] {
        let s = score_item(
            &suite,
            item,
            Condition::R,
            Some(&record(item, Condition::R, Some(text.into()), None, 1.0)),
            180.0,
        );
        assert_eq!(s.primary(), Some(ErrorClass::InvalidResponse), "{text}");
    }
    // Geometry is not part of R's schema; unknown words are not part of G's.
    let with_geometry = |v: &mut Value| v["relations"][0]["geometry"] = json!({});
    assert_eq!(
        primary(&suite, "lp-01", Condition::R, with_geometry),
        Some(ErrorClass::InvalidResponse)
    );
    let unknown_word =
        |v: &mut Value| v["relations"][0]["geometry"]["constrained"] = json!(["closeness"]);
    assert_eq!(
        primary(&suite, "lp-01", Condition::G, unknown_word),
        Some(ErrorClass::InvalidResponse)
    );
    let missing_field = |v: &mut Value| {
        v.as_object_mut().unwrap().remove("phases");
    };
    assert_eq!(
        primary(&suite, "lp-01", Condition::R, missing_field),
        Some(ErrorClass::InvalidResponse)
    );
}

#[test]
fn shared_semantic_errors() {
    let suite = Suite::shipped().unwrap();
    let semantic = Some(ErrorClass::SharedSemantic);
    let cases: Vec<(&str, Edit)> = vec![
        (
            "lp-01",
            Box::new(|v| v["relations"][0]["subject"]["feature"] = json!("bore_axis")),
        ),
        (
            "lp-01",
            Box::new(|v| v["relations"][0]["mode"]["alignment"] = json!("line_coincidence")),
        ),
        (
            "lp-01",
            Box::new(|v| v["relations"][0]["type"] = json!("MAINTAIN_DIRECTION")),
        ),
        (
            "lp-01",
            Box::new(|v| v["entities"][0]["ref"] = json!("peg_base")),
        ),
        (
            "lp-01",
            Box::new(|v| {
                let ghost = json!({"id": "ghost", "ref": "blue_cube"});
                v["entities"].as_array_mut().unwrap().push(ghost);
            }),
        ),
        (
            "lt-01",
            Box::new(|v| v["relations"][0]["constraints"]["distance"]["value"] = json!(2)),
        ),
        (
            "lt-01",
            Box::new(|v| {
                v["relations"][0]["constraints"]
                    .as_object_mut()
                    .unwrap()
                    .clear();
            }),
        ),
        (
            "po-01",
            Box::new(|v| v["relations"][0]["constraints"]["gap"]["unit"] = json!("mm")),
        ),
        (
            "lp-01",
            Box::new(|v| {
                let extra =
                    json!({"id": "extra", "type": "GRIPPER_COMMAND", "mode": {"command": "open"}});
                v["relations"].as_array_mut().unwrap().push(extra);
                v["phases"][0]["active"]
                    .as_array_mut()
                    .unwrap()
                    .push(json!("extra"));
            }),
        ),
        (
            "ci-01",
            Box::new(|v| {
                let phases = v["phases"].as_array_mut().unwrap();
                phases.swap(0, 1);
            }),
        ),
        (
            "co-01",
            Box::new(|v| {
                // Both in one phase instead of one after the other.
                v["phases"] = json!([{"name": "all", "active": ["r0", "r1"]}]);
            }),
        ),
        (
            "lp-01",
            Box::new(|v| {
                v["phases"][0]["active"]
                    .as_array_mut()
                    .unwrap()
                    .push(json!("ghost"))
            }),
        ),
    ];
    for (n, (id, edit)) in cases.iter().enumerate() {
        assert_eq!(
            primary(&suite, id, Condition::R, edit),
            semantic,
            "case {n} ({id})"
        );
    }
    // Equivalent units are the same content.
    let same = |v: &mut Value| {
        v["relations"][0]["constraints"]["distance"] = json!({"value": 0.2, "unit": "m"})
    };
    assert_eq!(primary(&suite, "lt-01", Condition::R, same), None);
}

#[test]
fn geometric_errors_under_g() {
    let suite = Suite::shipped().unwrap();
    let spec = Some(ErrorClass::GeometricSpecification);
    let banned = Some(ErrorClass::ProhibitedCommitment);
    let cases: Vec<(&str, Edit, Option<ErrorClass>)> = vec![
        (
            "lp-01",
            Box::new(|v| {
                v["relations"][0]
                    .as_object_mut()
                    .unwrap()
                    .remove("geometry");
            }),
            spec,
        ),
        (
            "lp-01",
            Box::new(|v| {
                v["relations"][0]["geometry"]["observed"] =
                    json!([{"operand": "subject", "part": "direction"}])
            }),
            spec,
        ),
        (
            "lp-01",
            Box::new(|v| v["relations"][0]["geometry"]["preserved"] = json!(["translation_all"])),
            spec,
        ),
        (
            "lp-01",
            Box::new(|v| v["relations"][0]["geometry"]["condition"] = json!("inequality")),
            spec,
        ),
        (
            "lp-01",
            Box::new(|v| v["relations"][0]["geometry"]["scope"] = json!(["elsewhere"])),
            spec,
        ),
        (
            "lp-01",
            Box::new(|v| {
                v["relations"][0]["geometry"]["constrained"] =
                    json!(["direction_angle", "line_distance"])
            }),
            banned,
        ),
        (
            "lc-01",
            Box::new(|v| {
                v["relations"][0]["geometry"]["preserved"] = json!([
                    "translation_all",
                    "translation_along_line",
                    "rotation_about_line"
                ])
            }),
            banned,
        ),
        (
            "ct-01",
            Box::new(|v| {
                v["relations"][0]["geometry"]["preserved"] =
                    json!(["rotation_all", "motion_along_path"])
            }),
            banned,
        ),
        (
            "rp-01",
            Box::new(|v| v["relations"][0]["geometry"]["preserved"] = json!(["rotation_all"])),
            banned,
        ),
    ];
    for (n, (id, edit, class)) in cases.iter().enumerate() {
        assert_eq!(
            primary(&suite, id, Condition::G, edit),
            *class,
            "case {n} ({id})"
        );
    }
    // A contradiction is named as such.
    let item = suite.item("pn-01").unwrap();
    let mut v = item.oracle_topology(&suite, Condition::G);
    v["relations"][0]["geometry"]["preserved"] =
        json!(["translation_all", "rotation_about_normal", "rotation_all"]);
    let s = score_item(
        &suite,
        item,
        Condition::G,
        Some(&reply(item, Condition::G, &v)),
        180.0,
    );
    assert!(
        s.findings
            .iter()
            .any(|f| f.detail.contains("contradictory")),
        "{:?}",
        s.findings
    );
    assert_eq!(s.geometric_exact, Some(false));
    assert!(s.shared_exact);
    // Under R the same item is exact: geometry is delegated there.
    assert_eq!(primary(&suite, "pn-01", Condition::R, |_| {}), None);
}

#[test]
fn every_g_profile_names_registered_forms_and_the_rest_are_reported_by_name() {
    let suite = planner::e1::suite::Suite::shipped().unwrap();
    let names: Vec<&str> = relations::registry::forms()
        .iter()
        .map(|f| f.info().name)
        .collect();
    let (missing, unknown) = suite.profile_coverage(&names);
    assert!(unknown.is_empty(), "{unknown:?}");
    assert!(missing.contains(&"handle_grasp"), "{missing:?}");
    assert!(!missing.contains(&"line_coincidence"), "{missing:?}");
}
