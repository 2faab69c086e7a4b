//! Task success measured from the simulator's state, not from the controller's residuals:
//! what an observer of the scene would check for each task family.
//!
//! The runner records a [`Track`] (the tool centre point and every catalog body's pose at
//! 100 Hz, and how long any two catalog bodies, or the robot and a body, were in contact), and
//! [`evaluate`] turns the final state and the track into named criteria with bounds. Feature
//! positions come from the catalog, so no scene coordinates are repeated here.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use relations::primitive::AnyPrimitive;
use relations::vocabulary::RelationType;
use runtime::catalog::Catalog;
use runtime::validate::{TypedAction, TypedRelation, TypedTopology};

use crate::run::PhaseReport;
use serde::Serialize;

/// Name of the robot in contact queries: any body whose name starts with `panda_`.
pub const ROBOT: &str = "robot";

/// What the runner observed over a run.
#[derive(Clone, Debug, Default)]
pub struct Track {
    /// Sample times (s).
    pub time: Vec<f64>,
    /// Tool centre point in the world at each sample.
    pub tcp: Vec<Vector3<f64>>,
    /// Pose of each catalog body at each sample.
    pub bodies: BTreeMap<String, Vec<Isometry3<f64>>>,
    /// Seconds of contact between two bodies (names sorted).
    pub contact: BTreeMap<(String, String), f64>,
    /// Each catalog articulation's joint value at each sample (rad or m).
    pub joints: BTreeMap<String, Vec<f64>>,
}

impl Track {
    /// The last sample at or before time `t`.
    pub fn sample_at(&self, t: f64) -> Option<usize> {
        self.time.iter().rposition(|&s| s <= t + 1e-9)
    }

    /// The first sample at or after time `t`: the state once something decided at `t` has
    /// been decided (samples are 10 ms apart, and a part still moving at the sample before
    /// was not yet where the decision found it).
    pub fn sample_from(&self, t: f64) -> Option<usize> {
        self.time.iter().position(|&s| s >= t - 1e-9)
    }

    /// The last pose of a body.
    pub fn last(&self, body: &str) -> Option<Isometry3<f64>> {
        self.bodies.get(body).and_then(|p| p.last().copied())
    }

    /// Seconds two bodies touched; [`ROBOT`] stands for any robot body (their times add up,
    /// so it can exceed the run's duration when several links touch at once).
    pub fn contact_time(&self, a: &str, b: &str) -> f64 {
        let is = |name: &str, query: &str| {
            name == query || (query == ROBOT && name.starts_with("panda_"))
        };
        self.contact
            .iter()
            .filter(|((x, y), _)| (is(x, a) && is(y, b)) || (is(x, b) && is(y, a)))
            .map(|(_, t)| t)
            .sum::<f64>()
            + 0.0 // an empty sum is −0.0
    }
}

/// A pose from MuJoCo's position and (w, x, y, z) quaternion.
pub fn pose(p: [f64; 3], q: [f64; 4]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])),
    )
}

/// One checked quantity.
#[derive(Clone, Debug, Serialize)]
pub struct Criterion {
    /// What is measured, with its unit.
    pub name: String,
    /// The measured value.
    pub value: f64,
    /// `≤ bound` or `≥ bound`.
    pub bound: String,
    /// Whether it holds.
    pub pass: bool,
}

/// The success measures of a run.
#[derive(Clone, Debug, Serialize)]
pub struct Measures {
    /// Task family.
    pub family: String,
    /// Every criterion.
    pub criteria: Vec<Criterion>,
    /// All criteria hold.
    pub success: bool,
    /// Seconds of contact per pair of bodies (`a–b`), for diagnosis.
    pub contacts: BTreeMap<String, f64>,
}

fn at_most(name: &str, value: f64, bound: f64) -> Criterion {
    Criterion {
        name: name.into(),
        value,
        bound: format!("≤ {bound:.1}"),
        pass: value.is_finite() && value <= bound,
    }
}

fn at_least(name: &str, value: f64, bound: f64) -> Criterion {
    Criterion {
        name: name.into(),
        value,
        bound: format!("≥ {bound:.1}"),
        pass: value.is_finite() && value >= bound,
    }
}

/// A catalog feature placed by its body's final pose.
struct Scene<'a> {
    catalog: &'a Catalog,
    track: &'a Track,
}

