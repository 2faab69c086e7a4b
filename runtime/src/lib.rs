//! The taskmap runtime, knowing no simulator: Semantic Topology types and JSON Schema
//! ([`topology`]), scene catalogs ([`catalog`]), the typed validator and C_type ([`validate`]),
//! C_ground ([`ground`]), the world description ([`world`]); the [`robot::Robot`] trait and a
//! pure-Rust Panda ([`panda`]); relation and robot RMP leaves ([`leaf`], [`rmp`],
//! [`collision`], [`lock`]), RMPflow composition ([`flow`]), the safety layer ([`safety`]),
//! the phase executor ([`executor`]) and traces ([`trace`]).
//!
//! In the map (`ARCHITECTURE.md`) it sits above `relations` and below `planner` and `sim`; it
//! knows no simulator, and a control step allocates nothing.
//!
//! ```
//! let catalog = runtime::catalog::Catalog::parse("inline", r#"{
//!   "scene": "demo", "description": "a block on a table",
//!   "entities": {
//!     "block": {"kind": "object", "body": "block", "meaning": "a cube",
//!               "capabilities": ["graspable"],
//!               "features": {"bottom_center": {"primitive": {"point": [0, 0, -0.025]}, "meaning": "centre of the bottom face"}}},
//!     "table": {"kind": "fixture", "body": "table", "meaning": "the table", "capabilities": ["support"],
//!               "features": {"top": {"primitive": {"plane": {"point": [0, 0, 0], "normal": [0, 0, 1]}}, "meaning": "its top surface"}}}
//!   }}"#).unwrap();
//! let topology = serde_json::json!({
//!   "entities": [{"id": "b", "ref": "block"}, {"id": "t", "ref": "table"}],
//!   "relations": [{"id": "lift", "type": "CLEAR_SUPPORT",
//!                  "subject": {"entity": "b", "feature": "bottom_center"},
//!                  "reference": {"entity": "t", "feature": "tpo"}}],
//!   "phases": [{"name": "lift", "active": ["lift"]}]});
//! let v = runtime::validate::validate(&topology, &catalog);
//! assert!(!v.is_valid());
//! assert_eq!(v.diagnostics[0].code, "unknown-feature");
//! assert_eq!(v.diagnostics[0].pointer, "/relations/0/reference/feature");
//! assert_eq!(v.diagnostics[0].hint.as_deref(), Some("did you mean `top`?"));
//! ```

pub mod carry;
pub mod catalog;
pub mod collision;
pub mod configurations;
pub mod diagnostic;
pub mod executor;
pub mod fixture;
pub mod flow;
pub mod ground;
pub mod leaf;
pub mod lock;
pub mod panda;
pub mod recovery;
pub mod rmp;
pub mod robot;
pub mod safety;
pub mod scene_measure;
pub mod topology;
pub mod trace;
pub mod validate;
pub mod verdict;
pub mod world;

pub use relations;
