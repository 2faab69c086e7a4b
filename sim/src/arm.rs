//! A robot description resolved in a compiled model: the arm's joints and their motors, the
//! gripper's actuator and fingers, the hand, which bodies are the robot's, and the arm's
//! kinematic chain read from the model's own body placements and joint axes (so the
//! controller's kinematics are MuJoCo's, whatever the arm).

use std::sync::Arc;

use mujoco_rs::prelude::*;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use robots::{Description, ModelFacts, Width};
use runtime::chain::{ChainModel, HingeSpec, LinkSpec};
use runtime::collision::CollisionSphere;
use runtime::robot::{BodyId, JointLimits, Joints};

use crate::error::SimError;

/// Where a joint with no limits in the model is taken to end (rad): far enough that neither
/// the limit RMP nor the safety layer's braking ever acts on it.
const UNLIMITED: f64 = 1e3;

/// A description's names as indices into one compiled model.
#[derive(Clone, Debug)]
pub struct Arm {
    /// The description.
    pub description: Arc<Description>,
    /// `qpos` addresses of the arm's joints, joint order (6 or 7 of them; the controller's
    /// slots past them are inert, see [`runtime::robot::DOF`]).
    pub qpos: Vec<usize>,
    /// `qvel` addresses.
    pub qvel: Vec<usize>,
    /// The actuator driving each joint.
    pub motor: Vec<usize>,
    /// The gripper's actuator.
    pub gripper: usize,
    /// `qpos` addresses of the joints whose values add up to the gripper's opening.
    pub fingers: Vec<usize>,
    /// The MuJoCo body of each chain link ([`BodyId`] order).
    pub links: Vec<usize>,
    /// The hand's link.
    pub hand: BodyId,
    /// The top-level body the robot hangs from: a body is the robot's when its root is this.
    pub root: usize,
    /// The arm's kinematics.
    pub chain: Arc<ChainModel>,
}

/// A compiled model's facts, for checking a description against it.
struct Facts<'m>(&'m MjModel);

impl Facts<'_> {
    fn id(&self, kind: MjtObjBase, name: &str) -> Option<usize> {
        self.0.name_to_id(kind, name)
    }
}

impl ModelFacts for Facts<'_> {
    fn has_body(&self, name: &str) -> bool {
        self.id(MjtObjBase::mjOBJ_BODY, name).is_some()
    }

    fn joint_kind(&self, name: &str) -> Option<&'static str> {
        let j = self.id(MjtObjBase::mjOBJ_JOINT, name)?;
        Some(match self.0.jnt_type()[j] {
            MjtJoint::mjJNT_HINGE => "hinge",
            MjtJoint::mjJNT_SLIDE => "slide",
            MjtJoint::mjJNT_BALL => "ball",
            _ => "free",
        })
    }

    fn joint_body(&self, name: &str) -> Option<String> {
        let j = self.id(MjtObjBase::mjOBJ_JOINT, name)?;
        let b = self.0.jnt_bodyid()[j] as usize;
        self.0
            .id_to_name(MjtObjBase::mjOBJ_BODY, b)
            .map(str::to_string)
    }

    fn has_actuator(&self, name: &str) -> bool {
        self.id(MjtObjBase::mjOBJ_ACTUATOR, name).is_some()
    }

    fn is_ancestor(&self, ancestor: &str, body: &str) -> bool {
        let (Some(a), Some(mut b)) = (
            self.id(MjtObjBase::mjOBJ_BODY, ancestor),
            self.id(MjtObjBase::mjOBJ_BODY, body),
        ) else {
            return false;
        };
        loop {
            if a == b {
                return true;
            }
            if b == 0 {
                return false;
            }
            b = self.0.body_parentid()[b] as usize;
        }
    }

    fn motor_of(&self, joint: &str) -> Option<String> {
        let j = self.id(MjtObjBase::mjOBJ_JOINT, joint)?;
        let a = motor(self.0, j)?;
        self.0
            .id_to_name(MjtObjBase::mjOBJ_ACTUATOR, a)
            .map(str::to_string)
    }

    fn collision_geoms(&self, body: &str) -> usize {
        self.id(MjtObjBase::mjOBJ_BODY, body)
            .map_or(0, |b| crate::collision_geometry::of_body(self.0, b).count())
    }
}

