//! A compiled form: the checked IR, its straight-line program and the registers of x, both
//! Jacobians and the curvature.

use std::collections::{BTreeMap, HashMap};
use std::fmt::Write;

use crate::derivative::Derivatives;
use crate::ir::Ir;
use crate::poly::{Base, Cas, Func, Poly};
use crate::program::{Input, Inputs, Lowering, Program, Reg};
use crate::symbolic::Symbols;

/// Registers holding each result.
#[derive(Clone, Debug)]
pub struct Roots {
    /// x.
    pub value: Vec<Reg>,
    /// ∂x/∂δ_s, row-major.
    pub jac_subject: Vec<[Reg; 6]>,
    /// ∂x/∂δ_r, row-major.
    pub jac_reference: Vec<[Reg; 6]>,
    /// h.
    pub curvature: Vec<Reg>,
    /// The continued angle of each `unwrap` site.
    pub windings: Vec<Reg>,
}

impl Roots {
    /// All registers of one group.
    pub fn flat(rows: &[[Reg; 6]]) -> Vec<Reg> {
        rows.iter().flatten().copied().collect()
    }

    /// Every result register.
    pub fn all(&self) -> Vec<Reg> {
        let mut v = self.value.clone();
        v.extend(Self::flat(&self.jac_subject));
        v.extend(Self::flat(&self.jac_reference));
        v.extend(&self.curvature);
        v
    }
}

/// Numeric results of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Outputs {
    /// x.
    pub value: Vec<f64>,
    /// ∂x/∂δ_s rows.
    pub jac_subject: Vec<[f64; 6]>,
    /// ∂x/∂δ_r rows.
    pub jac_reference: Vec<[f64; 6]>,
    /// h.
    pub curvature: Vec<f64>,
    /// The continued angle of each `unwrap` site.
    pub windings: Vec<f64>,
}

/// A form after every stage of the pipeline.
#[derive(Clone, Debug)]
pub struct Compiled {
    /// The checked form.
    pub ir: Ir,
    /// Shared straight-line program.
    pub program: Program,
    /// Where each result lives.
    pub roots: Roots,
    /// Readable listing of x and both symbolic Jacobians.
    pub listing: String,
}

impl Compiled {
    /// Lowers the derivatives of a form into one program.
    pub fn lower(ir: Ir, cas: &Cas, symbols: &Symbols, d: &Derivatives) -> Compiled {
        let mut inputs = HashMap::new();
        for (k, &s) in symbols.subject.iter().enumerate() {
            inputs.insert(s, Input::Subject(k));
        }
        for (k, &s) in symbols.reference.iter().enumerate() {
            inputs.insert(s, Input::Reference(k));
        }
        for (k, &s) in symbols.params.iter().enumerate() {
            inputs.insert(s, Input::Param(k));
        }
        // The sites' states follow the parameters in the same array.
        for (k, &s) in symbols.windings.iter().enumerate() {
            inputs.insert(s, Input::Param(symbols.params.len() + k));
        }
        if let Some(b) = symbols.branch {
            inputs.insert(b, Input::Branch);
        }
        for k in 0..6 {
            inputs.insert(symbols.twist_subject[k], Input::TwistSubject(k));
            inputs.insert(symbols.twist_reference[k], Input::TwistReference(k));
        }
        let mut low = Lowering::new(cas, inputs);
        let value = d.value.iter().map(|p| low.poly(p)).collect();
        let rows = |rows: &[[Poly; 6]], low: &mut Lowering| -> Vec<[Reg; 6]> {
            rows.iter()
                .map(|row| std::array::from_fn(|k| low.poly(&row[k])))
                .collect()
        };
        let jac_subject = rows(&d.jac_subject, &mut low);
        let jac_reference = rows(&d.jac_reference, &mut low);
        let curvature = d.curvature.iter().map(|p| low.poly(p)).collect();
        let windings = d.windings.iter().map(|p| low.poly(p)).collect();
        let listing = listing(&ir, cas, d);
        Compiled {
            ir,
            program: low.program,
            roots: Roots {
                value,
                jac_subject,
                jac_reference,
                curvature,
                windings,
            },
            listing,
        }
    }

