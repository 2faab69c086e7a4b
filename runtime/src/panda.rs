//! A Franka Emika Panda without a simulator, for tests and benchmarks: Franka's published
//! modified-DH table and limits, read into the generic [`Chain`] that the simulator builds
//! from its compiled model. Nothing in a run's control loop reads this table.
//!
//! Frame i−1 → i is RotX(α)·TransX(a)·TransZ(d)·RotZ(θ); joint i turns about z of frame i.
//! Bodies: `panda_link0` (base) … `panda_link7`, `panda_hand` (flange turned −45° about z,
//! as on the real arm), with the tool centre 0.1034 m along the hand's z.

use std::sync::Arc;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::chain::{Chain, ChainModel, HingeSpec, LinkSpec};
use crate::robot::{BodyId, DOF, JointLimits, Joints, Robot};

/// (a, d, α) of joints 1..7 and the flange (Franka's modified-DH table).
pub const DH: [(f64, f64, f64); 8] = [
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -std::f64::consts::FRAC_PI_2),
    (0.0, 0.316, std::f64::consts::FRAC_PI_2),
    (0.0825, 0.0, std::f64::consts::FRAC_PI_2),
    (-0.0825, 0.384, -std::f64::consts::FRAC_PI_2),
    (0.0, 0.0, std::f64::consts::FRAC_PI_2),
    (0.088, 0.0, std::f64::consts::FRAC_PI_2),
    (0.0, 0.107, 0.0),
];

/// The home configuration.
pub const HOME: [f64; DOF] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// Distance from the hand frame to the tool centre between the fingertips (m).
pub const TCP_OFFSET: f64 = 0.1034;

/// Body names, indexed by [`BodyId`].
pub const BODIES: [&str; 9] = [
    "panda_link0",
    "panda_link1",
    "panda_link2",
    "panda_link3",
    "panda_link4",
    "panda_link5",
    "panda_link6",
    "panda_link7",
    "panda_hand",
];

/// Franka's published limits.
pub fn limits() -> JointLimits {
    JointLimits {
        position_min: Joints::from([
            -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973,
        ]),
        position_max: Joints::from([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]),
        velocity: Joints::from([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]),
        acceleration: Joints::from([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]),
        torque: Joints::from([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]),
    }
}

/// The hand's body.
pub const HAND: BodyId = BodyId(8);

/// The Panda's links from the DH table: each link's placement is its DH transform at θ = 0,
/// turned by a hinge about its own z; the hand is fixed past the flange.
pub fn links() -> Vec<LinkSpec> {
    let z_hinge = Some(HingeSpec {
        axis: Vector3::z(),
        anchor: Vector3::zeros(),
        reference: 0.0,
    });
    let mut links = vec![LinkSpec {
        name: BODIES[0].into(),
        parent: None,
        placement: Isometry3::identity(),
        hinge: None,
    }];
    for (i, &(a, d, alpha)) in DH[..DOF].iter().enumerate() {
        links.push(LinkSpec {
            name: BODIES[i + 1].into(),
            parent: Some(i),
            placement: dh(a, d, alpha),
            hinge: z_hinge,
        });
    }
    let (a, d, alpha) = DH[DOF];
    links.push(LinkSpec {
        name: BODIES[8].into(),
        parent: Some(DOF),
        placement: dh(a, d, alpha)
            * UnitQuaternion::from_scaled_axis(Vector3::z() * -std::f64::consts::FRAC_PI_4),
        hinge: None,
    });
    links
}

/// The Panda's chain model.
pub fn model() -> ChainModel {
    ChainModel::new(&links(), limits()).expect("the DH table is a serial chain of seven joints")
}

/// A Panda at home, at rest, base at the world origin.
pub fn robot() -> Chain {
    let mut chain = Chain::new(Arc::new(model()));
    chain.update(&Joints::from(HOME), &Joints::zeros());
    chain
}

/// The tool centre point in the world after the last update.
pub fn tcp(robot: &Chain) -> Vector3<f64> {
    robot
        .pose(HAND)
        .transform_point(&nalgebra::Point3::new(0.0, 0.0, TCP_OFFSET))
        .coords
}

/// The flange pose (frame 8 before the hand's −45° turn).
pub fn flange(robot: &Chain) -> Isometry3<f64> {
    robot.pose(HAND) * UnitQuaternion::from_scaled_axis(Vector3::z() * std::f64::consts::FRAC_PI_4)
}

fn dh(a: f64, d: f64, alpha: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_scaled_axis(Vector3::x() * alpha),
    ) * Isometry3::from_parts(Translation3::new(a, 0.0, d), UnitQuaternion::identity())
}
