//! Central finite differences of the generated `eval` against the generated Jacobians, and of
//! the Jacobian along a twist against the generated curvature.

use relations::motion::local_motion;
use relations::primitive::{AnyPrimitive, Primitive};
use relations::registry::{FormVisitor, visit_forms};
use relations::{RelationForm, Sign, Twist};
use relations_dsl::sample::Sampler;

const STEP: f64 = 1e-5;
/// The paper's E_FD threshold; truncation error near a circle's axis reaches ~2e-7 with this step.
const TOLERANCE: f64 = 1e-6;

struct FiniteDifferences {
    worst: Vec<(&'static str, f64, f64)>,
}

impl FormVisitor for FiniteDifferences {
    fn visit<F: RelationForm<M>, const M: usize>(&mut self) {
        let mut rng = Sampler::new(11);
        let (mut jac_err, mut curv_err) = (0.0f64, 0.0f64);
        for _ in 0..32 {
            let s_any =
                AnyPrimitive::from_coefficients(F::SUBJECT_KIND, &rng.primitive(F::SUBJECT_KIND))
                    .unwrap();
            let r_any = AnyPrimitive::from_coefficients(
                F::REFERENCE_KIND,
                &rng.primitive(F::REFERENCE_KIND),
            )
            .unwrap();
            let s = F::Subject::from_any(&s_any).unwrap().clone();
            let r = F::Reference::from_any(&r_any).unwrap().clone();
            let params: Vec<f64> = F::PARAMS.iter().map(|_| rng.uniform(-0.05, 0.05)).collect();
            let p = F::Params::try_from(&params[..]).ok().unwrap();
            let z = if rng.sign() > 0.0 {
                Sign::Plus
            } else {
                Sign::Minus
            };
            let js = F::jac_subject(&s, &r, z, &p);
            let jr = F::jac_reference(&s, &r, z, &p);
            for k in 0..6 {
                let mut t = Twist::zeros();
                t[k] = 1.0;
                let fd_s = (F::eval(
                    &s.transformed(&local_motion(s_any.anchor(), &t, STEP)),
                    &r,
                    z,
                    &p,
                ) - F::eval(
                    &s.transformed(&local_motion(s_any.anchor(), &t, -STEP)),
                    &r,
                    z,
                    &p,
                )) / (2.0 * STEP);
                let fd_r = (F::eval(
                    &s,
                    &r.transformed(&local_motion(r_any.anchor(), &t, STEP)),
                    z,
                    &p,
                ) - F::eval(
                    &s,
                    &r.transformed(&local_motion(r_any.anchor(), &t, -STEP)),
                    z,
                    &p,
                )) / (2.0 * STEP);
                jac_err = jac_err
                    .max((fd_s - js.column(k)).amax())
                    .max((fd_r - jr.column(k)).amax());
            }
            let (vs, vr) = (Twist::from(rng.twist()), Twist::from(rng.twist()));
            let rate = |t: f64| {
                let (ss, rr) = (
                    s.transformed(&local_motion(s_any.anchor(), &vs, t)),
                    r.transformed(&local_motion(r_any.anchor(), &vr, t)),
                );
                F::jac_subject(&ss, &rr, z, &p) * vs + F::jac_reference(&ss, &rr, z, &p) * vr
            };
            let fd_h = (rate(STEP) - rate(-STEP)) / (2.0 * STEP);
            curv_err = curv_err.max((fd_h - F::curvature(&s, &r, z, &p, &vs, &vr)).amax());
        }
        self.worst.push((F::NAME, jac_err, curv_err));
    }
}

#[test]
fn jacobians_and_curvature_match_finite_differences() {
    let mut fd = FiniteDifferences { worst: Vec::new() };
    visit_forms(&mut fd);
    for (name, j, h) in &fd.worst {
        assert!(
            *j < TOLERANCE,
            "{name}: Jacobian differs from finite differences by {j:e}"
        );
        assert!(
            *h < TOLERANCE,
            "{name}: curvature differs from finite differences by {h:e}"
        );
    }
    assert_eq!(fd.worst.len(), relations::registry::forms().len());
}
