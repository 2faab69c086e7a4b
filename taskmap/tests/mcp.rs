//! `taskmap mcp` driven by a real MCP client (rmcp) over stdio: list the tools, describe a
//! scene, validate, execute with per-phase progress notifications, and the server's limits.

use std::sync::{Arc, Mutex};

use rmcp::model::{
    CallToolRequestParams, CallToolResult, NumberOrString, ProgressNotificationParam,
    ProgressToken, RequestMetaObject,
};
use rmcp::service::NotificationContext;
use rmcp::{ClientHandler, RoleClient, ServiceExt};
use serde_json::{Value, json};

/// A client that keeps the progress notifications it receives.
#[derive(Clone, Default)]
struct Listener(Arc<Mutex<Vec<ProgressNotificationParam>>>);

impl ClientHandler for Listener {
    async fn on_progress(
        &self,
        params: ProgressNotificationParam,
        _context: NotificationContext<RoleClient>,
    ) {
        self.0.lock().unwrap().push(params);
    }
}

type Client = rmcp::service::RunningService<RoleClient, Listener>;

/// Calls a tool asking for progress.
async fn call_with_progress(client: &Client, tool: &str, args: Value) -> CallToolResult {
    let mut params = CallToolRequestParams::new(tool.to_string())
        .with_arguments(args.as_object().cloned().unwrap());
    let mut meta = RequestMetaObject::new();
    meta.set_progress_token(ProgressToken(NumberOrString::Number(7)));
    params.meta = Some(meta);
    client.call_tool(params).await.unwrap()
}

async fn call(client: &Client, tool: &str, args: Value) -> CallToolResult {
    let args = args.as_object().cloned().unwrap();
    client
        .call_tool(CallToolRequestParams::new(tool.to_string()).with_arguments(args))
        .await
        .unwrap()
}

fn structured(r: &CallToolResult) -> &Value {
    r.structured_content.as_ref().expect("structured content")
}

