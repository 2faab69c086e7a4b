//! After the last phase: the arm holds its final configuration (computed-torque PD about it)
//! and the scene is stepped until every body the robot does not own and every articulation has
//! come to rest, so what the task leaves in place is verified where it stays, not where it was
//! let go.

use mujoco_rs::prelude::*;
use runtime::robot::DOF;
use serde::Serialize;

use crate::mujoco_panda::MujocoPanda;
use crate::observer::Observer;

/// Held at least this long (s): a released part takes a few tens of milliseconds to land.
const MIN_HOLD: f64 = 0.5;
/// Given up after this long (s): something still moving then is not at rest.
const MAX_HOLD: f64 = 3.0;
/// Everything must stay still this long (s) to count as at rest.
const STILL_FOR: f64 = 0.2;
/// Still: below 2 mm/s and 0.02 rad/s (about 1°/s). MuJoCo's resting contacts jitter three
/// orders of magnitude below this.
const LINEAR: f64 = 2e-3;
const ANGULAR: f64 = 0.02;
/// The hold's stiffness (1/s²) and damping (1/s): critically damped at 10 rad/s.
const KP: f64 = 100.0;
const KD: f64 = 20.0;

/// How the scene came to rest.
#[derive(Clone, Debug, Serialize)]
pub struct Rest {
    /// Seconds after the last phase when everything was still.
    pub settled_after: f64,
    /// Whether everything came to rest within the limit.
    pub at_rest: bool,
    /// What was still moving at the limit, and how fast.
    pub moving: Option<String>,
}

/// A degree of freedom of the scene, not the robot's: (what moves, dof address, kind).
struct SceneDof {
    body: String,
    dof: usize,
    joint: MjtJoint,
}

fn scene_dofs(model: &MjModel) -> Vec<SceneDof> {
    (0..model.ffi().njnt as usize)
        .filter_map(|j| {
            let b = model.jnt_bodyid()[j] as usize;
            let body = model.id_to_name(MjtObjBase::mjOBJ_BODY, b)?.to_string();
            (!body.starts_with("panda_")).then(|| SceneDof {
                body,
                dof: model.jnt_dofadr()[j] as usize,
                joint: model.jnt_type()[j],
            })
        })
        .collect()
}

/// The fastest-moving scene dof above the thresholds, as words.
fn moving(dofs: &[SceneDof], qvel: &[f64]) -> Option<String> {
    let norm = |a: usize, n: usize| qvel[a..a + n].iter().map(|v| v * v).sum::<f64>().sqrt();
    dofs.iter().find_map(|d| {
        let (linear, angular) = match d.joint {
            MjtJoint::mjJNT_FREE => (norm(d.dof, 3), norm(d.dof + 3, 3)),
            MjtJoint::mjJNT_BALL => (0.0, norm(d.dof, 3)),
            MjtJoint::mjJNT_SLIDE => (qvel[d.dof].abs(), 0.0),
            _ => (0.0, qvel[d.dof].abs()),
        };
        (linear > LINEAR || angular > ANGULAR).then(|| {
            format!(
                "`{}` at {:.1} mm/s, {:.2} deg/s",
                d.body,
                linear * 1e3,
                angular.to_degrees()
            )
        })
    })
}

/// Holds the arm still and steps until the scene is at rest (or the limit), sampling the
/// observer at 100 Hz; `t` advances with the simulation.
pub fn settle(
    mj: &mut MujocoPanda,
    arm_dofs: &[usize],
    motor: &[usize],
    observer: &mut Observer,
    t: &mut f64,
) -> Rest {
    let model = mj.data.model();
    let dt = model.opt().timestep;
    let nv = model.ffi().nv as usize;
    let dofs = scene_dofs(model);
    let qpos_adr: Vec<usize> = (0..DOF).map(|i| arm_qpos(mj, i)).collect();
    let hold: Vec<f64> = qpos_adr.iter().map(|&a| mj.data.qpos()[a]).collect();
    let mut mass = vec![0.0; nv * nv];
    let (start, mut still_since) = (*t, None::<f64>);
    let mut steps = 0u64;
    let mut last_moving = None;
    while *t - start < MAX_HOLD {
        mj.data.full_m(&mut mass).expect("buffer sized nv × nv");
        let (qpos, qvel, bias) = (mj.data.qpos(), mj.data.qvel(), mj.data.qfrc_bias());
        let accel: Vec<f64> = (0..DOF)
            .map(|j| KP * (hold[j] - qpos[qpos_adr[j]]) - KD * qvel[arm_dofs[j]])
            .collect();
        let tau: Vec<f64> = (0..DOF)
            .map(|i| {
                let row = arm_dofs[i];
                bias[row]
                    + (0..DOF)
                        .map(|j| mass[row * nv + arm_dofs[j]] * accel[j])
                        .sum::<f64>()
            })
            .collect();
        for i in 0..DOF {
            mj.data.ctrl_mut()[motor[i]] = tau[i];
        }
        mj.data.step();
        *t += dt;
        steps += 1;
        if steps.is_multiple_of(10) {
            observer.sample(&mj.data, *t);
        }
        observer.contacts(&mj.data, dt);
        last_moving = moving(&dofs, mj.data.qvel());
        match (&last_moving, still_since) {
            (Some(_), _) => still_since = None,
            (None, None) => still_since = Some(*t),
            (None, Some(since)) if *t - since >= STILL_FOR && *t - start >= MIN_HOLD => {
                return Rest {
                    settled_after: *t - start,
                    at_rest: true,
                    moving: None,
                };
            }
            (None, Some(_)) => {}
        }
    }
    Rest {
        settled_after: *t - start,
        at_rest: false,
        moving: last_moving,
    }
}

/// The qpos address of arm joint `i` (1-based names `panda_joint{i+1}`).
fn arm_qpos(mj: &MujocoPanda, i: usize) -> usize {
    let model = mj.data.model();
    let j = model
        .name_to_id(MjtObjBase::mjOBJ_JOINT, &format!("panda_joint{}", i + 1))
        .expect("resolved by MujocoPanda");
    model.jnt_qposadr()[j] as usize
}
