//! RMPflow composition: every active leaf pulled back to configuration space,
//! q̈_nom = (M_q + λI)⁻¹ f_q by a Cholesky solve, then the safety layer. One step allocates
//! nothing (checked by a counting allocator in `tests/no_alloc.rs`).

use crate::collision::{AvoidLeaf, CollisionSphere, Obstacle, pull_collisions};
use crate::leaf::{LeafError, RelationLeaf};
use crate::rmp::{Barrier, JointMetric, RobotLeaves, Root};
use crate::robot::{DOF, Joints, Robot};
use crate::safety::{self, Interventions};

/// The composed controller of one phase.
#[derive(Clone, Debug)]
pub struct Controller {
    /// Relation leaves of the active phase.
    pub relations: Vec<RelationLeaf>,
    /// Joint limits, damping, posture, velocity cap.
    pub robot_leaves: RobotLeaves,
    /// Collision spheres on the links.
    pub spheres: Vec<CollisionSphere>,
    /// Static scene geometry they avoid.
    pub obstacles: Vec<Obstacle>,
    /// AVOID_COLLISION relations of the active phase.
    pub avoid: Vec<AvoidLeaf>,
    /// Coordinate locks (the ablation's extra constraint).
    pub locks: Vec<crate::lock::CoordinateLock>,
    /// Barrier used for collisions.
    pub collision: Barrier,
    /// λ added to M_q before the solve.
    pub regularization: f64,
    /// Largest accepted condition estimate of M_q + λI before holding.
    pub condition_limit: f64,
    /// Control period (s).
    pub dt: f64,
    root: Root,
}

/// One step's outcome.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// q̈ from composition.
    pub nominal: Joints,
    /// q̈ after the safety layer.
    pub command: Joints,
    /// What the safety layer changed.
    pub interventions: Interventions,
    /// Smallest collision margin (m).
    pub clearance: f64,
}

impl Controller {
    /// A controller with default robot leaves, no relations and a 1 kHz period.
    pub fn new() -> Self {
        Controller {
            relations: Vec::new(),
            robot_leaves: RobotLeaves::default(),
            spheres: Vec::new(),
            obstacles: Vec::new(),
            avoid: Vec::new(),
            locks: Vec::new(),
            collision: Barrier::default(),
            regularization: 1e-6,
            condition_limit: 1e12,
            dt: 1e-3,
            root: Root::default(),
        }
    }

    /// A controller like [`Controller::new`] whose period is `dt` (s): a simulator's timestep.
    pub fn with_period(dt: f64) -> Self {
        Controller {
            dt,
            ..Controller::new()
        }
    }

    /// The root of the last step.
    pub fn root(&self) -> &Root {
        &self.root
    }

    /// Updates the robot's kinematics, composes all leaves, solves and applies the safety layer.
    pub fn step(
        &mut self,
        robot: &mut impl Robot,
        q: &Joints,
        qd: &Joints,
    ) -> Result<Step, LeafError> {
        robot.update(q, qd);
        self.root.clear();
        for leaf in &mut self.relations {
            leaf.pull(robot, qd, self.dt, &mut self.root)?;
        }
        self.robot_leaves
            .pull(robot.limits(), q, qd, &mut self.root);
        let mut clearance = pull_collisions(
            &self.spheres,
            &self.obstacles,
            &self.collision,
            robot,
            qd,
            &mut self.root,
        );
        for lock in &self.locks {
            lock.pull(robot, qd, &mut self.root);
        }
        for leaf in &mut self.avoid {
            leaf.pull(&self.collision, robot, qd, &mut self.root);
            clearance = clearance.min(leaf.margin);
        }
        let mut m = *self.root.metric_lower();
        for i in 0..DOF {
            m[(i, i)] += self.regularization;
        }
        let (nominal, ill) = match cholesky_solve(&m, &self.root.force) {
            Some((x, condition)) => (
                x,
                !(condition.is_finite() && condition < self.condition_limit),
            ),
            None => (Joints::from_element(f64::NAN), true),
        };
        let (command, interventions) = safety::limit(robot.limits(), self.dt, q, qd, &nominal, ill);
        Ok(Step {
            nominal,
            command,
            interventions,
            clearance,
        })
    }
}

/// Solves M x = f by Cholesky, M = L Lᵀ (only M's lower triangle is read), and estimates M's
/// condition number as (max L_ii / min L_ii)². `None` when M is not positive definite. The
/// sizes are fixed, so the loops unroll and nothing is sliced at run time: nalgebra's general
/// factorisation costs several times as much at 7×7.
pub fn cholesky_solve(m: &JointMetric, f: &Joints) -> Option<(Joints, f64)> {
    let mut l = *m;
    for j in 0..DOF {
        for k in 0..j {
            let factor = l[(j, k)];
            for i in j..DOF {
                l[(i, j)] -= factor * l[(i, k)];
            }
        }
        let d = l[(j, j)];
        // Zero, negative or NaN: not positive definite.
        if d.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let root = d.sqrt();
        l[(j, j)] = root;
        for i in j + 1..DOF {
            l[(i, j)] /= root;
        }
    }
    let mut x = *f;
    for i in 0..DOF {
        for k in 0..i {
            x[i] -= l[(i, k)] * x[k];
        }
        x[i] /= l[(i, i)];
    }
    for i in (0..DOF).rev() {
        for k in i + 1..DOF {
            x[i] -= l[(k, i)] * x[k];
        }
        x[i] /= l[(i, i)];
    }
    let (lo, hi) = (0..DOF).fold((f64::INFINITY, 0.0f64), |(lo, hi), i| {
        (lo.min(l[(i, i)]), hi.max(l[(i, i)]))
    });
    Some((x, (hi / lo) * (hi / lo)))
}

impl Default for Controller {
    fn default() -> Self {
        Self::new()
    }
}