impl Scene<'_> {
    fn body(&self, entity: &str) -> Option<Isometry3<f64>> {
        let body = self.catalog.entities.get(entity)?.body.as_deref()?;
        self.track.last(body)
    }

    fn point(&self, entity: &str, feature: &str) -> Option<Vector3<f64>> {
        let local = self
            .catalog
            .entities
            .get(entity)?
            .feature_primitive(Some(feature))?;
        let AnyPrimitive::Point(p) = local else {
            return None;
        };
        Some(
            self.body(entity)?
                .transform_point(&Point3::from(p.position()))
                .coords,
        )
    }

    fn normal(&self, entity: &str, feature: &str) -> Option<Vector3<f64>> {
        let local = self
            .catalog
            .entities
            .get(entity)?
            .feature_primitive(Some(feature))?;
        let AnyPrimitive::Plane(p) = local else {
            return None;
        };
        Some(self.body(entity)?.rotation * p.normal())
    }

    fn body_name(&self, entity: &str) -> String {
        self.catalog
            .entities
            .get(entity)
            .and_then(|e| e.body.clone())
            .unwrap_or_default()
    }
}

/// Angle between two unit vectors (degrees).
fn angle(a: Vector3<f64>, b: Vector3<f64>) -> f64 {
    a.dot(&b).clamp(-1.0, 1.0).acos().to_degrees()
}

/// Angle between two axes regardless of their sense (degrees, 0–90).
pub fn undirected_angle(a: Vector3<f64>, b: Vector3<f64>) -> f64 {
    let deg = angle(a, b);
    deg.min(180.0 - deg)
}

/// One object resting on a support point: lateral and height error, tilt of its bottom.
fn placed(
    s: &Scene,
    object: (&str, &str, &str),
    target: (&str, &str, &str),
    lateral: f64,
    criteria: &mut Vec<Criterion>,
) {
    let (obj, bottom_point, bottom_plane) = object;
    let (support, spot, top) = target;
    let (Some(p), Some(q), Some(n_obj), Some(n_sup)) = (
        s.point(obj, bottom_point),
        s.point(support, spot),
        s.normal(obj, bottom_plane),
        s.normal(support, top),
    ) else {
        criteria.push(at_most(&format!("{obj} observed"), f64::NAN, 0.0));
        return;
    };
    let d = p - q;
    let along = d.dot(&n_sup);
    criteria.push(at_most(
        &format!("{obj} lateral offset from {support}.{spot} (mm)"),
        (d - n_sup * along).norm() * 1e3,
        lateral,
    ));
    criteria.push(at_most(
        &format!("{obj} height above {support}.{top} (|mm|)"),
        along.abs() * 1e3,
        1.5,
    ));
    criteria.push(at_most(
        &format!("{obj} tilt (deg)"),
        180.0 - angle(n_obj, n_sup),
        2.0,
    ));
}

/// Sample indices within the phases where relation `relation` is active.
fn active_samples(
    typed: &TypedTopology,
    phases: &[PhaseReport],
    track: &Track,
    relation: usize,
) -> Vec<usize> {
    let windows: Vec<(f64, f64)> = typed
        .phases
        .iter()
        .zip(phases)
        .filter(|((_, active), _)| active.contains(&relation))
        .map(|(_, p)| (p.start, p.end.unwrap_or(f64::INFINITY)))
        .collect();
    (0..track.time.len())
        .filter(|&i| {
            windows
                .iter()
                .any(|(a, b)| (*a..=*b).contains(&track.time[i]))
        })
        .collect()
}

