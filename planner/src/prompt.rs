//! Prompts for conditions R and G, assembled from versioned templates
//! (`planner/prompts/v1/`), the semantic world description, the relation vocabulary and the
//! topology JSON Schema.

use semantics::catalog::Catalog;
use semantics::diagnostic::Diagnostic;
use serde::{Deserialize, Serialize};

/// Version of the templates in `planner/prompts/`; recorded with every call.
pub const TEMPLATE_VERSION: &str = "v1";

const SYSTEM_R: &str = include_str!("../prompts/v1/system_r.md");
const SYSTEM_G: &str = include_str!("../prompts/v1/system_g.md");
const USER: &str = include_str!("../prompts/v1/user.md");
const REPAIR: &str = include_str!("../prompts/v1/repair.md");

/// The interface condition of E1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Condition {
    /// Relation level: entities, relations, user constraints and phases; geometry is delegated.
    R,
    /// Geometry explicit: R plus each relation's geometric specification.
    G,
}

impl Condition {
    /// Both, in table order.
    pub const BOTH: [Condition; 2] = [Condition::R, Condition::G];

    /// `R` or `G`.
    pub fn name(self) -> &'static str {
        match self {
            Condition::R => "R",
            Condition::G => "G",
        }
    }

    /// Parses `R` or `G` (either case).
    pub fn parse(text: &str) -> Option<Condition> {
        match text {
            "R" | "r" => Some(Condition::R),
            "G" | "g" => Some(Condition::G),
            _ => None,
        }
    }

    /// The JSON Schema the model's reply must follow.
    pub fn schema(self) -> serde_json::Value {
        match self {
            Condition::R => {
                serde_json::to_value(schemars::schema_for!(semantics::topology::Topology))
                    .expect("a schema serialises")
            }
            Condition::G => crate::geometry::schema(),
        }
    }
}

/// Fills `{{name}}` placeholders; every placeholder must be given and every given one used,
/// so a template edit cannot silently drop the world description or the schema.
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out = template.to_string();
    for (name, value) in values {
        let key = format!("{{{{{name}}}}}");
        assert!(out.contains(&key), "template lacks {key}");
        out = out.replace(&key, value);
    }
    assert!(!out.contains("{{"), "template has an unfilled placeholder");
    out
}

/// The system prompt of a condition for a scene.
pub fn system(condition: Condition, catalog: &Catalog) -> String {
    let world = serde_json::to_string_pretty(&semantics::world::describe(catalog)).expect("JSON");
    let schema = serde_json::to_string_pretty(&condition.schema()).expect("JSON");
    match condition {
        Condition::R => fill(SYSTEM_R, &[("schema", &schema), ("world", &world)]),
        Condition::G => fill(
            SYSTEM_G,
            &[
                ("geometry_vocabulary", &crate::geometry::vocabulary()),
                ("schema", &schema),
                ("world", &world),
            ],
        ),
    }
}

/// The user message carrying the instruction.
pub fn user(instruction: &str) -> String {
    fill(USER, &[("instruction", instruction)])
}

/// The repair message listing the validator's diagnostics.
pub fn repair(diagnostics: &[Diagnostic]) -> String {
    let lines: Vec<String> = diagnostics.iter().map(|d| format!("- {d}")).collect();
    fill(REPAIR, &[("diagnostics", &lines.join("\n"))])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn catalog() -> Catalog {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../sim/scenes/stacking.catalog.json"
        );
        Catalog::load(
            std::path::Path::new(path),
            &robots::shipped("panda").expect("the shipped Panda"),
        )
        .unwrap()
    }

    #[test]
    fn r_prompt_has_world_and_schema_but_no_geometry_words() {
        let p = system(Condition::R, &catalog());
        assert!(p.contains("red_block") && p.contains("\"phases\""));
        assert!(!p.contains("signed_plane_offset"));
    }

    #[test]
    fn g_prompt_adds_the_geometry_vocabulary_and_schema() {
        let p = system(Condition::G, &catalog());
        assert!(p.contains("signed_plane_offset") && p.contains("GeometricSpec"));
        assert!(user("stack it").ends_with("stack it\n"));
    }
}
