//! A phase's activation: C_ground for each of its relations on the scene as it is when the
//! phase begins, composed into a fresh controller, and what the session must refresh every
//! step while the phase runs — operands on bodies that move on their own, features of held
//! objects as they sit in the hand, the weight the hand carries.

use mujoco_rs::prelude::*;
use nalgebra::Vector3;
use relations::primitive::AnyPrimitive;
use runtime::collision::{CollisionSphere, Obstacle, ground_avoidance};
use runtime::executor::PhaseSpec;
use runtime::flow::Controller;
use runtime::ground::{Holds, Observation, ground};
use runtime::leaf::{Carrier, Policy, RelationLeaf};
use runtime::lock::CoordinateLock;
use runtime::rmp::Attractor;
use runtime::robot::{Joints, Robot, Spatial, linear_row};
use semantics::catalog::{Catalog, Play};
use semantics::validate::{TypedAction, TypedTopology};

use super::RunError;
use super::estimate::{Estimate, Perceived};
use super::options::RunOptions;
use crate::mujoco_world::MujocoWorld;
use crate::observer::pose;

/// The anchor's distance from its body's origin (zero for primitives without an anchor).
fn lever(local: &AnyPrimitive) -> f64 {
    local.anchor().map_or(0.0, |a| a.norm())
}

/// Standard gravity (m/s²), as in the generated MJCF's default option.
pub(super) const GRAVITY: f64 = 9.81;

/// Which operand of a relation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    Subject,
    Reference,
}

/// An operand on a body that moves on its own (a free object, a door on its hinge).
#[derive(Clone, Copy, Debug)]
struct MovingOperand {
    leaf: usize,
    side: Side,
    body: usize,
    /// The body's free joint's first dof, when it has one.
    free_dof: Option<usize>,
    /// Distance of the operand's anchor from the body's origin (m): a rotation error of the
    /// body's estimate moves the anchor by this lever.
    lever: f64,
}

/// An operand on an object the hand holds, carried at the object's observed pose in the hand.
#[derive(Clone, Debug)]
struct HeldOperand {
    leaf: usize,
    side: Side,
    object: usize,
    link: usize,
    /// The feature in the object's frame.
    feature: AnyPrimitive,
}

/// A held object, whose weight is fed forward at its centre of mass.
#[derive(Clone, Debug)]
pub(super) struct HeldLoad {
    /// Catalog entity.
    pub object: String,
    /// The controller model's mass (kg).
    pub mass: f64,
    /// The model's centre of mass in the hand's frame, where the perceived pose puts it.
    pub com_in_hand: Vector3<f64>,
}

/// What the scene is grounded against when a phase begins.
pub(super) struct Grounding<'s> {
    pub typed: &'s TypedTopology,
    pub catalog: &'s Catalog,
    pub mj: &'s MujocoWorld,
    pub spheres: &'s [CollisionSphere],
    /// The arm links' spheres, kept clear of every obstacle the phase's relations name.
    pub link_spheres: &'s [CollisionSphere],
    pub options: &'s RunOptions,
    /// What the controller perceives of the objects.
    pub estimate: &'s Estimate,
    /// Each body's subtree mass as the controller's model has it (a `mass` fault changes
    /// only the simulator's).
    pub assumed_mass: &'s [f64],
}

/// The phase the session is in: its controller's leaves mapped back to the topology and what
/// is refreshed every step.
#[derive(Debug, Default)]
pub(super) struct Activation {
    /// Topology index of each relation leaf of the controller.
    pub relation_of_leaf: Vec<usize>,
    /// Topology indices of the avoidance relations.
    pub avoided: Vec<usize>,
    /// The leaf whose natural-form force is compared with the lock's.
    pub probed: Option<usize>,
    moving: Vec<MovingOperand>,
    held: Vec<HeldOperand>,
    pub loads: Vec<HeldLoad>,
    /// Leaves of relations whose holding frees a held object of its support
    /// ([`relations_core::vocabulary::TypeSpec::frees_subject`]): while one holds, the load
    /// can be weighed.
    freeing: Vec<usize>,
}