/// The actuator whose transmission is joint `j`.
fn motor(model: &MjModel, j: usize) -> Option<usize> {
    (0..model.ffi().nu as usize).find(|&a| {
        model.actuator_trntype()[a] == MjtTrn::mjTRN_JOINT
            && model.actuator_trnid()[a][0] as usize == j
    })
}

fn isometry(pos: [f64; 3], quat: [f64; 4]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(pos[0], pos[1], pos[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(quat[0], quat[1], quat[2], quat[3])),
    )
}

impl Arm {
    /// Resolves `description` in `model`, or says every way they disagree.
    pub fn resolve(model: &MjModel, description: Arc<Description>) -> Result<Arm, SimError> {
        let facts = Facts(model);
        let problems = description.check_against(&facts);
        if !problems.is_empty() {
            return Err(SimError::Robot(description.name.clone(), problems));
        }
        let d = &*description;
        let joint = |name: &str| {
            facts
                .id(MjtObjBase::mjOBJ_JOINT, name)
                .ok_or_else(|| SimError::Missing("joint", name.into()))
        };
        let body = |name: &str| {
            facts
                .id(MjtObjBase::mjOBJ_BODY, name)
                .ok_or_else(|| SimError::Missing("body", name.into()))
        };
        let joints = d
            .joints
            .iter()
            .map(|name| joint(name))
            .collect::<Result<Vec<_>, _>>()?;
        let qpos = joints
            .iter()
            .map(|&j| model.jnt_qposadr()[j] as usize)
            .collect();
        let qvel = joints
            .iter()
            .map(|&j| model.jnt_dofadr()[j] as usize)
            .collect();
        let motor = joints
            .iter()
            .map(|&j| motor(model, j).unwrap_or_default())
            .collect();
        let Width::SlideJoints(fingers) = &d.gripper.width;
        let fingers = fingers
            .iter()
            .map(|f| joint(f).map(|j| model.jnt_qposadr()[j] as usize))
            .collect::<Result<Vec<_>, _>>()?;
        let (base, hand) = (body(&d.base)?, body(&d.hand.body)?);
        let links = path(model, base, hand);
        let chain = chain(model, d, &links, &joints)?;
        Ok(Arm {
            gripper: facts
                .id(MjtObjBase::mjOBJ_ACTUATOR, &d.gripper.actuator)
                .ok_or_else(|| SimError::Missing("actuator", d.gripper.actuator.clone()))?,
            hand: BodyId(links.len() - 1),
            root: model.body_rootid()[base] as usize,
            qpos,
            qvel,
            motor,
            fingers,
            links,
            chain: Arc::new(chain),
            description,
        })
    }

    /// Whether MuJoCo body `b` is the robot's.
    pub fn owns(&self, model: &MjModel, b: usize) -> bool {
        model.body_rootid()[b] as usize == self.root
    }

    /// The home posture (zero in the inert slots).
    pub fn home(&self) -> Joints {
        Joints::from_fn(|i, _| self.description.home.get(i).copied().unwrap_or(0.0))
    }

    /// The hand's collision spheres.
    pub fn spheres(&self) -> Vec<CollisionSphere> {
        self.description
            .collision
            .spheres
            .iter()
            .map(|s| CollisionSphere {
                body: self.hand,
                center: Vector3::from(s.center),
                radius: s.radius,
            })
            .collect()
    }

    /// The arm links' collision spheres (none when the description has none).
    pub fn link_spheres(&self) -> Vec<CollisionSphere> {
        let names = self.chain.names();
        self.description
            .collision
            .links
            .iter()
            .flat_map(|l| &l.spheres)
            .filter_map(|s| {
                Some(CollisionSphere {
                    body: BodyId(names.iter().position(|n| *n == s.body)?),
                    center: Vector3::from(s.center),
                    radius: s.radius,
                })
            })
            .collect()
    }

