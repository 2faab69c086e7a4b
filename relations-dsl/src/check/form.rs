//! Form items: the branch, parameters, lets, output, sense, rank, `preserves` and completion
//! items of a form, checked and assembled into its [`Ir`].

use crate::ast::{self, Item};
use crate::diagnostic::{Diagnostic, Span};
use crate::ir::*;
use crate::kind::Kind;
use crate::spec::{Feature, Motion, Sense, Side};
use crate::units::{self, Dimension};

use super::{Checker, Name, once};

/// What a form's items declare, gathered before the form is assembled.
#[derive(Default)]
struct Items<'f> {
    declarations: Vec<&'f Item>,
    branch: Option<String>,
    params: Vec<Param>,
    output: Option<(String, Vec<Component>, Span)>,
    output_attempted: bool,
    senses: Option<Vec<Sense>>,
    rank: Option<(usize, Span)>,
    preserves: Option<Vec<Generator>>,
    completes: Vec<(Option<ast::Ident>, &'f Vec<ast::Atom>, Span)>,
}

impl Checker<'_> {
    pub(super) fn form(
        &mut self,
        form: &ast::Form,
        subject_op: &ast::Operand,
        reference_op: &ast::Operand,
    ) -> Option<Ir> {
        let subject = self.operand(subject_op, Side::Subject);
        let reference = self.operand(reference_op, Side::Reference);
        let mut items = Items::default();
        for item in &form.items {
            self.item(item, &mut items);
        }
        let end = form.end;
        self.missing_items(&items, end);
        let Items {
            declarations,
            branch,
            params,
            output,
            senses,
            rank,
            preserves,
            completes,
            ..
        } = items;
        let (output_name, output, output_span) = output?;
        let senses = senses?;
        let completions = self.completions(
            &completes,
            &senses,
            &output_name,
            output.len(),
            &params,
            end,
        );
        let operands = [
            (subject_op.name.name.as_str(), subject?),
            (reference_op.name.name.as_str(), reference?),
        ];
        let shape = crate::declare::Shape {
            name: &form.name.name,
            operands,
            output: &output_name,
            dim: output.len(),
            params: &params,
            senses: &senses,
        };
        let (registrations, behaviour) = self.declarations(&declarations, &shape);
        if !self.errors.is_empty() {
            return None;
        }
        Some(Ir {
            name: form.name.name.clone(),
            docs: form.docs.clone(),
            subject: (subject_op.name.name.clone(), operands[0].1),
            reference: (reference_op.name.name.clone(), operands[1].1),
            branch,
            params,
            nodes: std::mem::take(&mut self.nodes),
            output_name,
            output,
            output_span,
            senses,
            rank: rank?,
            preserves: preserves?,
            completions,
            base: None,
            registrations,
            behaviour,
        })
    }

    /// Checks one item and records what it declares; declarations about registration and
    /// behaviour wait for the form's shape.
    fn item<'f>(&mut self, item: &'f Item, items: &mut Items<'f>) {
        match item {
            Item::Branch(id) => {
                if items.branch.is_some() {
                    self.err(id.span, "a form has at most one branch", "second branch");
                } else {
                    items.branch = Some(id.name.clone());
                    self.declare(id, Name::Branch);
                }
            }
            Item::Param {
                name,
                quantity,
                default,
                within,
            } => self.param(
                name,
                quantity,
                (default.as_ref(), within.as_ref()),
                &mut items.params,
            ),
            Item::Let(name, expr) => self.let_item(name, expr),
            Item::Output(name, expr) => {
                items.output_attempted = true;
                if let Some(components) = self.components(expr) {
                    let value = (name.name.clone(), components, expr.span());
                    once(
                        &mut items.output,
                        value,
                        name.span,
                        "the output",
                        &mut self.errors,
                    );
                }
            }
            Item::Sense(list) => {
                let parsed = self.senses(list);
                let span = list[0].span;
                once(
                    &mut items.senses,
                    parsed,
                    span,
                    "the sense",
                    &mut self.errors,
                );
            }
            Item::Rank(n, span) => once(
                &mut items.rank,
                (*n, *span),
                *span,
                "the rank",
                &mut self.errors,
            ),
            Item::Preserves(gens, span) => {
                let checked = gens.iter().filter_map(|g| self.generator(g)).collect();
                once(
                    &mut items.preserves,
                    checked,
                    *span,
                    "`preserves`",
                    &mut self.errors,
                );
            }
            Item::Complete(sense, atoms, span) => {
                items.completes.push((sense.clone(), atoms, *span))
            }
            Item::Register(_) | Item::Monitor(_) | Item::Capture { .. } | Item::Progress { .. } => {
                items.declarations.push(item)
            }
        }
    }

    fn param(
        &mut self,
        name: &ast::Ident,
        quantity: &ast::Ident,
        (default, within): (Option<&ast::Quantity>, Option<&ast::Quantity>),
        params: &mut Vec<Param>,
    ) {
        let Some(dim) = Dimension::of_quantity(&quantity.name) else {
            self.err(
                quantity.span,
                format!("unknown quantity `{}`", quantity.name),
                "expected `length` or `angle`",
            );
            return;
        };
        let source = self.source;
        let written_default = default.map(|q| &source[q.span.start..q.span.end]);
        let default = default.and_then(|q| self.quantity(q, Some(dim)));
        let limit = within.and_then(|q| {
            let limit = self.quantity(q, Some(dim))?;
            if limit <= 0.0 {
                self.err(
                    q.span,
                    "a bound on a parameter's magnitude is positive",
                    "not above zero",
                );
                return None;
            }
            if default.is_some_and(|d| d.abs() > limit) {
                self.err(
                    q.span,
                    format!(
                        "the default `{}` lies beyond this bound",
                        written_default.unwrap_or_default()
                    ),
                    "smaller than the default",
                );
                return None;
            }
            Some(limit)
        });
        self.declare(name, Name::Param(params.len()));
        params.push(Param {
            name: name.name.clone(),
            dimension: dim,
            default,
            limit,
            span: name.span,
        });
    }

    fn let_item(&mut self, name: &ast::Ident, expr: &ast::Expr) {
        let Some(id) = self.expr(expr) else {
            self.declare(name, Name::Poisoned);
            return;
        };
        let id = if self.nodes[id].grades.is_scalar() {
            self.push(Node::Hold(id), Grades::SCALAR, expr.span())
        } else {
            id
        };
        self.declare(name, Name::Let(id));
    }

    fn senses(&mut self, list: &[ast::Ident]) -> Vec<Sense> {
        let mut parsed = Vec::new();
        for id in list {
            match id.name.as_str() {
                "equality" => parsed.push(Sense::Equality),
                "inequality" => parsed.push(Sense::Inequality),
                other => self.err(
                    id.span,
                    format!("unknown sense `{other}`"),
                    "expected `equality` or `inequality`",
                ),
            }
        }
        parsed
    }

    /// Reports each item a form must have and lacks.
    fn missing_items(&mut self, items: &Items, end: Span) {
        let missing = |what: &str| {
            Diagnostic::new(
                end,
                format!("the form has no `{what}` item"),
                format!("add `{what} …;` before this brace"),
            )
        };
        if !items.output_attempted {
            self.errors.push(missing("output"));
        }
        if items.senses.is_none() {
            self.errors.push(missing("sense"));
        }
        if items.rank.is_none() {
            self.errors.push(missing("rank"));
        }
        if items.preserves.is_none() {
            self.errors.push(
                missing("preserves")
                    .with_note("write `preserves nothing;` when the relation leaves no freedom"),
            );
        }
    }

    pub(crate) fn quantity(
        &mut self,
        q: &ast::Quantity,
        expected: Option<Dimension>,
    ) -> Option<f64> {
        let (dim, factor) = match &q.unit {
            Some(u) => units::unit(&u.name).expect("lexer only accepts known units"),
            None => (Dimension::None, 1.0),
        };
        if let Some(expected) = expected
            && dim != expected
            && !(dim == Dimension::None && q.value == 0.0)
        {
            {
                self.err(
                    q.span,
                    format!(
                        "expected a {} but `{}` is {}",
                        expected.name(),
                        &self.source[q.span.start..q.span.end],
                        dim.name()
                    ),
                    match expected {
                        Dimension::Length => "write a unit: m, cm or mm",
                        Dimension::Angle => "write a unit: rad or deg",
                        Dimension::None => "remove the unit",
                    },
                );
                return None;
            }
        }
        Some(q.value * factor)
    }

    fn generator(&mut self, g: &ast::Generator) -> Option<Generator> {
        let motion = match g.motion.name.as_str() {
            "translate" => Motion::Translate,
            "rotate" => Motion::Rotate,
            other => {
                self.err(
                    g.motion.span,
                    format!("unknown motion `{other}`"),
                    "expected `translate` or `rotate`",
                );
                return None;
            }
        };
        let text = self.source[g.span.start..g.span.end].to_string();
        let (Some(feature), Some(operand)) = (&g.feature, &g.operand) else {
            return Some(Generator {
                motion,
                feature: Feature::All,
                operand: Side::Subject,
                text,
                span: g.span,
            });
        };
        let (side, kind) = match self.names.get(&operand.name) {
            Some(Name::Operand(side, kind)) => (*side, *kind),
            Some(Name::Poisoned) => return None,
            _ => {
                self.err(
                    operand.span,
                    format!("`{}` is not an operand of this form", operand.name),
                    "expected the subject or the reference",
                );
                return None;
            }
        };
        let feature = match feature.name.as_str() {
            "axis" if kind.axis_direction().is_some() => Feature::Axis,
            "plane" if matches!(kind, Kind::Plane | Kind::Circle) => Feature::Plane,
            "axis" | "plane" => {
                self.err(
                    feature.span,
                    format!("a {} has no {}", kind.name(), feature.name),
                    format!("`{}` of a {}", feature.name, kind.name()),
                );
                return None;
            }
            other => {
                self.err(
                    feature.span,
                    format!("unknown feature `{other}`"),
                    "expected `all`, `axis` or `plane`",
                );
                return None;
            }
        };
        Some(Generator {
            motion,
            feature,
            operand: side,
            text,
            span: g.span,
        })
    }
}
