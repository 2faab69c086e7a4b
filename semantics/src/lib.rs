//! taskmap's semantic front end, knowing no controller and no simulator: Semantic Topology
//! types and JSON Schema ([`topology`]), scene catalogs and the measures they declare
//! ([`catalog`], [`scene_measure`]), the typed validator and C_type ([`validate`]) with
//! diagnostics that carry a JSON pointer ([`diagnostic`]), what the robot carries in each
//! phase ([`carry`]), and the world description a language model reads ([`world`]).
//!
//! In the map (`ARCHITECTURE.md`) it sits above `relations` (the registry it types relations
//! against) and below `runtime` (the controller) and `planner`, which needs nothing else.
//!
//! ```
//! let catalog = semantics::catalog::Catalog::parse("inline", r#"{
//!   "scene": "demo", "description": "a block on a table",
//!   "entities": {
//!     "block": {"kind": "object", "body": "block", "meaning": "a cube",
//!               "capabilities": ["graspable"],
//!               "features": {"bottom_center": {"primitive": {"point": [0, 0, -0.025]}, "meaning": "centre of the bottom face"}}},
//!     "table": {"kind": "fixture", "body": "table", "meaning": "the table", "capabilities": ["support"],
//!               "features": {"top": {"primitive": {"plane": {"point": [0, 0, 0], "normal": [0, 0, 1]}}, "meaning": "its top surface"}}}
//!   }}"#, &robots::shipped("panda").expect("the shipped Panda")).unwrap();
//! let topology = serde_json::json!({
//!   "entities": [{"id": "b", "ref": "block"}, {"id": "t", "ref": "table"}],
//!   "relations": [{"id": "lift", "type": "CLEAR_SUPPORT",
//!                  "subject": {"entity": "b", "feature": "bottom_center"},
//!                  "reference": {"entity": "t", "feature": "tpo"}}],
//!   "phases": [{"name": "lift", "active": ["lift"]}]});
//! let v = semantics::validate::validate(&topology, &catalog);
//! assert!(!v.is_valid());
//! assert_eq!(v.diagnostics[0].code, "unknown-feature");
//! assert_eq!(v.diagnostics[0].pointer, "/relations/0/reference/feature");
//! assert_eq!(v.diagnostics[0].hint.as_deref(), Some("did you mean `top`?"));
//! ```

pub mod carry;
pub mod catalog;
pub mod diagnostic;
pub mod scene_measure;
pub mod topology;
pub mod typed;
pub mod validate;
pub mod world;

pub use relations;
