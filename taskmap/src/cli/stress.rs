//! `taskmap stress`: success under faults, per family, fault and magnitude, with Wilson 95 %
//! intervals, in parallel.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use experiments::stress::{Row, Stress};
use rayon::prelude::*;
use serde_json::json;

use super::{Format, UsageError, print_json, usage};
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
    /// friction:FACTOR.
    #[arg(long = "fault", value_name = "SPEC", required = true)]
    faults: Vec<String>,
    /// Run every fault at each of these magnitudes instead of its own (newtons for push,
    /// metres for nudge, millimetres for noise, the factor for mass and friction).
    #[arg(long, value_delimiter = ',', value_name = "A,B,…")]
    magnitudes: Option<Vec<String>>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Draw success against magnitude here.
    #[arg(long)]
    plot: Option<PathBuf>,
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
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
            s.parse::<sim::fault::Fault>()
                .or_else(|e| usage(format!("--fault: {e}")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let magnitudes = magnitudes(a.magnitudes.as_deref())?;
    let stress = Stress::new(
        &super::repository(),
        &a.family,
        (&faults, magnitudes.as_deref()),
        a.seeds,
    )
    .or_else(|e| usage(e.to_string()))?;
    let pool = super::ablation::pool(a.jobs)?;
    let items = stress.items();
    let bar = super::ablation::bar(a.format, items.len() as u64);
    let started = std::time::Instant::now();
    let outcomes: Vec<_> = pool.install(|| {
        items
            .par_iter()
            .map(|item| {
                let o = stress.run(item);
                bar.inc(1);
                o
            })
            .collect()
    });
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let rows = stress.rows(&outcomes);
    super::write_plot(a.plot, |p| experiments::plot::stress(&rows, p))?;
    if a.format == Format::Json {
        print_json(
            &json!({"rows": rows, "wall_seconds": wall, "workers": pool.current_num_threads()}),
        );
    } else {
        print_table(&rows);
        out!(
            "{} runs on {} workers in {wall:.1} s wall",
            outcomes.len(),
            pool.current_num_threads()
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn optional(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.digits$}"))
}

/// The table of rows, then each failed seed's reason.
pub(crate) fn print_table(rows: &[Row]) {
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
                format!("{:.1}", r.wall_seconds),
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
                "wall s"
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
