//! What a session's torques act on. In simulation that is MuJoCo's physics: the torques go to
//! the arm's motors and the model is stepped. On a robot it is the robot: the torques go over
//! its network interface and the state it measures next is written into the same model, which
//! then stands for the world as the controller believes it. The session steps phases, leaves,
//! the RMPflow root, the safety layer and the verdict the same way on either; what differs is
//! declared by the plant, not branched on in the session.

use robots::GripperState;
use runtime::robot::Joints;
use serde::Serialize;

use crate::mujoco_world::MujocoWorld;

/// What a session drives.
pub trait Plant {
    /// Applies `tau`, the torque the arm's joints must give (gravity included), for one
    /// control period, and leaves `world` at the state measured after it. Gives the time that
    /// passed (s), by the plant's own clock.
    fn advance(&mut self, world: &mut MujocoWorld, tau: &Joints) -> Result<f64, PlantError>;

    /// Brings what the plant observes of the world up to date before a step uses it (objects
    /// seen by a tracker); a simulator's world is up to date already.
    fn observe(&mut self, world: &mut MujocoWorld) -> Result<(), PlantError> {
        let _ = world;
        Ok(())
    }

    /// Commands the gripper to `state` (the description's open or closed command and the
    /// opening it reaches).
    fn grip(&mut self, world: &mut MujocoWorld, state: GripperState);

    /// The gripper's opening now (m), as the plant measures it.
    fn gripper_width(&self, world: &MujocoWorld) -> f64;

    /// Whether the world's objects move by themselves. A simulator's do; a robot's model
    /// holds only what the robot measures, so the session carries what the hand holds with it.
    fn moves_objects(&self) -> bool;

    /// What the control loop measured about itself, for the report (the simulator has no
    /// deadline, so nothing).
    fn loop_report(&self) -> Option<LoopReport> {
        None
    }
}

/// MuJoCo's physics: the model is the world.
#[derive(Clone, Copy, Debug, Default)]
pub struct Simulated;

impl Plant for Simulated {
    fn advance(&mut self, world: &mut MujocoWorld, tau: &Joints) -> Result<f64, PlantError> {
        world.drive(tau);
        world.data.step();
        Ok(world.data.model().opt().timestep)
    }

    fn grip(&mut self, world: &mut MujocoWorld, state: GripperState) {
        world.command_gripper(state.command);
    }

    fn gripper_width(&self, world: &MujocoWorld) -> f64 {
        world.gripper_width()
    }

    fn moves_objects(&self) -> bool {
        true
    }
}

/// Why a plant's loop ended: the robot aborted the motion (a reflex, a communication
/// constraint), the connection was lost, or the robot reported an error.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct PlantError(pub String);

/// A real-time loop's own account of itself.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct LoopReport {
    /// What the loop drove (`fci 127.0.0.1:1337`).
    pub backend: String,
    /// Control cycles answered.
    pub cycles: u64,
    /// Robot states that came and went without an answer (the robot's clock advanced by more
    /// than one period between two states the controller read).
    pub lost: u64,
    /// Cycles answered in time, of all the robot's cycles while the loop ran.
    pub answered_in_time: f64,
    /// Compute time per cycle, from reading a state to sending its torques (µs).
    pub compute_us: Spread,
    /// The robot's own `control_command_success_rate`, over the run.
    pub success_rate: Spread,
    /// How the loop ended, when it did not end because the task finished.
    pub ended: Option<String>,
}

/// Median, 99th percentile, extremes and mean of a measured quantity.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Spread {
    /// Median.
    pub median: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
    /// Mean.
    pub mean: f64,
}

impl Spread {
    /// The spread of `values`, which it sorts (zero for none).
    pub fn of(values: &mut [f64]) -> Spread {
        if values.is_empty() {
            return Spread::default();
        }
        values.sort_by(f64::total_cmp);
        let at = |share: f64| values[((values.len() - 1) as f64 * share).round() as usize];
        Spread {
            median: at(0.5),
            p99: at(0.99),
            min: values[0],
            max: values[values.len() - 1],
            mean: values.iter().sum::<f64>() / values.len() as f64,
        }
    }
}

impl std::fmt::Display for LoopReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: {} cycles, {} lost ({:.2} % answered in time); compute per cycle median {:.0} µs, p99 {:.0} µs, max {:.0} µs; the robot's success rate min {:.3}, mean {:.3}",
            self.backend,
            self.cycles,
            self.lost,
            100.0 * self.answered_in_time,
            self.compute_us.median,
            self.compute_us.p99,
            self.compute_us.max,
            self.success_rate.min,
            self.success_rate.mean,
        )?;
        if let Some(ended) = &self.ended {
            write!(f, "; ended: {ended}")?;
        }
        Ok(())
    }
}
