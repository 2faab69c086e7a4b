//! `taskmap run`: a validated topology executed closed loop in MuJoCo at 1 kHz — C_ground at
//! each phase's activation, RMPflow composition, the safety layer, computed torque
//! τ = M(q) q̈ + c(q, q̇) through MuJoCo's mass matrix and bias forces, gripper events with
//! acknowledgment, and the phase executor. Writes `report.json` and `trace.csv`.

use std::collections::BTreeMap;
use std::path::Path;

use mujoco_rs::prelude::*;
use nalgebra::{Isometry3, Quaternion, UnitQuaternion, Vector3};
use runtime::catalog::Catalog;
use runtime::collision::CollisionSphere;
use runtime::executor::{
    ExecutorConfig, FailureReport, Outcome, PhaseExecutor, PhaseSpec, RelationStatus,
};
use runtime::flow::Controller;
use runtime::ground::{Holds, Observation, ground};
use runtime::leaf::RelationLeaf;
use runtime::panda::{HOME, Panda};
use runtime::robot::{DOF, Joints, Robot};
use runtime::safety::{Interventions, clamp_torque};
use runtime::topology::GripperCommand;
use runtime::trace::Trace;
use runtime::validate::{TypedAction, TypedTopology};
use serde::Serialize;

use crate::mujoco_panda::{MujocoPanda, SimError};

/// Standard gravity (m/s²), as in the generated MJCF's default option.
const GRAVITY: f64 = 9.81;
/// Finger opening per finger when open (m).
const OPEN: f64 = 0.04;

/// Run options.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Seed of the objects' initial positions and yaw.
    pub seed: u64,
    /// Longest a phase may take (s).
    pub phase_timeout: f64,
    /// Stall window (s).
    pub stall_time: f64,
    /// Lock a coordinate the named relation leaves free, at its value when the relation's
    /// phase activates (the paper's coordinate-lock ablation).
    pub lock: Option<(String, runtime::lock::LockCoordinate)>,
    /// Apply the lock only in this phase (every phase with the relation when `None`).
    pub lock_phase: Option<String>,
    /// Show a progress bar on a terminal.
    pub progress: bool,
    /// Render `run.mp4` into the output directory.
    pub video: bool,
    /// Stop with a failure after this much wall-clock time (a server's execution limit).
    pub wall_limit: Option<std::time::Duration>,
    /// With a lock: the relation whose progress it obstructs. The cosine similarity of their
    /// configuration-space natural-form forces is recorded at 100 Hz while both are active.
    pub probe: Option<String>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            seed: 0,
            phase_timeout: 20.0,
            stall_time: 4.0,
            lock: None,
            lock_phase: None,
            progress: false,
            video: true,
            wall_limit: None,
            probe: None,
        }
    }
}

/// One phase in the report.
#[derive(Clone, Debug, Serialize)]
pub struct PhaseReport {
    /// Name.
    pub name: String,
    /// Start time (s).
    pub start: f64,
    /// End time (s); absent if it never ended.
    pub end: Option<f64>,
    /// Whether its guard held.
    pub completed: bool,
    /// Final residual of each active continuous relation.
    pub residuals: BTreeMap<String, Vec<f64>>,
}

/// One event in the report.
#[derive(Clone, Debug, Serialize)]
pub struct EventReport {
    /// Relation id.
    pub id: String,
    /// `open` or `close`.
    pub command: String,
    /// When it was issued (s).
    pub issued: f64,
    /// When it was acknowledged (s).
    pub acknowledged: Option<f64>,
    /// Finger opening at acknowledgment (m, both fingers).
    pub width: Option<f64>,
}

