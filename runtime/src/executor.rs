//! The phase executor (eq. 11): phase k advances when every active geometric completion
//! predicate holds and every active event is acknowledged. A phase that stops making progress
//! for `stall_time`, or runs past `timeout`, ends the run with a report naming the phase and
//! the residuals that stalled.

use serde::Serialize;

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

/// Timing rules.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExecutorConfig {
    /// Longest a phase may take (s).
    pub timeout: f64,
    /// Longest the active residuals may go without progress (s).
    pub stall_time: f64,
    /// Relative decrease of a residual norm that counts as progress.
    pub progress: f64,
}

impl Default for ExecutorConfig {
    fn default() -> Self {
        ExecutorConfig {
            timeout: 30.0,
            stall_time: 3.0,
            progress: 0.01,
        }
    }
}

/// The status of one relation (indexed like the topology's relations).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RelationStatus {
    /// Completion predicate (continuous relations).
    pub complete: bool,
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
}

impl PhaseExecutor {
    /// An executor at phase 0, time 0; `relations` is the number of relations in the topology.
    pub fn new(phases: Vec<PhaseSpec>, relations: usize, config: ExecutorConfig) -> Self {
        PhaseExecutor {
            phases,
            config,
            current: 0,
            started: 0.0,
            last_progress: 0.0,
            best: vec![f64::INFINITY; relations],
        }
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
    }

    /// Evaluates the guard at time `t`.
    pub fn step(&mut self, t: f64, status: &[RelationStatus]) -> Outcome {
        let Some(phase) = self.phases.get(self.current) else {
            return Outcome::Finished;
        };
        let geometric = phase
            .relations
            .iter()
            .all(|&r| status.get(r).is_some_and(|s| s.complete));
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
        for &r in &phase.relations {
            let Some(s) = status.get(r) else { continue };
            if !s.complete && s.norm < self.best[r] * (1.0 - self.config.progress) {
                self.best[r] = s.norm;
                self.last_progress = t;
            }
        }
        let waiting_on_events = geometric && !events;
        let reason = if t - self.started > self.config.timeout {
            Some("timeout")
        } else if !waiting_on_events && t - self.last_progress > self.config.stall_time {
            Some("stall")
        } else {
            None
        };
        match reason {
            None => Outcome::Running,
            Some(reason) => Outcome::Failed(FailureReport {
                phase: phase.name.clone(),
                reason,
                time: t,
                residuals: phase
                    .relations
                    .iter()
                    .filter(|&&r| !status.get(r).is_some_and(|s| s.complete))
                    .map(|&r| (r, status.get(r).map_or(f64::NAN, |s| s.norm)))
                    .collect(),
                pending_events: phase
                    .events
                    .iter()
                    .copied()
                    .filter(|&e| !status.get(e).is_some_and(|s| s.acknowledged))
                    .collect(),
            }),
        }
    }
}
