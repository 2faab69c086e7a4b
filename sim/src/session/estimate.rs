//! What the controller perceives of the objects: their poses as a pose tracker gives them.
//! Without a `noise` fault the estimate is the simulator's state. With one, every object's
//! pose is measured at [`FRAME_RATE`] with independent Gaussian error (σ per axis in position
//! and rotation), and the tracker's estimate is a running mean of the measurements that
//! follows the body as it moves. Its memory depends on whether the body is at rest in its
//! frame — on its support in the world, or riding in the hand: at rest it keeps averaging,
//! so its error falls as σ/√n over the n frames of the rest; moving, it remembers the last
//! [`MOVING_WINDOW`] frames. A real tracker tells the two apart by its innovation; here it
//! reads the true motion against [`REST_SPEED`], which a 2 mm tracker at 30 Hz would detect
//! within about a second. The tracker knows its own uncertainty (the standard deviation of
//! its error, propagated frame by frame), which the session turns into the margin a
//! completion predicate must hold by. The robot's own links come from its kinematics and
//! carry no error; verification and the scene's measures read the true state.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use relations_core::sample::Sampler;
use runtime::ground::Observation;
use runtime::robot::Robot;
use semantics::catalog::Play;

use crate::mujoco_world::MujocoWorld;
use crate::observer::pose;

/// Pose measurements per second.
pub const FRAME_RATE: f64 = 30.0;
/// Frames the tracker of a moving body averages.
pub const MOVING_WINDOW: f64 = 30.0;
/// Frames the tracker of a body at rest averages at most (100 s: a bound for rounding, not
/// a model).
pub const REST_WINDOW: f64 = 3000.0;
/// Speed (m/s) and turn rate (rad/s) in its frame below which a body counts as at rest.
pub const REST_SPEED: (f64, f64) = (0.005, 0.05);

/// One body's tracker.
#[derive(Clone, Copy)]
struct Track {
    /// Position error and rotation error (rotation vector) of the estimate.
    error: (Vector3<f64>, Vector3<f64>),
    /// The rotation error as a quaternion, for [`Estimate::of`].
    rotation: UnitQuaternion<f64>,
    /// Frames averaged (the inverse of the next frame's gain).
    frames: f64,
    /// Variance of the error per axis, as a fraction of the measurement's σ².
    variance: f64,
    /// True pose at the last frame, in the world and in the hand.
    last: (Isometry3<f64>, Isometry3<f64>),
}

/// The estimator: per body, its tracker.
pub(super) struct Estimate {
    /// (σ position in m, σ rotation in rad) and the seeded source, with a `noise` fault.
    noise: Option<((f64, f64), Sampler)>,
    tracks: Vec<Track>,
    next_frame: f64,
    /// Per body, where the controller believes it is against where it is, for bodies it does
    /// not perceive (a fixture where the scene file says); empty when it believes the truth.
    believed: Vec<Vector3<f64>>,
}

impl Estimate {
    /// The estimator of a model with `bodies` bodies; `noise` is (mm, degrees) σ per axis.
    pub fn new(bodies: usize, noise: Option<(f64, f64)>, seed: u64) -> Estimate {
        Estimate {
            noise: noise.map(|(mm, deg)| {
                (
                    (mm * 1e-3, deg.to_radians()),
                    Sampler::new(seed ^ 0x0b5e_55ed),
                )
            }),
            tracks: vec![
                Track {
                    error: (Vector3::zeros(), Vector3::zeros()),
                    rotation: UnitQuaternion::identity(),
                    frames: 0.0,
                    variance: 0.0,
                    last: (Isometry3::identity(), Isometry3::identity()),
                };
                bodies
            ],
            next_frame: 0.0,
            believed: Vec::new(),
        }
    }

    /// Moves the belief about body `body` and every body of its kinematic tree by `by` (a
    /// fixture where the scene file says, or where what rests on it shows), given each body's
    /// tree root `roots`.
    pub fn correct(&mut self, body: usize, by: Vector3<f64>, roots: &[i32]) {
        let Some(&root) = roots.get(body) else {
            return;
        };
        if self.believed.is_empty() {
            self.believed = vec![Vector3::zeros(); roots.len()];
        }
        for (offset, &r) in self.believed.iter_mut().zip(roots) {
            if r == root {
                *offset += by;
            }
        }
    }

