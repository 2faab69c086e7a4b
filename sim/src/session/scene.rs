//! The simulated scene a session starts from: the model with the Panda at home, the gripper
//! open, every free body and articulated fixture placed by the seed; and the actuators the
//! session drives.

use mujoco_rs::prelude::*;
use nalgebra::{Isometry3, Quaternion, UnitQuaternion, Vector3};
use runtime::collision::CollisionSphere;
use runtime::ground::Observation;
use runtime::panda::{HOME, Panda};
use runtime::robot::{DOF, Joints};
use semantics::catalog::Catalog;

use crate::mujoco_world::{MujocoWorld, SimError};

/// Finger opening per finger when open (m).
pub(super) const OPEN: f64 = 0.04;

/// The actuators and the finger joint the session reads and writes.
#[derive(Clone, Copy, Debug)]
pub(super) struct Actuators {
    /// The arm's torque motors, joint order.
    pub motor: [usize; DOF],
    /// The gripper's position actuator (per-finger opening).
    pub gripper: usize,
    /// `qpos` address of the first finger joint.
    pub finger_qpos: usize,
}

impl Actuators {
    fn of(model: &MjModel) -> Result<Actuators, SimError> {
        let id = |kind, name: &str, what| {
            model
                .name_to_id(kind, name)
                .ok_or_else(|| SimError::Missing(what, name.into()))
        };
        let mut motor = [0; DOF];
        for (n, m) in motor.iter_mut().enumerate() {
            *m = id(
                MjtObjBase::mjOBJ_ACTUATOR,
                &format!("panda_motor{}", n + 1),
                "actuator",
            )?;
        }
        let finger = id(MjtObjBase::mjOBJ_JOINT, "panda_finger_joint1", "joint")?;
        Ok(Actuators {
            motor,
            gripper: id(MjtObjBase::mjOBJ_ACTUATOR, "panda_gripper", "actuator")?,
            finger_qpos: model.jnt_qposadr()[finger] as usize,
        })
    }

    /// Writes the arm's torques.
    pub fn drive(&self, mj: &mut MujocoWorld, tau: &Joints) {
        let ctrl = mj.data.ctrl_mut();
        for i in 0..DOF {
            ctrl[self.motor[i]] = tau[i];
        }
    }

    /// Both fingers' opening (m).
    pub fn width(&self, mj: &MujocoWorld) -> f64 {
        2.0 * mj.data.qpos()[self.finger_qpos]
    }
}

/// The scene at time 0 for `seed`: the Panda at home with the gripper open, fixtures and free
/// bodies placed; `mismatch` changes the simulated model (a fault) before it is used.
pub(super) fn start(
    scene_xml: &str,
    catalog: &Catalog,
    seed: u64,
    (look, collision): (crate::mjcf::Look, crate::mjcf::Collision),
    mismatch: impl FnOnce(&mut MjModel),
) -> Result<(MujocoWorld, Actuators), SimError> {
    let placement = catalog
        .placement
        .as_ref()
        .ok_or_else(|| SimError::NoPlacement(catalog.scene.clone()))?;
    let xml = crate::mjcf::model(scene_xml, look, collision);
    let mut mj = MujocoWorld::from_xml_with(&xml, |model| {
        if let Some(range) = &placement.fixtures {
            place_articulated(model, catalog, seed, range.si());
        }
        mismatch(model);
    })?;
    let actuators = Actuators::of(mj.data.model())?;
    mj.set_state(&Joints::from(HOME), &Joints::zeros());
    mj.data.ctrl_mut()[actuators.gripper] = OPEN;
    mj.data.qpos_mut()[actuators.finger_qpos] = OPEN;
    let clearance = placement.clearance_si();
    perturb(&mut mj, seed, placement.objects.si(), clearance)
        .map_err(|()| SimError::Crowded(catalog.scene.clone(), clearance))?;
    mj.data.forward();
    Ok((mj, actuators))
}

