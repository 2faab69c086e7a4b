//! The coordinate-lock ablation in miniature on the Rust Panda: line coincidence keeps the
//! tool on a vertical peg axis while a contact relation seats it on a plane below. Locking
//! the axial translation (a freedom line coincidence leaves open) obstructs the seating, and
//! the lock's joint-space force opposes the seating relation's (cosine ≈ −1). A trace is
//! recorded and written as CSV.

use nalgebra::Vector3;
use relations::Sign;
use relations::primitive::{AnyPrimitive, Line, Plane, Point};
use relations::vocabulary::RelationType;
use runtime::chain::Chain;
use runtime::flow::Controller;
use runtime::leaf::RelationLeaf;
use runtime::lock::{CoordinateLock, LockCoordinate};
use runtime::panda::{self, HOME, TCP_OFFSET};
use runtime::rmp::Root;
use runtime::robot::{Joints, Robot};
use runtime::trace::Trace;

fn leaf(
    t: RelationType,
    mode: Option<&str>,
    subject: AnyPrimitive,
    reference: AnyPrimitive,
    branch: Sign,
    robot: &Chain,
) -> RelationLeaf {
    runtime::fixture::leaf_on_hand(t, mode, subject, reference, None, branch, robot)
}

/// Runs 6 s; returns the final seating gap and the worst cosine between lock and seat forces.
fn run(lock: bool, trace: Option<&mut Trace>) -> (f64, f64) {
    let mut robot = panda::robot();
    let home_tcp = panda::tcp(&robot);
    let axis =
        AnyPrimitive::Line(Line::new(Vector3::new(0.0, 0.0, TCP_OFFSET), Vector3::z()).unwrap());
    let tcp = AnyPrimitive::Point(Point::new(Vector3::new(0.0, 0.0, TCP_OFFSET)).unwrap());
    let peg = AnyPrimitive::Line(
        Line::new(
            Vector3::new(home_tcp.x + 0.02, home_tcp.y, 0.0),
            -Vector3::z(),
        )
        .unwrap(),
    );
    let seat = AnyPrimitive::Plane(
        Plane::new(Vector3::new(0.0, 0.0, home_tcp.z - 0.15), Vector3::z()).unwrap(),
    );
    let mut c = Controller::new();
    c.robot_leaves.posture = Some(Joints::from(HOME));
    c.relations.push(leaf(
        RelationType::AlignAffordances,
        Some("line_coincidence"),
        axis,
        peg,
        Sign::Plus,
        &robot,
    ));
    c.relations.push(leaf(
        RelationType::EstablishContact,
        None,
        tcp,
        seat,
        Sign::Plus,
        &robot,
    ));
    let locked = lock.then(|| {
        CoordinateLock::capture(
            &c.relations[0],
            &robot,
            LockCoordinate::PreservedAxis,
            &c.relations,
        )
        .unwrap()
    });
    let (mut q, mut qd) = (Joints::from(HOME), Joints::zeros());
    let mut worst_cos = 1.0f64;
    let mut trace = trace;
    for k in 0..6000 {
        let mut step = c.step(&mut robot, &q, &qd).unwrap();
        if let Some(l) = &locked {
            // Add the lock to the same root and re-solve.
            let mut root = *c.root();
            let lock_force = l.pull(&robot, &qd, &mut root);
            let mut seat_root = Root::default();
            let mut seat_leaf = c.relations[1].clone();
            seat_leaf.pull(&robot, &qd, 1e-3, &mut seat_root).unwrap();
            let (a, b) = (lock_force, seat_root.force);
            if a.norm() > 1e-6 && b.norm() > 1e-6 {
                worst_cos = worst_cos.min(a.dot(&b) / (a.norm() * b.norm()));
            }
            let mut m = root.metric();
            for i in 0..7 {
                m[(i, i)] += c.regularization;
            }
            let nominal = m.cholesky().unwrap().solve(&root.force);
            step.command = runtime::safety::limit(robot.limits(), c.dt, &q, &qd, &nominal, false).0;
        }
        qd += step.command * c.dt;
        q += qd * c.dt;
        if let Some(t) = trace.as_deref_mut()
            && k % 100 == 0
        {
            t.record(
                k as f64 * c.dt,
                0,
                (&q, &qd),
                &c,
                &[0, 1],
                step.interventions,
            );
        }
    }
    robot.update(&q, &qd);
    let (e, _, _) = c.relations[1].task_map(&robot).unwrap();
    (e.value[0].abs(), worst_cos)
}

#[test]
fn locking_a_preserved_coordinate_obstructs_progress() {
    let mut trace = Trace::with_capacity(vec!["lock".into(), "seat".into()], 60, 2);
    let (free, _) = run(false, Some(&mut trace));
    let (locked, cos) = run(true, None);
    eprintln!(
        "relation: terminal gap {:.3} mm; lock: {:.1} mm; cos(lock, seat) {cos:.4}",
        free * 1e3,
        locked * 1e3
    );
    assert!(free < 1e-3, "relation condition should seat: gap {free}");
    assert!(
        locked > 0.1,
        "the lock should hold the tool off the seat: gap {locked}"
    );
    assert!(cos < -0.99, "lock and seat forces should oppose: cos {cos}");
    let mut csv = Vec::new();
    trace.write_csv(&mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    assert!(text.starts_with("time,phase,q0,"));
    assert_eq!(text.lines().count(), 1 + 60 * 2);
}