/// A point moved around a circle: distance from the circle's axis and plane while traversing,
/// the final angle against the stated target, the angle covered.
fn orbit(s: &Scene, typed: &TypedTopology, phases: &[PhaseReport], criteria: &mut Vec<Criterion>) {
    let traverse = typed.relations.iter().enumerate().find(|(_, r)| {
        r.relation == RelationType::TraverseAffordance
            && r.reference
                .as_ref()
                .is_some_and(|b| b.kind == relations::Kind::Circle)
    });
    let Some((
        index,
        TypedRelation {
            reference: Some(reference),
            action: TypedAction::Continuous { params, .. },
            ..
        },
    )) = traverse
    else {
        criteria.push(at_most("a traversal along a circle", f64::NAN, 0.0));
        return;
    };
    let target = params.first().copied().unwrap_or(0.0);
    let entity = &s.catalog.entities[&reference.catalog];
    let (Some(local @ AnyPrimitive::Circle(_)), Some(body)) = (
        entity.feature_primitive(reference.feature.as_deref()),
        entity.body.as_deref(),
    ) else {
        criteria.push(at_most("the circle observed", f64::NAN, 0.0));
        return;
    };
    let samples = active_samples(typed, phases, s.track, index);
    let (mut radial, mut axial, mut first, mut last) = (0f64, 0f64, None, None);
    for &i in &samples {
        let Some(pose) = s.track.bodies.get(body).and_then(|p| p.get(i)) else {
            continue;
        };
        let AnyPrimitive::Circle(c) = local.transformed(pose) else {
            continue;
        };
        let d = s.track.tcp[i] - c.center();
        let h = d.dot(&c.normal());
        let in_plane = d - c.normal() * h;
        radial = radial.max((in_plane.norm() - c.radius()).abs());
        axial = axial.max(h.abs());
        let theta = in_plane
            .dot(&c.normal().cross(&c.start()))
            .atan2(in_plane.dot(&c.start()));
        first.get_or_insert(theta);
        last = Some(theta);
    }
    let wrap = |a: f64| {
        (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
    };
    let (Some(first), Some(last)) = (first, last) else {
        criteria.push(at_most("samples while traversing", f64::NAN, 0.0));
        return;
    };
    criteria.push(at_most(
        "distance from the circle across it while traversing (max mm)",
        radial * 1e3,
        2.0,
    ));
    criteria.push(at_most(
        "distance from the circle's plane while traversing (max mm)",
        axial * 1e3,
        2.0,
    ));
    // A traversal goes the circle's way: right-handed about its normal from its start.
    criteria.push(at_most(
        "final angle from the stated target (deg)",
        wrap(last - target).abs().to_degrees(),
        1.0,
    ));
    criteria.push(at_least(
        "angle covered (deg)",
        wrap(last - first).to_degrees(),
        wrap(target - first).to_degrees() - 2.0,
    ));
    // An inspection keeps its subject in view: 2° is a thirtieth of a 60° camera's field of
    // view; the relation's own 2 mm predicate holds again when the traversal completes.
    for (id, error) in pointing(s, typed, phases, &samples) {
        criteria.push(at_most(
            &format!("`{id}`: line's pointing error while traversing (max deg)"),
            error,
            2.0,
        ));
    }
}

/// Relations that keep a line through a point (by their operands' kinds: a Line subject and
/// a Point reference), active at `samples`: the largest angle between the line and the
/// direction from its anchor to the point, from the simulator's poses.
fn pointing(
    s: &Scene,
    typed: &TypedTopology,
    phases: &[PhaseReport],
    samples: &[usize],
) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    for (index, r) in typed.relations.iter().enumerate() {
        let (Some(sb), Some(rb)) = (&r.subject, &r.reference) else {
            continue;
        };
        if (sb.kind, rb.kind) != (relations::Kind::Line, relations::Kind::Point) {
            continue;
        }
        let active = active_samples(typed, phases, s.track, index);
        if active.is_empty() {
            continue;
        }
        let mut worst = f64::NAN;
        for &i in samples.iter().filter(|i| active.binary_search(i).is_ok()) {
            let (Some(AnyPrimitive::Line(line)), Some(AnyPrimitive::Point(point))) = (
                feature_at(s.catalog, s.track, sb, i),
                feature_at(s.catalog, s.track, rb, i),
            ) else {
                continue;
            };
            let to = point.position() - line.point();
            let angle = line.direction().angle(&to).to_degrees();
            // `max` takes the other operand when one is NaN, so the first sample sets it.
            worst = worst.max(angle);
        }
        out.push((r.id.clone(), worst));
    }
    out
}

/// Where a bored part sits on a peg at one sample.
#[derive(Clone, Copy, Debug)]
pub struct Seating {
    /// Signed height of the part's bottom point above the seat (mm).
    pub height: f64,
    /// Tilt of the bore axis from the peg axis (deg).
    pub tilt: f64,
    /// Distance of the part's bottom point from the peg axis (mm).
    pub offset: f64,
}

