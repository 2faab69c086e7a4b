//! `taskmap bench sim`: simulated seconds per wall second of the stacking run with rendering
//! off, where the wall time goes, and the same run's physics alone: a bare `mj_step` loop on
//! the same model from the same start state, replaying the actuator commands the run sent,
//! timed in the same process, so the run's overhead over stepping is a ratio of two
//! measurements made side by side.

use serde::Serialize;

use sim::mjcf::Collision;

use crate::reuse::load_topology;

/// One timed run.
#[derive(Clone, Debug, Serialize)]
pub struct SimBench {
    /// What the robot collided with: `primitives` or `meshes`.
    pub collision: &'static str,
    /// The physics step and control period (s).
    pub timestep_s: f64,
    /// Simulated time (s).
    pub simulated_s: f64,
    /// Wall time (s).
    pub wall_s: f64,
    /// Simulated / wall.
    pub real_time_factor: f64,
    /// Share of the wall time in `mj_step`.
    pub physics: f64,
    /// Share in observation, composition, safety layer and computed torque.
    pub control: f64,
    /// Share in recording.
    pub logging: f64,
    /// The rest (grounding at phase changes, settling, verification).
    pub other: f64,
    /// The run's verdict.
    pub success: bool,
    /// Control steps the run took until its phases ended.
    pub steps: u64,
    /// Wall time of those steps (s).
    pub stepping_s: f64,
    /// Wall time of as many bare `mj_step`s replaying the run's commands (s).
    pub bare_s: f64,
    /// Simulated / bare stepping: the physics' own real-time factor.
    pub bare_real_time_factor: f64,
    /// `stepping_s / bare_s - 1`: what control, observation and recording add to the physics.
    pub overhead: f64,
    /// The run's own `mj_step` time over the bare replay's, less one: how much slower the
    /// physics itself ran between control steps than alone (the caches it shares with the
    /// controller), a part of `overhead` that no control code shows in a profile.
    pub physics_over_bare: f64,
    /// `overhead` of every timed run of this geometry, each against its own bare replay,
    /// in ascending order: on a shared machine one pair can be off by several points, and
    /// the median of the pairs is the figure to quote.
    pub overheads: Vec<f64>,
    /// The middle one of `overheads`.
    pub median_overhead: f64,
    /// MuJoCo's own timers (`mjData.timer`) over a third, profiled replay of the same steps,
    /// with its mean contacts and solver iterations per step; the two timed passes run
    /// unprofiled.
    pub mujoco: sim::timers::Profile,
}

/// Timed runs per collision geometry; the one with the median wall time is reported, with
/// every run's overhead over its own bare replay.
const TIMED_RUNS: usize = 5;

/// Times the stacking example (seed 0) with rendering off, per collision geometry (the
/// meshes only when installed); `root` is the repository. Each geometry runs once untimed
/// first: the first run in a process pays for first-touched pages and cold caches, which
/// made its stepping 30–65 % slower than the bare replay that followed it, against 18–20 %
/// once warm.
pub fn stacking(
    root: &std::path::Path,
    (timestep, robot): (sim::session::Timestep, &str),
) -> Result<Vec<SimBench>, String> {
    let family = load_topology(root, ("stacking", robot), "examples/stacking.topology.json")?;
    let mut geometries = vec![Collision::Primitives];
    if sim::mjcf::collision_meshes_installed() {
        geometries.push(Collision::Meshes);
    }
    geometries
        .into_iter()
        .map(|collision| median_run(&family, collision, (timestep, robot)))
        .collect()
}

fn median_run(
    family: &crate::reuse::Family,
    collision: Collision,
    machine: (sim::session::Timestep, &str),
) -> Result<SimBench, String> {
    run(family, collision, machine)?;
    let mut runs = (0..TIMED_RUNS)
        .map(|_| run(family, collision, machine))
        .collect::<Result<Vec<_>, _>>()?;
    let mut overheads: Vec<f64> = runs.iter().map(|r| r.overhead).collect();
    overheads.sort_by(f64::total_cmp);
    runs.sort_by(|a, b| a.wall_s.total_cmp(&b.wall_s));
    let mut median = runs.swap_remove(TIMED_RUNS / 2);
    median.median_overhead = overheads[TIMED_RUNS / 2];
    median.overheads = overheads;
    Ok(median)
}

