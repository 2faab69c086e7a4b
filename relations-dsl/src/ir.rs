//! The checked form: names resolved, grades inferred, units converted to SI.

use crate::blade::Product;
use crate::diagnostic::Span;
use crate::kind::Kind;
use crate::spec::{Behaviour, Feature, Motion, Sense, Side};
use crate::units::Dimension;
use crate::vocabulary::RelationType;

/// Index of an expression node in [`Ir::nodes`].
pub type NodeId = usize;

/// What an operand exposes to expressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Accessor {
    /// `point(X)`: the conformal point of the anchor.
    Point,
    /// `line(X)`: the dual line bivector.
    Line,
    /// `plane(X)`: the dual plane vector `n + (n·p)e∞`.
    Plane,
    /// `sphere(X)`: the dual sphere `up(c) − ½r²e∞`.
    Sphere,
    /// `circle(X)`: the dual circle `sphere(X) ^ plane(X)`.
    Circle,
    /// `anchor(X)` / `center(X)`: the Euclidean anchor.
    Anchor,
    /// `direction(X)`: a line's or direction's Euclidean vector.
    Direction,
    /// `normal(X)`: a plane's or circle's normal.
    Normal,
    /// `radius(X)`.
    Radius,
    /// `start(X)`: a circle's zero-angle direction.
    Start,
    /// `rotor(X)`: a frame's rotor.
    Rotor,
}

impl Accessor {
    /// The accessor a function name denotes.
    pub fn parse(name: &str) -> Option<Accessor> {
        Some(match name {
            "point" => Accessor::Point,
            "line" => Accessor::Line,
            "plane" => Accessor::Plane,
            "sphere" => Accessor::Sphere,
            "circle" => Accessor::Circle,
            "anchor" | "center" => Accessor::Anchor,
            "direction" => Accessor::Direction,
            "normal" => Accessor::Normal,
            "radius" => Accessor::Radius,
            "start" => Accessor::Start,
            "rotor" => Accessor::Rotor,
            _ => return None,
        })
    }

    /// The feature's name in `.rel` files (`anchor` for `anchor` and `center`).
    pub fn name(self) -> &'static str {
        match self {
            Accessor::Point => "point",
            Accessor::Line => "line",
            Accessor::Plane => "plane",
            Accessor::Sphere => "sphere",
            Accessor::Circle => "circle",
            Accessor::Anchor => "anchor",
            Accessor::Direction => "direction",
            Accessor::Normal => "normal",
            Accessor::Radius => "radius",
            Accessor::Start => "start",
            Accessor::Rotor => "rotor",
        }
    }

    /// Kinds that have this accessor.
    pub fn kinds(self) -> &'static [Kind] {
        use Kind::*;
        match self {
            Accessor::Point | Accessor::Anchor => &[Point, Line, Plane, Circle, Sphere, Frame],
            Accessor::Line => &[Line],
            Accessor::Plane | Accessor::Normal => &[Plane, Circle],
            Accessor::Sphere | Accessor::Radius => &[Sphere, Circle],
            Accessor::Circle | Accessor::Start => &[Circle],
            Accessor::Direction => &[Line, Direction],
            Accessor::Rotor => &[Frame],
        }
    }

    /// Grades of the result.
    pub fn grades(self) -> Grades {
        match self {
            Accessor::Radius => Grades::SCALAR,
            Accessor::Line | Accessor::Circle => Grades::of(2),
            Accessor::Rotor => Grades(0b101),
            _ => Grades::of(1),
        }
    }
}

/// Built-in operations on multivectors and scalars.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Builtin {
    /// `up(v)`: the conformal point of a Euclidean vector.
    Up,
    /// `translator(v)`: `1 − ½ v e∞`.
    Translator,
    /// `dual(X)`: `X I⁻¹`.
    Dual,
    /// `unit(X)`: `X / norm(X)`.
    Unit,
    /// `norm(X)`: `√⟨X X̃⟩₀`.
    Norm,
    /// `grade(X, k)`.
    Grade(u32),
    /// `cross(a, b)` of Euclidean vectors.
    Cross,
    /// `sqrt(s)`.
    Sqrt,
    /// `atan2(y, x)`.
    Atan2,
    /// `sin(s)`.
    Sin,
    /// `cos(s)`.
    Cos,
    /// `wrap(s)`: an angle shifted by whole turns into (−π, π].
    Wrap,
    /// `unwrap(s)`: an angle continued across the cut from the value this site had last, which
    /// the runtime keeps as state `k` after the parameters (0 at grounding, so the first value
    /// lies in (−π, π]): φ₀ + wrap(s − φ₀). Locally it is s plus a whole number of turns.
    Unwrap(u32),
}

