//! Relation leaves: a grounded relation pulled back through the robot.
//!
//! J_q = J_s A_s + J_r A_r and b = h(V_s, V_r) + J_s Ȧ_s q̇ + J_r Ȧ_r q̇, where A is the twist
//! Jacobian of the body carrying each primitive at that primitive's anchor and V = A q̇.
//! Primitives not carried by the robot have A = 0.

use std::borrow::Cow;

use nalgebra::{Isometry3, SMatrix, Vector3};
use relations::Sense;
use relations::dynamic::{DynEvaluation, MAX_DIM};
use relations::primitive::AnyPrimitive;

use crate::ground::{Carried, GroundedRelation};
use crate::rmp::{Attractor, Barrier, INTEGRAL_GAIN, Root, TaskVector};
use crate::robot::{BodyId, DOF, Joints, Robot, Spatial};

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

/// A relation RMP leaf.
#[derive(Clone, Debug)]
pub struct RelationLeaf {
    /// Read through [`Self::grounded`]: the operands' world primitives below are derived from
    /// it once, so it does not change after construction.
    grounded: GroundedRelation,
    subject: Mount,
    reference: Mount,
    /// Its policy.
    pub policy: Policy,
    /// What it did at the last step.
    pub state: LeafState,
    /// Whether the form keeps windings to continue before each step (read once: asking the
    /// form builds its whole description).
    winds: bool,
    /// The attractor's integral of x since the leaf was built: a leaf is built when its phase
    /// is activated, so the integral starts from zero in every phase.
    integral: TaskVector,
}

/// A [`Carrier`] as a leaf keeps it: an operand on a static body is held already transformed
/// into the world, not transformed every step.
#[derive(Clone, Debug)]
enum Mount {
    Robot(BodyId),
    Static {
        pose: Isometry3<f64>,
        world: AnyPrimitive,
    },
    Moving(Isometry3<f64>, Spatial),
}

fn mount(
    c: &Carried,
    robot: &impl Robot,
    poses: &dyn Fn(&str) -> Option<Isometry3<f64>>,
    id: &str,
) -> Result<Mount, LeafError> {
    let fixed = |pose: Isometry3<f64>| Mount::Static {
        world: c.local.transformed(&pose),
        pose,
    };
    match &c.body {
        None => Ok(fixed(Isometry3::identity())),
        Some(b) => match robot.body(b) {
            Some(id) => Ok(Mount::Robot(id)),
            None => poses(b)
                .map(fixed)
                .ok_or_else(|| LeafError::Carrier(id.into(), b.clone())),
        },
    }
}

struct Operand<'a> {
    /// Borrowed where a static body carries it: copying a primitive costs as much as
    /// transforming it.
    world: Cow<'a, AnyPrimitive>,
    /// The robot body carrying it and its anchor, for operands the robot moves (`None`: A = 0,
    /// and every product with it is skipped).
    carried: Option<(BodyId, Vector3<f64>)>,
    /// V: A q̇ for operands the robot moves, else their own twist.
    twist: Spatial,
    bias: Spatial,
}

impl Operand<'_> {
    /// Whether x depends on this operand's motion at all.
    fn moves(&self) -> bool {
        self.carried.is_some() || self.twist != Spatial::zeros()
    }
}

/// An operand at the robot's current state.
fn operand<'a>(local: &AnyPrimitive, mount: &'a Mount, robot: &impl Robot) -> Operand<'a> {
    match mount {
        Mount::Static { world, .. } => Operand {
            world: Cow::Borrowed(world),
            carried: None,
            twist: Spatial::zeros(),
            bias: Spatial::zeros(),
        },
        Mount::Moving(pose, twist) => {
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
                world: Cow::Owned(world),
                carried: None,
                twist: drift,
                bias,
            }
        }
        Mount::Robot(body) => {
            let pose = robot.pose(*body);
            let world = local.transformed(&pose);
            let anchor = world.anchor().unwrap_or(pose.translation.vector);
            Operand {
                carried: Some((*body, anchor)),
                twist: robot.twist(*body, &anchor),
                bias: robot.bias(*body, &anchor),
                world: Cow::Owned(world),
            }
        }
    }
}

/// J_q, b and ∂ₜψ of a leaf, with J_q transposed: column i is row i of J_q, so each task
/// coordinate's row is contiguous for the pullback. Only the form's m rows are computed. Filled
/// in place ([`RelationLeaf::task_map_into`]): it is over a kilobyte, and moving it through
/// `Result`s cost more than the form.
#[derive(Clone, Debug, Default)]
pub struct TaskMap {
    e: DynEvaluation,
    jt: SMatrix<f64, DOF, MAX_DIM>,
    b: TaskVector,
    drift: TaskVector,
}

impl TaskMap {
    /// The form's evaluation: x, its operand Jacobians and curvature.
    pub fn evaluation(&self) -> &DynEvaluation {
        &self.e
    }

    /// J_qᵀ: column i is row i of J_q (columns beyond m are zero).
    pub fn jacobian_transposed(&self) -> &SMatrix<f64, DOF, MAX_DIM> {
        &self.jt
    }

