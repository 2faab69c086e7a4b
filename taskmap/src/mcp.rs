//! `taskmap mcp`: the Model Context Protocol server (rmcp, stdio) through which an agent
//! client describes scenes, validates topologies and executes them in simulation.
//!
//! Limits: scenes are named, never given as paths, and must be catalogs in the project's
//! scene folder; executions write only under the server's output folder, one fresh folder per
//! run; a topology argument is refused above a size limit; an execution stops at a wall-clock
//! limit. Model output that fails the validator never reaches the simulator.

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use rmcp::handler::server::wrapper::Parameters;
use rmcp::model::{CallToolResult, ProgressNotificationParam};
use rmcp::service::RequestContext;
use rmcp::{ErrorData, RoleServer, ServerHandler, ServiceExt, tool, tool_handler, tool_router};
use schemars::JsonSchema;
use serde::Deserialize;
use serde_json::{Value, json};

/// `taskmap mcp` options.
#[derive(clap::Args, Debug, Clone)]
pub struct McpArgs {
    /// Folder executions write into (one subfolder per run).
    #[arg(long, default_value = "out/mcp")]
    pub out: PathBuf,
    /// Longest wall-clock time one execution may take (s).
    #[arg(long, default_value_t = 120)]
    pub time_limit: u64,
    /// Largest topology accepted (bytes of JSON).
    #[arg(long, default_value_t = 256 * 1024)]
    pub max_topology: usize,
    /// Do not render videos.
    #[arg(long)]
    pub no_video: bool,
    /// Execute on a Franka over its network interface (FCI) at HOST[:PORT] instead of
    /// simulating (docs/fci.md). A client cannot answer the prompt before motion, so this
    /// needs --yes: the operator's consent to every run a client asks for, whose plan is
    /// printed on the server's stderr.
    #[arg(long, value_name = "HOST[:PORT]", requires = "yes")]
    pub fci: Option<String>,
    /// With --fci: run without a real-time kernel and scheduling priority (a simulator).
    #[arg(long, requires = "fci")]
    pub no_realtime: bool,
    /// With --fci: move the robot for each execution without asking.
    #[arg(long, requires = "fci")]
    pub yes: bool,
}

/// The server's state.
#[derive(Clone)]
pub struct Server {
    args: Arc<McpArgs>,
    runs: Arc<AtomicU64>,
    /// One simulation at a time: executions are CPU-bound and share the renderer.
    simulator: Arc<Mutex<()>>,
}

/// A scene argument.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SceneArg {
    /// Scene name, e.g. `stacking` (see the error message of an unknown name for the list).
    pub scene: String,
}

/// A topology in a scene.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TopologyArg {
    /// Scene name.
    pub scene: String,
    /// The Semantic Topology (see get_topology_schema), as an object or as a string of JSON.
    #[serde(deserialize_with = "object_or_json_text")]
    #[schemars(schema_with = "topology_schema")]
    pub topology: Value,
}

/// The topology's schema, typed `object` where a client reads the argument's type: clients
/// that convert command-line arguments (the MCP Inspector's CLI) look at `type` beside the
/// reference, and send a string for an argument without one.
fn topology_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
    let mut schema = generator.subschema_for::<semantics::topology::Topology>();
    schema.insert("type".into(), "object".into());
    schema
}

/// A topology sent as an object, or as a string holding its JSON text (what a client sends
/// when it does not know the argument is an object).
fn object_or_json_text<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Value, D::Error> {
    match Value::deserialize(d)? {
        Value::String(text) => serde_json::from_str(&text).map_err(|e| {
            serde::de::Error::custom(format!(
                "`topology` is a string but not JSON text ({e}); send the topology as an object"
            ))
        }),
        other => Ok(other),
    }
}

/// A topology to execute.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ExecuteArg {
    /// Scene name.
    pub scene: String,
    /// The Semantic Topology (see get_topology_schema), as an object or as a string of JSON.
    #[serde(deserialize_with = "object_or_json_text")]
    #[schemars(schema_with = "topology_schema")]
    pub topology: Value,
    /// Seed of the objects' initial poses.
    #[serde(default)]
    pub seed: u64,
    /// Physics step and control period in seconds, from 0.0001 to 0.002 (default 0.001); a
    /// longer step simulates faster and less faithfully.
    #[serde(default)]
    pub timestep: Option<f64>,
    /// The robot: a shipped robot's name (default `panda`; `taskmap robots list` names them).
    #[serde(default)]
    pub robot: Option<String>,
}

