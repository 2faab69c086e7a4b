//! Any serial arm of revolute joints as a model and its data, split as in Pinocchio and
//! MuJoCo: a [`ChainModel`] (links, their placements, joint axes and anchors, limits) is built
//! once from a description — the simulator's compiled model, or a table — and never changes;
//! a [`ChainData`] is the workspace one update fills (poses, axes, Plücker coordinates and
//! body rates). [`Chain`] pairs them as a [`Robot`].
//!
//! A link's pose follows MuJoCo's rule (`mj_kinematics`): the parent's pose, then the link's
//! fixed placement, then a turn by q − q_ref about the joint's axis through its anchor. So a
//! chain read from a compiled model reproduces MuJoCo's own kinematics, and a twist Jacobian
//! column is (z, z × (p − a)) for the axis z through the anchor a.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

use crate::robot::{BodyId, DOF, JointLimits, Joints, Robot, Spatial, TwistJacobian};

/// A joint as a description gives it, in its link's own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HingeSpec {
    /// The axis (need not be unit; it is normalised).
    pub axis: Vector3<f64>,
    /// A point on the axis.
    pub anchor: Vector3<f64>,
    /// The joint value at which the link sits at its placement (MuJoCo's `qpos0`).
    pub reference: f64,
}

/// A link as a description gives it.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkSpec {
    /// Its name, by which relations and spheres refer to it.
    pub name: String,
    /// The link it hangs from (an index earlier in the list); `None` for the base, whose
    /// placement is then its pose in the world (the arm's mount).
    pub parent: Option<usize>,
    /// Its frame in the parent's at the reference posture.
    pub placement: Isometry3<f64>,
    /// The joint that turns it relative to its parent; `None` for a link fixed to its parent.
    pub hinge: Option<HingeSpec>,
}

/// Why links do not make a chain the controller can drive.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum ChainError {
    /// A link's parent is not listed before it.
    #[error("link `{0}` hangs from a link not listed before it")]
    Order(String),
    /// The chain has no base, or two.
    #[error("a chain has exactly one base link (one without a parent); this one has {0}")]
    Bases(usize),
    /// The joints are not all on one path from the base.
    #[error(
        "joint of link `{0}` is not downstream of the previous joint: a serial arm's joints lie on one path from its base"
    )]
    NotSerial(String),
    /// Not as many joints as the controller drives.
    #[error("the chain has {0} joints; the controller drives arms of 6 to {DOF}")]
    JointCount(usize),
    /// A joint axis of zero length.
    #[error("joint of link `{0}` has a zero axis")]
    ZeroAxis(String),
    /// A number that is not finite.
    #[error("link `{0}` has a non-finite placement or joint")]
    NotFinite(String),
}

/// The immutable part: what the chain is.
#[derive(Clone, Debug)]
pub struct ChainModel {
    names: Vec<String>,
    parent: Vec<Option<usize>>,
    placement: Vec<Isometry3<f64>>,
    /// Per link, the index of the joint that turns it.
    joint: Vec<Option<usize>>,
    /// Per joint: unit axis and anchor in its link's frame, and the reference value.
    axis: [Vector3<f64>; DOF],
    anchor: [Vector3<f64>; DOF],
    /// Per joint, its link's placement rotation times the pure quaternion of its axis, and the
    /// axis in the parent's frame: the link's rotation relative to its parent at angle θ is
    /// then cos(θ/2)·placement + sin(θ/2)·swing, 8 products where composing the placement
    /// with the turn takes 16, and the axis needs no rotation of its own.
    swing: [Quaternion<f64>; DOF],
    axis_in_parent: [Vector3<f64>; DOF],
    /// Per joint, whether its anchor is off its link's origin. Most models put every joint at
    /// its link's origin, and the step skips the two offsets then.
    offset: [bool; DOF],
    reference: [f64; DOF],
    /// Per link, how many joints (a prefix of the joint order) move it.
    moved_by: Vec<usize>,
    /// How many joints the arm has (the slots past them are inert).
    joints: usize,
    limits: JointLimits,
}

