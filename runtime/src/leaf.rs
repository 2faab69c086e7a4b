//! Relation leaves: a grounded relation pulled back through the robot.
//!
//! J_q = J_s A_s + J_r A_r and b = h(V_s, V_r) + J_s Ȧ_s q̇ + J_r Ȧ_r q̇, where A is the twist
//! Jacobian of the body carrying each primitive at that primitive's anchor and V = A q̇.
//! Primitives not carried by the robot have A = 0.

use nalgebra::{Isometry3, SMatrix};
use relations::Sense;
use relations::dynamic::DynEvaluation;
use relations::primitive::AnyPrimitive;

use crate::ground::{Carried, GroundedRelation};
use crate::rmp::{Attractor, Barrier, Root, TaskMetric, TaskVector};
use crate::robot::{BodyId, DOF, Joints, Robot, Spatial, TwistJacobian};

/// What carries an operand at run time.
#[derive(Clone, Debug, PartialEq)]
pub enum Carrier {
    /// A robot body: pose and Jacobians from the robot.
    Robot(BodyId),
    /// A body the robot does not move, at a fixed pose.
    Static(Isometry3<f64>),
    /// A body moving on its own (an observed object, a moving target): its pose and its twist
    /// (ω, and v of the body origin), updated by the caller each step. Its motion enters ẋ as
    /// ∂ₜψ = J V, and ∂ₜₜψ through h(V_s, V_r) plus its anchor's centripetal acceleration; the
    /// twist itself is taken as constant over a step.
    Moving(Isometry3<f64>, Spatial),
}

/// The policy a relation's output gets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Policy {
    /// Drive x to zero.
    Attractor(Attractor),
    /// Keep x ≥ 0.
    Barrier(Barrier),
}

/// What a leaf reported at its last step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LeafState {
    /// The form's output x.
    pub x: [f64; 6],
    /// Output dimension.
    pub dim: usize,
    /// |x|.
    pub norm: f64,
    /// Whether its completion predicate holds.
    pub complete: bool,
    /// Trace of its metric (0 when inactive).
    pub weight: f64,
}

/// Why a leaf could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LeafError {
    /// A body is neither a robot body nor observed.
    #[error("relation `{0}`: body `{1}` is neither a robot body nor a static pose")]
    Carrier(String, String),
    /// The form refused the operands.
    #[error("relation `{0}`: {1}")]
    Form(String, String),
}

/// A leaf's evaluation, J_q, b, and its task-space force and metric.
type PolicyTerms = (
    DynEvaluation,
    SMatrix<f64, 6, DOF>,
    TaskVector,
    TaskVector,
    TaskMetric,
);

/// A relation RMP leaf.
#[derive(Clone, Debug)]
pub struct RelationLeaf {
    /// The grounded relation.
    pub grounded: GroundedRelation,
    subject: Carrier,
    reference: Carrier,
    /// Its policy.
    pub policy: Policy,
    /// What it did at the last step.
    pub state: LeafState,
}

fn carrier(
    c: &Carried,
    robot: &impl Robot,
    poses: &dyn Fn(&str) -> Option<Isometry3<f64>>,
    id: &str,
) -> Result<Carrier, LeafError> {
    match &c.body {
        None => Ok(Carrier::Static(Isometry3::identity())),
        Some(b) => match robot.body(b) {
            Some(id) => Ok(Carrier::Robot(id)),
            None => poses(b)
                .map(Carrier::Static)
                .ok_or_else(|| LeafError::Carrier(id.into(), b.clone())),
        },
    }
}

struct Operand {
    world: AnyPrimitive,
    a: TwistJacobian,
    bias: Spatial,
    /// Whether the robot moves it (A ≠ 0).
    moving: bool,
    /// Its own twist at the anchor, for bodies moving on their own.
    drift: Spatial,
}

fn operand(local: &AnyPrimitive, carrier: &Carrier, robot: &impl Robot) -> Operand {
    match carrier {
        Carrier::Static(pose) => Operand {
            world: local.transformed(pose),
            a: TwistJacobian::zeros(),
            bias: Spatial::zeros(),
            moving: false,
            drift: Spatial::zeros(),
        },
        Carrier::Moving(pose, twist) => {
            let world = local.transformed(pose);
            let anchor = world.anchor().unwrap_or(pose.translation.vector);
            let w = twist.fixed_rows::<3>(0).into_owned();
            let v = twist.fixed_rows::<3>(3) + w.cross(&(anchor - pose.translation.vector));
            let mut drift = Spatial::zeros();
            drift.fixed_rows_mut::<3>(0).copy_from(&w);
            drift.fixed_rows_mut::<3>(3).copy_from(&v);
            // The anchor rides on a body turning at constant ω: it accelerates centripetally.
            let mut bias = Spatial::zeros();
            bias.fixed_rows_mut::<3>(3)
                .copy_from(&w.cross(&w.cross(&(anchor - pose.translation.vector))));
            Operand {
                world,
                a: TwistJacobian::zeros(),
                bias,
                moving: false,
                drift,
            }
        }
        Carrier::Robot(body) => {
            let pose = robot.pose(*body);
            let world = local.transformed(&pose);
            let anchor = world.anchor().unwrap_or(pose.translation.vector);
            Operand {
                a: robot.jacobian(*body, &anchor),
                bias: robot.bias(*body, &anchor),
                world,
                moving: true,
                drift: Spatial::zeros(),
            }
        }
    }
}

