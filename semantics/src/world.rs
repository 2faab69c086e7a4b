//! The semantic world description W_sem handed to a language model: entities, their features
//! with primitive kinds and meanings, capabilities, articulation states, and the relation
//! vocabulary with its registered signatures. It contains no coordinates: every number in a
//! topology must be one the user stated.

use relations::registry::REGISTRY;
use relations::vocabulary::RelationType;
use serde_json::{Value, json};

use crate::catalog::Catalog;

/// W_sem as JSON.
pub fn describe(catalog: &Catalog) -> Value {
    let entities: Vec<Value> = catalog
        .entities
        .iter()
        .map(|(name, e)| {
            let features: Vec<Value> = e
                .features
                .iter()
                .map(|(f, ft)| {
                    let kind = ft.primitive.build().map(|p| p.kind().name()).unwrap_or("invalid");
                    json!({"name": f, "kind": kind, "meaning": ft.meaning})
                })
                .collect();
            let articulations: Vec<Value> = e
                .articulations
                .iter()
                .map(|(a, art)| json!({"name": a, "meaning": art.meaning, "handle": art.handle, "states": art.states.keys().collect::<Vec<_>>()}))
                .collect();
            json!({
                "name": name,
                "kind": e.kind,
                "meaning": e.meaning,
                "capabilities": e.capabilities,
                "frame": "the entity itself (no feature) is its Frame",
                "features": features,
                "articulations": articulations,
            })
        })
        .collect();
    json!({
        "scene": catalog.scene,
        "description": catalog.description,
        "robot": {"name": catalog.robot, "title": catalog.robot_title, "hand": crate::catalog::HAND},
        "entities": entities,
        "vocabulary": vocabulary(),
        "rules": [
            "bind entities by their catalog name in `ref`",
            "a binding without `feature` means the entity's own frame",
            "`constraints` holds only distances and angles the user stated, each with a unit (m, cm, mm, deg, rad)",
            "no other number may appear in a topology",
        ],
    })
}

/// The relation vocabulary: each type of Table I with its meaning and registered signatures
/// (subject and reference kinds, mode, form, constraint names). Scene-independent.
pub fn vocabulary() -> Vec<Value> {
    RelationType::ALL
        .iter()
        .map(|t| {
            let signatures: Vec<Value> = REGISTRY
                .iter()
                .filter(|r| r.relation == *t)
                .map(|r| {
                    let info = r.form.info();
                    json!({
                        "subject": r.subject.name(),
                        "reference": r.reference.name(),
                        "mode": r.mode,
                        "form": info.name,
                        "constraints": r.params.iter().map(|p| json!({"name": p.name, "quantity": p.quantity, "optional": p.default.is_some()})).collect::<Vec<_>>(),
                    })
                })
                .collect();
            let note = match t {
                RelationType::GripperCommand => Some("an event: no subject or reference; mode.command is open or close"),
                RelationType::AvoidCollision => Some("subject and reference entities; realised by collision leaves"),
                RelationType::ActuateAffordance => Some("mode.state names a state of the reference's articulation"),
                _ => None,
            };
            json!({"type": t.name(), "abbreviation": t.abbreviation(), "meaning": t.meaning(), "signatures": signatures, "note": note})
        })
        .collect()
}

/// W_sem as readable text.
pub fn describe_text(catalog: &Catalog) -> String {
    let mut out = format!(
        "Scene `{}`: {}\nRobot: {}; it acts through `{}`\n\nEntities (bind by name; no feature = the entity's frame):\n",
        catalog.scene,
        catalog.description,
        catalog.robot_title,
        crate::catalog::HAND
    );
    for (name, e) in &catalog.entities {
        let caps: Vec<&str> = e.capabilities.iter().map(|c| c.name()).collect();
        out.push_str(&format!(
            "- {name} ({:?}{}): {}\n",
            e.kind,
            if caps.is_empty() {
                String::new()
            } else {
                format!("; {}", caps.join(", "))
            },
            e.meaning
        ));
        for (f, ft) in &e.features {
            let kind = ft
                .primitive
                .build()
                .map(|p| p.kind().name())
                .unwrap_or("invalid");
            out.push_str(&format!("    {f}: {kind} — {}\n", ft.meaning));
        }
        for (a, art) in &e.articulations {
            out.push_str(&format!(
                "    articulation {a} (handle {}): {}; states {}\n",
                art.handle,
                art.meaning,
                art.states.keys().cloned().collect::<Vec<_>>().join(", ")
            ));
        }
    }
    out.push_str(
        "\nRelations (type, abbreviation, meaning; registered subject–reference kinds):\n",
    );
    for t in RelationType::ALL {
        let sigs: Vec<String> = REGISTRY
            .iter()
            .filter(|r| r.relation == t)
            .map(|r| {
                let params: Vec<String> = r
                    .params
                    .iter()
                    .map(|p| {
                        format!(
                            "{} ({}{})",
                            p.name,
                            p.quantity,
                            if p.default.is_some() {
                                ", optional"
                            } else {
                                ""
                            }
                        )
                    })
                    .collect();
                format!(
                    "{}–{}{}{}",
                    r.subject.name(),
                    r.reference.name(),
                    r.mode
                        .map(|m| format!(" alignment={m}"))
                        .unwrap_or_default(),
                    if params.is_empty() {
                        String::new()
                    } else {
                        format!(" constraints: {}", params.join(", "))
                    }
                )
            })
            .collect();
        out.push_str(&format!(
            "- {} ({}): {}. {}\n",
            t.name(),
            t.abbreviation(),
            t.meaning(),
            if sigs.is_empty() {
                "No geometric form.".into()
            } else {
                sigs.join("; ")
            }
        ));
    }
    out.push_str(
        "\nOnly distances and angles the user stated may appear, as constraints with units.\n",
    );
    out
}
