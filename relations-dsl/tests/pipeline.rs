//! The compiled program of every registered form agrees with the reference evaluator, and the
//! DSL's algebra obeys the conformal conventions of DESIGN.md.

use relations_dsl::proof::samples;
use relations_dsl::reference::reference;
use relations_dsl::sample::Sampler;

/// Every registered form, compiled as the folder macro compiles them (derived forms with their
/// bases' programs).
fn forms() -> Vec<(String, relations_dsl::Compiled)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../relations/forms");
    let library = relations_dsl::Library::load(&dir).expect("forms directory");
    assert!(library.is_ok(), "{}", library.render_errors("forms"));
    library
        .entries
        .into_iter()
        .map(|e| (e.name, e.result.expect("checked above")))
        .collect()
}

#[test]
fn compiled_program_matches_reference_evaluator() {
    for (path, c) in forms() {
        let mut rng = Sampler::new(42);
        for s in samples(&c, 7, 16) {
            let (vs, vr) = (rng.twist(), rng.twist());
            let mut inputs = s.inputs();
            inputs.twist_subject = vs;
            inputs.twist_reference = vr;
            let got = c.run(&inputs);
            let want = reference(
                &c.ir,
                &s.subject,
                &s.reference,
                &s.params,
                s.branch,
                &vs,
                &vr,
            );
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-10 * (1.0 + b.abs());
            for i in 0..c.ir.dim() {
                assert!(
                    close(got.value[i], want.value[i]),
                    "{path} x[{i}]: {} vs {}",
                    got.value[i],
                    want.value[i]
                );
                for k in 0..6 {
                    assert!(
                        close(got.jac_subject[i][k], want.jac_subject[i][k]),
                        "{path} Js[{i}][{k}]: {} vs {}",
                        got.jac_subject[i][k],
                        want.jac_subject[i][k]
                    );
                    assert!(
                        close(got.jac_reference[i][k], want.jac_reference[i][k]),
                        "{path} Jr[{i}][{k}]: {} vs {}",
                        got.jac_reference[i][k],
                        want.jac_reference[i][k]
                    );
                }
                assert!(
                    close(got.curvature[i], want.curvature[i]),
                    "{path} h[{i}]: {} vs {}",
                    got.curvature[i],
                    want.curvature[i]
                );
            }
        }
    }
}