impl RelationLeaf {
    /// A leaf with the default policy for the relation's registered sense. `poses` gives the
    /// poses of bodies the robot does not carry.
    pub fn new(
        grounded: GroundedRelation,
        robot: &impl Robot,
        poses: &dyn Fn(&str) -> Option<Isometry3<f64>>,
    ) -> Result<Self, LeafError> {
        let subject = carrier(&grounded.subject, robot, poses, &grounded.id)?;
        let reference = carrier(&grounded.reference, robot, poses, &grounded.id)?;
        let policy = match grounded.registration.sense {
            Sense::Equality => Policy::Attractor(Attractor::default()),
            Sense::Inequality => Policy::Barrier(Barrier::default()),
        };
        Ok(RelationLeaf {
            grounded,
            subject,
            reference,
            policy,
            state: LeafState::default(),
        })
    }

    /// The reference primitive in the world at the robot's current state.
    pub fn reference_world(&self, robot: &impl Robot) -> AnyPrimitive {
        operand(&self.grounded.reference.local, &self.reference, robot).world
    }

    /// Updates the pose and twist of an operand that moves on its own (`subject` or not).
    pub fn set_moving(&mut self, subject: bool, pose: Isometry3<f64>, twist: Spatial) {
        let c = Carrier::Moving(pose, twist);
        if subject {
            self.subject = c;
        } else {
            self.reference = c;
        }
    }

    /// x, J_q (rows beyond m zero), b and the form's evaluation for the robot's current state.
    pub fn task_map(
        &self,
        robot: &impl Robot,
        qd: &Joints,
    ) -> Result<(DynEvaluation, SMatrix<f64, 6, DOF>, TaskVector), LeafError> {
        self.task_map_with_drift(robot, qd)
            .map(|(e, j, b, _)| (e, j, b))
    }

    /// Like [`Self::task_map`], also returning ∂ₜψ, the rate x has from operands moving on
    /// their own (ẋ = J_q q̇ + ∂ₜψ).
    pub fn task_map_with_drift(
        &self,
        robot: &impl Robot,
        qd: &Joints,
    ) -> Result<(DynEvaluation, SMatrix<f64, 6, DOF>, TaskVector, TaskVector), LeafError> {
        let g = &self.grounded;
        let s = operand(&g.subject.local, &self.subject, robot);
        let r = operand(&g.reference.local, &self.reference, robot);
        let (vs, vr) = (s.a * qd + s.drift, r.a * qd + r.drift);
        let e = g
            .registration
            .form
            .evaluate(&s.world, &r.world, g.branch, &g.params, &vs, &vr)
            .map_err(|err| LeafError::Form(g.id.clone(), err.to_string()))?;
        let mut jq = SMatrix::<f64, 6, DOF>::zeros();
        let mut b = TaskVector::from_fn(|i, _| e.curvature[i]);
        let mut drift = TaskVector::zeros();
        // Operands the robot does not move contribute nothing to J_q; skip their products.
        for (op, rows) in [(&s, &e.jac_subject), (&r, &e.jac_reference)] {
            if op.moving {
                let j = SMatrix::<f64, 6, 6>::from_fn(|i, k| rows[i][k]);
                jq += j * op.a;
                b += j * op.bias;
            } else if op.drift != Spatial::zeros() {
                let j = SMatrix::<f64, 6, 6>::from_fn(|i, k| rows[i][k]);
                drift += j * op.drift;
                b += j * op.bias;
            }
        }
        Ok((e, jq, b, drift))
    }

    /// The leaf's policy at the robot's current state: evaluation, J_q, b, and the task-space
    /// force and metric (f, M).
    fn policy_terms(&self, robot: &impl Robot, qd: &Joints) -> Result<PolicyTerms, LeafError> {
        let (e, jq, b, drift) = self.task_map_with_drift(robot, qd)?;
        let m = e.dim;
        let x = TaskVector::from_fn(|i, _| e.value[i]);
        let xd = jq * qd + drift;
        let (f, metric) = match self.policy {
            Policy::Attractor(a) => a.policy(m, &x, &xd),
            Policy::Barrier(bar) => {
                // One margin per component (forms used as inequalities have m = 1).
                let mut f = TaskVector::zeros();
                let mut metric = TaskMetric::zeros();
                for i in 0..m {
                    let (fi, wi) = bar.policy(x[i], xd[i]);
                    f[i] = fi;
                    metric[(i, i)] = wi;
                }
                (f, metric)
            }
        };
        Ok((e, jq, b, f, metric))
    }

    /// The leaf's natural-form force pulled back to configuration space, J_qᵀ(f − M b), without
    /// recording state: the ablation compares it with a lock's (cosine similarity).
    pub fn natural_force(&self, robot: &impl Robot, qd: &Joints) -> Result<Joints, LeafError> {
        let (_, jq, b, f, metric) = self.policy_terms(robot, qd)?;
        Ok(jq.transpose() * (f - metric * b))
    }

    /// Evaluates the leaf and adds its pullback to the root.
    pub fn pull(
        &mut self,
        robot: &impl Robot,
        qd: &Joints,
        root: &mut Root,
    ) -> Result<(), LeafError> {
        let (e, jq, b, f, metric) = self.policy_terms(robot, qd)?;
        let m = e.dim;
        let x = TaskVector::from_fn(|i, _| e.value[i]);
        root.pull(&jq, &b, &f, &metric);
        let g = &self.grounded;
        self.state = LeafState {
            x: e.value,
            dim: m,
            norm: x.norm(),
            complete: g
                .registration
                .form
                .complete(e.value(), &g.params, g.registration.sense)
                .ok()
                .flatten()
                .unwrap_or(false),
            weight: metric.trace(),
        };
        Ok(())
    }
}
