//! The attractor's integral: it removes the steady error a constant disturbance leaves, its
//! anti-windup holds (far away, while closing, beyond its bound), and only relations that must
//! converge get it.

use relations_core::vocabulary::RelationType;
use runtime::rmp::{Attractor, INTEGRAL_GAIN, INTEGRAL_SHARE, TaskVector};

/// One coordinate under the attractor's acceleration and a constant disturbance `push`
/// (m/s²), integrated for `seconds`: where it ends.
fn settle(attractor: &Attractor, push: f64, seconds: f64) -> f64 {
    let dt = 1e-3;
    let (mut x, mut v) = (0.2, 0.0);
    let mut sum = TaskVector::zeros();
    for _ in 0..(seconds / dt) as usize {
        let xs = TaskVector::from([x, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let vs = TaskVector::from([v, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let (f, w) = attractor.natural(&xs, &vs);
        let accel = f[0] / w + attractor.integral_accel(&sum)[0] + push;
        attractor.integrate(&mut sum, &xs, &vs, dt);
        v += accel * dt;
        x += v * dt;
    }
    x
}

#[test]
fn the_integral_removes_the_steady_error_of_a_constant_push() {
    let with = Attractor::default();
    let without = Attractor {
        integral_gain: 0.0,
        ..with
    };
    // 0.1 m/s²: a few per cent of a load's weight unaccounted for, as a joint's friction
    // or a weighing a little off leaves it.
    let stuck = settle(&without, 0.1, 20.0);
    assert!(
        (stuck - 0.1 / with.gain).abs() < 1e-4,
        "PD alone ends at {stuck}"
    );
    let settled = settle(&with, 0.1, 20.0);
    assert!(
        settled.abs() < 1e-5,
        "with the integral it ends at {settled}"
    );
}

#[test]
fn the_integral_does_not_grow_far_away_or_while_the_residual_closes() {
    let a = Attractor::default();
    let mut sum = TaskVector::zeros();
    let far = TaskVector::from([2.0 * a.saturation, 0.0, 0.0, 0.0, 0.0, 0.0]);
    a.integrate(&mut sum, &far, &TaskVector::zeros(), 1e-3);
    assert_eq!(sum, TaskVector::zeros(), "beyond the saturation");
    let near = TaskVector::from([0.01, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let closing = TaskVector::from([-0.1, 0.0, 0.0, 0.0, 0.0, 0.0]);
    a.integrate(&mut sum, &near, &closing, 1e-3);
    assert_eq!(sum, TaskVector::zeros(), "while closing at 10 per second");
    a.integrate(&mut sum, &near, &TaskVector::zeros(), 1e-3);
    assert!(sum[0] > 0.0, "stuck near the target it grows");
}

#[test]
fn the_integral_never_pushes_harder_than_its_share_of_the_saturated_pull() {
    let a = Attractor::default();
    let mut sum = TaskVector::zeros();
    let near = TaskVector::from([0.04, 0.03, 0.0, 0.0, 0.0, 0.0]);
    for _ in 0..100_000 {
        a.integrate(&mut sum, &near, &TaskVector::zeros(), 1e-3);
    }
    let push = a.integral_accel(&sum).norm();
    assert!(
        (push - a.gain * a.saturation * INTEGRAL_SHARE).abs() < 1e-9,
        "wound up to {push} m/s²"
    );
    assert_eq!(a.integral_gain, INTEGRAL_GAIN);
}

#[test]
fn kept_relations_and_inequalities_do_not_converge() {
    use RelationType::*;
    for t in [
        ReachAffordance,
        AlignAffordances,
        MaintainDirection,
        EstablishContact,
    ] {
        assert!(t.spec().converges, "{t:?}");
    }
    for t in [
        MaintainAffordanceContact,
        MaintainRelativePose,
        ClearSupport,
        AvoidCollision,
        GripperCommand,
    ] {
        assert!(!t.spec().converges, "{t:?}");
    }
    assert!(ClearSupport.spec().frees_subject);
}
