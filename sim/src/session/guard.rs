//! The executor's guard after each step: the phase advanced, finished, stopped or went back
//! ([`runtime::recovery`]); what a regression lets go of and records; how a failure is
//! diagnosed; a phase's report closed with its final residuals.

use std::time::Duration;

use runtime::executor::{FailureReport, Outcome};

use super::scene::SimObservation;
use super::{Ending, Session, Stepped, diagnosis};
use crate::report::Regression;

impl Session<'_> {
    /// The executor's guard, the wall-clock limit and the run's time limit.
    pub(super) fn guard(&mut self, stepped: &mut Stepped) {
        let k = self.executor.current();
        if self.wall_limit_passed() {
            self.fail(FailureReport {
                phase: self.phase_name().to_string(),
                reason: "wall-clock limit",
                time: self.time,
                residuals: Vec::new(),
                pending_events: Vec::new(),
            });
            stepped.ended = self.ended;
            return;
        }
        let outcome = self.executor.step(self.time, &self.status);
        // A phase left by a regression did not end: what it would verify is verified when it
        // ends after running again.
        if !matches!(outcome, Outcome::Running | Outcome::Regressed { .. }) {
            let stopped = matches!(outcome, Outcome::Failed(_));
            let grounded = self
                .controller
                .relations
                .iter()
                .zip(&self.activation.relation_of_leaf)
                .map(|(l, &i)| (i, l.grounded()));
            self.verifier
                .phase_end(k, stopped, self.time, grounded, &SimObservation(&self.mj));
        }
        match outcome {
            Outcome::Running if self.steps >= self.max_steps => self.fail(FailureReport {
                phase: self.phase_name().to_string(),
                reason: "run time limit",
                time: self.time,
                residuals: Vec::new(),
                pending_events: Vec::new(),
            }),
            Outcome::Running => {}
            Outcome::Advanced { .. } => {
                self.close_phase(true);
                stepped.completed = Some(k);
                self.entering = true;
            }
            Outcome::Finished => {
                self.close_phase(true);
                stepped.completed = Some(k);
                self.ended = Some(Ending::Finished);
            }
            Outcome::Regressed { from, to, lost } => {
                self.close_phase(false);
                self.regress((from, to), &lost);
                stepped.regressed = Some(to);
                self.entering = true;
            }
            Outcome::Failed(f) => {
                self.close_phase(false);
                self.fail(f);
            }
        }
        stepped.ended = self.ended;
    }

    /// The executor went back from phase `from` to `to` because `lost` (relation, norm) were
    /// lost: what the lost grasps held is held no more, and the regression is recorded.
    fn regress(&mut self, (from, to): (usize, usize), lost: &[(usize, f64)]) {
        for &(i, _) in lost {
            let r = &self.typed.relations[i];
            if let (true, Some(subject)) = (r.holds_subject(), &r.subject) {
                self.holds.0.remove(&subject.catalog);
            }
        }
        let name = |k: usize| self.typed.phases[k].0.clone();
        let regression = Regression {
            time: self.time,
            from: name(from),
            to: name(to),
            lost: lost
                .iter()
                .map(|&(i, norm)| (self.typed.relations[i].id.clone(), norm))
                .collect(),
        };
        let ids: Vec<&str> = regression.lost.iter().map(|(id, _)| id.as_str()).collect();
        let text = format!(
            "regression {} -> {} ({} lost)",
            regression.from,
            regression.to,
            ids.join(", ")
        );
        self.recorder.mark(self.time, from, text);
        self.regressions.push(regression);
    }

    /// The regressions so far.
    pub fn regressions(&self) -> &[Regression] {
        &self.regressions
    }

    fn wall_limit_passed(&self) -> bool {
        self.options.wall_limit.is_some_and(|limit: Duration| {
            self.steps.is_multiple_of(100) && self.started.elapsed() > limit
        })
    }

    pub(super) fn fail(&mut self, failure: FailureReport) {
        let qd = self.mj.qd();
        self.stall = Some(diagnosis::diagnose(
            &failure,
            self.typed,
            (&self.controller, &self.activation),
            &self.mj,
            &qd,
        ));
        self.failure = Some(failure);
        self.ended = Some(Ending::Failed);
    }

    fn close_phase(&mut self, completed: bool) {
        let Some(r) = self.phases.last_mut() else {
            return;
        };
        r.end = Some(self.time);
        r.completed = completed;
        for leaf in &self.controller.relations {
            r.residuals.insert(
                leaf.grounded().id.clone(),
                leaf.state.x[..leaf.state.dim].to_vec(),
            );
        }
    }
}