impl Grounding<'_> {
    fn error(&self, spec: &PhaseSpec, message: impl ToString) -> RunError {
        RunError::Ground {
            phase: spec.name.clone(),
            message: message.to_string(),
        }
    }

    /// Grounds the phase: the controller that runs it and its [`Activation`]. Grasps are
    /// grounded first, so held objects' features ride with the hand in this phase.
    pub fn activate(
        &self,
        spec: &PhaseSpec,
        holds: &mut Holds,
    ) -> Result<(Controller, Activation), RunError> {
        let obs = Perceived {
            mj: self.mj,
            estimate: self.estimate,
        };
        let mut order = spec.relations.clone();
        order.sort_by_key(|&i| !self.typed.relations[i].holds_subject());
        let mut controller = Controller::with_period(self.mj.data.model().opt().timestep);
        let mut activation = Activation::default();
        let mut kept_from_the_arm = Vec::new();
        for i in order {
            let rel = &self.typed.relations[i];
            if matches!(rel.action, TypedAction::AvoidCollision) {
                let mut leaf =
                    ground_avoidance(rel, self.catalog, &obs, holds, self.mj, self.spheres)
                        .map_err(|e| self.error(spec, e))?;
                // An obstacle is one for the whole arm, whatever the relation's subject: the
                // arm's links avoid it once, however many relations name it, and never an
                // obstacle the arm itself carries.
                let obstacle = rel.reference.as_ref().map(|r| (&r.catalog, &r.feature));
                if !matches!(leaf.carrier, Carrier::Robot(_))
                    && !kept_from_the_arm.contains(&obstacle)
                {
                    leaf.spheres.extend_from_slice(self.link_spheres);
                    kept_from_the_arm.push(obstacle);
                }
                controller.avoid.push(leaf);
                activation.avoided.push(i);
                continue;
            }
            let g = ground(rel, self.catalog, &obs, holds).map_err(|e| self.error(spec, e))?;
            let poses = |b: &str| obs.pose(b);
            let mut leaf =
                RelationLeaf::new(g, self.mj, &poses).map_err(|e| self.error(spec, e))?;
            if !leaf.grounded().registration.form.info().behaviour.drives {
                // A monitor's residual gates the phases, but it pulls with no weight.
                leaf.policy = Policy::Attractor(Attractor {
                    w_max: 0.0,
                    w_min: 0.0,
                    integral_gain: 0.0,
                    ..Default::default()
                });
            }
            controller.relations.push(leaf);
            activation.relation_of_leaf.push(i);
        }
        activation.moving = self.moving_operands(&controller.relations);
        activation.held = self.held_operands(&activation.relation_of_leaf, holds);
        if let Some(lock) = self.lock(spec, &controller.relations)? {
            controller.locks.push(lock);
        }
        activation.probed = self
            .options
            .probe
            .as_ref()
            .and_then(|id| {
                controller
                    .relations
                    .iter()
                    .position(|l| &l.grounded().id == id)
            })
            .filter(|_| !controller.locks.is_empty());
        activation.loads = self.loads(holds);
        activation.freeing = self.freeing(&activation.relation_of_leaf, holds);
        controller.robot_leaves.posture = Some(self.mj.arm.home());
        controller.spheres = self.spheres.to_vec();
        controller.obstacles.extend(self.planes());
        Ok((controller, activation))
    }

    /// The ablation's coordinate lock, captured at activation when this phase asks for it.
    fn lock(
        &self,
        spec: &PhaseSpec,
        leaves: &[RelationLeaf],
    ) -> Result<Option<CoordinateLock>, RunError> {
        let Some((id, which)) = &self.options.lock else {
            return Ok(None);
        };
        if self
            .options
            .lock_phase
            .as_ref()
            .is_some_and(|p| p != &spec.name)
        {
            return Ok(None);
        }
        let Some(leaf) = leaves.iter().find(|l| &l.grounded().id == id) else {
            return Ok(None);
        };
        CoordinateLock::capture(leaf, self.mj, *which, leaves)
            .map(Some)
            .ok_or_else(|| {
                self.error(
                    spec,
                    format!("relation `{id}` has no lockable coordinate on the robot"),
                )
            })
    }

    fn moving_operands(&self, leaves: &[RelationLeaf]) -> Vec<MovingOperand> {
        let model = self.mj.data.model();
        let mut moving = Vec::new();
        for (leaf, l) in leaves.iter().enumerate() {
            for (side, carried) in [
                (Side::Subject, &l.grounded().subject),
                (Side::Reference, &l.grounded().reference),
            ] {
                let Some(name) = carried.body.as_deref() else {
                    continue;
                };
                if self.mj.body(name).is_some() {
                    continue;
                }
                let Some(body) = model.name_to_id(MjtObjBase::mjOBJ_BODY, name) else {
                    continue;
                };
                let free_dof = (0..model.ffi().njnt as usize)
                    .find(|&j| {
                        model.jnt_bodyid()[j] as usize == body
                            && model.jnt_type()[j] == MjtJoint::mjJNT_FREE
                    })
                    .map(|j| model.jnt_dofadr()[j] as usize);
                moving.push(MovingOperand {
                    leaf,
                    side,
                    body,
                    free_dof,
                    lever: lever(&carried.local),
                });
            }
        }
        moving
    }

    /// Features of held objects are carried by the hand at the object's observed pose in the
    /// hand, refreshed every step, so a slip in the grasp is seen and corrected rather than
    /// assumed away at the moment of grasping.
    fn held_operands(&self, relation_of_leaf: &[usize], holds: &Holds) -> Vec<HeldOperand> {
        let model = self.mj.data.model();
        let body = |name: &str| model.name_to_id(MjtObjBase::mjOBJ_BODY, name);
        let mut held = Vec::new();
        for (leaf, &i) in relation_of_leaf.iter().enumerate() {
            let rel = &self.typed.relations[i];
            if rel.holds_subject() {
                continue;
            }
            for (side, binding) in [
                (Side::Subject, &rel.subject),
                (Side::Reference, &rel.reference),
            ] {
                let Some(binding) = binding else { continue };
                let Some((link, _)) = holds.0.get(&binding.catalog) else {
                    continue;
                };
                let entity = &self.catalog.entities[&binding.catalog];
                let (Some(object), Some(link), Some(feature)) = (
                    entity.body.as_deref().and_then(body),
                    body(link),
                    entity.feature_primitive(binding.feature.as_deref()),
                ) else {
                    continue;
                };
                held.push(HeldOperand {
                    leaf,
                    side,
                    object,
                    link,
                    feature,
                });
            }
        }
        held
    }

    fn loads(&self, holds: &Holds) -> Vec<HeldLoad> {
        let model = self.mj.data.model();
        let hand = self.mj.pose(self.mj.hand());
        holds
            .0
            .keys()
            .filter_map(|object| {
                let name = self.catalog.entities.get(object)?.body.as_deref()?;
                let body = model.name_to_id(MjtObjBase::mjOBJ_BODY, name)?;
                let ipos = model.body_ipos()[body];
                let com = self.estimate.body(self.mj, body)
                    * nalgebra::Point3::new(ipos[0], ipos[1], ipos[2]);
                Some(HeldLoad {
                    object: object.clone(),
                    mass: self.assumed_mass[body],
                    com_in_hand: hand.inverse_transform_point(&com).coords,
                })
            })
            .collect()
    }

    /// The scene's planes (MuJoCo plane geoms, a table's top) where the controller believes
    /// them: the hand keeps clear of the table as it is found, not as the file has it.
    fn planes(&self) -> Vec<Obstacle> {
        let model = self.mj.data.model();
        (0..model.ffi().ngeom as usize)
            .filter(|&g| model.geom_type()[g] == MjtGeomBase::mjGEOM_PLANE)
            .filter(|&g| !self.mj.is_robot(model.geom_bodyid()[g] as usize))
            .map(|g| {
                let body = self.estimate.body(self.mj, model.geom_bodyid()[g] as usize);
                let (p, q) = (model.geom_pos()[g], model.geom_quat()[g]);
                let local = crate::observer::pose(p, q);
                let plane = body * local;
                Obstacle::Plane {
                    point: plane.translation.vector,
                    normal: plane.rotation * Vector3::z(),
                }
            })
            .collect()
    }

    fn freeing(&self, relation_of_leaf: &[usize], holds: &Holds) -> Vec<usize> {
        relation_of_leaf
            .iter()
            .enumerate()
            .filter(|&(_, &i)| {
                let rel = &self.typed.relations[i];
                rel.relation.spec().frees_subject
                    && rel
                        .subject
                        .as_ref()
                        .is_some_and(|s| holds.0.contains_key(&s.catalog))
            })
            .map(|(leaf, _)| leaf)
            .collect()
    }
}

