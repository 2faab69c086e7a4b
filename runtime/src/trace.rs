//! Step traces for plots and reports: time, phase, q, q̇, each leaf's residual norm and metric
//! weight, and the safety layer's interventions, written as CSV. Rows are plain numbers (a
//! relation is its index among the trace's ids) and the buffers are reserved when a run
//! starts, so recording from the control loop allocates nothing per step.

use std::io::Write;
use std::ops::Range;

use crate::flow::Controller;
use crate::robot::{DOF, Joints};
use crate::safety::Interventions;

/// One recorded step.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceRow {
    /// Time (s).
    pub time: f64,
    /// Phase index.
    pub phase: usize,
    /// Joint positions.
    pub q: Joints,
    /// Joint velocities.
    pub qd: Joints,
    /// This step's leaves in [`Trace::leaves`].
    pub leaves: Range<usize>,
    /// Interventions this step.
    pub interventions: Interventions,
}

/// One relation leaf in one recorded step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeafSample {
    /// Index of the relation in [`Trace::ids`].
    pub relation: usize,
    /// |x|.
    pub norm: f64,
    /// Metric weight.
    pub weight: f64,
}

/// Something that happened at one moment: a fault acting, a regression.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceEvent {
    /// Time (s).
    pub time: f64,
    /// Phase index when it happened.
    pub phase: usize,
    /// What, in words.
    pub text: String,
}

/// A trace.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// Relation ids, indexed by [`LeafSample::relation`].
    pub ids: Vec<String>,
    /// Rows in time order.
    pub rows: Vec<TraceRow>,
    /// Every row's leaves, row after row.
    pub leaves: Vec<LeafSample>,
    /// Events in time order.
    pub events: Vec<TraceEvent>,
}

impl Trace {
    /// A trace of the relations `ids` with room for `rows` rows of up to `leaves_per_row` leaves.
    pub fn with_capacity(ids: Vec<String>, rows: usize, leaves_per_row: usize) -> Self {
        Trace {
            ids,
            rows: Vec::with_capacity(rows),
            leaves: Vec::with_capacity(rows * leaves_per_row),
            events: Vec::new(),
        }
    }

    /// Records an event (rare: it may allocate).
    pub fn mark(&mut self, time: f64, phase: usize, text: String) {
        // In time order, so an event recorded after the fact (a weighing that converged
        // during a phase, marked when the phase ends) still lands where it happened.
        let at = self.events.partition_point(|e| e.time <= time);
        self.events.insert(at, TraceEvent { time, phase, text });
    }

    /// Records the controller's state after a step; `relation_of_leaf[i]` is the index in
    /// [`Trace::ids`] of the controller's `i`-th relation leaf.
    pub fn record(
        &mut self,
        time: f64,
        phase: usize,
        (q, qd): (&Joints, &Joints),
        controller: &Controller,
        relation_of_leaf: &[usize],
        interventions: Interventions,
    ) {
        let start = self.leaves.len();
        self.leaves
            .extend(
                controller
                    .relations
                    .iter()
                    .zip(relation_of_leaf)
                    .map(|(l, &relation)| LeafSample {
                        relation,
                        norm: l.state.norm,
                        weight: l.state.weight,
                    }),
            );
        self.rows.push(TraceRow {
            time,
            phase,
            q: *q,
            qd: *qd,
            leaves: start..self.leaves.len(),
            interventions,
        });
    }

    /// The leaves of one row.
    pub fn leaves_of(&self, row: &TraceRow) -> &[LeafSample] {
        &self.leaves[row.leaves.clone()]
    }

    /// Writes `time,phase,q0..q6,qd0..qd6,interventions,leaf,norm,weight,event` with one line
    /// per leaf per step (long format, easy to plot), and one line per event with only its
    /// time, phase and `event` filled.
    pub fn write_csv(&self, mut out: impl Write) -> std::io::Result<()> {
        let q: Vec<String> = (0..DOF).map(|i| format!("q{i}")).collect();
        let qd: Vec<String> = (0..DOF).map(|i| format!("qd{i}")).collect();
        writeln!(
            out,
            "time,phase,{},{},interventions,leaf,norm,weight,event",
            q.join(","),
            qd.join(",")
        )?;
        let blank = ",".repeat(2 * DOF + 3);
        let mut events = self.events.iter().peekable();
        let write_event = |out: &mut dyn Write, e: &TraceEvent| {
            // Quoted, as the text may hold commas.
            writeln!(
                out,
                "{:.4},{},{blank},\"{}\"",
                e.time,
                e.phase,
                e.text.replace('"', "'")
            )
        };
        for r in &self.rows {
            while let Some(e) = events.next_if(|e| e.time <= r.time) {
                write_event(&mut out, e)?;
            }
            let joints: Vec<String> =
                r.q.iter()
                    .chain(r.qd.iter())
                    .map(|v| format!("{v:.6}"))
                    .collect();
            let i = r.interventions;
            let count = i.non_finite
                + i.ill_conditioned
                + i.acceleration
                + i.velocity
                + i.position
                + i.torque;
            if r.leaves.is_empty() {
                writeln!(
                    out,
                    "{:.4},{},{},{count},,,,",
                    r.time,
                    r.phase,
                    joints.join(",")
                )?;
            }
            for leaf in self.leaves_of(r) {
                let (id, norm, weight) = (&self.ids[leaf.relation], leaf.norm, leaf.weight);
                writeln!(
                    out,
                    "{:.4},{},{},{count},{id},{norm:.6e},{weight:.6e},",
                    r.time,
                    r.phase,
                    joints.join(",")
                )?;
            }
        }
        for e in events {
            write_event(&mut out, e)?;
        }
        Ok(())
    }
}
