//! The session on a Franka's torque loop, against franka-sim speaking the real protocol
//! (`scripts/setup.sh` installs it): the orbit succeeds on five seeds with its cycles answered
//! in time, the stacking topology picks and places a block the server's physics weighs (also
//! where only a pose file says it is), a bad pose line is refused before motion, a 50 ms pause
//! ends the run with the robot's abort named, a killed server ends it naming the
//! lost connection, and a control cycle allocates nothing. Each test starts its
//! own server on a free port and stops it by its process id; they run one at a time, since
//! franka-sim's gripper port (1338) is fixed.

use std::alloc::System;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use fci::drive::{Connection, FciError};
use fci::franka_sim::Server;
use fci::robot_loop::{Pause, RobotLoop, joints};
use franka::{RealtimeConfig, Robot};
use semantics::catalog::Catalog;
use semantics::validate::{TypedTopology, validate_str};
use sim::report::Report;
use sim::session::{RunOptions, Session};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

static ONE_SERVER_AT_A_TIME: Mutex<()> = Mutex::new(());

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn task(scene: &str, topology: &str) -> (TypedTopology, Catalog, String) {
    let catalog = Catalog::load(
        &root().join(format!("sim/scenes/{scene}.catalog.json")),
        &robots::shipped("fr3").expect("the shipped FR3"),
    )
    .expect("the scene's catalog");
    let text = std::fs::read_to_string(root().join(format!("examples/{topology}.topology.json")))
        .expect("the topology");
    let typed = validate_str(&text, &catalog).unwrap().typed.unwrap();
    let xml = sim::scene_xml(scene).unwrap();
    (typed, catalog, xml)
}

fn orbit() -> (TypedTopology, Catalog, String) {
    task("circular_orbit", "circular_orbit")
}

fn options(seed: u64) -> RunOptions {
    RunOptions {
        robot: "fr3".into(),
        seed,
        ..Default::default()
    }
}

fn server(test: &str) -> Server {
    let dir = std::env::temp_dir().join(format!("taskmap-fci-{test}-{}", std::process::id()));
    Server::start(&dir, None).unwrap_or_else(|e| panic!("{e}"))
}

fn connection(server: &Server, pause: Option<Pause>) -> Connection {
    Connection {
        address: server.address(),
        realtime: false,
        pause,
        poses: None,
    }
}

fn stack(server: &Server, seed: u64, poses: Option<PathBuf>) -> Result<Report, FciError> {
    let (typed, catalog, xml) = task("stacking", "stacking");
    let connection = Connection {
        poses,
        ..connection(server, None)
    };
    let out = std::env::temp_dir().join(format!("taskmap-fci-stack-run-{}-{seed}", server.port));
    fci::drive::run(
        (&typed, &catalog, &xml),
        &options(seed),
        &connection,
        Some(&out),
        |_| true,
    )
}

/// Whether the red block rests on the yellow one in the server's world: (across, above) m.
fn red_on_yellow(server: &Server) -> (f64, f64) {
    std::thread::sleep(Duration::from_millis(100));
    let (_, truth) = server.truth().expect("the server wrote its objects' poses");
    let (red, yellow) = (truth["red_block"], truth["yellow_block"]);
    let across = ((red[0] - yellow[0]).powi(2) + (red[1] - yellow[1]).powi(2)).sqrt();
    (across, red[2] - yellow[2])
}

fn run(server: &Server, seed: u64, pause: Option<Pause>) -> Result<Report, FciError> {
    let (typed, catalog, xml) = orbit();
    let out = std::env::temp_dir().join(format!("taskmap-fci-run-{}-{seed}", server.port));
    fci::drive::run(
        (&typed, &catalog, &xml),
        &options(seed),
        &connection(server, pause),
        Some(&out),
        |_| true,
    )
}

#[test]
fn the_orbit_succeeds_through_the_fci_on_five_seeds_with_its_cycles_answered_in_time() {
    let _one = ONE_SERVER_AT_A_TIME
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let server = server("orbit");
    for seed in 0..5 {
        let report = run(&server, seed, None).unwrap();
        let robot_loop = report.robot_loop.as_ref().expect("the loop's account");
        assert!(report.success, "seed {seed}: {:?}", report.verdict);
        assert_eq!(robot_loop.ended, None, "seed {seed}");
        assert!(
            robot_loop.answered_in_time >= 0.99,
            "seed {seed}: {robot_loop}"
        );
        assert!(robot_loop.cycles > 2000, "seed {seed}: {robot_loop}");
        assert!(
            robot_loop.compute_us.p99 < 1000.0,
            "seed {seed}: {robot_loop}"
        );
    }
}

