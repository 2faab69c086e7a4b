//! The typed semantic relations of the paper's Table I (defined beside the relation compiler,
//! which checks each form's registrations against it).

pub use relations_core::vocabulary::{RelationType, TypeSpec};
