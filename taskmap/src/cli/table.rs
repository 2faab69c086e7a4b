//! `taskmap table reuse`: Table V, every task family's example topology in its scene over
//! several seeds, in parallel, or a shard of them (`--shard I/N --lines FILE`).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};
use experiments::reuse::{FAMILIES, Families, ItemResult, Params, Row};

use super::shard::Timing;
use super::sweep::{Sweep, SweepArgs};
use super::{Format, UsageError, usage};
use crate::table::render;

/// `taskmap table` commands.
#[derive(Subcommand, Debug)]
pub enum TableCommand {
    /// Table V: every task family's example topology in MuJoCo for several seeds, in parallel;
    /// the primitives and relations each used and its successes by the verdict.
    Reuse(ReuseArgs),
}

/// `taskmap table reuse` arguments.
#[derive(Args, Debug)]
pub struct ReuseArgs {
    /// Seeds per family.
    #[arg(long, default_value_t = 5)]
    seeds: u64,
    /// Only these families (comma-separated; the table keeps Table V's order).
    #[arg(long, value_delimiter = ',', value_name = "A,B")]
    families: Vec<String>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Write each run's report and plot under DIR/FAMILY/seedN.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also render each run's video (slow).
    #[arg(long)]
    video: bool,
    /// Draw the verdict per family and seed here (default: DIR/reuse.png with --out).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// What the robot collides with: the fitted primitives, or Franka's collision meshes.
    #[arg(long, value_enum, default_value = "primitives")]
    collision: CollisionArg,
    #[command(flatten)]
    sweep: SweepArgs,
}

/// `--collision`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum CollisionArg {
    /// Capsules and boxes fitted to the links.
    Primitives,
    /// Franka's collision meshes (robosuite's), installed by scripts/setup.sh.
    Meshes,
}

/// `taskmap table …`.
pub(super) fn command(command: TableCommand) -> Result<ExitCode, UsageError> {
    match command {
        TableCommand::Reuse(a) => reuse(a),
    }
}

/// `--families`, checked, in Table V's order; every family when none is named.
fn families(asked: &[String]) -> Result<Vec<String>, UsageError> {
    if let Some(f) = asked.iter().find(|f| !FAMILIES.contains(&f.as_str())) {
        return usage(format!(
            "--families: no family `{f}` (families: {})",
            FAMILIES.join(", ")
        ));
    }
    Ok(FAMILIES
        .iter()
        .filter(|f| asked.is_empty() || asked.iter().any(|a| a == *f))
        .map(|f| f.to_string())
        .collect())
}

fn collision(arg: CollisionArg) -> Result<sim::mjcf::Collision, UsageError> {
    match arg {
        CollisionArg::Primitives => Ok(sim::mjcf::Collision::Primitives),
        CollisionArg::Meshes if sim::mjcf::collision_meshes_installed() => {
            Ok(sim::mjcf::Collision::Meshes)
        }
        CollisionArg::Meshes => usage(format!(
            "--collision meshes: the meshes are not installed in {} (scripts/setup.sh installs them)",
            sim::mjcf::meshes_dir().display()
        )),
    }
}

fn reuse(a: ReuseArgs) -> Result<ExitCode, UsageError> {
    if a.seeds == 0 {
        return usage("--seeds must be at least 1");
    }
    let params = Params {
        families: families(&a.families)?,
        seeds: a.seeds,
        collision: collision(a.collision)?,
        timestep: a.sweep.timestep.step,
        robot: a.sweep.robot.name.clone(),
    };
    let reuse = Reuse {
        families: Families::load(&super::repository(), &params.families, &params.robot),
        params,
        out: a.out,
        video: a.video,
    };
    super::sweep::run(&reuse, &a.sweep, a.jobs, a.plot)
}

/// Table V's sweep, its families loaded.
pub(super) struct Reuse {
    params: Params,
    families: Families,
    /// Where each run's report, plot (and video) go.
    out: Option<PathBuf>,
    video: bool,
}

impl Sweep for Reuse {
    const NAME: &'static str = "table reuse";
    type Params = Params;
    type Result = ItemResult;
    type Row = Row;

    fn keys(params: &Params) -> Vec<String> {
        params.keys()
    }

    fn params(&self) -> &Params {
        &self.params
    }

    fn run_item(&self, i: usize) -> ItemResult {
        let out = (self.out.as_deref(), self.video);
        experiments::reuse::run_item(&self.families, &self.params, i, out)
    }

    fn assemble(params: &Params, results: &[ItemResult]) -> Vec<Row> {
        experiments::reuse::assemble(params, results)
    }

    fn default_plot(&self) -> Option<PathBuf> {
        super::plot_path(None, self.out.as_deref(), "reuse")
    }

    /// Draws and prints Table V; exit 1 unless every family ran and every seed succeeded.
    fn show(
        _: &Params,
        rows: &[Row],
        plot: Option<PathBuf>,
        format: Format,
        timing: &Timing,
    ) -> Result<ExitCode, UsageError> {
        super::write_plot(plot, |p| experiments::plot::reuse(rows, p))?;
        if format == Format::Json {
            timing.print_rows(&rows);
        } else {
            print_table(rows);
            out!(
                "{} runs {}",
                rows.iter().map(|r| r.outcomes.len()).sum::<usize>(),
                timing.phrase()
            );
        }
        let all = rows
            .iter()
            .all(|r| r.skipped.is_none() && r.successes == r.seeds);
        Ok(if all {
            ExitCode::SUCCESS
        } else {
            ExitCode::FAILURE
        })
    }
}

fn print_table(rows: &[Row]) {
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
    for r in rows {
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
}
