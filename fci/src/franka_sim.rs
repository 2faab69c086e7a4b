//! franka-sim, a MuJoCo simulator that speaks the Franka protocol (PyPI `franka-sim`, which
//! `scripts/setup.sh` installs into `.deps/franka-sim/venv`): a server started on a free port
//! and stopped by its process id, serving the FR3 model taskmap's controller compiles
//! (`.deps/franka-sim/fr3.xml`) with taskmap's Franka Hand on its flange, so controller and
//! robot agree on every link.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use semantics::catalog::Catalog;
use semantics::validate::TypedTopology;
use sim::session::{RunError, RunOptions, Session};

/// How long a server may take to answer its first connection.
const READY_WITHIN: Duration = Duration::from_secs(60);

/// Where setup put franka-sim and the FR3's model.
pub fn installed() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../.deps/franka-sim")
}

/// taskmap's Franka Hand as franka-sim attaches a hand: it turns the hand's root +135°
/// about the flange, for MuJoCo Menagerie's `hand.xml`, which turns itself 180°. The root
/// here turns 180° too, so the hand sits −45° from the flange, where the robot's is and where
/// the FR3's description puts it.
pub fn hand_mjcf() -> String {
    let hand = sim::mjcf::franka_hand_model();
    let worldbody = hand
        .find("<worldbody>")
        .map(|i| i + "<worldbody>".len())
        .expect("the hand's model has a worldbody");
    let close = hand.rfind("</worldbody>").expect("and closes it");
    format!(
        r#"{}<body name="hand_mount" quat="0 0 0 1">{}</body>{}"#,
        &hand[..worldbody],
        &hand[worldbody..close],
        &hand[close..]
    )
}

/// A running franka-sim server, killed by its process id when dropped.
pub struct Server {
    child: Child,
    /// The FCI command port it serves.
    pub port: u16,
    /// Its log.
    pub log: PathBuf,
    /// Where a server in a scene writes its objects' true poses.
    truth: PathBuf,
}

/// A taskmap scene for the server: its world (options, table, objects) and where the seed
/// placed each object (body → position and quaternion w, x, y, z).
#[derive(Clone, Debug)]
pub struct Scene {
    /// The world's MJCF, without the robot.
    pub world_xml: String,
    /// The objects' poses.
    pub placement: BTreeMap<String, [f64; 7]>,
}

impl Scene {
    /// The scene a session of `options` starts in: its objects where the seed places them.
    pub fn of(
        (typed, catalog, scene_xml): (&TypedTopology, &Catalog, &str),
        options: &RunOptions,
    ) -> Result<Scene, RunError> {
        let quiet = RunOptions {
            video: false,
            ..options.clone()
        };
        let session = Session::new(typed, catalog, scene_xml, &quiet, None)?;
        let world = sim::mjcf::world(
            scene_xml,
            sim::mjcf::Look::Primitives,
            sim::mjcf::RobotParts::default(),
        );
        Ok(Scene {
            // franka-sim's MuJoCo (3.2.7) predates sleeping bodies; leaving it off changes
            // nothing an awake body does.
            world_xml: world.replace(r#"<flag sleep="enable"/>"#, ""),
            placement: session.object_poses(),
        })
    }
}

impl Server {
    /// Starts a server on a free port with the FR3 and the hand (its gripper physics on, so
    /// the fingers are simulated), enforcing the robot's communication constraints, and waits
    /// until it answers; with `scene`, the arm stands in it (`scripts/franka_sim_scene.py`).
    /// `dir` keeps its log, the hand's model and the scene's files.
    pub fn start(dir: &Path, scene: Option<&Scene>) -> Result<Server, String> {
        let home = installed();
        let bin = home.join("venv/bin");
        let model = home.join("fr3.xml");
        if !model.is_file() || !bin.join("run-franka-sim-server").is_file() {
            return Err(format!(
                "franka-sim is not installed in {}: run scripts/setup.sh",
                home.display()
            ));
        }
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let hand = dir.join("hand.xml");
        std::fs::write(&hand, hand_mjcf()).map_err(|e| format!("{}: {e}", hand.display()))?;
        let port = free_port()?;
        let log = dir.join(format!("franka-sim-{port}.log"));
        let out = std::fs::File::create(&log).map_err(|e| format!("{}: {e}", log.display()))?;
        let err = out.try_clone().map_err(|e| e.to_string())?;
        let truth = dir.join(format!("truth-{port}.json"));
        let mut command = match scene {
            None => Command::new(bin.join("run-franka-sim-server")),
            Some(scene) => {
                let world = dir.join("world.xml");
                let placement = dir.join("placement.json");
                let written = std::fs::write(&world, &scene.world_xml).and_then(|()| {
                    std::fs::write(&placement, serde_json::to_string(&scene.placement)?)
                });
                written.map_err(|e| format!("{}: {e}", dir.display()))?;
                let mut c = Command::new(bin.join("python"));
                c.arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("../scripts/franka_sim_scene.py"))
                    .args([&model, &world, &placement, &truth])
                    .arg("--");
                c
            }
        };
        let child = command
            .args(["--gripper-physics", "--enforce-comm-constraints", "--port"])
            .arg(port.to_string())
            .env("FR3_MJCF", &model)
            .env("FRANKA_HAND_MJCF", &hand)
            .stdin(Stdio::null())
            .stdout(out)
            .stderr(err)
            .spawn()
            .map_err(|e| format!("cannot start franka-sim: {e}"))?;
        let mut server = Server {
            child,
            port,
            log,
            truth,
        };
        server.wait_ready(&bin)?;
        Ok(server)
    }

