//! The arguments every sweep shares to run a part of its items (`--shard I/N`, `--shards N`,
//! `--lines FILE`), and what a sweep prints for a part and for its timing. A sweep adds
//! `#[command(flatten)] shard: ShardArgs`, opens its run with [`ShardArgs::open`], executes
//! it, and prints its table from [`finish`]'s results (or nothing more: a part).

use std::path::PathBuf;

use clap::Args;
use experiments::shard::{Shard, Source, lines::Run};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::{Map, Value, json};

use super::{Format, UsageError, print_json, usage};

/// Which shard this process runs.
#[derive(Args, Debug, Default)]
pub struct ShardSelect {
    /// Run only shard I of N of the items (0 ≤ I < N). Default: $SLURM_ARRAY_TASK_ID of
    /// $SLURM_ARRAY_TASK_COUNT, else $JOB_COMPLETION_INDEX of --shards.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// How many shards, for an index from $JOB_COMPLETION_INDEX (a Kubernetes Indexed Job's
    /// completions).
    #[arg(long, value_name = "N")]
    pub shards: Option<String>,
}

impl ShardSelect {
    /// The shard from the arguments or the environment, and where it came from; the whole
    /// sweep when nothing says otherwise.
    pub fn resolve(&self) -> Result<(Shard, Source), UsageError> {
        let env = |name: &str| std::env::var_os(name).map(|v| v.to_string_lossy().into_owned());
        experiments::shard::resolve(self.shard.as_deref(), self.shards.as_deref(), &env)
            .map(|s| s.unwrap_or((Shard::WHOLE, Source::Argument)))
            .or_else(usage)
    }
}

/// `--shard`, `--shards` and `--lines`.
#[derive(Args, Debug, Default)]
pub struct ShardArgs {
    #[command(flatten)]
    pub select: ShardSelect,
    /// Append one JSON line per item here (`taskmap merge` combines the files); items it
    /// already holds are not run again. Needed with a shard.
    #[arg(long, value_name = "FILE")]
    pub lines: Option<PathBuf>,
}

impl ShardArgs {
    /// Opens this process's run of `sweep` with `params` and items `keys`: a part needs a
    /// lines file to put its results in.
    pub fn open<P: Serialize, R: Serialize + DeserializeOwned + Send>(
        &self,
        sweep: &'static str,
        params: &P,
        keys: Vec<String>,
    ) -> Result<Run<R>, UsageError> {
        let (shard, source) = self.select.resolve()?;
        if !shard.is_whole() && self.lines.is_none() {
            let said = match source {
                Source::Argument => format!("--shard {shard}"),
                from => format!("{from} makes this shard {shard}, which"),
            };
            return usage(format!(
                "{said} needs --lines FILE for its results (taskmap merge combines the shards' files; --shard 0/1 runs the whole sweep here)"
            ));
        }
        Run::open(sweep, params, keys, shard, self.lines.as_deref()).or_else(usage)
    }

    /// Refuses what only the whole sweep can do, on a part (`--plot`).
    pub fn whole_only(&self, what: &str, given: bool) -> Result<(), UsageError> {
        let (shard, _) = self.select.resolve()?;
        if given && !shard.is_whole() {
            return usage(format!(
                "{what} draws the whole sweep: give it to `taskmap merge` instead of shard {shard}"
            ));
        }
        Ok(())
    }
}

/// Runs this process's items of `run` (keyed by `keys`) on `jobs` workers (one per core by
/// default), `item(i)` each, with a progress bar naming each item as it ends; then as
/// [`finish`]: every item's result and the wall time when the run is the whole sweep, or
/// nothing once a part has printed what it did.
pub fn execute<R: Serialize + DeserializeOwned + Send>(
    mut run: Run<R>,
    (sweep, keys): (&'static str, &[String]),
    (jobs, lines, format): (Option<usize>, Option<&std::path::Path>, Format),
    item: &(dyn Fn(usize) -> R + Sync),
) -> Result<Option<(Vec<R>, Timing)>, UsageError> {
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
    let timing = Timing::Wall {
        seconds: started.elapsed().as_secs_f64(),
        workers: pool.current_num_threads(),
    };
    Ok(finish(run, sweep, lines, format).map(|results| (results, timing)))
}

/// The results of every item when the run is the whole sweep; otherwise prints what this
/// shard did (its lines hold its results) and gives none.
pub fn finish<R: Serialize + DeserializeOwned + Send>(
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

/// How long a sweep took: on one machine, its wall time and workers; merged from shards,
/// the items' run time summed (wall time and workers of separate machines do not add up).
pub enum Timing {
    /// One process.
    Wall {
        /// Seconds.
        seconds: f64,
        /// rayon workers.
        workers: usize,
    },
    /// Merged lines.
    Merged {
        /// Items' seconds, summed.
        seconds: f64,
        /// Shards the lines came from.
        shards: usize,
    },
}

impl Timing {
    /// The timing of merged shards.
    pub fn merged<P, R>(m: &experiments::shard::lines::Merged<P, R>) -> Timing {
        Timing::Merged {
            seconds: m.seconds,
            shards: m.shards,
        }
    }

    /// `on 2 workers in 12.3 s wall`, or `from 3 shards in 40.1 s of run time (summed over
    /// runs)`.
    pub fn phrase(&self) -> String {
        match self {
            Timing::Wall { seconds, workers } => {
                format!("on {workers} workers in {seconds:.1} s wall")
            }
            Timing::Merged { seconds, shards } => {
                let s = if *shards == 1 { "" } else { "s" };
                format!("from {shards} shard{s} in {seconds:.1} s of run time (summed over runs)")
            }
        }
    }

    /// Prints `{"rows": rows}` with the timing's fields, as every sweep's `--format json`.
    pub fn print_rows(&self, rows: &impl Serialize) {
        let mut v = Map::new();
        v.insert("rows".into(), json!(rows));
        self.add_to(&mut v);
        print_json(&v);
    }

    /// `wall_seconds` and `workers`, or `run_seconds` and `shards`, added to a JSON object.
    pub fn add_to(&self, v: &mut Map<String, Value>) {
        let (a, b) = match self {
            Timing::Wall { seconds, workers } => (
                ("wall_seconds", json!(seconds)),
                ("workers", json!(workers)),
            ),
            Timing::Merged { seconds, shards } => {
                (("run_seconds", json!(seconds)), ("shards", json!(shards)))
            }
        };
        v.insert(a.0.into(), a.1);
        v.insert(b.0.into(), b.1);
    }
}