impl ChainModel {
    /// Checks a description and builds the model. Joints are numbered in link order.
    pub fn new(links: &[LinkSpec], limits: JointLimits) -> Result<ChainModel, ChainError> {
        let bases = links.iter().filter(|l| l.parent.is_none()).count();
        if bases != 1 || links.first().is_some_and(|l| l.parent.is_some()) {
            return Err(ChainError::Bases(bases));
        }
        let mut joint = Vec::with_capacity(links.len());
        let mut moved_by: Vec<usize> = Vec::with_capacity(links.len());
        let mut hinges = Vec::new();
        for (i, link) in links.iter().enumerate() {
            let finite = link
                .placement
                .translation
                .vector
                .iter()
                .all(|v| v.is_finite())
                && link.placement.rotation.coords.iter().all(|v| v.is_finite())
                && link.hinge.is_none_or(|h| {
                    h.axis.iter().chain(h.anchor.iter()).all(|v| v.is_finite())
                        && h.reference.is_finite()
                });
            if !finite {
                return Err(ChainError::NotFinite(link.name.clone()));
            }
            let upstream = match link.parent {
                Some(p) if p >= i => return Err(ChainError::Order(link.name.clone())),
                Some(p) => moved_by[p],
                None => 0,
            };
            match link.hinge {
                Some(h) => {
                    // Serial: every joint so far is upstream of this one.
                    if upstream != hinges.len() {
                        return Err(ChainError::NotSerial(link.name.clone()));
                    }
                    if h.axis.norm() < 1e-12 {
                        return Err(ChainError::ZeroAxis(link.name.clone()));
                    }
                    joint.push(Some(hinges.len()));
                    hinges.push(h);
                    moved_by.push(upstream + 1);
                }
                None => {
                    joint.push(None);
                    moved_by.push(upstream);
                }
            }
        }
        let joints = hinges.len();
        if !(6..=DOF).contains(&joints) {
            return Err(ChainError::JointCount(joints));
        }
        // The slots past the last joint: no axis, so no Jacobian column.
        let hinge = |j: usize| {
            hinges.get(j).copied().unwrap_or(HingeSpec {
                axis: Vector3::zeros(),
                anchor: Vector3::zeros(),
                reference: 0.0,
            })
        };
        let mut limits = limits;
        limits.leave_inert(joints);
        // The link each joint turns, by joint.
        let jointed: Vec<usize> = (0..links.len()).filter(|&b| joint[b].is_some()).collect();
        Ok(ChainModel {
            names: links.iter().map(|l| l.name.clone()).collect(),
            parent: links.iter().map(|l| l.parent).collect(),
            placement: links.iter().map(|l| l.placement).collect(),
            joint,
            axis: std::array::from_fn(|j| hinge(j).axis.try_normalize(0.0).unwrap_or_default()),
            anchor: std::array::from_fn(|j| hinge(j).anchor),
            offset: std::array::from_fn(|j| hinge(j).anchor != Vector3::zeros()),
            swing: std::array::from_fn(|j| {
                let axis = hinge(j).axis.try_normalize(0.0).unwrap_or_default();
                let link = jointed
                    .get(j)
                    .map_or(UnitQuaternion::identity(), |&b| links[b].placement.rotation);
                link.quaternion() * Quaternion::from_imag(axis)
            }),
            axis_in_parent: std::array::from_fn(|j| {
                let axis = hinge(j).axis.try_normalize(0.0).unwrap_or_default();
                jointed
                    .get(j)
                    .map_or(Vector3::zeros(), |&b| links[b].placement.rotation * axis)
            }),
            reference: std::array::from_fn(|j| hinge(j).reference),
            joints,
            moved_by,
            limits,
        })
    }

    /// The links' names, indexed by [`BodyId`].
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The link named `name`.
    pub fn link(&self, name: &str) -> Option<BodyId> {
        self.names.iter().position(|n| n == name).map(BodyId)
    }

