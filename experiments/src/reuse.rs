//! Table V: the same registered forms reused across the task families. Every family's example
//! topology runs in its scene for several seeds, in parallel, and succeeds or fails by its own
//! measures of the simulator's state.
//!
//! The sweep is a list of items, one per family and seed ([`Params::keys`]), each run by
//! [`run_item`] and put into rows by [`assemble`]: a run split into shards
//! ([`crate::shard`]) merges into the same rows.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use relations::vocabulary::RelationType;
use semantics::validate::TypedAction;
use serde::{Deserialize, Serialize};

use sim::mjcf::Collision;
use sim::session::{RunOptions, run};

/// The families of the paper's Table V, in its order.
pub const FAMILIES: [&str; 7] = [
    "stacking",
    "nut_insertion",
    "surface_wiping",
    "cutting",
    "circular_orbit",
    "door_articulation",
    "transfer",
];

/// What decides the sweep's items and their results (not where files go).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    /// Families, in [`FAMILIES`]' order.
    pub families: Vec<String>,
    /// Seeds per family: 0 to `seeds - 1`.
    pub seeds: u64,
    /// What the robot collides with.
    #[serde(with = "CollisionName")]
    pub collision: Collision,
    /// The physics step; shards written before it existed ran at the default.
    #[serde(default)]
    pub timestep: sim::session::Timestep,
    /// The robot (a shipped robot's name or a description's path); shards written before it
    /// existed ran the Panda.
    #[serde(default = "sim::session::default_robot")]
    pub robot: String,
}

/// [`Collision`] in a line, by name.
#[derive(Serialize, Deserialize)]
#[serde(remote = "Collision", rename_all = "lowercase")]
enum CollisionName {
    Primitives,
    Meshes,
}

impl Params {
    /// The items, family by family and seed by seed: `FAMILY/seedN`.
    pub fn keys(&self) -> Vec<String> {
        self.families
            .iter()
            .flat_map(|f| (0..self.seeds).map(move |s| format!("{f}/seed{s}")))
            .collect()
    }

    /// Item `i`'s family (its index in [`Params::families`]) and seed.
    fn item(&self, i: usize) -> (usize, u64) {
        let seeds = self.seeds.max(1) as usize;
        (i / seeds, (i % seeds) as u64)
    }
}

/// One family's row.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// Scene name.
    pub family: String,
    /// Primitive kinds the continuous relations bind.
    pub primitives: Vec<String>,
    /// Relation types used, in Table I order, by abbreviation.
    pub relations: Vec<String>,
    /// Registered forms retrieved.
    pub forms: Vec<String>,
    /// Seeds run.
    pub seeds: u64,
    /// Seeds that completed every phase and met every success measure.
    pub successes: u64,
    /// Per seed: success, and the first failed criterion or phase when not.
    pub outcomes: Vec<Outcome>,
    /// Why the family was not run.
    pub skipped: Option<String>,
}

/// One seed's result.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Outcome {
    /// Seed.
    pub seed: u64,
    /// Completed and measured successful.
    pub success: bool,
    /// What failed.
    pub failure: Option<String>,
    /// Simulated seconds.
    pub duration: f64,
}

/// What a family's topology uses: the row's description columns.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Description {
    /// Primitive kinds the continuous relations bind.
    pub primitives: Vec<String>,
    /// Relation types used, in Table I order, by abbreviation.
    pub relations: Vec<String>,
    /// Registered forms retrieved.
    pub forms: Vec<String>,
}

/// One item's result: the family's description and the seed's outcome, or why the family
/// could not run.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ItemResult {
    /// The run.
    Ran {
        /// The family's description.
        description: Description,
        /// The seed's outcome.
        outcome: Outcome,
    },
    /// The family did not load.
    NotRun {
        /// Why.
        why: String,
    },
}

/// A family's inputs, loaded and validated.
pub struct Family {
    /// Scene name.
    pub name: String,
    /// Its catalog.
    pub catalog: semantics::catalog::Catalog,
    /// The topology, validated against the catalog.
    pub typed: semantics::validate::TypedTopology,
    /// Its MuJoCo bodies.
    pub xml: String,
}

fn load(root: &Path, name: &str, robot: &str) -> Result<Family, String> {
    load_topology(
        root,
        (name, robot),
        &format!("examples/{name}.topology.json"),
    )
}

/// A scene for a robot with a topology file (relative to `root`), validated.
pub fn load_topology(
    root: &Path,
    (name, robot): (&str, &str),
    topology: &str,
) -> Result<Family, String> {
    let robot = sim::robot::description(robot).map_err(|e| e.to_string())?;
    let catalog = semantics::catalog::Catalog::load(
        &sim::scenes_dir().join(format!("{name}.catalog.json")),
        &robot,
    )
    .map_err(|e| e.to_string())?;
    let path = root.join(topology);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let typed = semantics::validate::validate_str(&text, &catalog)?
        .typed
        .ok_or_else(|| format!("{} does not validate", path.display()))?;
    let xml = sim::scene_xml(name)?;
    Ok(Family {
        name: name.into(),
        catalog,
        typed,
        xml,
    })
}

