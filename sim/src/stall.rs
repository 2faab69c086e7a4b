//! Why a phase stopped, in the user's terms: each unmet relation by id with its clauses in
//! mm and degrees, the relations that pull against each other, the events still waited for.

use runtime::verify::{ClauseCheck, clauses_line};
use serde::Serialize;

/// Why a phase stopped, in the user's terms.
#[derive(Clone, Debug, Serialize)]
pub struct Stall {
    /// The phase.
    pub phase: String,
    /// `stall`, `timeout`, `wall-clock limit`.
    pub reason: &'static str,
    /// When (s).
    pub time: f64,
    /// Each relation of the phase whose completion predicate did not hold, as the controller
    /// saw it.
    pub unmet: Vec<Unmet>,
    /// Pairs of the phase's relations whose natural-form forces oppose each other.
    pub opposed: Vec<Opposition>,
    /// Gripper events not acknowledged, by id.
    pub pending_events: Vec<String>,
}

/// A relation whose completion predicate did not hold when its phase stopped.
#[derive(Clone, Debug, Serialize)]
pub struct Unmet {
    /// Relation id.
    pub relation: String,
    /// Its predicate's clauses on the controller's residual.
    pub clauses: Vec<ClauseCheck>,
}

/// Two relations pulling the arm in opposite directions.
#[derive(Clone, Debug, Serialize)]
pub struct Opposition {
    /// Relation ids.
    pub relations: [String; 2],
    /// Cosine similarity of their configuration-space natural-form forces.
    pub cosine: f64,
}

impl Stall {
    /// One line: what stopped where, what was left, what fought.
    pub fn line(&self) -> String {
        let what = match self.reason {
            "stall" => "stalled",
            "timeout" => "timed out",
            other => other,
        };
        let mut parts: Vec<String> = self
            .unmet
            .iter()
            .map(|u| format!("`{}` {}", u.relation, clauses_line(&u.clauses)))
            .collect();
        parts.extend(
            self.pending_events
                .iter()
                .map(|e| format!("gripper event `{e}` not acknowledged")),
        );
        parts.extend(self.opposed.iter().map(|o| {
            format!(
                "`{}` and `{}` pull against each other (cos {:.2})",
                o.relations[0], o.relations[1], o.cosine
            )
        }));
        let mut line = format!("phase `{}` {what} at {:.2} s", self.phase, self.time);
        if !parts.is_empty() {
            line = format!("{line}: {}", parts.join("; "));
        }
        line
    }
}
