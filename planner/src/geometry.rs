//! Condition G's geometric specification: what a language model must restate, per relation,
//! when the interface does not delegate relation geometry to the compiler.
//!
//! The words are a closed vocabulary so that a specification can be compared with an oracle
//! deterministically. The compiler never reads them: a G topology is executed through the same
//! registered forms as an R topology, after [`split`] removes the specifications.

use std::collections::BTreeSet;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// Which operand a component belongs to.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Operand {
    /// The relation's subject feature.
    Subject,
    /// The relation's reference feature.
    Reference,
}

/// A component of a feature's primitive.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Part {
    /// A point, or a point on a line.
    Point,
    /// A line's or a direction's unit vector.
    Direction,
    /// A plane's unit normal.
    Normal,
    /// A plane's offset along its normal.
    Offset,
    /// A circle's or sphere's centre.
    Center,
    /// A circle's axis (its plane's normal).
    Axis,
    /// A circle's or sphere's radius.
    Radius,
    /// A frame's origin.
    Position,
    /// A frame's orientation.
    Orientation,
}

/// One observed component.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, JsonSchema,
)]
#[serde(deny_unknown_fields)]
pub struct Observed {
    /// Whose component.
    pub operand: Operand,
    /// Which component.
    pub part: Part,
}

/// A relative quantity a relation drives to its target or bounds.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Constrained {
    /// The angle between two directions, axes or normals (two rotational coordinates).
    DirectionAngle,
    /// The perpendicular distance between two lines (two translational coordinates).
    LineDistance,
    /// The signed distance along the reference plane's normal.
    SignedPlaneOffset,
    /// The full relative position of two points or frame origins.
    PointPosition,
    /// The full relative orientation of two frames.
    Orientation,
    /// The distance of a point from a path (line or circle), across it.
    PathTransverse,
    /// The position of a point along a path (arc angle or distance travelled).
    PathProgress,
}

/// A relative freedom a relation leaves open.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Freedom {
    /// Every translation.
    TranslationAll,
    /// Translation along the aligned line.
    TranslationAlongLine,
    /// Translation within the reference plane.
    TranslationInPlane,
    /// Every rotation about the subject point.
    RotationAll,
    /// Rotation about the aligned line or direction.
    RotationAboutLine,
    /// Rotation about the aligned plane normal.
    RotationAboutNormal,
    /// Motion along the reference path.
    MotionAlongPath,
}

/// Whether the constrained quantities are held at a value or bounded.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ConditionKind {
    /// Driven to the target value.
    Equality,
    /// Kept on one side of a bound.
    Inequality,
}

/// The geometric specification condition G requires of every non-event relation.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GeometricSpec {
    /// Components of the subject and reference features the relation reads.
    pub observed: BTreeSet<Observed>,
    /// Relative quantities the relation drives or bounds.
    pub constrained: BTreeSet<Constrained>,
    /// Relative freedoms the relation leaves open (empty when none).
    pub preserved: BTreeSet<Freedom>,
    /// Equality or inequality.
    pub condition: ConditionKind,
    /// Names of the phases in which the relation is active.
    pub scope: BTreeSet<String>,
}

/// The allowed words, one line per field, for the G prompt.
pub fn vocabulary() -> String {
    fn words<T: Serialize>(all: &[T]) -> String {
        all.iter()
            .map(|w| {
                serde_json::to_value(w)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_string))
                    .unwrap_or_default()
            })
            .collect::<Vec<_>>()
            .join(", ")
    }
    use Constrained as C;
    use Freedom as F;
    use Part as P;
    [
        format!(
            "- operand: {}",
            words(&[Operand::Subject, Operand::Reference])
        ),
        format!(
            "- part: {}",
            words(&[
                P::Point,
                P::Direction,
                P::Normal,
                P::Offset,
                P::Center,
                P::Axis,
                P::Radius,
                P::Position,
                P::Orientation
            ])
        ),
        format!(
            "- constrained: {}",
            words(&[
                C::DirectionAngle,
                C::LineDistance,
                C::SignedPlaneOffset,
                C::PointPosition,
                C::Orientation,
                C::PathTransverse,
                C::PathProgress
            ])
        ),
        format!(
            "- preserved: {}",
            words(&[
                F::TranslationAll,
                F::TranslationAlongLine,
                F::TranslationInPlane,
                F::RotationAll,
                F::RotationAboutLine,
                F::RotationAboutNormal,
                F::MotionAlongPath
            ])
        ),
        format!(
            "- condition: {}",
            words(&[ConditionKind::Equality, ConditionKind::Inequality])
        ),
    ]
    .join("\n")
}

/// The JSON Schema of a G topology: the topology schema with an optional `geometry` on every
/// relation (required by the prompt for all but gripper commands; the scorer checks it).
pub fn schema() -> Value {
    let mut topology = serde_json::to_value(schemars::schema_for!(semantics::topology::Topology))
        .expect("a schema serialises");
    let spec =
        serde_json::to_value(schemars::schema_for!(GeometricSpec)).expect("a schema serialises");
    let defs = topology
        .get_mut("$defs")
        .and_then(Value::as_object_mut)
        .expect("the topology schema has $defs");
    if let Some(spec_defs) = spec.get("$defs").and_then(Value::as_object) {
        for (k, v) in spec_defs {
            defs.insert(k.clone(), v.clone());
        }
    }
    let mut spec_root = spec.as_object().cloned().unwrap_or_default();
    spec_root.remove("$defs");
    spec_root.remove("$schema");
    defs.insert("GeometricSpec".into(), Value::Object(spec_root));
    let relation = defs
        .get_mut("Relation")
        .and_then(|r| r.get_mut("properties"))
        .and_then(Value::as_object_mut)
        .expect("the topology schema defines Relation's properties");
    relation.insert(
        "geometry".into(),
        serde_json::json!({
            "description": "Condition G: the relation's geometric specification (every relation but gripper commands).",
            "$ref": "#/$defs/GeometricSpec"
        }),
    );
    topology
}

/// A G topology split into the plain topology the validator and compiler see and, per
/// relation in order, its geometry value as written (`None` where absent).
pub fn split(value: &Value) -> (Value, Vec<Option<Value>>) {
    let mut plain = value.clone();
    let mut specs = Vec::new();
    if let Some(relations) = plain.get_mut("relations").and_then(Value::as_array_mut) {
        for r in relations {
            specs.push(r.as_object_mut().and_then(|o| o.remove("geometry")));
        }
    }
    (plain, specs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schema_has_geometry_and_its_words() {
        let s = schema();
        assert!(s["$defs"]["Relation"]["properties"]["geometry"].is_object());
        let text = s.to_string();
        for w in [
            "signed_plane_offset",
            "motion_along_path",
            "orientation",
            "inequality",
        ] {
            assert!(text.contains(w), "{w}");
        }
        assert!(vocabulary().contains("translation_along_line"));
    }

    #[test]
    fn split_removes_geometry_only() {
        let v = serde_json::json!({"entities": [], "relations": [{"id": "a", "geometry": {"x": 1}}, {"id": "b"}], "phases": []});
        let (plain, specs) = split(&v);
        assert_eq!(plain["relations"][0], serde_json::json!({"id": "a"}));
        assert_eq!(specs, vec![Some(serde_json::json!({"x": 1})), None]);
    }
}