#[test]
fn an_mcp_client_lists_validates_and_executes() {
    let out = std::env::temp_dir().join(format!("taskmap-mcp-{}", std::process::id()));
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let stacking: Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("examples/stacking.topology.json")).unwrap(),
    )
    .unwrap();
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .unwrap();
    runtime.block_on(async {
        let mut command = tokio::process::Command::new(env!("CARGO_BIN_EXE_taskmap"));
        command.args(["mcp", "--out"]).arg(&out).args(["--time-limit", "300", "--max-topology", "20000"]);
        command.stdin(std::process::Stdio::piped()).stdout(std::process::Stdio::piped()).kill_on_drop(true);
        let mut server = command.spawn().unwrap();
        let pipes = (server.stdout.take().unwrap(), server.stdin.take().unwrap());
        let listener = Listener::default();
        let client = listener.clone().serve(pipes).await.unwrap();

        let info = client.peer_info().expect("the server introduced itself");
        let server_info = info.server_info.as_ref().expect("server info");
        assert_eq!(server_info.name, "taskmap");
        assert_eq!(server_info.version, env!("CARGO_PKG_VERSION"));

        let tools = client.list_all_tools().await.unwrap();
        let mut names: Vec<&str> = tools.iter().map(|t| t.name.as_ref()).collect();
        names.sort();
        assert_eq!(
            names,
            ["describe_world", "execute_topology", "get_topology_schema", "list_relations", "validate_topology"]
        );
        for t in &tools {
            assert_eq!(t.input_schema.get("type"), Some(&json!("object")), "{}", t.name);
            assert!(t.description.as_ref().is_some_and(|d| d.len() > 20), "{}", t.name);
            // A topology argument is an object with the topology's own schema behind it.
            if let Some(topology) = t.input_schema.get("properties").and_then(|p| p.get("topology")) {
                assert_eq!(topology["type"], json!("object"), "{}", t.name);
                assert_eq!(topology["$ref"], json!("#/$defs/Topology"), "{}", t.name);
                assert!(t.input_schema["$defs"]["Topology"]["properties"]["relations"].is_object());
            }
        }

        let world = call(&client, "describe_world", json!({"scene": "stacking"})).await;
        assert_ne!(world.is_error, Some(true));
        assert!(structured(&world).to_string().contains("red_block"));
        let relations = call(&client, "list_relations", json!({})).await;
        assert_eq!(structured(&relations)["relations"].as_array().unwrap().len(), 11);
        // A topology sent as JSON text is the same topology.
        let as_text = call(&client, "validate_topology", json!({"scene": "stacking", "topology": stacking.to_string()})).await;
        assert_eq!(structured(&as_text)["valid"], json!(true), "{:?}", as_text);
        let garbled = json!({"scene": "stacking", "topology": "{\"entities\": ["});
        let garbled = client
            .call_tool(CallToolRequestParams::new("validate_topology").with_arguments(garbled.as_object().cloned().unwrap()))
            .await;
        let said = match garbled {
            Err(e) => e.to_string(),
            Ok(r) => {
                assert_eq!(r.is_error, Some(true));
                format!("{:?}", r.content)
            }
        };
        assert!(said.contains("`topology` is a string but not JSON text"), "{said}");
        let schema = call(&client, "get_topology_schema", json!({"condition": "G"})).await;
        assert!(structured(&schema).to_string().contains("GeometricSpec"));

        // Scenes are names, never paths.
        let escape = call(&client, "describe_world", json!({"scene": "../../etc/passwd"})).await;
        assert_eq!(escape.is_error, Some(true));
        assert!(structured(&escape)["error"].as_str().unwrap().contains("scenes: "));

        let mut typo = stacking.clone();
        typo["relations"][1]["reference"]["feature"] = json!("grsp");
        let invalid = call(&client, "validate_topology", json!({"scene": "stacking", "topology": typo})).await;
        assert_eq!(structured(&invalid)["valid"], json!(false));
        assert_eq!(structured(&invalid)["diagnostics"][0]["hint"], json!("did you mean `grasp`?"));
        let valid = call(&client, "validate_topology", json!({"scene": "stacking", "topology": stacking})).await;
        assert_eq!(structured(&valid)["valid"], json!(true));
        assert_eq!(structured(&valid)["compiled"]["relations"][1]["compiled"]["form"], json!("frame_coincidence"));

        // An invalid topology is never executed.
        let refused = call(&client, "execute_topology", json!({"scene": "stacking", "topology": typo})).await;
        assert_eq!(refused.is_error, Some(true));
        assert!(!out.exists(), "nothing may be written for an invalid topology");
        // Nor at a step beyond the grasp contacts' bound.
        let coarse = call(&client, "execute_topology", json!({"scene": "stacking", "topology": stacking, "timestep": 0.01})).await;
        assert_eq!(coarse.is_error, Some(true));
        assert!(structured(&coarse)["error"].as_str().unwrap().contains("timestep `0.01`"), "{coarse:?}");
        assert!(!out.exists(), "nothing may be written for a refused step");
        // Nor on a robot nobody ships, nor on a description file the client points at.
        for robot in ["ur10", "robots/panda/robot.json"] {
            let other = call(&client, "execute_topology", json!({"scene": "stacking", "topology": stacking, "robot": robot})).await;
            assert_eq!(other.is_error, Some(true), "{robot}: {other:?}");
            let error = structured(&other)["error"].as_str().unwrap().to_string();
            assert!(error.contains(robot) && error.contains("panda"), "{robot}: {error}");
        }
        assert!(!out.exists(), "nothing may be written for a refused robot");
        // Oversized requests are refused before validation.
        let huge = json!({"entities": [{"id": "x".repeat(30000), "ref": "table"}], "relations": [], "phases": []});
        let big = call(&client, "validate_topology", json!({"scene": "stacking", "topology": huge})).await;
        assert!(structured(&big)["error"].as_str().unwrap().contains("limit"));

        let run = call_with_progress(&client, "execute_topology", json!({"scene": "stacking", "topology": stacking, "seed": 1})).await;
        let report = structured(&run);
        assert_eq!(report["success"], json!(true), "{report}");
        assert_eq!(report["phases"].as_array().unwrap().len(), 6);
        // One notification as the run begins and one per completed phase, in order, all
        // before the result.
        let notes = listener.0.lock().unwrap().clone();
        let progress: Vec<f64> = notes.iter().map(|n| n.progress).collect();
        assert_eq!(progress, [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0], "{notes:?}");
        // rmcp's client sends its request id as the token; the server echoes whatever it got.
        let token = &notes[0].progress_token;
        assert!(notes.iter().all(|n| n.total == Some(6.0) && &n.progress_token == token), "{notes:?}");
        let messages: Vec<&str> = notes.iter().filter_map(|n| n.message.as_deref()).collect();
        assert!(messages[0].starts_with("phase `approach` (1/6) begins"), "{messages:?}");
        assert!(messages[4].starts_with("phase `carry` (4/6) completed at "), "{messages:?}");
        let path = std::path::PathBuf::from(report["report"].as_str().unwrap());
        assert!(path.starts_with(&out) && path.exists(), "{path:?}");
        assert!(report["video"].is_string() || report["video_off"].is_string());
        client.cancel().await.unwrap();
        // Closing stdin ends the server.
        let status = tokio::time::timeout(std::time::Duration::from_secs(10), server.wait()).await;
        assert!(status.is_ok_and(|s| s.is_ok_and(|s| s.success())), "the server must exit cleanly");
    });
    std::fs::remove_dir_all(&out).ok();
}
