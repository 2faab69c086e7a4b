//! The `taskmap` command line.

use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use relations::dynamic::DynForm;
use relations::registry;
use serde_json::json;

use crate::e2::{composition, invariance};
use crate::table::{render, sci};

/// taskmap: language-level task specifications compiled to continuous control.
#[derive(Parser, Debug)]
#[command(name = "taskmap", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Inspect and evaluate the registered relation forms.
    Forms {
        #[command(subcommand)]
        command: forms::FormsCommand,
    },
    /// The paper's E2 experiments.
    E2 {
        #[command(subcommand)]
        command: E2Command,
    },
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        command: BenchCommand,
    },
    /// Executes a topology in MuJoCo: validate, ground, control at 1 kHz, write a report.
    Run {
        /// Topology JSON file.
        topology: std::path::PathBuf,
        /// Scene name (needs sim/scenes/NAME.catalog.json and NAME.xml).
        #[arg(long)]
        scene: String,
        /// Seed of the objects' initial poses.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Output directory for report.json, trace.csv and residuals.png.
        #[arg(long, default_value = "out/run")]
        out: std::path::PathBuf,
        /// Lock a coordinate a relation leaves free: `RELATION` (its first preserved translation,
        /// e.g. the mating axis), `RELATION:vertical`, or `RELATION:tangent` (the path a line
        /// traversal in the same phase follows).
        #[arg(long)]
        lock: Option<String>,
        /// Apply `--lock` only in this phase (default: every phase where the relation is active).
        #[arg(long, requires = "lock")]
        lock_phase: Option<String>,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// The paper's tables from executions.
    Table {
        #[command(subcommand)]
        command: TableCommand,
    },
    /// Prints a JSON Schema: `topology` or `catalog`.
    Schema {
        #[arg(value_enum)]
        which: SchemaKind,
    },
    /// Prints the semantic world description of a scene for a language model.
    World {
        /// Scene name (`stacking`) or path to a catalog file.
        scene: String,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Instruction → topology by a language model → validation (→ MuJoCo with --run).
    Plan(language::PlanArgs),
    /// The paper's E3: N0 and N1 nut-insertion topologies in one scene, compared by relation
    /// sets, phase boundaries and release times.
    E3(ablation::E3Args),
    /// The paper's closed-loop ablations.
    Ablate {
        #[command(subcommand)]
        command: ablation::AblateCommand,
    },
    /// Prints the system prompt a model gets for a scene under condition R or G.
    Prompt {
        /// Scene name or catalog path.
        #[arg(long)]
        scene: String,
        /// R (relation level) or G (geometry explicit).
        #[arg(long, default_value = "R", value_parser = language::condition)]
        condition: planner::prompt::Condition,
    },
    /// The paper's E1: relation-interface responsibility (conditions R and G).
    E1 {
        #[command(subcommand)]
        command: language::E1Command,
    },
    /// Serves the MCP tools over stdio (describe_world, list_relations, get_topology_schema,
    /// validate_topology, execute_topology).
    Mcp(crate::mcp::McpArgs),
    /// Validates a topology against a scene: exit 0 valid, 1 with diagnostics, 2 unreadable.
    Validate {
        /// Topology JSON file.
        file: std::path::PathBuf,
        /// Scene name or catalog path.
        #[arg(long)]
        scene: String,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq)]
enum SchemaKind {
    Topology,
    Catalog,
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq)]
pub(crate) enum Format {
    Table,
    Json,
}

