//! The paper's closed-loop coordinate-lock ablation (Table IV, right columns): three
//! compositions, each run under the relation condition (the topology as written) and the lock
//! condition (one coordinate the alignment relation leaves free is fixed at its value when the
//! phase begins), with matched seeds. Progress and retained relation errors are measured from
//! the simulator's state; the cosine similarity of the lock's and the progress relation's
//! configuration-space natural-form forces comes from the runner's probe. The sweep is a list
//! of items, one per composition, condition and seed ([`Params::keys`]), run by [`run_item`]
//! and put into rows by [`assemble`], so that shards ([`crate::shard`]) merge into the same
//! rows.

use std::path::Path;

use relations::primitive::AnyPrimitive;
use runtime::lock::LockCoordinate;
use semantics::validate::{ResolvedBinding, TypedAction, TypedRelation};
use serde::{Deserialize, Serialize};

use crate::reuse::{Family, load_topology};
use crate::shard::float::finite_or_nan;
use sim::measure::{feature_at, undirected_angle};
use sim::observer::Track;
use sim::report::Report;
use sim::session::{RunOptions, run_tracked};

/// What a retained relation's error is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Retained {
    /// Largest distance of the subject line's anchor from the reference line (mm).
    Transverse,
    /// Largest angle between the subject plane's and the reference plane's normals (deg).
    PlaneAngle,
    /// Share of samples with the subject point within 2 mm of the reference plane (%).
    Contact,
    /// Largest angle between the subject direction and the reference direction (deg).
    Direction,
}

impl Retained {
    fn label(self) -> &'static str {
        match self {
            Retained::Transverse => "max transverse error (mm)",
            Retained::PlaneAngle => "max blade angle error (deg)",
            Retained::Contact => "contact (% of samples)",
            Retained::Direction => "max direction error (deg)",
        }
    }
}

/// One composition of Table IV.
#[derive(Clone, Copy, Debug)]
pub struct Composition {
    /// The paper's name.
    pub name: &'static str,
    /// Scene.
    pub scene: &'static str,
    /// Topology file, relative to the repository.
    pub topology: &'static str,
    /// The phase where the lock applies and progress is measured.
    pub phase: &'static str,
    /// The relation whose free coordinate is locked.
    pub locked: &'static str,
    /// Which coordinate.
    pub coordinate: LockCoordinate,
    /// The relation whose progress the lock obstructs.
    pub progress: &'static str,
    /// Relations whose errors are retained under lock, and how each is measured.
    pub retained: &'static [(&'static str, Retained)],
}

/// The three compositions: Align–insert (nut insertion, lock the mating axis), Align–traverse
/// (cutting, lock the path tangent), Directional alignment–progress (stacking transport with
/// MD + CS, lock the vertical).
pub const COMPOSITIONS: [Composition; 3] = [
    Composition {
        name: "Align–insert",
        scene: "nut_insertion",
        topology: "examples/nut_insertion.topology.json",
        phase: "insert",
        locked: "align_axis",
        coordinate: LockCoordinate::PreservedAxis,
        progress: "seat",
        retained: &[("align_axis", Retained::Transverse)],
    },
    Composition {
        name: "Align–traverse",
        scene: "cutting",
        topology: "examples/cutting.topology.json",
        phase: "cut",
        locked: "align",
        coordinate: LockCoordinate::PathTangent,
        progress: "cut",
        retained: &[
            ("align", Retained::PlaneAngle),
            ("keep_edge", Retained::Contact),
        ],
    },
    Composition {
        name: "Directional alignment–progress",
        scene: "stacking",
        topology: "examples/stacking_transport.topology.json",
        phase: "lift",
        locked: "upright",
        coordinate: LockCoordinate::Vertical,
        progress: "lift",
        retained: &[("upright", Retained::Direction)],
    },
];

/// The two conditions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Condition {
    /// The topology as written.
    Relation,
    /// With the coordinate lock.
    Lock,
}

/// One run. Its numbers are NaN when not measured (`null` in JSON), never infinite, so a
/// trial read back from a shard's line is the trial that was run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Trial {
    /// Seed.
    pub seed: u64,
    /// Condition.
    pub condition: Condition,
    /// The measured phase completed.
    pub completed: bool,
    /// The run's verdict (what the topology asked, verified in the world).
    pub success: bool,
    /// Terminal progress error at the phase's end (mm): the axial seating error, the path
    /// endpoint error, or the remaining vertical progress (the progress relation's residual).
    #[serde(deserialize_with = "crate::shard::float::or_nan")]
    pub progress_error: f64,
    /// Each retained relation's error over the phase, in [`COMPOSITIONS`]' order.
    #[serde(deserialize_with = "crate::shard::float::each_or_nan")]
    pub retained: Vec<f64>,
    /// Median cosine similarity of the lock's and the progress relation's natural-form forces
    /// over the phase (lock condition only).
    pub cosine: Option<f64>,
    /// Why the run could not be measured.
    pub error: Option<String>,
}

