//! `taskmap ablate lock` (Table IV's closed-loop columns) and `taskmap e3` (prompt-conditioned
//! relation selection in nut insertion).

use std::process::ExitCode;

use clap::{Args, Subcommand};
use serde_json::json;

use super::{Format, UsageError, print_json, usage};
use crate::table::render;
use experiments::ablation::{
    CompositionRow, Compositions, Condition, ItemResult, LOCK_EFFECT, Params, RELATION_BOUND, SWEEP,
};
use experiments::shard::lines::Lines;

use super::shard::{ShardArgs, Timing};

/// `taskmap ablate`.
#[derive(Subcommand, Debug)]
pub enum AblateCommand {
    /// The coordinate-lock ablation: Align–insert, Align–traverse and Directional
    /// alignment–progress under the relation and the lock condition with matched seeds. Exit 1
    /// when the lock effect is not reproduced.
    Lock(LockArgs),
}

/// `taskmap ablate lock`.
#[derive(Args, Debug)]
pub struct LockArgs {
    /// Seeds per composition and condition.
    #[arg(long, default_value_t = 5)]
    seeds: u64,
    /// Worker threads (default: one per core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Write each run's report under DIR/SCENE/CONDITION/seedN.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Draw each trial's terminal progress error here (default: DIR/ablation.png with --out).
    #[arg(long)]
    plot: Option<std::path::PathBuf>,
    #[command(flatten)]
    timestep: super::TimestepArg,
    #[command(flatten)]
    robot: super::RobotArg,
    #[command(flatten)]
    shard: ShardArgs,
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
}

fn spread(s: &experiments::ablation::Spread, digits: usize) -> String {
    format!(
        "{:.d$} [{:.d$}, {:.d$}]",
        s.median,
        s.min,
        s.max,
        d = digits
    )
}

pub(crate) fn lock_command(args: AblateCommand) -> Result<ExitCode, UsageError> {
    let AblateCommand::Lock(a) = args;
    if a.seeds == 0 {
        return usage("--seeds must be at least 1");
    }
    let params = Params {
        seeds: a.seeds,
        timestep: a.timestep.step,
        robot: a.robot.name,
    };
    a.shard.whole_only("--plot", a.plot.is_some())?;
    let keys = params.keys();
    let run = a.shard.open(SWEEP, &params, keys.clone())?;
    let compositions = Compositions::load(&super::repository(), &params.robot);
    let item =
        |i: usize| experiments::ablation::run_item(&compositions, &params, i, a.out.as_deref());
    let lines = a.shard.lines.as_deref();
    let ran = super::shard::execute(run, (SWEEP, &keys), (a.jobs, lines, a.format), &item)?;
    let Some((results, timing)) = ran else {
        return Ok(ExitCode::SUCCESS);
    };
    let rows = experiments::ablation::assemble(&params, &results);
    let plot = super::plot_path(a.plot, a.out.as_deref(), "ablation");
    show(&params, &rows, plot, a.format, &timing)
}

/// `taskmap merge` of `ablate lock` shards: the table of the whole sweep.
pub(super) fn merged(
    lines: &Lines,
    plot: Option<std::path::PathBuf>,
    format: Format,
) -> Result<ExitCode, UsageError> {
    let m = lines
        .merge::<Params, ItemResult>(Params::keys)
        .or_else(usage)?;
    let rows = experiments::ablation::assemble(&m.params, &m.results);
    let timing = Timing::merged(&m);
    show(&m.params, &rows, plot, format, &timing)
}

/// Draws and prints Table IV's closed-loop columns; exit 1 unless the lock effect is
/// reproduced.
fn show(
    params: &Params,
    rows: &[CompositionRow],
    plot: Option<std::path::PathBuf>,
    format: Format,
    timing: &Timing,
) -> Result<ExitCode, UsageError> {
    let reproduced = rows.iter().all(CompositionRow::reproduces);
    super::write_plot(plot, |p| experiments::plot::ablation(rows, p))?;
    if format == Format::Json {
        let mut v = serde_json::Map::new();
        v.insert("rows".into(), json!(rows));
        v.insert("reproduced".into(), json!(reproduced));
        timing.add_to(&mut v);
        print_json(&v);
    } else {
        print_table(params.seeds, rows);
        println!(
            "{} runs {}; the effect holds when every relation trial completes within {RELATION_BOUND} mm and each lock median is ≥ {LOCK_EFFECT} mm worse: {}",
            experiments::ablation::runs(params.seeds),
            timing.phrase(),
            if reproduced { "yes" } else { "no" }
        );
    }
    Ok(if reproduced {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn print_table(seeds: u64, rows: &[CompositionRow]) {
    let mut table = Vec::new();
    for r in rows {
        if let Some(why) = &r.skipped {
            table.push(vec![r.name.clone(), "not run".into(), why.clone()]);
            continue;
        }
        for c in &r.conditions {
            let retained = c
                .retained
                .iter()
                .map(|(label, s)| format!("{label} {}", spread(s, 2)))
                .collect::<Vec<_>>()
                .join("; ");
            table.push(vec![
                if c.condition == Condition::Relation {
                    r.name.clone()
                } else {
                    String::new()
                },
                format!("{:?}", c.condition).to_lowercase(),
                spread(&c.progress_error, 2),
                format!("{}/{}", c.completed, c.trials),
                format!("{}/{}", c.succeeded, c.trials),
                retained,
                c.cosine
                    .as_ref()
                    .map_or_else(|| "—".into(), |s| spread(s, 3)),
            ]);
        }
    }
    println!(
        "Table IV (closed loop): coordinate-lock ablation, {seeds} matched seeds per condition"
    );
    println!(
        "{}",
        render(
            &[
                "composition",
                "condition",
                "terminal progress error (mm) median [min, max]",
                "phase completed",
                "verdict success",
                "retained relation error median [min, max]",
                "cos(lock, progress)",
            ],
            &table
        )
    );
    for r in rows.iter().filter(|r| r.skipped.is_none()) {
        println!(
            "{}: lock − relation median = {:+.2} mm{}",
            r.name,
            r.increase,
            if r.reproduces() {
                ""
            } else {
                "  (effect NOT reproduced)"
            }
        );
        for t in r.trials.iter().filter(|t| t.error.is_some()) {
            println!(
                "  {:?} seed {}: {}",
                t.condition,
                t.seed,
                t.error.as_deref().unwrap_or_default()
            );
        }
    }
}
