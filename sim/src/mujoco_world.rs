//! The Panda in MuJoCo as a runtime [`Robot`]: body poses from `xpos`/`xquat`, and twist
//! Jacobians and Ȧq̇ from the Rust model of the same kinematics kept in step with the
//! simulator's joints (it agrees with MuJoCo's `mj_jac` to 1e-9; `tests/mujoco.rs` checks it).

use mujoco_rs::prelude::*;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use runtime::panda::{BODIES, Panda};
use runtime::robot::{BodyId, DOF, JointLimits, Joints, Robot, Spatial, TwistJacobian};

/// Why the simulator could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// MuJoCo refused the model.
    #[error("MuJoCo could not load the model: {0}")]
    Model(String),
    /// A named element is missing from the model.
    #[error("the model has no {0} `{1}`")]
    Missing(&'static str, String),
    /// The scene's catalog does not say how a seed places its objects.
    #[error(
        "catalog `{0}` has no `placement`: a simulated scene gives the ranges its seeds draw initial poses from"
    )]
    NoPlacement(String),
    /// The ranges cannot keep the free objects apart by the clearance.
    #[error(
        "catalog `{0}`: 1000 draws within its `placement` ranges found no start keeping the free objects {1} m apart; widen the ranges or lower `clearance`"
    )]
    Crowded(String, f64),
}

/// A MuJoCo model and data with the Panda's indices resolved.
pub struct MujocoWorld {
    /// Simulation data (owns the model).
    pub data: MjData<Box<MjModel>>,
    bodies: [usize; 9],
    qpos: [usize; DOF],
    qvel: [usize; DOF],
    kinematics: Panda,
    /// The arm's 7×7 block of the mass matrix in MuJoCo's sparse lower triangle
    /// (`mjData.M`): (index into M, row joint, column joint) for each of its 28 entries. The
    /// sparsity is the compiled model's, so it is found once instead of every step.
    arm_mass: Vec<(usize, usize, usize)>,
    /// Every body's id by name: mujoco-rs's `name_to_id` makes a C string per call, and
    /// observation looks bodies up from the control loop.
    body_ids: std::collections::BTreeMap<String, usize>,
}

/// Where the arm's block sits in the sparse mass matrix: for each arm row, the entries whose
/// column is an arm joint. An arm row's columns are its ancestors, arm joints all; a column of
/// any other dof would multiply a q̈ of zero.
fn arm_mass_entries(model: &MjModel, qvel: &[usize; DOF]) -> Vec<(usize, usize, usize)> {
    let (rowadr, rownnz, colind) = (model.m_rowadr(), model.m_rownnz(), model.m_colind());
    let mut entries = Vec::with_capacity(DOF * (DOF + 1) / 2);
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
    /// Loads an MJCF string containing the Panda built by [`crate::mjcf`].
    pub fn from_xml(xml: &str) -> Result<Self, SimError> {
        Self::from_xml_with(xml, |_| {})
    }

    /// Like [`Self::from_xml`], letting `adjust` change the model (e.g. place fixtures)
    /// before the simulation state is made.
    pub fn from_xml_with(xml: &str, adjust: impl FnOnce(&mut MjModel)) -> Result<Self, SimError> {
        let mut model =
            MjModel::from_xml_string(xml).map_err(|e| SimError::Model(e.to_string()))?;
        adjust(&mut model);
        let body = |name: &str| {
            model
                .name_to_id(MjtObjBase::mjOBJ_BODY, name)
                .ok_or_else(|| SimError::Missing("body", name.into()))
        };
        let mut bodies = [0; 9];
        for (i, name) in BODIES.iter().enumerate() {
            bodies[i] = body(name)?;
        }
        let mut qpos = [0; DOF];
        let mut qvel = [0; DOF];
        for i in 0..DOF {
            let name = format!("panda_joint{}", i + 1);
            let j = model
                .name_to_id(MjtObjBase::mjOBJ_JOINT, &name)
                .ok_or_else(|| SimError::Missing("joint", name.clone()))?;
            qpos[i] = model.jnt_qposadr()[j] as usize;
            qvel[i] = model.jnt_dofadr()[j] as usize;
        }
        let body_ids = (0..model.ffi().nbody as usize)
            .filter_map(|b| Some((model.id_to_name(MjtObjBase::mjOBJ_BODY, b)?.to_string(), b)))
            .collect();
        let arm_mass = arm_mass_entries(&model, &qvel);
        let data = MjData::new(Box::new(model));
        Ok(MujocoWorld {
            data,
            bodies,
            qpos,
            qvel,
            kinematics: Panda::new(),
            arm_mass,
            body_ids,
        })
    }

    /// Arm joint positions.
    pub fn q(&self) -> Joints {
        let qpos = self.data.qpos();
        Joints::from_fn(|i, _| qpos[self.qpos[i]])
    }

    /// Arm joint velocities.
    pub fn qd(&self) -> Joints {
        let qvel = self.data.qvel();
        Joints::from_fn(|i, _| qvel[self.qvel[i]])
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
        Joints::from_fn(|i, _| m_qdd[i] + bias[self.qvel[i]] - passive[self.qvel[i]])
    }

    /// Sets the arm's joint positions and velocities and recomputes kinematics.
    pub fn set_state(&mut self, q: &Joints, qd: &Joints) {
        let (pa, va) = (self.qpos, self.qvel);
        {
            let qpos = self.data.qpos_mut();
            for i in 0..DOF {
                qpos[pa[i]] = q[i];
            }
        }
        {
            let qvel = self.data.qvel_mut();
            for i in 0..DOF {
                qvel[va[i]] = qd[i];
            }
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
            self.bodies[body.0],
        );
        TwistJacobian::from_fn(|r, c| {
            let col = self.qvel[c];
            if r < 3 {
                jacr[r * nv + col]
            } else {
                jacp[(r - 3) * nv + col]
            }
        })
    }

    /// The MuJoCo id of the body named `name`, without allocating.
    pub fn body_id(&self, name: &str) -> Option<usize> {
        self.body_ids.get(name).copied()
    }

    /// The MuJoCo body id of a runtime body.
    pub fn mj_body(&self, body: BodyId) -> usize {
        self.bodies[body.0]
    }
}

impl Robot for MujocoWorld {
    fn limits(&self) -> &JointLimits {
        self.kinematics.limits()
    }

    fn body(&self, name: &str) -> Option<BodyId> {
        BODIES.iter().position(|b| *b == name).map(BodyId)
    }

    fn update(&mut self, q: &Joints, qd: &Joints) {
        // The simulator's state is authoritative; keep the analytic model in step for Ȧq̇.
        self.kinematics.update(q, qd);
    }

    fn pose(&self, body: BodyId) -> Isometry3<f64> {
        let b = self.bodies[body.0];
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
