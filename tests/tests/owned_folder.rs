//! A folder of forms this test owns, outside `relations/forms/`, expanded by the same macro
//! that builds the registry: the types, handles, registry rows, signatures and predicates all
//! come from its three files.

use relations::dynamic::DynForm;
use relations::primitive::{AnyPrimitive, Plane, Point};
use relations::registry::lookup_in;
use relations::vocabulary::RelationType;
use relations::{Capture, Kind, RelationForm, Sense, Sign, Twist};

mod owned {
    relations::relation_forms!("tests/owned_forms");
}

#[test]
fn the_folder_gives_its_forms_in_file_order() {
    let names: Vec<&str> = owned::forms().iter().map(|f| f.info().name).collect();
    assert_eq!(names, ["height", "resting", "upright"]);
    assert_eq!(owned::Height::RANK, 1);
    assert_eq!(owned::Upright::RANK, 2);
    assert_eq!(owned::Resting::BASE, Some("height"));
    assert_eq!(owned::RESTING.info().behaviour.capture, Capture::Nothing);
    assert!(!owned::RESTING.info().behaviour.drives);
    assert_eq!(owned::HEIGHT.info().behaviour.progress, Some(0));
}

#[test]
fn the_registry_holds_every_registration_by_type() {
    let rows: Vec<String> = owned::REGISTRY.iter().map(|r| format!("{r:?}")).collect();
    assert_eq!(
        rows,
        [
            "ALN Line–Line (upright) → upright [equality]",
            "MD Line–Line → upright [equality]",
            "EC Point–Plane → height [equality]",
            "MAC Point–Plane → resting [equality]",
            "CS Point–Plane → height [inequality]",
        ]
    );
    let cs = lookup_in(
        &owned::REGISTRY,
        RelationType::ClearSupport,
        Kind::Point,
        Kind::Plane,
        None,
    )
    .unwrap();
    assert_eq!(cs.params[0].default, Some(0.02));
    assert_eq!(cs.sense, Sense::Inequality);
    let aln = lookup_in(
        &owned::REGISTRY,
        RelationType::AlignAffordances,
        Kind::Line,
        Kind::Line,
        Some("upright"),
    )
    .unwrap();
    assert_eq!(aln.form.info().name, "upright");
    // The folder's registry is its own: the built one knows nothing of these forms.
    assert!(relations::registry::form("resting").is_none());
}

#[test]
fn a_derived_form_shares_the_map_and_has_its_own_predicate() {
    let point = Point::new([0.1, 0.2, 0.003].into()).unwrap();
    let table = Plane::new([0.0, 0.0, 0.0].into(), [0.0, 0.0, 1.0].into()).unwrap();
    let x = owned::Height::eval(&point, &table, Sign::Plus, &[0.0]);
    assert_eq!(x, owned::Resting::eval(&point, &table, Sign::Plus, &[0.0]));
    assert!((x[0] - 0.003).abs() < 1e-15);
    // 3 mm: outside the base's 2 mm, inside the derived form's 4 mm.
    assert_eq!(
        owned::Height::complete(&x, &[0.0], Sense::Equality),
        Some(false)
    );
    assert_eq!(
        owned::Resting::complete(&x, &[0.0], Sense::Equality),
        Some(true)
    );
    let (s, r) = (AnyPrimitive::Point(point), AnyPrimitive::Plane(table));
    let zero = Twist::zeros();
    let a = owned::HEIGHT.evaluate(&s, &r, Sign::Plus, &[0.0], &zero, &zero);
    let b = owned::RESTING.evaluate(&s, &r, Sign::Plus, &[0.0], &zero, &zero);
    assert_eq!(a, b);
    assert_eq!(owned::HEIGHT.info().ops, owned::RESTING.info().ops);
}