    /// Runs the program.
    pub fn run(&self, inputs: &Inputs) -> Outputs {
        let v = self.program.run(inputs);
        let rows = |rows: &[[Reg; 6]]| rows.iter().map(|r| r.map(|k| v[k as usize])).collect();
        Outputs {
            value: self.roots.value.iter().map(|&k| v[k as usize]).collect(),
            jac_subject: rows(&self.roots.jac_subject),
            jac_reference: rows(&self.roots.jac_reference),
            curvature: self
                .roots
                .curvature
                .iter()
                .map(|&k| v[k as usize])
                .collect(),
            windings: self.roots.windings.iter().map(|&k| v[k as usize]).collect(),
        }
    }
}

fn listing(ir: &Ir, cas: &Cas, d: &Derivatives) -> String {
    let mut atoms = BTreeMap::new();
    let mut out = String::new();
    let cols = ["wx", "wy", "wz", "vx", "vy", "vz"];
    for (i, c) in ir.output.iter().enumerate() {
        let _ = writeln!(
            out,
            "x[{i}] ({}) = {}",
            c.label,
            show(cas, &d.value[i], &mut atoms)
        );
        for (side, rows) in [("s", &d.jac_subject), ("r", &d.jac_reference)] {
            for (k, col) in cols.iter().enumerate() {
                let p = &rows[i][k];
                if !p.is_zero() {
                    let _ = writeln!(
                        out,
                        "  d x[{i}] / d {col}_{side} = {}",
                        show(cas, p, &mut atoms)
                    );
                }
            }
        }
    }
    let mut defs = String::new();
    let mut done = std::collections::BTreeSet::new();
    while let Some((&k, _)) = atoms.iter().find(|(k, _)| !done.contains(*k)) {
        done.insert(k);
        let text = match k {
            Base::Poly(id) | Base::Held(id) => show(cas, cas.poly(id), &mut atoms),
            Base::Func(id) => match cas.func(id) {
                Func::Atan2(y, x) => format!(
                    "atan2({}, {})",
                    show(cas, cas.poly(y), &mut atoms),
                    show(cas, cas.poly(x), &mut atoms)
                ),
                Func::Sin(u) => format!("sin({})", show(cas, cas.poly(u), &mut atoms)),
                Func::Cos(u) => format!("cos({})", show(cas, cas.poly(u), &mut atoms)),
                Func::Wrap(u) => format!("wrap({})", show(cas, cas.poly(u), &mut atoms)),
            },
            Base::Sym(_) => continue,
        };
        let _ = writeln!(defs, "{} = {text}", atom_name(k));
    }
    if !defs.is_empty() {
        out.push_str("where\n");
        out.push_str(&defs);
    }
    out
}

fn atom_name(b: Base) -> String {
    match b {
        Base::Poly(id) | Base::Held(id) => format!("u{id}"),
        Base::Func(id) => format!("f{id}"),
        Base::Sym(id) => format!("sym{id}"),
    }
}

fn show(cas: &Cas, p: &Poly, atoms: &mut BTreeMap<Base, ()>) -> String {
    if p.is_zero() {
        return "0".into();
    }
    let mut s = String::new();
    for (n, (m, &c)) in p.terms.iter().enumerate() {
        let sign = if c < 0.0 {
            "-"
        } else if n > 0 {
            "+"
        } else {
            ""
        };
        if n > 0 {
            s.push(' ');
        }
        s.push_str(sign);
        if n > 0 {
            s.push(' ');
        }
        let mut factors: Vec<String> = Vec::new();
        if c.abs() != 1.0 || m.0.is_empty() {
            factors.push(format!("{}", c.abs()));
        }
        for &(b, e) in &m.0 {
            let name = match b {
                Base::Sym(id) => cas.symbol_name(id).to_string(),
                other => {
                    atoms.insert(other, ());
                    atom_name(other)
                }
            };
            factors.push(match e {
                2 => name,
                e if e % 2 == 0 => format!("{name}^{}", e / 2),
                e => format!("{name}^({e}/2)"),
            });
        }
        s.push_str(&factors.join("*"));
    }
    s
}
