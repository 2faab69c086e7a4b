//! A robot in MuJoCo as a runtime [`Robot`]: body poses from `xpos`/`xquat`, and twist
//! Jacobians and Ȧq̇ from the arm's chain read from the compiled model ([`crate::arm`]) and
//! kept in step with the simulator's joints (it agrees with MuJoCo's `mj_jac` to 1e-9;
//! `tests/mujoco.rs` checks it for each shipped arm).

use std::sync::Arc;

use mujoco_rs::prelude::*;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use robots::Description;
use runtime::chain::Chain;
use runtime::robot::{BodyId, DOF, JointLimits, Joints, Robot, Spatial, TwistJacobian};

use crate::arm::Arm;

pub use crate::error::SimError;

/// How far ahead (s) the joint velocity that decides friction's direction is taken.
const FRICTION_LOOKAHEAD: f64 = 0.1;
/// The joint speed (rad/s) over which friction's compensation turns from one sign to the other.
const FRICTION_SMOOTHING: f64 = 0.001;

/// A MuJoCo model and data with a robot's indices resolved.
pub struct MujocoWorld {
    /// Simulation data (owns the model).
    pub data: MjData<Box<MjModel>>,
    /// The robot, resolved in the model.
    pub arm: Arm,
    kinematics: Chain,
    /// The arm's 7×7 block of the mass matrix in MuJoCo's sparse lower triangle
    /// (`mjData.M`): (index into M, row joint, column joint) for each of its 28 entries. The
    /// sparsity is the compiled model's, so it is found once instead of every step.
    arm_mass: Vec<(usize, usize, usize)>,
    /// Every body's id by name: mujoco-rs's `name_to_id` makes a C string per call, and
    /// observation looks bodies up from the control loop.
    body_ids: std::collections::BTreeMap<String, usize>,
    /// Each of the robot's bodies with mass: the chain link it moves with, its MuJoCo id.
    weights: Vec<(BodyId, usize)>,
}

/// The robot's bodies with mass, each with the chain link it is carried by: itself, or its
/// nearest ancestor on the chain (a finger is carried by the hand).
fn robot_weights(model: &MjModel, arm: &Arm) -> Vec<(BodyId, usize)> {
    (0..model.ffi().nbody as usize)
        .filter(|&b| arm.owns(model, b) && model.body_mass()[b] > 0.0)
        .filter_map(|b| {
            let mut a = b;
            loop {
                if let Some(link) = arm.links.iter().position(|&l| l == a) {
                    return Some((BodyId(link), b));
                }
                if a == 0 {
                    return None;
                }
                a = model.body_parentid()[a] as usize;
            }
        })
        .collect()
}

/// Where the arm's block sits in the sparse mass matrix: for each arm row, the entries whose
/// column is an arm joint. An arm row's columns are its ancestors, arm joints all; a column of
/// any other dof would multiply a q̈ of zero.
fn arm_mass_entries(model: &MjModel, qvel: &[usize]) -> Vec<(usize, usize, usize)> {
    let (rowadr, rownnz, colind) = (model.m_rowadr(), model.m_rownnz(), model.m_colind());
    let mut entries = Vec::with_capacity(qvel.len() * (qvel.len() + 1) / 2);
    for (i, &row) in qvel.iter().enumerate() {
        let start = rowadr[row] as usize;
        let columns = &colind[start..start + rownnz[row] as usize];
        for (k, &column) in (start..).zip(columns) {
            if let Some(j) = qvel.iter().position(|&dof| dof == column as usize) {
                entries.push((k, i, j));
            }
        }
    }
    entries
}

impl MujocoWorld {
    /// Loads an MJCF string containing the robot `description` describes.
    pub fn from_xml(xml: &str, description: Arc<Description>) -> Result<Self, SimError> {
        Self::from_xml_with(xml, description, |_| {})
    }

    /// Like [`Self::from_xml`], letting `adjust` change the model (e.g. place fixtures)
    /// before the simulation state is made.
    pub fn from_xml_with(
        xml: &str,
        description: Arc<Description>,
        adjust: impl FnOnce(&mut MjModel),
    ) -> Result<Self, SimError> {
        let model = MjModel::from_xml_string(xml).map_err(|e| SimError::Model(e.to_string()))?;
        Self::from_model_with(model, description, adjust)
    }

    /// A compiled model with the robot `description` describes; `adjust` changes the model
    /// (e.g. places fixtures) before the simulation state is made.
    pub fn from_model_with(
        mut model: MjModel,
        description: Arc<Description>,
        adjust: impl FnOnce(&mut MjModel),
    ) -> Result<Self, SimError> {
        adjust(&mut model);
        let arm = Arm::resolve(&model, description)?;
        let body_ids = (0..model.ffi().nbody as usize)
            .filter_map(|b| Some((model.id_to_name(MjtObjBase::mjOBJ_BODY, b)?.to_string(), b)))
            .collect();
        let arm_mass = arm_mass_entries(&model, &arm.qvel);
        let weights = robot_weights(&model, &arm);
        let data = MjData::new(Box::new(model));
        Ok(MujocoWorld {
            data,
            kinematics: Chain::new(arm.chain.clone()),
            arm,
            arm_mass,
            body_ids,
            weights,
        })
    }