/// The seating of `part` (entity, bottom point, bore axis) on `peg` (entity, peg axis, seat
/// plane) at sample `i`; `None` when a feature is missing or of another kind.
pub fn seating(
    catalog: &Catalog,
    track: &Track,
    part: (&str, &str, &str),
    peg: (&str, &str, &str),
    i: usize,
) -> Option<Seating> {
    let at =
        |entity: &str, feature: &str| entity_feature_at(catalog, track, entity, Some(feature), i);
    let (
        Some(AnyPrimitive::Point(p)),
        Some(AnyPrimitive::Line(bore)),
        Some(AnyPrimitive::Line(axis)),
        Some(AnyPrimitive::Plane(seat)),
    ) = (
        at(part.0, part.1),
        at(part.0, part.2),
        at(peg.0, peg.1),
        at(peg.0, peg.2),
    )
    else {
        return None;
    };
    let w = p.position() - axis.point();
    Some(Seating {
        height: (p.position() - seat.point()).dot(&seat.normal()) * 1e3,
        tilt: undirected_angle(bore.direction(), axis.direction()),
        offset: (w - axis.direction() * w.dot(&axis.direction())).norm() * 1e3,
    })
}

/// A bored part seated on a peg: depth above the seat, axis tilt and offset from the peg's
/// axis, all from the final poses (after the arm let go and the part came to rest).
fn seated(
    s: &Scene,
    part: (&str, &str, &str),
    peg: (&str, &str, &str),
    criteria: &mut Vec<Criterion>,
) {
    let (obj, _, _) = part;
    let (base, peg_axis, seat) = peg;
    let Some(seating) = s
        .track
        .time
        .len()
        .checked_sub(1)
        .and_then(|last| seating(s.catalog, s.track, part, peg, last))
    else {
        criteria.push(at_most(&format!("{obj} observed"), f64::NAN, 0.0));
        return;
    };
    criteria.push(at_most(
        &format!("{obj} height above {base}.{seat} (|mm|)"),
        seating.height.abs(),
        1.5,
    ));
    criteria.push(at_most(
        &format!("{obj} axis tilt from {base}.{peg_axis} (deg)"),
        seating.tilt,
        2.0,
    ));
    criteria.push(at_most(
        &format!("{obj} offset from {base}.{peg_axis} (mm)"),
        seating.offset,
        3.0,
    ));
}

/// Articulations driven to named states: the joint's final value against the state's.
fn articulated(s: &Scene, typed: &TypedTopology, criteria: &mut Vec<Criterion>) {
    for r in typed
        .relations
        .iter()
        .filter(|r| r.relation == RelationType::ActuateAffordance)
    {
        let Some(reference) = &r.reference else {
            continue;
        };
        let written = typed.topology.relations.iter().find(|w| w.id == r.id);
        let Some(state) = written
            .and_then(|w| w.mode.as_ref())
            .and_then(|m| m.state.as_deref())
        else {
            continue;
        };
        let entity = &s.catalog.entities[&reference.catalog];
        for articulation in entity.articulations.values() {
            let (Some(target), Some(values)) = (
                articulation.states.get(state),
                s.track.joints.get(&articulation.joint),
            ) else {
                continue;
            };
            let target = target.value * target.unit.to_si();
            let last = values.last().copied().unwrap_or(f64::NAN);
            let rotary = target.abs() <= std::f64::consts::TAU
                && articulation
                    .states
                    .values()
                    .all(|q| q.unit.quantity() == "angle");
            let (scale, unit, bound) = if rotary {
                (180.0 / std::f64::consts::PI, "deg", 3.0)
            } else {
                (1e3, "mm", 5.0)
            };
            criteria.push(at_most(
                &format!("{} from `{state}` at the end ({unit})", articulation.joint),
                (last - target).abs() * scale,
                bound,
            ));
        }
    }
}

/// A bound feature placed by its body's pose at sample `i` (world-frame features as they are).
pub fn feature_at(
    catalog: &Catalog,
    track: &Track,
    binding: &runtime::validate::ResolvedBinding,
    i: usize,
) -> Option<AnyPrimitive> {
    entity_feature_at(
        catalog,
        track,
        &binding.catalog,
        binding.feature.as_deref(),
        i,
    )
}

