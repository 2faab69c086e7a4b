//! The interface every generated relation form implements.

use nalgebra::{SMatrix, SVector};

use crate::primitive::Primitive;
use crate::{
    Behaviour, GeneratorSpec, Kind, OpCounts, ParamSpec, PredicateSpec, RegistrationSpec, Sense,
};

/// A local twist (ωx, ωy, ωz, vx, vy, vz): rotation about the primitive's anchor, then
/// translation, world-aligned axes.
pub type Twist = SVector<f64, 6>;

/// The branch sign z ∈ {+1, −1}, fixed at grounding.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Sign {
    /// z = +1.
    #[default]
    Plus,
    /// z = −1.
    Minus,
}

impl Sign {
    /// ±1.0.
    #[inline]
    pub fn value(self) -> f64 {
        match self {
            Sign::Plus => 1.0,
            Sign::Minus => -1.0,
        }
    }

    /// Both signs.
    pub const BOTH: [Sign; 2] = [Sign::Plus, Sign::Minus];
}

/// Value, both local Jacobians and the curvature of a form at one configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation<const M: usize> {
    /// x.
    pub value: SVector<f64, M>,
    /// ∂x/∂δ_s.
    pub jac_subject: SMatrix<f64, M, 6>,
    /// ∂x/∂δ_r.
    pub jac_reference: SMatrix<f64, M, 6>,
    /// h(V_s, V_r): ẍ = J_s V̇_s + J_r V̇_r + h.
    pub curvature: SVector<f64, M>,
}

/// Operation counts of each generated function.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FormOps {
    /// `eval`.
    pub eval: OpCounts,
    /// `jac_subject` and `jac_reference` together.
    pub jacobians: OpCounts,
    /// `curvature`.
    pub curvature: OpCounts,
    /// `evaluate` (everything, shared subexpressions computed once).
    pub evaluate: OpCounts,
}

/// A registered relation form: x = coeff_I(N(O(X_s, X_r; z))) with its symbolic Jacobians
/// and curvature, generated from a `.rel` file by `#[relation_form]`.
pub trait RelationForm<const M: usize>: Copy + Default + Send + Sync + 'static {
    /// The subject primitive type.
    type Subject: Primitive;
    /// The reference primitive type.
    type Reference: Primitive;
    /// Parameter values from U, in SI units, then the state of each `unwrap` site
    /// (`[f64; P + WINDINGS]`).
    type Params: Copy
        + AsRef<[f64]>
        + AsMut<[f64]>
        + for<'a> TryFrom<&'a [f64]>
        + Send
        + Sync
        + 'static;
    /// The form's name (the `.rel` file's `form` name).
    const NAME: &'static str;
    /// The form's doc comment.
    const DOC: &'static str;
    /// Registered rank dim B_γ.
    const RANK: usize;
    /// Subject kind.
    const SUBJECT_KIND: Kind;
    /// Reference kind.
    const REFERENCE_KIND: Kind;
    /// Senses it can be used with.
    const SENSES: &'static [Sense];
    /// Name of the branch variable, if any.
    const BRANCH: Option<&'static str>;
    /// Parameters bound from U.
    const PARAMS: &'static [ParamSpec];
    /// Preserved freedoms of the subject.
    const PRESERVED: &'static [GeneratorSpec];
    /// A label per output component.
    const LABELS: [&'static str; M];
    /// Completion predicates, per sense, as written and clause by clause.
    const PREDICATES: &'static [PredicateSpec];
    /// The DSL source.
    const SOURCE: &'static str;
    /// The form whose map this one takes (`form NAME = BASE`), if any.
    const BASE: Option<&'static str>;
    /// How the runtime treats the form (drives or monitors, captures, progress).
    const BEHAVIOUR: Behaviour;
    /// The signatures the form's `register` items claim.
    const REGISTRATIONS: &'static [RegistrationSpec];
    /// The features of the subject and the reference that the output depends on.
    const FEATURES: [&'static [&'static str]; 2];
    /// Operation counts of the generated code.
    const OPS: FormOps;
    /// How many `unwrap` sites the form has: the last `WINDINGS` entries of [`Self::Params`]
    /// hold each site's angle as it last was (zero at grounding), so the angle stays
    /// continuous across the cut of `atan2` — a progress of 300° stays 300°, not −60°.
    const WINDINGS: usize = 0;

    /// Continues every `unwrap` site's angle from its state to the operands as they are now,
    /// and stores it as the new state. Called once per step before the form is evaluated; a
    /// site follows the operands as long as they turn less than half a turn between calls.
    #[inline]
    fn wind(s: &Self::Subject, r: &Self::Reference, z: Sign, p: &mut Self::Params) {
        let _ = (s, r, z, p);
    }

    /// x.
    fn eval(s: &Self::Subject, r: &Self::Reference, z: Sign, p: &Self::Params) -> SVector<f64, M>;
    /// ∂x/∂δ_s (m×6).
    fn jac_subject(
        s: &Self::Subject,
        r: &Self::Reference,
        z: Sign,
        p: &Self::Params,
    ) -> SMatrix<f64, M, 6>;
    /// ∂x/∂δ_r (m×6).
    fn jac_reference(
        s: &Self::Subject,
        r: &Self::Reference,
        z: Sign,
        p: &Self::Params,
    ) -> SMatrix<f64, M, 6>;
    /// h along the twists of subject and reference.
    fn curvature(
        s: &Self::Subject,
        r: &Self::Reference,
        z: Sign,
        p: &Self::Params,
        vs: &Twist,
        vr: &Twist,
    ) -> SVector<f64, M>;
    /// Everything at once, sharing subexpressions.
    fn evaluate(
        s: &Self::Subject,
        r: &Self::Reference,
        z: Sign,
        p: &Self::Params,
        vs: &Twist,
        vr: &Twist,
    ) -> Evaluation<M>;
    /// The completion predicate for `sense`, or `None` if the form has no such sense.
    fn complete(x: &SVector<f64, M>, p: &Self::Params, sense: Sense) -> Option<bool>;
}
