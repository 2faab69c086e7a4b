//! A pure-Rust Franka Emika Panda from Franka's published modified-DH table and limits.
//!
//! Frame i−1 → i is RotX(α)·TransX(a)·TransZ(d)·RotZ(θ); joint i turns about z of frame i.
//! Bodies: `panda_link0` (base) … `panda_link7`, `panda_hand` (flange turned −45° about z,
//! as on the real arm), with the tool centre 0.1034 m along the hand's z.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::robot::{BodyId, DOF, JointLimits, Joints, Robot, Spatial, TwistJacobian};

/// (a, d, α) of joints 1..7 and the flange (Franka's modified-DH table).
pub const DH: [(f64, f64, f64); 8] = [
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -std::f64::consts::FRAC_PI_2),
    (0.0, 0.316, std::f64::consts::FRAC_PI_2),
    (0.0825, 0.0, std::f64::consts::FRAC_PI_2),
    (-0.0825, 0.384, -std::f64::consts::FRAC_PI_2),
    (0.0, 0.0, std::f64::consts::FRAC_PI_2),
    (0.088, 0.0, std::f64::consts::FRAC_PI_2),
    (0.0, 0.107, 0.0),
];

/// The home configuration.
pub const HOME: [f64; DOF] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// Distance from the hand frame to the tool centre between the fingertips (m).
pub const TCP_OFFSET: f64 = 0.1034;

/// Body names, indexed by [`BodyId`].
pub const BODIES: [&str; 9] = [
    "panda_link0",
    "panda_link1",
    "panda_link2",
    "panda_link3",
    "panda_link4",
    "panda_link5",
    "panda_link6",
    "panda_link7",
    "panda_hand",
];

/// Franka's published limits.
pub fn limits() -> JointLimits {
    JointLimits {
        position_min: Joints::from([
            -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973,
        ]),
        position_max: Joints::from([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]),
        velocity: Joints::from([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]),
        acceleration: Joints::from([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]),
        torque: Joints::from([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]),
    }
}

/// The kinematic Panda.
#[derive(Clone, Debug)]
pub struct Panda {
    limits: JointLimits,
    /// RotX(α)·TransX(a)·TransZ(d) of each joint (constant), and the fixed flange-to-hand transform.
    links: [Isometry3<f64>; DOF],
    hand: Isometry3<f64>,
    /// World poses of bodies 0..=8.
    poses: [Isometry3<f64>; 9],
    /// Joint axes z_i (world) and origins o_i of joints 1..7 (index 0..6).
    axes: [Vector3<f64>; DOF],
    origins: [Vector3<f64>; DOF],
    qd: Joints,
}

impl Default for Panda {
    fn default() -> Self {
        Self::new()
    }
}

impl Panda {
    /// A Panda at home, at rest, base at the world origin.
    pub fn new() -> Self {
        let links = std::array::from_fn(|i| {
            let (a, d, alpha) = DH[i];
            dh(a, d, alpha, 0.0)
        });
        let (a, d, alpha) = DH[7];
        let hand = dh(a, d, alpha, 0.0)
            * UnitQuaternion::from_scaled_axis(Vector3::z() * -std::f64::consts::FRAC_PI_4);
        let mut p = Panda {
            limits: limits(),
            links,
            hand,
            poses: [Isometry3::identity(); 9],
            axes: [Vector3::z(); DOF],
            origins: [Vector3::zeros(); DOF],
            qd: Joints::zeros(),
        };
        p.update(&Joints::from(HOME), &Joints::zeros());
        p
    }

    /// Body index of the tool-carrying hand.
    pub const HAND: BodyId = BodyId(8);

    /// The tool centre point in the world after the last update.
    pub fn tcp(&self) -> Vector3<f64> {
        self.poses[8]
            .transform_point(&nalgebra::Point3::new(0.0, 0.0, TCP_OFFSET))
            .coords
    }

    /// The flange pose (frame 8 before the hand's −45° turn).
    pub fn flange(&self) -> Isometry3<f64> {
        self.poses[8] * UnitQuaternion::from_scaled_axis(Vector3::z() * std::f64::consts::FRAC_PI_4)
    }

    /// The last joint whose motion moves `body`.
    fn last_joint(body: BodyId) -> usize {
        body.0.min(DOF)
    }
}

fn dh(a: f64, d: f64, alpha: f64, theta: f64) -> Isometry3<f64> {
    let rx = UnitQuaternion::from_scaled_axis(Vector3::x() * alpha);
    let rz = UnitQuaternion::from_scaled_axis(Vector3::z() * theta);
    Isometry3::from_parts(Translation3::identity(), rx)
        * Isometry3::from_parts(Translation3::new(a, 0.0, d), UnitQuaternion::identity())
        * Isometry3::from_parts(Translation3::identity(), rz)
}

impl Robot for Panda {
    fn limits(&self) -> &JointLimits {
        &self.limits
    }

    fn body(&self, name: &str) -> Option<BodyId> {
        BODIES.iter().position(|b| *b == name).map(BodyId)
    }

    fn update(&mut self, q: &Joints, qd: &Joints) {
        let mut t = Isometry3::identity();
        self.poses[0] = t;
        for i in 0..DOF {
            // Only RotZ(θ) changes; the rest of the DH transform is precomputed.
            let (s, c) = (0.5 * q[i]).sin_cos();
            let turn = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(c, 0.0, 0.0, s));
            t = t * self.links[i] * turn;
            self.poses[i + 1] = t;
            self.axes[i] = t.rotation * Vector3::z();
            self.origins[i] = t.translation.vector;
        }
        self.poses[8] = t * self.hand;
        self.qd = *qd;
    }

    fn pose(&self, body: BodyId) -> Isometry3<f64> {
        self.poses[body.0]
    }

    fn jacobian(&self, body: BodyId, point: &Vector3<f64>) -> TwistJacobian {
        let mut j = TwistJacobian::zeros();
        for i in 0..Self::last_joint(body) {
            let z = self.axes[i];
            let v = z.cross(&(point - self.origins[i]));
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&z);
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&v);
        }
        j
    }

    fn bias(&self, body: BodyId, point: &Vector3<f64>) -> Spatial {
        let n = Self::last_joint(body);
        // Velocity of the body point.
        let mut point_velocity = Vector3::zeros();
        for i in 0..n {
            point_velocity += self.axes[i].cross(&(point - self.origins[i])) * self.qd[i];
        }
        let mut out = Spatial::zeros();
        // Running sums over the joints before i: ω = Σ q̇_k z_k (the angular velocity of the link
        // carrying joint i's axis) and c = Σ q̇_k z_k × o_k, so that ȯ_i = ω × o_i − c in O(1).
        let mut omega = Vector3::zeros();
        let mut moment = Vector3::zeros();
        for i in 0..n {
            let (z, o) = (self.axes[i], self.origins[i]);
            let origin_velocity = omega.cross(&o) - moment;
            let z_dot = omega.cross(&z);
            let v_dot = z_dot.cross(&(point - o)) + z.cross(&(point_velocity - origin_velocity));
            out.fixed_rows_mut::<3>(0).axpy(self.qd[i], &z_dot, 1.0);
            out.fixed_rows_mut::<3>(3).axpy(self.qd[i], &v_dot, 1.0);
            omega += z * self.qd[i];
            moment += z.cross(&o) * self.qd[i];
        }
        out
    }
}
