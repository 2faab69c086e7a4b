//! The declarations of a form besides its map: the signatures it is registered for and how
//! the runtime treats it (`register`, `monitor`, `capture`, `progress`), and derived forms
//! (`form NAME = BASE`), which take a base form's map and declare only these and a predicate.

use crate::ast::{self, Item};
use crate::check::{Checker, Name};
use crate::diagnostic::{Diagnostic, Diagnostics, Span, closest};
use crate::ir::{Ir, Param, Registration};
use crate::kind::Kind;
use crate::spec::{Behaviour, Capture, Sense, Side};
use crate::vocabulary::RelationType;

/// What the declarations are checked against: the map's operands, output and parameters.
pub(crate) struct Shape<'a> {
    /// The form's name.
    pub name: &'a str,
    /// Subject and reference: name and kind.
    pub operands: [(&'a str, Kind); 2],
    /// The output's name.
    pub output: &'a str,
    /// Its dimension.
    pub dim: usize,
    /// The form's parameters.
    pub params: &'a [Param],
    /// The senses it declares.
    pub senses: &'a [Sense],
}

impl Checker<'_> {
    /// Checks `register`, `monitor`, `capture` and `progress` items.
    pub(crate) fn declarations(
        &mut self,
        items: &[&Item],
        shape: &Shape,
    ) -> (Vec<Registration>, Behaviour) {
        let mut registrations: Vec<Registration> = Vec::new();
        let mut behaviour = Behaviour::default();
        let mut seen: [Option<Span>; 3] = [None; 3];
        for item in items {
            match item {
                Item::Register(r) => {
                    if let Some(checked) = self.registration(r, shape) {
                        if registrations
                            .iter()
                            .any(|e| e.relation == checked.relation && e.mode == checked.mode)
                        {
                            self.err(
                                r.relation.span,
                                "this signature is registered twice in this form",
                                "registered again here",
                            );
                        } else {
                            registrations.push(checked);
                        }
                    }
                }
                Item::Monitor(span) if self.first(&mut seen[0], *span, "`monitor`") => {
                    behaviour.drives = false;
                }
                Item::Capture {
                    target,
                    source,
                    span,
                } => {
                    if self.first(&mut seen[1], *span, "`capture`")
                        && let Some(c) = self.capture(target, source, shape)
                    {
                        behaviour.capture = c;
                    }
                }
                Item::Progress {
                    output,
                    index,
                    to,
                    span,
                } => {
                    if !self.first(&mut seen[2], *span, "`progress`") {
                        continue;
                    }
                    if output.name != shape.output {
                        self.err(
                            output.span,
                            format!("`{}` is not the output of this form", output.name),
                            format!("the output is `{}`", shape.output),
                        );
                    } else if *index >= shape.dim {
                        self.err(
                            *span,
                            format!(
                                "component {index} does not exist: the output has {} component{}",
                                shape.dim,
                                if shape.dim == 1 { "" } else { "s" }
                            ),
                            format!("valid components are 0..{}", shape.dim),
                        );
                    } else {
                        behaviour.progress = Some(*index);
                    }
                    if let Some(to) = to {
                        match shape.params.iter().position(|p| p.name == to.name) {
                            Some(k) => behaviour.progress_to = Some(k),
                            None => {
                                let names: Vec<&str> =
                                    shape.params.iter().map(|p| p.name.as_str()).collect();
                                self.errors.push(
                                    Diagnostic::new(
                                        to.span,
                                        format!("`{}` is not a parameter of this form", to.name),
                                        "unknown parameter",
                                    )
                                    .with_note(
                                        if names.is_empty() {
                                            "this form has no parameters".to_string()
                                        } else {
                                            format!("its parameters are {}", names.join(", "))
                                        },
                                    ),
                                );
                            }
                        }
                    }
                }
                _ => {}
            }
        }
        (registrations, behaviour)
    }

    fn first(&mut self, slot: &mut Option<Span>, span: Span, what: &str) -> bool {
        if slot.is_some() {
            self.err(
                span,
                format!("{what} is declared twice"),
                "second declaration",
            );
            return false;
        }
        *slot = Some(span);
        true
    }

    fn registration(&mut self, r: &ast::Registration, shape: &Shape) -> Option<Registration> {
        let relation = self.relation_type(&r.relation)?;
        let spec = relation.spec();
        if let Some(why) = spec.not_geometric {
            self.err(
                r.relation.span,
                format!("{} has no geometric form: it is {why}", relation.name()),
                "not a relation a form can serve",
            );
            return None;
        }
        match (&r.mode, spec.selects_by_mode) {
            (None, true) => {
                self.errors.push(
                    Diagnostic::new(
                        r.relation.span,
                        format!(
                            "{} selects its form by alignment condition: name the one this form serves",
                            relation.name()
                        ),
                        "needs `mode NAME`",
                    )
                    .with_note(format!(
                        "write `register {} mode {};`",
                        relation.name(),
                        shape.name
                    )),
                );
                return None;
            }
            (Some(mode), false) => {
                self.err(
                    mode.span,
                    format!(
                        "{} takes no mode: one form serves each of its signatures",
                        relation.name()
                    ),
                    "remove `mode …`",
                );
                return None;
            }
            _ => {}
        }
        if !shape.senses.contains(&spec.sense) {
            self.err(
                r.relation.span,
                format!(
                    "{} is an {} relation, and this form declares no {} sense",
                    relation.name(),
                    spec.sense.name(),
                    spec.sense.name()
                ),
                format!("add `{}` to `sense …;`", spec.sense.name()),
            );
            return None;
        }
        let mut params = shape.params.to_vec();
        for (name, quantity) in &r.defaults {
            let Some(param) = params.iter_mut().find(|p| p.name == name.name) else {
                let names: Vec<&str> = shape.params.iter().map(|p| p.name.as_str()).collect();
                let d = Diagnostic::new(
                    name.span,
                    format!("`{}` is not a parameter of this form", name.name),
                    "unknown parameter",
                );
                self.errors
                    .push(match closest(&name.name, names.iter().copied()) {
                        Some(c) => d.with_note(format!("did you mean `{c}`?")),
                        None if names.is_empty() => d.with_note("this form has no parameters"),
                        None => d.with_note(format!("its parameters are {}", names.join(", "))),
                    });
                continue;
            };
            let dimension = param.dimension;
            let value = self.quantity(quantity, Some(dimension));
            if let (Some(v), Some(limit)) = (value, param.limit)
                && v.abs() > limit
            {
                self.err(
                    quantity.span,
                    format!("`{}` is declared `within` a smaller magnitude", name.name),
                    "beyond the parameter's bound",
                );
                continue;
            }
            param.default = value.or(param.default);
        }
        Some(Registration {
            relation,
            mode: r.mode.as_ref().map(|m| m.name.clone()),
            params,
            span: r.relation.span,
        })
    }

    fn relation_type(&mut self, id: &ast::Ident) -> Option<RelationType> {
        if let Some(t) = RelationType::from_name(&id.name) {
            return Some(t);
        }
        let d = Diagnostic::new(
            id.span,
            format!("`{}` is not a relation type", id.name),
            "unknown relation type",
        );
        let abbreviated = RelationType::ALL
            .into_iter()
            .find(|t| t.abbreviation() == id.name);
        let names = RelationType::ALL.map(RelationType::name);
        self.errors.push(match abbreviated {
            Some(t) => d.with_note(format!("write the full name `{}`", t.name())),
            None => match closest(&id.name, names) {
                Some(c) => d.with_note(format!("did you mean `{c}`?")),
                None => d.with_note(format!("relation types are {}", names.join(", "))),
            },
        });
        None
    }

    fn capture(
        &mut self,
        target: &ast::Ident,
        source: &ast::Ident,
        shape: &Shape,
    ) -> Option<Capture> {
        let side = |id: &ast::Ident| {
            shape
                .operands
                .iter()
                .position(|(n, _)| *n == id.name)
                .map(|i| {
                    if i == 0 {
                        Side::Subject
                    } else {
                        Side::Reference
                    }
                })
        };
        let (Some(t), Some(s)) = (side(target), side(source)) else {
            let bad = if side(target).is_none() {
                target
            } else {
                source
            };
            self.err(
                bad.span,
                format!("`{}` is not an operand of this form", bad.name),
                format!(
                    "expected `{}` or `{}`",
                    shape.operands[0].0, shape.operands[1].0
                ),
            );
            return None;
        };
        if t == s {
            self.err(
                source.span,
                "an operand cannot be captured from itself",
                "name the other operand",
            );
            return None;
        }
        if shape.operands[0].1 != shape.operands[1].1 {
            self.err(
                target.span.to(source.span),
                format!(
                    "a {} cannot be captured from a {}: capture takes operands of one kind",
                    shape.operands[if t == Side::Subject { 0 } else { 1 }]
                        .1
                        .name(),
                    shape.operands[if s == Side::Subject { 0 } else { 1 }]
                        .1
                        .name()
                ),
                "operands of different kinds",
            );
            return None;
        }
        Some(match t {
            Side::Reference => Capture::ReferenceFromSubject,
            Side::Subject => Capture::SubjectFromReference,
        })
    }
}

