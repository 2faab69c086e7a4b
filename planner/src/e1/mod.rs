//! E1, the relation-interface responsibility experiment: the suite and its oracle
//! ([`suite`]), the scorer ([`score`]), and the harness that schedules the 120 isolated calls
//! (one per item and condition, no repair), resumable from its log and divisible into shards
//! whose logs [`gather`] puts back together.

pub mod score;
pub mod suite;
pub mod summary;

use std::collections::BTreeSet;
use std::sync::atomic::{AtomicUsize, Ordering};

use semantics::catalog::Catalog;

use crate::client::ChatModel;
use crate::log::{CallLog, CallRecord, call};
use crate::prompt::Condition;
use suite::{Item, Suite};

/// The log key of an item's call under a condition.
pub fn key(item: &Item, condition: Condition) -> String {
    format!("e1/{}/{}", item.id, condition.name())
}

/// Whether a logged call settles its item: a reply or a timeout. Transport failures (the
/// endpoint down, a refused key) are retried when the run resumes.
fn settled(record: &CallRecord) -> bool {
    use crate::client::CallError;
    matches!(record.error, None | Some(CallError::Timeout { .. }))
}

/// Every call of the experiment, in order: each item under R, then each under G.
pub fn schedule(suite: &Suite) -> Vec<(&Item, Condition)> {
    Condition::BOTH
        .into_iter()
        .flat_map(|c| suite.items.iter().map(move |i| (i, c)))
        .collect()
}

/// The calls still to make: those of [`schedule`] whose position `owns` (all, or a shard's
/// share), less those the log settles.
pub fn pending<'a>(
    suite: &'a Suite,
    done: &[CallRecord],
    owns: &dyn Fn(usize) -> bool,
) -> Vec<(&'a Item, Condition)> {
    let settled: BTreeSet<&str> = done
        .iter()
        .filter(|r| settled(r))
        .map(|r| r.key.as_str())
        .collect();
    schedule(suite)
        .into_iter()
        .enumerate()
        .filter(|(n, (i, c))| owns(*n) && !settled.contains(key(i, *c).as_str()))
        .map(|(_, call)| call)
        .collect()
}

/// Up to five names, and how many more.
fn some(names: &[String]) -> String {
    let mut text = names.iter().take(5).cloned().collect::<Vec<_>>().join(", ");
    if names.len() > 5 {
        text += &format!(" and {} more", names.len() - 5);
    }
    text
}

/// The records of the shards' logs (`(file, records)`) as one log: refused when they are of
/// different models, endpoints or prompt templates, when a call is settled in two files, or
/// when a call is in none (named). A call's settling record comes after its failed attempts.
pub fn gather(
    suite: &Suite,
    logs: Vec<(String, Vec<CallRecord>)>,
) -> Result<Vec<CallRecord>, String> {
    let setting = |r: &CallRecord| (r.model.clone(), r.endpoint.clone(), r.template.clone());
    let mut first: Option<(String, (String, String, String))> = None;
    // By position, so that one log given twice is two logs that settle the same calls.
    let mut settled_in: std::collections::BTreeMap<String, (usize, String)> = Default::default();
    let (mut failed, mut settling, mut twice) = (Vec::new(), Vec::new(), Vec::new());
    for (n, (file, records)) in logs.into_iter().enumerate() {
        for r in records {
            match &first {
                None => first = Some((file.clone(), setting(&r))),
                Some((f, s)) if *s != setting(&r) => {
                    return Err(format!(
                        "{file} has calls to {} at {} (template {}) but {f} to {} at {} (template {}): merge only shards of one run",
                        r.model, r.endpoint, r.template, s.0, s.1, s.2
                    ));
                }
                Some(_) => {}
            }
            if !settled(&r) {
                failed.push(r);
                continue;
            }
            match settled_in.insert(r.key.clone(), (n, file.clone())) {
                Some((m, other)) if m != n => twice.push(format!("{} ({other} and {file})", r.key)),
                _ => {}
            }
            settling.push(r);
        }
    }
    if !twice.is_empty() {
        return Err(format!(
            "{} call(s) settled twice: {}",
            twice.len(),
            some(&twice)
        ));
    }
    let present: BTreeSet<&str> = failed
        .iter()
        .chain(&settling)
        .map(|r| r.key.as_str())
        .collect();
    let missing: Vec<String> = schedule(suite)
        .into_iter()
        .map(|(i, c)| key(i, c))
        .filter(|k| !present.contains(k.as_str()))
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "missing {} of {} calls: {} (was a shard's log left out, or a shard not finished?)",
            missing.len(),
            2 * suite.items.len(),
            some(&missing)
        ));
    }
    failed.extend(settling);
    Ok(failed)
}

/// Makes the pending calls on `jobs` threads, appending each to the log, and calls `done`
/// after each. Scenes are loaded once each by `load`.
pub fn run(
    model: &dyn ChatModel,
    calls: &[(&Item, Condition)],
    load: &dyn Fn(&str) -> Result<Catalog, String>,
    log: &CallLog,
    jobs: usize,
    done: &(dyn Fn(&CallRecord) + Sync),
) -> Result<(), String> {
    let mut catalogs = std::collections::BTreeMap::new();
    for (item, _) in calls {
        if !catalogs.contains_key(item.scene.as_str()) {
            catalogs.insert(item.scene.as_str(), load(&item.scene)?);
        }
    }
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..jobs.max(1) {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some((item, condition)) = calls.get(i) else {
                        break;
                    };
                    let request = crate::plan::conversation(
                        *condition,
                        &catalogs[item.scene.as_str()],
                        &item.instruction,
                    );
                    let (_, record) = call(model, &request, &key(item, *condition), Some(log));
                    done(&record);
                }
            });
        }
    });
    Ok(())
}
