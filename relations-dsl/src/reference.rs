//! The reference evaluator: a dense 32-component multivector interpreter of the checked IR in
//! the *orthonormal* basis, generic over the scalar. With [`Jet`] scalars it gives first and
//! second derivatives along a curve; the curve is produced by applying CGA motors (translator
//! and rotor sandwiches) to the primitives' embeddings.
//!
//! It shares only the IR and the blade sign rule with the symbolic path — no polynomials,
//! no product tables in the null basis, no hand-written coefficient rates — so it is the
//! independent baseline the tests and benchmarks compare generated code against.

use std::ops::{Add, Mul, Neg, Sub};
use std::sync::OnceLock;

use crate::blade::{self, BLADES, E0_BIT, EINF_BIT, Product};
use crate::compiled::Outputs;
use crate::ir::{Accessor, Builtin, Ir, Node, NodeId};
use crate::kind::{Kind, Role};
use crate::spec::Side;

/// A number the interpreter can compute with.
pub trait Scalar:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    /// A constant.
    fn constant(v: f64) -> Self;
    /// `1/x`.
    fn recip(self) -> Self;
    /// `√x`.
    fn sqrt(self) -> Self;
    /// `sin x`.
    fn sin(self) -> Self;
    /// `cos x`.
    fn cos(self) -> Self;
    /// `atan2(self, x)`.
    fn atan2(self, x: Self) -> Self;
    /// Shifted by whole turns into (−π, π].
    fn wrap(self) -> Self;
    /// Whether this is exactly zero (to skip work).
    fn is_zero(&self) -> bool;
}

impl Scalar for f64 {
    fn constant(v: f64) -> Self {
        v
    }
    fn recip(self) -> Self {
        1.0 / self
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    fn sin(self) -> Self {
        f64::sin(self)
    }
    fn cos(self) -> Self {
        f64::cos(self)
    }
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
    fn wrap(self) -> Self {
        crate::poly::wrap_angle(self)
    }
    fn is_zero(&self) -> bool {
        *self == 0.0
    }
}

/// A second-order jet: value, first and second derivative along a curve parameter t.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Jet {
    /// f(0).
    pub v: f64,
    /// f′(0).
    pub d: f64,
    /// f″(0).
    pub dd: f64,
}

impl Jet {
    /// A jet with all three parts.
    pub fn new(v: f64, d: f64, dd: f64) -> Self {
        Jet { v, d, dd }
    }

    /// Composition with a scalar function given f, f′, f″ at the value.
    fn chain(self, f: f64, f1: f64, f2: f64) -> Jet {
        Jet {
            v: f,
            d: f1 * self.d,
            dd: f2 * self.d * self.d + f1 * self.dd,
        }
    }
}

impl Add for Jet {
    type Output = Jet;
    fn add(self, o: Jet) -> Jet {
        Jet::new(self.v + o.v, self.d + o.d, self.dd + o.dd)
    }
}

impl Sub for Jet {
    type Output = Jet;
    fn sub(self, o: Jet) -> Jet {
        Jet::new(self.v - o.v, self.d - o.d, self.dd - o.dd)
    }
}

impl Mul for Jet {
    type Output = Jet;
    fn mul(self, o: Jet) -> Jet {
        Jet::new(
            self.v * o.v,
            self.d * o.v + self.v * o.d,
            self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd,
        )
    }
}

impl Neg for Jet {
    type Output = Jet;
    fn neg(self) -> Jet {
        Jet::new(-self.v, -self.d, -self.dd)
    }
}

impl Scalar for Jet {
    fn constant(v: f64) -> Self {
        Jet::new(v, 0.0, 0.0)
    }
    fn recip(self) -> Self {
        let r = 1.0 / self.v;
        self.chain(r, -r * r, 2.0 * r * r * r)
    }
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        self.chain(s, 0.5 / s, -0.25 / (s * s * s))
    }
    fn sin(self) -> Self {
        self.chain(self.v.sin(), self.v.cos(), -self.v.sin())
    }
    fn cos(self) -> Self {
        self.chain(self.v.cos(), -self.v.sin(), -self.v.cos())
    }
    fn atan2(self, x: Self) -> Self {
        let y = self;
        let r2 = x.v * x.v + y.v * y.v;
        let n = x.v * y.d - y.v * x.d;
        let n1 = x.v * y.dd - y.v * x.dd;
        let r21 = 2.0 * (x.v * x.d + y.v * y.d);
        Jet::new(y.v.atan2(x.v), n / r2, (n1 * r2 - n * r21) / (r2 * r2))
    }
    fn wrap(self) -> Self {
        Jet::new(crate::poly::wrap_angle(self.v), self.d, self.dd)
    }
    fn is_zero(&self) -> bool {
        self.v == 0.0 && self.d == 0.0 && self.dd == 0.0
    }
}

