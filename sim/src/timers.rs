//! MuJoCo's own profile of stepping: `mjData.timer`, which MuJoCo fills only while a time
//! callback is installed. [`Profiling`] installs one for the whole process while it lives (a
//! wall clock in seconds); [`Profile::since`] reads what a `MjData` accumulated, part by part,
//! with the contacts and solver iterations the caller counted per step.

use std::sync::OnceLock;
use std::time::Instant;

use mujoco_rs::mujoco_c::{mjcb_time, mjfTime, mjtNum};
use mujoco_rs::prelude::*;
use serde::Serialize;

/// `mjtTimer`'s parts, in its order.
const PARTS: [&str; 15] = [
    "step",
    "forward",
    "inverse",
    "position",
    "velocity",
    "actuation",
    "constraint",
    "advance",
    "pos_kinematics",
    "pos_inertia",
    "pos_collision",
    "pos_make",
    "pos_project",
    "col_broad",
    "col_narrow",
];

static EPOCH: OnceLock<Instant> = OnceLock::new();

extern "C" fn seconds() -> mjtNum {
    EPOCH.get_or_init(Instant::now).elapsed().as_secs_f64()
}

/// MuJoCo timing its stages, in every `MjData` of the process, for as long as this lives.
///
/// Timing is not free: MuJoCo reads the clock at the start and end of each of its stages,
/// about thirty reads a step, which took 6–8 % of a stacking run's samples under `perf`. So
/// a benchmark profiles a separate pass, and times its runs with it dropped.
#[must_use = "MuJoCo stops timing when this is dropped"]
pub struct Profiling(());

impl Profiling {
    /// Installs MuJoCo's time callback (a wall clock in seconds).
    pub fn start() -> Profiling {
        EPOCH.get_or_init(Instant::now);
        set_callback(Some(seconds));
        Profiling(())
    }
}

impl Drop for Profiling {
    fn drop(&mut self) {
        set_callback(None);
    }
}

fn set_callback(callback: mjfTime) {
    // SAFETY: `mjcb_time` is a process-wide function pointer MuJoCo reads at each timed
    // stage. Writing it while another thread steps could tear that read, so [`Profiling`] is
    // used on the thread that steps, with no other simulation running (the benchmarks run one
    // at a time); the function it points to only reads a clock.
    #[allow(
        unsafe_code,
        reason = "mujoco-rs exposes MuJoCo's time callback only as the raw global"
    )]
    unsafe {
        mjcb_time = callback;
    }
}

/// Where MuJoCo's stepping spent its time.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Profile {
    /// Per `mjtTimer` part: its name, total seconds and the calls counted.
    pub parts: Vec<(&'static str, f64, i32)>,
    /// Mean detected contacts per step.
    pub contacts: f64,
    /// Mean constraint-solver iterations per step.
    pub iterations: f64,
}

impl Profile {
    /// What `data`'s timers accumulated since `before` (a [`Profile::since`] taken earlier, or
    /// the default), with the caller's counts of contacts and solver iterations over `steps`
    /// steps.
    pub fn since(
        data: &MjData<Box<MjModel>>,
        before: &Profile,
        (contacts, iterations, steps): (u64, u64, u64),
    ) -> Profile {
        let n = steps.max(1) as f64;
        Profile {
            parts: PARTS
                .iter()
                .zip(data.timer())
                .map(|(name, t)| {
                    let (s, calls) = before
                        .parts
                        .iter()
                        .find(|p| p.0 == *name)
                        .map_or((0.0, 0), |p| (p.1, p.2));
                    (*name, t.duration - s, t.number - calls)
                })
                .collect(),
            contacts: contacts as f64 / n,
            iterations: iterations as f64 / n,
        }
    }

    /// Seconds in part `name` (0 when absent).
    pub fn seconds(&self, name: &str) -> f64 {
        self.parts
            .iter()
            .find(|(n, _, _)| *n == name)
            .map_or(0.0, |p| p.1)
    }
}
