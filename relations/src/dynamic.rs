//! Object-safe access to the generated forms, for registries, CLIs and runtimes that pick a
//! form from data. The static [`RelationForm`] stays the zero-cost path; this wrapper adds
//! only kind and length checks and copies into fixed-capacity buffers (no heap).

use std::marker::PhantomData;

use crate::form::{RelationForm, Sign, Twist};
use crate::primitive::{AnyPrimitive, Primitive};
use crate::{
    Behaviour, FormOps, GeneratorSpec, Kind, ParamSpec, PredicateSpec, RegistrationSpec, Sense,
};

/// Largest output dimension of any form.
pub const MAX_DIM: usize = 6;

/// Everything static about a form.
#[derive(Clone, Copy, Debug)]
pub struct FormInfo {
    /// Name.
    pub name: &'static str,
    /// Doc comment.
    pub doc: &'static str,
    /// Output dimension m.
    pub dim: usize,
    /// Registered rank.
    pub rank: usize,
    /// Subject kind.
    pub subject: Kind,
    /// Reference kind.
    pub reference: Kind,
    /// Senses.
    pub senses: &'static [Sense],
    /// Branch variable name.
    pub branch: Option<&'static str>,
    /// Parameters.
    pub params: &'static [ParamSpec],
    /// Preserved freedoms.
    pub preserved: &'static [GeneratorSpec],
    /// Component labels.
    pub labels: &'static [&'static str],
    /// Completion predicates, per sense, as written and clause by clause.
    pub predicates: &'static [PredicateSpec],
    /// DSL source.
    pub source: &'static str,
    /// The form whose map this one takes, if any.
    pub base: Option<&'static str>,
    /// How the runtime treats it.
    pub behaviour: Behaviour,
    /// The signatures it claims.
    pub registrations: &'static [RegistrationSpec],
    /// The features of the subject and the reference that the output depends on.
    pub features: [&'static [&'static str]; 2],
    /// Op counts.
    pub ops: FormOps,
    /// How many `unwrap` sites keep state after the parameters.
    pub windings: usize,
}

impl FormInfo {
    /// How many values a parameter array holds: the parameters, then the windings' states.
    pub fn state_len(&self) -> usize {
        self.params.len() + self.windings
    }
}

/// Most parameters and windings a form has.
pub const MAX_PARAMS: usize = 8;

/// Results of [`DynForm::evaluate`]; rows beyond `dim` are zero.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DynEvaluation {
    /// Output dimension.
    pub dim: usize,
    /// x.
    pub value: [f64; MAX_DIM],
    /// ∂x/∂δ_s rows.
    pub jac_subject: [[f64; 6]; MAX_DIM],
    /// ∂x/∂δ_r rows.
    pub jac_reference: [[f64; 6]; MAX_DIM],
    /// h.
    pub curvature: [f64; MAX_DIM],
}

impl DynEvaluation {
    /// x as a slice.
    pub fn value(&self) -> &[f64] {
        &self.value[..self.dim]
    }
}

/// Why a dynamic evaluation was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FormError {
    /// An operand has the wrong kind.
    #[error("{form}: the {side} must be a {expected}, not a {found}")]
    WrongKind {
        /// Form name.
        form: &'static str,
        /// `subject` or `reference`.
        side: &'static str,
        /// Kind the form takes.
        expected: Kind,
        /// Kind given.
        found: Kind,
    },
    /// Wrong number of parameters.
    #[error("{form}: expected {expected} parameter value(s), got {found}")]
    Params {
        /// Form name.
        form: &'static str,
        /// How many the form has.
        expected: usize,
        /// How many were given.
        found: usize,
    },
    /// Wrong output length for a completion check.
    #[error("{form}: expected an output of {expected} component(s), got {found}")]
    Dim {
        /// Form name.
        form: &'static str,
        /// m.
        expected: usize,
        /// Given length.
        found: usize,
    },
}

impl FormError {
    /// `Ok` when a state to wind holds all `expected` values (the parameters, then every
    /// winding): unlike an evaluation, winding has no grounding state to fill in.
    pub(crate) fn check_state(
        form: &'static str,
        expected: usize,
        found: usize,
    ) -> Result<(), FormError> {
        if expected == found {
            return Ok(());
        }
        Err(FormError::Params {
            form,
            expected,
            found,
        })
    }
}

/// A relation form behind a vtable.
pub trait DynForm: Send + Sync {
    /// Static description.
    fn info(&self) -> FormInfo;
    /// Value, Jacobians and curvature.
    fn evaluate(
        &self,
        s: &AnyPrimitive,
        r: &AnyPrimitive,
        z: Sign,
        params: &[f64],
        vs: &Twist,
        vr: &Twist,
    ) -> Result<DynEvaluation, FormError>;
    /// [`Self::evaluate`] into a buffer the caller keeps (all of `out` is written): a control
    /// loop then does not move a padded evaluation through a `Result` per leaf and step.
    #[allow(
        clippy::too_many_arguments,
        reason = "evaluate's operands, branch, parameters and twists, plus the buffer"
    )]
    fn evaluate_into(
        &self,
        s: &AnyPrimitive,
        r: &AnyPrimitive,
        z: Sign,
        params: &[f64],
        vs: &Twist,
        vr: &Twist,
        out: &mut DynEvaluation,
    ) -> Result<(), FormError> {
        *out = self.evaluate(s, r, z, params, vs, vr)?;
        Ok(())
    }
    /// The completion predicate for `sense` (`None`: not a sense of this form).
    fn complete(&self, x: &[f64], params: &[f64], sense: Sense) -> Result<Option<bool>, FormError>;
    /// Continues the `unwrap` sites' states in `params` (all [`FormInfo::state_len`] values)
    /// to the operands as they are now; see [`RelationForm::wind`].
    fn wind(
        &self,
        s: &AnyPrimitive,
        r: &AnyPrimitive,
        z: Sign,
        params: &mut [f64],
    ) -> Result<(), FormError>;
}

