//! After the last phase: the arm holds its final configuration (computed-torque PD about it)
//! and the scene is stepped until every body the robot does not own and every articulation has
//! come to rest, so what the task leaves in place is verified where it stays, not where it was
//! let go.

use mujoco_rs::prelude::*;
use serde::Serialize;

use crate::mujoco_world::MujocoWorld;
use crate::observer::Observer;
use crate::plant::Plant;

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

fn scene_dofs(mj: &MujocoWorld) -> Vec<SceneDof> {
    let model = mj.data.model();
    (0..model.ffi().njnt as usize)
        .filter_map(|j| {
            let b = model.jnt_bodyid()[j] as usize;
            let body = model.id_to_name(MjtObjBase::mjOBJ_BODY, b)?.to_string();
            (!mj.is_robot(b)).then(|| SceneDof {
                body,
                dof: model.jnt_dofadr()[j] as usize,
                joint: model.jnt_type()[j],
            })
        })
        .collect()
}

/// The first scene dof moving above the thresholds: (body, linear m/s, angular rad/s).
fn moving<'d>(dofs: &'d [SceneDof], qvel: &[f64]) -> Option<(&'d str, f64, f64)> {
    let norm = |a: usize, n: usize| qvel[a..a + n].iter().map(|v| v * v).sum::<f64>().sqrt();
    dofs.iter().find_map(|d| {
        let (linear, angular) = match d.joint {
            MjtJoint::mjJNT_FREE => (norm(d.dof, 3), norm(d.dof + 3, 3)),
            MjtJoint::mjJNT_BALL => (0.0, norm(d.dof, 3)),
            MjtJoint::mjJNT_SLIDE => (qvel[d.dof].abs(), 0.0),
            _ => (0.0, qvel[d.dof].abs()),
        };
        (linear > LINEAR || angular > ANGULAR).then_some((d.body.as_str(), linear, angular))
    })
}

/// Holds the arm still on `plant` and steps until the scene is at rest (or the limit),
/// sampling the observer at 100 Hz; `t` advances with the plant's clock. A plant whose loop
/// ends leaves the scene not known to be at rest.
pub fn settle(
    mj: &mut MujocoWorld,
    plant: &mut dyn Plant,
    observer: &mut Observer,
    t: &mut f64,
) -> Rest {
    let dofs = scene_dofs(mj);
    let hold = mj.q();
    let (start, mut still_since) = (*t, None::<f64>);
    let mut steps = 0u64;
    while *t - start < MAX_HOLD {
        let qdd = (hold - mj.q()) * KP - mj.qd() * KD;
        let tau = mj.inverse_dynamics(&qdd);
        let dt = match plant.advance(mj, &tau) {
            Ok(dt) => dt,
            Err(e) => {
                return Rest {
                    settled_after: *t - start,
                    at_rest: false,
                    moving: Some(format!("not known: {e}")),
                };
            }
        };
        *t += dt;
        steps += 1;
        if steps.is_multiple_of(10) {
            observer.sample(&mj.data, *t);
        }
        observer.contacts(&mj.data, dt);
        let still = moving(&dofs, mj.data.qvel()).is_none();
        match still_since {
            _ if !still => still_since = None,
            None => still_since = Some(*t),
            Some(since) if *t - since >= STILL_FOR && *t - start >= MIN_HOLD => {
                return Rest {
                    settled_after: *t - start,
                    at_rest: true,
                    moving: None,
                };
            }
            Some(_) => {}
        }
    }
    Rest {
        settled_after: *t - start,
        at_rest: false,
        moving: moving(&dofs, mj.data.qvel()).map(|(body, linear, angular)| {
            format!(
                "`{body}` at {:.1} mm/s, {:.2} deg/s",
                linear * 1e3,
                angular.to_degrees()
            )
        }),
    }
}
