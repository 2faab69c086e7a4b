//! One JSON line per work item: what a shard appends ([`Run`]) and what `taskmap merge`
//! reads back ([`read`], [`Lines::merge`]). Each line carries the sweep's name and
//! parameters, so lines of different sweeps never mix, the shard that ran it, the item's
//! key and its result. A line is written whole and flushed as its item ends, so a stopped
//! shard loses at most the items in flight, and run again with the same file it runs only
//! the items the file does not hold.

use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::Shard;

/// One item's line.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Line<P = Value, R = Value> {
    /// The sweep (`table reuse`).
    pub sweep: String,
    /// The sweep's parameters: what decides its items and their results.
    pub params: P,
    /// The shard that ran the item (`1/3`).
    pub shard: String,
    /// The item.
    pub key: String,
    /// Wall-clock seconds the item took.
    pub seconds: f64,
    /// What the item gave.
    pub result: R,
}

/// A file's lines, each with its `FILE:LINE`.
struct Parsed {
    lines: Vec<(String, Line)>,
    /// Bytes up to the end of the last whole line.
    whole: u64,
    /// The file ends in a line cut off mid-write (dropped).
    cut: bool,
    /// The last line is whole but has no newline (a hand edit): one goes before an append.
    unterminated: bool,
}

fn parse(path: &Path) -> Result<Parsed, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut parsed = Parsed {
        lines: Vec::new(),
        whole: 0,
        cut: false,
        unterminated: false,
    };
    let mut start = 0;
    for (n, segment) in bytes.split(|&b| b == b'\n').enumerate() {
        let end = start + segment.len();
        let last = end == bytes.len();
        let at = format!("{}:{}", path.display(), n + 1);
        let text = std::str::from_utf8(segment);
        let line = text
            .ok()
            .filter(|t| !t.trim().is_empty())
            .map(serde_json::from_str::<Line>);
        match line {
            None if text.is_ok() => {}
            Some(Ok(line)) => {
                parsed.lines.push((at, line));
                parsed.unterminated = last;
            }
            // A shard stopped while writing its last line: the item is not done.
            _ if last => {
                parsed.cut = true;
                break;
            }
            Some(Err(e)) => return Err(format!("{at}: not a line of a taskmap sweep: {e}")),
            None => return Err(format!("{at}: not text")),
        }
        start = end + 1;
        parsed.whole = start.min(bytes.len()) as u64;
    }
    Ok(parsed)
}

/// Up to five names, and how many more.
fn some(names: &[String]) -> String {
    let mut text = names.iter().take(5).cloned().collect::<Vec<_>>().join(", ");
    if names.len() > 5 {
        text += &format!(" and {} more", names.len() - 5);
    }
    text
}

/// Appends lines to a file from many threads, each whole and flushed.
struct Writer {
    path: PathBuf,
    file: Mutex<std::fs::File>,
}

impl Writer {
    fn open(path: &Path, parsed: Option<&Parsed>) -> Result<Writer, String> {
        let fail = |e: std::io::Error| format!("cannot write {}: {e}", path.display());
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(fail)?;
        }
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(fail)?;
        if let Some(p) = parsed {
            if p.cut {
                file.set_len(p.whole).map_err(fail)?;
            } else if p.unterminated {
                file.write_all(b"\n").map_err(fail)?;
            }
        }
        Ok(Writer {
            path: path.to_path_buf(),
            file: Mutex::new(file),
        })
    }

    fn write(&self, line: &impl Serialize) -> Result<(), String> {
        let mut text = serde_json::to_string(line).map_err(|e| e.to_string())?;
        text.push('\n');
        let mut file = self.file.lock().unwrap_or_else(|p| p.into_inner());
        file.write_all(text.as_bytes())
            .and_then(|()| file.flush())
            .map_err(|e| format!("cannot write {}: {e}", self.path.display()))
    }
}

/// A shard's run of a sweep: the items it owns, those its lines file already holds, and the
/// results of both.
pub struct Run<R> {
    sweep: &'static str,
    params: Value,
    keys: Vec<String>,
    shard: Shard,
    results: Vec<Option<R>>,
    resumed: usize,
    ran: usize,
    writer: Option<Writer>,
}