/// Median, minimum and maximum.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Spread {
    /// Median.
    pub median: f64,
    /// Minimum.
    pub min: f64,
    /// Maximum.
    pub max: f64,
}

impl Spread {
    fn of(values: &[f64]) -> Spread {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return Spread {
                median: f64::NAN,
                min: f64::NAN,
                max: f64::NAN,
            };
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        Spread {
            median,
            min: v[0],
            max: v[n - 1],
        }
    }
}

/// One condition's row.
#[derive(Clone, Debug, Serialize)]
pub struct ConditionRow {
    /// Condition.
    pub condition: Condition,
    /// Terminal progress error (mm).
    pub progress_error: Spread,
    /// Trials whose measured phase completed.
    pub completed: usize,
    /// Trials whose run the verdict calls a success.
    pub succeeded: usize,
    /// Trials run.
    pub trials: usize,
    /// (label, spread) of each retained relation error.
    pub retained: Vec<(String, Spread)>,
    /// Cosine similarity of lock and progress forces (lock only).
    pub cosine: Option<Spread>,
}

/// One composition's rows and whether it reproduces the lock effect.
#[derive(Clone, Debug, Serialize)]
pub struct CompositionRow {
    /// The paper's name.
    pub name: String,
    /// Scene.
    pub scene: String,
    /// Relation condition, then lock condition.
    pub conditions: Vec<ConditionRow>,
    /// Lock median minus relation median (mm).
    pub increase: f64,
    /// Every trial.
    pub trials: Vec<Trial>,
    /// Why the composition did not run.
    pub skipped: Option<String>,
}

/// What the ablation must show: every relation trial completed within `RELATION_BOUND` mm and
/// each lock median at least `LOCK_EFFECT` mm worse.
pub const RELATION_BOUND: f64 = 1.0;
/// See [`RELATION_BOUND`].
pub const LOCK_EFFECT: f64 = 20.0;

impl CompositionRow {
    /// Whether this composition reproduces the lock effect.
    pub fn reproduces(&self) -> bool {
        let [relation, lock] = self.conditions.as_slice() else {
            return false;
        };
        self.skipped.is_none()
            && relation.completed == relation.trials
            && relation.progress_error.max <= RELATION_BOUND
            && lock.progress_error.median - relation.progress_error.median >= LOCK_EFFECT
    }
}

fn relation<'a>(family: &'a Family, id: &str) -> Result<&'a TypedRelation, String> {
    family
        .typed
        .relations
        .iter()
        .find(|r| r.id == id)
        .ok_or_else(|| format!("no relation `{id}` in the topology"))
}

fn bindings(r: &TypedRelation) -> Result<(&ResolvedBinding, &ResolvedBinding), String> {
    r.subject
        .as_ref()
        .zip(r.reference.as_ref())
        .ok_or_else(|| format!("relation `{}` has no subject and reference", r.id))
}

/// The progress relation's terminal error (mm): its residual when the phase ended, as the
/// paper reports it ("the residuals recorded before the completion check"). Held objects'
/// features are placed by the object's observed pose every step, so the residual is the
/// simulator's state of the object, not the grasp assumed at pick-up.
fn progress_error(progress: &TypedRelation, residual: Option<&Vec<f64>>) -> f64 {
    let (Some(x), TypedAction::Continuous { registration, .. }) = (residual, &progress.action)
    else {
        return f64::NAN;
    };
    // What is left of the progress coordinate the form declares: for a margin (a clearance)
    // what is left to rise, for an equality (a contact, a path endpoint) its distance.
    let Some(progress) = registration.form.info().behaviour.progress else {
        return f64::NAN;
    };
    let value = x.get(progress).copied().unwrap_or(f64::NAN);
    match registration.sense {
        relations::Sense::Inequality => (-value).max(0.0) * 1e3,
        relations::Sense::Equality => value.abs() * 1e3,
    }
}

