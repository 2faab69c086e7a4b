//! What taskmap's generated relation forms and its runtime share, without the compiler that
//! generates them: fast `atan2` and angle wrapping (called by generated code), a seeded
//! sampler (scene placement, sensor noise, fault directions, compile-time proofs), the
//! primitive kinds and their layouts, the semantic vocabulary (Table I), the plain
//! descriptions a form exposes as constants (`spec`), the generators of local motions, and
//! "did you mean …?" suggestions.
//!
//! In the map (`ARCHITECTURE.md`) it is the bottom layer: it depends on no workspace crate.
//! The compiler (`relations-dsl`) builds on it, and so do `relations`, `runtime` and `sim`
//! without depending on the compiler — as pest keeps its runtime free of its generator.
//!
//! ```
//! use relations_core::{fastmath, sample::Sampler, vocabulary::RelationType};
//!
//! // Generated code's atan2 agrees with the C library's to a few ulps, and wrapping keeps an
//! // angle within half a turn.
//! assert!((fastmath::atan2(1.0, -1.0) - 1f64.atan2(-1.0)).abs() < 1e-15);
//! assert!((fastmath::wrap_angle(2.5 * std::f64::consts::PI) - 0.5 * std::f64::consts::PI).abs() < 1e-12);
//! // The same seed draws the same numbers on every machine.
//! let (mut a, mut b) = (Sampler::new(7), Sampler::new(7));
//! assert_eq!(a.uniform(-1.0, 1.0), b.uniform(-1.0, 1.0));
//! // The vocabulary says what a relation type means once, for every form.
//! assert!(RelationType::TraverseAffordance.spec().directed);
//! ```

pub mod fastmath;
pub mod generator;
pub mod kind;
pub mod sample;
pub mod sense;
pub mod spec;
pub mod suggest;
pub mod vocabulary;
