//! Criterion benchmarks of the pieces of a control step, to see where a leaf's time goes:
//! the kinematics update, an operand's twist Jacobian A, bias Ȧq̇ and row pullback Aᵀw (in
//! one pass against a call per row), the form evaluation behind its vtable, the pullback
//! JᵀMJ and Jᵀ(f − M b) (rows of a diagonal metric against the dense 6×6 product), and the
//! root solve (fixed 7×7 Cholesky against nalgebra's).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use relations::Twist;
use runtime::fixture::controller;
use runtime::flow::cholesky_solve;
use runtime::panda::{self, TCP_OFFSET};
use runtime::rmp::{JointMetric, Root, TaskMetric, TaskVector};
use runtime::robot::{DOF, Joints, Robot};

fn kinematics(c: &mut Criterion) {
    let (mut robot, _, q, qd) = controller(1);
    c.bench_function("kinematics update", |b| {
        b.iter(|| robot.update(black_box(&q), black_box(&qd)))
    });
    robot.update(&q, &qd);
    let tcp = robot
        .pose(panda::HAND)
        .transform_point(&Vector3::new(0.0, 0.0, TCP_OFFSET).into())
        .coords;
    c.bench_function("operand A_s (jacobian at the anchor)", |b| {
        b.iter(|| robot.jacobian(black_box(panda::HAND), black_box(&tcp)))
    });
    c.bench_function("operand bias at the anchor", |b| {
        b.iter(|| robot.bias(black_box(panda::HAND), black_box(&tcp)))
    });
    // A leaf's six task rows on one operand, pulled back to joint space: in one pass through
    // the joint axes (what a leaf does), and a call per row.
    let rows: [[f64; 6]; 6] =
        std::array::from_fn(|i| std::array::from_fn(|k| 0.1 * (i + k) as f64));
    let mut columns = [[0.0; DOF]; 6];
    c.bench_function("operand pullback A_sᵀ, 6 rows in one pass", |b| {
        b.iter(|| {
            robot.add_jacobian_transpose_mul(
                black_box(panda::HAND),
                black_box(&tcp),
                black_box(&rows),
                &mut columns,
            );
            black_box(&columns);
        })
    });
    c.bench_function("operand pullback A_sᵀ, 6 rows a call each", |b| {
        b.iter(|| {
            for (row, column) in black_box(&rows).iter().zip(&mut columns) {
                let pulled = robot.jacobian_transpose_mul(
                    black_box(panda::HAND),
                    black_box(&tcp),
                    &(*row).into(),
                );
                for (c, p) in column.iter_mut().zip(pulled.iter()) {
                    *c += p;
                }
            }
            black_box(&columns);
        })
    });
}

fn forms(c: &mut Criterion) {
    let (robot, ctl, _, _) = controller(5);
    let pose = robot.pose(panda::HAND);
    let (vs, vr) = (Twist::from_element(0.1), Twist::zeros());
    for leaf in &ctl.relations {
        let g = leaf.grounded();
        let s = g.subject.local.transformed(&pose);
        let r = g.reference.local.clone();
        let form = g.registration.form;
        c.bench_function(&format!("form evaluation ({})", form.info().name), |b| {
            b.iter(|| {
                form.evaluate(
                    black_box(&s),
                    black_box(&r),
                    g.branch,
                    &g.params,
                    black_box(&vs),
                    &vr,
                )
            })
        });
    }
}

fn pullback(c: &mut Criterion) {
    let j =
        nalgebra::SMatrix::<f64, 6, DOF>::from_fn(
            |i, k| if i < 2 { 0.1 * (i + k) as f64 } else { 0.0 },
        );
    let (b, f) = (
        TaskVector::from_element(0.3),
        TaskVector::from_element(-0.2),
    );
    let metric =
        TaskMetric::from_diagonal(&TaskVector::from_fn(|i, _| if i < 2 { 4.0 } else { 0.0 }));
    let mut root = Root::default();
    c.bench_function("pullback m=2, dense 6x6 (Root::pull)", |bench| {
        bench.iter(|| {
            root.pull(
                black_box(&j),
                black_box(&b),
                black_box(&f),
                black_box(&metric),
            )
        })
    });
    let rows: [Joints; 2] = [j.row(0).transpose(), j.row(1).transpose()];
    c.bench_function(
        "pullback m=2, rows of a diagonal metric (Root::add_row)",
        |bench| {
            bench.iter(|| {
                for row in &rows {
                    root.add_row(black_box(row), black_box(4.0), black_box(-1.4));
                }
            })
        },
    );
    black_box(root);
}

fn solve(c: &mut Criterion) {
    let (mut robot, mut ctl, q, qd) = controller(5);
    ctl.step(&mut robot, &q, &qd).expect("step");
    let m: JointMetric = ctl.root().metric() + JointMetric::identity() * ctl.regularization;
    let f = ctl.root().force;
    c.bench_function("root solve, fixed 7x7 Cholesky", |b| {
        b.iter(|| cholesky_solve(black_box(&m), black_box(&f)))
    });
    c.bench_function("root solve, nalgebra Cholesky", |b| {
        b.iter(|| black_box(m).cholesky().map(|ch| ch.solve(black_box(&f))))
    });
}

criterion_group!(benches, kinematics, forms, pullback, solve);
criterion_main!(benches);
