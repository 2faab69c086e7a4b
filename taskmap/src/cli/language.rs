//! `taskmap plan`, `taskmap e1 run|score` and `taskmap mcp`: the language interface.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::{Args, Subcommand};
use planner::client::{ChatModel, Endpoint, HttpModel};
use planner::e1::score::{ErrorClass, score_log};
use planner::e1::suite::Suite;
use planner::e1::summary::summarize;
use planner::log::{CallLog, Replay};
use planner::plan::{PlanOptions, plan};
use planner::prompt::Condition;
use serde_json::json;

use super::{Format, UsageError, load_scene, print_json, usage};
use crate::table::render;

pub(super) fn condition(text: &str) -> Result<Condition, String> {
    Condition::parse(text).ok_or_else(|| format!("`{text}` is not a condition: use R or G"))
}

/// Where the model is: flags, then `TASKMAP_LLM_*` variables.
#[derive(Args, Debug)]
pub struct ModelArgs {
    /// Model name (default: $TASKMAP_LLM_MODEL). The key is read from $TASKMAP_LLM_API_KEY
    /// or $OPENAI_API_KEY.
    #[arg(long)]
    model: Option<String>,
    /// OpenAI-compatible base URL up to /v1 (default: $TASKMAP_LLM_BASE_URL, else OpenAI).
    #[arg(long)]
    endpoint: Option<String>,
    /// Response-time limit per call (s).
    #[arg(long, default_value_t = 180)]
    timeout: u64,
}

impl ModelArgs {
    fn client(&self) -> Result<HttpModel, UsageError> {
        let mut e = Endpoint::from_env(self.endpoint.clone(), self.model.clone()).or_else(usage)?;
        if self.timeout == 0 {
            return usage("--timeout must be at least 1 s");
        }
        e.timeout = Duration::from_secs(self.timeout);
        Ok(HttpModel::new(e))
    }
}

/// `taskmap plan`.
#[derive(Args, Debug)]
pub struct PlanArgs {
    /// The instruction, e.g. "Stack the red block on the yellow block".
    instruction: String,
    /// Scene name or catalog path.
    #[arg(long)]
    scene: String,
    /// Interface condition: R (relation level) or G (geometry explicit).
    #[arg(long, default_value = "R", value_parser = condition)]
    condition: Condition,
    /// Write the validated topology here (without G's geometry, ready for `taskmap run`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Execute the validated topology in MuJoCo.
    #[arg(long)]
    run: bool,
    #[command(flatten)]
    model: ModelArgs,
    /// Repair rounds allowed after the first reply.
    #[arg(long, default_value_t = 2)]
    repair: u32,
    /// JSONL log every call is appended to.
    #[arg(long, default_value = "out/plan/calls.jsonl")]
    log: PathBuf,
    /// Answer from this log instead of an endpoint (offline).
    #[arg(long)]
    replay: Option<PathBuf>,
    /// Seed of the objects' initial poses, with --run.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output directory of the run, with --run.
    #[arg(long, default_value = "out/plan/run")]
    run_out: PathBuf,
    /// The robot of the run, with --run.
    #[command(flatten)]
    robot: super::RobotArg,
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
}

/// The paper's response-time limit for E1 (s).
const E1_LIMIT: f64 = 180.0;

