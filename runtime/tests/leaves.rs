//! Relation leaves on the Rust Panda: preserved freedoms get no metric weight after pullback,
//! J_q and b agree with finite differences through the kinematics, and stacked leaves keep
//! the rank of Table IV in joint space.

use nalgebra::{DMatrix, Isometry3, Vector3};
use relations::Sign;
use relations::primitive::{AnyPrimitive, Line, Plane, Point};
use relations::vocabulary::RelationType;
use relations_core::sample::Sampler;
use runtime::chain::Chain;
use runtime::leaf::RelationLeaf;
use runtime::panda::{self, TCP_OFFSET};
use runtime::rmp::Root;
use runtime::robot::{DOF, Joints, Robot};

fn leaf(
    t: RelationType,
    mode: Option<&str>,
    subject: AnyPrimitive,
    reference: AnyPrimitive,
    robot: &Chain,
    branch: Sign,
) -> RelationLeaf {
    runtime::fixture::leaf_on_hand(t, mode, subject, reference, None, branch, robot)
}

fn leaves(robot: &Chain) -> Vec<RelationLeaf> {
    let axis =
        AnyPrimitive::Line(Line::new(Vector3::new(0.0, 0.0, TCP_OFFSET), Vector3::z()).unwrap());
    let palm =
        AnyPrimitive::Plane(Plane::new(Vector3::new(0.0, 0.0, TCP_OFFSET), Vector3::z()).unwrap());
    let tcp = AnyPrimitive::Point(Point::new(Vector3::new(0.0, 0.0, TCP_OFFSET)).unwrap());
    let peg = AnyPrimitive::Line(Line::new(Vector3::new(0.5, 0.1, 0.0), -Vector3::z()).unwrap());
    let table = AnyPrimitive::Plane(Plane::new(Vector3::new(0.4, 0.0, 0.1), Vector3::z()).unwrap());
    vec![
        leaf(
            RelationType::AlignAffordances,
            Some("line_coincidence"),
            axis.clone(),
            peg.clone(),
            robot,
            Sign::Plus,
        ),
        leaf(
            RelationType::AlignAffordances,
            Some("line_parallelism"),
            axis,
            peg,
            robot,
            Sign::Plus,
        ),
        leaf(
            RelationType::AlignAffordances,
            Some("plane_coincidence"),
            palm.clone(),
            table.clone(),
            robot,
            Sign::Minus,
        ),
        leaf(
            RelationType::AlignAffordances,
            Some("plane_normal_alignment"),
            palm,
            table.clone(),
            robot,
            Sign::Minus,
        ),
        leaf(
            RelationType::EstablishContact,
            None,
            tcp,
            table,
            robot,
            Sign::Plus,
        ),
    ]
}

fn random_state(rng: &mut Sampler, robot: &Chain) -> (Joints, Joints) {
    let l = robot.limits();
    let q = Joints::from_fn(|i, _| rng.uniform(l.position_min[i] + 0.3, l.position_max[i] - 0.3));
    (q, Joints::from_fn(|_, _| rng.uniform(-1.0, 1.0)))
}

#[test]
fn preserved_freedoms_get_no_metric_weight_after_pullback() {
    let mut rng = Sampler::new(5);
    let mut robot = panda::robot();
    for _ in 0..10 {
        let (q, qd) = random_state(&mut rng, &robot);
        robot.update(&q, &qd);
        for mut l in leaves(&robot) {
            let mut root = Root::default();
            l.pull(&robot, &qd, 1e-3, &mut root).unwrap();
            let info = l.grounded().registration.form.info();
            let pose = robot.pose(panda::HAND);
            let s = l.grounded().subject.local.transformed(&pose);
            let r = l.grounded().reference.local.clone();
            let anchor = s.anchor().unwrap();
            // Joint motions that move the subject along a preserved freedom: A_s u = v.
            let a = DMatrix::from_fn(6, DOF, |i, k| robot.jacobian(panda::HAND, &anchor)[(i, k)]);
            let pinv = a.clone().pseudo_inverse(1e-12).unwrap();
            for g in info.preserved {
                let twists = relations_core::generator::twists(
                    g.motion,
                    g.feature,
                    g.operand,
                    (s.kind(), s.coefficients()),
                    (r.kind(), r.coefficients()),
                );
                for t in twists {
                    let u = &pinv * DMatrix::from_column_slice(6, 1, &t);
                    let u = Joints::from_column_slice(u.as_slice());
                    let weight = (u.transpose() * root.metric() * u)[0];
                    assert!(
                        weight.abs() < 1e-9 * (1.0 + root.metric().norm()),
                        "{}: {} carries weight {weight:e}",
                        info.name,
                        g.text
                    );
                }
            }
        }
    }
}