/// A set of grades 0..=5 as a bit mask.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Grades(pub u8);

impl Grades {
    /// Only grade 0.
    pub const SCALAR: Grades = Grades(1);

    /// A single grade.
    pub const fn of(g: u32) -> Grades {
        Grades(1 << g)
    }

    /// Whether the value is a pure scalar.
    pub fn is_scalar(self) -> bool {
        self.0 == 1
    }

    /// Whether grade `g` may be present.
    pub fn has(self, g: u32) -> bool {
        self.0 & (1 << g) != 0
    }

    /// Grades of a bilinear product.
    pub fn product(self, other: Grades, product: Product) -> Grades {
        let mut out = 0u8;
        for a in 0..6 {
            for b in 0..6 {
                if !self.has(a) || !other.has(b) {
                    continue;
                }
                match product {
                    Product::Geometric => {
                        let lo = a.abs_diff(b);
                        let hi = (a + b).min(10 - a - b);
                        let mut g = lo;
                        while g <= hi {
                            out |= 1 << g;
                            g += 2;
                        }
                    }
                    Product::Outer if a + b <= 5 => out |= 1 << (a + b),
                    Product::Inner if a <= b => out |= 1 << (b - a),
                    _ => {}
                }
            }
        }
        Grades(out)
    }

    /// A readable list, e.g. `{0, 2}`.
    pub fn describe(self) -> String {
        let list: Vec<String> = (0..6)
            .filter(|&g| self.has(g))
            .map(|g| g.to_string())
            .collect();
        format!("{{{}}}", list.join(", "))
    }
}

/// An expression node.
#[derive(Clone, Debug, PartialEq)]
pub enum Node {
    /// A real constant (SI units).
    Const(f64),
    /// A basis blade of the null basis, with the sign its written name carries.
    Blade(u8, f64),
    /// An operand's feature.
    Access(Accessor, Side),
    /// A parameter from U, by index.
    Param(usize),
    /// The branch sign z.
    Branch,
    /// Negation.
    Neg(NodeId),
    /// Reversion `~X`.
    Reverse(NodeId),
    /// Sum.
    Add(NodeId, NodeId),
    /// Difference.
    Sub(NodeId, NodeId),
    /// A bilinear product.
    Product(Product, NodeId, NodeId),
    /// Division by a scalar.
    Div(NodeId, NodeId),
    /// A built-in call.
    Call(Builtin, Vec<NodeId>),
    /// One coefficient (null-basis blade, sign of the written name).
    Coeff(NodeId, u8, f64),
    /// A scalar `let` binding: computed once and differentiated through the chain rule
    /// instead of being expanded into every expression that uses it.
    Hold(NodeId),
}

/// One typed node with the grades it may carry and the source it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Typed {
    /// The node.
    pub node: Node,
    /// Grades it may carry.
    pub grades: Grades,
    /// Source span.
    pub span: Span,
}

/// One scalar output component.
#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    /// The scalar expression.
    pub node: NodeId,
    /// Label for listings (`e23`, or the source text of a scalar).
    pub label: String,
    /// Source span.
    pub span: Span,
}

/// A declared preserved freedom.
#[derive(Clone, Debug, PartialEq)]
pub struct Generator {
    /// Translation or rotation.
    pub motion: Motion,
    /// Which directions.
    pub feature: Feature,
    /// Whose feature.
    pub operand: Side,
    /// The text as written.
    pub text: String,
    /// Source span.
    pub span: Span,
}

/// A parameter declaration.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// Name.
    pub name: String,
    /// Length or angle.
    pub dimension: Dimension,
    /// Default in SI units.
    pub default: Option<f64>,
    /// The largest magnitude a user may state, in SI units (`within …`).
    pub limit: Option<f64>,
    /// Source span.
    pub span: Span,
}

/// What a predicate atom measures.
#[derive(Clone, Debug, PartialEq)]
pub enum Measure {
    /// Euclidean norm of components `[start, end)`.
    Norm(usize, usize),
    /// One signed component.
    Component(usize),
}

impl Measure {
    /// The components measured, `[start, end)`, and whether it is one signed component.
    pub fn components(&self) -> (usize, usize, bool) {
        match *self {
            Measure::Norm(lo, hi) => (lo, hi, false),
            Measure::Component(i) => (i, i + 1, true),
        }
    }
}

/// The right side of a predicate atom.
#[derive(Clone, Debug, PartialEq)]
pub enum Bound {
    /// A constant in SI units.
    Const(f64),
    /// A parameter, by index.
    Param(usize),
}