/// A retained relation's error over samples `window`.
fn retained_error(
    family: &Family,
    r: &TypedRelation,
    how: Retained,
    track: &Track,
    window: std::ops::RangeInclusive<usize>,
) -> f64 {
    let Ok((s, rb)) = bindings(r) else {
        return f64::NAN;
    };
    let (mut worst, mut touching, mut samples) = (0f64, 0usize, 0usize);
    for i in window {
        let (Some(subject), Some(reference)) = (
            feature_at(&family.catalog, track, s, i),
            feature_at(&family.catalog, track, rb, i),
        ) else {
            continue;
        };
        samples += 1;
        match (how, subject, reference) {
            (Retained::Transverse, AnyPrimitive::Line(a), AnyPrimitive::Line(b)) => {
                let w = a.point() - b.point();
                let off = w - b.direction() * w.dot(&b.direction());
                worst = worst.max(off.norm() * 1e3);
            }
            (Retained::PlaneAngle, AnyPrimitive::Plane(a), AnyPrimitive::Plane(b)) => {
                worst = worst.max(undirected_angle(a.normal(), b.normal()));
            }
            (Retained::Contact, AnyPrimitive::Point(p), AnyPrimitive::Plane(b)) => {
                if (p.position() - b.point()).dot(&b.normal()).abs() <= 0.002 {
                    touching += 1;
                }
            }
            (Retained::Direction, a, b) => {
                let dir = |p: &AnyPrimitive| match p {
                    AnyPrimitive::Direction(d) => Some(d.vector()),
                    AnyPrimitive::Line(l) => Some(l.direction()),
                    _ => None,
                };
                if let (Some(a), Some(b)) = (dir(&a), dir(&b)) {
                    worst = worst.max(undirected_angle(a, b));
                }
            }
            _ => return f64::NAN,
        }
    }
    match how {
        _ if samples == 0 => f64::NAN,
        Retained::Contact => 100.0 * touching as f64 / samples as f64,
        _ => worst,
    }
}

fn measure(
    family: &Family,
    c: &Composition,
    condition: Condition,
    seed: u64,
    report: &Report,
    track: &Track,
) -> Result<Trial, String> {
    let phase = report
        .phases
        .iter()
        .find(|p| p.name == c.phase)
        .ok_or_else(|| format!("phase `{}` never began", c.phase))?;
    let end = phase.end.unwrap_or(report.duration);
    let (Some(first), Some(last)) = (track.sample_at(phase.start), track.sample_at(end)) else {
        return Err("no samples in the phase".into());
    };
    let progress = relation(family, c.progress)?;
    let retained = c
        .retained
        .iter()
        .map(|(id, how)| {
            relation(family, id)
                .map(|r| finite_or_nan(retained_error(family, r, *how, track, first..=last)))
        })
        .collect::<Result<Vec<f64>, String>>()?;
    let cosines: Vec<f64> = report
        .probe
        .iter()
        .filter(|[t, _]| (phase.start..=end).contains(t))
        .map(|[_, c]| *c)
        .collect();
    Ok(Trial {
        seed,
        condition,
        completed: phase.completed,
        success: report.success,
        progress_error: finite_or_nan(progress_error(progress, phase.residuals.get(c.progress))),
        retained,
        // No finite cosine is no cosine, as in a line (where NaN is `null`, read as none).
        cosine: Some(Spread::of(&cosines).median).filter(|m| m.is_finite()),
        error: None,
    })
}

/// What decides the sweep's items.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    /// Seeds per composition and condition: 0 to `seeds - 1`.
    pub seeds: u64,
    /// The physics step; shards written before it existed ran at the default.
    #[serde(default)]
    pub timestep: sim::session::Timestep,
    /// The robot (a shipped robot's name or a description's path); shards written before it
    /// existed ran the Panda.
    #[serde(default = "sim::session::default_robot")]
    pub robot: String,
}

const CONDITIONS: [Condition; 2] = [Condition::Relation, Condition::Lock];

impl Params {
    /// The items, composition by composition, relation before lock, seed by seed:
    /// `SCENE/CONDITION/seedN`.
    pub fn keys(&self) -> Vec<String> {
        let mut keys = Vec::new();
        for c in &COMPOSITIONS {
            for condition in CONDITIONS {
                for seed in 0..self.seeds {
                    keys.push(format!("{}/{}/seed{seed}", c.scene, condition.name()));
                }
            }
        }
        keys
    }

    /// Item `i`'s composition (its index in [`COMPOSITIONS`]), condition and seed.
    fn item(&self, i: usize) -> (usize, Condition, u64) {
        let seeds = self.seeds.max(1) as usize;
        (
            i / (2 * seeds),
            CONDITIONS[i / seeds % 2],
            (i % seeds) as u64,
        )
    }
}

impl Condition {
    /// `relation` or `lock`.
    pub fn name(self) -> &'static str {
        match self {
            Condition::Relation => "relation",
            Condition::Lock => "lock",
        }
    }
}

