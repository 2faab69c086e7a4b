//! The measures a scene's catalog declares (`semantics::scene_measure`), evaluated on what the
//! runner recorded ([`Track`]): contact times, the share of a marked path covered, a line's
//! pointing. Every entity and feature comes from the catalog's declaration; none is named here.

use nalgebra::Vector3;
use relations::primitive::AnyPrimitive;
use semantics::catalog::Catalog;
use semantics::scene_measure::{self, Coverage, FeatureRef, Pointing, SceneMeasure};
use semantics::validate::{ResolvedBinding, TypedAction, TypedTopology};

use crate::observer::{ROBOT, Track};
use serde::Serialize;

/// One scene measure's result.
#[derive(Clone, Debug, Serialize)]
pub struct Criterion {
    /// What is measured.
    pub measure: String,
    /// The measured value in `unit`.
    pub value: f64,
    /// `mm`, `deg`, `s`, `%`.
    pub unit: &'static str,
    /// `≤` or `≥`.
    pub cmp: &'static str,
    /// The bound in `unit`.
    pub bound: f64,
    /// Whether it holds.
    pub holds: bool,
    /// What set the measure's extent when the topology did rather than the scene (a
    /// traversal's own target or length), and what the scene marks.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub basis: Option<String>,
}

impl Criterion {
    fn at_most(measure: String, value: f64, unit: &'static str, bound: f64) -> Criterion {
        Criterion {
            measure,
            value,
            unit,
            cmp: "≤",
            bound,
            holds: value.is_finite() && value <= bound,
            basis: None,
        }
    }

    fn at_least(measure: String, value: f64, unit: &'static str, bound: f64) -> Criterion {
        Criterion {
            measure,
            value,
            unit,
            cmp: "≥",
            bound,
            holds: value.is_finite() && value >= bound,
            basis: None,
        }
    }