/// One comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct Atom {
    /// What.
    pub measure: Measure,
    /// How.
    pub cmp: crate::ast::Cmp,
    /// Against what.
    pub bound: Bound,
    /// The bound's dimension (a constant's unit, a parameter's quantity).
    pub dimension: Dimension,
    /// The comparison as written.
    pub text: String,
}

/// A completion predicate for one sense.
#[derive(Clone, Debug, PartialEq)]
pub struct Completion {
    /// The sense it applies to.
    pub sense: Sense,
    /// Conjunction of atoms.
    pub atoms: Vec<Atom>,
    /// Source text (for docs and listings).
    pub text: String,
}

/// A checked `register` item: the signature a form serves.
#[derive(Clone, Debug, PartialEq)]
pub struct Registration {
    /// The relation type.
    pub relation: RelationType,
    /// The alignment condition that selects the form, if the type selects by mode.
    pub mode: Option<String>,
    /// The form's parameters as this registration binds them (its defaults applied).
    pub params: Vec<Param>,
    /// The relation type's token.
    pub span: Span,
}

/// A checked relation form.
#[derive(Clone, Debug, PartialEq)]
pub struct Ir {
    /// Form name (snake case).
    pub name: String,
    /// Doc lines.
    pub docs: Vec<String>,
    /// Subject operand name and kind.
    pub subject: (String, Kind),
    /// Reference operand name and kind.
    pub reference: (String, Kind),
    /// Branch name, if the form has one.
    pub branch: Option<String>,
    /// Parameters from U.
    pub params: Vec<Param>,
    /// Expression arena.
    pub nodes: Vec<Typed>,
    /// Output name (`x`).
    pub output_name: String,
    /// Output components.
    pub output: Vec<Component>,
    /// Span of the output expression.
    pub output_span: Span,
    /// Senses the form can be used with.
    pub senses: Vec<Sense>,
    /// Declared rank and its span.
    pub rank: (usize, Span),
    /// Preserved freedoms of the subject.
    pub preserves: Vec<Generator>,
    /// Completion predicates, one per sense.
    pub completions: Vec<Completion>,
    /// The form whose map this one takes (`form NAME = BASE`), if any.
    pub base: Option<String>,
    /// The signatures the form serves.
    pub registrations: Vec<Registration>,
    /// How the runtime treats it.
    pub behaviour: Behaviour,
}

impl Ir {
    /// Output dimension m.
    pub fn dim(&self) -> usize {
        self.output.len()
    }

    /// How many `unwrap` sites the form has. Each keeps the angle it had last as a state that
    /// follows the parameters: the form's parameter array holds the parameters, then these.
    pub fn windings(&self) -> usize {
        self.nodes
            .iter()
            .filter(|n| matches!(n.node, Node::Call(Builtin::Unwrap(_), _)))
            .count()
    }
}

impl Ir {
    /// The completion predicate for `sense` evaluated on `x` (`None`: not a sense of the
    /// form), as the generated `complete` evaluates it.
    pub fn complete(&self, x: &[f64], params: &[f64], sense: Sense) -> Option<bool> {
        let pred = self.completions.iter().find(|c| c.sense == sense)?;
        Some(pred.atoms.iter().all(|a| {
            let lhs = match a.measure {
                Measure::Norm(lo, hi) => x[lo..hi].iter().map(|v| v * v).sum::<f64>().sqrt(),
                Measure::Component(i) => x[i],
            };
            let rhs = match a.bound {
                Bound::Const(v) => v,
                Bound::Param(k) => params[k],
            };
            a.cmp.holds(lhs, rhs)
        }))
    }
}

impl Ir {
    /// The features of each operand (subject, reference) that the output depends on, sorted:
    /// what a caller must supply for the value and Jacobians to mean what they say.
    pub fn features(&self) -> [Vec<&'static str>; 2] {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<NodeId> = self.output.iter().map(|c| c.node).collect();
        let mut out = [Vec::new(), Vec::new()];
        while let Some(n) = stack.pop() {
            if std::mem::replace(&mut seen[n], true) {
                continue;
            }
            match &self.nodes[n].node {
                Node::Access(acc, side) => out[*side as usize].push(acc.name()),
                Node::Neg(a) | Node::Reverse(a) | Node::Coeff(a, ..) | Node::Hold(a) => {
                    stack.push(*a)
                }
                Node::Add(a, b) | Node::Sub(a, b) | Node::Product(_, a, b) | Node::Div(a, b) => {
                    stack.extend([*a, *b])
                }
                Node::Call(_, args) => stack.extend(args),
                Node::Const(_) | Node::Blade(..) | Node::Param(_) | Node::Branch => {}
            }
        }
        for list in &mut out {
            list.sort_unstable();
            list.dedup();
        }
        out
    }
}
