//! Property: every generated form agrees with the reference evaluator (a dense multivector
//! interpreter over jets, displaced by CGA motors) on value, both Jacobians and curvature to
//! 1e-10, and the separate generated functions agree with the fused `evaluate`.

use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use relations::primitive::{AnyPrimitive, Primitive};
use relations::registry::{FormVisitor, visit_forms};
use relations::{Kind, RelationForm, Sign, Twist};

fn coefficients(kind: Kind) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-2.0..2.0f64, kind.len()).prop_map(move |mut c| {
        // Lengths must be positive; everything else the constructors normalise or reject.
        for f in kind.fields() {
            if f.role == relations_dsl::kind::Role::Scalar {
                c[f.offset] = 0.05 + c[f.offset].abs();
            }
        }
        c
    })
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-10 * (1.0 + b.abs())
}

struct Agreement;

impl FormVisitor for Agreement {
    fn visit<F: RelationForm<M>, const M: usize>(&mut self) {
        let ir = relations::registry::compile_source(F::SOURCE)
            .expect("registered forms compile")
            .ir;
        let strategy = (
            coefficients(F::SUBJECT_KIND),
            coefficients(F::REFERENCE_KIND),
            prop::collection::vec(-2.0..2.0f64, 12),
            any::<bool>(),
            prop::collection::vec(-0.1..0.1f64, F::PARAMS.len()),
            // Windings' states up to three turns either way.
            prop::collection::vec(-20.0..20.0f64, F::WINDINGS),
        );
        let mut runner = TestRunner::new(Config {
            cases: 256,
            failure_persistence: None,
            ..Config::default()
        });
        runner
            .run(&strategy, |(sc, rc, twists, plus, params, windings)| {
                let params = [params, windings].concat();
                let (Ok(s), Ok(r)) = (
                    AnyPrimitive::from_coefficients(F::SUBJECT_KIND, &sc),
                    AnyPrimitive::from_coefficients(F::REFERENCE_KIND, &rc),
                ) else {
                    return Err(TestCaseError::reject("degenerate primitive"));
                };
                let (ts, tr): (&F::Subject, &F::Reference) = (
                    F::Subject::from_any(&s).unwrap(),
                    F::Reference::from_any(&r).unwrap(),
                );
                let p = F::Params::try_from(&params[..]).ok().unwrap();
                let z = if plus { Sign::Plus } else { Sign::Minus };
                let vs = Twist::from_column_slice(&twists[..6]);
                let vr = Twist::from_column_slice(&twists[6..]);
                let got = F::evaluate(ts, tr, z, &p, &vs, &vr);
                let want = relations_dsl::reference::reference(
                    &ir,
                    s.coefficients(),
                    r.coefficients(),
                    &params,
                    z.value(),
                    &twists[..6].try_into().unwrap(),
                    &twists[6..].try_into().unwrap(),
                );
                let mut wound = p;
                F::wind(ts, tr, z, &mut wound);
                let want_windings = relations_dsl::reference::windings(
                    &ir,
                    s.coefficients(),
                    r.coefficients(),
                    &params,
                    z.value(),
                );
                for (k, want) in want_windings.iter().enumerate() {
                    let got = wound.as_ref()[F::PARAMS.len() + k];
                    prop_assert!(close(got, *want), "{} winding {k} {got} vs {want}", F::NAME);
                }
                for i in 0..M {
                    prop_assert!(
                        close(got.value[i], want.value[i]),
                        "{} x[{i}] {} vs {}",
                        F::NAME,
                        got.value[i],
                        want.value[i]
                    );
                    prop_assert!(
                        close(got.curvature[i], want.curvature[i]),
                        "{} h[{i}] {} vs {}",
                        F::NAME,
                        got.curvature[i],
                        want.curvature[i]
                    );
                    for k in 0..6 {
                        prop_assert!(
                            close(got.jac_subject[(i, k)], want.jac_subject[i][k]),
                            "{} Js[{i},{k}]",
                            F::NAME
                        );
                        prop_assert!(
                            close(got.jac_reference[(i, k)], want.jac_reference[i][k]),
                            "{} Jr[{i},{k}]",
                            F::NAME
                        );
                    }
                }
                prop_assert_eq!(F::eval(ts, tr, z, &p), got.value);
                prop_assert_eq!(F::jac_subject(ts, tr, z, &p), got.jac_subject);
                prop_assert_eq!(F::jac_reference(ts, tr, z, &p), got.jac_reference);
                prop_assert_eq!(F::curvature(ts, tr, z, &p, &vs, &vr), got.curvature);
                Ok(())
            })
            .unwrap_or_else(|e| panic!("{}: {e}", F::NAME));
    }
}

#[test]
fn generated_forms_agree_with_the_reference_evaluator() {
    visit_forms(&mut Agreement);
}
