//! The phase guard over scripted residual sequences, and the safety layer's clamps.

use runtime::executor::{ExecutorConfig, Outcome, PhaseExecutor, PhaseSpec, RelationStatus};
use runtime::panda;
use runtime::robot::Joints;
use runtime::safety::{clamp_torque, limit};

fn phases() -> Vec<PhaseSpec> {
    vec![
        PhaseSpec {
            name: "approach".into(),
            relations: vec![1],
            events: vec![0],
        },
        PhaseSpec {
            name: "carry".into(),
            relations: vec![1, 2],
            events: vec![],
        },
    ]
}

fn status(open_ack: bool, reach: (bool, f64), align: (bool, f64)) -> [RelationStatus; 3] {
    [
        RelationStatus {
            acknowledged: open_ack,
            ..Default::default()
        },
        RelationStatus {
            complete: reach.0,
            uncertain: false,
            norm: reach.1,
            acknowledged: false,
        },
        RelationStatus {
            complete: align.0,
            uncertain: false,
            norm: align.1,
            acknowledged: false,
        },
    ]
}

#[test]
fn a_phase_needs_every_predicate_and_every_acknowledgment() {
    let mut ex = PhaseExecutor::new(phases(), 3, ExecutorConfig::default());
    // Geometry done but the gripper has not acknowledged: stay.
    assert_eq!(
        ex.step(0.0, &status(false, (true, 0.0), (false, 1.0))),
        Outcome::Running
    );
    // Acknowledged but geometry not done: stay.
    assert_eq!(
        ex.step(0.1, &status(true, (false, 0.1), (false, 1.0))),
        Outcome::Running
    );
    assert_eq!(
        ex.step(0.2, &status(true, (true, 0.0), (false, 1.0))),
        Outcome::Advanced { from: 0, to: 1 }
    );
    // Both relations of the second phase must hold.
    assert_eq!(
        ex.step(0.3, &status(true, (true, 0.0), (false, 0.5))),
        Outcome::Running
    );
    assert_eq!(
        ex.step(0.4, &status(true, (false, 0.01), (true, 0.0))),
        Outcome::Running
    );
    assert_eq!(
        ex.step(0.5, &status(true, (true, 0.0), (true, 0.0))),
        Outcome::Finished
    );
}

#[test]
fn an_uncertain_predicate_waits_without_stalling_and_still_times_out() {
    let config = ExecutorConfig {
        timeout: 5.0,
        stall_time: 1.0,
        ..ExecutorConfig::default()
    };
    let mut ex = PhaseExecutor::new(phases(), 3, config);
    let mut unsure = status(true, (true, 0.0009), (false, 1.0));
    unsure[1].uncertain = true;
    // Holding as perceived but not surely: no advance, and no stall for 3 s of no progress.
    for k in 0..300 {
        assert_eq!(ex.step(k as f64 * 0.01, &unsure), Outcome::Running);
    }
    // Sure now: the phase advances.
    assert_eq!(
        ex.step(3.0, &status(true, (true, 0.0009), (false, 1.0))),
        Outcome::Advanced { from: 0, to: 1 }
    );
    // Uncertain for good: the phase's timeout ends it.
    let mut ex = PhaseExecutor::new(phases(), 3, config);
    let mut t = 0.0;
    let failure = loop {
        t += 0.01;
        match ex.step(t, &unsure) {
            Outcome::Running => continue,
            Outcome::Failed(report) => break report,
            other => panic!("{other:?}"),
        }
    };
    assert_eq!(failure.reason, "timeout");
    assert!(t > 5.0, "failed at {t}");
}

#[test]
fn stalls_and_timeouts_name_the_phase_and_residuals() {
    let config = ExecutorConfig {
        timeout: 10.0,
        stall_time: 1.0,
        progress: 0.01,
        ..ExecutorConfig::default()
    };
    let mut ex = PhaseExecutor::new(phases(), 3, config);
    let mut t = 0.0;
    // Progress for a while: no stall.
    for k in 0..100 {
        t = k as f64 * 0.01;
        assert_eq!(
            ex.step(
                t,
                &status(true, (false, 1.0 - k as f64 * 0.005), (false, 1.0))
            ),
            Outcome::Running
        );
    }
    // Then the residual freezes: after 1 s without 1 % progress the run ends.
    let failure = loop {
        t += 0.01;
        match ex.step(t, &status(true, (false, 0.5), (false, 1.0))) {
            Outcome::Running => continue,
            Outcome::Failed(report) => break report,
            other => panic!("{other:?}"),
        }
    };
    assert_eq!(
        (failure.phase.as_str(), failure.reason),
        ("approach", "stall")
    );
    assert_eq!(failure.residuals, vec![(1, 0.5)]);
    assert!((t - 1.99).abs() < 0.02, "stalled at {t}");
    // A slowly improving phase hits the timeout instead.
    let mut ex = PhaseExecutor::new(phases(), 3, config);
    let mut norm = 1.0;
    let mut k = 0;
    let failure = loop {
        k += 1;
        norm *= 0.98;
        match ex.step(k as f64 * 0.5, &status(false, (false, norm), (false, 1.0))) {
            Outcome::Running => continue,
            Outcome::Failed(report) => break report,
            other => panic!("{other:?}"),
        }
    };
    assert_eq!(failure.reason, "timeout");
    assert_eq!(failure.pending_events, vec![0]);
}

#[test]
fn the_safety_layer_clamps_and_holds() {
    let l = panda::limits();
    let dt = 1e-3;
    let q = Joints::from(panda::HOME);
    // Acceleration clamp.
    let (a, i) = limit(
        &l,
        dt,
        &q,
        &Joints::zeros(),
        &Joints::from_element(100.0),
        false,
    );
    assert!(
        a.iter()
            .zip(l.acceleration.iter())
            .all(|(a, m)| *a <= *m + 1e-12)
    );
    assert_eq!(i.acceleration, 7);
    // Velocity: at the limit, no further acceleration outward.
    let (a, i) = limit(&l, dt, &q, &l.velocity, &Joints::from_element(1.0), false);
    assert!(a.iter().all(|a| *a <= 1e-9), "{a}");
    assert_eq!(i.velocity, 7);
    // Position: moving fast toward joint 4's upper limit (−0.0698) close to it brakes.
    let mut near = q;
    near[3] = -0.08;
    let mut v = Joints::zeros();
    v[3] = 1.5;
    let (a, i) = limit(&l, dt, &near, &v, &Joints::zeros(), false);
    assert!(a[3] < 0.0 && i.position >= 1);
    // NaN and ill-conditioned solves become a brake, reported.
    let mut nan = Joints::zeros();
    nan[2] = f64::NAN;
    let (a, i) = limit(&l, dt, &q, &v, &nan, false);
    assert!(a.iter().all(|x| x.is_finite()) && a[3] < 0.0 && i.non_finite == 1);
    let (_, i) = limit(&l, dt, &q, &v, &Joints::zeros(), true);
    assert_eq!(i.ill_conditioned, 1);
    let mut tau = Joints::from_element(100.0);
    assert_eq!(clamp_torque(&l, &mut tau), 7);
    assert_eq!(tau, l.torque);
}