/// The run report.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Scene name.
    pub scene: String,
    /// Seed.
    pub seed: u64,
    /// The verdict: every phase completed, every relation verified in the world held, the
    /// scene came to rest and every scene measure holds.
    pub success: bool,
    /// Why, in words.
    pub verdict: crate::verdict::Verdict,
    /// Every phase completed (the controller's view).
    pub completed: bool,
    /// Why it ended early.
    pub failure: Option<FailureReport>,
    /// Phases.
    pub phases: Vec<PhaseReport>,
    /// Gripper events.
    pub events: Vec<EventReport>,
    /// Safety-layer interventions summed over the run.
    pub interventions: Interventions,
    /// Final object poses: position and quaternion (w, x, y, z).
    pub final_poses: BTreeMap<String, [f64; 7]>,
    /// Simulated time (s).
    pub duration: f64,
    /// Colour of each relation in `residuals.png`.
    pub plot_legend: BTreeMap<String, String>,
    /// The video: frames written, or why there is none.
    pub video: VideoReport,
    /// Wall-clock seconds spent in each part of the loop.
    pub timing: Timing,
    /// Relations verified on the simulator's true state, as phases ended and at rest.
    pub verified: Vec<runtime::verdict::Check>,
    /// Lasting relations not verified at rest, and why.
    pub not_verified_at_rest: Vec<runtime::verdict::NotAtRest>,
    /// How the scene came to rest after the last phase (absent when the phases did not finish).
    pub rest: Option<crate::settle::Rest>,
    /// The scene's declared measures.
    pub measures: Vec<crate::measure::Criterion>,
    /// (time, cosine) of the lock's and the probed relation's natural-form forces.
    pub probe: Vec<[f64; 2]>,
}

/// Wall-clock time of a run by part (s).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Timing {
    /// `mj_step`.
    pub physics: f64,
    /// Observation, composition, safety layer and computed torque.
    pub control: f64,
    /// Trace recording, markers and video frames.
    pub logging: f64,
    /// Everything, including grounding at phase changes.
    pub total: f64,
}

/// What became of `run.mp4`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct VideoReport {
    /// Its path, when written.
    pub path: Option<String>,
    /// Frames written.
    pub frames: u32,
    /// Why video is off, when it is.
    pub off: Option<String>,
}

/// Why a run could not start.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The simulator could not be set up.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A relation could not be grounded.
    #[error("phase `{phase}`: {message}")]
    Ground {
        /// Phase.
        phase: String,
        /// What went wrong.
        message: String,
    },
    /// A continuous relation has no operand the robot moves in its phase: it would only wait.
    #[error("the robot cannot act on {} relation{}:\n{}", .0.len(), if .0.len() == 1 { "" } else { "s" }, .0.iter().map(|d| format!("  {d}")).collect::<Vec<_>>().join("\n"))]
    CannotAct(Vec<runtime::diagnostic::Diagnostic>),
    /// Output files could not be written.
    #[error("cannot write {0}: {1}")]
    Io(String, std::io::Error),
}

struct SimObservation<'a>(&'a MujocoPanda);

impl Observation for SimObservation<'_> {
    fn pose(&self, body: &str) -> Option<Isometry3<f64>> {
        let id = self
            .0
            .data
            .model()
            .name_to_id(MjtObjBase::mjOBJ_BODY, body)?;
        Some(crate::observer::pose(
            self.0.data.xpos()[id],
            self.0.data.xquat()[id],
        ))
    }
}

/// Seeded perturbation of free bodies: ±2 cm in x, y and ±15° of yaw.
fn perturb(mj: &mut MujocoPanda, seed: u64) {
    let mut rng = relations_dsl::sample::Sampler::new(seed);
    let model = mj.data.model();
    let free: Vec<usize> = (0..model.ffi().njnt as usize)
        .filter(|&j| model.jnt_type()[j] == MjtJoint::mjJNT_FREE)
        .map(|j| model.jnt_qposadr()[j] as usize)
        .collect();
    let qpos = mj.data.qpos_mut();
    for adr in free {
        qpos[adr] += rng.uniform(-0.02, 0.02);
        qpos[adr + 1] += rng.uniform(-0.02, 0.02);
        let yaw = rng.uniform(-15f64, 15.0).to_radians();
        let q = UnitQuaternion::from_scaled_axis(Vector3::z() * yaw);
        qpos[adr + 3] = q.w;
        qpos[adr + 4] = q.i;
        qpos[adr + 5] = q.j;
        qpos[adr + 6] = q.k;
    }
}

