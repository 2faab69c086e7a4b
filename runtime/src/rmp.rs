//! Riemannian Motion Policies in natural form (f, M) and the robot-side leaves.
//!
//! Task-space policies work on up to six coordinates in fixed-size buffers; joint-space
//! leaves add straight into the root. Nothing here allocates.

use nalgebra::{SMatrix, SVector};

use crate::robot::{DOF, JointLimits, Joints};

/// Task-space vector (rows beyond the leaf's dimension are zero).
pub type TaskVector = SVector<f64, 6>;
/// Task-space metric.
pub type TaskMetric = SMatrix<f64, 6, 6>;
/// Joint-space metric.
pub type JointMetric = SMatrix<f64, DOF, DOF>;

/// The accumulated root: M_q = Σ JᵀMJ and f_q = Σ Jᵀ(f − M b).
///
/// M_q is symmetric, so only its lower triangle (diagonal included) is accumulated: every
/// pulled row costs 28 products instead of 49. [`Root::metric`] mirrors it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Root {
    /// M_q's lower triangle; the entries above the diagonal are not kept.
    lower: JointMetric,
    /// f_q.
    pub force: Joints,
}

impl Root {
    /// Clears for the next step.
    pub fn clear(&mut self) {
        // Whole-value stores: `fill` went through nalgebra's element iterators, ~1.2k
        // instructions for 56 zeros.
        *self = Root::default();
    }

    /// M_q, whole.
    pub fn metric(&self) -> JointMetric {
        let mut m = self.lower;
        m.fill_upper_triangle_with_lower_triangle();
        m
    }

    /// M_q's lower triangle (diagonal included), which is all a Cholesky factorisation reads;
    /// above the diagonal it holds zeros.
    pub fn metric_lower(&self) -> &JointMetric {
        &self.lower
    }

    /// Adds `w` to M_q's diagonal entry `i` and `g` to f_q's: a joint-space leaf.
    pub fn add_joint(&mut self, i: usize, w: f64, g: f64) {
        self.lower[(i, i)] += w;
        self.force[i] += g;
    }

    /// Pulls one task coordinate with a diagonal metric back: its row of J_q (as a column
    /// `j`), weight `w` and `g` = f − w·b. Rows of a diagonal metric are independent, so a
    /// leaf's JᵀMJ is a sum of these rank-one terms and needs no m×m product.
    pub fn add_row(&mut self, j: &Joints, w: f64, g: f64) {
        for c in 0..DOF {
            let wj = w * j[c];
            for r in c..DOF {
                self.lower[(r, c)] += wj * j[r];
            }
        }
        self.force.axpy(g, j, 1.0);
    }

    /// Pulls a task-space RMP (f, M) with Jacobian `j` (m×7 padded to 6) and bias `b` back.
    pub fn pull(
        &mut self,
        j: &SMatrix<f64, 6, DOF>,
        b: &TaskVector,
        f: &TaskVector,
        m: &TaskMetric,
    ) {
        let mj = m * j;
        self.lower += (j.transpose() * mj).lower_triangle();
        self.force += j.transpose() * (f - m * b);
    }
}

/// Attractor for an equality relation: ẍ_d = −k·x·min(1, r₀/|x|) − d·ẋ − kᵢ·∫x (a PD term whose
/// gain saturates beyond `saturation`, and an integral of the residual), metric w(x)·I with w
/// rising from `w_min` far away to `w_max` near the target (Gaussian of width `sigma`).
///
/// The integral is what removes the steady error a constant disturbance leaves (a held load
/// heavier than the model's, a push that lasts): the PD term alone balances it with a residual
/// of disturbance/k, 5 mm for 50 g too many in the hand. It acts on the relation's own
/// coordinates only, so the freedoms a relation leaves open stay free, and it leaves the
/// metric alone. Its anti-windup is threefold: it integrates only within `saturation` of the
/// target, only once the PD term has come to rest short of it (|ẋ| below |x|/[`SETTLED`]: a
/// residual still closing under the PD term would only make the integral overshoot), and its
/// push is never larger than a share of the attractor's own saturated pull, k·r₀
/// ([`INTEGRAL_SHARE`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attractor {
    /// Stiffness k (1/s²).
    pub gain: f64,
    /// Damping d (1/s).
    pub damping: f64,
    /// r₀: residual norm beyond which the pull stops growing (m or rad).
    pub saturation: f64,
    /// Metric weight near the target.
    pub w_max: f64,
    /// Metric weight far from the target.
    pub w_min: f64,
    /// Width of the weight's rise (m or rad).
    pub sigma: f64,
    /// Integral gain kᵢ (1/s³); zero turns the integral off.
    pub integral_gain: f64,
}