impl Activation {
    /// Objects move on their own: their poses and twists, and held features as they sit in
    /// the hand, observed every step.
    pub fn observe(&self, controller: &mut Controller, mj: &MujocoWorld, estimate: &Estimate) {
        let data = &mj.data;
        for m in &self.moving {
            let at = estimate.body(mj, m.body);
            let twist = match m.free_dof {
                Some(d) => {
                    let v = data.qvel();
                    // A free joint's qvel: linear velocity of the body origin (world), angular
                    // velocity (body frame).
                    let w = at.rotation * Vector3::new(v[d + 3], v[d + 4], v[d + 5]);
                    Spatial::new(w.x, w.y, w.z, v[d], v[d + 1], v[d + 2])
                }
                None => {
                    // Articulated parts (a door on its hinge): the body frame's velocity from
                    // the last forward pass, [ω; v] in world axes at the body origin. Treating
                    // a door as still made a grasp relation on its handle brake every motion
                    // that opened it.
                    let v = data.object_velocity(MjtObjBase::mjOBJ_XBODY, m.body, false);
                    Spatial::new(v[0], v[1], v[2], v[3], v[4], v[5])
                }
            };
            controller.relations[m.leaf].set_moving(m.side == Side::Subject, at, twist);
        }
        for h in &self.held {
            let link = pose(data.xpos()[h.link], data.xquat()[h.link]);
            let in_hand = h
                .feature
                .transformed(&(link.inverse() * estimate.body(mj, h.object)));
            controller.relations[h.leaf].set_local(h.side == Side::Subject, in_hand);
        }
    }

