//! The scene catalog K: objects, robot links and fixtures with their features as primitives
//! in each entity's local frame, articulations with named states, and capabilities.
//!
//! Catalogs are JSON files (schema: `taskmap schema catalog`). Loading checks every feature
//! and reports problems with JSON pointers; nothing is defaulted silently.

use std::collections::BTreeMap;

use relations::Kind;
use relations::primitive::{AnyPrimitive, Frame, PrimitiveJson};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::diagnostic::{Diagnostic, segment};
use crate::topology::Quantity;

/// A scene catalog.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Catalog {
    /// Scene name (`stacking`).
    pub scene: String,
    /// One-line description for the world description.
    pub description: String,
    /// Entities by catalog name.
    pub entities: BTreeMap<String, CatalogEntity>,
    /// Quality measures that are not relations, reported beside the verdict.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub measures: Vec<crate::scene_measure::SceneMeasure>,
    /// How far a run's seed moves what the scene model places; a simulated scene needs it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub placement: Option<Placement>,
    /// The robot whose hand it holds as [`HAND`] (its description's name); not in the file.
    #[serde(skip)]
    #[schemars(skip)]
    pub robot: String,
    /// That robot's title, for the world description; not in the file.
    #[serde(skip)]
    #[schemars(skip)]
    pub robot_title: String,
}

/// The ranges a seed draws initial conditions from, uniformly: each free object and each
/// articulated fixture moved by up to ± `position` in x and in y and turned by up to ± `yaw`
/// about the vertical, from where the scene model puts it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Placement {
    /// Free objects.
    pub objects: Range,
    /// Articulated fixtures (required when the scene has one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fixtures: Option<Range>,
    /// The least horizontal distance between two free objects' origins (a length): a draw
    /// that puts one closer to another is drawn again, so no seed starts with objects
    /// overlapping or too close for the open hand to pass between them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance: Option<Quantity>,
    /// What limits the ranges in this scene, in one line.
    pub why: String,
}

impl Placement {
    /// The clearance in metres (0 when the catalog declares none).
    pub fn clearance_si(&self) -> f64 {
        self.clearance
            .as_ref()
            .map_or(0.0, |c| c.value * c.unit.to_si())
    }
}

/// The play of fits by quantity: what a verification at rest allows on top of a tolerance.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Play {
    /// On length tolerances (m).
    pub length: f64,
    /// On angle tolerances (rad).
    pub angle: f64,
}

impl std::ops::Add for Play {
    type Output = Play;
    fn add(self, o: Play) -> Play {
        Play {
            length: self.length + o.length,
            angle: self.angle + o.angle,
        }
    }
}

/// One range of initial placement.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// ± in x and in y (a length).
    pub position: Quantity,
    /// ± about the vertical (an angle).
    pub yaw: Quantity,
}

impl Range {
    /// (± metres, ± radians).
    pub fn si(&self) -> (f64, f64) {
        (
            self.position.value * self.position.unit.to_si(),
            self.yaw.value * self.yaw.unit.to_si(),
        )
    }

    fn check(&self, at: &str, out: &mut Vec<Diagnostic>) {
        for (field, q, quantity) in [
            ("position", &self.position, "length"),
            ("yaw", &self.yaw, "angle"),
        ] {
            if q.unit.quantity() != quantity || !q.value.is_finite() || q.value < 0.0 {
                out.push(Diagnostic::error(
                    "wrong-unit",
                    format!("{at}/{field}"),
                    format!("`{field}` is an {quantity} of at least zero, with its unit"),
                ));
            }
        }
    }
}

/// What an entity is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EntityKind {
    /// A movable object.
    Object,
    /// A link of the robot (its pose comes from the robot's kinematics).
    RobotLink,
    /// A fixed part of the scene.
    Fixture,
    /// A reference frame with no body (e.g. `world`).
    Frame,
}

/// What an entity can take part in.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema, PartialOrd, Ord,
)]
#[serde(rename_all = "snake_case")]
pub enum Capability {
    /// Can be grasped by the gripper.
    Graspable,
    /// Can support other objects (tables, bases, boards).
    Support,
    /// Carries a path that features can traverse.
    Path,
    /// Has articulations with named states.
    Articulated,
    /// Is a gripper that opens and closes.
    Gripper,
    /// Is a tool whose features act on other objects.
    Tool,
}

