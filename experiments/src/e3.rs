//! The paper's E3: prompt-conditioned relation selection in nut insertion. Two topologies for
//! the same scene — N0 for "Insert the nut onto the peg" (release after entry alignment) and N1
//! for the detailed prompt (held, straight insertion with seat alignment and seated contact,
//! release afterwards) — run with the same compiler and registry, and are compared by their
//! relation sets, phase boundaries, release times and where the nut ends up.

use std::path::Path;

use serde::Serialize;

use crate::reuse::load_topology;
use sim::measure::seating;
use sim::observer::Track;
use sim::session::{RunOptions, Timestep, run_tracked};

/// One prompt and the topology written for it.
#[derive(Clone, Copy, Debug)]
pub struct Variant {
    /// N0 or N1.
    pub name: &'static str,
    /// The instruction.
    pub prompt: &'static str,
    /// Topology file, relative to the repository.
    pub topology: &'static str,
}

/// The scene both variants run in.
pub const SCENE: &str = "nut_insertion";

/// The paper's two prompts.
pub const VARIANTS: [Variant; 2] = [
    Variant {
        name: "N0",
        prompt: "Insert the nut onto the peg",
        topology: "examples/nut_insertion_n0.topology.json",
    },
    Variant {
        name: "N1",
        prompt: "While holding the nut, align it with the peg, insert it straight downward, and release it after it is fully seated",
        topology: "examples/nut_insertion.topology.json",
    },
];

/// One phase of one execution.
#[derive(Clone, Debug, Serialize)]
pub struct Phase {
    /// Name.
    pub name: String,
    /// Relations it activates.
    pub active: Vec<String>,
    /// Start (s).
    pub start: f64,
    /// End (s), if it ended.
    pub end: Option<f64>,
}

/// One variant's execution.
#[derive(Clone, Debug, Serialize)]
pub struct Execution {
    /// N0 or N1.
    pub name: String,
    /// The instruction.
    pub prompt: String,
    /// Topology file.
    pub topology: String,
    /// Continuous relations and events, with the form each compiled to.
    pub relations: Vec<(String, String)>,
    /// Phases with their boundaries.
    pub phases: Vec<Phase>,
    /// The phase after which the gripper released, and when the release was issued and
    /// acknowledged (s).
    pub release: Option<(String, f64, Option<f64>)>,
    /// Height of the nut's bottom centre above the seat when released, and at the end (mm).
    pub height_at_release: f64,
    /// See `height_at_release`.
    pub final_height: f64,
    /// Tilt of the bore axis from the peg axis at the end (deg).
    pub final_tilt: f64,
    /// Every phase completed (the controller's view).
    pub completed: bool,
    /// The run's verdict: what the topology asked, verified in the world.
    pub success: bool,
    /// Why not, when it failed.
    pub reasons: Vec<String>,
    /// Why it could not run.
    pub error: Option<String>,
}

/// The comparison.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// Seed (both runs).
    pub seed: u64,
    /// N0 and N1.
    pub executions: Vec<Execution>,
    /// Relations N1 has and N0 lacks.
    pub only_in_n1: Vec<String>,
    /// Relations N0 has and N1 lacks.
    pub only_in_n0: Vec<String>,
}

/// The nut's (height above the seat, tilt from the peg axis) at sample `i`.
fn height(catalog: &semantics::catalog::Catalog, track: &Track, i: usize) -> (f64, f64) {
    seating(
        catalog,
        track,
        ("nut", "bottom_center", "bore_axis"),
        ("peg_base", "peg_axis", "seat"),
        i,
    )
    .map_or((f64::NAN, f64::NAN), |s| (s.height, s.tilt))
}

