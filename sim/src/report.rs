//! What a run reports: the phases as the controller saw them, gripper events, the relations
//! verified on the simulator's true state, the scene's measures and the verdict, written as
//! `report.json` and rendered as text.

use std::collections::BTreeMap;

use runtime::executor::FailureReport;
use runtime::safety::Interventions;
use serde::Serialize;

use crate::measure::Criterion;
use crate::settle::Rest;
use crate::verdict::Verdict;

/// One phase in the report.
#[derive(Clone, Debug, Serialize)]
pub struct PhaseReport {
    /// Name.
    pub name: String,
    /// Start time (s).
    pub start: f64,
    /// End time (s); absent if it never ended.
    pub end: Option<f64>,
    /// Whether its guard held.
    pub completed: bool,
    /// Final residual of each active continuous relation.
    pub residuals: BTreeMap<String, Vec<f64>>,
}

/// What one fault did, for the report.
#[derive(Clone, Debug, Serialize)]
pub struct FaultReport {
    /// The fault, as its spec.
    pub fault: crate::fault_spec::Fault,
    /// When it acted (s); empty when it never did (its phase was not reached).
    pub times: Vec<f64>,
    /// How: a direction, the values changed.
    pub detail: String,
}

/// A regression: a relation an earlier phase established was lost, and the executor went
/// back to the phase that re-establishes it.
#[derive(Clone, Debug, Serialize)]
pub struct Regression {
    /// When (s).
    pub time: f64,
    /// The phase left.
    pub from: String,
    /// The phase gone back to.
    pub to: String,
    /// The relations lost, by id, with their residual norms.
    pub lost: Vec<(String, f64)>,
}

impl Regression {
    /// One line: when, from where to where, what was lost.
    pub fn line(&self) -> String {
        let lost: Vec<String> = self
            .lost
            .iter()
            .map(|(id, norm)| format!("`{id}` (|x| = {norm:.3})"))
            .collect();
        format!(
            "regression at {:.3} s: {} lost in `{}`, back to `{}`",
            self.time,
            lost.join(", "),
            self.from,
            self.to
        )
    }
}

impl FaultReport {
    /// One line: the spec, when it acted, how.
    pub fn line(&self) -> String {
        let when = match self.times.first() {
            Some(t) => format!("at {t:.3} s"),
            None if matches!(
                self.fault,
                crate::fault_spec::Fault::Mass { .. }
                    | crate::fault_spec::Fault::Friction { .. }
                    | crate::fault_spec::Fault::Noise { .. }
                    | crate::fault_spec::Fault::Table { .. }
            ) =>
            {
                "throughout".into()
            }
            None => "never acted".into(),
        };
        format!("{} {when}: {}", self.fault, self.detail)
    }
}

/// One event in the report.
#[derive(Clone, Debug, Serialize)]
pub struct EventReport {
    /// Relation id.
    pub id: String,
    /// `open` or `close`.
    pub command: String,
    /// When it was issued (s).
    pub issued: f64,
    /// When it was acknowledged (s).
    pub acknowledged: Option<f64>,
    /// Finger opening at acknowledgment (m, both fingers).
    pub width: Option<f64>,
}

/// The run report.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Scene name.
    pub scene: String,
    /// The robot's description name.
    pub robot: String,
    /// Seed.
    pub seed: u64,
    /// The physics step and control period it ran at (s).
    pub timestep: f64,
    /// The verdict: every phase completed, every relation verified in the world held, the
    /// scene came to rest and every scene measure holds.
    pub success: bool,
    /// Why, in words.
    pub verdict: Verdict,
    /// Every phase completed (the controller's view).
    pub completed: bool,
    /// Why it ended early.
    pub failure: Option<FailureReport>,
    /// The same in the user's terms: each unmet relation by id with its clauses in units,
    /// and the relations that pull against each other.
    pub stall: Option<crate::stall::Stall>,
    /// Phases, in the order they ran (a regression runs some again).
    pub phases: Vec<PhaseReport>,
    /// The faults applied and what they did.
    pub faults: Vec<FaultReport>,
    /// Every regression, in order.
    pub regressions: Vec<Regression>,
    /// Gripper events.
    pub events: Vec<EventReport>,
    /// Safety-layer interventions summed over the run.
    pub interventions: Interventions,
    /// Final object poses: position and quaternion (w, x, y, z).
    pub final_poses: BTreeMap<String, [f64; 7]>,
    /// Simulated time (s).
    pub duration: f64,
    /// Colour of each relation in `residuals.png`.
    pub plot_legend: BTreeMap<String, String>,
    /// The video: frames written, or why there is none.
    pub video: VideoReport,
    /// Wall-clock seconds spent in each part of the loop.
    pub timing: Timing,
    /// Relations verified on the simulator's true state, as phases ended and at rest.
    pub verified: Vec<runtime::verify::Check>,
    /// Lasting relations not verified at rest, and why.
    pub not_verified_at_rest: Vec<runtime::verify::NotAtRest>,
    /// How the scene came to rest after the last phase (absent when the phases did not finish).
    pub rest: Option<Rest>,
    /// The scene's declared measures.
    pub measures: Vec<Criterion>,
    /// (time, cosine) of the lock's and the probed relation's natural-form forces.
    pub probe: Vec<[f64; 2]>,
    /// Each held object as the arm weighed it, in the order they were let go.
    pub loads: Vec<LoadEstimate>,
    /// The supports found away from where the scene file says, before anything moved.
    pub supports: Vec<SupportFound>,
    /// A real-time loop's account of itself, when the run drove a robot ([`crate::plant`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot_loop: Option<crate::plant::LoopReport>,
}

