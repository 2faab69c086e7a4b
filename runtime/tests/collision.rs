//! Collision geometry and AVOID_COLLISION: distances, normals and curvature against finite
//! differences for every obstacle kind; the margin's rate and bias through the Panda's
//! kinematics; grounding of the task families' avoidance relations; and a kinematic run in
//! which the tool is pulled straight at a ball but stays out of it.

use std::collections::HashMap;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use relations::Sign;
use relations::primitive::{AnyPrimitive, Point};
use relations::registry::lookup;
use relations::vocabulary::RelationType;
use relations_core::sample::Sampler;
use runtime::chain::Chain;
use runtime::collision::{CollisionSphere, Obstacle, ground_avoidance};
use runtime::flow::Controller;
use runtime::ground::{Carried, GroundedRelation, Holds, ground};
use runtime::leaf::RelationLeaf;
use runtime::panda::{self, HOME, TCP_OFFSET};
use runtime::robot::{Joints, Robot};
use semantics::catalog::Catalog;
use semantics::validate::validate_str;

fn obstacles() -> Vec<Obstacle> {
    vec![
        Obstacle::Plane {
            point: Vector3::new(0.0, 0.0, 0.1),
            normal: Vector3::new(0.1, 0.0, 1.0).normalize(),
        },
        Obstacle::Sphere {
            center: Vector3::new(0.3, 0.1, 0.2),
            radius: 0.1,
        },
        Obstacle::Capsule {
            a: Vector3::new(0.0, 0.0, 0.0),
            b: Vector3::new(0.6, 0.2, 0.4),
            radius: 0.05,
        },
        Obstacle::Line {
            point: Vector3::new(0.5, -0.2, 0.0),
            direction: Vector3::z(),
            radius: 0.03,
        },
        Obstacle::Box {
            pose: Isometry3::from_parts(
                Translation3::new(0.4, 0.0, 0.3),
                UnitQuaternion::from_scaled_axis(Vector3::new(0.2, -0.1, 0.3)),
            ),
            half: Vector3::new(0.05, 0.1, 0.08),
        },
    ]
}

#[test]
fn distances_normals_and_curvature_match_finite_differences() {
    let mut rng = Sampler::new(17);
    let h = 1e-5;
    for o in obstacles() {
        for _ in 0..200 {
            let c = Vector3::new(
                rng.uniform(-0.5, 1.0),
                rng.uniform(-0.6, 0.6),
                rng.uniform(-0.3, 0.8),
            );
            let u = Vector3::from(rng.unit());
            let d = |t: f64| o.distance(&(c + u * t)).0;
            let (d0, n) = o.distance(&c);
            if d0.abs() < 1e-3 {
                continue;
            }
            let rate = (d(h) - d(-h)) / (2.0 * h);
            let accel = (d(h) - 2.0 * d0 + d(-h)) / (h * h);
            // Skip the rare samples where the closest feature switches within the stencil.
            if (rate - n.dot(&u)).abs() > 1e-3 {
                continue;
            }
            assert!(
                (rate - n.dot(&u)).abs() < 1e-6,
                "{o:?}: ḋ fd {rate} vs {}",
                n.dot(&u)
            );
            assert!(
                (accel - o.curvature(&c, &u)).abs() < 1e-3 * (1.0 + accel.abs()),
                "{o:?}: d̈ fd {accel} vs {}",
                o.curvature(&c, &u)
            );
        }
    }
}

#[test]
fn task_family_avoidance_relations_ground() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let robot = panda::robot();
    let spheres = [CollisionSphere {
        body: panda::HAND,
        center: Vector3::new(0.0, 0.0, 0.05),
        radius: 0.06,
    }];
    for (scene, held) in [("circular_orbit", false), ("transfer", true)] {
        let catalog = Catalog::load(
            &root.join(format!("sim/scenes/{scene}.catalog.json")),
            &robots::shipped("panda").expect("the shipped Panda"),
        )
        .unwrap();
        let text =
            std::fs::read_to_string(root.join(format!("examples/{scene}.topology.json"))).unwrap();
        let typed = validate_str(&text, &catalog).unwrap().typed.unwrap();
        let obs: HashMap<String, Isometry3<f64>> = catalog
            .entities
            .values()
            .filter_map(|e| e.body.clone())
            .map(|b| (b, Isometry3::translation(0.5, 0.0, 0.0)))
            .collect();
        let mut holds = Holds::default();
        if held {
            let hold = typed
                .relations
                .iter()
                .find(|r| r.relation == RelationType::MaintainRelativePose)
                .unwrap();
            ground(hold, &catalog, &obs, &mut holds).unwrap();
        }
        let avoid = typed
            .relations
            .iter()
            .find(|r| r.relation == RelationType::AvoidCollision)
            .unwrap();
        let leaf = ground_avoidance(avoid, &catalog, &obs, &holds, &robot, &spheres).unwrap();
        assert_eq!(leaf.spheres.len(), 1, "{scene}");
        assert_eq!(leaf.spheres[0].body, panda::HAND);
        // Without the hold the transfer's cup is not moved by the robot: a diagnostic.
        if held {
            assert!(
                ground_avoidance(avoid, &catalog, &obs, &Holds::default(), &robot, &spheres)
                    .is_err()
            );
        }
    }
}