    /// Joint limits.
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }

    /// How many joints the arm has.
    pub fn joints(&self) -> usize {
        self.joints
    }

    /// A fresh workspace for this model.
    pub fn data(&self) -> ChainData {
        let links = self.names.len();
        ChainData {
            poses: vec![Isometry3::identity(); links],
            axes: [Vector3::z(); DOF],
            origins: [Vector3::zeros(); DOF],
            plucker: [[0.0; DOF]; 6],
            motion: vec![BodyMotion::default(); links],
        }
    }

    /// Forward kinematics and rates into `data` for the joint state (q, q̇).
    pub fn update(&self, data: &mut ChainData, q: &Joints, qd: &Joints) {
        let half: [f64; DOF] = std::array::from_fn(|j| 0.5 * (q[j] - self.reference[j]));
        let (sin, cos) = half_angle_sin_cos(&half);
        for b in 0..self.names.len() {
            let parent = self.parent[b].map_or_else(Isometry3::identity, |p| data.poses[p]);
            data.poses[b] = match self.joint[b] {
                None => parent * self.placement[b],
                Some(j) if !self.offset[j] => {
                    let place = &self.placement[b];
                    let origin =
                        parent.translation.vector + parent.rotation * place.translation.vector;
                    let z = parent.rotation * self.axis_in_parent[j];
                    data.place_axis(j, origin, z);
                    let local = place.rotation.quaternion() * cos[j] + self.swing[j] * sin[j];
                    Isometry3::from_parts(
                        Translation3::from(origin),
                        parent.rotation * UnitQuaternion::new_unchecked(local),
                    )
                }
                Some(j) => {
                    let fixed = parent * self.placement[b];
                    let (axis, anchor) = (&self.axis[j], &self.anchor[j]);
                    let turn = UnitQuaternion::new_unchecked(Quaternion::new(
                        cos[j],
                        axis.x * sin[j],
                        axis.y * sin[j],
                        axis.z * sin[j],
                    ));
                    let origin = if self.offset[j] {
                        fixed.transform_point(&(*anchor).into()).coords
                    } else {
                        fixed.translation.vector
                    };
                    let z = fixed.rotation * axis;
                    data.place_axis(j, origin, z);
                    let rotation = fixed.rotation * turn;
                    let at = if self.offset[j] {
                        origin - rotation * anchor
                    } else {
                        origin
                    };
                    Isometry3::from_parts(Translation3::from(at), rotation)
                }
            };
        }
        self.update_motion(data, qd);
    }

    /// Body rates outward along the chain: a link's origin moves rigidly with its parent up to
    /// its joint's anchor, the joint adds its turn there, and the link's origin follows.
    fn update_motion(&self, data: &mut ChainData, qd: &Joints) {
        for b in 0..self.names.len() {
            let Some(p) = self.parent[b] else {
                data.motion[b] = BodyMotion::default();
                continue;
            };
            let from = data.poses[p].translation.vector;
            let here = data.poses[b].translation.vector;
            data.motion[b] = match self.joint[b] {
                None => data.motion[p].shifted(&(here - from)),
                Some(j) if self.offset[j] => {
                    let anchor = data.origins[j];
                    data.motion[p]
                        .shifted(&(anchor - from))
                        .turned(&data.axes[j], qd[j])
                        .shifted(&(here - anchor))
                }
                Some(j) => data.motion[p]
                    .shifted(&(here - from))
                    .turned(&data.axes[j], qd[j]),
            };
        }
    }
}

/// What changes each step: the chain's state after the last update.
#[derive(Clone, Debug)]
pub struct ChainData {
    /// World poses of the links.
    poses: Vec<Isometry3<f64>>,
    /// World joint axes z_j and anchors a_j.
    axes: [Vector3<f64>; DOF],
    origins: [Vector3<f64>; DOF],
    /// The joint axes' Plücker coordinates, by component: z_x, z_y, z_z and the moment
    /// m = a × z, each over the joints. A task row (w_ω, w_v) on a point p's twist pulls back
    /// to joint j as z_j·(w_ω + p × w_v) + m_j·w_v, so a leaf's J_q rows need no 6×n
    /// Jacobian, and stored this way the joints are one vectorised sum of six terms.
    plucker: [[f64; DOF]; 6],
    /// Per link: ω, its origin's velocity, and the velocity-product parts of the angular and
    /// origin accelerations (J̇_ω q̇, J̇_v q̇). Every point's Ȧq̇ follows in O(1), so leaves and
    /// spheres on a link share one pass.
    motion: Vec<BodyMotion>,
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
    /// The rates at the point `r` from the origin, rigidly attached.
    fn shifted(&self, r: &Vector3<f64>) -> BodyMotion {
        BodyMotion {
            velocity: self.point_velocity(r),
            accel: self.point_accel(r),
            ..*self
        }
    }

