//! The registry: fourteen forms with their ranks, C_type lookups, and diagnostics for
//! signatures that are not registered.

use relations::registry::{LookupError, forms, lookup};
use relations::vocabulary::RelationType;
use relations::{Kind, Sense};

#[test]
fn fourteen_forms_with_their_registered_ranks() {
    let ranks: Vec<(&str, usize)> = forms()
        .iter()
        .map(|f| (f.info().name, f.info().rank))
        .collect();
    assert_eq!(
        ranks,
        vec![
            ("line_parallelism", 2),
            ("line_coincidence", 4),
            ("plane_normal_alignment", 2),
            ("plane_coincidence", 3),
            ("directional_alignment", 2),
            ("point_plane_gap", 1),
            ("circle_incidence", 2),
            ("circle_traversal", 3),
            ("point_coincidence", 3),
            ("frame_coincidence", 6),
            ("line_traversal", 3),
            ("relative_pose", 6),
            ("articulation_state", 1),
            ("handle_grasp", 4),
        ]
    );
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