impl Default for Attractor {
    fn default() -> Self {
        Attractor {
            gain: 40.0,
            damping: 2.0 * 40f64.sqrt(),
            saturation: 0.05,
            w_max: 10.0,
            w_min: 1.0,
            sigma: 0.05,
            integral_gain: INTEGRAL_GAIN,
        }
    }
}

/// kᵢ of the default attractor (1/s³). With k = 40 and d = 2√40 the closed loop
/// s³ + d s² + k s + kᵢ is stable for kᵢ < d·k ≈ 506; 40 puts the integral's pole near 1 rad/s,
/// slow beside the PD's, so the integral removes a steady error in about a second without
/// changing how a relation is approached.
pub const INTEGRAL_GAIN: f64 = 40.0;

/// The integral's push is at most this share of the attractor's saturated pull, k·r₀: it is
/// there for what the model leaves out (joint friction, a load weighed a few per cent off),
/// and a relation a contact blocks (a wiping stroke pressed into its table) winds it up to
/// this bound. At the whole pull, 2 m/s², that pressed the Kinova3's sponge hard enough to
/// tilt it off `flat`.
pub const INTEGRAL_SHARE: f64 = 0.1;

/// The integral grows only while the residual closes slower than by itself in this many
/// seconds, that is, while it is stuck: the PD term closes a residual at about √k ≈ 6 per
/// second and a door dragging on its hinge at one or two, and an integral grown during either
/// only overshot (a door pulled 2 mm past its state). Once grown it stays while the residual
/// closes, so the correction it makes is kept.
pub const SETTLED: f64 = 2.0;

impl Attractor {
    /// Advances the residual's integral `sum` by one period `dt` at residual `x` and rate `xd`,
    /// with the anti-windup described on [`Attractor`].
    pub fn integrate(&self, sum: &mut TaskVector, x: &TaskVector, xd: &TaskVector, dt: f64) {
        let norm = x.norm();
        if self.integral_gain <= 0.0 || norm > self.saturation || xd.norm() * SETTLED > norm {
            return;
        }
        *sum += x * dt;
        let push = sum.norm() * self.integral_gain;
        let bound = self.gain * self.saturation * INTEGRAL_SHARE;
        if push > bound {
            *sum *= bound / push;
        }
    }

    /// The integral's share of ẍ_d, −kᵢ·∫x.
    pub fn integral_accel(&self, sum: &TaskVector) -> TaskVector {
        -sum * self.integral_gain
    }

    /// (f, w): the metric is w·I on the leaf's coordinates, so its scalar is all a pullback
    /// needs. Coordinates beyond the leaf's dimension are zero in `x` and `xd`, hence in f.
    pub fn natural(&self, x: &TaskVector, xd: &TaskVector) -> (TaskVector, f64) {
        let norm = x.norm();
        let scale = if norm > self.saturation {
            self.saturation / norm
        } else {
            1.0
        };
        let accel = -x * (self.gain * scale) - xd * self.damping;
        let w = self.w_min
            + (self.w_max - self.w_min) * (-norm * norm / (2.0 * self.sigma * self.sigma)).exp();
        (accel * w, w)
    }
}

/// Barrier for a margin x ≥ 0. On the feasible side it is active only within `activation` of
/// the boundary and while approaching: metric w·e^(−x/ℓ), pushing with k·e^(−x/ℓ). Where the
/// margin is violated (x < 0, e.g. a clearance not reached yet) it recovers like a saturating
/// PD toward the boundary, ẍ = k_r·min(−x, r₀) − d·ẋ, so a large violation does not command a
/// violent push.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Barrier {
    /// Push gain k (m/s² or rad/s²).
    pub gain: f64,
    /// Damping while active (1/s).
    pub damping: f64,
    /// Length scale ℓ (m or rad).
    pub length: f64,
    /// Margin below which it activates.
    pub activation: f64,
    /// Metric scale w.
    pub weight: f64,
    /// Recovery stiffness k_r where violated (1/s²).
    pub recovery_gain: f64,
    /// r₀: violation beyond which the recovery pull stops growing.
    pub recovery_saturation: f64,
}

impl Default for Barrier {
    fn default() -> Self {
        Barrier {
            gain: 20.0,
            damping: 10.0,
            length: 0.02,
            activation: 0.05,
            weight: 20.0,
            recovery_gain: 400.0,
            recovery_saturation: 0.005,
        }
    }
}

impl Barrier {
    /// (f, M) on one margin coordinate; zero when inactive.
    pub fn policy(&self, x: f64, xd: f64) -> (f64, f64) {
        if x > self.activation || (x >= 0.0 && xd >= 0.0) {
            return (0.0, 0.0);
        }
        if x < 0.0 {
            let accel = self.recovery_gain * (-x).min(self.recovery_saturation) - self.damping * xd;
            return (self.weight * accel, self.weight);
        }
        let s = (-x / self.length).exp();
        let w = self.weight * s;
        let accel = self.gain * s - self.damping * xd.min(0.0);
        (w * accel, w)
    }
}

