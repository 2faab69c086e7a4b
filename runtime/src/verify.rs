//! Relations verified in the world: each continuous relation's registered completion
//! predicate evaluated on the simulator's true poses — every operand on its own body, not on
//! the hand that the controller assumes carries it — at the end of the phase that last asks for
//! it, and the relations the task leaves in place evaluated again once the scene is at rest.
//!
//! Which relations are verified again at rest (the rule `docs/verdict.md` states):
//! - its type lasts (the vocabulary's `lasting`: alignments, directions, contacts and states;
//!   not approaches, paths, clearances or kept relative poses), and its form captures nothing
//!   (a grasp ends with its release);
//! - nothing moves its operands after its last phase: no later phase holds or grips them, and
//!   the robot does not still hold them when the task ends;
//! - an operand on the robot itself is carried over onto the body the robot grips in that
//!   phase, where it was when the phase ended (the door the hand let go of); a relation with a
//!   robot operand and nothing gripped is the robot's own and ends with the task.

use nalgebra::Isometry3;
use relations::{Capture, Cmp, Sense};
use serde::Serialize;

use crate::ground::{Carried, GroundError, GroundedRelation, Observation, place};
use semantics::carry::Carry;
use semantics::catalog::{Catalog, Play};
use semantics::validate::{TypedAction, TypedTopology};

/// When a relation was verified.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Moment {
    /// When the named phase ended.
    PhaseEnd(String),
    /// Once the arm held still and the scene came to rest after the last phase.
    AtRest,
}

impl std::fmt::Display for Moment {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Moment::PhaseEnd(p) => write!(f, "the end of `{p}`"),
            Moment::AtRest => f.write_str("rest"),
        }
    }
}

/// One clause of a predicate, measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ClauseCheck {
    /// The clause as the form writes it.
    pub clause: &'static str,
    /// The measured value in `unit`.
    pub value: f64,
    /// The comparison (`<`, `≤`, `>`, `≥`).
    pub cmp: &'static str,
    /// The tolerance in `unit`.
    pub bound: f64,
    /// The play of the operands' fits allowed on top of the tolerance at rest, in `unit`.
    pub play: f64,
    /// `mm`, `deg` or empty.
    pub unit: &'static str,
    /// Whether it holds.
    pub holds: bool,
}

/// One relation verified at one moment.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Check {
    /// Relation id.
    pub relation: String,
    /// Its type (`ALIGN_AFFORDANCES`).
    pub relation_type: &'static str,
    /// The form it compiled to.
    pub form: &'static str,
    /// Its operands as written (`nut.bore_axis → peg.peg_axis`).
    pub operands: String,
    /// When.
    pub at: Moment,
    /// Simulated time (s).
    pub time: f64,
    /// Each clause of the predicate.
    pub clauses: Vec<ClauseCheck>,
    /// Whether the predicate holds.
    pub holds: bool,
    /// Why it could not be evaluated, if it could not.
    pub error: Option<String>,
}

impl Check {
    /// One line: what, where, each clause's value against its tolerance.
    pub fn line(&self) -> String {
        let clauses = match &self.error {
            Some(e) => e.clone(),
            None => clauses_line(&self.clauses),
        };
        format!(
            "`{}` {} ({}) at {}: {}",
            self.relation, self.relation_type, self.operands, self.at, clauses
        )
    }
}

fn fmt_bound(v: f64, unit: &str) -> String {
    let text = format!("{v:.3}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if unit.is_empty() {
        text.to_string()
    } else {
        format!("{text} {unit}")
    }
}

/// A relation that will be verified at rest, with its operands as they will be evaluated.
#[derive(Clone, Debug)]
struct AtRest {
    relation: usize,
    grounded: GroundedRelation,
    /// The play of the operands' fits.
    play: Play,
}

/// Why a relation of the final phases is not verified at rest.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct NotAtRest {
    /// Relation id.
    pub relation: String,
    /// Why.
    pub reason: String,
}

