//! A held load weighed from what the arm feels, as a real arm's load identification does it:
//! the external joint torques are what the motors applied against what the model predicts
//! for the motion measured, τ_ext = M(q) q̈ + c(q, q̇) − τ_passive − τ_motor, with q̈ the
//! difference of two measured joint rates. They are mapped to the wrench at the hand (a
//! Franka reports the same as its estimated external wrench at the flange), and while the
//! load hangs free — a relation that clears its support holds — the load's mass and centre
//! of mass are fitted to it by least squares that forget over [`MEMORY`]: the force is
//! m·(g − a), the moment about the hand is (c − p) × f. Weighing begins when such a
//! relation first holds and goes on while it holds; once it no longer does (a lift phase ends
//! the moment the load is clear) it goes on only until the estimate has converged. The centre of mass along gravity
//! does not change the moment a hanging load makes, so it is the model's until the hand turns
//! the load; across gravity it is measured.
//!
//! The estimate replaces the catalog's weight in the feedforward once it has weighed for
//! [`FIRST_USE`], and stays frozen while the load is set down, pressed or pushed, so that a
//! support taking the weight is not learnt as a lighter load. A sample with a large force
//! across gravity (a push on the hand) is not fitted.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use runtime::robot::{Joints, Robot, TwistJacobian};

use super::activation::GRAVITY;
use crate::mujoco_world::MujocoWorld;
use crate::report::LoadEstimate;

/// How long the fit remembers a sample (s): long against the arm's accelerations, short
/// against a phase.
pub const MEMORY: f64 = 0.2;
/// How long the load must have been weighed before its estimate is used (s): on an arm
/// with joint friction (the Kinova3's 0.1 N m a joint) the first 60 ms after lift-off
/// weighed a 50 g sponge at 104 g.
pub const FIRST_USE: f64 = 0.2;
/// How far (m) the fitted centre of mass may lie from the model's before the fit is taken
/// for noise and the model's kept: a held object's centre of mass is where its body is, and
/// an ill-conditioned fit (little rotation, friction in the joints) put one 1.3 m away.
pub const COM_TRUST: f64 = 0.05;
/// The estimate counts as converged once it changes by less than this share over
/// [`SETTLE_WINDOW`] steps.
const SETTLED_SHARE: f64 = 0.01;
/// Steps over which convergence is judged.
const SETTLE_WINDOW: usize = 50;
/// Force across gravity, as a share of the force along it, beyond which a sample is not a
/// hanging load's: the arm's accelerations tilt it by a few degrees, a push by far more.
const ACROSS_SHARE: f64 = 0.3;
/// Force across gravity (N) always tolerated: the measurement's own noise.
const ACROSS_FLOOR: f64 = 0.2;
/// Damping of the wrench's least squares (N² m²): where the arm is near a singularity, a
/// wrench it cannot feel is taken as zero rather than guessed.
const WRENCH_DAMPING: f64 = 1e-6;

/// The weighing of what the hand holds now.
#[derive(Clone, Debug)]
pub(super) struct Weighing {
    /// Which object, its assumed mass and the model's centre of mass in the hand.
    object: Option<(String, f64, Vector3<f64>)>,
    /// Σ λᵏ |g − a|² and Σ λᵏ f·(g − a): the mass's normal equation.
    gravity_gravity: f64,
    gravity_force: f64,
    /// Σ λᵏ AᵀA and Σ λᵏ Aᵀm for the centre of mass, with A = −[f]× R.
    lever_normal: Matrix3<f64>,
    lever_rhs: Vector3<f64>,
    weighed_for: f64,
    from: f64,
    converged_after: Option<f64>,
    /// The last [`SETTLE_WINDOW`] mass estimates, a ring.
    recent: [f64; SETTLE_WINDOW],
    /// The last joint rates measured and the torques driven with them.
    last: Option<(Joints, Joints)>,
    /// Whether the load has hung free since it was grasped.
    freed: bool,
    /// Whether its convergence is in the trace.
    marked: bool,
}

impl Default for Weighing {
    fn default() -> Self {
        Weighing {
            object: None,
            gravity_gravity: 0.0,
            gravity_force: 0.0,
            lever_normal: Matrix3::zeros(),
            lever_rhs: Vector3::zeros(),
            weighed_for: 0.0,
            from: 0.0,
            converged_after: None,
            recent: [0.0; SETTLE_WINDOW],
            last: None,
            freed: false,
            marked: false,
        }
    }
}

/// The external wrench [moment; force] at `point` that best explains the joint torques
/// `tau_ext`: J τ = J Jᵀ w solved with a little damping.
fn wrench(j: &TwistJacobian, tau_ext: &Joints) -> Option<Vector6<f64>> {
    let jjt: Matrix6<f64> = j * j.transpose() + Matrix6::identity() * WRENCH_DAMPING;
    jjt.cholesky().map(|c| c.solve(&(j * tau_ext)))
}