/// Robot-side leaves with their documented defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotLeaves {
    /// Joint-limit barrier on q − q_min and q_max − q (rad).
    pub joint_limits: Barrier,
    /// Joint damping: metric `damping_weight`, ẍ = −`damping`·q̇.
    pub damping: f64,
    /// Weight of the damping leaf.
    pub damping_weight: f64,
    /// Posture target (rad); `None` disables the leaf.
    pub posture: Option<Joints>,
    /// Posture stiffness (1/s²); damped critically.
    pub posture_gain: f64,
    /// Posture weight (small: it only uses what relations leave free).
    pub posture_weight: f64,
    /// Fraction of the velocity limit where the velocity cap starts braking.
    pub velocity_cap: f64,
    /// Weight of the velocity cap at the limit.
    pub velocity_weight: f64,
}

impl Default for RobotLeaves {
    fn default() -> Self {
        RobotLeaves {
            joint_limits: Barrier {
                gain: 20.0,
                damping: 10.0,
                length: 0.05,
                activation: 0.2,
                weight: 10.0,
                recovery_gain: 40.0,
                recovery_saturation: 0.05,
            },
            damping: 2.0,
            damping_weight: 0.05,
            posture: None,
            posture_gain: 4.0,
            posture_weight: 0.002,
            velocity_cap: 0.8,
            velocity_weight: 10.0,
        }
    }
}

impl RobotLeaves {
    /// Adds the joint-space leaves to the root.
    pub fn pull(&self, limits: &JointLimits, q: &Joints, qd: &Joints, root: &mut Root) {
        for i in 0..DOF {
            let (lo, hi) = (q[i] - limits.position_min[i], limits.position_max[i] - q[i]);
            let (f_lo, w_lo) = self.joint_limits.policy(lo, qd[i]);
            let (f_hi, w_hi) = self.joint_limits.policy(hi, -qd[i]);
            let (f_damp, w_damp) = (
                -self.damping_weight * self.damping * qd[i],
                self.damping_weight,
            );
            let ratio = qd[i].abs() / limits.velocity[i];
            let (f_cap, w_cap) = if ratio > self.velocity_cap {
                let w =
                    self.velocity_weight * (ratio - self.velocity_cap) / (1.0 - self.velocity_cap);
                (-w * self.damping * 5.0 * qd[i], w)
            } else {
                (0.0, 0.0)
            };
            root.add_joint(
                i,
                w_lo + w_hi + w_damp + w_cap,
                f_lo - f_hi + f_damp + f_cap,
            );
        }
        if let Some(target) = &self.posture {
            let d = 2.0 * self.posture_gain.sqrt();
            for i in 0..DOF {
                let w = self.posture_weight;
                root.add_joint(
                    i,
                    w,
                    w * (-self.posture_gain * (q[i] - target[i]) - d * qd[i]),
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{JointMetric, Root, TaskMetric, TaskVector};
    use crate::robot::{DOF, Joints};
    use nalgebra::SMatrix;

    /// Rows accumulated in the lower triangle, a diagonal added and a full task-space pullback
    /// give the M_q and f_q of the dense sums.
    #[test]
    fn the_lower_triangle_root_equals_the_dense_sums() {
        let row = |k: usize| Joints::from_fn(|i, _| ((i * 7 + k * 3) % 11) as f64 * 0.1 - 0.4);
        let (mut root, mut dense, mut force) =
            (Root::default(), JointMetric::zeros(), Joints::zeros());
        for k in 0..4 {
            let (j, w, g) = (row(k), 0.5 + k as f64, 0.3 - k as f64);
            root.add_row(&j, w, g);
            dense += j * j.transpose() * w;
            force += j * g;
        }
        root.add_joint(2, 1.5, -0.25);
        dense[(2, 2)] += 1.5;
        force[2] -= 0.25;
        let j = SMatrix::<f64, 6, DOF>::from_fn(|r, c| ((r * 5 + c * 2) % 7) as f64 * 0.2 - 0.5);
        let m = TaskMetric::from_diagonal(&TaskVector::from_fn(|i, _| 1.0 + i as f64));
        let (b, f) = (TaskVector::repeat(0.1), TaskVector::repeat(-0.2));
        root.pull(&j, &b, &f, &m);
        dense += j.transpose() * m * j;
        force += j.transpose() * (f - m * b);
        assert!((root.metric() - dense).amax() < 1e-12);
        assert!((root.force - force).amax() < 1e-12);
        assert_eq!(
            root.metric_lower().upper_triangle()
                - JointMetric::from_diagonal(&root.metric().diagonal()),
            JointMetric::zeros()
        );
    }
}