/// Verifies a run's relations as its phases end and once the scene is at rest.
#[derive(Clone, Debug)]
pub struct Verifier<'a> {
    typed: &'a TypedTopology,
    catalog: &'a Catalog,
    carry: Carry,
    /// Per relation: the last phase it is active in, if any.
    last_phase: Vec<Option<usize>>,
    at_rest: Vec<AtRest>,
    /// Every check made, in order.
    pub checks: Vec<Check>,
    /// Lasting relations left out at rest, and why.
    pub not_at_rest: Vec<NotAtRest>,
}

impl<'a> Verifier<'a> {
    /// A verifier for a validated topology in its scene.
    pub fn new(typed: &'a TypedTopology, catalog: &'a Catalog) -> Verifier<'a> {
        let mut last_phase = vec![None; typed.relations.len()];
        for (k, (_, active)) in typed.phases.iter().enumerate() {
            for &i in active {
                last_phase[i] = Some(k);
            }
        }
        Verifier {
            typed,
            catalog,
            carry: Carry::of(typed, catalog),
            last_phase,
            at_rest: Vec::new(),
            checks: Vec::new(),
            not_at_rest: Vec::new(),
        }
    }

    /// At the end of phase `phase` (completed or not): verifies each relation of `grounded`
    /// that the next phase no longer asks for, or every one when the run stops here, and
    /// sets aside those to verify again at rest.
    pub fn phase_end<'g>(
        &mut self,
        phase: usize,
        stopped: bool,
        time: f64,
        grounded: impl IntoIterator<Item = (usize, &'g GroundedRelation)>,
        obs: &impl Observation,
    ) {
        let (typed, catalog) = (self.typed, self.catalog);
        let name = &typed.phases[phase].0;
        let next = typed.phases.get(phase + 1).map(|(_, a)| a);
        for (i, g) in grounded {
            let continues = next.is_some_and(|a| a.contains(&i)) && !stopped;
            if continues {
                continue;
            }
            let world = in_world(g, typed, i, catalog, obs);
            // A phase run again after a regression verifies its relations again; the later
            // verification is the one that counts.
            let id = &typed.relations[i].id;
            self.checks.retain(|c| &c.relation != id);
            self.at_rest.retain(|r| r.relation != i);
            self.not_at_rest.retain(|n| &n.relation != id);
            let check = match &world {
                Ok(w) => check(
                    typed,
                    i,
                    w,
                    (Moment::PhaseEnd(name.clone()), time),
                    Play::default(),
                    obs,
                ),
                Err(e) => failed(typed, i, Moment::PhaseEnd(name.clone()), time, e),
            };
            self.checks.push(check);
            if stopped || self.last_phase[i] != Some(phase) {
                continue;
            }
            match world.map(|w| self.lasting(phase, i, w, obs)) {
                Ok(Ok(grounded)) => self.at_rest.push(AtRest {
                    relation: i,
                    grounded,
                    play: play(typed, i, catalog),
                }),
                Ok(Err(Some(reason))) => self.not_at_rest.push(NotAtRest {
                    relation: typed.relations[i].id.clone(),
                    reason,
                }),
                Ok(Err(None)) | Err(_) => {}
            }
        }
    }

    /// Verifies again, on the scene at rest, the relations the task leaves in place.
    pub fn at_rest(&mut self, time: f64, obs: &impl Observation) {
        let typed = self.typed;
        for r in std::mem::take(&mut self.at_rest) {
            let at = (Moment::AtRest, time);
            self.checks
                .push(check(typed, r.relation, &r.grounded, at, r.play, obs));
        }
    }

    /// The relation as it is verified at rest, or why it is not: `Err(None)` for relations
    /// whose type does not last (not worth a line in a report).
    fn lasting(
        &self,
        phase: usize,
        i: usize,
        mut world: GroundedRelation,
        obs: &impl Observation,
    ) -> Result<GroundedRelation, Option<String>> {
        let (typed, catalog) = (self.typed, self.catalog);
        let r = &typed.relations[i];
        if !r.relation.spec().lasting {
            return Err(None);
        }
        if r.behaviour().is_some_and(|b| b.capture != Capture::Nothing) {
            return Err(Some("a grasp, which ends with its release".into()));
        }
        for (is_subject, binding) in [(true, &r.subject), (false, &r.reference)] {
            let Some(b) = binding else { continue };
            let entity = if self.carry.links.contains(&b.catalog) {
                let Some(gripped) = self.carry.grip(phase, &b.catalog).map(str::to_string) else {
                    return Err(Some(format!(
                        "it relates the robot's `{}`, which grips nothing when `{}` ends",
                        b.entity, typed.phases[phase].0
                    )));
                };
                let operand = if is_subject {
                    &mut world.subject
                } else {
                    &mut world.reference
                };
                *operand =
                    onto(operand, &gripped, catalog, obs).map_err(|e| Some(e.to_string()))?;
                gripped
            } else {
                b.catalog.clone()
            };
            if let Some(later) =
                (phase + 1..typed.phases.len()).find(|&k| self.carry.moves(k, &entity))
            {
                return Err(Some(format!(
                    "the robot moves `{entity}` again in `{}`",
                    typed.phases[later].0
                )));
            }
            if self.carry.held_at_end.contains(&entity) {
                return Err(Some(format!("the robot still holds `{entity}` at the end")));
            }
        }
        Ok(world)
    }
}

