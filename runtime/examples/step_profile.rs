//! A fixed number of control steps with no timing loop, for instruction-counting profilers
//! (`valgrind --tool=callgrind`), whose counts repeat on a noisy machine where wall-clock
//! medians do not: `step_profile LEAVES STEPS` runs the benchmark fixture's controller, and
//! `step_profile 0 STEPS` the single relation leaf in q-space of `taskmap bench step`.

use std::hint::black_box;

use runtime::fixture::controller;
use runtime::robot::Robot;

fn main() {
    let mut args = std::env::args().skip(1).map(|a| a.parse::<usize>());
    let leaves = args.next().and_then(Result::ok).unwrap_or(5);
    let steps = args.next().and_then(Result::ok).unwrap_or(10_000);
    if leaves == 0 {
        let (mut robot, ctl, q, qd) = controller(2);
        let leaf = &ctl.relations[1];
        let mut map = runtime::leaf::TaskMap::default();
        for _ in 0..steps {
            robot.update(black_box(&q), black_box(&qd));
            leaf.task_map_into(&robot, &mut map).expect("leaf");
            black_box(&map);
        }
    } else {
        let (mut robot, mut ctl, q, qd) = controller(leaves);
        for _ in 0..steps {
            black_box(
                ctl.step(&mut robot, black_box(&q), black_box(&qd))
                    .expect("step"),
            );
        }
    }
}
