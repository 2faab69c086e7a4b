//! A run as a value you step. [`Session::new`] compiles what does not change — the scene
//! placed by the seed, the phase plan, the recorders — and each [`Session::step`] advances one
//! control period, which is the physics step ([`Timestep`], 1 ms unless asked otherwise):
//! C_ground when a phase begins, the moving operands observed, RMPflow composition, the
//! safety layer, computed torque τ = M(q) q̈ + c(q, q̇) through MuJoCo's mass matrix and bias
//! forces, one physics step, gripper acknowledgment, recording, and the phase executor's
//! guard. What happened is returned as a [`Stepped`]; the phase, the residuals and
//! the report so far can be read between steps; [`Session::finish`] lets the scene come to
//! rest, verifies, and gives the [`Report`].
//!
//! After the first steps of a phase a step allocates nothing (`tests/no_alloc.rs`).

mod activation;
mod conclusion;
mod diagnosis;
mod estimate;
mod faults;
mod gripper;
mod guard;
mod load;
mod options;
mod preflight;
mod recorder;
mod scene;
mod support;

use std::path::Path;
use std::time::Instant;

use runtime::collision::CollisionSphere;
use runtime::executor::{ExecutorConfig, FailureReport, PhaseExecutor, RelationStatus};
use runtime::flow::Controller;
use runtime::ground::Holds;
use runtime::robot::{Joints, Robot};
use runtime::safety::{Interventions, clamp_torque};
use runtime::verify::{Verifier, holds_with_margin};
use semantics::catalog::{Catalog, Play};
use semantics::topology::GripperCommand;
use semantics::validate::{TypedAction, TypedTopology};

use self::activation::{Activation, Grounding};
use self::estimate::Estimate;
use self::faults::Faults;
use self::gripper::Gripper;
use self::load::Weighing;
pub use self::options::{RunOptions, Timestep, TimestepError, default_robot};
use self::recorder::{Moment, Recorder};
use crate::fault_spec::FaultError;
use crate::mujoco_world::{MujocoWorld, SimError};
use crate::observer::{Observer, Track};
use crate::plant::{Plant, PlantError, Simulated};
use crate::report::{LoadEstimate, PhaseReport, Regression, Report, SupportFound, Timing};

/// What one step did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stepped {
    /// The phase (index) this step began, grounding its relations.
    pub entered: Option<usize>,
    /// The gripper event (relation index) acknowledged in this step.
    pub acknowledged: Option<usize>,
    /// The phase (index) whose guard held in this step.
    pub completed: Option<usize>,
    /// The phase (index) the executor went back to in this step ([`runtime::recovery`]).
    pub regressed: Option<usize>,
    /// How the run ended, if it did in this step (or before it).
    pub ended: Option<Ending>,
}

/// Standard deviations of a perceived operand's estimate by which a completion predicate
/// must hold before a phase counts it achieved. Three leave a 0.3 % chance per axis that the
/// world is on the wrong side of a bound the estimate is just inside.
pub const CONFIDENCE: f64 = 3.0;

/// The state a step commanded from and what the safety layer changed in it.
#[derive(Clone, Copy, Debug)]
struct Commanded {
    q: Joints,
    qd: Joints,
    interventions: Interventions,
}

/// How a run's phases ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ending {
    /// The last phase completed.
    Finished,
    /// A phase timed out or stalled, or the wall-clock limit passed ([`Session::failure`]).
    Failed,
}

/// A validated topology executing in a scene.
pub struct Session<'a> {
    typed: &'a TypedTopology,
    catalog: &'a Catalog,
    options: RunOptions,
    mj: MujocoWorld,
    spheres: Vec<CollisionSphere>,
    link_spheres: Vec<CollisionSphere>,
    executor: PhaseExecutor,
    controller: Controller,
    activation: Activation,
    holds: Holds,
    status: Vec<RelationStatus>,
    gripper: Gripper,
    recorder: Recorder,
    observer: Observer,
    verifier: Verifier<'a>,
    phases: Vec<PhaseReport>,
    regressions: Vec<Regression>,
    faults: Faults,
    estimate: Estimate,
    /// Each body's subtree mass in the controller's model.
    assumed_mass: Vec<f64>,
    weighing: Weighing,
    /// What the weighing found for each object held and let go so far.
    weighed: Vec<LoadEstimate>,
    /// The supports found elsewhere than the scene file says, when the run began.
    supports: Vec<SupportFound>,
    interventions: Interventions,
    timing: Timing,
    time: f64,
    steps: u64,
    max_steps: u64,
    started: Instant,
    entering: bool,
    ended: Option<Ending>,
    failure: Option<FailureReport>,
    stall: Option<crate::stall::Stall>,
}