/// A dense multivector in the orthonormal basis e1, e2, e3, e₊, e₋.
#[derive(Clone, Copy, Debug)]
pub struct Dense<T>(pub [T; BLADES]);

impl<T: Scalar> Dense<T> {
    fn zero() -> Self {
        Dense([T::constant(0.0); BLADES])
    }

    fn scalar(v: T) -> Self {
        let mut m = Self::zero();
        m.0[0] = v;
        m
    }

    fn vector(v: [T; 3]) -> Self {
        let mut m = Self::zero();
        m.0[1] = v[0];
        m.0[2] = v[1];
        m.0[4] = v[2];
        m
    }

    fn constant(c: &[f64; BLADES]) -> Self {
        Dense(c.map(T::constant))
    }

    fn map(&self, f: impl Fn(usize, T) -> T) -> Self {
        let mut out = *self;
        for (i, v) in out.0.iter_mut().enumerate() {
            *v = f(i, *v);
        }
        out
    }

    fn plus(&self, o: &Self) -> Self {
        self.map(|i, v| v + o.0[i])
    }

    fn minus(&self, o: &Self) -> Self {
        self.map(|i, v| v - o.0[i])
    }

    fn scale(&self, s: T) -> Self {
        self.map(|_, v| v * s)
    }

    fn reverse(&self) -> Self {
        self.map(|i, v| v * T::constant(blade::reverse_sign(i as u8)))
    }

    fn product(&self, o: &Self, kind: Product) -> Self {
        let mut out = Self::zero();
        for (a, &x) in self.0.iter().enumerate() {
            if x.is_zero() {
                continue;
            }
            for (b, &y) in o.0.iter().enumerate() {
                if y.is_zero() {
                    continue;
                }
                let (a8, b8) = (a as u8, b as u8);
                let (sign, k) = blade::orthonormal_product(a8, b8);
                let keep = match kind {
                    Product::Geometric => true,
                    Product::Outer => (a8 & b8) == 0,
                    Product::Inner => {
                        blade::grade(a8) <= blade::grade(b8)
                            && blade::grade(k) == blade::grade(b8) - blade::grade(a8)
                    }
                };
                if keep {
                    out.0[k as usize] = out.0[k as usize] + T::constant(sign) * x * y;
                }
            }
        }
        out
    }

    fn euclidean(&self) -> [T; 3] {
        [self.0[1], self.0[2], self.0[4]]
    }
}

fn einf<T: Scalar>() -> Dense<T> {
    let mut m = Dense::zero();
    m.0[E0_BIT as usize] = T::constant(1.0);
    m.0[EINF_BIT as usize] = T::constant(1.0);
    m
}

fn e0<T: Scalar>() -> Dense<T> {
    let mut m = Dense::zero();
    m.0[E0_BIT as usize] = T::constant(-0.5);
    m.0[EINF_BIT as usize] = T::constant(0.5);
    m
}

fn up<T: Scalar>(p: [T; 3]) -> Dense<T> {
    let half_sq = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) * T::constant(0.5);
    Dense::vector(p).plus(&einf().scale(half_sq)).plus(&e0())
}

fn pseudoscalar_inverse<T: Scalar>() -> Dense<T> {
    let (square, _) = blade::orthonormal_product(31, 31);
    let mut m = Dense::zero();
    m.0[31] = T::constant(1.0 / square);
    m
}

/// Null-basis coefficient `k` of orthonormal blade `b`: `NULL_OF[b][k]`.
fn null_of() -> &'static [[f64; BLADES]; BLADES] {
    static TABLE: OnceLock<[[f64; BLADES]; BLADES]> = OnceLock::new();
    TABLE.get_or_init(|| std::array::from_fn(|b| blade::orthonormal_to_null(b as u8)))
}

