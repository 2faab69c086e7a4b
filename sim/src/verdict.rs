//! One verdict for a run, whoever asks (`run`, `table reuse`, `ablate lock`, `e3`,
//! `plan --run`, the MCP server): the phases completed (the controller's view), every relation
//! verified on the simulator's true state held — as its phases ended and, for what the task
//! leaves in place, once the scene came to rest — and every measure the scene declares holds.

use runtime::verify::Verifier;
use serde::Serialize;

use crate::measure::Criterion;
use crate::settle::Rest;
use crate::stall::Stall;

/// The verdict and its reasons.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Verdict {
    /// Whether the run did what the topology asked.
    pub success: bool,
    /// Why not, one line each: the phase that failed, each relation that did not hold, the
    /// scene not coming to rest, each measure that did not hold.
    pub reasons: Vec<String>,
}

impl Verdict {
    /// The verdict of a run whose phases all completed or not, stopping as `stall` says.
    pub fn of(
        completed: bool,
        stall: Option<&Stall>,
        verifier: &Verifier,
        rest: Option<&Rest>,
        measures: &[Criterion],
    ) -> Verdict {
        let mut reasons = Vec::new();
        match stall {
            Some(s) => reasons.push(s.line()),
            None if !completed => reasons.push("the phases did not finish".into()),
            None => {}
        }
        for c in verifier.checks.iter().filter(|c| !c.holds) {
            reasons.push(format!("relation {}", c.line()));
        }
        if let Some(r) = rest.filter(|r| !r.at_rest) {
            reasons.push(format!(
                "the scene did not come to rest within {:.1} s: {}",
                r.settled_after,
                r.moving.as_deref().unwrap_or("something still moves")
            ));
        }
        for m in measures.iter().filter(|m| !m.holds) {
            reasons.push(format!("measure {}", m.line()));
        }
        Verdict {
            success: reasons.is_empty(),
            reasons,
        }
    }

    /// The last line of a run's output.
    pub fn line(&self) -> String {
        match self.reasons.first() {
            None => "SUCCESS".into(),
            Some(first) if self.reasons.len() == 1 => format!("FAILED: {first}"),
            Some(first) => format!("FAILED: {first} (and {} more)", self.reasons.len() - 1),
        }
    }
}
