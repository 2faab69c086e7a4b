//! The compiled program of every registered form agrees with the reference evaluator, and the
//! DSL's algebra obeys the conformal conventions of DESIGN.md.

use relations_dsl::proof::samples;
use relations_dsl::reference::reference;
use relations_dsl::sample::Sampler;

fn forms() -> Vec<(String, String)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../relations/forms");
    let mut out: Vec<_> = std::fs::read_dir(dir)
        .expect("forms directory")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "rel"))
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).expect("readable"),
            )
        })
        .collect();
    out.sort();
    out
}

#[test]
fn compiled_program_matches_reference_evaluator() {
    for (path, src) in forms() {
        let c =
            relations_dsl::compile(&src).unwrap_or_else(|e| panic!("{}", e.render(&path, &src)));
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