struct Interpreter<'a, T> {
    ir: &'a Ir,
    subject: &'a [T],
    reference: &'a [T],
    params: &'a [f64],
    branch: f64,
    memo: Vec<Option<Dense<T>>>,
}

impl<'a, T: Scalar> Interpreter<'a, T> {
    fn new(
        ir: &'a Ir,
        subject: &'a [T],
        reference: &'a [T],
        params: &'a [f64],
        branch: f64,
    ) -> Self {
        Interpreter {
            ir,
            subject,
            reference,
            params,
            branch,
            memo: vec![None; ir.nodes.len()],
        }
    }

    fn coefficients(&self, side: Side) -> (Kind, &[T]) {
        match side {
            Side::Subject => (self.ir.subject.1, self.subject),
            Side::Reference => (self.ir.reference.1, self.reference),
        }
    }

    fn vec3(&self, side: Side, role_name: &str) -> [T; 3] {
        let (kind, c) = self.coefficients(side);
        let f = match role_name {
            "anchor" => kind.anchor(),
            "axis" => kind.axis_direction().or_else(|| kind.field("d")),
            other => kind.field(other),
        }
        .expect("checked accessor");
        [c[f.offset], c[f.offset + 1], c[f.offset + 2]]
    }

    fn scalar_field(&self, side: Side, name: &str) -> T {
        let (kind, c) = self.coefficients(side);
        c[kind.field(name).expect("checked accessor").offset]
    }

    fn plane(&self, side: Side) -> Dense<T> {
        let (p, n) = (self.vec3(side, "anchor"), self.vec3(side, "n"));
        let offset = n[0] * p[0] + n[1] * p[1] + n[2] * p[2];
        Dense::vector(n).plus(&einf().scale(offset))
    }

    fn sphere(&self, side: Side) -> Dense<T> {
        let r = self.scalar_field(side, "r");
        up(self.vec3(side, "anchor")).minus(&einf().scale(r * r * T::constant(0.5)))
    }

    fn access(&self, acc: Accessor, side: Side) -> Dense<T> {
        match acc {
            Accessor::Point => up(self.vec3(side, "anchor")),
            Accessor::Line => {
                let (p, d) = (self.vec3(side, "anchor"), self.vec3(side, "d"));
                let q = [p[0] + d[0], p[1] + d[1], p[2] + d[2]];
                up(p)
                    .product(&up(q), Product::Outer)
                    .product(&einf(), Product::Outer)
                    .product(&pseudoscalar_inverse(), Product::Geometric)
            }
            Accessor::Plane => self.plane(side),
            Accessor::Sphere => self.sphere(side),
            Accessor::Circle => self.sphere(side).product(&self.plane(side), Product::Outer),
            Accessor::Anchor => Dense::vector(self.vec3(side, "anchor")),
            Accessor::Direction => Dense::vector(self.vec3(side, "axis")),
            Accessor::Normal => Dense::vector(self.vec3(side, "n")),
            Accessor::Start => Dense::vector(self.vec3(side, "u")),
            Accessor::Radius => Dense::scalar(self.scalar_field(side, "r")),
            Accessor::Rotor => {
                let (kind, c) = self.coefficients(side);
                let o = kind.field("q").expect("checked accessor").offset;
                let mut m = Dense::zero();
                m.0[0] = c[o];
                m.0[6] = -c[o + 1];
                m.0[5] = c[o + 2];
                m.0[3] = -c[o + 3];
                m
            }
        }
    }