/// The [`DynForm`] of a generated form type.
pub struct Registered<F, const M: usize>(PhantomData<F>);

impl<F, const M: usize> Registered<F, M> {
    /// The wrapper (a zero-sized value).
    pub const fn new() -> Self {
        Registered(PhantomData)
    }
}

impl<F, const M: usize> Default for Registered<F, M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<F: RelationForm<M>, const M: usize> Registered<F, M> {
    const FITS: () = assert!(M <= MAX_DIM, "a form's output exceeds MAX_DIM");

    const STATE_FITS: () = assert!(
        F::PARAMS.len() + F::WINDINGS <= MAX_PARAMS,
        "a form's parameters and windings exceed MAX_PARAMS"
    );

    /// The form's parameter array from the parameters alone (every winding at its grounding
    /// state, zero) or from parameters and windings.
    fn params(p: &[f64]) -> Result<F::Params, FormError> {
        let () = Self::STATE_FITS;
        let error = || FormError::Params {
            form: F::NAME,
            expected: F::PARAMS.len(),
            found: p.len(),
        };
        if F::WINDINGS > 0 && p.len() == F::PARAMS.len() {
            let mut full = [0.0; MAX_PARAMS];
            full[..p.len()].copy_from_slice(p);
            return F::Params::try_from(&full[..p.len() + F::WINDINGS]).map_err(|_| error());
        }
        F::Params::try_from(p).map_err(|_| error())
    }

    fn operand<'a, P: Primitive>(
        any: &'a AnyPrimitive,
        side: &'static str,
    ) -> Result<&'a P, FormError> {
        P::from_any(any).ok_or(FormError::WrongKind {
            form: F::NAME,
            side,
            expected: P::KIND,
            found: any.kind(),
        })
    }
}

impl<F: RelationForm<M>, const M: usize> DynForm for Registered<F, M> {
    fn info(&self) -> FormInfo {
        let () = Self::FITS;
        FormInfo {
            name: F::NAME,
            doc: F::DOC,
            dim: M,
            rank: F::RANK,
            subject: F::SUBJECT_KIND,
            reference: F::REFERENCE_KIND,
            senses: F::SENSES,
            branch: F::BRANCH,
            params: F::PARAMS,
            preserved: F::PRESERVED,
            labels: const { &F::LABELS },
            predicates: F::PREDICATES,
            source: F::SOURCE,
            base: F::BASE,
            behaviour: F::BEHAVIOUR,
            registrations: F::REGISTRATIONS,
            features: F::FEATURES,
            ops: F::OPS,
            windings: F::WINDINGS,
        }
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
        let mut out = DynEvaluation::default();
        self.evaluate_into(s, r, z, params, vs, vr, &mut out)?;
        Ok(out)
    }

    fn evaluate_into(
        &self,
        s: &AnyPrimitive,
        r: &AnyPrimitive,
        z: Sign,
        params: &[f64],
        vs: &Twist,
        vr: &Twist,
        out: &mut DynEvaluation,
    ) -> Result<(), FormError> {
        let s = Self::operand::<F::Subject>(s, "subject")?;
        let r = Self::operand::<F::Reference>(r, "reference")?;
        let p = Self::params(params)?;
        let e = F::evaluate(s, r, z, &p, vs, vr);
        out.dim = M;
        for i in 0..MAX_DIM {
            let row = i < M;
            let at = |v: &nalgebra::SVector<f64, M>| if row { v[i] } else { 0.0 };
            out.value[i] = at(&e.value);
            out.curvature[i] = at(&e.curvature);
            for k in 0..6 {
                out.jac_subject[i][k] = if row { e.jac_subject[(i, k)] } else { 0.0 };
                out.jac_reference[i][k] = if row { e.jac_reference[(i, k)] } else { 0.0 };
            }
        }
        Ok(())
    }

    fn complete(&self, x: &[f64], params: &[f64], sense: Sense) -> Result<Option<bool>, FormError> {
        if x.len() != M {
            return Err(FormError::Dim {
                form: F::NAME,
                expected: M,
                found: x.len(),
            });
        }
        let p = Self::params(params)?;
        Ok(F::complete(
            &nalgebra::SVector::<f64, M>::from_column_slice(x),
            &p,
            sense,
        ))
    }

    fn wind(
        &self,
        s: &AnyPrimitive,
        r: &AnyPrimitive,
        z: Sign,
        params: &mut [f64],
    ) -> Result<(), FormError> {
        if F::WINDINGS == 0 {
            return Ok(());
        }
        let s = Self::operand::<F::Subject>(s, "subject")?;
        let r = Self::operand::<F::Reference>(r, "reference")?;
        FormError::check_state(F::NAME, F::PARAMS.len() + F::WINDINGS, params.len())?;
        let mut p = Self::params(params)?;
        F::wind(s, r, z, &mut p);
        params.copy_from_slice(p.as_ref());
        Ok(())
    }
}
