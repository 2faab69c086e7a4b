//! `plan` against a real HTTP server on 127.0.0.1 that plays recorded model responses.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use planner::client::{CallError, Endpoint, HttpModel, Structured};
use planner::plan::{PlanOptions, plan};
use planner::prompt::Condition;
use semantics::catalog::Catalog;
use serde_json::{Value, json};

/// One scripted HTTP answer.
struct Answer {
    status: u16,
    body: String,
    delay: Duration,
}

fn chat(content: &str) -> Answer {
    Answer {
        status: 200,
        body: json!({"id": "x", "object": "chat.completion", "choices": [{"index": 0, "message": {"role": "assistant", "content": content}, "finish_reason": "stop"}]}).to_string(),
        delay: Duration::ZERO,
    }
}

fn status(code: u16, body: &str) -> Answer {
    Answer {
        status: code,
        body: body.into(),
        delay: Duration::ZERO,
    }
}

/// What the server saw: request bodies and the Authorization header.
type Seen = Arc<Mutex<Vec<(Value, Option<String>)>>>;

/// Serves the answers in order, one per request, on a free port.
fn serve(answers: Vec<Answer>) -> (String, Seen) {
    let server = tiny_http::Server::http("127.0.0.1:0").unwrap();
    let port = server.server_addr().to_ip().unwrap().port();
    let seen: Seen = Arc::default();
    let log = seen.clone();
    std::thread::spawn(move || {
        for answer in answers {
            let Ok(mut request) = server.recv() else {
                return;
            };
            let mut body = String::new();
            request.as_reader().read_to_string(&mut body).unwrap();
            let auth = request
                .headers()
                .iter()
                .find(|h| h.field.equiv("Authorization"))
                .map(|h| h.value.to_string());
            log.lock()
                .unwrap()
                .push((serde_json::from_str(&body).unwrap_or(Value::Null), auth));
            std::thread::sleep(answer.delay);
            let response =
                tiny_http::Response::from_string(answer.body).with_status_code(answer.status);
            let _ = request.respond(response);
        }
    });
    (format!("http://127.0.0.1:{port}/v1"), seen)
}

fn endpoint(base_url: String) -> Endpoint {
    Endpoint {
        base_url,
        model: "recorded".into(),
        api_key: Some("test-key".into()),
        timeout: Duration::from_secs(10),
        retries: 2,
        backoff: Duration::from_millis(10),
        structured: Structured::Auto,
    }
}

fn catalog() -> Catalog {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../sim/scenes/stacking.catalog.json");
    Catalog::load(&path, &robots::shipped("panda").expect("the shipped Panda")).unwrap()
}

fn lift(feature: &str) -> String {
    json!({
        "entities": [{"id": "red", "ref": "red_block"}, {"id": "table", "ref": "table"}],
        "relations": [{"id": "lift", "type": "CLEAR_SUPPORT",
            "subject": {"entity": "red", "feature": "bottom_center"},
            "reference": {"entity": "table", "feature": feature}}],
        "phases": [{"name": "lift", "active": ["lift"]}]
    })
    .to_string()
}

/// One call to `url` with the default endpoint, no repair rounds.
fn plan_once(url: String) -> planner::plan::Plan {
    plan(
        &HttpModel::new(endpoint(url)),
        &catalog(),
        "Lift it.",
        no_repair(),
        None,
    )
}

fn no_repair() -> PlanOptions {
    PlanOptions {
        condition: Condition::R,
        repair_rounds: 0,
        executable: false,
    }
}

#[test]
fn a_correct_topology_is_accepted_with_structured_output() {
    let (url, seen) = serve(vec![chat(&lift("top"))]);
    let planned = plan(
        &HttpModel::new(endpoint(url)),
        &catalog(),
        "Lift the red block.",
        PlanOptions::default(),
        None,
    );
    assert!(planned.typed().is_some(), "{planned:?}");
    assert_eq!(planned.rounds, 0);
    let seen = seen.lock().unwrap();
    let (body, auth) = &seen[0];
    assert_eq!(body["model"], "recorded");
    assert_eq!(body["response_format"]["type"], "json_schema");
    assert!(body["response_format"]["json_schema"]["schema"]["properties"]["phases"].is_object());
    assert_eq!(
        body["messages"][1]["content"],
        "Instruction: Lift the red block.\n"
    );
    assert_eq!(auth.as_deref(), Some("Bearer test-key"));
}

#[test]
fn malformed_json_is_a_diagnostic_not_a_panic() {
    let (url, _) = serve(vec![chat("Sure! {\"entities\": [ {\"id\": ")]);
    let planned = plan_once(url);
    let checked = planned.checked.as_ref().unwrap();
    assert!(planned.typed().is_none());
    assert_eq!(checked.diagnostics[0].code, "not-json");
}

#[test]
fn schema_invalid_output_is_rejected_with_pointers() {
    let bad = json!({"entities": "red_block", "relations": [{"id": 3}], "phases": []}).to_string();
    let (url, _) = serve(vec![chat(&bad)]);
    let planned = plan_once(url);
    let checked = planned.checked.unwrap();
    assert!(checked.typed.is_none());
    let pointers: Vec<&str> = checked
        .diagnostics
        .iter()
        .map(|d| d.pointer.as_str())
        .collect();
    assert!(pointers.contains(&"/entities"), "{pointers:?}");
    assert!(
        pointers.iter().any(|p| p.starts_with("/relations/0")),
        "{pointers:?}"
    );
}

