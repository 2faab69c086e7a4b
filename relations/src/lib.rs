//! The registered relation forms of taskmap.
//!
//! In the map (`ARCHITECTURE.md`) it sits above the compiler (`relations-dsl` through
//! `taskmap-macros`) and below `runtime`; a form is its `.rel` file and nothing else.
//!
//! Each form is a `.rel` file under `forms/`, expanded by [`relation_forms`] into a zero-sized
//! type implementing [`RelationForm`]: straight-line `f64` code for x, both local Jacobians
//! and the curvature, proven at compile time to have the declared rank and null directions.
//! [`registry::lookup`] is C_type; [`primitive`] holds the numeric primitives grounding builds.
//!
//! ```
//! use relations::{RelationForm, Sign, Twist, forms::LineCoincidence, primitive::Line};
//! use nalgebra::Vector3;
//!
//! let peg = Line::new(Vector3::new(0.0, 0.0, 0.0), Vector3::z()).unwrap();
//! let nut = Line::new(Vector3::new(0.01, 0.0, 0.3), Vector3::z()).unwrap();
//! let x = LineCoincidence::eval(&nut, &peg, Sign::Plus, &[]);
//! // Directions agree; the nut's axis is 10 mm off the peg's, which the moment part sees.
//! assert!(x.fixed_rows::<3>(0).norm() < 1e-15);
//! assert!((x.fixed_rows::<3>(3).norm() - 0.01).abs() < 1e-12);
//! // Sliding the nut along its axis is invisible to the relation: J_s · (0,0,0, 0,0,1) = 0.
//! let j = LineCoincidence::jac_subject(&nut, &peg, Sign::Plus, &[]);
//! assert!((j * Twist::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0)).norm() < 1e-15);
//! assert_eq!(LineCoincidence::RANK, 4);
//! ```

extern crate self as relations;

pub mod configuration;
pub mod dynamic;
pub mod form;
pub mod forms;
pub mod interpreted;
pub mod motion;
pub mod primitive;
pub mod registry;
pub mod vocabulary;

pub use form::{Evaluation, FormOps, RelationForm, Sign, Twist};
pub use nalgebra;
pub use relations_core::fastmath::{atan2, wrap_angle};
pub use relations_core::kind::Kind;
pub use relations_core::spec::{
    Behaviour, BoundSpec, Capture, ClauseSpec, Cmp, Feature, GeneratorSpec, Motion, OpCounts,
    ParamSpec, PredicateSpec, RegistrationSpec, Sense, Side,
};
pub use taskmap_macros::{relation_form, relation_forms};
