//! A robot description against the model it names: each way the two can disagree is refused
//! with the description's JSON pointer, before anything is simulated.

use std::sync::Arc;

use robots::Description;
use serde_json::{Value, json};
use sim::mujoco_world::{MujocoWorld, SimError};

/// The shipped Panda's description with the values at some pointers replaced.
fn panda_with(changes: &[(&str, Value)]) -> Description {
    let text = std::fs::read_to_string(robots::Registry::shipped().dir("panda").join("robot.json"))
        .expect("the shipped Panda's description");
    let mut v: Value = serde_json::from_str(&text).expect("JSON");
    for (pointer, value) in changes {
        *v.pointer_mut(pointer).expect("the value exists") = value.clone();
    }
    serde_json::from_value(v).expect("still a description's shape")
}

fn problems(description: Description) -> Vec<robots::Problem> {
    let xml = sim::mjcf::model(
        "",
        sim::mjcf::Look::Primitives,
        sim::mjcf::Collision::Primitives,
    );
    match MujocoWorld::from_xml(&xml, Arc::new(description)) {
        Err(SimError::Robot(_, problems)) => problems,
        Err(other) => panic!("expected the description's problems, got {other}"),
        Ok(_) => panic!("the model accepted a description that does not fit it"),
    }
}

#[test]
fn every_disagreement_with_the_model_is_located() {
    let cases = [
        (
            "/base",
            json!("panda_link_zero"),
            "/base",
            "no body `panda_link_zero`",
        ),
        (
            "/joints/3",
            json!("panda_joint_four"),
            "/joints/3",
            "no joint `panda_joint_four`",
        ),
        (
            "/joints/6",
            json!("panda_finger_joint1"),
            "/joints/6",
            "slide joint",
        ),
        ("/joints/3", json!("panda_joint3"), "/joints/3", "not below"),
        (
            "/collision/geometry/0",
            json!("panda_palm"),
            "/collision/geometry/0",
            "no body `panda_palm`",
        ),
        (
            "/collision/geometry/0",
            json!("panda_link7"),
            "/collision/geometry/0",
            "does not move with the hand",
        ),
        (
            "/collision/links/spheres/0/body",
            json!("panda_link0"),
            "/collision/links/spheres/0/body",
            "not a body the arm's joints move",
        ),
        (
            "/hand/body",
            json!("panda_link3"),
            "/hand/body",
            "not on the arm's chain",
        ),
        (
            "/hand/body",
            json!("panda_palm"),
            "/hand/body",
            "no body `panda_palm`",
        ),
        (
            "/gripper/actuator",
            json!("hand_motor"),
            "/gripper/actuator",
            "no actuator",
        ),
        (
            "/gripper/width/slide_joints/0",
            json!("finger_left"),
            "/gripper/width/slide_joints/0",
            "no joint",
        ),
        (
            "/gripper/width/slide_joints/1",
            json!("panda_joint7"),
            "/gripper/width/slide_joints/1",
            "not a slide",
        ),
        (
            "/model/generated",
            json!("kuka"),
            "/model/generated",
            "no model writer `kuka`",
        ),
    ];
    for (pointer, value, at, says) in cases {
        // Swapping two joints: the second of them is then above the first.
        let mut changes = vec![(pointer, value.clone())];
        if pointer == "/joints/3" && value == json!("panda_joint3") {
            changes.push(("/joints/2", json!("panda_joint4")));
        }
        let description = panda_with(&changes);
        let found = if pointer == "/model/generated" {
            match sim::robot::compile(
                &description,
                "",
                sim::mjcf::Look::Primitives,
                sim::mjcf::Collision::Primitives,
            ) {
                Err(SimError::Robot(_, problems)) => problems,
                other => panic!(
                    "expected a refusal of the model writer, got {:?}",
                    other.map(|_| ())
                ),
            }
        } else {
            problems(description)
        };
        assert!(
            found
                .iter()
                .any(|p| p.pointer == at && p.message.contains(says)),
            "{pointer} = {value}: expected `{says}` at {at}, got {found:?}"
        );
    }
}

