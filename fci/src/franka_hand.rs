//! The Franka Hand beside the torque loop. Its commands (`move`, `grasp`) block over TCP for
//! as long as the fingers travel, so they run on a thread of their own, and its state is read
//! on another; the loop only hands a command over and reads the last opening, and never
//! waits for either. Both threads are joined when the hand is dropped.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Sender, channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use franka::Gripper;

/// Finger speed of a move or a grasp (m/s): the hand's own default in Franka's examples.
const SPEED: f64 = 0.1;
/// Grasping force (N): what taskmap's simulated hand closes with.
const FORCE: f64 = 40.0;
/// A grasp closing on nothing short of this is no grasp (m).
const EPSILON_INNER: f64 = 0.005;

/// What the hand is asked to do.
#[derive(Clone, Copy, Debug)]
enum Command {
    /// Open to this width (m).
    Move(f64),
    /// Close on whatever lies between the fingers, down to this width (m), from at most
    /// `open` (m).
    Grasp { width: f64, open: f64 },
}

/// The hand, connected.
pub struct FrankaHand {
    commands: Option<Sender<Command>>,
    width: Arc<AtomicU64>,
    grasped: Arc<AtomicBool>,
    stop: Arc<AtomicBool>,
    failed: Arc<Mutex<Option<String>>>,
    threads: Vec<JoinHandle<()>>,
}

impl FrankaHand {
    /// Connects to the hand of the robot at `address` (its host; the hand has its own port)
    /// and starts reading its state.
    pub fn connect(address: &str) -> Result<FrankaHand, String> {
        let host = address.rsplit_once(':').map_or(address, |(host, _)| host);
        let gripper = Arc::new(Gripper::new(host).map_err(|e| format!("the hand at {host}: {e}"))?);
        let first = gripper
            .read_once()
            .map_err(|e| format!("the hand at {host}: {e}"))?;
        let width = Arc::new(AtomicU64::new(first.width.to_bits()));
        let grasped = Arc::new(AtomicBool::new(first.is_grasped));
        let stop = Arc::new(AtomicBool::new(false));
        let failed = Arc::new(Mutex::new(None));
        let (commands, received) = channel::<Command>();
        let reader = {
            let (gripper, width, grasped, stop, failed) = (
                gripper.clone(),
                width.clone(),
                grasped.clone(),
                stop.clone(),
                failed.clone(),
            );
            std::thread::spawn(move || {
                while !stop.load(Ordering::Relaxed) {
                    match gripper.read_once() {
                        Ok(state) => {
                            width.store(state.width.to_bits(), Ordering::Relaxed);
                            grasped.store(state.is_grasped, Ordering::Relaxed);
                        }
                        Err(e) => {
                            *failed.lock().unwrap_or_else(|p| p.into_inner()) =
                                Some(format!("the hand's state: {e}"));
                            return;
                        }
                    }
                }
            })
        };
        let commander = {
            let failed = failed.clone();
            std::thread::spawn(move || {
                for command in received {
                    let done = match command {
                        Command::Move(to) => gripper.move_gripper(to, SPEED),
                        Command::Grasp { width, open } => {
                            gripper.grasp(width, SPEED, FORCE, EPSILON_INNER, open - width)
                        }
                    };
                    if let Err(e) = done {
                        *failed.lock().unwrap_or_else(|p| p.into_inner()) =
                            Some(format!("the hand refused {command:?}: {e}"));
                    }
                }
            })
        };
        Ok(FrankaHand {
            commands: Some(commands),
            width,
            grasped,
            stop,
            failed,
            threads: vec![reader, commander],
        })
    }

    /// Opens to `width` (m), or grasps down to `width` from `open` when `closing`.
    pub fn command(&self, closing: bool, width: f64, open: f64) {
        let command = if closing {
            Command::Grasp { width, open }
        } else {
            Command::Move(width)
        };
        if let Some(commands) = &self.commands {
            // A hand whose thread ended has said why in `failed`.
            let _ = commands.send(command);
        }
    }

    /// The opening last read (m).
    pub fn width(&self) -> f64 {
        f64::from_bits(self.width.load(Ordering::Relaxed))
    }

    /// Whether the hand reports an object grasped.
    pub fn grasped(&self) -> bool {
        self.grasped.load(Ordering::Relaxed)
    }

    /// What went wrong with the hand, if anything did; never waits for its threads (a
    /// failure being written is seen next cycle).
    pub fn failure(&self) -> Option<String> {
        self.failed.try_lock().ok().and_then(|f| f.clone())
    }
}

impl Drop for FrankaHand {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        // Closing the channel ends the commander once its command in flight returns.
        self.commands = None;
        for thread in self.threads.drain(..) {
            let _ = thread.join();
        }
    }
}
