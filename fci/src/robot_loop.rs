//! The robot's 1 kHz torque loop as the session's [`Plant`]: each period the torques are sent
//! without gravity (the robot compensates its own) and rate-limited as the robot requires,
//! then the next state is read and written into the controller's model. What the loop costs
//! and how it ended is kept for the report, in memory reserved before the loop starts.

use std::time::{Duration, Instant};

use franka::{ActiveTorqueControl, FrankaError, RobotState, Torques};
use robots::GripperState;
use runtime::robot::Joints;
use sim::mujoco_world::MujocoWorld;
use sim::plant::{LoopReport, Plant, PlantError, Spread};

use crate::franka_hand::FrankaHand;
use crate::poses::PoseSource;

/// The largest change of a commanded torque in one millisecond (N·m): the robot refuses a
/// torque rate above 1000 N·m/s, and this keeps 5 % from it.
const TORQUE_STEP: f64 = 0.95;

/// A pause of the control loop, to see how the robot ends a motion nobody answers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pause {
    /// When (s by the robot's clock, from the loop's start).
    pub at: f64,
    /// For how long (s).
    pub seconds: f64,
}

/// The running torque loop.
pub struct RobotLoop<'r> {
    control: ActiveTorqueControl<'r>,
    backend: String,
    sent: [f64; 7],
    read_at: Instant,
    clock: f64,
    cycles: u64,
    lost: u64,
    compute_us: Vec<f64>,
    success: Vec<f64>,
    pause: Option<Pause>,
    ended: Option<String>,
    hand: Option<FrankaHand>,
    /// The opening the description's open command reaches (m): a grasp closes from it.
    open_width: f64,
    poses: Option<PoseSource>,
}

/// What the loop has besides the arm.
#[derive(Default)]
pub struct Peripherals {
    /// A pause to make, to see the robot end a motion nobody answers.
    pub pause: Option<Pause>,
    /// The hand, with the opening its open command reaches (m).
    pub hand: Option<(FrankaHand, f64)>,
    /// Where the objects' poses come from, besides the catalog's placement.
    pub poses: Option<PoseSource>,
}

impl<'r> RobotLoop<'r> {
    /// The loop of a started torque control, with room for `cycles` cycles' statistics
    /// (cycles past them are counted, not kept); gives it with the first state it read, which
    /// the first torques answer.
    pub fn start(
        mut control: ActiveTorqueControl<'r>,
        backend: String,
        cycles: usize,
        peripherals: Peripherals,
    ) -> Result<(RobotLoop<'r>, RobotState), FrankaError> {
        let Peripherals { pause, hand, poses } = peripherals;
        let (hand, open_width) = hand.map_or((None, 0.0), |(h, w)| (Some(h), w));
        let (state, _) = control.read_once()?;
        let started = RobotLoop {
            control,
            backend,
            sent: [0.0; 7],
            read_at: Instant::now(),
            clock: 0.0,
            cycles: 0,
            lost: 0,
            compute_us: Vec::with_capacity(cycles),
            success: Vec::with_capacity(cycles),
            pause,
            ended: None,
            hand,
            open_width,
            poses,
        };
        Ok((started, state))
    }

    /// Ends the motion: the robot holds where it is under its own control.
    pub fn finish(mut self) -> Result<(), PlantError> {
        let mut last = Torques::new(self.sent);
        last.motion_finished = true;
        self.control.write_once(&last).map_err(|e| self.end(&e))
    }

    /// How the loop ended, when something other than the task ended it.
    pub fn ended(&self) -> Option<&str> {
        self.ended.as_deref()
    }

    fn end(&mut self, e: &FrankaError) -> PlantError {
        self.fail(describe(e))
    }

    /// The loop ends for `cause`, which its report names.
    fn fail(&mut self, cause: String) -> PlantError {
        self.ended = Some(cause.clone());
        PlantError(cause)
    }

