//! A scripted phase sequence on the Rust Panda, integrated kinematically at 1 kHz: reach a
//! point with the tool centre, then align the hand's plane with a tilted plane while keeping
//! the point. Every residual ends below its completion tolerance.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use relations::Sign;
use relations::primitive::{AnyPrimitive, Plane, Point};
use relations::registry::lookup;
use relations::vocabulary::RelationType;
use runtime::chain::Chain;
use runtime::collision::{CollisionSphere, Obstacle};
use runtime::executor::{ExecutorConfig, Outcome, PhaseExecutor, PhaseSpec, RelationStatus};
use runtime::flow::Controller;
use runtime::ground::{Carried, GroundedRelation};
use runtime::leaf::RelationLeaf;
use runtime::panda::{self, HOME, TCP_OFFSET};
use runtime::robot::{Joints, Robot};

fn hand(local: AnyPrimitive) -> Carried {
    Carried {
        body: Some("panda_hand".into()),
        local,
    }
}

fn world(local: AnyPrimitive) -> Carried {
    Carried { body: None, local }
}

/// A grounded relation whose branch is the one with the smaller residual at `robot`'s pose.
fn grounded(
    id: &str,
    t: RelationType,
    mode: Option<&str>,
    subject: Carried,
    reference: Carried,
    robot: &Chain,
) -> GroundedRelation {
    let registration = lookup(t, subject.local.kind(), reference.local.kind(), mode).unwrap();
    let params: Vec<f64> = registration
        .form
        .info()
        .params
        .iter()
        .map(|p| p.default.unwrap())
        .collect();
    let mut g = GroundedRelation {
        id: id.into(),
        registration,
        subject,
        reference,
        branch: Sign::Plus,
        params,
    };
    let s = g.subject.local.transformed(&robot.pose(panda::HAND));
    g.branch =
        runtime::ground::smaller_branch(g.registration.form, &s, &g.reference.local, &g.params)
            .unwrap();
    g
}

#[test]
fn reach_then_align_while_keeping_the_point() {
    let mut robot = panda::robot();
    let tcp = AnyPrimitive::Point(Point::new(Vector3::new(0.0, 0.0, TCP_OFFSET)).unwrap());
    let palm =
        AnyPrimitive::Plane(Plane::new(Vector3::new(0.0, 0.0, TCP_OFFSET), Vector3::z()).unwrap());
    let target = Vector3::new(0.45, 0.12, 0.32);
    let goal = AnyPrimitive::Point(Point::new(target).unwrap());
    let tilt = UnitQuaternion::from_scaled_axis(
        Vector3::new(1.0, 0.5, 0.0).normalize() * 25f64.to_radians(),
    );
    let tilted = AnyPrimitive::Plane(Plane::new(target, tilt * -Vector3::z()).unwrap());
    let reach = grounded(
        "reach",
        RelationType::ReachAffordance,
        None,
        hand(tcp.clone()),
        world(goal.clone()),
        &robot,
    );
    let align = grounded(
        "align",
        RelationType::AlignAffordances,
        Some("plane_normal_alignment"),
        hand(palm),
        world(tilted),
        &robot,
    );
    assert_eq!(
        align.registration.form.info().name,
        "plane_normal_alignment"
    );
    let none = |_: &str| -> Option<Isometry3<f64>> { None };
    let leaves = [
        RelationLeaf::new(reach.clone(), &robot, &none).unwrap(),
        RelationLeaf::new(align, &robot, &none).unwrap(),
    ];
    let phases = vec![
        PhaseSpec {
            name: "reach".into(),
            relations: vec![0],
            events: vec![],
        },
        PhaseSpec {
            name: "align".into(),
            relations: vec![0, 1],
            events: vec![],
        },
    ];
    let mut executor = PhaseExecutor::new(phases, 2, ExecutorConfig::default());
    let mut controller = Controller::new();
    controller.robot_leaves.posture = Some(Joints::from(HOME));
    controller.obstacles.push(Obstacle::Plane {
        point: Vector3::zeros(),
        normal: Vector3::z(),
    });
    controller.spheres.push(CollisionSphere {
        body: panda::HAND,
        center: Vector3::new(0.0, 0.0, 0.05),
        radius: 0.06,
    });
    controller.relations.push(leaves[0].clone());
    let (mut q, mut qd) = (Joints::from(HOME), Joints::zeros());
    let dt = controller.dt;
    let mut finished = false;
    let mut advanced_at = None;
    for k in 0..20_000 {
        let step = controller.step(&mut robot, &q, &qd).unwrap();
        let mut status = [RelationStatus::default(); 2];
        for leaf in &controller.relations {
            let which = if leaf.grounded().id == "reach" { 0 } else { 1 };
            status[which] = RelationStatus {
                complete: leaf.state.complete,
                uncertain: false,
                norm: leaf.state.norm,
                acknowledged: false,
            };
        }
        let t = k as f64 * dt;
        match executor.step(t, &status) {
            Outcome::Running => {}
            Outcome::Advanced { to: 1, .. } => {
                advanced_at = Some(t);
                controller.relations.push(leaves[1].clone());
            }
            Outcome::Advanced { .. } => unreachable!("two phases"),
            Outcome::Regressed { .. } => unreachable!("no recovery plan was given"),
            Outcome::Finished => {
                finished = true;
                eprintln!("reach complete at {advanced_at:?} s, aligned at {t:.3} s");
                break;
            }
            Outcome::Failed(report) => panic!("{report:?}"),
        }
        qd += step.command * dt;
        q += qd * dt;
    }
    assert!(finished, "did not finish; reach at {advanced_at:?}");
    robot.update(&q, &Joints::zeros());
    assert!(
        (panda::tcp(&robot) - target).norm() < 1e-3,
        "tcp {} vs {target}",
        panda::tcp(&robot)
    );
    let normal = robot.pose(panda::HAND).rotation * Vector3::z();
    let angle = normal
        .angle(&(tilt * -Vector3::z()))
        .min(normal.angle(&(tilt * Vector3::z())));
    assert!(
        angle < 0.5f64.to_radians(),
        "plane off by {} deg",
        angle.to_degrees()
    );
}