    /// Whether a held object hangs free now: a relation that frees it of its support holds.
    pub fn hangs_free(&self, controller: &Controller) -> bool {
        self.freeing
            .iter()
            .any(|&l| controller.relations[l].state.complete)
    }

    /// A held object's weight, carried by the hand at the object's centre of mass, fed
    /// forward so equality residuals do not sag: the model's, or with `weighed` (a single
    /// held object's mass and centre of mass in the hand) what the arm measured. It is a
    /// weight, not the load felt now, so pressing a held object onto a support is not
    /// amplified into a push.
    pub fn load(&self, mj: &MujocoWorld, weighed: Option<(f64, Vector3<f64>)>) -> Joints {
        // The weight acts along z at the centre of mass: Aᵀ (0, 0, 0, 0, 0, w).
        let up = linear_row(&Vector3::z());
        let hand = mj.pose(mj.hand());
        let mut load = Joints::zeros();
        for l in &self.loads {
            let (mass, com) = match weighed {
                Some(w) if self.loads.len() == 1 => w,
                _ => (l.mass, l.com_in_hand),
            };
            let c = hand * nalgebra::Point3::from(com);
            load += mj.jacobian_transpose_mul(mj.hand(), &c.coords, &up) * (mass * GRAVITY);
        }
        load
    }

    /// The standard deviation per axis of leaf `leaf`'s perceived operands, together: what
    /// the estimate may be off by in the relation's output, to first order.
    pub fn spread(&self, leaf: usize, estimate: &Estimate) -> Play {
        let moving = self
            .moving
            .iter()
            .filter(|m| m.leaf == leaf)
            .map(|m| estimate.spread(m.body, m.lever));
        let held = self
            .held
            .iter()
            .filter(|h| h.leaf == leaf)
            .map(|h| estimate.spread(h.object, lever(&h.feature)));
        let (length, angle) = moving.chain(held).fold((0.0, 0.0), |(l, a), s| {
            (l + s.length * s.length, a + s.angle * s.angle)
        });
        Play {
            length: f64::sqrt(length),
            angle: f64::sqrt(angle),
        }
    }

    /// The hand let go: nothing is carried any more.
    pub fn release(&mut self) {
        self.loads.clear();
    }
}
