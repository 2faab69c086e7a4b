//! Quality measures a scene declares that are not relations — no contact with an obstacle,
//! the share of a marked path covered, a line kept pointing at a point — as catalog data
//! (`"measures": [{"no_contact": ["part", "obstacle"]}, …]`). The simulator evaluates them on what
//! it recorded and reports them beside the relations verified in the world; no code names a
//! scene to decide what they are.

use relations::Kind;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::diagnostic::Diagnostic;
use crate::topology::Quantity;

/// The name that stands for every body of the robot in a `no_contact` pair.
pub const ROBOT: &str = "robot";

/// A catalog feature: `[entity, feature]`.
pub type FeatureRef = [String; 2];

/// One scene measure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SceneMeasure {
    /// The two entities (or an entity and `robot`) never touch during the run.
    NoContact([String; 2]),
    /// A point covers a share of a marked path while in contact.
    Coverage(Coverage),
    /// A line keeps pointing at a point while another point stays near a path.
    Pointing(Pointing),
}

/// A share of a marked path: from a line's point along its direction for `extent` (a length),
/// or around a circle from its start, right-handed about its normal, for `extent` (an angle).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Coverage {
    /// The point that sweeps (`["tool", "tip"]`).
    pub point: FeatureRef,
    /// The marked path: a line or a circle.
    pub path: FeatureRef,
    /// How much of the path is marked.
    pub extent: Quantity,
    /// A plane the point must touch while it sweeps; without one, the path itself.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub on: Option<FeatureRef>,
    /// How close counts as touching.
    pub within: Quantity,
    /// The least share covered (%).
    pub at_least_percent: f64,
}

/// A line pointing at a point, measured while `near` holds — and, when the topology relates
/// the line to the point, once the first phase that relates them has ended: a pointing is
/// kept from when it is established.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Pointing {
    /// The line (`["camera", "optical_axis"]`).
    pub line: FeatureRef,
    /// The point it aims at.
    pub toward: FeatureRef,
    /// The largest angle allowed.
    pub within: Quantity,
    /// When the measure applies.
    pub near: Near,
}

/// A point within a distance of a path (a line or a circle).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Near {
    /// The point.
    pub point: FeatureRef,
    /// The path.
    pub path: FeatureRef,
    /// How close.
    pub within: Quantity,
}

/// What checking measures needs to know of the scene they measure: which entities it has,
/// which features each has, and their kinds. The catalog provides it; this module needs no
/// catalog type of its own.
pub trait Scene {
    /// Every entity's name.
    fn entity_names(&self) -> Vec<&str>;
    /// An entity's feature names, or `None` when there is no such entity.
    fn feature_names(&self, entity: &str) -> Option<Vec<&str>>;
    /// The kind of an entity's feature (`None` when its primitive does not build).
    fn feature_kind(&self, entity: &str, feature: &str) -> Option<Kind>;
}

/// Checks a scene's measures: entities and features exist with the kinds each role needs,
/// and quantities have the right dimension.
pub fn check(measures: &[SceneMeasure], scene: &dyn Scene) -> Vec<Diagnostic> {
    let mut c = Checker {
        scene,
        out: Vec::new(),
    };
    let entities = scene.entity_names();
    for (i, m) in measures.iter().enumerate() {
        let at = format!("/measures/{i}");
        match m {
            SceneMeasure::NoContact(pair) => {
                for (j, name) in pair.iter().enumerate() {
                    if name != ROBOT && !entities.contains(&name.as_str()) {
                        c.out.push(
                            Diagnostic::error(
                                "unknown-entity",
                                format!("{at}/no_contact/{j}"),
                                format!("`{name}` is neither a catalog entity nor `{ROBOT}`"),
                            )
                            .suggest(name, entities.iter().copied().chain([ROBOT])),
                        );
                    }
                }
            }
            SceneMeasure::Coverage(cov) => {
                let at = format!("{at}/coverage");
                c.feature(&cov.point, &format!("{at}/point"), &[Kind::Point]);
                let path = c.feature(
                    &cov.path,
                    &format!("{at}/path"),
                    &[Kind::Line, Kind::Circle],
                );
                if let Some(on) = &cov.on {
                    c.feature(on, &format!("{at}/on"), &[Kind::Plane]);
                }
                let extent = if path == Some(Kind::Circle) {
                    "angle"
                } else {
                    "length"
                };
                c.quantity(&cov.extent, &format!("{at}/extent"), extent);
                c.quantity(&cov.within, &format!("{at}/within"), "length");
                if !(cov.at_least_percent > 0.0 && cov.at_least_percent <= 100.0) {
                    c.out.push(Diagnostic::error(
                        "out-of-range",
                        format!("{at}/at_least_percent"),
                        format!("{} is not a share in (0, 100]", cov.at_least_percent),
                    ));
                }
            }
            SceneMeasure::Pointing(p) => {
                let at = format!("{at}/pointing");
                c.feature(&p.line, &format!("{at}/line"), &[Kind::Line]);
                c.feature(&p.toward, &format!("{at}/toward"), &[Kind::Point]);
                c.quantity(&p.within, &format!("{at}/within"), "angle");
                c.feature(&p.near.point, &format!("{at}/near/point"), &[Kind::Point]);
                c.feature(
                    &p.near.path,
                    &format!("{at}/near/path"),
                    &[Kind::Line, Kind::Circle],
                );
                c.quantity(&p.near.within, &format!("{at}/near/within"), "length");
            }
        }
    }
    c.out
}

struct Checker<'a> {
    scene: &'a dyn Scene,
    out: Vec<Diagnostic>,
}

impl Checker<'_> {
    /// The feature's kind when it exists and has one of `kinds`.
    fn feature(&mut self, f: &FeatureRef, at: &str, kinds: &[Kind]) -> Option<Kind> {
        let [entity, feature] = f;
        let Some(features) = self.scene.feature_names(entity) else {
            let d = Diagnostic::error(
                "unknown-entity",
                format!("{at}/0"),
                format!("`{entity}` is not a catalog entity"),
            )
            .suggest(entity, self.scene.entity_names());
            self.out.push(d);
            return None;
        };
        if !features.contains(&feature.as_str()) {
            let d = Diagnostic::error(
                "unknown-feature",
                format!("{at}/1"),
                format!("`{entity}` has no feature `{feature}`"),
            )
            .suggest(feature, features);
            self.out.push(d);
            return None;
        }
        let kind = self.scene.feature_kind(entity, feature)?;
        if !kinds.contains(&kind) {
            let wanted: Vec<String> = kinds.iter().map(|k| k.to_string()).collect();
            self.out.push(Diagnostic::error(
                "feature-kind",
                at.to_string(),
                format!(
                    "`{entity}.{feature}` is a {kind}; this needs a {}",
                    wanted.join(" or ")
                ),
            ));
            return None;
        }
        Some(kind)
    }

    fn quantity(&mut self, q: &Quantity, at: &str, quantity: &str) {
        if q.unit.quantity() != quantity {
            self.out.push(Diagnostic::error(
                "wrong-unit",
                format!("{at}/unit"),
                format!("expected a {quantity}, not a {}", q.unit.quantity()),
            ));
        } else if !(q.value.is_finite() && q.value > 0.0) {
            self.out.push(Diagnostic::error(
                "out-of-range",
                format!("{at}/value"),
                format!("{} is not a positive {quantity}", q.value),
            ));
        }
    }
}
