//! Object poses from outside the robot: a JSON-lines file or stream (a FIFO a tracker
//! writes into), one pose per line, `{"t": SECONDS, "body": NAME, "pose": [x, y, z, qw, qx, qy,
//! qz]}`. A thread reads it; the loop places each body at its newest pose once, without
//! waiting (a pose being written is taken next cycle). A line that is not such a pose ends the run with
//! where and what, never a pose guessed.

use std::io::BufRead;
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use mujoco_rs::prelude::{MjModel, MjtObjBase};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use serde::Deserialize;
use sim::mujoco_world::MujocoWorld;

/// How long the first poses may take to arrive before the run starts without them.
const FIRST_WITHIN: Duration = Duration::from_secs(2);

/// One line.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Line {
    /// When the pose was taken (s, the source's clock; kept for the user, not used).
    #[allow(
        dead_code,
        reason = "a pose's time is the source's; the loop takes the latest"
    )]
    t: f64,
    body: String,
    pose: [f64; 7],
}

/// An object body the source may name, with its latest pose.
struct Tracked {
    body: usize,
    name: String,
    /// A pose read and not yet placed: each is placed once, so a pose the source gave long
    /// ago does not put back an object the robot has moved since.
    pose: Mutex<Option<Isometry3<f64>>>,
}

/// The latest pose of each object body, and what went wrong with the source.
struct Latest {
    bodies: Vec<Tracked>,
    failed: Mutex<Option<String>>,
    lines: Mutex<usize>,
    ended: Mutex<bool>,
}

/// A pose source being read.
pub struct PoseSource {
    latest: Arc<Latest>,
    reader: Option<JoinHandle<()>>,
}

impl PoseSource {
    /// Starts reading `path` for the bodies of `model` named in `objects`, and waits (up to
    /// 2 s) until its first line or its end has been read.
    pub fn open(path: &Path, model: &MjModel, objects: &[String]) -> Result<PoseSource, String> {
        let file =
            std::fs::File::open(path).map_err(|e| format!("--poses {}: {e}", path.display()))?;
        let bodies = objects
            .iter()
            .filter_map(|name| {
                Some(Tracked {
                    body: model.name_to_id(MjtObjBase::mjOBJ_BODY, name)?,
                    name: name.clone(),
                    pose: Mutex::new(None),
                })
            })
            .collect();
        let latest = Arc::new(Latest {
            bodies,
            failed: Mutex::new(None),
            lines: Mutex::new(0),
            ended: Mutex::new(false),
        });
        let reader = {
            let (latest, shown) = (latest.clone(), path.display().to_string());
            std::thread::spawn(move || read(std::io::BufReader::new(file), &latest, &shown))
        };
        let started = Instant::now();
        while started.elapsed() < FIRST_WITHIN {
            let read = *lock(&latest.lines) > 0 || *lock(&latest.ended);
            if read {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        Ok(PoseSource {
            latest,
            reader: Some(reader),
        })
    }

    /// Why the source failed, if it has.
    pub fn failure(&self) -> Option<String> {
        lock(&self.latest.failed).clone()
    }

    /// Puts every body the source gave a new pose for where it saw it; gives why the source
    /// failed, if it did. Never waits for the reader.
    pub fn place(&self, world: &mut MujocoWorld) -> Result<(), String> {
        if let Ok(failed) = self.latest.failed.try_lock()
            && let Some(why) = failed.as_ref()
        {
            return Err(why.clone());
        }
        for tracked in &self.latest.bodies {
            if let Ok(mut pose) = tracked.pose.try_lock()
                && let Some(p) = pose.take()
            {
                world.place_free_body(tracked.body, &p);
            }
        }
        Ok(())
    }
}

impl Drop for PoseSource {
    fn drop(&mut self) {
        // A stream nobody writes to any more ends the reader; a stream still open is left to
        // its writer (the reader holds nothing the run needs).
        if let Some(reader) = self.reader.take()
            && reader.is_finished()
        {
            let _ = reader.join();
        }
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

fn read(lines: impl BufRead, latest: &Latest, shown: &str) {
    for (n, line) in lines.lines().enumerate() {
        let parsed = line
            .map_err(|e| e.to_string())
            .and_then(|text| pose_of(&text, latest));
        match parsed {
            Ok(None) => {}
            Ok(Some((k, pose))) => *lock(&latest.bodies[k].pose) = Some(pose),
            Err(why) => {
                *lock(&latest.failed) = Some(format!("--poses {shown} line {}: {why}", n + 1));
                return;
            }
        }
        *lock(&latest.lines) += 1;
    }
    *lock(&latest.ended) = true;
}

/// The body (index into the table) and pose a line gives; nothing for a blank line.
fn pose_of(text: &str, latest: &Latest) -> Result<Option<(usize, Isometry3<f64>)>, String> {
    if text.trim().is_empty() {
        return Ok(None);
    }
    let line: Line = serde_json::from_str(text).map_err(|e| {
        format!(
            "{e} (expected {{\"t\": SECONDS, \"body\": NAME, \"pose\": [x, y, z, qw, qx, qy, qz]}})"
        )
    })?;
    let k = latest
        .bodies
        .iter()
        .position(|t| t.name == line.body)
        .ok_or_else(|| {
            let names: Vec<&str> = latest.bodies.iter().map(|t| t.name.as_str()).collect();
            format!(
                "no object body `{}` in the scene (it has {})",
                line.body,
                names.join(", ")
            )
        })?;
    let [x, y, z, w, i, j, kq] = line.pose;
    let q = Quaternion::new(w, i, j, kq);
    if (q.norm() - 1.0).abs() > 1e-3 {
        return Err(format!(
            "the quaternion of `{}` has length {:.4}; a pose's orientation is a unit quaternion",
            line.body,
            q.norm()
        ));
    }
    Ok(Some((
        k,
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_quaternion(q),
        ),
    )))
}
