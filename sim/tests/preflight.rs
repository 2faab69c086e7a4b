//! Before a robot moves, the session finds what would stop the run: a start outside the joint
//! limits and a target beyond the arm's reach, each named; a run that can go says nothing.

use std::path::Path;

use semantics::catalog::Catalog;
use semantics::validate::validate_str;
use sim::session::{RunOptions, Session};

fn stacking(robot: &str) -> (semantics::validate::TypedTopology, Catalog, String) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let catalog = Catalog::load(
        &root.join("sim/scenes/stacking.catalog.json"),
        &robots::shipped(robot).unwrap(),
    )
    .unwrap();
    let text = std::fs::read_to_string(root.join("examples/stacking.topology.json")).unwrap();
    let typed = validate_str(&text, &catalog).unwrap().typed.unwrap();
    (typed, catalog, sim::scene_xml("stacking").unwrap())
}

#[test]
fn a_start_outside_the_limits_and_a_target_out_of_reach_are_named_before_moving() {
    let (typed, catalog, xml) = stacking("fr3");
    let options = RunOptions {
        robot: "fr3".into(),
        video: false,
        ..Default::default()
    };
    let mut session = Session::new(&typed, &catalog, &xml, &options, None).unwrap();
    assert_eq!(session.preflight(), Vec::<String>::new());
    // Joint 4 of the FR3 bends one way only (−3.0481 … −0.1458 rad).
    let mut q =
        runtime::robot::Joints::from_fn(|i, _| [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785][i]);
    q[3] = 0.2;
    session.measured(&q, &runtime::robot::Joints::zeros());
    // The red block 2 m down the table.
    let model = session.data().model();
    let body = (0..model.ffi().nbody as usize)
        .find(|&b| {
            model.id_to_name(mujoco_rs::prelude::MjtObjBase::mjOBJ_BODY, b) == Some("red_block")
        })
        .unwrap();
    let adr = model.jnt_qposadr()[model.body_jntadr()[body] as usize] as usize;
    session.data_mut().qpos_mut()[adr] = 2.5;
    session.data_mut().forward();
    let problems = session.preflight();
    assert!(
        problems
            .iter()
            .any(|p| p.contains("`fr3_joint4` is at 0.2000 rad, outside its limits")),
        "{problems:#?}"
    );
    assert!(
        problems.iter().any(
            |p| p.contains("phase `approach`: relation `reach`'s target is")
                && p.contains("beyond its reach")
        ),
        "{problems:#?}"
    );
}
