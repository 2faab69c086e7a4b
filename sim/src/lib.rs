//! The simulator side of taskmap and its command-line tool.
//!
//! MuJoCo through mujoco-rs: the project's Panda MJCF generated from Franka's DH table
//! ([`mjcf`]), its [`runtime::robot::Robot`] implementation ([`mujoco_panda`]), and the
//! closed-loop runner that executes a validated topology and writes a report, a trace, a
//! residual plot and a video ([`run`], [`plot`], [`video`]). Also the paper's E2 drivers
//! ([`e2`]), the benchmarks ([`mod@bench`]) and the `taskmap` CLI ([`cli`]).
//!
//! ```
//! let forms = [relations::registry::form("line_coincidence").unwrap()];
//! let rows = sim::e2::invariance::run(&forms, 1, 2);
//! assert!(rows[0].pass, "{rows:?}");
//! assert_eq!(rows[0].rank, (4, 4));
//! ```

pub mod ablation;
pub mod bench;
pub mod cli;
pub mod e2;
pub mod e3;
pub mod geometry;
pub mod mcp;
pub mod measure;
pub mod mjcf;
pub mod mujoco_panda;
pub mod observer;
pub mod plot;
pub mod reuse;
pub mod run;
pub mod settle;
pub mod table;
pub mod verdict;
pub mod video;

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
