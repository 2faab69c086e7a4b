//! The executor's recovery on the stacking topology's plan: a monitored relation lost for
//! `lost_after` regresses at once, a driven one gets `restore_within` to restore itself, the
//! target is the chain that re-establishes it, and the regressions are bounded.

use std::path::Path;

use runtime::executor::{ExecutorConfig, Outcome, PhaseExecutor, RelationStatus};
use runtime::recovery::Recovery;
use semantics::catalog::Catalog;
use semantics::validate::{TypedTopology, validate_str};

fn stacking() -> (TypedTopology, Catalog) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let catalog = Catalog::load(
        &root.join("sim/scenes/stacking.catalog.json"),
        &robots::shipped("panda").expect("the shipped Panda"),
    )
    .unwrap();
    let text = std::fs::read_to_string(root.join("examples/stacking.topology.json")).unwrap();
    (
        validate_str(&text, &catalog).unwrap().typed.unwrap(),
        catalog,
    )
}

fn executor(typed: &TypedTopology, catalog: &Catalog, regressions: u32) -> PhaseExecutor {
    PhaseExecutor::of_topology(
        typed,
        catalog,
        ExecutorConfig {
            regressions,
            ..ExecutorConfig::default()
        },
    )
}

/// Every relation complete and every event acknowledged.
fn all_met(n: usize) -> Vec<RelationStatus> {
    vec![
        RelationStatus {
            complete: true,
            uncertain: false,
            norm: 0.0,
            acknowledged: true,
        };
        n
    ]
}

fn index(typed: &TypedTopology, id: &str) -> usize {
    typed.relations.iter().position(|r| r.id == id).unwrap()
}

/// Steps the executor from `t` for `seconds` at 1 kHz with `status`; the first outcome that
/// is not `Running`, with its time.
fn run_for(
    ex: &mut PhaseExecutor,
    t: &mut f64,
    seconds: f64,
    status: &[RelationStatus],
) -> Option<Outcome> {
    let end = *t + seconds;
    while *t < end {
        *t += 1e-3;
        let o = ex.step(*t, status);
        if o != Outcome::Running {
            return Some(o);
        }
    }
    None
}

/// An executor advanced into `carry` (phase 3) at time `t`.
fn in_carry(typed: &TypedTopology, catalog: &Catalog, regressions: u32) -> (PhaseExecutor, f64) {
    let mut ex = executor(typed, catalog, regressions);
    let met = all_met(typed.relations.len());
    let mut t = 0.0;
    for k in 0..3 {
        t += 0.1;
        assert_eq!(ex.step(t, &met), Outcome::Advanced { from: k, to: k + 1 });
    }
    (ex, t)
}

#[test]
fn a_lost_grasp_goes_back_to_approach() {
    let (typed, catalog) = stacking();
    let (mut ex, mut t) = in_carry(&typed, &catalog, 3);
    let hold = index(&typed, "hold");
    let mut status = all_met(typed.relations.len());
    status[index(&typed, "hover")].complete = false;
    status[index(&typed, "hover")].norm = 0.1;
    assert_eq!(run_for(&mut ex, &mut t, 0.5, &status), None);
    status[hold] = RelationStatus {
        complete: false,
        uncertain: false,
        norm: 0.05,
        acknowledged: false,
    };
    let lost_at = t;
    let Some(Outcome::Regressed { from, to, lost }) = run_for(&mut ex, &mut t, 1.0, &status) else {
        panic!("no regression");
    };
    assert_eq!((from, to), (3, 0));
    assert_eq!(lost, vec![(hold, 0.05)]);
    assert!(
        (t - lost_at - 0.1).abs() < 2e-3,
        "lost after {} s",
        t - lost_at
    );
    assert_eq!(ex.current(), 0);
    assert_eq!(ex.regressions(), 1);
}

#[test]
fn a_driven_relation_has_time_to_restore_itself() {
    let (typed, catalog) = stacking();
    let (mut ex, mut t) = in_carry(&typed, &catalog, 3);
    let lift = index(&typed, "lift");
    let mut status = all_met(typed.relations.len());
    status[index(&typed, "hover")].complete = false;
    status[index(&typed, "hover")].norm = 0.1;
    status[lift].complete = false;
    assert_eq!(
        run_for(&mut ex, &mut t, 0.9, &status),
        None,
        "regressed early"
    );
    status[lift].complete = true;
    assert_eq!(run_for(&mut ex, &mut t, 0.5, &status), None);
    status[lift].complete = false;
    let Some(Outcome::Regressed { to, .. }) = run_for(&mut ex, &mut t, 1.1, &status) else {
        panic!("a driven relation lost for its restore window did not regress");
    };
    assert_eq!(to, 0);
}

#[test]
fn regressions_are_bounded() {
    let (typed, catalog) = stacking();
    let (mut ex, mut t) = in_carry(&typed, &catalog, 2);
    let hold = index(&typed, "hold");
    let met = all_met(typed.relations.len());
    let mut lost = met.clone();
    lost[hold].complete = false;
    lost[index(&typed, "hover")].complete = false;
    for round in 0..3 {
        let o = run_for(&mut ex, &mut t, 1.0, &lost);
        if round < 2 {
            assert!(matches!(o, Some(Outcome::Regressed { .. })), "{o:?}");
            for _ in 0..3 {
                t += 0.1;
                assert!(matches!(ex.step(t, &met), Outcome::Advanced { .. }));
            }
        } else {
            let Some(Outcome::Failed(f)) = o else {
                panic!("{o:?}")
            };
            assert_eq!(f.reason, "lost after the last regression");
            assert_eq!(f.phase, "carry");
        }
    }
}

#[test]
fn nothing_is_guarded_where_nothing_was_established() {
    let (typed, catalog) = stacking();
    let recovery = Recovery::of(&typed, &catalog);
    for (k, (_, active)) in typed.phases.iter().enumerate() {
        for &r in active {
            let guarded = recovery.target(k, r).is_some();
            let expect = matches!(
                (typed.phases[k].0.as_str(), typed.relations[r].id.as_str()),
                ("lift" | "carry" | "seat", "hold") | ("carry", "lift")
            );
            assert_eq!(
                guarded, expect,
                "phase {k} relation {}",
                typed.relations[r].id
            );
        }
    }
}
