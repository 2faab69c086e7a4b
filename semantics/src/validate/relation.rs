//! Relations: each relation's id, type, mode fields and bindings, typed as an event, a
//! collision avoidance or a continuous relation.

use std::collections::{HashMap, HashSet};

use relations::vocabulary::RelationType;
use serde_json::{Map, Value};

use super::{ResolvedBinding, TypedAction, TypedRelation, Validator, type_name};
use crate::diagnostic::{Diagnostic, segment};
use crate::topology::GripperCommand;

impl Validator<'_> {
    pub(super) fn relations(
        &mut self,
        value: &Value,
        entities: &HashMap<String, String>,
    ) -> Vec<Option<TypedRelation>> {
        let Some(list) = self.array(value, "/relations", "`relations`") else {
            return Vec::new();
        };
        if list.is_empty() {
            self.err(
                "empty",
                "/relations",
                "a topology needs at least one relation",
            );
        }
        let mut seen = HashSet::new();
        list.iter()
            .enumerate()
            .map(|(i, r)| {
                let at = format!("/relations/{i}");
                let typed = self.relation(r, &at, entities);
                if let Some(id) = r.get("id").and_then(Value::as_str)
                    && !seen.insert(id.to_string())
                {
                    self.err(
                        "duplicate-id",
                        format!("{at}/id"),
                        format!("relation id `{id}` is used twice"),
                    );
                }
                typed
            })
            .collect()
    }

    fn relation(
        &mut self,
        value: &Value,
        at: &str,
        entities: &HashMap<String, String>,
    ) -> Option<TypedRelation> {
        let m = self.object(value, at, "a relation")?;
        self.keys(
            m,
            at,
            &["id", "type", "subject", "reference", "mode", "constraints"],
            &["id", "type"],
            "a relation",
        );
        let id = m
            .get("id")
            .and_then(|v| self.string(v, &format!("{at}/id"), "a relation id"))
            .map(str::to_string);
        let type_at = format!("{at}/type");
        let relation = m
            .get("type")
            .and_then(|v| self.string(v, &type_at, "a relation type"))
            .and_then(|t| self.relation_type(t, &type_at));
        let mode = match m.get("mode") {
            None => None,
            Some(v) => self.object(v, &format!("{at}/mode"), "`mode`"),
        };
        let relation = relation?;
        let mode_at = format!("{at}/mode");
        if let Some(mode) = mode {
            self.mode_fields(relation, mode, &mode_at);
        }
        let mode_value = |key: &str| mode.and_then(|m| m.get(key));

        if relation.is_event() {
            let command = self.gripper_event(relation, m, at, mode_value("command"));
            return Some(TypedRelation {
                id: id?,
                relation,
                subject: None,
                reference: None,
                action: TypedAction::Gripper(command?),
            });
        }

        let (subject, reference) = self.sides(relation, m, at, entities)?;
        if relation == RelationType::AvoidCollision {
            self.collision_geometry(&subject, &reference, at);
            return Some(TypedRelation {
                id: id?,
                relation,
                subject: Some(subject),
                reference: Some(reference),
                action: TypedAction::AvoidCollision,
            });
        }
        let alignment = self.alignment(mode_value("alignment"), &mode_at)?;
        let registration = self.registration(relation, &subject, &reference, alignment, at)?;
        self.capabilities(relation, &subject, &reference, mode_value("state"), at);
        let state_target = self.state_target(relation, &reference, mode_value("state"));
        let params = self.constraints(
            m.get("constraints"),
            &format!("{at}/constraints"),
            registration.params,
            state_target,
        )?;
        Some(TypedRelation {
            id: id?,
            relation,
            subject: Some(subject),
            reference: Some(reference),
            action: TypedAction::Continuous {
                registration,
                params,
            },
        })
    }

    /// The relation type a name spells; an abbreviation is pointed at its full name.
    fn relation_type(&mut self, t: &str, type_at: &str) -> Option<RelationType> {
        if let Some(r) = RelationType::ALL.into_iter().find(|r| r.name() == t) {
            return Some(r);
        }
        let names: Vec<&str> = RelationType::ALL.iter().map(|r| r.name()).collect();
        let abbreviated = RelationType::ALL
            .into_iter()
            .find(|r| r.abbreviation() == t);
        let d = Diagnostic::error(
            "unknown-relation-type",
            type_at,
            format!("`{t}` is not a registered relation type"),
        );
        let d = match abbreviated {
            Some(r) => d.hint(format!("write the full name `{}`", r.name())),
            None => d.suggest(t, names.iter().copied()),
        };
        self.out.push(d);
        None
    }

    /// Reports mode fields the relation type does not take.
    fn mode_fields(&mut self, relation: RelationType, mode: &Map<String, Value>, mode_at: &str) {
        let allowed_mode: &[&str] = match relation {
            RelationType::AlignAffordances => &["alignment"],
            RelationType::GripperCommand => &["command"],
            RelationType::ActuateAffordance => &["state"],
            _ => &[],
        };
        for k in mode.keys() {
            if allowed_mode.contains(&k.as_str()) {
                continue;
            }
            let code = if k == "command" {
                "event-misuse"
            } else {
                "unknown-field"
            };
            let msg = if k == "command" {
                format!(
                    "`command` belongs to GRIPPER_COMMAND events; {} is a continuous relation",
                    relation.name()
                )
            } else {
                format!("{} takes no mode `{k}`", relation.name())
            };
            let d = Diagnostic::error(code, format!("{mode_at}/{}", segment(k)), msg);
            let d = if allowed_mode.is_empty() {
                d.hint("remove it")
            } else {
                d.hint(format!("its mode fields are {}", allowed_mode.join(", ")))
            };
            self.out.push(d);
        }
    }

    /// A discrete gripper event: it binds nothing, takes no constraints and needs a gripper in
    /// the scene and a command.
    fn gripper_event(
        &mut self,
        relation: RelationType,
        m: &Map<String, Value>,
        at: &str,
        command: Option<&Value>,
    ) -> Option<GripperCommand> {
        for side in ["subject", "reference"] {
            if m.contains_key(side) {
                self.err(
                    "event-misuse",
                    format!("{at}/{side}"),
                    format!(
                        "{} is a discrete event and binds no {side}",
                        relation.name()
                    ),
                )
                .hint =
                    Some("gripper commands act on the robot's gripper; remove the binding".into());
            }
        }
        if let Some(c) = m.get("constraints")
            && !matches!(c, Value::Object(o) if o.is_empty())
        {
            self.err(
                "event-misuse",
                format!("{at}/constraints"),
                "a gripper command takes no constraints",
            );
        }
        if !self.catalog.has_gripper() {
            self.err(
                "capability",
                format!("{at}/type"),
                format!("the `{}` scene has no gripper", self.catalog.scene),
            );
        }
        self.gripper_command(command, &format!("{at}/mode"))
    }

    fn gripper_command(
        &mut self,
        command: Option<&Value>,
        mode_at: &str,
    ) -> Option<GripperCommand> {
        match command {
            None => {
                self.err(
                    "missing-mode",
                    mode_at,
                    "GRIPPER_COMMAND needs `mode.command`: `open` or `close`",
                );
                None
            }
            Some(Value::String(s)) if s == "open" => Some(GripperCommand::Open),
            Some(Value::String(s)) if s == "close" => Some(GripperCommand::Close),
            Some(other) => {
                let d = Diagnostic::error(
                    "unknown-mode",
                    format!("{mode_at}/command"),
                    format!("gripper command must be `open` or `close`, not {other}"),
                );
                let d = match other.as_str() {
                    Some(s) => d.suggest(s, ["open", "close"]),
                    None => d,
                };
                self.out.push(d);
                None
            }
        }
    }

    /// The subject and reference bindings; both are checked before either is required.
    fn sides(
        &mut self,
        relation: RelationType,
        m: &Map<String, Value>,
        at: &str,
        entities: &HashMap<String, String>,
    ) -> Option<(ResolvedBinding, ResolvedBinding)> {
        let mut sides = Vec::new();
        for side in ["subject", "reference"] {
            let side_at = format!("{at}/{side}");
            match m.get(side) {
                None => {
                    self.err(
                        "missing-field",
                        at,
                        format!("{} needs a `{side}`", relation.name()),
                    );
                    sides.push(None);
                }
                Some(b) => sides.push(self.binding(b, &side_at, entities)),
            }
        }
        Some((sides[0].clone()?, sides[1].clone()?))
    }

    /// The alignment mode as a string; `None` after reporting one that is not a string.
    fn alignment<'v>(
        &mut self,
        value: Option<&'v Value>,
        mode_at: &str,
    ) -> Option<Option<&'v str>> {
        match value {
            None => Some(None),
            Some(Value::String(s)) => Some(Some(s.as_str())),
            Some(other) => {
                self.err(
                    "wrong-type",
                    format!("{mode_at}/alignment"),
                    format!("`alignment` must be a string, not {}", type_name(other)),
                );
                None
            }
        }
    }
}
