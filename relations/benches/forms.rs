//! Criterion benchmarks of every generated form: `evaluate` (x, both Jacobians, curvature)
//! against the reference evaluator over the same IR (`cargo bench -p relations`).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use relations::configuration::Configuration;
use relations::registry::{FormVisitor, visit_forms};
use relations::{RelationForm, Sign, Twist};
use relations_core::sample::Sampler;

struct Benches<'a>(&'a mut Criterion);

impl FormVisitor for Benches<'_> {
    fn visit<F: RelationForm<M>, const M: usize>(&mut self) {
        let ir = relations::registry::compile_source(F::SOURCE)
            .expect("registered forms compile")
            .ir;
        let mut rng = Sampler::new(0xbe4c);
        let Configuration {
            subject: s,
            reference: r,
            subject_any,
            reference_any,
            params,
            typed_params: p,
        } = Configuration::<F, M>::sample(&mut rng);
        let (sc, rc) = (subject_any.coefficients(), reference_any.coefficients());
        let (vs, vr) = (rng.twist(), rng.twist());
        let (tvs, tvr) = (Twist::from(vs), Twist::from(vr));
        let mut group = self.0.benchmark_group(F::NAME);
        group.bench_function("generated", |b| {
            b.iter(|| {
                F::evaluate(
                    black_box(&s),
                    black_box(&r),
                    Sign::Plus,
                    black_box(&p),
                    black_box(&tvs),
                    black_box(&tvr),
                )
            })
        });
        group.bench_function("reference", |b| {
            b.iter(|| {
                relations_dsl::reference::reference(
                    &ir,
                    black_box(sc),
                    black_box(rc),
                    &params,
                    1.0,
                    &vs,
                    &vr,
                )
            })
        });
        group.finish();
    }
}

fn forms(c: &mut Criterion) {
    visit_forms(&mut Benches(c));
}

criterion_group!(benches, forms);
criterion_main!(benches);
