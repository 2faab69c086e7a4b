//! The arguments that pick a part of a sweep's items (`--shard I/N`, `--shards N`, `--lines
//! FILE`; `e1 run` takes the first two), and how a sweep's timing is printed. The sweeps
//! take them through [`super::sweep::SweepArgs`].

use std::path::PathBuf;

use clap::Args;
use experiments::shard::{Shard, Source, lines::Run};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::{Map, Value, json};

use super::{UsageError, print_json, usage};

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