    /// b = h + J_s Ȧ_s q̇ + J_r Ȧ_r q̇ (rows beyond m are zero).
    pub fn bias(&self) -> &TaskVector {
        &self.b
    }

    /// ∂ₜψ, the rate x has from operands moving on their own.
    pub fn drift(&self) -> &TaskVector {
        &self.drift
    }

    /// ẋ = J_q q̇ + ∂ₜψ.
    fn rate(&self, qd: &Joints) -> TaskVector {
        self.jt.tr_mul(qd) + self.drift
    }
}

/// The policy's (f, w) per task coordinate: both policies give diagonal metrics.
#[derive(Default)]
struct Terms {
    map: TaskMap,
    f: TaskVector,
    w: TaskVector,
}

impl Terms {
    /// f − M b, the force that J_qᵀ pulls back.
    fn pulled(&self) -> TaskVector {
        self.f - self.w.component_mul(&self.map.b)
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
        let subject = mount(&grounded.subject, robot, poses, &grounded.id)?;
        let reference = mount(&grounded.reference, robot, poses, &grounded.id)?;
        let policy = match grounded.registration.sense {
            Sense::Equality => Policy::Attractor(Attractor {
                integral_gain: if grounded.registration.relation.spec().converges {
                    INTEGRAL_GAIN
                } else {
                    0.0
                },
                ..Attractor::default()
            }),
            Sense::Inequality => Policy::Barrier(Barrier::default()),
        };
        let winds = grounded.registration.form.info().windings > 0;
        Ok(RelationLeaf {
            grounded,
            subject,
            reference,
            policy,
            state: LeafState::default(),
            winds,
            integral: TaskVector::zeros(),
        })
    }

    /// The grounded relation it pulls back.
    pub fn grounded(&self) -> &GroundedRelation {
        &self.grounded
    }

    /// The same leaf under another relation id (in diagnostics and traces).
    pub fn renamed(mut self, id: impl Into<String>) -> Self {
        self.grounded.id = id.into();
        self
    }

    /// The subject and reference operands at the robot's current state.
    fn operands(&self, robot: &impl Robot) -> (Operand<'_>, Operand<'_>) {
        let g = &self.grounded;
        (
            operand(&g.subject.local, &self.subject, robot),
            operand(&g.reference.local, &self.reference, robot),
        )
    }

    /// The reference primitive in the world at the robot's current state.
    pub fn reference_world(&self, robot: &impl Robot) -> AnyPrimitive {
        self.operands(robot).1.world.into_owned()
    }

    /// Replaces an operand's primitive in its carrier's frame (`subject` or not): a held
    /// object's feature, re-expressed in the hand each step.
    pub fn set_local(&mut self, subject: bool, local: AnyPrimitive) {
        let (carried, mount) = self.side(subject);
        if let Mount::Static { pose, world } = mount {
            *world = local.transformed(pose);
        }
        carried.local = local;
    }

    /// Updates the pose and twist of an operand that moves on its own (`subject` or not).
    pub fn set_moving(&mut self, subject: bool, pose: Isometry3<f64>, twist: Spatial) {
        *self.side(subject).1 = Mount::Moving(pose, twist);
    }

    /// The subject's (or the reference's) grounded operand and how it is carried.
    fn side(&mut self, subject: bool) -> (&mut Carried, &mut Mount) {
        if subject {
            (&mut self.grounded.subject, &mut self.subject)
        } else {
            (&mut self.grounded.reference, &mut self.reference)
        }
    }

    /// x, J_q (rows beyond m zero), b and the form's evaluation for the robot's current state
    /// (its pose and the joint rates of its last `update`).
    pub fn task_map(
        &self,
        robot: &impl Robot,
    ) -> Result<(DynEvaluation, SMatrix<f64, 6, DOF>, TaskVector), LeafError> {
        let mut t = TaskMap::default();
        self.map(robot, &mut t)?;
        Ok((t.e, t.jt.transpose(), t.b))
    }

    /// [`Self::task_map`] into the caller's `out`, which a loop reuses: nothing is moved or
    /// allocated.
    pub fn task_map_into(&self, robot: &impl Robot, out: &mut TaskMap) -> Result<(), LeafError> {
        // `map` accumulates J_qᵀ and ∂ₜψ and overwrites the rest.
        out.jt.fill(0.0);
        out.drift.fill(0.0);
        self.map(robot, out)
    }

    /// Like [`Self::task_map`], also returning ∂ₜψ, the rate x has from operands moving on
    /// their own (ẋ = J_q q̇ + ∂ₜψ).
    pub fn task_map_with_drift(
        &self,
        robot: &impl Robot,
    ) -> Result<(DynEvaluation, SMatrix<f64, 6, DOF>, TaskVector, TaskVector), LeafError> {
        let mut t = TaskMap::default();
        self.map(robot, &mut t)?;
        Ok((t.e, t.jt.transpose(), t.b, t.drift))
    }