#[test]
fn hallucinated_entities_never_reach_a_typed_topology() {
    let text = lift("top").replace("red_block", "blue_cube");
    let (url, _) = serve(vec![chat(&text)]);
    let planned = plan(
        &HttpModel::new(endpoint(url)),
        &catalog(),
        "Lift the blue cube.",
        no_repair(),
        None,
    );
    let checked = planned.checked.unwrap();
    assert!(checked.typed.is_none());
    let d = checked
        .diagnostics
        .iter()
        .find(|d| d.pointer == "/entities/0/ref")
        .unwrap();
    assert!(d.message.contains("blue_cube"), "{d}");
}

#[test]
fn a_slow_endpoint_times_out_and_is_logged() {
    let dir = std::env::temp_dir().join(format!("taskmap-timeout-{}", std::process::id()));
    let log_path = dir.join("calls.jsonl");
    let log = planner::log::CallLog::append_to(&log_path).unwrap();
    let (url, _) = serve(vec![Answer {
        delay: Duration::from_millis(1500),
        ..chat(&lift("top"))
    }]);
    let mut e = endpoint(url);
    e.timeout = Duration::from_millis(300);
    let planned = plan(
        &HttpModel::new(e),
        &catalog(),
        "Lift it.",
        PlanOptions::default(),
        Some(&log),
    );
    assert!(
        matches!(planned.error, Some(CallError::Timeout { .. })),
        "{planned:?}"
    );
    assert!(planned.typed().is_none());
    let records = planner::log::read(&log_path).unwrap();
    assert_eq!(records.len(), 1);
    assert_eq!(records[0].outcome(), "timeout");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn one_repair_round_fixes_a_feature_typo() {
    let (url, seen) = serve(vec![chat(&lift("tpo")), chat(&lift("top"))]);
    let planned = plan(
        &HttpModel::new(endpoint(url)),
        &catalog(),
        "Lift it.",
        PlanOptions::default(),
        None,
    );
    assert!(planned.typed().is_some(), "{planned:?}");
    assert_eq!(planned.rounds, 1);
    let seen = seen.lock().unwrap();
    let messages = seen[1].0["messages"].as_array().unwrap();
    assert_eq!(messages.len(), 4);
    assert_eq!(messages[2]["role"], "assistant");
    let repair = messages[3]["content"].as_str().unwrap();
    assert!(
        repair.contains("/relations/0/reference/feature") && repair.contains("did you mean `top`?"),
        "{repair}"
    );
}

#[test]
fn transient_failures_are_retried_with_backoff() {
    let (url, _) = serve(vec![
        status(503, "overloaded"),
        status(429, "slow down"),
        chat(&lift("top")),
    ]);
    let planned = plan_once(url);
    assert!(planned.typed().is_some());
    assert_eq!(planned.calls[0].attempts, 3);
    // Retries are bounded: a persistent failure ends the call.
    let (url, _) = serve((0..3).map(|_| status(502, "bad gateway")).collect());
    let planned = plan_once(url);
    assert!(matches!(
        planned.error,
        Some(CallError::Status { status: 502, .. })
    ));
    // A client error is not retried.
    let (url, _) = serve(vec![status(401, "bad key")]);
    let planned = plan_once(url);
    assert!(matches!(
        planned.error,
        Some(CallError::Status { status: 401, .. })
    ));
}

#[test]
fn endpoints_without_structured_output_get_plain_json_requests() {
    let refusal = status(
        400,
        r#"{"error": {"message": "Unrecognized request argument supplied: response_format"}}"#,
    );
    let (url, seen) = serve(vec![
        refusal,
        chat(&format!("```json\n{}\n```", lift("top"))),
    ]);
    let planned = plan_once(url);
    assert!(planned.typed().is_some(), "{planned:?}");
    assert!(!planned.calls[0].structured);
    let seen = seen.lock().unwrap();
    assert!(seen[0].0.get("response_format").is_some());
    assert!(seen[1].0.get("response_format").is_none());
}

#[test]
fn a_non_chat_response_is_reported() {
    let (url, _) = serve(vec![status(200, "<html>proxy login</html>")]);
    let planned = plan_once(url);
    assert!(
        matches!(planned.error, Some(CallError::Malformed { .. })),
        "{planned:?}"
    );
}

#[test]
fn an_unreachable_endpoint_is_reported() {
    // Port 9 (discard) on loopback is closed in test environments.
    let mut e = endpoint("http://127.0.0.1:9/v1".into());
    e.retries = 1;
    let planned = plan(
        &HttpModel::new(e),
        &catalog(),
        "Lift it.",
        no_repair(),
        None,
    );
    assert!(
        matches!(planned.error, Some(CallError::Transport { .. })),
        "{planned:?}"
    );
}

#[test]
fn a_logged_session_replays_offline() {
    let dir = std::env::temp_dir().join(format!("taskmap-replay-{}", std::process::id()));
    let log_path = dir.join("calls.jsonl");
    let log = planner::log::CallLog::append_to(&log_path).unwrap();
    let (url, _) = serve(vec![chat(&lift("tpo")), chat(&lift("top"))]);
    let live = plan(
        &HttpModel::new(endpoint(url)),
        &catalog(),
        "Lift it.",
        PlanOptions::default(),
        Some(&log),
    );
    assert_eq!(live.rounds, 1);
    let replay = planner::log::Replay::new(planner::log::read(&log_path).unwrap());
    let again = plan(
        &replay,
        &catalog(),
        "Lift it.",
        PlanOptions::default(),
        None,
    );
    assert_eq!(again.rounds, 1);
    assert!(again.typed().is_some());
    // A different instruction was never recorded.
    let other = plan(
        &replay,
        &catalog(),
        "Lift the other one.",
        PlanOptions::default(),
        None,
    );
    assert_eq!(other.error, Some(CallError::NotRecorded));
    std::fs::remove_dir_all(dir).ok();
}