    /// Arm joint positions.
    pub fn q(&self) -> Joints {
        let qpos = self.data.qpos();
        Joints::from_fn(|i, _| self.arm.qpos.get(i).map_or(0.0, |&a| qpos[a]))
    }

    /// Arm joint velocities.
    pub fn qd(&self) -> Joints {
        let qvel = self.data.qvel();
        Joints::from_fn(|i, _| self.arm.qvel.get(i).map_or(0.0, |&a| qvel[a]))
    }

    /// τ = M(q) q̈ + c(q, q̇) − τ_passive on the arm's joints, from MuJoCo's mass matrix, bias
    /// and passive (joint damping) forces at the last forward pass. M is read in place from
    /// its sparse rows (`mjData.M`, the lower triangle): the arm's 7×7 block is 28 numbers of
    /// it, where expanding the whole nv × nv matrix cost 4.7k instructions a step.
    pub fn inverse_dynamics(&self, qdd: &Joints) -> Joints {
        let sparse = self.data.m();
        let mut m_qdd = Joints::zeros();
        for &(k, i, j) in &self.arm_mass {
            m_qdd[i] += sparse[k] * qdd[j];
            if j != i {
                m_qdd[j] += sparse[k] * qdd[i];
            }
        }
        let bias = self.data.qfrc_bias();
        // The joints' own damping is a force the motors must also overcome: leaving it out
        // made the hand lag a moving reference by up to 2 mm.
        let passive = self.data.qfrc_passive();
        // Dry joint friction (`frictionloss`) is a constraint force, not a passive one: it
        // holds a joint still until the motor exceeds it. Left out, it held the Kinova3 1 mm
        // short of a reach and let the orbit's pointing lag. It is overcome in the direction
        // the joint is about to move, smoothly through standstill so it cannot chatter.
        let frictionloss = self.data.model().dof_frictionloss();
        let velocity = self.data.qvel();
        let qvel = &self.arm.qvel;
        Joints::from_fn(|i, _| {
            qvel.get(i).map_or(0.0, |&a| {
                let about_to_move = velocity[a] + qdd[i] * FRICTION_LOOKAHEAD;
                m_qdd[i] + bias[a] - passive[a]
                    + frictionloss[a] * (about_to_move / FRICTION_SMOOTHING).tanh()
            })
        })
    }

    /// The torque that holds the robot's own weight at the last forward pass: Σ Jᵀ(−m g) over
    /// its bodies at their centres of mass. A robot that compensates its own gravity (a
    /// Franka does) is sent what the controller computes less this.
    pub fn gravity_torque(&self) -> Joints {
        let g = self.data.model().opt().gravity;
        let mass = self.data.model().body_mass();
        let com = self.data.xipos();
        let mut tau = Joints::zeros();
        for &(link, b) in &self.weights {
            let m = mass[b];
            let hold = Spatial::new(0.0, 0.0, 0.0, -m * g[0], -m * g[1], -m * g[2]);
            let at = Vector3::new(com[b][0], com[b][1], com[b][2]);
            tau += self.kinematics.jacobian_transpose_mul(link, &at, &hold);
        }
        tau
    }

    /// Sets the arm's joint positions and velocities and recomputes kinematics.
    pub fn set_state(&mut self, q: &Joints, qd: &Joints) {
        let qpos = self.data.qpos_mut();
        for (i, &a) in self.arm.qpos.iter().enumerate() {
            qpos[a] = q[i];
        }
        let qvel = self.data.qvel_mut();
        for (i, &a) in self.arm.qvel.iter().enumerate() {
            qvel[a] = qd[i];
        }
        self.data.forward();
        self.kinematics.update(q, qd);
    }

    /// MuJoCo's own twist Jacobian (`mj_jac`, rotational rows first) at the last forward pass:
    /// the reference the analytic one is checked against.
    pub fn mj_jacobian(&self, body: BodyId, point: &Vector3<f64>) -> TwistJacobian {
        let nv = self.data.model().ffi().nv as usize;
        let (jacp, jacr) = self.data.jac(
            true,
            true,
            &[point.x, point.y, point.z],
            self.arm.links[body.0],
        );
        TwistJacobian::from_fn(|r, c| {
            let Some(&col) = self.arm.qvel.get(c) else {
                return 0.0;
            };
            if r < 3 {
                jacr[r * nv + col]
            } else {
                jacp[(r - 3) * nv + col]
            }
        })
    }

