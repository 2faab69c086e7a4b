//! What the robot moves in each phase of a topology: its own links, the objects it holds and
//! the bodies it grips. An object is held from the phase where a relation that captures its
//! reference from its subject (a kept grasp, `capture R = S`) makes it ride with a link, until
//! the gripper opens; a body is gripped while a relation that captures its subject from its
//! reference (a grasp on a handle, `capture S = R`) is active. A continuous relation none of
//! whose operands is moved in its phase can only wait: nothing the controller commands changes
//! its residual, so the phase would stall.

use std::collections::{BTreeMap, BTreeSet};

use relations::Capture;

use crate::catalog::{Capability, Catalog, EntityKind};
use crate::diagnostic::Diagnostic;
use crate::topology::GripperCommand;
use crate::typed::{TypedAction, TypedTopology};

/// The diagnostic code of a relation nothing moves: a warning for a description, a refusal
/// for a topology about to run.
pub const NOTHING_MOVES: &str = "nothing-moves";

/// What the robot moves, phase by phase (catalog names).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Carry {
    /// Per phase: the objects held and the bodies gripped during it.
    pub phases: Vec<BTreeSet<String>>,
    /// Per phase: robot link → the body it grips during it.
    pub grips: Vec<BTreeMap<String, String>>,
    /// The robot's own links.
    pub links: BTreeSet<String>,
    /// The objects still held once the last phase is over.
    pub held_at_end: BTreeSet<String>,
}

/// A continuous relation that nothing the robot moves takes part in.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Idle {
    /// Phase index.
    pub phase: usize,
    /// Position of the relation in the phase's `active` list as written.
    pub slot: usize,
    /// Relation index.
    pub relation: usize,
}

impl Carry {
    /// The analysis of a validated topology.
    pub fn of(typed: &TypedTopology, catalog: &Catalog) -> Carry {
        let links = catalog
            .entities
            .iter()
            .filter(|(_, e)| e.kind == EntityKind::RobotLink)
            .map(|(name, _)| name.clone())
            .collect();
        let mut held: BTreeSet<String> = BTreeSet::new();
        let mut phases = Vec::with_capacity(typed.phases.len());
        let mut grips = Vec::with_capacity(typed.phases.len());
        for (_, active) in &typed.phases {
            let relations = active.iter().map(|&i| &typed.relations[i]);
            if relations
                .clone()
                .any(|r| matches!(r.action, TypedAction::Gripper(GripperCommand::Open)))
            {
                held.clear();
            }
            let mut gripped = BTreeMap::new();
            for r in relations {
                match (r.behaviour().map(|b| b.capture), &r.subject, &r.reference) {
                    (Some(Capture::ReferenceFromSubject), Some(s), _) => {
                        held.insert(s.catalog.clone());
                    }
                    (Some(Capture::SubjectFromReference), Some(s), Some(t)) => {
                        gripped.insert(s.catalog.clone(), t.catalog.clone());
                    }
                    _ => {}
                }
            }
            phases.push(held.iter().chain(gripped.values()).cloned().collect());
            grips.push(gripped);
        }
        Carry {
            phases,
            grips,
            links,
            held_at_end: held,
        }
    }

    /// The body robot link `link` grips in phase `phase`, if any.
    pub fn grip(&self, phase: usize, link: &str) -> Option<&str> {
        self.grips.get(phase)?.get(link).map(String::as_str)
    }

    /// Whether the robot moves catalog entity `entity` in phase `phase`.
    pub fn moves(&self, phase: usize, entity: &str) -> bool {
        self.links.contains(entity) || self.phases.get(phase).is_some_and(|m| m.contains(entity))
    }

    /// Every continuous relation, in every phase it is active in, none of whose operands the
    /// robot moves in that phase.
    pub fn idle(&self, typed: &TypedTopology) -> Vec<Idle> {
        let mut out = Vec::new();
        for (k, (_, active)) in typed.phases.iter().enumerate() {
            for &i in active {
                let r = &typed.relations[i];
                if !matches!(r.action, TypedAction::Continuous { .. }) {
                    continue;
                }
                let operands = [&r.subject, &r.reference];
                if operands
                    .iter()
                    .flat_map(|o| o.as_ref())
                    .any(|b| self.moves(k, &b.catalog))
                {
                    continue;
                }
                let slot = typed
                    .topology
                    .phases
                    .get(k)
                    .and_then(|p| p.active.iter().position(|id| *id == r.id))
                    .unwrap_or(0);
                out.push(Idle {
                    phase: k,
                    slot,
                    relation: i,
                });
            }
        }
        out
    }
}

impl Idle {
    /// The finding, with a pointer to the relation's place in its phase and a way out.
    pub fn diagnostic(&self, typed: &TypedTopology, catalog: &Catalog) -> Diagnostic {
        let r = &typed.relations[self.relation];
        let phase = &typed.phases[self.phase].0;
        let operands: Vec<&crate::typed::ResolvedBinding> =
            [&r.subject, &r.reference].into_iter().flatten().collect();
        let names: Vec<String> = operands.iter().map(|b| format!("`{}`", b.entity)).collect();
        let graspable = operands.iter().find(|b| {
            catalog
                .entities
                .get(&b.catalog)
                .is_some_and(|e| e.capabilities.contains(&Capability::Graspable))
        });
        let hint = match graspable {
            Some(b) => format!(
                "grasp `{}` first: close the gripper on it and keep it with \
                 MAINTAIN_RELATIVE_POSE in phase `{phase}`",
                b.entity
            ),
            None => "relate a robot link, or an object the robot holds, in this phase".into(),
        };
        Diagnostic::warning(
            NOTHING_MOVES,
            format!("/phases/{}/active/{}", self.phase, self.slot),
            format!(
                "nothing moves {} in phase `{phase}`: relation `{}` cannot be driven, and \
                 the phase would wait for it",
                names.join(" or "),
                r.id
            ),
        )
        .hint(hint)
    }
}
