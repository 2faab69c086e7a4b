//! A robot by name: its description, its model's MJCF, and what it is once compiled (for
//! `taskmap robots show` and `bench step`).

use std::sync::Arc;

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_editing::Attach;
use robots::Description;
use runtime::robot::Joints;

use crate::arm::robot_problem;
use crate::error::SimError;
use crate::mujoco_world::MujocoWorld;

/// A robot's chain, hand and home, read from its compiled model: what `bench step` times a
/// control step on.
pub fn bench_arm(description: Arc<Description>) -> Result<runtime::fixture::Arm, SimError> {
    let mj = alone(description.clone())?;
    let mut robot = runtime::chain::Chain::new(mj.arm.chain.clone());
    let home = mj.arm.home();
    runtime::robot::Robot::update(&mut robot, &home, &Joints::zeros());
    Ok(runtime::fixture::Arm {
        robot,
        hand: description.hand.body.clone(),
        tcp: mj.arm.tcp(),
        home,
    })
}

/// A shipped robot's description by name, or a description file's by path.
pub fn description(name_or_path: &str) -> Result<Arc<Description>, SimError> {
    Ok(Arc::new(robots::shipped(name_or_path)?))
}

/// The robot's model alone, in an empty scene drawn with primitives: what `robots show`,
/// `bench step` and the kinematics tests read it from.
pub fn alone(description: Arc<Description>) -> Result<MujocoWorld, SimError> {
    let model = compile(
        &description,
        "",
        crate::mjcf::Look::Primitives,
        crate::mjcf::Collision::Primitives,
    )?;
    MujocoWorld::from_model_with(model, description, |_| {})
}

/// Where `scripts/setup.sh` puts other arms' models (`TASKMAP_ROBOT_ASSETS` overrides):
/// robosuite's under `robosuite/`, the FR3's from franka-sim's URDF under `franka-sim/`.
pub fn assets_dir() -> std::path::PathBuf {
    std::env::var_os("TASKMAP_ROBOT_ASSETS")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../.deps"))
}

/// The compiled model of the robot a description names, in a scene, its base moved by the
/// description's mount.
pub fn compile(
    robot: &Description,
    scene_xml: &str,
    look: crate::mjcf::Look,
    collision: crate::mjcf::Collision,
) -> Result<MjModel, SimError> {
    let mut model = unmounted(robot, scene_xml, look, collision)?;
    let base = model
        .name_to_id(MjtObjBase::mjOBJ_BODY, &robot.base)
        .ok_or_else(|| {
            robot_problem(
                robot,
                "/base",
                &format!("the model has no body `{}`", robot.base),
            )
        })?;
    let pos = &mut model.body_pos_mut()[base];
    for (p, m) in pos.iter_mut().zip(robot.mount.position) {
        *p += m;
    }
    Ok(model)
}

fn unmounted(
    robot: &Description,
    scene_xml: &str,
    look: crate::mjcf::Look,
    collision: crate::mjcf::Collision,
) -> Result<MjModel, SimError> {
    let model_error = |e: &dyn std::fmt::Display| SimError::Model(e.to_string());
    match &robot.model {
        robots::ModelSource::Generated(writer) => {
            let xml =
                crate::mjcf::generated(writer, scene_xml, look, collision).ok_or_else(|| {
                    robot_problem(
                        robot,
                        "/model/generated",
                        &format!("taskmap has no model writer `{writer}`; it has `panda`"),
                    )
                })?;
            MjModel::from_xml_string(&xml).map_err(|e| model_error(&e))
        }
        robots::ModelSource::Composed(c) => {
            let world = crate::mjcf::world(scene_xml, look, crate::mjcf::RobotParts::default());
            let mut spec = MjSpec::from_xml_string(&world).map_err(|e| model_error(&e))?;
            let mut arm = arm_spec(robot, c)?;
            let mut gripper = gripper_spec(robot, c)?;
            arm.body_mut(&c.at)
                .ok_or_else(|| {
                    robot_problem(
                        robot,
                        "/model/composed/at",
                        &format!("the arm has no body `{}`", c.at),
                    )
                })?
                .add_frame()
                .with_quat(c.at_quaternion)
                .attach_by_deep_copy(&mut gripper, &c.gripper_prefix, "")
                .map_err(|e| model_error(&e))?;
            spec.world_body_mut()
                .add_frame()
                .attach_by_deep_copy(&mut arm, &c.arm_prefix, "")
                .map_err(|e| model_error(&e))?;
            spec.compile().map_err(|e| model_error(&e))
        }
    }
}