    /// The tool centre in the hand's frame.
    pub fn tcp(&self) -> Vector3<f64> {
        Vector3::from(self.description.hand.tcp)
    }
}

/// The bodies from `base` to `tip`, base first (the description's check has made sure `tip`
/// is below `base`).
fn path(model: &MjModel, base: usize, tip: usize) -> Vec<usize> {
    let mut up = vec![tip];
    let mut b = tip;
    while b != base && b != 0 {
        b = model.body_parentid()[b] as usize;
        up.push(b);
    }
    up.reverse();
    up
}

/// The chain along `links`: each body's placement and hinge as compiled, the base placed where
/// the (fixed) bodies above it put it.
fn chain(
    model: &MjModel,
    d: &Description,
    links: &[usize],
    joints: &[usize],
) -> Result<ChainModel, SimError> {
    let placement = |b: usize| isometry(model.body_pos()[b], model.body_quat()[b]);
    let mut mount = placement(links[0]);
    let mut above = model.body_parentid()[links[0]] as usize;
    while above != 0 {
        if model.body_jntnum()[above] != 0 {
            return Err(robot_problem(
                d,
                "/base",
                "the base hangs from a moving body",
            ));
        }
        mount = placement(above) * mount;
        above = model.body_parentid()[above] as usize;
    }
    let mut specs = Vec::with_capacity(links.len());
    for (i, &b) in links.iter().enumerate() {
        let name = model
            .id_to_name(MjtObjBase::mjOBJ_BODY, b)
            .unwrap_or_default()
            .to_string();
        let own: Vec<usize> = (0..model.ffi().njnt as usize)
            .filter(|&j| model.jnt_bodyid()[j] as usize == b)
            .collect();
        let hinge = match own.as_slice() {
            [] => None,
            [j] if joints.contains(j) => Some(HingeSpec {
                axis: Vector3::from(model.jnt_axis()[*j]),
                anchor: Vector3::from(model.jnt_pos()[*j]),
                reference: model.qpos0()[model.jnt_qposadr()[*j] as usize],
            }),
            _ => {
                return Err(robot_problem(
                    d,
                    "/joints",
                    &format!(
                        "body `{name}` on the way to the hand moves by joints the description does not list as the arm's"
                    ),
                ));
            }
        };
        specs.push(LinkSpec {
            name,
            parent: i.checked_sub(1),
            placement: if i == 0 { mount } else { placement(b) },
            hinge,
        });
    }
    let limits = limits(model, d, joints);
    ChainModel::new(&specs, limits).map_err(|e| robot_problem(d, "/joints", &e.to_string()))
}

/// Position limits from the model; the rest from the description.
fn limits(model: &MjModel, d: &Description, joints: &[usize]) -> JointLimits {
    let range = |i: usize| match joints.get(i) {
        Some(&j) if model.jnt_limited()[j] => model.jnt_range()[j],
        _ => [-UNLIMITED, UNLIMITED],
    };
    let l = &d.limits;
    let given = |values: &[f64], i: usize| values.get(i).copied().unwrap_or(1.0);
    let mut limits = JointLimits {
        position_min: Joints::from_fn(|i, _| range(i)[0]),
        position_max: Joints::from_fn(|i, _| range(i)[1]),
        velocity: Joints::from_fn(|i, _| given(&l.velocity, i)),
        acceleration: Joints::from_fn(|i, _| given(&l.acceleration, i)),
        torque: Joints::from_fn(|i, _| given(&l.torque, i)),
    };
    limits.leave_inert(joints.len());
    limits
}

pub(crate) fn robot_problem(d: &Description, pointer: &str, message: &str) -> SimError {
    SimError::Robot(d.name.clone(), vec![robots::Problem::new(pointer, message)])
}