    /// At time `t`: a new frame of measurements when one is due, folded into the estimates.
    pub fn update(&mut self, t: f64, mj: &MujocoWorld) {
        let Some(((position, rotation), rng)) = &mut self.noise else {
            return;
        };
        if t < self.next_frame {
            return;
        }
        self.next_frame += 1.0 / FRAME_RATE;
        let hand = mj.pose(mj.hand());
        let (xpos, xquat) = (mj.data.xpos(), mj.data.xquat());
        for (body, track) in self.tracks.iter_mut().enumerate() {
            let world = pose(xpos[body], xquat[body]);
            let in_hand = hand.inverse() * world;
            let resting = track.frames == 0.0
                || still(&track.last.0, &world)
                || still(&track.last.1, &in_hand);
            track.last = (world, in_hand);
            let memory = if resting { REST_WINDOW } else { MOVING_WINDOW };
            track.frames = (track.frames + 1.0).min(memory);
            let gain = 1.0 / track.frames;
            let p = Vector3::new(gaussian(rng), gaussian(rng), gaussian(rng)) * *position;
            let w = Vector3::new(gaussian(rng), gaussian(rng), gaussian(rng)) * *rotation;
            track.error.0 += (p - track.error.0) * gain;
            track.error.1 += (w - track.error.1) * gain;
            track.rotation = UnitQuaternion::from_scaled_axis(track.error.1);
            track.variance = (1.0 - gain).powi(2) * track.variance + gain * gain;
        }
    }

    /// The estimate of body `body` whose true pose is `truth`.
    pub fn of(&self, body: usize, truth: Isometry3<f64>) -> Isometry3<f64> {
        let truth = match self.believed.get(body) {
            Some(offset) => Isometry3::from_parts(
                Translation3::from(truth.translation.vector + offset),
                truth.rotation,
            ),
            None => truth,
        };
        match self.tracks.get(body) {
            Some(track) if self.noise.is_some() => Isometry3::from_parts(
                Translation3::from(truth.translation.vector + track.error.0),
                track.rotation * truth.rotation,
            ),
            _ => truth,
        }
    }

    /// The estimate of body `body` now.
    pub fn body(&self, mj: &MujocoWorld, body: usize) -> Isometry3<f64> {
        self.of(body, pose(mj.data.xpos()[body], mj.data.xquat()[body]))
    }

    /// The standard deviation per axis of body `body`'s estimate now: in position at a point
    /// `lever` metres from its origin, and in rotation. Zero without noise.
    pub fn spread(&self, body: usize, lever: f64) -> Play {
        match (&self.noise, self.tracks.get(body)) {
            (Some(((position, rotation), _)), Some(track)) => {
                let sd = track.variance.sqrt();
                Play {
                    length: sd * (position * position + (rotation * lever).powi(2)).sqrt(),
                    angle: sd * rotation,
                }
            }
            _ => Play::default(),
        }
    }
}

/// Whether a body moved less than [`REST_SPEED`] allows between two frames.
fn still(before: &Isometry3<f64>, now: &Isometry3<f64>) -> bool {
    let moved = (now.translation.vector - before.translation.vector).norm();
    let turned = now.rotation.angle_to(&before.rotation);
    moved * FRAME_RATE < REST_SPEED.0 && turned * FRAME_RATE < REST_SPEED.1
}

/// A standard normal draw (Box–Muller).
fn gaussian(rng: &mut Sampler) -> f64 {
    let u = rng.uniform(f64::MIN_POSITIVE, 1.0);
    let v = rng.uniform(0.0, 1.0);
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// Poses by name as the controller perceives them: robot links exact, objects estimated.
pub(super) struct Perceived<'a> {
    pub mj: &'a MujocoWorld,
    pub estimate: &'a Estimate,
}

impl Observation for Perceived<'_> {
    fn pose(&self, body: &str) -> Option<Isometry3<f64>> {
        let id = self.mj.body_id(body)?;
        let truth = pose(self.mj.data.xpos()[id], self.mj.data.xquat()[id]);
        Some(if self.mj.body(body).is_some() {
            truth
        } else {
            self.estimate.of(id, truth)
        })
    }
}