/// Seeded placement of articulated fixtures (a cabinet), which free-joint perturbation does
/// not reach: ±2 cm in x, y and ±10° of yaw about their origin.
fn place_articulated(model: &mut MjModel, catalog: &Catalog, seed: u64) {
    let mut rng = relations_dsl::sample::Sampler::new(seed ^ 0xa27c_u64);
    for entity in catalog
        .entities
        .values()
        .filter(|e| !e.articulations.is_empty())
    {
        let Some(b) = entity
            .body
            .as_deref()
            .and_then(|b| model.name_to_id(MjtObjBase::mjOBJ_BODY, b))
        else {
            continue;
        };
        let (dx, dy) = (rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02));
        let yaw =
            UnitQuaternion::from_scaled_axis(Vector3::z() * rng.uniform(-10f64, 10.0).to_radians());
        let pos = &mut model.body_pos_mut()[b];
        pos[0] += dx;
        pos[1] += dy;
        let q = model.body_quat()[b];
        let turned = yaw * UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
        model.body_quat_mut()[b] = [turned.w, turned.i, turned.j, turned.k];
    }
}

/// Runs a validated topology in the scene whose bodies are `scene_xml`.
pub fn run(
    typed: &TypedTopology,
    catalog: &Catalog,
    scene_xml: &str,
    opts: &RunOptions,
    out: Option<&Path>,
) -> Result<Report, RunError> {
    run_tracked(typed, catalog, scene_xml, opts, out).map(|(report, _)| report)
}

