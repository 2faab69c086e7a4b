//! A controller of a given size on an arm's chain (the Rust Panda unless another is given),
//! shared by the step benchmarks.

use nalgebra::{Isometry3, Vector3};
use relations::Sign;
use relations::primitive::{AnyPrimitive, Line, Plane, Point};
use relations::registry::lookup;
use relations::vocabulary::RelationType;

use crate::chain::Chain;
use crate::collision::{CollisionSphere, Obstacle};
use crate::flow::Controller;
use crate::ground::{Carried, GroundedRelation};
use crate::leaf::RelationLeaf;
use crate::panda::{self, HOME, TCP_OFFSET};
use crate::robot::{BodyId, Joints};

/// An arm to benchmark on: its chain, its hand's body and tool centre, and its home.
#[derive(Clone, Debug)]
pub struct Arm {
    /// The chain.
    pub robot: Chain,
    /// The hand's body name.
    pub hand: String,
    /// The tool centre in the hand's frame.
    pub tcp: Vector3<f64>,
    /// Home posture.
    pub home: Joints,
}

impl Arm {
    /// The Rust Panda.
    pub fn panda() -> Arm {
        Arm {
            robot: panda::robot(),
            hand: panda::BODIES[8].into(),
            tcp: Vector3::new(0.0, 0.0, TCP_OFFSET),
            home: Joints::from(HOME),
        }
    }
}

/// A relation leaf whose subject rides on the Panda's hand and whose reference is carried by
/// `reference_body` (a static body at the identity pose) or is world-fixed (`None`).
pub fn leaf_on_hand(
    t: RelationType,
    mode: Option<&str>,
    subject: AnyPrimitive,
    reference: AnyPrimitive,
    reference_body: Option<&str>,
    branch: Sign,
    robot: &Chain,
) -> RelationLeaf {
    leaf_on(
        panda::BODIES[8],
        (t, mode),
        (subject, reference),
        reference_body,
        branch,
        robot,
    )
}

/// A relation leaf whose subject rides on `hand`.
fn leaf_on(
    hand: &str,
    (t, mode): (RelationType, Option<&str>),
    (subject, reference): (AnyPrimitive, AnyPrimitive),
    reference_body: Option<&str>,
    branch: Sign,
    robot: &Chain,
) -> RelationLeaf {
    let registration = lookup(t, subject.kind(), reference.kind(), mode).expect("registered");
    let params = registration
        .form
        .info()
        .params
        .iter()
        .map(|p| p.default.unwrap_or(0.0))
        .collect();
    let g = GroundedRelation {
        id: registration.form.info().name.into(),
        registration,
        subject: Carried {
            body: Some(hand.into()),
            local: subject,
        },
        reference: Carried {
            body: reference_body.map(str::to_string),
            local: reference,
        },
        branch,
        params,
    };
    RelationLeaf::new(g, robot, &|_: &str| Some(Isometry3::identity())).expect("carriers resolve")
}

/// A relation leaf on the hand against a static reference, cycling through five forms.
pub fn hand_leaf(i: usize, arm: &Arm) -> RelationLeaf {
    let o = 0.01 * i as f64;
    let tcp = AnyPrimitive::Point(Point::new(arm.tcp).expect("finite"));
    let axis = AnyPrimitive::Line(Line::new(arm.tcp, Vector3::z()).expect("unit"));
    let palm = AnyPrimitive::Plane(Plane::new(arm.tcp, Vector3::z()).expect("unit"));
    let (t, mode, subject, reference) = match i % 5 {
        0 => (
            RelationType::ReachAffordance,
            None,
            tcp,
            AnyPrimitive::Point(Point::new(Vector3::new(0.4 + o, 0.1, 0.3)).expect("finite")),
        ),
        1 => (
            RelationType::AlignAffordances,
            Some("line_coincidence"),
            axis,
            AnyPrimitive::Line(
                Line::new(Vector3::new(0.4, 0.1 + o, 0.0), Vector3::z()).expect("unit"),
            ),
        ),
        2 => (
            RelationType::AlignAffordances,
            Some("plane_normal_alignment"),
            palm,
            AnyPrimitive::Plane(
                Plane::new(Vector3::new(0.4, 0.1, 0.1), Vector3::new(o, 0.0, 1.0)).expect("unit"),
            ),
        ),
        3 => (
            RelationType::AlignAffordances,
            Some("plane_coincidence"),
            palm,
            AnyPrimitive::Plane(
                Plane::new(Vector3::new(0.4, 0.1, 0.1 + o), Vector3::z()).expect("unit"),
            ),
        ),
        _ => (
            RelationType::ClearSupport,
            None,
            tcp,
            AnyPrimitive::Plane(Plane::new(Vector3::new(0.4, 0.1, o), Vector3::z()).expect("unit")),
        ),
    };
    leaf_on(
        &arm.hand,
        (t, mode),
        (subject, reference),
        Some("table"),
        Sign::Plus,
        &arm.robot,
    )
    .renamed(format!("leaf{i}"))
}

/// A controller on the Rust Panda with `leaves` relation leaves, joint limits, damping,
/// posture and 20 collision spheres (spread over the links) against the table plane, at a
/// generic state.
pub fn controller(leaves: usize) -> (Chain, Controller, Joints, Joints) {
    controller_on(&Arm::panda(), leaves)
}

/// [`controller`] on any arm.
pub fn controller_on(arm: &Arm, leaves: usize) -> (Chain, Controller, Joints, Joints) {
    let robot = arm.robot.clone();
    let links = robot.model().names().len();
    let mut c = Controller::new();
    c.relations = (0..leaves).map(|i| hand_leaf(i, arm)).collect();
    c.robot_leaves.posture = Some(arm.home);
    c.obstacles.push(Obstacle::Plane {
        point: Vector3::zeros(),
        normal: Vector3::z(),
    });
    for k in 0..20 {
        let body = BodyId(1 + k % (links - 1));
        c.spheres.push(CollisionSphere {
            body,
            center: Vector3::new(0.0, 0.0, 0.02 * (k / 8) as f64),
            radius: 0.06,
        });
    }
    let q = arm.home + Joints::from_element(0.05);
    let qd = Joints::from_element(0.1);
    (robot, c, q, qd)
}
