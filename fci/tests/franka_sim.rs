//! The session on a Franka's torque loop, against franka-sim speaking the real protocol
//! (`scripts/setup.sh` installs it): the orbit succeeds on five seeds with its cycles answered
//! in time, a 50 ms pause ends the run with the robot's abort named, a killed server ends it
//! naming the lost connection, and a control cycle allocates nothing. Each test starts its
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

fn orbit() -> (TypedTopology, Catalog, String) {
    let catalog = Catalog::load(
        &root().join("sim/scenes/circular_orbit.catalog.json"),
        &robots::shipped("fr3").expect("the shipped FR3"),
    )
    .expect("the orbit's catalog");
    let text = std::fs::read_to_string(root().join("examples/circular_orbit.topology.json"))
        .expect("the orbit's topology");
    let typed = validate_str(&text, &catalog).unwrap().typed.unwrap();
    let xml = sim::scene_xml("circular_orbit").unwrap();
    (typed, catalog, xml)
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
    Server::start(&dir).unwrap_or_else(|e| panic!("{e}"))
}

fn connection(server: &Server, pause: Option<Pause>) -> Connection {
    Connection {
        address: server.address(),
        realtime: false,
        pause,
    }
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
    let (mut plant, first) = RobotLoop::start(control, "test".into(), 20_000, None).unwrap();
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
