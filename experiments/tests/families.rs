//! Task families end to end in MuJoCo: each example topology runs in its scene for five seeds
//! of the objects' initial poses and succeeds by the verdict: its relations verified on the
//! simulator's true state as phases end and at rest, and the measures its catalog declares.

use std::path::Path;

use runtime::verify::Moment;
use semantics::catalog::Catalog;
use semantics::validate::validate_str;
use sim::session::{RunOptions, run};

fn family(scene: &str) -> Vec<sim::report::Report> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let catalog = Catalog::load(
        &root.join(format!("sim/scenes/{scene}.catalog.json")),
        &robots::shipped("panda").expect("the shipped Panda"),
    )
    .unwrap();
    let xml = sim::scene_xml(scene).unwrap();
    let text =
        std::fs::read_to_string(root.join(format!("examples/{scene}.topology.json"))).unwrap();
    let typed = validate_str(&text, &catalog).unwrap().typed.unwrap();
    (0..5)
        .map(|seed| {
            let options = RunOptions {
                seed,
                video: false,
                ..Default::default()
            };
            let report = run(&typed, &catalog, &xml, &options, None).unwrap();
            assert!(
                report.success,
                "{scene} seed {seed}: {:#?}",
                report.verdict.reasons
            );
            assert_eq!(report.measures.len(), catalog.measures.len());
            report
        })
        .collect()
}

/// The relations each report verified once the scene was at rest.
fn at_rest(reports: &[sim::report::Report]) -> Vec<Vec<&str>> {
    reports
        .iter()
        .map(|r| {
            r.verified
                .iter()
                .filter(|c| c.at == Moment::AtRest)
                .map(|c| c.relation.as_str())
                .collect()
        })
        .collect()
}

#[test]
fn transfer_places_the_cup_on_the_mat_without_touching_the_pole() {
    let reports = family("transfer");
    assert!(at_rest(&reports).iter().all(|r| r == &["upright"]));
}

#[test]
fn circular_orbit_stays_on_the_circle_to_the_stated_angle_looking_at_the_vase() {
    let reports = family("circular_orbit");
    // The hand's relations end with the task: nothing is left in place to verify at rest.
    assert!(at_rest(&reports).iter().all(Vec::is_empty));
    for r in &reports {
        let pointing = r
            .measures
            .iter()
            .find(|m| m.measure.contains("pointing at `vase.middle`"))
            .expect("the catalog declares the pointing measure");
        assert!(pointing.holds && pointing.value < 2.0, "{pointing:?}");
    }
}

#[test]
fn surface_wiping_covers_the_stroke_with_the_pad_flat_on_the_table() {
    family("surface_wiping");
}

#[test]
fn nut_insertion_seats_the_nut_on_the_keyed_peg() {
    let reports = family("nut_insertion");
    let expected = ["align_axis", "align_key", "seat_align", "seat"];
    assert!(at_rest(&reports).iter().all(|r| r == &expected));
}

#[test]
fn cutting_draws_the_edge_along_the_cut_line_in_contact() {
    family("cutting");
}

#[test]
fn door_articulation_opens_the_door_to_its_named_state() {
    // The door's state is verified at rest on the door, where the hand let go of it.
    let reports = family("door_articulation");
    assert!(at_rest(&reports).iter().all(|r| r == &["open_door"]));
}