/// The stacking topology, unchanged: the server's physics has the blocks (their weight given
/// back), the controller believes them where the seed placed them and carries the one it
/// grasps. The verdict asked of the world is read off the server: the red block rests on the
/// yellow one.
#[test]
fn stacking_through_the_fci_puts_the_red_block_on_the_yellow_one_in_the_servers_world() {
    let _one = ONE_SERVER_AT_A_TIME
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let (typed, catalog, xml) = task("stacking", "stacking");
    for seed in 0..3 {
        let scene = fci::franka_sim::Scene::of((&typed, &catalog, &xml), &options(seed)).unwrap();
        let dir =
            std::env::temp_dir().join(format!("taskmap-fci-stack-{}-{seed}", std::process::id()));
        let server = Server::start(&dir, Some(&scene)).unwrap_or_else(|e| panic!("{e}"));
        let report = stack(&server, seed, None).unwrap();
        let (across, above) = red_on_yellow(&server);
        assert!(
            report.success && across < 0.01 && (above - 0.05).abs() < 0.003,
            "seed {seed}: the red block {across:.4} m across and {above:.4} m above the yellow one in the server's world; {:?}; {:?}",
            report.verdict,
            report.robot_loop
        );
    }
}

/// The user put the red block 4 cm from where the catalog's placement says; a pose file says
/// where it is, and the stacking still puts it on the yellow one.
#[test]
fn a_pose_file_tells_the_controller_where_the_block_really_is() {
    let _one = ONE_SERVER_AT_A_TIME
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let (typed, catalog, xml) = task("stacking", "stacking");
    let mut scene = fci::franka_sim::Scene::of((&typed, &catalog, &xml), &options(0)).unwrap();
    let red = scene.placement.get_mut("red_block").expect("the red block");
    red[1] += 0.04;
    let dir = std::env::temp_dir().join(format!("taskmap-fci-poses-{}", std::process::id()));
    let server = Server::start(&dir, Some(&scene)).unwrap_or_else(|e| panic!("{e}"));
    let poses = dir.join("poses.jsonl");
    let line =
        serde_json::json!({"t": 0.0, "body": "red_block", "pose": scene.placement["red_block"]});
    std::fs::write(&poses, format!("{line}\n")).unwrap();
    let report = stack(&server, 0, Some(poses)).unwrap();
    let (across, above) = red_on_yellow(&server);
    assert!(
        report.success && across < 0.01 && (above - 0.05).abs() < 0.003,
        "the red block {across:.4} m across and {above:.4} m above the yellow one; {:?}",
        report.verdict
    );
}

/// A pose line that is not a pose is refused before the robot moves, with its line.
#[test]
fn a_pose_line_that_is_no_pose_is_refused_with_its_line_before_the_robot_moves() {
    let _one = ONE_SERVER_AT_A_TIME
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let server = server("bad-poses");
    let poses = std::env::temp_dir().join(format!(
        "taskmap-fci-bad-poses-{}.jsonl",
        std::process::id()
    ));
    let good = r#"{"t": 0.0, "body": "red_block", "pose": [0.5, 0.0, 0.025, 1, 0, 0, 0]}"#;
    for (bad, says) in [
        (
            r#"{"t": 0.0, "body": "blue_block", "pose": [0.5, 0.0, 0.025, 1, 0, 0, 0]}"#,
            "no object body `blue_block`",
        ),
        (
            r#"{"t": 0.0, "body": "red_block", "pose": [0.5, 0.0, 0.025]}"#,
            "expected",
        ),
        (
            r#"{"t": 0.0, "body": "red_block", "pose": [0.5, 0.0, 0.025, 2, 0, 0, 0]}"#,
            "unit quaternion",
        ),
    ] {
        std::fs::write(&poses, format!("{good}\n{bad}\n")).unwrap();
        let e = stack(&server, 0, Some(poses.clone()))
            .expect_err("refused")
            .to_string();
        assert!(e.contains("line 2") && e.contains(says), "{e}");
    }
}