impl Capability {
    /// The JSON name.
    pub fn name(self) -> &'static str {
        match self {
            Capability::Graspable => "graspable",
            Capability::Support => "support",
            Capability::Path => "path",
            Capability::Articulated => "articulated",
            Capability::Gripper => "gripper",
            Capability::Tool => "tool",
        }
    }
}

/// A feature: a primitive in the entity's local frame and what it means.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Feature {
    /// The primitive, in the entity's frame (metres).
    pub primitive: PrimitiveJson,
    /// One line for the world description (no numbers).
    pub meaning: String,
    /// The clearance of a physical fit on this feature, a length (a bore's play around a
    /// peg's axis) or an angle (how far a keyed bore can turn on its peg): how far a part
    /// released onto it can settle from it. Relations to the feature verified at rest allow
    /// it on top of each tolerance of its quantity; the controller's tolerances stay.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub play: Option<Quantity>,
}

/// An articulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Articulation {
    /// Simulator joint name.
    pub joint: String,
    /// The joint's axis as a line in the entity's frame.
    pub axis: PrimitiveJson,
    /// The feature that moves with the joint (e.g. a handle).
    pub handle: String,
    /// Named target states (e.g. `open`, `closed`) as joint angles or positions.
    pub states: BTreeMap<String, Quantity>,
    /// One line for the world description.
    pub meaning: String,
}

/// One catalog entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CatalogEntity {
    /// What it is.
    pub kind: EntityKind,
    /// The simulator body carrying it (absent for pure frames).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<String>,
    /// One line for the world description.
    pub meaning: String,
    /// Capabilities.
    #[serde(default)]
    pub capabilities: Vec<Capability>,
    /// Features by name.
    #[serde(default)]
    pub features: BTreeMap<String, Feature>,
    /// Articulations by name.
    #[serde(default)]
    pub articulations: BTreeMap<String, Articulation>,
}

impl CatalogEntity {
    /// Whether it has a capability.
    pub fn can(&self, c: Capability) -> bool {
        self.capabilities.contains(&c)
    }

    /// The primitive of a feature in the entity's frame; `None` for the entity's own frame.
    pub fn feature_primitive(&self, feature: Option<&str>) -> Option<AnyPrimitive> {
        match feature {
            None => Some(AnyPrimitive::Frame(Frame::from_isometry(
                &nalgebra::Isometry3::identity(),
            ))),
            Some(name) => self
                .features
                .get(name)
                .and_then(|f| f.primitive.build().ok()),
        }
    }

    /// The play a fit on a feature leaves, in metres (zero when none is declared).
    pub fn play(&self, feature: Option<&str>) -> Play {
        let Some(q) = feature
            .and_then(|f| self.features.get(f))
            .and_then(|f| f.play.as_ref())
        else {
            return Play::default();
        };
        let v = q.value * q.unit.to_si();
        match q.unit.quantity() {
            "angle" => Play {
                length: 0.0,
                angle: v,
            },
            _ => Play {
                length: v,
                angle: 0.0,
            },
        }
    }

    /// The kind of a feature (the entity's own frame is a Frame).
    pub fn feature_kind(&self, feature: Option<&str>) -> Option<Kind> {
        self.feature_primitive(feature).map(|p| p.kind())
    }
}

/// Why a catalog was refused.
#[derive(Debug, thiserror::Error)]
pub enum CatalogError {
    /// The file could not be read.
    #[error("cannot read catalog {path}: {source}")]
    Io {
        /// Path.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// Not valid catalog JSON.
    #[error("catalog {path} line {line}, column {column}: {message}")]
    Syntax {
        /// Path.
        path: String,
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        column: usize,
        /// What serde said.
        message: String,
    },
    /// Valid JSON with invalid content.
    #[error("catalog {path} is invalid:\n{}", .diagnostics.iter().map(|d| format!("  {d}")).collect::<Vec<_>>().join("\n"))]
    Invalid {
        /// Path.
        path: String,
        /// Every problem.
        diagnostics: Vec<Diagnostic>,
    },
}

/// The entity topologies call the robot's hand, in every scene: the robot's description
/// supplies it ([`robots::Hand::entity`]), so a topology names no arm.
pub const HAND: &str = "hand";

impl Catalog {
    /// Parses a catalog from text, puts `robot`'s hand in it as [`HAND`] and checks the
    /// whole; `path` names it in messages.
    pub fn parse(
        path: &str,
        text: &str,
        robot: &robots::Description,
    ) -> Result<Catalog, CatalogError> {
        let mut catalog: Catalog =
            serde_json::from_str(text).map_err(|e| CatalogError::Syntax {
                path: path.into(),
                line: e.line(),
                column: e.column(),
                message: e.to_string(),
            })?;
        let mut diagnostics = catalog.bind(robot);
        diagnostics.extend(catalog.check());
        if diagnostics.is_empty() {
            Ok(catalog)
        } else {
            Err(CatalogError::Invalid {
                path: path.into(),
                diagnostics,
            })
        }
    }

