//! Compile-time proof on seeded generic configurations: the task map is finite, no component
//! is identically zero, the measured rank of the subject's local Jacobian equals the declared
//! rank, and every declared preserved generator is a null direction.

use nalgebra::DMatrix;

use crate::compiled::{Compiled, Outputs};
use crate::diagnostic::{Diagnostic, Diagnostics};
use crate::generator;
use crate::program::Inputs;
use crate::sample::Sampler;
use crate::units::Dimension;

/// Seed of the proof's configurations.
pub const SEED: u64 = 0x7a5c_0de5;
/// Number of generic configurations sampled.
pub const SAMPLES: usize = 8;
/// Singular values above this count toward the rank (the paper's cutoff).
pub const RANK_CUTOFF: f64 = 1e-8;
/// A declared null direction may respond at most this much.
pub const NULL_TOLERANCE: f64 = 1e-9;

/// One sampled configuration.
#[derive(Clone, Debug)]
pub struct Sample {
    /// Subject coefficients.
    pub subject: Vec<f64>,
    /// Reference coefficients.
    pub reference: Vec<f64>,
    /// Parameters in SI units, then the last angle of each `unwrap` site.
    pub params: Vec<f64>,
    /// Branch sign.
    pub branch: f64,
}

impl Sample {
    /// Program inputs for this sample (zero twists).
    pub fn inputs(&self) -> Inputs<'_> {
        Inputs {
            subject: &self.subject,
            reference: &self.reference,
            params: &self.params,
            branch: self.branch,
            ..Inputs::default()
        }
    }
}

/// Seeded generic configurations for a form.
pub fn samples(c: &Compiled, seed: u64, count: usize) -> Vec<Sample> {
    let mut rng = Sampler::new(seed);
    (0..count)
        .map(|_| {
            let mut sample = Sample {
                subject: rng.primitive(c.ir.subject.1),
                reference: rng.primitive(c.ir.reference.1),
                params: c
                    .ir
                    .params
                    .iter()
                    .map(|p| match (p.default, p.dimension) {
                        (Some(d), _) => d,
                        (None, Dimension::Angle) => rng.uniform(0.1, 1.0),
                        (None, _) => rng.uniform(0.01, 0.1),
                    })
                    .collect(),
                branch: rng.sign(),
            };
            // Drawn last, so forms without windings sample exactly as before. Any turn count
            // is generic: a state several turns out must behave as one near zero.
            let turns = std::f64::consts::TAU;
            sample
                .params
                .extend((0..c.ir.windings()).map(|_| rng.uniform(-3.0 * turns, 3.0 * turns)));
            sample
        })
        .collect()
}

/// Numerical rank of a row-major m×6 matrix.
pub fn rank(rows: &[[f64; 6]], cutoff: f64) -> usize {
    if rows.is_empty() {
        return 0;
    }
    let m = DMatrix::from_fn(rows.len(), 6, |i, j| rows[i][j]);
    m.singular_values().iter().filter(|&&s| s > cutoff).count()
}

fn apply(rows: &[[f64; 6]], v: &[f64; 6]) -> f64 {
    rows.iter()
        .map(|r| r.iter().zip(v).map(|(a, b)| a * b).sum::<f64>().powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Runs every check; all failures are reported together.
pub fn prove(c: &Compiled) -> Result<(), Diagnostics> {
    let samples = samples(c, SEED, SAMPLES);
    let runs: Vec<Outputs> = samples.iter().map(|s| c.run(&s.inputs())).collect();
    let mut errors = Vec::new();
    let finite = runs.iter().all(|o| {
        o.value
            .iter()
            .chain(o.jac_subject.iter().flatten())
            .chain(o.jac_reference.iter().flatten())
            .all(|v| v.is_finite())
    });
    if !finite {
        errors.push(
            Diagnostic::new(
                c.ir.output_span,
                "the task map is not finite at generic configurations",
                "evaluates to NaN or infinity",
            )
            .with_note(
                "look for `unit` or `/` of a quantity that is zero, such as the norm of a point",
            ),
        );
        return Err(Diagnostics(errors));
    }
    let zero = |i: usize| {
        runs.iter().all(|o| {
            o.value[i].abs() < 1e-12
                && o.jac_subject[i]
                    .iter()
                    .chain(&o.jac_reference[i])
                    .all(|v| v.abs() < 1e-12)
        })
    };
    let zeros: Vec<usize> = (0..c.ir.dim()).filter(|&i| zero(i)).collect();
    if zeros.len() == c.ir.dim() {
        errors.push(Diagnostic::new(
            c.ir.output_span,
            "the operation is identically zero",
            "every component vanishes at every configuration",
        ));
        return Err(Diagnostics(errors));
    }
    for i in zeros {
        let comp = &c.ir.output[i];
        errors.push(Diagnostic::new(
            comp.span,
            format!("component x[{i}] (`{}`) is identically zero", comp.label),
            "this coefficient never carries information",
        ));
    }
    let (declared, rank_span) = c.ir.rank;
    let measured = runs
        .iter()
        .map(|o| rank(&o.jac_subject, RANK_CUTOFF))
        .max()
        .unwrap_or(0);
    if measured != declared {
        errors.push(
            Diagnostic::new(
                rank_span,
                format!("declared rank {declared}, but the subject's local Jacobian has rank {measured} at generic configurations"),
                format!("measured rank {measured}"),
            )
            .with_note(format!("rank measured with singular-value cutoff {RANK_CUTOFF:e} on {SAMPLES} seeded configurations")),
        );
    }
    for g in &c.ir.preserves {
        let mut worst = 0.0f64;
        for (s, o) in samples.iter().zip(&runs) {
            let twists = generator::twists(
                g.motion,
                g.feature,
                g.operand,
                (c.ir.subject.1, &s.subject),
                (c.ir.reference.1, &s.reference),
            );
            for t in twists {
                worst = worst.max(apply(&o.jac_subject, &t));
            }
        }
        if worst > NULL_TOLERANCE {
            errors.push(Diagnostic::new(
                g.span,
                format!(
                    "`{}` is not a null direction of this task map: |J v| reaches {worst:.3e}",
                    g.text
                ),
                "the relation observes this motion",
            ));
        }
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(Diagnostics(errors))
    }
}