#[derive(Subcommand, Debug)]
enum E2Command {
    /// Table III: invariance and differential consistency of every registered form (`--paper`: the eight of the paper).
    Invariance {
        #[arg(long, default_value_t = 2026)]
        seed: u64,
        /// Configurations per form.
        #[arg(long, default_value_t = 8)]
        configurations: usize,
        /// Take the configurations from executions: every `configurations.json` below DIR
        /// (written by `taskmap run --out` and `taskmap table reuse --out`).
        #[arg(long)]
        from_runs: Option<std::path::PathBuf>,
        /// Only the eight forms of the paper's Table III (default: every registered form).
        #[arg(long)]
        paper: bool,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Table IV (left): rank/nullity of stacked relations and the contact case.
    Composition {
        #[arg(long, default_value_t = 2026)]
        seed: u64,
        /// Configurations per composition.
        #[arg(long, default_value_t = 5)]
        configurations: usize,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
}

#[derive(Subcommand, Debug)]
enum TableCommand {
    /// Table V: every task family's example topology in MuJoCo for several seeds, in parallel;
    /// the primitives and relations each used and its successes by the verdict.
    Reuse {
        /// Seeds per family.
        #[arg(long, default_value_t = 5)]
        seeds: u64,
        /// Worker threads (default: one per core).
        #[arg(long)]
        jobs: Option<usize>,
        /// Write each run's report and plot under DIR/FAMILY/seedN.
        #[arg(long)]
        out: Option<std::path::PathBuf>,
        /// Also render each run's video (slow).
        #[arg(long)]
        video: bool,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
}

#[derive(Subcommand, Debug)]
enum BenchCommand {
    /// Simulated seconds per wall second of the stacking run (rendering off), by part.
    Sim {
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// One control step on the Rust Panda for 1, 5, 10 and 20 relation leaves.
    Step {
        /// Fewer, shorter batches.
        #[arg(long)]
        quick: bool,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Generated code vs reference evaluator vs finite differences, per form.
    Forms {
        /// Fewer, shorter batches.
        #[arg(long)]
        quick: bool,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
}

/// Writes a line to stdout; a closed pipe (`taskmap … | head`) ends the process quietly
/// instead of panicking.
macro_rules! out {
    () => { out!("") };
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = writeln!(std::io::stdout(), $($t)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe { std::process::exit(0) }
        }
    }};
}

/// Like [`out!`] without the newline.
macro_rules! out_raw {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = write!(std::io::stdout(), $($t)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe { std::process::exit(0) }
        }
    }};
}

mod ablation;
mod check;
mod forms;
mod language;

/// A refusal of user input: one line on stderr, exit code 2.
pub struct UsageError(pub String);

pub(crate) fn usage<T>(msg: impl Into<String>) -> Result<T, UsageError> {
    Err(UsageError(msg.into()))
}

/// Parses arguments and runs the command.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(UsageError(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
    }
}

pub(crate) fn print_json(v: &impl serde::Serialize) {
    out!("{}", serde_json::to_string_pretty(v).expect("serialisable"));
}

/// Resolves a scene name to its catalog (`sim/scenes/NAME.catalog.json`) or reads a path.
pub fn load_scene(scene: &str) -> Result<runtime::catalog::Catalog, UsageError> {
    let path = if scene.ends_with(".json") || scene.contains('/') {
        std::path::PathBuf::from(scene)
    } else {
        crate::scenes_dir().join(format!("{scene}.catalog.json"))
    };
    if !path.exists() && !scene.contains('/') && !scene.ends_with(".json") {
        let known = crate::scene_names();
        return usage(format!("no scene `{scene}` (scenes: {})", known.join(", ")));
    }
    runtime::catalog::Catalog::load(&path).or_else(|e| usage(e.to_string().replace('\n', " ")))
}

/// The MuJoCo bodies of a scene (`sim/scenes/NAME.xml`).
pub fn scene_xml(catalog: &runtime::catalog::Catalog) -> Result<String, UsageError> {
    crate::scene_xml(&catalog.scene).or_else(usage)
}

