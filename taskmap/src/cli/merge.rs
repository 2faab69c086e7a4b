//! `taskmap merge OUT…`: the shards of a sweep put back together, printed (and drawn) as the
//! unsharded sweep prints them, with its exit code. Which sweep the files are of is read
//! from their lines; E1 call logs (`e1 run --shard … --log …`) merge into `e1 score`'s tables.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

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

/// The sweeps `taskmap merge` knows, by the name their lines carry.
const SWEEPS: [&str; 3] = [
    experiments::reuse::SWEEP,
    experiments::ablation::SWEEP,
    experiments::stress::SWEEP,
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
    match lines.sweep().or_else(usage)? {
        s if s == experiments::reuse::SWEEP => super::table::merged(&lines, a.plot, a.format),
        s if s == experiments::ablation::SWEEP => super::ablation::merged(&lines, a.plot, a.format),
        s if s == experiments::stress::SWEEP => super::stress::merged(&lines, a.plot, a.format),
        other => usage(format!(
            "`{other}` is not a sweep this taskmap merges ({})",
            SWEEPS.join(", ")
        )),
    }
}
