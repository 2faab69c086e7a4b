//! Configurations met in execution: each active relation's operands in the world, sampled
//! while a run steps, so E2 can test the forms on what the robot really met rather than on
//! seeded draws. The log is a flat buffer reserved for a whole run when it starts, because
//! it is filled from the control loop, which allocates nothing per step.

use serde::{Deserialize, Serialize};

/// A configuration recorded in an execution, as `configurations.json` in a run's folder holds it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Recorded {
    /// Form name.
    pub form: String,
    /// Relation id.
    pub relation: String,
    /// Simulated time (s).
    pub time: f64,
    /// Subject primitive's coefficients in the world.
    pub subject: Vec<f64>,
    /// Reference primitive's coefficients in the world.
    pub reference: Vec<f64>,
    /// Parameter values (SI).
    pub params: Vec<f64>,
}

/// Where one sample's numbers are in [`ConfigurationLog`]'s buffer.
#[derive(Clone, Copy, Debug)]
struct Entry {
    relation: usize,
    time: f64,
    subject: (usize, usize),
    reference: (usize, usize),
    params: (usize, usize),
}

/// Samples of (relation, time, subject, reference, parameters), stored flat.
#[derive(Clone, Debug, Default)]
pub struct ConfigurationLog {
    entries: Vec<Entry>,
    values: Vec<f64>,
}

/// Coefficients a sample may hold at most: two CGA blades of up to 10 and a few parameters.
const VALUES_PER_SAMPLE: usize = 24;

impl ConfigurationLog {
    /// A log with room for `samples` samples, so recording them does not allocate.
    pub fn with_capacity(samples: usize) -> Self {
        ConfigurationLog {
            entries: Vec::with_capacity(samples),
            values: Vec::with_capacity(samples * VALUES_PER_SAMPLE),
        }
    }

    /// Appends one sample of the relation with index `relation` in the topology.
    pub fn record(
        &mut self,
        relation: usize,
        time: f64,
        subject: &[f64],
        reference: &[f64],
        params: &[f64],
    ) {
        let mut span = |values: &[f64]| {
            let start = self.values.len();
            self.values.extend_from_slice(values);
            (start, self.values.len())
        };
        let subject = span(subject);
        let reference = span(reference);
        let params = span(params);
        self.entries.push(Entry {
            relation,
            time,
            subject,
            reference,
            params,
        });
    }

    /// Samples so far.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// No samples yet.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The samples as records, naming each relation (`names(index)` gives its form and id).
    pub fn records<'n>(&self, names: impl Fn(usize) -> (&'n str, &'n str)) -> Vec<Recorded> {
        let slice = |(a, b): (usize, usize)| self.values[a..b].to_vec();
        self.entries
            .iter()
            .map(|e| {
                let (form, relation) = names(e.relation);
                Recorded {
                    form: form.to_string(),
                    relation: relation.to_string(),
                    time: e.time,
                    subject: slice(e.subject),
                    reference: slice(e.reference),
                    params: slice(e.params),
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_come_back_as_recorded() {
        let mut log = ConfigurationLog::with_capacity(2);
        log.record(1, 0.1, &[1.0, 2.0], &[3.0], &[]);
        log.record(0, 0.2, &[4.0], &[5.0, 6.0], &[0.02]);
        let names = ["a", "b"];
        let records = log.records(|i| ("point_coincidence", names[i]));
        assert_eq!(records.len(), 2);
        assert_eq!(records[0].relation, "b");
        assert_eq!(records[0].subject, vec![1.0, 2.0]);
        assert_eq!(records[1].reference, vec![5.0, 6.0]);
        assert_eq!(records[1].params, vec![0.02]);
    }
}
