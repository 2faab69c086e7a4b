//! A form compiled at run time from a `.rel` file and evaluated by the DSL's reference
//! evaluator (dense multivectors over jets), behind the same [`DynForm`] interface as the
//! generated forms: `taskmap forms check` and `forms eval --file` try a form this way before
//! it is built. Slower than generated code by three orders of magnitude, and independent of it.

use std::borrow::Cow;

use crate::dynamic::{DynEvaluation, DynForm, FormError, FormInfo, MAX_DIM};
use crate::form::{Sign, Twist};
use crate::primitive::AnyPrimitive;
use crate::{
    Behaviour, BoundSpec, ClauseSpec, FormOps, GeneratorSpec, ParamSpec, PredicateSpec,
    RegistrationSpec, Sense,
};
use relations_dsl::Compiled;
use relations_dsl::ir::{Bound, Completion};

/// A run-time form.
pub struct Interpreted {
    compiled: Compiled,
    info: FormInfo,
}

fn leak<T>(v: Vec<T>) -> &'static [T] {
    Vec::leak(v)
}

fn text(s: &str) -> &'static str {
    String::leak(s.to_string())
}

fn predicate(c: &Completion) -> PredicateSpec {
    PredicateSpec {
        sense: c.sense,
        text: text(&c.text),
        clauses: leak(
            c.atoms
                .iter()
                .map(|a| {
                    let (start, end, signed) = a.measure.components();
                    ClauseSpec {
                        start,
                        end,
                        signed,
                        cmp: a.cmp,
                        bound: match a.bound {
                            Bound::Const(v) => BoundSpec::Const(v),
                            Bound::Param(k) => BoundSpec::Param(k),
                        },
                        quantity: a.dimension.name(),
                        text: text(&a.text),
                    }
                })
                .collect(),
        ),
    }
}

fn params(list: &[relations_dsl::ir::Param]) -> &'static [ParamSpec] {
    leak(
        list.iter()
            .map(|p| ParamSpec {
                name: text(&p.name),
                quantity: p.dimension.name(),
                default: p.default,
                limit: p.limit,
            })
            .collect(),
    )
}

impl Interpreted {
    /// Wraps a compiled form. Its description lives as long as the process (a tool makes a
    /// handful), so it can be handed out as a [`FormInfo`] like a generated form's.
    pub fn new(compiled: Compiled, source: &str) -> Result<Interpreted, String> {
        let ir = &compiled.ir;
        if ir.dim() > MAX_DIM {
            return Err(format!(
                "{}: {} output components exceed the runtime's {MAX_DIM}",
                ir.name,
                ir.dim()
            ));
        }
        let info = FormInfo {
            name: text(&ir.name),
            doc: text(&ir.docs.join("\n")),
            dim: ir.dim(),
            rank: ir.rank.0,
            subject: ir.subject.1,
            reference: ir.reference.1,
            senses: leak(ir.senses.clone()),
            branch: ir.branch.as_deref().map(text),
            params: params(&ir.params),
            preserved: leak(
                ir.preserves
                    .iter()
                    .map(|g| GeneratorSpec {
                        motion: g.motion,
                        feature: g.feature,
                        operand: g.operand,
                        text: text(&g.text),
                    })
                    .collect(),
            ),
            labels: leak(ir.output.iter().map(|c| text(&c.label)).collect()),
            predicates: leak(ir.completions.iter().map(predicate).collect()),
            source: text(source),
            base: ir.base.as_deref().map(text),
            behaviour: ir.behaviour,
            registrations: leak(
                ir.registrations
                    .iter()
                    .map(|r| RegistrationSpec {
                        relation: r.relation,
                        mode: r.mode.as_deref().map(text),
                        params: params(&r.params),
                    })
                    .collect(),
            ),
            features: ir.features().map(leak),
            ops: FormOps {
                eval: Default::default(),
                jacobians: Default::default(),
                curvature: Default::default(),
                evaluate: Default::default(),
            },
            windings: ir.windings(),
        };
        Ok(Interpreted { compiled, info })
    }

    /// The compiled form.
    pub fn compiled(&self) -> &Compiled {
        &self.compiled
    }

    /// The parameters and windings' states: as given, or with every winding at its grounding
    /// state (zero) when only the parameters are.
    fn full_params<'p>(&self, params: &'p [f64]) -> Result<Cow<'p, [f64]>, FormError> {
        if params.len() == self.info.state_len() {
            return Ok(Cow::Borrowed(params));
        }
        if params.len() == self.info.params.len() {
            let mut full = params.to_vec();
            full.resize(self.info.state_len(), 0.0);
            return Ok(Cow::Owned(full));
        }
        Err(FormError::Params {
            form: self.info.name,
            expected: self.info.params.len(),
            found: params.len(),
        })
    }

    fn check_kinds(&self, s: &AnyPrimitive, r: &AnyPrimitive) -> Result<(), FormError> {
        let info = self.info;
        for (side, p, expected) in [
            ("subject", s, info.subject),
            ("reference", r, info.reference),
        ] {
            if p.kind() != expected {
                return Err(FormError::WrongKind {
                    form: info.name,
                    side,
                    expected,
                    found: p.kind(),
                });
            }
        }
        Ok(())
    }

    /// How the runtime would treat it.
    pub fn behaviour(&self) -> Behaviour {
        self.info.behaviour
    }
}

impl DynForm for Interpreted {
    fn info(&self) -> FormInfo {
        self.info
    }

    fn evaluate(
        &self,
        s: &AnyPrimitive,
        r: &AnyPrimitive,
        z: Sign,
        params: &[f64],
        vs: &Twist,
        vr: &Twist,
    ) -> Result<DynEvaluation, FormError> {
        let info = self.info;
        self.check_kinds(s, r)?;
        let params = &*self.full_params(params)?;
        let twist = |t: &Twist| std::array::from_fn(|k| t[k]);
        let out = relations_dsl::reference::reference(
            &self.compiled.ir,
            s.coefficients(),
            r.coefficients(),
            params,
            z.value(),
            &twist(vs),
            &twist(vr),
        );
        let mut e = DynEvaluation {
            dim: info.dim,
            ..Default::default()
        };
        e.value[..info.dim].copy_from_slice(&out.value);
        e.curvature[..info.dim].copy_from_slice(&out.curvature);
        e.jac_subject[..info.dim].copy_from_slice(&out.jac_subject);
        e.jac_reference[..info.dim].copy_from_slice(&out.jac_reference);
        Ok(e)
    }

    fn complete(&self, x: &[f64], params: &[f64], sense: Sense) -> Result<Option<bool>, FormError> {
        if x.len() != self.info.dim {
            return Err(FormError::Dim {
                form: self.info.name,
                expected: self.info.dim,
                found: x.len(),
            });
        }
        let params = &*self.full_params(params)?;
        Ok(self.compiled.ir.complete(x, params, sense))
    }

    fn wind(
        &self,
        s: &AnyPrimitive,
        r: &AnyPrimitive,
        z: Sign,
        params: &mut [f64],
    ) -> Result<(), FormError> {
        if self.info.windings == 0 {
            return Ok(());
        }
        self.check_kinds(s, r)?;
        FormError::check_state(self.info.name, self.info.state_len(), params.len())?;
        let next = relations_dsl::reference::windings(
            &self.compiled.ir,
            s.coefficients(),
            r.coefficients(),
            params,
            z.value(),
        );
        params[self.info.params.len()..].copy_from_slice(&next);
        Ok(())
    }
}
