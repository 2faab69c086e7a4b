//! A Franka (FR3 or Panda) driven over the Franka Control Interface: the same session that
//! runs in MuJoCo — phases, relation leaves, the RMPflow root, the safety layer, the verdict
//! — stepped on the robot's 1 kHz torque loop through `franka-rs`. What differs is the plant
//! ([`sim::plant::Plant`]): the robot's measured state replaces the simulator's, gravity is
//! the robot's own, the torque rate is limited, time is the robot's clock. Object poses come
//! from the catalog's placement, as fixtures the user placed; what nothing can observe here
//! is refused before the robot moves ([`drive::refusals`]).
//!
//! ```
//! let fr3 = robots::shipped("fr3").expect("the shipped FR3");
//! let catalog =
//!     semantics::catalog::Catalog::load(&sim::scenes_dir().join("stacking.catalog.json"), &fr3)
//!         .expect("the stacking catalog");
//! let text = std::fs::read_to_string(
//!     std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/stacking.topology.json"),
//! )
//! .expect("the stacking example");
//! let typed = semantics::validate::validate_str(&text, &catalog).unwrap().typed.unwrap();
//! let options = sim::session::RunOptions {
//!     robot: "fr3".into(),
//!     faults: vec!["push:20@3.0".parse().unwrap()],
//!     ..Default::default()
//! };
//! // A fault changes a simulated world: refused before anything connects.
//! let refused = fci::drive::refusals(&typed, &catalog, &options);
//! assert!(refused.iter().any(|r| r.contains("push")), "{refused:?}");
//! ```

pub mod drive;
pub mod franka_hand;
pub mod franka_sim;
pub mod poses;
pub mod robot_loop;
pub mod served_model;
