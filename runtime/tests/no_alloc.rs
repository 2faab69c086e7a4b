//! One control step allocates nothing: a counting global allocator sees zero allocations over
//! a thousand steps of a controller with relation leaves, robot leaves and collision spheres.

use std::alloc::System;

use nalgebra::Vector3;
use relations::Sign;
use relations::primitive::{AnyPrimitive, Line, Plane, Point};
use relations::vocabulary::RelationType;
use runtime::chain::Chain;
use runtime::collision::{CollisionSphere, Obstacle};
use runtime::flow::Controller;
use runtime::leaf::RelationLeaf;
use runtime::panda::{self, HOME, TCP_OFFSET};
use runtime::robot::{BodyId, Joints};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

fn leaf(
    t: RelationType,
    mode: Option<&str>,
    subject: AnyPrimitive,
    reference: AnyPrimitive,
    robot: &Chain,
) -> RelationLeaf {
    runtime::fixture::leaf_on_hand(
        t,
        mode,
        subject,
        reference,
        Some("table"),
        Sign::Plus,
        robot,
    )
}

#[test]
fn a_control_step_does_not_allocate() {
    let mut robot = panda::robot();
    let tcp = AnyPrimitive::Point(Point::new(Vector3::new(0.0, 0.0, TCP_OFFSET)).unwrap());
    let axis =
        AnyPrimitive::Line(Line::new(Vector3::new(0.0, 0.0, TCP_OFFSET), Vector3::z()).unwrap());
    let palm =
        AnyPrimitive::Plane(Plane::new(Vector3::new(0.0, 0.0, TCP_OFFSET), Vector3::z()).unwrap());
    let goal = AnyPrimitive::Point(Point::new(Vector3::new(0.4, 0.1, 0.3)).unwrap());
    let peg = AnyPrimitive::Line(Line::new(Vector3::new(0.4, 0.1, 0.0), Vector3::z()).unwrap());
    let top = AnyPrimitive::Plane(Plane::new(Vector3::new(0.4, 0.1, 0.1), Vector3::z()).unwrap());
    let mut c = Controller::new();
    c.relations.push(leaf(
        RelationType::ReachAffordance,
        None,
        tcp.clone(),
        goal,
        &robot,
    ));
    c.relations.push(leaf(
        RelationType::AlignAffordances,
        Some("line_coincidence"),
        axis,
        peg,
        &robot,
    ));
    c.relations.push(leaf(
        RelationType::AlignAffordances,
        Some("plane_normal_alignment"),
        palm,
        top.clone(),
        &robot,
    ));
    c.relations
        .push(leaf(RelationType::ClearSupport, None, tcp, top, &robot));
    c.robot_leaves.posture = Some(Joints::from(HOME));
    c.obstacles.push(Obstacle::Plane {
        point: Vector3::zeros(),
        normal: Vector3::z(),
    });
    for b in 1..9 {
        c.spheres.push(CollisionSphere {
            body: BodyId(b),
            center: Vector3::new(0.0, 0.0, 0.05),
            radius: 0.06,
        });
    }
    let (mut q, mut qd) = (Joints::from(HOME), Joints::zeros());
    for _ in 0..10 {
        let s = c.step(&mut robot, &q, &qd).unwrap();
        qd += s.command * c.dt;
        q += qd * c.dt;
    }
    let region = Region::new(GLOBAL);
    for _ in 0..1000 {
        let s = c.step(&mut robot, &q, &qd).unwrap();
        qd += s.command * c.dt;
        q += qd * c.dt;
    }
    let stats = region.change();
    // The counter does see allocations (so this test can fail).
    let probe = Region::new(GLOBAL);
    let v = std::hint::black_box(vec![0u8; 64]);
    assert!(probe.change().allocations >= 1 && v.len() == 64);
    assert_eq!(
        (stats.allocations, stats.reallocations),
        (0, 0),
        "{stats:?} in 1000 steps"
    );
}