    /// Its address, for [`crate::drive::Connection`].
    pub fn address(&self) -> String {
        format!("127.0.0.1:{}", self.port)
    }

    /// The true poses of the scene's objects as the server's physics has them now, and its
    /// time (s); nothing without a scene or before its first write.
    pub fn truth(&self) -> Option<(f64, BTreeMap<String, [f64; 7]>)> {
        #[derive(serde::Deserialize)]
        struct Truth {
            time: f64,
            poses: BTreeMap<String, [f64; 7]>,
        }
        let text = std::fs::read_to_string(&self.truth).ok()?;
        let truth: Truth = serde_json::from_str(&text).ok()?;
        Some((truth.time, truth.poses))
    }

    /// Its process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Kills it now (as a crashed or unplugged robot would go).
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    fn wait_ready(&mut self, bin: &Path) -> Result<(), String> {
        let started = Instant::now();
        let mut said = String::new();
        while started.elapsed() < READY_WITHIN {
            // Short probes, so a server that died is found at once, not after the whole wait.
            let check = Command::new(bin.join("franka-sim-check"))
                .args(["--port", &self.port.to_string(), "--timeout", "2"])
                .output()
                .map_err(|e| format!("cannot run franka-sim-check: {e}"))?;
            if check.status.success() {
                return self.gripper_bound();
            }
            said = String::from_utf8_lossy(&check.stdout).trim().to_string();
            if let Ok(Some(status)) = self.child.try_wait() {
                said = format!("it exited ({status})");
                break;
            }
        }
        self.kill();
        let log = std::fs::read_to_string(&self.log).unwrap_or_default();
        let tail: Vec<&str> = log.lines().rev().take(15).collect();
        let mut message = format!(
            "franka-sim on port {} did not answer within {:.0} s: {said}",
            self.port,
            started.elapsed().as_secs_f64(),
        );
        for line in tail.iter().rev() {
            let _ = write!(message, "\n  {line}");
        }
        Err(message)
    }
}

impl Server {
    /// The gripper's port is fixed (1338): a second server cannot bind it, and its hand's
    /// commands would go to the first one's.
    fn gripper_bound(&mut self) -> Result<(), String> {
        let log = std::fs::read_to_string(&self.log).unwrap_or_default();
        if log.contains("already in use") {
            self.kill();
            return Err(format!(
                "franka-sim on port {}: another franka-sim holds the gripper's port 1338 (`pkill -f run-franka-sim-server` stops it)",
                self.port
            ));
        }
        Ok(())
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.kill();
    }
}

/// A TCP port nothing listens on now.
fn free_port() -> Result<u16, String> {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").map_err(|e| e.to_string())?;
    listener
        .local_addr()
        .map(|a| a.port())
        .map_err(|e| e.to_string())
}
