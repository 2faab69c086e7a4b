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
            // Windings' states anywhere within three turns: a form is as smooth several turns
            // out as near its start.
            let turns = 3.0 * std::f64::consts::TAU;
            let mut params: Vec<f64> = F::PARAMS.iter().map(|_| rng.uniform(-0.05, 0.05)).collect();
            params.extend((0..F::WINDINGS).map(|_| rng.uniform(-turns, turns)));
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

/// A point carried once and a half around a form's reference circle in small steps, the form
/// wound before each evaluation as a leaf winds it: the progress it measures is continuous
/// across the cut of atan2 (at half a turn from the circle's start, where a wrapped angle
/// jumps by a whole turn), grows by 2πr per turn, and its Jacobian still matches finite
/// differences right at the cut, where the state is a turn or more from zero.
struct AcrossTheCut {
    checked: Vec<&'static str>,
}

impl FormVisitor for AcrossTheCut {
    fn visit<F: RelationForm<M>, const M: usize>(&mut self) {
        if F::WINDINGS == 0 {
            return;
        }
        let Some(progress) = F::BEHAVIOUR.progress else {
            panic!(
                "{}: a form that unwraps an angle declares its progress",
                F::NAME
            );
        };
        assert_eq!(
            (F::SUBJECT_KIND, F::REFERENCE_KIND),
            (relations::Kind::Point, relations::Kind::Circle),
            "{}: this test moves a point around a circle",
            F::NAME
        );
        use nalgebra::Vector3;
        use relations::primitive::{Circle, Point};
        let radius = 0.15;
        let circle = Circle::new(
            Vector3::new(0.5, 0.1, 0.4),
            Vector3::new(0.2, -0.1, 1.0).normalize(),
            radius,
            Some(Vector3::new(1.0, 0.5, 0.0)),
        )
        .unwrap();
        let r = F::Reference::from_any(&AnyPrimitive::Circle(circle.clone()))
            .unwrap()
            .clone();
        let (u, v) = (circle.start(), circle.normal().cross(&circle.start()));
        let on_circle = |angle: f64| {
            AnyPrimitive::Point(
                Point::new(circle.center() + radius * (u * angle.cos() + v * angle.sin())).unwrap(),
            )
        };
        let at = |angle: f64| F::Subject::from_any(&on_circle(angle)).unwrap().clone();
        let defaults: Vec<f64> = F::PARAMS.iter().map(|_| 0.0).collect();
        let mut p = F::Params::try_from(&[defaults, vec![0.0; F::WINDINGS]].concat()[..])
            .ok()
            .unwrap();
        let steps = 600;
        let end = 3.0 * std::f64::consts::PI;
        let first = F::eval(&at(0.0), &r, Sign::Plus, &p)[progress];
        let mut last = first;
        let (mut worst_jump, mut worst_fd) = (0.0f64, 0.0f64);
        for i in 1..=steps {
            let angle = end * i as f64 / steps as f64;
            let s = at(angle);
            F::wind(&s, &r, Sign::Plus, &mut p);
            let x = F::eval(&s, &r, Sign::Plus, &p)[progress];
            worst_jump = worst_jump.max((x - last).abs());
            last = x;
            // Finite differences of the progress along the circle's tangent, at this state.
            let tangent = (-u * angle.sin() + v * angle.cos()).normalize();
            let mut t = Twist::zeros();
            t.fixed_rows_mut::<3>(3).copy_from(&tangent);
            let anchor = on_circle(angle).anchor();
            let fd = (F::eval(
                &s.transformed(&local_motion(anchor, &t, STEP)),
                &r,
                Sign::Plus,
                &p,
            )[progress]
                - F::eval(
                    &s.transformed(&local_motion(anchor, &t, -STEP)),
                    &r,
                    Sign::Plus,
                    &p,
                )[progress])
                / (2.0 * STEP);
            let j = (F::jac_subject(&s, &r, Sign::Plus, &p) * t)[progress];
            worst_fd = worst_fd.max((fd - j).abs());
        }
        let step_arc = radius * end / steps as f64;
        assert!(
            worst_jump < 1.01 * step_arc,
            "{}: progress jumped by {worst_jump:e} m in one step of {step_arc:e} m of arc",
            F::NAME
        );
        assert!(
            ((last - first) - radius * end).abs() < 1e-9,
            "{}: a turn and a half measured {} m of progress, not {} m",
            F::NAME,
            last - first,
            radius * end
        );
        assert!(
            worst_fd < TOLERANCE,
            "{}: Jacobian differs from finite differences by {worst_fd:e} along the circle",
            F::NAME
        );
        self.checked.push(F::NAME);
    }
}

#[test]
fn unwrapped_progress_is_continuous_across_the_cut_and_counts_turns() {
    let mut v = AcrossTheCut {
        checked: Vec::new(),
    };
    visit_forms(&mut v);
    assert!(
        v.checked.contains(&"circle_traversal"),
        "the traversal of a closed path unwraps its angle: {:?}",
        v.checked
    );
}