/// Why a run could not start or go on.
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
    CannotAct(Vec<semantics::diagnostic::Diagnostic>),
    /// A fault cannot be applied in this scene.
    #[error(transparent)]
    Fault(#[from] FaultError),
    /// Output files could not be written.
    #[error("cannot write {0}: {1}")]
    Io(String, std::io::Error),
}

impl<'a> Session<'a> {
    /// A session at time 0 in the scene whose bodies are `scene_xml`, the objects placed by
    /// `options.seed`. With `out`, [`Session::finish`] writes the report, trace, plot and (if
    /// asked) video there. Refuses a topology with a relation the robot cannot act on.
    pub fn new(
        typed: &'a TypedTopology,
        catalog: &'a Catalog,
        scene_xml: &str,
        options: &RunOptions,
        out: Option<&Path>,
    ) -> Result<Session<'a>, RunError> {
        let idle = semantics::carry::Carry::of(typed, catalog).idle(typed);
        if !idle.is_empty() {
            return Err(RunError::CannotAct(
                idle.iter().map(|i| i.diagnostic(typed, catalog)).collect(),
            ));
        }
        // Meshes only when something is rendered: they do not change the physics, and parsing
        // 37 MB of them would only slow the runs nobody watches.
        let rendered = (options.video && out.is_some()) || options.watched;
        let look = if rendered {
            crate::mjcf::Look::Meshes
        } else {
            crate::mjcf::Look::Primitives
        };
        for f in &options.faults {
            f.check(typed, catalog)?;
        }
        let mut assumed_mass = Vec::new();
        let mut mismatch = Ok(Vec::new());
        let robot = crate::robot::description(&options.robot)?;
        if catalog.robot != robot.name {
            return Err(RunError::Sim(SimError::Robot(
                robot.name.clone(),
                vec![robots::Problem::new(
                    "/hand",
                    format!(
                        "the scene's catalog was loaded with robot `{}`'s hand; load it for `{}`",
                        catalog.robot, robot.name
                    ),
                )],
            )));
        }
        let mj = scene::start(
            scene_xml,
            catalog,
            (&robot, options.seed),
            (look, options.collision),
            |model| {
                model.opt_mut().timestep = options.timestep.seconds();
                assumed_mass = model.body_subtreemass().to_vec();
                mismatch = faults::mismatch(&options.faults, (typed, catalog), model);
            },
        )?;
        let faults = Faults::new(
            &options.faults,
            (typed, catalog),
            &mj,
            (options.seed, mismatch?),
        )?;
        let mut estimate = Estimate::new(assumed_mass.len(), faults.noise, options.seed);
        faults::believe_the_file(&options.faults, catalog, mj.data.model(), &mut estimate);
        // One control period per physics step: the period is the model's timestep.
        let controller = Controller::with_period(mj.data.model().opt().timestep);
        let dt = controller.dt;
        let max_time = options.phase_timeout * typed.phases.len() as f64 + 1.0;
        let max_steps = (max_time / dt).ceil() as u64;
        let video = options.video.then_some(options.video_size);
        let mut recorder = Recorder::new(typed, &mj, (max_steps, dt), video, out)?;
        if options.probe.is_some() {
            recorder.expect_probe(max_steps);
        }
        Ok(Session {
            executor: PhaseExecutor::of_topology(
                typed,
                catalog,
                ExecutorConfig {
                    timeout: options.phase_timeout,
                    stall_time: options.stall_time,
                    regressions: options.regressions,
                    ..ExecutorConfig::default()
                },
            ),
            observer: Observer::new(&mj, catalog)?,
            verifier: Verifier::new(typed, catalog),
            status: vec![RelationStatus::default(); typed.relations.len()],
            typed,
            catalog,
            options: options.clone(),
            spheres: mj.arm.spheres(),
            link_spheres: mj.arm.link_spheres(),
            controller,
            activation: Activation::default(),
            holds: Holds::default(),
            gripper: Gripper::new(&robot.gripper, dt),
            recorder,
            phases: Vec::with_capacity(typed.phases.len()),
            regressions: Vec::new(),
            faults,
            estimate,
            assumed_mass,
            weighing: Weighing::default(),
            weighed: Vec::new(),
            supports: Vec::new(),
            interventions: Interventions::default(),
            timing: Timing::default(),
            mj,
            time: 0.0,
            steps: 0,
            max_steps,
            started: Instant::now(),
            entering: true,
            ended: None,
            failure: None,
            stall: None,
        })
    }

    /// Advances one control period in simulation. After the run has ended it does nothing
    /// and says so.
    pub fn step(&mut self) -> Result<Stepped, RunError> {
        self.step_on(&mut Simulated)
    }

    /// Advances one control period on `plant`: the torques go to it and the state it measures
    /// next is the world's. When the plant's loop ends (a robot's abort, a lost connection),
    /// the run fails with the cause named, and [`Session::finish_on`] still reports.
    pub fn step_on(&mut self, plant: &mut dyn Plant) -> Result<Stepped, RunError> {
        let mut stepped = Stepped {
            ended: self.ended,
            ..Stepped::default()
        };
        if self.ended.is_some() {
            return Ok(stepped);
        }
        if plant.observe(&mut self.mj).is_err() {
            // The plant keeps the cause for its report.
            self.lost_plant();
            stepped.ended = self.ended;
            return Ok(stepped);
        }
        if !plant.moves_objects() {
            self.carry_held();
        }
        self.estimate.update(self.time, &self.mj);
        if self.entering {
            self.entering = false;
            if !self.enter(plant)? {
                self.ended = Some(Ending::Finished);
                stepped.ended = self.ended;
                return Ok(stepped);
            }
            stepped.entered = Some(self.executor.current());
        }
        self.faults
            .apply(self.time, &mut self.mj, self.gripper.commanded);
        while let Some(i) = self.faults.newly_acted() {
            let text = format!("fault {}", self.faults.reports[i].fault);
            self.recorder.mark(self.time, self.executor.current(), text);
        }
        // Each stage's end is the next one's start: four clock reads a step, not six.
        let control_started = Instant::now();
        let (commanded, tau) = self.control()?;
        let physics_started = Instant::now();
        self.timing.control += (physics_started - control_started).as_secs_f64();
        let advanced = plant.advance(&mut self.mj, &tau);
        let logging_started = Instant::now();
        self.timing.physics += (logging_started - physics_started).as_secs_f64();
        let elapsed = match advanced {
            Ok(elapsed) => elapsed,
            // The plant keeps the cause for its report.
            Err(PlantError(_)) => {
                self.lost_plant();
                stepped.ended = self.ended;
                return Ok(stepped);
            }
        };
        self.time += elapsed;
        self.steps += 1;
        let free = self.activation.hangs_free(&self.controller);
        // The period the plant measured: a robot's state may come two periods late.
        self.weighing.sample(&self.mj, elapsed, self.time, free);
        if !plant.moves_objects() {
            self.carry_held();
        }
        stepped.acknowledged = self.observe_and_record(plant, commanded);
        self.timing.logging += logging_started.elapsed().as_secs_f64();
        self.guard(&mut stepped);
        Ok(stepped)
    }

    /// The plant's loop ended: the run fails where it is. The plant's own report
    /// ([`Plant::loop_report`]) names the cause.
    fn lost_plant(&mut self) {
        self.fail(FailureReport {
            phase: self.phase_name().to_string(),
            reason: "the robot's loop ended",
            time: self.time,
            residuals: Vec::new(),
            pending_events: Vec::new(),
        });
    }

    /// Moves what the hand holds with it, each held object where its grasp put it in the
    /// hand: for a plant whose world holds only what the robot measures, that is where the
    /// objects are believed to be.
    fn carry_held(&mut self) {
        if self.holds.0.is_empty() {
            return;
        }
        for (object, (link, in_link)) in &self.holds.0 {
            let (Some(body), Some(link)) = (
                self.catalog
                    .entities
                    .get(object)
                    .and_then(|e| e.body.as_deref()),
                self.mj.body(link),
            ) else {
                continue;
            };
            let pose = self.mj.pose(link) * in_link;
            if let Some(b) = self.mj.body_id(body) {
                self.mj.place_free_body(b, &pose);
            }
        }
        self.mj.data.kinematics();
    }

    /// The arm's state as a robot measured it before the run's first step: where the run
    /// starts from instead of the description's home.
    pub fn measured(&mut self, q: &Joints, qd: &Joints) {
        self.mj.set_state(q, qd);
    }

    /// Steps until the run ends in simulation; `on_step` sees each step that began,
    /// acknowledged or completed something.
    pub fn run_to_end(
        &mut self,
        on_step: impl FnMut(&Session, &Stepped),
    ) -> Result<Ending, RunError> {
        self.run_to_end_on(&mut Simulated, on_step)
    }

    /// [`Session::run_to_end`] on `plant`.
    pub fn run_to_end_on(
        &mut self,
        plant: &mut dyn Plant,
        mut on_step: impl FnMut(&Session, &Stepped),
    ) -> Result<Ending, RunError> {
        loop {
            let stepped = self.step_on(plant)?;
            if stepped.entered.is_some()
                || stepped.acknowledged.is_some()
                || stepped.completed.is_some()
                || stepped.regressed.is_some()
                || stepped.ended.is_some()
            {
                on_step(self, &stepped);
            }
            if let Some(ending) = stepped.ended {
                return Ok(ending);
            }
        }
    }

    /// Grounds the current phase and issues its events; `false` when no phase is left.
    fn enter(&mut self, plant: &mut dyn Plant) -> Result<bool, RunError> {
        let Some(spec) = self.executor.phase() else {
            return Ok(false);
        };
        if self.phases.is_empty() {
            self.supports = support::find(self.typed, self.catalog, &self.mj, &mut self.estimate);
        }
        if let Some((time, text)) = self.weighing.unmarked() {
            self.recorder.mark(time, self.executor.current(), text);
        }
        self.phases.push(PhaseReport {
            name: spec.name.clone(),
            start: self.time,
            end: None,
            completed: false,
            residuals: Default::default(),
        });
        self.faults.entered(self.executor.current(), self.time);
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
        let (controller, activation) = grounding.activate(spec, &mut self.holds)?;
        self.controller = controller;
        self.activation = activation;
        let found = match self.activation.loads.as_slice() {
            [one] => self.weighing.hold(&one.object, one.mass, one.com_in_hand),
            _ => self.weighing.release(),
        };
        self.weighed.extend(found);
        for &e in &spec.events {
            if let TypedAction::Gripper(command) = self.typed.relations[e].action {
                if command == GripperCommand::Open {
                    self.holds.0.clear();
                    self.activation.release();
                    self.weighed.extend(self.weighing.release());
                }
                let id = self.typed.relations[e].id.as_str();
                let state = self.gripper.issue((e, id), command, self.time);
                plant.grip(&mut self.mj, state);
            }
        }
        self.status.fill(RelationStatus::default());
        // Avoidance is maintained, never achieved: it does not hold a phase open.
        for &i in &self.activation.avoided {
            self.status[i].complete = true;
        }
        Ok(true)
    }

    /// Observation, composition, safety layer, computed torque; gives the state it
    /// commanded from with what the safety layer changed, and the torque to apply.
    fn control(&mut self) -> Result<(Commanded, Joints), RunError> {
        self.activation
            .observe(&mut self.controller, &self.mj, &self.estimate);
        let (q, qd) = (self.mj.q(), self.mj.qd());
        let step = self
            .controller
            .step(&mut self.mj, &q, &qd)
            .map_err(|e| RunError::Ground {
                phase: self.phase_name().to_string(),
                message: e.to_string(),
            })?;
        self.interventions.add(&step.interventions);
        self.probe(&qd);
        let weighed = self.weighing.load();
        let mut tau =
            self.mj.inverse_dynamics(&step.command) + self.activation.load(&self.mj, weighed);
        self.interventions.torque += clamp_torque(self.mj.limits(), &mut tau);
        self.weighing.drove(qd, tau);
        let commanded = Commanded {
            q,
            qd,
            interventions: step.interventions,
        };
        Ok((commanded, tau))
    }

    /// The lock ablation's probe: the cosine of the lock's and the probed relation's
    /// natural-form forces, at 100 Hz.
    fn probe(&mut self, qd: &Joints) {
        let (Some(leaf), Some(lock)) = (self.activation.probed, self.controller.locks.first())
        else {
            return;
        };
        if !self.recorder.probe_due(self.steps) {
            return;
        }
        let Ok(progress) = self.controller.relations[leaf].natural_force(&self.mj, qd) else {
            return;
        };
        let locked = lock.natural_force(&self.mj, qd);
        let norms = locked.norm() * progress.norm();
        if norms > 1e-12 {
            self.recorder
                .probe
                .push([self.time, locked.dot(&progress) / norms]);
        }
    }

    /// After the physics step: recordings, relation status, the gripper's acknowledgment.
    fn observe_and_record(&mut self, plant: &dyn Plant, commanded: Commanded) -> Option<usize> {
        let Commanded {
            q,
            qd,
            interventions,
        } = commanded;
        let at = Moment {
            time: self.time,
            steps: self.steps,
            phase: self.executor.current(),
        };
        self.recorder.after_step(
            &mut self.mj,
            &self.controller,
            &self.activation,
            at,
            ((&q, &qd), interventions),
        );
        for (k, (leaf, &i)) in self
            .controller
            .relations
            .iter()
            .zip(&self.activation.relation_of_leaf)
            .enumerate()
        {
            self.status[i] = RelationStatus {
                complete: leaf.state.complete,
                uncertain: leaf.state.complete && !self.sure(k),
                norm: leaf.state.norm,
                acknowledged: false,
            };
        }
        let acknowledged = self
            .gripper
            .update(plant.gripper_width(&self.mj), self.time);
        if let Some(e) = acknowledged {
            self.status[e].acknowledged = true;
        }
        if self.recorder.trace_due(self.steps) {
            self.observer.sample(&self.mj.data, self.time);
        }
        self.observer.contacts(&self.mj.data, self.controller.dt);
        acknowledged
    }

    /// Whether leaf `leaf`'s predicate holds by [`CONFIDENCE`] standard deviations of its
    /// perceived operands' estimates, so that it holds in the world too and not only in the
    /// estimate. Exact perception has no spread, and then it is the predicate itself.
    fn sure(&self, leaf: usize) -> bool {
        let spread = self.activation.spread(leaf, &self.estimate);
        if spread == Play::default() {
            return true;
        }
        let l = &self.controller.relations[leaf];
        let margin = Play {
            length: CONFIDENCE * spread.length,
            angle: CONFIDENCE * spread.angle,
        };
        holds_with_margin(l.grounded(), &l.state.x[..l.state.dim], margin)
    }

    /// The controller of the phase being run: its leaves as grounded at activation.
    pub fn controller(&self) -> &runtime::flow::Controller {
        &self.controller
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The current phase's index (the number of phases when all completed).
    pub fn phase(&self) -> usize {
        self.executor.current()
    }

    /// The current phase's name (the last phase's once all completed).
    pub fn phase_name(&self) -> &str {
        let k = self.executor.current().min(self.typed.phases.len() - 1);
        &self.typed.phases[k].0
    }

    /// Number of phases in the topology.
    pub fn phase_count(&self) -> usize {
        self.typed.phases.len()
    }

    /// The phases so far, with their start and end times and final residuals.
    pub fn phases(&self) -> &[PhaseReport] {
        &self.phases
    }

    /// Each active continuous relation's id and current residual.
    pub fn residuals(&self) -> impl Iterator<Item = (&str, &[f64])> {
        self.controller
            .relations
            .iter()
            .map(|l| (l.grounded().id.as_str(), &l.state.x[..l.state.dim]))
    }

    /// How the run ended, once it has.
    pub fn ended(&self) -> Option<Ending> {
        self.ended
    }

    /// Why the run ended early, when it did.
    pub fn failure(&self) -> Option<&FailureReport> {
        self.failure.as_ref()
    }

    /// The same in the user's terms: unmet relations with their clauses, opposing pairs.
    pub fn stall(&self) -> Option<&crate::stall::Stall> {
        self.stall.as_ref()
    }

    /// The simulator's state, as a viewer would draw it.
    pub fn data(&self) -> &mujoco_rs::prelude::MjData<Box<mujoco_rs::prelude::MjModel>> {
        &self.mj.data
    }

    /// The same, for a viewer that must sync from a mutable reference: it may change nothing
    /// the physics reads.
    pub fn data_mut(
        &mut self,
    ) -> &mut mujoco_rs::prelude::MjData<Box<mujoco_rs::prelude::MjModel>> {
        &mut self.mj.data
    }

    /// What a frame shows as text: the phase, its number and the time; the phase's relations.
    pub fn caption(&mut self) -> [String; 2] {
        let at = Moment {
            time: self.time,
            steps: self.steps,
            phase: self.executor.current().min(self.typed.phases.len() - 1),
        };
        self.recorder.caption_at(at)
    }

    /// Draws the active relations' primitives with the marker bodies, as the video does.
    pub fn draw_markers(&mut self) {
        self.recorder.place_markers(&mut self.mj, &self.controller);
    }
}

/// Runs a validated topology to the end in the scene whose bodies are `scene_xml`.
pub fn run(
    typed: &TypedTopology,
    catalog: &Catalog,
    scene_xml: &str,
    options: &RunOptions,
    out: Option<&Path>,
) -> Result<Report, RunError> {
    run_tracked(typed, catalog, scene_xml, options, out).map(|(report, _)| report)
}

/// [`run`], also returning what the observer recorded (for measures beyond the scene's).
pub fn run_tracked(
    typed: &TypedTopology,
    catalog: &Catalog,
    scene_xml: &str,
    options: &RunOptions,
    out: Option<&Path>,
) -> Result<(Report, Track), RunError> {
    Session::new(typed, catalog, scene_xml, options, out)?.finish()
}
