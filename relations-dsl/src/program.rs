//! Straight-line programs: polynomials lowered to hash-consed binary operations, which is
//! where common subexpressions are shared. The same program is interpreted by the
//! compile-time checks and emitted as Rust, so what is proven is what runs.

use std::collections::HashMap;

use crate::poly::{Base, Cas, Func, Poly, SymId};
use crate::spec::OpCounts;

/// Where an input value comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Input {
    /// Subject coefficient.
    Subject(usize),
    /// Reference coefficient.
    Reference(usize),
    /// Parameter.
    Param(usize),
    /// Branch sign.
    Branch,
    /// Subject twist component.
    TwistSubject(usize),
    /// Reference twist component.
    TwistReference(usize),
}

/// Index of an operation in a [`Program`].
pub type Reg = u32;

/// One operation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Op {
    /// An input.
    Input(Input),
    /// A constant (bit pattern of the f64).
    Const(u64),
    /// `a + b`.
    Add(Reg, Reg),
    /// `a − b`.
    Sub(Reg, Reg),
    /// `a · b`.
    Mul(Reg, Reg),
    /// `−a`.
    Neg(Reg),
    /// `1 / a`.
    Recip(Reg),
    /// `√a`.
    Sqrt(Reg),
    /// `atan2(a, b)`.
    Atan2(Reg, Reg),
    /// `sin a`.
    Sin(Reg),
    /// `cos a`.
    Cos(Reg),
    /// `a` shifted by whole turns into (−π, π].
    Wrap(Reg),
}

/// A hash-consed list of operations in dependency order.
#[derive(Clone, Debug, Default)]
pub struct Program {
    /// Operations; each refers only to earlier ones.
    pub ops: Vec<Op>,
    index: HashMap<Op, Reg>,
}

/// Values of the inputs a program reads.
#[derive(Clone, Debug, Default)]
pub struct Inputs<'a> {
    /// Subject coefficients.
    pub subject: &'a [f64],
    /// Reference coefficients.
    pub reference: &'a [f64],
    /// Parameters.
    pub params: &'a [f64],
    /// Branch sign.
    pub branch: f64,
    /// Subject twist.
    pub twist_subject: [f64; 6],
    /// Reference twist.
    pub twist_reference: [f64; 6],
}

impl Program {
    fn op(&mut self, op: Op) -> Reg {
        let op = match op {
            Op::Add(a, b) if a > b => Op::Add(b, a),
            Op::Mul(a, b) if a > b => Op::Mul(b, a),
            other => other,
        };
        if let Some(&r) = self.index.get(&op) {
            return r;
        }
        self.ops.push(op);
        let r = (self.ops.len() - 1) as Reg;
        self.index.insert(op, r);
        r
    }

    /// A constant.
    pub fn constant(&mut self, c: f64) -> Reg {
        self.op(Op::Const(c.to_bits()))
    }

