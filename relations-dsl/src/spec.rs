//! Plain descriptions of a compiled form that generated code exposes as constants.

/// How a relation's output is used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Sense {
    /// Drive the output to zero.
    Equality,
    /// Keep the output non-negative (a margin).
    Inequality,
}

impl Sense {
    /// The keyword in `.rel` files.
    pub fn name(self) -> &'static str {
        match self {
            Sense::Equality => "equality",
            Sense::Inequality => "inequality",
        }
    }
}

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
