//! Symbolic CGA: the checked IR evaluated on multivectors whose coefficients are
//! [`Poly`]nomials in the primitives' coefficient symbols (null basis).

use std::collections::HashMap;

use crate::blade::{self, BLADES, E0_BIT, EINF_BIT, Product};
use crate::ir::{Accessor, Builtin, Ir, Node, NodeId};
use crate::kind::{Kind, Role};
use crate::poly::{Cas, Poly, SymId};
use crate::spec::Side;

/// A multivector with symbolic null-basis coefficients.
#[derive(Clone, Debug, Default)]
pub struct Mv(pub Vec<Poly>);

impl Mv {
    /// Zero.
    pub fn zero() -> Self {
        Mv(vec![Poly::zero(); BLADES])
    }

    /// A scalar.
    pub fn scalar(p: Poly) -> Self {
        let mut m = Mv::zero();
        m.0[0] = p;
        m
    }

    /// A single blade with a coefficient.
    pub fn blade(bits: u8, p: Poly) -> Self {
        let mut m = Mv::zero();
        m.0[bits as usize] = p;
        m
    }

    /// A Euclidean vector from three coefficients.
    pub fn vector(v: [Poly; 3]) -> Self {
        let mut m = Mv::zero();
        for (bit, c) in [1usize, 2, 4].into_iter().zip(v) {
            m.0[bit] = c;
        }
        m
    }

    fn zip(&self, other: &Mv, f: impl Fn(&Poly, &Poly) -> Poly) -> Mv {
        Mv(self.0.iter().zip(&other.0).map(|(a, b)| f(a, b)).collect())
    }

    /// `self + other`.
    pub fn plus(&self, other: &Mv) -> Mv {
        self.zip(other, Poly::plus)
    }

    /// `self − other`.
    pub fn minus(&self, other: &Mv) -> Mv {
        self.zip(other, Poly::minus)
    }

    /// `c · self`.
    pub fn scaled(&self, c: f64) -> Mv {
        Mv(self.0.iter().map(|p| p.scaled(c)).collect())
    }

    /// The Euclidean e1, e2, e3 coefficients.
    pub fn euclidean(&self) -> [Poly; 3] {
        [self.0[1].clone(), self.0[2].clone(), self.0[4].clone()]
    }
}

/// The symbol table of one form.
#[derive(Clone, Debug)]
pub struct Symbols {
    /// Subject coefficients, in layout order.
    pub subject: Vec<SymId>,
    /// Reference coefficients.
    pub reference: Vec<SymId>,
    /// Parameters.
    pub params: Vec<SymId>,
    /// The last angle of each `unwrap` site (state after the parameters).
    pub windings: Vec<SymId>,
    /// The branch sign.
    pub branch: Option<SymId>,
    /// Subject twist (ωx, ωy, ωz, vx, vy, vz) used by the curvature.
    pub twist_subject: [SymId; 6],
    /// Reference twist.
    pub twist_reference: [SymId; 6],
}

impl Symbols {
    /// Declares every symbol a form uses.
    pub fn declare(cas: &mut Cas, ir: &Ir) -> Symbols {
        let coeffs = |prefix: &str, kind: Kind, cas: &mut Cas| -> Vec<SymId> {
            (0..kind.len())
                .map(|i| cas.symbol(format!("{prefix}{i}"), false))
                .collect()
        };
        let subject = coeffs("s", ir.subject.1, cas);
        let reference = coeffs("r", ir.reference.1, cas);
        let params = ir
            .params
            .iter()
            .map(|p| cas.symbol(p.name.clone(), false))
            .collect();
        let windings = (0..ir.windings())
            .map(|k| cas.symbol(format!("phi{k}"), false))
            .collect();
        let branch = ir.branch.as_ref().map(|b| cas.symbol(b.clone(), true));
        let twist = |prefix: &str, cas: &mut Cas| -> [SymId; 6] {
            std::array::from_fn(|k| cas.symbol(format!("{prefix}{k}"), false))
        };
        let twist_subject = twist("vs", cas);
        let twist_reference = twist("vr", cas);
        Symbols {
            subject,
            reference,
            params,
            windings,
            branch,
            twist_subject,
            twist_reference,
        }
    }

    /// Coefficient symbols of one side.
    pub fn side(&self, side: Side) -> &[SymId] {
        match side {
            Side::Subject => &self.subject,
            Side::Reference => &self.reference,
        }
    }
}

