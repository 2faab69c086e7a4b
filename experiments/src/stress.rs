//! Stress: success under faults. Each family's example topology runs for many seeds under
//! each fault (and each magnitude of it), with recovery on; the success rate per condition
//! comes with its Wilson 95 % interval, the median terminal errors of the runs that came to
//! rest, and the regressions the executor used.
//!
//! A sweep is a list of [`Item`]s — one run each, in a fixed order — so it can be split
//! between processes or machines and merged back: [`Stress::run`] runs one item,
//! [`Stress::rows`] summarises any complete set of outcomes.

use std::path::Path;

use serde::{Deserialize, Serialize};
use sim::fault::{Fault, FaultError};
use sim::report::Report;
use sim::session::{RunOptions, run};

use crate::reuse::{FAMILIES, Family, load_topology};

/// One condition: a family under one fault at one magnitude.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Condition {
    /// Family (scene) name.
    pub family: String,
    /// The fault, as its spec, at this magnitude.
    pub fault: String,
    /// The magnitude varied, when the sweep varies one.
    pub magnitude: Option<f64>,
}

/// One run of a sweep: a condition and a seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Item {
    /// Index into [`Stress::conditions`].
    pub condition: usize,
    /// Seed.
    pub seed: u64,
}

/// What one run gave.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Index into [`Stress::conditions`].
    pub condition: usize,
    /// Seed.
    pub seed: u64,
    /// By the verdict.
    pub success: bool,
    /// The first reason it failed.
    pub failure: Option<String>,
    /// Regressions the executor made.
    pub regressions: u32,
    /// Largest length clause of the relations verified at rest (mm), when it came to rest.
    pub terminal_mm: Option<f64>,
    /// Largest angle clause of the same (degrees).
    pub terminal_deg: Option<f64>,
    /// Simulated seconds.
    pub duration: f64,
    /// Wall-clock seconds of the run.
    pub wall: f64,
}

/// One condition's summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// The condition.
    #[serde(flatten)]
    pub condition: Condition,
    /// Runs.
    pub runs: u64,
    /// Successes by the verdict.
    pub successes: u64,
    /// successes / runs.
    pub rate: f64,
    /// Wilson 95 % interval of the rate.
    pub wilson: [f64; 2],
    /// Median of [`Outcome::terminal_mm`] over the runs that came to rest.
    pub median_terminal_mm: Option<f64>,
    /// Median of [`Outcome::terminal_deg`] over the same.
    pub median_terminal_deg: Option<f64>,
    /// Regressions made, summed over the runs.
    pub regressions: u64,
    /// Runs that made at least one.
    pub runs_regressed: u64,
    /// Wall-clock seconds of the runs, summed.
    pub wall_seconds: f64,
    /// Each seed's failure, for those that failed.
    pub failures: Vec<(u64, String)>,
}

/// A stress sweep: families × faults × magnitudes × seeds.
pub struct Stress {
    families: Vec<Family>,
    /// The conditions, in sweep order.
    pub conditions: Vec<Condition>,
    faults: Vec<(usize, Fault)>,
    /// Seeds per condition.
    pub seeds: u64,
}

/// z for a two-sided 95 % interval.
const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval of `k` successes in `n` trials at 95 %.
///
/// ```
/// let [lo, hi] = experiments::stress::wilson(48, 50);
/// assert!((lo - 0.865).abs() < 1e-3 && (hi - 0.989).abs() < 1e-3, "{lo} {hi}");
/// ```
pub fn wilson(k: u64, n: u64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = Z95 * Z95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

fn median(mut values: Vec<f64>) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    Some(if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    })
}

/// Why a sweep cannot be set up.
#[derive(Debug, thiserror::Error)]
pub enum StressError {
    /// Not a family of Table V.
    #[error("no family `{0}`; the families are all, {families}", families = FAMILIES.join(", "))]
    UnknownFamily(String),
    /// A family does not load.
    #[error("{0}: {1}")]
    Family(String, String),
    /// A fault does not apply to a family, or a magnitude to a fault.
    #[error("{family}: {error}")]
    Fault {
        /// Family.
        family: String,
        /// What.
        error: FaultError,
    },
}

