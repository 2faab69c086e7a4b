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
use runtime::catalog::Catalog;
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
}

impl Track {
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
        bound: format!("≤ {bound}"),
        pass: value.is_finite() && value <= bound,
    }
}

#[allow(dead_code)] // used by the families added next (angles covered, fractions wiped)
fn at_least(name: &str, value: f64, bound: f64) -> Criterion {
    Criterion {
        name: name.into(),
        value,
        bound: format!("≥ {bound}"),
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

/// The measures of a scene's family; `None` for a scene without a definition.
pub fn evaluate(catalog: &Catalog, track: &Track) -> Option<Measures> {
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
        let mut bodies: Vec<(String, usize)> = catalog
            .entities
            .values()
            .filter(|e| e.kind != runtime::catalog::EntityKind::RobotLink)
            .filter_map(|e| {
                let name = e.body.clone()?;
                let id = model.name_to_id(MjtObj::mjOBJ_BODY, &name)?;
                Some((name, id))
            })
            .collect();
        let catalog_bodies = bodies.len();
        bodies.extend((0..model.ffi().nbody as usize).filter_map(|b| {
            let name = model.id_to_name(MjtObj::mjOBJ_BODY, b)?;
            name.starts_with("panda_").then(|| (name.to_string(), b))
        }));
        let geom_slot = (0..model.ffi().ngeom as usize)
            .map(|g| {
                let body = model.geom_bodyid()[g] as usize;
                bodies.iter().position(|(_, id)| *id == body)
            })
            .collect();
        let hand = model
            .name_to_id(MjtObj::mjOBJ_BODY, "panda_hand")
            .ok_or_else(|| crate::mujoco_panda::SimError::Missing("body", "panda_hand".into()))?;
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
        Ok(Observer {
            bodies,
            catalog_bodies,
            geom_slot,
            hand,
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