    /// Reads a catalog file with `robot`'s hand in it, and checks it.
    pub fn load(
        path: &std::path::Path,
        robot: &robots::Description,
    ) -> Result<Catalog, CatalogError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| CatalogError::Io {
            path: name.clone(),
            source,
        })?;
        Self::parse(&name, &text, robot)
    }

    /// Puts the robot's hand entity in as [`HAND`], its body the description's hand body.
    fn bind(&mut self, robot: &robots::Description) -> Vec<Diagnostic> {
        let at = format!("/entities/{HAND}");
        if self.entities.contains_key(HAND) {
            return vec![Diagnostic::error(
                "robot-entity",
                at,
                format!("the catalog declares `{HAND}`, which the robot's description supplies"),
            )
            .hint("remove it: every scene's hand comes from the robot (`taskmap robots show NAME`)")];
        }
        let mut entity = robot.hand.entity.clone();
        if let Some(map) = entity.as_object_mut() {
            map.insert("body".into(), robot.hand.body.clone().into());
        }
        match serde_json::from_value::<CatalogEntity>(entity) {
            Ok(hand) => {
                self.entities.insert(HAND.into(), hand);
                self.robot = robot.name.clone();
                self.robot_title = robot.title.clone();
                Vec::new()
            }
            Err(e) => vec![Diagnostic::error(
                "robot-entity",
                at,
                format!(
                    "robot `{}`'s hand entity (/hand/entity of its description): {e}",
                    robot.name
                ),
            )],
        }
    }

    /// Semantic checks: primitives build, articulations refer to real features, capabilities
    /// agree, placement ranges have their units.
    pub fn check(&self) -> Vec<Diagnostic> {
        let mut out = Vec::new();
        if let Some(p) = &self.placement {
            p.objects.check("/placement/objects", &mut out);
            let articulated = self.entities.values().any(|e| !e.articulations.is_empty());
            match &p.fixtures {
                Some(f) => f.check("/placement/fixtures", &mut out),
                None if articulated => out.push(Diagnostic::error(
                    "missing-field",
                    "/placement/fixtures",
                    "the scene has an articulated fixture: give its placement range",
                )),
                None => {}
            }
            if let Some(c) = &p.clearance
                && (c.unit.quantity() != "length" || !c.value.is_finite() || c.value < 0.0)
            {
                out.push(Diagnostic::error(
                    "wrong-unit",
                    "/placement/clearance",
                    "`clearance` is a length of at least zero, with its unit",
                ));
            }
        }
        for (name, e) in &self.entities {
            let at = format!("/entities/{}", segment(name));
            if e.kind != EntityKind::Frame && e.body.is_none() {
                out.push(Diagnostic::error(
                    "missing-body",
                    &at,
                    format!("`{name}` is a {:?} but names no simulator body", e.kind),
                ));
            }
            for (fname, f) in &e.features {
                if let Err(err) = f.primitive.build() {
                    out.push(Diagnostic::error(
                        "degenerate-feature",
                        format!("{at}/features/{}/primitive", segment(fname)),
                        format!("feature `{fname}`: {err}"),
                    ));
                }
                if let Some(play) = &f.play
                    && (!matches!(play.unit.quantity(), "length" | "angle")
                        || play.value.is_nan()
                        || play.value < 0.0)
                {
                    out.push(Diagnostic::error(
                        "wrong-unit",
                        format!("{at}/features/{}/play", segment(fname)),
                        "a play is a length or an angle of at least zero (`{\"value\": 2, \"unit\": \"mm\"}`)",
                    ));
                }
                if f.meaning.trim().is_empty() {
                    out.push(Diagnostic::error(
                        "missing-meaning",
                        format!("{at}/features/{}/meaning", segment(fname)),
                        "every feature needs a one-line meaning",
                    ));
                }
            }
            if e.can(Capability::Articulated) == e.articulations.is_empty() {
                out.push(Diagnostic::error(
                    "capability",
                    format!("{at}/capabilities"),
                    "an entity is `articulated` exactly when it lists articulations",
                ));
            }
            for (aname, a) in &e.articulations {
                let aat = format!("{at}/articulations/{}", segment(aname));
                if !e.features.contains_key(&a.handle) {
                    out.push(Diagnostic::error(
                        "unknown-feature",
                        format!("{aat}/handle"),
                        format!(
                            "articulation `{aname}` names handle `{}`, which is not a feature",
                            a.handle
                        ),
                    ));
                }
                match a.axis.build() {
                    Ok(p) if p.kind() == Kind::Line => {}
                    Ok(p) => out.push(Diagnostic::error(
                        "feature-kind",
                        format!("{aat}/axis"),
                        format!("an articulation axis is a line, not a {}", p.kind()),
                    )),
                    Err(err) => out.push(Diagnostic::error(
                        "degenerate-feature",
                        format!("{aat}/axis"),
                        err.to_string(),
                    )),
                }
                if a.states.is_empty() {
                    out.push(Diagnostic::error(
                        "missing-field",
                        format!("{aat}/states"),
                        "an articulation needs at least one named state",
                    ));
                }
            }
        }
        out.extend(crate::scene_measure::check(&self.measures, self));
        out
    }

    /// Whether any entity is a gripper.
    pub fn has_gripper(&self) -> bool {
        self.entities.values().any(|e| e.can(Capability::Gripper))
    }
}

