//! What the controller perceives of the objects: their poses as a pose estimator gives them.
//! Without a `noise` fault the estimate is the simulator's state. With one, each perception —
//! every phase's activation, when C_ground reads the scene — draws a fresh Gaussian error per
//! object (σ per axis in position and in rotation), and the object is tracked with that error
//! until the next perception, as a tracker initialised from one detection would. The robot's
//! own links come from its kinematics and carry no error; verification and the scene's
//! measures read the true state.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use relations_dsl::sample::Sampler;
use runtime::ground::Observation;
use runtime::robot::Robot;

use crate::mujoco_panda::MujocoPanda;
use crate::observer::pose;

/// The estimator: per body, the error of its current estimate.
pub(super) struct Estimate {
    /// (σ position in m, σ rotation in rad) and the seeded source, with a `noise` fault.
    noise: Option<((f64, f64), Sampler)>,
    errors: Vec<(Vector3<f64>, UnitQuaternion<f64>)>,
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
            errors: vec![(Vector3::zeros(), UnitQuaternion::identity()); bodies],
        }
    }

    /// A new perception: every body's error drawn afresh.
    pub fn perceive(&mut self) {
        let Some(((position, rotation), rng)) = &mut self.noise else {
            return;
        };
        for e in &mut self.errors {
            let p = Vector3::new(gaussian(rng), gaussian(rng), gaussian(rng)) * *position;
            let w = Vector3::new(gaussian(rng), gaussian(rng), gaussian(rng)) * *rotation;
            *e = (p, UnitQuaternion::from_scaled_axis(w));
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