    fn eval(&mut self, id: NodeId) -> Dense<T> {
        if let Some(m) = self.memo[id] {
            return m;
        }
        let value = match &self.ir.nodes[id].node {
            Node::Const(c) => Dense::scalar(T::constant(*c)),
            Node::Blade(bits, sign) => {
                let dense = blade::null_to_orthonormal(*bits);
                Dense::constant(&dense).scale(T::constant(*sign))
            }
            Node::Access(acc, side) => self.access(*acc, *side),
            Node::Param(i) => Dense::scalar(T::constant(self.params[*i])),
            Node::Branch => Dense::scalar(T::constant(self.branch)),
            Node::Neg(a) => self.eval(*a).scale(T::constant(-1.0)),
            Node::Reverse(a) => self.eval(*a).reverse(),
            Node::Add(a, b) => self.eval(*a).plus(&self.eval(*b)),
            Node::Sub(a, b) => self.eval(*a).minus(&self.eval(*b)),
            Node::Product(kind, a, b) => self.eval(*a).product(&self.eval(*b), *kind),
            Node::Div(a, b) => {
                let d = self.eval(*b).0[0].recip();
                self.eval(*a).scale(d)
            }
            Node::Hold(a) => self.eval(*a),
            Node::Coeff(a, bits, sign) => {
                let x = self.eval(*a);
                let table = null_of();
                let mut c = T::constant(0.0);
                for (b, &v) in x.0.iter().enumerate() {
                    let k = table[b][*bits as usize];
                    if k != 0.0 {
                        c = c + v * T::constant(k);
                    }
                }
                Dense::scalar(c * T::constant(*sign))
            }
            Node::Call(Builtin::Unwrap(k), args) => {
                let last = T::constant(self.params[self.ir.params.len() + *k as usize]);
                let s = self.eval(args[0]).0[0];
                Dense::scalar((s - last).wrap() + last)
            }
            Node::Call(builtin, args) => {
                let args: Vec<Dense<T>> = args.clone().iter().map(|&a| self.eval(a)).collect();
                call(*builtin, &args)
            }
        };
        self.memo[id] = Some(value);
        value
    }
}

fn call<T: Scalar>(builtin: Builtin, args: &[Dense<T>]) -> Dense<T> {
    let x = &args[0];
    match builtin {
        Builtin::Up => up(x.euclidean()),
        Builtin::Translator => {
            let v = Dense::vector(x.euclidean());
            Dense::scalar(T::constant(1.0)).minus(
                &v.product(&einf(), Product::Geometric)
                    .scale(T::constant(0.5)),
            )
        }
        Builtin::Dual => x.product(&pseudoscalar_inverse(), Product::Geometric),
        Builtin::Unit => {
            let n2 = x.product(&x.reverse(), Product::Geometric).0[0];
            x.scale(n2.sqrt().recip())
        }
        Builtin::Norm => Dense::scalar(x.product(&x.reverse(), Product::Geometric).0[0].sqrt()),
        Builtin::Grade(g) => x.map(|i, v| {
            if blade::grade(i as u8) == g {
                v
            } else {
                T::constant(0.0)
            }
        }),
        Builtin::Cross => {
            let mut i3 = Dense::zero();
            i3.0[7] = T::constant(-1.0);
            x.product(&args[1], Product::Outer)
                .product(&i3, Product::Geometric)
        }
        Builtin::Sqrt => Dense::scalar(x.0[0].sqrt()),
        Builtin::Sin => Dense::scalar(x.0[0].sin()),
        Builtin::Cos => Dense::scalar(x.0[0].cos()),
        Builtin::Wrap => Dense::scalar(x.0[0].wrap()),
        Builtin::Unwrap(_) => unreachable!("evaluated with its state in `eval`"),
        Builtin::Atan2 => Dense::scalar(x.0[0].atan2(args[1].0[0])),
    }
}

/// Evaluates the task map with any scalar type.
pub fn evaluate<T: Scalar>(
    ir: &Ir,
    subject: &[T],
    reference: &[T],
    params: &[f64],
    branch: f64,
) -> Vec<T> {
    let mut it = Interpreter::new(ir, subject, reference, params, branch);
    ir.output.iter().map(|c| it.eval(c.node).0[0]).collect()
}

/// The continued angle of each `unwrap` site, by site: what a step stores as its new state.
pub fn windings(
    ir: &Ir,
    subject: &[f64],
    reference: &[f64],
    params: &[f64],
    branch: f64,
) -> Vec<f64> {
    let mut it = Interpreter::new(ir, subject, reference, params, branch);
    let mut out = vec![0.0; ir.windings()];
    for (id, n) in ir.nodes.iter().enumerate() {
        if let Node::Call(Builtin::Unwrap(k), _) = n.node {
            out[k as usize] = it.eval(id).0[0];
        }
    }
    out
}

