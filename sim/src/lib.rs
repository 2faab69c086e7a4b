//! The MuJoCo bridge: taskmap's place between the runtime's controller and a simulated world.
//!
//! In the map (`ARCHITECTURE.md`) this crate sits above `runtime` and below `experiments` and
//! the `taskmap` binary. It holds the project's Panda MJCF generated from Franka's DH table
//! ([`mjcf`]) and its [`runtime::robot::Robot`] implementation ([`mujoco_world`]); the scenes
//! ([`scenes_dir`]); the [`session::Session`] that executes a validated topology step by step,
//! on MuJoCo's physics or on any other [`plant::Plant`] (a robot over its network interface);
//! what a run observes, measures and reports ([`observer`], [`measure`], [`settle`],
//! [`stall`], [`verdict`], [`report`]); and its video and plots ([`video`], [`caption`], [`plot`]).
//!
//! A session steps one control period at a time; a caller can watch the phases go by:
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let catalog = semantics::catalog::Catalog::load(&sim::scenes_dir().join("stacking.catalog.json"), &robots::shipped("panda").expect("the shipped Panda"))?;
//! let text = std::fs::read_to_string(
//!     std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/stacking.topology.json"),
//! )?;
//! let typed = semantics::validate::validate_str(&text, &catalog)?.typed.expect("valid");
//! let xml = sim::scene_xml(&catalog.scene)?;
//! let options = sim::session::RunOptions { video: false, ..Default::default() };
//! let mut session = sim::session::Session::new(&typed, &catalog, &xml, &options, None)?;
//! while session.ended().is_none() {
//!     let stepped = session.step()?;
//!     if let Some(k) = stepped.entered {
//!         println!("{:7.3} s  enter `{}`", session.time(), session.phases()[k].name);
//!     }
//! }
//! let (report, _) = session.finish()?;
//! println!("{}", report.verdict.line());
//! assert!(report.success);
//! # Ok(())
//! # }
//! ```

pub mod arm;
pub mod caption;
pub mod collision_geometry;
pub mod error;
pub mod fault_spec;
pub mod measure;
pub mod mjcf;
pub mod mujoco_world;
pub mod observer;
pub mod plant;
pub mod plot;
pub mod report;
pub mod robot;
pub mod session;
pub mod settle;
pub mod sphere_fit;
pub mod stall;
pub mod timers;
pub mod verdict;
pub mod video;
pub mod viewer;

/// Directory of the scene catalogs (`TASKMAP_SCENES` overrides the repository's `sim/scenes`).
pub fn scenes_dir() -> std::path::PathBuf {
    std::env::var_os("TASKMAP_SCENES")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes"))
}

/// The MuJoCo bodies of a scene (`NAME.xml` beside its catalog).
pub fn scene_xml(scene: &str) -> Result<String, String> {
    let path = scenes_dir().join(format!("{scene}.xml"));
    std::fs::read_to_string(&path).map_err(|_| {
        format!(
            "scene `{scene}` has no simulator model ({} is missing)",
            path.display()
        )
    })
}

/// Names of the scenes with a catalog in [`scenes_dir`], sorted.
pub fn scene_names() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(scenes_dir())
        .map(|d| {
            d.filter_map(|e| {
                e.ok()?
                    .file_name()
                    .to_str()?
                    .strip_suffix(".catalog.json")
                    .map(str::to_string)
            })
            .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}
