//! Whatever the bytes, validation returns diagnostics and never panics: arbitrary JSON,
//! arbitrary text, and valid topologies with random parts replaced or removed.
//! `PROPTEST_CASES=100000 cargo test --release -p semantics --test integration fuzz::` runs it longer.

use proptest::prelude::*;
use semantics::catalog::Catalog;
use semantics::validate::{validate, validate_str};
use serde_json::Value;

fn catalog() -> Catalog {
    Catalog::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../sim/scenes/stacking.catalog.json"),
        &robots::shipped("panda").expect("the shipped Panda"),
    )
    .unwrap()
}

fn stacking() -> Value {
    serde_json::from_str(
        &std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../examples/stacking.topology.json"),
        )
        .unwrap(),
    )
    .unwrap()
}

fn json() -> impl Strategy<Value = Value> {
    let words = prop_oneof![
        Just("entities"),
        Just("relations"),
        Just("phases"),
        Just("id"),
        Just("ref"),
        Just("type"),
        Just("subject"),
        Just("reference"),
        Just("entity"),
        Just("feature"),
        Just("mode"),
        Just("constraints"),
        Just("value"),
        Just("unit"),
        Just("active"),
        Just("name"),
        Just("red"),
        Just("red_block"),
        Just("top"),
        Just("ALIGN_AFFORDANCES"),
        Just("GRIPPER_COMMAND"),
        Just("command"),
        Just("open"),
        Just("gap"),
        Just("mm"),
    ]
    .prop_map(str::to_string);
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        any::<f64>()
            .prop_map(|f| serde_json::Number::from_f64(f).map_or(Value::Null, Value::Number)),
        any::<i64>().prop_map(|i| Value::Number(i.into())),
        words.clone().prop_map(Value::String),
        ".{0,12}".prop_map(Value::String),
    ];
    leaf.prop_recursive(5, 64, 8, move |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..6).prop_map(Value::Array),
            prop::collection::btree_map(words.clone(), inner, 0..6)
                .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    })
}

/// Every JSON pointer into a value.
fn pointers(v: &Value, at: String, out: &mut Vec<String>) {
    out.push(at.clone());
    match v {
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| pointers(x, format!("{at}/{i}"), out)),
        Value::Object(m) => m
            .iter()
            .for_each(|(k, x)| pointers(x, format!("{at}/{k}"), out)),
        _ => {}
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        // An explicit count would override PROPTEST_CASES, so read it here.
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(2000),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn arbitrary_json_never_panics(v in json()) {
        let r = validate(&v, &catalog());
        prop_assert!(!r.is_valid() || r.typed.is_some());
    }

    #[test]
    fn arbitrary_text_never_panics(s in ".{0,200}") {
        let _ = validate_str(&s, &catalog());
    }

    #[test]
    fn mutated_topologies_never_panic(picks in prop::collection::vec((any::<prop::sample::Index>(), json(), any::<bool>()), 1..4)) {
        let mut t = stacking();
        for (pick, replacement, remove) in picks {
            let mut all = Vec::new();
            pointers(&t, String::new(), &mut all);
            let at = pick.get(&all).clone();
            if at.is_empty() {
                continue;
            }
            let (parent, key) = at.rsplit_once('/').unwrap();
            let parent = if parent.is_empty() { Some(&mut t) } else { t.pointer_mut(parent) };
            match parent {
                Some(Value::Object(m)) if remove => { m.remove(key); }
                Some(Value::Array(a)) if remove => { if let Ok(i) = key.parse::<usize>() && i < a.len() { a.remove(i); } }
                _ => { if let Some(slot) = t.pointer_mut(&at) { *slot = replacement; } }
            }
        }
        let r = validate(&t, &catalog());
        // A mutation that happens to stay valid must still type-check.
        if r.is_valid() {
            prop_assert!(r.typed.is_some());
        } else {
            prop_assert!(r.diagnostics.iter().any(|d| d.severity == semantics::diagnostic::Severity::Error));
        }
    }
}