/// A catalog entity's feature placed by its body's pose at sample `i`.
pub fn entity_feature_at(
    catalog: &Catalog,
    track: &Track,
    entity: &str,
    feature: Option<&str>,
    i: usize,
) -> Option<AnyPrimitive> {
    let entity = catalog.entities.get(entity)?;
    let local = entity.feature_primitive(feature)?;
    match entity.body.as_deref() {
        None => Some(local),
        Some(body) => Some(local.transformed(track.bodies.get(body)?.get(i)?)),
    }
}

fn carried_at(
    s: &Scene,
    binding: &runtime::validate::ResolvedBinding,
    i: usize,
) -> Option<AnyPrimitive> {
    feature_at(s.catalog, s.track, binding, i)
}

/// A tool point moved along a line while held on a surface (cutting, wiping): the length
/// covered in contact, the share of the traversal spent in contact, and the tool plane's tilt
/// from the plane it must stay aligned with.
fn traversal_in_contact(
    s: &Scene,
    typed: &TypedTopology,
    phases: &[PhaseReport],
    tool: &str,
    criteria: &mut Vec<Criterion>,
) {
    let find = |pred: &dyn Fn(&TypedRelation) -> bool| {
        typed.relations.iter().enumerate().find(|(_, r)| pred(r))
    };
    let Some((index, traverse)) = find(&|r| {
        r.relation == RelationType::TraverseAffordance
            && r.reference
                .as_ref()
                .is_some_and(|b| b.kind == relations::Kind::Line)
    }) else {
        criteria.push(at_most("a traversal along a line", f64::NAN, 0.0));
        return;
    };
    let Some(point) = &traverse.subject else {
        return;
    };
    let distance = match &traverse.action {
        TypedAction::Continuous { params, .. } => params.first().copied().unwrap_or(0.0),
        _ => 0.0,
    };
    let contact = find(&|r| {
        matches!(
            r.relation,
            RelationType::MaintainAffordanceContact | RelationType::EstablishContact
        ) && r
            .subject
            .as_ref()
            .is_some_and(|b| b.catalog == point.catalog && b.feature == point.feature)
            && r.reference
                .as_ref()
                .is_some_and(|b| b.kind == relations::Kind::Plane)
    });
    let aligned = find(&|r| {
        r.relation == RelationType::AlignAffordances
            && r.subject
                .as_ref()
                .is_some_and(|b| b.catalog == point.catalog && b.kind == relations::Kind::Plane)
    });
    let (Some((_, contact)), Some((_, aligned))) = (contact, aligned) else {
        criteria.push(at_most(
            "a contact and an alignment with the traversal",
            f64::NAN,
            0.0,
        ));
        return;
    };
    let samples = active_samples(typed, phases, s.track, index);
    let (mut lo, mut hi, mut touching, mut tilt, mut height) =
        (f64::INFINITY, f64::NEG_INFINITY, 0usize, 0f64, 0f64);
    for &i in &samples {
        let at = |b: &Option<runtime::validate::ResolvedBinding>| {
            b.as_ref().and_then(|b| carried_at(s, b, i))
        };
        let (
            Some(AnyPrimitive::Point(p)),
            Some(AnyPrimitive::Line(l)),
            Some(AnyPrimitive::Plane(surface)),
            Some(AnyPrimitive::Plane(own)),
            Some(AnyPrimitive::Plane(target)),
        ) = (
            at(&traverse.subject),
            at(&traverse.reference),
            at(&contact.reference),
            at(&aligned.subject),
            at(&aligned.reference),
        )
        else {
            continue;
        };
        let p = p.position();
        tilt = tilt.max(undirected_angle(own.normal(), target.normal()));
        let h = (p - surface.point()).dot(&surface.normal());
        height = height.max(h.abs());
        if h.abs() <= 0.002 {
            touching += 1;
            let progress = (p - l.point()).dot(&l.direction());
            lo = lo.min(progress);
            hi = hi.max(progress);
        }
    }
    // The marked path runs from its line's point to the stated distance along it.
    let covered = if touching > 0 && distance > 0.0 {
        (hi.min(distance) - lo.max(0.0)).max(0.0) / distance
    } else {
        0.0
    };
    criteria.push(at_least(
        &format!("share of the marked path covered with the {tool} in contact (%)"),
        covered * 100.0,
        95.0,
    ));
    criteria.push(at_least(
        &format!("share of the traversal with the {tool} in contact (%)"),
        100.0 * touching as f64 / samples.len().max(1) as f64,
        95.0,
    ));
    criteria.push(at_most(
        &format!("{tool} plane tilt from its target plane (max deg)"),
        tilt,
        3.0,
    ));
    criteria.push(at_most(
        &format!("{tool} distance from the surface while traversing (max mm)"),
        height * 1e3,
        2.0,
    ));
}