impl Stress {
    /// The sweep of `family` (or `all`) for `seeds` seeds under each of `faults`, each at
    /// every one of `magnitudes` when given; every fault is checked against every family.
    pub fn new(
        root: &Path,
        family: &str,
        (faults, magnitudes): (&[Fault], Option<&[f64]>),
        seeds: u64,
    ) -> Result<Stress, StressError> {
        let names: Vec<&str> = match family {
            "all" => FAMILIES.to_vec(),
            f if FAMILIES.contains(&f) => vec![f],
            f => return Err(StressError::UnknownFamily(f.to_string())),
        };
        let mut families = Vec::new();
        let mut conditions = Vec::new();
        let mut resolved = Vec::new();
        for (k, name) in names.iter().enumerate() {
            let loaded = load_topology(root, name, &format!("examples/{name}.topology.json"))
                .map_err(|e| StressError::Family(name.to_string(), e))?;
            let error = |error| StressError::Fault {
                family: name.to_string(),
                error,
            };
            for fault in faults {
                let sized: Vec<(Option<f64>, Fault)> = match magnitudes {
                    None => vec![(None, fault.clone())],
                    Some(ms) => ms
                        .iter()
                        .map(|&m| fault.with_magnitude(m).map(|f| (Some(m), f)))
                        .collect::<Result<_, _>>()
                        .map_err(error)?,
                };
                for (magnitude, f) in sized {
                    f.check(&loaded.typed, &loaded.catalog).map_err(error)?;
                    conditions.push(Condition {
                        family: name.to_string(),
                        fault: f.to_string(),
                        magnitude,
                    });
                    resolved.push((k, f));
                }
            }
            families.push(loaded);
        }
        Ok(Stress {
            families,
            conditions,
            faults: resolved,
            seeds,
        })
    }

    /// Every run of the sweep, in order: condition by condition, seed by seed.
    pub fn items(&self) -> Vec<Item> {
        (0..self.conditions.len())
            .flat_map(|condition| (0..self.seeds).map(move |seed| Item { condition, seed }))
            .collect()
    }

    /// Runs one item (no files written).
    pub fn run(&self, item: &Item) -> Outcome {
        let (family, fault) = &self.faults[item.condition];
        let f = &self.families[*family];
        let options = RunOptions {
            seed: item.seed,
            faults: vec![fault.clone()],
            video: false,
            ..Default::default()
        };
        let started = std::time::Instant::now();
        let report = run(&f.typed, &f.catalog, &f.xml, &options, None);
        let wall = started.elapsed().as_secs_f64();
        match report {
            Err(e) => Outcome {
                condition: item.condition,
                seed: item.seed,
                success: false,
                failure: Some(e.to_string()),
                regressions: 0,
                terminal_mm: None,
                terminal_deg: None,
                duration: 0.0,
                wall,
            },
            Ok(report) => outcome(item, &report, wall),
        }
    }

    /// One row per condition from the outcomes of every item (in any order).
    pub fn rows(&self, outcomes: &[Outcome]) -> Vec<Row> {
        self.conditions
            .iter()
            .enumerate()
            .map(|(c, condition)| {
                let mut mine: Vec<&Outcome> =
                    outcomes.iter().filter(|o| o.condition == c).collect();
                mine.sort_by_key(|o| o.seed);
                let runs = mine.len() as u64;
                let successes = mine.iter().filter(|o| o.success).count() as u64;
                Row {
                    condition: condition.clone(),
                    runs,
                    successes,
                    rate: if runs == 0 {
                        0.0
                    } else {
                        successes as f64 / runs as f64
                    },
                    wilson: wilson(successes, runs),
                    median_terminal_mm: median(mine.iter().filter_map(|o| o.terminal_mm).collect()),
                    median_terminal_deg: median(
                        mine.iter().filter_map(|o| o.terminal_deg).collect(),
                    ),
                    regressions: mine.iter().map(|o| u64::from(o.regressions)).sum(),
                    runs_regressed: mine.iter().filter(|o| o.regressions > 0).count() as u64,
                    wall_seconds: mine.iter().map(|o| o.wall).sum(),
                    failures: mine
                        .iter()
                        .filter(|o| !o.success)
                        .map(|o| (o.seed, o.failure.clone().unwrap_or_else(|| "failed".into())))
                        .collect(),
                }
            })
            .collect()
    }
}

fn outcome(item: &Item, report: &Report, wall: f64) -> Outcome {
    let at_rest = report
        .verified
        .iter()
        .filter(|c| c.at == runtime::verdict::Moment::AtRest);
    let worst = |unit: &str| {
        at_rest
            .clone()
            .flat_map(|c| c.clauses.iter())
            .filter(|k| k.unit == unit)
            .map(|k| k.value.abs())
            .reduce(f64::max)
    };
    let rested = report.rest.as_ref().is_some_and(|r| r.at_rest);
    Outcome {
        condition: item.condition,
        seed: item.seed,
        success: report.success,
        failure: report.verdict.reasons.first().cloned(),
        regressions: report.regressions.len() as u32,
        terminal_mm: worst("mm").filter(|_| rested),
        terminal_deg: worst("deg").filter(|_| rested),
        duration: report.duration,
        wall,
    }
}