    /// The constant value of a register, if it is one.
    pub fn as_constant(&self, r: Reg) -> Option<f64> {
        match self.ops[r as usize] {
            Op::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    /// Evaluates every operation.
    pub fn run(&self, inputs: &Inputs) -> Vec<f64> {
        let mut v = vec![0.0; self.ops.len()];
        for (i, op) in self.ops.iter().enumerate() {
            let g = |r: &Reg| v[*r as usize];
            v[i] = match op {
                Op::Input(Input::Subject(k)) => inputs.subject[*k],
                Op::Input(Input::Reference(k)) => inputs.reference[*k],
                Op::Input(Input::Param(k)) => inputs.params[*k],
                Op::Input(Input::Branch) => inputs.branch,
                Op::Input(Input::TwistSubject(k)) => inputs.twist_subject[*k],
                Op::Input(Input::TwistReference(k)) => inputs.twist_reference[*k],
                Op::Const(bits) => f64::from_bits(*bits),
                Op::Add(a, b) => g(a) + g(b),
                Op::Sub(a, b) => g(a) - g(b),
                Op::Mul(a, b) => g(a) * g(b),
                Op::Neg(a) => -g(a),
                Op::Recip(a) => 1.0 / g(a),
                Op::Sqrt(a) => g(a).sqrt(),
                Op::Atan2(a, b) => crate::fastmath::atan2(g(a), g(b)),
                Op::Sin(a) => g(a).sin(),
                Op::Cos(a) => g(a).cos(),
                Op::Wrap(a) => crate::poly::wrap_angle(g(a)),
            };
        }
        v
    }

    /// Registers reachable from `roots`, in dependency order.
    pub fn reachable(&self, roots: &[Reg]) -> Vec<Reg> {
        let mut live = vec![false; self.ops.len()];
        let mut stack: Vec<Reg> = roots.to_vec();
        while let Some(r) = stack.pop() {
            if std::mem::replace(&mut live[r as usize], true) {
                continue;
            }
            match self.ops[r as usize] {
                Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Atan2(a, b) => {
                    stack.extend([a, b])
                }
                Op::Neg(a) | Op::Recip(a) | Op::Sqrt(a) | Op::Sin(a) | Op::Cos(a) | Op::Wrap(a) => {
                    stack.push(a)
                }
                Op::Input(_) | Op::Const(_) => {}
            }
        }
        (0..self.ops.len() as Reg)
            .filter(|&r| live[r as usize])
            .collect()
    }

    /// Operation counts of the code that computes `roots`.
    pub fn counts(&self, roots: &[Reg]) -> OpCounts {
        let mut c = OpCounts::default();
        for r in self.reachable(roots) {
            match self.ops[r as usize] {
                Op::Add(..) | Op::Sub(..) => c.add += 1,
                Op::Mul(..) | Op::Neg(..) | Op::Wrap(..) => c.mul += 1,
                Op::Recip(..) | Op::Sqrt(..) => c.div_sqrt += 1,
                Op::Atan2(..) | Op::Sin(..) | Op::Cos(..) => c.trig += 1,
                Op::Input(_) | Op::Const(_) => {}
            }
        }
        c
    }
}

/// Lowers polynomials of one [`Cas`] into a shared [`Program`].
pub struct Lowering<'a> {
    cas: &'a Cas,
    /// The program being built.
    pub program: Program,
    inputs: HashMap<SymId, Input>,
    /// Each base's register and the sign it must be taken with: a negated sum is kept as the
    /// sum and a sign, which the products and sums that use it absorb, instead of a negation.
    bases: HashMap<Base, (Reg, f64)>,
    powers: HashMap<(Base, i32), (Reg, f64)>,
}

impl<'a> Lowering<'a> {
    /// A lowering with the given symbol → input binding.
    pub fn new(cas: &'a Cas, inputs: HashMap<SymId, Input>) -> Self {
        Self {
            cas,
            program: Program::default(),
            inputs,
            bases: HashMap::new(),
            powers: HashMap::new(),
        }
    }

    fn base(&mut self, base: Base) -> (Reg, f64) {
        if let Some(&r) = self.bases.get(&base) {
            return r;
        }
        let r = match base {
            Base::Sym(s) => {
                let input = *self
                    .inputs
                    .get(&s)
                    .expect("every symbol is bound to an input");
                (self.program.op(Op::Input(input)), 1.0)
            }
            Base::Poly(id) | Base::Held(id) => self.signed(&self.cas.poly(id).clone()),
            Base::Func(id) => match self.cas.func(id) {
                Func::Atan2(y, x) => {
                    let y = self.poly(&self.cas.poly(y).clone());
                    let x = self.poly(&self.cas.poly(x).clone());
                    (self.program.op(Op::Atan2(y, x)), 1.0)
                }
                Func::Sin(u) => {
                    let u = self.poly(&self.cas.poly(u).clone());
                    (self.program.op(Op::Sin(u)), 1.0)
                }
                Func::Cos(u) => {
                    let u = self.poly(&self.cas.poly(u).clone());
                    (self.program.op(Op::Cos(u)), 1.0)
                }
                Func::Wrap(u) => {
                    let u = self.poly(&self.cas.poly(u).clone());
                    (self.program.op(Op::Wrap(u)), 1.0)
                }
            },
        };
        self.bases.insert(base, r);
        r
    }

    /// `base^(half/2)` and its sign. Roots need the true value, so a negated base is
    /// negated for them; integer powers carry the sign.
    fn power(&mut self, base: Base, half: i32) -> (Reg, f64) {
        if let Some(&r) = self.powers.get(&(base, half)) {
            return r;
        }
        let r = match half {
            2 => self.base(base),
            1 => {
                let b = self.true_value(base);
                (self.program.op(Op::Sqrt(b)), 1.0)
            }
            -2 => {
                let (b, sign) = self.base(base);
                (self.program.op(Op::Recip(b)), sign)
            }
            -1 => {
                let (s, _) = self.power(base, 1);
                (self.program.op(Op::Recip(s)), 1.0)
            }
            h if h > 2 => {
                let (lower, sl) = self.power(base, h - 2);
                let (b, sb) = self.base(base);
                (self.program.op(Op::Mul(lower, b)), sl * sb)
            }
            h => {
                let (lower, sl) = self.power(base, h + 2);
                let (inv, si) = self.power(base, -2);
                (self.program.op(Op::Mul(lower, inv)), sl * si)
            }
        };
        self.powers.insert((base, half), r);
        r
    }

    fn true_value(&mut self, base: Base) -> Reg {
        match self.base(base) {
            (r, sign) if sign < 0.0 => self.program.op(Op::Neg(r)),
            (r, _) => r,
        }
    }

