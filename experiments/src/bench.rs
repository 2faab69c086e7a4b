//! `taskmap bench forms`: generated code vs the reference evaluator (jets over the same IR)
//! vs central finite differences of the generated `eval`, same inputs, same run.

use std::hint::black_box;
use std::time::Instant;

use relations::configuration::Configuration;
use relations::dynamic::DynForm;
use relations::motion::local_motion;
use relations::primitive::Primitive;
use relations::registry::{FormVisitor, visit_forms};
use relations::{RelationForm, Sign, Twist};
use relations_core::sample::Sampler;
use serde::Serialize;

/// Median-time target for the generated path (ns).
pub const TARGET_NS: f64 = 60.0;
/// Speed-up target over the reference path.
pub const TARGET_RATIO: f64 = 20.0;

/// One form's timings.
#[derive(Clone, Debug, Serialize)]
pub struct BenchRow {
    /// Form name.
    pub form: String,
    /// Median ns of generated `evaluate` (x, both Jacobians, curvature).
    pub generated_ns: f64,
    /// Median ns of the reference evaluator (13 jet passes over the IR).
    pub reference_ns: f64,
    /// Median ns of central finite differences of generated `eval` (24 + 3 evaluations).
    pub finite_difference_ns: f64,
    /// reference / generated.
    pub reference_ratio: f64,
    /// finite differences / generated.
    pub fd_ratio: f64,
    /// Operations in the generated `evaluate`.
    pub ops: u32,
    /// Both targets met.
    pub meets_targets: bool,
}

