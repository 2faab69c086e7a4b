//! Stress: success under faults. Each family's example topology runs for many seeds under
//! each fault (and each magnitude of it), with recovery on; the success rate per condition
//! comes with its Wilson 95 % interval, the median terminal errors of the runs that came to
//! rest, and the regressions the executor used.
//!
//! A sweep is its [`Params`]: its items — one run each, condition by condition, seed by seed —
//! have keys in a fixed order, so it can be split between processes or machines
//! ([`crate::shard`]) and merged back; [`Stress::run_item`] runs one, and [`assemble`] makes
//! the rows from all outcomes, wherever they ran.

use std::path::Path;

use serde::{Deserialize, Serialize};
use sim::fault_spec::{Fault, FaultError};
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

/// What decides the sweep's items and their results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    /// Families, in [`FAMILIES`]' order.
    pub families: Vec<String>,
    /// The faults, as given.
    pub faults: Vec<String>,
    /// The magnitudes each fault runs at, instead of its own.
    pub magnitudes: Option<Vec<f64>>,
    /// Seeds per condition: 0 to `seeds - 1`.
    pub seeds: u64,
    /// The physics step; shards written before it existed ran at the default.
    #[serde(default)]
    pub timestep: sim::session::Timestep,
    /// The robot (a shipped robot's name or a description's path); shards written before it
    /// existed ran the Panda.
    #[serde(default = "sim::session::default_robot")]
    pub robot: String,
}

impl Params {
    /// The sweep of `family` (a family of Table V or `all`).
    pub fn new(
        family: &str,
        (faults, magnitudes): (&[Fault], Option<&[f64]>),
        seeds: u64,
    ) -> Result<Params, StressError> {
        let families = match family {
            "all" => FAMILIES.iter().map(|f| f.to_string()).collect(),
            f if FAMILIES.contains(&f) => vec![f.to_string()],
            f => return Err(StressError::UnknownFamily(f.to_string())),
        };
        let params = Params {
            families,
            faults: faults.iter().map(Fault::to_string).collect(),
            magnitudes: magnitudes.map(<[f64]>::to_vec),
            seeds,
            timestep: Default::default(),
            robot: sim::session::default_robot(),
        };
        params.conditions()?;
        Ok(params)
    }

    /// The conditions in sweep order, each with its fault: family by family, fault by fault,
    /// magnitude by magnitude.
    pub fn conditions(&self) -> Result<Vec<(Condition, Fault)>, StressError> {
        let mut out = Vec::new();
        for family in &self.families {
            let error = |error| StressError::Fault {
                family: family.clone(),
                error,
            };
            for spec in &self.faults {
                let fault: Fault = spec.parse().map_err(error)?;
                // A fault without a size (a drop) runs once whatever the magnitudes.
                let sized: Vec<(Option<f64>, Fault)> = match &self.magnitudes {
                    Some(ms) if fault.magnitude().is_some() => ms
                        .iter()
                        .map(|&m| fault.with_magnitude(m).map(|f| (Some(m), f)))
                        .collect::<Result<_, _>>()
                        .map_err(error)?,
                    _ => vec![(None, fault)],
                };
                out.extend(sized.into_iter().map(|(magnitude, f)| {
                    (
                        Condition {
                            family: family.clone(),
                            fault: f.to_string(),
                            magnitude,
                        },
                        f,
                    )
                }));
            }
        }
        Ok(out)
    }

    /// Every item's key, in sweep order: `FAMILY/FAULT/seedN`.
    pub fn keys(&self) -> Vec<String> {
        let conditions = self.conditions().unwrap_or_default();
        conditions
            .iter()
            .flat_map(|(c, _)| {
                (0..self.seeds).map(move |s| format!("{}/{}/seed{s}", c.family, c.fault))
            })
            .collect()
    }
}

/// What one run gave.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Index into [`Params::conditions`].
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
    /// Each seed's failure, for those that failed.
    pub failures: Vec<(u64, String)>,
}

