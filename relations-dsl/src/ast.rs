//! The syntax tree of a `.rel` file, as written.

use crate::diagnostic::Span;

/// A name with its span.
#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    /// The text.
    pub name: String,
    /// Where it was written.
    pub span: Span,
}

/// A number with an optional unit (`0.5 deg`, `1 mm`, `2`).
#[derive(Clone, Debug, PartialEq)]
pub struct Quantity {
    /// The number as written.
    pub value: f64,
    /// The unit, if any.
    pub unit: Option<Ident>,
    /// Number and unit.
    pub span: Span,
}

/// One operand of the form header (`S: Line`).
#[derive(Clone, Debug, PartialEq)]
pub struct Operand {
    /// The name the body uses.
    pub name: Ident,
    /// The primitive kind.
    pub kind: Ident,
}

/// What follows a form's name: its operands, or the form whose map it takes.
#[derive(Clone, Debug, PartialEq)]
pub enum Header {
    /// `form NAME(S: Kind, R: Kind)`: the form defines its own map.
    Map {
        /// The subject operand.
        subject: Operand,
        /// The reference operand.
        reference: Operand,
    },
    /// `form NAME = BASE`: the map, operands, rank and freedoms are `BASE`'s; the file
    /// declares only its predicate, registrations and behaviour.
    Derived(Ident),
}

/// A whole `.rel` file.
#[derive(Clone, Debug, PartialEq)]
pub struct Form {
    /// `///` lines before `form`.
    pub docs: Vec<String>,
    /// The form's name.
    pub name: Ident,
    /// Operands or base.
    pub header: Header,
    /// Body items in order.
    pub items: Vec<Item>,
    /// The closing brace.
    pub end: Span,
}

/// Unary operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnaryOp {
    /// `-x`.
    Neg,
    /// `~x` (reverse).
    Reverse,
}

/// Binary operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinaryOp {
    /// `+`.
    Add,
    /// `-`.
    Sub,
    /// `*` geometric product.
    Mul,
    /// `/` by a scalar.
    Div,
    /// `^` outer product.
    Outer,
    /// `|` left contraction.
    Inner,
}

/// An expression.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// A literal, possibly with a unit.
    Number(Quantity),
    /// A name: operand, parameter, branch, `let` binding or blade.
    Name(Ident),
    /// A built-in function call.
    Call(Ident, Vec<Expr>, Span),
    /// A unary operation.
    Unary(UnaryOp, Box<Expr>, Span),
    /// A binary operation.
    Binary(BinaryOp, Box<Expr>, Box<Expr>, Span),
    /// A coefficient index `X[e1, e2]` or `X[moment]`.
    Index(Box<Expr>, Vec<Ident>, Span),
    /// A list of components `[a, b[e1, e2]]`.
    List(Vec<Expr>, Span),
}

impl Expr {
    /// The same expression covering `span` (its parentheses); a bare number or name keeps
    /// its own token's span.
    pub fn spanning(mut self, span: Span) -> Expr {
        match &mut self {
            Expr::Call(_, _, s)
            | Expr::Unary(_, _, s)
            | Expr::Binary(_, _, _, s)
            | Expr::Index(_, _, s)
            | Expr::List(_, s) => *s = span,
            Expr::Number(_) | Expr::Name(_) => {}
        }
        self
    }

    /// The span of the whole expression.
    pub fn span(&self) -> Span {
        match self {
            Expr::Number(q) => q.span,
            Expr::Name(i) => i.span,
            Expr::Call(_, _, s)
            | Expr::Unary(_, _, s)
            | Expr::Binary(_, _, _, s)
            | Expr::Index(_, _, s)
            | Expr::List(_, s) => *s,
        }
    }
}

/// A preserved freedom: `translate(axis(S))`, `rotate(all)`, `translate(plane(R))`.
#[derive(Clone, Debug, PartialEq)]
pub struct Generator {
    /// `translate` or `rotate`.
    pub motion: Ident,
    /// `axis`, `plane`, or `None` for `all`.
    pub feature: Option<Ident>,
    /// The operand whose feature gives the direction (absent for `all`).
    pub operand: Option<Ident>,
    /// The whole generator.
    pub span: Span,
}

pub use crate::spec::Cmp;

/// The left side of a predicate atom.
#[derive(Clone, Debug, PartialEq)]
pub enum Measure {
    /// `|x|`, `|x[i]|` or `|x[a..b]|`: Euclidean norm of a slice.
    Norm {
        /// The output name.
        output: Ident,
        /// `[start, end)`, or the whole output.
        range: Option<(usize, usize)>,
        /// The bars and everything between.
        span: Span,
    },
    /// `x[i]`: one signed component.
    Component {
        /// The output name.
        output: Ident,
        /// The component.
        index: usize,
        /// The whole term.
        span: Span,
    },
}

/// The right side of a predicate atom.
#[derive(Clone, Debug, PartialEq)]
pub enum Bound {
    /// A quantity with a unit.
    Quantity(Quantity),
    /// A parameter of the form.
    Param(Ident),
}

/// One comparison of a completion predicate.
#[derive(Clone, Debug, PartialEq)]
pub struct Atom {
    /// What is measured.
    pub measure: Measure,
    /// How it compares.
    pub cmp: Cmp,
    /// Against what.
    pub bound: Bound,
    /// The whole atom.
    pub span: Span,
}

/// A body item.
#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    /// `branch z;`: a sign ±1 fixed at grounding.
    Branch(Ident),
    /// `param gap: length = 0 m;`, or with a bound on its magnitude,
    /// `param target: angle = 0 deg within 360 deg;`.
    Param {
        /// The name.
        name: Ident,
        /// `length` or `angle`.
        quantity: Ident,
        /// The default, if the user may omit it.
        default: Option<Quantity>,
        /// The largest magnitude a user may state (`within …`), if the form bounds it.
        within: Option<Quantity>,
    },
    /// `let name = expr;`.
    Let(Ident, Expr),
    /// `output x = expr;`.
    Output(Ident, Expr),
    /// `sense equality, inequality;`.
    Sense(Vec<Ident>),
    /// `rank 4;`.
    Rank(usize, Span),
    /// `preserves ...;` (empty for `preserves nothing;`).
    Preserves(Vec<Generator>, Span),
    /// `complete [sense:] atom and atom;`.
    Complete(Option<Ident>, Vec<Atom>, Span),
    /// `register TYPE [mode NAME] [default p = q, …];`.
    Register(Registration),
    /// `monitor;`: the relation gates phases but pulls with no weight.
    Monitor(Span),
    /// `capture reference = subject;` or `capture subject = reference;`.
    Capture {
        /// The operand replaced at activation.
        target: Ident,
        /// The operand it is captured from.
        source: Ident,
        /// The whole item.
        span: Span,
    },
    /// `progress x[i];` or `progress x[i] to target;`: the component that measures progress
    /// along the preserved path, and the parameter that says where it ends.
    Progress {
        /// The output name.
        output: Ident,
        /// The component.
        index: usize,
        /// The parameter that sets the goal of the progress, if any.
        to: Option<Ident>,
        /// The whole term.
        span: Span,
    },
}

/// One registration of a form for a relation signature.
#[derive(Clone, Debug, PartialEq)]
pub struct Registration {
    /// The relation type (`ALIGN_AFFORDANCES`).
    pub relation: Ident,
    /// The alignment condition that selects the form (`mode line_coincidence`).
    pub mode: Option<Ident>,
    /// Parameter defaults this registration sets (`default gap = 5 cm`).
    pub defaults: Vec<(Ident, Quantity)>,
    /// The `register` keyword.
    pub keyword: Span,
}
