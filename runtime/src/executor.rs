//! The phase executor (eq. 11): phase k advances when every active geometric completion
//! predicate holds and every active event is acknowledged. A phase that stops making progress
//! for `stall_time`, or runs past `timeout`, ends the run with a report naming the phase and
//! the residuals that stalled. A relation the phase guards ([`crate::recovery`]) that is lost
//! — incomplete for `lost_after` when it only monitors, for `restore_within` when the phase
//! still drives it — sends the executor back to the phase that re-establishes it, at most
//! `regressions` times per run.

use serde::Serialize;

use crate::recovery::Recovery;
use semantics::catalog::Catalog;
use semantics::validate::{TypedAction, TypedTopology};

/// One phase: indices of its continuous relations and of its events.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseSpec {
    /// Name.
    pub name: String,
    /// Continuous relations active in it.
    pub relations: Vec<usize>,
    /// Events active in it.
    pub events: Vec<usize>,
}

impl PhaseSpec {
    /// The phase plan of a topology: each phase's continuous relations and gripper events.
    pub fn plan(typed: &TypedTopology) -> Vec<PhaseSpec> {
        typed
            .phases
            .iter()
            .map(|(name, active)| {
                let (events, relations) = active
                    .iter()
                    .partition(|&&i| matches!(typed.relations[i].action, TypedAction::Gripper(_)));
                PhaseSpec {
                    name: name.clone(),
                    relations,
                    events,
                }
            })
            .collect()
    }
}

/// Timing rules.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExecutorConfig {
    /// Longest a phase may take (s).
    pub timeout: f64,
    /// Longest the active residuals may go without progress (s).
    pub stall_time: f64,
    /// Relative decrease of a residual norm that counts as progress.
    pub progress: f64,
    /// How long a guarded relation that only monitors may be incomplete before it is lost (s).
    pub lost_after: f64,
    /// How long a guarded relation the phase drives has to restore itself (s).
    pub restore_within: f64,
    /// Regressions allowed per run.
    pub regressions: u32,
}

impl Default for ExecutorConfig {
    fn default() -> Self {
        ExecutorConfig {
            timeout: 30.0,
            stall_time: 3.0,
            progress: 0.01,
            lost_after: 0.1,
            restore_within: 1.0,
            regressions: 3,
        }
    }
}

/// The status of one relation (indexed like the topology's relations).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RelationStatus {
    /// Completion predicate (continuous relations).
    pub complete: bool,
    /// The predicate holds as perceived but not by the margin the perception's uncertainty
    /// asks for: the phase waits for a surer estimate rather than advancing on a guess, and
    /// does not count the wait as a stall (continuous relations).
    pub uncertain: bool,
    /// Residual norm |x| (continuous relations).
    pub norm: f64,
    /// Acknowledged (events).
    pub acknowledged: bool,
}

/// Why a run ended early.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FailureReport {
    /// The phase that failed.
    pub phase: String,
    /// `timeout` or `stall` (or `wall-clock limit`, set by a runner with one).
    pub reason: &'static str,
    /// Time of failure (s).
    pub time: f64,
    /// Incomplete relations with their residual norms.
    pub residuals: Vec<(usize, f64)>,
    /// Events not acknowledged.
    pub pending_events: Vec<usize>,
}

/// What a step decided.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Still in the same phase.
    Running,
    /// Moved from one phase to the next.
    Advanced {
        /// Phase left.
        from: usize,
        /// Phase entered.
        to: usize,
    },
    /// The last phase completed.
    Finished,
    /// A guarded relation was lost: back to the phase that re-establishes it.
    Regressed {
        /// Phase left.
        from: usize,
        /// Phase entered again.
        to: usize,
        /// The lost relations with their residual norms.
        lost: Vec<(usize, f64)>,
    },
    /// The run ended.
    Failed(FailureReport),
}

/// Steps through phases.
#[derive(Clone, Debug)]
pub struct PhaseExecutor {
    phases: Vec<PhaseSpec>,
    config: ExecutorConfig,
    current: usize,
    started: f64,
    last_progress: f64,
    best: Vec<f64>,
    recovery: Recovery,
    /// Per relation: whether its form pulls on the robot (a monitor's loss is final at once).
    drives: Vec<bool>,
    /// Per relation: since when the guarded relation has been incomplete.
    lost_since: Vec<Option<f64>>,
    regressions: u32,
}

impl PhaseExecutor {
    /// An executor at phase 0, time 0; `relations` is the number of relations in the topology.
    /// It never goes back until given a plan ([`PhaseExecutor::recovering`]).
    pub fn new(phases: Vec<PhaseSpec>, relations: usize, config: ExecutorConfig) -> Self {
        let recovery = Recovery::none(phases.len(), relations);
        PhaseExecutor {
            phases,
            config,
            current: 0,
            started: 0.0,
            last_progress: 0.0,
            best: vec![f64::INFINITY; relations],
            recovery,
            drives: vec![true; relations],
            lost_since: vec![None; relations],
            regressions: 0,
        }
    }

    /// The same, going back by `recovery` when a guarded relation is lost; `drives[r]` says
    /// whether relation `r` pulls on the robot.
    pub fn recovering(mut self, recovery: Recovery, drives: Vec<bool>) -> Self {
        self.recovery = recovery;
        self.drives = drives;
        self
    }