fn run(cli: Cli) -> Result<ExitCode, UsageError> {
    match cli.command {
        Command::Plan(args) => language::plan_command(args),
        Command::Ablate { command } => ablation::lock_command(command),
        Command::E3(args) => ablation::e3_command(args),
        Command::Table {
            command:
                TableCommand::Reuse {
                    seeds,
                    jobs,
                    out,
                    video,
                    format,
                },
        } => {
            if seeds == 0 {
                return usage("--seeds must be at least 1");
            }
            let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
            let pool = ablation::pool(jobs)?;
            let families = crate::reuse::Families::load(&root);
            let bar = ablation::bar(format, families.runs(seeds));
            let started = std::time::Instant::now();
            let tick = |family: &str| {
                bar.set_message(family.to_string());
                bar.inc(1);
            };
            let rows = pool
                .install(|| crate::reuse::sweep(&families, seeds, out.as_deref(), video, &tick));
            bar.finish_and_clear();
            let wall = started.elapsed().as_secs_f64();
            if format == Format::Json {
                print_json(
                    &json!({"rows": rows, "wall_seconds": wall, "workers": pool.current_num_threads()}),
                );
            } else {
                let table: Vec<Vec<String>> = rows
                    .iter()
                    .map(|r| {
                        vec![
                            r.family.clone(),
                            r.primitives.join(", "),
                            r.relations.join(", "),
                            match &r.skipped {
                                Some(_) => "not run".into(),
                                None => format!("{}/{}", r.successes, r.seeds),
                            },
                        ]
                    })
                    .collect();
                out!(
                    "Table V: relation reuse across task families (success by the verdict: relations verified in the world and the scene's measures)"
                );
                out!(
                    "{}",
                    render(&["family", "primitives", "relations", "success"], &table)
                );
                for r in &rows {
                    if let Some(why) = &r.skipped {
                        out!("{}: not run: {why}", r.family);
                    }
                    for o in r.outcomes.iter().filter(|o| !o.success) {
                        out!(
                            "{} seed {}: {}",
                            r.family,
                            o.seed,
                            o.failure.as_deref().unwrap_or("failed")
                        );
                    }
                }
                out!(
                    "{} runs on {} workers in {wall:.1} s wall",
                    rows.iter().map(|r| r.outcomes.len()).sum::<usize>(),
                    pool.current_num_threads()
                );
            }
            Ok(
                if rows
                    .iter()
                    .all(|r| r.skipped.is_none() && r.successes == r.seeds)
                {
                    ExitCode::SUCCESS
                } else {
                    ExitCode::FAILURE
                },
            )
        }
        Command::Prompt { scene, condition } => {
            out_raw!(
                "{}",
                planner::prompt::system(condition, &load_scene(&scene)?)
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::E1 { command } => language::e1_command(command),
        Command::Mcp(args) => crate::mcp::serve(args).or_else(usage),
        Command::Run {
            topology,
            scene,
            seed,
            out,
            lock,
            lock_phase,
            format,
        } => {
            let catalog = load_scene(&scene)?;
            let xml = scene_xml(&catalog)?;
            let text = std::fs::read_to_string(&topology)
                .or_else(|e| usage(format!("cannot read {}: {e}", topology.display())))?;
            let validation = runtime::validate::validate_str(&text, &catalog)
                .or_else(|e| usage(format!("{}: {e}", topology.display())))?;
            let Some(typed) = validation.typed else {
                for d in &validation.diagnostics {
                    eprintln!("{d}");
                }
                return usage(format!(
                    "{} is not a valid topology for scene `{}`",
                    topology.display(),
                    catalog.scene
                ));
            };
            let lock = match lock
                .as_deref()
                .map(|l| l.split_once(':').unwrap_or((l, "axis")))
            {
                None => None,
                Some((id, which)) => {
                    if !typed.relations.iter().any(|r| r.id == id) {
                        return usage(format!(
                            "--lock: no relation `{id}` in {}",
                            topology.display()
                        ));
                    }
                    let which = match which {
                        "axis" => runtime::lock::LockCoordinate::PreservedAxis,
                        "vertical" => runtime::lock::LockCoordinate::Vertical,
                        "tangent" => runtime::lock::LockCoordinate::PathTangent,
                        other => {
                            return usage(format!(
                                "--lock: `{other}` is not `axis`, `vertical` or `tangent`"
                            ));
                        }
                    };
                    Some((id.to_string(), which))
                }
            };
            if let Some(phase) = &lock_phase
                && !typed.phases.iter().any(|(name, _)| name == phase)
            {
                return usage(format!(
                    "--lock-phase: no phase `{phase}` in {}",
                    topology.display()
                ));
            }
            let options = crate::run::RunOptions {
                seed,
                lock,
                lock_phase,
                progress: format != Format::Json,
                ..Default::default()
            };
            let report = match crate::run::run(&typed, &catalog, &xml, &options, Some(&out)) {
                Ok(report) => report,
                Err(e @ crate::run::RunError::CannotAct(_)) => {
                    eprintln!("refused before simulating: {e}");
                    return Ok(ExitCode::FAILURE);
                }
                Err(e) => return usage(e.to_string()),
            };
            if format == Format::Json {
                print_json(&report);
            } else {
                out!("{}", crate::verdict::render(&report, &out));
            }
            Ok(if report.success {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            })
        }
        Command::Schema { which } => {
            out!(
                "{}",
                match which {
                    SchemaKind::Topology => runtime::topology::schema(),
                    SchemaKind::Catalog => runtime::catalog::schema(),
                }
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::World { scene, format } => {
            let catalog = load_scene(&scene)?;
            if format == Format::Json {
                print_json(&runtime::world::describe(&catalog));
            } else {
                out_raw!("{}", runtime::world::describe_text(&catalog));
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Validate {
            file,
            scene,
            format,
        } => {
            let catalog = load_scene(&scene)?;
            let bytes = std::fs::read(&file)
                .or_else(|e| usage(format!("cannot read {}: {e}", file.display())))?;
            let Ok(text) = String::from_utf8(bytes) else {
                return usage(format!("{} is not UTF-8 text", file.display()));
            };
            let validation = runtime::validate::validate_str(&text, &catalog)
                .or_else(|e| usage(format!("{}: {e}", file.display())))?;
            if format == Format::Json {
                print_json(
                    &json!({"valid": validation.is_valid(), "diagnostics": validation.diagnostics}),
                );
            } else {
                for d in &validation.diagnostics {
                    out!("{d}");
                }
                if validation.is_valid() {
                    let typed = validation.typed.as_ref().expect("valid");
                    out!(
                        "valid: {} relations in {} phases against scene `{}`",
                        typed.relations.len(),
                        typed.phases.len(),
                        catalog.scene
                    );
                    for r in &typed.relations {
                        let what = match &r.action {
                            runtime::validate::TypedAction::Continuous { registration, .. } => {
                                format!(
                                    "{} [{}]",
                                    registration.form.info().name,
                                    registration.sense.name()
                                )
                            }
                            runtime::validate::TypedAction::AvoidCollision => {
                                "collision leaves".into()
                            }
                            runtime::validate::TypedAction::Gripper(c) => format!("gripper {c:?}"),
                        };
                        out!("  {:<12} {:<28} → {what}", r.id, r.relation.name());
                    }
                }
            }
            Ok(if validation.is_valid() {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            })
        }
        Command::Forms { command } => forms::forms(command),
        Command::E2 {
            command:
                E2Command::Invariance {
                    seed,
                    configurations,
                    from_runs,
                    paper,
                    format,
                },
        } => {
            let forms: Vec<&'static dyn DynForm> = if paper {
                invariance::PAPER_FORMS
                    .iter()
                    .map(|n| registry::form(n).expect("a paper form is registered"))
                    .collect()
            } else {
                registry::forms().to_vec()
            };
            let rows = match &from_runs {
                None => invariance::run(&forms, seed, configurations),
                Some(dir) => {
                    let recorded = invariance::recorded_in(dir).or_else(usage)?;
                    if recorded.is_empty() {
                        return usage(format!("no configurations.json below {}", dir.display()));
                    }
                    invariance::from_runs(&forms, &recorded, configurations, seed).or_else(usage)?
                }
            };
            if format == Format::Json {
                print_json(&rows);
            } else {
                let body: Vec<Vec<String>> = rows
                    .iter()
                    .map(|r| {
                        vec![
                            r.form.clone(),
                            sci(r.i_max),
                            sci(r.n_max),
                            sci(r.e_fd_max),
                            sci(r.e_curvature_max),
                            if r.rank.0 == r.rank.1 {
                                r.rank.0.to_string()
                            } else {
                                format!("{}..{}", r.rank.0, r.rank.1)
                            },
                            r.registered.to_string(),
                            format!("{:.2e}", r.observable_min),
                            if r.pass { "pass" } else { "FAIL" }.into(),
                        ]
                    })
                    .collect();
                match &from_runs {
                    None => out!(
                        "E2 invariance: {configurations} seeded configurations per form (seed {seed}); probes 20 mm / 0.1 rad, FD step 1e-5, rank cutoff 1e-8"
                    ),
                    Some(dir) => out!(
                        "E2 invariance: up to {configurations} configurations per form recorded in the executions below {}; probes 20 mm / 0.1 rad, FD step 1e-5, rank cutoff 1e-8; forms no execution used are left out",
                        dir.display()
                    ),
                }
                out!(
                    "{}",
                    render(
                        &[
                            "form",
                            "I_max",
                            "N_max",
                            "E_FD,max",
                            "E_h,max",
                            "rank",
                            "registered",
                            "relevant min",
                            "result"
                        ],
                        &body
                    )
                );
                out!(
                    "† structural zero (coordinate absent from the task map). Thresholds: I, N ≤ 1e-8; E ≤ 1e-6; relevant probes > 1e-6."
                );
            }
            Ok(if rows.iter().all(|r| r.pass) {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            })
        }
        Command::E2 {
            command:
                E2Command::Composition {
                    seed,
                    configurations,
                    format,
                },
        } => {
            let rows = composition::run(seed, configurations);
            if format == Format::Json {
                print_json(&rows);
            } else {
                let body: Vec<Vec<String>> = rows
                    .iter()
                    .map(|r| {
                        let per_tol = r
                            .measured
                            .iter()
                            .map(|(t, a, b)| format!("{a}/{b}@{t:.0e}"))
                            .collect::<Vec<_>>()
                            .join(" ");
                        vec![
                            r.name.clone(),
                            format!("{}/{}", r.expected.0, r.expected.1),
                            per_tol,
                            sci(r.kernel_residual),
                            sci(r.progress_null_response),
                            match r.contact_probes {
                                Some((a, b)) => format!(
                                    "feasible {}, opposite {}",
                                    if a { "accepted" } else { "REFUSED" },
                                    if b { "rejected" } else { "ACCEPTED" }
                                ),
                                None => "-".into(),
                            },
                            if r.pass { "pass" } else { "FAIL" }.into(),
                        ]
                    })
                    .collect();
                out!(
                    "E2 composition: {configurations} near-satisfied configurations each (seed {seed}); Jacobians moved to one body anchor"
                );
                out!(
                    "{}",
                    render(
                        &[
                            "composition",
                            "expected",
                            "rank/null at tolerance",
                            "kernel residual",
                            "progress |Jv|",
                            "contact probes",
                            "result"
                        ],
                        &body
                    )
                );
            }
            Ok(if rows.iter().all(|r| r.pass) {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            })
        }
        Command::Bench {
            command: BenchCommand::Sim { format },
        } => {
            let catalog = load_scene("stacking")?;
            let xml = std::fs::read_to_string(crate::scenes_dir().join("stacking.xml"))
                .or_else(|e| usage(format!("stacking.xml: {e}")))?;
            let text = std::fs::read_to_string(
                std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join("../examples/stacking.topology.json"),
            )
            .or_else(|e| usage(format!("stacking topology: {e}")))?;
            let typed = runtime::validate::validate_str(&text, &catalog)
                .or_else(usage)?
                .typed
                .ok_or_else(|| UsageError("the stacking example does not validate".into()))?;
            let options = crate::run::RunOptions {
                video: false,
                ..Default::default()
            };
            let report = crate::run::run(&typed, &catalog, &xml, &options, None)
                .or_else(|e| usage(e.to_string()))?;
            let t = report.timing;
            let ratio = report.duration / t.total;
            let row = json!({
                "simulated_s": report.duration,
                "wall_s": t.total,
                "real_time_factor": ratio,
                "share": {"physics": t.physics / t.total, "control": t.control / t.total, "logging": t.logging / t.total, "other": 1.0 - (t.physics + t.control + t.logging) / t.total},
                "success": report.success,
            });
            if format == Format::Json {
                print_json(&row);
            } else {
                out!(
                    "stacking, rendering off: {:.2} s simulated in {:.3} s wall = {ratio:.0}x real time (target ≥ 100x)",
                    report.duration,
                    t.total
                );
                out!(
                    "physics {:.0} %, control {:.0} %, logging {:.0} %, other {:.0} %",
                    100.0 * t.physics / t.total,
                    100.0 * t.control / t.total,
                    100.0 * t.logging / t.total,
                    100.0 * (1.0 - (t.physics + t.control + t.logging) / t.total)
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench {
            command: BenchCommand::Step { quick, format },
        } => {
            let rows = crate::bench::run_step(quick);
            if format == Format::Json {
                print_json(&rows);
            } else {
                let body: Vec<Vec<String>> = rows
                    .iter()
                    .map(|r| {
                        vec![
                            r.case.clone(),
                            format!("{:.0}", r.median_ns),
                            r.target_ns.map_or("-".into(), |t| format!("≤ {t:.0}")),
                            r.target_ns.map_or("-".into(), |t| {
                                if r.median_ns <= t {
                                    "yes".into()
                                } else {
                                    "no".into()
                                }
                            }),
                        ]
                    })
                    .collect();
                out!(
                    "median ns per call on the Rust Panda (joint limits, damping, posture and 20 collision spheres in every step)"
                );
                out!(
                    "{}",
                    render(&["case", "median ns", "target", "meets"], &body)
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench {
            command: BenchCommand::Forms { quick, format },
        } => {
            let rows = crate::bench::run(quick);
            if format == Format::Json {
                print_json(&rows);
            } else {
                let body: Vec<Vec<String>> = rows
                    .iter()
                    .map(|r| {
                        vec![
                            r.form.clone(),
                            format!("{:.1}", r.generated_ns),
                            format!("{:.0}", r.reference_ns),
                            format!("{:.0}", r.finite_difference_ns),
                            format!("{:.0}x", r.reference_ratio),
                            format!("{:.1}x", r.fd_ratio),
                            r.ops.to_string(),
                            if r.meets_targets { "yes" } else { "no" }.into(),
                        ]
                    })
                    .collect();
                out!(
                    "median ns per call of value + both Jacobians + curvature (targets: ≤ {} ns, ≥ {}x the reference)",
                    crate::bench::TARGET_NS,
                    crate::bench::TARGET_RATIO
                );
                out!(
                    "{}",
                    render(
                        &[
                            "form",
                            "generated",
                            "reference",
                            "finite diff",
                            "ref/gen",
                            "fd/gen",
                            "ops",
                            "targets"
                        ],
                        &body
                    )
                );
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