/// `taskmap e1 …`.
#[derive(Subcommand, Debug)]
pub enum E1Command {
    /// Makes the 120 isolated calls (60 items × R, G; no repair), resuming from the log; with
    /// a shard, only its share (`taskmap merge` combines the shards' logs).
    Run {
        #[command(flatten)]
        model: ModelArgs,
        /// Concurrent calls.
        #[arg(long, default_value_t = 4)]
        jobs: usize,
        /// The call log (appended to; settled calls are skipped). Default:
        /// out/e1/calls.jsonl; needed with a shard.
        #[arg(long)]
        log: Option<PathBuf>,
        #[command(flatten)]
        shard: super::shard::ShardSelect,
    },
    /// Scores a log: the paper's Table II and the error breakdown.
    Score {
        /// The call log.
        log: PathBuf,
        /// Response-time limit (s).
        #[arg(long, default_value_t = E1_LIMIT)]
        limit: f64,
        /// Also list every error.
        #[arg(long)]
        details: bool,
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
}

/// Runs `taskmap plan`.
pub fn plan_command(a: PlanArgs) -> Result<ExitCode, UsageError> {
    let catalog = load_scene(&a.scene, &a.robot.name)?;
    let xml = if a.run {
        Some(super::scene_xml(&catalog)?)
    } else {
        None
    };
    let replayed;
    let live;
    let (model, log): (&dyn ChatModel, Option<CallLog>) = match &a.replay {
        Some(path) => {
            replayed = Replay::new(planner::log::read(path).or_else(|e| usage(e.to_string()))?);
            (&replayed, None)
        }
        None => {
            live = a.model.client()?;
            let log = CallLog::append_to(&a.log)
                .or_else(|e| usage(format!("cannot open the log {}: {e}", a.log.display())))?;
            (&live, Some(log))
        }
    };
    let options = PlanOptions {
        condition: a.condition,
        repair_rounds: a.repair,
        executable: a.run,
    };
    let planned = plan(model, &catalog, &a.instruction, options, log.as_ref());
    let checked = planned.checked.as_ref();
    let topology = planned.typed().and(checked.and_then(|c| c.plain.clone()));
    if let (Some(t), Some(path)) = (&topology, &a.out) {
        let text = serde_json::to_string_pretty(t).expect("JSON");
        std::fs::write(path, text + "\n")
            .or_else(|e| usage(format!("cannot write {}: {e}", path.display())))?;
    }
    let report = match (&topology, &xml) {
        (Some(_), Some(xml)) => {
            let typed = planned.typed().expect("a topology is only kept when typed");
            let options = sim::session::RunOptions {
                seed: a.seed,
                robot: a.robot.name.clone(),
                ..Default::default()
            };
            let shown = a.format != Format::Json;
            Some(
                super::run::execute(typed, &catalog, xml, &options, &a.run_out, shown)
                    .or_else(|e| usage(e.to_string()))?,
            )
        }
        _ => None,
    };
    let diagnostics = checked.map(|c| c.diagnostics.clone()).unwrap_or_default();
    if a.format == Format::Json {
        print_json(&json!({
            "valid": topology.is_some(),
            "rounds": planned.rounds,
            "error": planned.error.as_ref().map(|e| e.to_string()),
            "diagnostics": diagnostics,
            "topology": topology,
            "calls": planned.calls.iter().map(|c| json!({"key": c.key, "outcome": c.outcome(), "latency": c.latency, "attempts": c.attempts, "structured": c.structured})).collect::<Vec<_>>(),
            "run": report.as_ref().map(|r| json!({"success": r.success, "verdict": r.verdict, "duration": r.duration, "out": a.run_out, "failure": r.failure})),
        }));
    } else {
        for c in &planned.calls {
            out!(
                "call {}: {} in {:.1} s ({} attempt{}, {})",
                c.key,
                c.outcome(),
                c.latency,
                c.attempts,
                if c.attempts == 1 { "" } else { "s" },
                if c.structured {
                    "schema enforced"
                } else {
                    "JSON extracted from text"
                }
            );
        }
        for d in &diagnostics {
            out!("{d}");
        }
        match (&planned.error, &topology) {
            (Some(e), _) => out!("no topology: {e}"),
            (None, None) => out!("no valid topology after {} repair round(s)", planned.rounds),
            (None, Some(t)) => {
                out!("valid topology after {} repair round(s)", planned.rounds);
                match &a.out {
                    Some(p) => out!("written to {}", p.display()),
                    None => out!("{}", serde_json::to_string_pretty(t).expect("JSON")),
                }
            }
        }
        if let Some(r) = &report {
            out!("{}", sim::report::render(r, &a.run_out));
        }
    }
    let ok = topology.is_some() && report.as_ref().is_none_or(|r| r.success);
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// Runs `taskmap e1 …`.
pub fn e1_command(command: E1Command) -> Result<ExitCode, UsageError> {
    let suite = Suite::shipped().or_else(|e| usage(e.to_string()))?;
    let names: Vec<&str> = relations::registry::forms()
        .iter()
        .map(|f| f.info().name)
        .collect();
    let (missing, unknown) = suite.profile_coverage(&names);
    if !unknown.is_empty() {
        return usage(format!(
            "the E1 suite's G profiles name forms that are not registered: {}",
            unknown.join(", ")
        ));
    }
    if !missing.is_empty() {
        eprintln!(
            "note: G has no geometric profile for {} (no E1 item can use them under G)",
            missing.join(", ")
        );
    }
    match command {
        E1Command::Run {
            model,
            jobs,
            log,
            shard,
        } => e1_run(&suite, &model, jobs, log, &shard),
        E1Command::Score {
            log,
            limit,
            details,
            format,
        } => e1_score(&suite, &log, limit, details, format),
    }
}

/// `taskmap e1 run`: the calls the log does not hold yet (of this shard's share).
fn e1_run(
    suite: &Suite,
    model: &ModelArgs,
    jobs: usize,
    log: Option<PathBuf>,
    shard: &super::shard::ShardSelect,
) -> Result<ExitCode, UsageError> {
    let (shard, source) = shard.resolve()?;
    let log = match log {
        Some(log) => log,
        None if shard.is_whole() => PathBuf::from("out/e1/calls.jsonl"),
        None => {
            return usage(format!(
                "shard {shard} (from {source}) needs --log FILE of its own, e.g. out/e1/calls-{}.jsonl",
                shard.index
            ));
        }
    };
    let client = model.client()?;
    let done = if log.exists() {
        planner::log::read(&log).or_else(|e| usage(e.to_string()))?
    } else {
        Vec::new()
    };
    let pending = planner::e1::pending(suite, &done, &|n| shard.owns(n));
    let writer = CallLog::append_to(&log)
        .or_else(|e| usage(format!("cannot open the log {}: {e}", log.display())))?;
    let bar = indicatif::ProgressBar::new(pending.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} calls, {elapsed} ({msg})")
            .expect("a valid template"),
    );
    // E1 asks what a model writes for the scenes as the paper ran them: on the Panda.
    let load = |scene: &str| load_scene(scene, robots::DEFAULT).map_err(|e| e.0);
    let on_done = |r: &planner::log::CallRecord| {
        bar.set_message(format!("{} {}", r.key, r.outcome()));
        bar.inc(1);
    };
    planner::e1::run(&client, &pending, &load, &writer, jobs, &on_done).or_else(usage)?;
    bar.finish();
    let owned = (0..2 * suite.items.len())
        .filter(|&n| shard.owns(n))
        .count();
    if shard.is_whole() {
        out!(
            "{} calls made ({} already settled in the log); score with `taskmap e1 score {}`",
            pending.len(),
            owned - pending.len(),
            log.display()
        );
    } else {
        out!(
            "e1 run, shard {shard}: {} calls made ({} of its {owned} already settled in {}); `taskmap merge` the shards' logs for the table",
            pending.len(),
            owned - pending.len(),
            log.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `taskmap merge` of E1 shards' logs: `e1 score`'s tables of them all.
pub(super) fn e1_merge(files: &[PathBuf], format: Format) -> Result<ExitCode, UsageError> {
    let suite = Suite::shipped().or_else(|e| usage(e.to_string()))?;
    let logs = files
        .iter()
        .map(|f| {
            let records = planner::log::read(f).or_else(|e| usage(e.to_string()))?;
            Ok((f.display().to_string(), records))
        })
        .collect::<Result<Vec<_>, UsageError>>()?;
    let records = planner::e1::gather(&suite, logs).or_else(usage)?;
    e1_tables(&suite, &records, E1_LIMIT, false, format)
}

/// `taskmap e1 score`: the paper's E1 tables from a log.
fn e1_score(
    suite: &Suite,
    log: &std::path::Path,
    limit: f64,
    details: bool,
    format: Format,
) -> Result<ExitCode, UsageError> {
    let records = planner::log::read(log).or_else(|e| usage(e.to_string()))?;
    e1_tables(suite, &records, limit, details, format)
}

/// E1's tables from call records.
fn e1_tables(
    suite: &Suite,
    records: &[planner::log::CallRecord],
    limit: f64,
    details: bool,
    format: Format,
) -> Result<ExitCode, UsageError> {
    let scores = score_log(suite, records, limit);
    let summary = summarize(&scores);
    if format == Format::Json {
        print_json(&json!({"summary": summary, "items": scores}));
        return Ok(ExitCode::SUCCESS);
    }
    let n = |m: &std::collections::BTreeMap<&str, usize>, c: &str| {
        format!(
            "{}/{}",
            m.get(c).copied().unwrap_or(0),
            summary.scheduled[c]
        )
    };
    out!(
        "E1: paired relation-interface results (N = {} per condition); — is delegated to the compiler",
        summary.scheduled["R"]
    );
    out!(
        "{}",
        render(
            &["Outcome", "R", "G"],
            &[
                vec![
                    "Schema-valid response within time".into(),
                    n(&summary.schema_valid, "R"),
                    n(&summary.schema_valid, "G")
                ],
                vec![
                    "Exact shared semantic content".into(),
                    n(&summary.shared_exact, "R"),
                    n(&summary.shared_exact, "G")
                ],
                vec![
                    "Exact geometric specification".into(),
                    "—".into(),
                    format!("{}/{}", summary.geometric_exact, summary.scheduled["G"])
                ],
                vec![
                    "Critical interface error".into(),
                    n(&summary.critical, "R"),
                    n(&summary.critical, "G")
                ],
            ],
        )
    );
    out!();
    out!("Primary errors");
    let rows: Vec<Vec<String>> = ErrorClass::ALL
        .iter()
        .map(|c| {
            let count = |cond: &str| {
                summary.primary[cond]
                    .get(c)
                    .copied()
                    .unwrap_or(0)
                    .to_string()
            };
            vec![c.label().to_string(), count("R"), count("G")]
        })
        .collect();
    out!("{}", render(&["class", "R", "G"], &rows));
    out!();
    out!("Critical errors by category");
    let rows: Vec<Vec<String>> = suite
        .categories
        .iter()
        .map(|cat| {
            let items = suite.items.iter().filter(|i| &i.category == cat).count();
            let by = summary.by_category.get(cat);
            let count = |cond: &str| {
                format!(
                    "{}/{items}",
                    by.and_then(|b| b.get(cond)).copied().unwrap_or(0)
                )
            };
            vec![cat.clone(), count("R"), count("G")]
        })
        .collect();
    out!("{}", render(&["category", "R", "G"], &rows));
    if details {
        out!();
        for s in scores.iter().filter(|s| s.critical()) {
            for f in &s.findings {
                out!(
                    "{} {}: [{}] {}",
                    s.item,
                    s.condition.name(),
                    f.class.label(),
                    f.detail
                );
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
