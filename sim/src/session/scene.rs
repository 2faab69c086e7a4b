//! The simulated scene a session starts from: the model with the robot at home, the gripper
//! open, every free body and articulated fixture placed by the seed.

use std::sync::Arc;

use mujoco_rs::prelude::*;
use nalgebra::{Isometry3, Quaternion, UnitQuaternion, Vector3};
use robots::Description;
use runtime::ground::Observation;
use runtime::robot::Joints;
use semantics::catalog::Catalog;

use crate::mujoco_world::{MujocoWorld, SimError};

/// The scene at time 0 for `seed`: the robot at home with the gripper open, fixtures and free
/// bodies placed; `mismatch` changes the simulated model (a fault) before it is used.
pub(super) fn start(
    scene_xml: &str,
    catalog: &Catalog,
    (robot, seed): (&Arc<Description>, u64),
    (look, collision): (crate::mjcf::Look, crate::mjcf::Collision),
    mismatch: impl FnOnce(&mut MjModel),
) -> Result<MujocoWorld, SimError> {
    let placement = catalog
        .placement
        .as_ref()
        .ok_or_else(|| SimError::NoPlacement(catalog.scene.clone()))?;
    let model = crate::robot::compile(robot, scene_xml, look, collision)?;
    let mut mj = MujocoWorld::from_model_with(model, robot.clone(), |model| {
        if let Some(range) = &placement.fixtures {
            place_articulated(model, catalog, seed, range.si());
        }
        mismatch(model);
    })?;
    let home = mj.arm.home();
    mj.set_state(&home, &Joints::zeros());
    let open = robot.gripper.open;
    mj.command_gripper(open.command);
    let fingers = mj.arm.fingers.clone();
    for a in &fingers {
        mj.data.qpos_mut()[*a] = open.width / fingers.len() as f64;
    }
    let clearance = placement.clearance_si();
    perturb(&mut mj, seed, placement.objects.si(), clearance)
        .map_err(|()| SimError::Crowded(catalog.scene.clone(), clearance))?;
    mj.data.forward();
    Ok(mj)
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