/// The measures of a scene's family; `None` for a scene without a definition.
pub fn evaluate(
    catalog: &Catalog,
    typed: &TypedTopology,
    phases: &[PhaseReport],
    track: &Track,
) -> Option<Measures> {
    let s = Scene { catalog, track };
    let mut criteria = Vec::new();
    match catalog.scene.as_str() {
        "stacking" => placed(
            &s,
            ("red_block", "bottom_center", "bottom"),
            ("yellow_block", "top_center", "top"),
            10.0,
            &mut criteria,
        ),
        "transfer" => {
            placed(
                &s,
                ("cup", "bottom_center", "bottom"),
                ("mat", "spot", "top"),
                10.0,
                &mut criteria,
            );
            let pole = s.body_name("pole");
            let touched =
                track.contact_time(&s.body_name("cup"), &pole) + track.contact_time(ROBOT, &pole);
            criteria.push(at_most("contact with the pole (s)", touched, 0.0));
        }
        "circular_orbit" => {
            orbit(&s, typed, phases, &mut criteria);
            let vase = s.body_name("vase");
            criteria.push(at_most(
                "contact with the vase (s)",
                track.contact_time(ROBOT, &vase),
                0.0,
            ));
        }
        "nut_insertion" => seated(
            &s,
            ("nut", "bottom_center", "bore_axis"),
            ("peg_base", "peg_axis", "seat"),
            &mut criteria,
        ),
        "cutting" => traversal_in_contact(&s, typed, phases, "edge", &mut criteria),
        "surface_wiping" => traversal_in_contact(&s, typed, phases, "pad", &mut criteria),
        "door_articulation" => {
            articulated(&s, typed, &mut criteria);
            let carcass = s.body_name("cabinet");
            criteria.push(at_most(
                "contact with the cabinet (s)",
                track.contact_time(ROBOT, &carcass),
                0.0,
            ));
        }
        _ => return None,
    }
    Some(Measures {
        family: catalog.scene.clone(),
        success: criteria.iter().all(|c| c.pass),
        criteria,
        contacts: track
            .contact
            .iter()
            .map(|((a, b), t)| (format!("{a}–{b}"), *t))
            .collect(),
    })
}

/// Records a [`Track`] from MuJoCo's state; allocation-free per step once built (samples go
/// into vectors reserved for a long run).
pub struct Observer {
    /// (name, MuJoCo body id) of catalog bodies, then of robot bodies.
    bodies: Vec<(String, usize)>,
    /// How many of `bodies` are catalog bodies (the rest are the robot's).
    catalog_bodies: usize,
    geom_slot: Vec<Option<usize>>,
    hand: usize,
    /// (joint name, qpos address) of the catalog's articulations.
    joints: Vec<(String, usize)>,
    touching: Vec<f64>,
    touched_now: Vec<bool>,
    track: Track,
}

/// The simulator state the observer reads.
type Data = mujoco_rs::prelude::MjData<Box<mujoco_rs::prelude::MjModel>>;

/// Samples reserved: 100 Hz for five minutes.
const RESERVED_SAMPLES: usize = 30_000;