fn run(
    family: &crate::reuse::Family,
    collision: Collision,
    (timestep, robot): (sim::session::Timestep, &str),
) -> Result<SimBench, String> {
    let options = sim::session::RunOptions {
        video: false,
        collision,
        timestep,
        robot: robot.to_string(),
        ..Default::default()
    };
    let session = || {
        sim::session::Session::new(&family.typed, &family.catalog, &family.xml, &options, None)
            .map_err(|e| e.to_string())
    };
    let mut run = session()?;
    let model = run.data().model();
    let (nu, dt) = (model.ffi().nu as usize, model.opt().timestep);
    // Reserved for the longest run the options allow, so recording costs no allocation.
    let most = ((options.phase_timeout * run.phase_count() as f64 + 1.0) / dt).ceil() as usize;
    let mut commands: Vec<f64> = Vec::with_capacity(most * nu);
    let started = std::time::Instant::now();
    loop {
        let stepped = run.step().map_err(|e| e.to_string())?;
        if stepped.ended.is_some() {
            break;
        }
        commands.extend_from_slice(run.data().ctrl());
    }
    let stepping_s = started.elapsed().as_secs_f64();
    let (report, _) = run.finish().map_err(|e| e.to_string())?;
    let bare_s = bare(&mut session()?, &commands, nu);
    // MuJoCo's timers come from a third pass: timing its stages costs it about thirty clock
    // reads a step, which would slow both timed passes.
    let mujoco = profiled(&mut session()?, &commands, nu);
    let steps = (commands.len() / nu.max(1)) as u64;
    let t = report.timing;
    // One run is one pair; `median_run` puts every timed run's pair in its report.
    let overhead = stepping_s / bare_s - 1.0;
    Ok(SimBench {
        collision: match collision {
            Collision::Primitives => "primitives",
            Collision::Meshes => "meshes",
        },
        timestep_s: dt,
        simulated_s: report.duration,
        wall_s: t.total,
        real_time_factor: report.duration / t.total,
        physics: t.physics / t.total,
        control: t.control / t.total,
        logging: t.logging / t.total,
        other: 1.0 - (t.physics + t.control + t.logging) / t.total,
        success: report.success,
        steps,
        stepping_s,
        bare_s,
        bare_real_time_factor: report.duration / bare_s,
        overhead,
        physics_over_bare: t.physics / bare_s - 1.0,
        overheads: vec![overhead],
        median_overhead: overhead,
        mujoco,
    })
}

/// Steps `session`'s physics alone from its start state, each step with the next of the
/// recorded `commands` (`nu` per step) in `ctrl`, calling `after` once a step is taken; the
/// session itself is not stepped.
fn replay(
    session: &mut sim::session::Session<'_>,
    commands: &[f64],
    nu: usize,
    mut after: impl FnMut(&sim::session::Session<'_>),
) {
    for command in commands.chunks_exact(nu.max(1)) {
        let data = session.data_mut();
        data.ctrl_mut().copy_from_slice(command);
        data.step();
        after(session);
    }
}

/// Wall time of the bare replay: `mj_step`s and the commands, nothing else in the loop.
fn bare(session: &mut sim::session::Session<'_>, commands: &[f64], nu: usize) -> f64 {
    let started = std::time::Instant::now();
    replay(session, commands, nu, |_| {});
    started.elapsed().as_secs_f64()
}

/// MuJoCo's profile of the same replay under its time callback, with the contacts and
/// solver iterations of each step.
fn profiled(
    session: &mut sim::session::Session<'_>,
    commands: &[f64],
    nu: usize,
) -> sim::timers::Profile {
    let _profiling = sim::timers::Profiling::start();
    let before = sim::timers::Profile::since(session.data(), &Default::default(), (0, 0, 0));
    let (mut contacts, mut iterations, mut steps) = (0u64, 0u64, 0u64);
    replay(session, commands, nu, |s| {
        let data = s.data();
        let islands = data.ffi().nisland.max(1) as usize;
        contacts += data.ncon() as u64;
        iterations += data.solver_niter()[..islands].iter().sum::<i32>() as u64;
        steps += 1;
    });
    sim::timers::Profile::since(session.data(), &before, (contacts, iterations, steps))
}
