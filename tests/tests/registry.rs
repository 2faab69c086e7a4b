//! The registry is what the `.rel` files declare: one form per file with the rank the file
//! proves, one row per `register` item, C_type lookups, and diagnostics for signatures that
//! are not registered.

use relations::registry::{LookupError, REGISTRY, forms, lookup};
use relations::vocabulary::RelationType;
use relations::{Kind, Sense};

#[test]
fn one_form_per_file_with_the_rank_it_declares() {
    let library = taskmap_tests::library();
    let built: Vec<(&str, usize, usize)> = forms()
        .iter()
        .map(|f| (f.info().name, f.info().dim, f.info().rank))
        .collect();
    let files: Vec<(&str, usize, usize)> = library
        .entries
        .iter()
        .map(|e| {
            let c = e.result.as_ref().expect("checked by library()");
            (e.name.as_str(), c.ir.dim(), c.ir.rank.0)
        })
        .collect();
    assert_eq!(built, files);
}

#[test]
fn the_registry_is_the_files_registrations() {
    let library = taskmap_tests::library();
    let mut declared: Vec<String> = Vec::new();
    for e in &library.entries {
        let c = e.result.as_ref().expect("checked by library()");
        for r in &c.ir.registrations {
            declared.push(format!(
                "{} {}–{} {:?} → {} [{}]",
                r.relation.abbreviation(),
                c.ir.subject.1.name(),
                c.ir.reference.1.name(),
                r.mode,
                e.name,
                r.relation.spec().sense.name()
            ));
        }
    }
    let mut built: Vec<String> = REGISTRY
        .iter()
        .map(|r| {
            format!(
                "{} {}–{} {:?} → {} [{}]",
                r.relation.abbreviation(),
                r.subject.name(),
                r.reference.name(),
                r.mode.map(str::to_string),
                r.form.info().name,
                r.sense.name()
            )
        })
        .collect();
    declared.sort();
    built.sort();
    assert_eq!(built, declared);
    // Rows are grouped by relation type in Table I order.
    let order: Vec<RelationType> = REGISTRY.iter().map(|r| r.relation).collect();
    assert!(order.is_sorted());
}

#[test]
fn a_registration_sets_its_own_defaults() {
    let cs = lookup(RelationType::ClearSupport, Kind::Point, Kind::Plane, None).unwrap();
    let ec = lookup(
        RelationType::EstablishContact,
        Kind::Point,
        Kind::Plane,
        None,
    )
    .unwrap();
    assert_eq!(cs.form.info().name, ec.form.info().name);
    assert_eq!(cs.params[0].name, "gap");
    assert_eq!(cs.params[0].default, Some(0.05));
    assert_eq!(ec.params[0].default, Some(0.0));
    assert_eq!(cs.form.info().params[0].default, Some(0.0));
}

#[test]
fn the_stacking_topology_resolves() {
    let row = |t, s, r, m| lookup(t, s, r, m).map(|r| (r.form.info().name, r.sense));
    assert_eq!(
        row(
            RelationType::ReachAffordance,
            Kind::Frame,
            Kind::Frame,
            None
        ),
        Ok(("frame_coincidence", Sense::Equality))
    );
    assert_eq!(
        row(
            RelationType::MaintainRelativePose,
            Kind::Frame,
            Kind::Frame,
            None
        ),
        Ok(("relative_pose", Sense::Equality))
    );
    assert_eq!(
        row(RelationType::ClearSupport, Kind::Point, Kind::Plane, None),
        Ok(("point_plane_gap", Sense::Inequality))
    );
    assert_eq!(
        row(
            RelationType::AlignAffordances,
            Kind::Plane,
            Kind::Plane,
            Some("plane_coincidence")
        ),
        Ok(("plane_coincidence", Sense::Equality))
    );
    assert_eq!(
        row(
            RelationType::EstablishContact,
            Kind::Point,
            Kind::Plane,
            None
        ),
        Ok(("point_plane_gap", Sense::Equality))
    );
}

#[test]
fn derived_forms_share_their_base_map() {
    let info = |n| relations::registry::form(n).unwrap().info();
    for (derived, base) in [
        ("relative_pose", "frame_coincidence"),
        ("handle_grasp", "line_coincidence"),
    ] {
        assert_eq!(info(derived).base, Some(base));
        assert_eq!(info(derived).ops, info(base).ops);
        assert_eq!(info(derived).rank, info(base).rank);
        assert_ne!(info(derived).predicates, info(base).predicates);
    }
    assert!(!info("relative_pose").behaviour.drives);
    assert!(info("handle_grasp").behaviour.drives);
}

#[test]
fn unregistered_signatures_are_diagnostics() {
    let err = lookup(
        RelationType::AlignAffordances,
        Kind::Sphere,
        Kind::Frame,
        None,
    )
    .unwrap_err();
    assert!(matches!(err, LookupError::Unregistered { .. }));
    assert!(err.to_string().contains("Line–Line"), "{err}");
    let err = lookup(
        RelationType::AlignAffordances,
        Kind::Plane,
        Kind::Plane,
        None,
    )
    .unwrap_err();
    assert!(err.to_string().contains("plane_coincidence"), "{err}");
    let err = lookup(
        RelationType::AlignAffordances,
        Kind::Plane,
        Kind::Plane,
        Some("coplanar"),
    )
    .unwrap_err();
    assert!(matches!(err, LookupError::UnknownMode { .. }), "{err}");
    assert!(matches!(
        lookup(RelationType::GripperCommand, Kind::Frame, Kind::Frame, None),
        Err(LookupError::NotGeometric(..))
    ));
    for t in RelationType::ALL {
        assert_eq!(RelationType::parse(t.name()), Some(t));
        assert_eq!(RelationType::parse(t.abbreviation()), Some(t));
    }
}
