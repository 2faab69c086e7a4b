//! The taskmap controller, knowing no simulator: C_ground ([`ground`]); the [`robot::Robot`]
//! trait and a pure-Rust Panda ([`panda`]); relation and robot RMP leaves ([`leaf`], [`rmp`],
//! [`collision`], [`lock`]), RMPflow composition ([`flow`]), the safety layer ([`safety`]),
//! the phase executor ([`executor`]) and its recovery plan ([`recovery`]), the verifier of
//! relations on true poses ([`verify`]), and traces ([`trace`]).
//!
//! In the map (`ARCHITECTURE.md`) it sits above `semantics` (what it grounds and executes)
//! and below `sim`; it knows no simulator, and a control step allocates nothing.
//!
//! ```
//! use runtime::robot::Robot;
//!
//! // The pure-Rust Panda at its home posture: the hand's pose from forward kinematics,
//! // without a simulator (the flange is about 0.59 m up at home).
//! let panda = runtime::panda::robot();
//! let hand = panda.body("panda_hand").expect("the Panda has a hand");
//! let z = panda.pose(hand).translation.z;
//! assert!((0.4..0.6).contains(&z), "{z}");
//! ```

pub mod chain;
pub mod collision;
pub mod configuration_log;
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
pub mod trace;
pub mod verify;

pub use relations;
pub use semantics;
