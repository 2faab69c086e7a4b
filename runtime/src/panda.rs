//! A pure-Rust Franka Emika Panda from Franka's published modified-DH table and limits.
//!
//! Frame i−1 → i is RotX(α)·TransX(a)·TransZ(d)·RotZ(θ); joint i turns about z of frame i.
//! Bodies: `panda_link0` (base) … `panda_link7`, `panda_hand` (flange turned −45° about z,
//! as on the real arm), with the tool centre 0.1034 m along the hand's z.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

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
    /// The joint axes' Plücker coordinates, by component: z_x, z_y, z_z and the moment
    /// m = o × z, each over the seven joints. A task row (w_ω, w_v) on a point p's twist pulls
    /// back to joint i as z_i·(w_ω + p × w_v) + m_i·w_v, so a leaf's J_q rows need no 6×7
    /// Jacobian, and stored this way the seven joints are one vectorised sum of six terms.
    plucker: [[f64; DOF]; 6],
    /// Per body, at the last update: angular velocity ω, and the velocity-product parts of
    /// the angular and origin accelerations (α = J̇_ω q̇, a = J̇_v(o) q̇). Every point's Ȧq̇
    /// follows from them in O(1), so leaves and spheres on a body share one pass.
    motion: [BodyMotion; 9],
}

/// A body's rates from one forward pass: ω, the velocity of its origin, J̇_ω q̇ and J̇_v q̇
/// at its origin.
#[derive(Clone, Copy, Debug, Default)]
struct BodyMotion {
    omega: Vector3<f64>,
    velocity: Vector3<f64>,
    alpha: Vector3<f64>,
    accel: Vector3<f64>,
}

impl BodyMotion {
    /// The rates of a body rigidly attached to this one whose origin sits `r` from ours; the
    /// joint between them (axis `z` through the new origin, rate `qd`) adds its own turn.
    fn child(&self, r: &Vector3<f64>, z: &Vector3<f64>, qd: f64) -> BodyMotion {
        // ω×r serves both the new origin's velocity and its centripetal term ω×(ω×r).
        let swept = self.omega.cross(r);
        BodyMotion {
            omega: self.omega + z * qd,
            velocity: self.velocity + swept,
            alpha: self.alpha + self.omega.cross(z) * qd,
            accel: self.accel + self.alpha.cross(r) + self.omega.cross(&swept),
        }
    }

    /// The velocity of the body-fixed point `r` from the origin: v + ω×r.
    fn point_velocity(&self, r: &Vector3<f64>) -> Vector3<f64> {
        self.velocity + self.omega.cross(r)
    }

    /// Ȧq̇ (linear part) of the body-fixed point `r` from the origin: a + α×r + ω×(ω×r).
    fn point_accel(&self, r: &Vector3<f64>) -> Vector3<f64> {
        self.accel + self.alpha.cross(r) + self.omega.cross(&self.omega.cross(r))
    }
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
            plucker: [[0.0; DOF]; 6],
            motion: [BodyMotion::default(); 9],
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

    /// Body rates outward along the chain: joint i turns body i+1 about the axis through its
    /// origin, which is fixed in body i.
    fn update_motion(&mut self, qd: &Joints) {
        self.motion[0] = BodyMotion::default();
        for i in 0..DOF {
            let r = self.origins[i] - self.poses[i].translation.vector;
            self.motion[i + 1] = self.motion[i].child(&r, &self.axes[i], qd[i]);
        }
        let r = self.poses[8].translation.vector - self.poses[7].translation.vector;
        self.motion[8] = BodyMotion {
            velocity: self.motion[7].point_velocity(&r),
            accel: self.motion[7].point_accel(&r),
            ..self.motion[7]
        };
    }

    /// The last joint whose motion moves `body`.
    fn last_joint(body: BodyId) -> usize {
        body.0.min(DOF)
    }

    /// Aᵀ·`row` over all seven joints, for a task row (w_ω, w_v) on the twist of `point`.
    #[inline]
    fn pulled_back(&self, point: &Vector3<f64>, row: &[f64; 6]) -> [f64; DOF] {
        let [wx, wy, wz, vx, vy, vz] = *row;
        let (px, py, pz) = (point.x, point.y, point.z);
        // z_i·(w_ω + p × w_v) + m_i·w_v, by Plücker component; p × w_v is summed before it is
        // added, as nalgebra's cross product was, so the pullback rounds as it did.
        let weights = [
            wx + (py * vz - pz * vy),
            wy + (pz * vx - px * vz),
            wz + (px * vy - py * vx),
            vx,
            vy,
            vz,
        ];
        let mut out = [0.0; DOF];
        for (component, w) in self.plucker.iter().zip(weights) {
            for (o, c) in out.iter_mut().zip(component) {
                *o += c * w;
            }
        }
        out
    }
}

/// sin and cos of the seven half joint angles, by their Taylor series to x²¹ and x²²: within
/// ±2 rad (Panda's joints span −3.07 to 3.75 rad, so their half angles lie within ±1.88) the
/// first omitted terms are below 4e-16. `f64::sin_cos` makes two library calls with a general
/// argument reduction, about 106 instructions a joint, for an argument that never needs one;
/// and the seven polynomials are independent lanes, so they evaluate as packed vectors. A
/// state with any half angle beyond ±2 rad (far outside the limits) takes std's for all.
fn half_angle_sin_cos(x: &[f64; DOF]) -> ([f64; DOF], [f64; DOF]) {
    if x.iter().any(|v| v.abs() > 2.0) {
        return (x.map(f64::sin), x.map(f64::cos));
    }
    // (-1)^k / (2k+1)! and (-1)^k / (2k)!, highest first for Horner's rule in x².
    const SIN: [f64; 11] = taylor::<11>(1);
    const COS: [f64; 12] = taylor::<12>(0);
    let y = x.map(|v| v * v);
    let horner = |coefficients: &[f64]| {
        let mut acc = [0.0; DOF];
        for a in coefficients {
            for (acc, y) in acc.iter_mut().zip(&y) {
                *acc = *acc * y + a;
            }
        }
        acc
    };
    let (mut sin, cos) = (horner(&SIN), horner(&COS));
    for (s, x) in sin.iter_mut().zip(x) {
        *s *= x;
    }
    (sin, cos)
}

