//! Step traces for plots and reports: time, phase, q, q̇, each leaf's residual norm and metric
//! weight, and the safety layer's interventions, written as CSV. Recording allocates (rows
//! grow a vector), so it is optional and outside the per-step no-allocation guarantee.

use std::io::Write;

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
    /// Per relation leaf: (id, |x|, metric weight).
    pub leaves: Vec<(String, f64, f64)>,
    /// Interventions this step.
    pub interventions: Interventions,
}

/// A trace.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// Rows in time order.
    pub rows: Vec<TraceRow>,
}

impl Trace {
    /// Records the controller's state after a step.
    pub fn record(
        &mut self,
        time: f64,
        phase: usize,
        q: &Joints,
        qd: &Joints,
        controller: &Controller,
        interventions: Interventions,
    ) {
        let leaves = controller
            .relations
            .iter()
            .map(|l| (l.grounded.id.clone(), l.state.norm, l.state.weight))
            .collect();
        self.rows.push(TraceRow {
            time,
            phase,
            q: *q,
            qd: *qd,
            leaves,
            interventions,
        });
    }

    /// Writes `time,phase,q0..q6,qd0..qd6,interventions,leaf,norm,weight` with one line per
    /// leaf per step (long format, easy to plot).
    pub fn write_csv(&self, mut out: impl Write) -> std::io::Result<()> {
        let q: Vec<String> = (0..DOF).map(|i| format!("q{i}")).collect();
        let qd: Vec<String> = (0..DOF).map(|i| format!("qd{i}")).collect();
        writeln!(
            out,
            "time,phase,{},{},interventions,leaf,norm,weight",
            q.join(","),
            qd.join(",")
        )?;
        for r in &self.rows {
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
                    "{:.4},{},{},{count},,,",
                    r.time,
                    r.phase,
                    joints.join(",")
                )?;
            }
            for (id, norm, weight) in &r.leaves {
                writeln!(
                    out,
                    "{:.4},{},{},{count},{id},{norm:.6e},{weight:.6e}",
                    r.time,
                    r.phase,
                    joints.join(",")
                )?;
            }
        }
        Ok(())
    }
}
