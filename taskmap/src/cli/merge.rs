//! `taskmap merge OUT…`: the shards of a sweep put back together, printed (and drawn) as the
//! unsharded sweep prints them, with its exit code. Which sweep the files are of is read
//! from their lines; E1 call logs (`e1 run --shard … --log …`) merge into `e1 score`'s tables.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::sweep::{Registered, register};
use super::{Format, UsageError, usage};

/// `taskmap merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The shards' files (`--lines`, or `e1 run --log`), or folders of them (every `*.jsonl`
    /// inside).
    #[arg(required = true, value_name = "OUT")]
    files: Vec<PathBuf>,
    /// Draw the sweep's plot here.
    #[arg(long)]
    plot: Option<PathBuf>,
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
}

/// The sweeps `taskmap merge` knows, found by the name their lines carry. A new sweep
/// implements [`Sweep`](super::sweep::Sweep) and is registered here.
const SWEEPS: [Registered; 3] = [
    register::<super::table::Reuse>(),
    register::<super::ablation::Lock>(),
    register::<super::stress::Stress>(),
];

pub(super) fn command(a: MergeArgs) -> Result<ExitCode, UsageError> {
    let files = experiments::shard::lines::files(&a.files).or_else(usage)?;
    if planner::log::is_call_log(&files[0]) {
        if a.plot.is_some() {
            return usage("--plot: E1 has no plot");
        }
        return super::language::e1_merge(&files, a.format);
    }
    let lines = experiments::shard::lines::read(&files).or_else(usage)?;
    let sweep = lines.sweep().or_else(usage)?;
    match SWEEPS.iter().find(|s| s.name == sweep) {
        Some(s) => (s.merge)(&lines, a.plot, a.format),
        None => usage(format!(
            "`{sweep}` is not a sweep this taskmap merges ({})",
            SWEEPS.map(|s| s.name).join(", ")
        )),
    }
}
