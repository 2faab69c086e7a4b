//! Faults and recovery end to end in MuJoCo, on the stacking topology: a block dropped in
//! `carry` is found lost, the executor goes back to `approach` (open, reach, grasp again) and
//! the run succeeds with the regression reported, traced and plotted; a block nudged while the
//! hand approaches is followed without regression; with regressions off the drop ends the run.

use std::path::Path;

use semantics::catalog::Catalog;
use semantics::validate::{TypedTopology, validate_str};
use sim::fault_spec::Fault;
use sim::report::Report;
use sim::session::{RunOptions, run};

fn family(name: &str) -> (Catalog, String, TypedTopology) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let catalog = Catalog::load(
        &root.join(format!("sim/scenes/{name}.catalog.json")),
        &robots::shipped("panda").expect("the shipped Panda"),
    )
    .unwrap();
    let xml = std::fs::read_to_string(root.join(format!("sim/scenes/{name}.xml"))).unwrap();
    let text =
        std::fs::read_to_string(root.join(format!("examples/{name}.topology.json"))).unwrap();
    let typed = validate_str(&text, &catalog).unwrap().typed.unwrap();
    (catalog, xml, typed)
}

fn stacking() -> (Catalog, String, TypedTopology) {
    family("stacking")
}

fn faulted(fault: &str, regressions: u32, out: Option<&Path>) -> Report {
    let (catalog, xml, typed) = stacking();
    let options = RunOptions {
        seed: 3,
        faults: vec![fault.parse::<Fault>().unwrap()],
        regressions,
        video: false,
        ..Default::default()
    };
    run(&typed, &catalog, &xml, &options, out).unwrap()
}

#[test]
fn a_block_dropped_in_carry_is_grasped_again() {
    let out = std::env::temp_dir().join(format!("taskmap-drop-{}", std::process::id()));
    let report = faulted("drop@carry", 3, Some(&out));
    assert!(report.success, "{:?}", report.verdict.reasons);
    assert_eq!(report.regressions.len(), 1, "{:?}", report.regressions);
    let r = &report.regressions[0];
    assert_eq!((r.from.as_str(), r.to.as_str()), ("carry", "approach"));
    assert!(r.lost.iter().any(|(id, _)| id == "hold"), "{r:?}");
    let dropped = report.faults[0].times[0];
    assert!(
        r.time > dropped && r.time < dropped + 0.5,
        "{r:?} after {dropped}"
    );
    let names: Vec<&str> = report.phases.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "approach", "grasp", "lift", "carry", "approach", "grasp", "lift", "carry", "seat",
            "release"
        ]
    );
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    assert!(trace.lines().next().unwrap().ends_with(",event"));
    assert!(
        trace.contains("\"fault drop@carry\""),
        "the fault is not in the trace"
    );
    assert!(trace.contains("\"regression carry -> approach (hold lost)\""));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(json["regressions"][0]["to"], "approach");
    assert_eq!(json["faults"][0]["fault"], "drop@carry");
}

#[test]
fn without_regressions_a_drop_ends_the_run() {
    let report = faulted("drop@carry", 0, None);
    assert!(!report.success);
    assert!(report.regressions.is_empty());
    assert_eq!(
        report.failure.as_ref().map(|f| f.phase.as_str()),
        Some("carry")
    );
}

#[test]
fn a_nudged_block_is_followed_without_regression() {
    let report = faulted("nudge:red:0.05@2.0", 3, None);
    assert!(report.success, "{:?}", report.verdict.reasons);
    assert!(report.regressions.is_empty(), "{:?}", report.regressions);
    let f = &report.faults[0];
    assert_eq!(f.times.len(), 1);
    assert!(f.detail.starts_with("red_block moved by"), "{}", f.detail);
}

#[test]
fn with_noisy_perception_every_phase_ends_true_in_the_world() {
    let report = faulted("noise:2,1", 3, None);
    assert!(report.success, "{:?}", report.verdict.reasons);
    let failed: Vec<_> = report.verified.iter().filter(|c| !c.holds).collect();
    assert!(failed.is_empty(), "{failed:?}");
    // The tracker is surer the longer a block rests, so a phase may wait for it: never by
    // more than a few seconds over the exact run.
    let (catalog, xml, typed) = stacking();
    let options = RunOptions {
        seed: 3,
        video: false,
        ..Default::default()
    };
    let exact = run(&typed, &catalog, &xml, &options, None).unwrap();
    assert!(
        report.duration >= exact.duration && report.duration < exact.duration + 5.0,
        "{} s with noise, {} s without",
        report.duration,
        exact.duration
    );
}

