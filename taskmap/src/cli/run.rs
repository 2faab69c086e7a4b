//! `taskmap run`: a topology executed in MuJoCo, the session stepped here so the terminal
//! shows the phase it is in.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use runtime::lock::LockCoordinate;
use semantics::catalog::Catalog;
use semantics::validate::TypedTopology;
use sim::report::Report;
use sim::session::{RunError, RunOptions, Session};

use super::{Format, UsageError, load_scene, print_json, scene_xml, usage};

/// `taskmap run` arguments.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Topology JSON file.
    topology: PathBuf,
    /// Scene name (needs sim/scenes/NAME.catalog.json and NAME.xml).
    #[arg(long)]
    scene: String,
    /// Seed of the objects' initial poses.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output directory for report.json, trace.csv and residuals.png.
    #[arg(long, default_value = "out/run")]
    out: PathBuf,
    /// Lock a coordinate a relation leaves free: `RELATION` (its first preserved translation,
    /// e.g. the mating axis), `RELATION:vertical`, or `RELATION:tangent` (the path a line
    /// traversal in the same phase follows).
    #[arg(long)]
    lock: Option<String>,
    /// Apply `--lock` only in this phase (default: every phase where the relation is active).
    #[arg(long, requires = "lock")]
    lock_phase: Option<String>,
    /// Watch the run live in MuJoCo's viewer (needs a display; no run.mp4 is written).
    #[arg(long)]
    view: bool,
    /// With --view: simulated seconds per wall second (0.25 is four times slower).
    #[arg(long, default_value_t = 1.0, requires = "view", value_parser = speed)]
    speed: f64,
    /// Frame size of run.mp4, WIDTHxHEIGHT (at most 1920x1080).
    #[arg(long, default_value = "1280x720", value_parser = video_size)]
    video_size: (u32, u32),
    /// A fault applied to the world, repeatable: drop@PHASE, nudge:ENTITY:METRES@SECONDS,
    /// push:NEWTONS@SECONDS, noise:MM,DEG, mass:ENTITY:FACTOR, friction:FACTOR, table:METRES
    /// (ENTITY `HELD`: whatever the topology holds).
    #[arg(long = "fault", value_name = "SPEC")]
    faults: Vec<String>,
    /// Regressions the executor may make when a relation an earlier phase established is
    /// lost (0: phases strictly in order).
    #[arg(long, default_value_t = 3)]
    regressions: u32,
    #[command(flatten)]
    timestep: super::TimestepArg,
    #[command(flatten)]
    robot: super::RobotArg,
    /// Drive a Franka over its network interface (FCI) at HOST[:PORT] instead of simulating:
    /// the same phases, controller and verdict on the robot's measured state. Object poses are
    /// the catalog's placement for --seed; see docs/fci.md before pointing it at a robot.
    #[arg(long, value_name = "HOST[:PORT]", conflicts_with = "view")]
    fci: Option<String>,
    /// With --fci: run without a real-time kernel and scheduling priority (a simulator on an
    /// ordinary machine; a real robot needs them).
    #[arg(long, requires = "fci")]
    no_realtime: bool,
    /// With --fci: move without asking (the plan is still printed).
    #[arg(long, requires = "fci", conflicts_with = "dry_run")]
    yes: bool,
    /// With --fci: connect, check every phase against the robot's state, print the plan and
    /// stop without moving.
    #[arg(long, requires = "fci")]
    dry_run: bool,
    /// With --fci: pause the control loop for SECONDS at TIME (s on the robot's clock), to
    /// see the robot end a motion nobody answers (it aborts after 20 lost cycles).
    #[arg(long, value_name = "SECONDS@TIME", requires = "fci", value_parser = pause)]
    pause: Option<fci::robot_loop::Pause>,
    /// With --fci: object poses from a JSON-lines file or stream (a FIFO a tracker writes),
    /// one `{"t": SECONDS, "body": NAME, "pose": [x, y, z, qw, qx, qy, qz]}` per line; the
    /// catalog's placement for the objects it does not name.
    #[arg(long, value_name = "FILE", requires = "fci")]
    poses: Option<PathBuf>,
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
}

