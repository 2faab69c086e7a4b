//! The verdict follows the topology, not the scene: the stacking topology with the blocks'
//! roles swapped succeeds; a release that lets the part fall is failed by the relation that no
//! longer holds at rest; a relation the robot cannot act on is refused before simulating.

use std::path::Path;

use runtime::verify::Moment;
use semantics::catalog::Catalog;
use semantics::validate::{TypedTopology, validate, validate_str};
use sim::session::{RunError, RunOptions, run};

fn root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn scene(name: &str) -> (Catalog, String) {
    let catalog = Catalog::load(
        &root().join(format!("sim/scenes/{name}.catalog.json")),
        &robots::shipped("panda").expect("the shipped Panda"),
    )
    .unwrap();
    (catalog, sim::scene_xml(name).unwrap())
}

fn quiet(seed: u64) -> RunOptions {
    RunOptions {
        seed,
        video: false,
        ..Default::default()
    }
}

fn swapped() -> serde_json::Value {
    let text = std::fs::read_to_string(root().join("examples/stacking.topology.json")).unwrap();
    let mut topology: serde_json::Value = serde_json::from_str(&text).unwrap();
    for entity in topology["entities"].as_array_mut().unwrap() {
        let swap = match entity["ref"].as_str() {
            Some("red_block") => "yellow_block",
            Some("yellow_block") => "red_block",
            _ => continue,
        };
        entity["ref"] = swap.into();
    }
    topology
}

#[test]
fn stacking_with_the_roles_swapped_succeeds() {
    let (catalog, xml) = scene("stacking");
    let typed: TypedTopology = validate(&swapped(), &catalog).typed.unwrap();
    for seed in 0..5 {
        let report = run(&typed, &catalog, &xml, &quiet(seed), None).unwrap();
        assert!(report.success, "seed {seed}: {:#?}", report.verdict.reasons);
        // The yellow block (entity `red` now binds it) rests on the red one.
        let (yellow, red) = (
            report.final_poses["yellow_block"],
            report.final_poses["red_block"],
        );
        assert!((yellow[2] - red[2] - 0.05).abs() < 0.003, "seed {seed}");
        let rested: Vec<&str> = report
            .verified
            .iter()
            .filter(|c| c.at == Moment::AtRest)
            .map(|c| c.relation.as_str())
            .collect();
        assert_eq!(rested, ["stack", "seat"], "seed {seed}");
    }
}

#[test]
fn a_nut_released_above_the_peg_fails_by_its_alignment_at_rest() {
    let (catalog, xml) = scene("nut_insertion");
    let text =
        std::fs::read_to_string(root().join("examples/nut_insertion_n0.topology.json")).unwrap();
    let typed = validate_str(&text, &catalog).unwrap().typed.unwrap();
    let report = run(&typed, &catalog, &xml, &quiet(0), None).unwrap();
    assert!(
        report.completed,
        "every phase completes: {:?}",
        report.failure
    );
    assert!(!report.success);
    let failed: Vec<_> = report.verified.iter().filter(|c| !c.holds).collect();
    // The released nut tumbles off the peg: where it lands is chaotic, so its key may end up
    // misaligned too; what fails is always its alignment, and only once it is at rest.
    assert!(
        failed.iter().any(|c| c.relation == "align_axis")
            && failed.iter().all(|c| {
                ["align_axis", "align_key"].contains(&c.relation.as_str()) && c.at == Moment::AtRest
            }),
        "{failed:#?}"
    );
    let first = &report.verdict.reasons[0];
    assert!(
        first.contains("`align_axis`") && first.contains("at rest") && first.contains("✗"),
        "{first}"
    );
}

#[test]
fn a_relation_nothing_moves_is_warned_by_validate_and_refused_by_run() {
    let (catalog, xml) = scene("nut_insertion");
    let text =
        std::fs::read_to_string(root().join("tests/fixtures/nut_key_parallel.topology.json"))
            .unwrap();
    let topology: serde_json::Value = serde_json::from_str(&text).unwrap();
    let v = validate(&topology, &catalog);
    assert!(v.is_valid(), "a valid description: {:?}", v.diagnostics);
    let warning = &v.diagnostics[0];
    assert_eq!(warning.code, semantics::carry::NOTHING_MOVES);
    assert_eq!(warning.pointer, "/phases/0/active/0");
    assert!(
        warning.message.contains("nothing moves `nut`") && warning.message.contains("align_key"),
        "{warning}"
    );
    assert!(
        warning
            .hint
            .as_deref()
            .unwrap()
            .contains("grasp `nut` first")
    );
    let refused = run(&v.typed.unwrap(), &catalog, &xml, &quiet(0), None);
    assert!(
        matches!(&refused, Err(RunError::CannotAct(d)) if d.len() == 1),
        "{:?}",
        refused.err()
    );
}

#[test]
fn no_code_that_decides_success_names_a_scene_an_entity_or_a_feature() {
    let mut names = std::collections::BTreeSet::new();
    for scene in experiments::reuse::FAMILIES {
        let catalog = Catalog::load(
            &root().join(format!("sim/scenes/{scene}.catalog.json")),
            &robots::shipped("panda").expect("the shipped Panda"),
        )
        .unwrap();
        names.insert(catalog.scene.clone());
        for (entity, e) in &catalog.entities {
            names.insert(entity.clone());
            names.extend(e.features.keys().cloned());
        }
    }
    let deciding = [
        "runtime/src/verify.rs",
        "semantics/src/carry.rs",
        "semantics/src/scene_measure.rs",
        "sim/src/verdict.rs",
        "sim/src/settle.rs",
        "sim/src/measure.rs",
        "sim/src/observer.rs",
    ];
    for file in deciding {
        let whole = std::fs::read_to_string(root().join(file)).unwrap();
        // Unit tests build their own little catalogs; the code above them is what decides.
        let text = whole.split("#[cfg(test)]").next().unwrap_or_default();
        for name in &names {
            assert!(
                !text.contains(&format!("\"{name}\"")),
                "{file} names `{name}` in a string literal"
            );
        }
    }
    assert!(names.contains("red_block") && names.contains("top") && names.contains("stacking"));
}