/// Which schema.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SchemaArg {
    /// `R` (default): the topology; `G`: the topology with per-relation geometric specifications.
    #[serde(default)]
    pub condition: Option<String>,
}

/// No arguments.
#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NoArg {}

fn refused(message: impl Into<String>) -> Result<CallToolResult, ErrorData> {
    Ok(CallToolResult::structured_error(
        json!({"error": message.into()}),
    ))
}

/// A catalog by name only (no separators, no dots, a known scene) with a shipped robot's hand.
fn catalog(scene: &str, robot: &str) -> Result<semantics::catalog::Catalog, String> {
    let names = sim::scene_names();
    if !names.iter().any(|n| n == scene) {
        return Err(format!(
            "no scene `{}`; scenes: {}",
            scene.chars().take(64).collect::<String>(),
            names.join(", ")
        ));
    }
    let robot = robots::Registry::shipped()
        .find(robot)
        .map_err(|e| e.to_string())?;
    semantics::catalog::Catalog::load(
        &sim::scenes_dir().join(format!("{scene}.catalog.json")),
        &robot,
    )
    .map_err(|e| e.to_string())
}

impl Server {
    /// A server with its limits.
    pub fn new(args: McpArgs) -> Server {
        Server {
            args: Arc::new(args),
            runs: Arc::default(),
            simulator: Arc::default(),
        }
    }

    /// A topology within the size limit, validated against a named scene; the refusal to
    /// answer with otherwise.
    fn validated(
        &self,
        (scene, robot): (&str, &str),
        topology: &Value,
    ) -> Result<
        (semantics::catalog::Catalog, semantics::validate::Validation),
        Result<CallToolResult, ErrorData>,
    > {
        let size = topology.to_string().len();
        if size > self.args.max_topology {
            return Err(refused(format!(
                "the topology is {size} bytes; the limit is {}",
                self.args.max_topology
            )));
        }
        let c = catalog(scene, robot).map_err(refused)?;
        let v = semantics::validate::validate(topology, &c);
        Ok((c, v))
    }
}

fn typed_summary(typed: &semantics::validate::TypedTopology) -> Value {
    let relations: Vec<Value> = typed
        .relations
        .iter()
        .map(|r| {
            let action = match &r.action {
                semantics::validate::TypedAction::Continuous { registration, params } => json!({
                    "form": registration.form.info().name, "sense": registration.sense.name(), "params": params,
                }),
                semantics::validate::TypedAction::AvoidCollision => json!("collision leaves"),
                semantics::validate::TypedAction::Gripper(c) => json!(format!("gripper {c:?}").to_lowercase()),
            };
            json!({"id": r.id, "type": r.relation.name(), "compiled": action})
        })
        .collect();
    let phases: Vec<&str> = typed.phases.iter().map(|(n, _)| n.as_str()).collect();
    json!({"relations": relations, "phases": phases})
}

