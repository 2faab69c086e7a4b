//! Where the supports are. A fixture is where the scene file says, unless what rests on it
//! shows otherwise: a relation whose type frees its subject of its support
//! ([`relations_core::vocabulary::TypeSpec::frees_subject`], `CLEAR_SUPPORT`) says that its
//! subject starts on the plane it names. When the run begins, every such subject that the
//! controller perceives is measured against its support as the controller believes it; a
//! support its objects sit off, by more than [`REST_TOLERANCE`] on average (or by more than
//! the perception's own 3 σ, with a `noise` fault), is believed where they sit. Everything grounded on it afterwards — a contact to establish on the table, the
//! plane the hand keeps clear of — is grounded where it is.

use std::collections::BTreeMap;

use nalgebra::Vector3;
use relations::primitive::AnyPrimitive;
use semantics::catalog::{Catalog, EntityKind};
use semantics::validate::TypedTopology;

use super::estimate::Estimate;
use crate::mujoco_world::MujocoWorld;
use crate::report::SupportFound;

/// How far (m) what rests on a support may sit off it before the support is believed
/// elsewhere: resting contacts sink a fraction of a millimetre, and a tracked pose at rest
/// is good to well under a millimetre within a second.
pub const REST_TOLERANCE: f64 = 0.002;

/// The lowest point (m, along `normal`) of body `body`'s colliding geoms, as the controller
/// believes them placed, measured from `plane_point`; `None` for a body with none.
fn lowest(
    mj: &MujocoWorld,
    estimate: &Estimate,
    body: usize,
    (plane_point, normal): (&Vector3<f64>, &Vector3<f64>),
) -> Option<f64> {
    let model = mj.data.model();
    let truth = crate::observer::pose(mj.data.xpos()[body], mj.data.xquat()[body]);
    let believed = estimate.body(mj, body) * truth.inverse();
    (0..model.ffi().ngeom as usize)
        .filter(|&g| model.geom_bodyid()[g] as usize == body)
        .filter(|&g| model.geom_contype()[g] != 0 || model.geom_conaffinity()[g] != 0)
        .filter(|&g| model.geom_type()[g] != mujoco_rs::prelude::MjtGeomBase::mjGEOM_PLANE)
        .map(|g| {
            let x = mj.data.geom_xmat()[g];
            let rotation = nalgebra::Matrix3::from_row_slice(&x);
            let aabb = model.geom_aabb()[g];
            let centre = Vector3::from(mj.data.geom_xpos()[g])
                + rotation * Vector3::new(aabb[0], aabb[1], aabb[2]);
            let reach: f64 = (0..3)
                .map(|j| (normal.dot(&rotation.column(j))).abs() * aabb[3 + j])
                .sum();
            (believed * nalgebra::Point3::from(centre) - plane_point)
                .coords
                .dot(normal)
                - reach
        })
        .reduce(f64::min)
}

/// The catalog's fixtures whose body hangs from the world, other than `support`.
fn standing_fixtures(catalog: &Catalog, mj: &MujocoWorld, support: usize) -> Vec<(String, usize)> {
    let model = mj.data.model();
    catalog
        .entities
        .iter()
        .filter(|(_, e)| e.kind == EntityKind::Fixture)
        .filter_map(|(name, e)| Some((name.clone(), mj.body_id(e.body.as_deref()?)?)))
        .filter(|&(_, b)| b != support && model.body_parentid()[b] == 0)
        .collect()
}

/// Each support the topology's clearances name, with how far its resting objects sit off it
/// along its normal: (fixture, body, plane point, normal, offsets, objects, the largest σ
/// of their perceived positions).
type Evidence = BTreeMap<
    String,
    (
        usize,
        Vector3<f64>,
        Vector3<f64>,
        Vec<f64>,
        Vec<String>,
        f64,
    ),
>;

fn evidence(
    typed: &TypedTopology,
    catalog: &Catalog,
    mj: &MujocoWorld,
    estimate: &Estimate,
) -> Evidence {
    let mut found: Evidence = BTreeMap::new();
    for rel in &typed.relations {
        if !rel.relation.spec().frees_subject {
            continue;
        }
        let (Some(subject), Some(reference)) = (&rel.subject, &rel.reference) else {
            continue;
        };
        let (Some(object), Some(fixture)) = (
            catalog.entities.get(&subject.catalog),
            catalog.entities.get(&reference.catalog),
        ) else {
            continue;
        };
        if object.kind != EntityKind::Object || fixture.kind != EntityKind::Fixture {
            continue;
        }
        let (Some(object_body), Some(fixture_body)) = (
            object.body.as_deref().and_then(|b| mj.body_id(b)),
            fixture.body.as_deref().and_then(|b| mj.body_id(b)),
        ) else {
            continue;
        };
        let (Some(point), Some(AnyPrimitive::Plane(plane))) = (
            object
                .feature_primitive(subject.feature.as_deref())
                .map(|p| p.transformed(&estimate.body(mj, object_body)))
                .and_then(|p| p.anchor()),
            fixture
                .feature_primitive(reference.feature.as_deref())
                .map(|p| p.transformed(&estimate.body(mj, fixture_body))),
        ) else {
            continue;
        };
        let normal = plane.normal();
        let entry = found.entry(reference.catalog.clone()).or_insert_with(|| {
            (
                fixture_body,
                plane.point(),
                normal,
                Vec::new(),
                Vec::new(),
                0.0,
            )
        });
        if !entry.4.contains(&subject.catalog) {
            entry.3.push((point - plane.point()).dot(&normal));
            entry.4.push(subject.catalog.clone());
            entry.5 = entry.5.max(estimate.spread(object_body, 0.0).length);
        }
    }
    found
}

/// Believes each support the topology's clearances name where the objects on it show it is,
/// before anything has moved; gives the supports found elsewhere than believed.
pub(super) fn find(
    typed: &TypedTopology,
    catalog: &Catalog,
    mj: &MujocoWorld,
    estimate: &mut Estimate,
) -> Vec<SupportFound> {
    let roots = mj.data.model().body_rootid().to_vec();
    let mut moved = Vec::new();
    for (fixture, (body, point, normal, offsets, objects, sigma)) in
        evidence(typed, catalog, mj, estimate)
    {
        let mean = offsets.iter().sum::<f64>() / offsets.len() as f64;
        if mean.abs() <= REST_TOLERANCE.max(super::CONFIDENCE * sigma) {
            continue;
        }
        let standing: Vec<(String, usize)> = standing_fixtures(catalog, mj, body)
            .into_iter()
            .filter(|&(_, b)| {
                lowest(mj, estimate, b, (&point, &normal))
                    .is_some_and(|d| d.abs() <= REST_TOLERANCE)
            })
            .collect();
        estimate.correct(body, normal * mean, &roots);
        for &(_, b) in &standing {
            estimate.correct(b, normal * mean, &roots);
        }
        moved.push(SupportFound {
            fixture,
            moved_m: mean,
            shown_by: objects,
            carrying: standing.into_iter().map(|(name, _)| name).collect(),
        });
    }
    moved
}
