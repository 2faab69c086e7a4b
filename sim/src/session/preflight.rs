//! Before a robot moves: the state it starts from within its joint limits, every phase
//! grounded against the world as it is now, and each target fixed in the world within the
//! arm's reach. What fails is said in the user's terms, all of it at once.

use relations::primitive::AnyPrimitive;
use runtime::executor::PhaseSpec;
use runtime::ground::Holds;
use runtime::robot::Robot;

use super::Session;
use super::activation::Grounding;

impl Session<'_> {
    /// What would stop the run, found without moving: the start outside the joint limits, a
    /// phase that does not ground, a target beyond the arm's reach. Phases are grounded in
    /// order on the world as it is now, with what earlier phases would grasp held.
    pub fn preflight(&self) -> Vec<String> {
        let mut problems = self.start_outside_limits();
        let grounding = Grounding {
            typed: self.typed,
            catalog: self.catalog,
            mj: &self.mj,
            spheres: &self.spheres,
            link_spheres: &self.link_spheres,
            options: &self.options,
            estimate: &self.estimate,
            assumed_mass: &self.assumed_mass,
        };
        let (shoulder, reach) = self.mj.reach();
        let mut holds = Holds::default();
        for spec in PhaseSpec::plan(self.typed) {
            let controller = match grounding.activate(&spec, &mut holds) {
                Ok((controller, _)) => controller,
                Err(e) => {
                    problems.push(e.to_string());
                    continue;
                }
            };
            for leaf in &controller.relations {
                let g = leaf.grounded();
                // A target the robot carries moves with it; one fixed in the world must be
                // within reach of the shoulder.
                if g.reference
                    .body
                    .as_deref()
                    .is_some_and(|b| self.mj.body(b).is_some())
                {
                    continue;
                }
                let Some((at, radius)) = extent(&g.reference, &self.mj) else {
                    continue;
                };
                let distance = (at - shoulder).norm() + radius;
                if distance > reach {
                    problems.push(format!(
                        "phase `{}`: relation `{}`'s target is {distance:.3} m from the arm's first joint, beyond its reach of {reach:.3} m",
                        spec.name, g.id
                    ));
                }
            }
        }
        problems
    }

    fn start_outside_limits(&self) -> Vec<String> {
        let (q, limits) = (self.mj.q(), self.mj.limits());
        (0..self.mj.arm.qpos.len())
            .filter(|&i| !(limits.position_min[i]..=limits.position_max[i]).contains(&q[i]))
            .map(|i| {
                format!(
                    "joint `{}` is at {:.4} rad, outside its limits {:.4} … {:.4} rad",
                    self.mj.arm.description.joints[i],
                    q[i],
                    limits.position_min[i],
                    limits.position_max[i]
                )
            })
            .collect()
    }
}

/// Where a target is in the world and how far it extends from there: a point or a frame's
/// origin, a circle's or a sphere's centre and radius. Lines, planes and directions have no
/// place to reach.
fn extent(
    carried: &runtime::ground::Carried,
    mj: &crate::mujoco_world::MujocoWorld,
) -> Option<(nalgebra::Vector3<f64>, f64)> {
    match carried.world(&super::scene::SimObservation(mj)).ok()? {
        AnyPrimitive::Point(p) => Some((p.position(), 0.0)),
        AnyPrimitive::Frame(f) => Some((f.position(), 0.0)),
        AnyPrimitive::Sphere(s) => Some((s.center(), s.radius())),
        AnyPrimitive::Circle(c) => Some((c.center(), c.radius())),
        _ => None,
    }
}