impl Observer {
    /// An observer of the catalog's bodies and the robot's in a model.
    pub fn new(data: &Data, catalog: &Catalog) -> Result<Observer, crate::mujoco_panda::SimError> {
        use mujoco_rs::prelude::MjtObjBase as MjtObj;
        let model = data.model();
        // Every catalog body's pose is recorded, the robot's links among them, so relations
        // can be evaluated on the simulator's state afterwards.
        let mut bodies: Vec<(String, usize)> = catalog
            .entities
            .values()
            .filter_map(|e| {
                let name = e.body.clone()?;
                let id = model.name_to_id(MjtObj::mjOBJ_BODY, &name)?;
                Some((name, id))
            })
            .collect();
        let catalog_bodies = bodies.len();
        let robot: Vec<(String, usize)> = (0..model.ffi().nbody as usize)
            .filter_map(|b| {
                let name = model.id_to_name(MjtObj::mjOBJ_BODY, b)?;
                let new = name.starts_with("panda_") && !bodies.iter().any(|(n, _)| n == name);
                new.then(|| (name.to_string(), b))
            })
            .collect();
        bodies.extend(robot);
        let geom_slot = (0..model.ffi().ngeom as usize)
            .map(|g| {
                let body = model.geom_bodyid()[g] as usize;
                bodies.iter().position(|(_, id)| *id == body)
            })
            .collect();
        let hand = model
            .name_to_id(MjtObj::mjOBJ_BODY, "panda_hand")
            .ok_or_else(|| crate::mujoco_panda::SimError::Missing("body", "panda_hand".into()))?;
        let joints: Vec<(String, usize)> = catalog
            .entities
            .values()
            .flat_map(|e| e.articulations.values())
            .filter_map(|a| {
                let j = model.name_to_id(MjtObj::mjOBJ_JOINT, &a.joint)?;
                Some((a.joint.clone(), model.jnt_qposadr()[j] as usize))
            })
            .collect();
        let n = bodies.len();
        let mut track = Track {
            time: Vec::with_capacity(RESERVED_SAMPLES),
            tcp: Vec::with_capacity(RESERVED_SAMPLES),
            ..Track::default()
        };
        for (name, _) in &bodies[..catalog_bodies] {
            track
                .bodies
                .insert(name.clone(), Vec::with_capacity(RESERVED_SAMPLES));
        }
        for (name, _) in &joints {
            track
                .joints
                .insert(name.clone(), Vec::with_capacity(RESERVED_SAMPLES));
        }
        Ok(Observer {
            bodies,
            catalog_bodies,
            geom_slot,
            hand,
            joints,
            touching: vec![0.0; n * n],
            touched_now: vec![false; n * n],
            track,
        })
    }

    /// Records the tool centre point and the catalog bodies' poses.
    pub fn sample(&mut self, data: &Data, t: f64) {
        let at = |id: usize| pose(data.xpos()[id], data.xquat()[id]);
        self.track.time.push(t);
        self.track.tcp.push(
            at(self.hand)
                .transform_point(&Point3::new(0.0, 0.0, runtime::panda::TCP_OFFSET))
                .coords,
        );
        for (name, id) in &self.bodies[..self.catalog_bodies] {
            if let Some(poses) = self.track.bodies.get_mut(name) {
                poses.push(at(*id));
            }
        }
        for (name, adr) in &self.joints {
            if let Some(values) = self.track.joints.get_mut(name) {
                values.push(data.qpos()[*adr]);
            }
        }
    }

    /// Adds `dt` to every pair of bodies in contact (penetrating or touching) now.
    pub fn contacts(&mut self, data: &Data, dt: f64) {
        let n = self.bodies.len();
        self.touched_now.iter_mut().for_each(|c| *c = false);
        for c in data.contact() {
            if c.dist > 0.0 {
                continue;
            }
            let slot = |g: i32| self.geom_slot.get(g as usize).copied().flatten();
            if let (Some(a), Some(b)) = (slot(c.geom[0]), slot(c.geom[1]))
                && a != b
            {
                self.touched_now[a.min(b) * n + a.max(b)] = true;
            }
        }
        for (total, now) in self.touching.iter_mut().zip(&self.touched_now) {
            if *now {
                *total += dt;
            }
        }
    }

    /// The track, with contact times by body name.
    pub fn finish(mut self) -> Track {
        let n = self.bodies.len();
        for a in 0..n {
            for b in a + 1..n {
                let seconds = self.touching[a * n + b];
                if seconds > 0.0 {
                    let (x, y) = (self.bodies[a].0.clone(), self.bodies[b].0.clone());
                    self.track
                        .contact
                        .insert(if x <= y { (x, y) } else { (y, x) }, seconds);
                }
            }
        }
        self.track
    }
}
