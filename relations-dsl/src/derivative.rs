//! Symbolic first derivatives along the six local-displacement generators of each operand,
//! and the second-order term along given twists (the curvature h).

use std::collections::HashMap;

use crate::ir::{Builtin, Ir, Node};
use crate::poly::{Cas, Differentiator, Poly};
use crate::spec::Side;
use crate::symbolic::{Evaluator, Symbols, coefficient_tangents};

/// The task map and its derivatives as polynomials.
#[derive(Debug)]
pub struct Derivatives {
    /// x, one polynomial per component.
    pub value: Vec<Poly>,
    /// ∂x/∂δ_s: per component, six columns (ωx, ωy, ωz, vx, vy, vz).
    pub jac_subject: Vec<[Poly; 6]>,
    /// ∂x/∂δ_r.
    pub jac_reference: Vec<[Poly; 6]>,
    /// h(V_s, V_r) = d²x/dt² along constant twists (the twist symbols appear in it).
    pub curvature: Vec<Poly>,
    /// The angle of each `unwrap` site, continued from its state: what the runtime keeps as
    /// the site's new state after a step.
    pub windings: Vec<Poly>,
}

fn kind_of(ir: &Ir, side: Side) -> crate::kind::Kind {
    match side {
        Side::Subject => ir.subject.1,
        Side::Reference => ir.reference.1,
    }
}

/// Builds x, both Jacobians and h for a checked form.
pub fn differentiate(cas: &mut Cas, ir: &Ir, symbols: &Symbols) -> Derivatives {
    let (value, windings): (Vec<Poly>, Vec<Poly>) = {
        let mut ev = Evaluator::new(cas, ir, symbols);
        let value = ir
            .output
            .iter()
            .map(|c| ev.eval(c.node).0[0].clone())
            .collect();
        let mut windings = vec![Poly::zero(); ir.windings()];
        for (id, n) in ir.nodes.iter().enumerate() {
            if let Node::Call(Builtin::Unwrap(k), _) = n.node {
                windings[k as usize] = ev.eval(id).0[0].clone();
            }
        }
        (value, windings)
    };
    let jac = |side: Side, cas: &mut Cas| -> Vec<[Poly; 6]> {
        let mut columns: Vec<Vec<Poly>> = Vec::new();
        for k in 0..6 {
            let twist: [Poly; 6] =
                std::array::from_fn(|i| Poly::constant(if i == k { 1.0 } else { 0.0 }));
            let tangent = coefficient_tangents(cas, kind_of(ir, side), symbols.side(side), &twist);
            let mut d = Differentiator::new(tangent);
            columns.push(value.iter().map(|x| d.diff(cas, x)).collect());
        }
        (0..value.len())
            .map(|i| std::array::from_fn(|k| columns[k][i].clone()))
            .collect()
    };
    let jac_subject = jac(Side::Subject, cas);
    let jac_reference = jac(Side::Reference, cas);
    let mut tangent = HashMap::new();
    for (side, syms) in [
        (Side::Subject, symbols.twist_subject),
        (Side::Reference, symbols.twist_reference),
    ] {
        let twist: [Poly; 6] = std::array::from_fn(|k| Poly::symbol(syms[k]));
        tangent.extend(coefficient_tangents(
            cas,
            kind_of(ir, side),
            symbols.side(side),
            &twist,
        ));
    }
    let mut d = Differentiator::new(tangent);
    let curvature = value
        .iter()
        .map(|x| {
            let first = d.diff(cas, x);
            d.diff(cas, &first)
        })
        .collect();
    Derivatives {
        value,
        jac_subject,
        jac_reference,
        curvature,
        windings,
    }
}
