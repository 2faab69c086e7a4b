//! `taskmap ablate lock`: Table IV's closed-loop columns, in parallel, or a shard of them
//! (`--shard I/N --lines FILE`).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};
use serde_json::json;

use super::{Format, UsageError, print_json, usage};
use crate::table::render;
use experiments::ablation::{
    CompositionRow, Compositions, Condition, ItemResult, LOCK_EFFECT, Params, RELATION_BOUND,
};

use super::shard::Timing;
use super::sweep::{Sweep, SweepArgs};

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
    out: Option<PathBuf>,
    /// Draw each trial's terminal progress error here (default: DIR/ablation.png with --out).
    #[arg(long)]
    plot: Option<PathBuf>,
    #[command(flatten)]
    sweep: SweepArgs,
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
        timestep: a.sweep.timestep.step,
        robot: a.sweep.robot.name.clone(),
    };
    let lock = Lock {
        compositions: Compositions::load(&super::repository(), &params.robot),
        params,
        out: a.out,
    };
    super::sweep::run(&lock, &a.sweep, a.jobs, a.plot)
}

/// The lock ablation, its compositions loaded.
pub(super) struct Lock {
    params: Params,
    compositions: Compositions,
    /// Where each run's report goes.
    out: Option<PathBuf>,
}

impl Sweep for Lock {
    const NAME: &'static str = "ablate lock";
    type Params = Params;
    type Result = ItemResult;
    type Row = CompositionRow;

    fn keys(params: &Params) -> Vec<String> {
        params.keys()
    }

    fn params(&self) -> &Params {
        &self.params
    }

    fn run_item(&self, i: usize) -> ItemResult {
        let out = self.out.as_deref();
        experiments::ablation::run_item(&self.compositions, &self.params, i, out)
    }

    fn assemble(params: &Params, results: &[ItemResult]) -> Vec<CompositionRow> {
        experiments::ablation::assemble(params, results)
    }

    fn default_plot(&self) -> Option<PathBuf> {
        super::plot_path(None, self.out.as_deref(), "ablation")
    }

    /// Draws and prints Table IV's closed-loop columns; exit 1 unless the lock effect is
    /// reproduced.
    fn show(
        params: &Params,
        rows: &[CompositionRow],
        plot: Option<PathBuf>,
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