    /// The torque to send for `tau`: less gravity, within the rate limit, finite.
    fn command(&self, world: &MujocoWorld, tau: &Joints) -> Result<[f64; 7], String> {
        let gravity = world.gravity_torque();
        let mut command = [0.0; 7];
        for (i, c) in command.iter_mut().enumerate() {
            let wanted = tau[i] - gravity[i];
            if !wanted.is_finite() {
                return Err(format!(
                    "the controller computed a torque of {wanted} N·m for joint {}; nothing was sent",
                    i + 1
                ));
            }
            *c = self.sent[i] + (wanted - self.sent[i]).clamp(-TORQUE_STEP, TORQUE_STEP);
        }
        Ok(command)
    }

    fn pause_if_due(&mut self) {
        if let Some(p) = self.pause
            && self.clock >= p.at
        {
            self.pause = None;
            std::thread::sleep(Duration::from_secs_f64(p.seconds));
        }
    }

    fn record(&mut self, compute: Duration, state: &RobotState, period: f64) {
        self.cycles += 1;
        self.lost += ((period * 1e3).round() as u64).saturating_sub(1);
        if self.compute_us.len() < self.compute_us.capacity() {
            self.compute_us.push(compute.as_secs_f64() * 1e6);
            self.success.push(state.control_command_success_rate);
        }
    }
}

/// Joint values of the robot's state as the controller's joints.
pub fn joints(values: &[f64; 7]) -> Joints {
    Joints::from_fn(|i, _| values[i])
}

impl Plant for RobotLoop<'_> {
    fn advance(&mut self, world: &mut MujocoWorld, tau: &Joints) -> Result<f64, PlantError> {
        let command = self.command(world, tau).map_err(|cause| self.fail(cause))?;
        self.pause_if_due();
        self.control
            .write_once(&Torques::new(command))
            .map_err(|e| self.end(&e))?;
        self.sent = command;
        let compute = self.read_at.elapsed();
        let (state, period) = self.control.read_once().map_err(|e| self.end(&e))?;
        self.read_at = Instant::now();
        let period = period.as_secs_f64();
        self.clock += period;
        self.record(compute, &state, period);
        if let Some(hand) = &self.hand {
            world.set_gripper_width(hand.width());
        }
        world.set_state(&joints(&state.q), &joints(&state.dq));
        Ok(period)
    }

    fn observe(&mut self, world: &mut MujocoWorld) -> Result<(), PlantError> {
        // A hand that refused a command or lost its state ends the run, as the arm's would.
        if let Some(why) = self.hand.as_ref().and_then(FrankaHand::failure) {
            return Err(self.fail(why));
        }
        let Some(poses) = &self.poses else {
            return Ok(());
        };
        poses.place(world).map_err(|why| self.fail(why))
    }

    fn grip(&mut self, _: &mut MujocoWorld, state: GripperState) {
        let closing = state.width < self.open_width;
        if let Some(hand) = &self.hand {
            hand.command(closing, state.width, self.open_width);
        }
    }

    fn gripper_width(&self, world: &MujocoWorld) -> f64 {
        self.hand
            .as_ref()
            .map_or_else(|| world.gripper_width(), FrankaHand::width)
    }

    fn moves_objects(&self) -> bool {
        false
    }

    fn loop_report(&self) -> Option<LoopReport> {
        let robot_cycles = self.cycles + self.lost;
        Some(LoopReport {
            backend: self.backend.clone(),
            cycles: self.cycles,
            lost: self.lost,
            answered_in_time: if robot_cycles == 0 {
                0.0
            } else {
                self.cycles as f64 / robot_cycles as f64
            },
            compute_us: Spread::of(&mut self.compute_us.clone()),
            success_rate: Spread::of(&mut self.success.clone()),
            ended: self.ended.clone(),
        })
    }
}

/// What ended the motion, in the robot's terms: a reflex names the errors the robot raised
/// (`communication_constraints_violation` when it went unanswered too long).
pub fn describe(e: &FrankaError) -> String {
    match e {
        FrankaError::Control(c) => format!("the robot aborted the motion: {c}"),
        FrankaError::Network(m) => format!("the connection to the robot was lost: {m}"),
        other => format!("the robot refused: {other}"),
    }
}