#[test]
fn a_pause_of_50_ms_ends_the_run_with_the_robots_abort_named() {
    let _one = ONE_SERVER_AT_A_TIME
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let server = server("pause");
    let pause = Pause {
        at: 1.0,
        seconds: 0.05,
    };
    let started = Instant::now();
    let report = run(&server, 0, Some(pause)).unwrap();
    let ended = report.robot_loop.as_ref().and_then(|l| l.ended.clone());
    assert!(!report.success);
    assert!(
        ended
            .as_deref()
            .is_some_and(|e| e.contains("communication_constraints_violation")),
        "{ended:?}"
    );
    assert_eq!(
        report.failure.as_ref().map(|f| f.reason),
        Some("the robot's loop ended")
    );
    assert!(
        (report.duration - pause.at).abs() < 0.1,
        "ended at {} s",
        report.duration
    );
    // Connecting and compiling take their time before the loop starts; the end comes within
    // a second of the pause.
    assert!(started.elapsed() < Duration::from_secs(10));
}

#[test]
fn a_killed_server_ends_the_run_naming_the_lost_connection() {
    let _one = ONE_SERVER_AT_A_TIME
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let mut server = server("killed");
    let pid = server.pid();
    let killed_at = std::sync::Arc::new(Mutex::new(None::<Instant>));
    let report = std::thread::scope(|scope| {
        let at = killed_at.clone();
        scope.spawn(move || {
            std::thread::sleep(Duration::from_millis(2500));
            // SAFETY-free: a signal to the child this test started, by its pid.
            let _ = std::process::Command::new("kill")
                .args(["-9", &pid.to_string()])
                .status();
            *at.lock().unwrap() = Some(Instant::now());
        });
        run(&server, 0, None)
    })
    .unwrap();
    let ended_at = Instant::now();
    server.kill();
    let ended = report.robot_loop.as_ref().and_then(|l| l.ended.clone());
    assert!(!report.success);
    assert!(
        ended
            .as_deref()
            .is_some_and(|e| e.contains("connection to the robot was lost")),
        "{ended:?}"
    );
    let killed_at = killed_at.lock().unwrap().expect("the server was killed");
    // libfranka's (and franka-rs's) UDP receive timeout is 1 s; nothing waits longer.
    let waited = ended_at - killed_at;
    assert!(waited < Duration::from_millis(1500), "{waited:?}");
}

#[test]
fn a_control_cycle_on_the_robots_loop_allocates_nothing() {
    let _one = ONE_SERVER_AT_A_TIME
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let server = server("no-alloc");
    let (typed, catalog, xml) = orbit();
    let orbit = typed.phases.iter().position(|(n, _)| n == "orbit").unwrap();
    let options = RunOptions {
        video: false,
        ..options(0)
    };
    let mut session = Session::new(&typed, &catalog, &xml, &options, None).unwrap();
    let robot = Robot::new(&server.address(), RealtimeConfig::Ignore).unwrap();
    let control = robot.start_torque_control().unwrap();
    let (mut plant, first) =
        RobotLoop::start(control, "test".into(), 20_000, Default::default()).unwrap();
    session.measured(&joints(&first.q), &joints(&first.dq));
    while session.phase() != orbit || session.phases().len() <= orbit {
        assert!(session.ended().is_none(), "ended before `orbit`");
        session.step_on(&mut plant).unwrap();
    }
    for _ in 0..20 {
        session.step_on(&mut plant).unwrap();
    }
    let (mut steps, mut allocations, mut bytes) = (0, 0, 0);
    loop {
        let region = Region::new(GLOBAL);
        let stepped = session.step_on(&mut plant).unwrap();
        let change = region.change();
        if stepped.completed.is_some() || stepped.ended.is_some() {
            break;
        }
        steps += 1;
        allocations += change.allocations + change.reallocations;
        bytes += change.bytes_allocated;
    }
    assert!(steps > 500, "`orbit` lasted only {steps} cycles");
    assert_eq!(
        (allocations, bytes),
        (0, 0),
        "{allocations} allocations ({bytes} bytes) in {steps} cycles of `orbit`"
    );
    let (report, _) = session.finish_on(&mut plant).unwrap();
    plant.finish().unwrap();
    assert!(report.success, "{:?}", report.verdict);
}