    /// One line: what, its value, its bound, and what set its extent.
    pub fn line(&self) -> String {
        let basis = match &self.basis {
            Some(b) => format!(" ({b})"),
            None => String::new(),
        };
        // A measure with no sample (nothing was ever where it is taken) has no value.
        let value = if self.value.is_nan() {
            "never measured".to_string()
        } else {
            format!("{:.3} {}", self.value, self.unit)
        };
        format!(
            "{}: {value}{} {} {} {}{basis}",
            self.measure,
            if self.holds { "" } else { " ✗" },
            self.cmp,
            self.bound,
            self.unit
        )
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

/// A bound feature placed by its body's pose at sample `i` (world-frame features as they are).
pub fn feature_at(
    catalog: &Catalog,
    track: &Track,
    binding: &semantics::validate::ResolvedBinding,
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

/// The scene's declared measures on a recorded run, in catalog order; `phase_ends` holds when
/// each phase that started ended (`None`: it never did).
pub fn evaluate(
    catalog: &Catalog,
    typed: &TypedTopology,
    phase_ends: &[Option<f64>],
    track: &Track,
) -> Vec<Criterion> {
    catalog
        .measures
        .iter()
        .map(|m| match m {
            SceneMeasure::NoContact([a, b]) => no_contact(catalog, track, a, b),
            SceneMeasure::Coverage(c) => coverage(catalog, typed, track, c),
            SceneMeasure::Pointing(p) => pointing(catalog, typed, phase_ends, track, p),
        })
        .collect()
}

fn no_contact(catalog: &Catalog, track: &Track, a: &str, b: &str) -> Criterion {
    let body = |name: &str| -> String {
        if name == scene_measure::ROBOT {
            return ROBOT.into();
        }
        catalog
            .entities
            .get(name)
            .and_then(|e| e.body.clone())
            .unwrap_or_default()
    };
    Criterion::at_most(
        format!("contact between `{a}` and `{b}`"),
        track.contact_time(&body(a), &body(b)),
        "s",
        0.0,
    )
}

/// A feature at sample `i`.
fn at(catalog: &Catalog, track: &Track, f: &FeatureRef, i: usize) -> Option<AnyPrimitive> {
    entity_feature_at(catalog, track, &f[0], Some(&f[1]), i)
}

/// Where a point is along a path at one sample: (progress in the path's own unit — metres
/// along a line, radians around a circle from its start in (−π, π] —, distance from the
/// path, metres per unit of progress).
fn along(path: &AnyPrimitive, p: Vector3<f64>) -> Option<(f64, f64, f64)> {
    match path {
        AnyPrimitive::Line(l) => {
            let d = p - l.point();
            let s = d.dot(&l.direction());
            Some((s, (d - l.direction() * s).norm(), 1.0))
        }
        AnyPrimitive::Circle(c) => {
            let d = p - c.center();
            let h = d.dot(&c.normal());
            let in_plane = d - c.normal() * h;
            let theta = in_plane
                .dot(&c.normal().cross(&c.start()))
                .atan2(in_plane.dot(&c.start()));
            Some((
                theta,
                ((in_plane.norm() - c.radius()).powi(2) + h * h).sqrt(),
                c.radius(),
            ))
        }
        _ => None,
    }
}

fn point_at(catalog: &Catalog, track: &Track, f: &FeatureRef, i: usize) -> Option<Vector3<f64>> {
    match at(catalog, track, f, i)? {
        AnyPrimitive::Point(p) => Some(p.position()),
        _ => None,
    }
}

/// Bins of a marked path, each covered when a touching sample falls in it or a stroke
/// between two touching samples crosses it.
const BINS: usize = 200;

/// The extent a coverage judges, signed (which way along the path, from its start), in the
/// path's own unit, and what set it when the topology did.
struct Asked {
    extent: f64,
    basis: Option<String>,
}

/// A traversal in the topology of the coverage's path by its point sets the extent: its
/// form's `progress … to` parameter, how far and which way the task asks. Otherwise the
/// scene's marked extent, forwards.
fn asked(typed: &TypedTopology, c: &Coverage) -> Asked {
    let marked = c.extent.value * c.extent.unit.to_si();
    let is = |b: &Option<ResolvedBinding>, f: &FeatureRef| {
        b.as_ref()
            .is_some_and(|b| b.catalog == f[0] && b.feature.as_deref() == Some(f[1].as_str()))
    };
    let traversal = typed.relations.iter().find_map(|r| {
        let TypedAction::Continuous {
            registration,
            params,
        } = &r.action
        else {
            return None;
        };
        let info = registration.form.info();
        let k = info.behaviour.progress_to?;
        (is(&r.subject, &c.point) && is(&r.reference, &c.path))
            .then(|| (r, params[k], info.params[k].quantity))
    });
    let Some((relation, goal, quantity)) = traversal else {
        return Asked {
            extent: marked,
            basis: None,
        };
    };
    let show = |v: f64| match quantity {
        "angle" => format!("{:.1} deg", v.to_degrees()),
        _ => format!("{:.1} cm", v * 1e2),
    };
    Asked {
        extent: goal,
        basis: Some(format!(
            "over {} from the path's start as `{}` asks; the scene marks {}",
            show(goal),
            relation.id,
            show(marked)
        )),
    }
}

fn coverage(catalog: &Catalog, typed: &TypedTopology, track: &Track, c: &Coverage) -> Criterion {
    let Asked { extent, basis } = asked(typed, c);
    let name = format!(
        "share of `{}.{}` covered by `{}.{}`",
        c.path[0], c.path[1], c.point[0], c.point[1]
    );
    if extent == 0.0 {
        // Nothing asked of the path: nothing of it can be missed.
        return Criterion {
            basis,
            ..Criterion::at_least(name, 100.0, "%", c.at_least_percent)
        };
    }
    let (lo, hi) = (extent.min(0.0), extent.max(0.0));
    let span = hi - lo;
    let within = c.within.value * c.within.unit.to_si();
    let mut covered = [false; BINS];
    let mut previous: Option<f64> = None;
    // Around a circle the angle continues from sample to sample, so a sweep past half a turn
    // keeps counting; it is taken within half a turn of the start when the point first
    // touches, wherever it came from.
    let mut continued: Option<f64> = None;
    let mut touched = false;
    for i in 0..track.time.len() {
        let (Some(p), Some(path)) = (
            point_at(catalog, track, &c.point, i),
            at(catalog, track, &c.path, i),
        ) else {
            previous = None;
            continue;
        };
        let Some((raw, off_path, _)) = along(&path, p) else {
            break;
        };
        let progress = match (&path, continued) {
            (AnyPrimitive::Circle(_), Some(q)) => q + relations::wrap_angle(raw - q),
            _ => raw,
        };
        continued = Some(progress);
        let gap = match &c.on {
            Some(on) => match at(catalog, track, on, i) {
                Some(AnyPrimitive::Plane(plane)) => (p - plane.point()).dot(&plane.normal()).abs(),
                _ => f64::INFINITY,
            },
            None => off_path,
        };
        if gap > within {
            previous = None;
            continue;
        }
        let progress = if touched {
            progress
        } else {
            touched = true;
            continued = Some(raw);
            raw
        };
        let (from, to) = match previous {
            // Two touching samples 10 ms apart swept what lies between them.
            Some(q) if (q - progress).abs() < span / 10.0 => (q.min(progress), q.max(progress)),
            _ => (progress, progress),
        };
        let first = ((from - lo) / span * BINS as f64).floor().max(0.0);
        let last = ((to - lo) / span * BINS as f64)
            .floor()
            .min(BINS as f64 - 1.0);
        if first <= last {
            covered[first as usize..=last as usize].fill(true);
        }
        previous = Some(progress);
    }
    let share = covered.iter().filter(|&&c| c).count() as f64 * 100.0 / BINS as f64;
    Criterion {
        basis,
        ..Criterion::at_least(name, share, "%", c.at_least_percent)
    }
}

/// From the end of the first phase with a relation between `a` and `b` (either way round)
/// to the end of the run; the whole run when no phase relates them.
fn established(
    typed: &TypedTopology,
    phase_ends: &[Option<f64>],
    a: &FeatureRef,
    b: &FeatureRef,
) -> std::ops::RangeInclusive<f64> {
    let is = |binding: &Option<ResolvedBinding>, f: &FeatureRef| {
        binding
            .as_ref()
            .is_some_and(|x| x.catalog == f[0] && x.feature.as_deref() == Some(f[1].as_str()))
    };
    let first = typed
        .phases
        .iter()
        .zip(phase_ends)
        .find(|((_, active), _)| {
            active.iter().any(|&i| {
                let r = &typed.relations[i];
                (is(&r.subject, a) && is(&r.reference, b))
                    || (is(&r.subject, b) && is(&r.reference, a))
            })
        });
    match first {
        Some((_, end)) => end.unwrap_or(f64::INFINITY)..=f64::INFINITY,
        None => f64::NEG_INFINITY..=f64::INFINITY,
    }
}

fn pointing(
    catalog: &Catalog,
    typed: &TypedTopology,
    phase_ends: &[Option<f64>],
    track: &Track,
    p: &Pointing,
) -> Criterion {
    let near = p.near.within.value * p.near.within.unit.to_si();
    let window = established(typed, phase_ends, &p.line, &p.toward);
    // `max` keeps the other operand when one is NaN: no sample near the path leaves NaN.
    let mut worst = f64::NAN;
    for i in 0..track.time.len() {
        let (Some(q), Some(path)) = (
            point_at(catalog, track, &p.near.point, i),
            at(catalog, track, &p.near.path, i),
        ) else {
            continue;
        };
        if !window.contains(&track.time[i]) || along(&path, q).is_none_or(|(_, d, _)| d > near) {
            continue;
        }
        let (Some(AnyPrimitive::Line(line)), Some(target)) = (
            at(catalog, track, &p.line, i),
            point_at(catalog, track, &p.toward, i),
        ) else {
            continue;
        };
        worst = worst.max(
            line.direction()
                .angle(&(target - line.point()))
                .to_degrees(),
        );
    }
    Criterion::at_most(
        format!(
            "`{}.{}` pointing at `{}.{}` while `{}.{}` is on `{}.{}` (max)",
            p.line[0],
            p.line[1],
            p.toward[0],
            p.toward[1],
            p.near.point[0],
            p.near.point[1],
            p.near.path[0],
            p.near.path[1]
        ),
        worst,
        "deg",
        p.within.value * p.within.unit.to_si().to_degrees(),
    )
}
