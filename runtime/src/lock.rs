//! The coordinate lock of the paper's ablation: a leaf that fixes, at its value at activation,
//! one coordinate an active relation leaves free — the translation of a robot-carried point
//! along a direction (the mating axis, the path tangent, the vertical).

use nalgebra::Vector3;

use relations::primitive::AnyPrimitive;

use crate::leaf::RelationLeaf;
use crate::rmp::{Attractor, Root, TaskVector};
use crate::robot::{BodyId, Joints, Robot, linear_row};

/// Metric weight of a lock: ten times an equality relation's peak (the attractor's `w_max`)
/// and five times a violated barrier's, so the locked coordinate is held fixed, as a full-pose
/// controller would hold it, rather than traded off against the relations it obstructs. With
/// the relations' own weight a violated clearance barrier simply overpowered the lock.
pub const LOCK_WEIGHT: f64 = 100.0;

/// Which coordinate to lock.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LockCoordinate {
    /// The first translation the relation preserves (a line's axis, a path's tangent).
    PreservedAxis,
    /// World vertical.
    Vertical,
    /// The direction of the line a concurrently active relation progresses along (one whose
    /// form declares `progress` and whose reference is a line: the path tangent), for
    /// relations such as blade-plane coincidence whose preserved translations span a plane.
    PathTangent,
}

/// A lock on d·p of a body point.
#[derive(Clone, Debug, PartialEq)]
pub struct CoordinateLock {
    /// The body carrying the point.
    pub body: BodyId,
    /// The point in the body frame.
    pub point: Vector3<f64>,
    /// The locked direction (world, unit).
    pub direction: Vector3<f64>,
    /// d·p at activation.
    pub value: f64,
    /// The attractor holding it.
    pub policy: Attractor,
}

impl CoordinateLock {
    /// Locks a coordinate of `leaf`'s subject anchor at the robot's current state; `phase` is
    /// every leaf of the active phase (where [`LockCoordinate::PathTangent`] finds its path).
    /// `None` when the subject is not carried by the robot, the form preserves no translation,
    /// or no relation of the phase progresses along a line.
    pub fn capture(
        leaf: &RelationLeaf,
        robot: &impl Robot,
        which: LockCoordinate,
        phase: &[RelationLeaf],
    ) -> Option<CoordinateLock> {
        let g = leaf.grounded();
        let body = robot.body(g.subject.body.as_deref()?)?;
        let pose = robot.pose(body);
        let world = g.subject.local.transformed(&pose);
        let anchor = world.anchor()?;
        let direction = match which {
            LockCoordinate::Vertical => Vector3::z(),
            LockCoordinate::PathTangent => phase.iter().find_map(|l| {
                let progresses = l
                    .grounded()
                    .registration
                    .form
                    .info()
                    .behaviour
                    .progress
                    .is_some();
                match l.reference_world(robot) {
                    AnyPrimitive::Line(line) if progresses => Some(line.direction()),
                    _ => None,
                }
            })?,
            LockCoordinate::PreservedAxis => {
                let info = g.registration.form.info();
                let reference = g.reference.local.clone();
                info.preserved
                    .iter()
                    .filter(|p| p.motion == relations::Motion::Translate)
                    .find_map(|p| {
                        relations_core::generator::twists(
                            p.motion,
                            p.feature,
                            p.operand,
                            (world.kind(), world.coefficients()),
                            (reference.kind(), reference.coefficients()),
                        )
                        .first()
                        .map(|t| Vector3::new(t[3], t[4], t[5]).normalize())
                    })?
            }
        };
        let point = pose.inverse_transform_point(&anchor.into()).coords;
        Some(CoordinateLock {
            body,
            point,
            direction,
            value: direction.dot(&anchor),
            policy: Attractor {
                w_max: LOCK_WEIGHT,
                w_min: LOCK_WEIGHT,
                // A lock keeps what its phase began with; it holds no state across steps.
                integral_gain: 0.0,
                ..Attractor::default()
            },
        })
    }

    /// The locked coordinate's current deviation from its value at activation.
    pub fn deviation(&self, robot: &impl Robot) -> f64 {
        let p = robot
            .pose(self.body)
            .transform_point(&self.point.into())
            .coords;
        self.direction.dot(&p) - self.value
    }

    /// The lock's natural-form force in joint space, J_qᵀ(f − M b), for the paper's
    /// cosine-similarity diagnostic.
    pub fn natural_force(&self, robot: &impl Robot, qd: &Joints) -> Joints {
        self.pull(robot, qd, &mut Root::default())
    }

    /// Adds the lock's pullback; returns its natural-form force in joint space.
    pub fn pull(&self, robot: &impl Robot, qd: &Joints, root: &mut Root) -> Joints {
        let p = robot
            .pose(self.body)
            .transform_point(&self.point.into())
            .coords;
        // The lock's one row of J_q, as a column: J_vᵀ d.
        let j = robot.jacobian_transpose_mul(self.body, &p, &linear_row(&self.direction));
        let b = self
            .direction
            .dot(&robot.bias(self.body, &p).fixed_rows::<3>(3));
        let mut x = TaskVector::zeros();
        x[0] = self.direction.dot(&p) - self.value;
        let mut xd = TaskVector::zeros();
        xd[0] = j.dot(qd);
        let (f, w) = self.policy.natural(&x, &xd);
        let g = f[0] - w * b;
        root.add_row(&j, w, g);
        j * g
    }
}
