//! Criterion benchmarks of one control step (kinematics, all leaves, pullback, solve, safety)
//! for 1, 5, 10 and 20 relation leaves with joint limits, damping and 20 collision spheres,
//! and of a single relation leaf in joint space (kinematics, x, J_q, b).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use runtime::fixture::controller;
use runtime::robot::Robot;

fn steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    for n in [1, 5, 10, 20] {
        let (mut robot, mut ctl, q, qd) = controller(n);
        group.bench_function(format!("{n} leaves"), |b| {
            b.iter(|| {
                ctl.step(&mut robot, black_box(&q), black_box(&qd))
                    .expect("step")
            })
        });
    }
    group.finish();
    let (mut robot, ctl, q, qd) = controller(2);
    let leaf = &ctl.relations[1];
    let mut map = runtime::leaf::TaskMap::default();
    c.bench_function("leaf in q-space (line coincidence)", |b| {
        b.iter(|| {
            robot.update(black_box(&q), black_box(&qd));
            leaf.task_map_into(&robot, &mut map).expect("leaf");
            black_box(&map);
        })
    });
}

criterion_group!(benches, steps);
criterion_main!(benches);
