//! A run on a Franka: what is refused before the robot moves, the connection, the plan shown
//! before motion, the session stepped on the robot's loop, and the motion ended whatever
//! happened.

use std::path::{Path, PathBuf};

use franka::{RealtimeConfig, Robot, RobotMode, RobotOptions};
use semantics::catalog::Catalog;
use semantics::validate::{TypedAction, TypedTopology};
use sim::report::Report;
use sim::session::{RunError, RunOptions, Session};

use crate::franka_hand::FrankaHand;
use crate::poses::PoseSource;
use crate::robot_loop::{Pause, Peripherals, RobotLoop, describe, joints};
use crate::served_model;

/// Where the robot is and how its loop runs.
#[derive(Clone, Debug)]
pub struct Connection {
    /// The robot's address, `HOST[:PORT]` (the FCI's port 1337 when none is given).
    pub address: String,
    /// Whether a real-time kernel and scheduling priority are required (they are on a real
    /// robot; a simulator on an ordinary kernel runs without them).
    pub realtime: bool,
    /// A pause of the loop, to see how the robot ends a motion nobody answers.
    pub pause: Option<Pause>,
    /// A JSON-lines file or stream of object poses ([`crate::poses`]); without one, objects
    /// are where the catalog places them.
    pub poses: Option<PathBuf>,
}

/// What the robot will be asked to do, shown before it moves.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The robot's joint positions now (rad).
    pub start: [f64; 7],
    /// The phases in order, each with its relations' ids.
    pub phases: Vec<(String, Vec<String>)>,
}

impl std::fmt::Display for Plan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let q: Vec<String> = self.start.iter().map(|v| format!("{v:.3}")).collect();
        writeln!(f, "the robot is at q = [{}] rad", q.join(", "))?;
        for (k, (name, relations)) in self.phases.iter().enumerate() {
            writeln!(f, "  {}. {name}: {}", k + 1, relations.join(", "))?;
        }
        Ok(())
    }
}