    /// Where the arm's first joint is in the world, and an upper bound of how far the tool
    /// centre can get from it: the links' lengths from there to the hand and the tool
    /// centre's offset, end to end (the triangle inequality along the chain).
    pub fn reach(&self) -> (Vector3<f64>, f64) {
        let model = self.data.model();
        let joint = model.dof_jntid()[self.arm.qvel[0]] as usize;
        let first = model.jnt_bodyid()[joint] as usize;
        let a = self.data.xanchor()[joint];
        let norm = |v: [f64; 3]| Vector3::from(v).norm();
        let after_first = self.arm.links.iter().skip_while(|&&b| b != first).skip(1);
        let links: f64 = after_first.map(|&b| norm(model.body_pos()[b])).sum();
        let reach = norm(model.jnt_pos()[joint]) + links + self.arm.tcp().norm();
        (Vector3::new(a[0], a[1], a[2]), reach)
    }

    /// Puts free body `b` at `pose`, at rest (nothing when it has no free joint).
    pub fn place_free_body(&mut self, b: usize, pose: &Isometry3<f64>) {
        let model = self.data.model();
        let joint = model.body_jntadr()[b];
        if joint < 0 || model.jnt_type()[joint as usize] != MjtJoint::mjJNT_FREE {
            return;
        }
        let (qpos, dof) = (
            model.jnt_qposadr()[joint as usize] as usize,
            model.jnt_dofadr()[joint as usize] as usize,
        );
        let (t, r) = (pose.translation.vector, pose.rotation);
        self.data.qpos_mut()[qpos..qpos + 7].copy_from_slice(&[t.x, t.y, t.z, r.w, r.i, r.j, r.k]);
        self.data.qvel_mut()[dof..dof + 6].fill(0.0);
    }

    /// The MuJoCo id of the body named `name`, without allocating.
    pub fn body_id(&self, name: &str) -> Option<usize> {
        self.body_ids.get(name).copied()
    }

    /// The MuJoCo body id of a runtime body.
    pub fn mj_body(&self, body: BodyId) -> usize {
        self.arm.links[body.0]
    }

    /// Whether MuJoCo body `b` is the robot's.
    pub fn is_robot(&self, b: usize) -> bool {
        self.arm.owns(self.data.model(), b)
    }

    /// The robot's hand.
    pub fn hand(&self) -> BodyId {
        self.arm.hand
    }

    /// Writes the arm's torques to its motors.
    pub fn drive(&mut self, tau: &Joints) {
        let ctrl = self.data.ctrl_mut();
        for (motor, t) in self.arm.motor.iter().zip(tau.iter()) {
            ctrl[*motor] = *t;
        }
    }

    /// The gripper's opening (m).
    pub fn gripper_width(&self) -> f64 {
        let qpos = self.data.qpos();
        self.arm.fingers.iter().map(|&a| qpos[a]).sum()
    }

    /// Sets the fingers to an opening (m) as a robot's hand measured it, shared equally.
    pub fn set_gripper_width(&mut self, width: f64) {
        let share = width / self.arm.fingers.len().max(1) as f64;
        let qpos = self.data.qpos_mut();
        for &a in &self.arm.fingers {
            qpos[a] = share;
        }
    }

    /// Commands the gripper's actuator.
    pub fn command_gripper(&mut self, command: f64) {
        let gripper = self.arm.gripper;
        self.data.ctrl_mut()[gripper] = command;
    }
}

impl Robot for MujocoWorld {
    fn limits(&self) -> &JointLimits {
        self.kinematics.limits()
    }

    fn body(&self, name: &str) -> Option<BodyId> {
        self.kinematics.body(name)
    }

    fn update(&mut self, q: &Joints, qd: &Joints) {
        // The simulator's state is authoritative; keep the analytic model in step for Ȧq̇.
        self.kinematics.update(q, qd);
    }

    fn pose(&self, body: BodyId) -> Isometry3<f64> {
        let b = self.arm.links[body.0];
        let p = self.data.xpos()[b];
        let q = self.data.xquat()[b];
        Isometry3::from_parts(
            Translation3::new(p[0], p[1], p[2]),
            UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])),
        )
    }

    fn jacobian(&self, body: BodyId, point: &Vector3<f64>) -> TwistJacobian {
        // The analytic model, in step with the simulator's q: MuJoCo's `mj_jac` agrees to
        // 1e-9 (`tests/mujoco.rs`) but its safe wrapper allocates two vectors per call, and
        // the control loop allocates nothing per step.
        self.kinematics.jacobian(body, point)
    }

    fn jacobian_transpose_mul(&self, body: BodyId, point: &Vector3<f64>, row: &Spatial) -> Joints {
        self.kinematics.jacobian_transpose_mul(body, point, row)
    }

    fn add_jacobian_transpose_mul(
        &self,
        body: BodyId,
        point: &Vector3<f64>,
        rows: &[[f64; 6]],
        out: &mut [[f64; DOF]],
    ) {
        self.kinematics
            .add_jacobian_transpose_mul(body, point, rows, out)
    }

    fn twist(&self, body: BodyId, point: &Vector3<f64>) -> Spatial {
        self.kinematics.twist(body, point)
    }

    fn bias(&self, body: BodyId, point: &Vector3<f64>) -> Spatial {
        self.kinematics.bias(body, point)
    }
}