/// The JSON Schema of a catalog.
pub fn schema() -> String {
    serde_json::to_string_pretty(&schemars::schema_for!(Catalog)).expect("a schema serialises")
}

impl crate::scene_measure::Scene for Catalog {
    fn entity_names(&self) -> Vec<&str> {
        self.entities.keys().map(String::as_str).collect()
    }

    fn feature_names(&self, entity: &str) -> Option<Vec<&str>> {
        let e = self.entities.get(entity)?;
        Some(e.features.keys().map(String::as_str).collect())
    }

    fn feature_kind(&self, entity: &str, feature: &str) -> Option<Kind> {
        self.entities.get(entity)?.feature_kind(Some(feature))
    }
}

#[cfg(test)]
mod measure_tests {
    use super::{Catalog, CatalogError};

    #[test]
    fn measures_are_checked_with_pointers() {
        let text = r#"{
          "scene": "demo", "description": "a block on a table",
          "entities": {
            "block": {"kind": "object", "body": "block", "meaning": "a cube",
              "features": {"bottom_center": {"primitive": {"point": [0, 0, -0.025]}, "meaning": "centre"}}},
            "table": {"kind": "fixture", "body": "table", "meaning": "the table",
              "features": {"top": {"primitive": {"plane": {"point": [0, 0, 0], "normal": [0, 0, 1]}}, "meaning": "top"}}}
          },
          "measures": [
            {"no_contact": ["block", "robo"]},
            {"coverage": {"point": ["block", "bottom_center"], "path": ["table", "top"],
                          "extent": {"value": 20, "unit": "deg"}, "within": {"value": 2, "unit": "mm"},
                          "at_least_percent": 120}}
          ]}"#;
        let Err(CatalogError::Invalid { diagnostics, .. }) = Catalog::parse(
            "demo",
            text,
            &robots::shipped("panda").expect("the shipped Panda"),
        ) else {
            panic!("refused");
        };
        let at: Vec<(&str, &str)> = diagnostics
            .iter()
            .map(|d| (d.code, d.pointer.as_str()))
            .collect();
        assert_eq!(
            at,
            [
                ("unknown-entity", "/measures/0/no_contact/1"),
                ("feature-kind", "/measures/1/coverage/path"),
                ("wrong-unit", "/measures/1/coverage/extent/unit"),
                ("out-of-range", "/measures/1/coverage/at_least_percent"),
            ]
        );
        assert_eq!(
            diagnostics[0].hint.as_deref(),
            Some("did you mean `robot`?")
        );
    }
}
