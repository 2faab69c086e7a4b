//! `taskmap stress`: success under faults, per family, fault and magnitude, with Wilson 95 %
//! intervals, in parallel, or a shard of it (`--shard I/N --lines FILE`).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use experiments::stress::{Outcome, Params, Row};

use super::shard::Timing;
use super::sweep::{Sweep, SweepArgs};
use super::{Format, UsageError, usage};
use crate::table::render;

/// `taskmap stress` arguments.
#[derive(Args, Debug)]
pub struct StressArgs {
    /// A family of Table V (`stacking`, …) or `all`.
    family: String,
    /// Seeds per family, fault and magnitude.
    #[arg(long, default_value_t = 20)]
    seeds: u64,
    /// A fault (repeatable; each is its own condition): drop@PHASE,
    /// nudge:ENTITY:METRES@SECONDS, push:NEWTONS@SECONDS, noise:MM,DEG, mass:ENTITY:FACTOR,
    /// friction:FACTOR, table:METRES (ENTITY `HELD`: whatever the topology holds).
    #[arg(long = "fault", value_name = "SPEC", required = true)]
    faults: Vec<String>,
    /// Run every fault that has a size at each of these magnitudes instead of its own
    /// (newtons for push, metres for nudge and table, millimetres for noise, the factor for
    /// mass and friction); a drop runs once.
    #[arg(long, value_delimiter = ',', value_name = "A,B,…")]
    magnitudes: Option<Vec<String>>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Draw success against magnitude here.
    #[arg(long)]
    plot: Option<PathBuf>,
    #[command(flatten)]
    sweep: SweepArgs,
}

fn magnitudes(texts: Option<&[String]>) -> Result<Option<Vec<f64>>, UsageError> {
    let Some(texts) = texts else {
        return Ok(None);
    };
    texts
        .iter()
        .map(|t| match t.trim().parse::<f64>() {
            Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
            _ => usage(format!("--magnitudes: `{t}` is not a non-negative number")),
        })
        .collect::<Result<Vec<_>, _>>()
        .map(Some)
}

/// `taskmap stress`.
pub(super) fn command(a: StressArgs) -> Result<ExitCode, UsageError> {
    if a.seeds == 0 {
        return usage("--seeds must be at least 1");
    }
    let faults = a
        .faults
        .iter()
        .map(|s| {
            s.parse::<sim::fault_spec::Fault>()
                .or_else(|e| usage(format!("--fault: {e}")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let magnitudes = magnitudes(a.magnitudes.as_deref())?;
    let params = Params {
        timestep: a.sweep.timestep.step,
        robot: a.sweep.robot.name.clone(),
        ..Params::new(&a.family, (&faults, magnitudes.as_deref()), a.seeds)
            .or_else(|e| usage(e.to_string()))?
    };
    let stress = experiments::stress::Stress::new(&super::repository(), &params)
        .or_else(|e| usage(e.to_string()))?;
    super::sweep::run(&Stress { params, stress }, &a.sweep, a.jobs, a.plot)
}

/// A stress sweep, its families loaded and its faults checked.
pub(super) struct Stress {
    params: Params,
    stress: experiments::stress::Stress,
}

impl Sweep for Stress {
    const NAME: &'static str = "stress";
    type Params = Params;
    type Result = Outcome;
    type Row = Row;

    fn keys(params: &Params) -> Vec<String> {
        params.keys()
    }

    fn params(&self) -> &Params {
        &self.params
    }

    fn run_item(&self, i: usize) -> Outcome {
        self.stress.run_item(i)
    }

    fn assemble(params: &Params, outcomes: &[Outcome]) -> Vec<Row> {
        experiments::stress::assemble(params, outcomes)
    }

    /// Failures are what a stress sweep measures: it exits 0 once every run has a result.
    fn show(
        _: &Params,
        rows: &[Row],
        plot: Option<PathBuf>,
        format: Format,
        timing: &Timing,
    ) -> Result<ExitCode, UsageError> {
        super::write_plot(plot, |p| experiments::plot::stress(rows, p))?;
        if format == Format::Json {
            timing.print_rows(&rows);
        } else {
            print_table(rows);
            out!(
                "{} runs {}",
                rows.iter().map(|r| r.runs).sum::<u64>(),
                timing.phrase()
            );
        }
        Ok(ExitCode::SUCCESS)
    }
}

fn optional(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.digits$}"))
}

/// The table of rows, then each failed seed's reason.
fn print_table(rows: &[Row]) {
    let table: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.condition.family.clone(),
                r.condition.fault.clone(),
                format!("{}/{}", r.successes, r.runs),
                format!(
                    "{:.0} % [{:.0}, {:.0}]",
                    100.0 * r.rate,
                    100.0 * r.wilson[0],
                    100.0 * r.wilson[1]
                ),
                format!(
                    "{} mm, {}°",
                    optional(r.median_terminal_mm, 2),
                    optional(r.median_terminal_deg, 2)
                ),
                format!("{} ({} runs)", r.regressions, r.runs_regressed),
            ]
        })
        .collect();
    out!(
        "Stress: success by the verdict under faults, recovery on (Wilson 95 % intervals; terminal errors: the largest clause verified at rest, median over the runs that came to rest)"
    );
    out!(
        "{}",
        render(
            &[
                "family",
                "fault",
                "success",
                "rate [95 %]",
                "median terminal",
                "regressions",
            ],
            &table
        )
    );
    for r in rows {
        for (seed, why) in &r.failures {
            out!(
                "{} {} seed {seed}: {why}",
                r.condition.family,
                r.condition.fault
            );
        }
    }
}