    /// Fills `t` (from its default) for the robot's current state.
    fn map(&self, robot: &impl Robot, t: &mut TaskMap) -> Result<(), LeafError> {
        let (s, r) = self.operands(robot);
        self.map_at(&s, &r, robot, t)
    }

    /// [`Self::map`] for operands already placed at the robot's current state.
    fn map_at(
        &self,
        s: &Operand,
        r: &Operand,
        robot: &impl Robot,
        t: &mut TaskMap,
    ) -> Result<(), LeafError> {
        let g = &self.grounded;
        g.registration
            .form
            .evaluate_into(
                &s.world, &r.world, g.branch, &g.params, &s.twist, &r.twist, &mut t.e,
            )
            .map_err(|err| LeafError::Form(g.id.clone(), err.to_string()))?;
        let e = &t.e;
        t.b = TaskVector::from(e.curvature);
        for (op, rows) in [(s, &e.jac_subject), (r, &e.jac_reference)] {
            // Operands that do not move contribute nothing; skip their products.
            if !op.moves() {
                continue;
            }
            let rows = &rows[..e.dim];
            match &op.carried {
                Some((body, anchor)) => {
                    robot.add_jacobian_transpose_mul(*body, anchor, rows, &mut t.jt.data.0)
                }
                None => {
                    for (drift, row) in t.drift.iter_mut().zip(rows) {
                        *drift += Spatial::from(*row).dot(&op.twist);
                    }
                }
            }
            for (b, row) in t.b.iter_mut().zip(rows) {
                *b += Spatial::from(*row).dot(&op.bias);
            }
        }
        Ok(())
    }

    /// Fills `t` (from its default) with the leaf's policy at the robot's current state.
    fn terms(&self, robot: &impl Robot, qd: &Joints, t: &mut Terms) -> Result<(), LeafError> {
        let (s, r) = self.operands(robot);
        self.terms_at(&s, &r, robot, qd, t)
    }

    /// [`Self::terms`] for operands already placed at the robot's current state.
    fn terms_at(
        &self,
        s: &Operand,
        r: &Operand,
        robot: &impl Robot,
        qd: &Joints,
        t: &mut Terms,
    ) -> Result<(), LeafError> {
        self.map_at(s, r, robot, &mut t.map)?;
        let m = t.map.e.dim;
        let x = TaskVector::from(t.map.e.value);
        let xd = t.map.rate(qd);
        match self.policy {
            Policy::Attractor(a) => {
                let (f, w) = a.natural(&x, &xd);
                t.f = f + a.integral_accel(&self.integral) * w;
                t.w.rows_mut(0, m).fill(w);
            }
            Policy::Barrier(bar) => {
                // One margin per component (forms used as inequalities have m = 1).
                for i in 0..m {
                    (t.f[i], t.w[i]) = bar.policy(x[i], xd[i]);
                }
            }
        }
        Ok(())
    }

    /// The leaf's natural-form force pulled back to configuration space, J_qᵀ(f − M b), without
    /// recording state: the ablation compares it with a lock's (cosine similarity).
    pub fn natural_force(&self, robot: &impl Robot, qd: &Joints) -> Result<Joints, LeafError> {
        let mut t = Terms::default();
        self.terms(robot, qd, &mut t)?;
        Ok(t.map.jt * t.pulled())
    }

    /// Continues the form's windings (its unwrapped angles) to the operands as they are now,
    /// so the progress it measures stays continuous across the cut of `atan2`, then
    /// evaluates the leaf, adds its pullback to the root and advances its attractor's
    /// integral by the period `dt`. The operands are placed once for all of it.
    pub fn pull(
        &mut self,
        robot: &impl Robot,
        qd: &Joints,
        dt: f64,
        root: &mut Root,
    ) -> Result<(), LeafError> {
        let g = &mut self.grounded;
        let s = operand(&g.subject.local, &self.subject, robot);
        let r = operand(&g.reference.local, &self.reference, robot);
        if self.winds {
            g.registration
                .form
                .wind(&s.world, &r.world, g.branch, &mut g.params)
                .map_err(|err| LeafError::Form(g.id.clone(), err.to_string()))?;
        }
        let mut t = Terms::default();
        self.terms_at(&s, &r, robot, qd, &mut t)?;
        let e = &t.map.e;
        let m = e.dim;
        let g = t.pulled();
        for i in 0..m {
            root.add_row(&t.map.jt.column(i).into_owned(), t.w[i], g[i]);
        }
        if let Policy::Attractor(a) = self.policy {
            let xd = t.map.rate(qd);
            a.integrate(&mut self.integral, &TaskVector::from(e.value), &xd, dt);
        }
        let grounded = &self.grounded;
        self.state = LeafState {
            x: e.value,
            dim: m,
            norm: TaskVector::from(e.value).norm(),
            complete: grounded
                .registration
                .form
                .complete(e.value(), &grounded.params, grounded.registration.sense)
                .ok()
                .flatten()
                .unwrap_or(false),
            weight: t.w.sum(),
        };
        Ok(())
    }
}
