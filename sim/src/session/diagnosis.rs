//! A stopped phase explained in the user's terms: each relation whose completion predicate
//! did not hold, by id, with its clauses in mm and degrees on the controller's residual; the
//! pairs of relations whose natural-form forces point against each other (the probe the lock
//! ablation uses, here over every pair of driving relations); the events still waited for.

use runtime::executor::FailureReport;
use runtime::flow::Controller;
use runtime::robot::Joints;
use semantics::validate::TypedTopology;

use super::activation::Activation;
use crate::mujoco_world::MujocoWorld;
use crate::stall::{Opposition, Stall, Unmet};

/// Forces this far from parallel, or further, oppose each other.
const OPPOSED_BELOW: f64 = -0.5;

/// The stall report of `failure`, from the controller as it was when the phase stopped.
pub(super) fn diagnose(
    failure: &FailureReport,
    typed: &TypedTopology,
    (controller, activation): (&Controller, &Activation),
    mj: &MujocoWorld,
    qd: &Joints,
) -> Stall {
    let leaf_of = |relation: usize| {
        activation
            .relation_of_leaf
            .iter()
            .position(|&i| i == relation)
            .map(|k| &controller.relations[k])
    };
    let unmet = failure
        .residuals
        .iter()
        .filter_map(|&(i, _)| leaf_of(i))
        .map(|leaf| Unmet {
            relation: leaf.grounded().id.clone(),
            clauses: runtime::verify::clauses(
                leaf.grounded(),
                &leaf.state.x[..leaf.state.dim],
                semantics::catalog::Play::default(),
            )
            .unwrap_or_default(),
        })
        .collect();
    Stall {
        phase: failure.phase.clone(),
        reason: failure.reason,
        time: failure.time,
        unmet,
        opposed: opposed(controller, mj, qd),
        pending_events: failure
            .pending_events
            .iter()
            .map(|&e| typed.relations[e].id.clone())
            .collect(),
    }
}

/// Pairs of driving relations whose configuration-space natural-form forces oppose.
fn opposed(controller: &Controller, mj: &MujocoWorld, qd: &Joints) -> Vec<Opposition> {
    let forces: Vec<(&str, Joints)> = controller
        .relations
        .iter()
        .filter(|l| l.grounded().registration.form.info().behaviour.drives)
        .filter_map(|l| Some((l.grounded().id.as_str(), l.natural_force(mj, qd).ok()?)))
        .filter(|(_, f)| f.norm() > 1e-9)
        .collect();
    let mut opposed = Vec::new();
    for (k, (a, fa)) in forces.iter().enumerate() {
        for (b, fb) in &forces[k + 1..] {
            let cosine = fa.dot(fb) / (fa.norm() * fb.norm());
            if cosine <= OPPOSED_BELOW {
                opposed.push(Opposition {
                    relations: [a.to_string(), b.to_string()],
                    cosine,
                });
            }
        }
    }
    opposed
}
