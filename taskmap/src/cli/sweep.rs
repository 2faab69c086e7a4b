//! What every sweep command shares: the [`Sweep`] trait a sweep implements, [`run`] (this
//! process's items, on many workers, into the sweep's lines and table) and [`merged`] (the
//! table from shards' lines), so a sweep is its items, its rows and how it prints them, and
//! the rest is here.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use experiments::shard::lines::{Lines, Run};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::json;

use super::shard::{ShardArgs, Timing};
use super::{Format, UsageError, print_json, usage};

/// A sweep that shards: a full, ordered list of items from its parameters, one result per
/// item, and rows assembled from all of them, whether they ran here or came from shards'
/// lines. A value of the type is the sweep loaded to run ([`Sweep::run_item`]); a merge needs
/// only its parameters, so the rest are associated functions.
pub(crate) trait Sweep: Sync {
    /// Its command (`table reuse`): the name its lines carry, by which `taskmap merge` finds
    /// it; lines already written keep it, so it does not change.
    const NAME: &'static str;
    /// What decides its items and their results (not where files go).
    type Params: Serialize + DeserializeOwned;
    /// One item's result, as its line holds it.
    type Result: Serialize + DeserializeOwned + Send;
    /// One row of its table.
    type Row;

    /// The items' keys, in sweep order.
    fn keys(params: &Self::Params) -> Vec<String>;
    /// The parameters it was loaded with.
    fn params(&self) -> &Self::Params;
    /// Runs item `i` of [`Sweep::keys`].
    fn run_item(&self, i: usize) -> Self::Result;
    /// The rows from every item's result, in key order.
    fn assemble(params: &Self::Params, results: &[Self::Result]) -> Vec<Self::Row>;
    /// Draws `rows` into `plot` and prints them; the exit code is the sweep's.
    fn show(
        params: &Self::Params,
        rows: &[Self::Row],
        plot: Option<PathBuf>,
        format: Format,
        timing: &Timing,
    ) -> Result<ExitCode, UsageError>;
    /// Where the whole sweep draws its plot when `--plot` is not given.
    fn default_plot(&self) -> Option<PathBuf> {
        None
    }
}

/// What every sweep command takes after its own arguments: the physics step, the robot,
/// which part of the items to run, and the output's format.
#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    pub timestep: super::TimestepArg,
    #[command(flatten)]
    pub robot: super::RobotArg,
    #[command(flatten)]
    pub shard: ShardArgs,
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
}

/// Runs this process's part of `sweep` on `jobs` workers (one per core by default): the
/// whole sweep prints its table (drawn into `plot`, else its default plot) with its exit
/// code; a part appends its lines and prints what it did.
pub(crate) fn run<S: Sweep>(
    sweep: &S,
    args: &SweepArgs,
    jobs: Option<usize>,
    plot: Option<PathBuf>,
) -> Result<ExitCode, UsageError> {
    let shard = &args.shard;
    shard.whole_only("--plot", plot.is_some())?;
    let params = sweep.params();
    let keys = S::keys(params);
    let mut run = shard.open(S::NAME, params, keys.clone())?;
    let timing = execute(&mut run, &keys, jobs, args.format, &|i| sweep.run_item(i))?;
    let Some(results) = finish(run, S::NAME, shard.lines.as_deref(), args.format) else {
        return Ok(ExitCode::SUCCESS);
    };
    let rows = S::assemble(params, &results);
    let plot = plot.or_else(|| sweep.default_plot());
    S::show(params, &rows, plot, args.format, &timing)
}

/// `taskmap merge` of `S`'s lines: the whole sweep's table, as [`run`] prints it.
pub(crate) fn merged<S: Sweep>(
    lines: &Lines,
    plot: Option<PathBuf>,
    format: Format,
) -> Result<ExitCode, UsageError> {
    let m = lines
        .merge::<S::Params, S::Result>(S::keys)
        .or_else(usage)?;
    let rows = S::assemble(&m.params, &m.results);
    S::show(&m.params, &rows, plot, format, &Timing::merged(&m))
}

/// A sweep as `taskmap merge` finds it: by the name its lines carry.
pub(crate) struct Registered {
    /// [`Sweep::NAME`].
    pub name: &'static str,
    /// [`merged`] for the sweep.
    pub merge: fn(&Lines, Option<PathBuf>, Format) -> Result<ExitCode, UsageError>,
}

/// The registration of `S`.
pub(crate) const fn register<S: Sweep>() -> Registered {
    Registered {
        name: S::NAME,
        merge: merged::<S>,
    }
}

/// Runs the pending items of `run` (keyed by `keys`) on `jobs` workers, `item(i)` each, with
/// a progress bar naming each item as it ends; gives the wall time.
fn execute<R: Serialize + DeserializeOwned + Send>(
    run: &mut Run<R>,
    keys: &[String],
    jobs: Option<usize>,
    format: Format,
    item: &(dyn Fn(usize) -> R + Sync),
) -> Result<Timing, UsageError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .or_else(|e| usage(format!("cannot start {jobs:?} workers: {e}")))?;
    let bar = if format == Format::Json {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(run.pending().len() as u64)
    };
    let started = std::time::Instant::now();
    let shown = |i: usize| {
        let result = item(i);
        bar.set_message(keys[i].clone());
        bar.inc(1);
        result
    };
    pool.install(|| run.execute(&shown)).or_else(usage)?;
    bar.finish_and_clear();
    Ok(Timing::Wall {
        seconds: started.elapsed().as_secs_f64(),
        workers: pool.current_num_threads(),
    })
}

/// The results of every item when the run is the whole sweep; otherwise prints what this
/// shard did (its lines hold its results) and gives none.
fn finish<R: Serialize + DeserializeOwned + Send>(
    run: Run<R>,
    sweep: &str,
    lines: Option<&std::path::Path>,
    format: Format,
) -> Option<Vec<R>> {
    let (shard, owned, ran, resumed) = (run.shard(), run.owned(), run.ran(), run.resumed());
    if shard.is_whole() {
        return run.whole();
    }
    let lines = lines.map_or_else(String::new, |p| p.display().to_string());
    if format == Format::Json {
        print_json(&json!({
            "sweep": sweep, "shard": shard.to_string(), "items": owned, "ran": ran,
            "resumed": resumed, "lines": lines,
        }));
    } else {
        out!(
            "{sweep}, shard {shard}: {owned} items, {ran} run now, {resumed} already in {lines}; `taskmap merge` the shards' files for the table"
        );
    }
    None
}
