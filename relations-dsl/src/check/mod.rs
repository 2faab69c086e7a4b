//! Name resolution, grade inference and declaration rules: [`ast::Form`] → [`Ir`].
//!
//! Errors accumulate (serde_derive's `Ctxt` idea): one bad item does not hide the next.

mod call;
mod completion;
mod expr;
mod form;

use std::collections::HashMap;

use crate::ast;
use crate::blade;
use crate::diagnostic::{Diagnostic, Diagnostics, Span};
use crate::ir::*;
use crate::kind::Kind;
use crate::spec::Side;

/// Checks a parsed form that defines its own map. A derived form (`form NAME = BASE`) is
/// checked by [`check_derived`](crate::declare::check_derived) against its base.
pub fn check(form: &ast::Form, source: &str) -> Result<Ir, Diagnostics> {
    let mut cx = Checker::new(source);
    let ir = match &form.header {
        ast::Header::Map { subject, reference } => cx.form(form, subject, reference),
        ast::Header::Derived(base) => {
            cx.err(
                base.span,
                format!(
                    "`{}` takes the map of `{}`, which is not at hand",
                    form.name.name, base.name
                ),
                "a derived form is compiled with its base",
            );
            None
        }
    };
    cx.finish(ir)
}

#[derive(Clone, Copy)]
pub(crate) enum Name {
    Operand(Side, Kind),
    Param(usize),
    Branch,
    Let(NodeId),
    /// A name whose definition already failed: uses are silent so one mistake gives one error.
    Poisoned,
}

pub(crate) struct Checker<'s> {
    pub(crate) source: &'s str,
    pub(crate) errors: Vec<Diagnostic>,
    nodes: Vec<Typed>,
    pub(crate) names: HashMap<String, Name>,
}

fn once<T>(slot: &mut Option<T>, value: T, span: Span, what: &str, errors: &mut Vec<Diagnostic>) {
    if slot.is_some() {
        errors.push(Diagnostic::new(
            span,
            format!("{what} is declared twice"),
            "second declaration",
        ));
    } else {
        *slot = Some(value);
    }
}

impl<'s> Checker<'s> {
    pub(crate) fn new(source: &'s str) -> Self {
        Checker {
            source,
            errors: Vec::new(),
            nodes: Vec::new(),
            names: HashMap::new(),
        }
    }

    pub(crate) fn finish(self, ir: Option<Ir>) -> Result<Ir, Diagnostics> {
        if self.errors.is_empty() {
            Ok(ir.expect("a form without errors is complete"))
        } else {
            Err(Diagnostics(self.errors))
        }
    }

    pub(crate) fn err(&mut self, span: Span, message: impl Into<String>, label: impl Into<String>) {
        self.errors.push(Diagnostic::new(span, message, label));
    }

    /// How many `unwrap` sites are checked so far.
    fn windings(&self) -> usize {
        self.nodes
            .iter()
            .filter(|n| matches!(n.node, Node::Call(Builtin::Unwrap(_), _)))
            .count()
    }

    fn push(&mut self, node: Node, grades: Grades, span: Span) -> NodeId {
        self.nodes.push(Typed { node, grades, span });
        self.nodes.len() - 1
    }

    pub(crate) fn operand(&mut self, op: &ast::Operand, side: Side) -> Option<Kind> {
        let Some(kind) = Kind::parse(&op.kind.name) else {
            self.errors.push(
                Diagnostic::new(
                    op.kind.span,
                    format!("unknown primitive kind `{}`", op.kind.name),
                    "not a primitive kind",
                )
                .with_note("kinds are Point, Line, Plane, Circle, Sphere, Direction, Frame"),
            );
            self.declare(&op.name, Name::Poisoned);
            return None;
        };
        self.declare(&op.name, Name::Operand(side, kind));
        Some(kind)
    }

    pub(crate) fn declare(&mut self, id: &ast::Ident, name: Name) {
        if blade::parse_blade(&id.name).is_some() || blade::named_part(&id.name).is_some() {
            self.err(
                id.span,
                format!("`{}` is a blade name and cannot be redefined", id.name),
                "reserved",
            );
        } else if self.names.insert(id.name.clone(), name).is_some() {
            self.err(
                id.span,
                format!("`{}` is already defined", id.name),
                "defined again here",
            );
        }
    }
}
