//! Where descriptions are found: the shipped ones, one directory per robot beside this crate.

use std::path::{Path, PathBuf};

use crate::description::Description;
use crate::problem::ReadError;

/// The robots one can name.
#[derive(Clone, Debug)]
pub struct Registry {
    root: PathBuf,
}

/// The robot a run drives when none is named.
pub const DEFAULT: &str = "panda";

impl Registry {
    /// The robots shipped with taskmap (`robots/NAME/robot.json`).
    pub fn shipped() -> Registry {
        Registry {
            root: Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf(),
        }
    }

    /// The names of the robots it has, sorted.
    pub fn names(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(&self.root)
            .into_iter()
            .flatten()
            .flatten()
            .filter(|e| e.path().join("robot.json").is_file())
            .filter_map(|e| e.file_name().into_string().ok())
            .collect();
        names.sort();
        names
    }

    /// The directory a robot's description and assets are in.
    pub fn dir(&self, name: &str) -> PathBuf {
        self.root.join(name)
    }

    /// A robot by name, or a description file by path (anything with a `.json` ending).
    pub fn find(&self, name_or_path: &str) -> Result<Description, ReadError> {
        Description::load(&self.path_of(name_or_path)?)
    }

    /// The description file a name or path stands for.
    pub fn path_of(&self, name_or_path: &str) -> Result<PathBuf, ReadError> {
        let path = Path::new(name_or_path);
        if path.extension().is_some_and(|e| e == "json") {
            return Ok(path.to_path_buf());
        }
        let file = self.dir(name_or_path).join("robot.json");
        if !file.is_file() {
            return Err(ReadError::Unknown(
                name_or_path.into(),
                self.names().join(", "),
            ));
        }
        Ok(file)
    }
}