/// Checks a derived form (`form NAME = BASE { … }`) against its base's checked form: the map,
/// operands, parameters, rank and freedoms are the base's; the file declares its predicate
/// (the base's when it has none), registrations and behaviour.
pub fn check_derived(form: &ast::Form, source: &str, base: &Ir) -> Result<Ir, Diagnostics> {
    let mut cx = Checker::new(source);
    for (name, kind, side) in [
        (&base.subject.0, base.subject.1, Side::Subject),
        (&base.reference.0, base.reference.1, Side::Reference),
    ] {
        let id = ast::Ident {
            name: name.clone(),
            span: form.name.span,
        };
        cx.declare(&id, Name::Operand(side, kind));
    }
    let mut completes = Vec::new();
    let mut declarations = Vec::new();
    for item in &form.items {
        match item {
            Item::Complete(sense, atoms, span) => completes.push((sense.clone(), atoms, *span)),
            Item::Register(_) | Item::Monitor(_) | Item::Capture { .. } | Item::Progress { .. } => {
                declarations.push(item)
            }
            other => {
                let (span, what) = map_item(other);
                cx.errors.push(
                    Diagnostic::new(
                        span,
                        format!(
                            "`{what}` belongs to the map, which `{}` takes from `{}`",
                            form.name.name, base.name
                        ),
                        "not allowed in a derived form",
                    )
                    .with_note(
                        "a derived form declares only `complete`, `register`, `monitor`, `capture` and `progress`",
                    ),
                );
            }
        }
    }
    let completions = if completes.is_empty() {
        base.completions.clone()
    } else {
        cx.completions(
            &completes,
            &base.senses,
            &base.output_name,
            base.dim(),
            &base.params,
            form.end,
        )
    };
    let shape = Shape {
        name: &form.name.name,
        operands: [
            (base.subject.0.as_str(), base.subject.1),
            (base.reference.0.as_str(), base.reference.1),
        ],
        output: &base.output_name,
        dim: base.dim(),
        params: &base.params,
        senses: &base.senses,
    };
    let (registrations, behaviour) = cx.declarations(&declarations, &shape);
    let ir = Ir {
        name: form.name.name.clone(),
        docs: form.docs.clone(),
        completions,
        base: Some(base.name.clone()),
        registrations,
        behaviour,
        ..base.clone()
    };
    cx.finish(Some(ir))
}

fn map_item(item: &Item) -> (Span, &'static str) {
    match item {
        Item::Branch(id) => (id.span, "branch"),
        Item::Param { name, .. } => (name.span, "param"),
        Item::Let(name, _) => (name.span, "let"),
        Item::Output(name, _) => (name.span, "output"),
        Item::Sense(list) => (list[0].span, "sense"),
        Item::Rank(_, span) => (*span, "rank"),
        Item::Preserves(_, span) => (*span, "preserves"),
        _ => (Span::default(), "item"),
    }
}
