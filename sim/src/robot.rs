//! A robot by name: its description, its model's MJCF, and what it is once compiled (for
//! `taskmap robots show` and `bench step`).

use std::sync::Arc;

use robots::Description;
use runtime::robot::{DOF, Joints};

use crate::arm::robot_problem;
use crate::error::SimError;
use crate::mujoco_world::MujocoWorld;

/// A robot's chain, hand and home, read from its compiled model: what `bench step` times a
/// control step on.
pub fn bench_arm(description: Arc<Description>) -> Result<runtime::fixture::Arm, SimError> {
    let xml = model_xml(
        &description,
        "",
        crate::mjcf::Look::Primitives,
        crate::mjcf::Collision::Primitives,
    )?;
    let mj = MujocoWorld::from_xml(&xml, description.clone())?;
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
    Ok(Arc::new(robots::Registry::shipped().find(name_or_path)?))
}

/// The MJCF of the robot a description names, with a scene's bodies in it.
pub fn model_xml(
    robot: &Description,
    scene_xml: &str,
    look: crate::mjcf::Look,
    collision: crate::mjcf::Collision,
) -> Result<String, SimError> {
    match &robot.model {
        robots::ModelSource::Generated(writer) => {
            crate::mjcf::generated(writer, scene_xml, look, collision).ok_or_else(|| {
                robot_problem(
                    robot,
                    "/model/generated",
                    &format!("taskmap has no model writer `{writer}`; it has `panda`"),
                )
            })
        }
    }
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
    /// The hand's height above the base at home (m).
    pub home_tcp: [f64; 3],
}

/// Compiles a robot's model alone and reads what it is.
pub fn summary(description: Arc<Description>) -> Result<Summary, SimError> {
    use runtime::robot::Robot;
    let xml = model_xml(
        &description,
        "",
        crate::mjcf::Look::Primitives,
        crate::mjcf::Collision::Primitives,
    )?;
    let mut mj = MujocoWorld::from_xml(&xml, description.clone())?;
    let home = mj.arm.home();
    mj.set_state(&home, &Joints::zeros());
    let model = mj.data.model();
    let mass = (0..model.ffi().nbody as usize)
        .filter(|&b| mj.arm.owns(model, b))
        .map(|b| model.body_mass()[b])
        .sum();
    let limits = mj.limits().clone();
    let tcp = mj.pose(mj.hand()).transform_point(&mj.arm.tcp().into());
    Ok(Summary {
        name: description.name.clone(),
        title: description.title.clone(),
        joints: (0..DOF)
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
    })
}