/// The grounded relation with every operand on its own body as the catalog places it, except
/// what its form captured at activation: the true state rather than the controller's model.
fn in_world(
    g: &GroundedRelation,
    typed: &TypedTopology,
    i: usize,
    catalog: &Catalog,
    obs: &impl Observation,
) -> Result<GroundedRelation, GroundError> {
    let r = &typed.relations[i];
    let capture = r.behaviour().map(|b| b.capture).unwrap_or_default();
    let mut world = g.clone();
    if let (Some(s), true) = (&r.subject, capture != Capture::SubjectFromReference) {
        world.subject = place(s, catalog, obs)?;
    }
    if let (Some(t), true) = (&r.reference, capture != Capture::ReferenceFromSubject) {
        world.reference = place(t, catalog, obs)?;
    }
    Ok(world)
}

/// An operand moved onto another entity's body, where it is now.
fn onto(
    operand: &Carried,
    entity: &str,
    catalog: &Catalog,
    obs: &impl Observation,
) -> Result<Carried, GroundError> {
    let body = catalog
        .entities
        .get(entity)
        .and_then(|e| e.body.clone())
        .ok_or_else(|| GroundError::Operand(entity.into(), "has no body".into()))?;
    let pose: Isometry3<f64> = obs
        .pose(&body)
        .ok_or_else(|| GroundError::Unobserved(body.clone()))?;
    Ok(Carried {
        local: operand.world(obs)?.transformed(&pose.inverse()),
        body: Some(body),
    })
}

fn header(typed: &TypedTopology, i: usize, at: Moment, time: f64) -> Check {
    let r = &typed.relations[i];
    let form = match &r.action {
        TypedAction::Continuous { registration, .. } => registration.form.info().name,
        _ => "",
    };
    Check {
        relation: r.id.clone(),
        relation_type: r.relation.name(),
        form,
        operands: match (&r.subject, &r.reference) {
            (Some(s), Some(t)) => format!("{} → {}", s.describe(), t.describe()),
            _ => String::new(),
        },
        at,
        time,
        clauses: Vec::new(),
        holds: false,
        error: None,
    }
}

fn failed(typed: &TypedTopology, i: usize, at: Moment, time: f64, e: &GroundError) -> Check {
    Check {
        error: Some(e.to_string()),
        ..header(typed, i, at, time)
    }
}

/// The play the catalog declares for a relation's operand features, together.
fn play(typed: &TypedTopology, i: usize, catalog: &Catalog) -> Play {
    let r = &typed.relations[i];
    [&r.subject, &r.reference]
        .into_iter()
        .flatten()
        .filter_map(|b| Some(catalog.entities.get(&b.catalog)?.play(b.feature.as_deref())))
        .fold(Play::default(), |a, b| a + b)
}