#[test]
fn seeds_keep_the_blocks_the_catalogs_clearance_apart() {
    let (catalog, xml, typed) = stacking();
    for seed in 0..60 {
        let options = RunOptions {
            seed,
            video: false,
            ..Default::default()
        };
        let session = sim::session::Session::new(&typed, &catalog, &xml, &options, None).unwrap();
        let data = session.data();
        let id = |name: &str| {
            data.model()
                .name_to_id(mujoco_rs::prelude::MjtObjBase::mjOBJ_BODY, name)
                .unwrap()
        };
        let (red, yellow) = (
            data.xpos()[id("red_block")],
            data.xpos()[id("yellow_block")],
        );
        let apart = (red[0] - yellow[0]).hypot(red[1] - yellow[1]);
        assert!(apart >= 0.10, "seed {seed}: blocks {apart:.3} m apart");
    }
}

#[test]
fn faults_that_name_what_the_scene_lacks_are_refused() {
    let (catalog, _, typed) = stacking();
    let check = |spec: &str| {
        spec.parse::<Fault>()
            .unwrap()
            .check(&typed, &catalog)
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        check("drop@fly"),
        "fault `drop@fly`: PHASE `fly` is not a phase of the topology \
         (approach, grasp, lift, carry, seat, release)"
    );
    assert!(check("nudge:ghost:0.05@1").contains("ENTITY `ghost` is neither"));
    assert!(check("mass:table:2").contains("ENTITY `table` is not a movable object"));
}

#[test]
fn a_block_three_times_heavier_is_weighed_in_the_hand_and_set_down() {
    // Without the weighing the hand sagged 10 mm below `hover` and the phase stalled.
    let report = faulted("mass:red:3", 3, None);
    assert!(report.success, "{:?}", report.verdict.reasons);
    assert!(report.regressions.is_empty(), "{:?}", report.regressions);
    let [load] = report.loads.as_slice() else {
        panic!("one load weighed, not {:?}", report.loads);
    };
    assert_eq!(load.object, "red_block");
    assert_eq!(load.assumed_kg, 0.1);
    assert!((load.mass_kg - 0.3).abs() < 0.006, "{load:?}");
    assert!(load.converged_after.is_some_and(|t| t < 0.5), "{load:?}");
    // The block is held centred between the fingers: across gravity its centre of mass is
    // on the hand's axis to a millimetre.
    assert!(
        load.com_in_hand[0].hypot(load.com_in_hand[1]) < 2e-3,
        "{load:?}"
    );
}

#[test]
fn held_names_what_the_topology_holds_and_table_moves_the_fixtures() {
    let (catalog, _, typed) = stacking();
    assert_eq!(
        Fault::entities(sim::fault_spec::HELD, &typed, &catalog).unwrap(),
        ["red_block"]
    );
    let table: Fault = "table:-0.01".parse().unwrap();
    assert_eq!(table, Fault::Table { metres: -0.01 });
    assert!(table.check(&typed, &catalog).is_ok());
    assert_eq!(
        table.with_magnitude(0.02).unwrap().to_string(),
        "table:0.02"
    );
    assert_eq!(
        "table:low".parse::<Fault>().unwrap_err().to_string(),
        "fault `table:low`: METRES `low` is not a number"
    );
}

#[test]
fn a_table_lower_than_the_file_says_is_found_and_the_board_on_it_with_it() {
    // The knife rests on the table 1 cm below where the file puts it: the knife shows it, the
    // board standing on the table goes with it, and the cut is made on the board as it is.
    let (catalog, xml, typed) = family("cutting");
    let options = RunOptions {
        faults: vec!["table:-0.01".parse::<Fault>().unwrap()],
        video: false,
        ..Default::default()
    };
    let report = run(&typed, &catalog, &xml, &options, None).unwrap();
    assert!(report.success, "{:?}", report.verdict.reasons);
    let [found] = report.supports.as_slice() else {
        panic!("one support found, not {:?}", report.supports);
    };
    assert_eq!(found.fixture, "table");
    assert!((found.moved_m + 0.01).abs() < 5e-4, "{found:?}");
    assert_eq!(found.shown_by, ["knife"]);
    assert_eq!(found.carrying, ["board"]);
}