/// Wall-clock time of a run by part (s).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Timing {
    /// `mj_step`.
    pub physics: f64,
    /// Observation, composition, safety layer and computed torque.
    pub control: f64,
    /// Trace recording, markers and video frames.
    pub logging: f64,
    /// Everything, including grounding at phase changes.
    pub total: f64,
}

/// What became of `run.mp4`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct VideoReport {
    /// Its path, when written.
    pub path: Option<String>,
    /// Frames written.
    pub frames: u32,
    /// Why video is off, when it is.
    pub off: Option<String>,
}

/// A run's report as text, in three sections — the phase table (the controller's view), the
/// relations verified in the world, the scene's measures — and the verdict as the last line.
pub fn render(report: &Report, out: &std::path::Path) -> String {
    let mut lines = vec!["phases (the controller's view)".to_string()];
    for p in &report.phases {
        lines.push(format!(
            "  {:<12} {:>7.3} s → {:>9} {}",
            p.name,
            p.start,
            p.end.map_or("-".into(), |e| format!("{e:.3} s")),
            if p.completed {
                "complete"
            } else {
                "INCOMPLETE"
            }
        ));
    }
    if let Some(stall) = &report.stall {
        lines.push(format!("  {}", stall.line()));
    }
    for r in &report.regressions {
        lines.push(format!("  {}", r.line()));
    }
    if !report.faults.is_empty() {
        lines.push("faults".into());
        for f in &report.faults {
            lines.push(format!("  {}", f.line()));
        }
    }
    if !report.loads.is_empty() || !report.supports.is_empty() {
        lines.push("the world as the arm found it".into());
        for l in &report.loads {
            lines.push(format!("  {}", l.line()));
        }
        for s in &report.supports {
            lines.push(format!("  {}", s.line()));
        }
    }
    if let Some(l) = &report.robot_loop {
        lines.push("the robot's loop".into());
        lines.push(format!("  {l}"));
        lines.push(
            "relations verified on the robot's measured state (objects where the catalog places them, or where the hand carried them)"
                .into(),
        );
    } else {
        lines.push("relations verified in the world (true poses)".into());
    }
    for c in &report.verified {
        lines.push(format!(
            "  {} {}",
            if c.holds { "ok  " } else { "FAIL" },
            c.line()
        ));
    }
    for n in &report.not_verified_at_rest {
        lines.push(format!(
            "  not verified at rest: `{}`: {}",
            n.relation, n.reason
        ));
    }
    if let Some(r) = &report.rest {
        lines.push(match &r.moving {
            None => format!(
                "  the scene came to rest {:.2} s after the last phase",
                r.settled_after
            ),
            Some(m) => format!(
                "  the scene was still moving {:.2} s after the last phase: {m}",
                r.settled_after
            ),
        });
    }
    if !report.measures.is_empty() {
        lines.push("scene measures".into());
        for m in &report.measures {
            lines.push(format!(
                "  {} {}",
                if m.holds { "ok  " } else { "FAIL" },
                m.line()
            ));
        }
    }
    let clock = if report.robot_loop.is_some() {
        "on the robot"
    } else {
        "simulated"
    };
    lines.push(format!(
        "{} after {:.2} s {clock}; report in {}",
        report.verdict.line(),
        report.duration,
        out.display()
    ));
    lines.join("\n")
}

/// What the weighing found for one held object, as the report gives it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoadEstimate {
    /// Catalog entity.
    pub object: String,
    /// The controller model's mass (kg): what the catalog says.
    pub assumed_kg: f64,
    /// The estimated mass (kg).
    pub mass_kg: f64,
    /// The estimated centre of mass in the hand's frame (m).
    pub com_in_hand: [f64; 3],
    /// When the weighing began (simulated s).
    pub from: f64,
    /// How long it weighed before it converged (s), if it did.
    pub converged_after: Option<f64>,
    /// How long it weighed in all (s).
    pub weighed_for: f64,
}

impl LoadEstimate {
    /// One line: `red_block weighed 0.300 kg (the catalog says 0.100 kg), converged in 0.21 s`.
    pub fn line(&self) -> String {
        let converged = match self.converged_after {
            Some(t) => format!("converged in {t:.2} s"),
            None => format!("not converged in {:.2} s", self.weighed_for),
        };
        format!(
            "`{}` weighed {:.3} kg (the catalog says {:.3} kg) from {:.2} s, {converged}",
            self.object, self.mass_kg, self.assumed_kg, self.from
        )
    }
}

/// A support found away from where the scene file says.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SupportFound {
    /// Catalog entity of the fixture.
    pub fixture: String,
    /// How far along its plane's normal it was found from where it was believed (m).
    pub moved_m: f64,
    /// The objects resting on it that showed it.
    pub shown_by: Vec<String>,
    /// The fixtures standing on it in the scene file, believed moved with it.
    pub carrying: Vec<String>,
}

impl SupportFound {
    /// One line: `table found 10.0 mm higher than the scene file says, shown by sponge`.
    pub fn line(&self) -> String {
        let carrying = if self.carrying.is_empty() {
            String::new()
        } else {
            format!("; {} with it", self.carrying.join(", "))
        };
        format!(
            "`{}` found {:.1} mm {} than the scene file says, shown by {}{carrying}",
            self.fixture,
            self.moved_m.abs() * 1e3,
            if self.moved_m >= 0.0 {
                "higher"
            } else {
                "lower"
            },
            self.shown_by.join(", ")
        )
    }
}