/// The arm's spec, with the joint dynamics the description adds to it.
fn arm_spec(robot: &Description, c: &robots::Composition) -> Result<MjSpec, SimError> {
    let path = assets_dir().join(&c.arm);
    if !path.is_file() {
        return Err(robot_problem(
            robot,
            "/model/composed/arm",
            &format!(
                "{} is not installed: scripts/setup.sh unpacks it",
                path.display()
            ),
        ));
    }
    let mut arm = MjSpec::from_xml(&path).map_err(|e| SimError::Model(e.to_string()))?;
    for (i, name) in robot.joints.iter().enumerate() {
        let own = name.strip_prefix(c.arm_prefix.as_str()).unwrap_or(name);
        let joint = arm.joint_mut(own).ok_or_else(|| {
            robot_problem(
                robot,
                &format!("/joints/{i}"),
                &format!("the arm's MJCF has no joint `{name}`"),
            )
        })?;
        joint.set_armature(c.armature.get(i).copied().unwrap_or_default());
        joint.damping_mut()[0] = c.damping;
        joint.set_frictionloss(c.frictionloss);
    }
    Ok(arm)
}

/// The gripper's spec from taskmap's writer of that name.
fn gripper_spec(robot: &Description, c: &robots::Composition) -> Result<MjSpec, SimError> {
    let xml = match c.gripper.as_str() {
        "franka_hand" => crate::mjcf::franka_hand_model(),
        other => {
            return Err(robot_problem(
                robot,
                "/model/composed/gripper",
                &format!("taskmap has no gripper writer `{other}`; it has `franka_hand`"),
            ));
        }
    };
    MjSpec::from_xml_string(&xml).map_err(|e| SimError::Model(e.to_string()))
}

/// What a robot is once its model is compiled: for `taskmap robots show`.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Summary {
    /// The description's name.
    pub name: String,
    /// Its title.
    pub title: String,
    /// Per joint: name, lower and upper position limit (rad), velocity and torque limits.
    pub joints: Vec<(String, f64, f64, f64, f64)>,
    /// The chain's links, base to hand.
    pub links: Vec<String>,
    /// Total mass of the robot's bodies (kg).
    pub mass: f64,
    /// The tool centre at home, in the world (m).
    pub home_tcp: [f64; 3],
    /// The hand's approach axis at home, in the world.
    pub home_approach: [f64; 3],
}

/// Compiles a robot's model alone and reads what it is.
pub fn summary(description: Arc<Description>) -> Result<Summary, SimError> {
    use runtime::robot::Robot;
    let mut mj = alone(description.clone())?;
    let home = mj.arm.home();
    mj.set_state(&home, &Joints::zeros());
    let model = mj.data.model();
    let mass = (0..model.ffi().nbody as usize)
        .filter(|&b| mj.arm.owns(model, b))
        .map(|b| model.body_mass()[b])
        .sum();
    let limits = mj.limits().clone();
    let hand = mj.pose(mj.hand());
    let tcp = hand.transform_point(&mj.arm.tcp().into());
    let approach = hand.rotation * nalgebra::Vector3::from(description.hand.approach);
    Ok(Summary {
        name: description.name.clone(),
        title: description.title.clone(),
        joints: (0..description.joints.len())
            .map(|i| {
                (
                    description.joints[i].clone(),
                    limits.position_min[i],
                    limits.position_max[i],
                    limits.velocity[i],
                    limits.torque[i],
                )
            })
            .collect(),
        links: mj.arm.chain.names().to_vec(),
        mass,
        home_tcp: [tcp.x, tcp.y, tcp.z],
        home_approach: [approach.x, approach.y, approach.z],
    })
}