#[tool_router]
impl Server {
    #[tool(
        description = "The semantic world description of a scene: entities, their features with primitive kinds and meanings, capabilities, articulation states, and the relation vocabulary. It holds no coordinates."
    )]
    fn describe_world(
        &self,
        Parameters(arg): Parameters<SceneArg>,
    ) -> Result<CallToolResult, ErrorData> {
        match catalog(&arg.scene, robots::DEFAULT) {
            Ok(c) => Ok(CallToolResult::structured(semantics::world::describe(&c))),
            Err(e) => refused(e),
        }
    }

    #[tool(
        description = "The relation vocabulary (Table I): each relation type with its meaning and registered signatures (subject and reference feature kinds, mode, form, constraint names), and the scenes available."
    )]
    fn list_relations(
        &self,
        Parameters(_): Parameters<NoArg>,
    ) -> Result<CallToolResult, ErrorData> {
        Ok(CallToolResult::structured(
            json!({"relations": semantics::world::vocabulary(), "scenes": sim::scene_names()}),
        ))
    }

    #[tool(
        description = "The JSON Schema a Semantic Topology must follow (condition R), or with per-relation geometric specifications (condition G)."
    )]
    fn get_topology_schema(
        &self,
        Parameters(arg): Parameters<SchemaArg>,
    ) -> Result<CallToolResult, ErrorData> {
        let condition = match arg.condition.as_deref() {
            None => planner::prompt::Condition::R,
            Some(c) => match planner::prompt::Condition::parse(c) {
                Some(c) => c,
                None => return refused(format!("condition `{c}` is not R or G")),
            },
        };
        Ok(CallToolResult::structured(condition.schema()))
    }

    #[tool(
        description = "Validates a Semantic Topology against a scene. Returns every diagnostic (code, JSON pointer, message, hint) and, when valid, the registered form each relation compiles to."
    )]
    fn validate_topology(
        &self,
        Parameters(arg): Parameters<TopologyArg>,
    ) -> Result<CallToolResult, ErrorData> {
        let (_, v) = match self.validated((&arg.scene, robots::DEFAULT), &arg.topology) {
            Ok(checked) => checked,
            Err(refusal) => return refusal,
        };
        Ok(CallToolResult::structured(json!({
            "valid": v.is_valid(),
            "diagnostics": v.diagnostics,
            "compiled": v.typed.as_ref().map(typed_summary),
        })))
    }

    #[tool(
        description = "Validates a Semantic Topology and, only if it is valid, executes it in MuJoCo on the simulated robot (`robot`, default the Panda), or on the Franka the server was started for (`taskmap mcp --fci`). Refuses a topology with a relation the robot cannot act on. Returns the report summary (success and the verdict's reasons, phases with times and completion, failure) and where the report, residual plot and video were written."
    )]
    async fn execute_topology(
        &self,
        Parameters(arg): Parameters<ExecuteArg>,
        context: RequestContext<RoleServer>,
    ) -> Result<CallToolResult, ErrorData> {
        let timestep = match arg.timestep.map(sim::session::Timestep::new) {
            None => sim::session::Timestep::default(),
            Some(Ok(t)) => t,
            Some(Err(e)) => return refused(e.to_string()),
        };
        let robot = arg.robot.unwrap_or_else(sim::session::default_robot);
        // A shipped robot only: a client names robots, it does not read the server's files.
        if robot.ends_with(".json") || robot.contains('/') {
            return refused(format!(
                "robot `{robot}`: name a shipped robot ({})",
                robots::Registry::shipped().names().join(", ")
            ));
        }
        let (c, v) = match self.validated((&arg.scene, &robot), &arg.topology) {
            Ok(checked) => checked,
            Err(refusal) => return refusal,
        };
        let Some(typed) = v.typed else {
            return Ok(CallToolResult::structured_error(json!({
                "error": "the topology is not valid; nothing was executed", "diagnostics": v.diagnostics,
            })));
        };
        let xml = match sim::scene_xml(&c.scene) {
            Ok(x) => x,
            Err(e) => return refused(e),
        };
        let n = self.runs.fetch_add(1, Ordering::Relaxed);
        let dir = self.args.out.join(format!(
            "run-{}-{n:03}-{}-seed{}",
            std::process::id(),
            c.scene,
            arg.seed
        ));
        let limit = Duration::from_secs(self.args.time_limit);
        let options = sim::session::RunOptions {
            seed: arg.seed,
            video: !self.args.no_video,
            wall_limit: Some(limit),
            timestep,
            robot,
            ..Default::default()
        };
        let simulator = self.simulator.clone();
        let out = dir.clone();
        let (progress, forwarded) = progress_channel(&context);
        let robot_at = self.args.fci.clone().map(|address| fci::drive::Connection {
            address,
            realtime: !self.args.no_realtime,
            pause: None,
            poses: None,
        });
        let job = tokio::task::spawn_blocking(move || {
            let _one_at_a_time = simulator.lock().unwrap_or_else(|p| p.into_inner());
            match &robot_at {
                None => {
                    execute(&typed, &c, &xml, &options, &out, &progress).map_err(|e| e.to_string())
                }
                Some(connection) => fci::drive::run(
                    (&typed, &c, &xml),
                    &options,
                    connection,
                    Some(&out),
                    |plan| {
                        eprint!("{plan}");
                        true
                    },
                )
                .map_err(|e| e.to_string()),
            }
        });
        // The run stops itself at the limit; the margin covers waiting for the simulator.
        let report = match tokio::time::timeout(limit * 2 + Duration::from_secs(5), job).await {
            Err(_) => return refused(format!("execution exceeded {} s", self.args.time_limit)),
            Ok(Err(e)) => {
                return Err(ErrorData::internal_error(
                    format!("execution thread failed: {e}"),
                    None,
                ));
            }
            Ok(Ok(Err(e))) => return refused(e),
            Ok(Ok(Ok(r))) => r,
        };
        // Every progress notification goes out before the result.
        let _ = forwarded.await;
        let phases: Vec<Value> = report
            .phases
            .iter()
            .map(|p| json!({"name": p.name, "start": p.start, "end": p.end, "completed": p.completed}))
            .collect();
        Ok(CallToolResult::structured(json!({
            "success": report.success,
            "verdict": report.verdict,
            "duration": report.duration,
            "phases": phases,
            "failure": report.failure,
            "report": dir.join("report.json"),
            "residuals": dir.join("residuals.png"),
            "video": report.video.path,
            "video_off": report.video.off,
        })))
    }
}

