//! Calls: operand accessors such as `line(S)`, `grade`, and the built-in functions with
//! their arity and argument grades.

use crate::ast::{self, Expr};
use crate::diagnostic::{Diagnostic, Span};
use crate::ir::*;

use super::{Checker, Name};

const FUNCTIONS: &str = "point, line, plane, sphere, circle, anchor, center, direction, normal, radius, start, rotor, up, translator, dual, unit, norm, grade, cross, sqrt, atan2, sin, cos, wrap, unwrap";

impl Checker<'_> {
    pub(super) fn call(&mut self, fname: &ast::Ident, args: &[Expr], span: Span) -> Option<NodeId> {
        if let Some(acc) = Accessor::parse(&fname.name) {
            return self.access(acc, fname, args, span);
        }
        let ids: Vec<Option<NodeId>> = args.iter().map(|a| self.expr(a)).collect();
        if fname.name == "grade" {
            return self.grade_call(&ids, args, span);
        }
        let ids: Option<Vec<NodeId>> = ids.into_iter().collect();
        let ids = ids?;
        let (builtin, arity) = self.builtin(fname)?;
        if ids.len() != arity {
            self.err(
                span,
                format!(
                    "`{}` takes {arity} argument{}",
                    fname.name,
                    if arity == 1 { "" } else { "s" }
                ),
                format!("{} given", ids.len()),
            );
            return None;
        }
        let grades = self.builtin_grades(builtin, fname, &ids, args)?;
        Some(self.push(Node::Call(builtin, ids), grades, span))
    }

    /// A feature of an operand, such as `line(S)`, which exists only for some kinds.
    fn access(
        &mut self,
        acc: Accessor,
        fname: &ast::Ident,
        args: &[Expr],
        span: Span,
    ) -> Option<NodeId> {
        let [Expr::Name(op)] = args else {
            self.err(
                span,
                format!("`{}` takes one operand", fname.name),
                "e.g. `line(S)`",
            );
            return None;
        };
        let found = self.names.get(&op.name).copied();
        if matches!(found, Some(Name::Poisoned)) {
            return None;
        }
        let Some(Name::Operand(side, kind)) = found else {
            self.err(
                op.span,
                format!("`{}` is not an operand of this form", op.name),
                "expected the subject or the reference",
            );
            return None;
        };
        if !acc.kinds().contains(&kind) {
            let allowed: Vec<&str> = acc.kinds().iter().map(|k| k.name()).collect();
            self.errors.push(
                Diagnostic::new(
                    span,
                    format!("a {} has no `{}`", kind.name(), fname.name),
                    format!("`{}` is a {}", op.name, kind.name()),
                )
                .with_note(format!(
                    "`{}` applies to {}",
                    fname.name,
                    allowed.join(", ")
                )),
            );
            return None;
        }
        Some(self.push(Node::Access(acc, side), acc.grades(), span))
    }

    /// `grade(X, k)`: the grade-`k` part of a multivector that has one.
    fn grade_call(&mut self, ids: &[Option<NodeId>], args: &[Expr], span: Span) -> Option<NodeId> {
        let (Some(Some(x)), Some(Expr::Number(k)), 2) = (ids.first(), args.get(1), args.len())
        else {
            self.err(
                span,
                "`grade` takes a multivector and a whole number",
                "e.g. `grade(X, 2)`",
            );
            return None;
        };
        if k.value.fract() != 0.0 || !(0.0..=5.0).contains(&k.value) {
            self.err(
                k.span,
                "a grade is a whole number from 0 to 5",
                "not a grade",
            );
            return None;
        }
        let g = k.value as u32;
        let grades = Grades(self.nodes[*x].grades.0 & (1 << g));
        if grades.0 == 0 {
            self.err(
                span,
                format!("this multivector has no grade {g} part"),
                "always zero",
            );
            return None;
        }
        Some(self.push(Node::Call(Builtin::Grade(g), vec![*x]), grades, span))
    }

    /// The built-in a name calls, with its arity.
    fn builtin(&mut self, fname: &ast::Ident) -> Option<(Builtin, usize)> {
        Some(match fname.name.as_str() {
            "up" => (Builtin::Up, 1),
            "translator" => (Builtin::Translator, 1),
            "dual" => (Builtin::Dual, 1),
            "unit" => (Builtin::Unit, 1),
            "norm" => (Builtin::Norm, 1),
            "cross" => (Builtin::Cross, 2),
            "sqrt" => (Builtin::Sqrt, 1),
            "atan2" => (Builtin::Atan2, 2),
            "sin" => (Builtin::Sin, 1),
            "cos" => (Builtin::Cos, 1),
            "wrap" => (Builtin::Wrap, 1),
            // Sites are numbered in the order they are checked; a call that fails adds no node,
            // so the numbers stay dense.
            "unwrap" => (Builtin::Unwrap(self.windings() as u32), 1),
            other => {
                self.errors.push(
                    Diagnostic::new(
                        fname.span,
                        format!("unknown function `{other}`"),
                        "not a built-in",
                    )
                    .with_note(format!("functions are {FUNCTIONS}")),
                );
                return None;
            }
        })
    }

    /// The grades of a built-in's result, once its arguments have the grades it needs.
    fn builtin_grades(
        &mut self,
        builtin: Builtin,
        fname: &ast::Ident,
        ids: &[NodeId],
        args: &[Expr],
    ) -> Option<Grades> {
        let gs: Vec<Grades> = ids.iter().map(|&i| self.nodes[i].grades).collect();
        let grades_of = |i: usize| gs[i];
        let need = |cx: &mut Self, i: usize, ok: bool, what: &str| {
            if !ok {
                let g = cx.nodes[ids[i]].grades;
                cx.err(
                    args[i].span(),
                    format!(
                        "`{}` needs {what}, but this has grades {}",
                        fname.name,
                        g.describe()
                    ),
                    format!("not {what}"),
                );
            }
            ok
        };
        let grades = match builtin {
            Builtin::Up | Builtin::Translator => {
                let ok = grades_of(0) == Grades::of(1);
                if !need(self, 0, ok, "a vector") {
                    return None;
                }
                if builtin == Builtin::Up {
                    Grades::of(1)
                } else {
                    Grades(0b101)
                }
            }
            Builtin::Cross => {
                let ok = grades_of(0) == Grades::of(1) && grades_of(1) == Grades::of(1);
                if !need(self, 0, ok, "two vectors") {
                    return None;
                }
                Grades::of(1)
            }
            Builtin::Dual => Grades(
                (0..6)
                    .filter(|&g| grades_of(0).has(g))
                    .fold(0, |m, g| m | (1 << (5 - g))),
            ),
            Builtin::Unit => grades_of(0),
            Builtin::Norm => Grades::SCALAR,
            Builtin::Sqrt
            | Builtin::Sin
            | Builtin::Cos
            | Builtin::Atan2
            | Builtin::Wrap
            | Builtin::Unwrap(_) => {
                for i in 0..ids.len() {
                    let ok = grades_of(i).is_scalar();
                    if !need(self, i, ok, "a scalar") {
                        return None;
                    }
                }
                Grades::SCALAR
            }
            Builtin::Grade(_) => unreachable!("handled above"),
        };
        Some(grades)
    }
}