    /// The executor of a topology in its scene: its phase plan, and recovery by the plan
    /// [`Recovery::of`] derives, each relation driving or monitoring as its form declares.
    pub fn of_topology(typed: &TypedTopology, catalog: &Catalog, config: ExecutorConfig) -> Self {
        let drives = typed
            .relations
            .iter()
            .map(|r| r.behaviour().is_none_or(|b| b.drives))
            .collect();
        PhaseExecutor::new(PhaseSpec::plan(typed), typed.relations.len(), config)
            .recovering(Recovery::of(typed, catalog), drives)
    }

    /// Regressions made so far.
    pub fn regressions(&self) -> u32 {
        self.regressions
    }

    /// The current phase index.
    pub fn current(&self) -> usize {
        self.current
    }

    /// The current phase.
    pub fn phase(&self) -> Option<&PhaseSpec> {
        self.phases.get(self.current)
    }

    fn enter(&mut self, t: f64) {
        self.started = t;
        self.last_progress = t;
        self.best.fill(f64::INFINITY);
        self.lost_since.fill(None);
    }

    /// The guarded relations of the current phase lost by time `t`, with their norms, and
    /// the phase that re-establishes them all (the earliest of their targets).
    fn lost(&mut self, t: f64, status: &[RelationStatus]) -> Option<(usize, Vec<(usize, f64)>)> {
        let phase = &self.phases[self.current];
        let mut target: Option<usize> = None;
        let mut lost = Vec::new();
        for &r in &phase.relations {
            let Some(to) = self.recovery.target(self.current, r) else {
                continue;
            };
            let Some(s) = status.get(r) else { continue };
            if s.complete {
                self.lost_since[r] = None;
                continue;
            }
            let since = *self.lost_since[r].get_or_insert(t);
            let window = if self.drives.get(r).copied().unwrap_or(true) {
                self.config.restore_within
            } else {
                self.config.lost_after
            };
            if t - since >= window {
                lost.push((r, s.norm));
                target = Some(target.map_or(to, |k| k.min(to)));
            }
        }
        target.map(|to| (to, lost))
    }

    /// Evaluates the guard at time `t`.
    pub fn step(&mut self, t: f64, status: &[RelationStatus]) -> Outcome {
        let Some(phase) = self.phases.get(self.current) else {
            return Outcome::Finished;
        };
        let perceived = phase
            .relations
            .iter()
            .all(|&r| status.get(r).is_some_and(|s| s.complete));
        let geometric = perceived
            && phase
                .relations
                .iter()
                .all(|&r| status.get(r).is_some_and(|s| !s.uncertain));
        let events = phase
            .events
            .iter()
            .all(|&e| status.get(e).is_some_and(|s| s.acknowledged));
        if geometric && events {
            let from = self.current;
            self.current += 1;
            self.enter(t);
            return if self.current == self.phases.len() {
                Outcome::Finished
            } else {
                Outcome::Advanced {
                    from,
                    to: self.current,
                }
            };
        }
        if let Some((to, lost)) = self.lost(t, status) {
            return self.regress(t, to, lost);
        }
        let phase = &self.phases[self.current];
        for &r in &phase.relations {
            let Some(s) = status.get(r) else { continue };
            if !s.complete && s.norm < self.best[r] * (1.0 - self.config.progress) {
                self.best[r] = s.norm;
                self.last_progress = t;
            }
        }
        let waiting = (geometric && !events) || (perceived && !geometric);
        let reason = if t - self.started > self.config.timeout {
            Some("timeout")
        } else if !waiting && t - self.last_progress > self.config.stall_time {
            Some("stall")
        } else {
            None
        };
        match reason {
            None => Outcome::Running,
            Some(reason) => Outcome::Failed(self.failure(reason, t, status)),
        }
    }

    /// Goes back to phase `to`, or fails when the regressions are spent.
    fn regress(&mut self, t: f64, to: usize, lost: Vec<(usize, f64)>) -> Outcome {
        if self.regressions >= self.config.regressions {
            let phase = &self.phases[self.current];
            return Outcome::Failed(FailureReport {
                phase: phase.name.clone(),
                reason: "lost after the last regression",
                time: t,
                residuals: lost,
                pending_events: Vec::new(),
            });
        }
        self.regressions += 1;
        let from = self.current;
        self.current = to;
        self.enter(t);
        Outcome::Regressed { from, to, lost }
    }

    fn failure(&self, reason: &'static str, t: f64, status: &[RelationStatus]) -> FailureReport {
        let phase = &self.phases[self.current];
        FailureReport {
            phase: phase.name.clone(),
            reason,
            time: t,
            residuals: phase
                .relations
                .iter()
                .filter(|&&r| !status.get(r).is_some_and(|s| s.complete && !s.uncertain))
                .map(|&r| (r, status.get(r).map_or(f64::NAN, |s| s.norm)))
                .collect(),
            pending_events: phase
                .events
                .iter()
                .copied()
                .filter(|&e| !status.get(e).is_some_and(|s| s.acknowledged))
                .collect(),
        }
    }
}