/// One item's result.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ItemResult {
    /// The trial, measured or with why it could not be.
    Trial(Trial),
    /// The composition's topology did not load.
    NotRun(String),
}

/// How many runs the ablation makes.
pub fn runs(seeds: u64) -> u64 {
    COMPOSITIONS.len() as u64 * 2 * seeds
}

/// Every composition's topology, loaded and validated once, or why it cannot run.
pub struct Compositions(Vec<Result<Family, String>>);

impl Compositions {
    /// Loads the compositions' topologies from the repository at `root`.
    pub fn load(root: &Path, robot: &str) -> Compositions {
        Compositions(
            COMPOSITIONS
                .iter()
                .map(|c| load_topology(root, (c.scene, robot), c.topology))
                .collect(),
        )
    }
}

/// Runs item `i` of the sweep (`params.keys()[i]`); `out` gets its report
/// (`out/SCENE/CONDITION/seedN/`).
pub fn run_item(
    compositions: &Compositions,
    params: &Params,
    i: usize,
    out: Option<&Path>,
) -> ItemResult {
    let (k, condition, seed) = params.item(i);
    let c = &COMPOSITIONS[k];
    let family = match &compositions.0[k] {
        Err(why) => return ItemResult::NotRun(why.clone()),
        Ok(family) => family,
    };
    let locked = condition == Condition::Lock;
    let options = RunOptions {
        seed,
        video: false,
        lock: locked.then(|| (c.locked.to_string(), c.coordinate)),
        lock_phase: locked.then(|| c.phase.to_string()),
        probe: locked.then(|| c.progress.to_string()),
        timestep: params.timestep,
        robot: params.robot.clone(),
        ..Default::default()
    };
    let dir = out.map(|o| {
        o.join(c.scene)
            .join(condition.name())
            .join(format!("seed{seed}"))
    });
    let trial = run_tracked(
        &family.typed,
        &family.catalog,
        &family.xml,
        &options,
        dir.as_deref(),
    )
    .map_err(|e| e.to_string())
    .and_then(|(report, track)| measure(family, c, condition, seed, &report, &track))
    .unwrap_or_else(|error| Trial {
        seed,
        condition,
        completed: false,
        success: false,
        progress_error: f64::NAN,
        retained: vec![f64::NAN; c.retained.len()],
        cosine: None,
        error: Some(error),
    });
    ItemResult::Trial(trial)
}

fn condition_row(c: &Composition, condition: Condition, trials: &[Trial]) -> ConditionRow {
    let these: Vec<&Trial> = trials.iter().filter(|t| t.condition == condition).collect();
    let cosines: Vec<f64> = these.iter().filter_map(|t| t.cosine).collect();
    ConditionRow {
        condition,
        progress_error: Spread::of(&these.iter().map(|t| t.progress_error).collect::<Vec<_>>()),
        completed: these.iter().filter(|t| t.completed).count(),
        succeeded: these.iter().filter(|t| t.success).count(),
        trials: these.len(),
        retained: c
            .retained
            .iter()
            .enumerate()
            .map(|(n, (id, how))| {
                let values: Vec<f64> = these.iter().map(|t| t.retained[n]).collect();
                (format!("{id}: {}", how.label()), Spread::of(&values))
            })
            .collect(),
        cosine: (!cosines.is_empty()).then(|| Spread::of(&cosines)),
    }
}

/// Table IV's closed-loop rows from every item's result, in `params.keys()` order; a
/// composition that did not load is a row that says why.
pub fn assemble(params: &Params, results: &[ItemResult]) -> Vec<CompositionRow> {
    let per = 2 * params.seeds as usize;
    COMPOSITIONS
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let mine = &results[k * per..(k + 1) * per];
            let skipped = mine.iter().find_map(|r| match r {
                ItemResult::NotRun(why) => Some(why.clone()),
                ItemResult::Trial(_) => None,
            });
            let trials: Vec<Trial> = match skipped {
                Some(_) => Vec::new(),
                None => mine
                    .iter()
                    .filter_map(|r| match r {
                        ItemResult::Trial(t) => Some(t.clone()),
                        ItemResult::NotRun(_) => None,
                    })
                    .collect(),
            };
            let conditions: Vec<ConditionRow> = CONDITIONS
                .into_iter()
                .map(|condition| condition_row(c, condition, &trials))
                .collect();
            CompositionRow {
                name: c.name.into(),
                scene: c.scene.into(),
                increase: conditions[1].progress_error.median - conditions[0].progress_error.median,
                conditions,
                trials,
                skipped,
            }
        })
        .collect()
}
