//! The E1 suite: 60 paired instruction items in 11 categories, each with a
//! compiler-independent oracle (`planner/e1/suite.json`).

use std::collections::{BTreeMap, BTreeSet};

use semantics::topology::RelationTypeName;
use serde::Deserialize;
use serde_json::{Value, json};

use crate::geometry::{ConditionKind, Constrained, Freedom, Observed};

/// The suite as shipped.
pub const SUITE_JSON: &str = include_str!("../../e1/suite.json");

/// The whole suite.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Suite {
    /// Format version.
    pub version: u32,
    /// Category names in table order.
    pub categories: Vec<String>,
    /// The entity names of each scene's public description.
    pub scenes: BTreeMap<String, BTreeSet<String>>,
    /// The geometric commitments each relation kind requires and prohibits under G.
    pub profiles: BTreeMap<String, Profile>,
    /// The items.
    pub items: Vec<Item>,
}

/// Required and prohibited geometric commitments of one relation kind.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// The registered forms whose relations this profile describes.
    pub forms: BTreeSet<String>,
    /// Components that must be observed, exactly.
    pub observed: BTreeSet<Observed>,
    /// Quantities that must be constrained.
    pub constrained: BTreeSet<Constrained>,
    /// Freedoms that must be declared preserved.
    pub preserved: BTreeSet<Freedom>,
    /// The condition kind.
    pub condition: ConditionKind,
    /// Quantities whose constraint is an unsupported commitment.
    pub prohibited_constrained: BTreeSet<Constrained>,
    /// Freedoms whose declaration contradicts the relation.
    pub prohibited_preserved: BTreeSet<Freedom>,
}

/// One instruction with its oracle.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Item {
    /// Stable id (`lp-01`).
    pub id: String,
    /// Category.
    pub category: String,
    /// Scene name.
    pub scene: String,
    /// The instruction given to the model.
    pub instruction: String,
    /// The relations the topology must contain, exactly.
    pub relations: Vec<OracleRelation>,
    /// Phases in order, each the indices of the oracle relations active in it.
    pub phases: Vec<Vec<usize>>,
}

/// A binding the oracle requires: the catalog entity, and the feature when the oracle names
/// one (an oracle without a feature accepts any).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OracleBinding {
    /// Catalog name.
    #[serde(rename = "ref")]
    pub catalog: String,
    /// Feature.
    #[serde(default)]
    pub feature: Option<String>,
}

/// A relation the oracle requires.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OracleRelation {
    /// Type.
    #[serde(rename = "type")]
    pub kind: RelationTypeName,
    /// Subject.
    pub subject: OracleBinding,
    /// Reference.
    pub reference: OracleBinding,
    /// Mode fields, exactly.
    #[serde(default)]
    pub mode: BTreeMap<String, String>,
    /// User constraints as stated.
    #[serde(default)]
    pub constraints: BTreeMap<String, semantics::topology::Quantity>,
    /// Name of its profile under G.
    pub geometry: String,
}

/// Why the shipped suite is unusable.
#[derive(Debug, thiserror::Error)]
pub enum SuiteError {
    /// Not the expected JSON.
    #[error("e1 suite: {0}")]
    Parse(#[from] serde_json::Error),
    /// Inconsistent content.
    #[error("e1 suite, item {item}: {message}")]
    Item {
        /// Item id.
        item: String,
        /// What is wrong.
        message: String,
    },
}

impl Suite {
    /// The forms of `registered` that no profile describes, by name: relations retrieving
    /// them have no geometric specification to score under G, so a G item using one cannot be
    /// written until a profile is added. Profiles naming forms that are not registered are
    /// returned second.
    pub fn profile_coverage<'a>(&self, registered: &[&'a str]) -> (Vec<&'a str>, Vec<String>) {
        let described: BTreeSet<&str> = self
            .profiles
            .values()
            .flat_map(|p| p.forms.iter().map(String::as_str))
            .collect();
        let missing = registered
            .iter()
            .copied()
            .filter(|f| !described.contains(f))
            .collect();
        let unknown = described
            .iter()
            .filter(|f| !registered.contains(f))
            .map(|f| f.to_string())
            .collect();
        (missing, unknown)
    }

    /// The shipped suite, checked.
    pub fn shipped() -> Result<Suite, SuiteError> {
        Suite::parse(SUITE_JSON)
    }

    /// Parses and checks a suite: categories, profiles and phase indices must resolve, ids
    /// must be unique.
    pub fn parse(text: &str) -> Result<Suite, SuiteError> {
        let suite: Suite = serde_json::from_str(text)?;
        let mut seen = BTreeSet::new();
        for item in &suite.items {
            let bad = |message: String| SuiteError::Item {
                item: item.id.clone(),
                message,
            };
            if !seen.insert(&item.id) {
                return Err(bad("duplicate id".into()));
            }
            if !suite.scenes.contains_key(&item.scene) {
                return Err(bad(format!("unknown scene `{}`", item.scene)));
            }
            if !suite.categories.contains(&item.category) {
                return Err(bad(format!("unknown category `{}`", item.category)));
            }
            if let Some(r) = item
                .relations
                .iter()
                .find(|r| !suite.profiles.contains_key(&r.geometry))
            {
                return Err(bad(format!("unknown profile `{}`", r.geometry)));
            }
            if item
                .phases
                .iter()
                .flatten()
                .any(|&i| i >= item.relations.len())
            {
                return Err(bad("a phase names a relation index out of range".into()));
            }
        }
        Ok(suite)
    }

    /// The item with an id.
    pub fn item(&self, id: &str) -> Option<&Item> {
        self.items.iter().find(|i| i.id == id)
    }
}

impl Item {
    /// The oracle as a topology (ids chosen here), with condition G's geometry when asked:
    /// a correct answer, used to check the suite against the scenes and to test the scorer.
    pub fn oracle_topology(&self, suite: &Suite, condition: crate::prompt::Condition) -> Value {
        let mut entities: Vec<&str> = Vec::new();
        for r in &self.relations {
            for b in [&r.subject, &r.reference] {
                if !entities.contains(&b.catalog.as_str()) {
                    entities.push(&b.catalog);
                }
            }
        }
        let binding = |b: &OracleBinding| {
            let mut v = json!({"entity": b.catalog});
            if let Some(f) = &b.feature {
                v["feature"] = json!(f);
            }
            v
        };
        let phase_name = |p: usize| format!("phase_{p}");
        let relations: Vec<Value> = self
            .relations
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let mut v = json!({
                    "id": format!("r{i}"),
                    "type": r.kind,
                    "subject": binding(&r.subject),
                    "reference": binding(&r.reference),
                });
                if !r.mode.is_empty() {
                    v["mode"] = json!(r.mode);
                }
                if !r.constraints.is_empty() {
                    v["constraints"] = json!(r.constraints);
                }
                if condition == crate::prompt::Condition::G {
                    let p = &suite.profiles[&r.geometry];
                    let scope: Vec<String> = (0..self.phases.len())
                        .filter(|&k| self.phases[k].contains(&i))
                        .map(phase_name)
                        .collect();
                    v["geometry"] = json!({
                        "observed": p.observed, "constrained": p.constrained, "preserved": p.preserved,
                        "condition": p.condition, "scope": scope,
                    });
                }
                v
            })
            .collect();
        json!({
            "entities": entities.iter().map(|e| json!({"id": e, "ref": e})).collect::<Vec<_>>(),
            "relations": relations,
            "phases": self.phases.iter().enumerate().map(|(k, p)| json!({
                "name": phase_name(k),
                "active": p.iter().map(|i| format!("r{i}")).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
        })
    }
}
