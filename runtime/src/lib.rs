//! The taskmap runtime: Semantic Topology types and validation, C_type/C_ground, RMP leaves,
//! RMPflow composition, the phase and event executor and the safety layer.
//!
//! This crate is a skeleton until the topology and runtime issues land; today it re-exports
//! the relation registry that C_type will use.
//!
//! ```
//! let form = runtime::relations::registry::form("plane_coincidence").unwrap();
//! assert_eq!(form.info().rank, 3);
//! ```

pub use relations;