/// `SECONDS@TIME`, both finite and not negative, the pause shorter than a minute.
fn pause(text: &str) -> Result<fci::robot_loop::Pause, String> {
    let (seconds, at) = text
        .split_once('@')
        .ok_or_else(|| format!("`{text}` is not SECONDS@TIME (e.g. 0.05@1.0)"))?;
    let number = |s: &str, what: &str| match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!(
            "the {what} `{s}` in `{text}` is not a number of seconds ≥ 0"
        )),
    };
    let (seconds, at) = (number(seconds, "pause")?, number(at, "time")?);
    if seconds > 60.0 {
        return Err(format!("a pause of {seconds} s is longer than a minute"));
    }
    Ok(fci::robot_loop::Pause { at, seconds })
}

/// Asks before the robot moves, unless `yes`.
fn confirmed(yes: bool) -> bool {
    if yes {
        return true;
    }
    eprint!("move the robot? [y/N] ");
    let mut answer = String::new();
    std::io::stdin().read_line(&mut answer).is_ok() && matches!(answer.trim(), "y" | "Y" | "yes")
}

/// Parses `--fault` specs and checks them against the topology and scene, one line each.
pub(super) fn faults(
    specs: &[String],
    typed: &TypedTopology,
    catalog: &Catalog,
) -> Result<Vec<sim::fault_spec::Fault>, UsageError> {
    specs
        .iter()
        .map(|spec| {
            let fault: sim::fault_spec::Fault = spec
                .parse()
                .or_else(|e: sim::fault_spec::FaultError| usage(format!("--fault: {e}")))?;
            fault
                .check(typed, catalog)
                .or_else(|e| usage(format!("--fault: {e}")))?;
            Ok(fault)
        })
        .collect()
}

/// A positive, finite speed-up.
fn speed(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 100.0 => Ok(v),
        _ => Err(format!(
            "`{text}` is not a speed between 0 and 100 (1 is real time)"
        )),
    }
}

/// `WIDTHxHEIGHT` in pixels, within what the offscreen buffer holds.
fn video_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once('x')
        .ok_or_else(|| format!("`{text}` is not WIDTHxHEIGHT (e.g. 1280x720)"))?;
    let number = |s: &str, what: &str| {
        s.trim()
            .parse::<u32>()
            .map_err(|_| format!("the {what} `{s}` in `{text}` is not a whole number of pixels"))
    };
    let (w, h) = (number(w, "width")?, number(h, "height")?);
    let (max_w, max_h) = sim::video::MAX_SIZE;
    if !(64..=max_w).contains(&w) || !(64..=max_h).contains(&h) {
        return Err(format!(
            "{w}x{h} is outside 64x64 … {max_w}x{max_h} (the offscreen buffer)"
        ));
    }
    Ok((w, h))
}

/// Reads and validates a topology file against a scene, printing its diagnostics if invalid.
pub(super) fn typed_topology(path: &Path, catalog: &Catalog) -> Result<TypedTopology, UsageError> {
    let text = std::fs::read_to_string(path)
        .or_else(|e| usage(format!("cannot read {}: {e}", path.display())))?;
    let validation = semantics::validate::validate_str(&text, catalog)
        .or_else(|e| usage(format!("{}: {e}", path.display())))?;
    let Some(typed) = validation.typed else {
        for d in &validation.diagnostics {
            eprintln!("{d}");
        }
        return usage(format!(
            "{} is not a valid topology for scene `{}`",
            path.display(),
            catalog.scene
        ));
    };
    Ok(typed)
}

fn lock(
    arg: Option<&str>,
    typed: &TypedTopology,
    path: &Path,
) -> Result<Option<(String, LockCoordinate)>, UsageError> {
    let Some((id, which)) = arg.map(|l| l.split_once(':').unwrap_or((l, "axis"))) else {
        return Ok(None);
    };
    if !typed.relations.iter().any(|r| r.id == id) {
        return usage(format!("--lock: no relation `{id}` in {}", path.display()));
    }
    let which = match which {
        "axis" => LockCoordinate::PreservedAxis,
        "vertical" => LockCoordinate::Vertical,
        "tangent" => LockCoordinate::PathTangent,
        other => {
            return usage(format!(
                "--lock: `{other}` is not `axis`, `vertical` or `tangent`"
            ));
        }
    };
    Ok(Some((id.to_string(), which)))
}