/// Why a run on the robot did not happen or did not finish with a report.
#[derive(Debug, thiserror::Error)]
pub enum FciError {
    /// What the robot would be asked cannot be done over this interface.
    #[error("refused before the robot moves:\n{}", .0.iter().map(|r| format!("  {r}")).collect::<Vec<_>>().join("\n"))]
    Refused(Vec<String>),
    /// The robot could not be reached or would not start.
    #[error("the robot at {address}: {cause}")]
    Robot {
        /// Its address.
        address: String,
        /// What it said.
        cause: String,
    },
    /// The user did not confirm the plan.
    #[error("not confirmed: the robot did not move")]
    NotConfirmed,
    /// The session could not be set up or grounded; the motion was stopped.
    #[error(transparent)]
    Run(#[from] RunError),
}

/// What cannot run over the FCI, each with its reason: faults (they change a simulated
/// world), an arm that is not seven joints, and relations on articulated entities (nothing
/// measures their joints here; object poses come from the catalog's placement, and what the
/// hand holds moves with it).
pub fn refusals(typed: &TypedTopology, catalog: &Catalog, options: &RunOptions) -> Vec<String> {
    let mut out = Vec::new();
    for f in &options.faults {
        out.push(format!(
            "--fault {f}: a fault changes the simulated world; on a robot the world is what it is"
        ));
    }
    match sim::robot::description(&options.robot) {
        Ok(d) if d.joints.len() != 7 => out.push(format!(
            "robot `{}` has {} joints; the Franka Control Interface drives 7",
            d.name,
            d.joints.len()
        )),
        Ok(_) => {}
        Err(e) => out.push(e.to_string()),
    }
    for r in &typed.relations {
        for b in r.subject.iter().chain(&r.reference) {
            let articulated = catalog
                .entities
                .get(&b.catalog)
                .is_some_and(|e| !e.articulations.is_empty());
            if articulated {
                out.push(format!(
                    "relation `{}`: `{}` is articulated, and nothing measures its joints over the FCI",
                    r.id,
                    b.describe()
                ));
            }
        }
    }
    out
}

/// Runs `typed` on the robot `connection` names: refused with every reason at once before
/// anything moves; otherwise connected, checked from the robot's state (its joint limits,
/// every phase grounded, every target within reach: [`Session::preflight`]; the model it
/// serves: [`served_model`]; the poses read so far), shown to `confirm` (the run goes on only
/// when it says so), then stepped on the robot's loop until the phases end or the loop does.
/// The motion is ended in every case: finished when the phases finished, stopped otherwise.
pub fn run(
    (typed, catalog, scene_xml): (&TypedTopology, &Catalog, &str),
    options: &RunOptions,
    connection: &Connection,
    out: Option<&Path>,
    confirm: impl FnOnce(&Plan) -> bool,
) -> Result<Report, FciError> {
    let refused = refusals(typed, catalog, options);
    if !refused.is_empty() {
        return Err(FciError::Refused(refused));
    }
    let robot_error = |cause: String| FciError::Robot {
        address: connection.address.clone(),
        cause,
    };
    // `refusals` has read it already; a second read failing is a robot error all the same.
    let description =
        sim::robot::description(&options.robot).map_err(|e| robot_error(e.to_string()))?;
    let realtime = if connection.realtime {
        RealtimeConfig::Enforce
    } else {
        RealtimeConfig::Ignore
    };
    let robot = Robot::with_options(&connection.address, RobotOptions::new(realtime))
        .map_err(|e| robot_error(e.to_string()))?;
    let state = robot.read_once().map_err(|e| robot_error(describe(&e)))?;
    if state.robot_mode != RobotMode::Idle {
        return Err(robot_error(format!(
            "it is in mode {:?}, not idle: clear its errors and release its brakes first",
            state.robot_mode
        )));
    }
    let video_off = RunOptions {
        // Rendering a frame takes longer than a control period.
        video: false,
        ..options.clone()
    };
    let mut session = Session::new(typed, catalog, scene_xml, &video_off, out)?;
    session.measured(&joints(&state.q), &joints(&state.dq));
    let mut problems = session.preflight();
    let served = robot.robot_model().map_err(|e| robot_error(describe(&e)))?;
    problems.extend(served_model::disagreements(
        &served,
        &hinge_ranges(&session, &description.joints),
    ));
    if !problems.is_empty() {
        return Err(FciError::Refused(problems));
    }
    let poses = pose_source(connection, catalog, &session)?;
    if !confirm(&Plan::of(typed, state.q)) {
        return Err(FciError::NotConfirmed);
    }
    let grips = typed
        .relations
        .iter()
        .any(|r| matches!(r.action, TypedAction::Gripper(_)));
    // Connected before the motion starts: the loop must not wait for the hand.
    let hand = if grips {
        let hand = FrankaHand::connect(&connection.address).map_err(robot_error)?;
        Some((hand, description.gripper.open.width))
    } else {
        None
    };
    let control = robot
        .start_torque_control()
        .map_err(|e| robot_error(describe(&e)))?;
    let cycles = ((options.phase_timeout * typed.phases.len() as f64 + 5.0) * 1e3) as usize;
    let backend = format!("fci {}", connection.address);
    let peripherals = Peripherals {
        pause: connection.pause,
        hand,
        poses,
    };
    let (mut plant, first) = RobotLoop::start(control, backend, cycles, peripherals)
        .map_err(|e| robot_error(describe(&e)))?;
    session.measured(&joints(&first.q), &joints(&first.dq));
    let finished = session.finish_on(&mut plant);
    let ended_cleanly = plant.ended().is_none() && plant.finish().is_ok();
    if !ended_cleanly {
        // The motion ended badly or could not be finished: make sure nothing is applied.
        let _ = robot.stop();
    }
    Ok(finished?.0)
}

impl Plan {
    /// The plan of `typed` from the robot's joint positions `start`.
    fn of(typed: &TypedTopology, start: [f64; 7]) -> Plan {
        let phases = typed.phases.iter().map(|(name, active)| {
            let ids = active.iter().map(|&i| typed.relations[i].id.clone());
            (name.clone(), ids.collect())
        });
        Plan {
            start,
            phases: phases.collect(),
        }
    }
}

/// The object poses `connection` names a source of, refused when what was read of it so far
/// is wrong.
fn pose_source(
    connection: &Connection,
    catalog: &Catalog,
    session: &Session,
) -> Result<Option<PoseSource>, FciError> {
    let Some(path) = &connection.poses else {
        return Ok(None);
    };
    let objects: Vec<String> = catalog
        .entities
        .values()
        .filter(|e| e.kind == semantics::catalog::EntityKind::Object)
        .filter_map(|e| e.body.clone())
        .collect();
    let source = PoseSource::open(path, session.data().model(), &objects)
        .map_err(|why| FciError::Refused(vec![why]))?;
    match source.failure() {
        Some(why) => Err(FciError::Refused(vec![why])),
        None => Ok(Some(source)),
    }
}

/// The controller's hinge ranges of `joints`, in order, from the model it compiled.
fn hinge_ranges(session: &Session, joints: &[String]) -> Vec<(String, f64, f64)> {
    let model = session.data().model();
    joints
        .iter()
        .filter_map(|name| {
            let j = model.name_to_id(mujoco_rs::prelude::MjtObjBase::mjOBJ_JOINT, name)?;
            let [lo, hi] = model.jnt_range()[j];
            Some((name.clone(), lo, hi))
        })
        .collect()
}
