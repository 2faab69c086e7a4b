//! However malformed a model's reply, checking and scoring it returns findings and never
//! panics, and a typed topology comes out only when the validator accepts the topology.
//! `PROPTEST_CASES=100000 cargo test --release -p planner --test integration fuzz::` runs it longer.

use planner::e1::score::score_item;
use planner::e1::suite::Suite;
use planner::log::CallRecord;
use planner::plan::check;
use planner::prompt::Condition;
use proptest::prelude::*;
use semantics::catalog::Catalog;
use serde_json::Value;

fn catalog(scene: &str) -> Catalog {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../sim/scenes/{scene}.catalog.json"));
    Catalog::load(&path, &robots::shipped("panda").expect("the shipped Panda")).unwrap()
}

fn json() -> impl Strategy<Value = Value> {
    let words = prop_oneof![
        Just("geometry"),
        Just("observed"),
        Just("constrained"),
        Just("preserved"),
        Just("condition"),
        Just("scope"),
        Just("operand"),
        Just("part"),
        Just("subject"),
        Just("direction"),
        Just("equality"),
        Just("rotation_all"),
        Just("relations"),
        Just("entities"),
        Just("phases"),
        Just("active"),
        Just("id"),
        Just("ref"),
        Just("type"),
        Just("r0"),
        Just("nut"),
    ]
    .prop_map(str::to_string);
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        any::<f64>()
            .prop_map(|f| serde_json::Number::from_f64(f).map_or(Value::Null, Value::Number)),
        words.clone().prop_map(Value::String),
        ".{0,8}".prop_map(Value::String),
    ];
    leaf.prop_recursive(4, 32, 6, move |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..5).prop_map(Value::Array),
            prop::collection::btree_map(words.clone(), inner, 0..5)
                .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    })
}

fn leaves(v: &Value, at: String, out: &mut Vec<String>) {
    out.push(at.clone());
    match v {
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| leaves(x, format!("{at}/{i}"), out)),
        Value::Object(m) => m
            .iter()
            .for_each(|(k, x)| leaves(x, format!("{at}/{k}"), out)),
        _ => {}
    }
}

fn record(key: String, response: String) -> CallRecord {
    CallRecord {
        key,
        request_hash: String::new(),
        time: 0.0,
        model: "fuzz".into(),
        endpoint: "fuzz".into(),
        template: "v1".into(),
        messages: Vec::new(),
        schema: false,
        response: Some(response),
        latency: 1.0,
        attempts: 1,
        structured: false,
        error: None,
    }
}

/// Checks and scores a reply under a condition, asserting the invariants.
fn exercise(
    suite: &Suite,
    item: usize,
    condition: Condition,
    reply: &str,
) -> Result<(), TestCaseError> {
    let item = &suite.items[item % suite.items.len()];
    let checked = check(reply, condition, &catalog(&item.scene));
    if let Some(plain) = checked.typed.as_ref().and(checked.plain.as_ref()) {
        prop_assert!(semantics::validate::validate(plain, &catalog(&item.scene)).is_valid());
    }
    let score = score_item(
        suite,
        item,
        condition,
        Some(&record(planner::e1::key(item, condition), reply.into())),
        180.0,
    );
    prop_assert_eq!(score.critical(), score.primary().is_some());
    if score.shared_exact {
        prop_assert!(score.schema_valid);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(500),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn arbitrary_replies(text in ".{0,300}", item in 0usize..60, g in any::<bool>()) {
        let suite = Suite::shipped().unwrap();
        exercise(&suite, item, if g { Condition::G } else { Condition::R }, &text)?;
    }

    #[test]
    fn mutated_oracles_in_prose_and_fences(
        item in 0usize..60,
        g in any::<bool>(),
        picks in prop::collection::vec((any::<prop::sample::Index>(), json()), 0..3),
        wrap in 0usize..4,
        cut in any::<prop::sample::Index>(),
    ) {
        let suite = Suite::shipped().unwrap();
        let condition = if g { Condition::G } else { Condition::R };
        let mut v = suite.items[item].oracle_topology(&suite, condition);
        for (pick, replacement) in picks {
            let mut all = Vec::new();
            leaves(&v, String::new(), &mut all);
            let at = pick.get(&all).clone();
            if let Some(slot) = v.pointer_mut(&at) {
                *slot = replacement;
            }
        }
        let body = v.to_string();
        let reply = match wrap {
            0 => body,
            1 => format!("Here you go:\n```json\n{body}\n```\nLet me know!"),
            2 => format!("{{\"note\": \"draft\"}} then {body}"),
            // A reply cut off mid-stream (a token limit).
            _ => body.chars().take(cut.index(body.chars().count() + 1)).collect(),
        };
        exercise(&suite, item, condition, &reply)?;
    }
}