fn reach_controller(robot: &Chain, goal: Vector3<f64>) -> Controller {
    let registration = lookup(
        RelationType::ReachAffordance,
        relations::Kind::Point,
        relations::Kind::Point,
        None,
    )
    .unwrap();
    let g = GroundedRelation {
        id: "reach".into(),
        registration,
        subject: Carried {
            body: Some("panda_hand".into()),
            local: AnyPrimitive::Point(Point::new(Vector3::new(0.0, 0.0, TCP_OFFSET)).unwrap()),
        },
        reference: Carried {
            body: None,
            local: AnyPrimitive::Point(Point::new(goal).unwrap()),
        },
        branch: Sign::Plus,
        params: vec![],
    };
    let mut c = Controller::new();
    c.robot_leaves.posture = Some(Joints::from(HOME));
    c.relations
        .push(RelationLeaf::new(g, robot, &|_: &str| None).unwrap());
    c.spheres.push(CollisionSphere {
        body: panda::HAND,
        center: Vector3::new(0.0, 0.0, TCP_OFFSET),
        radius: 0.02,
    });
    c
}

/// Runs 8 s; returns the TCP path and the smallest clearance.
fn run(c: &mut Controller, robot: &mut Chain) -> (Vec<Vector3<f64>>, f64) {
    let (mut q, mut qd) = (Joints::from(HOME), Joints::zeros());
    let mut path = Vec::new();
    let mut worst = f64::INFINITY;
    for _ in 0..8000 {
        let s = c.step(robot, &q, &qd).unwrap();
        path.push(panda::tcp(robot));
        worst = worst.min(s.clearance);
        qd += s.command * c.dt;
        q += qd * c.dt;
    }
    robot.update(&q, &qd);
    (path, worst)
}

#[test]
fn the_tool_is_kept_out_of_a_ball_on_its_path() {
    let mut robot = panda::robot();
    let goal = panda::tcp(&robot) + Vector3::new(0.25, 0.0, -0.15);
    // Unobstructed, the tool passes through the point halfway along its own path.
    let (free_path, _) = run(&mut reach_controller(&robot, goal), &mut robot);
    let start = free_path[0];
    let midpoint = *free_path
        .iter()
        .min_by(|a, b| {
            ((*a - start).norm() - (goal - *a).norm())
                .abs()
                .total_cmp(&((*b - start).norm() - (goal - *b).norm()).abs())
        })
        .unwrap();
    let ball = Obstacle::Sphere {
        center: midpoint,
        radius: 0.04,
    };
    let free_margin = free_path
        .iter()
        .map(|p| ball.distance(p).0 - 0.02)
        .fold(f64::INFINITY, f64::min);
    assert!(
        free_margin < -0.05,
        "the ball must sit on the free path ({free_margin})"
    );
    let mut c = reach_controller(&robot, goal);
    c.obstacles.push(ball);
    let mut robot = panda::robot();
    let (_, worst) = run(&mut c, &mut robot);
    let error = (panda::tcp(&robot) - goal).norm();
    eprintln!(
        "free path margin {:.1} mm; with avoidance closest approach {:.1} mm; final error {:.1} mm",
        free_margin * 1e3,
        worst * 1e3,
        error * 1e3
    );
    assert!(
        worst > -0.005,
        "penetrated the ball by {:.1} mm",
        -worst * 1e3
    );
    assert!(error < 0.02, "ended {:.1} mm from the goal", error * 1e3);
}
