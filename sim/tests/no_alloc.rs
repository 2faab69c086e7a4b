//! A running session allocates nothing per step, on every shipped arm: a counting global
//! allocator sees zero allocations over the steady state of the stacking run's `carry` phase (from its 20th step,
//! once the phase's first trace rows and probes are in, to the step before its guard holds).
//! Phase changes ground relations and may allocate; steps in between must not.

use std::alloc::System;
use std::path::Path;

use semantics::catalog::Catalog;
use semantics::validate::validate_str;
use sim::session::{RunOptions, Session};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

#[test]
fn the_carry_phase_steps_without_allocating() {
    for robot in robots::Registry::shipped().names() {
        carry_without_allocating(&robot);
    }
}

fn carry_without_allocating(robot: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let catalog = Catalog::load(
        &root.join("sim/scenes/stacking.catalog.json"),
        &robots::shipped(robot).expect("a shipped robot"),
    )
    .unwrap();
    let xml = sim::scene_xml("stacking").unwrap();
    let text = std::fs::read_to_string(root.join("examples/stacking.topology.json")).unwrap();
    let typed = validate_str(&text, &catalog).unwrap().typed.unwrap();
    let carry = typed.phases.iter().position(|(n, _)| n == "carry").unwrap();
    // Rendering off: encoding a frame is ffmpeg's business, not the control loop's.
    let options = RunOptions {
        video: false,
        robot: robot.to_string(),
        ..Default::default()
    };
    let mut session = Session::new(&typed, &catalog, &xml, &options, None).unwrap();
    while session.phase() != carry || session.phases().len() <= carry {
        assert!(session.ended().is_none(), "ended before `carry`");
        session.step().unwrap();
    }
    for _ in 0..20 {
        session.step().unwrap();
    }
    let (mut steps, mut allocations, mut bytes) = (0, 0, 0);
    loop {
        let region = Region::new(GLOBAL);
        let stepped = session.step().unwrap();
        let change = region.change();
        if stepped.completed.is_some() || stepped.ended.is_some() {
            break;
        }
        steps += 1;
        allocations += change.allocations + change.reallocations;
        bytes += change.bytes_allocated;
    }
    assert!(steps > 500, "{robot}: `carry` lasted only {steps} steps");
    assert_eq!(
        (allocations, bytes),
        (0, 0),
        "{robot}: {allocations} allocations ({bytes} bytes) in {steps} steps of `carry`"
    );
    let (report, _) = session.finish().unwrap();
    assert!(report.success, "{robot}: {:?}", report.verdict);
}