/// A phase boundary, sent to the client as a progress notification.
struct PhaseProgress {
    completed: usize,
    total: usize,
    message: String,
}

/// A sender the simulation thread reports phase boundaries to, and the task that forwards
/// them to the client when it asked for progress (a `progressToken` in the request's `_meta`).
fn progress_channel(
    context: &RequestContext<RoleServer>,
) -> (
    tokio::sync::mpsc::UnboundedSender<PhaseProgress>,
    tokio::task::JoinHandle<()>,
) {
    let (sender, mut receiver) = tokio::sync::mpsc::unbounded_channel::<PhaseProgress>();
    let token = context.meta.get_progress_token();
    let peer = context.peer.clone();
    let forwarded = tokio::spawn(async move {
        while let Some(p) = receiver.recv().await {
            if let Some(token) = &token {
                let note = ProgressNotificationParam::new(token.clone(), p.completed as f64)
                    .with_total(p.total as f64)
                    .with_message(p.message);
                // A client that went away cannot be told; the run goes on regardless.
                let _ = peer.notify_progress(note).await;
            }
        }
    });
    (sender, forwarded)
}

/// Runs a session to its end, reporting when it begins and each phase it completes.
fn execute(
    typed: &semantics::validate::TypedTopology,
    catalog: &semantics::catalog::Catalog,
    xml: &str,
    options: &sim::session::RunOptions,
    out: &std::path::Path,
    progress: &tokio::sync::mpsc::UnboundedSender<PhaseProgress>,
) -> Result<sim::report::Report, sim::session::RunError> {
    let mut session = sim::session::Session::new(typed, catalog, xml, options, Some(out))?;
    let total = session.phase_count();
    session.run_to_end(|s, stepped| {
        let message = match (stepped.entered, stepped.completed) {
            (Some(0), _) => format!("phase `{}` (1/{total}) begins", s.phase_name()),
            (_, Some(k)) => format!(
                "phase `{}` ({}/{total}) completed at {:.2} s",
                typed.phases[k].0,
                k + 1,
                s.time()
            ),
            _ => return,
        };
        let completed = stepped.completed.map_or(0, |k| k + 1);
        // The receiver lives until the result is sent; a closed one only means nobody listens.
        let _ = progress.send(PhaseProgress {
            completed,
            total,
            message,
        });
    })?;
    session.finish().map(|(report, _)| report)
}

#[tool_handler(
    name = "taskmap",
    version = "0.1.0",
    instructions = "Compile robot task specifications to continuous control. Call list_relations and describe_world for a scene, write a Semantic Topology following get_topology_schema (entities, relations, phases; only user-stated distances and angles as numbers), check it with validate_topology and fix every diagnostic, then execute_topology runs it in MuJoCo."
)]
impl ServerHandler for Server {}

/// Serves on stdin/stdout until the client closes the connection.
pub fn serve(args: McpArgs) -> Result<std::process::ExitCode, String> {
    if args.time_limit == 0 {
        return Err("--time-limit must be at least 1 s".into());
    }
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| format!("cannot start the async runtime: {e}"))?;
    runtime.block_on(async {
        let service = Server::new(args)
            .serve(rmcp::transport::stdio())
            .await
            .map_err(|e| format!("MCP initialisation failed: {e}"))?;
        service
            .waiting()
            .await
            .map_err(|e| format!("MCP server stopped: {e}"))?;
        Ok(std::process::ExitCode::SUCCESS)
    })
}