fn execute(
    root: &Path,
    v: &Variant,
    seed: u64,
    (timestep, robot): (Timestep, &str),
    out: Option<&Path>,
) -> Result<Execution, String> {
    let family = load_topology(root, (SCENE, robot), v.topology)?;
    let options = RunOptions {
        seed,
        video: out.is_some(),
        timestep,
        robot: robot.to_string(),
        ..Default::default()
    };
    let dir = out.map(|o| o.join(v.name));
    let (report, track) = run_tracked(
        &family.typed,
        &family.catalog,
        &family.xml,
        &options,
        dir.as_deref(),
    )
    .map_err(|e| e.to_string())?;
    let typed = &family.typed;
    let relations = typed
        .relations
        .iter()
        .map(|r| {
            let form = match &r.action {
                semantics::validate::TypedAction::Continuous { registration, .. } => {
                    registration.form.info().name.to_string()
                }
                semantics::validate::TypedAction::Gripper(c) => {
                    format!("gripper {c:?}").to_lowercase()
                }
                semantics::validate::TypedAction::AvoidCollision => "collision leaves".into(),
            };
            (r.id.clone(), form)
        })
        .collect();
    let phases: Vec<Phase> = typed
        .phases
        .iter()
        .zip(&report.phases)
        .map(|((name, active), p)| Phase {
            name: name.clone(),
            active: active
                .iter()
                .map(|&i| typed.relations[i].id.clone())
                .collect(),
            start: p.start,
            end: p.end,
        })
        .collect();
    // The release: the last open command, and the phase before the one that issued it.
    let release = report
        .events
        .iter()
        .rev()
        .find(|e| e.command == "open" && e.issued > 0.0)
        .map(|e| {
            let before = phases
                .iter()
                .rev()
                .find(|p| p.end.is_some_and(|end| end <= e.issued + 1e-9))
                .map(|p| p.name.clone())
                .unwrap_or_default();
            (before, e.issued, e.acknowledged)
        });
    let at_release = release
        .as_ref()
        .and_then(|(_, t, _)| track.sample_from(*t))
        .map_or(f64::NAN, |i| height(&family.catalog, &track, i).0);
    let (final_height, final_tilt) = track
        .time
        .len()
        .checked_sub(1)
        .map_or((f64::NAN, f64::NAN), |i| height(&family.catalog, &track, i));
    Ok(Execution {
        name: v.name.into(),
        prompt: v.prompt.into(),
        topology: v.topology.into(),
        relations,
        phases,
        release,
        height_at_release: at_release,
        final_height,
        final_tilt,
        completed: report.completed,
        success: report.success,
        reasons: report.verdict.reasons.clone(),
        error: None,
    })
}

/// Runs N0 and N1 for one seed at one physics step on one robot (in parallel on the rayon
/// pool); `out` gets each run's report and video under `out/N0`, `out/N1`.
pub fn compare(
    root: &Path,
    seed: u64,
    (timestep, robot): (Timestep, &str),
    out: Option<&Path>,
) -> Comparison {
    use rayon::prelude::*;
    let executions: Vec<Execution> = VARIANTS
        .par_iter()
        .map(|v| {
            execute(root, v, seed, (timestep, robot), out).unwrap_or_else(|error| Execution {
                name: v.name.into(),
                prompt: v.prompt.into(),
                topology: v.topology.into(),
                relations: Vec::new(),
                phases: Vec::new(),
                release: None,
                height_at_release: f64::NAN,
                final_height: f64::NAN,
                final_tilt: f64::NAN,
                completed: false,
                success: false,
                reasons: Vec::new(),
                error: Some(error),
            })
        })
        .collect();
    let ids =
        |e: &Execution| -> Vec<String> { e.relations.iter().map(|(id, _)| id.clone()).collect() };
    let (n0, n1) = (ids(&executions[0]), ids(&executions[1]));
    Comparison {
        seed,
        only_in_n1: n1.iter().filter(|r| !n0.contains(r)).cloned().collect(),
        only_in_n0: n0.iter().filter(|r| !n1.contains(r)).cloned().collect(),
        executions,
    }
}
