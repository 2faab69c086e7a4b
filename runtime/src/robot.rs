//! What the runtime needs from a robot: limits, body poses, twist Jacobians at points and the
//! bias Ȧq̇. The simulator implements it through MuJoCo; [`crate::panda`] is a pure-Rust
//! Panda for tests and benchmarks.

use nalgebra::{Isometry3, SMatrix, SVector, Vector3};

/// The joint vectors' capacity: arms of up to seven joints. An arm of fewer leaves the slots past
/// its last joint inert ([`JointLimits::leave_inert`]): their Jacobian columns are zero, their
/// limits symmetric about zero and their torque limit zero, so the joint-space RMPs' pushes
/// cancel there, the root solve leaves them at rest, and nothing is ever applied to them.
pub const DOF: usize = 7;
/// A joint-space vector.
pub type Joints = SVector<f64, DOF>;
/// A 6×DOF twist Jacobian (rows ω then v, world axes).
pub type TwistJacobian = SMatrix<f64, 6, DOF>;
/// A 6-vector (ω then v).
pub type Spatial = SVector<f64, 6>;

/// Index of a body of the robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BodyId(pub usize);

/// Joint limits (SI units).
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limits (rad).
    pub position_min: Joints,
    /// Upper position limits (rad).
    pub position_max: Joints,
    /// Velocity limits (rad/s).
    pub velocity: Joints,
    /// Acceleration limits (rad/s²).
    pub acceleration: Joints,
    /// Torque limits (Nm).
    pub torque: Joints,
}

impl JointLimits {
    /// Makes the slots from `joints` on inert (see [`DOF`]).
    pub fn leave_inert(&mut self, joints: usize) {
        for i in joints..DOF {
            self.position_min[i] = -1.0;
            self.position_max[i] = 1.0;
            self.velocity[i] = 1.0;
            self.acceleration[i] = 1.0;
            self.torque[i] = 0.0;
        }
    }
}

/// A task row on a twist's linear part only (zero on ω): `d` for the velocity component
/// dᵀv, the row [`Robot::jacobian_transpose_mul`] pulls back.
pub fn linear_row(d: &Vector3<f64>) -> Spatial {
    Spatial::new(0.0, 0.0, 0.0, d.x, d.y, d.z)
}

/// A robot the runtime can control.
pub trait Robot {
    /// Joint limits.
    fn limits(&self) -> &JointLimits;
    /// The id of a named body, resolved once (not on the hot path).
    fn body(&self, name: &str) -> Option<BodyId>;
    /// Recomputes kinematics for a joint state.
    fn update(&mut self, q: &Joints, qd: &Joints);
    /// World pose of a body after the last `update`.
    fn pose(&self, body: BodyId) -> Isometry3<f64>;
    /// Twist Jacobian of `body` at the world point `point` (rows ω, then v of the body point).
    fn jacobian(&self, body: BodyId, point: &Vector3<f64>) -> TwistJacobian;
    /// Aᵀ·`row` for the twist Jacobian A of `body` at `point`: the joint-space row that a task
    /// row on that point's twist pulls back to. A robot that knows its joint axes can do this
    /// without forming A.
    fn jacobian_transpose_mul(&self, body: BodyId, point: &Vector3<f64>, row: &Spatial) -> Joints {
        self.jacobian(body, point).tr_mul(row)
    }
    /// Adds Aᵀ·`rows[i]` to `out[i]` for several task rows on the twist of one point: what a
    /// leaf's m rows pull back to. A robot that knows its joint axes does them in one pass, with
    /// the rows read where they lie rather than copied into [`Spatial`]s per call.
    fn add_jacobian_transpose_mul(
        &self,
        body: BodyId,
        point: &Vector3<f64>,
        rows: &[[f64; 6]],
        out: &mut [[f64; DOF]],
    ) {
        for (row, out) in rows.iter().zip(out) {
            let pulled = self.jacobian_transpose_mul(body, point, &Spatial::from(*row));
            for (o, p) in out.iter_mut().zip(pulled.iter()) {
                *o += p;
            }
        }
    }
    /// The twist A q̇ of `body` at `point`, at the joint rates of the last `update`.
    fn twist(&self, body: BodyId, point: &Vector3<f64>) -> Spatial;
    /// Ȧq̇ for `body` at the body-fixed point currently at `point`, at the joint rates of
    /// the last `update`.
    fn bias(&self, body: BodyId, point: &Vector3<f64>) -> Spatial;
}