impl<R: Serialize + DeserializeOwned + Send> Run<R> {
    /// Prepares shard `shard` of the sweep `sweep` with `params`, whose full, ordered items
    /// are `keys`. With `lines`, each item's line is appended there, and items the file
    /// already holds are not run again; a file of another sweep, other parameters or another
    /// shard's items is refused.
    pub fn open<P: Serialize>(
        sweep: &'static str,
        params: &P,
        keys: Vec<String>,
        shard: Shard,
        lines: Option<&Path>,
    ) -> Result<Run<R>, String> {
        let params = serde_json::to_value(params).map_err(|e| e.to_string())?;
        let mut run = Run {
            sweep,
            params,
            results: keys.iter().map(|_| None).collect(),
            keys,
            shard,
            resumed: 0,
            ran: 0,
            writer: None,
        };
        let Some(path) = lines else {
            return Ok(run);
        };
        let parsed = if path.exists() {
            Some(parse(path)?)
        } else {
            None
        };
        for (at, line) in parsed.iter().flat_map(|p| &p.lines) {
            run.resume(at, line)?;
        }
        run.writer = Some(Writer::open(path, parsed.as_ref())?);
        Ok(run)
    }

    fn resume(&mut self, at: &str, line: &Line) -> Result<(), String> {
        if line.sweep != self.sweep || line.params != self.params {
            return Err(format!(
                "{at} is a line of another sweep ({} with {}): give this one a new --lines file",
                line.sweep, line.params
            ));
        }
        let Some(i) = self.keys.iter().position(|k| *k == line.key) else {
            return Err(format!("{at}: `{}` is not an item of this sweep", line.key));
        };
        if !self.shard.owns(i) {
            return Err(format!(
                "{at}: item `{}` is not shard {}'s: give each shard its own --lines file",
                line.key, self.shard
            ));
        }
        if self.results[i].is_some() {
            return Err(format!("{at}: item `{}` is in the file twice", line.key));
        }
        let result = serde_json::from_value(line.result.clone())
            .map_err(|e| format!("{at}: not a result of {}: {e}", self.sweep))?;
        self.results[i] = Some(result);
        self.resumed += 1;
        Ok(())
    }

    /// The items still to run: this shard's, less those the lines file holds.
    pub fn pending(&self) -> Vec<usize> {
        (0..self.keys.len())
            .filter(|&i| self.shard.owns(i) && self.results[i].is_none())
            .collect()
    }

    /// Runs the pending items on the rayon pool, `item(i)` each, appending each line as
    /// its item ends.
    pub fn execute(&mut self, item: &(dyn Fn(usize) -> R + Sync)) -> Result<(), String> {
        let (writer, keys, shard) = (&self.writer, &self.keys, self.shard.to_string());
        let (sweep, params) = (self.sweep, &self.params);
        let done: Vec<(usize, R)> = self
            .pending()
            .par_iter()
            .map(|&i| {
                let started = Instant::now();
                let result = item(i);
                if let Some(w) = writer {
                    w.write(&Line {
                        sweep: sweep.to_string(),
                        params,
                        shard: shard.clone(),
                        key: keys[i].clone(),
                        seconds: started.elapsed().as_secs_f64(),
                        result: &result,
                    })?;
                }
                Ok((i, result))
            })
            .collect::<Result<_, String>>()?;
        self.ran += done.len();
        for (i, r) in done {
            self.results[i] = Some(r);
        }
        Ok(())
    }

    /// The shard.
    pub fn shard(&self) -> Shard {
        self.shard
    }

    /// How many items are this shard's.
    pub fn owned(&self) -> usize {
        (0..self.keys.len()).filter(|&i| self.shard.owns(i)).count()
    }

    /// How many items [`Run::execute`] ran.
    pub fn ran(&self) -> usize {
        self.ran
    }

    /// How many items the lines file held when the run began.
    pub fn resumed(&self) -> usize {
        self.resumed
    }

    /// Every item's result, when this run has them all (the whole sweep, executed).
    pub fn whole(self) -> Option<Vec<R>> {
        self.results.into_iter().collect()
    }
}

/// Lines read from shards' files.
pub struct Lines {
    lines: Vec<(String, Line)>,
    cut: Vec<String>,
}

/// The line files among `paths`: a folder stands for its `*.jsonl` files, by name.
pub fn files(paths: &[PathBuf]) -> Result<Vec<PathBuf>, String> {
    let mut files = Vec::new();
    for p in paths {
        if !p.is_dir() {
            files.push(p.clone());
            continue;
        }
        let listed =
            std::fs::read_dir(p).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
        let mut inside: Vec<PathBuf> = listed
            .filter_map(|e| Some(e.ok()?.path()))
            .filter(|f| f.extension().is_some_and(|x| x == "jsonl"))
            .collect();
        if inside.is_empty() {
            return Err(format!("{} holds no .jsonl file", p.display()));
        }
        inside.sort();
        files.extend(inside);
    }
    Ok(files)
}

