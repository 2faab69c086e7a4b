//! An obstacle an AVOID_COLLISION relation names is kept clear of the whole arm: in the
//! transfer's `carry`, where the cup and the hand both avoid the pole, the arm's link spheres
//! join the avoidance once.

use std::path::Path;

use semantics::catalog::Catalog;
use semantics::validate::validate_str;
use sim::session::{RunOptions, Session};

#[test]
fn the_arm_s_links_avoid_a_named_obstacle_once() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let robot = robots::shipped("panda").expect("the shipped Panda");
    let links = robot
        .collision
        .links
        .as_ref()
        .expect("link spheres")
        .spheres
        .len();
    let catalog = Catalog::load(&root.join("sim/scenes/transfer.catalog.json"), &robot).unwrap();
    let xml = sim::scene_xml("transfer").unwrap();
    let text = std::fs::read_to_string(root.join("examples/transfer.topology.json")).unwrap();
    let typed = validate_str(&text, &catalog).unwrap().typed.unwrap();
    let options = RunOptions {
        video: false,
        ..Default::default()
    };
    let mut session = Session::new(&typed, &catalog, &xml, &options, None).unwrap();
    // A phase's controller is grounded on the step after the executor enters it.
    while session.phase_name() != "carry" || session.controller().avoid.is_empty() {
        assert!(session.ended().is_none(), "the run ended before `carry`");
        session.step().unwrap();
    }
    let avoid = &session.controller().avoid;
    let counts: Vec<usize> = avoid.iter().map(|leaf| leaf.spheres.len()).collect();
    let hand = robot.collision.spheres.len();
    // The cup's one sphere and the hand's, and the links' with whichever relation came first.
    assert_eq!(counts.len(), 2, "{counts:?}");
    assert_eq!(counts.iter().sum::<usize>(), 1 + hand + links, "{counts:?}");
    assert!(
        counts.contains(&(1 + links)) || counts.contains(&(hand + links)),
        "{counts:?}"
    );
}