/// The Taylor coefficients (-1)^k / (2k + first)! for k = N-1 down to 0.
const fn taylor<const N: usize>(first: u32) -> [f64; N] {
    let mut out = [0.0; N];
    let mut k = 0;
    let mut factorial = 1.0;
    let mut n = 1;
    while n <= first {
        factorial *= n as f64;
        n += 1;
    }
    while k < N {
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        out[N - 1 - k] = sign / factorial;
        // Advance (2k + first)! to (2k + 2 + first)!.
        factorial *= ((2 * k as u32 + first + 1) * (2 * k as u32 + first + 2)) as f64;
        k += 1;
    }
    out
}

/// r·RotZ(θ) for a rotation r about x (a DH link's RotX(α)), from sin and cos of θ/2: with
/// r = (w, x, 0, 0) the product has four terms, where a general one has sixteen.
fn turned(r: &UnitQuaternion<f64>, s: f64, c: f64) -> UnitQuaternion<f64> {
    debug_assert!(r.j == 0.0 && r.k == 0.0, "a rotation about x");
    let (w, x) = (r.w, r.i);
    UnitQuaternion::new_unchecked(Quaternion::new(w * c, x * c, -x * s, w * s))
}

/// The third column of a unit quaternion's rotation matrix: where it takes z.
fn z_axis(r: &UnitQuaternion<f64>) -> Vector3<f64> {
    let (w, x, y, z) = (r.w, r.i, r.j, r.k);
    Vector3::new(
        2.0 * (x * z + w * y),
        2.0 * (y * z - w * x),
        1.0 - 2.0 * (x * x + y * y),
    )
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
        let (sin, cos) = half_angle_sin_cos(&std::array::from_fn(|i| 0.5 * q[i]));
        for i in 0..DOF {
            // Only RotZ(θ) changes; the rest of the DH transform is precomputed.
            let link = &self.links[i];
            t = Isometry3::from_parts(
                (t.translation.vector + t.rotation * link.translation.vector).into(),
                t.rotation * turned(&link.rotation, sin[i], cos[i]),
            );
            self.poses[i + 1] = t;
            self.axes[i] = z_axis(&t.rotation);
            self.origins[i] = t.translation.vector;
            let moment = self.origins[i].cross(&self.axes[i]);
            for (k, c) in self.axes[i].iter().chain(moment.iter()).enumerate() {
                self.plucker[k][i] = *c;
            }
        }
        self.poses[8] = t * self.hand;
        self.update_motion(qd);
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

    fn jacobian_transpose_mul(&self, body: BodyId, point: &Vector3<f64>, row: &Spatial) -> Joints {
        let mut out = self.pulled_back(point, &row.data.0[0]);
        // Joints beyond the body's do not move it.
        out[Self::last_joint(body)..].fill(0.0);
        Joints::from(out)
    }

    #[inline]
    fn add_jacobian_transpose_mul(
        &self,
        body: BodyId,
        point: &Vector3<f64>,
        rows: &[[f64; 6]],
        out: &mut [[f64; DOF]],
    ) {
        let moved = Self::last_joint(body);
        for (row, out) in rows.iter().zip(out) {
            let pulled = self.pulled_back(point, row);
            for (o, p) in out[..moved].iter_mut().zip(&pulled) {
                *o += p;
            }
        }
    }

    fn twist(&self, body: BodyId, point: &Vector3<f64>) -> Spatial {
        let m = &self.motion[body.0];
        let v = m.point_velocity(&(point - self.poses[body.0].translation.vector));
        Spatial::new(m.omega.x, m.omega.y, m.omega.z, v.x, v.y, v.z)
    }

    fn bias(&self, body: BodyId, point: &Vector3<f64>) -> Spatial {
        let m = &self.motion[body.0];
        let r = point - self.poses[body.0].translation.vector;
        let mut out = Spatial::zeros();
        out.fixed_rows_mut::<3>(0).copy_from(&m.alpha);
        out.fixed_rows_mut::<3>(3).copy_from(&m.point_accel(&r));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::half_angle_sin_cos;

    #[test]
    fn half_angle_sin_cos_agrees_with_std_within_and_beyond_the_joint_range() {
        for i in -40_000..=40_000 {
            let x = f64::from(i) * 1e-4;
            // Each lane on its own: the third lane pushes the set beyond ±2 rad at |x| > 2.
            let (sin, cos) = half_angle_sin_cos(&[0.1, -1.5, x, 1.8, 0.0, -0.3, 1.0]);
            let ((s, c), (s_std, c_std)) = ((sin[2], cos[2]), x.sin_cos());
            assert!(
                (s - s_std).abs() < 1e-15 && (c - c_std).abs() < 1e-15,
                "at {x}: sin {s} vs {s_std}, cos {c} vs {c_std}"
            );
        }
    }
}