/// [`run`], also returning what the observer recorded (for measures beyond the family's).
pub fn run_tracked(
    typed: &TypedTopology,
    catalog: &Catalog,
    scene_xml: &str,
    opts: &RunOptions,
    out: Option<&Path>,
) -> Result<(Report, crate::observer::Track), RunError> {
    let idle = runtime::carry::Carry::of(typed, catalog).idle(typed);
    if !idle.is_empty() {
        return Err(RunError::CannotAct(
            idle.iter().map(|i| i.diagnostic(typed, catalog)).collect(),
        ));
    }
    let mut mj = MujocoPanda::from_xml_with(&crate::mjcf::model(scene_xml), |model| {
        place_articulated(model, catalog, opts.seed)
    })?;
    let model = mj.data.model();
    let motor: Vec<usize> = (1..=DOF)
        .map(|n| {
            model
                .name_to_id(MjtObjBase::mjOBJ_ACTUATOR, &format!("panda_motor{n}"))
                .ok_or_else(|| SimError::Missing("actuator", format!("panda_motor{n}")))
        })
        .collect::<Result<_, _>>()?;
    let gripper = model
        .name_to_id(MjtObjBase::mjOBJ_ACTUATOR, "panda_gripper")
        .ok_or_else(|| SimError::Missing("actuator", "panda_gripper".into()))?;
    let finger = model
        .name_to_id(MjtObjBase::mjOBJ_JOINT, "panda_finger_joint1")
        .ok_or_else(|| SimError::Missing("joint", "panda_finger_joint1".into()))?;
    let finger_qpos = model.jnt_qposadr()[finger] as usize;
    let nv = model.ffi().nv as usize;
    mj.set_state(&Joints::from(HOME), &Joints::zeros());
    mj.data.ctrl_mut()[gripper] = OPEN;
    {
        let qpos = mj.data.qpos_mut();
        qpos[finger_qpos] = OPEN;
    }
    perturb(&mut mj, opts.seed);
    mj.data.forward();

    let phases: Vec<PhaseSpec> = typed
        .phases
        .iter()
        .map(|(name, active)| {
            let (events, relations) = active
                .iter()
                .partition(|&&i| matches!(typed.relations[i].action, TypedAction::Gripper(_)));
            PhaseSpec {
                name: name.clone(),
                relations,
                events,
            }
        })
        .collect();
    let mut executor = PhaseExecutor::new(
        phases.clone(),
        typed.relations.len(),
        ExecutorConfig {
            timeout: opts.phase_timeout,
            stall_time: opts.stall_time,
            progress: 0.01,
        },
    );
    // The hand: its palm and the two ends of its 20 cm wide housing, kept clear of the table
    // and of obstacles; small enough to stay inactive at grasp height.
    let spheres: Vec<CollisionSphere> = [(0.0, 0.04), (0.065, 0.035), (-0.065, 0.035)]
        .into_iter()
        .map(|(y, radius)| CollisionSphere {
            body: Panda::HAND,
            center: Vector3::new(0.0, y, 0.02),
            radius,
        })
        .collect();
    let mut holds = Holds::default();
    let mut status = vec![RelationStatus::default(); typed.relations.len()];
    let mut events: Vec<EventReport> = Vec::new();
    let mut reports: Vec<PhaseReport> = Vec::new();
    let mut interventions = Interventions::default();
    let mut trace = Trace::default();
    let mut mass = vec![0.0; nv * nv];
    let mut controller = Controller::new();
    let mut observer = crate::observer::Observer::new(&mj.data, catalog)?;
    let mut verifier = runtime::verdict::Verifier::new(typed, catalog);
    let mut configurations: Vec<crate::e2::invariance::Recorded> = Vec::new();
    let mut leaf_index: Vec<usize> = Vec::new();
    let mut avoid_index: Vec<usize> = Vec::new();
    // (MuJoCo body, weight in N) of the objects the hand holds.
    let mut held: Vec<(usize, f64)> = Vec::new();
    // (leaf, is subject, MuJoCo body, free-joint dof address) of operands the robot does not carry.
    let mut observed: Vec<(usize, bool, usize, Option<usize>)> = Vec::new();
    // (leaf, is subject, object body, holding link body, feature in the object's frame) of
    // operands carried by a held object.
    let mut tracked: Vec<(
        usize,
        bool,
        usize,
        usize,
        relations::primitive::AnyPrimitive,
    )> = Vec::new();
    let mut probed: Option<usize> = None;
    let mut probe: Vec<[f64; 2]> = Vec::new();
    let mut pending: Option<(usize, f64, f64, f64)> = None; // (event, issued, target, last width change)
    let mut last_width = OPEN * 2.0;
    let mut failure = None;
    let dt = controller.dt;
    let mut t = 0.0;
    let mut entered = true;
    let mut finished = false;
    let max_time = opts.phase_timeout * phases.len() as f64 + 1.0;
    let markers = crate::video::Markers::new(mj.data.model());
    let mut video_report = VideoReport::default();
    let mut video = match (out, opts.video) {
        (Some(dir), true) => {
            std::fs::create_dir_all(dir).map_err(|e| RunError::Io(dir.display().to_string(), e))?;
            match crate::video::Video::start(mj.data.model(), &dir.join("run.mp4")) {
                Ok(v) => Some(v),
                Err(reason) => {
                    eprintln!("video is off: {reason}");
                    video_report.off = Some(reason);
                    None
                }
            }
        }
        _ => {
            video_report.off = Some("not requested".into());
            None
        }
    };
    let frame_every = (1.0 / (crate::video::FPS as f64 * dt)).round() as u64;
    let mut timing = Timing::default();
    let started = std::time::Instant::now();
    let mut step_count: u64 = 0;
    let bar = if opts.progress {
        indicatif::ProgressBar::new(phases.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    while t < max_time {
        let k = executor.current();
        if entered {
            entered = false;
            let Some(spec) = executor.phase().cloned() else {
                break;
            };
            reports.push(PhaseReport {
                name: spec.name.clone(),
                start: t,
                end: None,
                completed: false,
                residuals: BTreeMap::new(),
            });
            let obs = SimObservation(&mj);
            // Holds first, so held objects' features ride with the hand in this phase.
            let mut order = spec.relations.clone();
            order.sort_by_key(|&i| !typed.relations[i].holds_subject());
            let mut leaves = Vec::new();
            let mut avoid = Vec::new();
            leaf_index.clear();
            avoid_index.clear();
            for i in order {
                let rel = &typed.relations[i];
                if matches!(rel.action, TypedAction::AvoidCollision) {
                    let leaf = runtime::collision::ground_avoidance(
                        rel, catalog, &obs, &holds, &mj, &spheres,
                    )
                    .map_err(|e| RunError::Ground {
                        phase: spec.name.clone(),
                        message: e.to_string(),
                    })?;
                    avoid.push(leaf);
                    avoid_index.push(i);
                    continue;
                }
                let g = ground(rel, catalog, &obs, &mut holds).map_err(|e| RunError::Ground {
                    phase: spec.name.clone(),
                    message: e.to_string(),
                })?;
                let poses = |b: &str| obs.pose(b);
                let mut leaf = RelationLeaf::new(g, &mj, &poses).map_err(|e| RunError::Ground {
                    phase: spec.name.clone(),
                    message: e.to_string(),
                })?;
                if !leaf.grounded.registration.form.info().behaviour.drives {
                    // A monitor's residual gates the phases, but it pulls with no weight.
                    leaf.policy = runtime::leaf::Policy::Attractor(runtime::rmp::Attractor {
                        w_max: 0.0,
                        w_min: 0.0,
                        ..Default::default()
                    });
                }
                leaves.push(leaf);
                leaf_index.push(i);
            }
            observed.clear();
            for (li, leaf) in leaves.iter().enumerate() {
                for (is_subject, carried) in [
                    (true, &leaf.grounded.subject),
                    (false, &leaf.grounded.reference),
                ] {
                    let Some(name) = carried.body.as_deref() else {
                        continue;
                    };
                    if mj.body(name).is_some() {
                        continue;
                    }
                    let model = mj.data.model();
                    let Some(b) = model.name_to_id(MjtObjBase::mjOBJ_BODY, name) else {
                        continue;
                    };
                    let free = (0..model.ffi().njnt as usize)
                        .find(|&j| {
                            model.jnt_bodyid()[j] as usize == b
                                && model.jnt_type()[j] == MjtJoint::mjJNT_FREE
                        })
                        .map(|j| model.jnt_dofadr()[j] as usize);
                    observed.push((li, is_subject, b, free));
                }
            }
            // Features of held objects are carried by the hand at the object's observed pose in
            // the hand, refreshed every step, so a slip in the grasp is seen and corrected
            // rather than assumed away at the moment of grasping.
            tracked.clear();
            for (li, &i) in leaf_index.iter().enumerate() {
                let rel = &typed.relations[i];
                if rel.holds_subject() {
                    continue;
                }
                for (is_subject, binding) in [(true, &rel.subject), (false, &rel.reference)] {
                    let Some(binding) = binding else { continue };
                    let Some((link, _)) = holds.0.get(&binding.catalog) else {
                        continue;
                    };
                    let model = mj.data.model();
                    let entity = &catalog.entities[&binding.catalog];
                    let (Some(object), Some(link), Some(local)) = (
                        entity
                            .body
                            .as_deref()
                            .and_then(|b| model.name_to_id(MjtObjBase::mjOBJ_BODY, b)),
                        model.name_to_id(MjtObjBase::mjOBJ_BODY, link),
                        entity.feature_primitive(binding.feature.as_deref()),
                    ) else {
                        continue;
                    };
                    tracked.push((li, is_subject, object, link, local));
                }
            }
            controller = Controller::new();
            if let Some((id, which)) = &opts.lock
                && opts.lock_phase.as_ref().is_none_or(|p| p == &spec.name)
                && let Some(leaf) = leaves.iter().find(|l| &l.grounded.id == id)
            {
                let lock = runtime::lock::CoordinateLock::capture(leaf, &mj, *which, &leaves)
                    .ok_or_else(|| RunError::Ground {
                        phase: spec.name.clone(),
                        message: format!("relation `{id}` has no lockable coordinate on the robot"),
                    })?;
                controller.locks.push(lock);
            }
            probed = opts
                .probe
                .as_ref()
                .and_then(|id| leaves.iter().position(|l| &l.grounded.id == id))
                .filter(|_| !controller.locks.is_empty());
            bar.set_message(spec.name.clone());
            bar.set_position(k as u64);
            controller.relations = leaves;
            controller.avoid = avoid;
            held.clear();
            for object in holds.0.keys() {
                let body = catalog
                    .entities
                    .get(object)
                    .and_then(|e| e.body.as_deref())
                    .and_then(|b| mj.data.model().name_to_id(MjtObjBase::mjOBJ_BODY, b));
                if let Some(b) = body {
                    held.push((b, mj.data.model().body_subtreemass()[b] * GRAVITY));
                }
            }
            controller.robot_leaves.posture = Some(Joints::from(HOME));
            controller.spheres = spheres.clone();
            controller
                .obstacles
                .push(runtime::collision::Obstacle::Plane {
                    point: Vector3::zeros(),
                    normal: Vector3::z(),
                });
            for &e in &spec.events {
                if let TypedAction::Gripper(c) = typed.relations[e].action {
                    let target = if c == GripperCommand::Open { OPEN } else { 0.0 };
                    mj.data.ctrl_mut()[gripper] = target;
                    if c == GripperCommand::Open {
                        holds.0.clear();
                        held.clear();
                    }
                    pending = Some((e, t, target, t));
                    events.push(EventReport {
                        id: typed.relations[e].id.clone(),
                        command: format!("{c:?}").to_lowercase(),
                        issued: t,
                        acknowledged: None,
                        width: None,
                    });
                }
            }
            status
                .iter_mut()
                .for_each(|s| *s = RelationStatus::default());
            // Avoidance is maintained, never achieved: it does not hold a phase open.
            for &i in &avoid_index {
                status[i].complete = true;
            }
        }
        let control_started = std::time::Instant::now();
        // Objects move on their own: observe their poses and twists every step.
        for &(li, is_subject, b, free) in &observed {
            let pose = crate::observer::pose(mj.data.xpos()[b], mj.data.xquat()[b]);
            let twist = if let Some(d) = free {
                let v = mj.data.qvel();
                // A free joint's qvel: linear velocity of the body origin (world), angular velocity (body frame).
                let w = pose.rotation * Vector3::new(v[d + 3], v[d + 4], v[d + 5]);
                runtime::robot::Spatial::new(w.x, w.y, w.z, v[d], v[d + 1], v[d + 2])
            } else {
                // Articulated parts (a door on its hinge): the body frame's velocity from the
                // last forward pass, [ω; v] in world axes at the body origin. Treating a door as
                // still made a grasp relation on its handle brake every motion that opened it.
                let v = mj.data.object_velocity(MjtObjBase::mjOBJ_XBODY, b, false);
                runtime::robot::Spatial::new(v[0], v[1], v[2], v[3], v[4], v[5])
            };
            controller.relations[li].set_moving(is_subject, pose, twist);
        }
        for (li, is_subject, object, link, local) in &tracked {
            let at = |b: usize| crate::observer::pose(mj.data.xpos()[b], mj.data.xquat()[b]);
            let in_hand = local.transformed(&(at(*link).inverse() * at(*object)));
            let leaf = &mut controller.relations[*li].grounded;
            if *is_subject {
                leaf.subject.local = in_hand;
            } else {
                leaf.reference.local = in_hand;
            }
        }
        // Control.
        let (q, qd) = (mj.q(), mj.qd());
        let step = match controller.step(&mut mj, &q, &qd) {
            Ok(s) => s,
            Err(e) => {
                return Err(RunError::Ground {
                    phase: phases[k].name.clone(),
                    message: e.to_string(),
                });
            }
        };
        interventions.add(&step.interventions);
        if let (Some(li), Some(lock)) = (probed, controller.locks.first())
            && step_count.is_multiple_of(10)
            && let Ok(progress) = controller.relations[li].natural_force(&mj, &qd)
        {
            let locked = lock.natural_force(&mj, &qd);
            let norms = locked.norm() * progress.norm();
            if norms > 1e-12 {
                probe.push([t, locked.dot(&progress) / norms]);
            }
        }
        // A held object's weight, carried by the hand at the object's centre of mass, is fed
        // forward so equality residuals do not sag. It is the model's weight, not a measured
        // load, so pressing a held object onto a support is not amplified into a push.
        let mut load = Joints::zeros();
        for &(body, weight) in &held {
            let c = mj.data.xipos()[body];
            let j = mj.jacobian(Panda::HAND, &Vector3::new(c[0], c[1], c[2]));
            for i in 0..DOF {
                load[i] += j[(5, i)] * weight;
            }
        }
        let mut tau = mj.inverse_dynamics(&mut mass, &step.command) + load;
        interventions.torque += clamp_torque(mj.limits(), &mut tau);
        for i in 0..DOF {
            mj.data.ctrl_mut()[motor[i]] = tau[i];
        }
        timing.control += control_started.elapsed().as_secs_f64();
        let physics_started = std::time::Instant::now();
        mj.data.step();
        timing.physics += physics_started.elapsed().as_secs_f64();
        let logging_started = std::time::Instant::now();
        t += dt;
        step_count += 1;
        if let Some(v) = video.as_mut()
            && step_count.is_multiple_of(frame_every)
        {
            if let Some(m) = &markers {
                let obs = SimObservation(&mj);
                let prims: Vec<relations::primitive::AnyPrimitive> = controller
                    .relations
                    .iter()
                    .flat_map(|l| {
                        [
                            l.grounded.subject.world(&obs).ok(),
                            l.grounded.reference.world(&obs).ok(),
                        ]
                    })
                    .flatten()
                    .collect();
                m.place(&mut mj.data, &prims);
                mj.data.forward();
            }
            if let Err(reason) = v.frame(&mut mj.data) {
                eprintln!("video stopped: {reason}");
                video_report.off = Some(reason);
                video = None;
            }
        }
        // Relation and event status.
        for (leaf, &i) in controller.relations.iter().zip(&leaf_index) {
            status[i] = RelationStatus {
                complete: leaf.state.complete,
                norm: leaf.state.norm,
                acknowledged: false,
            };
        }
        let width = 2.0 * mj.data.qpos()[finger_qpos];
        if (width - last_width).abs() > 1e-5
            && let Some(p) = pending.as_mut()
        {
            p.3 = t;
        }
        last_width = width;
        if let Some((e, issued, target, changed)) = pending {
            // Acknowledged at the target width, or when the fingers stop on an object.
            let reached = (width - 2.0 * target).abs() < 2e-3;
            let blocked = t - issued > 0.3 && t - changed > 0.2;
            if reached || blocked {
                status[e].acknowledged = true;
                if let Some(ev) = events.iter_mut().rev().find(|ev| ev.acknowledged.is_none()) {
                    ev.acknowledged = Some(t);
                    ev.width = Some(width);
                }
                pending = None;
            }
        }
        if step_count.is_multiple_of(100) {
            // Configurations met in execution, ten times a second, for E2 from executions.
            let obs = SimObservation(&mj);
            for leaf in &controller.relations {
                let g = &leaf.grounded;
                if let (Ok(s), Ok(r)) = (g.subject.world(&obs), g.reference.world(&obs)) {
                    configurations.push(crate::e2::invariance::Recorded {
                        form: g.registration.form.info().name.to_string(),
                        relation: g.id.clone(),
                        time: t,
                        subject: s.coefficients().to_vec(),
                        reference: r.coefficients().to_vec(),
                        params: g.params.clone(),
                    });
                }
            }
        }
        if ((t / dt).round() as u64).is_multiple_of(10) {
            trace.record(t, k, &q, &qd, &controller, step.interventions);
            observer.sample(&mj.data, t);
        }
        observer.contacts(&mj.data, dt);
        timing.logging += logging_started.elapsed().as_secs_f64();
        if let Some(limit) = opts.wall_limit
            && step_count.is_multiple_of(100)
            && started.elapsed() > limit
        {
            failure = Some(FailureReport {
                phase: phases[k].name.clone(),
                reason: "wall-clock limit",
                time: t,
                residuals: Vec::new(),
                pending_events: Vec::new(),
            });
            break;
        }
        let record = |reports: &mut Vec<PhaseReport>, controller: &Controller, completed: bool| {
            if let Some(r) = reports.last_mut() {
                r.end = Some(t);
                r.completed = completed;
                for leaf in &controller.relations {
                    r.residuals.insert(
                        leaf.grounded.id.clone(),
                        leaf.state.x[..leaf.state.dim].to_vec(),
                    );
                }
            }
        };
        let outcome = executor.step(t, &status);
        if !matches!(outcome, Outcome::Running) {
            let stopped = matches!(outcome, Outcome::Failed(_));
            let grounded = controller
                .relations
                .iter()
                .zip(&leaf_index)
                .map(|(l, &i)| (i, &l.grounded));
            verifier.phase_end(k, stopped, t, grounded, &SimObservation(&mj));
        }
        match outcome {
            Outcome::Running => {}
            Outcome::Advanced { .. } => {
                record(&mut reports, &controller, true);
                entered = true;
            }
            Outcome::Finished => {
                record(&mut reports, &controller, true);
                finished = true;
                break;
            }
            Outcome::Failed(f) => {
                record(&mut reports, &controller, false);
                failure = Some(f);
                break;
            }
        }
    }
    bar.finish_and_clear();
    if let (Some(v), Some(dir)) = (video, out) {
        match v.finish() {
            Ok(frames) => {
                video_report.frames = frames;
                video_report.path = Some(dir.join("run.mp4").display().to_string());
            }
            Err(reason) => video_report.off = Some(reason),
        }
    }
    let obs = SimObservation(&mj);
    let final_poses = catalog
        .entities
        .values()
        .filter(|e| e.kind == runtime::catalog::EntityKind::Object)
        .filter_map(|e| {
            let b = e.body.as_ref()?;
            let p = obs.pose(b)?;
            let (v, r) = (p.translation.vector, p.rotation);
            Some((b.clone(), [v.x, v.y, v.z, r.w, r.i, r.j, r.k]))
        })
        .collect();
    // Let what was released come to rest before verifying what the task leaves in place.
    let duration = t;
    let rest = if finished {
        let rest = crate::settle::settle(&mut mj, &motor, &mut observer, &mut t);
        if rest.at_rest {
            verifier.at_rest(t, &SimObservation(&mj));
        }
        Some(rest)
    } else {
        None
    };
    let track = observer.finish();
    let measures = crate::measure::evaluate(catalog, typed, &reports, &track);
    let completed = finished && failure.is_none();
    let verdict = crate::verdict::Verdict::of(
        completed,
        failure.as_ref(),
        &verifier,
        rest.as_ref(),
        &measures,
    );
    let mut report = Report {
        success: verdict.success,
        verdict,
        completed,
        verified: verifier.checks,
        not_verified_at_rest: verifier.not_at_rest,
        rest,
        measures,
        probe,
        plot_legend: BTreeMap::new(),
        video: video_report,
        timing: Timing {
            total: started.elapsed().as_secs_f64(),
            ..timing
        },
        scene: catalog.scene.clone(),
        seed: opts.seed,
        failure,
        phases: reports,
        events,
        interventions,
        final_poses,
        duration,
    };
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).map_err(|e| RunError::Io(dir.display().to_string(), e))?;
        let starts: Vec<f64> = report.phases.iter().map(|p| p.start).collect();
        report.plot_legend = crate::plot::residuals(&trace, &starts, &dir.join("residuals.png"))
            .map_err(|e| RunError::Io("residuals.png".into(), std::io::Error::other(e)))?;
        let write = |name: &str, bytes: &[u8]| {
            std::fs::write(dir.join(name), bytes)
                .map_err(|e| RunError::Io(dir.join(name).display().to_string(), e))
        };
        write(
            "configurations.json",
            serde_json::to_string(&configurations)
                .expect("serialisable")
                .as_bytes(),
        )?;
        write(
            "report.json",
            serde_json::to_string_pretty(&report)
                .expect("serialisable")
                .as_bytes(),
        )?;
        let mut csv = Vec::new();
        trace
            .write_csv(&mut csv)
            .map_err(|e| RunError::Io("trace.csv".into(), e))?;
        write("trace.csv", &csv)?;
    }
    Ok((report, track))
}
