//! `taskmap plan` and `taskmap e1` end to end against a local OpenAI-compatible server that
//! plays recorded model behaviour.

use std::process::{Command, Output};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use planner::e1::suite::Suite;
use planner::prompt::Condition;
use serde_json::{Value, json};

fn taskmap(args: &[&str]) -> Output {
    taskmap_with(args, &[])
}

/// With `env`, and none of the schedulers' variables that say a shard.
fn taskmap_with(args: &[&str], env: &[(&str, &str)]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_taskmap"))
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .env_remove("JOB_COMPLETION_INDEX")
        .envs(env.iter().copied())
        .env_remove("OPENAI_API_KEY")
        .env_remove("TASKMAP_LLM_BASE_URL")
        .env_remove("TASKMAP_LLM_MODEL")
        .env("TASKMAP_LLM_API_KEY", "local")
        .output()
        .expect("the binary runs")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn temp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("taskmap-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A local endpoint whose answer to a request is `answer(request body)`: (content, delay).
/// Returns its base URL and a request counter.
fn serve(
    answer: impl Fn(&Value) -> (String, Duration) + Send + Sync + 'static,
) -> (String, Arc<AtomicUsize>) {
    let server = Arc::new(tiny_http::Server::http("127.0.0.1:0").unwrap());
    let port = server.server_addr().to_ip().unwrap().port();
    let count = Arc::new(AtomicUsize::new(0));
    let answer = Arc::new(answer);
    // More threads than concurrent calls, so a delayed answer never queues a prompt one.
    for _ in 0..8 {
        let (server, count, answer) = (server.clone(), count.clone(), answer.clone());
        std::thread::spawn(move || {
            while let Ok(mut request) = server.recv() {
                count.fetch_add(1, Ordering::SeqCst);
                let mut body = String::new();
                request.as_reader().read_to_string(&mut body).unwrap();
                let (content, delay) = answer(&serde_json::from_str(&body).unwrap_or(Value::Null));
                std::thread::sleep(delay);
                let reply = json!({"choices": [{"index": 0, "message": {"role": "assistant", "content": content}}]});
                let _ = request.respond(tiny_http::Response::from_string(reply.to_string()));
            }
        });
    }
    (format!("http://127.0.0.1:{port}/v1"), count)
}

fn instruction(body: &Value) -> String {
    let messages = body["messages"].as_array().unwrap();
    let user = messages.iter().rev().find(|m| m["role"] == "user").unwrap();
    user["content"]
        .as_str()
        .unwrap()
        .trim()
        .trim_start_matches("Instruction: ")
        .to_string()
}

/// A scripted model for E1. R: the odd line-parallelism items name the wrong alignment mode.
/// G: the same mode errors, timeouts on ct-01..03, constrained point positions on
/// line coincidence (prohibited), and no preserved freedoms anywhere else — which is exact
/// only for relative pose, so directional alignment and relative pose are exact.
fn e1_model(body: &Value) -> (String, Duration) {
    let suite = Suite::shipped().unwrap();
    let system = body["messages"][0]["content"].as_str().unwrap();
    let condition = if system.contains("geometry-explicit") {
        Condition::G
    } else {
        Condition::R
    };
    let wanted = instruction(body);
    let item = suite
        .items
        .iter()
        .find(|i| i.instruction == wanted)
        .expect("a suite instruction");
    let mut v = item.oracle_topology(&suite, condition);
    let number: u32 = item.id[3..].parse().unwrap();
    if item.category == "line_parallelism" && number % 2 == 1 {
        v["relations"][0]["mode"]["alignment"] = json!("line_coincidence");
    }
    if condition == Condition::G {
        if item.category == "circle_traversal" && number <= 3 {
            return (v.to_string(), Duration::from_millis(6000));
        }
        match item.category.as_str() {
            "directional_alignment" => {}
            "line_coincidence" => {
                v["relations"][0]["geometry"]["constrained"] =
                    json!(["direction_angle", "line_distance", "point_position"])
            }
            _ => {
                for r in v["relations"].as_array_mut().unwrap() {
                    r["geometry"]["preserved"] = json!([]);
                }
            }
        }
    }
    (format!("```json\n{v}\n```"), Duration::ZERO)
}

#[test]
fn e1_runs_resumes_and_scores_the_table() {
    let dir = temp("e1");
    let log = dir.join("calls.jsonl");
    let log_s = log.to_str().unwrap();
    let (url, count) = serve(e1_model);
    let run = |count_before: usize| {
        let o = taskmap(&[
            "e1",
            "run",
            "--endpoint",
            &url,
            "--model",
            "recorded",
            "--jobs",
            "4",
            "--timeout",
            "3",
            "--log",
            log_s,
        ]);
        assert!(o.status.success(), "{}", text(&o));
        (count.load(Ordering::SeqCst) - count_before, text(&o))
    };
    let (made, _) = run(0);
    assert_eq!(made, 120);
    // Resuming from a complete log makes no call.
    let (made, out) = run(120);
    assert_eq!(made, 0, "{out}");
    assert!(out.contains("0 calls made (120 already settled"), "{out}");
    // Resuming from a log cut short makes only the missing calls.
    let lines: Vec<String> = std::fs::read_to_string(&log)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect();
    std::fs::write(&log, lines[..50].join("\n") + "\n").unwrap();
    let (made, _) = run(120);
    assert_eq!(made, 70);

    let o = taskmap(&["e1", "score", log_s, "--format", "json"]);
    assert!(o.status.success(), "{}", text(&o));
    let s: Value = serde_json::from_slice(&o.stdout).unwrap();
    let summary = &s["summary"];
    assert_eq!(summary["schema_valid"], json!({"R": 60, "G": 57}));
    assert_eq!(summary["shared_exact"], json!({"R": 55, "G": 52}));
    assert_eq!(summary["geometric_exact"], json!(10));
    assert_eq!(summary["critical"], json!({"R": 5, "G": 50}));
    assert_eq!(
        summary["primary"]["G"],
        json!({"missing-response": 3, "shared-semantic": 5, "geometric-specification": 37, "prohibited-commitment": 5})
    );
    let table = text(&taskmap(&["e1", "score", log_s]));
    for row in [
        "Schema-valid response within time  60/60  57/60",
        "Exact shared semantic content      55/60  52/60",
        "Exact geometric specification      —      10/60",
        "Critical interface error           5/60   50/60",
    ] {
        assert!(table.contains(row), "{row}\n{table}");
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn e1_in_two_shards_merges_into_the_tables_of_one_run() {
    let dir = temp("e1-shards");
    let (url, count) = serve(e1_model);
    let log = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let run = |more: &[&str], env: &[(&str, &str)]| {
        let base = ["e1", "run", "--endpoint", &url, "--model", "recorded"];
        let args: Vec<&str> = base
            .iter()
            .copied()
            .chain(["--jobs", "4", "--timeout", "3"])
            .chain(more.iter().copied())
            .collect();
        let o = taskmap_with(&args, env);
        assert!(o.status.success(), "{}", text(&o));
        text(&o)
    };
    let (whole, first, second) = (
        log("whole.jsonl"),
        log("shard-0.jsonl"),
        log("shard-1.jsonl"),
    );
    run(&["--log", &whole], &[]);
    assert_eq!(count.load(Ordering::SeqCst), 120);
    let out = run(&["--shard", "0/2", "--log", &first], &[]);
    assert!(
        out.contains("e1 run, shard 0/2: 60 calls made (0 of its 60 already settled"),
        "{out}"
    );
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "1"),
        ("SLURM_ARRAY_TASK_COUNT", "2"),
    ];
    let out = run(&["--log", &second], &slurm);
    assert!(out.contains("shard 1/2: 60 calls made"), "{out}");
    assert_eq!(
        count.load(Ordering::SeqCst),
        240,
        "each call made once more, by one shard"
    );
    // A shard resumes from its own log.
    let out = run(&["--shard", "0/2", "--log", &first], &[]);
    assert!(
        out.contains("0 calls made (60 of its 60 already settled"),
        "{out}"
    );

    let merged = taskmap(&["merge", &first, &second]);
    assert!(merged.status.success(), "{}", text(&merged));
    let score = taskmap(&["e1", "score", &whole]);
    assert_eq!(
        String::from_utf8_lossy(&merged.stdout),
        String::from_utf8_lossy(&score.stdout)
    );
    let summary =
        |o: Output| serde_json::from_slice::<Value>(&o.stdout).unwrap()["summary"].clone();
    assert_eq!(
        summary(taskmap(&["merge", &second, &first, "--format", "json"])),
        summary(taskmap(&["e1", "score", &whole, "--format", "json"]))
    );
    // A shard's log left out, or one log given twice, is named.
    let o = taskmap(&["merge", &first]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).starts_with("error: missing 60 of 120 calls: e1/"),
        "{}",
        text(&o)
    );
    let o = taskmap(&["merge", &first, &second, &first]);
    assert!(text(&o).contains("settled twice"), "{}", text(&o));
    // A shard needs a log of its own.
    let o = taskmap(&[
        "e1",
        "run",
        "--endpoint",
        &url,
        "--model",
        "m",
        "--shard",
        "1/2",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("needs --log FILE of its own"),
        "{}",
        text(&o)
    );
    std::fs::remove_dir_all(dir).ok();
}

fn stacking() -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    std::fs::read_to_string(root.join("examples/stacking.topology.json")).unwrap()
}

#[test]
fn plan_validates_writes_and_runs_what_the_model_wrote() {
    let dir = temp("plan");
    let (url, count) = serve(|_| {
        (
            format!("Here is the topology:\n{}", stacking()),
            Duration::ZERO,
        )
    });
    let out = dir.join("topology.json");
    let log = dir.join("calls.jsonl");
    let run_out = dir.join("run");
    let o = taskmap(&[
        "plan",
        "Stack the red block on the yellow block.",
        "--scene",
        "stacking",
        "--endpoint",
        &url,
        "--model",
        "recorded",
        "--out",
        out.to_str().unwrap(),
        "--log",
        log.to_str().unwrap(),
        "--run",
        "--run-out",
        run_out.to_str().unwrap(),
        "--seed",
        "2",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(count.load(Ordering::SeqCst), 1);
    assert!(
        text(&o).contains("valid topology after 0 repair round(s)")
            && text(&o).contains("SUCCESS after"),
        "{}",
        text(&o)
    );
    assert!(run_out.join("report.json").exists());
    let v = taskmap(&["validate", out.to_str().unwrap(), "--scene", "stacking"]);
    assert!(v.status.success(), "{}", text(&v));
    // The same session replays offline.
    let r = taskmap(&[
        "plan",
        "Stack the red block on the yellow block.",
        "--scene",
        "stacking",
        "--replay",
        log.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let report: Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(report["valid"], json!(true));
    assert_eq!(count.load(Ordering::SeqCst), 1);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn plan_never_runs_what_the_validator_refuses() {
    let dir = temp("plan-bad");
    let hallucinated = stacking().replace("yellow_block", "blue_cube");
    let (url, count) = serve(move |_| (hallucinated.clone(), Duration::ZERO));
    let out = dir.join("topology.json");
    let run_out = dir.join("run");
    let o = taskmap(&[
        "plan",
        "Stack the red block on the blue cube.",
        "--scene",
        "stacking",
        "--endpoint",
        &url,
        "--model",
        "recorded",
        "--out",
        out.to_str().unwrap(),
        "--log",
        dir.join("calls.jsonl").to_str().unwrap(),
        "--run",
        "--run-out",
        run_out.to_str().unwrap(),
        "--repair",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert_eq!(
        count.load(Ordering::SeqCst),
        2,
        "one call and one repair round"
    );
    assert!(
        text(&o).contains("no valid topology after 1 repair round(s)"),
        "{}",
        text(&o)
    );
    assert!(text(&o).contains("blue_cube"));
    assert!(!out.exists() && !run_out.exists());
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn language_commands_refuse_bad_arguments() {
    for (args, needle) in [
        (
            vec![
                "plan",
                "x",
                "--scene",
                "stacking",
                "--endpoint",
                "ftp://nowhere",
                "--model",
                "m",
            ],
            "not an http",
        ),
        (
            vec![
                "plan",
                "x",
                "--scene",
                "stacking",
                "--endpoint",
                "http://127.0.0.1:9/v1",
            ],
            "no model",
        ),
        (
            vec!["plan", "x", "--scene", "nowhere", "--model", "m"],
            "no scene",
        ),
        (
            vec!["plan", "x", "--scene", "stacking", "--condition", "Q"],
            "not a condition",
        ),
        (vec!["e1", "score", "/no/such/log.jsonl"], "cannot read"),
        (vec!["mcp", "--time-limit", "0"], "at least 1 s"),
    ] {
        let o = taskmap(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains(needle), "{args:?}: {}", text(&o));
    }
    let dir = temp("bad-log");
    let log = dir.join("calls.jsonl");
    std::fs::write(&log, "{\"key\": 1}\n{}\n").unwrap();
    let o = taskmap(&["e1", "score", log.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains(":1: not a call record"), "{}", text(&o));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn prompt_prints_the_filled_template_of_each_condition() {
    let r = taskmap(&["prompt", "--scene", "nut_insertion"]);
    let g = taskmap(&["prompt", "--scene", "nut_insertion", "--condition", "G"]);
    assert!(r.status.success() && g.status.success());
    let (r, g) = (text(&r), text(&g));
    assert!(r.contains("peg_base") && r.contains("\"phases\"") && !r.contains("geometry-explicit"));
    assert!(
        g.contains("geometry-explicit")
            && g.contains("translation_along_line")
            && !g.contains("{{")
    );
}