/// Evaluates IR nodes symbolically.
pub struct Evaluator<'a> {
    /// The store.
    pub cas: &'a mut Cas,
    ir: &'a Ir,
    symbols: &'a Symbols,
    memo: HashMap<NodeId, Mv>,
}

fn product(cas: &mut Cas, kind: Product, a: &Mv, b: &Mv) -> Mv {
    let table = blade::table(kind);
    let mut out = Mv::zero();
    for (i, pa) in a.0.iter().enumerate() {
        if pa.is_zero() {
            continue;
        }
        for (j, pb) in b.0.iter().enumerate() {
            if pb.is_zero() || table[i][j].is_empty() {
                continue;
            }
            let ab = cas.mul(pa, pb);
            for &(k, c) in &table[i][j] {
                out.0[k as usize].add_scaled(&ab, c);
            }
        }
    }
    out
}

fn reverse(a: &Mv) -> Mv {
    Mv(a.0
        .iter()
        .enumerate()
        .map(|(b, p)| p.scaled(blade::reverse_sign(b as u8)))
        .collect())
}

fn dot3(cas: &mut Cas, a: &[Poly; 3], b: &[Poly; 3]) -> Poly {
    let mut out = Poly::zero();
    for i in 0..3 {
        let t = cas.mul(&a[i], &b[i]);
        out.add_scaled(&t, 1.0);
    }
    out
}

/// The pseudoscalar inverse `I⁻¹` in null-basis coefficients.
fn pseudoscalar_inverse() -> Mv {
    let mut dense = [0.0; BLADES];
    let (square, _) = blade::orthonormal_product(31, 31);
    dense[31] = 1.0 / square;
    let null = blade::dense_to_null(&dense);
    Mv(null.iter().map(|&c| Poly::constant(c)).collect())
}

/// `up(p) = p + ½|p|² e∞ + e₀`.
pub fn up(cas: &mut Cas, p: &[Poly; 3]) -> Mv {
    let mut m = Mv::vector(p.clone());
    m.0[EINF_BIT as usize] = dot3(cas, p, p).scaled(0.5);
    m.0[E0_BIT as usize] = Poly::constant(1.0);
    m
}

impl<'a> Evaluator<'a> {
    /// An evaluator over one form's symbols.
    pub fn new(cas: &'a mut Cas, ir: &'a Ir, symbols: &'a Symbols) -> Self {
        Self {
            cas,
            ir,
            symbols,
            memo: HashMap::new(),
        }
    }

    fn field(&self, side: Side, name: &str) -> Vec<Poly> {
        let kind = match side {
            Side::Subject => self.ir.subject.1,
            Side::Reference => self.ir.reference.1,
        };
        let f = kind
            .field(name)
            .or_else(|| kind.anchor().filter(|_| name == "anchor"));
        let f = f.expect("the checker only admits features the kind has");
        self.symbols.side(side)[f.offset..f.offset + f.len]
            .iter()
            .map(|&s| Poly::symbol(s))
            .collect()
    }

    fn vec3(&self, side: Side, name: &str) -> [Poly; 3] {
        let v = self.field(side, name);
        [v[0].clone(), v[1].clone(), v[2].clone()]
    }

    fn anchor(&self, side: Side) -> [Poly; 3] {
        let kind = match side {
            Side::Subject => self.ir.subject.1,
            Side::Reference => self.ir.reference.1,
        };
        let f = kind
            .anchor()
            .expect("the checker only admits anchors of located kinds");
        self.vec3(side, f.name)
    }