/// The coefficients of a primitive moved along the screw curve t ↦ M(t) = T(t v) R(t ω), a
/// rotation about the anchor followed by a translation, as jets in t.
pub fn displaced(kind: Kind, c: &[f64], twist: &[f64; 6]) -> Vec<Jet> {
    let mut out: Vec<Jet> = c.iter().map(|&v| Jet::constant(v)).collect();
    let (w, v) = (
        [twist[0], twist[1], twist[2]],
        [twist[3], twist[4], twist[5]],
    );
    // Translator T(t) = 1 − ½ t v e∞ and rotor R(t) = exp(−½ t ω I₃), both to second order.
    let translator = {
        let tv = Dense::vector(v.map(|x| Jet::new(0.0, x, 0.0)));
        Dense::scalar(Jet::constant(1.0)).minus(
            &tv.product(&einf(), Product::Geometric)
                .scale(Jet::constant(0.5)),
        )
    };
    let rotor = {
        let w2: f64 = w.iter().map(|x| x * x).sum();
        let mut r = Dense::scalar(Jet::new(1.0, 0.0, -0.25 * w2));
        r.0[6] = Jet::new(0.0, -0.5 * w[0], 0.0);
        r.0[5] = Jet::new(0.0, 0.5 * w[1], 0.0);
        r.0[3] = Jet::new(0.0, -0.5 * w[2], 0.0);
        r
    };
    for f in kind.fields() {
        let o = f.offset;
        match f.role {
            Role::Anchor => {
                let x = up([o, o + 1, o + 2].map(|i| Jet::constant(c[i])));
                let moved = translator
                    .product(&x, Product::Geometric)
                    .product(&translator.reverse(), Product::Geometric);
                let weight = -(moved.product(&einf(), Product::Inner).0[0]);
                let p = moved.euclidean();
                for i in 0..3 {
                    out[o + i] = p[i] * weight.recip();
                }
            }
            Role::Direction => {
                let d = Dense::vector([o, o + 1, o + 2].map(|i| Jet::constant(c[i])));
                let moved = rotor
                    .product(&d, Product::Geometric)
                    .product(&rotor.reverse(), Product::Geometric);
                let e = moved.euclidean();
                out[o..o + 3].copy_from_slice(&e);
            }
            Role::Scalar => {}
            Role::Rotor => {
                let mut q = Dense::zero();
                q.0[0] = Jet::constant(c[o]);
                q.0[6] = Jet::constant(-c[o + 1]);
                q.0[5] = Jet::constant(c[o + 2]);
                q.0[3] = Jet::constant(-c[o + 3]);
                let moved = rotor.product(&q, Product::Geometric);
                out[o] = moved.0[0];
                out[o + 1] = -moved.0[6];
                out[o + 2] = moved.0[5];
                out[o + 3] = -moved.0[3];
            }
        }
    }
    out
}

/// Value, both local Jacobians and the curvature by the reference path: one jet pass per
/// Jacobian column and one along both twists at once.
pub fn reference(
    ir: &Ir,
    subject: &[f64],
    reference: &[f64],
    params: &[f64],
    branch: f64,
    twist_subject: &[f64; 6],
    twist_reference: &[f64; 6],
) -> Outputs {
    let still = |c: &[f64]| c.iter().map(|&v| Jet::constant(v)).collect::<Vec<_>>();
    let (ks, kr) = (ir.subject.1, ir.reference.1);
    let m = ir.dim();
    let mut jac_subject = vec![[0.0; 6]; m];
    let mut jac_reference = vec![[0.0; 6]; m];
    let mut value = vec![0.0; m];
    for k in 0..6 {
        let mut e = [0.0; 6];
        e[k] = 1.0;
        let xs = evaluate(
            ir,
            &displaced(ks, subject, &e),
            &still(reference),
            params,
            branch,
        );
        let xr = evaluate(
            ir,
            &still(subject),
            &displaced(kr, reference, &e),
            params,
            branch,
        );
        for i in 0..m {
            jac_subject[i][k] = xs[i].d;
            jac_reference[i][k] = xr[i].d;
            value[i] = xs[i].v;
        }
    }
    let both = evaluate(
        ir,
        &displaced(ks, subject, twist_subject),
        &displaced(kr, reference, twist_reference),
        params,
        branch,
    );
    Outputs {
        value,
        jac_subject,
        jac_reference,
        curvature: both.iter().map(|j| j.dd).collect(),
        windings: windings(ir, subject, reference, params, branch),
    }
}