fn describe(typed: &semantics::validate::TypedTopology) -> Description {
    let mut kinds = BTreeSet::new();
    let mut forms = BTreeSet::new();
    let used: BTreeSet<RelationType> = typed.relations.iter().map(|r| r.relation).collect();
    for r in &typed.relations {
        if let TypedAction::Continuous { registration, .. } = &r.action {
            kinds.insert(registration.subject.name());
            kinds.insert(registration.reference.name());
            forms.insert(registration.form.info().name);
        }
    }
    let relations = RelationType::ALL
        .iter()
        .filter(|t| used.contains(t) && !t.is_event())
        .map(|t| t.abbreviation().to_string())
        .collect();
    Description {
        primitives: kinds.into_iter().map(str::to_string).collect(),
        relations,
        forms: forms.into_iter().map(str::to_string).collect(),
    }
}

/// The families of a sweep, loaded and validated once, or why each cannot run.
pub struct Families(Vec<Result<(Family, Description), String>>);

impl Families {
    /// Loads each family's catalog, example topology (validated) and scene model.
    pub fn load(root: &Path, names: &[String], robot: &str) -> Families {
        Families(
            names
                .iter()
                .map(|f| {
                    load(root, f, robot).map(|family| {
                        let description = describe(&family.typed);
                        (family, description)
                    })
                })
                .collect(),
        )
    }
}

/// Runs item `i` of the sweep (`params.keys()[i]`) of the `families` loaded for `params`;
/// `out` gets its report and plot (`out/FAMILY/seedN/`), with its video when `video`.
pub fn run_item(
    families: &Families,
    params: &Params,
    i: usize,
    (out, video): (Option<&Path>, bool),
) -> ItemResult {
    let (k, seed) = params.item(i);
    let (f, description) = match &families.0[k] {
        Err(why) => return ItemResult::NotRun { why: why.clone() },
        Ok(loaded) => loaded,
    };
    let dir: Option<PathBuf> = out.map(|o| o.join(&f.name).join(format!("seed{seed}")));
    let options = RunOptions {
        seed,
        video,
        collision: params.collision,
        timestep: params.timestep,
        robot: params.robot.clone(),
        ..Default::default()
    };
    let outcome = match run(&f.typed, &f.catalog, &f.xml, &options, dir.as_deref()) {
        Err(e) => Outcome {
            seed,
            success: false,
            failure: Some(e.to_string()),
            duration: 0.0,
        },
        Ok(report) => Outcome {
            seed,
            success: report.success,
            failure: report.verdict.reasons.first().cloned(),
            duration: report.duration,
        },
    };
    ItemResult::Ran {
        description: description.clone(),
        outcome,
    }
}

/// Table V's rows from every item's result, in `params.keys()` order: one row per family,
/// its seeds in order; a family that did not load is a row that says why.
pub fn assemble(params: &Params, results: &[ItemResult]) -> Vec<Row> {
    let seeds = params.seeds as usize;
    params
        .families
        .iter()
        .enumerate()
        .map(|(k, family)| {
            let mine = &results[k * seeds..(k + 1) * seeds];
            let why = mine.iter().find_map(|r| match r {
                ItemResult::NotRun { why } => Some(why.clone()),
                ItemResult::Ran { .. } => None,
            });
            let ran: Vec<(&Description, &Outcome)> = mine
                .iter()
                .filter_map(|r| match r {
                    ItemResult::Ran {
                        description,
                        outcome,
                    } => Some((description, outcome)),
                    ItemResult::NotRun { .. } => None,
                })
                .collect();
            match (why, ran.first()) {
                (None, Some((d, _))) => Row {
                    family: family.clone(),
                    primitives: d.primitives.clone(),
                    relations: d.relations.clone(),
                    forms: d.forms.clone(),
                    seeds: params.seeds,
                    successes: ran.iter().filter(|(_, o)| o.success).count() as u64,
                    outcomes: ran.iter().map(|(_, o)| (*o).clone()).collect(),
                    skipped: None,
                },
                (why, _) => Row {
                    family: family.clone(),
                    primitives: Vec::new(),
                    relations: Vec::new(),
                    forms: Vec::new(),
                    seeds: 0,
                    successes: 0,
                    outcomes: Vec::new(),
                    skipped: Some(why.unwrap_or_else(|| "no seeds".into())),
                },
            }
        })
        .collect()
}