/// A stress sweep loaded: its families and each condition's fault, checked against them.
pub struct Stress {
    families: Vec<Family>,
    /// Per condition: its family's index and its fault.
    faults: Vec<(usize, Fault)>,
    seeds: u64,
    timestep: sim::session::Timestep,
    robot: String,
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
    /// Loads the families of `params` and checks every condition's fault against its family.
    pub fn new(root: &Path, params: &Params) -> Result<Stress, StressError> {
        let mut families = Vec::new();
        for name in &params.families {
            let f = load_topology(
                root,
                (name, &params.robot),
                &format!("examples/{name}.topology.json"),
            )
            .map_err(|e| StressError::Family(name.clone(), e))?;
            families.push(f);
        }
        let mut faults = Vec::new();
        for (condition, fault) in params.conditions()? {
            let k = params
                .families
                .iter()
                .position(|f| *f == condition.family)
                .unwrap_or_default();
            fault
                .check(&families[k].typed, &families[k].catalog)
                .map_err(|error| StressError::Fault {
                    family: condition.family.clone(),
                    error,
                })?;
            faults.push((k, fault));
        }
        Ok(Stress {
            families,
            faults,
            seeds: params.seeds,
            timestep: params.timestep,
            robot: params.robot.clone(),
        })
    }

    /// Runs item `i` of the sweep (no files written).
    pub fn run_item(&self, i: usize) -> Outcome {
        let seeds = self.seeds.max(1) as usize;
        let (condition, seed) = (i / seeds, (i % seeds) as u64);
        let (family, fault) = &self.faults[condition];
        let f = &self.families[*family];
        let options = RunOptions {
            seed,
            faults: vec![fault.clone()],
            video: false,
            timestep: self.timestep,
            robot: self.robot.clone(),
            ..Default::default()
        };
        match run(&f.typed, &f.catalog, &f.xml, &options, None) {
            Err(e) => Outcome {
                condition,
                seed,
                success: false,
                failure: Some(e.to_string()),
                regressions: 0,
                terminal_mm: None,
                terminal_deg: None,
                duration: 0.0,
            },
            Ok(report) => outcome((condition, seed), &report),
        }
    }
}

/// One row per condition of `params` from the outcomes of its items (in any order).
pub fn assemble(params: &Params, outcomes: &[Outcome]) -> Vec<Row> {
    let conditions = params.conditions().unwrap_or_default();
    conditions
        .into_iter()
        .enumerate()
        .map(|(c, (condition, _))| {
            let mut mine: Vec<&Outcome> = outcomes.iter().filter(|o| o.condition == c).collect();
            mine.sort_by_key(|o| o.seed);
            let runs = mine.len() as u64;
            let successes = mine.iter().filter(|o| o.success).count() as u64;
            Row {
                condition,
                runs,
                successes,
                rate: if runs == 0 {
                    0.0
                } else {
                    successes as f64 / runs as f64
                },
                wilson: wilson(successes, runs),
                median_terminal_mm: median(mine.iter().filter_map(|o| o.terminal_mm).collect()),
                median_terminal_deg: median(mine.iter().filter_map(|o| o.terminal_deg).collect()),
                regressions: mine.iter().map(|o| u64::from(o.regressions)).sum(),
                runs_regressed: mine.iter().filter(|o| o.regressions > 0).count() as u64,
                failures: mine
                    .iter()
                    .filter(|o| !o.success)
                    .map(|o| (o.seed, o.failure.clone().unwrap_or_else(|| "failed".into())))
                    .collect(),
            }
        })
        .collect()
}

fn outcome((condition, seed): (usize, u64), report: &Report) -> Outcome {
    let at_rest = report
        .verified
        .iter()
        .filter(|c| c.at == runtime::verify::Moment::AtRest);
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
        condition,
        seed,
        success: report.success,
        failure: report.verdict.reasons.first().cloned(),
        regressions: report.regressions.len() as u32,
        terminal_mm: worst("mm").filter(|_| rested),
        terminal_deg: worst("deg").filter(|_| rested),
        duration: report.duration,
    }
}