/// Runs a session to its end, showing the phase on a progress bar when `shown`.
pub(super) fn execute(
    typed: &TypedTopology,
    catalog: &Catalog,
    xml: &str,
    options: &RunOptions,
    out: &Path,
    shown: bool,
) -> Result<Report, RunError> {
    let mut session = Session::new(typed, catalog, xml, options, Some(out))?;
    let bar = if shown {
        indicatif::ProgressBar::new(session.phase_count() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    session.run_to_end(|s, stepped| {
        if let Some(k) = stepped.entered {
            bar.set_position(k as u64);
            bar.set_message(s.phase_name().to_string());
        }
        if let (Some(_), Some(r)) = (stepped.regressed, s.regressions().last()) {
            bar.println(r.line());
        }
    })?;
    bar.finish_and_clear();
    session.finish().map(|(report, _)| report)
}

/// Runs a session in the viewer window, then finishes it.
fn watch(
    typed: &TypedTopology,
    catalog: &Catalog,
    xml: &str,
    options: &RunOptions,
    out: &Path,
    speed: f64,
) -> Result<Report, sim::viewer::ViewError> {
    let mut session = Session::new(typed, catalog, xml, options, Some(out))?;
    sim::viewer::watch(&mut session, speed)?;
    if session.ended().is_none() {
        eprintln!("the viewer was closed; the run goes on to its end without it");
    }
    Ok(session.finish()?.0)
}

/// `taskmap run`.
pub(super) fn command(a: RunArgs) -> Result<ExitCode, UsageError> {
    if a.view {
        sim::viewer::can_watch().or_else(|e| usage(e.to_string()))?;
    }
    let catalog = load_scene(&a.scene, &a.robot.name)?;
    let xml = scene_xml(&catalog)?;
    let typed = typed_topology(&a.topology, &catalog)?;
    let lock = lock(a.lock.as_deref(), &typed, &a.topology)?;
    if let Some(phase) = &a.lock_phase
        && !typed.phases.iter().any(|(name, _)| name == phase)
    {
        return usage(format!(
            "--lock-phase: no phase `{phase}` in {}",
            a.topology.display()
        ));
    }
    let faults = faults(&a.faults, &typed, &catalog)?;
    let options = RunOptions {
        robot: a.robot.name,
        seed: a.seed,
        faults,
        regressions: a.regressions,
        timestep: a.timestep.step,
        lock,
        lock_phase: a.lock_phase,
        video_size: a.video_size,
        video: !a.view,
        watched: a.view,
        ..Default::default()
    };
    let shown = a.format != Format::Json;
    if let Some(address) = a.fci {
        let connection = fci::drive::Connection {
            address,
            realtime: !a.no_realtime,
            pause: a.pause,
            poses: a.poses,
        };
        let (yes, dry_run) = (a.yes, a.dry_run);
        let ran = fci::drive::run(
            (&typed, &catalog, &xml),
            &options,
            &connection,
            Some(&a.out),
            |plan| {
                eprint!("{plan}");
                !dry_run && confirmed(yes)
            },
        );
        return match ran {
            Ok(report) => Ok(shown_report(&report, &a.out, a.format)),
            Err(fci::drive::FciError::NotConfirmed) if dry_run => {
                eprintln!(
                    "dry run: every phase grounds and every target is within reach; the robot did not move"
                );
                Ok(ExitCode::SUCCESS)
            }
            Err(e @ (fci::drive::FciError::Refused(_) | fci::drive::FciError::NotConfirmed)) => {
                eprintln!("{e}");
                Ok(ExitCode::FAILURE)
            }
            Err(e) => usage(e.to_string()),
        };
    }
    let ran = if a.view {
        watch(&typed, &catalog, &xml, &options, &a.out, a.speed)
    } else {
        execute(&typed, &catalog, &xml, &options, &a.out, shown)
            .map_err(sim::viewer::ViewError::Run)
    };
    let report = match ran {
        Ok(report) => report,
        Err(sim::viewer::ViewError::Run(e @ RunError::CannotAct(_))) => {
            eprintln!("refused before simulating: {e}");
            return Ok(ExitCode::FAILURE);
        }
        Err(e) => return usage(e.to_string()),
    };
    Ok(shown_report(&report, &a.out, a.format))
}

/// Prints a run's report and gives the exit code its verdict means.
fn shown_report(report: &Report, out: &Path, format: Format) -> ExitCode {
    if format == Format::Json {
        print_json(report);
    } else {
        out!("{}", sim::report::render(report, out));
    }
    if report.success {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
