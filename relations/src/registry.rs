//! C_type's table: `(relation type, subject kind, reference kind, mode) → form`.

use crate::dynamic::DynForm;
use crate::vocabulary::RelationType;
use crate::{Kind, ParamSpec, Sense};

pub use crate::forms::{REGISTRY, forms, visit_forms};

/// The form with a given name.
pub fn form(name: &str) -> Option<&'static dyn DynForm> {
    forms().into_iter().find(|f| f.info().name == name)
}

/// One row of the registry.
#[derive(Clone, Copy)]
pub struct Registration {
    /// Relation type.
    pub relation: RelationType,
    /// Subject feature kind.
    pub subject: Kind,
    /// Reference feature kind.
    pub reference: Kind,
    /// Required mode value (`alignment` for ALN), if the type needs one to choose.
    pub mode: Option<&'static str>,
    /// The form.
    pub form: &'static dyn DynForm,
    /// How the form's output is used (the relation type's sense).
    pub sense: Sense,
    /// The form's parameters as this signature binds them (its registration's defaults).
    pub params: &'static [ParamSpec],
}

impl std::fmt::Debug for Registration {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} {}–{}",
            self.relation.abbreviation(),
            self.subject.name(),
            self.reference.name()
        )?;
        if let Some(m) = self.mode {
            write!(f, " ({m})")?;
        }
        write!(f, " → {} [{}]", self.form.info().name, self.sense.name())
    }
}

/// Why no form was retrieved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LookupError {
    /// The type is a discrete event or handled by robot-side leaves, not by a form.
    #[error("{0} is not a geometric relation: {1}")]
    NotGeometric(&'static str, &'static str),
    /// No form for these kinds.
    #[error(
        "no registered form for {relation} with a {subject} subject and a {reference} reference; registered signatures: {available}"
    )]
    Unregistered {
        /// Relation type name.
        relation: &'static str,
        /// Subject kind.
        subject: &'static str,
        /// Reference kind.
        reference: &'static str,
        /// What the type accepts.
        available: String,
    },
    /// The kinds admit several forms and the mode must choose.
    #[error("{relation} between a {subject} and a {reference} needs a mode: one of {choices}")]
    ModeRequired {
        /// Relation type name.
        relation: &'static str,
        /// Subject kind.
        subject: &'static str,
        /// Reference kind.
        reference: &'static str,
        /// Valid modes.
        choices: String,
    },
    /// The mode names no form for these kinds.
    #[error(
        "mode `{mode}` is not registered for {relation} between a {subject} and a {reference}: use one of {choices}"
    )]
    UnknownMode {
        /// Mode given.
        mode: String,
        /// Relation type name.
        relation: &'static str,
        /// Subject kind.
        subject: &'static str,
        /// Reference kind.
        reference: &'static str,
        /// Valid modes.
        choices: String,
    },
}

/// C_type: the registered form for a relation signature. Produces no numbers.
pub fn lookup(
    relation: RelationType,
    subject: Kind,
    reference: Kind,
    mode: Option<&str>,
) -> Result<&'static Registration, LookupError> {
    lookup_in(&REGISTRY, relation, subject, reference, mode)
}

/// [`lookup`] in another registry (a folder of forms expanded by `relation_forms!`).
pub fn lookup_in(
    registry: &'static [Registration],
    relation: RelationType,
    subject: Kind,
    reference: Kind,
    mode: Option<&str>,
) -> Result<&'static Registration, LookupError> {
    if let Some(why) = relation.spec().not_geometric {
        return Err(LookupError::NotGeometric(relation.name(), why));
    }
    let of_type: Vec<&Registration> = registry.iter().filter(|r| r.relation == relation).collect();
    let rows: Vec<&&Registration> = of_type
        .iter()
        .filter(|r| r.subject == subject && r.reference == reference)
        .collect();
    let describe = |rows: &[&Registration]| {
        rows.iter()
            .map(|r| format!("{}–{}", r.subject.name(), r.reference.name()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if rows.is_empty() {
        return Err(LookupError::Unregistered {
            relation: relation.name(),
            subject: subject.name(),
            reference: reference.name(),
            available: describe(&of_type),
        });
    }
    let choices = || {
        rows.iter()
            .filter_map(|r| r.mode)
            .collect::<Vec<_>>()
            .join(", ")
    };
    match (mode, rows.as_slice()) {
        (None, [only]) if only.mode.is_none() => Ok(only),
        (None, _) => Err(LookupError::ModeRequired {
            relation: relation.name(),
            subject: subject.name(),
            reference: reference.name(),
            choices: choices(),
        }),
        (Some(m), _) => rows
            .iter()
            .find(|r| {
                r.mode == Some(m)
                    || (r.mode.is_none() && rows.len() == 1 && r.form.info().name == m)
            })
            .map(|r| **r)
            .ok_or_else(|| LookupError::UnknownMode {
                mode: m.to_string(),
                relation: relation.name(),
                subject: subject.name(),
                reference: reference.name(),
                choices: if choices().is_empty() {
                    "none (this signature takes no mode)".into()
                } else {
                    choices()
                },
            }),
    }
}

/// Something that runs generic code for each registered form type (statically dispatched).
pub trait FormVisitor {
    /// Called once per form.
    fn visit<F: crate::RelationForm<M>, const M: usize>(&mut self);
}

/// Compiles a form's source again at run time (for the reference evaluator, benches and
/// tools), resolving a derived form's base among the registered forms.
pub fn compile_source(source: &str) -> Result<relations_dsl::Compiled, relations_dsl::Diagnostics> {
    relations_dsl::compile_with(source, &|base| {
        let found = form(base).ok_or_else(|| format!("no registered form `{base}`"))?;
        relations_dsl::compile(found.info().source).map_err(|e| e.to_string())
    })
}
