//! Typed validation and C_type: untrusted topology JSON → diagnostics, or a [`TypedTopology`]
//! whose continuous relations each carry their registered form and parameter values.
//!
//! The validator walks the JSON value itself, not a deserialised struct, so it reports every
//! problem at once with a JSON pointer, and no input can make it panic.

mod bindings;
mod constraints;
mod phases;
mod relation;
mod shape;
mod signatures;

use serde_json::Value;

pub use crate::typed::{ResolvedBinding, TypedAction, TypedRelation, TypedTopology};

use crate::catalog::Catalog;
use crate::diagnostic::{Diagnostic, Severity};
use crate::topology::Topology;

/// The result of validation.
#[derive(Clone, Debug)]
pub struct Validation {
    /// Every finding, in document order.
    pub diagnostics: Vec<Diagnostic>,
    /// The typed topology when there is no error.
    pub typed: Option<TypedTopology>,
}

impl Validation {
    /// Whether no error was found (warnings allowed).
    pub fn is_valid(&self) -> bool {
        self.typed.is_some()
    }
}

struct Validator<'a> {
    catalog: &'a Catalog,
    out: Vec<Diagnostic>,
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// Validates untrusted topology JSON against a catalog.
pub fn validate(value: &Value, catalog: &Catalog) -> Validation {
    let mut v = Validator {
        catalog,
        out: Vec::new(),
    };
    let typed = v.topology(value);
    let errors = v.out.iter().any(|d| d.severity == Severity::Error);
    Validation {
        diagnostics: v.out,
        typed: if errors { None } else { typed },
    }
}

/// Parses text and validates it; JSON syntax errors are a diagnostic at `/`.
pub fn validate_str(text: &str, catalog: &Catalog) -> Result<Validation, String> {
    let value: Value = serde_json::from_str(text)
        .map_err(|e| format!("not JSON: line {}, column {}: {e}", e.line(), e.column()))?;
    Ok(validate(&value, catalog))
}

impl Validator<'_> {
    fn topology(&mut self, value: &Value) -> Option<TypedTopology> {
        self.numbers_outside_u(value, "", false);
        let root = self.object(value, "", "a topology")?;
        self.keys(
            root,
            "",
            &["entities", "relations", "phases"],
            &["entities", "relations", "phases"],
            "a topology",
        );
        let entities = root
            .get("entities")
            .map(|e| self.entities(e))
            .unwrap_or_default();
        let relations: Vec<Option<TypedRelation>> = root
            .get("relations")
            .map(|r| self.relations(r, &entities))
            .unwrap_or_default();
        let declared: Vec<String> = match root.get("relations") {
            Some(Value::Array(a)) => a
                .iter()
                .filter_map(|r| r.get("id").and_then(Value::as_str).map(str::to_string))
                .collect(),
            _ => Vec::new(),
        };
        let phases = root
            .get("phases")
            .map(|p| self.phases(p, &declared))
            .unwrap_or_default();
        if self.out.iter().any(|d| d.severity == Severity::Error) {
            return None;
        }
        let topology: Topology = match serde_json::from_value(value.clone()) {
            Ok(t) => t,
            Err(e) => {
                self.err(
                    "wrong-type",
                    "",
                    format!("does not match the topology schema: {e}"),
                );
                return None;
            }
        };
        let typed = TypedTopology {
            topology,
            relations: relations.into_iter().collect::<Option<Vec<_>>>()?,
            phases,
        };
        let carry = crate::carry::Carry::of(&typed, self.catalog);
        for idle in carry.idle(&typed) {
            self.out.push(idle.diagnostic(&typed, self.catalog));
        }
        Some(typed)
    }
}