/// Median ns per call of `f`, measured in `batches` batches sized to about `batch_ns`.
fn median_ns(mut f: impl FnMut(), batches: usize, batch_ns: f64) -> f64 {
    let t = Instant::now();
    let mut calls = 0u64;
    while t.elapsed().as_secs_f64() < 2e-3 {
        f();
        calls += 1;
    }
    let per = t.elapsed().as_secs_f64() * 1e9 / calls as f64;
    let n = ((batch_ns / per).ceil() as u64).max(1);
    let mut samples: Vec<f64> = (0..batches)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..n {
                f();
            }
            t.elapsed().as_secs_f64() * 1e9 / n as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

struct Bench {
    batches: usize,
    batch_ns: f64,
    rows: Vec<BenchRow>,
}

impl FormVisitor for Bench {
    fn visit<F: RelationForm<M>, const M: usize>(&mut self) {
        // The DSL's reference evaluator, behind the same interface `forms check` uses.
        let interpreted = relations::interpreted::Interpreted::new(
            relations::registry::compile_source(F::SOURCE).expect("a registered form compiles"),
            F::SOURCE,
        )
        .expect("a registered form fits the runtime");
        let mut rng = Sampler::new(0xbe4c);
        let Configuration {
            subject: s,
            reference: r,
            subject_any: s_any,
            reference_any: r_any,
            params,
            typed_params: p,
        } = Configuration::<F, M>::sample(&mut rng);
        let (vs, vr) = (Twist::from(rng.twist()), Twist::from(rng.twist()));
        let z = Sign::Plus;

        let generated = median_ns(
            || {
                black_box(F::evaluate(
                    black_box(&s),
                    black_box(&r),
                    z,
                    black_box(&p),
                    black_box(&vs),
                    black_box(&vr),
                ));
            },
            self.batches,
            self.batch_ns,
        );

        let reference = median_ns(
            || {
                black_box(
                    interpreted
                        .evaluate(
                            black_box(&s_any),
                            black_box(&r_any),
                            z,
                            &params,
                            black_box(&vs),
                            black_box(&vr),
                        )
                        .expect("the operands have the form's kinds"),
                );
            },
            self.batches,
            self.batch_ns,
        );

        let h = 1e-5;
        let finite_difference = median_ns(
            || {
                let mut acc = 0.0;
                for k in 0..6 {
                    let mut t = Twist::zeros();
                    t[k] = 1.0;
                    for sign in [1.0, -1.0] {
                        let ms = local_motion(s_any.anchor(), &t, sign * h);
                        let mr = local_motion(r_any.anchor(), &t, sign * h);
                        acc += F::eval(&s.transformed(&ms), &r, z, &p)[0];
                        acc += F::eval(&s, &r.transformed(&mr), z, &p)[0];
                    }
                }
                for t in [-h, 0.0, h] {
                    let ms = local_motion(s_any.anchor(), &vs, t);
                    let mr = local_motion(r_any.anchor(), &vr, t);
                    acc += F::eval(&s.transformed(&ms), &r.transformed(&mr), z, &p)[0];
                }
                black_box(acc);
            },
            self.batches,
            self.batch_ns,
        );

        self.rows.push(BenchRow {
            form: F::NAME.to_string(),
            generated_ns: generated,
            reference_ns: reference,
            finite_difference_ns: finite_difference,
            reference_ratio: reference / generated,
            fd_ratio: finite_difference / generated,
            ops: F::OPS.evaluate.total(),
            meets_targets: generated <= TARGET_NS && reference / generated >= TARGET_RATIO,
        });
    }
}

/// Runs the form benchmarks; `quick` uses fewer, shorter batches.
pub fn run(quick: bool) -> Vec<BenchRow> {
    let mut b = Bench {
        batches: if quick { 7 } else { 31 },
        batch_ns: if quick { 2e5 } else { 2e6 },
        rows: Vec::new(),
    };
    visit_forms(&mut b);
    b.rows
}

/// One row of `taskmap bench step`.
#[derive(Clone, Debug, Serialize)]
pub struct StepRow {
    /// What was timed.
    pub case: String,
    /// Relation leaves in the controller (0 for the single-leaf row).
    pub leaves: usize,
    /// Median ns per call.
    pub median_ns: f64,
    /// Target (ns).
    pub target_ns: Option<f64>,
}

/// What one more relation leaf adds to a control step (ns): the least-squares slope of the
/// control-step rows' medians against their leaf counts.
///
/// ```
/// use experiments::bench::{StepRow, per_leaf};
/// let row = |leaves, median_ns| StepRow { case: String::new(), leaves, median_ns, target_ns: None };
/// let rows = [row(1, 1500.0), row(5, 3100.0), row(10, 5100.0), row(20, 9100.0)];
/// assert!((per_leaf(&rows).unwrap() - 400.0).abs() < 1e-9);
/// ```
pub fn per_leaf(rows: &[StepRow]) -> Option<f64> {
    let steps: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.leaves > 0)
        .map(|r| (r.leaves as f64, r.median_ns))
        .collect();
    let n = steps.len() as f64;
    if n < 2.0 {
        return None;
    }
    let (mx, my) = steps
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let sxx: f64 = steps.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    let sxy: f64 = steps.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Times control steps for 1, 5, 10 and 20 relation leaves, and one leaf in joint space.
pub fn run_step(quick: bool, arm: &runtime::fixture::Arm) -> Vec<StepRow> {
    use runtime::robot::Robot;
    let (batches, batch_ns) = if quick { (7, 2e5) } else { (31, 2e6) };
    let mut rows = Vec::new();
    for n in [1, 5, 10, 20] {
        let (mut robot, mut ctl, q, qd) = runtime::fixture::controller_on(arm, n);
        let ns = median_ns(
            || {
                black_box(
                    ctl.step(&mut robot, black_box(&q), black_box(&qd))
                        .expect("step"),
                );
            },
            batches,
            batch_ns,
        );
        rows.push(StepRow {
            case: format!("control step, {n} relation leaves + 20 spheres"),
            leaves: n,
            median_ns: ns,
            // Issue 31's target on this machine: 20 leaves within 7 µs.
            target_ns: match n {
                5 => Some(5000.0),
                20 => Some(7000.0),
                _ => None,
            },
        });
    }
    let (mut robot, ctl, q, qd) = runtime::fixture::controller_on(arm, 2);
    let leaf = &ctl.relations[1];
    let mut map = runtime::leaf::TaskMap::default();
    let ns = median_ns(
        || {
            robot.update(black_box(&q), black_box(&qd));
            leaf.task_map_into(&robot, &mut map).expect("leaf");
            black_box(&map);
        },
        batches,
        batch_ns,
    );
    rows.push(StepRow {
        case: "one relation leaf in q-space (kinematics, x, J_q, b)".into(),
        leaves: 0,
        median_ns: ns,
        // Issue 31 restated issue 17's 300 ns as 400 ns on this machine.
        target_ns: Some(400.0),
    });
    rows
}