    /// The rates of a frame turning at `qd` about the axis `z` through this origin: ż = ω × z
    /// gives the joint's contribution to J̇_ω q̇.
    fn turned(&self, z: &Vector3<f64>, qd: f64) -> BodyMotion {
        BodyMotion {
            omega: self.omega + z * qd,
            alpha: self.alpha + self.omega.cross(z) * qd,
            ..*self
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

impl ChainData {
    /// Records joint `j`'s world axis `z` through `origin`, and its Plücker coordinates.
    fn place_axis(&mut self, j: usize, origin: Vector3<f64>, z: Vector3<f64>) {
        self.axes[j] = z;
        self.origins[j] = origin;
        let moment = origin.cross(&z);
        for (k, c) in z.iter().chain(moment.iter()).enumerate() {
            self.plucker[k][j] = *c;
        }
    }

    /// Aᵀ·`row` over all joints, for a task row (w_ω, w_v) on the twist of `point`.
    #[inline]
    fn pulled_back(&self, point: &Vector3<f64>, row: &[f64; 6]) -> [f64; DOF] {
        let [wx, wy, wz, vx, vy, vz] = *row;
        let (px, py, pz) = (point.x, point.y, point.z);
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

/// A chain's model and one workspace: the [`Robot`] the controller drives.
#[derive(Clone, Debug)]
pub struct Chain {
    model: std::sync::Arc<ChainModel>,
    data: ChainData,
}

impl Chain {
    /// A chain at the reference posture (all joints at their reference), at rest.
    pub fn new(model: std::sync::Arc<ChainModel>) -> Chain {
        let mut data = model.data();
        let reference = Joints::from(model.reference);
        model.update(&mut data, &reference, &Joints::zeros());
        Chain { model, data }
    }

    /// The model.
    pub fn model(&self) -> &ChainModel {
        &self.model
    }
}

impl Robot for Chain {
    fn limits(&self) -> &JointLimits {
        &self.model.limits
    }

    fn body(&self, name: &str) -> Option<BodyId> {
        self.model.link(name)
    }

    fn update(&mut self, q: &Joints, qd: &Joints) {
        self.model.update(&mut self.data, q, qd);
    }

    fn pose(&self, body: BodyId) -> Isometry3<f64> {
        self.data.poses[body.0]
    }

    fn jacobian(&self, body: BodyId, point: &Vector3<f64>) -> TwistJacobian {
        let mut j = TwistJacobian::zeros();
        for i in 0..self.model.moved_by[body.0] {
            let z = self.data.axes[i];
            let v = z.cross(&(point - self.data.origins[i]));
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&z);
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&v);
        }
        j
    }

    fn jacobian_transpose_mul(&self, body: BodyId, point: &Vector3<f64>, row: &Spatial) -> Joints {
        let mut out = self.data.pulled_back(point, &row.data.0[0]);
        // Joints downstream of the body do not move it.
        out[self.model.moved_by[body.0]..].fill(0.0);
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
        let moved = self.model.moved_by[body.0];
        for (row, out) in rows.iter().zip(out) {
            let pulled = self.data.pulled_back(point, row);
            for (o, p) in out[..moved].iter_mut().zip(&pulled) {
                *o += p;
            }
        }
    }

    fn twist(&self, body: BodyId, point: &Vector3<f64>) -> Spatial {
        let m = &self.data.motion[body.0];
        let v = m.point_velocity(&(point - self.data.poses[body.0].translation.vector));
        Spatial::new(m.omega.x, m.omega.y, m.omega.z, v.x, v.y, v.z)
    }

    fn bias(&self, body: BodyId, point: &Vector3<f64>) -> Spatial {
        let m = &self.data.motion[body.0];
        let r = point - self.data.poses[body.0].translation.vector;
        let mut out = Spatial::zeros();
        out.fixed_rows_mut::<3>(0).copy_from(&m.alpha);
        out.fixed_rows_mut::<3>(3).copy_from(&m.point_accel(&r));
        out
    }
}

/// sin and cos of the half joint angles, by their Taylor series to x²¹ and x²²: within ±2 rad
/// (a joint within ±4 rad of its reference) the first omitted terms are below 4e-16.
/// `f64::sin_cos` makes two library calls with a general argument reduction, about 106
/// instructions a joint, for an argument that rarely needs one; and the polynomials are
/// independent lanes, so they evaluate as packed vectors. A state with any half angle beyond
/// ±2 rad (a continuous joint turned far) takes std's for all.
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