    fn axis_name(&self, side: Side) -> &'static str {
        let kind = match side {
            Side::Subject => self.ir.subject.1,
            Side::Reference => self.ir.reference.1,
        };
        kind.axis_direction().map_or("d", |f| f.name)
    }

    fn plane(&mut self, side: Side) -> Mv {
        let p = self.anchor(side);
        let n = self.vec3(side, "n");
        let offset = dot3(self.cas, &n, &p);
        let mut m = Mv::vector(n);
        m.0[EINF_BIT as usize] = offset;
        m
    }

    fn sphere(&mut self, side: Side) -> Mv {
        let c = self.anchor(side);
        let r = self.field(side, "r")[0].clone();
        let mut m = up(self.cas, &c);
        let rr = self.cas.mul(&r, &r);
        m.0[EINF_BIT as usize].add_scaled(&rr, -0.5);
        m
    }

    fn access(&mut self, acc: Accessor, side: Side) -> Mv {
        match acc {
            Accessor::Point => {
                let p = self.anchor(side);
                up(self.cas, &p)
            }
            Accessor::Line => {
                let p = self.anchor(side);
                let d = self.vec3(side, "d");
                let q = [p[0].plus(&d[0]), p[1].plus(&d[1]), p[2].plus(&d[2])];
                let (x1, x2) = (up(self.cas, &p), up(self.cas, &q));
                let einf = Mv::blade(EINF_BIT, Poly::constant(1.0));
                let l = product(self.cas, Product::Outer, &x1, &x2);
                let l = product(self.cas, Product::Outer, &l, &einf);
                product(self.cas, Product::Geometric, &l, &pseudoscalar_inverse())
            }
            Accessor::Plane => self.plane(side),
            Accessor::Sphere => self.sphere(side),
            Accessor::Circle => {
                let s = self.sphere(side);
                let p = self.plane(side);
                product(self.cas, Product::Outer, &s, &p)
            }
            Accessor::Anchor => Mv::vector(self.anchor(side)),
            Accessor::Direction => Mv::vector(self.vec3(side, self.axis_name(side))),
            Accessor::Normal => Mv::vector(self.vec3(side, "n")),
            Accessor::Radius => Mv::scalar(self.field(side, "r")[0].clone()),
            Accessor::Start => Mv::vector(self.vec3(side, "u")),
            Accessor::Rotor => {
                let q = self.field(side, "q");
                let mut m = Mv::zero();
                m.0[0] = q[0].clone();
                m.0[6] = q[1].scaled(-1.0); // e23
                m.0[5] = q[2].clone(); // −y e31 = +y e13
                m.0[3] = q[3].scaled(-1.0); // e12
                m
            }
        }
    }

    /// The symbolic value of a node.
    pub fn eval(&mut self, id: NodeId) -> Mv {
        if let Some(m) = self.memo.get(&id) {
            return m.clone();
        }
        let node = self.ir.nodes[id].node.clone();
        let value = match node {
            Node::Const(c) => Mv::scalar(Poly::constant(c)),
            Node::Blade(bits, sign) => Mv::blade(bits, Poly::constant(sign)),
            Node::Access(acc, side) => self.access(acc, side),
            Node::Param(i) => Mv::scalar(Poly::symbol(self.symbols.params[i])),
            Node::Branch => Mv::scalar(Poly::symbol(self.symbols.branch.expect("checked"))),
            Node::Neg(a) => self.eval(a).scaled(-1.0),
            Node::Reverse(a) => reverse(&self.eval(a)),
            Node::Add(a, b) => self.eval(a).plus(&self.eval(b)),
            Node::Sub(a, b) => self.eval(a).minus(&self.eval(b)),
            Node::Product(kind, a, b) => {
                let (a, b) = (self.eval(a), self.eval(b));
                product(self.cas, kind, &a, &b)
            }
            Node::Div(a, b) => {
                let (a, b) = (self.eval(a), self.eval(b));
                let inv = Mv::scalar(self.cas.recip(&b.0[0]));
                product(self.cas, Product::Geometric, &a, &inv)
            }
            Node::Coeff(a, bits, sign) => Mv::scalar(self.eval(a).0[bits as usize].scaled(sign)),
            Node::Hold(a) => {
                let inner = self.eval(a);
                Mv::scalar(self.cas.hold(&inner.0[0]))
            }
            Node::Call(builtin, args) => {
                let args: Vec<Mv> = args.iter().map(|&a| self.eval(a)).collect();
                self.call(builtin, &args)
            }
        };
        self.memo.insert(id, value.clone());
        value
    }

    fn norm_squared(&mut self, x: &Mv) -> Poly {
        let n2 = product(self.cas, Product::Geometric, x, &reverse(x)).0[0].clone();
        // The runtime stores directions, normals and circle starts as unit vectors (the
        // primitives normalise them), so a norm that is exactly one of those vectors' is 1:
        // `unit(direction(S))`, `unit(plane(R))`, `unit(line(S))` cost nothing. The value and
        // every derivative along rigid motions are unchanged, since rotations keep lengths.
        if self.unit_lengths().contains(&n2) {
            return Poly::constant(1.0);
        }
        n2
    }

    /// |v|² of every stored unit vector of both operands, as polynomials.
    fn unit_lengths(&mut self) -> Vec<Poly> {
        let mut out = Vec::new();
        for side in [Side::Subject, Side::Reference] {
            let kind = match side {
                Side::Subject => self.ir.subject.1,
                Side::Reference => self.ir.reference.1,
            };
            for f in kind.fields().iter().filter(|f| f.role == Role::Direction) {
                let v = self.vec3(side, f.name);
                let mut sum = Poly::zero();
                for c in &v {
                    let sq = self.cas.mul(c, c);
                    sum = sum.plus(&sq);
                }
                out.push(sum);
            }
        }
        out
    }

    fn call(&mut self, builtin: Builtin, args: &[Mv]) -> Mv {
        let scalar = |m: &Mv| m.0[0].clone();
        match builtin {
            Builtin::Up => up(self.cas, &args[0].euclidean()),
            Builtin::Translator => {
                let v = args[0].euclidean();
                let mut t = Mv::scalar(Poly::constant(1.0));
                for (bit, c) in [1usize, 2, 4].into_iter().zip(v) {
                    t.0[bit | EINF_BIT as usize] = c.scaled(-0.5);
                }
                t
            }
            Builtin::Dual => product(
                self.cas,
                Product::Geometric,
                &args[0],
                &pseudoscalar_inverse(),
            ),
            Builtin::Unit => {
                let n2 = self.norm_squared(&args[0]);
                let inv = Mv::scalar(self.cas.pow_half(&n2, -1));
                product(self.cas, Product::Geometric, &args[0], &inv)
            }
            Builtin::Norm => {
                let n2 = self.norm_squared(&args[0]);
                Mv::scalar(self.cas.sqrt(&n2))
            }
            Builtin::Grade(g) => Mv(args[0]
                .0
                .iter()
                .enumerate()
                .map(|(b, p)| {
                    if blade::grade(b as u8) == g {
                        p.clone()
                    } else {
                        Poly::zero()
                    }
                })
                .collect()),
            Builtin::Cross => {
                let w = product(self.cas, Product::Outer, &args[0], &args[1]);
                let i3 = Mv::blade(7, Poly::constant(-1.0));
                product(self.cas, Product::Geometric, &w, &i3)
            }
            Builtin::Sqrt => Mv::scalar(self.cas.sqrt(&scalar(&args[0]))),
            Builtin::Sin => Mv::scalar(self.cas.sin(&scalar(&args[0]))),
            Builtin::Cos => Mv::scalar(self.cas.cos(&scalar(&args[0]))),
            Builtin::Wrap => Mv::scalar(self.cas.wrap(&scalar(&args[0]))),
            Builtin::Unwrap(k) => {
                let last = Poly::symbol(self.symbols.windings[k as usize]);
                let turned = self.cas.wrap(&scalar(&args[0]).minus(&last));
                Mv::scalar(turned.plus(&last))
            }
            Builtin::Atan2 => Mv::scalar(self.cas.atan2(&scalar(&args[0]), &scalar(&args[1]))),
        }
    }
}