    /// Lowers one polynomial; returns its register.
    ///
    /// Terms are factored greedily (multivariate Horner): the factor shared by most terms is
    /// pulled out and both parts are lowered recursively, which roughly halves the
    /// multiplications of expanded derivatives.
    pub fn poly(&mut self, p: &Poly) -> Reg {
        match self.signed(p) {
            (r, sign) if sign < 0.0 => self.program.op(Op::Neg(r)),
            (r, _) => r,
        }
    }

    /// A polynomial's register and the sign it must be taken with.
    fn signed(&mut self, p: &Poly) -> (Reg, f64) {
        let terms: Vec<Term> = p
            .terms
            .iter()
            .map(|(m, &c)| {
                let mut factors = Vec::new();
                for &(b, e) in &m.0 {
                    if e > 0 && e % 2 == 0 && !matches!(b, Base::Poly(_)) {
                        factors.extend(std::iter::repeat_n((b, 2), (e / 2) as usize));
                    } else {
                        factors.push((b, e));
                    }
                }
                factors.sort_unstable();
                Term { factors, coeff: c }
            })
            .collect();
        self.sum(terms)
            .unwrap_or_else(|| (self.program.constant(0.0), 1.0))
    }

    /// Lowers a sum of terms; returns the register and the sign it must be taken with.
    fn sum(&mut self, mut terms: Vec<Term>) -> Option<(Reg, f64)> {
        terms.retain(|t| t.coeff != 0.0);
        if terms.is_empty() {
            return None;
        }
        // A common coefficient magnitude is multiplied once.
        let scale = terms[0].coeff.abs();
        if scale != 1.0 && terms.iter().all(|t| t.coeff.abs() == scale) {
            for t in &mut terms {
                t.coeff = t.coeff.signum();
            }
            let (r, sign) = self.sum(terms)?;
            let k = self.program.constant(scale);
            return Some((self.program.op(Op::Mul(k, r)), sign));
        }
        if terms.len() == 1 {
            let t = terms.pop().expect("one term");
            return Some(self.term(&t));
        }
        let mut counts: HashMap<Factor, usize> = HashMap::new();
        for t in &terms {
            let mut seen: Vec<Factor> = t.factors.clone();
            seen.dedup();
            for f in seen {
                *counts.entry(f).or_insert(0) += 1;
            }
        }
        let best = counts
            .into_iter()
            .filter(|&(_, n)| n >= 2)
            .max_by_key(|&(f, n)| (n, std::cmp::Reverse(f)));
        let Some((factor, _)) = best else {
            let mut acc: Option<(Reg, f64)> = None;
            for t in &terms {
                let (r, sign) = self.term(t);
                acc = Some(self.combine(acc, r, sign));
            }
            return acc;
        };
        let (mut with, rest): (Vec<Term>, Vec<Term>) =
            terms.into_iter().partition(|t| t.factors.contains(&factor));
        for t in &mut with {
            let i = t
                .factors
                .iter()
                .position(|f| *f == factor)
                .expect("partitioned on it");
            t.factors.remove(i);
        }
        let (inner, sign) = self.sum(with)?;
        let (f, fs) = self.power(factor.0, factor.1);
        let product = self.program.op(Op::Mul(f, inner));
        let head = Some((product, sign * fs));
        match self.sum(rest) {
            None => head,
            Some((r, s)) => Some(self.combine(head, r, s)),
        }
    }

    fn combine(&mut self, acc: Option<(Reg, f64)>, r: Reg, sign: f64) -> (Reg, f64) {
        match acc {
            None => (r, sign),
            Some((a, sa)) if sa == sign => (self.program.op(Op::Add(a, r)), sa),
            Some((a, sa)) => (self.program.op(Op::Sub(a, r)), sa),
        }
    }

    fn term(&mut self, t: &Term) -> (Reg, f64) {
        if t.factors.is_empty() {
            return (self.program.constant(t.coeff.abs()), t.coeff.signum());
        }
        let mut sign = t.coeff.signum();
        let mut regs: Vec<Reg> = t
            .factors
            .iter()
            .map(|&(b, e)| {
                let (r, s) = self.power(b, e);
                sign *= s;
                r
            })
            .collect();
        regs.sort_unstable();
        let mut acc = regs[0];
        for &r in &regs[1..] {
            acc = self.program.op(Op::Mul(acc, r));
        }
        if t.coeff.abs() != 1.0 {
            let k = self.program.constant(t.coeff.abs());
            acc = self.program.op(Op::Mul(k, acc));
        }
        (acc, sign)
    }
}

type Factor = (Base, i32);

struct Term {
    factors: Vec<Factor>,
    coeff: f64,
}
