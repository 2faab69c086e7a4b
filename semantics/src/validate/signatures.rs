//! Signatures: the registered form a relation's type and bound kinds select, and the
//! catalog capabilities and collision geometry a relation needs of what it binds.

use relations::Kind;
use relations::registry::{LookupError, Registration, lookup};
use relations::vocabulary::RelationType;
use serde_json::Value;

use super::{ResolvedBinding, Validator, type_name};
use crate::catalog::{Capability, CatalogEntity, EntityKind};
use crate::diagnostic::Diagnostic;

impl Validator<'_> {
    /// The registered form for the relation type, the bound kinds and the alignment mode, or
    /// a diagnostic saying which of them has no registration.
    pub(super) fn registration(
        &mut self,
        relation: RelationType,
        subject: &ResolvedBinding,
        reference: &ResolvedBinding,
        alignment: Option<&str>,
        at: &str,
    ) -> Option<&'static Registration> {
        let mode_at = format!("{at}/mode");
        match lookup(relation, subject.kind, reference.kind, alignment) {
            Ok(r) => Some(r),
            Err(e) => {
                let (code, pointer) = match &e {
                    LookupError::Unregistered { .. } => ("unregistered-signature", at.to_string()),
                    LookupError::ModeRequired { .. } => ("missing-mode", mode_at.clone()),
                    LookupError::UnknownMode { .. } => {
                        ("unknown-mode", format!("{mode_at}/alignment"))
                    }
                    _ => ("unregistered-signature", at.to_string()),
                };
                let d = Diagnostic::error(code, pointer, e.to_string());
                let d = match (&e, alignment) {
                    (LookupError::UnknownMode { choices, .. }, Some(a)) => {
                        let options: Vec<&str> = choices.split(", ").collect();
                        d.suggest(a, options.iter().copied())
                    }
                    (LookupError::Unregistered { .. }, _) => d.hint(format!(
                        "the subject `{}` is a {} and the reference `{}` is a {}; bind features of the kinds listed",
                        subject.describe(),
                        subject.kind,
                        reference.describe(),
                        reference.kind
                    )),
                    _ => d,
                };
                self.out.push(d);
                None
            }
        }
    }

    /// AVOID_COLLISION needs geometry on both sides: a robot link (its collision spheres) or a
    /// Sphere (`collision` or bound) for the subject; a Plane, Sphere, Line or Point (bound or
    /// `collision`) for the reference.
    pub(super) fn collision_geometry(
        &mut self,
        subject: &ResolvedBinding,
        reference: &ResolvedBinding,
        at: &str,
    ) {
        let geometry = |b: &ResolvedBinding| -> Option<Kind> {
            let e = self.catalog.entities.get(&b.catalog)?;
            match &b.feature {
                Some(_) => Some(b.kind),
                None => e.feature_kind(Some("collision").filter(|c| e.features.contains_key(*c))),
            }
        };
        let is_link = self
            .catalog
            .entities
            .get(&subject.catalog)
            .is_some_and(|e| e.kind == EntityKind::RobotLink);
        if !is_link && geometry(subject) != Some(Kind::Sphere) {
            self.err("collision-geometry", format!("{at}/subject"), format!("`{}` has no collision geometry: bind a Sphere feature or give it a `collision` sphere", subject.entity));
        }
        if !matches!(
            geometry(reference),
            Some(Kind::Plane | Kind::Sphere | Kind::Line | Kind::Point)
        ) {
            self.err(
                "collision-geometry",
                format!("{at}/reference"),
                format!(
                    "`{}` has no collision geometry: bind a Plane, Sphere, Line or Point feature",
                    reference.entity
                ),
            );
        }
    }

    pub(super) fn capabilities(
        &mut self,
        relation: RelationType,
        subject: &ResolvedBinding,
        reference: &ResolvedBinding,
        state: Option<&Value>,
        at: &str,
    ) {
        let entry = |b: &ResolvedBinding| self.catalog.entities.get(&b.catalog);
        match relation {
            RelationType::ActuateAffordance => {
                let Some(r) = entry(reference) else { return };
                self.actuation(r, reference, state, at);
            }
            RelationType::MaintainRelativePose => {
                let (Some(s), Some(r)) = (entry(subject), entry(reference)) else {
                    return;
                };
                if r.kind == EntityKind::RobotLink
                    && !(s.kind == EntityKind::Object && s.can(Capability::Graspable))
                {
                    self.err(
                        "capability",
                        format!("{at}/subject/entity"),
                        format!(
                            "`{}` is not a graspable object, so the hand cannot hold it",
                            subject.entity
                        ),
                    );
                }
            }
            RelationType::ClearSupport | RelationType::EstablishContact => {
                let Some(r) = entry(reference) else { return };
                if !r.can(Capability::Support) && r.kind != EntityKind::Object {
                    self.err(
                        "capability",
                        format!("{at}/reference/entity"),
                        format!("`{}` is not declared a support", reference.entity),
                    );
                }
            }
            _ => {}
        }
    }

    /// ACTUATE_AFFORDANCE needs an articulated reference and one of its named states.
    fn actuation(
        &mut self,
        r: &CatalogEntity,
        reference: &ResolvedBinding,
        state: Option<&Value>,
        at: &str,
    ) {
        if !r.can(Capability::Articulated) {
            self.err(
                "capability",
                format!("{at}/reference/entity"),
                format!(
                    "`{}` is rigid: it has no articulation to actuate",
                    reference.entity
                ),
            );
            return;
        }
        let states: Vec<&str> = r
            .articulations
            .values()
            .flat_map(|a| a.states.keys().map(String::as_str))
            .collect();
        match state {
            None => {
                self.err(
                    "missing-mode",
                    format!("{at}/mode"),
                    "ACTUATE_AFFORDANCE needs `mode.state`",
                )
                .hint = Some(format!(
                    "states of `{}`: {}",
                    reference.entity,
                    states.join(", ")
                ));
            }
            Some(Value::String(s)) if states.contains(&s.as_str()) => {}
            Some(Value::String(s)) => {
                let d = Diagnostic::error(
                    "unknown-state",
                    format!("{at}/mode/state"),
                    format!("`{}` has no state `{s}`", reference.entity),
                )
                .suggest(s, states.iter().copied());
                let d = if d.hint.is_none() {
                    d.hint(format!("states are {}", states.join(", ")))
                } else {
                    d
                };
                self.out.push(d);
            }
            Some(other) => {
                self.err(
                    "wrong-type",
                    format!("{at}/mode/state"),
                    format!("`state` must be a string, not {}", type_name(other)),
                );
            }
        }
    }

    /// ACTUATE_AFFORDANCE's named state gives the progress target, unless the user states one.
    pub(super) fn state_target(
        &self,
        relation: RelationType,
        reference: &ResolvedBinding,
        state: Option<&Value>,
    ) -> Option<f64> {
        match (relation, state) {
            (RelationType::ActuateAffordance, Some(Value::String(s))) => self
                .catalog
                .entities
                .get(&reference.catalog)
                .and_then(|e| e.articulations.values().find_map(|a| a.states.get(s)))
                .map(|q| q.value * q.unit.to_si()),
            _ => None,
        }
    }
}
