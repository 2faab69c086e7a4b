//! What a robot is, as data: one description file per arm (`robots/NAME/robot.json`) names the
//! model it comes from, the arm's joints in order, its home posture, the limits its model
//! lacks, the hand that relations act through (its body, tool centre and approach axis), the
//! gripper (its actuator, its open and closed commands, how its opening is measured) and the
//! collision spheres that keep the hand clear of the scene. Code that needs to know anything
//! about an arm reads it here; nothing asks which arm it is.
//!
//! A description is checked twice: on its own when it is read ([`Description::load`]), and
//! against the compiled model it names ([`Description::check_against`], with the model's facts
//! given through [`ModelFacts`]). Every mistake is a [`Problem`] with a JSON pointer into the
//! file.
//!
//! ```
//! let panda = robots::Registry::shipped().find("panda").expect("the Panda ships");
//! assert_eq!(panda.joints.len(), 7);
//! assert_eq!(panda.home.len(), panda.joints.len());
//! ```

mod description;
mod edit;
mod fit;
mod problem;
mod registry;

pub use description::{
    Collision, Composition, Description, Gripper, GripperState, Hand, Limits, LinkCollision,
    LinkSphere, ModelSource, Mount, Sphere, Width,
};
pub use edit::with_collision;
pub use fit::ModelFacts;
pub use problem::{Problem, ReadError, listed};
pub use registry::{DEFAULT, Registry};

/// The JSON Schema of a robot description, pretty-printed.
pub fn schema() -> String {
    serde_json::to_string_pretty(&schemars::schema_for!(Description)).expect("a schema serialises")
}

/// A shipped robot's description by name (or a description file's by path).
pub fn shipped(name: &str) -> Result<Description, ReadError> {
    Registry::shipped().find(name)
}