/// The tangent of every coefficient symbol of one side under a twist (ω, v) at its anchor.
pub fn coefficient_tangents(
    cas: &mut Cas,
    kind: Kind,
    syms: &[SymId],
    twist: &[Poly; 6],
) -> HashMap<SymId, Poly> {
    let mut out = HashMap::new();
    let w = [&twist[0], &twist[1], &twist[2]];
    for f in kind.fields() {
        let s = &syms[f.offset..f.offset + f.len];
        match f.role {
            Role::Anchor => {
                for i in 0..3 {
                    out.insert(s[i], twist[3 + i].clone());
                }
            }
            Role::Direction => {
                let d: Vec<Poly> = s.iter().map(|&x| Poly::symbol(x)).collect();
                for (i, &sym) in s.iter().enumerate().take(3) {
                    let (j, k) = ((i + 1) % 3, (i + 2) % 3);
                    let a = cas.mul(w[j], &d[k]);
                    let b = cas.mul(w[k], &d[j]);
                    out.insert(sym, a.minus(&b));
                }
            }
            Role::Scalar => {}
            Role::Rotor => {
                let q: Vec<Poly> = s.iter().map(|&x| Poly::symbol(x)).collect();
                let mut dw = Poly::zero();
                for i in 0..3 {
                    let t = cas.mul(w[i], &q[1 + i]);
                    dw.add_scaled(&t, -0.5);
                }
                out.insert(s[0], dw);
                for i in 0..3 {
                    let (j, k) = ((i + 1) % 3, (i + 2) % 3);
                    let mut t = cas.mul(&q[0], w[i]);
                    let a = cas.mul(w[j], &q[1 + k]);
                    let b = cas.mul(w[k], &q[1 + j]);
                    t.add_scaled(&a, 1.0);
                    t.add_scaled(&b, -1.0);
                    out.insert(s[1 + i], t.scaled(0.5));
                }
            }
        }
    }
    out
}
