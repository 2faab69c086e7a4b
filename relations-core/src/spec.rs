//! Plain descriptions of a compiled form that generated code exposes as constants.

pub use crate::sense::Sense;

/// A motion of a preserved freedom.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Motion {
    /// A translation.
    Translate,
    /// A rotation.
    Rotate,
}

/// Which directions a generator spans.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Feature {
    /// All three axes (about the subject's anchor for rotations).
    All,
    /// The operand's axis: a line's line, a circle's or plane's normal through its anchor.
    Axis,
    /// The two directions in the operand's plane.
    Plane,
}

/// Which operand a generator refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// The subject.
    Subject,
    /// The reference.
    Reference,
}

/// A preserved freedom of the subject, as declared in the `.rel` file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct GeneratorSpec {
    /// Translation or rotation.
    pub motion: Motion,
    /// Which directions.
    pub feature: Feature,
    /// Whose feature defines them (ignored for [`Feature::All`]).
    pub operand: Side,
    /// The declaration as written.
    pub text: &'static str,
}

/// A parameter bound from the user constraints U.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamSpec {
    /// Its name in U.
    pub name: &'static str,
    /// `length` or `angle`.
    pub quantity: &'static str,
    /// Default in SI units, if U may omit it.
    pub default: Option<f64>,
    /// The largest magnitude U may state, in SI units, when the form bounds it (`within …`);
    /// otherwise the vocabulary's bound for the quantity applies.
    pub limit: Option<f64>,
}

/// Arithmetic counts of one generated function.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct OpCounts {
    /// Additions and subtractions.
    pub add: u32,
    /// Multiplications (negations included).
    pub mul: u32,
    /// Divisions and square roots.
    pub div_sqrt: u32,
    /// `atan2`, `sin`, `cos`.
    pub trig: u32,
}

impl OpCounts {
    /// Total operations.
    pub const fn total(&self) -> u32 {
        self.add + self.mul + self.div_sqrt + self.trig
    }
}

/// What a relation captures from the scene when it activates, as its `.rel` file declares.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Capture {
    /// Nothing: both operands are grounded as the catalog gives them.
    #[default]
    Nothing,
    /// `capture reference = subject;`: the reference becomes the subject as it is at
    /// activation, carried by the reference's body, and the subject's entity rides with that
    /// body while it is held (a grasp keeps the relative pose it was made with). Such a
    /// relation is grounded before the others of its phase, so their features of the held
    /// entity ride with the body too.
    ReferenceFromSubject,
    /// `capture subject = reference;`: the subject becomes the reference as it is at
    /// activation, carried by the subject's body (a grasp on a bar is kept as it was made,
    /// not pulled onto the catalog's grip axis).
    SubjectFromReference,
}

impl Capture {
    /// The declaration as written, for listings.
    pub fn text(self) -> &'static str {
        match self {
            Capture::Nothing => "nothing",
            Capture::ReferenceFromSubject => "reference = subject",
            Capture::SubjectFromReference => "subject = reference",
        }
    }
}

/// How the runtime treats a form, as its `.rel` file declares: the runner, grounding, the
/// lock and the experiments ask this, never a form's name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Behaviour {
    /// Whether the relation pulls on the robot (`false` for `monitor;`: its residual gates
    /// phases, but it adds no force — moving the hand cannot undo a slip of what it carries).
    pub drives: bool,
    /// What is captured at activation.
    pub capture: Capture,
    /// The output component that measures progress along the path the relation preserves
    /// (`progress x[i];`): what a lock obstructs, what a stall falls short in.
    pub progress: Option<usize>,
    /// The parameter that sets where the progress ends (`progress x[i] to target;`), measured
    /// from the reference path's start in the path's own unit — radians around a circle,
    /// metres along a line: how far, and which way, the relation asks the subject to travel.
    pub progress_to: Option<usize>,
}

impl Default for Behaviour {
    fn default() -> Self {
        Behaviour {
            drives: true,
            capture: Capture::Nothing,
            progress: None,
            progress_to: None,
        }
    }
}

/// One `register TYPE [mode NAME] [default p = q, …];` of a form.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RegistrationSpec {
    /// The relation type served.
    pub relation: crate::vocabulary::RelationType,
    /// The alignment condition that selects the form, for types that select by mode.
    pub mode: Option<&'static str>,
    /// The parameters as this registration binds them: the form's, with defaults overridden.
    pub params: &'static [ParamSpec],
}

/// Comparison in a completion predicate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Cmp {
    /// `<`.
    Lt,
    /// `<=`.
    Le,
    /// `>`.
    Gt,
    /// `>=`.
    Ge,
}

impl Cmp {
    /// Whether `lhs cmp rhs` (false when either is NaN).
    pub fn holds(self, lhs: f64, rhs: f64) -> bool {
        match self {
            Cmp::Lt => lhs < rhs,
            Cmp::Le => lhs <= rhs,
            Cmp::Gt => lhs > rhs,
            Cmp::Ge => lhs >= rhs,
        }
    }

    /// As written.
    pub fn symbol(self) -> &'static str {
        match self {
            Cmp::Lt => "<",
            Cmp::Le => "≤",
            Cmp::Gt => ">",
            Cmp::Ge => "≥",
        }
    }
}

/// What a clause compares against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BoundSpec {
    /// A constant in SI units.
    Const(f64),
    /// A parameter of the form, by index.
    Param(usize),
}

/// One comparison of a completion predicate, kept apart so a report can give each measured
/// value with its unit next to its tolerance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClauseSpec {
    /// The output components measured: the norm of `x[start..end]`, or the signed component
    /// `x[start]` when `signed`.
    pub start: usize,
    /// See `start`.
    pub end: usize,
    /// A signed component (`x[i] >= …`) rather than a norm (`|x[a..b]| < …`).
    pub signed: bool,
    /// How it compares.
    pub cmp: Cmp,
    /// Against what.
    pub bound: BoundSpec,
    /// `length`, `angle` or `dimensionless`: the bound's quantity, and so the measured one's.
    pub quantity: &'static str,
    /// The clause as written (`|x[3..6]| < 1 mm`).
    pub text: &'static str,
}

impl ClauseSpec {
    /// The measured value (SI) for output `x`.
    pub fn measure(&self, x: &[f64]) -> f64 {
        if self.signed {
            x[self.start]
        } else {
            x[self.start..self.end]
                .iter()
                .map(|v| v * v)
                .sum::<f64>()
                .sqrt()
        }
    }

    /// The bound (SI) for parameter values `params`.
    pub fn bound(&self, params: &[f64]) -> f64 {
        match self.bound {
            BoundSpec::Const(v) => v,
            BoundSpec::Param(k) => params[k],
        }
    }

    /// Whether the clause holds.
    pub fn holds(&self, x: &[f64], params: &[f64]) -> bool {
        self.cmp.holds(self.measure(x), self.bound(params))
    }
}

/// A completion predicate for one sense: a conjunction of clauses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PredicateSpec {
    /// The sense it applies to.
    pub sense: Sense,
    /// As written (`|x[0..3]| < 0.5 deg and |x[3..6]| < 1 mm`).
    pub text: &'static str,
    /// Its clauses.
    pub clauses: &'static [ClauseSpec],
}
