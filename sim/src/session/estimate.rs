//! What the controller perceives of the objects: their poses as a pose tracker gives them.
//! Without a `noise` fault the estimate is the simulator's state. With one, every object's
//! pose is measured at [`FRAME_RATE`] with independent Gaussian error (σ per axis in position
//! and rotation), and the tracker's estimate is the running mean of the measurements over
//! the last [`WINDOW`] frames — a static-object filter that follows the body as it moves — so
//! its error starts at σ with the first frame and settles near σ/√WINDOW. The robot's own
//! links come from its kinematics and carry no error; verification and the scene's measures
//! read the true state.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use relations_dsl::sample::Sampler;
use runtime::ground::Observation;
use runtime::robot::Robot;

use crate::mujoco_panda::MujocoPanda;
use crate::observer::pose;

/// Pose measurements per second.
pub const FRAME_RATE: f64 = 30.0;
/// Frames the tracker averages.
pub const WINDOW: f64 = 30.0;

/// The estimator: per body, the error of its current estimate.
pub(super) struct Estimate {
    /// (σ position in m, σ rotation in rad) and the seeded source, with a `noise` fault.
    noise: Option<((f64, f64), Sampler)>,
    /// Per body: position error and rotation error (rotation vector) of the estimate.
    filtered: Vec<(Vector3<f64>, Vector3<f64>)>,
    errors: Vec<(Vector3<f64>, UnitQuaternion<f64>)>,
    frames: f64,
    next_frame: f64,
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
            filtered: vec![(Vector3::zeros(), Vector3::zeros()); bodies],
            errors: vec![(Vector3::zeros(), UnitQuaternion::identity()); bodies],
            frames: 0.0,
            next_frame: 0.0,
        }
    }

    /// At time `t`: a new frame of measurements when one is due, folded into the estimates.
    pub fn update(&mut self, t: f64) {
        let Some(((position, rotation), rng)) = &mut self.noise else {
            return;
        };
        if t < self.next_frame {
            return;
        }
        self.next_frame += 1.0 / FRAME_RATE;
        self.frames = (self.frames + 1.0).min(WINDOW);
        let gain = 1.0 / self.frames;
        for (f, e) in self.filtered.iter_mut().zip(&mut self.errors) {
            let p = Vector3::new(gaussian(rng), gaussian(rng), gaussian(rng)) * *position;
            let w = Vector3::new(gaussian(rng), gaussian(rng), gaussian(rng)) * *rotation;
            f.0 += (p - f.0) * gain;
            f.1 += (w - f.1) * gain;
            *e = (f.0, UnitQuaternion::from_scaled_axis(f.1));
        }
    }

    /// The estimate of body `body` whose true pose is `truth`.
    pub fn of(&self, body: usize, truth: Isometry3<f64>) -> Isometry3<f64> {
        match self.errors.get(body) {
            Some((p, r)) if self.noise.is_some() => Isometry3::from_parts(
                Translation3::from(truth.translation.vector + p),
                r * truth.rotation,
            ),
            _ => truth,
        }
    }

    /// The estimate of body `body` now.
    pub fn body(&self, mj: &MujocoPanda, body: usize) -> Isometry3<f64> {
        self.of(body, pose(mj.data.xpos()[body], mj.data.xquat()[body]))
    }
}

/// A standard normal draw (Box–Muller).
fn gaussian(rng: &mut Sampler) -> f64 {
    let u = rng.uniform(f64::MIN_POSITIVE, 1.0);
    let v = rng.uniform(0.0, 1.0);
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// Poses by name as the controller perceives them: robot links exact, objects estimated.
pub(super) struct Perceived<'a> {
    pub mj: &'a MujocoPanda,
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