/// Reads every line of `files` (see [`files`] for folders). A file that ends in a line cut
/// off mid-write loses that line, and [`Lines::merge`] names the item as missing.
pub fn read(files: &[PathBuf]) -> Result<Lines, String> {
    let mut lines = Lines {
        lines: Vec::new(),
        cut: Vec::new(),
    };
    for f in files {
        let parsed = parse(f)?;
        if parsed.cut {
            lines.cut.push(f.display().to_string());
        }
        lines.lines.extend(parsed.lines);
    }
    if lines.lines.is_empty() {
        let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
        return Err(format!("no lines in {}", some(&names)));
    }
    Ok(lines)
}

/// A sweep put back together from its shards' lines.
pub struct Merged<P, R> {
    /// The sweep's parameters.
    pub params: P,
    /// Every item's result, in the sweep's order.
    pub results: Vec<R>,
    /// Wall-clock seconds of the items, summed.
    pub seconds: f64,
    /// How many different shards ran them.
    pub shards: usize,
}

impl Lines {
    /// The sweep the lines are of: the first line's, and every other line's too.
    pub fn sweep(&self) -> Result<&str, String> {
        let (first_at, first) = &self.lines[0];
        match self.lines.iter().find(|(_, l)| l.sweep != first.sweep) {
            Some((at, l)) => Err(format!(
                "{at} is of `{}` but {first_at} of `{}`: merge only shards of one sweep",
                l.sweep, first.sweep
            )),
            None => Ok(&first.sweep),
        }
    }

    /// Every item's result in the order `keys(params)` gives, or why not: lines of other
    /// parameters, items that are not the sweep's, in two lines, or in none.
    pub fn merge<P: DeserializeOwned, R: DeserializeOwned>(
        &self,
        keys: impl Fn(&P) -> Vec<String>,
    ) -> Result<Merged<P, R>, String> {
        self.sweep()?;
        let (first_at, first) = &self.lines[0];
        if let Some((at, l)) = self.lines.iter().find(|(_, l)| l.params != first.params) {
            return Err(format!(
                "{at} has parameters {} but {first_at} {}: merge only shards of one sweep",
                l.params, first.params
            ));
        }
        let params: P = serde_json::from_value(first.params.clone())
            .map_err(|e| format!("{first_at}: not parameters of {}: {e}", first.sweep))?;
        let keys = keys(&params);
        let index: BTreeMap<&str, usize> = keys
            .iter()
            .enumerate()
            .map(|(i, k)| (k.as_str(), i))
            .collect();
        let mut found: Vec<Option<&(String, Line)>> = vec![None; keys.len()];
        let (mut unknown, mut twice) = (Vec::new(), Vec::new());
        for entry in &self.lines {
            let (at, line) = entry;
            match index.get(line.key.as_str()) {
                None => unknown.push(format!("{} ({at})", line.key)),
                Some(&i) => match found[i] {
                    Some((before, _)) => {
                        twice.push((i, format!("{} ({before} and {at})", line.key)))
                    }
                    None => found[i] = Some(entry),
                },
            }
        }
        // In the sweep's order, not the order parallel workers happened to write them.
        twice.sort_by_key(|(i, _)| *i);
        let twice: Vec<String> = twice.into_iter().map(|(_, text)| text).collect();
        if !unknown.is_empty() {
            return Err(format!(
                "{} line(s) name items {} does not have: {}",
                unknown.len(),
                first.sweep,
                some(&unknown)
            ));
        }
        if !twice.is_empty() {
            return Err(format!(
                "{} item(s) appear twice: {}",
                twice.len(),
                some(&twice)
            ));
        }
        let missing: Vec<String> = (0..keys.len())
            .filter(|&i| found[i].is_none())
            .map(|i| keys[i].clone())
            .collect();
        if !missing.is_empty() {
            let cut = if self.cut.is_empty() {
                " (was a shard's file left out, or a shard not finished?)".to_string()
            } else {
                format!("; {} end(s) in a line cut off mid-write", some(&self.cut))
            };
            return Err(format!(
                "missing {} of {} items: {}{cut}",
                missing.len(),
                keys.len(),
                some(&missing)
            ));
        }
        let mut merged = Merged {
            params,
            results: Vec::with_capacity(keys.len()),
            seconds: 0.0,
            shards: 0,
        };
        let mut shards = BTreeSet::new();
        for (at, line) in found.into_iter().flatten() {
            let result = serde_json::from_value(line.result.clone())
                .map_err(|e| format!("{at}: not a result of {}: {e}", line.sweep))?;
            merged.results.push(result);
            merged.seconds += line.seconds;
            shards.insert(line.shard.as_str());
        }
        merged.shards = shards.len();
        Ok(merged)
    }
}

#[cfg(test)]
mod tests;
