//! Instruction → Semantic Topology: one model call, then the validator; on rejection the
//! diagnostics go back to the model for up to N repair rounds. Model output is untrusted: a
//! [`Plan`] holds a typed topology only when the validator accepted it.

use semantics::catalog::Catalog;
use semantics::diagnostic::{Diagnostic, Severity};
use semantics::validate::TypedTopology;
use serde_json::Value;

use crate::client::{ChatModel, ChatRequest, Message};
use crate::geometry::GeometricSpec;
use crate::log::{CallLog, CallRecord, call};
use crate::prompt::{self, Condition};

/// How to plan.
#[derive(Clone, Copy, Debug)]
pub struct PlanOptions {
    /// Interface condition.
    pub condition: Condition,
    /// Repair rounds allowed after the first reply (0: the paper's single-call protocol).
    pub repair_rounds: u32,
    /// The topology will be executed: a relation the robot cannot act on in its phase is an
    /// error sent back for repair, not a warning.
    pub executable: bool,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            condition: Condition::R,
            repair_rounds: 2,
            executable: false,
        }
    }
}

/// A reply checked against the scene.
#[derive(Clone, Debug)]
pub struct Checked {
    /// The JSON the model wrote, when it wrote any.
    pub value: Option<Value>,
    /// The topology without condition G's geometry: what the validator saw.
    pub plain: Option<Value>,
    /// Condition G's specification per relation, parsed where well-formed.
    pub geometry: Vec<Option<GeometricSpec>>,
    /// Every finding; errors make the reply unusable.
    pub diagnostics: Vec<Diagnostic>,
    /// The typed topology, only when there is no error.
    pub typed: Option<TypedTopology>,
}

/// Checks a model reply: JSON extraction, condition G's specifications, then the validator.
pub fn check(reply: &str, condition: Condition, catalog: &Catalog) -> Checked {
    let value = match crate::extract::json_object(reply) {
        Ok(v) => v,
        Err(e) => {
            return Checked {
                value: None,
                plain: None,
                geometry: Vec::new(),
                diagnostics: vec![
                    Diagnostic::error("not-json", "", e.to_string())
                        .hint("reply with one JSON object and nothing else"),
                ],
                typed: None,
            };
        }
    };
    let (plain, specs) = crate::geometry::split(&value);
    let mut diagnostics = Vec::new();
    let mut geometry = Vec::new();
    for (i, spec) in specs.iter().enumerate() {
        let pointer = format!("/relations/{i}/geometry");
        let is_event = value
            .pointer(&format!("/relations/{i}/type"))
            .and_then(Value::as_str)
            .is_some_and(|t| t == "GRIPPER_COMMAND");
        geometry.push(match (condition, spec) {
            (Condition::R, None) => None,
            (Condition::R, Some(_)) => {
                diagnostics.push(
                    Diagnostic::error(
                        "unexpected-geometry",
                        pointer,
                        "condition R delegates geometry to the compiler",
                    )
                    .hint("remove `geometry`"),
                );
                None
            }
            (Condition::G, None) if is_event => None,
            (Condition::G, None) => {
                diagnostics.push(
                    Diagnostic::error(
                        "missing-geometry",
                        pointer,
                        "condition G requires the relation's geometric specification",
                    )
                    .hint(
                        "add `geometry` with observed, constrained, preserved, condition and scope",
                    ),
                );
                None
            }
            (Condition::G, Some(spec)) => {
                match serde_json::from_value::<GeometricSpec>(spec.clone()) {
                    Ok(s) => Some(s),
                    Err(e) => {
                        diagnostics.push(Diagnostic::error(
                            "invalid-geometry",
                            pointer,
                            e.to_string(),
                        ));
                        None
                    }
                }
            }
        });
    }
    let validation = semantics::validate::validate(&plain, catalog);
    diagnostics.extend(validation.diagnostics);
    let ok = !diagnostics.iter().any(|d| d.severity == Severity::Error);
    Checked {
        value: Some(value),
        plain: Some(plain),
        geometry,
        diagnostics,
        typed: if ok { validation.typed } else { None },
    }
}

impl Checked {
    /// Makes every relation the robot cannot act on an error, so the topology is not kept.
    pub fn refuse_idle(&mut self) {
        let mut refused = false;
        for d in &mut self.diagnostics {
            if d.code == semantics::carry::NOTHING_MOVES {
                d.severity = Severity::Error;
                refused = true;
            }
        }
        if refused {
            self.typed = None;
        }
    }
}

/// The outcome of planning.
#[derive(Debug)]
pub struct Plan {
    /// The last reply, checked; `None` when no call produced a reply.
    pub checked: Option<Checked>,
    /// Repair rounds used (0 when the first reply was valid).
    pub rounds: u32,
    /// Every call made, in order.
    pub calls: Vec<CallRecord>,
    /// Why the last call produced no reply.
    pub error: Option<crate::client::CallError>,
}

impl Plan {
    /// The validated topology, if planning succeeded.
    pub fn typed(&self) -> Option<&TypedTopology> {
        self.checked.as_ref().and_then(|c| c.typed.as_ref())
    }
}

/// The first messages of a conversation for an instruction.
pub fn conversation(condition: Condition, catalog: &Catalog, instruction: &str) -> ChatRequest {
    ChatRequest {
        messages: vec![
            Message::new("system", prompt::system(condition, catalog)),
            Message::new("user", prompt::user(instruction)),
        ],
        schema: Some(condition.schema()),
    }
}

/// Plans an instruction in a scene.
pub fn plan(
    model: &dyn ChatModel,
    catalog: &Catalog,
    instruction: &str,
    options: PlanOptions,
    log: Option<&CallLog>,
) -> Plan {
    let mut request = conversation(options.condition, catalog, instruction);
    let mut calls = Vec::new();
    let mut round = 0;
    loop {
        let (result, record) = call(model, &request, &format!("plan/round-{round}"), log);
        calls.push(record);
        let reply = match result {
            Ok(r) => r,
            Err(e) => {
                return Plan {
                    checked: None,
                    rounds: round,
                    calls,
                    error: Some(e),
                };
            }
        };
        let mut checked = check(&reply.content, options.condition, catalog);
        if options.executable {
            checked.refuse_idle();
        }
        if checked.typed.is_some() || round == options.repair_rounds {
            return Plan {
                checked: Some(checked),
                rounds: round,
                calls,
                error: None,
            };
        }
        let errors: Vec<Diagnostic> = checked
            .diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .cloned()
            .collect();
        request
            .messages
            .push(Message::new("assistant", reply.content));
        request
            .messages
            .push(Message::new("user", prompt::repair(&errors)));
        round += 1;
    }
}
