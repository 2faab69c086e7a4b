//! What the runner records of a run: the pose of every catalog body and the value of every
//! articulation at 100 Hz, and how long any two bodies touched — the simulator's true state,
//! from which scene measures are evaluated afterwards.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use semantics::catalog::Catalog;

/// Name of the robot in contact queries (the scene measures' own name for it): any body of
/// the robot's tree.
pub use semantics::scene_measure::ROBOT;

/// What the runner observed over a run.
#[derive(Clone, Debug, Default)]
pub struct Track {
    /// Sample times (s).
    pub time: Vec<f64>,
    /// Pose of each catalog body at each sample.
    pub bodies: BTreeMap<String, Vec<Isometry3<f64>>>,
    /// Seconds of contact between two bodies (names sorted).
    pub contact: BTreeMap<(String, String), f64>,
    /// The names of the robot's bodies.
    pub robot: std::collections::BTreeSet<String>,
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
            name == query || (query == ROBOT && self.robot.contains(name))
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

/// Records a [`Track`] from MuJoCo's state; allocation-free per step once built (samples go
/// into vectors reserved for a long run).
pub struct Observer {
    /// (name, MuJoCo body id) of catalog bodies, then of robot bodies.
    bodies: Vec<(String, usize)>,
    /// How many of `bodies` are catalog bodies (the rest are the robot's).
    catalog_bodies: usize,
    geom_slot: Vec<Option<usize>>,
    /// (joint name, qpos address) of the catalog's articulations.
    joints: Vec<(String, usize)>,
    /// Seconds in contact, by pair `a * n + b` of body slots (a < b).
    touching: Vec<f64>,
    /// The pairs touching in this step, each once: a few, where a flag per pair would be
    /// cleared and scanned over all n² of them every step.
    touched_now: Vec<usize>,
    track: Track,
}

/// The simulator state the observer reads.
type Data = mujoco_rs::prelude::MjData<Box<mujoco_rs::prelude::MjModel>>;

/// Samples reserved: 100 Hz for five minutes.
const RESERVED_SAMPLES: usize = 30_000;

impl Observer {
    /// An observer of the catalog's bodies and the robot's in a model.
    pub fn new(
        mj: &crate::mujoco_world::MujocoWorld,
        catalog: &Catalog,
    ) -> Result<Observer, crate::mujoco_world::SimError> {
        use mujoco_rs::prelude::MjtObjBase as MjtObj;
        let model = mj.data.model();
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
                let new = mj.is_robot(b) && !bodies.iter().any(|(n, _)| n == name);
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
            robot: (0..model.ffi().nbody as usize)
                .filter(|&b| mj.is_robot(b))
                .filter_map(|b| Some(model.id_to_name(MjtObj::mjOBJ_BODY, b)?.to_string()))
                .collect(),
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
            joints,
            touching: vec![0.0; n * n],
            // No step can touch more distinct pairs than there are.
            touched_now: Vec::with_capacity(n * n),
            track,
        })
    }

    /// Records the catalog bodies' poses and the articulations' values.
    pub fn sample(&mut self, data: &Data, t: f64) {
        let at = |id: usize| pose(data.xpos()[id], data.xquat()[id]);
        self.track.time.push(t);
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
        self.touched_now.clear();
        for c in data.contact() {
            if c.dist > 0.0 {
                continue;
            }
            let slot = |g: i32| self.geom_slot.get(g as usize).copied().flatten();
            if let (Some(a), Some(b)) = (slot(c.geom[0]), slot(c.geom[1]))
                && a != b
            {
                let pair = a.min(b) * n + a.max(b);
                if !self.touched_now.contains(&pair) {
                    self.touched_now.push(pair);
                }
            }
        }
        for &pair in &self.touched_now {
            self.touching[pair] += dt;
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
