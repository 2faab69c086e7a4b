//! The Semantic Topology G_s = (E, R, S) as a language model or a person writes it.
//!
//! These types define the published JSON Schema (`taskmap schema topology`); the validator
//! reads the same shape from untyped JSON so that it can report every problem at once with a
//! JSON pointer.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A task specification: entities, typed relations, and ordered phases.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Topology {
    /// Task entities, each bound to a name in the scene catalog.
    pub entities: Vec<Entity>,
    /// Continuous relations to achieve or maintain, and discrete events.
    pub relations: Vec<Relation>,
    /// Phases in execution order; each names the relations active in it.
    pub phases: Vec<Phase>,
}

/// An object, part, robot link or frame of the scene, under a task-local id.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Entity {
    /// Task-local id that relations refer to (e.g. `red`).
    pub id: String,
    /// The catalog name it is bound to (e.g. `red_block`); see `taskmap world SCENE`.
    #[serde(rename = "ref")]
    pub catalog: String,
}

/// An entity, optionally narrowed to one of its catalog features.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Binding {
    /// Entity id.
    pub entity: String,
    /// Feature name from the catalog (e.g. `bottom`); absent means the entity's own frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feature: Option<String>,
}

/// A distance or angle the user actually stated.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Quantity {
    /// The number as stated.
    pub value: f64,
    /// Its unit.
    pub unit: Unit,
}

/// Units of user-stated quantities.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub enum Unit {
    /// Metres.
    #[serde(rename = "m")]
    M,
    /// Centimetres.
    #[serde(rename = "cm")]
    Cm,
    /// Millimetres.
    #[serde(rename = "mm")]
    Mm,
    /// Degrees.
    #[serde(rename = "deg")]
    Deg,
    /// Radians.
    #[serde(rename = "rad")]
    Rad,
}

impl Unit {
    /// Parses a unit name.
    pub fn parse(text: &str) -> Option<Unit> {
        Some(match text {
            "m" => Unit::M,
            "cm" => Unit::Cm,
            "mm" => Unit::Mm,
            "deg" => Unit::Deg,
            "rad" => Unit::Rad,
            _ => return None,
        })
    }

    /// Its symbol as a topology writes it (`cm`, `deg`).
    pub fn symbol(self) -> &'static str {
        match self {
            Unit::M => "m",
            Unit::Cm => "cm",
            Unit::Mm => "mm",
            Unit::Deg => "deg",
            Unit::Rad => "rad",
        }
    }

    /// `length` or `angle`.
    pub fn quantity(self) -> &'static str {
        match self {
            Unit::M | Unit::Cm | Unit::Mm => "length",
            Unit::Deg | Unit::Rad => "angle",
        }
    }

    /// Factor to SI (metres, radians).
    pub fn to_si(self) -> f64 {
        match self {
            Unit::M | Unit::Rad => 1.0,
            Unit::Cm => 1e-2,
            Unit::Mm => 1e-3,
            Unit::Deg => std::f64::consts::PI / 180.0,
        }
    }
}

/// The registered relation vocabulary (Table I of the paper).
pub use relations::vocabulary::RelationType as RelationTypeName;

/// Mode arguments a_γ: the alignment condition, the gripper command, or the target state.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Mode {
    /// For ALIGN_AFFORDANCES: which alignment (e.g. `plane_coincidence`, `line_coincidence`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alignment: Option<String>,
    /// For GRIPPER_COMMAND: `open` or `close`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command: Option<GripperCommand>,
    /// For ACTUATE_AFFORDANCE: a named state of the articulation (e.g. `open`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub state: Option<String>,
}

/// A gripper command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum GripperCommand {
    /// Open the fingers.
    Open,
    /// Close the fingers (a grasp when an object is between them).
    Close,
}

/// A typed semantic relation γ = (τ, e_s, f_s, e_r, f_r, a_γ, U) or a discrete event.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Relation {
    /// Id that phases refer to.
    pub id: String,
    /// The relation type τ.
    #[serde(rename = "type")]
    pub kind: RelationTypeName,
    /// Subject entity and feature (absent for gripper commands).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subject: Option<Binding>,
    /// Reference entity and feature (absent for gripper commands).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<Binding>,
    /// Mode arguments.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<Mode>,
    /// User constraints U: only distances and angles the user stated, by parameter name
    /// (e.g. `{"gap": {"value": 5, "unit": "mm"}}`). No other number may appear anywhere.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub constraints: BTreeMap<String, Quantity>,
}

/// One phase: the relations active together.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Phase {
    /// Phase name.
    pub name: String,
    /// Ids of the relations active in it.
    pub active: Vec<String>,
}

/// The JSON Schema of a topology, as pretty JSON.
pub fn schema() -> String {
    serde_json::to_string_pretty(&schemars::schema_for!(Topology)).expect("a schema serialises")
}
