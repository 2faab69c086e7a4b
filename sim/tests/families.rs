//! Task families end to end in MuJoCo: each example topology runs in its scene for five seeds
//! of the objects' initial poses and succeeds by its own measures of the simulator's state
//! (`sim::measure`), not by the controller's residuals.

use std::path::Path;

use runtime::catalog::Catalog;
use runtime::validate::validate_str;
use sim::run::{RunOptions, run};

fn family(scene: &str) -> Vec<sim::measure::Criterion> {
    let mut criteria = Vec::new();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let catalog = Catalog::load(&root.join(format!("sim/scenes/{scene}.catalog.json"))).unwrap();
    let xml = sim::scene_xml(scene).unwrap();
    let text =
        std::fs::read_to_string(root.join(format!("examples/{scene}.topology.json"))).unwrap();
    let typed = validate_str(&text, &catalog).unwrap().typed.unwrap();
    for seed in 0..5 {
        let options = RunOptions {
            seed,
            video: false,
            ..Default::default()
        };
        let report = run(&typed, &catalog, &xml, &options, None).unwrap();
        assert!(report.success, "{scene} seed {seed}: {:?}", report.failure);
        let measures = report.measures.expect("the family has success measures");
        assert!(
            measures.success,
            "{scene} seed {seed}: {:#?}",
            measures.criteria
        );
        criteria.extend(measures.criteria);
    }
    criteria
}

#[test]
fn transfer_places_the_cup_on_the_mat_without_touching_the_pole() {
    family("transfer");
}

#[test]
fn circular_orbit_stays_on_the_circle_to_the_stated_angle_looking_at_the_vase() {
    let criteria = family("circular_orbit");
    // The approach axis is kept through the vase's middle (line_through_point) all the way.
    let pointing: Vec<_> = criteria
        .iter()
        .filter(|c| c.name.starts_with("`point_at`: line's pointing error"))
        .collect();
    assert_eq!(pointing.len(), 5, "{criteria:#?}");
    assert!(pointing.iter().all(|c| c.pass && c.value < 2.0));
}

#[test]
fn surface_wiping_covers_the_stroke_with_the_pad_flat_on_the_table() {
    family("surface_wiping");
}

#[test]
fn nut_insertion_seats_the_nut_on_the_keyed_peg() {
    family("nut_insertion");
}

#[test]
fn cutting_draws_the_edge_along_the_cut_line_in_contact() {
    family("cutting");
}

#[test]
fn door_articulation_opens_the_door_to_its_named_state() {
    family("door_articulation");
}