/// The hand: its palm and the two ends of its 20 cm wide housing, kept clear of the table
/// and of obstacles; small enough to stay inactive at grasp height.
pub(super) fn hand_spheres() -> Vec<CollisionSphere> {
    [(0.0, 0.04), (0.065, 0.035), (-0.065, 0.035)]
        .into_iter()
        .map(|(y, radius)| CollisionSphere {
            body: Panda::HAND,
            center: Vector3::new(0.0, y, 0.02),
            radius,
        })
        .collect()
}

/// Poses of the simulator's bodies by name, as grounding and verification read them.
pub(crate) struct SimObservation<'a>(pub &'a MujocoWorld);

impl Observation for SimObservation<'_> {
    fn pose(&self, body: &str) -> Option<Isometry3<f64>> {
        let id = self.0.body_id(body)?;
        Some(crate::observer::pose(
            self.0.data.xpos()[id],
            self.0.data.xquat()[id],
        ))
    }
}

/// Draws per free body before a crowded placement is given up.
const PLACEMENT_DRAWS: usize = 1000;

/// Seeded perturbation of free bodies: ± `position` (m) in x and y, ± `yaw` (rad), uniformly,
/// each body drawn again while it lies within `clearance` (m) of one placed before it.
fn perturb(
    mj: &mut MujocoWorld,
    seed: u64,
    (position, yaw): (f64, f64),
    clearance: f64,
) -> Result<(), ()> {
    let mut rng = relations_core::sample::Sampler::new(seed);
    let model = mj.data.model();
    let free: Vec<usize> = (0..model.ffi().njnt as usize)
        .filter(|&j| model.jnt_type()[j] == MjtJoint::mjJNT_FREE)
        .map(|j| model.jnt_qposadr()[j] as usize)
        .collect();
    let qpos = mj.data.qpos_mut();
    let mut placed: Vec<(f64, f64)> = Vec::with_capacity(free.len());
    for adr in free {
        let home = (qpos[adr], qpos[adr + 1]);
        let at = (0..PLACEMENT_DRAWS)
            .map(|_| {
                let xy = (
                    home.0 + rng.uniform(-position, position),
                    home.1 + rng.uniform(-position, position),
                );
                (xy, rng.uniform(-yaw, yaw))
            })
            .find(|&((x, y), _)| {
                placed
                    .iter()
                    .all(|&(px, py)| (x - px).hypot(y - py) >= clearance)
            })
            .ok_or(())?;
        let ((x, y), turn) = at;
        placed.push((x, y));
        qpos[adr] = x;
        qpos[adr + 1] = y;
        let q = UnitQuaternion::from_scaled_axis(Vector3::z() * turn);
        qpos[adr + 3] = q.w;
        qpos[adr + 4] = q.i;
        qpos[adr + 5] = q.j;
        qpos[adr + 6] = q.k;
    }
    Ok(())
}

/// Seeded placement of articulated fixtures (a cabinet), which free-joint perturbation does
/// not reach: ± `position` (m) in x and y and ± `yaw` (rad) about their origin.
fn place_articulated(
    model: &mut MjModel,
    catalog: &Catalog,
    seed: u64,
    (position, yaw): (f64, f64),
) {
    let mut rng = relations_core::sample::Sampler::new(seed ^ 0xa27c_u64);
    for entity in catalog
        .entities
        .values()
        .filter(|e| !e.articulations.is_empty())
    {
        let Some(b) = entity
            .body
            .as_deref()
            .and_then(|b| model.name_to_id(MjtObjBase::mjOBJ_BODY, b))
        else {
            continue;
        };
        let (dx, dy) = (
            rng.uniform(-position, position),
            rng.uniform(-position, position),
        );
        let yaw = UnitQuaternion::from_scaled_axis(Vector3::z() * rng.uniform(-yaw, yaw));
        let pos = &mut model.body_pos_mut()[b];
        pos[0] += dx;
        pos[1] += dy;
        let q = model.body_quat()[b];
        let turned = yaw * UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
        model.body_quat_mut()[b] = [turned.w, turned.i, turned.j, turned.k];
    }
}