#[test]
fn the_panda_resolves_with_its_hand_past_seven_joints() {
    let summary = sim::robot::summary(sim::robot::description("panda").unwrap()).unwrap();
    assert_eq!(summary.joints.len(), 7);
    assert_eq!(
        summary.links.first().map(String::as_str),
        Some("panda_link0")
    );
    assert_eq!(summary.links.last().map(String::as_str), Some("panda_hand"));
    // Gaz et al.'s link masses, the base's and the hand's: 21.35 kg.
    assert!((18.0..25.0).contains(&summary.mass), "{}", summary.mass);
}

/// A random posture 0.05 rad inside the joint limits (within ±3 rad).
fn within_limits(
    limits: &runtime::robot::JointLimits,
    rng: &mut relations_core::sample::Sampler,
) -> runtime::robot::Joints {
    runtime::robot::Joints::from_fn(|i, _| {
        let (lo, hi) = (
            limits.position_min[i].max(-3.0),
            limits.position_max[i].min(3.0),
        );
        rng.uniform(lo + 0.05, hi - 0.05)
    })
}

/// Every shipped arm's chain, as the controller reads it from the compiled model, against
/// MuJoCo's own `mj_jac` for every link at random states.
#[test]
fn every_shipped_arm_s_chain_is_mujoco_s_kinematics() {
    use relations_core::sample::Sampler;
    use runtime::robot::{BodyId, Joints, Robot};
    let names = robots::Registry::shipped().names();
    assert!(names.len() >= 2, "{names:?}");
    for name in names {
        let description = sim::robot::description(&name).unwrap();
        let mut mj = sim::robot::alone(description).unwrap_or_else(|e| panic!("{name}: {e}"));
        let limits = mj.limits().clone();
        let links = mj.arm.chain.names().to_vec();
        let mut rng = Sampler::new(17);
        for _ in 0..20 {
            let q = within_limits(&limits, &mut rng);
            mj.set_state(&q, &Joints::zeros());
            for (b, link) in links.iter().enumerate() {
                let body = BodyId(b);
                let point = mj.pose(body).translation.vector
                    + nalgebra::Vector3::new(rng.uniform(-0.1, 0.1), 0.05, rng.uniform(-0.1, 0.1));
                let (ours, theirs) = (mj.jacobian(body, &point), mj.mj_jacobian(body, &point));
                assert!(
                    (ours - theirs).amax() < 1e-9,
                    "{name} `{link}`: the chain's Jacobian differs from mj_jac by {:e}",
                    (ours - theirs).amax()
                );
            }
        }
    }
}

/// The torque that holds each shipped arm's weight (what a robot that compensates its own
/// gravity is not sent) is MuJoCo's bias force at rest, at random states.
#[test]
fn every_shipped_arm_s_gravity_torque_is_mujoco_s_bias_at_rest() {
    use relations_core::sample::Sampler;
    use runtime::robot::{Joints, Robot};
    for name in robots::Registry::shipped().names() {
        let description = sim::robot::description(&name).unwrap();
        let mut mj = sim::robot::alone(description).unwrap_or_else(|e| panic!("{name}: {e}"));
        let limits = mj.limits().clone();
        let mut rng = Sampler::new(23);
        for _ in 0..20 {
            let q = within_limits(&limits, &mut rng);
            mj.set_state(&q, &Joints::zeros());
            let ours = mj.gravity_torque();
            let bias = mj.data.qfrc_bias();
            for (i, &dof) in mj.arm.qvel.iter().enumerate() {
                assert!(
                    (ours[i] - bias[dof]).abs() < 1e-9,
                    "{name} joint {i}: gravity {} against MuJoCo's {}",
                    ours[i],
                    bias[dof]
                );
            }
        }
    }
}

#[test]
fn the_mount_moves_the_whole_arm() {
    let panda = sim::robot::description("panda").unwrap();
    let mut mounted = (*panda).clone();
    mounted.mount.position = [-0.1, 0.05, 0.2];
    let (at, moved) = (
        sim::robot::summary(panda).unwrap().home_tcp,
        sim::robot::summary(std::sync::Arc::new(mounted))
            .unwrap()
            .home_tcp,
    );
    for (axis, shift) in [-0.1, 0.05, 0.2].iter().enumerate() {
        assert!(
            (moved[axis] - at[axis] - shift).abs() < 1e-9,
            "axis {axis}: {at:?} → {moved:?}"
        );
    }
}