/// The relation's registered predicate, clause by clause, on the observed poses; `play`
/// widens each length or angle tolerance that bounds from above.
fn check(
    typed: &TypedTopology,
    i: usize,
    g: &GroundedRelation,
    (at, time): (Moment, f64),
    play: Play,
    obs: &impl Observation,
) -> Check {
    let mut out = header(typed, i, at, time);
    let value = match g.evaluate(obs) {
        Ok(e) => e,
        Err(e) => {
            out.error = Some(e.to_string());
            return out;
        }
    };
    match clauses(g, value.value(), play) {
        Ok(c) => out.clauses = c,
        Err(e) => {
            out.error = Some(e);
            return out;
        }
    }
    out.holds = out.clauses.iter().all(|c| c.holds);
    out
}

/// The form's completion predicate for the sense the relation is registered with.
fn registered_predicate(g: &GroundedRelation) -> Option<&'static relations::PredicateSpec> {
    let sense: Sense = g.registration.sense;
    g.registration
        .form
        .info()
        .predicates
        .iter()
        .find(|p| p.sense == sense)
}

/// The relation's registered predicate for its sense, clause by clause, on the form's output
/// `x`, in the units a person reads (mm, deg); `play` widens each length or angle tolerance
/// that bounds from above.
pub fn clauses(g: &GroundedRelation, x: &[f64], play: Play) -> Result<Vec<ClauseCheck>, String> {
    let predicate = registered_predicate(g).ok_or_else(|| {
        format!(
            "the form has no predicate for {}",
            g.registration.sense.name()
        )
    })?;
    Ok(predicate
        .clauses
        .iter()
        .map(|c| {
            let (scale, unit) = match c.quantity {
                "length" => (1e3, "mm"),
                "angle" => (180.0 / std::f64::consts::PI, "deg"),
                _ => (1.0, ""),
            };
            let bounded_above = matches!(c.cmp, Cmp::Lt | Cmp::Le);
            let play = match c.quantity {
                "length" if bounded_above => play.length,
                "angle" if bounded_above => play.angle,
                _ => 0.0,
            };
            let (value, bound) = (c.measure(x), c.bound(&g.params));
            let holds = x.iter().all(|v| v.is_finite()) && c.cmp.holds(value, bound + play);
            ClauseCheck {
                clause: c.text,
                value: value * scale,
                cmp: c.cmp.symbol(),
                bound: bound * scale,
                play: play * scale,
                unit,
                holds,
            }
        })
        .collect())
}

/// Whether the relation's registered predicate holds on output `x` with `margin` to spare
/// on every length and angle clause: an upper bound is lowered by it, a lower bound raised.
/// A controller that perceives its operands through an estimate asks this, with the
/// estimate's uncertainty as the margin, before it calls a relation achieved. It allocates
/// nothing; a form without a predicate for the relation's sense never holds.
pub fn holds_with_margin(g: &GroundedRelation, x: &[f64], margin: Play) -> bool {
    let Some(predicate) = registered_predicate(g) else {
        return false;
    };
    x.iter().all(|v| v.is_finite())
        && predicate.clauses.iter().all(|c| {
            let m = match c.quantity {
                "length" => margin.length,
                "angle" => margin.angle,
                _ => 0.0,
            };
            let m = if matches!(c.cmp, Cmp::Lt | Cmp::Le) {
                -m
            } else {
                m
            };
            c.cmp.holds(c.measure(x), c.bound(&g.params) + m)
        })
}

/// Clauses as a person reads them: `9.612 mm ✗ < 1 mm, 0.4 deg < 0.5 deg`.
pub fn clauses_line(clauses: &[ClauseCheck]) -> String {
    clauses
        .iter()
        .map(|c| {
            format!(
                "{:.3} {}{} {} {}{}",
                c.value,
                c.unit,
                if c.holds { "" } else { " ✗" },
                c.cmp,
                fmt_bound(c.bound, c.unit),
                if c.play > 0.0 {
                    format!(" + {} play", fmt_bound(c.play, c.unit))
                } else {
                    String::new()
                }
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}