#[test]
fn joint_space_jacobian_and_bias_match_finite_differences() {
    let mut rng = Sampler::new(9);
    let mut robot = panda::robot();
    let h = 1e-6;
    for _ in 0..10 {
        let (q, qd) = random_state(&mut rng, &robot);
        for l in leaves(&robot) {
            let name = l.grounded().registration.form.info().name;
            robot.update(&q, &qd);
            let (e, jq, b) = l.task_map(&robot).unwrap();
            let m = e.dim;
            let x_at = |robot: &mut Chain, q: &Joints| {
                robot.update(q, &qd);
                l.task_map(robot).unwrap().0.value
            };
            for k in 0..DOF {
                let mut dq = Joints::zeros();
                dq[k] = h;
                let (xp, xm) = (x_at(&mut robot, &(q + dq)), x_at(&mut robot, &(q - dq)));
                for i in 0..m {
                    let fd = (xp[i] - xm[i]) / (2.0 * h);
                    assert!(
                        (fd - jq[(i, k)]).abs() < 1e-6,
                        "{name}: J_q[{i},{k}] {} vs fd {fd}",
                        jq[(i, k)]
                    );
                }
            }
            let rate = |robot: &mut Chain, t: f64| {
                robot.update(&(q + qd * t), &qd);
                let (_, j, _) = l.task_map(robot).unwrap();
                j * qd
            };
            let fd = (rate(&mut robot, h) - rate(&mut robot, -h)) / (2.0 * h);
            for i in 0..m {
                assert!(
                    (fd[i] - b[i]).abs() < 1e-5,
                    "{name}: b[{i}] {} vs fd {}",
                    b[i],
                    fd[i]
                );
            }
        }
    }
}

#[test]
fn stacked_leaves_keep_their_rank_in_joint_space() {
    let mut robot = panda::robot();
    let (q, qd) = (Joints::from(runtime::panda::HOME), Joints::zeros());
    robot.update(&q, &qd);
    let all = leaves(&robot);
    let rank = |rows: &[usize]| {
        let mut stacked = Vec::new();
        for &i in rows {
            let (e, jq, _) = all[i].task_map(&robot).unwrap();
            for r in 0..e.dim {
                stacked.push(jq.row(r).clone_owned());
            }
        }
        let j = DMatrix::from_fn(stacked.len(), DOF, |i, k| stacked[i][k]);
        j.singular_values().iter().filter(|&&s| s > 1e-8).count()
    };
    // Line coincidence alone: 4; plane coincidence + point contact on the same plane: 3
    // (the contact adds nothing the plane's offset does not already see); normal alignment: 2.
    assert_eq!(rank(&[0]), 4);
    assert_eq!(rank(&[1]), 2);
    assert_eq!(rank(&[2]), 3);
    assert_eq!(rank(&[3]), 2);
    assert_eq!(rank(&[3, 4]), 3);
}

#[test]
fn a_moving_reference_enters_the_rate_and_the_curvature() {
    use nalgebra::{Translation3, UnitQuaternion};
    use runtime::robot::Spatial;
    let mut rng = Sampler::new(21);
    let mut robot = panda::robot();
    let (q, qd) = random_state(&mut rng, &robot);
    robot.update(&q, &qd);
    let mut l = leaves(&robot).swap_remove(0);
    // The peg drifts and turns: ω about a tilted axis, v of its frame origin.
    let base = Isometry3::from_parts(
        Translation3::new(0.1, -0.05, 0.02),
        UnitQuaternion::from_scaled_axis(Vector3::new(0.1, 0.2, -0.1)),
    );
    let twist = Spatial::new(0.3, -0.2, 0.5, 0.1, 0.05, -0.2);
    let w = Vector3::new(twist[0], twist[1], twist[2]);
    let v = Vector3::new(twist[3], twist[4], twist[5]);
    let pose_at = |t: f64| {
        let r = UnitQuaternion::from_scaled_axis(w * t) * base.rotation;
        Isometry3::from_parts(Translation3::from(base.translation.vector + v * t), r)
    };
    let state = |l: &mut RelationLeaf, robot: &mut Chain, t: f64| {
        robot.update(&(q + qd * t), &qd);
        l.set_moving(false, pose_at(t), twist);
        l.task_map_with_drift(robot).unwrap()
    };
    let h = 1e-6;
    let (e, jq, b, drift) = state(&mut l, &mut robot, 0.0);
    let (ep, jp, _, dp) = state(&mut l, &mut robot, h);
    let (em, jm, _, dm) = state(&mut l, &mut robot, -h);
    for i in 0..e.dim {
        let rate = (ep.value[i] - em.value[i]) / (2.0 * h);
        let predicted = (jq * qd)[i] + drift[i];
        assert!(
            (rate - predicted).abs() < 1e-6,
            "ẋ[{i}]: fd {rate} vs {predicted}"
        );
        let accel = (((jp * qd)[i] + dp[i]) - ((jm * qd)[i] + dm[i])) / (2.0 * h);
        assert!(
            (accel - b[i]).abs() < 1e-5,
            "ẍ[{i}] (q̈ = 0): fd {accel} vs b {}",
            b[i]
        );
    }
}

/// A reused buffer gives what a fresh one does: `task_map_into` leaves nothing of the last
/// leaf's map behind, whatever its dimension.
#[test]
fn task_map_into_a_reused_buffer_matches_a_fresh_task_map() {
    let mut rng = Sampler::new(21);
    let mut robot = panda::robot();
    let mut reused = runtime::leaf::TaskMap::default();
    for _ in 0..5 {
        let (q, qd) = random_state(&mut rng, &robot);
        robot.update(&q, &qd);
        for l in leaves(&robot) {
            let (e, jq, b) = l.task_map(&robot).unwrap();
            l.task_map_into(&robot, &mut reused).unwrap();
            assert_eq!(reused.evaluation(), &e);
            assert_eq!(reused.jacobian_transposed().transpose(), jq);
            assert_eq!(reused.bias(), &b);
        }
    }
}