fn cross_matrix(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl Weighing {
    /// Starts weighing `object` (catalog name), whose model mass is `assumed_kg` and whose
    /// model centre of mass sits at `com_in_hand`, unless it is being weighed already; gives
    /// what was found for the object weighed before, if any.
    pub fn hold(
        &mut self,
        object: &str,
        assumed_kg: f64,
        com_in_hand: Vector3<f64>,
    ) -> Option<LoadEstimate> {
        if self.object.as_ref().is_some_and(|(o, _, _)| o == object) {
            return None;
        }
        let found = self.release();
        self.object = Some((object.to_string(), assumed_kg, com_in_hand));
        found
    }

    /// Nothing is held any more; gives what was found for what was, if it was weighed.
    pub fn release(&mut self) -> Option<LoadEstimate> {
        let found = self.estimate();
        *self = Weighing {
            last: self.last,
            ..Weighing::default()
        };
        found
    }

    /// The trace's mark for an estimate that has converged and is not marked yet: its time
    /// and text. Formatting allocates, so the session asks between phases, not every step.
    pub fn unmarked(&mut self) -> Option<(f64, String)> {
        let converged = self.converged_after?;
        if self.marked {
            return None;
        }
        self.marked = true;
        let (object, assumed, _) = self.object.as_ref()?;
        Some((
            self.from + converged,
            format!(
                "weighed {object}: {:.3} kg (catalog {assumed:.3} kg)",
                self.mass_estimate()
            ),
        ))
    }

    /// Records the joint rates `qd` the torques `tau` were driven with, for the next sample.
    pub fn drove(&mut self, qd: Joints, tau: Joints) {
        self.last = Some((qd, tau));
    }

    /// One sample after a physics step, `dt` after the torques were driven; `free` says
    /// whether the load hangs free (a relation clearing its support holds). Reads the
    /// model's mass matrix and bias at the state the torques were driven from, which is what
    /// the simulator's data hold after its step.
    pub fn sample(&mut self, mj: &MujocoWorld, dt: f64, at: f64, free: bool) {
        let Some((qd_before, tau)) = self.last else {
            return;
        };
        self.freed |= free;
        let weighing = free || (self.freed && self.converged_after.is_none());
        if !weighing || self.object.is_none() || dt <= 0.0 {
            return;
        }
        let qdd = (mj.qd() - qd_before) / dt;
        let tau_ext = mj.inverse_dynamics(&qdd) - tau;
        let hand = mj.hand();
        let pose = mj.pose(hand);
        let p = pose.translation.vector;
        let j = mj.jacobian(hand, &p);
        let Some(w) = wrench(&j, &tau_ext) else {
            return;
        };
        let moment = w.fixed_rows::<3>(0).into_owned();
        let force = w.fixed_rows::<3>(3).into_owned();
        let across = force.xy().norm();
        if across > ACROSS_SHARE * force.z.abs() + ACROSS_FLOOR {
            return;
        }
        let accel = (j * qdd).fixed_rows::<3>(3) + mj.bias(hand, &p).fixed_rows::<3>(3);
        let pull = Vector3::new(0.0, 0.0, -GRAVITY) - accel;
        let keep = (-dt / MEMORY).exp();
        if self.weighed_for == 0.0 {
            self.from = at;
        }
        self.gravity_gravity = keep * self.gravity_gravity + pull.norm_squared();
        self.gravity_force = keep * self.gravity_force + force.dot(&pull);
        let a = -cross_matrix(&force) * pose.rotation.to_rotation_matrix().matrix();
        self.lever_normal = self.lever_normal * keep + a.transpose() * a;
        self.lever_rhs = self.lever_rhs * keep + a.transpose() * moment;
        self.weighed_for += dt;
        let steps = (self.weighed_for / dt).round() as usize;
        let slot = steps % SETTLE_WINDOW;
        let mass = self.mass_estimate();
        let before = self.recent[slot];
        self.recent[slot] = mass;
        if self.converged_after.is_none()
            && steps > SETTLE_WINDOW
            && self.weighed_for >= FIRST_USE
            && (mass - before).abs() <= SETTLED_SHARE * mass.abs().max(0.01)
        {
            self.converged_after = Some(self.weighed_for);
        }
    }

    fn mass_estimate(&self) -> f64 {
        if self.gravity_gravity > 0.0 {
            (self.gravity_force / self.gravity_gravity).max(0.0)
        } else {
            0.0
        }
    }

    /// The centre of mass in the hand: the fit, pulled toward the model's in the direction
    /// the moments cannot see.
    fn com_estimate(&self, prior: &Vector3<f64>) -> Vector3<f64> {
        let ridge = 1e-3 * self.lever_normal.trace() / 3.0 + 1e-12;
        let normal = self.lever_normal + Matrix3::identity() * ridge;
        normal
            .cholesky()
            .map(|c| c.solve(&(self.lever_rhs + prior * ridge)))
            .filter(|c| (c - prior).norm() <= COM_TRUST)
            .unwrap_or(*prior)
    }

    /// The load to feed forward: (mass, centre of mass in the hand), once weighed long
    /// enough; before that, `None` (the model's).
    pub fn load(&self) -> Option<(f64, Vector3<f64>)> {
        let (_, _, prior) = self.object.as_ref()?;
        (self.weighed_for >= FIRST_USE).then(|| (self.mass_estimate(), self.com_estimate(prior)))
    }

    /// What the weighing found, for the report (once it has weighed at all).
    pub fn estimate(&self) -> Option<LoadEstimate> {
        let (object, assumed_kg, prior) = self.object.as_ref()?;
        if self.weighed_for <= 0.0 {
            return None;
        }
        let com = self.com_estimate(prior);
        Some(LoadEstimate {
            object: object.clone(),
            assumed_kg: *assumed_kg,
            mass_kg: self.mass_estimate(),
            com_in_hand: [com.x, com.y, com.z],
            from: self.from,
            converged_after: self.converged_after,
            weighed_for: self.weighed_for,
        })
    }
}
