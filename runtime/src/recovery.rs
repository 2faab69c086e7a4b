//! Recovery from the topology alone: which relations each phase guards, and where the
//! executor goes back to when one of them is lost.
//!
//! A phase *guards* a continuous relation it holds when an earlier phase established it — the
//! relation was active through the end of the phase before, whose guard needed it complete —
//! or when its form captures at activation (`capture …;`: what it keeps was made by the
//! phases before it, such as a grasp). Such a relation failing beyond its completion predicate
//! means the world undid what those phases did: a dropped block, a lost contact.
//!
//! The executor then goes back to the first phase of the *chain* that establishes it. The
//! chain starts at the phase where the relation became active and extends backwards over
//! every phase that only issues events (a grasp, an opening) or that relates the relation's
//! moved entity — its subject's, or its reference's when the subject is the robot. For the
//! stacking topology a block dropped in `carry` loses `hold` (red rides with the hand),
//! active since `lift`; `grasp` issues only events and `approach` reaches for red, so the
//! executor goes back to `approach`: open, reach, grasp again.
//!
//! ```
//! use semantics::catalog::Catalog;
//! use runtime::recovery::Recovery;
//!
//! let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
//! let catalog = Catalog::load(&root.join("sim/scenes/stacking.catalog.json"), &robots::shipped("panda").expect("the shipped Panda")).unwrap();
//! let text = std::fs::read_to_string(root.join("examples/stacking.topology.json")).unwrap();
//! let typed = semantics::validate::validate_str(&text, &catalog).unwrap().typed.unwrap();
//! let recovery = Recovery::of(&typed, &catalog);
//! let hold = typed.relations.iter().position(|r| r.id == "hold").unwrap();
//! // In `carry` (phase 3), losing `hold` sends the executor back to `approach` (phase 0).
//! assert_eq!(recovery.target(3, hold), Some(0));
//! // In `lift`, where it was captured, too; nothing guards `reach` in `approach`.
//! assert_eq!(recovery.target(2, hold), Some(0));
//! assert_eq!(recovery.target(0, 1), None);
//! ```

use semantics::catalog::{Catalog, EntityKind};
use semantics::validate::{TypedAction, TypedRelation, TypedTopology};

/// Per phase, per relation: the phase to go back to when the relation is lost there.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recovery {
    /// `targets[phase][relation]`.
    targets: Vec<Vec<Option<usize>>>,
}

impl Recovery {
    /// The plan of `typed`, whose entities are in `catalog`.
    pub fn of(typed: &TypedTopology, catalog: &Catalog) -> Recovery {
        let active = |k: usize, r: usize| typed.phases[k].1.contains(&r);
        let targets = (0..typed.phases.len())
            .map(|k| {
                (0..typed.relations.len())
                    .map(|r| {
                        let rel = &typed.relations[r];
                        if !active(k, r) || !matches!(rel.action, TypedAction::Continuous { .. }) {
                            return None;
                        }
                        let first = (0..=k).rev().take_while(|&p| active(p, r)).last()?;
                        let captures = rel
                            .behaviour()
                            .is_some_and(|b| b.capture != relations::Capture::Nothing);
                        (first < k || captures).then(|| chain_start(typed, catalog, rel, first))
                    })
                    .collect()
            })
            .collect();
        Recovery { targets }
    }

    /// A plan that guards nothing (the executor never goes back).
    pub fn none(phases: usize, relations: usize) -> Recovery {
        Recovery {
            targets: vec![vec![None; relations]; phases],
        }
    }

    /// Where to go back to when relation `relation` is lost in phase `phase`; `None` when the
    /// phase does not guard it.
    pub fn target(&self, phase: usize, relation: usize) -> Option<usize> {
        *self.targets.get(phase)?.get(relation)?
    }
}

/// The first phase of the chain that establishes `rel`, which became active in `first`.
fn chain_start(
    typed: &TypedTopology,
    catalog: &Catalog,
    rel: &TypedRelation,
    first: usize,
) -> usize {
    let moved = moved_entity(rel, catalog);
    let prepares = |p: usize| {
        let continuous: Vec<&TypedRelation> = typed.phases[p]
            .1
            .iter()
            .map(|&i| &typed.relations[i])
            .filter(|r| !matches!(r.action, TypedAction::Gripper(_)))
            .collect();
        continuous.is_empty()
            || moved.is_some_and(|m| {
                continuous.iter().any(|r| {
                    [&r.subject, &r.reference]
                        .into_iter()
                        .flatten()
                        .any(|b| b.entity == m)
                })
            })
    };
    (0..first)
        .rev()
        .take_while(|&p| prepares(p))
        .last()
        .unwrap_or(first)
}

/// The entity the relation positions: its subject's, or its reference's when the subject is
/// part of the robot (a hand reaching for something is about that something).
fn moved_entity<'t>(rel: &'t TypedRelation, catalog: &Catalog) -> Option<&'t str> {
    let robot = |catalog_name: &str| {
        catalog
            .entities
            .get(catalog_name)
            .is_some_and(|e| e.kind == EntityKind::RobotLink)
    };
    [&rel.subject, &rel.reference]
        .into_iter()
        .flatten()
        .find(|b| !robot(&b.catalog))
        .map(|b| b.entity.as_str())
}
